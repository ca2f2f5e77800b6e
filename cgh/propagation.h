// Numerical propagation of a hologram's complex field on the CPU: the band-limited angular
// spectrum method (K. Matsushima and T. Shimobaba, "Band-limited angular spectrum method for
// numerical simulation of free-space propagation in far and near fields", Opt. Express 17,
// 19662 (2009)).
//
// Conventions (spec §1, §4): the field is sampled on the plane z = 0, row-major, row 0 at the
// top; sample (i, j) has its centre at x = (i − (W−1)/2)·p, y = ((H−1)/2 − j)·p. Waves are
// exp(+i k r) (spec §4), +z points toward the viewer, so a hologram of a point at depth D (at
// z = −D) refocuses when it is propagated to distance = −D; distance = +d propagates toward the
// viewer. The result is sampled on the same grid (same W, H, p, λ) on the plane z = distance.
//
// Method: the field is zero padded to padFactor × its size in each axis, rounded up to a size
// with prime factors 2, 3 and 5 only (KISS FFT is mixed-radix; this keeps it fast), so that the
// FFT's circular convolution is the linear one for anything that stays inside the padded
// window; the result is cropped back to W × H. padFactor = 1 means no padding beyond that
// rounding, and light that leaves the window then wraps around to the opposite edge.
// The transfer function is
//   H(fx, fy) = exp(i 2π z sqrt(1/λ² − fx² − fy²))  for fx² + fy² < 1/λ²,  0 otherwise
// (evanescent waves are dropped, not attenuated), with the frequencies fx = k/(Nx·p) of the
// padded grid (Nx the padded width). With bandLimit, H is also 0 where |fx| > u_limit or
// |fy| > v_limit, u_limit = 1/(λ·sqrt((2·Δu·z)² + 1)), Δu = 1/(Nx·p), and likewise v_limit with
// Δv = 1/(Ny·p): the frequencies beyond it are those whose transfer function the padded grid
// samples too coarsely (it aliases), which are also those that would leave the padded window.
// The transfer function's phase is formed in double and reduced modulo one cycle before cos/sin
// (2π·z·kz reaches 1e5 rad at a few centimetres), so its error is ~1e-7 rad (the float
// it is stored in) at any distance.
//
// Precision: Debian's KISS FFT is single precision (kiss_fft_scalar = float), so the transforms
// round to float: a forward + inverse propagation returns the field to ‖ΔU‖/‖U‖ ≈ 1e-6 (the
// tests measure 2e-7 to 3e-7 on ~100×100 fields; energy is kept to ~2e-7), not to double
// precision. The input and output are double for convenience only.
//
// Cost: O(Nx·Ny·log) with Nx·Ny ≈ padFactor²·W·H; the rows of the padding are never transformed
// and the columns that the band limit zeroes are skipped. 512×512 padded to 1024×1024 takes about
// 0.05 s on one core. Memory: about 8·H·Nx bytes of work space besides the output.
// Single-threaded; the functions share no state, so separate calls may run on separate threads.
#pragma once

#include <complex>
#include <vector>

namespace holocast::cgh {

struct ComplexField {
  int width = 0, height = 0;         // samples; row-major, row 0 at the top (spec §1)
  double pitch = 0, wavelength = 0;  // metres
  std::vector<std::complex<double>> values;  // width · height samples
};

struct PropagationOptions {
  int padFactor = 2;      // 1 … 16: padded size ≥ padFactor × size in each axis
  bool bandLimit = true;  // Matsushima & Shimobaba's band limit
};

// The field on z = 0 propagated to the plane z = distance (signed metres, see above).
// Throws holocast::Error: Internal when the struct is inconsistent (a side < 1, values.size() !=
// width·height); Usage for a pitch or wavelength that is not finite and positive, a distance
// that is not finite, a sample that is not finite, or a padFactor outside 1 … 16 (or a padded
// side beyond 2^24 samples).
ComplexField propagate(const ComplexField& field, double distance,
                       const PropagationOptions& options = {});

// |U|² of every sample, row-major like the field.
std::vector<double> intensity(const ComplexField& field);

// Σ |U|² · p²: the power through the plane (the discrete version of ∫|U|² dx dy), which the
// propagation of a band-limited field that stays inside the window conserves.
double energy(const ComplexField& field);

}  // namespace holocast::cgh

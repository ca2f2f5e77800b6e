// cgh/propagation.h (band-limited angular spectrum propagation, Matsushima & Shimobaba 2009)
// and cgh/hologram_input.h (reading PREFIX.npy / PREFIX.png with PREFIX.json back).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <numbers>
#include <random>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "holocast/cgh/error.h"
#include "holocast/cgh/hologram_input.h"
#include "holocast/cgh/hologram_output.h"
#include "holocast/cgh/propagation.h"
#include "tests/test_support.h"

namespace holocast::cgh {
namespace {

namespace fs = std::filesystem;
using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;
constexpr double kPitch = 8e-6;
constexpr double kLambda = 635e-9;

// spec §1: the centre of column i and of row j.
double xOf(int i, int width, double pitch) { return (i - (width - 1) / 2.0) * pitch; }
double yOf(int j, int height, double pitch) { return ((height - 1) / 2.0 - j) * pitch; }

ComplexField emptyField(int width, int height, double pitch = kPitch, double lambda = kLambda) {
  ComplexField field;
  field.width = width;
  field.height = height;
  field.pitch = pitch;
  field.wavelength = lambda;
  field.values.assign(size_t(width) * size_t(height), Complex(0, 0));
  return field;
}

// A Gaussian beam of waist σ (amplitude exp(−r²/2σ²)) at (x0, y0) with the tilt (fx, fy) in
// cycles per metre: its spectrum is a Gaussian of width 1/(2πσ) about (fx, fy).
ComplexField gaussianBeam(int width, int height, double x0, double y0, double sigma, double fx,
                          double fy, double pitch = kPitch) {
  ComplexField field = emptyField(width, height, pitch);
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      const double x = xOf(i, width, pitch), y = yOf(j, height, pitch);
      const double r2 = (x - x0) * (x - x0) + (y - y0) * (y - y0);
      field.values[size_t(j) * size_t(width) + size_t(i)] =
          std::polar(std::exp(-r2 / (2 * sigma * sigma)), 2 * kPi * (fx * x + fy * y));
    }
  }
  return field;
}

// A smooth random field: a sum of random plane waves with |f| below a quarter of the Nyquist
// frequency, under a centred Gaussian envelope whose tails are ~1e-8 at the window's edges.
// Its spectrum lies well inside the band limit at the distances below, and it stays inside the
// window while it propagates a few millimetres: the conditions under which the discrete
// propagation is exactly unitary.
ComplexField smoothRandomField(int width, int height, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), angle(0, 2 * kPi);
  const double band = 0.25 / (2 * kPitch);
  struct Wave {
    double fx, fy, amplitude, phase;
  };
  std::vector<Wave> waves(16);
  for (Wave& w : waves) w = {band * unit(rng), band * unit(rng), 0.5 + 0.5 * unit(rng), angle(rng)};
  const double sigma = std::min(width, height) * kPitch / 12;
  ComplexField field = emptyField(width, height);
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      const double x = xOf(i, width, kPitch), y = yOf(j, height, kPitch);
      Complex sum = 0;
      for (const Wave& w : waves) {
        sum += std::polar(w.amplitude, 2 * kPi * (w.fx * x + w.fy * y) + w.phase);
      }
      field.values[size_t(j) * size_t(width) + size_t(i)] =
          sum * std::exp(-(x * x + y * y) / (2 * sigma * sigma));
    }
  }
  return field;
}

std::string sci(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", value);
  return text;
}

double relativeDifference(const ComplexField& a, const ComplexField& b) {
  return test::relativeError(a.values, b.values);
}

// The energy of the samples with x > 0.
double rightHalfEnergy(const ComplexField& field) {
  double sum = 0;
  for (int j = 0; j < field.height; ++j) {
    for (int i = 0; i < field.width; ++i) {
      if (xOf(i, field.width, field.pitch) > 0) {
        sum += std::norm(field.values[size_t(j) * size_t(field.width) + size_t(i)]);
      }
    }
  }
  return sum * field.pitch * field.pitch;
}

// The wave exp(i k r)/r of a point at (x0, y0, −D) on the hologram plane (spec §4), kept only
// where the grid samples it without aliasing: where its local frequency, sin θ / λ per axis, is
// below the Nyquist frequency 1/(2p) (the ray fan of spec §2 stops at the same angle).
ComplexField pointSource(int width, int height, double x0, double y0, double depth) {
  ComplexField field = emptyField(width, height);
  const double k = 2 * kPi / kLambda, sinMax = 0.95 * kLambda / (2 * kPitch);
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      const double dx = xOf(i, width, kPitch) - x0, dy = yOf(j, height, kPitch) - y0;
      const double r = std::sqrt(dx * dx + dy * dy + depth * depth);
      if (std::abs(dx) / r < sinMax && std::abs(dy) / r < sinMax) {
        field.values[size_t(j) * size_t(width) + size_t(i)] = std::polar(1.0 / r, k * r);
      }
    }
  }
  return field;
}

struct Spot {
  int i = 0, j = 0;         // the brightest sample
  double peak = 0;          // its intensity
  double encircled = 0;     // the fraction of the energy within 2 pitches of it
  double xc = 0, yc = 0;    // the intensity centroid over its 5×5 neighbourhood, metres
};

Spot spotOf(const ComplexField& field) {
  std::vector<double> I = intensity(field);
  const size_t best = size_t(std::max_element(I.begin(), I.end()) - I.begin());
  Spot spot;
  spot.i = int(best % size_t(field.width));
  spot.j = int(best / size_t(field.width));
  spot.peak = I[best];
  double total = 0, near = 0, wsum = 0, wx = 0, wy = 0;
  for (int j = 0; j < field.height; ++j) {
    for (int i = 0; i < field.width; ++i) {
      const double v = I[size_t(j) * size_t(field.width) + size_t(i)];
      total += v;
      const int di = i - spot.i, dj = j - spot.j;
      if (di * di + dj * dj <= 4) near += v;
      if (std::abs(di) <= 2 && std::abs(dj) <= 2) {
        wsum += v;
        wx += v * xOf(i, field.width, field.pitch);
        wy += v * yOf(j, field.height, field.pitch);
      }
    }
  }
  spot.encircled = near / total;
  spot.xc = wx / wsum;
  spot.yc = wy / wsum;
  return spot;
}

TEST(Propagation, PointSourceRefocusesAtItsDepth) {
  const int n = 256;
  const double depth = 20e-3, x0 = 0.3e-3, y0 = -0.21e-3;
  ComplexField hologram = pointSource(n, n, x0, y0, depth);
  const Spot focus = spotOf(propagate(hologram, -depth));
  const double peakX = xOf(focus.i, n, kPitch), peakY = yOf(focus.j, n, kPitch);
  EXPECT_LE(std::abs(peakX - x0), kPitch) << "peak at x = " << peakX;
  EXPECT_LE(std::abs(peakY - y0), kPitch) << "peak at y = " << peakY;
  // The centroid of the 5×5 samples about the peak is closer still (measured: 0 and 0.9 µm;
  // y0 lies a quarter pixel off a sample row, and a one-pixel spot biases it toward that row).
  EXPECT_LT(std::abs(focus.xc - x0), 0.25 * kPitch) << "centroid x = " << focus.xc;
  EXPECT_LT(std::abs(focus.yc - y0), 0.25 * kPitch) << "centroid y = " << focus.yc;
  RecordProperty("peak_error_x_um", sci((peakX - x0) * 1e6));
  RecordProperty("peak_error_y_um", sci((peakY - y0) * 1e6));
  RecordProperty("centroid_error_x_um", sci((focus.xc - x0) * 1e6));
  RecordProperty("centroid_error_y_um", sci((focus.yc - y0) * 1e6));
  // A diffraction-limited focus: NA ≈ λ/2p, so the spot is about a pitch across; most of the
  // light lands within 2 pitches of the peak.
  EXPECT_GT(focus.encircled, 0.5);
  // Sharpest at the object's depth: the depth of focus λ/NA² ≈ 0.4 mm is below 5% of 20 mm.
  for (double factor : {0.90, 0.95, 1.05, 1.10}) {
    const Spot blurred = spotOf(propagate(hologram, -depth * factor));
    EXPECT_LT(blurred.peak, focus.peak) << "at " << factor << " D";
    EXPECT_LT(blurred.encircled, focus.encircled) << "at " << factor << " D";
  }
}

TEST(Propagation, ForwardThenBackReturnsTheField) {
  for (int n : {96, 128}) {  // 96 pads to 192 = 2^6·3: the mixed-radix path
    ComplexField field = smoothRandomField(n, n + 16, 7);
    for (double z : {5e-3, -5e-3}) {
      ComplexField back = propagate(propagate(field, z), -z);
      const double error = relativeDifference(back, field);
      // Float FFTs: measured 2e-7 to 3e-7.
      EXPECT_LT(error, 2e-6) << n << " at z = " << z;
      RecordProperty("round_trip_" + std::to_string(n) + (z > 0 ? "_plus" : "_minus"),
                     sci(error));
      // And the propagation did something: the field 5 mm away is not the field here.
      EXPECT_GT(relativeDifference(propagate(field, z), field), 0.1);
    }
  }
}

TEST(Propagation, ConservesEnergyOfABandLimitedField) {
  ComplexField field = smoothRandomField(128, 128, 11);
  const double before = energy(field);
  for (double z : {2e-3, -10e-3, 10e-3}) {
    const double after = energy(propagate(field, z));
    EXPECT_NEAR(after / before, 1.0, 1e-5) << "z = " << z;
    RecordProperty("energy_error_" + std::to_string(int(z * 1e3)) + "mm",
                   sci(after / before - 1));
  }
  // Zero distance leaves the field as it is, up to float rounding.
  EXPECT_LT(relativeDifference(propagate(field, 0.0), field), 1e-6);
}

TEST(Propagation, PaddingStopsWrapAround) {
  // A beam near the left edge, tilted toward −x (fx < 0): 20 mm on, it has moved 0.4 mm out of
  // the 2.05 mm window. A circular convolution (no padding) brings it back on the right.
  const int n = 256;
  const double fx = -0.5 / (2 * kPitch);
  ComplexField beam = gaussianBeam(n, n, -0.85e-3, 0.0, 40e-6, fx, 0.0);
  const double input = energy(beam);
  ASSERT_LT(rightHalfEnergy(beam), 1e-12 * input);

  ComplexField wrapped = propagate(beam, 20e-3, {.padFactor = 1, .bandLimit = true});
  EXPECT_GT(rightHalfEnergy(wrapped), 0.9 * input) << "without padding the beam wraps around";

  ComplexField padded = propagate(beam, 20e-3, {.padFactor = 2, .bandLimit = true});
  EXPECT_LT(rightHalfEnergy(padded), 1e-6 * input);
  EXPECT_LT(energy(padded), 1e-6 * input) << "with padding the beam leaves the window";
}

TEST(Propagation, BandLimitDropsFrequenciesThatWouldAlias) {
  // 256² padded to 512², z = 200 mm: u_limit = 1/(λ sqrt((2 Δu z)² + 1)) ≈ 16.1 mm⁻¹.
  const int n = 256;
  const double z = 200e-3, du = 1 / (2.0 * n * kPitch);
  const double uLimit = 1 / (kLambda * std::sqrt(std::pow(2 * du * z, 2) + 1));
  // Half the limit: kept; the beam walks from −0.5 mm to about +0.5 mm and stays in the window.
  ComplexField slow = gaussianBeam(n, n, -0.5e-3, 0.0, 100e-6, 0.5 * uLimit, 0.0);
  ComplexField slowOut = propagate(slow, z);
  EXPECT_GT(energy(slowOut) / energy(slow), 0.99);
  EXPECT_GT(rightHalfEnergy(slowOut) / energy(slow), 0.9);
  // Twice the limit: dropped (its spectrum lies beyond u_limit to 1e-30).
  ComplexField fast = gaussianBeam(n, n, 0.0, 0.0, 100e-6, 2 * uLimit, 0.0);
  EXPECT_LT(energy(propagate(fast, z)) / energy(fast), 1e-9);
  // The same along y.
  ComplexField fastY = gaussianBeam(n, n, 0.0, 0.0, 100e-6, 0.0, 2 * uLimit);
  EXPECT_LT(energy(propagate(fastY, z)) / energy(fastY), 1e-9);
}

TEST(Propagation, DropsEvanescentWaves) {
  // A pitch of 0.25 µm samples up to 2 µm⁻¹, beyond 1/λ = 1.57 µm⁻¹: a wave at 1.8 µm⁻¹ is
  // evanescent and is dropped (not attenuated), one at 0.6 µm⁻¹ propagates. 1 µm on, the band
  // limit is still 0.9999/λ, so it is the evanescent cut that acts.
  const double pitch = 0.25e-6, nyquist = 1 / (2 * pitch);
  ComplexField evanescent = gaussianBeam(256, 256, 0, 0, 4e-6, 0.9 * nyquist, 0, pitch);
  EXPECT_LT(energy(propagate(evanescent, 1e-6)) / energy(evanescent), 1e-9);
  ComplexField travelling = gaussianBeam(256, 256, 0, 0, 4e-6, 0.3 * nyquist, 0, pitch);
  EXPECT_GT(energy(propagate(travelling, 1e-6)) / energy(travelling), 0.999);
}

TEST(Propagation, PropagatesAGivenDistanceTheRightWay) {
  // A tilted beam moves along its direction: +z (toward the viewer) by λ·fx·z in x.
  const int n = 128;
  const double fx = 0.3 / (2 * kPitch), z = 10e-3;
  ComplexField beam = gaussianBeam(n, n, 0.0, 0.0, 30e-6, fx, 0.0);
  for (double distance : {z, -z}) {
    ComplexField out = propagate(beam, distance);
    std::vector<double> I = intensity(out);
    double sum = 0, sx = 0;
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        sum += I[size_t(j) * n + size_t(i)];
        sx += I[size_t(j) * n + size_t(i)] * xOf(i, n, kPitch);
      }
    }
    const double expected = distance * kLambda * fx / std::sqrt(1 - std::pow(kLambda * fx, 2));
    EXPECT_NEAR(sx / sum, expected, 0.05 * kPitch) << "distance " << distance;
  }
}

TEST(Propagation, MatchesTheGaussianBeamSolution) {
  // A waist w0 = 40 µm on z = 0 (Rayleigh range zR = π w0²/λ ≈ 7.9 mm), compared in amplitude
  // and phase with the Gaussian beam, exp(+ikz) convention:
  //   U = (w0/w) exp(−r²/w²) exp(i (k z + k r²/(2 R) − atan(z/zR))),
  //   w = w0 sqrt(1 + (z/zR)²), 1/R = z/(z² + zR²).
  // The paraxial approximation is good to ~(λ/π w0)² ≈ 3e-5 here.
  const int n = 128;
  const double w0 = 40e-6, k = 2 * kPi / kLambda, zR = kPi * w0 * w0 / kLambda;
  ComplexField waist = emptyField(n, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double x = xOf(i, n, kPitch), y = yOf(j, n, kPitch);
      waist.values[size_t(j) * n + size_t(i)] = std::exp(-(x * x + y * y) / (w0 * w0));
    }
  }
  for (double z : {20e-3, -20e-3, 3e-3}) {
    ComplexField expected = emptyField(n, n);
    const double w = w0 * std::sqrt(1 + (z / zR) * (z / zR)), curvature = z / (z * z + zR * zR);
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const double x = xOf(i, n, kPitch), y = yOf(j, n, kPitch), r2 = x * x + y * y;
        expected.values[size_t(j) * n + size_t(i)] =
            std::polar(w0 / w * std::exp(-r2 / (w * w)),
                       k * z + k * r2 * curvature / 2 - std::atan(z / zR));
      }
    }
    const double error = relativeDifference(propagate(waist, z), expected);
    EXPECT_LT(error, 1e-4) << "z = " << z;
    RecordProperty("gaussian_beam_error_" + std::to_string(int(z * 1e3)) + "mm", sci(error));
  }
}

TEST(Propagation, IntensityAndEnergy) {
  ComplexField field = emptyField(2, 1, 1e-5);
  field.values = {Complex(3, 4), Complex(0, -1)};
  EXPECT_EQ(intensity(field), (std::vector<double>{25.0, 1.0}));
  EXPECT_DOUBLE_EQ(energy(field), 26.0 * 1e-10);
}

// The README-sized case's building block at 512×512, padded to 1024×1024 (its time is
// holocast_microbench's BM_Propagate512): the output keeps the input's size and grid, and a
// smooth field's energy, which the band-limited transfer function keeps where nothing leaves
// the window.
TEST(Propagation, PaddedTransformKeepsSizeGridAndEnergy) {
  ComplexField field = smoothRandomField(512, 512, 3);
  ComplexField out = propagate(field, 20e-3);
  EXPECT_EQ(out.width, 512);
  EXPECT_EQ(out.height, 512);
  EXPECT_EQ(out.pitch, field.pitch);
  EXPECT_EQ(out.wavelength, field.wavelength);
  EXPECT_NEAR(energy(out) / energy(field), 1.0, 1e-3);
}

std::string errorOf(const std::function<void()>& call, ErrorKind kind) {
  try {
    call();
  } catch (const Error& error) {
    EXPECT_EQ(int(error.kind()), int(kind)) << error.what();
    EXPECT_EQ(std::string(error.what()).find('\n'), std::string::npos) << error.what();
    return error.what();
  }
  ADD_FAILURE() << "no holocast::Error thrown";
  return "";
}

TEST(Propagation, RefusesBadInput) {
  ComplexField good = emptyField(4, 3);
  ComplexField f = good;
  f.values.pop_back();
  errorOf([&] { propagate(f, 1e-3); }, ErrorKind::Internal);
  f = good;
  f.width = 0;
  f.values.clear();
  errorOf([&] { propagate(f, 1e-3); }, ErrorKind::Internal);
  f = good;
  f.pitch = 0;
  EXPECT_NE(errorOf([&] { propagate(f, 1e-3); }, ErrorKind::Usage).find("pitch"),
            std::string::npos);
  f = good;
  f.wavelength = -1;
  EXPECT_NE(errorOf([&] { propagate(f, 1e-3); }, ErrorKind::Usage).find("wavelength"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { propagate(good, NAN); }, ErrorKind::Usage).find("distance"),
            std::string::npos);
  errorOf([&] { propagate(good, INFINITY); }, ErrorKind::Usage);
  errorOf([&] { propagate(good, 1e-3, {.padFactor = 0}); }, ErrorKind::Usage);
  f = good;
  f.values[5] = Complex(NAN, 0);
  EXPECT_NE(errorOf([&] { propagate(f, 1e-3); }, ErrorKind::Usage).find("sample 1,1"),
            std::string::npos);
}

// --- loadHologram ------------------------------------------------------------------------------

nlohmann::json metadata(int width, int height) {
  return {{"wavelength_m", kLambda}, {"pitch_m", kPitch}, {"width", width}, {"height", height}};
}

std::vector<std::complex<float>> samples(int width, int height) {
  std::vector<std::complex<float>> field(size_t(width) * size_t(height));
  for (size_t k = 0; k < field.size(); ++k) {
    field[k] = std::polar(0.25f + 0.1f * float(k % 5), float(0.61 * double(k)));
  }
  field[3] = 0;
  return field;
}

void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A version 1.0 .npy with the given header dict and raw data.
std::string npyBytes(const std::string& dict, const std::string& data) {
  std::string header = dict;
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY";
  out += char(1);
  out += char(0);
  out += char(header.size() & 0xff);
  out += char(header.size() >> 8);
  return out + header + data;
}

void writeSidecar(const std::string& path, const nlohmann::json& doc) {
  writeBytes(path, doc.dump());
}

TEST(HologramInput, ReadsTheNpyBackExactly) {
  test::TempDir dir;
  const int w = 7, h = 5;  // not square, so a transposition shows
  std::vector<std::complex<float>> field = samples(w, h);
  const std::string prefix = dir.file("holo");
  writeHologramFiles(prefix, field, w, h, metadata(w, h));
  for (const std::string& path : {prefix + ".npy", prefix, prefix + ".json"}) {
    ComplexField read = loadHologram(path);
    ASSERT_EQ(read.width, w) << path;
    ASSERT_EQ(read.height, h) << path;
    EXPECT_EQ(read.pitch, kPitch);
    EXPECT_EQ(read.wavelength, kLambda);
    ASSERT_EQ(read.values.size(), field.size());
    for (size_t k = 0; k < field.size(); ++k) {
      EXPECT_EQ(read.values[k], Complex(field[k].real(), field[k].imag())) << k;
    }
  }
}

TEST(HologramInput, ReadsTheKinoformAsItsQuantisedPhase) {
  test::TempDir dir;
  const int w = 6, h = 4;
  std::vector<std::complex<float>> field = samples(w, h);
  const std::string prefix = dir.file("holo");
  writeHologramFiles(prefix, field, w, h, metadata(w, h));
  // Only the kinoform: a bare prefix falls back to it.
  fs::remove(prefix + ".npy");
  std::vector<uint8_t> levels = encodeKinoform(field);
  for (const std::string& path : {prefix + ".png", prefix}) {
    ComplexField read = loadHologram(path);
    ASSERT_EQ(read.width, w);
    ASSERT_EQ(read.height, h);
    EXPECT_EQ(read.pitch, kPitch);
    for (size_t k = 0; k < field.size(); ++k) {
      EXPECT_NEAR(std::abs(read.values[k]), 1.0, 1e-15);
      const double expected = 2 * kPi * levels[k] / 256.0;
      EXPECT_NEAR(std::remainder(std::arg(read.values[k]) - expected, 2 * kPi), 0, 1e-12) << k;
      if (field[k] != std::complex<float>(0)) {
        // Within half a level of the field's own phase.
        const double error = std::remainder(std::arg(read.values[k]) - std::arg(field[k]), 2 * kPi);
        EXPECT_LE(std::abs(error), kPi / 256 + 1e-6) << k;
      }
    }
  }
}

TEST(HologramInput, ReadsComplex128AndFortranOrder) {
  test::TempDir dir;
  const std::string prefix = dir.file("c16");
  writeSidecar(prefix + ".json", {{"wavelength_m", 5e-7}, {"pitch_m", 4e-6}});
  // shape (2, 3): rows (1+2i, 3, 4i) and (5, 6, 7-1i), stored in Fortran order (column-major).
  const double fortran[] = {1, 2, 5, 0, 3, 0, 6, 0, 0, 4, 7, -1};
  std::string data(reinterpret_cast<const char*>(fortran), sizeof fortran);
  writeBytes(prefix + ".npy",
             npyBytes("{'descr': '<c16', 'fortran_order': True, 'shape': (2, 3), }", data));
  ComplexField read = loadHologram(prefix + ".npy");
  ASSERT_EQ(read.width, 3);
  ASSERT_EQ(read.height, 2);
  EXPECT_EQ(read.wavelength, 5e-7);
  EXPECT_EQ(read.values, (std::vector<Complex>{{1, 2}, {3, 0}, {0, 4}, {5, 0}, {6, 0}, {7, -1}}));
}

TEST(HologramInput, RefusesBrokenFiles) {
  test::TempDir dir;
  const int w = 4, h = 3;
  std::vector<std::complex<float>> field = samples(w, h);
  const std::string prefix = dir.file("holo");
  writeHologramFiles(prefix, field, w, h, metadata(w, h));
  const std::string npy = prefix + ".npy", json = prefix + ".json", png = prefix + ".png";
  const std::string goodNpy = readBytes(npy), goodJson = readBytes(json), goodPng = readBytes(png);
  auto inputError = [](const std::string& path) {
    return errorOf([&] { loadHologram(path); }, ErrorKind::Input);
  };
  auto mentions = [](const std::string& message, const std::string& what) {
    return message.find(what) != std::string::npos;
  };

  // The sidecar: missing, not JSON, without a key, disagreeing about the size.
  fs::remove(json);
  EXPECT_TRUE(mentions(inputError(npy), "holo.json")) << inputError(npy);
  EXPECT_TRUE(mentions(inputError(png), "holo.json"));
  writeBytes(json, "{not json");
  EXPECT_TRUE(mentions(inputError(npy), "not valid JSON")) << inputError(npy);
  // A number no double holds (found by tests/fuzz: nlohmann throws out_of_range for it).
  writeBytes(json, "{\"wavelength_m\": 5.33e707, \"pitch_m\": 3.74e-06}");
  EXPECT_TRUE(mentions(inputError(npy), "holo.json")) << inputError(npy);
  writeSidecar(json, {{"pitch_m", kPitch}});
  EXPECT_TRUE(mentions(inputError(npy), "wavelength_m")) << inputError(npy);
  writeSidecar(json, {{"pitch_m", -1.0}, {"wavelength_m", kLambda}});
  EXPECT_TRUE(mentions(inputError(npy), "pitch_m")) << inputError(npy);
  writeSidecar(json, metadata(w + 1, h));
  EXPECT_TRUE(mentions(inputError(npy), "4x3")) << inputError(npy);
  EXPECT_TRUE(mentions(inputError(png), "4x3")) << inputError(png);
  writeBytes(json, goodJson);
  EXPECT_NO_THROW(loadHologram(npy));

  // The .npy: garbage, truncated, trailing bytes, wrong dtype, wrong shape.
  writeBytes(npy, "garbage, not a numpy file at all");
  EXPECT_TRUE(mentions(inputError(npy), "holo.npy")) << inputError(npy);
  writeBytes(npy, goodNpy.substr(0, goodNpy.size() - 5));
  EXPECT_TRUE(mentions(inputError(npy), "truncated")) << inputError(npy);
  writeBytes(npy, goodNpy.substr(0, 40));
  EXPECT_TRUE(mentions(inputError(npy), "truncated")) << inputError(npy);
  writeBytes(npy, goodNpy + "xyz");
  EXPECT_TRUE(mentions(inputError(npy), "after the data")) << inputError(npy);
  const std::string data12(size_t(w * h) * 8, '\0');
  writeBytes(npy, npyBytes("{'descr': '<f8', 'fortran_order': False, 'shape': (3, 4), }", data12));
  EXPECT_TRUE(mentions(inputError(npy), "dtype '<f8'")) << inputError(npy);
  writeBytes(npy, npyBytes("{'descr': '<c8', 'fortran_order': False, 'shape': (12,), }", data12));
  EXPECT_TRUE(mentions(inputError(npy), "1 dimensions")) << inputError(npy);
  writeBytes(npy,
             npyBytes("{'descr': '<c8', 'fortran_order': False, 'shape': (1, 3, 4), }", data12));
  EXPECT_TRUE(mentions(inputError(npy), "3 dimensions")) << inputError(npy);
  writeBytes(npy, npyBytes("{'descr': '<c8', 'shape': (3, 4), }", data12));
  EXPECT_TRUE(mentions(inputError(npy), "header")) << inputError(npy);
  std::string nan = data12;
  const float bad = NAN;
  std::memcpy(nan.data() + 8 * 5, &bad, 4);
  writeBytes(npy, npyBytes("{'descr': '<c8', 'fortran_order': False, 'shape': (3, 4), }", nan));
  EXPECT_TRUE(mentions(inputError(npy), "row 1, column 1")) << inputError(npy);

  // The .png: garbage, a chunk that states more bytes than follow, and a colour image.
  writeBytes(png, "\x89PNG\r\n\x1a\n and then nothing of a PNG");
  EXPECT_TRUE(mentions(inputError(png), "holo.png")) << inputError(png);
  // (found by tests/fuzz: stb_image allocates what an IDAT chunk states before reading it)
  std::string idat = goodPng;
  const size_t at = idat.find("IDAT") - 4;
  idat.replace(at, 4, std::string("\x7f\xff\xff\xf0", 4));
  writeBytes(png, idat);
  EXPECT_TRUE(mentions(inputError(png), "chunk IDAT at byte 33 states 2147483632 bytes"))
      << inputError(png);
  writeBytes(png, "not a png");
  EXPECT_TRUE(mentions(inputError(png), "not a PNG")) << inputError(png);
  std::vector<uint8_t> rgb(size_t(w * h) * 3, 100);
  writePng(png, rgb, w, h, 3);
  EXPECT_TRUE(mentions(inputError(png), "3 channels")) << inputError(png);

  // Missing files and paths that are neither.
  EXPECT_TRUE(mentions(inputError(dir.file("nothing.npy")), "nothing.npy"));
  EXPECT_TRUE(mentions(inputError(dir.file("nothing")), "nothing.png"));
  fs::create_directory(dir.file("folder.npy"));
  writeSidecar(dir.file("folder.json"), metadata(w, h));
  EXPECT_TRUE(mentions(inputError(dir.file("folder.npy")), "directory"));
  writeBytes(dir.file("notes.txt"), "hello");
  errorOf([&] { loadHologram(dir.file("notes.txt")); }, ErrorKind::Usage);
}

}  // namespace
}  // namespace holocast::cgh

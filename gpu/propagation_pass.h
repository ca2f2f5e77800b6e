// Band-limited angular-spectrum propagation (Matsushima & Shimobaba, Opt. Express 17, 19662
// (2009)) on the Vulkan device, in double precision, with VkFFT. Same contract and
// conventions as cgh::propagate (cgh/propagation.h): the result is that of the CPU path,
// without its float rounding.
//
// Method, per call:
//   1. the field's W × H samples are copied into the top-left corner of a zeroed Nx × Ny grid of
//      complex doubles on the device (Nx, Ny = padFactor × W, H rounded up to the next size with
//      prime factors 2, 3 and 5 only: the CPU path's rule, so both sample the transfer function on
//      the same frequency grid and give the same result; VkFFT handles these sizes with its radix
//      kernels, no Bluestein). Top-left or centred makes no difference to the cropped result: a
//      circular convolution commutes with circular shifts.
//   2. VkFFT forward 2-D FFT (exp(−i…)), in place, double precision.
//   3. multiplication by the transfer function H(fx, fy) = exp(i 2π z sqrt(1/λ² − fx² − fy²)),
//      0 for evanescent waves and, with bandLimit, 0 where |fx| > 1/(λ sqrt((2 Δu z)² + 1)),
//      Δu = 1/(Nx p) (likewise fy with Δv = 1/(Ny p)); fx = k/(Nx p) for k ≤ Nx/2, (k − Nx)/(Nx p)
//      above. H is formed ON THE HOST in double, once per (distance, pitch, wavelength): the phase
//      in cycles, z·sqrt(…), is reduced to [−½, ½] before cos/sin (GLSL has no double sin/cos).
//      It is even in fx and fy, so one quadrant is evaluated and mirrored. It is written into a
//      host-visible buffer that a small compute shader (compiled at construction with glslang,
//      like VkFFT's own kernels) reads while it multiplies the spectrum in place.
//   4. VkFFT inverse FFT, normalised (1/(Nx Ny)); 5. the W × H window is copied back.
// Accuracy (tests/test_propagation_gpu.cpp, lavapipe): ‖ΔU‖/‖U‖ ≈ 6e-16 against a direct double
// evaluation of the same discrete operation, ≈ 1.5e-7 against cgh::propagate (its float
// FFT). H(−z) is exactly conj(H(z)), so +z then −z returns a field whose light stays inside the
// window to ~1e-13.
//
// Cost (lavapipe, 2 cores): construction 0.23 s for small grids, 0.35–0.65 s for 3840 × 2160
// (VkFFT generates and glslang compiles its kernels); lavapipe also compiles each kernel to
// machine code at its first dispatch, so the first propagation costs 0.3–0.5 s more per FFT
// direction. Then 1920 × 1080 (3840 × 2160) takes 0.9 s: two FFTs of 0.4 s each, the product
// 0.03 s, H on the host 0.05 s.
// Resources: the VkFFT plan, a device-local Nx × Ny × 16-byte work buffer (VkFFT's), VkFFT's
// own temp buffer of the same size when it needs a four-step FFT, a host-visible Nx × Ny × 16-byte
// transfer-function buffer, a host-visible W × H × 16-byte staging buffer and, after the first
// propagateStack of several distances, a device-local copy of the spectrum (Nx × Ny × 16 bytes).
// All are reused by every later call. The padded grid must fit the device's
// maxStorageBufferRange (lavapipe: 128 MiB, i.e. 3840 × 2160 for a 1920 × 1080 field at
// padFactor 2): a larger one throws Error(Device) at construction.
// Ownership and threads: borrows the VulkanContext (must outlive the pass) and its queue and
// command pool; not thread-safe (one thread, like the context). Every call returns when the
// device work it submitted has finished.
#pragma once

#include <memory>
#include <vector>

#include "holocast/gpu/vulkan_context.h"
#include "holocast/cgh/propagation.h"

namespace holocast::gpu {

class PropagationPass {
 public:
  // Builds the VkFFT plan and buffers for fields of width × height samples.
  // Throws Error(Usage) for a side < 1 or a padFactor outside 1 … 16 (cgh::propagate's
  // range), Error(Device) when the padded grid exceeds the device's maxStorageBufferRange or a
  // Vulkan/VkFFT call fails.
  PropagationPass(VulkanContext& ctx, int width, int height,
                  const cgh::PropagationOptions& options = {});
  ~PropagationPass();
  PropagationPass(const PropagationPass&) = delete;
  PropagationPass& operator=(const PropagationPass&) = delete;

  // Same contract as cgh::propagate. field.width/height must equal the constructor's
  // (Error(Usage) otherwise); values.size() != width·height is Error(Internal); a pitch or
  // wavelength that is not finite and positive, a distance or a sample that is not finite is
  // Error(Usage), as on the CPU.
  cgh::ComplexField propagate(const cgh::ComplexField& field, double distance);

  // The field propagated to each distance in turn (a focal stack): one upload and one forward
  // FFT for all of them, then per distance one transfer function, one multiplication and one
  // inverse FFT. result[k] equals propagate(field, distances[k]). Every distance is checked
  // before any work starts. An empty list returns an empty vector.
  std::vector<cgh::ComplexField> propagateStack(const cgh::ComplexField& field,
                                                    const std::vector<double>& distances);

  int width() const;
  int height() const;
  int paddedWidth() const;   // Nx
  int paddedHeight() const;  // Ny

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace holocast::gpu

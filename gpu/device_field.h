// The field a stream keeps on the device (gpu::HologramPass::accumulate writes it,
// gpu::KinoformEncoder and gpu::SlmEncoder read its mean).
#pragma once

#include <complex>
#include <vector>

#include "holocast/gpu/compute_kernel.h"
#include "holocast/gpu/vulkan_context.h"

namespace holocast::gpu {

// A hologram kept on the device for streaming (only 8-bit frames cross to the host):
// the running sum of the sub-frames accumulated so far (complex128) and their mean (complex64,
// row-major, row 0 at the top: what gpu::KinoformEncoder::encode(const Buffer&) reads).
// HologramPass::accumulate() writes it. Ownership: borrows the context. Move-only.
class DeviceField {
 public:
  // A sum above the device's maxMemoryAllocationSize, or sum and mean above its largest
  // device-local heap: Error(Usage) naming both sizes, before anything is allocated.
  DeviceField(VulkanContext& ctx, int width, int height);
  int width() const { return width_; }
  int height() const { return height_; }
  // Sub-frames in the mean (0: nothing accumulated yet).
  int accumulated() const { return accumulated_; }
  const Buffer& mean() const { return mean_; }
  // Copies the mean to the host (tests, holocast's own checks; not the streaming path).
  std::vector<std::complex<float>> download() const;

 private:
  friend class HologramPass;
  VulkanContext* ctx_;
  int width_ = 0, height_ = 0;
  int accumulated_ = 0;
  Buffer sum_, mean_;
};

}  // namespace holocast::gpu

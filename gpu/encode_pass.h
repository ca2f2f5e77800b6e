// The kinoform encoding (spec §7) on the device: a complex64 field in, W×H 8-bit
// gray levels out, bit for bit those of cgh::encodeKinoform (gpu/shaders/kinoform.comp says
// how the level is decided exactly, without atan). Only the 8-bit frame crosses to the host.
//
// Fields larger than the device's maxStorageBufferRange are encoded in chunks (one dispatch each).
// Ownership: borrows the VulkanContext (must outlive the encoder). Not thread-safe; each encode()
// returns when its device work has finished.
#pragma once

#include <complex>
#include <cstdint>
#include <memory>
#include <vector>

#include "holocast/gpu/compute_kernel.h"
#include "holocast/gpu/vulkan_context.h"

namespace holocast::gpu {

class KinoformEncoder {
 public:
  // width, height >= 1 (else Error(Internal)).
  KinoformEncoder(VulkanContext& ctx, int width, int height);
  ~KinoformEncoder();
  KinoformEncoder(const KinoformEncoder&) = delete;
  KinoformEncoder& operator=(const KinoformEncoder&) = delete;

  // field.size() must be width·height (else Error(Internal), one line). Row-major, row 0 at top.
  std::vector<uint8_t> encode(const std::vector<std::complex<float>>& field);

  // The field already on the device: a storage buffer holding width·height complex64 samples
  // (re, im floats) from byte 0, written by earlier, finished submissions. Smaller: Error(Internal).
  std::vector<uint8_t> encode(const Buffer& field);
  // The same into `levels` (resized to width·height: a stream's buffer, no allocation once sized).
  void encode(const Buffer& field, std::vector<uint8_t>& levels);

  int width() const { return width_; }
  int height() const { return height_; }

 private:
  void dispatch(VkBuffer field);

  VulkanContext& ctx_;
  int width_ = 0, height_ = 0;
  size_t samples_ = 0;
  size_t chunkSamples_ = 0;  // samples per dispatch, a multiple of 4096
  Buffer input_;   // host-visible field for encode(vector), made on first use
  Buffer output_;  // host-visible, 4 levels per uint
  Buffer pending_;  // device-local: the words the fast pass left to the exact one
  std::unique_ptr<ComputeKernel> passes_[2];  // kinoform.comp, fast (0) and exact (1)
};

}  // namespace holocast::gpu

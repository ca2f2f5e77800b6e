// The SLM encoding on the device: cgh/slm_encoding.h's rule — carrier
// (blaze, lens), flatness correction, phase LUT and packing — in one compute pass,
// gpu/shaders/slm_encode.comp. A complex64 field in (a device buffer, or a host vector copied
// up), the packed frame out: only the frame's bytes cross to the host.
//
// Agreement with the CPU reference (cgh::encodeLevels + packLevels), which tests/test_slm.cpp
// checks on lavapipe with validation:
//  - plainKinoform() encodings (no carrier, no correction, N = 256 indices): bit for bit, the
//    exact level of gpu::KinoformEncoder / cgh::encodeKinoform, whatever LUT and packing;
//  - otherwise: the carrier is bit-identical (same double operations in the same order), arg H
//    differs by a few 1e-16 rad (a double atan2 of our own against libm's), so an index can differ
//    only where N·u is within ~1e-13 of a rounding boundary; guaranteed: every level within one
//    index step (circularly) of the CPU's, and the tests require that no more than 1e-4 of the
//    samples differ at all (measured on lavapipe: 0 of 370 337 samples over 7 configurations).
//
// Bitplane and plm packings: each encode(field, slot) rewrites only that slot's bits of the frame,
// which the encoder keeps between calls, so 24/B holograms encoded into slots 0 .. 24/B − 1 make
// one frame; slot cgh::kAllSlots writes the hologram into every slot; clearFrame() zeroes the
// frame. Other packings overwrite the whole frame; `slot` must be 0 (or kAllSlots).
//
// Limits: the field (8 bytes a sample) and the frame must each fit maxStorageBufferRange (no
// chunking; 128 MiB at least on any Vulkan device: 4096×4096 samples); else Error(Device).
// Ownership: borrows the VulkanContext (must outlive the encoder); copies the encoding (LUT and
// correction are uploaded once, in the constructor). Not thread-safe; encode() returns when its
// device work has finished.
#pragma once

#include <complex>
#include <cstdint>
#include <memory>
#include <vector>

#include "holocast/cgh/slm_encoding.h"
#include "holocast/gpu/compute_kernel.h"
#include "holocast/gpu/vulkan_context.h"

namespace holocast::gpu {

class SlmEncoder {
 public:
  // encoding.validate() must pass (its Error(Usage) propagates).
  SlmEncoder(VulkanContext& ctx, const cgh::SlmEncoding& encoding);
  ~SlmEncoder();
  SlmEncoder(const SlmEncoder&) = delete;
  SlmEncoder& operator=(const SlmEncoder&) = delete;

  // field.size() must be width·height (else Error(Internal)). Returns the frame:
  // encoding.frameBytes() bytes, row-major, row 0 at the top, `channels` bytes a pixel.
  std::vector<uint8_t> encode(const std::vector<std::complex<float>>& field, int slot = 0);
  // The field already on the device: width·height complex64 samples from byte 0, written by
  // earlier, finished submissions. Smaller: Error(Internal).
  std::vector<uint8_t> encode(const Buffer& field, int slot = 0);
  // The same into `frame` (resized to frameBytes(): a stream's buffer, no allocation once sized).
  void encode(const Buffer& field, int slot, std::vector<uint8_t>& frame);

  void clearFrame();
  const cgh::SlmEncoding& encoding() const { return encoding_; }

 private:
  void dispatch(VkBuffer field, int slot);
  std::vector<uint8_t> frameCopy() const;

  VulkanContext& ctx_;
  cgh::SlmEncoding encoding_;
  size_t samples_ = 0;
  size_t framePixels_ = 0;  // the frame's pixels: samples_, or the PLM's memory cells
  Buffer input_;  // host-visible field for encode(vector), made on first use
  Buffer frame_;  // host-visible packed frame
  Buffer lut_, correction_, atanTable_;
  std::unique_ptr<ComputeKernel> kernel_;  // slm_encode.comp, specialized to the encoding
};

}  // namespace holocast::gpu

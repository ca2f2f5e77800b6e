#include "holocast/gpu/slm_encode_pass.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>

#include "holocast/cgh/error.h"
#include "holocast/cgh/text.h"
#include "slm_encode_comp.h"  // generated: slm_encode_comp_spv

namespace holocast::gpu {
namespace {

constexpr uint32_t kGroupSize = 64;             // local_size_x of slm_encode.comp
constexpr uint32_t kPerGroup = 4 * kGroupSize;  // pixels per workgroup (4 per invocation)
constexpr uint32_t kBindings = 5;

// The shader's push constants (std430: the doubles first, at 8-byte offsets).
struct SlmPush {
  double blazeX, blazeY, lensA, centreX, centreY;
  uint32_t width, samples, groupsX, indexCount, slot, plmShape, plmBits, pad;
};
static_assert(offsetof(SlmPush, width) == 40 && sizeof(SlmPush) == 72);

struct SpecConstants {
  VkBool32 exact, hasLut, hasCorrection, hasCarrier;
  uint32_t packing, bitplaneBits;
};

}  // namespace

SlmEncoder::SlmEncoder(VulkanContext& ctx, const cgh::SlmEncoding& encoding)
    : ctx_(ctx), encoding_(encoding) {
  requireFloat64(ctx, "the GPU SLM encoder",
                 "its phase (a double atan2) and carriers are the CPU's double arithmetic");
  encoding_.validate();
  samples_ = size_t(encoding_.width) * size_t(encoding_.height);
  const uint64_t range = ctx.info().maxStorageBufferRange;
  framePixels_ = size_t(encoding_.frameWidth()) * size_t(encoding_.frameHeight());
  const size_t words = (framePixels_ + 3) / 4 * (encoding_.packing.channels() == 1 ? 1 : 3);
  if (samples_ * 8 > range || words * 4 > range)
    throw Error(
        ErrorKind::Device,
        concat("SlmEncoder: a ", std::to_string(encoding_.width), "x",
               std::to_string(encoding_.height), " field needs ", std::to_string(samples_ * 8),
               " bytes in one storage buffer, the device allows ", std::to_string(range)));
  frame_ =
      Buffer(ctx, std::max<VkDeviceSize>(16, words * 4), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
  clearFrame();

  std::vector<uint32_t> lut(encoding_.lut.levels.begin(), encoding_.lut.levels.end());
  const bool plm = encoding_.packing.kind == cgh::PackingKind::Plm;
  if (plm) {
    // The shader reads the state's memory value straight from the LUT: phase LUT, then memory LUT.
    const cgh::PlmLayout& layout = encoding_.packing.plm;
    if (lut.empty())
      for (int k = 0; k < encoding_.indexCount(); ++k) lut.push_back(uint32_t(k));
    for (uint32_t& entry : lut) entry = layout.memoryLut[entry];
  }
  lut_ = uploadStorageBuffer(ctx, lut.data(), lut.size() * sizeof(uint32_t));
  correction_ = uploadStorageBuffer(ctx, encoding_.correction.cycles.data(),
                                    encoding_.correction.cycles.size() * sizeof(float));
  double atanTable[65];
  for (int k = 0; k <= 64; ++k) atanTable[k] = std::atan(double(k) / 64.0);
  atanTable_ = uploadStorageBuffer(ctx, atanTable, sizeof atanTable);

  // Only the features this encoding uses are compiled in (STYLE §7).
  const SpecConstants spec{encoding_.plainKinoform() ? VK_TRUE : VK_FALSE,
                           lut.empty() ? VK_FALSE : VK_TRUE,
                           encoding_.correction.empty() ? VK_FALSE : VK_TRUE,
                           encoding_.hasCarrier() ? VK_TRUE : VK_FALSE,
                           uint32_t(encoding_.packing.kind),
                           uint32_t(encoding_.packing.bitplaneBits)};
  static_assert(
      uint32_t(cgh::PackingKind::Gray8) == 0 && uint32_t(cgh::PackingKind::Rgb10) == 1 &&
      uint32_t(cgh::PackingKind::Rg16) == 2 && uint32_t(cgh::PackingKind::Bitplane) == 3 &&
      uint32_t(cgh::PackingKind::Plm) == 4);
  VkSpecializationMapEntry entries[6];
  for (uint32_t k = 0; k < 6; ++k) entries[k] = {k, uint32_t(k * 4), 4};
  VkSpecializationInfo specInfo{6, entries, sizeof spec, &spec};
  kernel_ = std::make_unique<ComputeKernel>(ctx, slm_encode_comp_spv, sizeof(slm_encode_comp_spv),
                                            kBindings, uint32_t(sizeof(SlmPush)), &specInfo);
}

SlmEncoder::~SlmEncoder() = default;

void SlmEncoder::clearFrame() { std::memset(frame_.mapped(), 0, size_t(frame_.size())); }

std::vector<uint8_t> SlmEncoder::frameCopy() const {
  const auto* bytes = static_cast<const uint8_t*>(frame_.mapped());
  return std::vector<uint8_t>(bytes, bytes + encoding_.frameBytes());
}

std::vector<uint8_t> SlmEncoder::encode(const std::vector<std::complex<float>>& field, int slot) {
  if (field.size() != samples_)
    throw Error(ErrorKind::Internal, concat("SlmEncoder: field has ", std::to_string(field.size()),
                                            " samples, expected ", std::to_string(encoding_.width),
                                            "x", std::to_string(encoding_.height)));
  if (!input_.handle())
    input_ = Buffer(ctx_, samples_ * sizeof(std::complex<float>),
                    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
  std::memcpy(input_.mapped(), field.data(), samples_ * sizeof(std::complex<float>));
  dispatch(input_.handle(), slot);
  return frameCopy();
}

std::vector<uint8_t> SlmEncoder::encode(const Buffer& field, int slot) {
  std::vector<uint8_t> frame;
  encode(field, slot, frame);
  return frame;
}

void SlmEncoder::encode(const Buffer& field, int slot, std::vector<uint8_t>& frame) {
  if (!field.handle() || field.size() < samples_ * sizeof(std::complex<float>))
    throw Error(ErrorKind::Internal,
                concat("SlmEncoder: field buffer has ", std::to_string(field.size()),
                       " bytes, expected ", std::to_string(samples_ * sizeof(std::complex<float>)),
                       " (", std::to_string(encoding_.width), "x", std::to_string(encoding_.height),
                       " complex64)"));
  dispatch(field.handle(), slot);
  const auto* bytes = static_cast<const uint8_t*>(frame_.mapped());
  frame.assign(bytes, bytes + encoding_.frameBytes());
}

void SlmEncoder::dispatch(VkBuffer field, int slot) {
  if (slot != cgh::kAllSlots && (slot < 0 || slot >= encoding_.packing.slots()))
    throw Error(ErrorKind::Internal, concat("SlmEncoder: slot ", std::to_string(slot), " of ",
                                            std::to_string(encoding_.packing.slots()), " (packing ",
                                            cgh::packingName(encoding_.packing), ")"));
  // Binding 0 is the field; 1..4 the frame, LUT, correction and atan table.
  kernel_->bind({{field, 0, samples_ * sizeof(std::complex<float>)},
                 {frame_.handle(), 0, VK_WHOLE_SIZE},
                 {lut_.handle(), 0, VK_WHOLE_SIZE},
                 {correction_.handle(), 0, VK_WHOLE_SIZE},
                 {atanTable_.handle(), 0, VK_WHOLE_SIZE}});
  const uint32_t maxGroupsX = std::max<uint32_t>(1, ctx_.info().maxComputeWorkGroupCount[0]);
  const uint32_t groups = uint32_t((framePixels_ + kPerGroup - 1) / kPerGroup);
  const uint32_t groupsX = std::min(groups, maxGroupsX);
  const uint32_t groupsY = (groups + groupsX - 1) / groupsX;
  SlmPush push{};
  push.blazeX = encoding_.blaze.cyclesPerPixelX;
  push.blazeY = encoding_.blaze.cyclesPerPixelY;
  push.lensA = encoding_.lensCoefficient();
  push.centreX = 0.5 * double(encoding_.width - 1);
  push.centreY = 0.5 * double(encoding_.height - 1);
  push.width = uint32_t(encoding_.width);
  push.samples = uint32_t(samples_);
  push.groupsX = groupsX;
  push.indexCount = uint32_t(encoding_.indexCount());
  push.slot = slot == cgh::kAllSlots ? 0xFFFFFFFFu : uint32_t(slot);
  if (encoding_.packing.kind == cgh::PackingKind::Plm) {
    const cgh::PlmLayout& layout = encoding_.packing.plm;
    push.plmShape = uint32_t(layout.rows) | uint32_t(layout.cols) << 4 |
                    uint32_t(layout.flipRows) << 8 | uint32_t(layout.flipCols) << 9;
    for (size_t k = 0; k < layout.electrodeBit.size(); ++k)
      push.plmBits |= uint32_t(layout.electrodeBit[k]) << (4 * k);
  }
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    // The host's writes (clearFrame, earlier reads) before the shader's read-modify-write.
    VkMemoryBarrier hostToShader{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    hostToShader.srcAccessMask = VK_ACCESS_HOST_WRITE_BIT;
    hostToShader.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_HOST_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0,
                         1, &hostToShader, 0, nullptr, 0, nullptr);
    kernel_->record(cmd, &push, groupsX, groupsY);
    recordBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                  VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
  });
}

}  // namespace holocast::gpu

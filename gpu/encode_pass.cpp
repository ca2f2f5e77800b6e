#include "holocast/gpu/encode_pass.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "kinoform_comp.h"  // generated: kinoform_comp_spv
#include "holocast/cgh/error.h"

namespace holocast::gpu {
namespace {

constexpr uint32_t kGroupSize = 64;    // local_size_x of kinoform.comp
constexpr uint32_t kPerGroup = 4 * kGroupSize;  // samples per workgroup (4 per invocation)

struct KinoformPush {
  uint32_t samples;
  uint32_t groupsX;  // workgroups along x: word = x + y·groupsX·64
};

}  // namespace

KinoformEncoder::KinoformEncoder(VulkanContext& ctx, int width, int height)
    : ctx_(ctx), width_(width), height_(height) {
  requireFloat64(ctx, "the GPU kinoform encoder",
                 "it quantizes the phase exactly against double-double boundaries");
  if (width < 1 || height < 1)
    throw Error(ErrorKind::Internal, "KinoformEncoder: size " + std::to_string(width) + "x" +
                                         std::to_string(height) + " is not at least 1x1");
  samples_ = size_t(width) * size_t(height);
  // A chunk's field (8 bytes a sample) within maxStorageBufferRange; 4096 samples keep chunk
  // offsets (32 KiB multiples) aligned for any minStorageBufferOffsetAlignment.
  const uint64_t range = std::max<uint64_t>(ctx.info().maxStorageBufferRange, 1u << 16);
  chunkSamples_ = std::max<size_t>(4096, size_t(range / 8) / 4096 * 4096);
  chunkSamples_ = std::min(chunkSamples_, (samples_ + 4095) / 4096 * 4096);

  const VkDeviceSize outBytes = std::max<VkDeviceSize>(16, (samples_ + 15) / 16 * 16);
  output_ = Buffer(ctx, outBytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
  // The list of words the fast pass leaves to the exact one: a count, then up to a chunk's words.
  pending_ = Buffer(ctx, 4 + (chunkSamples_ + 3) / 4 * 4,
                    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, false);
  for (uint32_t pass = 0; pass < 2; ++pass) {
    const VkSpecializationMapEntry entry{0, 0, sizeof(uint32_t)};
    const VkSpecializationInfo spec{1, &entry, sizeof(uint32_t), &pass};
    passes_[pass] = std::make_unique<ComputeKernel>(ctx, kinoform_comp_spv, sizeof(kinoform_comp_spv),
                                                    3, uint32_t(sizeof(KinoformPush)), &spec);
  }
}

KinoformEncoder::~KinoformEncoder() = default;

std::vector<uint8_t> KinoformEncoder::encode(const std::vector<std::complex<float>>& field) {
  if (field.size() != samples_)
    throw Error(ErrorKind::Internal, "KinoformEncoder: field has " + std::to_string(field.size()) +
                                         " samples, expected " + std::to_string(width_) + "x" +
                                         std::to_string(height_));
  if (!input_.handle())
    input_ = Buffer(ctx_, samples_ * sizeof(std::complex<float>), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                    true);
  std::memcpy(input_.mapped(), field.data(), samples_ * sizeof(std::complex<float>));
  dispatch(input_.handle());
  const auto* bytes = static_cast<const uint8_t*>(output_.mapped());
  return std::vector<uint8_t>(bytes, bytes + samples_);
}

std::vector<uint8_t> KinoformEncoder::encode(const Buffer& field) {
  std::vector<uint8_t> levels;
  encode(field, levels);
  return levels;
}

void KinoformEncoder::encode(const Buffer& field, std::vector<uint8_t>& levels) {
  if (!field.handle() || field.size() < samples_ * sizeof(std::complex<float>))
    throw Error(ErrorKind::Internal, "KinoformEncoder: field buffer has " +
                                         std::to_string(field.size()) + " bytes, expected " +
                                         std::to_string(samples_ * sizeof(std::complex<float>)) +
                                         " (" + std::to_string(width_) + "x" +
                                         std::to_string(height_) + " complex64)");
  dispatch(field.handle());
  const auto* bytes = static_cast<const uint8_t*>(output_.mapped());
  levels.assign(bytes, bytes + samples_);
}

void KinoformEncoder::dispatch(VkBuffer field) {
  const uint32_t maxGroupsX = std::max<uint32_t>(1, ctx_.info().maxComputeWorkGroupCount[0]);
  for (size_t first = 0; first < samples_; first += chunkSamples_) {
    const size_t count = std::min(chunkSamples_, samples_ - first);
    // The output binding covers whole uints; first is a multiple of 4096, so of 16 bytes too.
    for (auto& pass : passes_)
      pass->bind({{field, first * sizeof(std::complex<float>), count * sizeof(std::complex<float>)},
                  {output_.handle(), first,
                   std::min<VkDeviceSize>((count + 3) / 4 * 4, output_.size() - first)},
                  {pending_.handle(), 0, VK_WHOLE_SIZE}});
    const uint32_t groups = uint32_t((count + kPerGroup - 1) / kPerGroup);
    const uint32_t groupsX = std::min(groups, maxGroupsX);
    const uint32_t groupsY = (groups + groupsX - 1) / groupsX;
    KinoformPush push{uint32_t(count), groupsX};
    ctx_.submitAndWait([&](VkCommandBuffer cmd) {
      vkCmdFillBuffer(cmd, pending_.handle(), 0, 4, 0);  // no words pending
      recordBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                    VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                    VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
      passes_[0]->record(cmd, &push, groupsX, groupsY);
      recordBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                    VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                    VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
      // The exact pass loops over the pending words with a fixed grid (their count is on the
      // device); a few workgroups suffice, the fast pass leaves about 1 word in 500.
      passes_[1]->record(cmd, &push, std::min<uint32_t>(groups, 64));
      recordBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                    VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
    });
  }
}

}  // namespace holocast::gpu

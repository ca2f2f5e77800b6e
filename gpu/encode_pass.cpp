#include "gpu/encode_pass.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "kinoform_comp.h"  // generated: kinoform_comp_spv
#include "runtime/error.h"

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

  VkDevice dev = ctx.device();
  VkShaderModuleCreateInfo smci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  smci.codeSize = sizeof(kinoform_comp_spv);
  smci.pCode = kinoform_comp_spv;
  HC_VK_CHECK(vkCreateShaderModule(dev, &smci, nullptr, &module_));

  VkDescriptorSetLayoutBinding bindings[2]{};
  for (uint32_t b = 0; b < 2; ++b) {
    bindings[b].binding = b;
    bindings[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    bindings[b].descriptorCount = 1;
    bindings[b].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  }
  VkDescriptorSetLayoutCreateInfo dslci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  dslci.bindingCount = 2;
  dslci.pBindings = bindings;
  HC_VK_CHECK(vkCreateDescriptorSetLayout(dev, &dslci, nullptr, &setLayout_));
  VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(KinoformPush)};
  VkPipelineLayoutCreateInfo plci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  plci.setLayoutCount = 1;
  plci.pSetLayouts = &setLayout_;
  plci.pushConstantRangeCount = 1;
  plci.pPushConstantRanges = &push;
  HC_VK_CHECK(vkCreatePipelineLayout(dev, &plci, nullptr, &pipelineLayout_));

  VkComputePipelineCreateInfo cpci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  cpci.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  cpci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  cpci.stage.module = module_;
  cpci.stage.pName = "main";
  cpci.layout = pipelineLayout_;
  HC_VK_CHECK(vkCreateComputePipelines(dev, VK_NULL_HANDLE, 1, &cpci, nullptr, &pipeline_));

  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2};
  VkDescriptorPoolCreateInfo dpci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  dpci.maxSets = 1;
  dpci.poolSizeCount = 1;
  dpci.pPoolSizes = &size;
  HC_VK_CHECK(vkCreateDescriptorPool(dev, &dpci, nullptr, &pool_));
  VkDescriptorSetAllocateInfo dsai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  dsai.descriptorPool = pool_;
  dsai.descriptorSetCount = 1;
  dsai.pSetLayouts = &setLayout_;
  HC_VK_CHECK(vkAllocateDescriptorSets(dev, &dsai, &set_));
}

KinoformEncoder::~KinoformEncoder() {
  VkDevice dev = ctx_.device();
  vkDeviceWaitIdle(dev);
  if (pipeline_) vkDestroyPipeline(dev, pipeline_, nullptr);
  if (pool_) vkDestroyDescriptorPool(dev, pool_, nullptr);
  if (pipelineLayout_) vkDestroyPipelineLayout(dev, pipelineLayout_, nullptr);
  if (setLayout_) vkDestroyDescriptorSetLayout(dev, setLayout_, nullptr);
  if (module_) vkDestroyShaderModule(dev, module_, nullptr);
}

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
  if (!field.handle() || field.size() < samples_ * sizeof(std::complex<float>))
    throw Error(ErrorKind::Internal, "KinoformEncoder: field buffer has " +
                                         std::to_string(field.size()) + " bytes, expected " +
                                         std::to_string(samples_ * sizeof(std::complex<float>)) +
                                         " (" + std::to_string(width_) + "x" +
                                         std::to_string(height_) + " complex64)");
  dispatch(field.handle());
  const auto* bytes = static_cast<const uint8_t*>(output_.mapped());
  return std::vector<uint8_t>(bytes, bytes + samples_);
}

void KinoformEncoder::dispatch(VkBuffer field) {
  const uint32_t maxGroupsX = std::max<uint32_t>(1, ctx_.info().maxComputeWorkGroupCount[0]);
  for (size_t first = 0; first < samples_; first += chunkSamples_) {
    const size_t count = std::min(chunkSamples_, samples_ - first);
    VkDescriptorBufferInfo in{field, first * sizeof(std::complex<float>),
                              count * sizeof(std::complex<float>)};
    // The output binding covers whole uints; first is a multiple of 4096, so of 16 bytes too.
    VkDescriptorBufferInfo out{output_.handle(), first,
                               std::min<VkDeviceSize>((count + 3) / 4 * 4, output_.size() - first)};
    VkWriteDescriptorSet writes[2]{};
    for (uint32_t b = 0; b < 2; ++b) {
      writes[b].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
      writes[b].dstSet = set_;
      writes[b].dstBinding = b;
      writes[b].descriptorCount = 1;
      writes[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      writes[b].pBufferInfo = b == 0 ? &in : &out;
    }
    vkUpdateDescriptorSets(ctx_.device(), 2, writes, 0, nullptr);
    const uint32_t groups = uint32_t((count + kPerGroup - 1) / kPerGroup);
    const uint32_t groupsX = std::min(groups, maxGroupsX);
    const uint32_t groupsY = (groups + groupsX - 1) / groupsX;
    KinoformPush push{uint32_t(count), groupsX};
    ctx_.submitAndWait([&](VkCommandBuffer cmd) {
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelineLayout_, 0, 1, &set_, 0,
                              nullptr);
      vkCmdPushConstants(cmd, pipelineLayout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(push), &push);
      vkCmdDispatch(cmd, groupsX, groupsY, 1);
      VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
      barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
      barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
      vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0,
                           1, &barrier, 0, nullptr, 0, nullptr);
    });
  }
}

}  // namespace holocast::gpu

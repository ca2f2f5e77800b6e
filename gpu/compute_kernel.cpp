#include "holocast/gpu/compute_kernel.h"

#include <string>
#include <vector>

#include "holocast/cgh/error.h"

namespace holocast::gpu {

ComputeKernel::ComputeKernel(VulkanContext& ctx, const uint32_t* spirv, size_t spirvBytes,
                             uint32_t bindings, uint32_t pushBytes,
                             const VkSpecializationInfo* specialization)
    : ctx_(ctx), bindings_(bindings), pushBytes_(pushBytes) {
  VkDevice dev = ctx.device();
  try {
    VkShaderModuleCreateInfo smci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    smci.codeSize = spirvBytes;
    smci.pCode = spirv;
    HC_VK_CHECK(vkCreateShaderModule(dev, &smci, nullptr, &module_));

    std::vector<VkDescriptorSetLayoutBinding> layout(bindings);
    for (uint32_t b = 0; b < bindings; ++b)
      layout[b] = {b, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo dslci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    dslci.bindingCount = bindings;
    dslci.pBindings = layout.data();
    HC_VK_CHECK(vkCreateDescriptorSetLayout(dev, &dslci, nullptr, &setLayout_));
    VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes};
    VkPipelineLayoutCreateInfo plci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    plci.setLayoutCount = 1;
    plci.pSetLayouts = &setLayout_;
    plci.pushConstantRangeCount = pushBytes > 0 ? 1 : 0;
    plci.pPushConstantRanges = &push;
    HC_VK_CHECK(vkCreatePipelineLayout(dev, &plci, nullptr, &pipelineLayout_));

    VkComputePipelineCreateInfo cpci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    cpci.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    cpci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    cpci.stage.module = module_;
    cpci.stage.pName = "main";
    cpci.stage.pSpecializationInfo = specialization;
    cpci.layout = pipelineLayout_;
    HC_VK_CHECK(vkCreateComputePipelines(dev, VK_NULL_HANDLE, 1, &cpci, nullptr, &pipeline_));

    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, bindings};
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
  } catch (...) {
    release();
    throw;
  }
}

ComputeKernel::~ComputeKernel() { release(); }

void ComputeKernel::release() {
  VkDevice dev = ctx_.device();
  if (pipeline_) vkDestroyPipeline(dev, pipeline_, nullptr);
  if (pool_) vkDestroyDescriptorPool(dev, pool_, nullptr);
  if (pipelineLayout_) vkDestroyPipelineLayout(dev, pipelineLayout_, nullptr);
  if (setLayout_) vkDestroyDescriptorSetLayout(dev, setLayout_, nullptr);
  if (module_) vkDestroyShaderModule(dev, module_, nullptr);
  pipeline_ = VK_NULL_HANDLE;
  pool_ = VK_NULL_HANDLE;
  pipelineLayout_ = VK_NULL_HANDLE;
  setLayout_ = VK_NULL_HANDLE;
  module_ = VK_NULL_HANDLE;
}

void ComputeKernel::bind(std::initializer_list<VkDescriptorBufferInfo> buffers) {
  if (buffers.size() != bindings_)
    throw Error(ErrorKind::Internal, "ComputeKernel::bind: " + std::to_string(buffers.size()) +
                                         " buffers for " + std::to_string(bindings_) + " bindings");
  std::vector<VkWriteDescriptorSet> writes(bindings_);
  uint32_t b = 0;
  for (const VkDescriptorBufferInfo& info : buffers) {
    writes[b] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[b].dstSet = set_;
    writes[b].dstBinding = b;
    writes[b].descriptorCount = 1;
    writes[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    writes[b].pBufferInfo = &info;
    ++b;
  }
  vkUpdateDescriptorSets(ctx_.device(), bindings_, writes.data(), 0, nullptr);
}

void ComputeKernel::record(VkCommandBuffer cmd, const void* push, uint32_t groupsX,
                           uint32_t groupsY, uint32_t groupsZ) const {
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelineLayout_, 0, 1, &set_, 0,
                          nullptr);
  if (pushBytes_ > 0)
    vkCmdPushConstants(cmd, pipelineLayout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes_, push);
  vkCmdDispatch(cmd, groupsX, groupsY, groupsZ);
}

void recordBarrier(VkCommandBuffer cmd, VkPipelineStageFlags srcStage, VkAccessFlags srcAccess,
                   VkPipelineStageFlags dstStage, VkAccessFlags dstAccess) {
  VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  barrier.srcAccessMask = srcAccess;
  barrier.dstAccessMask = dstAccess;
  vkCmdPipelineBarrier(cmd, srcStage, dstStage, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}

}  // namespace holocast::gpu

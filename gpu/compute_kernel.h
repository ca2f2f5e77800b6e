// A compute pipeline over storage buffers: one SPIR-V shader, `bindings` storage buffers at
// bindings 0..n-1 of set 0, and push constants. The small passes (kinoform encoding, the
// hologram's resolve) share this instead of repeating the pipeline boilerplate.
//
// Use: bind() the buffers, then record() dispatches into a command buffer. bind() rewrites the
// one descriptor set: call it only when no submitted work that uses the set is still running
// (every holocast submission waits, so between submissions).
// Ownership: borrows the VulkanContext (must outlive the kernel). Not thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>

#include "holocast/gpu/vulkan_context.h"

namespace holocast::gpu {

class ComputeKernel {
 public:
  // `specialization` (may be null): the shader's specialization constants, read at construction.
  ComputeKernel(VulkanContext& ctx, const uint32_t* spirv, size_t spirvBytes, uint32_t bindings,
                uint32_t pushBytes, const VkSpecializationInfo* specialization = nullptr);
  ~ComputeKernel();
  ComputeKernel(const ComputeKernel&) = delete;
  ComputeKernel& operator=(const ComputeKernel&) = delete;

  // One range per binding, in binding order (their count must be the constructor's).
  void bind(std::initializer_list<VkDescriptorBufferInfo> buffers);
  // Binds the pipeline and the set, pushes `push` (pushBytes of it) and dispatches.
  void record(VkCommandBuffer cmd, const void* push, uint32_t groupsX, uint32_t groupsY = 1,
              uint32_t groupsZ = 1) const;

 private:
  void release();

  VulkanContext& ctx_;
  uint32_t bindings_ = 0, pushBytes_ = 0;
  VkShaderModule module_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
  VkPipelineLayout pipelineLayout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
};

// A memory barrier between two stages (e.g. compute writes -> compute or host reads).
void recordBarrier(VkCommandBuffer cmd, VkPipelineStageFlags srcStage, VkAccessFlags srcAccess,
                   VkPipelineStageFlags dstStage, VkAccessFlags dstAccess);

}  // namespace holocast::gpu

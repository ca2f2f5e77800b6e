// See gpu/device_field.h.
#include "holocast/gpu/device_field.h"

#include <string>

#include "holocast/cgh/error.h"

namespace holocast::gpu {

DeviceField::DeviceField(VulkanContext& ctx, int width, int height)
    : ctx_(&ctx), width_(width), height_(height) {
  if (width < 1 || height < 1)
    throw Error(ErrorKind::Internal, "DeviceField: size " + std::to_string(width) + "x" +
                                         std::to_string(height) + " is not at least 1x1");
  const VkDeviceSize samples = VkDeviceSize(width) * VkDeviceSize(height);
  // Each of the two is one allocation: refused before allocating where the device cannot make
  // it, naming the sizes (a driver may fail, or crash, on an allocation above its limits).
  const DeviceInfo& info = ctx.info();
  const VkDeviceSize sumBytes = samples * 16, meanBytes = samples * 8;
  const std::string size = "--size " + std::to_string(width) + "x" + std::to_string(height) + ": ";
  if (info.maxMemoryAllocationSize > 0 && sumBytes > info.maxMemoryAllocationSize)
    throw Error(ErrorKind::Usage, size + "the streamed field's running sum is one buffer of " +
                                      std::to_string(sumBytes) + " bytes (16 a sample); " + info.name +
                                      " allocates at most " + std::to_string(info.maxMemoryAllocationSize) +
                                      " bytes at once (maxMemoryAllocationSize)");
  if (info.largestDeviceLocalHeap > 0 && sumBytes + meanBytes > info.largestDeviceLocalHeap)
    throw Error(ErrorKind::Usage, size + "the streamed field needs " + std::to_string(sumBytes + meanBytes) +
                                      " bytes of device memory (24 a sample); the largest device-local heap of " +
                                      info.name + " has " + std::to_string(info.largestDeviceLocalHeap));
  const VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT |
                                   VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  sum_ = Buffer(ctx, samples * 16, usage, false);
  mean_ = Buffer(ctx, samples * 8, usage, false);
}

std::vector<std::complex<float>> DeviceField::download() const {
  const size_t samples = size_t(width_) * size_t(height_);
  Buffer staging(*ctx_, samples * 8, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
  ctx_->submitAndWait([&](VkCommandBuffer cmd) {
    VkBufferCopy region{0, 0, samples * 8};
    vkCmdCopyBuffer(cmd, mean_.handle(), staging.handle(), 1, &region);
    recordBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                  VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
  });
  const auto* values = static_cast<const std::complex<float>*>(staging.mapped());
  return std::vector<std::complex<float>>(values, values + samples);
}

}  // namespace holocast::gpu

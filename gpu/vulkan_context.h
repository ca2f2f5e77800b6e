// The Vulkan instance, the chosen physical device, one compute queue, and RAII buffers.
//
// Device choice: a discrete GPU first, then integrated, then virtual, then CPU
// (lavapipe); `selector` (--device NAME|INDEX) overrides: an index into listDevices(), or a
// case-insensitive substring of the device name. An empty selector takes HOLOCAST_DEVICE's
// value when that is set (scripts/gpu-check). shaderFloat64 is not required: the hologram pass
// has a float-float variant for devices without it (docs/precision.md, "Without FP64:
// float-float"); HOLOCAST_NO_FP64=1 makes a device that has it be treated as one that has not
// (the feature is then not even enabled, so a double in any shader is a validation error).
// Validation: with `validation` true (the tests set HOLOCAST_VALIDATION=1) the Khronos
// validation layer is enabled and every message of warning or error severity is recorded;
// tests assert that none was. A missing layer is then an error, not a silent skip.
// Thread safety: one context per thread of submission; objects are not internally locked.
#pragma once

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

namespace holocast::gpu {

// Throws holocast::Error(ErrorKind::Device) naming the call, the VkResult, file and line.
#define HC_VK_CHECK(call) ::holocast::gpu::checkVk((call), #call, __FILE__, __LINE__)
void checkVk(VkResult result, const char* call, const char* file, int line);
const char* vkResultName(VkResult result);

struct DeviceInfo {
  uint32_t index = 0;
  std::string name;
  std::string type;  // "discrete", "integrated", "virtual", "cpu", "other"
  std::string driver;
  uint32_t apiVersion = 0;
  uint64_t maxStorageBufferRange = 0;
  uint32_t maxComputeWorkGroupCount[3] = {0, 0, 0};
  uint32_t maxComputeWorkGroupInvocations = 0;
  uint32_t maxPushConstantsSize = 0;
  uint64_t deviceLocalBytes = 0;      // all device-local heaps together
  uint64_t largestDeviceLocalHeap = 0;  // the most one buffer's device-local memory may come from
  uint64_t maxMemoryAllocationSize = 0;  // Vulkan 1.1 maintenance3 (0: not reported)
  bool shaderFloat64 = false;  // what the device offers
  // What holocast uses: shaderFloat64 and not HOLOCAST_NO_FP64. False: the hologram pass runs
  // its float-float variant; the passes that need double (kinoform and SLM encoders, VkFFT
  // propagation) refuse or leave the work to the CPU.
  bool float64 = false;
  bool hasComputeQueue = false;
};

// HOLOCAST_NO_FP64 is set to something other than "" or "0": treat every device as lacking
// shaderFloat64 (read at each call, so a test may set it before creating a context).
bool float64Disabled();

class VulkanContext;
// Throws Error(Device), one line, when `ctx` may not use double (DeviceInfo::float64 false):
// "<what> needs shaderFloat64: <why>". For the passes without a float-float variant.
void requireFloat64(const VulkanContext& ctx, const std::string& what, const std::string& why);

// The Vulkan bootstrap the compute context and the display sink (device/display.cpp) share.
// An instance for `application` with `extensions`, and with validation the Khronos layer and
// VK_EXT_debug_utils; Error(Device) naming what is missing (no driver, no layer).
VkInstance createInstance(const char* application, std::vector<const char*> extensions,
                          bool validation);
// A messenger on `instance` that hands warning and error messages to `callback` with `user`;
// destroyMessenger undoes it (VK_NULL_HANDLE: nothing).
VkDebugUtilsMessengerEXT createMessenger(VkInstance instance,
                                         PFN_vkDebugUtilsMessengerCallbackEXT callback, void* user);
void destroyMessenger(VkInstance instance, VkDebugUtilsMessengerEXT messenger);
// The first memory type of `physical` among typeBits with the `required` properties, one that
// also has `preferred` first; Error(Device) when there is none.
uint32_t findMemoryType(VkPhysicalDevice physical, uint32_t typeBits, VkMemoryPropertyFlags required,
                        VkMemoryPropertyFlags preferred = 0);

// Lists the Vulkan devices (creates a short-lived instance). Throws if there is no loader/ICD.
std::vector<DeviceInfo> listDevices();

class VulkanContext {
 public:
  VulkanContext(const std::string& selector, bool validation);
  ~VulkanContext();
  VulkanContext(const VulkanContext&) = delete;
  VulkanContext& operator=(const VulkanContext&) = delete;

  VkDevice device() const { return device_; }
  VkPhysicalDevice physicalDevice() const { return physical_; }
  VkQueue queue() const { return queue_; }
  uint32_t queueFamily() const { return queueFamily_; }
  const DeviceInfo& info() const { return info_; }
  VkCommandPool commandPool() const { return commandPool_; }
  uint32_t findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags required,
                          VkMemoryPropertyFlags preferred = 0) const;

  // Validation messages of warning or error severity recorded so far.
  std::vector<std::string> validationMessages() const;
  bool validationEnabled() const { return validation_; }

  // Runs `record` in a one-time command buffer, submits it and waits.
  template <class F>
  void submitAndWait(F&& record) {
    VkCommandBuffer cmd = beginOneTime();
    record(cmd);
    endOneTimeAndWait(cmd);
  }

 private:
  void destroy();
  VkCommandBuffer beginOneTime();
  void endOneTimeAndWait(VkCommandBuffer cmd);
  static VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                  VkDebugUtilsMessageTypeFlagsEXT types,
                                                  const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                  void* user);

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queueFamily_ = 0;
  VkCommandPool commandPool_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  DeviceInfo info_;
  bool validation_ = false;
  mutable std::mutex messagesMutex_;
  std::vector<std::string> messages_;
};

// A buffer with its own memory. Move-only.
class Buffer {
 public:
  Buffer() = default;
  // hostVisible: mappable (HOST_VISIBLE|HOST_COHERENT, cached when available); else device-local.
  Buffer(const VulkanContext& ctx, VkDeviceSize size, VkBufferUsageFlags usage, bool hostVisible);
  ~Buffer();
  Buffer(Buffer&& o) noexcept { *this = std::move(o); }
  Buffer& operator=(Buffer&& o) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  VkBuffer handle() const { return buffer_; }
  VkDeviceSize size() const { return size_; }
  void* mapped() const { return mapped_; }  // null unless hostVisible

 private:
  void release();
  VkDevice device_ = VK_NULL_HANDLE;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkDeviceSize size_ = 0;
  void* mapped_ = nullptr;
};

// A device-local storage buffer filled with `bytes` through a staging copy. A zero-size input
// gets a 16-byte buffer (Vulkan forbids empty buffers; shaders never read it then).
Buffer uploadStorageBuffer(VulkanContext& ctx, const void* bytes, size_t size);

// Error(Device) when one storage buffer of `bytes`, bound whole, is beyond what `device` binds
// (maxStorageBufferRange) or allocates at once (maxMemoryAllocationSize): "<what> need(s) one
// storage buffer of N bytes; <device> binds at most M bytes (maxStorageBufferRange)...", before
// anything is allocated (a driver may fail, or read out of range, past its limits).
void requireStorageBuffer(const DeviceInfo& device, uint64_t bytes, const std::string& what);

}  // namespace holocast::gpu

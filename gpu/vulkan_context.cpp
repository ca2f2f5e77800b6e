#include "holocast/gpu/vulkan_context.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>

#include "holocast/cgh/error.h"

namespace holocast::gpu {

const char* vkResultName(VkResult r) {
  switch (r) {
#define HC_CASE(x) \
  case x:          \
    return #x;
    HC_CASE(VK_SUCCESS)
    HC_CASE(VK_NOT_READY)
    HC_CASE(VK_TIMEOUT)
    HC_CASE(VK_INCOMPLETE)
    HC_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    HC_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    HC_CASE(VK_ERROR_INITIALIZATION_FAILED)
    HC_CASE(VK_ERROR_DEVICE_LOST)
    HC_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    HC_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    HC_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    HC_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    HC_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    HC_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    HC_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
#undef HC_CASE
    default:
      return "VkResult(unknown)";
  }
}

void checkVk(VkResult result, const char* call, const char* file, int line) {
  if (result == VK_SUCCESS) return;
  std::string call_s(call);
  call_s = call_s.substr(0, call_s.find('('));
  std::ostringstream m;
  m << "Vulkan: " << call_s << " failed with " << vkResultName(result) << " (" << file << ":"
    << line << ")";
  throw Error(ErrorKind::Device, m.str());
}

namespace {

const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

std::string typeName(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return "discrete";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return "integrated";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return "virtual";
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return "cpu";
    default:
      return "other";
  }
}

int typeRank(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return 3;
    default:
      return 4;
  }
}

bool layerAvailable(const char* name) {
  uint32_t count = 0;
  vkEnumerateInstanceLayerProperties(&count, nullptr);
  std::vector<VkLayerProperties> layers(count);
  vkEnumerateInstanceLayerProperties(&count, layers.data());
  for (auto& l : layers)
    if (std::strcmp(l.layerName, name) == 0) return true;
  return false;
}

DeviceInfo describe(VkPhysicalDevice pd, uint32_t index) {
  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(pd, &props);
  VkPhysicalDeviceFeatures features;
  vkGetPhysicalDeviceFeatures(pd, &features);
  VkPhysicalDeviceMemoryProperties mem;
  vkGetPhysicalDeviceMemoryProperties(pd, &mem);
  DeviceInfo info;
  info.index = index;
  info.name = props.deviceName;
  info.type = typeName(props.deviceType);
  info.apiVersion = props.apiVersion;
  std::ostringstream driver;
  driver << VK_VERSION_MAJOR(props.driverVersion) << "." << VK_VERSION_MINOR(props.driverVersion)
         << "." << VK_VERSION_PATCH(props.driverVersion);
  info.driver = driver.str();
  info.maxStorageBufferRange = props.limits.maxStorageBufferRange;
  for (int k = 0; k < 3; ++k) info.maxComputeWorkGroupCount[k] = props.limits.maxComputeWorkGroupCount[k];
  info.maxComputeWorkGroupInvocations = props.limits.maxComputeWorkGroupInvocations;
  info.maxPushConstantsSize = props.limits.maxPushConstantsSize;
  for (uint32_t h = 0; h < mem.memoryHeapCount; ++h)
    if (mem.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) {
      info.deviceLocalBytes += mem.memoryHeaps[h].size;
      info.largestDeviceLocalHeap = std::max<uint64_t>(info.largestDeviceLocalHeap, mem.memoryHeaps[h].size);
    }
  if (props.apiVersion >= VK_API_VERSION_1_1) {
    VkPhysicalDeviceMaintenance3Properties maintenance3{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
    VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    props2.pNext = &maintenance3;
    vkGetPhysicalDeviceProperties2(pd, &props2);
    info.maxMemoryAllocationSize = maintenance3.maxMemoryAllocationSize;
  }
  info.shaderFloat64 = features.shaderFloat64 == VK_TRUE;
  info.float64 = info.shaderFloat64 && !float64Disabled();
  uint32_t qcount = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &qcount, nullptr);
  std::vector<VkQueueFamilyProperties> families(qcount);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &qcount, families.data());
  for (auto& f : families)
    if (f.queueFlags & VK_QUEUE_COMPUTE_BIT) info.hasComputeQueue = true;
  return info;
}

std::vector<VkPhysicalDevice> physicalDevices(VkInstance instance) {
  uint32_t count = 0;
  HC_VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, nullptr));
  std::vector<VkPhysicalDevice> devices(count);
  HC_VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, devices.data()));
  return devices;
}

std::string lower(std::string s) {
  for (auto& c : s) c = char(std::tolower((unsigned char)c));
  return s;
}

}  // namespace

VkInstance createInstance(const char* application, std::vector<const char*> extensions,
                          bool validation) {
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = application;
  app.applicationVersion = VK_MAKE_VERSION(0, 1, 0);
  app.pEngineName = "holocast";
  app.apiVersion = VK_API_VERSION_1_2;
  std::vector<const char*> layers;
  if (validation) {
    if (!layerAvailable(kValidationLayer))
      throw Error(ErrorKind::Device,
                  "validation requested (HOLOCAST_VALIDATION) but VK_LAYER_KHRONOS_validation is "
                  "not installed (Debian: vulkan-validationlayers)");
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ci.pApplicationInfo = &app;
  ci.enabledLayerCount = uint32_t(layers.size());
  ci.ppEnabledLayerNames = layers.data();
  ci.enabledExtensionCount = uint32_t(extensions.size());
  ci.ppEnabledExtensionNames = extensions.data();
  VkInstance instance = VK_NULL_HANDLE;
  VkResult r = vkCreateInstance(&ci, nullptr, &instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER || r == VK_ERROR_INITIALIZATION_FAILED)
    throw Error(ErrorKind::Device,
                std::string("Vulkan: no usable driver (vkCreateInstance: ") + vkResultName(r) +
                    "); install mesa-vulkan-drivers for the CPU device (lavapipe)");
  if (r == VK_ERROR_EXTENSION_NOT_PRESENT)
    throw Error(ErrorKind::Device, "Vulkan: the driver lacks an instance extension " + std::string(application) +
                                       " needs (vkCreateInstance: VK_ERROR_EXTENSION_NOT_PRESENT)");
  HC_VK_CHECK(r);
  return instance;
}

VkDebugUtilsMessengerEXT createMessenger(VkInstance instance,
                                         PFN_vkDebugUtilsMessengerCallbackEXT callback, void* user) {
  VkDebugUtilsMessengerCreateInfoEXT mci{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  mci.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                        VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  mci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  mci.pfnUserCallback = callback;
  mci.pUserData = user;
  auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
      vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
  if (!create) throw Error(ErrorKind::Device, "Vulkan: vkCreateDebugUtilsMessengerEXT missing");
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  HC_VK_CHECK(create(instance, &mci, nullptr, &messenger));
  return messenger;
}

void destroyMessenger(VkInstance instance, VkDebugUtilsMessengerEXT messenger) {
  if (!instance || !messenger) return;
  auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
      vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
  if (destroy) destroy(instance, messenger, nullptr);
}

uint32_t findMemoryType(VkPhysicalDevice physical, uint32_t typeBits, VkMemoryPropertyFlags required,
                        VkMemoryPropertyFlags preferred) {
  VkPhysicalDeviceMemoryProperties memory;
  vkGetPhysicalDeviceMemoryProperties(physical, &memory);
  for (int pass = 0; pass < 2; ++pass) {
    const VkMemoryPropertyFlags want = pass == 0 ? (required | preferred) : required;
    for (uint32_t i = 0; i < memory.memoryTypeCount; ++i)
      if ((typeBits & (1u << i)) && (memory.memoryTypes[i].propertyFlags & want) == want) return i;
  }
  throw Error(ErrorKind::Device, "Vulkan: no memory type with the required properties");
}


void requireFloat64(const VulkanContext& ctx, const std::string& what, const std::string& why) {
  if (ctx.info().float64) return;
  throw Error(ErrorKind::Device, what + " needs shaderFloat64, which device '" + ctx.info().name +
                                     (ctx.info().shaderFloat64 ? "' is used without (HOLOCAST_NO_FP64)"
                                                               : "' lacks") +
                                     ": " + why);
}

bool float64Disabled() {
  const char* v = std::getenv("HOLOCAST_NO_FP64");
  return v && *v && std::strcmp(v, "0") != 0;
}

std::vector<DeviceInfo> listDevices() {
  VkInstance instance = createInstance("holocast", {}, false);
  std::vector<DeviceInfo> out;
  try {
    auto devices = physicalDevices(instance);
    for (uint32_t i = 0; i < devices.size(); ++i) out.push_back(describe(devices[i], i));
  } catch (...) {
    vkDestroyInstance(instance, nullptr);
    throw;
  }
  vkDestroyInstance(instance, nullptr);
  return out;
}

VKAPI_ATTR VkBool32 VKAPI_CALL VulkanContext::onMessage(
    VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT,
    const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* self = static_cast<VulkanContext*>(user);
  if (severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
    std::string text = data && data->pMessage ? data->pMessage : "(no text)";
    std::cerr << "holocast: vulkan validation: " << text << "\n";
    std::lock_guard<std::mutex> lock(self->messagesMutex_);
    self->messages_.push_back(std::move(text));
  }
  return VK_FALSE;
}

VulkanContext::VulkanContext(const std::string& selectorArgument, bool validation)
    : validation_(validation) {
  // HOLOCAST_DEVICE (a name substring or an index, as --device) stands in for an empty
  // selector: scripts/gpu-check points the tests and every command at one device with it.
  const char* fromEnvironment = std::getenv("HOLOCAST_DEVICE");
  const std::string selector = !selectorArgument.empty() ? selectorArgument
                               : fromEnvironment        ? std::string(fromEnvironment)
                                                        : std::string();
  instance_ = createInstance("holocast", {}, validation);
  try {
    if (validation) messenger_ = createMessenger(instance_, &VulkanContext::onMessage, this);

    auto devices = physicalDevices(instance_);
    if (devices.empty())
      throw Error(ErrorKind::Device,
                  "Vulkan: no device found (install mesa-vulkan-drivers for lavapipe, or check "
                  "VK_DRIVER_FILES)");
    std::vector<DeviceInfo> infos;
    for (uint32_t i = 0; i < devices.size(); ++i) infos.push_back(describe(devices[i], i));

    int chosen = -1;
    if (!selector.empty()) {
      bool numeric = std::all_of(selector.begin(), selector.end(),
                                 [](char c) { return std::isdigit((unsigned char)c); });
      if (numeric && selector.size() < 6) {
        int idx = std::stoi(selector);
        if (idx >= int(devices.size()))
          throwUsage("--device: index " + selector + " out of range (" +
                     std::to_string(devices.size()) + " devices; see holocast info)");
        chosen = idx;
      } else {
        for (auto& d : infos)
          if (lower(d.name).find(lower(selector)) != std::string::npos) {
            chosen = int(d.index);
            break;
          }
        if (chosen < 0) throwUsage("--device: no Vulkan device matches '" + selector + "' (see holocast info)");
      }
      if (!infos[chosen].hasComputeQueue)
        throw Error(ErrorKind::Device, "device '" + infos[chosen].name + "' has no compute queue");
    } else {
      // By type; within a type, a device with shaderFloat64 first (its pass is faster).
      int bestRank = 99;
      for (auto& d : infos) {
        if (!d.hasComputeQueue) continue;
        VkPhysicalDeviceProperties p;
        vkGetPhysicalDeviceProperties(devices[d.index], &p);
        int rank = 2 * typeRank(p.deviceType) + (d.float64 ? 0 : 1);
        if (rank < bestRank) {
          bestRank = rank;
          chosen = int(d.index);
        }
      }
      if (chosen < 0)
        throw Error(ErrorKind::Device,
                    "Vulkan: no device with a compute queue (see holocast info)");
    }
    physical_ = devices[chosen];
    info_ = infos[chosen];

    uint32_t qcount = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &qcount, nullptr);
    std::vector<VkQueueFamilyProperties> families(qcount);
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &qcount, families.data());
    // Prefer a compute-only family (async compute on discrete GPUs), else any with compute.
    int family = -1;
    for (uint32_t f = 0; f < qcount; ++f)
      if ((families[f].queueFlags & VK_QUEUE_COMPUTE_BIT) &&
          !(families[f].queueFlags & VK_QUEUE_GRAPHICS_BIT)) {
        family = int(f);
        break;
      }
    if (family < 0)
      for (uint32_t f = 0; f < qcount; ++f)
        if (families[f].queueFlags & VK_QUEUE_COMPUTE_BIT) {
          family = int(f);
          break;
        }
    queueFamily_ = uint32_t(family);

    float priority = 1.0f;
    VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qci.queueFamilyIndex = queueFamily_;
    qci.queueCount = 1;
    qci.pQueuePriorities = &priority;
    VkPhysicalDeviceFeatures features{};
    features.shaderFloat64 = info_.float64 ? VK_TRUE : VK_FALSE;
    VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &qci;
    dci.pEnabledFeatures = &features;
    HC_VK_CHECK(vkCreateDevice(physical_, &dci, nullptr, &device_));
    vkGetDeviceQueue(device_, queueFamily_, 0, &queue_);

    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pci.queueFamilyIndex = queueFamily_;
    HC_VK_CHECK(vkCreateCommandPool(device_, &pci, nullptr, &commandPool_));
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    HC_VK_CHECK(vkCreateFence(device_, &fci, nullptr, &fence_));
  } catch (...) {
    destroy();
    throw;
  }
}

VulkanContext::~VulkanContext() { destroy(); }

void VulkanContext::destroy() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    if (fence_) vkDestroyFence(device_, fence_, nullptr);
    if (commandPool_) vkDestroyCommandPool(device_, commandPool_, nullptr);
    vkDestroyDevice(device_, nullptr);
    device_ = VK_NULL_HANDLE;
  }
  destroyMessenger(instance_, messenger_);
  messenger_ = VK_NULL_HANDLE;
  if (instance_) {
    vkDestroyInstance(instance_, nullptr);
    instance_ = VK_NULL_HANDLE;
  }
}

uint32_t VulkanContext::findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags required,
                                       VkMemoryPropertyFlags preferred) const {
  return gpu::findMemoryType(physical_, typeBits, required, preferred);
}

std::vector<std::string> VulkanContext::validationMessages() const {
  std::lock_guard<std::mutex> lock(messagesMutex_);
  return messages_;
}

VkCommandBuffer VulkanContext::beginOneTime() {
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = commandPool_;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  VkCommandBuffer cmd;
  HC_VK_CHECK(vkAllocateCommandBuffers(device_, &ai, &cmd));
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  HC_VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
  return cmd;
}

void VulkanContext::endOneTimeAndWait(VkCommandBuffer cmd) {
  struct Free {
    VkDevice d;
    VkCommandPool p;
    VkCommandBuffer c;
    ~Free() { vkFreeCommandBuffers(d, p, 1, &c); }
  } guard{device_, commandPool_, cmd};
  HC_VK_CHECK(vkEndCommandBuffer(cmd));
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  HC_VK_CHECK(vkResetFences(device_, 1, &fence_));
  HC_VK_CHECK(vkQueueSubmit(queue_, 1, &si, fence_));
  HC_VK_CHECK(vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX));
}

Buffer::Buffer(const VulkanContext& ctx, VkDeviceSize size, VkBufferUsageFlags usage,
               bool hostVisible)
    : device_(ctx.device()), size_(size) {
  VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bci.size = size;
  bci.usage = usage;
  bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  HC_VK_CHECK(vkCreateBuffer(device_, &bci, nullptr, &buffer_));
  try {
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device_, buffer_, &req);
    VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    mai.allocationSize = req.size;
    mai.memoryTypeIndex =
        hostVisible ? ctx.findMemoryType(req.memoryTypeBits,
                                         VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                             VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                                         VK_MEMORY_PROPERTY_HOST_CACHED_BIT)
                    : ctx.findMemoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    HC_VK_CHECK(vkAllocateMemory(device_, &mai, nullptr, &memory_));
    HC_VK_CHECK(vkBindBufferMemory(device_, buffer_, memory_, 0));
    if (hostVisible) HC_VK_CHECK(vkMapMemory(device_, memory_, 0, VK_WHOLE_SIZE, 0, &mapped_));
  } catch (...) {
    release();
    throw;
  }
}

Buffer::~Buffer() { release(); }

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    release();
    device_ = o.device_;
    buffer_ = o.buffer_;
    memory_ = o.memory_;
    size_ = o.size_;
    mapped_ = o.mapped_;
    o.device_ = VK_NULL_HANDLE;
    o.buffer_ = VK_NULL_HANDLE;
    o.memory_ = VK_NULL_HANDLE;
    o.mapped_ = nullptr;
    o.size_ = 0;
  }
  return *this;
}

void Buffer::release() {
  if (!device_) return;
  if (mapped_) vkUnmapMemory(device_, memory_);
  if (buffer_) vkDestroyBuffer(device_, buffer_, nullptr);
  if (memory_) vkFreeMemory(device_, memory_, nullptr);
  device_ = VK_NULL_HANDLE;
  buffer_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
  mapped_ = nullptr;
}

void requireStorageBuffer(const DeviceInfo& device, uint64_t bytes, const std::string& what) {
  const bool range = bytes > device.maxStorageBufferRange;
  const bool allocation = device.maxMemoryAllocationSize > 0 && bytes > device.maxMemoryAllocationSize;
  if (!range && !allocation) return;
  throw Error(ErrorKind::Device,
              what + " need one storage buffer of " + std::to_string(bytes) + " bytes; " + device.name +
                  (range ? " binds at most " + std::to_string(device.maxStorageBufferRange) +
                               " bytes (maxStorageBufferRange)"
                         : " allocates at most " + std::to_string(device.maxMemoryAllocationSize) +
                               " bytes at once (maxMemoryAllocationSize)") +
                  "; the CPU fast path (--backend fast-cpu) has no such limit");
}

Buffer uploadStorageBuffer(VulkanContext& ctx, const void* bytes, size_t size) {
  const VkDeviceSize padded = std::max<VkDeviceSize>(16, (size + 15) & ~VkDeviceSize(15));
  Buffer device(ctx, padded, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                false);
  Buffer staging(ctx, padded, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
  std::memset(staging.mapped(), 0, padded);
  if (size) std::memcpy(staging.mapped(), bytes, size);
  ctx.submitAndWait([&](VkCommandBuffer cmd) {
    VkBufferCopy region{0, 0, padded};
    vkCmdCopyBuffer(cmd, staging.handle(), device.handle(), 1, &region);
    // The copy before the reads of any later submission's shaders.
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                         0, 1, &barrier, 0, nullptr, 0, nullptr);
  });
  return device;
}

}  // namespace holocast::gpu

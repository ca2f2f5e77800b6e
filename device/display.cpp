#include "holocast/device/display.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include <vulkan/vulkan.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "holocast/cgh/error.h"
#include "holocast/gpu/vulkan_context.h"

namespace holocast::device {
namespace {

constexpr uint64_t kTimeoutNs = 2'000'000'000ull;  // a display that does not answer in 2 s is gone

std::mutex gGlfwMutex;
int gGlfwUsers = 0;
std::string gGlfwError;
std::atomic<GLFWmonitor*> gWatchedMonitor{nullptr};
std::atomic<bool> gMonitorGone{false};

void onGlfwError(int, const char* description) { gGlfwError = description ? description : "unknown"; }

void onMonitor(GLFWmonitor* monitor, int event) {
  if (event == GLFW_DISCONNECTED && monitor == gWatchedMonitor.load()) gMonitorGone = true;
}

// GLFW is initialised while anything in the process uses it (listMonitors, an open sink).
void acquireGlfw() {
  std::lock_guard<std::mutex> lock(gGlfwMutex);
  if (gGlfwUsers == 0) {
    glfwSetErrorCallback(onGlfwError);
    gGlfwError.clear();
    if (glfwInit() != GLFW_TRUE) {
      const char* display = std::getenv("DISPLAY");
      throw Error(ErrorKind::Device, "display: no window system to open a window on (" +
                                         (gGlfwError.empty() ? std::string("glfwInit failed") : gGlfwError) +
                                         "; DISPLAY is " +
                                         (display ? "'" + std::string(display) + "'" : std::string("unset")) + ")");
    }
    glfwSetMonitorCallback(onMonitor);
  }
  ++gGlfwUsers;
}

void releaseGlfw() {
  std::lock_guard<std::mutex> lock(gGlfwMutex);
  if (gGlfwUsers > 0 && --gGlfwUsers == 0) glfwTerminate();
}

std::vector<MonitorInfo> monitorsNow(std::vector<GLFWmonitor*>* handles) {
  int count = 0;
  GLFWmonitor** list = glfwGetMonitors(&count);
  GLFWmonitor* primary = glfwGetPrimaryMonitor();
  std::vector<MonitorInfo> out;
  for (int k = 0; k < count; ++k) {
    MonitorInfo m;
    m.index = k;
    const char* name = glfwGetMonitorName(list[k]);
    m.name = name ? name : "";
    glfwGetMonitorPos(list[k], &m.x, &m.y);
    if (const GLFWvidmode* mode = glfwGetVideoMode(list[k])) {
      m.width = mode->width;
      m.height = mode->height;
      m.refreshHz = mode->refreshRate;
    }
    glfwGetMonitorPhysicalSize(list[k], &m.widthMm, &m.heightMm);
    m.primary = list[k] == primary;
    out.push_back(m);
    if (handles) handles->push_back(list[k]);
  }
  return out;
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string describeMonitors(const std::vector<MonitorInfo>& monitors) {
  std::string s;
  for (const MonitorInfo& m : monitors) {
    char line[160];
    std::snprintf(line, sizeof line, "%s#%d %s %dx%d@%d,%d%s", s.empty() ? "" : ", ", m.index,
                  m.name.c_str(), m.width, m.height, m.x, m.y, m.primary ? " (primary)" : "");
    s += line;
  }
  return s.empty() ? "none" : s;
}

bool allDigits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

const char* vkName(VkResult r) {
  switch (r) {
    case VK_TIMEOUT: return "VK_TIMEOUT";
    case VK_ERROR_OUT_OF_DATE_KHR: return "VK_ERROR_OUT_OF_DATE_KHR";
    case VK_ERROR_SURFACE_LOST_KHR: return "VK_ERROR_SURFACE_LOST_KHR";
    case VK_ERROR_DEVICE_LOST: return "VK_ERROR_DEVICE_LOST";
    case VK_ERROR_OUT_OF_HOST_MEMORY: return "VK_ERROR_OUT_OF_HOST_MEMORY";
    case VK_ERROR_OUT_OF_DEVICE_MEMORY: return "VK_ERROR_OUT_OF_DEVICE_MEMORY";
    case VK_ERROR_INITIALIZATION_FAILED: return "VK_ERROR_INITIALIZATION_FAILED";
    case VK_ERROR_EXTENSION_NOT_PRESENT: return "VK_ERROR_EXTENSION_NOT_PRESENT";
    case VK_ERROR_LAYER_NOT_PRESENT: return "VK_ERROR_LAYER_NOT_PRESENT";
    default: return "VkResult";
  }
}

void check(VkResult r, const char* what) {
  if (r != VK_SUCCESS)
    throw Error(ErrorKind::Device, std::string("display: ") + what + " failed (" + vkName(r) + " " +
                                       std::to_string(int(r)) + ")");
}

// An enumeration into an array: VK_INCOMPLETE (the list grew between the two calls) still filled
// what was asked for.
void checkList(VkResult r, const char* what) {
  if (r != VK_INCOMPLETE) check(r, what);
}

}  // namespace

GlfwSession::GlfwSession() { acquireGlfw(); }
GlfwSession::~GlfwSession() { releaseGlfw(); }

std::vector<MonitorInfo> listMonitors() {
  acquireGlfw();
  std::vector<MonitorInfo> monitors = monitorsNow(nullptr);
  releaseGlfw();
  return monitors;
}

const MonitorInfo& chooseMonitor(const std::vector<MonitorInfo>& monitors, const std::string& spec,
                                 bool allowPrimary) {
  if (monitors.empty()) throwUsage("--sink display: the window system reports no monitor");
  std::vector<const MonitorInfo*> hits;
  std::string how;
  if (spec.empty()) {
    for (const MonitorInfo& m : monitors)
      if (!m.primary || monitors.size() == 1) hits.push_back(&m);
    how = "the monitor that is not the primary";
  } else if (allDigits(spec) || (spec[0] == '#' && allDigits(spec.substr(1)))) {
    const int index = std::atoi(spec.c_str() + (spec[0] == '#' ? 1 : 0));
    for (const MonitorInfo& m : monitors)
      if (m.index == index) hits.push_back(&m);
    how = "index " + std::to_string(index);
  } else if (spec[0] == '@') {
    int x = 0, y = 0;
    char extra = 0;
    if (std::sscanf(spec.c_str() + 1, "%d,%d%c", &x, &y, &extra) != 2)
      throwUsage("--sink display:" + spec + ": a position is @X,Y in pixels");
    for (const MonitorInfo& m : monitors)
      if (m.x == x && m.y == y) hits.push_back(&m);
    how = "position " + spec;
  } else {
    int w = 0, h = 0;
    char extra = 0;
    if (std::sscanf(spec.c_str(), "%dx%d%c", &w, &h, &extra) == 2) {
      for (const MonitorInfo& m : monitors)
        if (m.width == w && m.height == h) hits.push_back(&m);
      how = "resolution " + spec;
    } else {
      for (const MonitorInfo& m : monitors)
        if (lower(m.name) == lower(spec)) hits.push_back(&m);
      if (hits.empty())
        for (const MonitorInfo& m : monitors)
          if (lower(m.name).find(lower(spec)) != std::string::npos) hits.push_back(&m);
      how = "name '" + spec + "'";
    }
  }
  if (hits.empty())
    throwUsage("--sink display:" + spec + ": no monitor matches " + how + " (monitors: " +
               describeMonitors(monitors) + ")");
  if (hits.size() > 1)
    throwUsage("--sink display:" + spec + ": " + std::to_string(hits.size()) + " monitors match " + how +
               " (monitors: " + describeMonitors(monitors) + "); name one");
  const MonitorInfo& m = *hits.front();
  if (m.primary && !allowPrimary)
    throwUsage("--sink display:" + spec + ": monitor #" + std::to_string(m.index) + " " + m.name +
               " is the primary one (the desktop); add --allow-primary to cover it");
  return m;
}

struct DisplaySink::Impl {
  MonitorInfo monitor;
  GLFWmonitor* monitorHandle = nullptr;
  GLFWwindow* window = nullptr;
  bool glfw = false;
  int width = 0, height = 0;
  std::atomic<bool> windowClosed{false};
  std::atomic<uint64_t> dropped{0};
  uint64_t presented = 0;

  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  uint32_t family = 0;
  VkSwapchainKHR swapchain = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  std::vector<VkImage> images;
  std::vector<VkSemaphore> rendered;  // one per swapchain image
  VkSemaphore acquired = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  VkCommandPool pool = VK_NULL_HANDLE;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkBuffer staging = VK_NULL_HANDLE;
  VkDeviceMemory stagingMemory = VK_NULL_HANDLE;
  uint8_t* mapped = nullptr;

  std::mutex messagesMutex;
  std::vector<std::string> messages;

  static VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                                  VkDebugUtilsMessageTypeFlagsEXT,
                                                  const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                  void* user) {
    auto* self = static_cast<Impl*>(user);
    std::lock_guard<std::mutex> lock(self->messagesMutex);
    self->messages.push_back(data && data->pMessage ? data->pMessage : "(no message)");
    return VK_FALSE;
  }

  void createVulkan(bool validation);
  void createSwapchain();
  void destroySwapchain();
  void destroy();
  [[noreturn]] void gone(const std::string& why) const;
};

void DisplaySink::Impl::gone(const std::string& why) const {
  throw SinkGone("display: " + why + " (monitor #" + std::to_string(monitor.index) + " " +
                 monitor.name + ")");
}

void DisplaySink::Impl::createVulkan(bool validation) {
  if (glfwVulkanSupported() != GLFW_TRUE)
    throw Error(ErrorKind::Device, "display: no Vulkan loader or ICD that can present to this window system");
  uint32_t count = 0;
  const char** required = glfwGetRequiredInstanceExtensions(&count);
  if (!required)
    throw Error(ErrorKind::Device, "display: Vulkan cannot present to this window system (no surface extension)");
  // The instance and its validation messenger as the compute context makes them (gpu/), with
  // the window system's surface extensions.
  instance = gpu::createInstance("holocast display", std::vector<const char*>(required, required + count),
                                 validation);
  if (validation) messenger = gpu::createMessenger(instance, onMessage, this);
  check(glfwCreateWindowSurface(instance, window, nullptr, &surface), "glfwCreateWindowSurface");

  // A device with a queue that can copy (any queue can) and present to this surface.
  uint32_t devices = 0;
  check(vkEnumeratePhysicalDevices(instance, &devices, nullptr), "vkEnumeratePhysicalDevices");
  std::vector<VkPhysicalDevice> list(devices);
  checkList(vkEnumeratePhysicalDevices(instance, &devices, list.data()), "vkEnumeratePhysicalDevices");
  list.resize(devices);
  for (VkPhysicalDevice pd : list) {
    uint32_t families = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &families, nullptr);
    for (uint32_t f = 0; f < families && physical == VK_NULL_HANDLE; ++f) {
      VkBool32 canPresent = VK_FALSE;
      // A family whose support cannot be queried (device lost) is one that cannot present.
      if (vkGetPhysicalDeviceSurfaceSupportKHR(pd, f, surface, &canPresent) != VK_SUCCESS)
        canPresent = VK_FALSE;
      if (canPresent) {
        physical = pd;
        family = f;
      }
    }
    if (physical) break;
  }
  if (!physical) throw Error(ErrorKind::Device, "display: no Vulkan device can present to the window");
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qci.queueFamilyIndex = family;
  qci.queueCount = 1;
  qci.pQueuePriorities = &priority;
  const char* swapchainExt = VK_KHR_SWAPCHAIN_EXTENSION_NAME;
  VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &qci;
  dci.enabledExtensionCount = 1;
  dci.ppEnabledExtensionNames = &swapchainExt;
  check(vkCreateDevice(physical, &dci, nullptr, &device), "vkCreateDevice");
  vkGetDeviceQueue(device, family, 0, &queue);

  VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pci.queueFamilyIndex = family;
  check(vkCreateCommandPool(device, &pci, nullptr, &pool), "vkCreateCommandPool");
  VkCommandBufferAllocateInfo cai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  cai.commandPool = pool;
  cai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  cai.commandBufferCount = 1;
  check(vkAllocateCommandBuffers(device, &cai, &cmd), "vkAllocateCommandBuffers");
  VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  fci.flags = VK_FENCE_CREATE_SIGNALED_BIT;
  check(vkCreateFence(device, &fci, nullptr, &fence), "vkCreateFence");
  VkSemaphoreCreateInfo sci{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  check(vkCreateSemaphore(device, &sci, nullptr, &acquired), "vkCreateSemaphore");

  // The staging buffer: one frame of 4-byte pixels, host-visible.
  VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bci.size = VkDeviceSize(width) * VkDeviceSize(height) * 4;
  bci.usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
  check(vkCreateBuffer(device, &bci, nullptr, &staging), "vkCreateBuffer");
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device, staging, &req);
  VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  mai.allocationSize = req.size;
  mai.memoryTypeIndex = gpu::findMemoryType(
      physical, req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
  check(vkAllocateMemory(device, &mai, nullptr, &stagingMemory), "vkAllocateMemory");
  check(vkBindBufferMemory(device, staging, stagingMemory, 0), "vkBindBufferMemory");
  void* p = nullptr;
  check(vkMapMemory(device, stagingMemory, 0, VK_WHOLE_SIZE, 0, &p), "vkMapMemory");
  mapped = static_cast<uint8_t*>(p);
}

void DisplaySink::Impl::createSwapchain() {
  VkSurfaceCapabilitiesKHR caps;
  check(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(physical, surface, &caps),
        "vkGetPhysicalDeviceSurfaceCapabilitiesKHR");
  VkExtent2D extent = caps.currentExtent;
  if (extent.width == 0xFFFFFFFFu) extent = {uint32_t(width), uint32_t(height)};
  if (extent.width != uint32_t(width) || extent.height != uint32_t(height))
    throw Error(ErrorKind::Device, "display: the window is " + std::to_string(extent.width) + "x" +
                                       std::to_string(extent.height) + ", not the frame's " +
                                       std::to_string(width) + "x" + std::to_string(height) +
                                       " (the window system resized it)");
  if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT))
    throw Error(ErrorKind::Device, "display: the swapchain images cannot be copied to");
  uint32_t count = 0;
  check(vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface, &count, nullptr),
        "vkGetPhysicalDeviceSurfaceFormatsKHR");
  std::vector<VkSurfaceFormatKHR> formats(count);
  checkList(vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface, &count, formats.data()),
            "vkGetPhysicalDeviceSurfaceFormatsKHR");
  formats.resize(count);
  format = VK_FORMAT_UNDEFINED;
  VkColorSpaceKHR colorSpace = VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
  for (const VkSurfaceFormatKHR& f : formats)
    if ((f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) &&
        format == VK_FORMAT_UNDEFINED) {
      format = f.format;
      colorSpace = f.colorSpace;
    }
  if (format == VK_FORMAT_UNDEFINED)
    throw Error(ErrorKind::Device, "display: the surface offers no 8-bit UNORM format (only sRGB or "
                                   "others, which would change the levels)");
  uint32_t images = std::max(caps.minImageCount, 2u);
  if (caps.maxImageCount > 0) images = std::min(images, caps.maxImageCount);
  VkCompositeAlphaFlagBitsKHR alpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  if (!(caps.supportedCompositeAlpha & alpha)) {
    for (uint32_t bit = 1; bit <= VK_COMPOSITE_ALPHA_INHERIT_BIT_KHR; bit <<= 1)
      if (caps.supportedCompositeAlpha & bit) {
        alpha = VkCompositeAlphaFlagBitsKHR(bit);
        break;
      }
  }
  VkSwapchainCreateInfoKHR sci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  sci.surface = surface;
  sci.minImageCount = images;
  sci.imageFormat = format;
  sci.imageColorSpace = colorSpace;
  sci.imageExtent = extent;
  sci.imageArrayLayers = 1;
  sci.imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  sci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  sci.preTransform = (caps.supportedTransforms & VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR)
                         ? VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR
                         : caps.currentTransform;
  sci.compositeAlpha = alpha;
  sci.presentMode = VK_PRESENT_MODE_FIFO_KHR;  // vsync; every implementation offers it
  sci.clipped = VK_FALSE;                       // every pixel is written: read-back sees them all
  sci.oldSwapchain = swapchain;
  VkSwapchainKHR created = VK_NULL_HANDLE;
  check(vkCreateSwapchainKHR(device, &sci, nullptr, &created), "vkCreateSwapchainKHR");
  destroySwapchain();
  swapchain = created;
  check(vkGetSwapchainImagesKHR(device, swapchain, &count, nullptr), "vkGetSwapchainImagesKHR");
  this->images.resize(count);
  checkList(vkGetSwapchainImagesKHR(device, swapchain, &count, this->images.data()),
            "vkGetSwapchainImagesKHR");
  this->images.resize(count);
  rendered.resize(count, VK_NULL_HANDLE);
  VkSemaphoreCreateInfo semaphore{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  for (VkSemaphore& s : rendered) check(vkCreateSemaphore(device, &semaphore, nullptr, &s), "vkCreateSemaphore");
}

void DisplaySink::Impl::destroySwapchain() {
  if (!device) return;
  // Nothing may be in flight on what is destroyed; a lost device (the only failure) has nothing
  // in flight either, and its objects are destroyed all the same.
  (void)vkDeviceWaitIdle(device);
  for (VkSemaphore s : rendered)
    if (s) vkDestroySemaphore(device, s, nullptr);
  rendered.clear();
  images.clear();
  if (swapchain) vkDestroySwapchainKHR(device, swapchain, nullptr);
  swapchain = VK_NULL_HANDLE;
}

void DisplaySink::Impl::destroy() {
  if (device) {
    (void)vkDeviceWaitIdle(device);  // as in destroySwapchain: teardown goes on after a loss
    destroySwapchain();
    if (mapped) vkUnmapMemory(device, stagingMemory);
    if (staging) vkDestroyBuffer(device, staging, nullptr);
    if (stagingMemory) vkFreeMemory(device, stagingMemory, nullptr);
    if (acquired) vkDestroySemaphore(device, acquired, nullptr);
    if (fence) vkDestroyFence(device, fence, nullptr);
    if (pool) vkDestroyCommandPool(device, pool, nullptr);
    vkDestroyDevice(device, nullptr);
  }
  mapped = nullptr;
  staging = VK_NULL_HANDLE;
  stagingMemory = VK_NULL_HANDLE;
  acquired = VK_NULL_HANDLE;
  fence = VK_NULL_HANDLE;
  pool = VK_NULL_HANDLE;
  device = VK_NULL_HANDLE;
  if (instance) {
    if (surface) vkDestroySurfaceKHR(instance, surface, nullptr);
    gpu::destroyMessenger(instance, messenger);
    vkDestroyInstance(instance, nullptr);
  }
  surface = VK_NULL_HANDLE;
  messenger = VK_NULL_HANDLE;
  instance = VK_NULL_HANDLE;
  if (window) glfwDestroyWindow(window);
  window = nullptr;
  if (glfw) {
    gWatchedMonitor = nullptr;
    releaseGlfw();
  }
  glfw = false;
}

DisplaySink::DisplaySink(DisplayOptions options) : options_(std::move(options)) {}

DisplaySink::~DisplaySink() {
  if (impl_) impl_->destroy();
}

void DisplaySink::open(int width, int height) {
  if (impl_) throw Error(ErrorKind::Internal, "display: open() twice");
  auto impl = std::make_unique<Impl>();
  impl->width = width;
  impl->height = height;
  try {
    acquireGlfw();
    impl->glfw = true;
    std::vector<GLFWmonitor*> handles;
    const std::vector<MonitorInfo> monitors = monitorsNow(&handles);
    const MonitorInfo& m = chooseMonitor(monitors, options_.monitor, options_.allowPrimary);
    impl->monitor = m;
    impl->monitorHandle = handles[size_t(m.index)];
    if (m.width != width || m.height != height)
      throwUsage("--sink display" + (options_.monitor.empty() ? std::string() : ":" + options_.monitor) +
                 ": monitor #" + std::to_string(m.index) + " " + m.name + " shows " +
                 std::to_string(m.width) + "x" + std::to_string(m.height) + ", the frames are " +
                 std::to_string(width) + "x" + std::to_string(height) +
                 " (give --size " + std::to_string(m.width) + "x" + std::to_string(m.height) + ")");
    gMonitorGone = false;
    gWatchedMonitor = impl->monitorHandle;
    const GLFWvidmode* mode = glfwGetVideoMode(impl->monitorHandle);
    glfwDefaultWindowHints();
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
    glfwWindowHint(GLFW_DECORATED, GLFW_FALSE);
    glfwWindowHint(GLFW_AUTO_ICONIFY, GLFW_FALSE);  // stays up when another window has the focus
    glfwWindowHint(GLFW_FOCUS_ON_SHOW, GLFW_FALSE);
    if (mode) {
      // The monitor's own mode: GLFW keeps it (windowed full screen, no mode switch).
      glfwWindowHint(GLFW_RED_BITS, mode->redBits);
      glfwWindowHint(GLFW_GREEN_BITS, mode->greenBits);
      glfwWindowHint(GLFW_BLUE_BITS, mode->blueBits);
      glfwWindowHint(GLFW_REFRESH_RATE, mode->refreshRate);
    }
    impl->window = glfwCreateWindow(width, height, "holocast", impl->monitorHandle, nullptr);
    if (!impl->window)
      throw Error(ErrorKind::Device, "display: cannot open a window on monitor " + m.name + " (" + gGlfwError + ")");
    // No cursor over the phase pattern.
    glfwSetInputMode(impl->window, GLFW_CURSOR, GLFW_CURSOR_HIDDEN);
    impl->createVulkan(options_.validation);
    impl->createSwapchain();
  } catch (...) {
    impl->destroy();
    throw;
  }
  impl_ = std::move(impl);
}

void DisplaySink::present(const Frame& frame) {
  if (!impl_) throw Error(ErrorKind::Internal, "display: present() before open()");
  Impl& d = *impl_;
  if (frame.width != d.width || frame.height != d.height ||
      (frame.channels != 1 && frame.channels != 3) ||
      frame.pixels.size() != size_t(d.width) * size_t(d.height) * size_t(frame.channels))
    throw Error(ErrorKind::Internal, "display: frame " + std::to_string(frame.index) + " is " +
                                         std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                                         ", the window " + std::to_string(d.width) + "x" +
                                         std::to_string(d.height));
  if (d.windowClosed) d.gone("the window was closed");
  if (gMonitorGone) d.gone("the monitor was disconnected");

  VkResult r = vkWaitForFences(d.device, 1, &d.fence, VK_TRUE, kTimeoutNs);
  if (r == VK_TIMEOUT) d.gone("the previous frame did not finish within 2 s");
  check(r, "vkWaitForFences");
  uint32_t image = 0;
  r = vkAcquireNextImageKHR(d.device, d.swapchain, kTimeoutNs, d.acquired, VK_NULL_HANDLE, &image);
  if (r == VK_TIMEOUT || r == VK_NOT_READY) d.gone("the display gave no image to draw into within 2 s");
  if (r == VK_ERROR_SURFACE_LOST_KHR) d.gone("the window's surface was lost");
  if (r == VK_ERROR_OUT_OF_DATE_KHR) {
    ++d.dropped;
    d.createSwapchain();
    return;
  }
  if (r != VK_SUBOPTIMAL_KHR) check(r, "vkAcquireNextImageKHR");

  // Gray to (g, g, g, 255): the same bytes whichever of BGRA and RGBA the swapchain uses; RGB
  // frames (packings) go to the channels by name.
  const size_t pixels = size_t(d.width) * size_t(d.height);
  uint8_t* dst = d.mapped;
  const uint8_t* src = frame.pixels.data();
  if (frame.channels == 1) {
    for (size_t k = 0; k < pixels; ++k) {
      const uint32_t g = src[k];
      const uint32_t word = g | (g << 8) | (g << 16) | 0xFF000000u;
      std::memcpy(dst + 4 * k, &word, 4);
    }
  } else {
    const bool bgra = d.format == VK_FORMAT_B8G8R8A8_UNORM;
    for (size_t k = 0; k < pixels; ++k) {
      const uint8_t r = src[3 * k], g = src[3 * k + 1], b = src[3 * k + 2];
      dst[4 * k + 0] = bgra ? b : r;
      dst[4 * k + 1] = g;
      dst[4 * k + 2] = bgra ? r : b;
      dst[4 * k + 3] = 255;
    }
  }

  check(vkResetFences(d.device, 1, &d.fence), "vkResetFences");
  check(vkResetCommandBuffer(d.cmd, 0), "vkResetCommandBuffer");
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  check(vkBeginCommandBuffer(d.cmd, &begin), "vkBeginCommandBuffer");
  VkImageMemoryBarrier toCopy{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  toCopy.srcAccessMask = 0;
  toCopy.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  toCopy.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;  // every pixel is overwritten
  toCopy.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
  toCopy.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  toCopy.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  toCopy.image = d.images[image];
  toCopy.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(d.cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0,
                       nullptr, 0, nullptr, 1, &toCopy);
  VkBufferImageCopy region{};
  region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.imageExtent = {uint32_t(d.width), uint32_t(d.height), 1};
  vkCmdCopyBufferToImage(d.cmd, d.staging, d.images[image], VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                         &region);
  VkImageMemoryBarrier toPresent = toCopy;
  toPresent.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  toPresent.dstAccessMask = 0;
  toPresent.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
  toPresent.newLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
  vkCmdPipelineBarrier(d.cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0,
                       0, nullptr, 0, nullptr, 1, &toPresent);
  check(vkEndCommandBuffer(d.cmd), "vkEndCommandBuffer");
  const VkPipelineStageFlags waitStage = VK_PIPELINE_STAGE_TRANSFER_BIT;
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.waitSemaphoreCount = 1;
  si.pWaitSemaphores = &d.acquired;
  si.pWaitDstStageMask = &waitStage;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &d.cmd;
  si.signalSemaphoreCount = 1;
  si.pSignalSemaphores = &d.rendered[image];
  check(vkQueueSubmit(d.queue, 1, &si, d.fence), "vkQueueSubmit");
  VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  pi.waitSemaphoreCount = 1;
  pi.pWaitSemaphores = &d.rendered[image];
  pi.swapchainCount = 1;
  pi.pSwapchains = &d.swapchain;
  pi.pImageIndices = &image;
  r = vkQueuePresentKHR(d.queue, &pi);
  if (r == VK_ERROR_SURFACE_LOST_KHR) d.gone("the window's surface was lost");
  if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) {
    // Shown or not, the swapchain no longer fits the window: rebuild it for the next frame.
    if (r == VK_ERROR_OUT_OF_DATE_KHR) ++d.dropped;
    check(vkWaitForFences(d.device, 1, &d.fence, VK_TRUE, kTimeoutNs), "vkWaitForFences");
    d.createSwapchain();
    return;
  }
  check(r, "vkQueuePresentKHR");
  ++d.presented;
}

void DisplaySink::poll() {
  if (!impl_) return;
  glfwPollEvents();
  if (glfwWindowShouldClose(impl_->window)) impl_->windowClosed = true;
  if (impl_->windowClosed) impl_->gone("the window was closed");
  if (gMonitorGone) impl_->gone("the monitor was disconnected");
}

void DisplaySink::close() {
  if (!impl_) return;
  std::vector<std::string> messages;
  {
    std::lock_guard<std::mutex> lock(impl_->messagesMutex);
    messages = impl_->messages;
  }
  impl_->destroy();
  impl_.reset();
  if (!messages.empty())
    throw Error(ErrorKind::Internal, "display: " + std::to_string(messages.size()) +
                                         " Vulkan validation message(s), first: " + messages.front());
}

std::string DisplaySink::describe() const {
  if (!impl_) return "display" + (options_.monitor.empty() ? std::string() : ":" + options_.monitor);
  const MonitorInfo& m = impl_->monitor;
  return "display #" + std::to_string(m.index) + " " + m.name + " (" + std::to_string(m.width) + "x" +
         std::to_string(m.height) + " at " + std::to_string(m.x) + "," + std::to_string(m.y) + ")";
}

uint64_t DisplaySink::dropped() const { return impl_ ? impl_->dropped.load() : 0; }

const MonitorInfo& DisplaySink::monitor() const {
  if (!impl_) throw Error(ErrorKind::Internal, "display: monitor() before open()");
  return impl_->monitor;
}

}  // namespace holocast::device

// libusb-1.0 transport for USB HID controllers (device/usb.h). Synchronous interrupt transfers
// with a timeout each: libusb cancels a transfer that times out, so nothing here waits longer.
#include "holocast/device/usb.h"

#include <libusb.h>
#include <pwd.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>

#include "holocast/cgh/error.h"
#include "holocast/cgh/text.h"

namespace holocast::device {

namespace {

std::string hex4(unsigned value) {
  char text[8];
  std::snprintf(text, sizeof text, "%04x", value & 0xFFFF);
  return text;
}

std::string vidPid(const UsbDeviceInfo& info) {
  return concat(hex4(info.vendorId), ":", hex4(info.productId));
}

std::string userName() {
  const uid_t uid = geteuid();
  if (const passwd* pw = getpwuid(uid)) return pw->pw_name;
  return concat("uid ", std::to_string(uid));
}

std::string readSysfs(const std::string& portPath, const char* attribute) {
  std::ifstream in(concat("/sys/bus/usb/devices/", portPath, "/", attribute));
  std::string value;
  if (!in || !std::getline(in, value)) return {};
  while (!value.empty() && (value.back() == '\n' || value.back() == '\r' || value.back() == ' '))
    value.pop_back();
  return value;
}

UsbDeviceInfo describe(libusb_device* device) {
  UsbDeviceInfo info;
  libusb_device_descriptor descriptor{};
  if (libusb_get_device_descriptor(device, &descriptor) == 0) {
    info.vendorId = descriptor.idVendor;
    info.productId = descriptor.idProduct;
  }
  info.bus = libusb_get_bus_number(device);
  info.address = libusb_get_device_address(device);
  uint8_t ports[8];
  const int depth = libusb_get_port_numbers(device, ports, 8);
  if (depth <= 0) {
    info.portPath = concat("usb", std::to_string(info.bus));
  } else {
    info.portPath = concat(std::to_string(info.bus), "-");
    for (int i = 0; i < depth; ++i) {
      if (i) info.portPath += ".";
      info.portPath += std::to_string(ports[i]);
    }
  }
  info.serial = readSysfs(info.portPath, "serial");
  info.product = readSysfs(info.portPath, "product");
  info.manufacturer = readSysfs(info.portPath, "manufacturer");
  return info;
}

struct DeviceList {
  libusb_device** devices = nullptr;
  ssize_t count = 0;
  explicit DeviceList(libusb_context* context) {
    count = libusb_get_device_list(context, &devices);
    if (count < 0)
      throw Error(ErrorKind::Device,
                  concat("listing USB devices failed: ", libusb_error_name(static_cast<int>(count))));
  }
  ~DeviceList() {
    if (devices) libusb_free_device_list(devices, 1);
  }
  DeviceList(const DeviceList&) = delete;
  DeviceList& operator=(const DeviceList&) = delete;
};

constexpr KnownUsbDevice kKnown[] = {
    {dlpc900::kVendorId, dlpc900::kProductId, "dlpc900",
     "TI DLPC900 (DLP LightCrafter 6500/9000, TI PLM)"},
};

}  // namespace

std::string UsbDeviceInfo::devnode() const {
  char text[32];
  std::snprintf(text, sizeof text, "/dev/bus/usb/%03d/%03d", bus, address);
  return text;
}

std::span<const KnownUsbDevice> knownUsbDevices() { return kKnown; }

const KnownUsbDevice* findKnownUsbDevice(uint16_t vendorId, uint16_t productId) {
  for (const KnownUsbDevice& known : kKnown)
    if (known.vendorId == vendorId && known.productId == productId) return &known;
  return nullptr;
}

std::string usbErrorMessage(int libusbError, const std::string& operation,
                            const std::string& device, const UsbDeviceInfo& info, int timeoutMs) {
  const std::string node = info.devnode();
  switch (libusbError) {
    case LIBUSB_ERROR_ACCESS:
      return concat("no permission on ", node, " (", device, ", USB ", vidPid(info), ") for user ",
                 userName(), " while ", operation,
                 ": install the udev rule of README.md, section \"USB control (DLPC900)\", "
                 "then unplug and replug the device");
    case LIBUSB_ERROR_NO_DEVICE:
      return concat(device, " on ", node, " was unplugged (while ", operation, ")");
    case LIBUSB_ERROR_TIMEOUT:
      return concat(device, " on ", node, " did not respond within ", std::to_string(timeoutMs),
                 " ms while ", operation, " (timeout)");
    case LIBUSB_ERROR_PIPE:
      return concat(device, " on ", node, " stalled the endpoint while ", operation,
                 " (USB pipe error: the device refused the transfer)");
    case LIBUSB_ERROR_BUSY:
      return concat(device, " on ", node, " is in use by another program (while ", operation, ")");
    case LIBUSB_ERROR_NOT_FOUND:
      return concat(device, " on ", node, ": interface or endpoint not found while ", operation);
    case LIBUSB_ERROR_OVERFLOW:
      return concat(device, " on ", node, " sent more than a 64-byte report while ", operation,
                 " (overflow)");
    default:
      return concat("USB error on ", device, " ", node, " while ", operation, ": ",
                 libusb_error_name(libusbError), " (", libusb_strerror(libusbError), ")");
  }
}

UsbContext::UsbContext() {
  const int r = libusb_init(&context_);
  if (r != 0) {
    context_ = nullptr;
    throw Error(ErrorKind::Device, concat("libusb could not start (", libusb_error_name(r),
                                       "): is usbfs (/dev/bus/usb) available?"));
  }
}

UsbContext::~UsbContext() {
  if (context_) libusb_exit(context_);
}

UsbContext::UsbContext(UsbContext&& other) noexcept : context_(other.context_) {
  other.context_ = nullptr;
}

UsbContext& UsbContext::operator=(UsbContext&& other) noexcept {
  if (this != &other) {
    if (context_) libusb_exit(context_);
    context_ = other.context_;
    other.context_ = nullptr;
  }
  return *this;
}

std::vector<UsbDeviceInfo> UsbContext::devices() const {
  DeviceList list(context_);
  std::vector<UsbDeviceInfo> infos;
  for (ssize_t i = 0; i < list.count; ++i) infos.push_back(describe(list.devices[i]));
  std::sort(infos.begin(), infos.end(), [](const UsbDeviceInfo& a, const UsbDeviceInfo& b) {
    return a.bus != b.bus ? a.bus < b.bus : a.address < b.address;
  });
  return infos;
}

UsbHidDevice::UsbHidDevice(UsbContext& context, uint16_t vendorId, uint16_t productId,
                           const std::string& serial, const std::string& name,
                           UsbHidEndpoints endpoints)
    : name_(name), endpoints_(endpoints) {
  DeviceList list(context.raw());
  std::vector<std::pair<libusb_device*, UsbDeviceInfo>> matches;
  std::vector<std::string> otherSerials;
  for (ssize_t i = 0; i < list.count; ++i) {
    UsbDeviceInfo info = describe(list.devices[i]);
    if (info.vendorId != vendorId || info.productId != productId) continue;
    if (!serial.empty() && info.serial != serial) {
      otherSerials.push_back(info.serial.empty() ? "(none)" : info.serial);
      continue;
    }
    matches.emplace_back(list.devices[i], std::move(info));
  }
  const std::string id = concat(hex4(vendorId), ":", hex4(productId));
  if (matches.empty()) {
    std::string message = concat("no ", name, " (USB ", id, ")");
    if (!serial.empty()) message += concat(" with serial ", serial);
    message += " found";
    if (!otherSerials.empty()) {
      message += "; connected ones have serials";
      for (const std::string& s : otherSerials) message += concat(" ", s);
    } else {
      message += ": is it plugged in and powered on? (`holocast usb list` shows what is connected)";
    }
    throw Error(ErrorKind::Device, message);
  }
  if (matches.size() > 1) {
    std::string message = concat(std::to_string(matches.size()), " ", name, "s (USB ", id,
                              ") are connected; choose one with --serial:");
    for (const auto& match : matches)
      message += concat(" ", match.second.serial.empty() ? "(none)" : match.second.serial);
    throw Error(ErrorKind::Usage, message);
  }
  info_ = matches.front().second;
  int r = libusb_open(matches.front().first, &handle_);
  if (r != 0) {
    handle_ = nullptr;
    fail(r, "opening it", 0);
  }
  try {
    const int iface = endpoints_.interfaceNumber;
    r = libusb_kernel_driver_active(handle_, iface);
    if (r == 1) {
      r = libusb_detach_kernel_driver(handle_, iface);
      if (r != 0 && r != LIBUSB_ERROR_NOT_FOUND)
        fail(r, concat("detaching the kernel driver from interface ", std::to_string(iface)), 0);
      detachedKernelDriver_ = r == 0;
    } else if (r < 0 && r != LIBUSB_ERROR_NOT_SUPPORTED) {
      fail(r, concat("asking which driver holds interface ", std::to_string(iface)), 0);
    }
    r = libusb_claim_interface(handle_, iface);
    if (r != 0) fail(r, concat("claiming interface ", std::to_string(iface)), 0);
    claimed_ = true;
  } catch (...) {
    if (detachedKernelDriver_) libusb_attach_kernel_driver(handle_, endpoints_.interfaceNumber);
    libusb_close(handle_);
    handle_ = nullptr;
    throw;
  }
}

UsbHidDevice::~UsbHidDevice() {
  if (!handle_) return;
  // Best effort: the device may be gone already.
  if (claimed_) libusb_release_interface(handle_, endpoints_.interfaceNumber);
  if (detachedKernelDriver_) libusb_attach_kernel_driver(handle_, endpoints_.interfaceNumber);
  libusb_close(handle_);
}

UsbHidDevice::UsbHidDevice(UsbHidDevice&& other) noexcept
    : handle_(other.handle_),
      info_(std::move(other.info_)),
      name_(std::move(other.name_)),
      endpoints_(other.endpoints_),
      claimed_(other.claimed_),
      detachedKernelDriver_(other.detachedKernelDriver_) {
  other.handle_ = nullptr;
}

void UsbHidDevice::fail(int libusbError, const std::string& operation, int timeoutMs) const {
  throw Error(ErrorKind::Device, usbErrorMessage(libusbError, operation, name_, info_, timeoutMs));
}

void UsbHidDevice::writeReport(std::span<const uint8_t, dlpc900::kReportBytes> report,
                               int timeoutMs, const std::string& operation) {
  dlpc900::Report buffer;
  std::copy(report.begin(), report.end(), buffer.begin());
  int transferred = 0;
  const int r = libusb_interrupt_transfer(handle_, endpoints_.out, buffer.data(),
                                          static_cast<int>(buffer.size()), &transferred,
                                          static_cast<unsigned>(std::max(timeoutMs, 1)));
  if (r != 0) fail(r, operation, timeoutMs);
  if (transferred != static_cast<int>(buffer.size()))
    throw Error(ErrorKind::Device,
                concat(name_, " on ", info_.devnode(), " took ", std::to_string(transferred),
                    " of 64 bytes while ", operation, " (short write)"));
}

dlpc900::Report UsbHidDevice::readReport(int timeoutMs, const std::string& operation) {
  dlpc900::Report buffer{};
  int transferred = 0;
  const int r = libusb_interrupt_transfer(handle_, endpoints_.in, buffer.data(),
                                          static_cast<int>(buffer.size()), &transferred,
                                          static_cast<unsigned>(std::max(timeoutMs, 1)));
  if (r != 0) fail(r, operation, timeoutMs);
  if (transferred != static_cast<int>(buffer.size()))
    throw Error(ErrorKind::Device,
                concat(name_, " on ", info_.devnode(), " sent ", std::to_string(transferred),
                    " of 64 bytes while ", operation, " (short reply)"));
  return buffer;
}

Dlpc900Link::Dlpc900Link(UsbHidDevice& device, int timeoutMs)
    : device_(device), timeoutMs_(timeoutMs) {}

std::optional<dlpc900::Reply> Dlpc900Link::transact(dlpc900::Message message) {
  message.sequence = sequence_++;
  const std::string command = dlpc900::commandName(message.command);
  const std::vector<dlpc900::Report> reports = dlpc900::toReports(message);
  const std::string sending = concat("sending ", command);
  for (const dlpc900::Report& report : reports) device_.writeReport(report, timeoutMs_, sending);
  if (!message.replyRequested) return std::nullopt;
  const std::string reading = concat("reading the reply to ", command);
  dlpc900::Report first{};
  bool matched = false;
  for (int attempt = 0; attempt < 5 && !matched; ++attempt) {
    first = device_.readReport(timeoutMs_, reading);
    matched = first[1] == message.sequence;
  }
  if (!matched)
    throw Error(ErrorKind::Device,
                concat(device_.name(), " on ", device_.info().devnode(), ": replies to ", command,
                    " carry sequence ", std::to_string(first[1]), ", expected ",
                    std::to_string(message.sequence)));
  std::vector<uint8_t> bytes(first.begin(), first.end());
  const size_t count = dlpc900::replyReportCount(first);
  for (size_t i = 1; i < count; ++i) {
    const dlpc900::Report more = device_.readReport(timeoutMs_, reading);
    bytes.insert(bytes.end(), more.begin(), more.end());
  }
  dlpc900::Reply reply = dlpc900::decodeReply(bytes);
  if (reply.error)
    throw Error(ErrorKind::Device,
                concat(device_.name(), " on ", device_.info().devnode(), " refused ", command,
                    " (error flag in its reply; `holocast usb send dlpc900 error-code` reads "
                    "the controller's error code)"));
  return reply;
}

}  // namespace holocast::device

// The USB transport (libusb-1.0, Linux usbfs): enumerate devices, open one by vendor/product
// [and serial], detach the kernel's HID driver, claim the HID interface and move 64-byte HID
// reports over its interrupt OUT and IN endpoints with timeouts; and Dlpc900Link, the DLPC900
// command round trip (device/dlpc900.h) on top of it.
//
// Ownership: UsbContext owns a libusb context; UsbHidDevice owns an open handle and its claimed
// interface (released, and the kernel driver re-attached, when it is destroyed) and must not
// outlive its UsbContext. Both are move-only.
// Errors: every libusb failure is one holocast::Error(ErrorKind::Device) naming the device node
// (/dev/bus/usb/BBB/DDD) and what was being done: LIBUSB_ERROR_ACCESS says that the user lacks
// permission on the node and points to the udev rule in README.md; NO_DEVICE says the device
// was unplugged; TIMEOUT gives the timeout; PIPE says the endpoint stalled; a report shorter
// than 64 bytes is a "short reply"; no matching device is its own message (Device); several
// matches without a serial are Error(Usage) listing their serials. Nothing blocks for longer
// than the timeout given (per report).
// Thread safety: one thread per UsbContext and the devices opened from it.
// Serial numbers, product and manufacturer strings are read from sysfs
// (/sys/bus/usb/devices/B-P.P/serial, ...), which needs no permission on the device node.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "holocast/device/dlpc900.h"

struct libusb_context;
struct libusb_device_handle;

namespace holocast::device {

struct UsbDeviceInfo {
  int bus = 0, address = 0;
  uint16_t vendorId = 0, productId = 0;
  std::string portPath;  // sysfs name: "1-4.2" (root hubs: "usb1")
  std::string serial, product, manufacturer;  // from sysfs; empty when absent
  std::string devnode() const;  // "/dev/bus/usb/001/005"
};

// A USB controller holocast knows how to drive.
struct KnownUsbDevice {
  uint16_t vendorId, productId;
  const char* profile;      // "dlpc900": the name `holocast usb send` takes
  const char* description;  // what it is
};
std::span<const KnownUsbDevice> knownUsbDevices();
const KnownUsbDevice* findKnownUsbDevice(uint16_t vendorId, uint16_t productId);

// The one-line message for a libusb error code (LIBUSB_ERROR_*), as UsbHidDevice throws it.
// `operation` says what was being done ("reading the reply to Firmware Version"), `device`
// names it ("DLPC900"); timeoutMs is quoted for LIBUSB_ERROR_TIMEOUT.
std::string usbErrorMessage(int libusbError, const std::string& operation,
                            const std::string& device, const UsbDeviceInfo& info, int timeoutMs);

class UsbContext {
 public:
  UsbContext();  // Error(Device) when libusb cannot start
  ~UsbContext();
  UsbContext(UsbContext&& other) noexcept;
  UsbContext& operator=(UsbContext&& other) noexcept;
  UsbContext(const UsbContext&) = delete;
  UsbContext& operator=(const UsbContext&) = delete;

  std::vector<UsbDeviceInfo> devices() const;  // every USB device, bus then address order
  libusb_context* raw() const { return context_; }

 private:
  libusb_context* context_ = nullptr;
};

struct UsbHidEndpoints {
  int interfaceNumber = 0;
  uint8_t out = 0x01;  // interrupt OUT
  uint8_t in = 0x81;   // interrupt IN
};

class UsbHidDevice {
 public:
  // Opens the device vendorId:productId (with this serial when `serial` is not empty). More
  // than one match without a serial is an error that lists their serials. `name` is how
  // messages call it ("DLPC900").
  UsbHidDevice(UsbContext& context, uint16_t vendorId, uint16_t productId,
               const std::string& serial, const std::string& name, UsbHidEndpoints endpoints = {});
  ~UsbHidDevice();
  UsbHidDevice(UsbHidDevice&& other) noexcept;
  UsbHidDevice& operator=(UsbHidDevice&&) = delete;
  UsbHidDevice(const UsbHidDevice&) = delete;
  UsbHidDevice& operator=(const UsbHidDevice&) = delete;

  // One 64-byte report out; `operation` names it in errors.
  void writeReport(std::span<const uint8_t, dlpc900::kReportBytes> report, int timeoutMs,
                   const std::string& operation);
  // One 64-byte report in; fewer bytes is a "short reply" error.
  dlpc900::Report readReport(int timeoutMs, const std::string& operation);

  const UsbDeviceInfo& info() const { return info_; }
  const std::string& name() const { return name_; }

 private:
  [[noreturn]] void fail(int libusbError, const std::string& operation, int timeoutMs) const;
  libusb_device_handle* handle_ = nullptr;
  UsbDeviceInfo info_;
  std::string name_;
  UsbHidEndpoints endpoints_;
  bool claimed_ = false, detachedKernelDriver_ = false;
};

// The DLPC900 round trip: each message gets the next sequence number (0, 1, ..., 255, 0, ...),
// goes out as its reports, and when it requests a reply, the reply is read (all its reports),
// matched by sequence (a stale reply from an earlier, timed-out command is skipped, at most
// 4), and checked: an error flag is Error(Device) naming the command.
class Dlpc900Link {
 public:
  explicit Dlpc900Link(UsbHidDevice& device, int timeoutMs = 1000);
  std::optional<dlpc900::Reply> transact(dlpc900::Message message);
  uint8_t nextSequence() const { return sequence_; }

 private:
  UsbHidDevice& device_;
  int timeoutMs_;
  uint8_t sequence_ = 0;
};

}  // namespace holocast::device

// The libusb path end to end against a scripted DLPC900 in umockdev (0.17): the device's sysfs
// entry (tests/data/usb/dlpc900.umockdev: device descriptor, one HID interface with interrupt
// endpoints 0x81 IN and 0x01 OUT, serial HC0001) and its usbfs ioctls answered by FakeDlpc900
// below, a UMockdevIoctlBase "handle-ioctl" handler: GETDRIVER/IOCTL(DISCONNECT) for the kernel's
// usbhid driver, CLAIM/RELEASEINTERFACE, SUBMITURB/REAPURBNDELAY/DISCARDURB for the interrupt
// transfers. The fake reassembles each message from its reports, logs it, and queues the reply
// a DLPC900 gives; faults (timeout, stall, short reply, disconnect, error flag) replace it.
//
// Runs inside umockdev-wrapper (LD_PRELOAD=libumockdev-preload.so), registered as the CTest
// `usb_mock`; outside it every test skips. Each transfer has a timeout, so no test can hang.
#include <gtest/gtest.h>
#include <linux/usbdevice_fs.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <umockdev.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

#include "holocast/device/dlpc900.h"
#include "holocast/device/dlpc900_sink.h"
#include "holocast/device/erle.h"
#include "holocast/device/usb.h"
#include "holocast/cgh/error.h"

namespace dev = holocast::device;
namespace dlpc = holocast::device::dlpc900;
using Bytes = std::vector<uint8_t>;

namespace {

constexpr const char* kDevnode = "/dev/bus/usb/001/002";

enum class Fault { None, Timeout, Stall, ShortReply, Disconnect, ErrorFlag, StaleReply };

// The scripted controller. All members are guarded by `mutex` (the handler runs on umockdev's
// worker thread while the test thread waits inside libusb).
struct FakeDlpc900 {
  std::mutex mutex;
  Fault fault = Fault::None;
  bool driverBound = true;   // usbhid holds interface 0 until detached
  int detaches = 0, reattaches = 0;
  bool claimed = false, unplugged = false;
  std::vector<dlpc::Message> received;  // every complete message, in order
  Bytes partial;                        // the message being reassembled
  std::deque<dlpc::Report> replies;     // reports queued for the IN endpoint
  struct Urb {
    UMockdevIoctlData* urb = nullptr;
    UMockdevIoctlData* buffer = nullptr;
    bool in = false, done = false;
    int status = 0, actual = 0;
  };
  std::deque<Urb> urbs;  // submitted, not yet reaped
  std::vector<unsigned long> unknownRequests;
  // Main status (0x1A0C): the video input locked (bit 3) unless a test unplugs the cable; the
  // sequencer runs (bit 1) between a start and a stop unless a test makes it refuse to.
  bool sourceLocked = true, sequencerStarts = true, running = false;

  void queueReply(const dlpc::Message& m, bool error, const Bytes& data) {
    Bytes stream{static_cast<uint8_t>((m.read ? 0x80 : 0x00) | 0x40 | (error ? 0x20 : 0x00)),
                 m.sequence, static_cast<uint8_t>(data.size() & 0xFF),
                 static_cast<uint8_t>(data.size() >> 8)};
    stream.insert(stream.end(), data.begin(), data.end());
    for (size_t at = 0; at < stream.size(); at += 64) {
      dlpc::Report r{};
      std::memcpy(r.data(), stream.data() + at, std::min<size_t>(64, stream.size() - at));
      replies.push_back(r);
    }
  }

  // A report from the host: reassemble; a complete message gets its reply queued.
  void onReport(const uint8_t* report) {
    partial.insert(partial.end(), report, report + 64);
    const size_t length = partial[2] | (partial[3] << 8);
    if (partial.size() < 4 + length) return;
    dlpc::Message m;
    m.read = partial[0] & 0x80;
    m.replyRequested = partial[0] & 0x40;
    m.sequence = partial[1];
    m.command = static_cast<uint16_t>(partial[4] | (partial[5] << 8));
    m.data.assign(partial.begin() + 6, partial.begin() + 4 + static_cast<std::ptrdiff_t>(length));
    partial.clear();
    received.push_back(m);
    if (!m.replyRequested) return;
    if (fault == Fault::StaleReply) {
      dlpc::Message stale = m;
      stale.sequence = static_cast<uint8_t>(m.sequence + 100);
      queueReply(stale, false, {});
    }
    switch (m.command) {
      case dlpc::kFirmwareVersion:  // application 7.1.2, API 5.0.1, config 1.0.0, sequencer 0.3.0
        queueReply(m, false, {0x02, 0x00, 0x01, 0x07, 0x01, 0x00, 0x00, 0x05, 0x00, 0x00, 0x00,
                              0x01, 0x00, 0x00, 0x03, 0x00});
        break;
      case dlpc::kHardwareStatus:
        queueReply(m, false, {0x01});
        break;
      case dlpc::kMainStatus:
        queueReply(m, false,
                   {static_cast<uint8_t>((sourceLocked ? 0x08 : 0x00) | (running ? 0x02 : 0x00))});
        break;
      case dlpc::kPatternStartStop:
        if (!m.data.empty()) running = m.data[0] == 2 && sequencerStarts;
        queueReply(m, fault == Fault::ErrorFlag, {});
        break;
      case dlpc::kPowerMode: case dlpc::kDisplayMode:
      case dlpc::kPatternLutDefinition: case dlpc::kPatternLutConfiguration:
      case dlpc::kInitPatternBmpLoad: case dlpc::kPatternBmpLoad:
        queueReply(m, fault == Fault::ErrorFlag, {});
        break;
      default:  // "command not found": the error flag
        queueReply(m, true, {});
    }
  }
};

FakeDlpc900* gFake = nullptr;

// Writes status/length into the client's urb (and the reply into its buffer) and hands it back
// through the REAPURB argument, as the kernel does.
void reap(UMockdevIoctlClient* client, FakeDlpc900::Urb urb) {
  auto* u = reinterpret_cast<usbdevfs_urb*>(urb.urb->data);
  u->status = urb.status;
  u->actual_length = urb.actual;
  GError* error = nullptr;
  UMockdevIoctlData* slot =
      umockdev_ioctl_data_resolve(umockdev_ioctl_client_get_arg(client), 0, sizeof(void*), &error);
  if (!slot) {
    g_clear_error(&error);
    umockdev_ioctl_client_complete(client, -1, EFAULT);
    return;
  }
  umockdev_ioctl_data_set_ptr(slot, 0, urb.urb);
  umockdev_ioctl_client_complete(client, 0, 0);
  g_object_unref(urb.buffer);
  g_object_unref(urb.urb);
}

gboolean onIoctl(UMockdevIoctlBase*, UMockdevIoctlClient* client, gpointer) {
  FakeDlpc900& fake = *gFake;
  std::lock_guard<std::mutex> lock(fake.mutex);
  const unsigned long request = umockdev_ioctl_client_get_request(client);
  UMockdevIoctlData* arg = umockdev_ioctl_client_get_arg(client);
  GError* error = nullptr;
  auto fail = [&](int errnoValue) {
    g_clear_error(&error);
    umockdev_ioctl_client_complete(client, -1, errnoValue);
    return TRUE;
  };
  const bool reaping = request == USBDEVFS_REAPURBNDELAY || request == USBDEVFS_REAPURB;
  if (fake.unplugged && !(reaping && !fake.urbs.empty() && fake.urbs.front().done))
    return fail(ENODEV);
  if (request == USBDEVFS_GET_CAPABILITIES) {
    UMockdevIoctlData* caps = umockdev_ioctl_data_resolve(arg, 0, sizeof(uint32_t), &error);
    if (!caps) return fail(EFAULT);
    *reinterpret_cast<uint32_t*>(caps->data) = 0;
    umockdev_ioctl_client_complete(client, 0, 0);
    return TRUE;
  }
  if (request == USBDEVFS_GETDRIVER) {
    if (!fake.driverBound) return fail(ENODATA);
    UMockdevIoctlData* d = umockdev_ioctl_data_resolve(arg, 0, sizeof(usbdevfs_getdriver), &error);
    if (!d) return fail(EFAULT);
    std::strcpy(reinterpret_cast<usbdevfs_getdriver*>(d->data)->driver, "usbhid");
    umockdev_ioctl_client_complete(client, 0, 0);
    return TRUE;
  }
  if (request == USBDEVFS_IOCTL) {
    UMockdevIoctlData* d = umockdev_ioctl_data_resolve(arg, 0, sizeof(usbdevfs_ioctl), &error);
    if (!d) return fail(EFAULT);
    const auto* io = reinterpret_cast<usbdevfs_ioctl*>(d->data);
    if (io->ioctl_code == static_cast<int>(USBDEVFS_DISCONNECT)) {
      if (!fake.driverBound) return fail(ENODATA);
      fake.driverBound = false;
      ++fake.detaches;
    } else if (io->ioctl_code == static_cast<int>(USBDEVFS_CONNECT)) {
      fake.driverBound = true;
      ++fake.reattaches;
    } else {
      return fail(ENOTTY);
    }
    umockdev_ioctl_client_complete(client, 0, 0);
    return TRUE;
  }
  if (request == USBDEVFS_CLAIMINTERFACE || request == USBDEVFS_RELEASEINTERFACE) {
    if (request == USBDEVFS_CLAIMINTERFACE && fake.driverBound) return fail(EBUSY);
    fake.claimed = request == USBDEVFS_CLAIMINTERFACE;
    umockdev_ioctl_client_complete(client, 0, 0);
    return TRUE;
  }
  if (request == USBDEVFS_SUBMITURB) {
    UMockdevIoctlData* urbData = umockdev_ioctl_data_resolve(arg, 0, sizeof(usbdevfs_urb), &error);
    if (!urbData) return fail(EFAULT);
    auto* u = reinterpret_cast<usbdevfs_urb*>(urbData->data);
    if (u->type != USBDEVFS_URB_TYPE_INTERRUPT || u->buffer_length != 64) return fail(EINVAL);
    UMockdevIoctlData* buffer = umockdev_ioctl_data_resolve(
        urbData, offsetof(usbdevfs_urb, buffer), static_cast<gsize>(u->buffer_length), &error);
    if (!buffer) return fail(EFAULT);
    FakeDlpc900::Urb urb{static_cast<UMockdevIoctlData*>(g_object_ref(urbData)),
                         static_cast<UMockdevIoctlData*>(g_object_ref(buffer)),
                         (u->endpoint & 0x80) != 0};
    if (!urb.in) {
      fake.onReport(buffer->data);
      urb.done = true;
      urb.actual = 64;
    } else if (fake.fault == Fault::Stall) {
      urb.done = true;
      urb.status = -EPIPE;
    } else if (fake.fault == Fault::Disconnect) {
      urb.done = true;
      urb.status = -ESHUTDOWN;  // what the kernel gives pending URBs when the device goes
      fake.unplugged = true;
    } else if (fake.fault == Fault::Timeout || fake.replies.empty()) {
      // stays pending until DISCARDURB
    } else {
      const dlpc::Report r = fake.replies.front();
      fake.replies.pop_front();
      std::memcpy(buffer->data, r.data(), 64);
      urb.done = true;
      urb.actual = fake.fault == Fault::ShortReply ? 10 : 64;
    }
    fake.urbs.push_back(urb);
    umockdev_ioctl_client_complete(client, 0, 0);
    return TRUE;
  }
  if (reaping) {
    for (auto it = fake.urbs.begin(); it != fake.urbs.end(); ++it) {
      if (!it->done) continue;
      const FakeDlpc900::Urb urb = *it;
      fake.urbs.erase(it);
      reap(client, urb);
      return TRUE;
    }
    return fail(EAGAIN);
  }
  if (request == USBDEVFS_DISCARDURB) {
    const gulong target = *reinterpret_cast<gulong*>(arg->data);
    for (auto& urb : fake.urbs) {
      if (urb.urb->client_addr != target) continue;
      if (urb.done) return fail(EINVAL);
      urb.done = true;
      urb.status = -ENOENT;  // unlinked: libusb reports the transfer as cancelled / timed out
      umockdev_ioctl_client_complete(client, 0, 0);
      return TRUE;
    }
    return fail(EINVAL);
  }
  fake.unknownRequests.push_back(request);
  return fail(ENOTTY);
}

std::string dataFile(const char* name) {
  return std::string(HOLOCAST_TEST_DATA) + "/usb/" + name;
}

class UsbMock : public ::testing::Test {
 protected:
  void SetUp() override {
    testbed_ = umockdev_testbed_new();  // sets $UMOCKDEV_DIR, which the check below needs
    gFake = &fake_;
    if (!umockdev_in_mock_environment())
      GTEST_SKIP() << "not inside umockdev-wrapper (run this binary as its CTest does)";
  }
  void TearDown() override {
    if (handler_) g_object_unref(handler_);
    if (testbed_) g_object_unref(testbed_);
    gFake = nullptr;
  }
  void addDlpc900() {
    GError* error = nullptr;
    ASSERT_TRUE(umockdev_testbed_add_from_file(testbed_, dataFile("dlpc900.umockdev").c_str(),
                                               &error))
        << (error ? error->message : "");
    handler_ = umockdev_ioctl_base_new();
    g_signal_connect(handler_, "handle-ioctl", G_CALLBACK(onIoctl), nullptr);
    ASSERT_TRUE(umockdev_testbed_attach_ioctl(testbed_, kDevnode, handler_, &error))
        << (error ? error->message : "");
  }
  std::string expectDeviceError(const std::function<void()>& f) {
    try {
      f();
    } catch (const holocast::Error& e) {
      EXPECT_EQ(e.kind(), holocast::ErrorKind::Device) << e.what();
      const std::string what = e.what();
      EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
      return what;
    }
    ADD_FAILURE() << "no error";
    return {};
  }
  UMockdevTestbed* testbed_ = nullptr;
  UMockdevIoctlBase* handler_ = nullptr;
  FakeDlpc900 fake_;
};

bool contains(const std::string& text, const char* part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

TEST_F(UsbMock, EnumeratesTheDlpc900WithItsSysfsStrings) {
  addDlpc900();
  dev::UsbContext context;
  const auto devices = context.devices();
  const dev::UsbDeviceInfo* found = nullptr;
  for (const auto& d : devices)
    if (d.vendorId == 0x0451 && d.productId == 0xC900) found = &d;
  ASSERT_NE(found, nullptr) << devices.size() << " devices";
  EXPECT_EQ(found->bus, 1);
  EXPECT_EQ(found->address, 2);
  EXPECT_EQ(found->devnode(), kDevnode);
  EXPECT_EQ(found->portPath, "1-1");
  EXPECT_EQ(found->serial, "HC0001");
  EXPECT_EQ(found->product, "DLPC900");
  EXPECT_EQ(found->manufacturer, "Texas Instruments");
  ASSERT_NE(dev::findKnownUsbDevice(found->vendorId, found->productId), nullptr);
  EXPECT_STREQ(dev::findKnownUsbDevice(found->vendorId, found->productId)->profile, "dlpc900");
}

TEST_F(UsbMock, OpenDetachesUsbhidClaimsAndGivesItBack) {
  addDlpc900();
  dev::UsbContext context;
  {
    dev::UsbHidDevice hid(context, 0x0451, 0xC900, "", "DLPC900");
    std::lock_guard<std::mutex> lock(fake_.mutex);
    EXPECT_EQ(fake_.detaches, 1);
    EXPECT_TRUE(fake_.claimed);
    EXPECT_FALSE(fake_.driverBound);
  }
  std::lock_guard<std::mutex> lock(fake_.mutex);
  EXPECT_FALSE(fake_.claimed);
  EXPECT_EQ(fake_.reattaches, 1);
  EXPECT_TRUE(fake_.driverBound);
}

TEST_F(UsbMock, FirmwareVersionRoundTrip) {
  addDlpc900();
  dev::UsbContext context;
  dev::UsbHidDevice hid(context, 0x0451, 0xC900, "HC0001", "DLPC900");
  dev::Dlpc900Link link(hid, 1000);
  const auto reply = link.transact(dlpc::readFirmwareVersion(0));
  ASSERT_TRUE(reply);
  const auto version = dlpc::decodeFirmwareVersion(*reply);
  EXPECT_EQ(version.application.text(), "7.1.2");
  EXPECT_EQ(version.api.text(), "5.0.1");
  const auto status = link.transact(dlpc::readHardwareStatus(0));
  ASSERT_TRUE(status);
  EXPECT_TRUE(dlpc::decodeHardwareStatus(*status).initialized());
  std::lock_guard<std::mutex> lock(fake_.mutex);
  ASSERT_EQ(fake_.received.size(), 2u);
  EXPECT_EQ(fake_.received[0].command, 0x0205);
  EXPECT_TRUE(fake_.received[0].read);
  EXPECT_EQ(fake_.received[0].sequence, 0);
  EXPECT_EQ(fake_.received[1].command, 0x1A0A);
  EXPECT_EQ(fake_.received[1].sequence, 1);
  EXPECT_TRUE(fake_.unknownRequests.empty());
}

TEST_F(UsbMock, PatternUploadArrivesIntact) {
  addDlpc900();
  // A 96x40 image of 1-bit patterns in bits 0 and 1: stripes, a box and noise.
  const int w = 96, h = 40;
  Bytes rgb(static_cast<size_t>(3 * w * h), 0);
  uint32_t noise = 12345;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      noise = noise * 1103515245u + 12345u;
      uint8_t& low = rgb[3 * static_cast<size_t>(y * w + x) + 2];
      low = static_cast<uint8_t>(((x / 8) % 2) | ((y > 10 && y < 30 && x > 20 && x < 70) << 1));
      if (y > 34) low ^= static_cast<uint8_t>((noise >> 16) & 3);
    }
  const Bytes image = dev::encodePatternImage(rgb, w, h);
  std::vector<dlpc::Message> script;
  script.push_back(dlpc::patternStartStop(dlpc::PatternAction::Stop, 0));
  script.push_back(dlpc::setDisplayMode(dlpc::DisplayMode::OnTheFly, 0));
  for (int bit = 0; bit < 2; ++bit) {
    dlpc::PatternEntry e;
    e.patternIndex = static_cast<uint16_t>(bit);
    e.exposureMicroseconds = 10000;
    e.bitPosition = static_cast<uint8_t>(bit);
    script.push_back(dlpc::definePattern(e, 0));
  }
  script.push_back(dlpc::configurePatternLut(2, 0, 0));
  for (auto& m : dlpc::uploadPatternImage(0, image, 0)) script.push_back(m);
  script.push_back(dlpc::patternStartStop(dlpc::PatternAction::Start, 0));

  dev::UsbContext context;
  dev::UsbHidDevice hid(context, 0x0451, 0xC900, "", "DLPC900");
  dev::Dlpc900Link link(hid, 1000);
  // Every command is acknowledged but the 1A2B image chunks, which ask for no reply (as TI's
  // host sends them).
  for (const auto& m : script)
    ASSERT_EQ(link.transact(m).has_value(), m.command != dlpc::kPatternBmpLoad) << m.command;

  std::lock_guard<std::mutex> lock(fake_.mutex);
  ASSERT_EQ(fake_.received.size(), script.size());
  Bytes uploaded;
  for (size_t i = 0; i < script.size(); ++i) {
    EXPECT_EQ(fake_.received[i].command, script[i].command) << i;
    EXPECT_EQ(fake_.received[i].sequence, static_cast<uint8_t>(i)) << i;
    EXPECT_EQ(fake_.received[i].data, script[i].data) << i;
    if (script[i].command == dlpc::kPatternBmpLoad)
      uploaded.insert(uploaded.end(), fake_.received[i].data.begin() + 2,
                      fake_.received[i].data.end());
  }
  EXPECT_EQ(uploaded, image);
  // What arrived decodes to the pixels that were sent.
  ASSERT_GT(uploaded.size(), 48u);
  EXPECT_EQ(dev::erleDecode(std::span<const uint8_t>(uploaded).subspan(48), w, h), rgb);
}

TEST_F(UsbMock, TimeoutIsAClearErrorAndReturnsInTime) {
  addDlpc900();
  fake_.fault = Fault::Timeout;
  dev::UsbContext context;
  dev::UsbHidDevice hid(context, 0x0451, 0xC900, "", "DLPC900");
  dev::Dlpc900Link link(hid, 200);
  const auto start = std::chrono::steady_clock::now();
  const std::string what = expectDeviceError([&] { link.transact(dlpc::readFirmwareVersion(0)); });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_TRUE(contains(what, "did not respond within 200 ms")) << what;
  EXPECT_TRUE(contains(what, "reading the reply to Firmware Version")) << what;
  EXPECT_TRUE(contains(what, kDevnode)) << what;
  // It waited for the 200 ms it was given, and not for libusb's default or forever (the bound
  // leaves a loaded CI machine ten times the timeout).
  EXPECT_GE(seconds, 0.19);
  EXPECT_LT(seconds, 2.0);
}

TEST_F(UsbMock, StallIsAPipeError) {
  addDlpc900();
  fake_.fault = Fault::Stall;
  dev::UsbContext context;
  dev::UsbHidDevice hid(context, 0x0451, 0xC900, "", "DLPC900");
  dev::Dlpc900Link link(hid, 1000);
  const std::string what = expectDeviceError([&] { link.transact(dlpc::readFirmwareVersion(0)); });
  EXPECT_TRUE(contains(what, "stalled the endpoint")) << what;
}

TEST_F(UsbMock, ShortReplyIsAnError) {
  addDlpc900();
  fake_.fault = Fault::ShortReply;
  dev::UsbContext context;
  dev::UsbHidDevice hid(context, 0x0451, 0xC900, "", "DLPC900");
  dev::Dlpc900Link link(hid, 1000);
  const std::string what = expectDeviceError([&] { link.transact(dlpc::readFirmwareVersion(0)); });
  EXPECT_TRUE(contains(what, "sent 10 of 64 bytes")) << what;
  EXPECT_TRUE(contains(what, "short reply")) << what;
}

// The faults of the USB controller (ctest -L faults): unplugged mid-transfer and mid-stream.
class FaultsUsbMock : public UsbMock {};

TEST_F(FaultsUsbMock, DisconnectMidTransferSaysUnplugged) {
  addDlpc900();
  fake_.fault = Fault::Disconnect;
  dev::UsbContext context;
  {
    dev::UsbHidDevice hid(context, 0x0451, 0xC900, "", "DLPC900");
    dev::Dlpc900Link link(hid, 1000);
    const std::string what =
        expectDeviceError([&] { link.transact(dlpc::readFirmwareVersion(0)); });
    EXPECT_TRUE(contains(what, "was unplugged")) << what;
    // The next command finds the device gone at once.
    const std::string again =
        expectDeviceError([&] { link.transact(dlpc::readHardwareStatus(0)); });
    EXPECT_TRUE(contains(again, "was unplugged")) << again;
  }  // closing a vanished device does not throw
  std::lock_guard<std::mutex> lock(fake_.mutex);
  EXPECT_EQ(fake_.received.size(), 1u);
}

TEST_F(UsbMock, ErrorFlagNamesTheCommand) {
  addDlpc900();
  dev::UsbContext context;
  dev::UsbHidDevice hid(context, 0x0451, 0xC900, "", "DLPC900");
  dev::Dlpc900Link link(hid, 1000);
  dlpc::Message unknown;
  unknown.command = 0x1234;
  unknown.replyRequested = true;
  const std::string what = expectDeviceError([&] { link.transact(unknown); });
  EXPECT_TRUE(contains(what, "refused command 0x1234")) << what;
  fake_.fault = Fault::ErrorFlag;
  const std::string mode = expectDeviceError(
      [&] { link.transact(dlpc::setDisplayMode(dlpc::DisplayMode::OnTheFly, 0)); });
  EXPECT_TRUE(contains(mode, "refused Display Mode Selection")) << mode;
}

TEST_F(UsbMock, StaleReplyIsSkippedBySequence) {
  addDlpc900();
  fake_.fault = Fault::StaleReply;
  dev::UsbContext context;
  dev::UsbHidDevice hid(context, 0x0451, 0xC900, "", "DLPC900");
  dev::Dlpc900Link link(hid, 1000);
  const auto reply = link.transact(dlpc::readFirmwareVersion(0));
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->sequence, 0);
  EXPECT_EQ(dlpc::decodeFirmwareVersion(*reply).application.text(), "7.1.2");
}

TEST_F(UsbMock, WrongSerialIsAClearError) {
  addDlpc900();
  dev::UsbContext context;
  const std::string what = expectDeviceError(
      [&] { dev::UsbHidDevice hid(context, 0x0451, 0xC900, "NOPE", "DLPC900"); });
  EXPECT_TRUE(contains(what, "no DLPC900 (USB 0451:c900) with serial NOPE found")) << what;
  EXPECT_TRUE(contains(what, "HC0001")) << what;
}

TEST_F(UsbMock, NoDeviceAtAllIsAClearError) {
  // An empty testbed: no USB device whatsoever.
  std::string what;
  try {
    dev::UsbContext context;
    EXPECT_TRUE(context.devices().empty());
    dev::UsbHidDevice hid(context, 0x0451, 0xC900, "", "DLPC900");
    ADD_FAILURE() << "opened a device that is not there";
  } catch (const holocast::Error& e) {
    what = e.what();
  }
  EXPECT_TRUE(contains(what, "no DLPC900 (USB 0451:c900) found") ||
              contains(what, "libusb could not start"))
      << what;
}

TEST_F(UsbMock, PermissionDeniedNamesTheNodeAndTheUdevRule) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root, to drop to an unprivileged user";
  addDlpc900();
  // The node readable by root only; sysfs stays world-readable, as on a real system.
  gchar* root = umockdev_testbed_get_root_dir(testbed_);
  ASSERT_EQ(chmod(root, 0755), 0);
  const std::string node = std::string(root) + kDevnode;
  ASSERT_EQ(chmod(node.c_str(), 0600), 0);
  // umockdev's preload connects to the node's ioctl socket as the calling user; let it.
  const std::string socketDir = std::string(root) + "/ioctl";
  for (const char* sub : {"", "/dev", "/dev/bus", "/dev/bus/usb", "/dev/bus/usb/001"})
    chmod((socketDir + sub).c_str(), 0755);
  chmod((socketDir + kDevnode).c_str(), 0777);
  g_free(root);
  dev::UsbContext context;
  ASSERT_EQ(seteuid(65534), 0);  // nobody
  std::string what;
  try {
    dev::UsbHidDevice hid(context, 0x0451, 0xC900, "", "DLPC900");
  } catch (const holocast::Error& e) {
    what = e.what();
  }
  ASSERT_EQ(seteuid(0), 0);
  EXPECT_TRUE(contains(what, "no permission on /dev/bus/usb/001/002")) << what;
  EXPECT_TRUE(contains(what, "udev rule of README.md")) << what;
}

#ifdef HOLOCAST_CLI
// The command line, as a child process: it inherits the preload and the testbed, and its
// ioctls reach this process's fake.
namespace {
std::string runCli(const std::string& args, int& status) {
  const std::string command = std::string(HOLOCAST_CLI) + " " + args + " 2>&1";
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return out;
  char buffer[512];
  while (size_t n = fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
  status = pclose(pipe);
  return out;
}
}  // namespace

TEST_F(UsbMock, CliListsTheDlpc900) {
  addDlpc900();
  int status = -1;
  const std::string out = runCli("usb list", status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_TRUE(contains(out, "001  002  0451:c900 HC0001")) << out;
  EXPECT_TRUE(contains(out, "dlpc900")) << out;
  const std::string json = runCli("usb list --json", status);
  EXPECT_TRUE(contains(json, "\"serial\": \"HC0001\"")) << json;
}

TEST_F(UsbMock, CliSendsAndDecodesTheFirmwareVersion) {
  addDlpc900();
  int status = -1;
  const std::string out = runCli("usb send dlpc900 version --timeout 1s", status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_TRUE(contains(out, "application 7.1.2, API 5.0.1")) << out;
  fake_.fault = Fault::Timeout;
  const std::string timeout = runCli("usb send dlpc900 version --timeout 100ms", status);
  EXPECT_NE(status, 0) << timeout;
  EXPECT_TRUE(contains(timeout, "holocast: error: DLPC900 on /dev/bus/usb/001/002 did not "
                                "respond within 100 ms"))
      << timeout;
}

TEST_F(UsbMock, CliDecodesTheMainStatus) {
  addDlpc900();
  int status = -1;
  const std::string out = runCli("usb send dlpc900 main-status --timeout 1s", status);
  EXPECT_EQ(status, 0) << out;
  // The fake: source locked (bit 3), nothing started.
  EXPECT_TRUE(contains(out, "0x08: mirrors not parked, sequencer stopped, video running, "
                            "external source locked"))
      << out;
  const std::string json = runCli("usb send dlpc900 main-status --json --timeout 1s", status);
  EXPECT_EQ(status, 0) << json;
  EXPECT_TRUE(contains(json, "\"source_locked\": true")) << json;
  EXPECT_TRUE(contains(json, "\"sequencer_running\": false")) << json;
}
#endif

// --- the stream's sink and controller (device/dlpc900_sink.h) --------------------------------

namespace {

// A bitplane:4 frame (3 channels): 6 patterns of 4 bits, levels that vary per pixel and frame.
Bytes bitplaneFrame(int w, int h, int seed) {
  Bytes rgb(size_t(3 * w * h));
  for (size_t k = 0; k < rgb.size(); ++k) rgb[k] = static_cast<uint8_t>((k * 37 + size_t(seed) * 11) ^ (k >> 3));
  return rgb;
}

dev::Frame frameOf(const Bytes& rgb, int w, int h, uint64_t index) {
  dev::Frame f;
  f.index = index;
  f.width = w;
  f.height = h;
  f.channels = 3;
  f.pixels = rgb;
  return f;
}

}  // namespace

TEST_F(UsbMock, SinkStreamsFramesAsOnTheFlyPatterns) {
  addDlpc900();
  const int w = 64, h = 32;
  dev::Dlpc900SinkOptions options;
  options.patternBits = 4;
  dev::Dlpc900Sink sink(options);
  EXPECT_EQ(sink.slots(), 6);
  EXPECT_EQ(sink.exposureMicroseconds(), 2777u);  // 1/60 s over 6 patterns
  sink.open(w, h);
  const Bytes first = bitplaneFrame(w, h, 1), second = bitplaneFrame(w, h, 2);
  sink.present(frameOf(first, w, h, 0));
  std::vector<dlpc::Message> afterFirst;
  {
    std::lock_guard<std::mutex> lock(fake_.mutex);
    afterFirst = fake_.received;
  }
  sink.present(frameOf(second, w, h, 1));
  sink.close();
  std::lock_guard<std::mutex> lock(fake_.mutex);
  const auto& got = fake_.received;
  // First frame: stop, on-the-fly mode, 6 pattern entries, the LUT, the image, start.
  ASSERT_GE(afterFirst.size(), 11u);
  EXPECT_EQ(afterFirst[0].command, dlpc::kPatternStartStop);
  EXPECT_EQ(afterFirst[0].data, Bytes{0x00});
  EXPECT_EQ(afterFirst[1].command, dlpc::kDisplayMode);
  EXPECT_EQ(afterFirst[1].data, Bytes{0x03});
  for (int k = 0; k < 6; ++k) {
    const dlpc::Message& m = afterFirst[size_t(2 + k)];
    ASSERT_EQ(m.command, dlpc::kPatternLutDefinition) << k;
    dlpc::PatternEntry e;
    e.patternIndex = uint16_t(k);
    e.exposureMicroseconds = 2777;
    e.bitDepth = 4;
    e.bitPosition = uint8_t(4 * k);
    const auto packed = dlpc::packPatternEntry(e);
    EXPECT_EQ(m.data, Bytes(packed.begin(), packed.end())) << k;
  }
  EXPECT_EQ(afterFirst[8].command, dlpc::kPatternLutConfiguration);
  EXPECT_EQ(afterFirst[9].command, dlpc::kInitPatternBmpLoad);
  EXPECT_EQ(afterFirst.back().command, dlpc::kPatternStartStop);
  EXPECT_EQ(afterFirst.back().data, Bytes{0x02});
  // Each frame's image arrives whole and decodes to the frame's bits in DLPC900 bit positions.
  auto uploads = [](const std::vector<dlpc::Message>& messages) {
    std::vector<Bytes> images;
    for (const auto& m : messages) {
      if (m.command == dlpc::kInitPatternBmpLoad) images.emplace_back();
      if (m.command == dlpc::kPatternBmpLoad && !images.empty())
        images.back().insert(images.back().end(), m.data.begin() + 2, m.data.end());
    }
    return images;
  };
  const std::vector<Bytes> images = uploads(got);
  ASSERT_EQ(images.size(), 2u);
  const Bytes decoded = dev::erleDecode(std::span<const uint8_t>(images[1]).subspan(48), w, h);
  EXPECT_EQ(decoded, dev::Dlpc900Sink::patternImage(frameOf(second, w, h, 1)));
  // The image's bytes are bit positions 23..16 (blue), 15..8 (red), 7..0 (green).
  EXPECT_EQ(decoded[0], second[2]);
  EXPECT_EQ(decoded[1], second[0]);
  EXPECT_EQ(decoded[2], second[1]);
  // The second frame does not redefine the LUT: stop, upload, start; close stops.
  size_t definitions = 0;
  for (const auto& m : got) definitions += m.command == dlpc::kPatternLutDefinition;
  EXPECT_EQ(definitions, 6u);
  EXPECT_EQ(got.back().command, dlpc::kPatternStartStop);
  EXPECT_EQ(got.back().data, Bytes{0x00});
}

TEST_F(FaultsUsbMock, SinkUnpluggedMidStreamIsSinkGone) {
  addDlpc900();
  dev::Dlpc900SinkOptions options;
  options.patternBits = 8;
  dev::Dlpc900Sink sink(options);
  sink.open(16, 8);
  const Bytes gray(16 * 8, 77);
  dev::Frame f;
  f.width = 16;
  f.height = 8;
  f.pixels = gray;
  sink.present(f);
  fake_.fault = Fault::Disconnect;
  try {
    sink.present(f);
    ADD_FAILURE() << "no error after the unplug";
  } catch (const dev::SinkGone& e) {
    EXPECT_TRUE(contains(e.what(), "unplugged")) << e.what();
  }
  sink.close();  // does not throw on a vanished device
}

TEST_F(UsbMock, VideoPatternControlSetsTheModeAndATriggerPerPattern) {
  addDlpc900();
  {
    dev::Dlpc900SinkOptions options;
    options.patternBits = 1;
    options.exposure = 500;
    dev::Dlpc900VideoPatternControl control(options);
  }
  std::lock_guard<std::mutex> lock(fake_.mutex);
  const auto& got = fake_.received;
  // stop, video mode, main status (locked), video-pattern mode, 24 entries, LUT, start, main
  // status (running), and the stop when the control ends.
  ASSERT_EQ(got.size(), 1u + 1u + 1u + 1u + 24u + 1u + 1u + 1u + 1u);
  EXPECT_EQ(got[1].command, dlpc::kDisplayMode);
  EXPECT_EQ(got[1].data, Bytes{0x00});  // video first: video-pattern needs a locked source
  EXPECT_EQ(got[2].command, dlpc::kMainStatus);
  EXPECT_EQ(got[3].command, dlpc::kDisplayMode);
  EXPECT_EQ(got[3].data, Bytes{0x02});  // video-pattern
  for (int k = 0; k < 24; ++k) {
    dlpc::PatternEntry e;
    e.patternIndex = uint16_t(k);
    e.exposureMicroseconds = 500;
    e.bitDepth = 1;
    e.waitForTrigger = k == 0;
    e.disableTrigger2 = false;
    e.bitPosition = uint8_t(k);
    const auto packed = dlpc::packPatternEntry(e);
    EXPECT_EQ(got[size_t(4 + k)].data, Bytes(packed.begin(), packed.end())) << k;
  }
  EXPECT_EQ(got[28].command, dlpc::kPatternLutConfiguration);
  EXPECT_EQ(got[29].data, Bytes{0x02});  // started
  EXPECT_EQ(got[30].command, dlpc::kMainStatus);
  EXPECT_EQ(got[31].data, Bytes{0x00});  // stopped when the control ends
}

TEST_F(UsbMock, VideoPatternControlSaysWhenTheVideoInputDoesNotLockOrTheSequenceDoesNotRun) {
  addDlpc900();
  dev::Dlpc900SinkOptions options;
  options.patternBits = 4;
  options.sourceLockTimeoutMs = 200;
  options.sequenceStartTimeoutMs = 200;
  {
    std::lock_guard<std::mutex> lock(fake_.mutex);
    fake_.sourceLocked = false;
  }
  std::string what = expectDeviceError([&] { dev::Dlpc900VideoPatternControl control(options); });
  EXPECT_TRUE(contains(what, "locked onto no video source in 200 ms")) << what;
  EXPECT_TRUE(contains(what, "external source not locked")) << what;
  {
    std::lock_guard<std::mutex> lock(fake_.mutex);
    // It polled for the lock and never switched to video-pattern mode.
    size_t polls = 0;
    for (const auto& m : fake_.received) {
      polls += m.command == dlpc::kMainStatus;
      EXPECT_FALSE(m.command == dlpc::kDisplayMode && m.data == Bytes{0x02});
    }
    EXPECT_GE(polls, 2u);
    fake_.sourceLocked = true;
    fake_.sequencerStarts = false;
    fake_.received.clear();
  }
  what = expectDeviceError([&] { dev::Dlpc900VideoPatternControl control(options); });
  EXPECT_TRUE(contains(what, "pattern sequence did not start in 200 ms")) << what;
  EXPECT_TRUE(contains(what, "sequencer stopped")) << what;
  EXPECT_TRUE(contains(what, "hardware status: initialized")) << what;
}

TEST_F(UsbMock, SinkWithoutADeviceIsAClearError) {
  dev::Dlpc900Sink sink({});
  const std::string what = expectDeviceError([&] { sink.open(16, 8); });
  EXPECT_TRUE(contains(what, "DLPC900")) << what;
}

#ifdef HOLOCAST_CLI
TEST_F(UsbMock, StreamSendsEveryFrameToTheControllerAsPatterns) {
  // The whole chain: holocast stream, the bitplane encoding on the Vulkan device, ERLE, USB.
  addDlpc900();
  const std::string scene = std::string(HOLOCAST_TEST_DATA) + "/gltf-samples/BoxAnimated/BoxAnimated.gltf";
  int status = -1;
  const std::string out = runCli("stream '" + scene + "' --sink usb:dlpc900 --frames 3 --fps 10 --size 32x24 "
                                 "--theta-step 0.2deg --fit 20mm --packing bitplane:4 --pattern-exposure 700us",
                                 status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_TRUE(contains(out, "3 frames in")) << out;
  std::lock_guard<std::mutex> lock(fake_.mutex);
  size_t uploads = 0, definitions = 0;
  for (const auto& m : fake_.received) {
    uploads += m.command == dlpc::kInitPatternBmpLoad;
    if (m.command == dlpc::kPatternLutDefinition) {
      ++definitions;
      // 700 us, 4 bits: bytes 2..4 the exposure, byte 5 bits 3:1 the depth - 1.
      EXPECT_EQ(m.data[2] | (m.data[3] << 8) | (m.data[4] << 16), 700);
      EXPECT_EQ((m.data[5] >> 1) & 7, 3);
    }
  }
  EXPECT_EQ(uploads, 3u);      // one image per frame
  EXPECT_EQ(definitions, 6u);  // 24 / 4 patterns, defined once
}
#endif

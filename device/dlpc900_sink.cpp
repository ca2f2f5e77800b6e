#include "holocast/device/dlpc900_sink.h"

#include <chrono>
#include <cmath>
#include <thread>

#include "holocast/device/dlpc900.h"
#include "holocast/device/erle.h"
#include "holocast/device/usb.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/text.h"

namespace holocast::device {

namespace dlpc = dlpc900;

struct Dlpc900Sink::Impl {
  UsbContext context;
  std::unique_ptr<UsbHidDevice> hid;
  std::unique_ptr<Dlpc900Link> link;
  bool configured = false;
};

Dlpc900Sink::Dlpc900Sink(Dlpc900SinkOptions options) : options_(std::move(options)) {
  if (options_.patternBits < 1 || options_.patternBits > 8 || 24 % options_.patternBits != 0)
    throwUsage("--sink usb:dlpc900: " + std::to_string(options_.patternBits) +
               " bits per pattern (1, 2, 3, 4, 6 or 8, from --packing bitplane:B)");
}

Dlpc900Sink::~Dlpc900Sink() = default;

uint32_t Dlpc900Sink::exposureMicroseconds() const {
  if (options_.exposure > 0) return options_.exposure;
  return uint32_t(std::floor(1e6 / (60.0 * slots())));
}

std::vector<uint8_t> Dlpc900Sink::patternImage(const Frame& frame) {
  const size_t pixels = size_t(frame.width) * size_t(frame.height);
  if (frame.pixels.size() != pixels * size_t(frame.channels) ||
      (frame.channels != 1 && frame.channels != 3))
    throw Error(ErrorKind::Internal, "usb:dlpc900: frame " + std::to_string(frame.index) +
                                         " has " + std::to_string(frame.pixels.size()) + " bytes for " +
                                         std::to_string(frame.width) + "x" +
                                         std::to_string(frame.height) + "x" +
                                         std::to_string(frame.channels));
  std::vector<uint8_t> image(pixels * 3);
  const uint8_t* src = frame.pixels.data();
  for (size_t k = 0; k < pixels; ++k) {
    // Bit positions 23..16 = blue, 15..8 = red, 7..0 = green.
    const uint8_t r = frame.channels == 3 ? src[3 * k] : 0;
    const uint8_t g = frame.channels == 3 ? src[3 * k + 1] : src[k];
    const uint8_t b = frame.channels == 3 ? src[3 * k + 2] : 0;
    image[3 * k] = b;
    image[3 * k + 1] = r;
    image[3 * k + 2] = g;
  }
  return image;
}

void Dlpc900Sink::open(int width, int height) {
  if (impl_) throw Error(ErrorKind::Internal, "usb:dlpc900: open() twice");
  if (width < 1 || height < 1) throw Error(ErrorKind::Internal, "usb:dlpc900: empty frame size");
  auto impl = std::make_unique<Impl>();
  impl->hid = std::make_unique<UsbHidDevice>(impl->context, 0x0451, 0xC900, options_.serial, "DLPC900");
  impl->link = std::make_unique<Dlpc900Link>(*impl->hid, options_.timeoutMs);
  width_ = width;
  height_ = height;
  impl_ = std::move(impl);
}

void Dlpc900Sink::present(const Frame& frame) {
  if (!impl_) throw Error(ErrorKind::Internal, "usb:dlpc900: present() before open()");
  if (frame.width != width_ || frame.height != height_)
    throw Error(ErrorKind::Internal, "usb:dlpc900: frame of another size");
  const std::vector<uint8_t> image = encodePatternImage(patternImage(frame), width_, height_);
  try {
    Dlpc900Link& link = *impl_->link;
    link.transact(dlpc::patternStartStop(dlpc::PatternAction::Stop, 0));
    if (!impl_->configured) {
      link.transact(dlpc::setDisplayMode(dlpc::DisplayMode::OnTheFly, 0));
      for (int k = 0; k < slots(); ++k) {
        dlpc::PatternEntry e;
        e.patternIndex = uint16_t(k);
        e.exposureMicroseconds = exposureMicroseconds();
        e.bitDepth = options_.patternBits;
        e.imageIndex = 0;
        e.bitPosition = uint8_t(k * options_.patternBits);
        link.transact(dlpc::definePattern(e, 0));
      }
      link.transact(dlpc::configurePatternLut(uint16_t(slots()), 0, 0));
      impl_->configured = true;
    }
    for (dlpc::Message& m : dlpc::uploadPatternImage(0, image, 0)) link.transact(std::move(m));
    link.transact(dlpc::patternStartStop(dlpc::PatternAction::Start, 0));
  } catch (const SinkGone&) {
    throw;
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.find("unplugged") != std::string::npos) throw SinkGone(what);
    throw;
  }
}

void Dlpc900Sink::close() {
  if (!impl_) return;
  // Leave the controller showing nothing new: stop the sequence if it is still there.
  try {
    impl_->link->transact(dlpc::patternStartStop(dlpc::PatternAction::Stop, 0));
  } catch (const Error&) {
  }
  impl_.reset();
}

std::string Dlpc900Sink::describe() const {
  return "usb:dlpc900" + (options_.serial.empty() ? std::string() : ":" + options_.serial) + " (" +
         std::to_string(slots()) + " patterns of " + std::to_string(options_.patternBits) + " bits)";
}

struct Dlpc900VideoPatternControl::Impl {
  UsbContext context;
  std::unique_ptr<UsbHidDevice> hid;
  std::unique_ptr<Dlpc900Link> link;
};

namespace {

// Reads the main status until `ready` holds or `timeoutMs` passes; returns the last status.
dlpc::MainStatus waitForMainStatus(Dlpc900Link& link, int timeoutMs,
                                   bool (dlpc::MainStatus::*ready)() const) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeoutMs);
  for (;;) {
    const auto reply = link.transact(dlpc::readMainStatus(0));
    if (!reply) throw Error(ErrorKind::Internal, "DLPC900: a status read got no reply");
    const dlpc::MainStatus status = dlpc::decodeMainStatus(*reply);
    if ((status.*ready)() || std::chrono::steady_clock::now() >= deadline) return status;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

}  // namespace

Dlpc900VideoPatternControl::Dlpc900VideoPatternControl(Dlpc900SinkOptions options)
    : impl_(std::make_unique<Impl>()) {
  if (options.patternBits < 1 || options.patternBits > 8 || 24 % options.patternBits != 0)
    throwUsage("--control usb:dlpc900: " + std::to_string(options.patternBits) +
               " bits per pattern (1, 2, 3, 4, 6 or 8, from --packing bitplane:B)");
  const int slots = 24 / options.patternBits;
  const uint32_t exposure =
      options.exposure > 0 ? options.exposure : uint32_t(std::floor(1e6 / (60.0 * slots)));
  impl_->hid = std::make_unique<UsbHidDevice>(impl_->context, 0x0451, 0xC900, options.serial, "DLPC900");
  impl_->link = std::make_unique<Dlpc900Link>(*impl_->hid, options.timeoutMs);
  Dlpc900Link& link = *impl_->link;
  link.transact(dlpc::patternStartStop(dlpc::PatternAction::Stop, 0));
  // Video-pattern mode needs a locked video input: switch through video mode and wait for it.
  link.transact(dlpc::setDisplayMode(dlpc::DisplayMode::Video, 0));
  const dlpc::MainStatus locked =
      waitForMainStatus(link, options.sourceLockTimeoutMs, &dlpc::MainStatus::sourceLocked);
  if (!locked.sourceLocked())
    throw Error(ErrorKind::Device,
                concat("--control usb:dlpc900: the DLPC900 locked onto no video source in ",
                       std::to_string(options.sourceLockTimeoutMs), " ms (main status: ",
                       locked.text(),
                       "): connect the display the stream drives to its HDMI or DisplayPort "
                       "input, at the controller's native mode"));
  link.transact(dlpc::setDisplayMode(dlpc::DisplayMode::VideoPattern, 0));
  for (int k = 0; k < slots; ++k) {
    dlpc::PatternEntry e;
    e.patternIndex = uint16_t(k);
    e.exposureMicroseconds = exposure;
    e.bitDepth = options.patternBits;
    e.waitForTrigger = k == 0;  // each video frame starts the sequence at its VSYNC
    e.disableTrigger2 = false;  // trigger 2 out on every pattern
    e.imageIndex = 0;
    e.bitPosition = uint8_t(k * options.patternBits);
    link.transact(dlpc::definePattern(e, 0));
  }
  link.transact(dlpc::configurePatternLut(uint16_t(slots), 0, 0));
  link.transact(dlpc::patternStartStop(dlpc::PatternAction::Start, 0));
  const dlpc::MainStatus running =
      waitForMainStatus(link, options.sequenceStartTimeoutMs, &dlpc::MainStatus::sequencerRunning);
  if (!running.sequencerRunning()) {
    std::string hardware;
    try {
      if (auto reply = link.transact(dlpc::readHardwareStatus(0)))
        hardware = concat("; hardware status: ", dlpc::decodeHardwareStatus(*reply).text());
    } catch (const Error&) {
    }
    throw Error(ErrorKind::Device,
                concat("--control usb:dlpc900: the pattern sequence did not start in ",
                       std::to_string(options.sequenceStartTimeoutMs), " ms (main status: ",
                       running.text(), hardware, ")"));
  }
}

Dlpc900VideoPatternControl::~Dlpc900VideoPatternControl() {
  try {
    if (impl_ && impl_->link) impl_->link->transact(dlpc::patternStartStop(dlpc::PatternAction::Stop, 0));
  } catch (const Error&) {
  }
}

}  // namespace holocast::device

// Sink usb:dlpc900[:SERIAL]: every frame goes to a TI DLPC900 controller (DLP
// LightCrafter 6500/9000, TI's phase light modulator) as an on-the-fly pattern image over USB.
//
// A frame becomes one 24-bit pattern image (image index 0, ERLE-compressed: device/erle.h) shown
// as `slots` patterns of `patternBits` bits each: pattern k is bit positions k·B .. k·B+B−1 of
// the image. Bit positions follow the DLPC900's numbering (0..7 green, 8..15 red, 16..23 blue),
// which is the order of cgh/slm_encoding.h's bitplane packing, so a `--packing bitplane:B`
// frame (3 channels) is sent as it is: its R, G, B bytes go to bit positions 15..8, 7..0, 23..16;
// so is a `plm` frame (TI's PLM: the memory-cell image, 24 binary patterns, patternBits 1).
// A gray frame (1 channel) is one 8-bit pattern in bit positions 0..7 (green).
// The controller is put in on-the-fly mode and its pattern LUT defined at the first frame; each
// frame then stops the sequence, uploads the image and starts it again (repeating until the
// next frame). Exposure per pattern: `exposure` (µs), or 0 for 1/(60 Hz · slots).
// Faults: the controller unplugged mid-stream is SinkGone; timeouts, stalls and error replies
// are Error(Device) naming the command (device/usb.h); a missing device or no permission is an
// Error(Device) at open() that says so (README: the udev rule).
// Thread safety: see device/sink.h.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "holocast/device/sink.h"

namespace holocast::device {

struct Dlpc900SinkOptions {
  std::string serial;         // empty: the only DLPC900 connected
  int patternBits = 1;        // B: bits per pattern, 1..8 (24/B patterns per 24-bit frame)
  uint32_t exposure = 0;      // µs per pattern; 0: 1/(60 Hz · slots)
  int timeoutMs = 1000;       // per USB report
  // --control: how long to wait for the controller to lock onto the video input, and for its
  // pattern sequence to run after the start command (main status bits 3 and 1).
  int sourceLockTimeoutMs = 5000;
  int sequenceStartTimeoutMs = 2000;
};

class Dlpc900Sink : public FrameSink {
 public:
  explicit Dlpc900Sink(Dlpc900SinkOptions options);
  ~Dlpc900Sink() override;
  void open(int width, int height) override;
  void present(const Frame& frame) override;
  void close() override;
  std::string describe() const override;

  // The 24-bit image of a frame in the order device/erle.h's encodePatternImage takes (per pixel
  // bytes for bit positions 23..16, 15..8, 7..0), as described above. Pure: for tests.
  static std::vector<uint8_t> patternImage(const Frame& frame);
  int slots() const { return 24 / options_.patternBits; }
  uint32_t exposureMicroseconds() const;

 private:
  struct Impl;
  Dlpc900SinkOptions options_;
  std::unique_ptr<Impl> impl_;
  int width_ = 0, height_ = 0;
};

// --control usb:dlpc900[:SERIAL] for a display sink: the DLPC900 takes the frames over its video
// input (the display sink) and shows each 24-bit frame as `24/B` patterns of B bits (video-
// pattern mode): pattern k is bit positions k·B .. k·B+B−1 of the frame, the first waits for the
// frame's VSYNC trigger, and every pattern drives trigger output 2 (a trigger per bitplane, for a
// camera or a laser shutter). Construction configures and starts it, in the order TI's GUI and
// slmsuite use: stop, video mode, wait until the main status says the external source is locked
// (the computer's output to it must be active: the SLM's monitor enabled at the controller's
// native mode; the stream opens its display sink before the control), video-pattern mode, the LUT
// entries, the LUT configuration, start, and wait until the main status says the sequencer runs.
// Destruction stops the sequence. Errors as the sink's; a source that does not lock, or a
// sequence that does not start, within its timeout is Error(Device) with the main status in
// words.
class Dlpc900VideoPatternControl {
 public:
  explicit Dlpc900VideoPatternControl(Dlpc900SinkOptions options);
  ~Dlpc900VideoPatternControl();
  Dlpc900VideoPatternControl(const Dlpc900VideoPatternControl&) = delete;
  Dlpc900VideoPatternControl& operator=(const Dlpc900VideoPatternControl&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace holocast::device

// Frame sinks: where the 8-bit frames of a running hologram go (files, nothing; a display and a
// USB SLM come with their own layers). makeSink parses the --sink spec.
//
// Protocol: open(width, height) once, present() per frame (frames of that size), close() once;
// close() finishes the output (FilesSink writes its manifest then). Errors are holocast::Error;
// a sink that can no longer show anything (its window closed, its monitor or device gone)
// throws SinkGone from present() or poll(), and close() after that is still safe.
// Thread safety: open(), poll() and close() are called on the thread that runs the loop (a
// window system wants its events there); present() may be called on another thread, one call
// at a time, never at the same time as open() or close(); poll() may overlap present().
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "holocast/cgh/error.h"

namespace holocast::device {

struct Frame {
  uint64_t index = 0;
  double time = 0;  // seconds (scene time)
  int width = 0, height = 0;
  // What the device takes: width·height·channels bytes, row-major, row 0 at the top; channels 1
  // (gray levels) or 3 (R, G, B: a packing of cgh/slm_encoding.h).
  int channels = 1;
  std::span<const uint8_t> pixels;
  uint32_t stride = 1, offsetA = 0, offsetB = 0;
};

// The sink can show nothing more (the loop stops with this message and its summary).
class SinkGone : public Error {
 public:
  explicit SinkGone(const std::string& message) : Error(ErrorKind::Device, message) {}
};

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void open(int width, int height) = 0;
  virtual void present(const Frame& frame) = 0;
  // Between frames, on the loop's thread: window-system events and the like.
  virtual void poll() {}
  virtual void close() = 0;
  virtual std::string describe() const = 0;
  // Frames this sink received but could not show (e.g. a swapchain that had to be rebuilt).
  virtual uint64_t dropped() const { return 0; }
};

// Writes DIR/frame-000000.png, ... (8-bit gray or RGB as the frame's channels, named by frame
// index) and at close() DIR/manifest.json: {"width", "height", "channels", "frames": [{"index",
// "time_s", "file", "xxh3" (XXH3-64 of the frame's bytes, 16 hex digits), "stride", "offset":
// [a, b]}]}. Every frame must have the first frame's channels. DIR is created if missing.
// A frame whose size differs from open()'s, or present() before open(), is Error(Internal).
// keep > 0 (files:DIR:keep=K) keeps only the last K frames: each frame written removes the one
// K before it. Every file is written to a temporary and renamed (no partial frame or manifest,
// ever), and the manifest lists exactly the frames of this stream on disk. open() removes an
// older manifest.json, which would describe frames this stream overwrites: while a stream runs
// DIR has none. A frame that cannot be written (the disk full) or removed is SinkGone naming the
// file and the reason; the frames before it stay, and close() lists them.
class FilesSink : public FrameSink {
 public:
  explicit FilesSink(std::string dir, size_t keep = 0);
  void open(int width, int height) override;
  void present(const Frame& frame) override;
  void close() override;
  std::string describe() const override;
  size_t keep() const { return keep_; }

 private:
  struct Entry {
    uint64_t index;
    double time;
    uint64_t hash;
    uint32_t stride, offsetA, offsetB;
  };
  std::string path(uint64_t index) const;
  std::string dir_;
  size_t keep_ = 0;
  int width_ = 0, height_ = 0, channels_ = 0;
  bool open_ = false;
  std::deque<Entry> entries_;  // oldest first; the frames on disk
  std::string failure_;        // why present() gave up, for close()'s message
};

// Discards frames, counting them and their bytes (benchmarks).
class NullSink : public FrameSink {
 public:
  void open(int width, int height) override;
  void present(const Frame& frame) override;
  void close() override {}
  std::string describe() const override;
  uint64_t frames() const { return frames_; }
  uint64_t bytes() const { return bytes_; }

 private:
  int width_ = 0, height_ = 0;
  uint64_t frames_ = 0, bytes_ = 0;
};

// XXH3-64 of bytes as 16 lowercase hex digits.
std::string hashHex(std::span<const uint8_t> bytes);

struct SinkOptions {
  bool allowPrimary = false;  // --allow-primary: the display sink may cover the primary monitor
  bool validation = false;    // Vulkan validation layer on a sink's own Vulkan instance
  int patternBits = 8;        // usb:dlpc900: bits per pattern (the packing's B; gray8: 8)
  uint32_t patternExposureMicroseconds = 0;  // usb:dlpc900: 0 = 1/(60 Hz · patterns)
};

// "display[:MONITOR]" (device/display.h), "usb:dlpc900[:SERIAL]" (device/dlpc900_sink.h),
// "files:DIR", "files:DIR:keep=K" (K >= 1: the last K frames) or "null". Anything else:
// Error(Usage) listing the specs. The last ":keep=" of a files spec is the option (what follows
// must be the count); a DIR without one is taken as it is.
std::unique_ptr<FrameSink> makeSink(const std::string& spec, const SinkOptions& options = {});

}  // namespace holocast::device

// The streaming engine's frame loop: clock -> pose -> refit -> upload -> hologram pass
// -> encode -> sinks, frame after frame, on one Vulkan device or on the CPU fast path (the
// default where the only Vulkan device is a CPU one: runtime/engine/hologram_stage.h).
//
// Two frames in flight: while the device computes frame n (its hologram and kinoform, the field
// staying on the device: gpu::HologramPass::accumulate, gpu::KinoformEncoder), one CPU thread
// poses and refits the scene for frame n+1 and another hands frame n-1's 8-bit levels to the
// sinks. Only the upload of frame n+1 waits for frame n's device work to end. Frames come out in
// order and their content does not depend on the overlap.
//
// Clock: fixed step (fps > 0: frame k is at t0 + k/fps, what record and replay use) or the wall
// clock (fps = 0: a frame is posed at the time since the start when its posing begins).
// Quality (spec §6): each frame is computed at the current stride; while the scene is still the
// loop steps through the s² offsets (row-major) and shows the running mean, which after s² frames
// is the full-quality field; it starts over the moment anything moves or the stride changes.
// With targetFps > 0 the stride is chosen by a StrideController from the measured device time,
// starting sparse (about 8 x 8 rays a sample) and densifying while the rate holds.
// Once converged, the frame shown does not change: nothing is computed or encoded until the
// scene moves (the sinks still get every frame).
// Stops: after `frames` frames, after `duration` of scene time, when *stop becomes true (Ctrl-C),
// when the control callback returns false, or when a sink reports it is gone (SinkGone: the
// display window closed, the monitor unplugged). A sink error ends the loop with the summary
// so far (StreamSummary::stopReason) rather than an exception; other errors are thrown.
// Ownership: FrameLoop borrows the scene, the context and the sinks (opened and closed by each
// run()); it owns the device passes, the frame buffers and its two threads, made once and reused
// by every frame and every run(), so a frame allocates nothing of the loop's own after the
// first (the encoders' read-back aside: gpu::KinoformEncoder::encode returns a new vector).
// Threads: two persistent workers (posing, presenting), started by the constructor and joined
// by the destructor; a frame hands each its job and waits for it (a mutex and a condition
// variable, no thread made per frame). An exception on either worker is rethrown by run() on
// the calling thread, after both have finished their part of the frame.
// Memory: nothing a stream keeps grows with its length: StreamSummary has running aggregates over
// all frames and only the last StreamSettings::history FrameInfos (a ring); callers that need
// every frame (record, replay) take them from onFrame.
// Thread safety: run() must be called from one thread, one run at a time; the control callback
// runs on the posing thread, onFrame and status on the calling thread.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "holocast/anim/animated_scene.h"
#include "holocast/device/sink.h"
#include "holocast/cgh/slm_encoding.h"
#include "holocast/gpu/hologram_kernel.h"
#include "holocast/gpu/vulkan_context.h"
#include "holocast/runtime/engine/stride_controller.h"
#include "holocast/cgh/hologram_settings.h"

namespace holocast::engine {

struct StreamSettings {
  cgh::HologramSettings hologram;  // its stride is the starting stride (offsets are the loop's)
  gpu::HologramKernel kernel = gpu::HologramKernel::PerRay;  // the hologram pass's kernel
  double t0 = 0;                       // scene time of frame 0, seconds
  double fps = 0;                      // fixed-step clock; 0: the wall clock
  uint64_t frames = 0;                 // 0: until `duration`, a stop or a sink's end
  double duration = 0;                 // scene time to stream, seconds (0: no limit)
  double targetFps = 0;                // > 0: adapt the stride to hold this rate
  int maxStride = 0;                   // largest stride the controller may choose (0: fan n)
  double hold = 0;                     // keep the last frame on the sinks this long (seconds)
  // The SLM's encoding (cgh/slm_encoding.h: LUT, correction, blaze, lens, packing), applied on
  // the device by gpu::SlmEncoder; its size must be the hologram's. Empty: spec §7's kinoform
  // (gpu::KinoformEncoder). A plm packing's frames (and the sinks) are the PLM's memory-cell
  // image, encoding.frameWidth() × frameHeight().
  std::optional<cgh::SlmEncoding> encoding;
  // Bitplane and plm packings (24/B slots a frame, shown in turn by a DLPC900 in video-pattern
  // mode): false, each hologram fills every slot, so the device shows the latest one all the
  // frame time and no plane is blank or stale; true, frame n fills slot n mod slots of a frame
  // that keeps the other slots' last holograms: 24/B successive holograms a video frame, for
  // motion faster than the video rate (a still scene that converged stops filling new slots).
  bool cyclePlanes = false;
  // FrameInfos kept in StreamSummary::history (the last ones); the aggregates cover every frame.
  size_t history = 256;
};

struct StageTimes {
  double animate = 0;   // pose + skin/morph + refit (the posing thread)
  double upload = 0;    // HologramPass::update
  double hologram = 0;  // the hologram pass and its resolve (0 when the frame was converged)
  double encode = 0;    // kinoform encoding and the levels' read-back
  double sinks = 0;     // every sink's present()
  double frame = 0;     // wall time from this frame's start to the next's
};

struct FrameInfo {
  uint64_t index = 0;
  double time = 0;  // scene time, seconds
  int stride = 1, offsetA = 0, offsetB = 0;
  int accumulated = 1;   // sub-frames in the mean shown
  bool computed = true;  // false: converged, the previous levels were shown again
  bool late = false;     // took longer than the target period (targetFps, else fps)
  uint64_t hash = 0;     // XXH3-64 of the levels (hashHex: device::hashHex's text)
  StageTimes times;
};

// The 16 lowercase hex digits device::hashHex gives for the bytes that hashed to `hash`: what
// record writes and replay compares.
std::string hashHex(uint64_t hash);

// The last frames of a stream, oldest first: a ring of fixed capacity, allocated once, so that a
// stream left running keeps as much as it kept after `capacity` frames.
class FrameHistory {
 public:
  explicit FrameHistory(size_t capacity = 0) : ring_(capacity) {}

  size_t size() const { return size_; }
  size_t capacity() const { return ring_.size(); }
  bool empty() const { return size_ == 0; }
  // k = 0 is the oldest frame kept, size() - 1 the newest.
  const FrameInfo& operator[](size_t k) const { return ring_[slot(k)]; }
  FrameInfo& operator[](size_t k) { return ring_[slot(k)]; }
  const FrameInfo& front() const { return (*this)[0]; }
  const FrameInfo& back() const { return (*this)[size_ - 1]; }
  FrameInfo& back() { return (*this)[size_ - 1]; }
  // Keeps `frame`, dropping the oldest when full (nothing with capacity 0).
  void push(const FrameInfo& frame);
  void clear() { head_ = size_ = 0; }

  class const_iterator {
   public:
    const_iterator(const FrameHistory& h, size_t k) : h_(&h), k_(k) {}
    const FrameInfo& operator*() const { return (*h_)[k_]; }
    const FrameInfo* operator->() const { return &(*h_)[k_]; }
    const_iterator& operator++() {
      ++k_;
      return *this;
    }
    bool operator==(const const_iterator& o) const { return k_ == o.k_; }

   private:
    const FrameHistory* h_;
    size_t k_;
  };
  const_iterator begin() const { return {*this, 0}; }
  const_iterator end() const { return {*this, size_}; }

 private:
  size_t slot(size_t k) const { return (head_ + k) % ring_.size(); }
  std::vector<FrameInfo> ring_;
  size_t head_ = 0;  // the oldest frame's slot
  size_t size_ = 0;
};

struct StreamSummary {
  // Aggregates over every frame of the stream.
  uint64_t frames = 0;    // frames streamed (each went to onFrame but one a sink's end cut short)
  uint64_t computed = 0;  // of them, frames whose hologram was computed (not converged)
  StageTimes sum;         // each stage's seconds summed over the frames (hologram and encode
                          // are 0 on frames not computed: their sums are the computed frames')
  StageTimes max;         // each stage's longest
  FrameInfo first, last;  // frame 0 and the latest frame (when frames > 0)
  // The latest StreamSettings::history frames, oldest first.
  FrameHistory history;
  std::string device;
  std::string kernel;  // gpu::kernelName of StreamSettings::kernel, or "fast-cpu"
  int width = 0, height = 0;
  double seconds = 0;
  uint64_t late = 0;
  uint64_t dropped = 0;       // frames the sinks could not show (their own count)
  int strideChanges = 0;
  bool interrupted = false;   // *stop became true
  std::string stopReason;     // empty: ran to its end; else why it stopped early (one line)
};

// Everything known about a frame at the time it is shown; levels are width·height bytes.
using FrameCallback = std::function<void(const FrameInfo&, std::span<const uint8_t> levels)>;
// Runs before each frame is posed, on the posing thread: moves objects (setNodeOffset), returns
// false to end the stream. Frame index and scene time are the frame's about to be posed.
using ControlCallback = std::function<bool(anim::AnimatedScene&, uint64_t frame, double time)>;
// Called on the calling thread about every 0.1 s and after the last frame (a status line).
using StatusCallback = std::function<void(const FrameInfo& last, const StreamSummary& sofar)>;

class FrameLoop {
 public:
  // Checks the settings (an SLM encoding of another size than the hologram: Error(Usage)), makes
  // the encoder and the device field and starts the two workers. The hologram pass is made by
  // the first run(), from the scene as posed for its frame 0.
  FrameLoop(anim::AnimatedScene& scene, gpu::VulkanContext& ctx, const StreamSettings& settings,
            std::vector<device::FrameSink*> sinks);
  // The same on the CPU fast path (runtime/engine/hologram_stage.h): no Vulkan device at all;
  // StreamSettings::kernel is not used.
  FrameLoop(anim::AnimatedScene& scene, const StreamSettings& settings,
            std::vector<device::FrameSink*> sinks);
  ~FrameLoop();  // joins the workers
  FrameLoop(const FrameLoop&) = delete;
  FrameLoop& operator=(const FrameLoop&) = delete;

  // Streams from frame 0 at StreamSettings::t0 until a stop (above), opening the sinks first
  // and closing them at the end. Every run() starts over: the stride, the running mean and the
  // controller as at the first; the scene is uploaded again whole, and only the SLM encoder's
  // other slots (cyclePlanes) keep the previous run's holograms.
  StreamSummary run(const FrameCallback& onFrame = {}, const ControlCallback& control = {},
                    const StatusCallback& status = {}, const std::atomic<bool>* stop = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One FrameLoop, one run(): on the Vulkan device, or (without a context) on the CPU fast path.
StreamSummary runFrameLoop(anim::AnimatedScene& scene, gpu::VulkanContext& ctx,
                           const StreamSettings& settings,
                           const std::vector<device::FrameSink*>& sinks,
                           const FrameCallback& onFrame = {}, const ControlCallback& control = {},
                           const StatusCallback& status = {},
                           const std::atomic<bool>* stop = nullptr);
StreamSummary runFrameLoop(anim::AnimatedScene& scene, const StreamSettings& settings,
                           const std::vector<device::FrameSink*>& sinks,
                           const FrameCallback& onFrame = {}, const ControlCallback& control = {},
                           const StatusCallback& status = {},
                           const std::atomic<bool>* stop = nullptr);

}  // namespace holocast::engine

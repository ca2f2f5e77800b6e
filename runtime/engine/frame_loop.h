// The streaming engine's frame loop: clock -> pose -> refit -> upload -> hologram pass
// -> encode -> sinks, frame after frame, on one Vulkan device.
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
// Ownership: borrows the scene, the context and the sinks (opened and closed by run()).
// Thread safety: run() uses internal threads but must be called from one thread; the control
// callback runs on the posing thread, onFrame on the calling thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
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
  std::string hash;      // device::hashHex of the levels
  StageTimes times;
};

struct StreamSummary {
  std::vector<FrameInfo> frames;
  std::string device;
  std::string kernel;  // gpu::kernelName of StreamSettings::kernel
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

StreamSummary runFrameLoop(anim::AnimatedScene& scene, gpu::VulkanContext& ctx,
                           const StreamSettings& settings,
                           const std::vector<device::FrameSink*>& sinks,
                           const FrameCallback& onFrame = {}, const ControlCallback& control = {},
                           const StatusCallback& status = {},
                           const std::atomic<bool>* stop = nullptr);

}  // namespace holocast::engine

#include "holocast/runtime/engine/frame_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <optional>
#include <thread>

// Inlined (no link dependency): the same XXH3-64 as device::hashHex's library call.
#define XXH_INLINE_ALL
#include <xxhash.h>

#include "holocast/runtime/engine/hologram_stage.h"
#include "holocast/runtime/engine/process_usage.h"
#include "holocast/runtime/engine/worker.h"
#include "holocast/cgh/error.h"

namespace holocast::engine {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// What the posing thread hands over: the scene posed for the next frame.
struct Posed {
  bool more = true;  // false: the control callback ended the stream
  double time = 0;
  double seconds = 0;
  anim::FrameChange change;
};

constexpr double StageTimes::*kStages[] = {&StageTimes::animate, &StageTimes::upload,
                                           &StageTimes::hologram, &StageTimes::encode,
                                           &StageTimes::sinks, &StageTimes::frame};

// A frame joins the aggregates and the history (its sinks' time comes later: addSinksTime).
void addFrame(StreamSummary& s, const FrameInfo& f) {
  if (s.frames == 0) s.first = f;
  ++s.frames;
  if (f.computed) ++s.computed;
  for (double StageTimes::*stage : kStages) {
    s.sum.*stage += f.times.*stage;
    s.max.*stage = std::max(s.max.*stage, f.times.*stage);
  }
  s.last = f;
  s.history.push(f);
}

// Frame `index`'s sinks took `seconds` (known a frame later: they overlap the next frame).
void addSinksTime(StreamSummary& s, uint64_t index, double seconds) {
  s.sum.sinks += seconds;
  s.max.sinks = std::max(s.max.sinks, seconds);
  if (!s.history.empty() && s.history.back().index == index) s.history.back().times.sinks = seconds;
  if (s.first.index == index) s.first.times.sinks = seconds;
  if (s.last.index == index) s.last.times.sinks = seconds;
}

// The settings, once the SLM encoding is known to be the hologram's size and the host to have
// the memory the stream keeps (before any of it is allocated): on the CPU fast path the running
// sum (16 bytes a sample), the mean (8) and a frame's field (16); on a Vulkan device that is
// the CPU (lavapipe: its memory is the host's) the device field's 24; and the two frames the
// sinks take, with an SLM encoding its levels (2 a sample) and its frame. gpu::DeviceField
// checks the device's own limits.
const StreamSettings& checked(const StreamSettings& st, const gpu::VulkanContext* ctx) {
  if (st.encoding && (st.encoding->width != st.hologram.width || st.encoding->height != st.hologram.height))
    throw Error(ErrorKind::Usage, "the SLM encoding is " + std::to_string(st.encoding->width) + "x" +
                                      std::to_string(st.encoding->height) + ", the hologram " +
                                      std::to_string(st.hologram.width) + "x" +
                                      std::to_string(st.hologram.height));
  const int w = st.hologram.width, h = st.hologram.height;
  const uint64_t samples = uint64_t(std::max(w, 0)) * uint64_t(std::max(h, 0));
  const bool slm = slmEncoded(st.encoding);
  const uint64_t frameBytes = slm ? uint64_t(st.encoding->frameBytes()) : samples;
  const double field = !ctx ? 40.0 : ctx->info().type == "cpu" ? 24.0 : 0.0;
  const uint64_t bytes = uint64_t(field * double(samples)) + 2 * frameBytes + (slm ? 2 * samples + frameBytes : 0);
  const double perSample = samples > 0 ? double(bytes) / double(samples) : 0.0;
  requireMemory(bytes, !ctx ? "the stream on the CPU fast path" : "the stream on " + ctx->info().name, w, h,
                perSample);
  return st;
}

}  // namespace

std::string hashHex(uint64_t hash) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  return hex;
}

void FrameHistory::push(const FrameInfo& frame) {
  if (ring_.empty()) return;
  if (size_ < ring_.size()) {
    ring_[slot(size_)] = frame;
    ++size_;
  } else {
    ring_[head_] = frame;
    head_ = (head_ + 1) % ring_.size();
  }
}

struct FrameLoop::Impl {
  Impl(anim::AnimatedScene& scene, gpu::VulkanContext* ctx, const StreamSettings& st,
       std::vector<device::FrameSink*> sinks);
  StreamSummary run(const FrameCallback& onFrame, const ControlCallback& control,
                    const StatusCallback& status, const std::atomic<bool>* stop);
  void poseNext();
  double presentAll(const device::Frame& frame);

  anim::AnimatedScene& scene;
  const StreamSettings st;
  const std::vector<device::FrameSink*> sinks;
  // The plain kinoform keeps its exact encoder; an SLM's LUT, carriers or packing take the SLM's.
  const bool slm;
  const int channels, slots;
  // The frame the sinks take: the hologram's size, or a PLM's memory-cell image.
  const int frameWidth, frameHeight;
  // The hologram and its encoding: on the Vulkan device given, or on the CPU fast path.
  std::unique_ptr<HologramStage> stage;
  // The levels of the frame shown last and of the one before it, which the presenting worker
  // may still be reading while the next frame is encoded into the other.
  std::vector<uint8_t> levels[2];

  // The posing worker's job: frame poseIndex at poseTime (fixed-step clock) into `next`.
  const ControlCallback* control = nullptr;
  Clock::time_point start;
  uint64_t poseIndex = 0;
  double poseTime = 0;
  Posed next;
  // The presenting worker's: presentFrame to every sink, taking presentSeconds.
  device::Frame presentFrame;
  double presentSeconds = 0;

  // Last: their threads use the members above, and are joined first.
  Worker posing, presenting;
};

FrameLoop::Impl::Impl(anim::AnimatedScene& scene_, gpu::VulkanContext* ctx, const StreamSettings& st_,
                      std::vector<device::FrameSink*> sinks_)
    : scene(scene_),
      st(checked(st_, ctx)),
      sinks(std::move(sinks_)),
      slm(slmEncoded(st.encoding)),
      channels(slm ? st.encoding->packing.channels() : 1),
      slots(slm ? st.encoding->packing.slots() : 1),
      frameWidth(slm ? st.encoding->frameWidth() : st.hologram.width),
      frameHeight(slm ? st.encoding->frameHeight() : st.hologram.height),
      stage(ctx ? makeGpuStage(*ctx, st.kernel, st.hologram.width, st.hologram.height, st.encoding)
                : makeFastCpuStage(st.hologram.width, st.hologram.height, st.encoding)),
      posing([this] { poseNext(); }),
      presenting([this] { presentSeconds = presentAll(presentFrame); }) {}

void FrameLoop::Impl::poseNext() {
  Posed p;
  p.time = st.fps > 0 ? poseTime : st.t0 + since(start);
  const auto t0 = Clock::now();
  if (*control && !(*control)(scene, poseIndex, p.time)) {
    p.more = false;
  } else {
    p.change = scene.advance(p.time).change;
    p.seconds = since(t0);
  }
  next = p;
}

double FrameLoop::Impl::presentAll(const device::Frame& frame) {
  const auto t = Clock::now();
  for (device::FrameSink* sink : sinks) sink->present(frame);
  return since(t);
}

StreamSummary FrameLoop::Impl::run(const FrameCallback& onFrame, const ControlCallback& controlCallback,
                                   const StatusCallback& status, const std::atomic<bool>* stop) {
  control = &controlCallback;
  cgh::HologramSettings settings = st.hologram;
  cgh::Fan fan = cgh::makeFan(settings);
  std::optional<StrideController> controller;
  if (st.targetFps > 0) {
    // It starts sparse (about 8 x 8 rays a sample, or the stride given if sparser), so that the
    // first frame, which measures the device, cannot take minutes; then it densifies.
    const int sparse = std::max(settings.stride, (fan.n + 7) / 8);
    controller.emplace(st.targetFps, fan.n, sparse, st.maxStride);
    if (controller->stride() != settings.stride) {
      settings.stride = controller->stride();
      fan = cgh::makeFan(settings);
    }
  }
  const double period = st.targetFps > 0 ? 1.0 / st.targetFps : 0.0;

  StreamSummary summary;
  summary.history = FrameHistory(st.history);
  summary.device = stage->device();
  summary.kernel = stage->kernel();
  summary.width = settings.width;
  summary.height = settings.height;

  // Frame 0 is posed here; every later frame on the posing thread, one frame ahead.
  start = Clock::now();
  Posed posed;
  posed.time = st.t0;
  {
    const auto t = Clock::now();
    if (controlCallback && !controlCallback(scene, 0, st.t0)) return summary;
    scene.advance(st.t0);
    posed.seconds = since(t);
  }
  // --phase-cell auto with --source cell: the cells are sized once, at frame 0's distance, so
  // that a moving object keeps its diffuser (spec §5, §5b).
  if (settings.cellDistance == 0) {
    settings.cellDistance = cgh::cellReferenceDistance(scene.geometry().bounds);
    fan = cgh::makeFan(settings);
  }
  // Frame 0's scene, whole: a later run's stage holds whatever the last run's posing left,
  // which frame 0's change flags do not describe.
  stage->newRun();
  stage->take(scene.geometry(), scene.bvh(), posed.change);

  std::vector<device::FrameSink*> opened;
  // Every opened sink is closed (a files sink writes its manifest then), even when one of them
  // fails to; the first failure is rethrown after.
  auto closeAll = [&] {
    std::exception_ptr first;
    for (device::FrameSink* sink : opened) {
      try {
        sink->close();
      } catch (...) {
        if (!first) first = std::current_exception();
      }
    }
    opened.clear();
    if (first) std::rethrow_exception(first);
  };
  try {
    for (device::FrameSink* sink : sinks) {
      sink->open(frameWidth, frameHeight);
      opened.push_back(sink);
    }
  } catch (...) {
    try {
      closeAll();
    } catch (...) {
    }
    throw;
  }

  // The frame shown last (levels[shown], -1: none yet) and the one waiting for the sinks.
  int shown = -1;
  uint64_t shownHash = 0;
  bool pending = false;
  device::Frame pendingFrame;
  int accumulated = 0;
  auto lastStatus = Clock::now() - std::chrono::seconds(1);

  try {
    for (uint64_t n = 0;; ++n) {
      if (stop && stop->load()) {
        summary.interrupted = true;
        summary.stopReason = "stopped by Ctrl-C";
        break;
      }
      const auto frameStart = Clock::now();
      FrameInfo info;
      info.index = n;
      info.time = posed.time;
      info.times.animate = posed.seconds;

      // Upload what the posing changed; anything that moved starts the mean over.
      auto t = Clock::now();
      if (n > 0 && posed.change.any()) {
        stage->take(scene.geometry(), scene.bvh(), posed.change);
        accumulated = 0;
      }
      info.times.upload = since(t);

      // Whether there is a frame after this one, and its time.
      bool more = st.frames == 0 || n + 1 < st.frames;
      double nextTime = 0;
      if (more) {
        nextTime = st.fps > 0 ? st.t0 + double(n + 1) / st.fps : st.t0 + since(start);
        if (st.duration > 0 && nextTime - st.t0 >= st.duration) more = false;
      }
      // Frame n+1 is posed while the device works on frame n; frame n-1 goes to the sinks.
      if (more) {
        poseIndex = n + 1;
        poseTime = nextTime;
        posing.start();
      }
      if (pending) {
        presentFrame = pendingFrame;
        presenting.start();
      }

      // The device: the next stride offset joins the running mean (spec §6), then the encoding
      // into the buffer the sinks are not reading.
      const int s = settings.stride;
      info.stride = s;
      info.computed = accumulated < s * s || shown < 0;
      std::exception_ptr failure;
      try {
        if (info.computed) {
          if (accumulated >= s * s) accumulated = 0;
          settings.offsetA = accumulated / s;
          settings.offsetB = accumulated % s;
          t = Clock::now();
          stage->accumulate(settings, fan, accumulated == 0);
          ++accumulated;
          info.times.hologram = since(t);
          t = Clock::now();
          const int into = shown == 0 ? 1 : 0;
          stage->encode(slm && st.cyclePlanes ? int(n % uint64_t(slots)) : cgh::kAllSlots, levels[into]);
          shown = into;
          info.times.encode = since(t);
          shownHash = XXH3_64bits(levels[shown].data(), levels[shown].size());
        }
      } catch (...) {
        failure = std::current_exception();
      }
      info.offsetA = settings.offsetA;
      info.offsetB = settings.offsetB;
      info.accumulated = accumulated;

      // Join both workers before anything can leave the loop.
      bool posedNext = false;
      std::string gone;
      if (presenting.started()) {
        try {
          presenting.wait();
          addSinksTime(summary, n - 1, presentSeconds);
        } catch (const device::SinkGone& e) {
          gone = e.what();
        } catch (...) {
          if (!failure) failure = std::current_exception();
        }
      }
      if (posing.started()) {
        try {
          posing.wait();
          posedNext = true;
        } catch (...) {
          if (!failure) failure = std::current_exception();
        }
      }
      if (failure) std::rethrow_exception(failure);
      pending = false;
      try {
        for (device::FrameSink* sink : sinks) sink->poll();
      } catch (const device::SinkGone& e) {
        if (gone.empty()) gone = e.what();
      }
      if (!gone.empty()) {
        summary.stopReason = gone;
        addFrame(summary, info);
        break;
      }

      info.hash = shownHash;
      const std::span<const uint8_t> bytes(levels[shown]);
      if (onFrame) onFrame(info, bytes);
      pendingFrame.index = n;
      pendingFrame.time = info.time;
      pendingFrame.width = frameWidth;
      pendingFrame.height = frameHeight;
      pendingFrame.channels = channels;
      pendingFrame.pixels = bytes;
      pendingFrame.stride = uint32_t(s);
      pendingFrame.offsetA = uint32_t(info.offsetA);
      pendingFrame.offsetB = uint32_t(info.offsetB);
      pending = true;

      // --target-fps: the next stride, from this frame's measured device time.
      if (controller && info.computed) {
        const int chosen = controller->observe(s, info.times.hologram,
                                               info.times.encode + info.times.upload);
        if (chosen != s) {
          settings.stride = chosen;
          fan = cgh::makeFan(settings);
          accumulated = 0;
          ++summary.strideChanges;
        }
      }
      info.times.frame = since(frameStart);
      if (period > 0 && info.times.frame > 1.05 * period) {
        info.late = true;
        ++summary.late;
      }
      addFrame(summary, info);
      if (status && since(lastStatus) >= 0.1) {
        summary.seconds = since(start);
        status(info, summary);
        lastStatus = Clock::now();
      }
      if (!more || !posedNext || !next.more) break;
      posed = next;
    }
    // The last frame to the sinks, then --hold keeps it there.
    if (pending && summary.stopReason.empty()) {
      try {
        addSinksTime(summary, summary.last.index, presentAll(pendingFrame));
        const auto held = Clock::now();
        while (since(held) < st.hold && !(stop && stop->load())) {
          for (device::FrameSink* sink : sinks) sink->poll();
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
      } catch (const device::SinkGone& e) {
        summary.stopReason = e.what();
      }
    }
  } catch (...) {
    // The workers were joined in the loop; this is only for an error between a start and a wait.
    for (Worker* w : {&presenting, &posing}) {
      try {
        w->wait();
      } catch (...) {
      }
    }
    try {
      closeAll();
    } catch (...) {
    }
    throw;
  }
  summary.seconds = since(start);
  for (device::FrameSink* sink : sinks) summary.dropped += sink->dropped();
  if (status && summary.frames > 0) status(summary.last, summary);
  closeAll();
  return summary;
}

FrameLoop::FrameLoop(anim::AnimatedScene& scene, gpu::VulkanContext& ctx, const StreamSettings& settings,
                     std::vector<device::FrameSink*> sinks)
    : impl_(std::make_unique<Impl>(scene, &ctx, settings, std::move(sinks))) {}

FrameLoop::FrameLoop(anim::AnimatedScene& scene, const StreamSettings& settings,
                     std::vector<device::FrameSink*> sinks)
    : impl_(std::make_unique<Impl>(scene, nullptr, settings, std::move(sinks))) {}

FrameLoop::~FrameLoop() = default;

StreamSummary FrameLoop::run(const FrameCallback& onFrame, const ControlCallback& control,
                             const StatusCallback& status, const std::atomic<bool>* stop) {
  return impl_->run(onFrame, control, status, stop);
}

StreamSummary runFrameLoop(anim::AnimatedScene& scene, gpu::VulkanContext& ctx,
                           const StreamSettings& st, const std::vector<device::FrameSink*>& sinks,
                           const FrameCallback& onFrame, const ControlCallback& control,
                           const StatusCallback& status, const std::atomic<bool>* stop) {
  FrameLoop loop(scene, ctx, st, sinks);
  return loop.run(onFrame, control, status, stop);
}

StreamSummary runFrameLoop(anim::AnimatedScene& scene, const StreamSettings& st,
                           const std::vector<device::FrameSink*>& sinks,
                           const FrameCallback& onFrame, const ControlCallback& control,
                           const StatusCallback& status, const std::atomic<bool>* stop) {
  FrameLoop loop(scene, st, sinks);
  return loop.run(onFrame, control, status, stop);
}

}  // namespace holocast::engine

#include "holocast/runtime/engine/frame_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <future>
#include <memory>
#include <optional>
#include <thread>

#include "holocast/gpu/encode_pass.h"
#include "holocast/gpu/hologram_pass.h"
#include "holocast/gpu/slm_encode_pass.h"
#include "holocast/cgh/error.h"

namespace holocast::engine {
namespace {

using Clock = std::chrono::steady_clock;
using Levels = std::shared_ptr<const std::vector<uint8_t>>;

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

}  // namespace

StreamSummary runFrameLoop(anim::AnimatedScene& scene, gpu::VulkanContext& ctx,
                           const StreamSettings& st, const std::vector<device::FrameSink*>& sinks,
                           const FrameCallback& onFrame, const ControlCallback& control,
                           const StatusCallback& status, const std::atomic<bool>* stop) {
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
  summary.device = ctx.info().name;
  summary.kernel = gpu::kernelName(st.kernel);
  summary.width = settings.width;
  summary.height = settings.height;

  // Frame 0 is posed here; every later frame on the posing thread, one frame ahead.
  const auto start = Clock::now();
  Posed posed;
  posed.time = st.t0;
  {
    const auto t = Clock::now();
    if (control && !control(scene, 0, st.t0)) return summary;
    scene.advance(st.t0);
    posed.seconds = since(t);
  }
  // --phase-cell auto with --source cell: the cells are sized once, at frame 0's distance, so
  // that a moving object keeps its diffuser (spec §5, §5b).
  if (settings.cellDistance == 0) {
    settings.cellDistance = cgh::cellReferenceDistance(scene.geometry().bounds);
    fan = cgh::makeFan(settings);
  }
  gpu::HologramPass pass(ctx, scene.geometry(), scene.bvh(), st.kernel);
  // The plain kinoform keeps its exact encoder; an SLM's LUT, carriers or packing take the SLM's.
  const bool slm = st.encoding && !(st.encoding->plainKinoform() &&
                                    st.encoding->packing.kind == cgh::PackingKind::Gray8);
  if (st.encoding && (st.encoding->width != settings.width || st.encoding->height != settings.height))
    throw Error(ErrorKind::Usage, "the SLM encoding is " + std::to_string(st.encoding->width) + "x" +
                                      std::to_string(st.encoding->height) + ", the hologram " +
                                      std::to_string(settings.width) + "x" +
                                      std::to_string(settings.height));
  std::optional<gpu::KinoformEncoder> encoder;
  std::optional<gpu::SlmEncoder> slmEncoder;
  if (slm) slmEncoder.emplace(ctx, *st.encoding);
  else encoder.emplace(ctx, settings.width, settings.height);
  const int channels = slm ? st.encoding->packing.channels() : 1;
  const int slots = slm ? st.encoding->packing.slots() : 1;
  // The frame the sinks take: the hologram's size, or a PLM's memory-cell image.
  const int frameWidth = slm ? st.encoding->frameWidth() : settings.width;
  const int frameHeight = slm ? st.encoding->frameHeight() : settings.height;
  gpu::DeviceField field(ctx, settings.width, settings.height);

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

  // The frame shown last and the one waiting for the sinks.
  Levels shown;
  std::optional<device::Frame> pending;
  Levels pendingLevels;
  int accumulated = 0;
  auto lastStatus = Clock::now() - std::chrono::seconds(1);

  auto present = [&](const device::Frame& frame) {
    const auto t = Clock::now();
    for (device::FrameSink* sink : sinks) sink->present(frame);
    return since(t);
  };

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
        pass.update(scene.geometry(), scene.bvh(), posed.change);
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
      std::future<Posed> next;
      if (more)
        next = std::async(std::launch::async, [&, n, nextTime] {
          Posed p;
          p.time = st.fps > 0 ? nextTime : st.t0 + since(start);
          const auto t0 = Clock::now();
          if (control && !control(scene, n + 1, p.time)) {
            p.more = false;
            return p;
          }
          p.change = scene.advance(p.time).change;
          p.seconds = since(t0);
          return p;
        });
      std::future<double> shownBefore;
      if (pending) {
        const device::Frame frame = *pending;
        shownBefore = std::async(std::launch::async, [&present, frame] { return present(frame); });
      }

      // The device: the next stride offset joins the running mean (spec §6), then the encoding.
      const int s = settings.stride;
      info.stride = s;
      info.computed = accumulated < s * s || !shown;
      std::exception_ptr failure;
      try {
        if (info.computed) {
          if (accumulated >= s * s) accumulated = 0;
          settings.offsetA = accumulated / s;
          settings.offsetB = accumulated % s;
          t = Clock::now();
          pass.accumulate(settings, fan, field, accumulated == 0);
          ++accumulated;
          info.times.hologram = since(t);
          t = Clock::now();
          shown = std::make_shared<const std::vector<uint8_t>>(
              slm ? slmEncoder->encode(field.mean(), st.cyclePlanes ? int(n % uint64_t(slots))
                                                                    : cgh::kAllSlots)
                  : encoder->encode(field.mean()));
          info.times.encode = since(t);
        }
      } catch (...) {
        failure = std::current_exception();
      }
      info.offsetA = settings.offsetA;
      info.offsetB = settings.offsetB;
      info.accumulated = accumulated;

      // Join both threads before anything can leave the loop.
      std::optional<Posed> nextPosed;
      std::string gone;
      if (shownBefore.valid()) {
        try {
          summary.frames[n - 1].times.sinks = shownBefore.get();
        } catch (const device::SinkGone& e) {
          gone = e.what();
        } catch (...) {
          if (!failure) failure = std::current_exception();
        }
      }
      if (next.valid()) {
        try {
          nextPosed = next.get();
        } catch (...) {
          if (!failure) failure = std::current_exception();
        }
      }
      if (failure) std::rethrow_exception(failure);
      pending.reset();
      try {
        for (device::FrameSink* sink : sinks) sink->poll();
      } catch (const device::SinkGone& e) {
        if (gone.empty()) gone = e.what();
      }
      if (!gone.empty()) {
        summary.stopReason = gone;
        summary.frames.push_back(info);
        break;
      }

      info.hash = device::hashHex(*shown);
      if (onFrame) onFrame(info, *shown);
      device::Frame frame;
      frame.index = n;
      frame.time = info.time;
      frame.width = frameWidth;
      frame.height = frameHeight;
      frame.channels = channels;
      frame.pixels = *shown;
      frame.stride = uint32_t(s);
      frame.offsetA = uint32_t(info.offsetA);
      frame.offsetB = uint32_t(info.offsetB);
      pending = frame;
      pendingLevels = shown;  // keeps the bytes alive while the sinks read them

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
      summary.frames.push_back(info);
      if (status && since(lastStatus) >= 0.1) {
        summary.seconds = since(start);
        status(info, summary);
        lastStatus = Clock::now();
      }
      if (!more || !nextPosed || !nextPosed->more) break;
      posed = *nextPosed;
    }
    // The last frame to the sinks, then --hold keeps it there.
    if (pending && summary.stopReason.empty()) {
      try {
        summary.frames.back().times.sinks = present(*pending);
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
    try {
      closeAll();
    } catch (...) {
    }
    throw;
  }
  summary.seconds = since(start);
  for (device::FrameSink* sink : sinks) summary.dropped += sink->dropped();
  if (status && !summary.frames.empty()) status(summary.frames.back(), summary);
  closeAll();
  return summary;
}

}  // namespace holocast::engine

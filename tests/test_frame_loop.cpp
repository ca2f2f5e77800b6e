// The streaming engine's frame loop (runtime/engine): progressive accumulation of a still scene,
// reset when an object moves (AnimatedScene::setNodeOffset from the control callback), a sink
// that goes away mid-stream, determinism with the two frames in flight, the long-lived loop (its
// persistent workers, a second run, errors on a worker, a long stream's bounded history and flat
// memory) and the --target-fps stride controller. Validation layer on.
#include <cmath>
#include <set>
#include <span>
#include <stdexcept>
#include <thread>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "holocast/anim/animated_scene.h"
#include "holocast/gpu/encode_pass.h"
#include "holocast/gpu/hologram_pass.h"
#include "holocast/runtime/engine/frame_loop.h"
#include "holocast/runtime/engine/process_usage.h"
#include "holocast/runtime/engine/stride_controller.h"
#include "holocast/runtime/engine/worker.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/slm_encoding.h"
#include "holocast/cgh/hologram_output.h"
#include "tests/vulkan_support.h"

namespace holocast::test {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Two objects in front of the plane, each its own node: "ball" is the one the tests move.
cgh::Scene twoObjects() { return roundTrip(ballAndCardBuilder()); }

engine::StreamSettings smallStream(int stride, uint64_t frames) {
  engine::StreamSettings st;
  st.hologram.width = 20;
  st.hologram.height = 16;
  st.hologram.pitch = 8e-6;
  st.hologram.wavelength = 635e-9;
  st.hologram.thetaStep = 0.1 * kDeg;
  st.hologram.stride = stride;
  st.fps = 30;
  st.frames = frames;
  return st;
}

// Keeps every frame it is shown; can be told to go away at a frame.
class RecordingSink : public device::FrameSink {
 public:
  explicit RecordingSink(int goneAt = -1) : goneAt_(goneAt) {}
  void open(int w, int h) override {
    ++opens;
    width = w;
    height = h;
  }
  void present(const device::Frame& f) override {
    if (goneAt_ >= 0 && f.index >= uint64_t(goneAt_)) throw device::SinkGone("test sink: window closed");
    frames.emplace_back(f.pixels.begin(), f.pixels.end());
  }
  void close() override { ++closes; }
  std::string describe() const override { return "recording"; }
  std::vector<std::vector<uint8_t>> frames;
  int opens = 0, closes = 0, width = 0, height = 0;

 private:
  int goneAt_;
};

TEST(FrameLoop, StillSceneConvergesThenAMovedObjectStartsOver) {
  auto ctx = makeValidatedContext();
  {
    const int s = 2;
    engine::StreamSettings st = smallStream(s, 10);
    anim::AnimatedScene scene(twoObjects(), {});
    const int ball = scene.findNode("ball");
    ASSERT_GE(ball, 0);
    RecordingSink sink;
    // Frame 6 is posed with the ball moved 0.2 mm to the side.
    auto control = [&](anim::AnimatedScene& sc, uint64_t frame, double) {
      if (frame == 6)
        sc.setNodeOffset(size_t(ball), glm::translate(glm::dmat4(1.0), glm::dvec3(2e-4, 0, 0)));
      return true;
    };
    const engine::StreamSummary r = engine::runFrameLoop(scene, *ctx, st, {&sink}, {}, control);
    ASSERT_EQ(r.frames, 10u);
    ASSERT_EQ(r.history.size(), 10u);
    EXPECT_TRUE(r.stopReason.empty()) << r.stopReason;
    EXPECT_EQ(sink.opens, 1);
    EXPECT_EQ(sink.closes, 1);
    ASSERT_EQ(sink.frames.size(), 10u);  // every frame reached the sink, the last one too
    const int expected[10] = {1, 2, 3, 4, 4, 4, 1, 2, 3, 4};
    for (int k = 0; k < 10; ++k) {
      EXPECT_EQ(r.history[k].accumulated, expected[k]) << "frame " << k;
      EXPECT_EQ(r.history[k].computed, k < 4 || k >= 6) << "frame " << k;
      EXPECT_EQ(r.history[k].offsetA * s + r.history[k].offsetB, expected[k] - 1) << "frame " << k;
    }
    // Converged frames are shown again unchanged; the moved scene differs from the still one.
    EXPECT_EQ(sink.frames[3], sink.frames[5]);
    EXPECT_NE(sink.frames[5], sink.frames[9]);
    EXPECT_NE(sink.frames[2], sink.frames[3]);

    // The converged frame is the kinoform of the full-quality field (to a level where float
    // rounding of the two sums puts a phase across a boundary), and of the moved scene at the end.
    auto fullLevels = [&](const cgh::SceneGeometry& g, const cgh::Bvh& bvh) {
      gpu::HologramPass pass(*ctx, g, bvh);
      cgh::HologramSettings full = st.hologram;
      full.stride = 1;
      return cgh::encodeKinoform(pass.compute(full, cgh::makeFan(full)).field);
    };
    const std::vector<uint8_t> movedFull = fullLevels(scene.geometry(), scene.bvh());
    anim::AnimatedScene still(twoObjects(), {});
    still.advance(0);
    const std::vector<uint8_t> stillFull = fullLevels(still.geometry(), still.bvh());
    auto worst = [](const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
      int w = 0;
      for (size_t k = 0; k < a.size(); ++k) {
        const int d = std::abs(int(a[k]) - int(b[k]));
        w = std::max(w, std::min(d, 256 - d));
      }
      return w;
    };
    EXPECT_LE(worst(sink.frames[5], stillFull), 1);
    EXPECT_LE(worst(sink.frames[9], movedFull), 1);
    EXPECT_GT(worst(sink.frames[9], stillFull), 8);  // the motion shows: the check can fail
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(FrameLoop, OffsetMovesOnlyTheNodesTrianglesAndRefits) {
  anim::AnimatedScene scene(twoObjects(), {});
  scene.advance(0);
  const cgh::SceneGeometry before = scene.geometry();
  const int ball = scene.findNode("ball");
  const glm::dvec3 d(1e-4, -2e-4, 3e-4);
  scene.setNodeOffset(size_t(ball), glm::translate(glm::dmat4(1.0), d));
  const anim::FrameStats& stats = scene.advance(0.1);
  EXPECT_TRUE(stats.change.positions);
  EXPECT_TRUE(stats.refitted);
  EXPECT_EQ(stats.instancesUpdated, 1u);
  size_t moved = 0, kept = 0;
  for (size_t v = 0; v < before.position.size(); ++v) {
    const glm::dvec3 delta = scene.geometry().position[v] - before.position[v];
    if (glm::length(delta) == 0) {
      ++kept;
    } else {
      ++moved;
      EXPECT_NEAR(glm::length(delta - d), 0.0, 1e-12);
    }
  }
  EXPECT_GT(moved, 0u);
  EXPECT_GT(kept, 0u);
  // Nothing changes after that, and identity takes the offset away.
  EXPECT_FALSE(scene.advance(0.2).change.any());
  scene.setNodeOffset(size_t(ball), glm::dmat4(1.0));
  scene.advance(0.3);
  EXPECT_EQ(scene.geometry().position, before.position);
  EXPECT_THROW(scene.setNodeOffset(99, glm::dmat4(1.0)), Error);
  EXPECT_EQ(scene.findNode("nothing"), -1);
}

TEST(FrameLoop, ASinkThatGoesAwayEndsTheStreamWithASummary) {
  auto ctx = makeValidatedContext();
  {
    anim::AnimatedScene scene(twoObjects(), {});
    RecordingSink gone(3), files;
    const engine::StreamSummary r =
        engine::runFrameLoop(scene, *ctx, smallStream(4, 100), {&files, &gone});
    EXPECT_EQ(r.stopReason, "test sink: window closed");
    EXPECT_LT(r.frames, 100u);
    EXPECT_GE(r.frames, 4u);
    EXPECT_EQ(gone.closes, 1);  // closed all the same
    EXPECT_EQ(files.closes, 1);
    EXPECT_EQ(gone.frames.size(), 3u);
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(FrameLoop, StopFlagAndControlEndTheStream) {
  auto ctx = makeValidatedContext();
  {
    anim::AnimatedScene scene(twoObjects(), {});
    RecordingSink sink;
    std::atomic<bool> stop{false};
    auto control = [&](anim::AnimatedScene&, uint64_t frame, double) {
      if (frame == 2) stop = true;
      return frame < 5;
    };
    engine::StreamSettings st = smallStream(3, 0);
    st.fps = 0;  // wall clock, no frame limit: only the stop ends it
    const engine::StreamSummary r = engine::runFrameLoop(scene, *ctx, st, {&sink}, {}, control, {}, &stop);
    EXPECT_TRUE(r.interrupted);
    EXPECT_EQ(r.frames, 2u);
    // Wall clock: scene times increase.
    EXPECT_GT(r.history[1].time, r.history[0].time);
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(FrameLoop, SameInputsGiveTheSameFramesWithFramesInFlight) {
  auto ctx = makeValidatedContext();
  {
    const std::string box = std::string(HOLOCAST_TEST_DATA) + "/gltf-samples/BoxAnimated/BoxAnimated.gltf";
    auto run = [&] {
      anim::AnimatedSceneOptions options;
      options.placement.fitDistance = 0.02;
      options.placement.fitHalfAngle = std::asin(635e-9 / 16e-6);
      anim::AnimatedScene scene(cgh::importGltf(box), options);
      RecordingSink sink;
      engine::runFrameLoop(scene, *ctx, smallStream(3, 8), {&sink});
      return sink.frames;
    };
    const auto a = run();
    const auto b = run();
    EXPECT_EQ(a, b);
    std::set<std::string> distinct;  // hashes (GCC 12 misfires on a set of byte vectors)
    for (const auto& f : a) distinct.insert(device::hashHex(f));
    EXPECT_GT(distinct.size(), 4u);  // the box moves: frames differ
  }
  EXPECT_NO_VALIDATION(*ctx);
}

// The CPU fast path streams the Vulkan device's frames: the same accumulation and, for an SLM's
// encoding (a blaze, 4-bit bitplanes filled slot by slot), the same encoding and packing; the
// fields agree far inside spec §9, so a level may differ only at a level boundary, by one.
TEST(FrameLoop, OnTheCpuFastPathTheFramesAreTheDevicesButAtLevelBoundaries) {
  auto ctx = makeValidatedContext();
  {
    const std::string box = std::string(HOLOCAST_TEST_DATA) + "/gltf-samples/BoxAnimated/BoxAnimated.gltf";
    for (const bool slm : {false, true}) {
      SCOPED_TRACE(slm ? "bitplane:4 with a blaze, slot by slot" : "kinoform");
      engine::StreamSettings st = smallStream(2, 8);
      if (slm) {
        cgh::SlmEncoding e;
        e.width = st.hologram.width, e.height = st.hologram.height;
        e.pitchMetres = st.hologram.pitch, e.wavelengthMetres = st.hologram.wavelength;
        e.phaseLevels = 16;
        e.packing = cgh::parsePacking("bitplane:4", "--packing");
        e.blaze = cgh::parseBlaze("0.25,0", e.wavelengthMetres, e.pitchMetres, "--blaze");
        st.encoding = e;
        st.cyclePlanes = true;
      }
      auto run = [&](bool cpu) {
        anim::AnimatedSceneOptions options;
        options.placement.fitDistance = 0.02;
        options.placement.fitHalfAngle = std::asin(635e-9 / 16e-6);
        anim::AnimatedScene scene(cgh::importGltf(box), options);
        RecordingSink sink;
        const engine::StreamSummary s = cpu ? engine::runFrameLoop(scene, st, {&sink})
                                            : engine::runFrameLoop(scene, *ctx, st, {&sink});
        EXPECT_EQ(s.kernel, cpu ? "fast-cpu" : gpu::kernelName(st.kernel));
        return sink.frames;
      };
      const auto device = run(false), cpu = run(true);
      ASSERT_EQ(device.size(), cpu.size());
      size_t bytes = 0, differ = 0;
      for (size_t f = 0; f < device.size(); ++f) {
        ASSERT_EQ(device[f].size(), cpu[f].size());
        for (size_t k = 0; k < device[f].size(); ++k) differ += device[f][k] != cpu[f][k];
        bytes += device[f].size();
      }
      EXPECT_LE(double(differ), 2e-3 * double(bytes)) << differ << " of " << bytes << " bytes differ";
      EXPECT_EQ(cpu, [&] { return run(true); }()) << "the CPU path is deterministic too";
    }
  }
  EXPECT_NO_VALIDATION(*ctx);
}

// Every frame's hash, and the threads that posed and presented them.
class ThreadSink : public device::FrameSink {
 public:
  void open(int, int) override { ++opens; }
  void present(const device::Frame& f) override {
    threads.insert(std::this_thread::get_id());
    hashes.push_back(device::hashHex(f.pixels));
    if (failAt >= 0 && f.index >= uint64_t(failAt)) throw Error(ErrorKind::Device, "test sink: broken");
  }
  void close() override { ++closes; }
  std::string describe() const override { return "threads"; }
  std::set<std::thread::id> threads;
  std::vector<std::string> hashes;
  int opens = 0, closes = 0, failAt = -1;
};

TEST(FrameLoop, RunsAgainOnTheSameThreadsWithTheSameFrames) {
  auto ctx = makeValidatedContext();
  {
    const engine::StreamSettings st = smallStream(2, 12);
    anim::AnimatedScene scene(twoObjects(), {});
    const int ball = scene.findNode("ball");
    ASSERT_GE(ball, 0);
    std::set<std::thread::id> posers;
    auto control = [&](anim::AnimatedScene& sc, uint64_t frame, double) {
      if (frame > 0) posers.insert(std::this_thread::get_id());
      const double x = frame >= 6 ? 2e-4 : 0.0;  // the ball steps at frame 6
      sc.setNodeOffset(size_t(ball), glm::translate(glm::dmat4(1.0), glm::dvec3(x, 0, 0)));
      return true;
    };
    std::vector<std::string> shown;  // every frame's hash as onFrame gives it, as text
    auto onFrame = [&](const engine::FrameInfo& f, std::span<const uint8_t> levels) {
      EXPECT_EQ(engine::hashHex(f.hash), device::hashHex(levels)) << "frame " << f.index;
      shown.push_back(engine::hashHex(f.hash));
    };
    ThreadSink sink;
    engine::FrameLoop loop(scene, *ctx, st, {&sink});
    const engine::StreamSummary first = loop.run(onFrame, control);
    const std::vector<std::string> a = shown;
    shown.clear();
    const engine::StreamSummary second = loop.run(onFrame, control);
    EXPECT_EQ(first.frames, 12u);
    EXPECT_EQ(second.frames, 12u);
    ASSERT_EQ(a.size(), 12u);
    EXPECT_EQ(shown, a);  // the second run starts over: the same frames
    EXPECT_NE(a[5], a[11]);  // the step shows
    // What the sinks got is what onFrame saw, both runs.
    std::vector<std::string> both = a;
    both.insert(both.end(), a.begin(), a.end());
    EXPECT_EQ(sink.hashes, both);
    EXPECT_EQ(sink.opens, 2);
    EXPECT_EQ(sink.closes, 2);
    // One posing thread and one presenting thread for all 24 frames, neither the caller's. (The
    // sinks' last frame of a run is presented on the calling thread, after the workers' part.)
    EXPECT_EQ(posers.size(), 1u);
    EXPECT_EQ(posers.count(std::this_thread::get_id()), 0u);
    sink.threads.erase(std::this_thread::get_id());
    EXPECT_EQ(sink.threads.size(), 1u);
    EXPECT_EQ(posers.count(*sink.threads.begin()), 0u);

    // A loop made afresh on a scene made afresh gives the same frames too.
    anim::AnimatedScene again(twoObjects(), {});
    ThreadSink other;
    shown.clear();
    engine::runFrameLoop(again, *ctx, st, {&other}, onFrame, control);
    EXPECT_EQ(shown, a);
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(FrameLoop, AnErrorOnAWorkerThreadReachesTheCallerAndTheSinksAreClosed) {
  auto ctx = makeValidatedContext();
  {
    anim::AnimatedScene scene(twoObjects(), {});
    ThreadSink sink;
    auto control = [](anim::AnimatedScene&, uint64_t frame, double) {
      if (frame == 3) throw std::runtime_error("control: frame 3");
      return true;
    };
    try {
      engine::runFrameLoop(scene, *ctx, smallStream(2, 10), {&sink}, {}, control);
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "control: frame 3");
    }
    EXPECT_EQ(sink.closes, 1);
    // A sink's error other than SinkGone is an error of the stream, not a stop.
    ThreadSink broken;
    broken.failAt = 2;
    anim::AnimatedScene other(twoObjects(), {});
    try {
      engine::runFrameLoop(other, *ctx, smallStream(2, 10), {&broken});
      ADD_FAILURE() << "no exception";
    } catch (const Error& e) {
      EXPECT_STREQ(e.what(), "test sink: broken");
    }
    EXPECT_EQ(broken.closes, 1);
    EXPECT_EQ(broken.hashes.size(), 3u);  // frames 0 and 1 shown, frame 2's present threw
  }
  EXPECT_NO_VALIDATION(*ctx);
}

// A long stream holds what it held after its first thousand frames: the summary keeps its
// history's capacity and the aggregates, and the process's resident memory and open files do
// not grow (nothing per frame: no allocation of the loop's own, no thread, no file).
TEST(FrameLoop, ALongStreamKeepsABoundedHistoryAndFlatMemory) {
  auto ctx = makeValidatedContext();
  {
    const uint64_t frames = 3000;
    engine::StreamSettings st = smallStream(2, frames);
    st.hologram.width = st.hologram.height = 16;
    st.hologram.thetaStep = 0.5 * kDeg;
    st.history = 64;
    anim::AnimatedScene scene(twoObjects(), {});
    const int ball = scene.findNode("ball");
    ASSERT_GE(ball, 0);
    // The ball steps every 6th frame: 4 frames computed (2² offsets), then 2 converged.
    auto control = [&](anim::AnimatedScene& sc, uint64_t frame, double) {
      if (frame % 6 == 0) {
        const double x = frame % 12 ? 2e-4 : 0.0;
        sc.setNodeOffset(size_t(ball), glm::translate(glm::dmat4(1.0), glm::dvec3(x, 0, 0)));
      }
      return true;
    };
    engine::ProcessUsage at1000, atEnd;
    auto onFrame = [&](const engine::FrameInfo& f, std::span<const uint8_t>) {
      if (f.index + 1 == 1000) at1000 = engine::processUsage();
      if (f.index + 1 == frames) atEnd = engine::processUsage();
    };
    device::NullSink sink;
    engine::FrameLoop loop(scene, *ctx, st, {&sink});
    const engine::StreamSummary r = loop.run(onFrame, control);
    EXPECT_TRUE(r.stopReason.empty()) << r.stopReason;
    EXPECT_EQ(r.frames, frames);
    EXPECT_EQ(sink.frames(), frames);
    EXPECT_EQ(r.computed, frames / 6 * 4);
    ASSERT_EQ(r.history.size(), 64u);
    EXPECT_EQ(r.history.capacity(), 64u);
    EXPECT_EQ(r.history.front().index, frames - 64);
    EXPECT_EQ(r.history.back().index, frames - 1);
    uint64_t next = frames - 64;
    for (const engine::FrameInfo& f : r.history) EXPECT_EQ(f.index, next++);
    EXPECT_EQ(r.first.index, 0u);
    EXPECT_EQ(r.last.index, frames - 1);
    EXPECT_GT(r.sum.hologram, 0.0);
    EXPECT_GE(r.sum.frame, r.max.frame);
    EXPECT_GT(r.sum.sinks, 0.0);  // every frame's sinks time counted, the last one too
    EXPECT_GT(r.last.times.sinks, 0.0);
    ASSERT_GT(at1000.residentBytes, 0u);
    const double growth = double(atEnd.residentBytes) - double(at1000.residentBytes);
    std::printf("resident at frame 1000: %.3f MB, at %llu: %.3f MB (%+.3f MB); open files %d, %d\n",
                1e-6 * double(at1000.residentBytes), static_cast<unsigned long long>(frames),
                1e-6 * double(atEnd.residentBytes), 1e-6 * growth, at1000.openFiles, atEnd.openFiles);
    EXPECT_LE(growth, 1e6);
    EXPECT_GT(at1000.openFiles, 0);
    EXPECT_EQ(atEnd.openFiles, at1000.openFiles);
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(FrameHistory, KeepsTheLastFramesOldestFirst) {
  engine::FrameHistory h(3);
  EXPECT_TRUE(h.empty());
  for (uint64_t k = 0; k < 5; ++k) {
    engine::FrameInfo f;
    f.index = k;
    h.push(f);
    EXPECT_EQ(h.size(), std::min<uint64_t>(k + 1, 3));
    EXPECT_EQ(h.back().index, k);
  }
  EXPECT_EQ(h.front().index, 2u);
  std::vector<uint64_t> order;
  for (const engine::FrameInfo& f : h) order.push_back(f.index);
  EXPECT_EQ(order, (std::vector<uint64_t>{2, 3, 4}));
  h.back().times.sinks = 1.5;  // a frame's sinks time arrives a frame later
  EXPECT_EQ(h[2].times.sinks, 1.5);
  h.clear();
  EXPECT_TRUE(h.empty());
  engine::FrameHistory none(0);  // keeps nothing
  none.push(engine::FrameInfo{});
  EXPECT_TRUE(none.empty());
  EXPECT_EQ(engine::hashHex(0x0123456789abcdefull), "0123456789abcdef");
  EXPECT_EQ(engine::hashHex(42), "000000000000002a");
}

TEST(FrameLoopWorker, RunsItsJobOnOneThreadAndRethrowsItsError) {
  std::set<std::thread::id> threads;
  int runs = 0;
  bool fail = false;
  engine::Worker w([&] {
    threads.insert(std::this_thread::get_id());
    ++runs;
    if (fail) throw std::runtime_error("job failed");
  });
  w.wait();  // nothing started: returns
  for (int k = 0; k < 1000; ++k) {
    w.start();
    EXPECT_TRUE(w.started());
    w.wait();
    EXPECT_FALSE(w.started());
  }
  EXPECT_EQ(runs, 1000);
  EXPECT_EQ(threads.size(), 1u);
  EXPECT_EQ(threads.count(std::this_thread::get_id()), 0u);
  fail = true;
  w.start();
  EXPECT_THROW(w.wait(), std::runtime_error);
  fail = false;
  w.start();
  EXPECT_NO_THROW(w.wait());  // the error went with its run
  w.start();  // the destructor waits for a started job
}

TEST(StrideController, PicksTheDensestStrideThatHoldsTheRate) {
  // A device that takes 1 µs per ray per sample, plus 2 ms fixed; target 20 fps (50 ms).
  const int n = 100;
  auto cost = [&](int s) { return 1e-6 * engine::StrideController::raysPerSample(n, s); };
  engine::StrideController c(20.0, n, 1, 0);
  int s = c.stride();
  for (int k = 0; k < 20; ++k) s = c.observe(s, cost(s), 0.002);
  // Densest s with cost(s) + 2 ms <= 45 ms: ceil(100/s)² <= 43000 -> s = 1 (10000 rays: 12 ms).
  EXPECT_EQ(s, 1);
  // A 10x slower device: 100 ms at s = 1; holds 45 ms at ceil(100/s)² <= 4300 -> s = 2 (2500).
  auto slow = [&](int st) { return 10 * cost(st); };
  for (int k = 0; k < 20; ++k) s = c.observe(s, slow(s), 0.002);
  EXPECT_EQ(s, 2);
  EXPECT_LE(c.predict(s), c.period());
  // Back to fast: returns to the denser stride (hysteresis passed).
  for (int k = 0; k < 20; ++k) s = c.observe(s, cost(s), 0.002);
  EXPECT_EQ(s, 1);
  // Impossible rate: the sparsest stride allowed.
  engine::StrideController hard(1000.0, n, 5, 20);
  int h = hard.stride();
  for (int k = 0; k < 10; ++k) h = hard.observe(h, cost(h) + 0.01, 0.002);
  EXPECT_EQ(h, 20);
  EXPECT_THROW(engine::StrideController(0.0, n, 1), Error);
}

TEST(StrideController, DoesNotFlapBetweenNeighbours) {
  // Cost right at the edge: s = 3 predicted at 85% of the period, s = 2 at 190%.
  const int n = 60;
  engine::StrideController c(10.0, n, 3, 0);  // 100 ms
  auto cost = [&](int s) { return 0.085 * engine::StrideController::raysPerSample(n, s) / 400.0; };
  std::set<int> seen;
  int s = 3;
  for (int k = 0; k < 50; ++k) {
    s = c.observe(s, cost(s), 0.0);
    seen.insert(s);
  }
  EXPECT_EQ(seen, std::set<int>{3});
}

}  // namespace
}  // namespace holocast::test

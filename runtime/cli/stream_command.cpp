#include "runtime/cli/stream_command.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include <stb_image.h>

#include "anim/animated_scene.h"
#include "device/sink.h"
#include "gpu/encode_pass.h"
#include "gpu/hologram_pass.h"
#include "gpu/vulkan_context.h"
#include "runtime/cli/render_job.h"
#include "runtime/error.h"
#include "runtime/gltf_import.h"
#include "runtime/hologram_output.h"
#include "runtime/progress.h"
#include "runtime/units.h"

namespace holocast::cli {

namespace {

using Clock = std::chrono::steady_clock;
using json = nlohmann::json;

std::atomic<bool> gInterrupted{false};
extern "C" void onInterrupt(int) { gInterrupted = true; }

double since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct FrameLog {
  uint64_t index = 0;
  double time = 0;
  int stride = 1, offsetA = 0, offsetB = 0;
  int accumulated = 1;  // sub-frames in the running mean shown
  std::string hash;
};

struct LoopResult {
  std::vector<FrameLog> frames;
  std::string device;
  int width = 0, height = 0;
  double seconds = 0;
  std::vector<double> animate, upload, hologram, encode, present;
  bool interrupted = false;
};

// The frame loop. frames = 0: until `duration` (0: until Ctrl-C). fps = 0: the wall clock.
LoopResult runLoop(const RenderOptions& options, const std::string& scenePath, int frames,
                   double duration, double fps, const std::vector<device::FrameSink*>& sinks,
                   bool status, const std::function<void(const FrameLog&, std::span<const uint8_t>)>& onFrame = {}) {
  RenderRequest q = makeRequest(options, scenePath);
  if (q.backend != Backend::Vulkan) throwUsage("--backend: streaming runs on a Vulkan device");
  runtime::HologramSettings settings = q.settings;
  const runtime::Fan fan = runtime::makeFan(settings);
  anim::AnimatedSceneOptions sceneOptions;
  sceneOptions.selection = q.animation;
  sceneOptions.placement = q.placement;
  sceneOptions.placement.fitHalfAngle = fan.thetaMax;
  anim::AnimatedScene scene(runtime::importGltf(scenePath), sceneOptions);

  gpu::VulkanContext ctx(q.device, validationRequested());
  LoopResult result;
  result.device = ctx.info().name;
  result.width = settings.width;
  result.height = settings.height;
  const double t0 = q.timeSeconds;
  scene.advance(t0);
  auto pass = std::make_unique<gpu::HologramPass>(ctx, scene.geometry(), scene.bvh());
  gpu::KinoformEncoder encoder(ctx, settings.width, settings.height);
  for (device::FrameSink* sink : sinks) sink->open(settings.width, settings.height);

  const int s = settings.stride;
  const size_t samples = size_t(settings.width) * size_t(settings.height);
  std::vector<std::complex<double>> sum(samples);
  std::vector<std::complex<float>> shown(samples);
  int accumulated = 0;
  std::vector<uint8_t> gray;
  gInterrupted = false;
  auto previous = std::signal(SIGINT, onInterrupt);
  const auto start = Clock::now();
  try {
    for (uint64_t f = 0; frames <= 0 || f < uint64_t(frames); ++f) {
      if (gInterrupted) {
        result.interrupted = true;
        break;
      }
      const double t = fps > 0 ? t0 + double(f) / fps : t0 + since(start);
      if (frames <= 0 && duration > 0 && t - t0 >= duration) break;
      auto stage = Clock::now();
      const anim::FrameStats& stats = f == 0 ? scene.last() : scene.advance(t);
      result.animate.push_back(since(stage));
      stage = Clock::now();
      if (f > 0 && stats.change.any()) {
        gpu::GeometryChange change;
        change.positions = stats.change.positions;
        change.normals = stats.change.normals;
        change.nodes = stats.change.nodes;
        change.topology = stats.change.topology;
        change.lights = stats.change.lights;
        pass->update(scene.geometry(), scene.bvh(), change);
        accumulated = 0;  // the scene moved: start the progressive mean over
      }
      result.upload.push_back(since(stage));
      stage = Clock::now();
      FrameLog log;
      log.index = f;
      log.time = t;
      log.stride = s;
      const bool fresh = accumulated < s * s;
      if (fresh) {
        // The next offset of SPEC §6, row-major; its field joins the running mean.
        settings.offsetA = accumulated / s;
        settings.offsetB = accumulated % s;
        const gpu::GpuHologram h = pass->compute(settings, fan);
        if (accumulated == 0) std::fill(sum.begin(), sum.end(), std::complex<double>(0));
        for (size_t k = 0; k < samples; ++k) sum[k] += std::complex<double>(h.field[k]);
        ++accumulated;
        for (size_t k = 0; k < samples; ++k) shown[k] = std::complex<float>(sum[k] / double(accumulated));
      }
      log.offsetA = settings.offsetA;
      log.offsetB = settings.offsetB;
      log.accumulated = accumulated;
      result.hologram.push_back(since(stage));
      stage = Clock::now();
      // Once converged (and until something moves) the frame shown does not change: it is
      // encoded once and sent again.
      if (fresh) gray = encoder.encode(shown);
      result.encode.push_back(since(stage));
      stage = Clock::now();
      log.hash = device::hashHex(gray);
      device::Frame frame;
      frame.index = f;
      frame.time = t;
      frame.width = settings.width;
      frame.height = settings.height;
      frame.gray = gray;
      frame.stride = uint32_t(s);
      frame.offsetA = uint32_t(log.offsetA);
      frame.offsetB = uint32_t(log.offsetB);
      for (device::FrameSink* sink : sinks) sink->present(frame);
      if (onFrame) onFrame(log, gray);
      result.present.push_back(since(stage));
      result.frames.push_back(log);
      if (status) {
        const double elapsed = since(start);
        std::fprintf(stderr,
                     "\rframe %llu  t %.3f s  %.2f fps  pose %.1f ms  hologram %.0f ms  encode %.1f ms"
                     "  stride %d (%d/%d)   ",
                     static_cast<unsigned long long>(f), t, double(f + 1) / elapsed,
                     1e3 * result.animate.back(), 1e3 * result.hologram.back(),
                     1e3 * result.encode.back(), s, accumulated, s * s);
      }
    }
  } catch (...) {
    std::signal(SIGINT, previous);
    throw;
  }
  std::signal(SIGINT, previous);
  if (status) std::fprintf(stderr, "\n");
  result.seconds = since(start);
  for (device::FrameSink* sink : sinks) sink->close();
  pass.reset();
  throwOnValidationMessages(ctx);
  return result;
}

void printSummary(const LoopResult& r) {
  std::printf("%zu frames in %.2f s (%.2f fps) on %s%s\n", r.frames.size(), r.seconds,
              r.seconds > 0 ? double(r.frames.size()) / r.seconds : 0.0, r.device.c_str(),
              r.interrupted ? " (stopped by Ctrl-C)" : "");
  std::printf("  per frame (median): animate %.2f ms, upload %.2f ms, hologram %.1f ms, encode %.2f ms, "
              "sinks %.2f ms\n",
              1e3 * median(r.animate), 1e3 * median(r.upload), 1e3 * median(r.hologram),
              1e3 * median(r.encode), 1e3 * median(r.present));
}

// The options a recording needs to be replayed: what makeRequest reads.
json optionsJson(const RenderOptions& o) {
  return {{"size", o.size},         {"pitch", o.pitch},     {"wavelength", o.wavelength},
          {"theta_step", o.thetaStep}, {"quality", o.quality}, {"stride", o.stride},
          {"phase_field", o.phaseField}, {"phase_cell", o.phaseCell}, {"seed", o.seed},
          {"camera", o.camera},     {"ka", o.ka},           {"kd", o.kd},
          {"fit", o.fit},           {"time", o.time},       {"animation", o.animation},
          {"loop", o.loop},         {"device", o.device}};
}

RenderOptions optionsFrom(const json& j) {
  RenderOptions o;
  o.size = j.at("size");
  o.pitch = j.at("pitch");
  o.wavelength = j.at("wavelength");
  o.thetaStep = j.at("theta_step");
  o.quality = j.at("quality");
  o.stride = j.at("stride");
  o.phaseField = j.at("phase_field");
  o.phaseCell = j.at("phase_cell");
  o.seed = j.at("seed");
  o.camera = j.at("camera");
  o.ka = j.at("ka");
  o.kd = j.at("kd");
  o.fit = j.at("fit");
  o.time = j.at("time");
  o.animation = j.at("animation");
  o.loop = j.at("loop");
  o.device = j.at("device");
  return o;
}

}  // namespace

CLI::App* addStreamCommand(CLI::App& app, StreamOptions& o) {
  CLI::App* cmd = app.add_subcommand("stream", "Stream holograms of a scene, frame after frame, to sinks");
  cmd->add_option("scene", o.scene, "Scene file (.gltf or .glb)")->required();
  cmd->add_option("--sink", o.sinks, "files:DIR | null (several: every frame goes to each)")->required();
  cmd->add_option("--frames", o.frames, "Frames to stream (default: until --duration or Ctrl-C)")
      ->check(CLI::Range(1, 100000000));
  cmd->add_option("--duration", o.duration, "Scene time to stream, a duration");
  cmd->add_option("--fps", o.fps, "Fixed-step clock at this frame rate (default: the wall clock)")
      ->check(CLI::Range(0.001, 10000.0));
  cmd->add_option("--hold", o.hold, "Keep the last frame on the sinks this long before closing");
  addHologramOptions(cmd, o.render);
  return cmd;
}

CLI::App* addRecordCommand(CLI::App& app, RecordOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "record", "Record a stream: every frame's inputs and a hash of every frame, for replay");
  cmd->add_option("scene", o.scene, "Scene file (.gltf or .glb)")->required();
  cmd->add_option("--frames", o.frames, "Frames (default 30)")->check(CLI::Range(1, 1000000));
  cmd->add_option("--fps", o.fps, "Frame rate of the scene clock (default 30)")->check(CLI::Range(0.001, 10000.0));
  cmd->add_option("--out", o.out, "Directory for frame PNGs, manifest.json and record.json")->required();
  addHologramOptions(cmd, o.render);
  return cmd;
}

CLI::App* addReplayCommand(CLI::App& app, ReplayOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "replay", "Recompute a recorded stream and compare every frame with the recording");
  cmd->add_option("dir", o.dir, "A directory written by holocast record")->required();
  cmd->add_flag("--check", o.check, "Only compare (write no difference image)");
  cmd->add_option("--device", o.device, "Vulkan device (default: the recorded one)");
  return cmd;
}

int runStreamCommand(const StreamOptions& o) {
  std::vector<std::unique_ptr<device::FrameSink>> owned;
  std::vector<device::FrameSink*> sinks;
  for (const std::string& spec : o.sinks) {
    owned.push_back(device::makeSink(spec));
    sinks.push_back(owned.back().get());
  }
  const double duration = o.duration.empty() ? 0.0 : runtime::parseDuration(o.duration, "--duration");
  const double hold = runtime::parseDuration(o.hold, "--hold");
  if (o.frames <= 0 && duration <= 0 && !runtime::stderrIsTerminal())
    throwUsage("--frames or --duration: give one (a stream without them runs until Ctrl-C on a terminal)");
  const LoopResult r = runLoop(o.render, o.scene, o.frames, duration, o.fps, sinks, runtime::stderrIsTerminal());
  if (hold > 0) std::this_thread::sleep_for(std::chrono::duration<double>(hold));
  printSummary(r);
  return 0;
}

int runRecordCommand(const RecordOptions& o) {
  device::FilesSink files(o.out);
  const LoopResult r = runLoop(o.render, o.scene, o.frames, 0, o.fps, {&files}, runtime::stderrIsTerminal());
  json frames = json::array();
  for (const FrameLog& f : r.frames)
    frames.push_back({{"index", f.index}, {"time_s", f.time}, {"stride", f.stride},
                      {"offset", {f.offsetA, f.offsetB}}, {"accumulated", f.accumulated}, {"xxh3", f.hash}});
  RenderOptions recorded = o.render;
  recorded.device = r.device;  // replay on the same device by default (lavapipe in the tests)
  const json j = {{"scene", std::filesystem::absolute(o.scene).string()},
                  {"fps", o.fps},
                  {"frames", o.frames},
                  {"width", r.width},
                  {"height", r.height},
                  {"device", r.device},
                  {"options", optionsJson(recorded)},
                  {"frame_log", frames}};
  runtime::writeFileAtomically((std::filesystem::path(o.out) / "record.json").string(), j.dump(2) + "\n");
  printSummary(r);
  std::printf("recorded %zu frames to %s (record.json, manifest.json, frame-*.png)\n", r.frames.size(), o.out.c_str());
  return 0;
}

int runReplayCommand(const ReplayOptions& o) {
  const std::filesystem::path dir(o.dir);
  std::ifstream in(dir / "record.json");
  if (!in) throw Error(ErrorKind::Input, o.dir + ": no record.json (not a holocast record directory)");
  json j;
  try {
    j = json::parse(in);
  } catch (const std::exception& e) {
    throw Error(ErrorKind::Input, (dir / "record.json").string() + ": " + e.what());
  }
  RenderOptions options;
  std::vector<std::string> expected;
  try {
    options = optionsFrom(j.at("options"));
    for (const json& f : j.at("frame_log")) expected.push_back(f.at("xxh3").get<std::string>());
  } catch (const json::exception& e) {
    throw Error(ErrorKind::Input, (dir / "record.json").string() + ": " + e.what());
  }
  if (!o.device.empty()) options.device = o.device;
  int firstMismatch = -1;
  std::string diffFile;
  auto compare = [&](const FrameLog& log, std::span<const uint8_t> gray) {
    if (firstMismatch >= 0 || log.index >= expected.size() || log.hash == expected[log.index]) return;
    firstMismatch = int(log.index);
    if (o.check) return;
    // The difference against the recorded frame, |a - b| (levels wrap: the phase is cyclic).
    char name[32];
    std::snprintf(name, sizeof name, "frame-%06d.png", firstMismatch);
    int w = 0, h = 0, channels = 0;
    unsigned char* recorded = stbi_load((dir / name).string().c_str(), &w, &h, &channels, 1);
    if (!recorded || size_t(w) * size_t(h) != gray.size()) {
      if (recorded) stbi_image_free(recorded);
      return;
    }
    std::vector<uint8_t> diff(gray.size());
    for (size_t k = 0; k < gray.size(); ++k) {
      const int d = std::abs(int(gray[k]) - int(recorded[k]));
      diff[k] = uint8_t(std::min(255, 2 * std::min(d, 256 - d)));
    }
    stbi_image_free(recorded);
    std::snprintf(name, sizeof name, "diff-%06d.png", firstMismatch);
    diffFile = (dir / name).string();
    runtime::writeGrayPng(diffFile, diff, w, h);
  };
  const LoopResult r = runLoop(options, j.at("scene").get<std::string>(), int(expected.size()), 0,
                               j.at("fps").get<double>(), {}, runtime::stderrIsTerminal(), compare);
  if (firstMismatch >= 0) {
    std::printf("replay: frame %d differs from the recording (first of %zu)%s%s\n", firstMismatch,
                expected.size(), diffFile.empty() ? "" : "; difference: ", diffFile.c_str());
    return 1;
  }
  std::printf("replay: all %zu frames match the recording on %s (%.2f s)\n", r.frames.size(),
              r.device.c_str(), r.seconds);
  return 0;
}

int runStreamBench(const BenchOptions& o) {
  const std::string scene = o.scene.empty() ? std::string(HOLOCAST_BENCH_SCENE) : o.scene;
  device::NullSink sink;
  const int frames = o.frames > 0 ? o.frames : 10;
  const LoopResult r = runLoop(o.render, scene, frames, 0, 30.0, {&sink}, runtime::stderrIsTerminal());
  // The first frame carries the pipelines' creation: the medians skip it.
  auto tail = [](std::vector<double> v) {
    if (v.size() > 1) v.erase(v.begin());
    return median(v);
  };
  const double hologram = tail(r.hologram), encode = tail(r.encode), present = tail(r.present),
               upload = tail(r.upload), animate = tail(r.animate);
  const double overhead = encode + present + upload;
  const json j = {{"scene", scene},
                  {"device", r.device},
                  {"width", r.width},
                  {"height", r.height},
                  {"frames", r.frames.size()},
                  {"animate_ms", 1e3 * animate},
                  {"upload_ms", 1e3 * upload},
                  {"hologram_ms", 1e3 * hologram},
                  {"encode_ms", 1e3 * encode},
                  {"sinks_ms", 1e3 * present},
                  {"overhead_ms", 1e3 * overhead},
                  {"target_overhead_ms", 2.0}};
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("bench --stream: %s, %dx%d, %zu frames on %s (medians, first frame left out)\n",
                scene.c_str(), r.width, r.height, r.frames.size(), r.device.c_str());
    std::printf("  animate %.2f ms, upload %.2f ms, hologram pass %.1f ms (with its field read back and "
                "accumulated), encode %.2f ms, sinks %.2f ms\n",
                1e3 * animate, 1e3 * upload, 1e3 * hologram, 1e3 * encode, 1e3 * present);
    std::printf("  overhead beyond the hologram pass: %.2f ms per frame (target < 2 ms at 1920x1080)\n",
                1e3 * overhead);
  }
  return 0;
}

}  // namespace holocast::cli

#include "holocast/runtime/cli/stream_command.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include <glm/gtc/matrix_transform.hpp>
#include <stb_image.h>

#include "holocast/anim/animated_scene.h"
#include "holocast/runtime/engine/frame_loop.h"
#include "holocast/runtime/engine/process_usage.h"
#include "holocast/device/dlpc900_sink.h"
#include "holocast/device/sink.h"
#include "holocast/gpu/encode_pass.h"
#include "holocast/gpu/hologram_pass.h"
#include "holocast/gpu/vulkan_context.h"
#include "holocast/runtime/cli/interrupt.h"
#include "holocast/runtime/cli/render_job.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/gltf_import.h"
#include "holocast/cgh/hologram_output.h"
#include "holocast/cgh/progress.h"
#include "holocast/cgh/units.h"
#include "holocast/cgh/statistics.h"

namespace holocast::cli {

namespace {

using Clock = std::chrono::steady_clock;
using json = nlohmann::json;

double median(const std::vector<double>& v) { return cgh::median(v, 0.0); }

using FrameLog = engine::FrameInfo;

// The stream's summary, the backend it ran on ("vulkan" or "fast-cpu", auto resolved) and the
// signal that stopped it (0: none).
struct LoopResult : engine::StreamSummary {
  std::string backend;
  int signal = 0;
};

struct LoopOptions {
  int frames = 0;        // 0: until `duration` (0: until Ctrl-C)
  double duration = 0;   // scene time, seconds
  double fps = 0;        // 0: the wall clock
  double targetFps = 0;  // > 0: adaptive stride
  int maxStride = 0;
  double hold = 0;
  bool status = false;   // a live status line on stderr
};

void printStatus(const engine::FrameInfo& f, const engine::StreamSummary& s) {
  const double fps = s.seconds > 0 ? double(s.frames) / s.seconds : 0.0;
  std::fprintf(stderr,
               "\rframe %llu  t %.3f s  %.2f fps  pose %.1f ms  hologram %.1f ms  encode %.1f ms  "
               "sinks %.1f ms  stride %d (%d/%d)  late %llu  dropped %llu   ",
               static_cast<unsigned long long>(f.index), f.time, fps, 1e3 * f.times.animate,
               1e3 * f.times.hologram, 1e3 * f.times.encode, 1e3 * f.times.sinks, f.stride,
               f.accumulated, f.stride * f.stride, static_cast<unsigned long long>(s.late),
               static_cast<unsigned long long>(s.dropped));
}

// The frame loop of a scene file with the hologram options, through engine::runFrameLoop.
LoopResult runLoop(const RenderOptions& options, const std::string& scenePath, const LoopOptions& lo,
                   const std::vector<device::FrameSink*>& sinks,
                   const engine::FrameCallback& onFrame = {},
                   const engine::ControlCallback& control = {}) {
  RenderRequest q = makeRequest(options, scenePath);
  resolveStreamBackend(q, "streaming");  // auto: a GPU through Vulkan, else the CPU fast path
  engine::StreamSettings st;
  st.hologram = q.settings;
  const cgh::Fan fan = cgh::makeFan(st.hologram);
  anim::AnimatedSceneOptions sceneOptions;
  sceneOptions.selection = q.animation;
  sceneOptions.placement = q.placement;
  sceneOptions.placement.fitHalfAngle = fan.thetaMax;
  cgh::Scene imported = cgh::importGltf(scenePath);
  if (std::string note = anim::defaultSelectionNote(imported, q.animation); !note.empty())
    std::fprintf(stderr, "holocast: %s: %s\n", scenePath.c_str(), note.c_str());
  anim::AnimatedScene scene(std::move(imported), sceneOptions);
  st.t0 = q.timeSeconds;
  st.fps = lo.fps;
  st.frames = lo.frames > 0 ? uint64_t(lo.frames) : 0;
  st.duration = lo.duration;
  st.targetFps = lo.targetFps;
  st.maxStride = lo.maxStride;
  st.hold = lo.hold;
  st.encoding = q.encoding;
  st.cyclePlanes = q.cyclePlanes;

  std::optional<gpu::VulkanContext> ctx;
  if (q.backend == Backend::Vulkan) {
    ctx.emplace(q.device, validationRequested());
    st.kernel = resolveKernel(q.kernel, *ctx, scene.geometry().triangleCount());
  }
  // Ctrl-C or SIGTERM stops the loop after the frame in flight; a second one ends the process.
  StopOnSignal signals;
  LoopResult result;
  const engine::StatusCallback status =
      lo.status ? engine::StatusCallback(printStatus) : engine::StatusCallback();
  try {
    static_cast<engine::StreamSummary&>(result) =
        ctx ? engine::runFrameLoop(scene, *ctx, st, sinks, onFrame, control, status, signals.flag())
            : engine::runFrameLoop(scene, st, sinks, onFrame, control, status, signals.flag());
  } catch (...) {
    if (lo.status) std::fprintf(stderr, "\n");
    throw;
  }
  if (lo.status) std::fprintf(stderr, "\n");
  if (ctx) throwOnValidationMessages(*ctx);
  result.backend = backendName(q.backend);
  if (result.interrupted) {
    result.signal = signals.signal();
    result.stopReason = std::string("stopped by ") + signalName(result.signal);
  }
  return result;
}

// A stage's times over the frames the history kept (a long stream's last ones).
std::vector<double> stage(const engine::StreamSummary& s, double engine::StageTimes::*member,
                          bool computedOnly = false) {
  std::vector<double> v;
  for (const engine::FrameInfo& f : s.history)
    if (!computedOnly || f.computed) v.push_back(f.times.*member);
  return v;
}

// "" when the history holds every frame of the stream, else which frames a median is over.
std::string medianScope(const engine::StreamSummary& s) {
  if (s.history.size() >= s.frames) return "";
  return " of the last " + std::to_string(s.history.size());
}

void printSummary(const LoopResult& r) {
  const engine::StreamSummary& s = r;
  std::printf("%llu frames in %.2f s (%.2f fps) on %s%s%s\n", static_cast<unsigned long long>(s.frames),
              s.seconds, s.seconds > 0 ? double(s.frames) / s.seconds : 0.0, s.device.c_str(),
              s.stopReason.empty() ? "" : "; ", s.stopReason.c_str());
  std::printf("  per frame (median%s): animate %.2f ms, upload %.2f ms, hologram %.1f ms, encode %.2f ms, "
              "sinks %.2f ms; late %llu, dropped %llu, stride changes %d\n",
              medianScope(s).c_str(), 1e3 * median(stage(s, &engine::StageTimes::animate)),
              1e3 * median(stage(s, &engine::StageTimes::upload)),
              1e3 * median(stage(s, &engine::StageTimes::hologram, true)),
              1e3 * median(stage(s, &engine::StageTimes::encode, true)),
              1e3 * median(stage(s, &engine::StageTimes::sinks)),
              static_cast<unsigned long long>(s.late), static_cast<unsigned long long>(s.dropped),
              s.strideChanges);
  if (s.frames > 0) {
    const engine::FrameInfo& last = s.last;
    std::printf("  last frame: stride %d, %d of %d offsets in its mean%s\n", last.stride, last.accumulated,
                last.stride * last.stride,
                last.accumulated >= last.stride * last.stride ? " (converged: full quality)" : "");
  }
}

// The benches of the loop time the loop around the pass: where no ray-fan option was given
// (--theta-step, --stride, --quality, --fit), a short pass (--theta-step 1deg --stride 2
// --fit 20mm) instead of a 1080p frame that takes minutes on a CPU device. True when it did.
bool shortPassByDefault(RenderOptions& render) {
  const bool defaults = render.thetaStep == RenderOptions{}.thetaStep && render.stride < 0 &&
                        render.quality == RenderOptions{}.quality && render.fit.empty();
  if (defaults) {
    render.thetaStep = "1deg";
    render.stride = 2;
    render.fit = "20mm";
  }
  return defaults;
}

// The options a recording needs to be replayed: what makeRequest reads.
json optionsJson(const RenderOptions& o) {
  return {{"size", o.size},         {"pitch", o.pitch},     {"wavelength", o.wavelength},
          {"theta_step", o.thetaStep}, {"quality", o.quality}, {"stride", o.stride},
          {"phase_field", o.phaseField}, {"phase_cell", o.phaseCell}, {"seed", o.seed},
          {"camera", o.camera},     {"ka", o.ka},           {"kd", o.kd},
          {"fit", o.fit},           {"time", o.time},       {"animation", o.animation},
          {"loop", o.loop},         {"device", o.device},   {"slm", o.slm},
          {"lut", o.lut},           {"correction", o.correction}, {"correction_2pi", o.correction2pi},
          {"blaze", o.blaze},       {"lens", o.lens},       {"packing", o.packing},
          {"planes", o.planes},     {"source", o.source},   {"kernel", o.kernel},
          {"backend", o.backend}};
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
  // Recordings made before --source existed were made with the hit point as the source.
  o.source = j.value("source", std::string("hit"));
  o.seed = j.at("seed");
  o.camera = j.at("camera");
  o.ka = j.at("ka");
  o.kd = j.at("kd");
  o.fit = j.at("fit");
  o.time = j.at("time");
  o.animation = j.at("animation");
  o.loop = j.at("loop");
  o.device = j.at("device");
  o.slm = j.value("slm", "");
  o.lut = j.value("lut", "");
  o.correction = j.value("correction", "");
  o.correction2pi = j.value("correction_2pi", 0.0);
  o.blaze = j.value("blaze", "");
  o.lens = j.value("lens", "");
  o.packing = j.value("packing", "");
  o.planes = j.value("planes", "cycle");  // recordings from before --planes cycled
  // Recordings from before --kernel ran the per-ray kernel: replay them with it, bit for bit.
  o.kernel = j.value("kernel", "per-ray");
  // Recordings from before the CPU fast path streamed were made on Vulkan.
  o.backend = j.value("backend", "vulkan");
  return o;
}

}  // namespace

CLI::App* addStreamCommand(CLI::App& app, StreamOptions& o) {
  CLI::App* cmd = app.add_subcommand("stream", "Stream holograms of a scene, frame after frame, to sinks");
  cmd->add_option("scene", o.scene, "Scene file (.gltf or .glb)")->required();
  cmd->add_option("--sink", o.sinks,
                  "display[:MONITOR] | usb:dlpc900[:SERIAL] | files:DIR[:keep=K] | null (several: every "
                  "frame goes to each); MONITOR: a name, #INDEX, @X,Y or WxH (holocast info --monitors); "
                  "keep=K: only the last K frames stay in DIR (manifest.json lists them)")
      ->required();
  cmd->add_flag("--allow-primary", o.allowPrimary, "Let the display sink cover the primary monitor");
  cmd->add_option("--control", o.control,
                  "usb:dlpc900[:SERIAL]: put the DLPC900 behind a display sink in video-pattern mode "
                  "(24/B patterns per frame, a trigger out per pattern)");
  cmd->add_option("--pattern-exposure", o.patternExposure,
                  "Exposure of each DLPC900 pattern, a duration (default: 1/60 s over the patterns)");
  cmd->add_option("--frames", o.frames, "Frames to stream (default: until --duration or Ctrl-C)")
      ->check(CLI::Range(1, 100000000));
  cmd->add_option("--duration", o.duration, "Scene time to stream, a duration");
  cmd->add_option("--fps", o.fps, "Fixed-step clock at this frame rate (default: the wall clock)")
      ->check(CLI::Range(0.001, 10000.0));
  cmd->add_option("--hold", o.hold, "Keep the last frame on the sinks this long before closing (a duration)");
  cmd->add_option("--target-fps", o.targetFps,
                  "Adapt the stride to hold this frame rate on this device (measured as it goes)")
      ->check(CLI::Range(0.001, 10000.0));
  cmd->add_option("--max-stride", o.maxStride, "The sparsest stride --target-fps may choose")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--usage-every", o.usageEvery,
                  "Every N frames print what the process holds, one line on stdout: usage frame=F "
                  "resident_bytes=B open_files=D threads=T (a soak: scripts/long-run)")
      ->check(CLI::Range(1, 100000000));
  addHologramOptions(cmd, o.render);
  addSlmOptions(cmd, o.render);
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
  addSlmOptions(cmd, o.render);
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
  // The encoding decides how a USB controller cuts frames into patterns.
  const RenderRequest request = makeRequest(o.render, o.scene);
  const int patternBits = request.encoding ? request.encoding->packing.patternBits() : 8;
  const double exposure = o.patternExposure.empty() ? 0.0 : cgh::parseDuration(o.patternExposure, "--pattern-exposure");
  if (!o.patternExposure.empty() && !(exposure > 0 && exposure < 16.0))
    throwUsage("--pattern-exposure: must be between 0 and 16 s");
  std::vector<std::unique_ptr<device::FrameSink>> owned;
  std::vector<device::FrameSink*> sinks;
  for (const std::string& spec : o.sinks) {
    device::SinkOptions sinkOptions;
    sinkOptions.allowPrimary = o.allowPrimary;
    sinkOptions.validation = validationRequested();
    sinkOptions.patternBits = patternBits;
    sinkOptions.patternExposureMicroseconds = uint32_t(std::lround(exposure * 1e6));
    owned.push_back(device::makeSink(spec, sinkOptions));
    sinks.push_back(owned.back().get());
  }
  const double duration = o.duration.empty() ? 0.0 : cgh::parseDuration(o.duration, "--duration");
  const double hold = cgh::parseDuration(o.hold, "--hold");
  if (o.frames <= 0 && duration <= 0 && !cgh::stderrIsTerminal())
    throwUsage("--frames or --duration: give one (a stream without them runs until Ctrl-C on a terminal)");
  std::unique_ptr<device::Dlpc900VideoPatternControl> control;
  if (!o.control.empty()) {
    if (o.control != "usb:dlpc900" && o.control.rfind("usb:dlpc900:", 0) != 0)
      throwUsage("--control '" + o.control + "': the controllers are usb:dlpc900[:SERIAL]");
    device::Dlpc900SinkOptions c;
    c.serial = o.control.size() > 12 ? o.control.substr(12) : std::string();
    c.patternBits = patternBits;
    c.exposure = uint32_t(std::lround(exposure * 1e6));
    control = std::make_unique<device::Dlpc900VideoPatternControl>(c);
  }
  LoopOptions lo;
  lo.frames = o.frames;
  lo.duration = duration;
  lo.fps = o.fps;
  lo.targetFps = o.targetFps;
  lo.maxStride = o.maxStride;
  lo.hold = hold;
  lo.status = cgh::stderrIsTerminal();
  // --usage-every: read on the loop's thread between frames, after frame F's hand-over.
  engine::FrameCallback usage;
  if (o.usageEvery > 0)
    usage = [every = uint64_t(o.usageEvery)](const engine::FrameInfo& f, std::span<const uint8_t>) {
      if ((f.index + 1) % every != 0) return;
      const engine::ProcessUsage u = engine::processUsage();
      std::printf("usage frame=%llu resident_bytes=%llu open_files=%d threads=%d\n",
                  static_cast<unsigned long long>(f.index + 1),
                  static_cast<unsigned long long>(u.residentBytes), u.openFiles, u.threads);
      std::fflush(stdout);
    };
  const LoopResult r = runLoop(o.render, o.scene, lo, sinks, usage);
  printSummary(r);
  if (r.interrupted) return interruptedStatus(r.signal);
  // A sink that went away (window closed, monitor unplugged, disk full) ends the stream with an
  // error status.
  if (!r.stopReason.empty()) {
    std::fflush(stdout);
    std::fprintf(stderr, "holocast: error: %s\n", r.stopReason.c_str());
    return 1;
  }
  return 0;
}

int runRecordCommand(const RecordOptions& o) {
  device::FilesSink files(o.out);
  LoopOptions lo;
  lo.frames = o.frames;
  lo.fps = o.fps;
  lo.status = cgh::stderrIsTerminal();
  // Every frame's log, as it is shown (the summary keeps only the last ones).
  json frames = json::array();
  auto log = [&](const FrameLog& f, std::span<const uint8_t>) {
    frames.push_back({{"index", f.index}, {"time_s", f.time}, {"stride", f.stride},
                      {"offset", {f.offsetA, f.offsetB}}, {"accumulated", f.accumulated},
                      {"xxh3", engine::hashHex(f.hash)}});
  };
  const LoopResult r = runLoop(o.render, o.scene, lo, {&files}, log);
  // A recording cut short is none: the frames written stay, with their manifest, but no
  // record.json makes the directory replayable.
  if (!r.stopReason.empty()) {
    printSummary(r);
    if (r.interrupted) return interruptedStatus(r.signal);
    std::fflush(stdout);
    std::fprintf(stderr, "holocast: error: %s\n", r.stopReason.c_str());
    return 1;
  }
  RenderOptions recorded = o.render;
  recorded.device = r.device;  // replay on the same device by default (lavapipe in the tests)
  recorded.backend = r.backend;  // on the same backend (auto resolved)
  // and with the same kernel (auto resolved; none on fast-cpu)
  recorded.kernel = r.backend == "vulkan" ? r.kernel : std::string("auto");
  const json j = {{"scene", std::filesystem::absolute(o.scene).string()},
                  {"fps", o.fps},
                  {"frames", o.frames},
                  {"width", r.width},
                  {"height", r.height},
                  {"device", r.device},
                  {"options", optionsJson(recorded)},
                  {"frame_log", frames}};
  cgh::writeFileAtomically((std::filesystem::path(o.out) / "record.json").string(), j.dump(2) + "\n");
  printSummary(r);
  std::printf("recorded %llu frames to %s (record.json, manifest.json, frame-*.png)\n",
              static_cast<unsigned long long>(r.frames), o.out.c_str());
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
    if (firstMismatch >= 0 || log.index >= expected.size() || engine::hashHex(log.hash) == expected[log.index])
      return;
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
    cgh::writeGrayPng(diffFile, diff, w, h);
  };
  LoopOptions lo;
  lo.frames = int(expected.size());
  lo.fps = j.at("fps").get<double>();
  lo.status = cgh::stderrIsTerminal();
  const LoopResult r = runLoop(options, j.at("scene").get<std::string>(), lo, {}, compare);
  if (r.interrupted) {
    printSummary(r);
    return interruptedStatus(r.signal);
  }
  if (firstMismatch >= 0) {
    std::printf("replay: frame %d differs from the recording (first of %zu)%s%s\n", firstMismatch,
                expected.size(), diffFile.empty() ? "" : "; difference: ", diffFile.c_str());
    return 1;
  }
  std::printf("replay: all %llu frames match the recording on %s (%.2f s)\n",
              static_cast<unsigned long long>(r.frames),
              r.device.c_str(), r.seconds);
  return 0;
}

int runStreamBench(const BenchOptions& o) {
  const std::string scene = o.scene.empty() ? shippedScene("pyramids.gltf") : o.scene;
  device::NullSink sink;
  const int frames = o.frames > 0 ? o.frames : 10;
  RenderOptions render = o.render;
  if (shortPassByDefault(render)) {
    std::fprintf(stderr, "bench --stream: a short pass (--theta-step 1deg --stride 2 --fit 20mm); give "
                         "--theta-step, --stride, --quality or --fit to time your own\n");
  }
  LoopOptions lo;
  lo.frames = frames;
  lo.fps = 30.0;
  lo.status = cgh::stderrIsTerminal();
  const LoopResult r = runLoop(render, scene, lo, {&sink});
  if (r.interrupted) return interruptedStatus(r.signal);
  // The first frame carries the pipelines' creation: the medians skip it, and frames shown
  // again without computing (a converged still scene) are left out. They are over the frames
  // the summary kept (StreamSettings::history: every frame of a run of up to 256).
  std::vector<const engine::FrameInfo*> computed;
  for (const engine::FrameInfo& f : r.history)
    if (f.index > 0 && f.computed) computed.push_back(&f);
  if (computed.empty() && r.frames > 0) computed.push_back(&r.first);
  auto med = [&](auto get) {
    std::vector<double> v;
    for (const engine::FrameInfo* f : computed) v.push_back(get(*f));
    return median(v);
  };
  const double hologram = med([](const engine::FrameInfo& f) { return f.times.hologram; });
  const double encode = med([](const engine::FrameInfo& f) { return f.times.encode; });
  const double present = med([](const engine::FrameInfo& f) { return f.times.sinks; });
  const double upload = med([](const engine::FrameInfo& f) { return f.times.upload; });
  const double animate = med([](const engine::FrameInfo& f) { return f.times.animate; });
  const double frameTime = med([](const engine::FrameInfo& f) { return f.times.frame; });
  // What the loop costs beyond the hologram pass: the frame's wall time minus the pass (posing
  // and the sinks overlap the device work; encoding, the upload and the hand-over do not).
  const double overhead = med([](const engine::FrameInfo& f) { return f.times.frame - f.times.hologram; });
  const json j = {{"scene", scene},
                  {"device", r.device},
                  {"width", r.width},
                  {"height", r.height},
                  {"frames", r.frames},
                  {"frames_measured", computed.size()},
                  {"animate_ms", 1e3 * animate},
                  {"upload_ms", 1e3 * upload},
                  {"hologram_ms", 1e3 * hologram},
                  {"encode_ms", 1e3 * encode},
                  {"sinks_ms", 1e3 * present},
                  {"frame_ms", 1e3 * frameTime},
                  {"overhead_ms", 1e3 * overhead},
                  {"target_overhead_ms", 2.0}};
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("bench --stream: %s, %dx%d, %llu frames on %s (medians%s, first frame left out)\n",
                scene.c_str(), r.width, r.height, static_cast<unsigned long long>(r.frames),
                r.device.c_str(), medianScope(r).c_str());
    std::printf("  animate %.2f ms (overlapped), upload %.2f ms, hologram pass %.1f ms (accumulated on the "
                "device), encode %.2f ms, sinks %.2f ms (overlapped), frame %.1f ms\n",
                1e3 * animate, 1e3 * upload, 1e3 * hologram, 1e3 * encode, 1e3 * present, 1e3 * frameTime);
    std::printf("  overhead beyond the hologram pass: %.2f ms per frame (target < 2 ms at 1920x1080)\n",
                1e3 * overhead);
  }
  return 0;
}

// bench --soak: a long stream of small frames into the null sink, each one computed (the first
// node with a mesh steps back and forth every frame, so every frame uploads, accumulates,
// encodes and hashes), and what the process holds at frame 1 000 and at the last: resident
// memory and open files, flat for a loop that keeps nothing per frame (exit status 1 when
// either grew: memory by more than 1 MB, files by any).
int runSoakBench(const BenchOptions& o) {
  const std::string scene = o.scene.empty() ? shippedScene("pyramids.gltf") : o.scene;
  const int frames = o.frames > 0 ? o.frames : 20000;
  // The frame of the first reading: 1 000 (by then every buffer and pipeline is made).
  const int early = std::min(1000, frames / 2);
  // A small hologram and the short pass of bench --stream: the loop's own cost dominates.
  RenderOptions render = o.render;
  shortPassByDefault(render);
  if (render.size.empty() && render.slm.empty()) render.size = "16x16";
  int node = -1;
  auto control = [&](anim::AnimatedScene& s, uint64_t frame, double) {
    if (node < 0) {
      for (size_t k = 0; k < s.scene().nodes.size() && node < 0; ++k)
        if (s.scene().nodes[k].mesh >= 0) node = int(k);
      if (node < 0) throwUsage(scene + ": no node with a mesh to move");
    }
    const double dx = frame % 2 ? 1e-4 : 0.0;  // scene units
    s.setNodeOffset(size_t(node), glm::translate(glm::dmat4(1.0), glm::dvec3(dx, 0, 0)));
    return true;
  };
  engine::ProcessUsage atEarly, atLast;
  Clock::time_point tEarly, tLast;
  auto probe = [&](const engine::FrameInfo& f, std::span<const uint8_t>) {
    if (f.index + 1 == uint64_t(early)) {
      atEarly = engine::processUsage();
      tEarly = Clock::now();
    } else if (f.index + 1 == uint64_t(frames)) {
      atLast = engine::processUsage();
      tLast = Clock::now();
    }
  };
  device::NullSink sink;
  LoopOptions lo;
  lo.frames = frames;
  lo.fps = 1000.0;
  lo.status = cgh::stderrIsTerminal();
  const LoopResult r = runLoop(render, scene, lo, {&sink}, probe, control);
  if (r.interrupted) return interruptedStatus(r.signal);
  if (r.frames != uint64_t(frames))
    throw Error(ErrorKind::Device, "bench --soak: the stream ended after " + std::to_string(r.frames) +
                                       " frames" + (r.stopReason.empty() ? "" : ": " + r.stopReason));
  const double seconds = std::chrono::duration<double>(tLast - tEarly).count();
  const double rate = seconds > 0 ? double(frames - early) / seconds : 0.0;
  const double growth = double(atLast.residentBytes) - double(atEarly.residentBytes);
  const bool flat = growth <= 1e6 && atLast.openFiles == atEarly.openFiles;
  const json j = {{"scene", scene},
                  {"device", r.device},
                  {"width", r.width},
                  {"height", r.height},
                  {"frames", r.frames},
                  {"frames_computed", r.computed},
                  {"first_reading_frame", early},
                  {"resident_bytes_first", atEarly.residentBytes},
                  {"resident_bytes_last", atLast.residentBytes},
                  {"resident_growth_bytes", growth},
                  {"open_files_first", atEarly.openFiles},
                  {"open_files_last", atLast.openFiles},
                  {"frames_per_s", rate},
                  {"frame_ms_mean", r.frames > 0 ? 1e3 * r.sum.frame / double(r.frames) : 0.0},
                  {"frame_ms_max", 1e3 * r.max.frame},
                  {"history_kept", r.history.size()},
                  {"flat", flat}};
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("bench --soak: %s, %dx%d, %d frames on %s, %llu computed (a node moves every frame), "
                "null sink\n",
                scene.c_str(), r.width, r.height, frames, r.device.c_str(),
                static_cast<unsigned long long>(r.computed));
    std::printf("  frame %d: resident %.2f MB, %d open files\n", early, 1e-6 * double(atEarly.residentBytes),
                atEarly.openFiles);
    std::printf("  frame %d: resident %.2f MB (%+.3f MB), %d open files (%+d)\n", frames,
                1e-6 * double(atLast.residentBytes), 1e-6 * growth, atLast.openFiles,
                atLast.openFiles - atEarly.openFiles);
    std::printf("  %.0f frames/s from frame %d to %d; frame %.3f ms mean, %.2f ms longest (all frames); "
                "the summary kept the last %zu\n",
                rate, early, frames, r.frames > 0 ? 1e3 * r.sum.frame / double(r.frames) : 0.0,
                1e3 * r.max.frame, r.history.size());
    std::printf("  %s\n", flat ? "flat: within 1 MB of resident memory, the same open files"
                                : "NOT flat: resident memory grew by more than 1 MB, or open files changed");
  }
  return flat ? 0 : 1;
}

}  // namespace holocast::cli

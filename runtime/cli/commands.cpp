#include "holocast/runtime/cli/commands.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

#include <chrono>

#include "holocast/anim/animated_scene.h"
#include "holocast/device/display.h"
#include "holocast/cgh/slm_encoding.h"
#include "holocast/gpu/vulkan_context.h"
#include "holocast/cgh/bvh.h"
#include "holocast/cgh/gltf_import.h"
#include "holocast/cgh/scene_builder.h"
#include "holocast/runtime/cli/render_job.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/hologram_output.h"
#include "holocast/cgh/progress.h"
#include "holocast/cgh/text.h"
#include "holocast/cgh/units.h"
#include "holocast/cgh/statistics.h"

namespace holocast::cli {

const char* version() { return HOLOCAST_VERSION; }

std::string shippedScene(const std::string& file) {
  namespace fs = std::filesystem;
  std::vector<fs::path> dirs;
  if (const char* data = std::getenv("HOLOCAST_DATA_DIR")) dirs.push_back(fs::path(data) / "scenes");
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    dirs.push_back(exe.parent_path() / "share/holocast/scenes");
    dirs.push_back(exe.parent_path().parent_path() / "share/holocast/scenes");
  }
  std::string looked;
  for (const fs::path& d : dirs) {
    if (fs::is_regular_file(d / file, ec)) return (d / file).string();
    looked += (looked.empty() ? "" : ", ") + d.lexically_normal().string();
  }
  throw Error(ErrorKind::Input, "holocast's scene " + file + " is not installed (looked in " +
                                    (looked.empty() ? std::string("no directory") : looked) +
                                    "; set HOLOCAST_DATA_DIR or give a scene file)");
}

namespace {

// --kernel: its names come from kernelNames() (render_job.h), parsed by parseKernel.
void addKernelOption(CLI::App* cmd, RenderOptions& o) {
  std::string names;
  for (const KernelName& k : kernelNames()) names += std::string(names.empty() ? "" : " | ") + k.name;
  cmd->add_option("--kernel", o.kernel,
                  "Vulkan hologram kernel: " + names +
                      " (auto: the fastest exact one; plain: the seed method in float, a baseline)");
}

}  // namespace

// The options shared by render and bench (everything that defines the hologram).
void addHologramOptions(CLI::App* cmd, RenderOptions& o) {
  cmd->add_option("--size", o.size, "Hologram samples, WxH (default: the --slm's, else 1920x1080, the HEO 1080P)");
  cmd->add_option("--pitch", o.pitch, "SLM pixel pitch, a length (default: the --slm's, else 8um)");
  cmd->add_option("--slm", o.slm,
                  "SLM profile, a built-in name (holocast info --slms) or a profile JSON: sets size, pitch, "
                  "levels and packing");
  cmd->add_option("--wavelength", o.wavelength, "Laser wavelength, a length (default 635nm)");
  cmd->add_option("--theta-step", o.thetaStep,
                  "Angular step of the ray fan, an angle (default 0.01deg, the paper's)");
  cmd->add_option("--quality", o.quality,
                  "full (stride 1) | balanced (3) | interactive (10, default) | preview (25)")
      ->check(CLI::IsMember({"full", "balanced", "interactive", "preview"}));
  cmd->add_option("--stride", o.stride, "Cast every s-th ray per axis (overrides --quality)");
  cmd->add_option("--offset", o.offset, "Stride offset A,B with 0 <= A,B < stride (default 0,0)");
  cmd->add_option("--phase-field", o.phaseField,
                  "lattice (surface-fixed random phase, default) | zero (analytic checks)")
      ->check(CLI::IsMember({"lattice", "zero"}));
  cmd->add_option("--phase-cell", o.phaseCell,
                  "Cell size of the random-phase lattice, a length, or auto (hit: the pitch; cell: the "
                  "strided fan's hit spacing at the scene's distance)");
  cmd->add_option("--source", o.source,
                  "Where a ray's point source sits: hit (the hit point, the paper's) | cell (the centre "
                  "of the lattice cell hit: images at sparse fans) | auto (cell when strided, default)")
      ->check(CLI::IsMember({"hit", "cell", "auto"}));
  cmd->add_option("--seed", o.seed, "Seed of the random phase (default 1)");
  cmd->add_option("--camera", o.camera,
                  "Camera node whose frame is the hologram's (default: the scene's only camera)");
  cmd->add_option("--ka", o.ka, "Ambient reflection constant (default 0.2)");
  cmd->add_option("--kd", o.kd, "Diffuse reflection constant (default 0.8)");
  cmd->add_option("--backend", o.backend,
                  "auto (default: vulkan on a GPU, else fast-cpu) | vulkan | fast-cpu (exact CPU fast "
                  "path) | cpu (double-precision reference)")
      ->check(CLI::IsMember({"auto", "vulkan", "fast-cpu", "cpu"}));
  cmd->add_option("--device", o.device, "Vulkan device by name substring or index (holocast info)");
  addKernelOption(cmd, o);
  cmd->add_option("--fit", o.fit,
                  "Scale and move the scene so its bounds sit centred at this distance, a length, "
                  "and fit the fan's view");
  cmd->add_option("--time", o.time, "Pose the scene at this time, a duration (e.g. 1.5s, 250ms)");
  cmd->add_option("--animation", o.animation, "Animation to play: name, index, list or all (default: all when they move different nodes, else 0)");
  cmd->add_flag("--loop", o.loop, "Wrap --time into the animation's duration");
  cmd->add_flag("--force", o.force, "Start even when the estimate says the render takes over an hour");
  cmd->add_option("--t-min", o.tMin, "Ignore hits nearer than this length (default 0)")
      ->group("");
  cmd->add_option("--max-tile-rows", o.maxTileRows, "Cap on rows per GPU dispatch")->group("");
}

void addSlmOptions(CLI::App* cmd, RenderOptions& o) {
  cmd->add_option("--lut", o.lut, "Phase-to-level table of the SLM at this wavelength (.csv, .json, .lut, .blt, .txt)");
  cmd->add_option("--correction", o.correction, "Flatness (wavefront) correction image, added to the phase (.png, .bmp)");
  cmd->add_option("--correction-2pi", o.correction2pi, "Correction image level meaning 2 pi (default: its full range)");
  cmd->add_option("--blaze", o.blaze,
                  "Blazed grating carrier: FX[,FY] in cycles per pixel or angles (0.125 | 0.5deg,0deg)");
  cmd->add_option("--lens", o.lens, "Lens phase carrier of this focal length, a length (250mm)");
  cmd->add_option("--packing", o.packing,
                  "gray8 | rgb10 | rg16 | bitplane[:B] | plm (default: the --slm's, else gray8)");
  cmd->add_option("--planes", o.planes,
                  "Bitplane and plm frames: repeat (each hologram fills every bitplane) or cycle "
                  "(frame n fills slot n mod slots)");
}

int strideOf(const std::string& quality) {
  if (quality == "full") return 1;
  if (quality == "balanced") return 3;
  if (quality == "preview") return 25;
  return 10;
}

RenderRequest makeRequest(const RenderOptions& o, const std::string& scene) {
  RenderRequest q;
  q.scenePath = scene;
  auto& s = q.settings;
  std::optional<cgh::SlmProfile> profile;
  if (!o.slm.empty()) profile = cgh::loadSlmProfile(o.slm);
  if (!o.size.empty()) cgh::parseSize(o.size, "--size", s.width, s.height);
  else if (profile) s.width = profile->width, s.height = profile->height;
  else cgh::parseSize("1920x1080", "--size", s.width, s.height);
  s.pitch = !o.pitch.empty() ? cgh::parseLength(o.pitch, "--pitch")
                             : profile ? profile->pitchMetres : 8e-6;
  s.wavelength = cgh::parseLength(o.wavelength, "--wavelength");
  const bool encodes = profile || !o.lut.empty() || !o.correction.empty() || !o.blaze.empty() ||
                       !o.lens.empty() || !o.packing.empty();
  if (encodes) {
    cgh::SlmEncoding e;
    if (profile) {
      e = cgh::encodingForProfile(*profile, s.wavelength);
      if (profile->wavelengthMaxMetres > 0 &&
          (s.wavelength < profile->wavelengthMinMetres || s.wavelength > profile->wavelengthMaxMetres))
        std::fprintf(stderr, "holocast: warning: --wavelength %.0f nm is outside %s's %.0f-%.0f nm\n",
                     s.wavelength * 1e9, profile->name.c_str(), profile->wavelengthMinMetres * 1e9,
                     profile->wavelengthMaxMetres * 1e9);
    }
    e.width = s.width;
    e.height = s.height;
    e.pitchMetres = s.pitch;
    e.wavelengthMetres = s.wavelength;
    if (!o.packing.empty()) {
      cgh::Packing packing = cgh::parsePacking(o.packing, "--packing");
      // "plm" takes its memory layout from the profile (validate() refuses it without one).
      if (packing.kind == cgh::PackingKind::Plm && profile) packing.plm = profile->packing.plm;
      if (packing.kind != e.packing.kind && e.packing.kind == cgh::PackingKind::Plm)
        e.lut = {};  // the PLM's state LUT belongs to its packing
      e.packing = packing;
    }
    // Without a profile the levels are all that the packing carries (256 for gray8, 1024 rgb10).
    if (!profile) e.phaseLevels = e.packing.capacity();
    if (!o.blaze.empty()) e.blaze = cgh::parseBlaze(o.blaze, s.wavelength, s.pitch, "--blaze");
    if (!o.lens.empty()) e.lensFocalMetres = cgh::parseLensFocal(o.lens, "--lens");
    if (!o.lut.empty()) e.lut = cgh::loadPhaseLut(o.lut);
    if (!o.correction.empty()) e.correction = cgh::loadCorrectionMap(o.correction, s.width, s.height, o.correction2pi);
    e.validate();
    q.encoding = e;
  }
  if (o.planes != "repeat" && o.planes != "cycle")
    throwUsage(concat("--planes: '", o.planes, "' is not repeat or cycle"));
  q.cyclePlanes = o.planes == "cycle";
  s.thetaStep = cgh::parseAngle(o.thetaStep, "--theta-step");
  if (o.stride == 0 || o.stride < -1) throwUsage("--stride: must be at least 1");
  s.stride = o.stride > 0 ? o.stride : strideOf(o.quality);
  q.quality = o.stride > 0 ? "stride " + std::to_string(o.stride) : o.quality;
  cgh::parseIntPair(o.offset, "--offset", s.offsetA, s.offsetB);
  s.phaseField = o.phaseField == "zero" ? cgh::PhaseField::Zero : cgh::PhaseField::Lattice;
  s.phaseCell = o.phaseCell == "auto" ? 0.0 : cgh::parseLength(o.phaseCell, "--phase-cell");
  if (o.phaseCell != "auto" && !(s.phaseCell > 0)) throwUsage("--phase-cell: must be positive");
  s.source = o.source == "hit"    ? cgh::SourceModel::Hit
             : o.source == "cell" ? cgh::SourceModel::Cell
                                  : cgh::defaultSource(s.stride);
  s.seed = o.seed;
  s.ka = o.ka;
  s.kd = o.kd;
  if (!o.tMin.empty()) s.tMin = cgh::parseLength(o.tMin, "--t-min");
  q.placement.cameraName = o.camera;
  if (!o.fit.empty()) {
    q.placement.fitDistance = cgh::parseLength(o.fit, "--fit");
    if (!(q.placement.fitDistance > 0)) throwUsage("--fit: must be a positive distance");
  }
  q.backend = o.backend == "cpu"        ? Backend::Cpu
              : o.backend == "fast-cpu" ? Backend::FastCpu
              : o.backend == "vulkan"   ? Backend::Vulkan
                                        : Backend::Auto;
  q.device = o.device;
  q.kernel = parseKernel(o.kernel);
  q.maxTileRows = o.maxTileRows;
  q.force = o.force;
  q.timeSeconds = cgh::parseDuration(o.time, "--time");
  q.animation = anim::AnimationSelection::parse(o.animation);
  q.animationText = o.animation;
  q.animation.loop = o.loop;
  cgh::makeFan(s);  // validates before any file is read
  return q;
}

namespace {

void printWarnings(const std::string& scene, const RenderResult& r) {
  for (const auto& w : r.warnings)
    std::fprintf(stderr, "holocast: warning: %s: %s\n", scene.c_str(), w.c_str());
}

}  // namespace

CLI::App* addRenderCommand(CLI::App& app, RenderOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "render", "Compute the hologram of a glTF scene: PREFIX.npy (complex field), PREFIX.png "
                "(8-bit kinoform), PREFIX.json (metadata)");
  cmd->add_option("scene", o.scene, "Scene file (.gltf or .glb)")->required();
  cmd->add_option("--out", o.out, "Output prefix (writes PREFIX.npy, PREFIX.png, PREFIX.json)")
      ->required();
  addHologramOptions(cmd, o);
  return cmd;
}

CLI::App* addInfoCommand(CLI::App& app, InfoOptions& o) {
  CLI::App* cmd = app.add_subcommand("info", "List the Vulkan devices and their limits (or the monitors)");
  cmd->add_flag("--json", o.json, "Print JSON instead of a table");
  cmd->add_flag("--slms", o.slms, "List the built-in SLM profiles (--slm NAME)");
  cmd->add_flag("--monitors", o.monitors,
                "List the monitors a display sink can use (name, index, position, mode, primary)");
  return cmd;
}

CLI::App* addBenchCommand(CLI::App& app, BenchOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "bench", "Time the README render (pyramids, 1920x1080, interactive) under every kernel: "
               "seconds, rays per second and their ratios");
  cmd->add_option("scene", o.scene, "Scene file (default: samples/scenes/pyramids.gltf)");
  addHologramOptions(cmd, o.render);
  addSlmOptions(cmd, o.render);  // bench --stream times the SLM encoding too
  cmd->add_option("--repeat", o.repeat, "Renders to time (the median is reported)")
      ->check(CLI::Range(1, 100));
  cmd->add_flag("--json", o.json, "Print JSON");
  cmd->add_flag("--anim", o.anim,
                "Time the animation runtime instead: pose + geometry update + BVH refit per frame "
                "of many copies of an animated scene (default: CesiumMan), against a full BVH rebuild");
  cmd->add_flag("--stream", o.stream,
                "Time the frame loop instead (a still scene streamed to the null sink): each "
                "stage, and the overhead beyond the hologram pass (encode, copies, sinks)");
  cmd->add_option("--copies", o.copies,
                  "--anim: copies of the scene (default: enough for 100k triangles)")
      ->check(CLI::Range(1, 100000));
  cmd->add_flag("--soak", o.soak,
                "Stream many small frames instead (each computed, a node moving, to the null sink) "
                "and print resident memory and open files at frame 1000 and at the last: flat, or "
                "exit status 1");
  cmd->add_option("--frames", o.frames,
                  "--anim, --stream, --soak: frames to time (default 120 for --anim, 10 for --stream, "
                  "20000 for --soak)")
      ->check(CLI::Range(2, 1000000));
  cmd->add_option("--kernels", o.kernels,
                  "Kernels to time on the same scene, comma-separated (default: all available: " +
                      benchKernelList() + "); prints each one's time and the ratios to plain and per-ray");
  cmd->add_flag("--scaling", o.scaling,
                "Time each kernel on 12, 576, ~5k and ~100k triangles (pyramids, Fox, CesiumMan, 22 "
                "CesiumMen), 480x270 interactive, --fit 150mm: rays/s and the ratio to 12 triangles");
  cmd->add_option("--plain-cap", o.plainCap,
                  "Ray-triangle tests the plain kernel may run per render (default 2e9); above, it is "
                  "timed on part of the samples, or skipped")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--no-fp64", o.noFp64,
                "Also time each exact GPU kernel's float-float variant (what a device without "
                "shaderFloat64 runs) beside its fp64 one, on the same device");
  cmd->add_flag("--no-accuracy", o.noAccuracy,
                "Skip each kernel's ||dH||/||H|| against the CPU reference (at up to 96x54)");
  return cmd;
}

int runRenderCommand(const RenderOptions& o) {
  RenderRequest q = makeRequest(o, o.scene);
  q.progress = cgh::stderrIsTerminal();
  RenderResult r = runRender(q);
  printWarnings(o.scene, r);
  std::filesystem::path prefix(o.out);
  if (prefix.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(prefix.parent_path(), ec);
    if (ec) throw Error(ErrorKind::Input, "--out: cannot create directory '" +
                                              prefix.parent_path().string() + "': " + ec.message());
  }
  cgh::writeHologramFiles(o.out, r.field, r.width, r.height, renderMetadata(q, r));
  const auto& s = q.settings;
  std::printf("device: %s\n", r.deviceName.c_str());
  std::printf("hologram: %dx%d samples, pitch %s, wavelength %s, fan %dx%d (theta_max %s), "
              "stride %d (%s), offset %d,%d\n",
              s.width, s.height, cgh::formatLength(s.pitch).c_str(),
              cgh::formatLength(s.wavelength).c_str(), r.fan.n, r.fan.n,
              cgh::formatAngle(r.fan.thetaMax).c_str(), s.stride, q.quality.c_str(),
              s.offsetA, s.offsetB);
  std::printf("rays: %s cast, %s hit, in %.2f s (%s; setup %.2f s)\n",
              cgh::formatCount(double(r.raysCast)).c_str(), cgh::formatCount(double(r.raysHit)).c_str(),
              r.seconds, cgh::formatCount(r.seconds > 0 ? r.raysCast / r.seconds : 0, "rays/s").c_str(),
              r.setupSeconds);
  std::printf("wrote %s.npy, %s.png, %s.json\n", o.out.c_str(), o.out.c_str(), o.out.c_str());
  return 0;
}

int runMonitorsInfo(const InfoOptions& o) {
  const std::vector<device::MonitorInfo> monitors = device::listMonitors();
  if (o.json) {
    nlohmann::json list = nlohmann::json::array();
    for (const device::MonitorInfo& m : monitors)
      list.push_back({{"index", m.index},
                      {"name", m.name},
                      {"position_px", {m.x, m.y}},
                      {"mode_px", {m.width, m.height}},
                      {"refresh_hz", m.refreshHz},
                      {"size_mm", {m.widthMm, m.heightMm}},
                      {"primary", m.primary},
                      {"sink", "display:#" + std::to_string(m.index)}});
    std::cout << list.dump(2) << "\n";
    return 0;
  }
  if (monitors.empty()) std::printf("no monitors\n");
  for (const device::MonitorInfo& m : monitors)
    std::printf("#%d %-12s %dx%d @ %d Hz at %d,%d  %d x %d mm%s   --sink display:%s\n", m.index,
                m.name.c_str(), m.width, m.height, m.refreshHz, m.x, m.y, m.widthMm, m.heightMm,
                m.primary ? "  primary (needs --allow-primary)" : "", m.name.c_str());
  return 0;
}

int runSlmsInfo(const InfoOptions& o) {
  nlohmann::json list = nlohmann::json::array();
  for (const std::string& name : cgh::listSlmProfiles()) {
    const cgh::SlmProfile p = cgh::loadSlmProfile(name);
    list.push_back({{"name", p.name}, {"vendor", p.vendor}, {"model", p.model},
                    {"resolution_px", {p.width, p.height}}, {"pitch_m", p.pitchMetres},
                    {"phase_levels", p.phaseLevels}, {"packing", cgh::packingName(p.packing)},
                    {"refresh_hz", p.refreshHz},
                    {"wavelength_m", {p.wavelengthMinMetres, p.wavelengthMaxMetres}}});
    if (!o.json)
      std::printf("%-22s %s %s: %dx%d, %.2f um, %d levels, %s, %.0f Hz, %.0f-%.0f nm\n", p.name.c_str(),
                  p.vendor.c_str(), p.model.c_str(), p.width, p.height, p.pitchMetres * 1e6,
                  p.phaseLevels, cgh::packingName(p.packing).c_str(), p.refreshHz,
                  p.wavelengthMinMetres * 1e9, p.wavelengthMaxMetres * 1e9);
  }
  if (o.json) std::cout << list.dump(2) << "\n";
  return 0;
}

int runInfoCommand(const InfoOptions& o) {
  if (o.monitors) return runMonitorsInfo(o);
  if (o.slms) return runSlmsInfo(o);
  auto devices = gpu::listDevices();
  nlohmann::json list = nlohmann::json::array();
  for (const auto& d : devices) {
    list.push_back({{"index", d.index},
                    {"name", d.name},
                    {"type", d.type},
                    {"api_version", std::to_string(VK_VERSION_MAJOR(d.apiVersion)) + "." +
                                        std::to_string(VK_VERSION_MINOR(d.apiVersion)) + "." +
                                        std::to_string(VK_VERSION_PATCH(d.apiVersion))},
                    {"driver_version", d.driver},
                    {"max_storage_buffer_range_bytes", d.maxStorageBufferRange},
                    {"max_compute_workgroup_count",
                     {d.maxComputeWorkGroupCount[0], d.maxComputeWorkGroupCount[1],
                      d.maxComputeWorkGroupCount[2]}},
                    {"max_compute_workgroup_invocations", d.maxComputeWorkGroupInvocations},
                    {"device_local_bytes", d.deviceLocalBytes},
                    {"largest_device_local_heap_bytes", d.largestDeviceLocalHeap},
                    {"max_memory_allocation_bytes", d.maxMemoryAllocationSize},
                    {"shader_float64", d.shaderFloat64},
                    // What the hologram pass uses: double, or float-float without it.
                    {"fp64", d.float64},
                    {"hologram_precision", d.float64 ? "fp64" : "float-float"},
                    {"usable", d.hasComputeQueue}});
  }
  if (o.json) {
    std::cout << list.dump(2) << "\n";
    return 0;
  }
  if (devices.empty()) std::printf("no Vulkan devices\n");
  for (const auto& d : devices) {
    std::printf("[%u] %s (%s, Vulkan %u.%u, driver %s)%s\n", d.index, d.name.c_str(),
                d.type.c_str(), VK_VERSION_MAJOR(d.apiVersion), VK_VERSION_MINOR(d.apiVersion),
                d.driver.c_str(),
                d.hasComputeQueue ? "" : "  -- unusable: no compute queue");
    std::printf("    storage buffer range %.0f MiB, workgroups %u x %u x %u, invocations %u, "
                "device-local memory %.1f GiB (one allocation at most %.1f GiB), fp64: %s\n",
                d.maxStorageBufferRange / 1048576.0, d.maxComputeWorkGroupCount[0],
                d.maxComputeWorkGroupCount[1], d.maxComputeWorkGroupCount[2],
                d.maxComputeWorkGroupInvocations, d.deviceLocalBytes / 1073741824.0,
                d.maxMemoryAllocationSize / 1073741824.0,
                d.float64 ? "yes"
                : d.shaderFloat64 ? "no (float-float path; HOLOCAST_NO_FP64 is set)"
                                  : "no (float-float path)");
  }
  return 0;
}

namespace {

double median(const std::vector<double>& v) { return cgh::median(v, 0.0); }

int runAnimBench(const BenchOptions& o) {
  const std::string path = o.scene.empty() ? shippedScene("CesiumMan.glb") : o.scene;
  cgh::Scene one = cgh::importGltf(path);
  size_t perCopy = 0;
  for (const cgh::Node& node : one.nodes)
    if (node.mesh >= 0)
      for (const cgh::Primitive& p : one.meshes[size_t(node.mesh)].primitives)
        perCopy += p.indices.size() / 3;
  if (perCopy == 0) throwUsage("bench --anim: " + path + " has no triangles");
  const int copies = o.copies > 0 ? o.copies : int((100000 + perCopy - 1) / perCopy);
  anim::AnimatedSceneOptions options;
  options.selection = anim::AnimationSelection::parse("all");
  options.selection.loop = true;  // every timed frame is a new pose
  anim::AnimatedScene scene(cgh::replicateScene(one, copies, 2.0), options);
  const double dt = 1.0 / 30.0;
  const anim::FrameStats first = scene.advance(0.0);
  if (!scene.stages().animation)
    throwUsage("bench --anim: " + path + " has no animation that moves its meshes");
  const int frameCount = o.frames > 0 ? o.frames : 120;
  std::vector<double> pose, update, refit, frame;
  double worstRatio = 1.0;
  cgh::ProgressBar bar("bench --anim", cgh::stderrIsTerminal());
  for (int f = 1; f <= frameCount; ++f) {
    auto start = std::chrono::steady_clock::now();
    const anim::FrameStats& s = scene.advance(f * dt);
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    pose.push_back(s.poseSeconds);
    update.push_back(s.geometrySeconds);
    if (!s.rebuilt) refit.push_back(s.bvhSeconds);
    frame.push_back(total);
    worstRatio = std::max(worstRatio, s.sahRatio);
    bar.update(double(f) / frameCount);
  }
  bar.finish();
  // A full rebuild of the same (last frame's) triangles.
  std::vector<double> rebuild;
  for (int k = 0; k < 5; ++k) {
    auto start = std::chrono::steady_clock::now();
    cgh::Bvh bvh = cgh::buildBvh(scene.geometry().position);
    rebuild.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  const double poseMs = 1e3 * median(pose), updateMs = 1e3 * median(update),
               refitMs = 1e3 * median(refit), frameMs = 1e3 * median(frame),
               rebuildMs = 1e3 * median(rebuild);
  const auto& totals = scene.totals();
  nlohmann::json j = {{"scene", path},
                      {"copies", copies},
                      {"triangles", scene.geometry().triangleCount()},
                      {"nodes", scene.scene().nodes.size()},
                      {"frames", frameCount},
                      {"threads", 1},
                      {"pose_ms_median", poseMs},
                      {"update_ms_median", updateMs},
                      {"refit_ms_median", refitMs},
                      {"frame_ms_median", frameMs},
                      {"rebuild_ms_median", rebuildMs},
                      {"first_frame_ms", 1e3 * (first.poseSeconds + first.geometrySeconds + first.bvhSeconds)},
                      {"refit_speedup", refitMs > 0 ? rebuildMs / refitMs : 0.0},
                      {"frame_speedup", frameMs > 0 ? (poseMs + updateMs + rebuildMs) / frameMs : 0.0},
                      {"refits", totals.refits},
                      {"rebuilds_after_first", totals.rebuilds - 1},
                      {"sah_ratio_last", scene.last().sahRatio},
                      {"sah_ratio_worst", worstRatio},
                      {"target_frame_ms", 5.0},
                      {"target_speedup", 5.0}};
  if (o.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("bench --anim: %d x %s = %zu triangles, %zu nodes, %d frames at 30 fps, one thread\n",
                copies, path.c_str(), scene.geometry().triangleCount(), scene.scene().nodes.size(),
                frameCount);
    std::printf("  per frame (median): pose %.2f ms + geometry %.2f ms + refit %.2f ms = %.2f ms "
                "(target < 5 ms)\n", poseMs, updateMs, refitMs, frameMs);
    std::printf("  full BVH rebuild %.2f ms: refit %.1fx faster; a frame with refit %.1fx faster "
                "than one with a rebuild (target >= 5x)\n",
                rebuildMs, refitMs > 0 ? rebuildMs / refitMs : 0.0,
                frameMs > 0 ? (poseMs + updateMs + rebuildMs) / frameMs : 0.0);
    std::printf("  %llu refits, %llu rebuilds past the SAH watch (SAH cost over its cost at build: "
                "worst %.3f, threshold %.2f)\n",
                static_cast<unsigned long long>(totals.refits),
                static_cast<unsigned long long>(totals.rebuilds - 1), worstRatio,
                cgh::kBvhRebuildThreshold);
  }
  return 0;
}

}  // namespace

int runStreamBench(const BenchOptions& o);  // stream_command.cpp
int runSoakBench(const BenchOptions& o);    // stream_command.cpp

int runBenchCommand(const BenchOptions& o) {
  if (o.anim) return runAnimBench(o);
  if (o.stream) return runStreamBench(o);
  if (o.soak) return runSoakBench(o);
  if (o.scaling) return runScalingBench(o);
  return runKernelsBench(o);
}

}  // namespace holocast::cli

#include "holocast/anim/scene_posing.h"
#include "holocast/runtime/cli/render_job.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>
#include <cstdlib>
#include <cstring>

#include "holocast/anim/animated_scene.h"
#include "holocast/anim/pose.h"
#include "holocast/gpu/hologram_pass.h"
#include "holocast/gpu/plain_pass.h"
#include "holocast/gpu/vulkan_context.h"
#include "holocast/cgh/bvh.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/fan_window.h"
#include "holocast/cgh/geometry_filter.h"
#include "holocast/cgh/gltf_import.h"
#include "holocast/cgh/hologram_cpu.h"
#include "holocast/cgh/hologram_fast_cpu.h"
#include "holocast/cgh/progress.h"
#include "holocast/runtime/engine/process_usage.h"

namespace holocast::cli {

bool validationRequested() {
  const char* v = std::getenv("HOLOCAST_VALIDATION");
  return v && std::strcmp(v, "0") != 0 && *v;
}

void throwOnValidationMessages(const gpu::VulkanContext& ctx) {
  const auto messages = ctx.validationMessages();
  if (!messages.empty())
    throw Error(ErrorKind::Device, std::to_string(messages.size()) +
                                       " Vulkan validation message(s); first: " + messages[0]);
}

Backend resolveBackend(Backend backend, const std::string& device) {
  if (backend != Backend::Auto) return backend;
  if (!device.empty()) return Backend::Vulkan;
  try {
    for (const gpu::DeviceInfo& d : gpu::listDevices())
      // With or without shaderFloat64 (the float-float kernels, docs/precision.md).
      if (d.type != "cpu" && d.hasComputeQueue) return Backend::Vulkan;
  } catch (const std::exception&) {
    // No Vulkan loader or driver: the CPU it is.
  }
  return Backend::FastCpu;
}

void resolveStreamBackend(RenderRequest& q, const std::string& who) {
  q.backend = resolveBackend(q.backend == Backend::Auto && q.kernel != Kernel::Auto ? Backend::Vulkan
                                                                                    : q.backend,
                             q.device);
  if (q.backend == Backend::Cpu)
    throwUsage("--backend cpu: the double reference is for checks; " + who + " runs on vulkan or fast-cpu");
  if (q.kernel == Kernel::Plain)
    throwUsage("--kernel plain: a bench baseline; " + who + " runs the exact kernels");
}

const char* backendName(Backend backend) {
  switch (backend) {
    case Backend::Vulkan: return "vulkan";
    case Backend::Cpu: return "cpu";
    case Backend::FastCpu: return "fast-cpu";
    case Backend::Auto: break;
  }
  return "auto";
}

double expectedRaysPerSecond(const std::string& type, Backend backend) {
  // Measured orders of magnitude (README, Speed): lavapipe ~4e6 rays/s per core, the CPU
  // reference ~9e6; GPUs are taken at a conservative guess. fast-cpu: 8e7 rays per CPU-second
  // (measured 2026-12-21 with the filter on the README render, 1920x1080 interactive, --source
  // cell: 1.0e8 per CPU-second, on a shared machine; README, Speed).
  const double cores = std::max(1u, std::thread::hardware_concurrency());
  if (backend == Backend::Cpu) return 8e6 * cores;
  if (backend == Backend::FastCpu) return 8e7 * cores;
  if (type == "cpu") return 4e6 * cores;
  if (type == "integrated") return 2e8;
  if (type == "discrete") return 2e9;
  return 1e8;
}

const std::vector<KernelName>& kernelNames() {
  static const std::vector<KernelName> names = {
      {"auto", Kernel::Auto},
      {"per-ray", Kernel::PerRay},
      {"coherent", Kernel::Coherent},
      {"plain", Kernel::Plain},
  };
  return names;
}

Kernel parseKernel(const std::string& name) {
  std::string known;
  for (const KernelName& k : kernelNames()) {
    if (name == k.name) return k.kernel;
    known += std::string(known.empty() ? "" : ", ") + k.name;
  }
  throwUsage("--kernel: '" + name + "' is not one of " + known);
}

const char* kernelName(Kernel kernel) {
  for (const KernelName& k : kernelNames())
    if (k.kernel == kernel) return k.name;
  return "unknown";
}

// Without a scene at hand (the bench's list): what Auto means for a scene below
// kCoherentAutoTriangles, the README's pyramids.
Kernel resolveKernel(Kernel kernel) { return kernel == Kernel::Auto ? Kernel::PerRay : kernel; }

namespace {

std::string humanSeconds(double s) {
  char buf[64];
  if (s < 120) std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 7200) std::snprintf(buf, sizeof buf, "%.0f min", s / 60);
  else if (s < 172800) std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  else if (s < 3.15e7 * 2) std::snprintf(buf, sizeof buf, "%.0f days", s / 86400);
  else std::snprintf(buf, sizeof buf, "%.3g years", s / 3.15e7);
  return buf;
}

void checkEstimate(const RenderRequest& q, RenderResult& r, const cgh::Aabb& bounds,
                   const std::string& deviceName, const std::string& deviceType,
                   Kernel kernel = Kernel::PerRay) {
  // The CPU paths and the plain kernel count the whole strided fan as cast; the exact Vulkan
  // kernels only the culled window.
  const bool cpu = r.backend == Backend::Cpu || r.backend == Backend::FastCpu;
  const bool plain = !cpu && kernel == Kernel::Plain;
  uint64_t rays = 0;
  if (cpu || plain || bounds.empty()) {
    const auto& s = q.settings;
    rays = uint64_t(s.width) * s.height * cgh::stridedRaysPerSample(s, r.fan);
    if (plain && q.sampleLimit > 0)
      rays = rays / (uint64_t(s.width) * s.height) * std::min<uint64_t>(q.sampleLimit, uint64_t(s.width) * s.height);
    if (!cpu && !plain && bounds.empty()) rays = 0;  // an empty scene casts nothing
  } else {
    rays = cgh::estimateRaysCast(bounds, q.settings, r.fan);
  }
  double rate = expectedRaysPerSecond(deviceType, r.backend);
  // The plain kernel tests every triangle per ray: ~16 float tests per exact ray's time.
  if (plain) rate *= 16.0 / std::max<double>(1.0, double(r.triangles));
  r.raysEstimated = rays;
  r.secondsEstimated = double(rays) / rate;
  char line[256];
  std::snprintf(line, sizeof line, "about %.3g rays, %s on %s at ~%.2g rays/s", double(rays),
                humanSeconds(r.secondsEstimated).c_str(), deviceName.c_str(), rate);
  if (r.secondsEstimated > q.refuseAboveSeconds && !q.force)
    throwUsage(std::string("this render would cast ") + line +
               "; choose a coarser --quality, --stride or --theta-step or a smaller --size, or add --force");
  if (q.progress && r.secondsEstimated > 10)
    std::fprintf(stderr, "holocast: estimated %s\n", line);
}

}  // namespace

cgh::SceneGeometry loadRenderGeometry(const RenderRequest& request,
                                          std::vector<std::string>* warnings,
                                          size_t* trianglesBehindPlane) {
  const cgh::Fan fan = cgh::makeFan(request.settings);
  cgh::Scene scene = request.scene ? *request.scene : cgh::importGltf(request.scenePath);
  anim::PlacementOptions placement = request.placement;
  placement.fitHalfAngle = fan.thetaMax;
  // --fit on an animated scene is computed once, from the first frame (t = 0), so that frames
  // at other times show the motion instead of being re-centred.
  cgh::Aabb fitReference;
  if (placement.fitDistance > 0 && (!anim::selectAnimations(scene, request.animation).empty() ||
                                    !request.nodeOffsets.empty())) {
    fitReference = anim::fitReferenceBounds(scene, request.animation, placement);
    placement.fitReference = &fitReference;
  }
  anim::poseScene(scene, request.timeSeconds, request.animation);
  anim::applyNodeOffsets(scene, request.nodeOffsets);
  if (warnings) {
    *warnings = scene.warnings;
    if (std::string note = anim::defaultSelectionNote(scene, request.animation); !note.empty())
      warnings->push_back(note);
  }
  cgh::SceneGeometry geometry = anim::buildSceneGeometry(scene, placement);
  const size_t behind = cgh::removeTrianglesBehindPlane(geometry);
  if (trianglesBehindPlane) *trianglesBehindPlane = behind;
  // The phase t/λ is formed in double: beyond ~100 km its last digits are worth 1e-4 rad at
  // 405 nm, the budget of spec §9 (docs/precision.md).
  constexpr double kMaxReach = 1e5;
  if (!geometry.bounds.empty()) {
    const double reach = std::max({glm::length(geometry.bounds.min), glm::length(geometry.bounds.max)});
    if (!(reach <= kMaxReach))
      throw Error(ErrorKind::Input,
                  request.scenePath + ": geometry reaches " + std::to_string(reach) +
                      " m from the hologram; the phase precision holds to 100 km (docs/precision.md)");
  }
  return geometry;
}

namespace {

// A CPU path's double field, rounded to the file's complex64 (spec §8), and its ray counts.
template <class CpuField>
void takeCpuField(const CpuField& h, RenderResult& result) {
  result.field.resize(h.field.size());
  for (size_t k = 0; k < h.field.size(); ++k)
    result.field[k] = {float(h.field[k].real()), float(h.field[k].imag())};
  result.raysCast = h.raysCast;
  result.raysHit = h.raysHit;
  result.raysNear = h.raysNear;
}

}  // namespace

RenderResult runRender(const RenderRequest& request) {
  using clock = std::chrono::steady_clock;
  auto t0 = clock::now();
  RenderResult result;
  // A Vulkan kernel named on the command line means the Vulkan backend.
  result.backend = resolveBackend(request.backend == Backend::Auto && request.kernel != Kernel::Auto
                                      ? Backend::Vulkan
                                      : request.backend,
                                  request.device);
  // The host memory of the field, refused before the scene is read or anything allocated: on
  // every backend the write's peak (the complex64 field, the .npy bytes and their copy), which
  // the CPU paths' double field with its complex64 copy equals (measured: 23 bytes a sample).
  if (!request.geometryOnly) {
    const int w = request.settings.width, h = request.settings.height;
    engine::requireMemory(kRenderBytesPerSample * uint64_t(w) * uint64_t(h),
                          std::string("the ") + backendName(result.backend) + " render", w, h,
                          double(kRenderBytesPerSample));
  }
  cgh::SceneGeometry geometry =
      loadRenderGeometry(request, &result.warnings, &result.trianglesBehindPlane);
  cgh::HologramSettings settings = request.settings;
  if (settings.cellDistance == 0) settings.cellDistance = cgh::cellReferenceDistance(geometry.bounds);
  result.fan = cgh::makeFan(settings);
  result.cellDistance = settings.cellDistance;
  if (request.geometryOnly) {
    result.triangles = geometry.triangleCount();
    result.width = settings.width;
    result.height = settings.height;
    return result;
  }
  cgh::Bvh bvh = cgh::buildBvh(geometry.position);
  result.triangles = geometry.triangleCount();
  result.width = request.settings.width;
  result.height = request.settings.height;
  result.samplesComputed = size_t(settings.width) * size_t(settings.height);

  cgh::ProgressBar bar("render", request.progress);
  auto cancelled = [&] { return request.cancel && request.cancel->load(); };
  auto progress = [&](double f) { bar.update(f); };
  // The Vulkan passes call it between dispatches on this thread, where an exception unwinds
  // cleanly (the CPU paths have worker threads: they take the flag itself).
  auto vulkanProgress = [&](double f) {
    bar.update(f);
    if (cancelled()) throw RenderCancelled();
  };
  if (result.backend == Backend::FastCpu) {
    cgh::FastCpuOptions options;
    const unsigned threads = std::clamp(std::thread::hardware_concurrency(), 1u, 64u);
    result.deviceName = "cpu-fast (" + std::to_string(threads) + " threads)";
    checkEstimate(request, result, geometry.bounds, result.deviceName, "cpu");
    result.setupSeconds = std::chrono::duration<double>(clock::now() - t0).count();
    auto t1 = clock::now();
    options.threads = threads;
    options.cancel = request.cancel;
    cgh::FastCpuHologram h =
        cgh::computeHologramFastCpu(geometry, bvh, settings, result.fan, progress, options);
    if (cancelled()) throw RenderCancelled();
    result.seconds = std::chrono::duration<double>(clock::now() - t1).count();
    takeCpuField(h, result);
    result.exactFallbacks = h.exactFallbacks;
    result.filterExactTests = h.filterExactTests;
    result.exactCells = h.exactCells;
    result.candidateTests = h.candidateTests;
    result.tiles = h.tiles;
  } else if (result.backend == Backend::Cpu) {
    result.deviceName = "cpu-reference (double)";
    checkEstimate(request, result, geometry.bounds, result.deviceName, "cpu");
    result.setupSeconds = std::chrono::duration<double>(clock::now() - t0).count();
    auto t1 = clock::now();
    cgh::CpuHologram h =
        cgh::computeHologramCpu(geometry, bvh, settings, result.fan, progress, request.cancel);
    if (cancelled()) throw RenderCancelled();
    result.seconds = std::chrono::duration<double>(clock::now() - t1).count();
    takeCpuField(h, result);
  } else {
    const bool validation = validationRequested();
    gpu::VulkanContext ctx(request.device, validation);
    result.deviceName = ctx.info().name;
    checkEstimate(request, result, geometry.bounds, ctx.info().name, ctx.info().type,
                  request.kernel == Kernel::Plain ? Kernel::Plain : Kernel::PerRay);
    if (request.kernel == Kernel::Plain) {
      result.kernel = kernelName(Kernel::Plain);
      // The seed method knows the paper's model only (spec §5b hit).
      if (settings.source != cgh::SourceModel::Hit)
        throwUsage("--kernel plain: computes the paper's --source hit only (give --source hit)");
      gpu::PlainPass pass(ctx, geometry);
      result.setupSeconds = std::chrono::duration<double>(clock::now() - t0).count();
      auto t1 = clock::now();
      gpu::GpuHologram h = pass.compute(settings, result.fan, vulkanProgress, request.sampleLimit);
      result.seconds = std::chrono::duration<double>(clock::now() - t1).count();
      result.samplesComputed =
          request.sampleLimit > 0 ? std::min<size_t>(request.sampleLimit, size_t(settings.width) * settings.height)
                                  : size_t(settings.width) * settings.height;
      result.field = std::move(h.field);
      result.raysCast = h.raysCast;
      result.raysHit = h.raysHit;
      result.raysNear = h.raysNear;
      result.tiles = h.tiles;
    } else {
      gpu::HologramPass pass(ctx, geometry, bvh,
                            resolveKernel(request.kernel, ctx, geometry.triangleCount()),
                            request.precision);
      result.setupSeconds = std::chrono::duration<double>(clock::now() - t0).count();
      auto t1 = clock::now();
      gpu::GpuHologram h = pass.compute(settings, result.fan, vulkanProgress, request.maxTileRows);
      result.seconds = std::chrono::duration<double>(clock::now() - t1).count();
      result.field = std::move(h.field);
      result.raysCast = h.raysCast;
      result.raysHit = h.raysHit;
      result.raysNear = h.raysNear;
      result.tiles = h.tiles;
      result.culled = h.culled;
      result.kernel = gpu::kernelName(h.kernel);
      result.exactFallbacks = h.exactFallbacks;
      result.floatFloat = h.floatFloat;
    }
    throwOnValidationMessages(ctx);
  }
  bar.finish();
  return result;
}

gpu::HologramKernel resolveKernel(Kernel kernel, const gpu::VulkanContext& ctx, size_t triangles) {
  (void)ctx;
  switch (kernel) {
    case Kernel::Coherent: return gpu::HologramKernel::Coherent;
    case Kernel::PerRay: return gpu::HologramKernel::PerRay;
    case Kernel::Plain: return gpu::HologramKernel::Plain;
    case Kernel::Auto: break;
  }
  // Measured on lavapipe (docs/precision.md): per-ray is faster on the 12-triangle pyramids,
  // coherent on CesiumMan's 4,672 triangles.
  return triangles >= kCoherentAutoTriangles ? gpu::HologramKernel::Coherent
                                             : gpu::HologramKernel::PerRay;
}

nlohmann::json renderMetadata(const RenderRequest& q, const RenderResult& r) {
  const auto& s = q.settings;
  nlohmann::json j;
  j["wavelength_m"] = s.wavelength;
  j["pitch_m"] = s.pitch;
  j["width"] = s.width;
  j["height"] = s.height;
  j["theta_step_rad"] = s.thetaStep;
  j["theta_max_rad"] = r.fan.thetaMax;
  j["fan_n"] = r.fan.n;
  j["stride"] = s.stride;
  j["offset"] = {s.offsetA, s.offsetB};
  j["quality"] = q.quality;
  j["rays_cast"] = r.raysCast;
  j["rays_hit"] = r.raysHit;
  j["rays_near"] = r.raysNear;
  j["rays_estimated"] = r.raysEstimated;
  j["triangles_behind_plane"] = r.trianglesBehindPlane;
  j["rays_full_fan"] = uint64_t(s.width) * s.height * cgh::stridedRaysPerSample(s, r.fan);
  j["seconds"] = r.seconds;
  j["setup_seconds"] = r.setupSeconds;
  j["device"] = r.deviceName;
  j["backend"] = backendName(r.backend);
  if (!r.kernel.empty()) j["kernel"] = r.kernel;
  if (!r.kernel.empty() && r.kernel != "plain") j["precision"] = r.floatFloat ? "float-float" : "fp64";
  if (!r.kernel.empty() || r.backend == Backend::FastCpu) j["exact_fallbacks"] = r.exactFallbacks;
  if (r.backend == Backend::FastCpu) {
    j["filter_exact_tests"] = r.filterExactTests;
    j["exact_cells"] = r.exactCells;
    j["candidate_tests"] = r.candidateTests;
  }
  j["scene"] = q.scenePath;
  // What placed and posed the scene, so that `reconstruct --truth` can draw what it shows.
  j["fit_m"] = q.placement.fitDistance;
  j["camera"] = q.placement.cameraName;
  j["animation"] = q.animationText;
  j["loop"] = q.animation.loop;
  j["triangles"] = r.triangles;
  j["time_s"] = q.timeSeconds;
  j["seed"] = s.seed;
  j["phase_field"] = s.phaseField == cgh::PhaseField::Zero ? "zero" : "lattice";
  j["phase_cell_m"] = r.fan.phaseCell;
  j["source"] = s.source == cgh::SourceModel::Cell ? "cell" : "hit";
  if (s.source == cgh::SourceModel::Cell) j["cell_distance_m"] = r.cellDistance;
  j["ka"] = s.ka;
  j["kd"] = s.kd;
  j["culled"] = r.culled;
  j["tiles"] = r.tiles;
  j["warnings"] = r.warnings;
  j["field_dtype"] = "complex64";
  return j;
}

}  // namespace holocast::cli

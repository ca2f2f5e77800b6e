// holocast bench (the default) and bench --scaling: every hologram kernel timed on the same
// scene in one run, with ratios to the plain seed-method kernel and to the per-ray kernel; and
// the same over scenes of 12 to ~100k triangles.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "holocast/cgh/statistics.h"
#include "holocast/runtime/cli/commands.h"
#include "holocast/runtime/cli/render_job.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/gltf_import.h"
#include "holocast/cgh/progress.h"
#include "holocast/cgh/scene.h"
#include "holocast/cgh/scene_builder.h"
#include "holocast/cgh/units.h"

namespace holocast::cli {

namespace {

// The kernels the bench times, one row each: a kernel or backend joins `holocast bench` (its
// default list, --kernels, the ratios) by its row here. byDefault: in the default list.
struct BenchKernel {
  const char* name;
  Backend backend;
  Kernel kernel;
  bool exact;      // meets spec §9 against the CPU reference (plain does not)
  bool byDefault;
  bool floatFloat = false;  // the float-float variant, even on a device with shaderFloat64
};

const std::vector<BenchKernel>& benchKernels() {
  static const std::vector<BenchKernel> kernels = {
      {"plain", Backend::Vulkan, Kernel::Plain, false, true},
      {"per-ray", Backend::Vulkan, Kernel::PerRay, true, true},
      {"coherent", Backend::Vulkan, Kernel::Coherent, true, true},
      {"fast-cpu", Backend::FastCpu, Kernel::Auto, true, true},
      {"cpu", Backend::Cpu, Kernel::Auto, true, false},  // the double reference
      // bench --no-fp64 (or --kernels naming them): each exact GPU kernel's float-float variant,
      // timed beside its fp64 one on the same device (docs/precision.md).
      {"per-ray (float-float)", Backend::Vulkan, Kernel::PerRay, true, false, true},
      {"coherent (float-float)", Backend::Vulkan, Kernel::Coherent, true, false, true},
  };
  return kernels;
}

const BenchKernel& findKernel(const std::string& name) {
  std::string known;
  for (const BenchKernel& k : benchKernels()) {
    if (name == k.name) return k;
    known += std::string(known.empty() ? "" : ", ") + k.name;
  }
  throwUsage("--kernels: '" + name + "' is not one of " + known);
}

// What the run times: --kernels, else the kernel --kernel or --backend names, else the defaults.
std::vector<const BenchKernel*> selectedKernels(const BenchOptions& o) {
  std::vector<const BenchKernel*> list;
  if (!o.kernels.empty()) {
    std::stringstream in(o.kernels);
    std::string name;
    while (std::getline(in, name, ',')) {
      if (name.empty()) continue;
      const BenchKernel* k = &findKernel(name);
      if (std::find(list.begin(), list.end(), k) == list.end()) list.push_back(k);
    }
    if (list.empty()) throwUsage("--kernels: no kernel named");
  } else if (o.render.backend == "cpu") {
    list.push_back(&findKernel("cpu"));
  } else if (o.render.kernel != "auto") {
    list.push_back(&findKernel(kernelName(resolveKernel(parseKernel(o.render.kernel)))));
  } else {
    for (const BenchKernel& k : benchKernels())
      if (k.byDefault) list.push_back(&k);
  }
  // --no-fp64: each exact Vulkan kernel's float-float row right after its own.
  if (o.noFp64) {
    std::vector<const BenchKernel*> both;
    for (const BenchKernel* k : list) {
      both.push_back(k);
      if (k->backend != Backend::Vulkan || !k->exact || k->floatFloat) continue;
      const BenchKernel* ff = &findKernel(std::string(k->name) + " (float-float)");
      if (std::find(list.begin(), list.end(), ff) == list.end()) both.push_back(ff);
    }
    list = both;
  }
  return list;
}

double median(const std::vector<double>& v) { return cgh::median(v, 0.0); }

uint64_t fanRaysPerSample(const RenderRequest& q) {
  const cgh::Fan fan = cgh::makeFan(q.settings);
  const auto& s = q.settings;
  return cgh::stridedRaysPerSample(s, fan);
}

// One kernel's timing on one scene.
struct KernelRun {
  const BenchKernel* kernel = nullptr;
  bool skipped = false;
  std::string note;  // why it was skipped, or how it was timed
  std::vector<double> seconds;
  double secondsMedian = 0;
  double setupSeconds = 0;
  size_t samples = 0;       // the hologram's
  size_t samplesTimed = 0;  // fewer for a capped plain kernel
  uint64_t raysCast = 0, raysHit = 0;
  std::string device;
  double relError = -1;     // ||H - H_cpu|| / ||H_cpu|| at the accuracy size; < 0: not measured

  double perSample() const { return samplesTimed > 0 ? secondsMedian / double(samplesTimed) : 0.0; }
  double raysPerSecond() const { return secondsMedian > 0 ? double(raysCast) / secondsMedian : 0.0; }
};

// The plain kernel's cost is samples x rays x triangles ray-triangle tests. Returns the samples
// to time (all, or a multiple of 64 that keeps the tests near the cap), or 0 to skip; `note`
// says which and why.
size_t plainSamples(size_t samples, uint64_t raysPerSample, size_t triangles, double cap,
                    double measuredTestsPerSecond, std::string& note) {
  const double perSample = double(raysPerSample) * double(std::max<size_t>(triangles, 1));
  const double total = perSample * double(samples);
  if (total <= cap) return samples;
  char buf[512];
  if (64.0 * perSample > 4.0 * cap) {
    std::snprintf(buf, sizeof buf,
                  "skipped: %.3g ray-triangle tests for the whole hologram, %.3g for even 64 samples "
                  "(--plain-cap %.3g); the plain kernel's cost is samples x rays x triangles",
                  total, 64.0 * perSample, cap);
    note = buf;
    if (measuredTestsPerSecond > 0) {
      std::snprintf(buf, sizeof buf, "; about %.3g s at the %.3g tests/s measured here",
                    total / measuredTestsPerSecond, measuredTestsPerSecond);
      note += buf;
    }
    return 0;
  }
  size_t limit = size_t(std::ceil(cap / perSample));
  limit = std::max<size_t>(64, (limit + 63) / 64 * 64);
  if (limit >= samples) return samples;
  std::snprintf(buf, sizeof buf,
                "timed on the first %zu of %zu samples (%.3g of %.3g ray-triangle tests, "
                "--plain-cap %.3g): every sample costs the same in this kernel",
                limit, samples, perSample * double(limit), total, cap);
  note = buf;
  return limit;
}

RenderRequest requestFor(const RenderRequest& base, const BenchKernel& k) {
  RenderRequest q = base;
  q.backend = k.backend;
  q.kernel = k.kernel;
  if (k.floatFloat) q.precision = gpu::KernelPrecision::FloatFloat;
  return q;
}

// Times kernel k on base's scene `repeat` times; keeps the first run's field in `field` when
// asked.
KernelRun timeKernel(const RenderRequest& base, const BenchKernel& k, int repeat, size_t triangles,
                     double plainCap, double measuredTestsPerSecond,
                     std::vector<std::complex<float>>* field = nullptr) {
  KernelRun run;
  run.kernel = &k;
  RenderRequest q = requestFor(base, k);
  run.samples = size_t(q.settings.width) * size_t(q.settings.height);
  run.samplesTimed = run.samples;
  if (k.backend == Backend::Vulkan && k.kernel == Kernel::Plain) {
    run.samplesTimed = plainSamples(run.samples, fanRaysPerSample(q), triangles, plainCap,
                                    measuredTestsPerSecond, run.note);
    if (run.samplesTimed == 0) {
      run.skipped = true;
      return run;
    }
    if (run.samplesTimed < run.samples) q.sampleLimit = run.samplesTimed;
    q.force = true;  // the cap above is the plain kernel's limit
  }
  for (int r = 0; r < repeat; ++r) {
    RenderResult result = runRender(q);
    run.seconds.push_back(result.seconds);
    if (r == 0) {
      run.setupSeconds = result.setupSeconds;
      run.raysCast = result.raysCast;
      run.raysHit = result.raysHit;
      // A kernel that ran float-float says so (HOLOCAST_NO_FP64, or a device without fp64).
      run.device = result.deviceName + (result.floatFloat && !k.floatFloat ? " (float-float)" : "");
      run.samplesTimed = result.samplesComputed > 0 ? result.samplesComputed : run.samples;
      if (field) *field = std::move(result.field);
    }
  }
  run.secondsMedian = median(run.seconds);
  return run;
}

double relativeError(const std::vector<std::complex<float>>& a,
                     const std::vector<std::complex<float>>& ref, size_t n) {
  double diff = 0, norm = 0;
  n = std::min({n, a.size(), ref.size()});
  for (size_t k = 0; k < n; ++k) {
    const std::complex<double> x(a[k]), y(ref[k]);
    diff += std::norm(x - y);
    norm += std::norm(y);
  }
  return norm > 0 ? std::sqrt(diff / norm) : std::sqrt(diff);
}

const KernelRun* findRun(const std::vector<KernelRun>& runs, const char* name) {
  for (const KernelRun& r : runs)
    if (std::string(r.kernel->name) == name && !r.skipped && r.secondsMedian > 0) return &r;
  return nullptr;
}

// ratio_vs_X: X's seconds per sample over this kernel's (> 1: this kernel is faster).
nlohmann::json ratio(const KernelRun& r, const KernelRun* to) {
  if (!to || r.skipped || r.perSample() <= 0) return nullptr;
  return to->perSample() / r.perSample();
}

double plainTestsPerSecond(const KernelRun& r, uint64_t raysPerSample, size_t triangles) {
  if (r.skipped || r.secondsMedian <= 0) return 0;
  return double(r.samplesTimed) * double(raysPerSample) * double(triangles) / r.secondsMedian;
}

nlohmann::json runJson(const KernelRun& r, const std::vector<KernelRun>& all) {
  nlohmann::json j = {{"name", r.kernel->name},
                      {"backend", backendName(r.kernel->backend)},
                      {"exact", r.kernel->exact},
                      {"skipped", r.skipped},
                      {"note", r.note},
                      {"samples", r.samples},
                      {"samples_timed", r.samplesTimed}};
  if (r.skipped) {
    for (const char* key : {"device", "seconds", "seconds_all", "setup_seconds", "rays_cast",
                            "rays_hit", "rays_per_second", "ratio_vs_plain", "ratio_vs_per_ray",
                            "rel_error_vs_cpu"})
      j[key] = nullptr;
    return j;
  }
  j["device"] = r.device;
  j["seconds"] = r.secondsMedian;
  j["seconds_all"] = r.seconds;
  j["setup_seconds"] = r.setupSeconds;
  j["rays_cast"] = r.raysCast;
  j["rays_hit"] = r.raysHit;
  j["rays_per_second"] = r.raysPerSecond();
  j["ratio_vs_plain"] = ratio(r, findRun(all, "plain"));
  j["ratio_vs_per_ray"] = ratio(r, findRun(all, "per-ray"));
  j["rel_error_vs_cpu"] = r.relError >= 0 ? nlohmann::json(r.relError) : nlohmann::json(nullptr);
  return j;
}

size_t triangleCount(const RenderRequest& base) {
  RenderRequest q = base;
  q.geometryOnly = true;
  return runRender(q).triangles;
}

std::string fmtRatio(const nlohmann::json& v) {
  if (v.is_null()) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2fx", v.get<double>());
  return buf;
}

}  // namespace

std::string benchKernelList() {
  std::string list;
  for (const BenchKernel& k : benchKernels())
    if (k.byDefault) list += std::string(list.empty() ? "" : ",") + k.name;
  return list;
}

int runKernelsBench(const BenchOptions& o) {
  const std::string scene = o.scene.empty() ? shippedScene("pyramids.gltf") : o.scene;
  RenderRequest base = makeRequest(o.render, scene);
  base.progress = cgh::stderrIsTerminal();
  // The kernels are compared on the paper's model (spec §5b hit): the plain seed method knows
  // no other, and the models cost the same per ray on the exact kernels.
  base.settings.source = cgh::SourceModel::Hit;
  const std::vector<const BenchKernel*> kernels = selectedKernels(o);
  const size_t triangles = triangleCount(base);
  const uint64_t raysPerSample = fanRaysPerSample(base);

  std::vector<KernelRun> runs;
  double testsPerSecond = 0;
  for (const BenchKernel* k : kernels) {
    runs.push_back(timeKernel(base, *k, o.repeat, triangles, o.plainCap, testsPerSecond));
    if (k->kernel == Kernel::Plain && k->backend == Backend::Vulkan)
      testsPerSecond = plainTestsPerSecond(runs.back(), raysPerSample, triangles);
  }

  // Accuracy: each kernel against the double CPU reference, on the same scene and settings at
  // up to 96x54 samples (cheap; the kernels' errors do not depend on the size).
  nlohmann::json accuracy = nullptr;
  if (!o.noAccuracy) {
    RenderRequest small = base;
    small.progress = false;
    small.settings.width = std::min(base.settings.width, 96);
    small.settings.height = std::min(base.settings.height, 54);
    std::vector<std::complex<float>> reference;
    const KernelRun cpu = timeKernel(small, findKernel("cpu"), 1, triangles, o.plainCap, 0, &reference);
    for (KernelRun& r : runs) {
      if (r.skipped) continue;
      if (r.kernel->backend == Backend::Cpu) {
        r.relError = 0;
        continue;
      }
      std::vector<std::complex<float>> field;
      const KernelRun check = timeKernel(small, *r.kernel, 1, triangles, o.plainCap, testsPerSecond, &field);
      if (!check.skipped) r.relError = relativeError(field, reference, check.samplesTimed);
    }
    accuracy = {{"width", small.settings.width},
                {"height", small.settings.height},
                {"reference", "cpu (double)"},
                {"reference_seconds", cpu.secondsMedian}};
  }

  // The legacy single-kernel fields describe the default kernel (else the first timed).
  const KernelRun* lead = findRun(runs, kernelName(resolveKernel(Kernel::Auto)));
  for (const KernelRun& r : runs)
    if (!lead && !r.skipped) lead = &r;
  const auto& s = base.settings;
  const cgh::Fan fan = cgh::makeFan(s);
  nlohmann::json list = nlohmann::json::array();
  for (const KernelRun& r : runs) list.push_back(runJson(r, runs));
  nlohmann::json j = {{"scene", scene},
                      {"triangles", triangles},
                      {"width", s.width},
                      {"height", s.height},
                      {"stride", s.stride},
                      {"fan_n", fan.n},
                      {"quality", base.quality},
                      {"repeat", o.repeat},
                      {"rays_per_sample", raysPerSample},
                      {"kernels", list},
                      {"ratio_definition",
                       "ratio_vs_X = seconds per sample of X / seconds per sample of this kernel (> 1: "
                       "this kernel is faster)"},
                      {"accuracy", accuracy}};
  if (lead) {
    j["kernel"] = lead->kernel->name;
    j["device"] = lead->device;
    j["backend"] = backendName(lead->kernel->backend);
    j["rays_cast"] = lead->raysCast;
    j["rays_hit"] = lead->raysHit;
    j["seconds_median"] = lead->secondsMedian;
    j["seconds_all"] = lead->seconds;
    j["setup_seconds"] = lead->setupSeconds;
    j["rays_per_second"] = lead->raysPerSecond();
    j["samples_per_second"] = lead->secondsMedian > 0 ? double(lead->samplesTimed) / lead->secondsMedian : 0.0;
  }
  if (o.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("bench: %s (%zu triangles), %dx%d samples, fan %d, stride %d (%s), %llu rays per sample\n",
              scene.c_str(), triangles, s.width, s.height, fan.n, s.stride, base.quality.c_str(),
              static_cast<unsigned long long>(raysPerSample));
  int nameWidth = 9;
  for (const KernelRun& r : runs) nameWidth = std::max(nameWidth, int(std::strlen(r.kernel->name)));
  std::printf("  %-*s %10s %11s %11s %11s %9s %10s %10s  %s\n", nameWidth, "kernel", "seconds", "rays cast",
              "rays hit", "rays/s", "vs plain", "vs per-ray", "|dH|/|H|", "device");
  for (size_t k = 0; k < runs.size(); ++k) {
    const KernelRun& r = runs[k];
    if (r.skipped) {
      std::printf("  %-*s %s\n", nameWidth, r.kernel->name, r.note.c_str());
      continue;
    }
    char err[32] = "-";
    if (r.relError >= 0) std::snprintf(err, sizeof err, "%.2g", r.relError);
    std::printf("  %-*s %10.2f %11s %11s %11s %9s %10s %10s  %s\n", nameWidth, r.kernel->name, r.secondsMedian,
                cgh::formatCount(double(r.raysCast)).c_str(), cgh::formatCount(double(r.raysHit)).c_str(),
                cgh::formatCount(r.raysPerSecond()).c_str(), fmtRatio(list[k]["ratio_vs_plain"]).c_str(),
                fmtRatio(list[k]["ratio_vs_per_ray"]).c_str(), err, r.device.c_str());
    if (!r.note.empty()) std::printf("  %-*s (%s)\n", nameWidth, "", r.note.c_str());
  }
  std::printf("  seconds: median of %d; vs X: X's seconds per sample over this kernel's (> 1: faster);\n"
              "  |dH|/|H|: against the double CPU reference at %dx%d\n",
              o.repeat, std::min(s.width, 96), std::min(s.height, 54));
  return 0;
}

namespace {

// The scaling bench's scenes, one row each.
struct ScalingScene {
  const char* name;
  const char* file;  // shippedScene's file name
  int copies;  // > 1: that many copies side by side (cgh::replicateScene, 2 m apart)
};

const std::vector<ScalingScene>& scalingScenes() {
  static const std::vector<ScalingScene> scenes = {
      {"pyramids", "pyramids.gltf", 1},
      {"fox", "Fox.glb", 1},
      {"cesium-man", "CesiumMan.glb", 1},
      {"cesium-man-x22", "CesiumMan.glb", 22},
  };
  return scenes;
}

}  // namespace

int runScalingBench(const BenchOptions& o) {
  RenderOptions options = o.render;
  if (options.size.empty() && options.slm.empty()) options.size = "480x270";
  if (options.fit.empty()) options.fit = "150mm";
  const std::vector<const BenchKernel*> kernels = selectedKernels(o);
  const bool terminal = cgh::stderrIsTerminal();

  struct SceneRuns {
    const ScalingScene* scene;
    size_t triangles = 0;
    std::vector<KernelRun> runs;
  };
  std::vector<SceneRuns> results;
  std::vector<double> testsPerSecond(kernels.size(), 0.0);
  uint64_t raysPerSample = 0;
  RenderRequest first;
  for (const ScalingScene& sc : scalingScenes()) {
    const std::string path = shippedScene(sc.file);
    RenderRequest base = makeRequest(options, path);
    base.progress = terminal;
    base.settings.source = cgh::SourceModel::Hit;  // as runKernelsBench: the plain kernel's
    if (sc.copies > 1)
      base.scene = std::make_shared<cgh::Scene>(
          cgh::replicateScene(cgh::importGltf(path), sc.copies, 2.0));
    if (results.empty()) first = base;
    raysPerSample = fanRaysPerSample(base);
    SceneRuns sr;
    sr.scene = &sc;
    sr.triangles = triangleCount(base);
    for (size_t k = 0; k < kernels.size(); ++k) {
      if (terminal)
        std::fprintf(stderr, "bench --scaling: %s (%zu triangles), %s\n", sc.name, sr.triangles, kernels[k]->name);
      sr.runs.push_back(timeKernel(base, *kernels[k], o.repeat, sr.triangles, o.plainCap, testsPerSecond[k]));
      if (kernels[k]->kernel == Kernel::Plain && kernels[k]->backend == Backend::Vulkan && testsPerSecond[k] == 0)
        testsPerSecond[k] = plainTestsPerSecond(sr.runs.back(), raysPerSample, sr.triangles);
    }
    results.push_back(std::move(sr));
  }

  const auto& s = first.settings;
  nlohmann::json scenes = nlohmann::json::array();
  for (const SceneRuns& sr : results) {
    nlohmann::json list = nlohmann::json::array();
    for (size_t k = 0; k < sr.runs.size(); ++k) {
      const KernelRun& r = sr.runs[k];
      nlohmann::json j = runJson(r, sr.runs);
      j.erase("rel_error_vs_cpu");
      const KernelRun& base = results.front().runs[k];
      j["ratio_vs_12_triangles"] =
          (r.skipped || base.skipped || base.raysPerSecond() <= 0)
              ? nlohmann::json(nullptr)
              : nlohmann::json(r.raysPerSecond() / base.raysPerSecond());
      list.push_back(j);
    }
    scenes.push_back({{"name", sr.scene->name},
                      {"path", shippedScene(sr.scene->file)},
                      {"copies", sr.scene->copies},
                      {"triangles", sr.triangles},
                      {"kernels", list}});
  }
  nlohmann::json j = {{"width", s.width},
                      {"height", s.height},
                      {"stride", s.stride},
                      {"quality", first.quality},
                      {"fit_m", first.placement.fitDistance},
                      {"rays_per_sample", raysPerSample},
                      {"repeat", o.repeat},
                      {"scenes", scenes},
                      {"ratio_definition",
                       "ratio_vs_12_triangles = rays cast per second on this scene / on the pyramids, "
                       "same kernel"}};
  if (o.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("bench --scaling: %dx%d samples, stride %d (%s), --fit %.0f mm, %llu rays per sample\n",
              s.width, s.height, s.stride, first.quality.c_str(), first.placement.fitDistance * 1e3,
              static_cast<unsigned long long>(raysPerSample));
  std::printf("  %-15s %9s  %-8s %10s %11s %11s %10s\n", "scene", "triangles", "kernel", "seconds",
              "rays cast", "rays/s", "vs 12 tri");
  for (size_t n = 0; n < results.size(); ++n)
    for (size_t k = 0; k < results[n].runs.size(); ++k) {
      const KernelRun& r = results[n].runs[k];
      const std::string name = k == 0 ? results[n].scene->name : "";
      const std::string tris = k == 0 ? std::to_string(results[n].triangles) : "";
      if (r.skipped) {
        std::printf("  %-15s %9s  %-8s %s\n", name.c_str(), tris.c_str(), r.kernel->name, r.note.c_str());
        continue;
      }
      std::printf("  %-15s %9s  %-8s %10.2f %11s %11s %10s\n", name.c_str(), tris.c_str(),
                  r.kernel->name, r.secondsMedian, cgh::formatCount(double(r.raysCast)).c_str(),
                  cgh::formatCount(r.raysPerSecond()).c_str(),
                  fmtRatio(scenes[n]["kernels"][k]["ratio_vs_12_triangles"]).c_str());
      if (r.samplesTimed < r.samples) std::printf("  %-15s %9s  %-8s (%s)\n", "", "", "", r.note.c_str());
    }
  std::printf("  vs 12 tri: rays cast per second over the same kernel's on the pyramids. The BVH "
              "kernels' cost grows with samples x rays, hardly with triangles; the plain kernel's "
              "with samples x rays x triangles.\n");
  return 0;
}

}  // namespace holocast::cli

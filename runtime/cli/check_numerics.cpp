#include "holocast/runtime/cli/check_numerics.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <tuple>

#include "holocast/gpu/hologram_pass.h"
#include "holocast/cgh/bvh.h"
#include "holocast/cgh/stiff_cases.h"
#include "holocast/runtime/cli/render_job.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/geometry_filter.h"
#include "holocast/cgh/hologram_cpu.h"
#include "holocast/cgh/numerics_float32.h"
#include "holocast/cgh/phase_field.h"
#include "holocast/cgh/progress.h"

namespace holocast::cli {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kDeg = kPi / 180.0;
constexpr uint32_t kMiss = 0xFFFFFFFFu;

// ---- Comparison -----------------------------------------------------------------------------
template <class T>
void fieldError(const std::vector<std::complex<T>>& field,
                const std::vector<std::complex<double>>& reference, PathComparison& into) {
  double diff = 0, norm = 0;
  for (size_t k = 0; k < field.size() && k < reference.size(); ++k) {
    const std::complex<double> v(field[k].real(), field[k].imag());
    if (!std::isfinite(v.real()) || !std::isfinite(v.imag())) into.finite = false;
    diff += std::norm(v - reference[k]);
    norm += std::norm(reference[k]);
  }
  into.fieldError = norm > 0 ? std::sqrt(diff / norm) : std::sqrt(diff);
  if (field.size() != reference.size()) into.fieldError = INFINITY;
}

bool recordsFinite(const std::vector<cgh::RayRecord>& records) {
  for (const auto& r : records)
    if (!std::isfinite(r.t) || !std::isfinite(r.cycles)) return false;
  return true;
}

const char* fieldName(cgh::PhaseField f) {
  return f == cgh::PhaseField::Zero ? "zero" : "lattice";
}

}  // namespace

void compareRays(const std::vector<cgh::RayRecord>& reference,
                 const std::vector<cgh::RayRecord>& other, PathComparison& into) {
  const size_t common = std::min(reference.size(), other.size());
  for (size_t k = 0; k < common; ++k) {
    const cgh::RayRecord& a = reference[k];
    const cgh::RayRecord& b = other[k];
    if (!a.wasCast && !b.wasCast) continue;
    ++into.tracedRays;
    if (a.wasCast != b.wasCast || a.triangle != b.triangle) {
      ++into.disagreeRays;
      continue;
    }
    if (a.triangle == kMiss) continue;
    if (!std::isfinite(b.t) || !std::isfinite(b.cycles)) {
      into.finite = false;
      continue;
    }
    double turns = b.cycles - a.cycles;
    turns -= std::round(turns);  // [-1/2, 1/2]: the phase wrapped to (−π, π]
    into.worstPhase = std::max(into.worstPhase, std::fabs(kTwoPi * turns));
  }
  // A record one path has and the other lacks is a ray decided differently.
  const size_t extra = std::max(reference.size(), other.size()) - common;
  into.tracedRays += extra;
  into.disagreeRays += extra;
  into.disagreeShare = into.tracedRays ? double(into.disagreeRays) / double(into.tracedRays) : 0;
}

NumericsFields computeNumericsFields(gpu::VulkanContext& ctx, const NumericsCase& c,
                                     gpu::HologramKernel kernel) {
  using clock = std::chrono::steady_clock;
  auto since = [](clock::time_point t) {
    return std::chrono::duration<double>(clock::now() - t).count();
  };
  const cgh::SceneGeometry& g = c.geometry;
  const cgh::HologramSettings& s = c.settings;
  const cgh::Fan fan = cgh::makeFan(s);
  const cgh::Bvh bvh = cgh::buildBvh(g.position);
  NumericsFields f;

  auto t0 = clock::now();
  cgh::CpuHologram cpu = cgh::computeHologramCpu(g, bvh, s, fan);
  f.reference = std::move(cpu.field);
  f.referenceCast = cpu.raysCast;
  f.referenceHit = cpu.raysHit;
  f.referenceNear = cpu.raysNear;
  for (auto [i, j] : c.traced)
    f.referenceRays.push_back(cgh::traceSampleCpu(g, bvh, s, fan, i, j));
  f.referenceSeconds = since(t0);

  const size_t messagesBefore = ctx.validationMessages().size();
  t0 = clock::now();
  {
    gpu::HologramPass pass(ctx, g, bvh, kernel);
    gpu::GpuHologram h = pass.compute(s, fan);
    f.vulkan = std::move(h.field);
    f.vulkanCast = h.raysCast;
    f.vulkanHit = h.raysHit;
    f.vulkanNear = h.raysNear;
    for (auto [i, j] : c.traced) f.vulkanRays.push_back(pass.traceSample(s, fan, i, j));
  }
  f.vulkanSeconds = since(t0);
  const auto messages = ctx.validationMessages();
  f.validationMessages.assign(messages.begin() + long(std::min(messagesBefore, messages.size())),
                              messages.end());

  t0 = clock::now();
  const cgh::Float32Scene scene = cgh::makeFloat32Scene(g);
  cgh::Float32Hologram contrast = cgh::computeHologramFloat32(g, scene, s, fan);
  f.float32 = std::move(contrast.field);
  f.float32Cast = contrast.raysCast;
  f.float32Hit = contrast.raysHit;
  f.float32Near = contrast.raysNear;
  for (auto [i, j] : c.traced)
    f.float32Rays.push_back(cgh::traceSampleFloat32(g, scene, s, fan, i, j));
  f.float32Seconds = since(t0);
  return f;
}

NumericsResult evaluateNumericsCase(const NumericsCase& c, const NumericsFields& f) {
  const cgh::HologramSettings& s = c.settings;
  NumericsResult r;
  r.name = c.name;
  r.stresses = c.stresses;
  r.distance = c.distance;
  r.wavelength = s.wavelength;
  r.pitch = s.pitch;
  r.thetaStep = s.thetaStep;
  r.width = s.width;
  r.height = s.height;
  r.stride = s.stride;
  r.phaseField = s.phaseField;
  r.triangles = c.geometry.triangleCount();
  const cgh::Fan fan = cgh::makeFan(s);
  r.fanN = fan.n;
  r.raysPerSample = cgh::stridedRaysPerSample(s, fan);
  r.referenceCast = f.referenceCast;
  r.referenceHit = f.referenceHit;
  r.referenceNear = f.referenceNear;
  r.referenceSeconds = f.referenceSeconds;

  double norm = 0;
  for (const auto& v : f.reference) {
    if (!std::isfinite(v.real()) || !std::isfinite(v.imag())) r.referenceFinite = false;
    norm += std::norm(v);
  }
  r.referenceNorm = std::sqrt(norm);
  for (const auto& rays : f.referenceRays) {
    if (!recordsFinite(rays)) r.referenceFinite = false;
    for (const auto& ray : rays)
      if (ray.triangle != kMiss) r.maxDistance = std::max(r.maxDistance, ray.t);
  }
  r.float32PhaseQuantum = kTwoPi / s.wavelength * r.maxDistance * std::ldexp(1.0, -24);

  auto compare = [&](const auto& field, const std::vector<std::vector<cgh::RayRecord>>& rays,
                     PathComparison& into) {
    fieldError(field, f.reference, into);
    for (size_t k = 0; k < f.referenceRays.size(); ++k) {
      if (k >= rays.size()) {
        compareRays(f.referenceRays[k], {}, into);
        continue;
      }
      if (!recordsFinite(rays[k])) into.finite = false;
      compareRays(f.referenceRays[k], rays[k], into);
    }
  };
  compare(f.vulkan, f.vulkanRays, r.vulkan);
  r.vulkan.raysCast = f.vulkanCast;
  r.vulkan.raysHit = f.vulkanHit;
  r.vulkan.raysNear = f.vulkanNear;
  r.vulkan.seconds = f.vulkanSeconds;
  compare(f.float32, f.float32Rays, r.float32);
  r.float32.raysCast = f.float32Cast;
  r.float32.raysHit = f.float32Hit;
  r.float32.raysNear = f.float32Near;
  r.float32.seconds = f.float32Seconds;

  char buf[160];
  if (!r.referenceFinite) r.failures.push_back("reference: NaN or Inf in the field or a ray");
  if (!(r.referenceNorm > 0))
    r.failures.push_back("reference field is zero: the case sees nothing and tests nothing");
  if (!r.vulkan.finite) r.failures.push_back("vulkan: NaN or Inf in the field or a ray");
  if (!(r.vulkan.fieldError <= kNumericsTolerance)) {
    std::snprintf(buf, sizeof buf, "vulkan: |dH|/|H| = %.3g exceeds %.0e (SPEC 9)",
                  r.vulkan.fieldError, kNumericsTolerance);
    r.failures.push_back(buf);
  }
  if (!f.validationMessages.empty())
    r.failures.push_back(std::to_string(f.validationMessages.size()) +
                         " validation message(s); first: " + f.validationMessages.front());
  return r;
}

std::vector<NumericsResult> runNumericsSuite(gpu::VulkanContext& ctx, NumericsSize size,
                                             gpu::HologramKernel kernel,
                                             const std::string& only) {
  std::vector<NumericsCase> cases = numericsCases(size);
  if (!only.empty()) {
    auto it = std::find_if(cases.begin(), cases.end(),
                           [&](const NumericsCase& c) { return c.name == only; });
    if (it == cases.end()) {
      std::string names;
      for (const auto& c : cases) names += (names.empty() ? "" : ", ") + c.name;
      throwUsage("--case: no case named '" + only + "' (cases: " + names + ")");
    }
    cases = {*it};
  }
  std::vector<NumericsResult> results;
  cgh::ProgressBar bar("check-numerics", cgh::stderrIsTerminal());
  for (size_t k = 0; k < cases.size(); ++k) {
    results.push_back(evaluateNumericsCase(cases[k], computeNumericsFields(ctx, cases[k], kernel)));
    bar.update(double(k + 1) / double(cases.size()));
  }
  bar.finish();
  return results;
}

// ---- The command ----------------------------------------------------------------------------
CLI::App* addCheckNumericsCommand(CLI::App& app, CheckNumericsOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "check-numerics",
      "Run the stiffness suite (SPEC 9): Vulkan vs the double CPU reference on stiff cases, "
      "with a naive float32 k*t kernel for contrast; exit 1 if Vulkan exceeds 1e-4");
  cmd->add_flag("--quick", o.quick, "The test sizes (smaller holograms and fans)");
  cmd->add_flag("--json", o.json, "Print JSON instead of the table");
  cmd->add_option("--case", o.caseName, "Run only this case (see --list)");
  cmd->add_flag("--list", o.list, "List the cases and what each stresses");
  cmd->add_option("--device", o.device, "Vulkan device by name substring or index (holocast info)");
  cmd->add_option("--kernel", o.kernel, "Vulkan hologram kernel: auto (per-ray for these small scenes) | coherent | per-ray")
      ->check(CLI::IsMember({"auto", "coherent", "per-ray"}));
  return cmd;
}

namespace {

nlohmann::json pathJson(const PathComparison& p) {
  return {{"field_error", p.fieldError},
          {"worst_phase_error_rad", p.worstPhase},
          {"disagree_share", p.disagreeShare},
          {"traced_rays", p.tracedRays},
          {"disagree_rays", p.disagreeRays},
          {"rays_cast", p.raysCast},
          {"rays_hit", p.raysHit},
          {"rays_near", p.raysNear},
          {"seconds", p.seconds},
          {"finite", p.finite}};
}

std::string sci(double v, int digits = 2) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return "inf";
  if (v == 0) return "0";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*e", digits, v);
  return buf;
}

std::string general(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

void printTable(const std::vector<NumericsResult>& results, const std::string& device, bool quick) {
  std::printf(
      "holocast check-numerics%s on %s: Vulkan and a naive float32 k*t kernel against "
      "the double CPU reference (tolerance |dH|/|H| <= %.0e, SPEC 9)\n",
      quick ? " --quick" : "", device.c_str(), kNumericsTolerance);
  std::printf(
      "dH/H: |H - H_ref|_2 / |H_ref|_2 over all samples; dphi: worst per-ray phase error, "
      "wrapped to (-pi, pi]; disagree: share of traced rays decided differently "
      "(hit/miss or triangle)\n\n");
  const char* rowFormat = "%-23s %-7s %8s %9s %8s %8s %6s %8s | %8s %8s %8s | %8s %8s %8s | %s\n";
  std::printf(rowFormat, "case", "phase", "d [m]", "lambda[m]", "p [m]", "rays/smp", "smp",
              "t_max[m]", "vk dH/H", "dphi[rad]", "disagree", "f32 dH/H", "dphi[rad]", "disagree",
              "result");
  for (const auto& r : results) {
    const std::string samples = std::to_string(r.width) + "x" + std::to_string(r.height);
    std::printf(rowFormat, r.name.c_str(), fieldName(r.phaseField), general(r.distance).c_str(),
                general(r.wavelength).c_str(), general(r.pitch).c_str(),
                std::to_string(r.raysPerSample).c_str(), samples.c_str(),
                general(r.maxDistance).c_str(), sci(r.vulkan.fieldError).c_str(),
                sci(r.vulkan.worstPhase).c_str(), sci(r.vulkan.disagreeShare).c_str(),
                sci(r.float32.fieldError).c_str(), sci(r.float32.worstPhase).c_str(),
                sci(r.float32.disagreeShare).c_str(), r.passed() ? "pass" : "FAIL");
  }
  size_t passed = 0;
  for (const auto& r : results) passed += r.passed();
  std::printf("\n%zu of %zu cases pass\n", passed, results.size());
  for (const auto& r : results)
    for (const auto& why : r.failures) std::printf("FAIL %s: %s\n", r.name.c_str(), why.c_str());
}

}  // namespace

int runCheckNumericsCommand(const CheckNumericsOptions& o) {
  const NumericsSize size = o.quick ? NumericsSize::Quick : NumericsSize::Default;
  if (o.list) {
    for (const auto& c : numericsCases(size))
      std::printf("%-23s %s\n", c.name.c_str(), c.stresses.c_str());
    return 0;
  }
  if (!o.caseName.empty()) {
    const auto names = numericsCaseNames();
    if (std::find(names.begin(), names.end(), o.caseName) == names.end()) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      throwUsage("--case: no case named '" + o.caseName + "' (cases: " + list + ")");
    }
  }
  gpu::VulkanContext ctx(o.device, validationRequested());
  // The cases are small scenes: auto is the per-ray kernel there.
  const gpu::HologramKernel kernel = resolveKernel(parseKernel(o.kernel), ctx, 0);
  const std::vector<NumericsResult> results = runNumericsSuite(ctx, size, kernel, o.caseName);
  bool passed = true;
  for (const auto& r : results) passed = passed && r.passed();
  if (o.json) {
    nlohmann::json cases = nlohmann::json::array();
    for (const auto& r : results)
      cases.push_back({{"name", r.name},
                       {"stresses", r.stresses},
                       {"phase_field", fieldName(r.phaseField)},
                       {"distance_m", r.distance},
                       {"wavelength_m", r.wavelength},
                       {"pitch_m", r.pitch},
                       {"theta_step_rad", r.thetaStep},
                       {"fan_n", r.fanN},
                       {"stride", r.stride},
                       {"rays_per_sample", r.raysPerSample},
                       {"width", r.width},
                       {"height", r.height},
                       {"triangles", r.triangles},
                       {"max_distance_m", r.maxDistance},
                       {"float32_phase_quantum_rad", r.float32PhaseQuantum},
                       {"reference",
                        {{"norm", r.referenceNorm},
                         {"rays_cast", r.referenceCast},
                         {"rays_hit", r.referenceHit},
                         {"rays_near", r.referenceNear},
                         {"seconds", r.referenceSeconds},
                         {"finite", r.referenceFinite}}},
                       {"vulkan", pathJson(r.vulkan)},
                       {"float32", pathJson(r.float32)},
                       {"passed", r.passed()},
                       {"failures", r.failures}});
    nlohmann::json j = {{"device", ctx.info().name},
                        {"kernel", gpu::kernelName(kernel)},
                        {"quick", o.quick},
                        {"tolerance", kNumericsTolerance},
                        {"passed", passed},
                        {"cases", cases}};
    std::cout << j.dump(2) << "\n";
  } else {
    printTable(results, ctx.info().name + std::string(" (") + gpu::kernelName(kernel) + " kernel)",
               o.quick);
  }
  if (!passed) {
    std::fprintf(stderr, "holocast: error: check-numerics: %s\n",
                 "a case failed (see the FAIL lines)");
    return 1;
  }
  return 0;
}

}  // namespace holocast::cli

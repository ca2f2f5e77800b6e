// `holocast check-numerics`: the stiffness suite of spec §9. Each case is a small scene and
// hologram chosen to stress one thing (distance, wavelength, pitch, fan size, grazing or
// degenerate triangles, huge or tiny geometry, geometry at or across the hologram plane); for
// each it computes the hologram three ways:
//   - the double CPU reference (cgh/hologram_cpu.h), the oracle;
//   - the Vulkan pass (gpu/hologram_pass.h), which spec §9 holds to ‖ΔH‖/‖H‖ ≤ 1e-4;
//   - a naive float32 `k·t` kernel (cgh/numerics_float32.h), for contrast only;
// and compares the fields (‖ΔH‖₂/‖H_ref‖₂ over all samples) and, ray by ray on a few traced
// samples, the hit decisions (share of rays where hit/miss or the triangle differ) and the
// phase (worst |2π·wrap(cycles − cycles_ref)| over the rays that hit the same triangle, wrapped
// to (−π, π]). A case fails when the Vulkan field is off by more than 1e-4, when any field or
// traced value of the reference or the Vulkan pass is NaN/Inf, or when the reference field is
// zero (the case would test nothing). The float32 contrast never fails a case.
//
// Sizes: NumericsSize::Quick is what the tests run (tests/test_numerics.cpp); Default a bit larger.
// Units: SI throughout (metres, radians). Thread safety: the suite runs on the calling thread
// (the CPU paths use their own worker threads); one VulkanContext, not shared.
#pragma once

#include <CLI/CLI.hpp>
#include <array>
#include <complex>
#include <cstdint>
#include <string>
#include <vector>

#include "holocast/cgh/hologram_cpu.h"
#include "holocast/gpu/vulkan_context.h"
#include "holocast/cgh/hologram_settings.h"
#include "holocast/gpu/hologram_kernel.h"
#include "holocast/cgh/scene_geometry.h"
#include "holocast/cgh/stiff_cases.h"

namespace holocast::cli {

struct CheckNumericsOptions {
  bool quick = false;    // the test sizes
  bool json = false;     // JSON on stdout instead of the table
  bool list = false;     // print the case names and what each stresses
  std::string caseName;  // run only this case (empty: all)
  std::string device;    // Vulkan device by name substring or index
  std::string kernel = "auto";  // the Vulkan hologram kernel (--kernel auto | coherent | per-ray)
};

CLI::App* addCheckNumericsCommand(CLI::App& app, CheckNumericsOptions& options);
// Exit status: 0 all cases pass, 1 any fails (spec §10); throws Error(Usage) for an unknown case.
int runCheckNumericsCommand(const CheckNumericsOptions& options);

using cgh::kNumericsTolerance;
using cgh::NumericsCase;
using cgh::numericsCaseNames;
using cgh::numericsCases;
using cgh::NumericsSize;

// What one path gave, compared with the reference.
struct PathComparison {
  double fieldError = 0;     // ‖H − H_ref‖₂ / ‖H_ref‖₂ over all samples
  double worstPhase = 0;     // radians in [0, π]: over traced rays hitting the same triangle
  double disagreeShare = 0;  // traced rays whose hit/miss, cast or triangle differ, over rays
  uint64_t tracedRays = 0;   // traced rays cast by either path
  uint64_t disagreeRays = 0;
  uint64_t raysCast = 0, raysHit = 0, raysNear = 0;  // of the whole field (near: dropped)
  double seconds = 0;                                // field and traces
  bool finite = true;                                // field and traced t, cycles all finite
};

// The raw outputs of one case, before comparison (tests perturb them).
struct NumericsFields {
  std::vector<std::complex<double>> reference;
  std::vector<std::complex<float>> vulkan, float32;
  std::vector<std::vector<cgh::RayRecord>> referenceRays, vulkanRays, float32Rays;  // per traced
  uint64_t referenceCast = 0, referenceHit = 0, referenceNear = 0;
  uint64_t vulkanCast = 0, vulkanHit = 0, vulkanNear = 0;
  uint64_t float32Cast = 0, float32Hit = 0, float32Near = 0;
  double referenceSeconds = 0, vulkanSeconds = 0, float32Seconds = 0;
  std::vector<std::string> validationMessages;  // of the Vulkan context, during this case
};

struct NumericsResult {
  std::string name, stresses;
  double distance = 0, wavelength = 0, pitch = 0, thetaStep = 0;
  int width = 0, height = 0, fanN = 0, stride = 1;
  uint64_t raysPerSample = 0;  // of the strided fan, evanescent ones included
  cgh::PhaseField phaseField = cgh::PhaseField::Lattice;
  uint64_t triangles = 0;
  double referenceNorm = 0;        // ‖H_ref‖₂
  double maxDistance = 0;          // largest reference hit distance t over the traced rays, metres
  double float32PhaseQuantum = 0;  // k·t_max·2⁻²⁴: float32's rounding scale of k·t there, rad
  uint64_t referenceCast = 0, referenceHit = 0, referenceNear = 0;
  double referenceSeconds = 0;
  bool referenceFinite = true;
  PathComparison vulkan, float32;
  std::vector<std::string> failures;  // empty: the case passes
  bool passed() const { return failures.empty(); }
};

// Computes the three paths for one case (validation messages are collected, not thrown).
NumericsFields computeNumericsFields(gpu::VulkanContext& ctx, const NumericsCase& c,
                                     gpu::HologramKernel kernel = gpu::HologramKernel::Coherent);
// Compares them and decides pass/fail (the rules at the top of this file).
NumericsResult evaluateNumericsCase(const NumericsCase& c, const NumericsFields& fields);
// Both, for every case (or only `only`; Error(Usage) if no case has that name).
std::vector<NumericsResult> runNumericsSuite(gpu::VulkanContext& ctx, NumericsSize size,
                                             gpu::HologramKernel kernel,
                                             const std::string& only = "");

// Ray-by-ray comparison of one traced sample, accumulated into `into` (worst phase, shares).
void compareRays(const std::vector<cgh::RayRecord>& reference,
                 const std::vector<cgh::RayRecord>& other, PathComparison& into);

}  // namespace holocast::cli

// The CPU reference of the hologram pass (spec §2–§6), double precision throughout.
//
// It is meant to be simple and obviously right, the oracle for the Vulkan path: every ray of
// the (strided) fan is cast, with no culling; nearest hit by the BVH (itself tested against
// brute force); shading, texture lookup and the wave of spec §4 all in double.
// Threads: rows are split over std::thread workers; each sample is summed by one thread in a
// fixed order (n outer, m inner), so results are bit-identical run to run.
#pragma once

#include <atomic>
#include <complex>
#include <cstdint>
#include <functional>
#include <vector>

#include "holocast/cgh/bvh.h"
#include "holocast/cgh/hologram_settings.h"
#include "holocast/cgh/scene_geometry.h"

namespace holocast::cgh {

struct CpuHologram {
  int width = 0, height = 0;
  std::vector<std::complex<double>> field;  // row-major, row 0 at the top
  uint64_t raysCast = 0, raysHit = 0;
  uint64_t raysNear = 0;  // nearest hits within one wavelength: dropped (docs/precision.md)
};

// progress(fraction) is called from the calling thread only. Once *cancel is true the threads
// take no new row and the call returns early, the rows not done left 0: the caller, who set it,
// discards the field (an interrupted render).
CpuHologram computeHologramCpu(const SceneGeometry& geometry, const Bvh& bvh,
                               const HologramSettings& settings, const Fan& fan,
                               const std::function<void(double)>& progress = {},
                               const std::atomic<bool>* cancel = nullptr);

// One hologram sample (spec §4), for tests that check single samples against closed forms.
std::complex<double> hologramSampleCpu(const SceneGeometry& geometry, const Bvh& bvh,
                                       const HologramSettings& settings, const Fan& fan, int i,
                                       int j, uint64_t* raysCast = nullptr,
                                       uint64_t* raysHit = nullptr, uint64_t* raysNear = nullptr);

// Every ray of sample (i, j) in the strided fan's order (n outer, m inner), as the GPU's
// HologramPass::traceSample records them: the oracle of holocast check-numerics.
// One ray of a sample as the ray dumps record it (holocast check-numerics), in the sample's
// strided fan order (n outer, m inner, no culling); the GPU's ray-dump record
// (gpu/shared_types.h) has the same layout.
struct RayRecord {
  uint32_t triangle;  // original index of the nearest hit, or 0xFFFFFFFF for a miss / evanescent
  uint32_t wasCast;   // 1 if the ray was cast (not evanescent)
  double t;           // hit distance, metres
  double cycles;      // t/λ + φ/2π: the ray's phase in cycles, before reduction
};

std::vector<RayRecord> traceSampleCpu(const SceneGeometry& geometry, const Bvh& bvh,
                                           const HologramSettings& settings, const Fan& fan, int i,
                                           int j);

// Position of sample (i, j) in the hologram frame (spec §1), metres.
inline glm::dvec3 samplePosition(const HologramSettings& s, int i, int j) {
  return {(double(i) - 0.5 * double(s.width - 1)) * s.pitch,
          (0.5 * double(s.height - 1) - double(j)) * s.pitch, 0.0};
}

// Where a ray's point source sits (spec §5b) and what shading and phase it takes.
struct SourcePoint {
  glm::dvec3 point{0.0};   // the point source, hologram frame
  double distance = 0;     // |point − sample|: the wave's path (t itself for `hit`)
  glm::dvec3 view{0.0};    // unit vector from the sample toward the point
  double weights[3] = {0, 0, 0};  // of the triangle's vertices at the point (may be outside [0,1])
  double phiCycles = 0;    // φ/2π of the lattice cell (spec §5), 0 for --phase-field zero
};

// spec §5b: the centre of phase cell (cx, cy, cz) in the rest pose, projected onto the rest
// triangle's plane, as weights of its vertices (the same weights of the current vertices place
// the point source in the pose; they may lie outside [0, 1]). False, and `weights` untouched,
// for a rest triangle of (almost) no area, which has no plane.
bool cellCentreWeights(const SceneGeometry& geometry, uint32_t tri, uint32_t cx, uint32_t cy,
                       uint32_t cz, double cell, double weights[3]);

// The source of a ray from `origin` along unit `d` that hit triangle tri at distance t with
// barycentrics b: spec §5b's `hit` (the hit point) or `cell` (the lattice cell's centre on the
// triangle's plane, in the current pose; weights from the rest-pose triangle).
SourcePoint sourcePoint(const SceneGeometry& geometry, const HologramSettings& settings,
                        const Fan& fan, uint32_t tri, const double b[3], const glm::dvec3& origin,
                        const glm::dvec3& d, double t);

// spec §3's amplitude sqrt(I) of triangle tri at `point` with vertex weights w, seen along
// `view` (unit, from the sample toward the point).
double shadingAmplitude(const SceneGeometry& geometry, const HologramSettings& settings,
                        uint32_t tri, const double w[3], const glm::dvec3& point,
                        const glm::dvec3& view);

// Luminance of the material's base colour at texcoord uv (spec §3): factor times texture,
// texture sampled bilinearly (or nearest) with its wrap modes, in double.
double materialLuminance(const SceneGeometry& geometry, uint32_t material, const glm::dvec2& uv);

// The material's self-luminous term E of spec §3: emissiveStrength × the luminance of
// emissiveFactor (0 for a material that does not emit).
double materialEmission(const SceneGeometry& geometry, uint32_t material);

}  // namespace holocast::cgh

// The contrast of `holocast check-numerics`: the hologram as a naive float32 GPU kernel would
// compute it, so that the suite can show what the engine's design (docs/precision.md) avoids.
// It is NOT an engine path and nothing renders with it.
//
// Same fan, scene and settings as the reference (cgh/hologram_cpu.h), but everything in
// float: the sample position and the fan's sines and directions; Möller–Trumbore ray/triangle
// tests (Möller, Trumbore, "Fast, Minimum Storage Ray/Triangle Intersection", JGT 2(1), 1997)
// on float vertices, brute force over the triangles (behind a two-level grouping of padded float
// boxes: a speed device only, far wider than any rounding); the phase `float(k)·t + φ` with
// std::cos/std::sin of that float (glibc reduces float arguments exactly, so this is kinder than
// a GPU's native sin/cos: the error shown is the k·t rounding alone); shading, the phase lattice
// lookup and the sample sums in float. The rules of the engine stay: nearest hit with t > tMin,
// ties to the lower triangle index, evanescent rays not cast, hits nearer than one wavelength
// dropped (spec §2–§5, docs/precision.md).
//
// Cost: O(rays × triangles / grouping); meant for the suite's small cases. Thread safety: pure
// functions; computeHologramFloat32 uses std::thread workers over rows, each sample summed by
// one thread in the fan's order (n outer, m inner), so results are deterministic.
#pragma once

#include <complex>
#include <cstdint>
#include <vector>

#include "holocast/cgh/hologram_cpu.h"
#include "holocast/cgh/hologram_settings.h"
#include "holocast/cgh/scene_geometry.h"

namespace holocast::cgh {

struct Float32Hologram {
  int width = 0, height = 0;
  std::vector<std::complex<float>> field;  // row-major, row 0 at the top
  uint64_t raysCast = 0, raysHit = 0, raysNear = 0;
};

// The scene as the float kernel sees it: float vertices and edges, grouped for speed.
// Built once per scene; read-only afterwards (safe to share between threads).
struct Float32Scene {
  struct Triangle {
    glm::vec3 v0, e1, e2;  // e1 = v1 − v0, e2 = v2 − v0, formed in float from float vertices
  };
  struct Group {
    glm::vec3 min, max;             // padded float box
    uint32_t first = 0, count = 0;  // triangles [first, first+count), or child groups for a super
  };
  std::vector<Triangle> triangles;
  std::vector<Group> groups;       // of consecutive triangles
  std::vector<Group> superGroups;  // of consecutive groups
};

Float32Scene makeFloat32Scene(const SceneGeometry& geometry);

// The whole hologram, as computeHologramCpu computes it but in float.
Float32Hologram computeHologramFloat32(const SceneGeometry& geometry, const Float32Scene& scene,
                                       const HologramSettings& settings, const Fan& fan);

// Every ray of sample (i, j) in the order of traceSampleCpu / HologramPass::traceSample (the
// strided fan, n outer, m inner): triangle (original index or 0xFFFFFFFF), wasCast, t (the
// float t as double) and cycles = double(phase) / 2π, phase the float `float(k)·t + φ`.
std::vector<RayRecord> traceSampleFloat32(const SceneGeometry& geometry,
                                               const Float32Scene& scene,
                                               const HologramSettings& settings, const Fan& fan,
                                               int i, int j);

}  // namespace holocast::cgh

// The fast CPU hologram pass (`--backend fast-cpu`): the same answer as the
// double reference (cgh/hologram_cpu.h), evaluated direction-major over tiles of samples.
//
// For one fan direction d the rays of all samples are parallel, so a thread takes a tile of
// samples and, for each direction of the strided fan in the reference's order (n outer, m inner),
// collects the triangles whose projection along d onto z = 0 can cover a sample of the tile
// (one traversal of the BVH with the tile's bundle of parallel rays), then tests every sample of
// the tile against that short list only.
//
// Exactness. Every decision is the reference's (cgh/ray_triangle.cpp, hologram_cpu.cpp): the
// same rays hit, the same nearest triangle, ties and all, the same phase cell and "near". For a
// direction whose dominant axis is z (every fan with λ/2p ≤ 0.7) the edge functions U, V, W and
// the depth t are, in exact arithmetic, affine in the sample's position; they are evaluated so
// from coefficients formed once per (tile, direction, triangle), with bounds on their distance
// from the reference's rounded values, and a pair (sample, triangle) whose sign or depth order
// the bounds cannot decide takes the reference's own operations. Along a row the signs form
// spans (the edge values are monotone in the column), so a row costs a few evaluations at the
// spans' ends and a depth test inside. Directions with another dominant axis (wide fans) call
// the reference's intersectWatertight per pair: counted as exact_fallbacks. docs/precision.md
// ("The fast CPU path", "The filter") gives the bounds and why no candidate is lost.
//
// The wave, per run of samples in a row whose nearest triangle is the same: the reference's t
// and weights where needed, the rest point's phase cell from reciprocals (or, for --source cell,
// from the affine form) with a margin, the reference's divisions inside it; t·(1/λ) + φ and
// exp(2πi·cycles) by a double polynomial (error below 1e-13) instead of std::polar, in
// branch-free structure-of-arrays stages that GCC vectorizes (an AVX2 version chosen at run
// time); ‖ΔH‖/‖H‖ ≈ 1e-10. --source cell (spec §5b): the cell's point source, normal,
// amplitudes and φ are computed once per (triangle, cell) into a per-thread cache; per hit only
// |q − x| (the reference's bits, so the same "near" decisions), the phase and the scale remain.
// Kahan sums per sample in the reference's order. Amplitudes that are constant per (triangle,
// direction) (no vertex normals, no texcoords, no point lights) are computed once per tile and
// direction.
//
// Threads: tiles are handed out to std::thread workers; each sample is computed by one thread
// with a fixed order of operations, so the field is bit-identical for any thread count and
// tiling. progress(fraction) is called from the calling thread only.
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

struct FastCpuOptions {
  unsigned threads = 0;           // 0 = std::thread::hardware_concurrency()
  // Samples; at most kFastCpuMaxTile wide and kFastCpuMaxTileRows high. Wide and low: a row of
  // a tile is where the filter's spans and the runs of one triangle live, so the per-row and
  // per-run overheads spread over more samples (256×16 took 0.75 of 64×32's time).
  int tileWidth = 256, tileHeight = 16;
  // The reference's arithmetic for the wave (its divisions, std::polar; for --source cell its
  // sourcePoint and shadingAmplitude per hit): then the field is bit-identical to
  // computeHologramCpu's (tests use it to check every decision and sum; slower).
  bool referenceArithmetic = false;
  // Once *cancel is true the threads take no new tile and the call returns early, the tiles
  // not done left 0: the caller, who set it, discards the field (an interrupted render).
  const std::atomic<bool>* cancel = nullptr;
};

inline constexpr int kFastCpuMaxTile = 256, kFastCpuMaxTileRows = 64;

struct FastCpuHologram {
  int width = 0, height = 0;
  std::vector<std::complex<double>> field;  // row-major, row 0 at the top
  uint64_t raysCast = 0, raysHit = 0, raysNear = 0;  // as CpuHologram counts them
  // (ray, triangle) tests that went through the reference's scalar intersectWatertight
  // (directions whose dominant axis is not z); every other test is the separable evaluation.
  uint64_t exactFallbacks = 0;
  uint64_t candidateTests = 0;  // (ray, triangle) pairs tested in all, both paths
  // Pairs of separable directions that the filter could not decide and that took the
  // reference's test (within its error bound of an edge, of t = tMin or of another triangle's t).
  uint64_t filterExactTests = 0;
  // Hits whose rest point fell within the margin of a phase-cell wall: the cell index took the
  // reference's divisions.
  uint64_t exactCells = 0;
  unsigned threads = 0;
  int tiles = 0;
};

FastCpuHologram computeHologramFastCpu(const SceneGeometry& geometry, const Bvh& bvh,
                                       const HologramSettings& settings, const Fan& fan,
                                       const std::function<void(double)>& progress = {},
                                       const FastCpuOptions& options = {});

// exp(2πi·f) for f in [0, 1): quadrant reduction and double Taylor polynomials on
// [−π/4, π/4] (degrees 13 and 14); |error| < 1e-13 against the exact value.
std::complex<double> cisFraction(double f);

}  // namespace holocast::cgh

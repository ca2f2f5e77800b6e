// The fast CPU hologram pass: see runtime/hologram_fast_cpu.h and docs/precision.md ("The fast
// CPU path"). Compiled, like the whole project, with -ffp-contract=off: every expression below
// that mirrors the reference is one rounded double operation per operator, in source order.
#include "runtime/hologram_fast_cpu.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>

#include "runtime/error.h"
#include "runtime/hologram_cpu.h"
#include "runtime/phase_field.h"
#include "runtime/ray_triangle.h"

namespace holocast::runtime {

namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr double kHalfPi = 1.5707963267948966192313216916398;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

// One direction of the strided fan, prepared once for all tiles.
struct Direction {
  glm::dvec3 d;
  WatertightRay ray;  // origin unused (zero): kx, ky, kz and the shear depend on d alone
  double rx = 0, ry = 0;  // d.x / d.z, d.y / d.z: the projection x' = x − z·rx onto z = 0
  bool separable = false;  // kz == 2 and kx == 1 (always so for d.z < 0 dominant)
};

// What a candidate triangle needs in the per-sample loop, per (tile, direction).
struct Candidate {
  uint32_t tri = 0;
  double amplitude = -1;  // constant amplitude of this (triangle, direction), < 0: not yet known
  int i0 = 0, i1 = -1, j0 = 0, j1 = -1;  // tile columns and rows its padded projection covers
};

struct TileCounts {
  uint64_t cast = 0, hit = 0, near = 0, fallbacks = 0, tests = 0;
};


// One row of samples against one candidate (the inner loop of separableTests), branch-free so
// that it vectorizes; an AVX2 clone is chosen at run time where the CPU has it. Both clones do
// the same IEEE double operations lane by lane (no FMA: -ffp-contract=off), so they give the
// same bits.
struct RowArgs {
  double Ax, Bx, Cx, Az, Bz, Cz, tMin;
  int32_t k;
  const double *colA, *colB, *colC;
  double *bestT, *bestU, *bestV, *bestW, *bestDet;
  int32_t* bestK;
};

// The arrays as restrict parameters (GCC honours restrict on parameters, not on local copies):
// then the loop vectorizes without run-time alias checks.
// (A macro, not an inline function: GCC 12 vectorizes the loop only with the target attribute
// on the function that holds it.)
#define HOLOCAST_TEST_ROW_LOOP(NAME, ATTR) \
ATTR void NAME(double Ax, double Bx, double Cx, double Az, double Bz, \
                                               double Cz, double tMin, int32_t k, \
                                               const double* __restrict colA, \
                                               const double* __restrict colB, \
                                               const double* __restrict colC, \
                                               double* __restrict bestT, double* __restrict bestU, \
                                               double* __restrict bestV, double* __restrict bestW, \
                                               double* __restrict bestDet, \
                                               int32_t* __restrict bestK, int n) { \
  /* from 0: GCC 12 does not vectorize this loop from a variable start */ \
  for (int i = 0; i < n; ++i) { \
    const double Ay = colA[i], By = colB[i], Cy = colC[i]; \
    const double U = Cx * By - Cy * Bx; \
    const double V = Ax * Cy - Ay * Cx; \
    const double W = Bx * Ay - By * Ax; \
    const bool negative = (U < 0.0) | (V < 0.0) | (W < 0.0); \
    const bool positive = (U > 0.0) | (V > 0.0) | (W > 0.0); \
    const double det = U + V + W; \
    const double T = U * Az + V * Bz + W * Cz; \
    const double t = T / det;  /* inf or NaN where det == 0: rejected below, never trapped */ \
    const double bt = bestT[i], bu = bestU[i], bv = bestV[i], bw = bestW[i], bd = bestDet[i]; \
    const int32_t bk = bestK[i]; \
    const bool take = !(negative & positive) & (det != 0.0) & (t > tMin) & (t < bt); \
    bestT[i] = take ? t : bt; \
    bestU[i] = take ? U : bu; \
    bestV[i] = take ? V : bv; \
    bestW[i] = take ? W : bw; \
    bestDet[i] = take ? det : bd; \
    bestK[i] = take ? k : bk; \
  } \
}

HOLOCAST_TEST_ROW_LOOP(testRowLoopAvx2, [[gnu::target("avx2")]])
HOLOCAST_TEST_ROW_LOOP(testRowLoopDefault, )
#undef HOLOCAST_TEST_ROW_LOOP

#define HOLOCAST_TEST_ROW_ARGS                                                                   \
  a.Ax, a.Bx, a.Cx, a.Az, a.Bz, a.Cz, a.tMin, a.k, a.colA + i0, a.colB + i0, a.colC + i0,        \
      a.bestT + i0, a.bestU + i0, a.bestV + i0, a.bestW + i0, a.bestDet + i0, a.bestK + i0, i1 - i0
void testRowAvx2(const RowArgs& a, int i0, int i1) { testRowLoopAvx2(HOLOCAST_TEST_ROW_ARGS); }
void testRowDefault(const RowArgs& a, int i0, int i1) { testRowLoopDefault(HOLOCAST_TEST_ROW_ARGS); }
#undef HOLOCAST_TEST_ROW_ARGS

bool hasAvx2() {
  static const bool yes = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return yes;
}

inline void testRow(const RowArgs& a, int i0, int i1) {
  if (hasAvx2()) testRowAvx2(a, i0, i1);
  else testRowDefault(a, i0, i1);
}

// The waves of a batch of hits (structure of arrays, one entry per hit of one direction in one
// tile), branch-free so that it vectorizes (AVX2 clone where available; no FMA, so both clones
// give the same bits).
//
// kExact (FastCpuOptions::referenceArithmetic): every expression is the reference's castRay /
// sourcePoint, operation for operation (t/λ, weight·A/t), so the result is its bits once
// std::polar replaces cisFraction. Otherwise the wave's divisions are replaced by products with
// reciprocals: t·(1/λ) (1/λ per pass) is within 2 ulp of t/λ, i.e. about 1e-11 cycles at
// t/λ = 1e5; weight·A/t by r = 1/(t·det), 1/t = det·r, within 4 ulp. The phase cell and the
// weights stay exact (cellBody). No decision depends on these.
struct WaveBatch {
  static constexpr int kMax = kFastCpuMaxTile * kFastCpuMaxTile;
  // Each array one cache line longer than kMax: arrays of exactly 4096 doubles would put the
  // h-th entries of all of them on the same L1 set (4K aliasing), which cost half the time.
  static constexpr size_t kLen = kMax + 8;
  std::array<int32_t, kLen> sample, entry, degenerate;
  std::array<double, kLen> t, U, V, W, det, amplitude;
  std::array<double, kLen> r0x, r0y, r0z, r1x, r1y, r1z, r2x, r2y, r2z;  // rest pose, double
  std::array<uint32_t, kLen> hashPrefix;  // phaseHash's first two rounds (seed, phase id)
  std::array<uint32_t, kLen> cx, cy, cz;  // the rest point's phase cell
  std::array<double, kLen> phi;           // φ/2π of that cell (0 for --phase-field zero)
  // --source cell: the sample, the cell's point source q, its oriented unit normal, amplitudes
  // for the normal as is (front) and reversed (back).
  std::array<double, kLen> ox, oy, qx, qy, qz, nx, ny, nz, front, back;
  std::array<double, kLen> distance, fraction, scale, re, im;
};

struct WaveArgs {
  double lambda, cell, weight, invLambda, invCell;
};

[[gnu::always_inline]] inline uint32_t cellIndexOf(double v) {  // phaseCellIndex(p, cell), v = p / cell
  double c = std::floor(v);
  c = (c > -2147483648.0) ? c : -2147483648.0;  // also NaN
  c = (c > 2147483647.0) ? 2147483647.0 : c;
  return static_cast<uint32_t>(static_cast<int32_t>(c));
}

[[gnu::always_inline]] inline void cisBody(double f, double& re, double& im) {
  const double y = f * 4.0;              // exact
  const double q = std::floor(y + 0.5);  // quadrant 0..4
  const double r = (y - q) * kHalfPi;    // y − q exact; |r| <= π/4
  const double r2 = r * r;
  const double sn = r * (1.0 + r2 * (-1.0 / 6 + r2 * (1.0 / 120 + r2 * (-1.0 / 5040 +
                    r2 * (1.0 / 362880 + r2 * (-1.0 / 39916800 + r2 * (1.0 / 6227020800.0)))))));
  const double cs = 1.0 + r2 * (-0.5 + r2 * (1.0 / 24 + r2 * (-1.0 / 720 + r2 * (1.0 / 40320 +
                    r2 * (-1.0 / 3628800 + r2 * (1.0 / 479001600.0 + r2 * (-1.0 / 87178291200.0)))))));
  // Quadrant 0: (c, s)  1: (−s, c)  2: (−c, −s)  3: (s, −c), selected by arithmetic on the
  // quadrant as a double (0..4; 4 is quadrant 0), so the loop stays in vector registers.
  const double q4 = q - 4.0 * std::floor(q * 0.25);  // 0..3, exact
  const double half = std::floor(q4 * 0.5);          // 0 for quadrants 0, 1; 1 for 2, 3
  const double odd = q4 - 2.0 * half;                // 1 for quadrants 1, 3
  const double a = odd != 0.0 ? sn : cs, b = odd != 0.0 ? cs : sn;
  const bool negRe = (q4 == 1.0) | (q4 == 2.0);
  re = negRe ? -a : a;
  im = half != 0.0 ? -b : b;
}

// The rest point of each hit and its phase cell (both source models need the cell when the
// phase field is the lattice; --source cell needs it always). Exact: the reference's b = U/det
// and floor(p/cell), divisions and all. With reciprocals the rest point of geometry that lies on
// cell walls (a plane at z = k·cell, vertices on multiples of the cell) falls on the other side
// of the wall for many rays, not only for a few within 1e-16 of it (measured: ‖ΔH‖/‖H‖ up to
// 0.28 on the tests' scenes), so these six divisions stay.
template <bool kExact>
[[gnu::always_inline]] inline void cellBody(WaveBatch& w, int n, const WaveArgs& a) {
  const double cell = a.cell;
  for (int h = 0; h < n; ++h) {
    const double det = w.det[h];
    const double b0 = w.U[h] / det, b1 = w.V[h] / det, b2 = w.W[h] / det;
    const double x = ((0.0 + b0 * w.r0x[h]) + b1 * w.r1x[h]) + b2 * w.r2x[h];
    const double y = ((0.0 + b0 * w.r0y[h]) + b1 * w.r1y[h]) + b2 * w.r2y[h];
    const double z = ((0.0 + b0 * w.r0z[h]) + b1 * w.r1z[h]) + b2 * w.r2z[h];
    w.cx[h] = cellIndexOf(x / cell), w.cy[h] = cellIndexOf(y / cell), w.cz[h] = cellIndexOf(z / cell);
  }
}

// φ/2π of each hit's cell: phaseHash's last three rounds.
[[gnu::always_inline]] inline void phaseBody(WaveBatch& w, int n) {
  for (int h = 0; h < n; ++h) {
    uint32_t k = lowbias32(w.hashPrefix[h] ^ w.cx[h]);
    k = lowbias32(k ^ w.cy[h]);
    k = lowbias32(k ^ w.cz[h]);
    w.phi[h] = static_cast<double>(static_cast<int32_t>(k >> 8)) * (1.0 / 16777216.0);
  }
}

// --source hit: the wave of the hit point at distance t.
template <bool kExact>
[[gnu::always_inline]] inline void hitWaveBody(WaveBatch& w, int n, const WaveArgs& a) {
  const double lambda = a.lambda, weight = a.weight, invLambda = a.invLambda;
  for (int h = 0; h < n; ++h) {
    const double t = w.t[h];
    double cycles, scale;
    if constexpr (kExact) {
      cycles = t / lambda + w.phi[h];
      scale = weight * w.amplitude[h] / t;
    } else {
      const double r = 1.0 / (t * w.det[h]);
      cycles = t * invLambda + w.phi[h];
      scale = weight * w.amplitude[h] * (w.det[h] * r);
    }
    const double fraction = cycles - std::floor(cycles);
    w.fraction[h] = fraction;
    w.scale[h] = scale;
    double re, im;
    cisBody(fraction, re, im);
    w.re[h] = scale * re;
    w.im[h] = scale * im;
  }
}

// --source cell: the wave of the cell's point q at |q − x| (sourcePoint, shadingAmplitude): the
// distance is the reference's bits (glm::length of q − x, the same operations), so "near"
// (|q − x| < λ) is decided as the reference decides it. The normal faces the sample: reversed
// where n·(q − x) > 0 (the reference tests n·(q − x)/|q − x|: the same sign but for a sample
// within rounding of the triangle's plane, docs/precision.md).
template <bool kExact>
[[gnu::always_inline]] inline void cellWaveBody(WaveBatch& w, int n, const WaveArgs& a) {
  const double lambda = a.lambda, weight = a.weight, invLambda = a.invLambda;
  for (int h = 0; h < n; ++h) {
    const double tx = w.qx[h] - w.ox[h], ty = w.qy[h] - w.oy[h], tz = w.qz[h];  // sample z = 0
    const double d2 = (tx * tx + ty * ty) + tz * tz;
    const double distance = std::sqrt(d2);
    const bool flip = ((w.nx[h] * tx + w.ny[h] * ty) + w.nz[h] * tz) > 0.0;
    const double amplitude = flip ? w.back[h] : w.front[h];
    double cycles, scale;
    if constexpr (kExact) {
      cycles = distance / lambda + w.phi[h];
      scale = weight * amplitude / distance;
    } else {
      cycles = distance * invLambda + w.phi[h];
      scale = weight * amplitude / distance;
    }
    const double fraction = cycles - std::floor(cycles);
    w.distance[h] = distance;
    w.fraction[h] = fraction;
    w.scale[h] = scale;
    double re, im;
    cisBody(fraction, re, im);
    w.re[h] = scale * re;
    w.im[h] = scale * im;
  }
}

enum class WaveStage { Cell, Phase, HitWave, CellWave };

template <bool kExact>
[[gnu::always_inline]] inline void stageBody(WaveStage stage, WaveBatch& w, int n, const WaveArgs& a) {
  switch (stage) {
    case WaveStage::Cell: cellBody<kExact>(w, n, a); break;
    case WaveStage::Phase: phaseBody(w, n); break;
    case WaveStage::HitWave: hitWaveBody<kExact>(w, n, a); break;
    case WaveStage::CellWave: cellWaveBody<kExact>(w, n, a); break;
  }
}

[[gnu::target("avx2")]] void stageAvx2(WaveStage stage, WaveBatch& w, int n, const WaveArgs& a,
                                       bool exact) {
  if (exact) stageBody<true>(stage, w, n, a);
  else stageBody<false>(stage, w, n, a);
}
void stageDefault(WaveStage stage, WaveBatch& w, int n, const WaveArgs& a, bool exact) {
  if (exact) stageBody<true>(stage, w, n, a);
  else stageBody<false>(stage, w, n, a);
}

// SPEC §5b's cell source of (triangle, cell), without the sample: q, its weights, the unit
// normal (before it is turned toward a sample) and the amplitudes for both orientations. The
// arithmetic is sourcePoint's and shadingAmplitude's (hologram_cpu.cpp): keep them in step.
struct CellSource {
  uint32_t tri = 0, cx = 0, cy = 0, cz = 0;
  glm::dvec3 q{0.0}, normal{0.0};
  double front = 0, back = 0;
  bool degenerate = false;  // no normal: the reference turns −view into the normal, per sample
};

// The per-thread cache of cell sources: open addressing on (tri, cx, cy, cz), emptied when
// half full. Its entries are functions of their key alone, so the cache changes no bit.
struct CellCache {
  static constexpr uint32_t kSlots = 1u << 15;
  std::vector<int32_t> slot = std::vector<int32_t>(kSlots, -1);
  std::vector<CellSource> entries;
  static uint32_t hash(uint32_t tri, uint32_t cx, uint32_t cy, uint32_t cz) {
    return lowbias32(lowbias32(lowbias32(tri * 0x9e3779b9U ^ cx) ^ cy) ^ cz);
  }
};

// The per-thread work space of one tile.
struct Scratch {
  static constexpr int kMax = kFastCpuMaxTile;
  std::vector<Candidate> candidates;
  std::vector<uint32_t> stack;
  std::array<double, kMax> colX{}, rowY{};
  std::array<std::array<double, kMax>, 3> col{}, row{};  // sheared coordinates per vertex
  std::vector<double> bestT, bestU, bestV, bestW, bestDet;
  std::vector<int32_t> bestK;
  std::vector<double> sumRe, sumIm, compRe, compIm;
  std::unique_ptr<WaveBatch> batch = std::make_unique<WaveBatch>();
  CellCache cells;
  Scratch() {
    // One cache line beyond the tile's kMax² samples: the arrays then do not start at the same
    // offset modulo 4 KiB (4K aliasing in the row loop's six streams).
    const size_t n = size_t(kMax) * kMax + 8;
    for (auto* v : {&bestT, &bestU, &bestV, &bestW, &bestDet, &sumRe, &sumIm, &compRe, &compIm})
      v->assign(n, 0.0);
    bestK.assign(n, -1);
  }
};

class FastPass {
 public:
  FastPass(const SceneGeometry& g, const Bvh& bvh, const HologramSettings& s, const Fan& fan,
           const FastCpuOptions& o)
      : g_(g), bvh_(bvh), s_(s), fan_(fan), o_(o) {
    for (int n = s.offsetB; n < fan.n; n += s.stride)
      for (int m = s.offsetA; m < fan.n; m += s.stride) {
        // The reference's direction (hologram_cpu.cpp forEachRay), operation for operation.
        const double sx = fan.sines[m], sy = fan.sines[n];
        const double q = 1.0 - sx * sx - sy * sy;
        if (!(q > 0)) continue;  // evanescent: not cast (SPEC §2)
        Direction dir;
        dir.d = glm::dvec3(sx, sy, -std::sqrt(q));
        dir.ray = prepareWatertightRay(glm::dvec3(0.0), dir.d);
        dir.rx = dir.d.x / dir.d.z;
        dir.ry = dir.d.y / dir.d.z;
        dir.separable = dir.ray.kz == 2 && dir.ray.kx == 1 && dir.ray.ky == 0;
        directions_.push_back(dir);
      }
    const size_t triangles = g.triangleCount();
    rest_.resize(9 * triangles);
    hashPrefix_.resize(triangles);
    for (size_t t = 0; t < triangles; ++t) {
      for (int v = 0; v < 3; ++v)
        for (int a = 0; a < 3; ++a) rest_[9 * t + 3 * v + a] = double(g.restPosition[3 * t + v][a]);
      // phaseHash's rounds over seed and phase id (phase_field.h), per triangle.
      hashPrefix_[t] = lowbias32(lowbias32(s.seed ^ 0x9e3779b9U) ^ g.phaseId[t]);
    }
    pad_.resize(triangles);
    constantAmplitude_.resize(triangles);
    bool pointLights = false;
    for (const FrameLight& l : g.lights) pointLights |= l.type != LightType::Directional;
    for (size_t t = 0; t < triangles; ++t) {
      double m = 0;
      for (int v = 0; v < 3; ++v)
        for (int a = 0; a < 3; ++a) m = std::max(m, std::abs(g.position[3 * t + v][a]));
      // The BVH's pad (runtime/bvh.h): far beyond any rounding of the watertight test.
      pad_[t] = 1e-6 * m + 1e-9;
      constantAmplitude_[t] =
          !pointLights && !(g.flags[t] & (kTriangleHasNormals | kTriangleHasTexcoords));
    }
    exact_ = o.referenceArithmetic;
    lattice_ = s.phaseField == PhaseField::Lattice;
    cell_ = s.source == SourceModel::Cell;
    args_ = {s.wavelength, fan.phaseCell, fan.weight, 1.0 / s.wavelength, 1.0 / fan.phaseCell};
  }

  void tile(int i0, int j0, int tw, int th, Scratch& sc, std::vector<std::complex<double>>& field,
            TileCounts& counts) const;

 private:
  void gather(const Direction& dir, int tw, int th, Scratch& sc) const;
  void separableTests(const Direction& dir, Scratch& sc, TileCounts& c) const;
  void exactTests(const Direction& dir, int i0, int j0, Scratch& sc, TileCounts& c) const;
  void resolve(const Direction& dir, int i0, int j0, int tw, int th, Scratch& sc,
               TileCounts& c) const;
  void stage(WaveStage st, WaveBatch& w, int n) const;
  int32_t cellSource(CellCache& cache, uint32_t tri, uint32_t cx, uint32_t cy, uint32_t cz) const;
  void kahan(Scratch& sc, size_t idx, double wr, double wi) const;

  const SceneGeometry& g_;
  const Bvh& bvh_;
  const HologramSettings& s_;
  const Fan& fan_;
  const FastCpuOptions& o_;
  std::vector<Direction> directions_;
  std::vector<double> pad_;
  std::vector<double> rest_;  // 9 per triangle: the rest-pose vertices in double
  std::vector<uint32_t> hashPrefix_;
  std::vector<uint8_t> constantAmplitude_;
  WaveArgs args_{};
  bool exact_ = false, lattice_ = false, cell_ = false;
};

// The triangles whose projection along d, padded, meets the tile's samples, in increasing
// original index (so that "nearer wins, equal t goes to the lower index" becomes "strictly
// nearer wins" in the per-sample loop, as in the reference's brute force over all triangles).
// The BVH is walked with the tile's bundle: a node box [lo, hi] projects onto z = 0 along d to
// x' in [lo.x − max(z·rx), hi.x − min(z·rx)] over z in [lo.z, hi.z], and likewise y'.
void FastPass::gather(const Direction& dir, int tw, int th, Scratch& sc) const {
  sc.candidates.clear();
  if (bvh_.empty()) return;
  const double x0 = sc.colX[0], x1 = sc.colX[tw - 1];
  const double y0 = sc.rowY[th - 1], y1 = sc.rowY[0];  // row 0 is the top (largest y)
  const double rx = dir.rx, ry = dir.ry;
  const double spread = 1.0 + std::abs(rx) + std::abs(ry);
  sc.stack.clear();
  sc.stack.push_back(0);
  while (!sc.stack.empty()) {
    const gpu::BvhNode& node = bvh_.nodes[sc.stack.back()];
    sc.stack.pop_back();
    const double za = double(node.minZ) * rx, zb = double(node.maxZ) * rx;
    const double xlo = double(node.minX) - std::max(za, zb), xhi = double(node.maxX) - std::min(za, zb);
    if (xhi < x0 || xlo > x1) continue;
    const double wa = double(node.minZ) * ry, wb = double(node.maxZ) * ry;
    const double ylo = double(node.minY) - std::max(wa, wb), yhi = double(node.maxY) - std::min(wa, wb);
    if (yhi < y0 || ylo > y1) continue;
    if (node.count == 0) {
      sc.stack.push_back(node.first + 1);
      sc.stack.push_back(node.first);
      continue;
    }
    for (uint32_t k = node.first; k < node.first + node.count; ++k) {
      const uint32_t tri = bvh_.primIndex[k];
      double pxlo = kInfinity, pxhi = -kInfinity, pylo = kInfinity, pyhi = -kInfinity;
      for (int v = 0; v < 3; ++v) {
        const glm::dvec3& p = g_.position[3 * size_t(tri) + v];
        const double px = p.x - p.z * rx, py = p.y - p.z * ry;
        pxlo = std::min(pxlo, px);
        pxhi = std::max(pxhi, px);
        pylo = std::min(pylo, py);
        pyhi = std::max(pyhi, py);
      }
      const double pad = pad_[tri] * spread;
      pxlo -= pad, pxhi += pad, pylo -= pad, pyhi += pad;
      if (pxhi < x0 || pxlo > x1 || pyhi < y0 || pylo > y1) continue;
      Candidate c;
      c.tri = tri;
      // Columns i with colX[i] in [pxlo, pxhi], rows j with rowY[j] in [pylo, pyhi].
      int i = 0;
      while (i < tw && sc.colX[i] < pxlo) ++i;
      c.i0 = i;
      while (i < tw && sc.colX[i] <= pxhi) ++i;
      c.i1 = i - 1;
      int j = 0;
      while (j < th && sc.rowY[j] > pyhi) ++j;
      c.j0 = j;
      while (j < th && sc.rowY[j] >= pylo) ++j;
      c.j1 = j - 1;
      if (c.i1 < c.i0 || c.j1 < c.j0) continue;
      sc.candidates.push_back(c);
    }
  }
  std::sort(sc.candidates.begin(), sc.candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.tri < b.tri; });
}

// The watertight test of every (sample, candidate) pair of the tile, for a direction whose
// dominant axis is z: the reference's operations (ray_triangle.cpp), regrouped. With kz = 2,
// kx = 1, ky = 0 and the sample at (x, y, 0):
//   A[kz] = a.z − 0 = a.z,   Ax = (a.y − y) − sx·a.z   (row),   Ay = (a.x − x) − sy·a.z (column)
// and likewise B, C; U = Cx·By − Cy·Bx, V = Ax·Cy − Ay·Cx, W = Bx·Ay − By·Ax; the sign test,
// det = (U + V) + W, T = (U·Az + V·Bz) + W·Cz with Az = sz·a.z, t = T / det. Every value is the
// one the reference computes for that ray and triangle, bit for bit (products commute exactly).
void FastPass::separableTests(const Direction& dir, Scratch& sc, TileCounts& counts) const {
  const double sx = dir.ray.sx, sy = dir.ray.sy, sz = dir.ray.sz;
  const double tMin = s_.tMin;
  for (size_t k = 0; k < sc.candidates.size(); ++k) {
    const Candidate& c = sc.candidates[k];
    const glm::dvec3* v = &g_.position[3 * size_t(c.tri)];
    double z[3], shearRow[3], shearCol[3];
    for (int q = 0; q < 3; ++q) {
      shearRow[q] = sx * v[q].z;
      shearCol[q] = sy * v[q].z;
      z[q] = sz * v[q].z;
    }
    for (int q = 0; q < 3; ++q) {
      for (int j = c.j0; j <= c.j1; ++j) sc.row[q][j] = (v[q].y - sc.rowY[j]) - shearRow[q];
      for (int i = c.i0; i <= c.i1; ++i) sc.col[q][i] = (v[q].x - sc.colX[i]) - shearCol[q];
    }
    const double* colA = sc.col[0].data();
    const double* colB = sc.col[1].data();
    const double* colC = sc.col[2].data();
    const double Az = z[0], Bz = z[1], Cz = z[2];
    counts.tests += uint64_t(c.i1 - c.i0 + 1) * uint64_t(c.j1 - c.j0 + 1);
    for (int j = c.j0; j <= c.j1; ++j) {
      const size_t base = size_t(j) * Scratch::kMax;
      const RowArgs a{sc.row[0][j], sc.row[1][j], sc.row[2][j], Az, Bz, Cz, tMin, int32_t(k),
                      colA, colB, colC, &sc.bestT[base], &sc.bestU[base], &sc.bestV[base],
                      &sc.bestW[base], &sc.bestDet[base], &sc.bestK[base]};
      testRow(a, c.i0, c.i1 + 1);
    }
  }
}

// Any other direction (dominant axis x or y: fans with λ/2p > 0.7): the reference's own test
// per (sample, candidate). The weights are stored with det = 1 (b / 1 == b exactly).
void FastPass::exactTests(const Direction& dir, int i0, int j0, Scratch& sc,
                          TileCounts& counts) const {
  for (size_t k = 0; k < sc.candidates.size(); ++k) {
    const Candidate& c = sc.candidates[k];
    const glm::dvec3* v = &g_.position[3 * size_t(c.tri)];
    const uint64_t n = uint64_t(c.i1 - c.i0 + 1) * uint64_t(c.j1 - c.j0 + 1);
    counts.tests += n;
    counts.fallbacks += n;
    for (int j = c.j0; j <= c.j1; ++j)
      for (int i = c.i0; i <= c.i1; ++i) {
        const WatertightRay ray = prepareWatertightRay(samplePosition(s_, i0 + i, j0 + j), dir.d);
        RayHit hit;
        const size_t idx = size_t(j) * Scratch::kMax + i;
        if (intersectWatertight(ray, v[0], v[1], v[2], s_.tMin, kInfinity, hit) &&
            hit.t < sc.bestT[idx]) {
          sc.bestT[idx] = hit.t;
          sc.bestU[idx] = hit.b0;
          sc.bestV[idx] = hit.b1;
          sc.bestW[idx] = hit.b2;
          sc.bestDet[idx] = 1.0;
          sc.bestK[idx] = int32_t(k);
        }
      }
  }
}

void FastPass::stage(WaveStage st, WaveBatch& w, int n) const {
  if (hasAvx2()) stageAvx2(st, w, n, args_, exact_);
  else stageDefault(st, w, n, args_, exact_);
}

// Kahan summation, as hologramSampleCpu.
inline void FastPass::kahan(Scratch& sc, size_t idx, double wr, double wi) const {
  const double yr = wr - sc.compRe[idx], yi = wi - sc.compIm[idx];
  const double nr = sc.sumRe[idx] + yr, ni = sc.sumIm[idx] + yi;
  sc.compRe[idx] = (nr - sc.sumRe[idx]) - yr;
  sc.compIm[idx] = (ni - sc.sumIm[idx]) - yi;
  sc.sumRe[idx] = nr;
  sc.sumIm[idx] = ni;
}

// The cache entry of (tri, cell), made on first use: sourcePoint's cell branch and
// shadingAmplitude (hologram_cpu.cpp), written with the same operations in the same order.
int32_t FastPass::cellSource(CellCache& cache, uint32_t tri, uint32_t cx, uint32_t cy,
                             uint32_t cz) const {
  uint32_t h = CellCache::hash(tri, cx, cy, cz) & (CellCache::kSlots - 1);
  for (;; h = (h + 1) & (CellCache::kSlots - 1)) {
    const int32_t e = cache.slot[h];
    if (e < 0) break;
    const CellSource& c = cache.entries[size_t(e)];
    if (c.tri == tri && c.cx == cx && c.cy == cy && c.cz == cz) return e;
  }
  if (cache.entries.size() >= CellCache::kSlots / 2) {  // half full: start again
    std::fill(cache.slot.begin(), cache.slot.end(), -1);
    cache.entries.clear();
    h = CellCache::hash(tri, cx, cy, cz) & (CellCache::kSlots - 1);
  }
  CellSource c;
  c.tri = tri, c.cx = cx, c.cy = cy, c.cz = cz;
  const SceneGeometry& g = g_;
  const double cell = fan_.phaseCell;
  double weights[3] = {0, 0, 0};
  const glm::dvec3 centre((double(int32_t(cx)) + 0.5) * cell, (double(int32_t(cy)) + 0.5) * cell,
                          (double(int32_t(cz)) + 0.5) * cell);
  const glm::dvec3 r0(g.restPosition[3 * tri]), r1(g.restPosition[3 * tri + 1]),
      r2(g.restPosition[3 * tri + 2]);
  const glm::dvec3 e1 = r1 - r0, e2 = r2 - r0, w = centre - r0;
  const double d11 = glm::dot(e1, e1), d12 = glm::dot(e1, e2), d22 = glm::dot(e2, e2);
  const double den = d11 * d22 - d12 * d12;
  bool weightsKnown = false;
  if (den > 1e-12 * d11 * d22) {
    const double w1 = glm::dot(w, e1), w2 = glm::dot(w, e2);
    const double beta1 = (d22 * w1 - d12 * w2) / den, beta2 = (d11 * w2 - d12 * w1) / den;
    weights[0] = 1.0 - beta1 - beta2;
    weights[1] = beta1;
    weights[2] = beta2;
    weightsKnown = true;
  }
  // A rest triangle without a plane: the reference's source is the hit point (per sample).
  c.degenerate = !weightsKnown;
  if (weightsKnown) {
    c.q = weights[0] * g.position[3 * tri] + weights[1] * g.position[3 * tri + 1] +
          weights[2] * g.position[3 * tri + 2];
    glm::dvec3 normal(0.0);
    if (g.flags[tri] & kTriangleHasNormals)
      for (int v = 0; v < 3; ++v) normal += weights[v] * glm::dvec3(g.normal[3 * tri + v]);
    if (glm::length(normal) == 0.0)
      normal = glm::cross(g.position[3 * tri + 1] - g.position[3 * tri],
                          g.position[3 * tri + 2] - g.position[3 * tri]);
    const double len = glm::length(normal);
    if (len > 0) {
      c.normal = normal / len;
      // shadingAmplitude turns the normal toward −view: view = −n keeps it, view = n reverses it.
      c.front = shadingAmplitude(g, s_, tri, weights, c.q, -c.normal);
      c.back = shadingAmplitude(g, s_, tri, weights, c.q, c.normal);
    } else {
      c.degenerate = true;  // the normal is −view: per sample
    }
  }
  const int32_t e = int32_t(cache.entries.size());
  cache.entries.push_back(c);
  for (; cache.slot[h] >= 0; h = (h + 1) & (CellCache::kSlots - 1)) {}
  cache.slot[h] = e;
  return e;
}

// The wave of each sample's nearest hit (SPEC §3–§5b), Kahan-summed: collect the hits
// (scalar), their cells, phases and waves (WaveBatch stages, vectorized), then the sums
// (scalar, one hit per sample per direction, so each sample's order is the reference's).
void FastPass::resolve(const Direction& dir, int i0, int j0, int tw, int th, Scratch& sc,
                       TileCounts& counts) const {
  const double lambda = s_.wavelength;
  WaveBatch& w = *sc.batch;
  int n = 0;
  for (int j = 0; j < th; ++j)
    for (int i = 0; i < tw; ++i) {
      const size_t idx = size_t(j) * Scratch::kMax + i;
      const int32_t k = sc.bestK[idx];
      if (k < 0) continue;
      sc.bestK[idx] = -1;
      const double t = sc.bestT[idx];
      sc.bestT[idx] = kInfinity;
      if (t < lambda) {
        ++counts.near;
        continue;
      }
      const uint32_t tri = sc.candidates[size_t(k)].tri;
      w.sample[n] = int32_t(idx);
      w.entry[n] = k;
      w.t[n] = t;
      w.U[n] = sc.bestU[idx];
      w.V[n] = sc.bestV[idx];
      w.W[n] = sc.bestW[idx];
      w.det[n] = sc.bestDet[idx];
      if (lattice_ || cell_) {
        const double* r = &rest_[9 * size_t(tri)];
        w.r0x[n] = r[0], w.r0y[n] = r[1], w.r0z[n] = r[2];
        w.r1x[n] = r[3], w.r1y[n] = r[4], w.r1z[n] = r[5];
        w.r2x[n] = r[6], w.r2y[n] = r[7], w.r2z[n] = r[8];
        w.hashPrefix[n] = hashPrefix_[tri];
      }
      ++n;
    }
  if (n == 0) return;

  if (cell_ && exact_) {
    // The reference itself, hit by hit (FastCpuOptions::referenceArithmetic).
    for (int h = 0; h < n; ++h) {
      const size_t idx = size_t(w.sample[h]);
      const uint32_t tri = sc.candidates[size_t(w.entry[h])].tri;
      const double det = w.det[h];
      const double b[3] = {w.U[h] / det, w.V[h] / det, w.W[h] / det};
      const glm::dvec3 origin = samplePosition(s_, i0 + int(idx % Scratch::kMax), j0 + int(idx / Scratch::kMax));
      const SourcePoint src = sourcePoint(g_, s_, fan_, tri, b, origin, dir.d, w.t[h]);
      if (src.distance < lambda) {
        ++counts.near;
        continue;
      }
      ++counts.hit;
      const double amplitude = shadingAmplitude(g_, s_, tri, src.weights, src.point, src.view);
      const double cycles = src.distance / lambda + src.phiCycles;
      const std::complex<double> wave =
          std::polar(fan_.weight * amplitude / src.distance, kTwoPi * (cycles - std::floor(cycles)));
      kahan(sc, idx, wave.real(), wave.imag());
    }
    return;
  }

  if (lattice_ || cell_) stage(WaveStage::Cell, w, n);
  if (lattice_) stage(WaveStage::Phase, w, n);
  else std::fill(w.phi.begin(), w.phi.begin() + n, 0.0);

  if (!cell_) {
    for (int h = 0; h < n; ++h) {
      Candidate& c = sc.candidates[size_t(w.entry[h])];
      const uint32_t tri = c.tri;
      if (constantAmplitude_[tri] && c.amplitude >= 0) {
        w.amplitude[h] = c.amplitude;
        continue;
      }
      const size_t idx = size_t(w.sample[h]);
      const double det = w.det[h];
      const double b[3] = {w.U[h] / det, w.V[h] / det, w.W[h] / det};
      const glm::dvec3 origin = samplePosition(s_, i0 + int(idx % Scratch::kMax), j0 + int(idx / Scratch::kMax));
      const glm::dvec3 point = origin + w.t[h] * dir.d;
      const double amplitude = shadingAmplitude(g_, s_, tri, b, point, dir.d);
      if (constantAmplitude_[tri]) c.amplitude = amplitude;
      w.amplitude[h] = amplitude;
    }
    counts.hit += uint64_t(n);
    stage(WaveStage::HitWave, w, n);
    for (int h = 0; h < n; ++h) {
      const size_t idx = size_t(w.sample[h]);
      double wr = w.re[h], wi = w.im[h];
      if (exact_) {
        const std::complex<double> wave = std::polar(w.scale[h], kTwoPi * w.fraction[h]);
        wr = wave.real();
        wi = wave.imag();
      }
      kahan(sc, idx, wr, wi);
    }
    return;
  }

  // --source cell: the cell sources from the cache, then the per-sample distance and wave.
  int32_t last = -1;
  uint32_t lastTri = UINT32_MAX, lastX = 0, lastY = 0, lastZ = 0;
  for (int h = 0; h < n; ++h) {
    const uint32_t tri = sc.candidates[size_t(w.entry[h])].tri;
    if (tri != lastTri || w.cx[h] != lastX || w.cy[h] != lastY || w.cz[h] != lastZ) {
      last = cellSource(sc.cells, tri, w.cx[h], w.cy[h], w.cz[h]);
      lastTri = tri, lastX = w.cx[h], lastY = w.cy[h], lastZ = w.cz[h];
    }
    const CellSource& c = sc.cells.entries[size_t(last)];
    const size_t idx = size_t(w.sample[h]);
    w.ox[h] = sc.colX[idx % Scratch::kMax];
    w.oy[h] = sc.rowY[idx / Scratch::kMax];
    w.qx[h] = c.q.x, w.qy[h] = c.q.y, w.qz[h] = c.q.z;
    w.nx[h] = c.normal.x, w.ny[h] = c.normal.y, w.nz[h] = c.normal.z;
    w.front[h] = c.front, w.back[h] = c.back;
    w.degenerate[h] = c.degenerate;
  }
  stage(WaveStage::CellWave, w, n);
  for (int h = 0; h < n; ++h) {
    const size_t idx = size_t(w.sample[h]);
    if (w.degenerate[h]) {
      // No plane or no normal: the reference's own evaluation for this hit (rare).
      const uint32_t tri = sc.candidates[size_t(w.entry[h])].tri;
      const double det = w.det[h];
      const double b[3] = {w.U[h] / det, w.V[h] / det, w.W[h] / det};
      const glm::dvec3 origin = samplePosition(s_, i0 + int(idx % Scratch::kMax), j0 + int(idx / Scratch::kMax));
      const SourcePoint src = sourcePoint(g_, s_, fan_, tri, b, origin, dir.d, w.t[h]);
      if (src.distance < lambda) {
        ++counts.near;
        continue;
      }
      ++counts.hit;
      const double amplitude = shadingAmplitude(g_, s_, tri, src.weights, src.point, src.view);
      const double cycles = src.distance / lambda + src.phiCycles;
      const std::complex<double> wave =
          std::polar(fan_.weight * amplitude / src.distance, kTwoPi * (cycles - std::floor(cycles)));
      kahan(sc, idx, wave.real(), wave.imag());
      continue;
    }
    if (w.distance[h] < lambda) {
      ++counts.near;
      continue;
    }
    ++counts.hit;
    kahan(sc, idx, w.re[h], w.im[h]);
  }
}

void FastPass::tile(int i0, int j0, int tw, int th, Scratch& sc,
                    std::vector<std::complex<double>>& field, TileCounts& counts) const {
  for (int i = 0; i < tw; ++i) sc.colX[i] = samplePosition(s_, i0 + i, 0).x;
  for (int j = 0; j < th; ++j) sc.rowY[j] = samplePosition(s_, 0, j0 + j).y;
  for (int j = 0; j < th; ++j)
    for (int i = 0; i < tw; ++i) {
      const size_t idx = size_t(j) * Scratch::kMax + i;
      sc.sumRe[idx] = sc.sumIm[idx] = sc.compRe[idx] = sc.compIm[idx] = 0.0;
      sc.bestT[idx] = kInfinity;
      sc.bestK[idx] = -1;
    }
  const uint64_t samples = uint64_t(tw) * uint64_t(th);
  for (const Direction& dir : directions_) {
    counts.cast += samples;
    gather(dir, tw, th, sc);
    if (sc.candidates.empty()) continue;
    if (dir.separable) separableTests(dir, sc, counts);
    else exactTests(dir, i0, j0, sc, counts);
    resolve(dir, i0, j0, tw, th, sc, counts);
  }
  for (int j = 0; j < th; ++j)
    for (int i = 0; i < tw; ++i) {
      const size_t idx = size_t(j) * Scratch::kMax + i;
      field[size_t(j0 + j) * s_.width + (i0 + i)] = {sc.sumRe[idx], sc.sumIm[idx]};
    }
}

}  // namespace

std::complex<double> cisFraction(double f) {
  // (the vectorized stages' cis, one value)
  double re, im;
  cisBody(f, re, im);
  return {re, im};
}

FastCpuHologram computeHologramFastCpu(const SceneGeometry& g, const Bvh& bvh,
                                       const HologramSettings& s, const Fan& fan,
                                       const std::function<void(double)>& progress,
                                       const FastCpuOptions& options) {
  FastCpuHologram out;
  out.width = s.width;
  out.height = s.height;
  out.field.assign(size_t(s.width) * s.height, {0.0, 0.0});
  const int tw = std::clamp(options.tileWidth, 1, kFastCpuMaxTile);
  const int th = std::clamp(options.tileHeight, 1, kFastCpuMaxTile);
  const int tilesX = (s.width + tw - 1) / tw, tilesY = (s.height + th - 1) / th;
  const int tiles = tilesX * tilesY;
  out.tiles = tiles;
  FastPass pass(g, bvh, s, fan, options);
  std::vector<TileCounts> counts(static_cast<size_t>(tiles));
  std::atomic<int> next{0}, done{0};
  auto doTile = [&](int k, Scratch& sc) {
    const int i0 = (k % tilesX) * tw, j0 = (k / tilesX) * th;
    pass.tile(i0, j0, std::min(tw, s.width - i0), std::min(th, s.height - j0), sc, out.field,
              counts[size_t(k)]);
    done.fetch_add(1);
  };
  unsigned threads = options.threads ? options.threads : std::thread::hardware_concurrency();
  threads = std::clamp(threads, 1u, 64u);
  threads = std::min<unsigned>(threads, unsigned(tiles));
  out.threads = threads;
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t)
    pool.emplace_back([&] {
      Scratch sc;
      for (int k; (k = next.fetch_add(1)) < tiles;) doTile(k, sc);
    });
  {
    Scratch sc;
    for (int k; (k = next.fetch_add(1)) < tiles;) {
      doTile(k, sc);
      if (progress) progress(double(done.load()) / tiles);
    }
  }
  for (auto& t : pool) t.join();
  if (progress) progress(1.0);
  for (const TileCounts& c : counts) {
    out.raysCast += c.cast;
    out.raysHit += c.hit;
    out.raysNear += c.near;
    out.exactFallbacks += c.fallbacks;
    out.candidateTests += c.tests;
  }
  return out;
}

}  // namespace holocast::runtime

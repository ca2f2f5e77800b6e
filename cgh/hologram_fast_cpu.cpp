// The fast CPU hologram pass: see cgh/hologram_fast_cpu.h and docs/precision.md ("The fast
// CPU path"). Compiled, like the whole project, with -ffp-contract=off: every expression below
// that mirrors the reference is one rounded double operation per operator, in source order.
#include "holocast/cgh/hologram_fast_cpu.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>

#include "holocast/cgh/error.h"
#include "holocast/cgh/hologram_cpu.h"
#include "holocast/cgh/phase_field.h"
#include "holocast/cgh/ray_triangle.h"

namespace holocast::cgh {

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
//
// The filter (directions whose dominant axis is z). For a fixed direction the reference's edge
// functions U, V, W and T = U·Az + V·Bz + W·Cz are, in exact arithmetic on its double inputs,
// affine functions of the sample's offset (X, Y) from the tile's centre:
//   U* = (R_c·K_b − K_c·R_b) + X·(R_b − R_c) + Y·(K_c − K_b)   (V*, W* by cycling a, b, c)
// with R_v = (v.y − y_c) − sx·v.z and K_v = (v.x − x_c) − sy·v.z; det* = U* + V* + W* does not
// depend on the sample at all. They are evaluated in double from coefficients formed once per
// (tile, direction, triangle), and eU, eV, eW bound their distance from the reference's rounded
// U, V, W; eT bounds the distance of t ≈ T·(1/det) from the reference's t for a sample inside
// the triangle. A sample whose signs and depth order the bounds decide costs four products and
// a few comparisons; the rest take the reference's own arithmetic (docs/precision.md, "The
// filter").
struct Candidate {
  uint32_t tri = 0;
  double amplitude = -1;  // constant amplitude of this (triangle, direction), < 0: not yet known
  int i0 = 0, i1 = -1, j0 = 0, j1 = -1;  // tile columns and rows its padded projection covers
  bool exact = false;  // det is not surely away from 0: every pair takes the reference's test
  double u0 = 0, ux = 0, uy = 0, v0 = 0, vx = 0, vy = 0, w0 = 0, wx = 0, wy = 0;
  double T0 = 0, Tx = 0, Ty = 0, invDet = 0;
  double eU = 0, eV = 0, eW = 0, eT = 0;
  // Bounds on |b_k − b*_k| per unit of |r_k| for the cell index from the affine form (the
  // weights b_k = e_k/det of both evaluations are within kb[k] of the exact ones).
  double kb[3] = {0, 0, 0};
};

struct TileCounts {
  uint64_t cast = 0, hit = 0, near = 0, fallbacks = 0, tests = 0, filtered = 0, exactCells = 0;
};

// The filter's decision for one sample of a row against one candidate (the row's constant parts
// u, v, w, T; the slopes along the row; the bounds). take: the reference surely hits this
// triangle at t > tMin, strictly nearer than the sample's best so far; skip: it surely does not
// take it; neither: the reference's test decides (FastPass::filterRowSpans). bestT holds, per
// sample, a value within eT of the reference's t of its best triangle.
struct FilterRow {
  double u, v, w, T, ux, vx, wx, Tx, invDet, eU, eV, eW, eT, tMin;
  int32_t k;
};

enum class Decision { Skip, Take, Uncertain };

[[gnu::always_inline]] inline void filterSample(double u, double v, double w, double T, double ux,
                                                double vx, double wx, double Tx, double invDet,
                                                double eU, double eV, double eW, double eT,
                                                double tMin, double x, double bt, double& t,
                                                bool& take, bool& skip) {
  const double U = u + ux * x, V = v + vx * x, W = w + wx * x;
  t = (T + Tx * x) * invDet;
  const bool pU = U > eU, pV = V > eV, pW = W > eW;
  const bool nU = U < -eU, nV = V < -eV, nW = W < -eW;
  const bool in = (pU & pV & pW) | (nU & nV & nW);
  const bool out = (nU | nV | nW) & (pU | pV | pW);
  take = in & (t - eT > tMin) & (t + eT < bt - eT);
  skip = out | (in & ((t + eT <= tMin) | (t - eT >= bt + eT)));
}


// The depth test of a span of samples that are surely inside the candidate (the filter's
// decision where every edge says "inside": the same expressions as filterSample). (A macro, not
// an inline function: GCC 12 vectorizes the loop only with the target attribute on the function
// that holds it; restrict on parameters, which GCC honours.)
#define HOLOCAST_DEPTH_LOOP(NAME, ATTR)                                                           \
  ATTR int NAME(double T, double Tx, double invDet, double eT, double tMin, int32_t k,            \
                const double* __restrict X, double* __restrict bestT,                             \
                int32_t* __restrict bestK, int n) {                                               \
    int uncertain = 0;                                                                            \
    const int m = (n + 3) & ~3; /* whole vectors; the lanes past n change nothing */              \
    for (int i = 0; i < m; ++i) {                                                                 \
      const double t = (T + Tx * X[i]) * invDet;                                                  \
      const double bt = bestT[i];                                                                 \
      const bool mine = i < n;                                                                    \
      const bool take = mine & (t - eT > tMin) & (t + eT < bt - eT);                              \
      const bool skip = !mine | (t + eT <= tMin) | (t - eT >= bt + eT);                           \
      uncertain += !(take | skip);                                                                \
      bestT[i] = take ? t : bt;                                                                   \
      bestK[i] = take ? k : bestK[i];                                                             \
    }                                                                                             \
    return uncertain;                                                                             \
  }

HOLOCAST_DEPTH_LOOP(depthLoopAvx2, [[gnu::target("avx2")]])
HOLOCAST_DEPTH_LOOP(depthLoopDefault, )
#undef HOLOCAST_DEPTH_LOOP

bool hasAvx2() {
  static const bool yes = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return yes;
}

inline int depthSpan(const FilterRow& r, const double* X, double* bestT, int32_t* bestK, int n) {
  return (hasAvx2() ? depthLoopAvx2 : depthLoopDefault)(r.T, r.Tx, r.invDet, r.eT, r.tMin, r.k, X,
                                                         bestT, bestK, n);
}

inline Decision filterDecision(const FilterRow& r, double x, double bt) {
  double t;
  bool take, skip;
  filterSample(r.u, r.v, r.w, r.T, r.ux, r.vx, r.wx, r.Tx, r.invDet, r.eU, r.eV, r.eW, r.eT,
               r.tMin, x, bt, t, take, skip);
  return take ? Decision::Take : skip ? Decision::Skip : Decision::Uncertain;
}

// The reference's watertight test (ray_triangle.cpp) for a direction whose dominant axis is z
// (kz = 2, kx = 1, ky = 0) and a sample at (x, y, 0), operation for operation: the bits of
// intersectWatertight's U, V, W, det and t. With A = a − (x, y, 0): A[kz] = a.z exactly,
// Ax = (a.y − y) − sx·a.z, Ay = (a.x − x) − sy·a.z.
struct ReferenceTest {
  double U, V, W, det, t;
  bool hit;
};
inline ReferenceTest referenceTest(const glm::dvec3* v, double x, double y, double sx, double sy,
                                   double sz, double tMin) {
  const double Ax = (v[0].y - y) - sx * v[0].z, Ay = (v[0].x - x) - sy * v[0].z;
  const double Bx = (v[1].y - y) - sx * v[1].z, By = (v[1].x - x) - sy * v[1].z;
  const double Cx = (v[2].y - y) - sx * v[2].z, Cy = (v[2].x - x) - sy * v[2].z;
  ReferenceTest r;
  r.U = Cx * By - Cy * Bx;
  r.V = Ax * Cy - Ay * Cx;
  r.W = Bx * Ay - By * Ax;
  const bool negative = (r.U < 0.0) | (r.V < 0.0) | (r.W < 0.0);
  const bool positive = (r.U > 0.0) | (r.V > 0.0) | (r.W > 0.0);
  r.det = r.U + r.V + r.W;
  const double T = r.U * (sz * v[0].z) + r.V * (sz * v[1].z) + r.W * (sz * v[2].z);
  r.t = T / r.det;
  r.hit = !(negative & positive) && r.det != 0.0 && r.t > tMin && r.t < kInfinity;
  return r;
}

// The per-run work space of FastPass::resolve: one row segment of samples whose nearest triangle
// is the same, as structure of arrays (the stages below vectorize over it).
struct RunBatch {
  static constexpr size_t kLen = kFastCpuMaxTile + 8;
  std::array<double, kLen> x, X, U, V, W, det, t, phi, amplitude, distance, fraction, scale, re, im;
  std::array<uint32_t, kLen> cx, cy, cz;

  std::array<int32_t, kLen> keep;  // 1: t ≥ λ; 0: within a wavelength (near)
  std::array<int32_t, kLen> add;   // 1: the hit adds its wave (0 past the run's end)
  std::array<int32_t, kLen> exactCell;  // 1: the cell index takes the reference's divisions
  int kept = 0, exact = 0;  // affineCellBody: how many keep, how many exactCell (of the first n)
};

// What the stages of one run share: its triangle (current and rest pose), its row, the pass's
// constants.
struct RunArgs {
  double y = 0, sx = 0, sy = 0, sz = 0;
  double v[9] = {};     // current pose, double
  double rest[9] = {};  // rest pose, double
  double lambda = 0, invLambda = 0, cell = 0, invCell = 0, weight = 0;
  double cellMargin[3] = {};  // cellBody's margin per axis, in cells
  uint32_t hashPrefix = 0;
  // affineCellBody: t ≈ (tRow + tX·X)·invDet within eT, the rest point in cells
  // ≈ (cellA + cellB·X)·invCell within cellMargin + 2⁻⁵⁰·|v|.
  double tRow = 0, tX = 0, invDet = 0, eT = 0, cellA[3] = {}, cellB[3] = {};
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

// The stages of a run (FastPass::resolve), branch-free loops over its samples that GCC
// vectorizes (AVX2 clone where available; no FMA, so both clones give the same bits). They run
// over whole vectors of four: the lanes past the run's end compute on stale entries of the
// batch and are never used (RunBatch has room), which spares the scalar remainder loop that
// cost as much as the vector loop on runs of a few tens of samples.
[[gnu::always_inline]] inline int wholeVectors(int n) { return (n + 3) & ~3; }

// The reference's U, V, W, det and t for the run's triangle (referenceTest, vectorized): the
// row's sheared coordinates are constants, the columns' are formed per sample.
[[gnu::always_inline]] inline void hitValuesBody(RunBatch& w, int n, const RunArgs& a) {
  const double y = a.y, sx = a.sx, sy = a.sy, sz = a.sz;
  const double Ax = (a.v[1] - y) - sx * a.v[2], Bx = (a.v[4] - y) - sx * a.v[5],
               Cx = (a.v[7] - y) - sx * a.v[8];
  const double shA = sy * a.v[2], shB = sy * a.v[5], shC = sy * a.v[8];
  const double Az = sz * a.v[2], Bz = sz * a.v[5], Cz = sz * a.v[8];
  const double ax = a.v[0], bx = a.v[3], cx = a.v[6];
  for (int h = 0; h < wholeVectors(n); ++h) {
    const double x = w.x[h];
    const double Ay = (ax - x) - shA, By = (bx - x) - shB, Cy = (cx - x) - shC;
    const double U = Cx * By - Cy * Bx;
    const double V = Ax * Cy - Ay * Cx;
    const double W = Bx * Ay - By * Ax;
    const double det = U + V + W;
    const double T = U * Az + V * Bz + W * Cz;
    w.U[h] = U, w.V[h] = V, w.W[h] = W, w.det[h] = det;
    const double t = T / det;
    w.t[h] = t;
    w.keep[h] = !(t < a.lambda);  // within a wavelength: near (castRay)
  }
}

// The rest point of each hit and its phase cell (both source models need the cell when the
// phase field is the lattice; --source cell needs it always). The reference forms b = U/det,
// p = b0·r0 + b1·r1 + b2·r2 and floor(p/cell); here b' = U·(1/det) and v' = p'·(1/cell), which
// are within 3u·|b| and, with the hit's weights in [0, 1], |v' − p/cell| < 16u·Σ|r|/cell per
// axis (u = 2⁻⁵³; docs/precision.md, "The filter"). Where v' is farther than that margin from
// the nearest integer the cell is the reference's; otherwise (geometry on cell walls, where
// reciprocals alone moved many rest points across: ‖ΔH‖/‖H‖ up to 0.28 on the tests' scenes)
// `exactCell` is set and the reference's divisions decide (FastPass::resolveRun).
[[gnu::always_inline]] inline void cellBody(RunBatch& w, int n, const RunArgs& a) {
  const double ic = a.invCell;
  const double* r = a.rest;
  const double mx = a.cellMargin[0], my = a.cellMargin[1], mz = a.cellMargin[2];
  for (int h = 0; h < wholeVectors(n); ++h) {
    const double inv = 1.0 / w.det[h];
    const double b0 = w.U[h] * inv, b1 = w.V[h] * inv, b2 = w.W[h] * inv;
    const double x = (((0.0 + b0 * r[0]) + b1 * r[3]) + b2 * r[6]) * ic;
    const double y = (((0.0 + b0 * r[1]) + b1 * r[4]) + b2 * r[7]) * ic;
    const double z = (((0.0 + b0 * r[2]) + b1 * r[5]) + b2 * r[8]) * ic;
    const double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
    const bool sure = (x - mx >= fx) & (x + mx < fx + 1.0) & (y - my >= fy) & (y + my < fy + 1.0) &
                      (z - mz >= fz) & (z + mz < fz + 1.0);
    w.exactCell[h] = !sure;
    w.cx[h] = cellIndexOf(x), w.cy[h] = cellIndexOf(y), w.cz[h] = cellIndexOf(z);
  }
}

// --source cell without the reference's per-hit divisions: along a row the filter's affine
// forms give t and the weights b_k = e_k/det, so the rest point is an affine function of the
// column, (cellA + cellB·X)·(1/cell) in cells; with the bounds of Candidate::kb and eT
// (docs/precision.md, "The filter") the cell is the reference's where the point lies farther
// than the margin from a wall, and "near" (t < λ) is the reference's where t is farther than
// eT from λ. The rest (`exactCell`) take the reference's test (FastPass::resolveRun).
[[gnu::always_inline]] inline void affineCellBody(RunBatch& w, int n, const RunArgs& a) {
  const double T = a.tRow, Tx = a.tX, invDet = a.invDet, eT = a.eT, lambda = a.lambda;
  const double ic = a.invCell;
  const double A0 = a.cellA[0], A1 = a.cellA[1], A2 = a.cellA[2];
  const double B0 = a.cellB[0], B1 = a.cellB[1], B2 = a.cellB[2];
  const double M0 = a.cellMargin[0], M1 = a.cellMargin[1], M2 = a.cellMargin[2];
  int kept = 0, exact = 0;
  for (int h = 0; h < wholeVectors(n); ++h) {
    const double X = w.X[h];
    const double t = (T + Tx * X) * invDet;
    const double x = (A0 + B0 * X) * ic, y = (A1 + B1 * X) * ic, z = (A2 + B2 * X) * ic;
    const double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
    const double mx = M0 + 0x1p-50 * std::abs(x), my = M1 + 0x1p-50 * std::abs(y),
                 mz = M2 + 0x1p-50 * std::abs(z);
    const bool sure = (x - mx >= fx) & (x + mx < fx + 1.0) & (y - my >= fy) & (y + my < fy + 1.0) &
                      (z - mz >= fz) & (z + mz < fz + 1.0);
    const bool far = t - eT >= lambda, near = t + eT < lambda;
    const bool mine = h < n;
    w.keep[h] = far;
    w.exactCell[h] = !(sure & far) & !near;
    kept += mine & far;
    exact += mine & !(sure & far) & !near;
    w.cx[h] = cellIndexOf(x), w.cy[h] = cellIndexOf(y), w.cz[h] = cellIndexOf(z);
  }
  w.kept = kept, w.exact = exact;
}

// φ/2π of each hit's cell: phaseHash's last three rounds.
[[gnu::always_inline]] inline void phaseBody(RunBatch& w, int n, const RunArgs& a) {
  const uint32_t prefix = a.hashPrefix;
  for (int h = 0; h < wholeVectors(n); ++h) {
    uint32_t k = lowbias32(prefix ^ w.cx[h]);
    k = lowbias32(k ^ w.cy[h]);
    k = lowbias32(k ^ w.cz[h]);
    w.phi[h] = static_cast<double>(static_cast<int32_t>(k >> 8)) * (1.0 / 16777216.0);
  }
}

// --source hit: the wave of the hit point at distance t. kExact: the reference's t/λ (and
// std::polar afterwards, FastPass::resolve); otherwise t·(1/λ), within 2 ulp of t/λ, about
// 1e-11 cycles at t/λ = 1e5, and the polynomial cis.
template <bool kExact>
[[gnu::always_inline]] inline void hitWaveBody(RunBatch& w, int n, const RunArgs& a) {
  const double lambda = a.lambda, weight = a.weight, invLambda = a.invLambda;
  for (int h = 0; h < wholeVectors(n); ++h) {
    const double t = w.t[h];
    const double cycles = kExact ? t / lambda + w.phi[h] : t * invLambda + w.phi[h];
    const double scale = weight * w.amplitude[h] / t;
    const double fraction = cycles - std::floor(cycles);
    w.fraction[h] = fraction;
    w.scale[h] = scale;
    double re, im;
    cisBody(fraction, re, im);
    w.re[h] = scale * re;
    w.im[h] = scale * im;
  }
}

// --source cell: the wave of one cell's point q at |q − x| (sourcePoint, shadingAmplitude) for
// the samples of a run that hit that cell: the distance is the reference's bits (glm::length of
// q − x, the same operations), so "near" (|q − x| < λ) is decided as the reference decides it.
// The normal faces the sample: reversed where n·(q − x) > 0 (the reference tests
// n·(q − x)/|q − x|: the same sign but for a sample within rounding of the triangle's plane,
// docs/precision.md). (FastCpuOptions::referenceArithmetic takes the reference's own path.)
struct CellWave {
  double qx, qy, qz, nx, ny, nz, front, back, phi, y, lambda, invLambda, weight;
};
#define HOLOCAST_CELL_WAVE_LOOP(NAME, ATTR)                                                       \
  ATTR void NAME(const CellWave& c, const double* __restrict x, double* __restrict re,            \
                 double* __restrict im, const int32_t* __restrict keep, int32_t* __restrict add,  \
                 int n) {                                                                         \
    const double qx = c.qx, qy = c.qy, qz = c.qz, nx = c.nx, ny = c.ny, nz = c.nz;                \
    const double front = c.front, back = c.back, phi = c.phi, y = c.y, lambda = c.lambda;         \
    const double invLambda = c.invLambda, weight = c.weight;                                      \
    for (int h = 0; h < wholeVectors(n); ++h) { /* past n: the next cell's, written again */      \
      const double tx = qx - x[h], ty = qy - y, tz = qz; /* sample z = 0 */                       \
      const double d2 = (tx * tx + ty * ty) + tz * tz;                                            \
      const double distance = std::sqrt(d2);                                                      \
      const bool flip = ((nx * tx + ny * ty) + nz * tz) > 0.0;                                    \
      const double amplitude = flip ? back : front;                                               \
      const double cycles = distance * invLambda + phi;                                           \
      const double scale = weight * amplitude / distance;                                         \
      double cr, ci;                                                                              \
      cisBody(cycles - std::floor(cycles), cr, ci);                                               \
      re[h] = scale * cr;                                                                         \
      im[h] = scale * ci;                                                                         \
      add[h] = keep[h] & int32_t(!(distance < lambda));                                           \
    }                                                                                             \
  }
HOLOCAST_CELL_WAVE_LOOP(cellWaveLoopAvx2, [[gnu::target("avx2")]])
HOLOCAST_CELL_WAVE_LOOP(cellWaveLoopDefault, )
#undef HOLOCAST_CELL_WAVE_LOOP

enum class RunStage { HitValues, Cell, AffineCell, Phase, HitWave };

template <bool kExact>
[[gnu::always_inline]] inline void stageBody(RunStage stage, RunBatch& w, int n, const RunArgs& a) {
  switch (stage) {
    case RunStage::HitValues: hitValuesBody(w, n, a); break;
    case RunStage::Cell: cellBody(w, n, a); break;
    case RunStage::AffineCell: affineCellBody(w, n, a); break;
    case RunStage::Phase: phaseBody(w, n, a); break;
    case RunStage::HitWave: hitWaveBody<kExact>(w, n, a); break;
  }
}

[[gnu::target("avx2")]] void stageAvx2(RunStage stage, RunBatch& w, int n, const RunArgs& a,
                                       bool exact) {
  if (exact) stageBody<true>(stage, w, n, a);
  else stageBody<false>(stage, w, n, a);
}
void stageDefault(RunStage stage, RunBatch& w, int n, const RunArgs& a, bool exact) {
  if (exact) stageBody<true>(stage, w, n, a);
  else stageBody<false>(stage, w, n, a);
}
// Kahan summation, as hologramSampleCpu, of the run's kept waves into the tile's sums (one hit
// per sample per direction, so every sample's order is the reference's).
#define HOLOCAST_KAHAN_LOOP(NAME, ATTR)                                                           \
  ATTR void NAME(const double* __restrict re, const double* __restrict im,                        \
                 const int32_t* __restrict add, double* __restrict sumRe,                         \
                 double* __restrict sumIm, double* __restrict compRe, double* __restrict compIm,  \
                 int n) {                                                                         \
    /* whole vectors: add is 0 past n, so those samples (the row's next) keep their sums */       \
    for (int h = 0; h < wholeVectors(n); ++h) {                                                   \
      const double sr = sumRe[h], si = sumIm[h], cr = compRe[h], ci = compIm[h];                  \
      const double yr = re[h] - cr, yi = im[h] - ci;                                              \
      const double nr = sr + yr, ni = si + yi;                                                    \
      const bool k = add[h] != 0;                                                                 \
      compRe[h] = k ? (nr - sr) - yr : cr;                                                        \
      compIm[h] = k ? (ni - si) - yi : ci;                                                        \
      sumRe[h] = k ? nr : sr;                                                                     \
      sumIm[h] = k ? ni : si;                                                                     \
    }                                                                                             \
  }
HOLOCAST_KAHAN_LOOP(kahanLoopAvx2, [[gnu::target("avx2")]])
HOLOCAST_KAHAN_LOOP(kahanLoopDefault, )
#undef HOLOCAST_KAHAN_LOOP

// spec §5b's cell source of (triangle, cell), without the sample: q, its weights, the unit
// normal (before it is turned toward a sample) and the amplitudes for both orientations. The
// arithmetic is sourcePoint's and shadingAmplitude's (hologram_cpu.cpp): keep them in step.
struct CellSource {
  uint32_t tri = 0, cx = 0, cy = 0, cz = 0;
  glm::dvec3 q{0.0}, normal{0.0};
  double front = 0, back = 0;
  double phi = 0;  // φ/2π of the cell (0 for --phase-field zero)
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
  static constexpr int kMax = kFastCpuMaxTile;  // the row stride of the per-sample arrays
  std::vector<Candidate> candidates;
  std::vector<uint32_t> stack;
  std::array<double, kMax> colX{}, rowY{};
  std::array<double, kMax> colXc{}, rowYc{};  // offsets from the tile's centre (the filter's X, Y)
  double xc = 0, yc = 0;
  std::vector<double> bestT;
  std::vector<int32_t> bestK;
  std::vector<double> sumRe, sumIm, compRe, compIm;
  std::unique_ptr<RunBatch> run = std::make_unique<RunBatch>();
  CellCache cells;
  Scratch() {
    // One cache line beyond the tile's samples: the arrays then do not start at the same offset
    // modulo 4 KiB (4K aliasing between the streams of one loop).
    const size_t n = size_t(kMax) * kFastCpuMaxTileRows + 8;
    for (auto* v : {&bestT, &sumRe, &sumIm, &compRe, &compIm}) v->assign(n, 0.0);
    bestK.assign(n, -1);
  }
};

uint32_t phaseHashTail(uint32_t prefix, uint32_t cx, uint32_t cy, uint32_t cz) {
  return lowbias32(lowbias32(lowbias32(prefix ^ cx) ^ cy) ^ cz);
}

class FastPass {
 public:
  FastPass(const SceneGeometry& g, const Bvh& bvh, const HologramSettings& s, const Fan& fan,
           const FastCpuOptions& o)
      : g_(g), bvh_(bvh), s_(s), fan_(fan) {
    for (int n = s.offsetB; n < fan.n; n += s.stride)
      for (int m = s.offsetA; m < fan.n; m += s.stride) {
        // The reference's direction (hologram_cpu.cpp forEachRay), operation for operation.
        const double sx = fan.sines[m], sy = fan.sines[n];
        const double q = 1.0 - sx * sx - sy * sy;
        if (!(q > 0)) continue;  // evanescent: not cast (spec §2)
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
      // The BVH's pad (cgh/bvh.h): far beyond any rounding of the watertight test.
      pad_[t] = 1e-6 * m + 1e-9;
      constantAmplitude_[t] =
          !pointLights && !(g.flags[t] & (kTriangleHasNormals | kTriangleHasTexcoords));
    }
    exact_ = o.referenceArithmetic;
    lattice_ = s.phaseField == PhaseField::Lattice;
    cell_ = s.source == SourceModel::Cell;
    args_.lambda = s.wavelength;
    args_.invLambda = 1.0 / s.wavelength;
    args_.cell = fan.phaseCell;
    args_.invCell = 1.0 / fan.phaseCell;
    args_.weight = fan.weight;
  }

  void tile(int i0, int j0, int tw, int th, Scratch& sc, std::vector<std::complex<double>>& field,
            TileCounts& counts) const;

 private:
  void gather(const Direction& dir, int tw, int th, Scratch& sc) const;
  void prepareFilter(const Direction& dir, int tw, int th, const Scratch& sc, Candidate& c) const;
  void separableTests(const Direction& dir, int tw, int th, Scratch& sc, TileCounts& c) const;
  void filterRowSpans(const Direction& dir, Scratch& sc, const Candidate& c, const FilterRow& r,
                      int j, TileCounts& counts) const;
  void exactPair(const Direction& dir, Scratch& sc, int32_t k, int i, int j) const;
  void exactTests(const Direction& dir, int i0, int j0, Scratch& sc, TileCounts& c) const;
  void resolve(const Direction& dir, int i0, int j0, int tw, int th, Scratch& sc,
               TileCounts& c) const;
  void resolveRun(const Direction& dir, int i0, int j0, int j, int ia, int ib, int32_t k,
                  Scratch& sc, TileCounts& c) const;
  void referenceHit(const Direction& dir, int i0, int j0, int i, int j, uint32_t tri,
                    const double b[3], double t, Scratch& sc, TileCounts& c) const;
  void stage(RunStage st, RunBatch& w, int n, const RunArgs& a) const;
  int32_t cellSource(CellCache& cache, uint32_t tri, uint32_t cx, uint32_t cy, uint32_t cz) const;

  const SceneGeometry& g_;
  const Bvh& bvh_;
  const HologramSettings& s_;
  const Fan& fan_;
  std::vector<Direction> directions_;
  std::vector<double> pad_;
  std::vector<double> rest_;  // 9 per triangle: the rest-pose vertices in double
  std::vector<uint32_t> hashPrefix_;
  std::vector<uint8_t> constantAmplitude_;
  RunArgs args_{};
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
    const BvhNode& node = bvh_.nodes[sc.stack.back()];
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

// The filter's coefficients and bounds for candidate c (see Candidate; the argument for the
// bounds is docs/precision.md, "The filter"). u is the unit roundoff 2⁻⁵³; mr, mc bound, over
// the tile, the magnitudes of every row and column term the reference or the affine form
// rounds (|v.y − y| + |sx·v.z| and |v.x − x| + |sy·v.z|; they also bound |Y|, |X| and |R|, |K|).
// Both evaluations stay within 32·u·S_U of the exact U* (S_U = mr_c·mc_b + mc_c·mr_b), so they
// differ by less than eU = 64·u·S_U; likewise det within eDet = 64·u·ΣS, and t within eT.
void FastPass::prepareFilter(const Direction& dir, int tw, int th, const Scratch& sc,
                             Candidate& c) const {
  constexpr double u = 0x1p-53, k = 64.0;
  const double sx = dir.ray.sx, sy = dir.ray.sy, sz = dir.ray.sz;
  const glm::dvec3* v = &g_.position[3 * size_t(c.tri)];
  const double xL = sc.colX[0], xR = sc.colX[size_t(tw - 1)];
  const double yT = sc.rowY[0], yB = sc.rowY[size_t(th - 1)];
  double R[3], K[3], Z[3], mr[3], mc[3];
  for (int q = 0; q < 3; ++q) {
    R[q] = (v[q].y - sc.yc) - sx * v[q].z;
    K[q] = (v[q].x - sc.xc) - sy * v[q].z;
    Z[q] = sz * v[q].z;
    mr[q] = std::max(std::abs(v[q].y - yT), std::abs(v[q].y - yB)) + std::abs(sx * v[q].z);
    mc[q] = std::max(std::abs(v[q].x - xL), std::abs(v[q].x - xR)) + std::abs(sy * v[q].z);
  }
  // U ↔ edge (b, c), V ↔ (c, a), W ↔ (a, b): e* = (R_q·K_p − K_q·R_p) + X·(R_p − R_q) + Y·(K_q − K_p).
  auto edge = [&](int p, int q, double& e0, double& ex, double& ey) {
    e0 = R[q] * K[p] - K[q] * R[p];
    ex = R[p] - R[q];
    ey = K[q] - K[p];
    return mr[q] * mc[p] + mc[q] * mr[p];
  };
  const double SU = edge(1, 2, c.u0, c.ux, c.uy);
  const double SV = edge(2, 0, c.v0, c.vx, c.vy);
  const double SW = edge(0, 1, c.w0, c.wx, c.wy);
  const double S = SU + SV + SW;
  const double det = (c.u0 + c.v0) + c.w0;
  const double eDet = k * u * S;
  c.exact = !(std::abs(det) > 2.0 * eDet) || !std::isfinite(S);
  if (c.exact) return;
  c.eU = k * u * SU, c.eV = k * u * SV, c.eW = k * u * SW;
  c.T0 = (c.u0 * Z[0] + c.v0 * Z[1]) + c.w0 * Z[2];
  c.Tx = (c.ux * Z[0] + c.vx * Z[1]) + c.wx * Z[2];
  c.Ty = (c.uy * Z[0] + c.vy * Z[1]) + c.wy * Z[2];
  c.invDet = 1.0 / det;
  const double zMax = std::max({std::abs(Z[0]), std::abs(Z[1]), std::abs(Z[2])});
  const double ST = SU * std::abs(Z[0]) + SV * std::abs(Z[1]) + SW * std::abs(Z[2]);
  c.eT = (k * u * ST + k * u * zMax * S) / (std::abs(det) - eDet) + 4.0 * u * zMax;
  c.kb[0] = k * u * (SU + S) / (std::abs(det) - eDet);
  c.kb[1] = k * u * (SV + S) / (std::abs(det) - eDet);
  c.kb[2] = k * u * (SW + S) / (std::abs(det) - eDet);
  c.exact = !std::isfinite(c.eT) || !std::isfinite(c.kb[0] + c.kb[1] + c.kb[2]);
}

// The test of every (sample, candidate) pair of the tile for a direction whose dominant axis is
// z, candidates in increasing triangle index, so "nearer wins, equal t goes to the lower index"
// (the reference's brute force) is "strictly nearer wins". The filter decides almost every
// pair; the rows where it cannot are redone with the reference's test for the undecided samples
// (exactPair), and a candidate whose det it cannot bound away from 0 takes that test throughout.
void FastPass::separableTests(const Direction& dir, int tw, int th, Scratch& sc,
                              TileCounts& counts) const {
  const double tMin = s_.tMin;
  // One depth bound for the tile and direction: a sample's best may come from any candidate.
  double eT = 0;
  for (Candidate& c : sc.candidates) {
    prepareFilter(dir, tw, th, sc, c);
    if (!c.exact) eT = std::max(eT, c.eT);
  }
  for (size_t kk = 0; kk < sc.candidates.size(); ++kk) {
    const Candidate& c = sc.candidates[kk];
    const int32_t k = int32_t(kk);
    const int n = c.i1 - c.i0 + 1;
    counts.tests += uint64_t(n) * uint64_t(c.j1 - c.j0 + 1);
    if (c.exact) {
      counts.filtered += uint64_t(n) * uint64_t(c.j1 - c.j0 + 1);
      for (int j = c.j0; j <= c.j1; ++j)
        for (int i = c.i0; i <= c.i1; ++i) exactPair(dir, sc, k, i, j);
      continue;
    }
    for (int j = c.j0; j <= c.j1; ++j) {
      const double Y = sc.rowYc[size_t(j)];
      const FilterRow r{c.u0 + c.uy * Y, c.v0 + c.vy * Y, c.w0 + c.wy * Y, c.T0 + c.Ty * Y,
                        c.ux, c.vx, c.wx, c.Tx, c.invDet, c.eU, c.eV, c.eW, eT, tMin, k};
      filterRowSpans(dir, sc, c, r, j, counts);
    }
  }
}

// One row of one candidate. Along a row each of the filter's edge values e(X) = e + ex·X is a
// monotone function of the column (X increases with it, and rounded products and sums are
// monotone), so "surely inside this edge" holds on a prefix or a suffix of the row's columns,
// and "surely outside" on the other end. Their boundaries are found from the crossing's column
// and confirmed by evaluating the filter's own expressions there; then the span inside all
// three edges needs only the depth test, the columns outside any edge nothing, and the few
// columns left between (within the bound of an edge) the filter's full decision and, where that
// cannot decide, the reference's test.
void FastPass::filterRowSpans(const Direction& dir, Scratch& sc, const Candidate& c,
                              const FilterRow& r, int j, TileCounts& counts) const {
  const size_t base = size_t(j) * Scratch::kMax;
  const int lo = c.i0, hi = c.i1;
  const double* X = sc.colXc.data();
  const bool positive = r.invDet > 0;  // the sign of det: inside means all three of that sign
  int a = lo, b = hi;          // surely inside every edge: [a, b]
  int outL = lo, outR = hi;    // surely outside some edge: [lo, outL) and (outR, hi]
  bool unsure = false;
  const double e0s[3] = {r.u, r.v, r.w}, exs[3] = {r.ux, r.vx, r.wx}, ths[3] = {r.eU, r.eV, r.eW};
  for (int e = 0; e < 3; ++e) {
    const double e0 = e0s[e], ex = exs[e], th = ths[e];
    auto inside = [&](int i) {
      const double v = e0 + ex * X[i];  // filterSample's U = u + ux·x
      return positive ? v > th : v < -th;
    };
    auto outside = [&](int i) {
      const double v = e0 + ex * X[i];
      return positive ? v < -th : v > th;
    };
    if (ex == 0.0) {  // constant along the row
      if (inside(lo)) continue;
      if (outside(lo)) return;  // the whole row misses
      unsure = true;
      continue;
    }
    // The first index in [lo, hi + 1] where a monotone (false, then true) predicate holds,
    // searched from the crossing's column.
    const double f = double(lo) + (-e0 / ex - X[lo]) / s_.pitch;
    const int g = !(f > double(lo)) ? lo : f > double(hi + 1) ? hi + 1 : int(f);
    auto firstTrue = [&](auto pred) {
      int i = g;
      while (i > lo && pred(i - 1)) --i;
      while (i <= hi && !pred(i)) ++i;
      return i;
    };
    if (positive == (ex > 0)) {  // inside is a suffix, outside a prefix
      a = std::max(a, firstTrue(inside));
      outL = std::max(outL, firstTrue([&](int i) { return !outside(i); }));
    } else {  // inside is a prefix, outside a suffix
      b = std::min(b, firstTrue([&](int i) { return !inside(i); }) - 1);
      outR = std::min(outR, firstTrue(outside) - 1);
    }
  }
  if (unsure) a = lo, b = lo - 1;  // no span: every column not surely outside is decided alone
  if (a <= b) {
    if (depthSpan(r, X + a, &sc.bestT[base + a], &sc.bestK[base + a], b - a + 1) > 0)
      // The samples the depth test left: the same decision again (the same operations; a sample
      // it took now carries this k), and the reference's test where undecided.
      for (int i = a; i <= b; ++i) {
        if (sc.bestK[base + i] == r.k) continue;
        if (filterDecision(r, X[i], sc.bestT[base + i]) != Decision::Uncertain) continue;
        ++counts.filtered;
        exactPair(dir, sc, r.k, i, j);
      }
  }
  for (int i = outL; i <= outR; ++i) {
    if (a <= b && i >= a && i <= b) {
      i = b;
      continue;
    }
    const Decision d = filterDecision(r, X[i], sc.bestT[base + i]);
    if (d == Decision::Take) {
      sc.bestT[base + i] = (r.T + r.Tx * X[i]) * r.invDet;
      sc.bestK[base + i] = r.k;
    } else if (d == Decision::Uncertain) {
      ++counts.filtered;
      exactPair(dir, sc, r.k, i, j);
    }
  }
}

// The reference's decision for one (sample, candidate) pair: its test, and where the sample has
// a best already, the reference's t of that best (bestT may hold the filter's approximation).
void FastPass::exactPair(const Direction& dir, Scratch& sc, int32_t k, int i, int j) const {
  const double sx = dir.ray.sx, sy = dir.ray.sy, sz = dir.ray.sz;
  const double x = sc.colX[size_t(i)], y = sc.rowY[size_t(j)];
  const ReferenceTest r =
      referenceTest(&g_.position[3 * size_t(sc.candidates[size_t(k)].tri)], x, y, sx, sy, sz, s_.tMin);
  if (!r.hit) return;
  const size_t idx = size_t(j) * Scratch::kMax + i;
  const int32_t best = sc.bestK[idx];
  if (best >= 0) {
    const ReferenceTest b = referenceTest(&g_.position[3 * size_t(sc.candidates[size_t(best)].tri)],
                                          x, y, sx, sy, sz, s_.tMin);
    if (!(r.t < b.t)) return;
  }
  sc.bestT[idx] = r.t;
  sc.bestK[idx] = k;
}

// Any other direction (dominant axis x or y: fans with λ/2p > 0.7): the reference's own test
// per (sample, candidate).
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
          sc.bestK[idx] = int32_t(k);
        }
      }
  }
}

void FastPass::stage(RunStage st, RunBatch& w, int n, const RunArgs& a) const {
  if (hasAvx2()) stageAvx2(st, w, n, a, exact_);
  else stageDefault(st, w, n, a, exact_);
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
  const bool weightsKnown = cellCentreWeights(g, tri, cx, cy, cz, cell, weights);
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
  if (lattice_)
    c.phi = static_cast<double>(static_cast<int32_t>(phaseHashTail(hashPrefix_[tri], cx, cy, cz) >> 8)) *
            (1.0 / 16777216.0);
  const int32_t e = int32_t(cache.entries.size());
  cache.entries.push_back(c);
  for (; cache.slot[h] >= 0; h = (h + 1) & (CellCache::kSlots - 1)) {}
  cache.slot[h] = e;
  return e;
}

// Kahan summation of one wave into sample idx's sums, as hologramSampleCpu.
inline void kahanOne(Scratch& sc, size_t idx, double wr, double wi) {
  const double yr = wr - sc.compRe[idx], yi = wi - sc.compIm[idx];
  const double nr = sc.sumRe[idx] + yr, ni = sc.sumIm[idx] + yi;
  sc.compRe[idx] = (nr - sc.sumRe[idx]) - yr;
  sc.compIm[idx] = (ni - sc.sumIm[idx]) - yi;
  sc.sumRe[idx] = nr;
  sc.sumIm[idx] = ni;
}

// One hit evaluated by the reference itself (sourcePoint, shadingAmplitude, std::polar): for
// FastCpuOptions::referenceArithmetic with --source cell, and for a cell without a plane or a
// normal (the reference's source is then per sample).
void FastPass::referenceHit(const Direction& dir, int i0, int j0, int i, int j, uint32_t tri,
                            const double b[3], double t, Scratch& sc, TileCounts& counts) const {
  const double lambda = s_.wavelength;
  const glm::dvec3 origin = samplePosition(s_, i0 + i, j0 + j);
  const SourcePoint src = sourcePoint(g_, s_, fan_, tri, b, origin, dir.d, t);
  if (src.distance < lambda) {
    ++counts.near;
    return;
  }
  ++counts.hit;
  const double amplitude = shadingAmplitude(g_, s_, tri, src.weights, src.point, src.view);
  const double cycles = src.distance / lambda + src.phiCycles;
  const std::complex<double> wave =
      std::polar(fan_.weight * amplitude / src.distance, kTwoPi * (cycles - std::floor(cycles)));
  kahanOne(sc, size_t(j) * Scratch::kMax + size_t(i), wave.real(), wave.imag());
}

// The wave of each sample's nearest hit (spec §3–§5b), Kahan-summed, run by run: a run is a row
// segment of samples whose nearest triangle is the same, so its triangle, row and (mostly) cell
// are constants of vectorized stages over its columns.
void FastPass::resolve(const Direction& dir, int i0, int j0, int tw, int th, Scratch& sc,
                       TileCounts& counts) const {
  for (int j = 0; j < th; ++j) {
    const size_t base = size_t(j) * Scratch::kMax;
    for (int i = 0; i < tw;) {
      const int32_t k = sc.bestK[base + i];
      if (k < 0) {
        ++i;
        continue;
      }
      int ib = i + 1;
      while (ib < tw && sc.bestK[base + ib] == k) ++ib;
      resolveRun(dir, i0, j0, j, i, ib, k, sc, counts);
      for (int h = i; h < ib; ++h) {
        sc.bestK[base + h] = -1;
        sc.bestT[base + h] = kInfinity;
      }
      i = ib;
    }
  }
}

void FastPass::resolveRun(const Direction& dir, int i0, int j0, int j, int ia, int ib, int32_t k,
                          Scratch& sc, TileCounts& counts) const {
  const double lambda = s_.wavelength;
  RunBatch& w = *sc.run;
  const int n = ib - ia;
  Candidate& c = sc.candidates[size_t(k)];
  const uint32_t tri = c.tri;
  RunArgs a = args_;
  a.y = sc.rowY[size_t(j)];
  a.sx = dir.ray.sx, a.sy = dir.ray.sy, a.sz = dir.ray.sz;
  for (int q = 0; q < 3; ++q)
    for (int e = 0; e < 3; ++e) a.v[3 * q + e] = g_.position[3 * size_t(tri) + q][e];
  std::copy_n(&rest_[9 * size_t(tri)], 9, a.rest);
  a.hashPrefix = hashPrefix_[tri];
  std::copy_n(&sc.colX[size_t(ia)], n, w.x.begin());

  const glm::dvec3* v = &g_.position[3 * size_t(tri)];
  // The reference's U, V, W, det and t of sample h's hit.
  auto exactValues = [&](int h) {
    const size_t z = size_t(h);
    if (dir.separable) {
      const ReferenceTest r = referenceTest(v, w.x[z], a.y, a.sx, a.sy, a.sz, s_.tMin);
      w.U[z] = r.U, w.V[z] = r.V, w.W[z] = r.W, w.det[z] = r.det, w.t[z] = r.t;
    } else {
      const WatertightRay ray = prepareWatertightRay(samplePosition(s_, i0 + ia + h, j0 + j), dir.d);
      RayHit hit;
      intersectWatertight(ray, v[0], v[1], v[2], s_.tMin, kInfinity, hit);  // the best: a hit
      w.U[z] = hit.b0, w.V[z] = hit.b1, w.W[z] = hit.b2;
      w.det[z] = 1.0;  // b / 1 == b exactly
      w.t[z] = hit.t;
    }
  };
  // The reference's cell of sample h (its b = U/det and floor(p/cell)), from exactValues.
  auto exactCell = [&](int h) {
    const size_t z = size_t(h);
    const double* r = a.rest;
    const double det = w.det[z];
    const double b0 = w.U[z] / det, b1 = w.V[z] / det, b2 = w.W[z] / det;
    const double x = ((0.0 + b0 * r[0]) + b1 * r[3]) + b2 * r[6];
    const double y = ((0.0 + b0 * r[1]) + b1 * r[4]) + b2 * r[7];
    const double zz = ((0.0 + b0 * r[2]) + b1 * r[5]) + b2 * r[8];
    w.cx[z] = cellIndexOf(x / a.cell), w.cy[z] = cellIndexOf(y / a.cell), w.cz[z] = cellIndexOf(zz / a.cell);
    ++counts.exactCells;
  };

  // --source cell on a direction the filter covers: the affine path (no per-hit division);
  // otherwise the reference's values for every hit.
  const bool affine = cell_ && !exact_ && dir.separable && !c.exact;
  if (affine) {
    const double Y = sc.rowYc[size_t(j)];
    const double e[3] = {c.u0 + c.uy * Y, c.v0 + c.vy * Y, c.w0 + c.wy * Y};
    const double ex[3] = {c.ux, c.vx, c.wx};
    a.tRow = c.T0 + c.Ty * Y, a.tX = c.Tx, a.invDet = c.invDet, a.eT = c.eT;
    const double* r = a.rest;
    for (int axis = 0; axis < 3; ++axis) {
      a.cellA[axis] = ((0.0 + (e[0] * c.invDet) * r[axis]) + (e[1] * c.invDet) * r[3 + axis]) +
                      (e[2] * c.invDet) * r[6 + axis];
      a.cellB[axis] = ((0.0 + (ex[0] * c.invDet) * r[axis]) + (ex[1] * c.invDet) * r[3 + axis]) +
                      (ex[2] * c.invDet) * r[6 + axis];
      const double r0 = std::abs(r[axis]), r1 = std::abs(r[3 + axis]), r2 = std::abs(r[6 + axis]);
      a.cellMargin[axis] =
          (((r0 * c.kb[0] + r1 * c.kb[1]) + r2 * c.kb[2]) + 0x1p-49 * ((r0 + r1) + r2)) * a.invCell;
    }
    std::copy_n(&sc.colXc[size_t(ia)], n, w.X.begin());
    stage(RunStage::AffineCell, w, n, a);
    if (w.exact > 0)
      for (int h = 0; h < n; ++h) {
        if (!w.exactCell[size_t(h)]) continue;
        exactValues(h);
        w.keep[size_t(h)] = !(w.t[size_t(h)] < lambda);
        exactCell(h);
      }
  } else if (dir.separable) {
    stage(RunStage::HitValues, w, n, a);
  } else {
    for (int h = 0; h < n; ++h) {
      exactValues(h);
      w.keep[size_t(h)] = !(w.t[size_t(h)] < lambda);  // near (castRay)
    }
  }
  int kept = 0;
  if (affine && w.exact == 0) kept = w.kept;
  else for (int h = 0; h < n; ++h) kept += w.keep[size_t(h)];
  counts.near += uint64_t(n - kept);
  if (kept == 0) return;
  const size_t base = size_t(j) * Scratch::kMax + size_t(ia);

  if (cell_ && exact_) {  // the reference itself, hit by hit
    for (int h = 0; h < n; ++h) {
      if (!w.keep[size_t(h)]) continue;
      const double det = w.det[size_t(h)];
      const double b[3] = {w.U[size_t(h)] / det, w.V[size_t(h)] / det, w.W[size_t(h)] / det};
      referenceHit(dir, i0, j0, ia + h, j, tri, b, w.t[size_t(h)], sc, counts);
    }
    return;
  }

  if (!affine && (lattice_ || cell_)) {
    const double* r = a.rest;
    for (int e = 0; e < 3; ++e)
      a.cellMargin[e] = 0x1p-48 * ((std::abs(r[e]) + std::abs(r[3 + e])) + std::abs(r[6 + e])) * a.invCell;
    stage(RunStage::Cell, w, n, a);
    // Within the margin of a cell wall: the reference's b = U/det and floor(p/cell).
    for (int h = 0; h < n; ++h)
      if (w.exactCell[size_t(h)]) exactCell(h);
  }

  if (cell_) {
    // One cell source per run of equal cells (a cache lookup), its waves vectorized.
    CellWave cw{};
    cw.y = a.y, cw.lambda = a.lambda, cw.invLambda = a.invLambda, cw.weight = a.weight;
    int hits = 0;
    // Where the cells come from the affine form alone, each of cx, cy, cz is monotone along the
    // run (floor of a monotone rounded affine function), so the end of a run of equal cells is
    // found by bisection on the axes that change; otherwise by a scan.
    const bool monotone = affine && w.exact == 0;
    auto runEnd = [&](int h) {
      if (!monotone) {
        int he = h + 1;
        while (he < n && w.cx[size_t(he)] == w.cx[size_t(h)] && w.cy[size_t(he)] == w.cy[size_t(h)] &&
               w.cz[size_t(he)] == w.cz[size_t(h)])
          ++he;
        return he;
      }
      int he = n;
      for (const auto* axis : {&w.cx, &w.cy, &w.cz}) {
        const uint32_t v0 = (*axis)[size_t(h)];
        if ((*axis)[size_t(he - 1)] == v0) continue;
        int lo = h, hi = he - 1;  // axis[lo] == v0, axis[hi] != v0
        while (hi - lo > 1) {
          const int mid = (lo + hi) / 2;
          ((*axis)[size_t(mid)] == v0 ? lo : hi) = mid;
        }
        he = hi;
      }
      return he;
    };
    for (int h = 0; h < n;) {
      const int he = runEnd(h);
      const CellSource& s = sc.cells.entries[size_t(
          cellSource(sc.cells, tri, w.cx[size_t(h)], w.cy[size_t(h)], w.cz[size_t(h)]))];
      if (s.degenerate) {
        // No plane or no normal: the reference's own evaluation for these hits (rare).
        for (int q = h; q < he; ++q) {
          const size_t z = size_t(q);
          w.add[z] = 0;
          if (!w.keep[z]) continue;
          if (affine && !w.exactCell[z]) exactValues(q);
          const double det = w.det[z];
          const double b[3] = {w.U[z] / det, w.V[z] / det, w.W[z] / det};
          referenceHit(dir, i0, j0, ia + q, j, tri, b, w.t[z], sc, counts);
          --kept;
        }
      } else {
        cw.qx = s.q.x, cw.qy = s.q.y, cw.qz = s.q.z;
        cw.nx = s.normal.x, cw.ny = s.normal.y, cw.nz = s.normal.z;
        cw.front = s.front, cw.back = s.back, cw.phi = s.phi;
        const size_t z = size_t(h);
        (hasAvx2() ? cellWaveLoopAvx2 : cellWaveLoopDefault)(cw, &w.x[z], &w.re[z], &w.im[z],
                                                             &w.keep[z], &w.add[z], he - h);
      }
      h = he;
    }
    for (int h = 0; h < n; ++h) hits += w.add[size_t(h)];
    counts.hit += uint64_t(hits);
    counts.near += uint64_t(kept - hits);  // kept by t, dropped by |q − x| < λ
  } else {
    if (lattice_) stage(RunStage::Phase, w, n, a);
    else std::fill_n(w.phi.begin(), n, 0.0);
    if (constantAmplitude_[tri] && c.amplitude >= 0) {
      std::fill_n(w.amplitude.begin(), n, c.amplitude);
    } else {
      for (int h = 0; h < n; ++h) {
        const size_t z = size_t(h);
        if (!w.keep[z]) {
          w.amplitude[z] = 0.0;
          continue;
        }
        const double det = w.det[z];
        const double b[3] = {w.U[z] / det, w.V[z] / det, w.W[z] / det};
        const glm::dvec3 origin = samplePosition(s_, i0 + ia + h, j0 + j);
        const glm::dvec3 point = origin + w.t[z] * dir.d;
        w.amplitude[z] = shadingAmplitude(g_, s_, tri, b, point, dir.d);
        if (constantAmplitude_[tri]) {
          c.amplitude = w.amplitude[z];
          std::fill_n(w.amplitude.begin() + h, n - h, c.amplitude);
          break;
        }
      }
    }
    stage(RunStage::HitWave, w, n, a);
    if (exact_)
      for (int h = 0; h < n; ++h) {
        const std::complex<double> wave = std::polar(w.scale[size_t(h)], kTwoPi * w.fraction[size_t(h)]);
        w.re[size_t(h)] = wave.real();
        w.im[size_t(h)] = wave.imag();
      }
    counts.hit += uint64_t(kept);
    std::copy_n(w.keep.begin(), n, w.add.begin());
  }
  std::fill_n(w.add.begin() + n, wholeVectors(n) - n, 0);
  (hasAvx2() ? kahanLoopAvx2 : kahanLoopDefault)(w.re.data(), w.im.data(), w.add.data(),
                                                 &sc.sumRe[base], &sc.sumIm[base],
                                                 &sc.compRe[base], &sc.compIm[base], n);
}

void FastPass::tile(int i0, int j0, int tw, int th, Scratch& sc,
                    std::vector<std::complex<double>>& field, TileCounts& counts) const {
  for (int i = 0; i < tw; ++i) sc.colX[size_t(i)] = samplePosition(s_, i0 + i, 0).x;
  for (int j = 0; j < th; ++j) sc.rowY[size_t(j)] = samplePosition(s_, 0, j0 + j).y;
  sc.xc = 0.5 * (sc.colX[0] + sc.colX[size_t(tw - 1)]);
  sc.yc = 0.5 * (sc.rowY[0] + sc.rowY[size_t(th - 1)]);
  for (int i = 0; i < tw; ++i) sc.colXc[size_t(i)] = sc.colX[size_t(i)] - sc.xc;
  for (int j = 0; j < th; ++j) sc.rowYc[size_t(j)] = sc.rowY[size_t(j)] - sc.yc;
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
    if (dir.separable) separableTests(dir, tw, th, sc, counts);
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
  const int th = std::clamp(options.tileHeight, 1, kFastCpuMaxTileRows);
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
  auto cancelled = [&] { return options.cancel && options.cancel->load(std::memory_order_relaxed); };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t)
    pool.emplace_back([&] {
      Scratch sc;
      for (int k; !cancelled() && (k = next.fetch_add(1)) < tiles;) doTile(k, sc);
    });
  {
    Scratch sc;
    for (int k; !cancelled() && (k = next.fetch_add(1)) < tiles;) {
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
    out.filterExactTests += c.filtered;
    out.exactCells += c.exactCells;
    out.candidateTests += c.tests;
  }
  return out;
}

}  // namespace holocast::cgh

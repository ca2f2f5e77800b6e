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

// SPEC §3 shading of a hit, written exactly as the reference's castRay (hologram_cpu.cpp) so
// that the amplitude is bit-identical: keep the two in step.
double shadeAmplitude(const SceneGeometry& g, const HologramSettings& s, uint32_t tri,
                      const double b[3], const glm::dvec3& point, const glm::dvec3& d) {
  glm::dvec3 normal(0.0);
  if (g.flags[tri] & kTriangleHasNormals)
    for (int v = 0; v < 3; ++v) normal += b[v] * glm::dvec3(g.normal[3 * tri + v]);
  if (glm::length(normal) == 0.0)
    normal = glm::cross(g.position[3 * tri + 1] - g.position[3 * tri],
                        g.position[3 * tri + 2] - g.position[3 * tri]);
  double len = glm::length(normal);
  normal = len > 0 ? normal / len : -d;
  if (glm::dot(normal, d) > 0) normal = -normal;

  glm::dvec2 uv(0.0);
  if (g.flags[tri] & kTriangleHasTexcoords)
    for (int v = 0; v < 3; ++v) uv += b[v] * glm::dvec2(g.texcoord[3 * tri + v]);
  const double rho = materialLuminance(g, g.material[tri], uv);

  double direct = 0;
  for (const FrameLight& light : g.lights) {
    if (light.type == LightType::Directional) {
      direct += light.intensity * std::max(glm::dot(light.towardLight, normal), 0.0);
    } else {
      glm::dvec3 toLight = light.position - point;
      double distance = glm::length(toLight);
      if (distance == 0 || (light.range > 0 && distance > light.range)) continue;
      direct += light.intensity / (distance * distance) *
                std::max(glm::dot(toLight / distance, normal), 0.0);
    }
  }
  const double intensity = rho * (s.ka * s.ambient + s.kd * direct);
  return std::sqrt(std::max(intensity, 0.0));
}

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

[[gnu::always_inline]] inline void testRowBody(const RowArgs& a, int i0, int i1) {
  const double Ax = a.Ax, Bx = a.Bx, Cx = a.Cx, Az = a.Az, Bz = a.Bz, Cz = a.Cz, tMin = a.tMin;
  const int32_t k = a.k;
  double* __restrict bestT = a.bestT;
  double* __restrict bestU = a.bestU;
  double* __restrict bestV = a.bestV;
  double* __restrict bestW = a.bestW;
  double* __restrict bestDet = a.bestDet;
  int32_t* __restrict bestK = a.bestK;
  const double* __restrict colA = a.colA;
  const double* __restrict colB = a.colB;
  const double* __restrict colC = a.colC;
  for (int i = i0; i < i1; ++i) {
    const double Ay = colA[i], By = colB[i], Cy = colC[i];
    const double U = Cx * By - Cy * Bx;
    const double V = Ax * Cy - Ay * Cx;
    const double W = Bx * Ay - By * Ax;
    const bool negative = (U < 0.0) | (V < 0.0) | (W < 0.0);
    const bool positive = (U > 0.0) | (V > 0.0) | (W > 0.0);
    const double det = U + V + W;
    const double T = U * Az + V * Bz + W * Cz;
    const double t = T / det;  // inf or NaN where det == 0: rejected below, never trapped
    const bool take = !(negative & positive) & (det != 0.0) & (t > tMin) & (t < bestT[i]);
    bestT[i] = take ? t : bestT[i];
    bestU[i] = take ? U : bestU[i];
    bestV[i] = take ? V : bestV[i];
    bestW[i] = take ? W : bestW[i];
    bestDet[i] = take ? det : bestDet[i];
    bestK[i] = take ? k : bestK[i];
  }
}

[[gnu::target("avx2")]] void testRowAvx2(const RowArgs& a, int i0, int i1) { testRowBody(a, i0, i1); }
void testRowDefault(const RowArgs& a, int i0, int i1) { testRowBody(a, i0, i1); }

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
// tile), branch-free so that it vectorizes (AVX2 clone where available). Every expression up to
// `fraction` and `scale` is the reference's castRay, operation for operation, so they are its
// bits; then exp(2πi·fraction) by cisFraction's polynomial.
struct WaveBatch {
  static constexpr int kMax = kFastCpuMaxTile * kFastCpuMaxTile;
  std::array<int32_t, kMax> sample;
  std::array<double, kMax> t, U, V, W, det, amplitude;
  std::array<double, kMax> r0x, r0y, r0z, r1x, r1y, r1z, r2x, r2y, r2z;  // rest pose, double
  std::array<uint32_t, kMax> hashPrefix;  // phaseHash's first two rounds (seed, phase id)
  std::array<double, kMax> fraction, scale, re, im;
};

struct WaveArgs {
  double lambda, cell, weight;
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
  const int quadrant = static_cast<int>(q) & 3;
  // 0: (c, s)  1: (−s, c)  2: (−c, −s)  3: (s, −c)
  const bool odd = (quadrant & 1) != 0;
  const double a = odd ? sn : cs, b = odd ? cs : sn;
  re = ((quadrant + 1) & 2) ? -a : a;
  im = (quadrant & 2) ? -b : b;
}

template <bool kLattice>
[[gnu::always_inline]] inline void waveBody(WaveBatch& w, int n, const WaveArgs& a) {
  const double lambda = a.lambda, cell = a.cell, weight = a.weight;
  for (int h = 0; h < n; ++h) {
    const double t = w.t[h];
    double phi = 0;
    if constexpr (kLattice) {
      const double det = w.det[h];
      const double b0 = w.U[h] / det, b1 = w.V[h] / det, b2 = w.W[h] / det;
      const double x = ((0.0 + b0 * w.r0x[h]) + b1 * w.r1x[h]) + b2 * w.r2x[h];
      const double y = ((0.0 + b0 * w.r0y[h]) + b1 * w.r1y[h]) + b2 * w.r2y[h];
      const double z = ((0.0 + b0 * w.r0z[h]) + b1 * w.r1z[h]) + b2 * w.r2z[h];
      uint32_t k = lowbias32(w.hashPrefix[h] ^ cellIndexOf(x / cell));
      k = lowbias32(k ^ cellIndexOf(y / cell));
      k = lowbias32(k ^ cellIndexOf(z / cell));
      phi = static_cast<double>(static_cast<int32_t>(k >> 8)) * (1.0 / 16777216.0);
    }
    const double cycles = t / lambda + phi;
    const double fraction = cycles - std::floor(cycles);
    const double scale = weight * w.amplitude[h] / t;
    w.fraction[h] = fraction;
    w.scale[h] = scale;
    double re, im;
    cisBody(fraction, re, im);
    w.re[h] = scale * re;
    w.im[h] = scale * im;
  }
}

[[gnu::target("avx2")]] void waveAvx2(WaveBatch& w, int n, const WaveArgs& a, bool lattice) {
  if (lattice) waveBody<true>(w, n, a);
  else waveBody<false>(w, n, a);
}
void waveDefault(WaveBatch& w, int n, const WaveArgs& a, bool lattice) {
  if (lattice) waveBody<true>(w, n, a);
  else waveBody<false>(w, n, a);
}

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
  Scratch() {
    const size_t n = size_t(kMax) * kMax;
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
  }

  void tile(int i0, int j0, int tw, int th, Scratch& sc, std::vector<std::complex<double>>& field,
            TileCounts& counts) const;

 private:
  void gather(const Direction& dir, int tw, int th, Scratch& sc) const;
  void separableTests(const Direction& dir, Scratch& sc, TileCounts& c) const;
  void exactTests(const Direction& dir, int i0, int j0, Scratch& sc, TileCounts& c) const;
  void resolve(const Direction& dir, int i0, int j0, int tw, int th, Scratch& sc,
               TileCounts& c) const;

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

// The wave of each sample's nearest hit (SPEC §3–§5, source model `hit`), Kahan-summed:
// collect the hits (scalar), their waves (WaveBatch, vectorized), then the sums (scalar, one
// hit per sample per direction, so each sample's order is the reference's).
void FastPass::resolve(const Direction& dir, int i0, int j0, int tw, int th, Scratch& sc,
                       TileCounts& counts) const {
  const double lambda = s_.wavelength;
  const bool lattice = s_.phaseField == PhaseField::Lattice;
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
      Candidate& c = sc.candidates[size_t(k)];
      const uint32_t tri = c.tri;
      const double det = sc.bestDet[idx];
      double amplitude;
      if (constantAmplitude_[tri] && c.amplitude >= 0) {
        amplitude = c.amplitude;
      } else {
        const double b[3] = {sc.bestU[idx] / det, sc.bestV[idx] / det, sc.bestW[idx] / det};
        const glm::dvec3 origin = samplePosition(s_, i0 + i, j0 + j);
        const glm::dvec3 point = origin + t * dir.d;
        amplitude = shadeAmplitude(g_, s_, tri, b, point, dir.d);
        if (constantAmplitude_[tri]) c.amplitude = amplitude;
      }
      w.sample[n] = int32_t(idx);
      w.t[n] = t;
      w.U[n] = sc.bestU[idx];
      w.V[n] = sc.bestV[idx];
      w.W[n] = sc.bestW[idx];
      w.det[n] = det;
      w.amplitude[n] = amplitude;
      if (lattice) {
        const double* r = &rest_[9 * size_t(tri)];
        w.r0x[n] = r[0], w.r0y[n] = r[1], w.r0z[n] = r[2];
        w.r1x[n] = r[3], w.r1y[n] = r[4], w.r1z[n] = r[5];
        w.r2x[n] = r[6], w.r2y[n] = r[7], w.r2z[n] = r[8];
        w.hashPrefix[n] = hashPrefix_[tri];
      }
      ++n;
    }
  counts.hit += uint64_t(n);
  if (n == 0) return;
  const WaveArgs args{lambda, fan_.phaseCell, fan_.weight};
  if (hasAvx2()) waveAvx2(w, n, args, lattice);
  else waveDefault(w, n, args, lattice);
  for (int h = 0; h < n; ++h) {
    const size_t idx = size_t(w.sample[h]);
    double wr = w.re[h], wi = w.im[h];
    if (o_.referenceCis) {
      const std::complex<double> wave = std::polar(w.scale[h], kTwoPi * w.fraction[h]);
      wr = wave.real();
      wi = wave.imag();
    }
    // Kahan summation, as hologramSampleCpu.
    const double yr = wr - sc.compRe[idx], yi = wi - sc.compIm[idx];
    const double nr = sc.sumRe[idx] + yr, ni = sc.sumIm[idx] + yi;
    sc.compRe[idx] = (nr - sc.sumRe[idx]) - yr;
    sc.compIm[idx] = (ni - sc.sumIm[idx]) - yi;
    sc.sumRe[idx] = nr;
    sc.sumIm[idx] = ni;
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
  double re, im;
  cisBody(f, re, im);
  return {re, im};
}

FastCpuHologram computeHologramFastCpu(const SceneGeometry& g, const Bvh& bvh,
                                       const HologramSettings& s, const Fan& fan,
                                       const std::function<void(double)>& progress,
                                       const FastCpuOptions& options) {
  if (s.source != SourceModel::Hit)
    throwUsage("--source cell: not implemented by --backend fast-cpu yet (use --backend cpu or vulkan)");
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

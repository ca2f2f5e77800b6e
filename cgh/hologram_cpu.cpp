#include "holocast/cgh/hologram_cpu.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>
#include <thread>

#include "holocast/cgh/phase_field.h"

namespace holocast::cgh {

namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

double luminance(const glm::dvec3& rgb) { return 0.2126 * rgb.r + 0.7152 * rgb.g + 0.0722 * rgb.b; }

int wrapIndex(long long i, int size, TextureWrap wrap) {
  switch (wrap) {
    case TextureWrap::ClampToEdge:
      return int(std::clamp<long long>(i, 0, size - 1));
    case TextureWrap::MirroredRepeat: {
      long long period = 2LL * size;
      long long k = ((i % period) + period) % period;
      return int(k < size ? k : period - 1 - k);
    }
    case TextureWrap::Repeat:
    default:
      return int(((i % size) + size) % size);
  }
}

glm::dvec3 texel(const Texture& t, int x, int y) {
  const float* p = &t.linearRgb[(size_t(y) * t.width + x) * 3];
  return {p[0], p[1], p[2]};
}

// Texel coordinate of a texcoord, clamped to a range where long long cannot overflow.
double texelCoordinate(double uv, int size) {
  return std::clamp(uv * size - 0.5, -1e15, 1e15);
}

}  // namespace

double materialLuminance(const SceneGeometry& g, uint32_t material, const glm::dvec2& uv) {
  const Material& m = g.materials[material];
  glm::dvec3 factor(m.baseColorFactor);
  if (m.baseColorTexture < 0 || m.baseColorTexture >= int(g.textures.size()))
    return luminance(factor);
  const Texture& t = g.textures[m.baseColorTexture];
  if (t.width <= 0 || t.height <= 0) return luminance(factor);
  glm::dvec3 colour;
  if (t.nearest) {
    long long x = (long long)std::floor(std::clamp(uv.x * t.width, -1e15, 1e15));
    long long y = (long long)std::floor(std::clamp(uv.y * t.height, -1e15, 1e15));
    colour = texel(t, wrapIndex(x, t.width, t.wrapS), wrapIndex(y, t.height, t.wrapT));
  } else {
    double fx = texelCoordinate(uv.x, t.width), fy = texelCoordinate(uv.y, t.height);
    double x0 = std::floor(fx), y0 = std::floor(fy);
    double ax = fx - x0, ay = fy - y0;
    int xa = wrapIndex((long long)x0, t.width, t.wrapS);
    int xb = wrapIndex((long long)x0 + 1, t.width, t.wrapS);
    int ya = wrapIndex((long long)y0, t.height, t.wrapT);
    int yb = wrapIndex((long long)y0 + 1, t.height, t.wrapT);
    colour = (1 - ay) * ((1 - ax) * texel(t, xa, ya) + ax * texel(t, xb, ya)) +
             ay * ((1 - ax) * texel(t, xa, yb) + ax * texel(t, xb, yb));
  }
  return luminance(factor * colour);
}

double materialEmission(const SceneGeometry& g, uint32_t material) {
  const Material& m = g.materials[material];
  return m.emissiveStrength * luminance(m.emissiveFactor);
}

bool cellCentreWeights(const SceneGeometry& g, uint32_t tri, uint32_t cx, uint32_t cy, uint32_t cz,
                       double cell, double weights[3]) {
  const glm::dvec3 centre((double(int32_t(cx)) + 0.5) * cell, (double(int32_t(cy)) + 0.5) * cell,
                          (double(int32_t(cz)) + 0.5) * cell);
  const glm::dvec3 r0(g.restPosition[3 * tri]), r1(g.restPosition[3 * tri + 1]),
      r2(g.restPosition[3 * tri + 2]);
  const glm::dvec3 e1 = r1 - r0, e2 = r2 - r0, w = centre - r0;
  const double d11 = glm::dot(e1, e1), d12 = glm::dot(e1, e2), d22 = glm::dot(e2, e2);
  const double den = d11 * d22 - d12 * d12;
  if (!(den > 1e-12 * d11 * d22)) return false;
  const double w1 = glm::dot(w, e1), w2 = glm::dot(w, e2);
  const double beta1 = (d22 * w1 - d12 * w2) / den, beta2 = (d11 * w2 - d12 * w1) / den;
  weights[0] = 1.0 - beta1 - beta2;
  weights[1] = beta1;
  weights[2] = beta2;
  return true;
}

SourcePoint sourcePoint(const SceneGeometry& g, const HologramSettings& s, const Fan& fan,
                        uint32_t tri, const double b[3], const glm::dvec3& origin,
                        const glm::dvec3& d, double t) {
  SourcePoint src;
  const bool lattice = s.phaseField == PhaseField::Lattice;
  glm::dvec3 rest(0.0);
  if (lattice || s.source == SourceModel::Cell)
    for (int v = 0; v < 3; ++v) rest += b[v] * glm::dvec3(g.restPosition[3 * tri + v]);
  const double cell = fan.phaseCell;
  const uint32_t cx = phaseCellIndex(rest.x, cell), cy = phaseCellIndex(rest.y, cell),
                 cz = phaseCellIndex(rest.z, cell);
  if (lattice) src.phiCycles = double(phaseHash(s.seed, g.phaseId[tri], cx, cy, cz) >> 8) * (1.0 / 16777216.0);
  for (int v = 0; v < 3; ++v) src.weights[v] = b[v];
  if (s.source == SourceModel::Hit) {
    src.point = origin + t * d;
    src.distance = t;
    src.view = d;
    return src;
  }
  // A rest triangle of (almost) no area has no plane: its hit point is the source.
  cellCentreWeights(g, tri, cx, cy, cz, cell, src.weights);
  src.point = src.weights[0] * g.position[3 * tri] + src.weights[1] * g.position[3 * tri + 1] +
              src.weights[2] * g.position[3 * tri + 2];
  const glm::dvec3 toPoint = src.point - origin;
  src.distance = glm::length(toPoint);
  src.view = src.distance > 0 ? toPoint / src.distance : d;
  return src;
}

// Shading amplitude A = sqrt(I) of spec §3 at surface point `point` of triangle tri, with the
// vertex attributes interpolated by weights w (which may lie outside [0, 1] for spec §5b's cell
// centre), seen along the unit direction `view` (from the sample toward the point).
double shadingAmplitude(const SceneGeometry& g, const HologramSettings& s, uint32_t tri,
                        const double w[3], const glm::dvec3& point, const glm::dvec3& view) {
  // Shading normal (spec §3): interpolated vertex normal, else geometric; facing the origin.
  glm::dvec3 normal(0.0);
  if (g.flags[tri] & kTriangleHasNormals)
    for (int v = 0; v < 3; ++v) normal += w[v] * glm::dvec3(g.normal[3 * tri + v]);
  if (glm::length(normal) == 0.0)
    normal = glm::cross(g.position[3 * tri + 1] - g.position[3 * tri],
                        g.position[3 * tri + 2] - g.position[3 * tri]);
  double len = glm::length(normal);
  normal = len > 0 ? normal / len : -view;
  if (glm::dot(normal, view) > 0) normal = -normal;

  glm::dvec2 uv(0.0);
  if (g.flags[tri] & kTriangleHasTexcoords)
    for (int v = 0; v < 3; ++v) uv += w[v] * glm::dvec2(g.texcoord[3 * tri + v]);
  const double rho = materialLuminance(g, g.material[tri], uv);

  double direct = 0;
  for (const FrameLight& light : g.lights) {
    if (light.type == LightType::Directional) {
      direct += light.intensity * std::max(glm::dot(light.towardLight, normal), 0.0);
    } else {
      glm::dvec3 toLight = light.position - point;
      double distance = glm::length(toLight);
      if (distance == 0 || (light.range > 0 && distance > light.range)) continue;
      const glm::dvec3 unit = toLight / distance;
      double received = light.intensity / (distance * distance);
      if (light.type == LightType::Spot) {
        // The cone factor of spec §3, cd the cosine from the spot's axis to the point.
        const double cd = -glm::dot(light.direction, unit);
        const double cone = std::clamp(cd * light.coneScale + light.coneOffset, 0.0, 1.0);
        received *= cone * cone;
      }
      direct += received * std::max(glm::dot(unit, normal), 0.0);
    }
  }
  // Emission (spec §3) adds to the lit intensity; it depends on neither the lights nor ka, kd.
  const double intensity =
      rho * (s.ka * s.ambient + s.kd * direct) + materialEmission(g, g.material[tri]);
  return std::sqrt(std::max(intensity, 0.0));
}

namespace {

enum class RayOutcome { Miss, Near, Hit };

// One ray of the fan (spec §3–§5b): the nearest hit and its wave. A nearest hit (or, with
// --source cell, a cell point) within one wavelength of the sample contributes nothing (Near;
// docs/precision.md).
RayOutcome castRay(const SceneGeometry& g, const Bvh& bvh, const HologramSettings& s, const Fan& fan,
             const glm::dvec3& origin, const glm::dvec3& d, std::complex<double>& wave,
             RayRecord& record) {
  const double infinity = std::numeric_limits<double>::infinity();
  BvhHit h = traverseBvh(bvh, g.position, origin, d, s.tMin, infinity);
  if (h.triangle == UINT32_MAX) return RayOutcome::Miss;
  const uint32_t tri = h.triangle;
  const double t = h.hit.t;
  if (t < s.wavelength) return RayOutcome::Near;
  const double b[3] = {h.hit.b0, h.hit.b1, h.hit.b2};
  const SourcePoint src = sourcePoint(g, s, fan, tri, b, origin, d, t);
  if (src.distance < s.wavelength) return RayOutcome::Near;
  const double amplitude = shadingAmplitude(g, s, tri, src.weights, src.point, src.view);
  // The phase k·r + φ, formed in cycles and reduced before the multiplication by 2π: r/λ keeps
  // 16 digits where k·r in radians would already have lost one (docs/precision.md).
  const double cycles = src.distance / s.wavelength + src.phiCycles;
  wave = std::polar(fan.weight * amplitude / src.distance, kTwoPi * (cycles - std::floor(cycles)));
  record.triangle = tri;
  record.t = t;
  record.cycles = cycles;
  return RayOutcome::Hit;
}

// Walks the strided fan of sample (i, j) in the order of spec §6 (n outer, m inner).
template <class F>
void forEachRay(const HologramSettings& s, const Fan& fan, F&& f) {
  for (int n = s.offsetB; n < fan.n; n += s.stride)
    for (int m = s.offsetA; m < fan.n; m += s.stride) {
      const double sx = fan.sines[m], sy = fan.sines[n];
      const double q = 1.0 - sx * sx - sy * sy;
      // Evanescent rays (spec §2) are not cast.
      f(q > 0 ? std::optional<glm::dvec3>(glm::dvec3(sx, sy, -std::sqrt(q))) : std::nullopt);
    }
}

}  // namespace

std::complex<double> hologramSampleCpu(const SceneGeometry& g, const Bvh& bvh,
                                       const HologramSettings& s, const Fan& fan, int i, int j,
                                       uint64_t* raysCast, uint64_t* raysHit,
                                       uint64_t* raysNear) {
  const glm::dvec3 origin = samplePosition(s, i, j);
  // Kahan summation: the rounding error stays at one ulp of the sum for any fan size.
  std::complex<double> sum = 0, compensation = 0;
  uint64_t cast = 0, hits = 0, near = 0;
  forEachRay(s, fan, [&](const std::optional<glm::dvec3>& d) {
    if (!d) return;
    ++cast;
    std::complex<double> wave;
    RayRecord record{};
    RayOutcome outcome = castRay(g, bvh, s, fan, origin, *d, wave, record);
    near += outcome == RayOutcome::Near;
    if (outcome != RayOutcome::Hit) return;
    ++hits;
    const std::complex<double> y = wave - compensation;
    const std::complex<double> next = sum + y;
    compensation = (next - sum) - y;
    sum = next;
  });
  if (raysCast) *raysCast = cast;
  if (raysHit) *raysHit = hits;
  if (raysNear) *raysNear = near;
  return sum;
}

std::vector<RayRecord> traceSampleCpu(const SceneGeometry& g, const Bvh& bvh,
                                           const HologramSettings& s, const Fan& fan, int i,
                                           int j) {
  const glm::dvec3 origin = samplePosition(s, i, j);
  std::vector<RayRecord> records;
  forEachRay(s, fan, [&](const std::optional<glm::dvec3>& d) {
    RayRecord record{UINT32_MAX, 0u, 0.0, 0.0};
    if (d) {
      record.wasCast = 1;
      std::complex<double> wave;
      castRay(g, bvh, s, fan, origin, *d, wave, record);
    }
    records.push_back(record);
  });
  return records;
}

CpuHologram computeHologramCpu(const SceneGeometry& g, const Bvh& bvh, const HologramSettings& s,
                               const Fan& fan, const std::function<void(double)>& progress,
                               const std::atomic<bool>* cancel) {
  CpuHologram out;
  out.width = s.width;
  out.height = s.height;
  out.field.assign(size_t(s.width) * s.height, {0.0, 0.0});
  std::vector<uint64_t> rowCast(s.height, 0), rowHit(s.height, 0), rowNear(s.height, 0);
  std::atomic<int> nextRow{0}, rowsDone{0};
  auto doRow = [&](int j) {
    for (int i = 0; i < s.width; ++i) {
      uint64_t c = 0, h = 0, n = 0;
      out.field[size_t(j) * s.width + i] = hologramSampleCpu(g, bvh, s, fan, i, j, &c, &h, &n);
      rowCast[j] += c;
      rowHit[j] += h;
      rowNear[j] += n;
    }
    rowsDone.fetch_add(1);
  };
  auto cancelled = [cancel] { return cancel && cancel->load(std::memory_order_relaxed); };
  auto worker = [&] {
    for (int j; !cancelled() && (j = nextRow.fetch_add(1)) < s.height;) doRow(j);
  };
  unsigned threads = std::max(1u, std::min<unsigned>(std::thread::hardware_concurrency(), 64));
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  // The calling thread works too, and reports progress between its rows.
  for (int j; !cancelled() && (j = nextRow.fetch_add(1)) < s.height;) {
    doRow(j);
    if (progress) progress(double(rowsDone.load()) / s.height);
  }
  for (auto& t : pool) t.join();
  if (progress) progress(1.0);
  for (int j = 0; j < s.height; ++j) {
    out.raysCast += rowCast[j];
    out.raysHit += rowHit[j];
    out.raysNear += rowNear[j];
  }
  return out;
}

}  // namespace holocast::cgh

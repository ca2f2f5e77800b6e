#include "holocast/cgh/numerics_float32.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

#include "holocast/cgh/hologram_cpu.h"
#include "holocast/cgh/phase_field.h"

namespace holocast::cgh {

namespace {

constexpr float kTwoPiF = 6.28318530717958647692f;
constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr uint32_t kGroupSize = 16;
constexpr uint32_t kNoTriangle = 0xFFFFFFFFu;

enum class Outcome { Miss, Near, Hit };

// The float ray of fan index (m, n) from sample (i, j): what a float kernel derives itself.
struct FloatRay {
  glm::vec3 origin, direction;
  bool cast = false;
};

FloatRay floatRay(const HologramSettings& s, const Fan& fan, int i, int j, int m, int n) {
  FloatRay r;
  const float pitch = float(s.pitch);
  r.origin = {(float(i) - 0.5f * float(s.width - 1)) * pitch,
              (0.5f * float(s.height - 1) - float(j)) * pitch, 0.0f};
  const float centre = 0.5f * float(fan.n - 1);
  const float step = float(s.thetaStep);
  const float sx = std::sin((float(m) - centre) * step);
  const float sy = std::sin((float(n) - centre) * step);
  const float q = 1.0f - sx * sx - sy * sy;
  if (!(q > 0.0f)) return r;  // evanescent (spec §2)
  r.direction = {sx, sy, -std::sqrt(q)};
  r.cast = true;
  return r;
}

// Float slab test of a padded box; the pad (makeFloat32Scene) is far wider than its rounding.
bool hitBox(const Float32Scene::Group& box, const glm::vec3& o, const glm::vec3& inv, float tMax) {
  const glm::vec3 t0 = (box.min - o) * inv, t1 = (box.max - o) * inv;
  const glm::vec3 lo = glm::min(t0, t1), hi = glm::max(t0, t1);
  const float enter = std::max(std::max(lo.x, lo.y), lo.z);
  const float leave = std::min(std::min(hi.x, hi.y), hi.z);
  return enter <= leave * 1.00001f + 1e-30f && leave >= 0.0f && enter <= tMax;
}

// Möller–Trumbore in float, two-sided; NaN-safe (every comparison fails closed).
bool intersect(const Float32Scene::Triangle& tri, const glm::vec3& o, const glm::vec3& d,
               float tMin, float& t, float& u, float& v) {
  const glm::vec3 p = glm::cross(d, tri.e2);
  const float det = glm::dot(tri.e1, p);
  if (det == 0.0f) return false;
  const float inv = 1.0f / det;
  const glm::vec3 s = o - tri.v0;
  u = glm::dot(s, p) * inv;
  if (!(u >= 0.0f && u <= 1.0f)) return false;
  const glm::vec3 q = glm::cross(s, tri.e1);
  v = glm::dot(d, q) * inv;
  if (!(v >= 0.0f && u + v <= 1.0f)) return false;
  t = glm::dot(tri.e2, q) * inv;
  return t > tMin && std::isfinite(t);
}

struct FloatHit {
  uint32_t triangle = kNoTriangle;
  float t = 0, u = 0, v = 0;
};

FloatHit nearestHit(const Float32Scene& scene, const glm::vec3& o, const glm::vec3& d, float tMin) {
  auto safeInverse = [](float c) { return 1.0f / (std::fabs(c) < 1e-30f ? 1e-30f : c); };
  const glm::vec3 inv(safeInverse(d.x), safeInverse(d.y), safeInverse(d.z));
  FloatHit best;
  float tBest = INFINITY;
  for (const auto& super : scene.superGroups) {
    if (!hitBox(super, o, inv, tBest)) continue;
    for (uint32_t gi = super.first; gi < super.first + super.count; ++gi) {
      const auto& group = scene.groups[gi];
      if (!hitBox(group, o, inv, tBest)) continue;
      for (uint32_t k = group.first; k < group.first + group.count; ++k) {
        float t, u, v;
        if (!intersect(scene.triangles[k], o, d, tMin, t, u, v)) continue;
        // Groups are visited in triangle order, so '<' keeps the lower index on ties.
        if (t < tBest) {
          tBest = t;
          best = {k, t, u, v};
        }
      }
    }
  }
  return best;
}

// One ray in float (spec §3–§5 as a naive kernel writes them). `phase` is the float k·t + φ.
Outcome castRay(const SceneGeometry& g, const Float32Scene& scene, const HologramSettings& s,
                const Fan& fan, const FloatRay& ray, std::complex<float>& wave, FloatHit& hit,
                float& phase) {
  hit = nearestHit(scene, ray.origin, ray.direction, float(s.tMin));
  if (hit.triangle == kNoTriangle) return Outcome::Miss;
  const uint32_t tri = hit.triangle;
  const float t = hit.t;
  if (t < float(s.wavelength)) return Outcome::Near;
  const float b[3] = {1.0f - hit.u - hit.v, hit.u, hit.v};
  const glm::vec3& d = ray.direction;

  glm::vec3 normal(0.0f);
  if (g.flags[tri] & kTriangleHasNormals)
    for (int k = 0; k < 3; ++k) normal += b[k] * g.normal[3 * tri + k];
  if (glm::dot(normal, normal) == 0.0f)
    normal = glm::cross(scene.triangles[tri].e1, scene.triangles[tri].e2);
  const float len = glm::length(normal);
  normal = len > 0.0f ? normal / len : -d;
  if (glm::dot(normal, d) > 0.0f) normal = -normal;

  glm::vec2 uv(0.0f);
  if (g.flags[tri] & kTriangleHasTexcoords)
    for (int k = 0; k < 3; ++k) uv += b[k] * g.texcoord[3 * tri + k];
  const float rho = float(materialLuminance(g, g.material[tri], glm::dvec2(uv)));
  const glm::vec3 point = ray.origin + t * d;
  float direct = 0.0f;
  for (const FrameLight& light : g.lights) {
    if (light.type == LightType::Directional) {
      direct +=
          float(light.intensity) * std::max(glm::dot(glm::vec3(light.towardLight), normal), 0.0f);
    } else {
      const glm::vec3 toLight = glm::vec3(light.position) - point;
      const float distance = glm::length(toLight);
      if (distance == 0.0f || (light.range > 0 && distance > float(light.range))) continue;
      const glm::vec3 unit = toLight / distance;
      float received = float(light.intensity) / (distance * distance);
      if (light.type == LightType::Spot) {
        const float cd = -glm::dot(glm::vec3(light.direction), unit);
        const float cone =
            std::clamp(cd * float(light.coneScale) + float(light.coneOffset), 0.0f, 1.0f);
        received *= cone * cone;
      }
      direct += received * std::max(glm::dot(unit, normal), 0.0f);
    }
  }
  const float intensity = rho * (float(s.ka) * float(s.ambient) + float(s.kd) * direct) +
                          float(materialEmission(g, g.material[tri]));
  const float amplitude = std::sqrt(std::max(intensity, 0.0f));

  float phi = 0.0f;
  if (s.phaseField == PhaseField::Lattice) {
    glm::vec3 rest(0.0f);
    for (int k = 0; k < 3; ++k) rest += b[k] * g.restPosition[3 * tri + k];
    const float cell = float(fan.phaseCell);
    auto index = [cell](float x) {
      const float c = std::floor(x / cell);
      if (!(c > -2147483648.0f)) return uint32_t(INT32_MIN);
      if (c >= 2147483648.0f) return uint32_t(INT32_MAX);
      return uint32_t(int32_t(c));
    };
    const uint32_t h =
        phaseHash(s.seed, g.phaseId[tri], index(rest.x), index(rest.y), index(rest.z));
    phi = float(h >> 8) * (kTwoPiF / 16777216.0f);
  }
  const float k = float(kTwoPi / s.wavelength);
  phase = k * t + phi;
  const float scale = float(fan.weight) * amplitude / t;
  wave = {scale * std::cos(phase), scale * std::sin(phase)};
  return Outcome::Hit;
}

Float32Scene::Group emptyBox() { return {glm::vec3(INFINITY), glm::vec3(-INFINITY), 0, 0}; }

void growBox(Float32Scene::Group& box, const glm::dvec3& lo, const glm::dvec3& hi) {
  box.min = glm::min(box.min, glm::vec3(lo));
  box.max = glm::max(box.max, glm::vec3(hi));
}

// Pads a double box (relative to its extent and its distance from the origin) and rounds it
// outward to float.
void padBox(Float32Scene::Group& box, glm::dvec3 lo, glm::dvec3 hi) {
  const glm::dvec3 extent = hi - lo;
  const double reach = std::max({std::fabs(lo.x), std::fabs(lo.y), std::fabs(lo.z), std::fabs(hi.x),
                                 std::fabs(hi.y), std::fabs(hi.z)});
  const double pad = 1e-4 * std::max({extent.x, extent.y, extent.z}) + 1e-5 * reach + 1e-12;
  lo -= pad;
  hi += pad;
  for (int a = 0; a < 3; ++a) {
    box.min[a] = std::nextafter(float(lo[a]), -INFINITY);
    box.max[a] = std::nextafter(float(hi[a]), INFINITY);
  }
}

}  // namespace

Float32Scene makeFloat32Scene(const SceneGeometry& g) {
  Float32Scene scene;
  const uint32_t count = uint32_t(g.triangleCount());
  scene.triangles.resize(count);
  for (uint32_t t = 0; t < count; ++t) {
    const glm::vec3 v0(g.position[3 * t]), v1(g.position[3 * t + 1]), v2(g.position[3 * t + 2]);
    scene.triangles[t] = {v0, v1 - v0, v2 - v0};
  }
  std::vector<glm::dvec3> groupLo, groupHi;
  for (uint32_t first = 0; first < count; first += kGroupSize) {
    Float32Scene::Group group{};
    group.first = first;
    group.count = std::min(kGroupSize, count - first);
    glm::dvec3 lo(INFINITY), hi(-INFINITY);
    for (uint32_t v = 3 * first; v < 3 * (first + group.count); ++v) {
      lo = glm::min(lo, g.position[v]);
      hi = glm::max(hi, g.position[v]);
    }
    padBox(group, lo, hi);
    scene.groups.push_back(group);
    groupLo.push_back(lo);
    groupHi.push_back(hi);
  }
  const uint32_t groups = uint32_t(scene.groups.size());
  for (uint32_t first = 0; first < groups; first += kGroupSize) {
    Float32Scene::Group super = emptyBox();
    super.first = first;
    super.count = std::min(kGroupSize, groups - first);
    for (uint32_t k = first; k < first + super.count; ++k) {
      Float32Scene::Group padded{};
      padBox(padded, groupLo[k], groupHi[k]);
      growBox(super, padded.min, padded.max);
    }
    scene.superGroups.push_back(super);
  }
  return scene;
}

Float32Hologram computeHologramFloat32(const SceneGeometry& g, const Float32Scene& scene,
                                       const HologramSettings& s, const Fan& fan) {
  Float32Hologram out;
  out.width = s.width;
  out.height = s.height;
  out.field.assign(size_t(s.width) * s.height, {0.0f, 0.0f});
  std::vector<uint64_t> rowCast(s.height, 0), rowHit(s.height, 0), rowNear(s.height, 0);
  std::atomic<int> nextRow{0};
  auto worker = [&] {
    for (int j; (j = nextRow.fetch_add(1)) < s.height;) {
      for (int i = 0; i < s.width; ++i) {
        std::complex<float> sum = 0.0f;
        for (int n = s.offsetB; n < fan.n; n += s.stride)
          for (int m = s.offsetA; m < fan.n; m += s.stride) {
            const FloatRay ray = floatRay(s, fan, i, j, m, n);
            if (!ray.cast) continue;
            ++rowCast[j];
            std::complex<float> wave;
            FloatHit hit;
            float phase = 0;
            const Outcome outcome = castRay(g, scene, s, fan, ray, wave, hit, phase);
            rowNear[j] += outcome == Outcome::Near;
            if (outcome != Outcome::Hit) continue;
            ++rowHit[j];
            sum += wave;
          }
        out.field[size_t(j) * s.width + i] = sum;
      }
    }
  };
  const unsigned threads = std::max(1u, std::min(std::thread::hardware_concurrency(), 64u));
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  for (int j = 0; j < s.height; ++j) {
    out.raysCast += rowCast[j];
    out.raysHit += rowHit[j];
    out.raysNear += rowNear[j];
  }
  return out;
}

std::vector<RayRecord> traceSampleFloat32(const SceneGeometry& g, const Float32Scene& scene,
                                               const HologramSettings& s, const Fan& fan, int i,
                                               int j) {
  std::vector<RayRecord> records;
  for (int n = s.offsetB; n < fan.n; n += s.stride)
    for (int m = s.offsetA; m < fan.n; m += s.stride) {
      RayRecord record{kNoTriangle, 0u, 0.0, 0.0};
      const FloatRay ray = floatRay(s, fan, i, j, m, n);
      if (ray.cast) {
        record.wasCast = 1;
        std::complex<float> wave;
        FloatHit hit;
        float phase = 0;
        if (castRay(g, scene, s, fan, ray, wave, hit, phase) == Outcome::Hit) {
          record.triangle = hit.triangle;
          record.t = double(hit.t);
          record.cycles = double(phase) / kTwoPi;
        }
      }
      records.push_back(record);
    }
  return records;
}

}  // namespace holocast::cgh

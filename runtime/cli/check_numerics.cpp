#include "runtime/cli/check_numerics.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <tuple>

#include "gpu/hologram_pass.h"
#include "runtime/bvh.h"
#include "runtime/cli/render_job.h"
#include "runtime/error.h"
#include "runtime/geometry_filter.h"
#include "runtime/hologram_cpu.h"
#include "runtime/numerics_float32.h"
#include "runtime/phase_field.h"
#include "runtime/progress.h"

namespace holocast::cli {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kDeg = kPi / 180.0;
constexpr uint32_t kMiss = 0xFFFFFFFFu;

// ---- Scenes --------------------------------------------------------------------------------
// A mesh in its own object space (double here; rounded to float as a file would store it).
struct LocalMesh {
  std::vector<glm::dvec3> positions;
  std::vector<glm::dvec3> normals;  // empty: flat (geometric normals)
  std::vector<uint32_t> indices;
  void triangle(uint32_t a, uint32_t b, uint32_t c) { indices.insert(indices.end(), {a, b, c}); }
  uint32_t vertex(const glm::dvec3& p) {
    positions.push_back(p);
    return uint32_t(positions.size() - 1);
  }
};

// Builds a SceneGeometry in the hologram frame the way buildSceneGeometry does for a file: each
// mesh instance is an object (its own phaseId) whose float object-space vertices are placed at
// `origin`; the rest pose is the object space (SPEC §5). One white material, SPEC §3's default
// light; triangles entirely at z ≥ 0 removed, as the render job does.
class GeometryBuilder {
 public:
  void add(const LocalMesh& mesh, const glm::dvec3& origin) {
    const uint32_t object = objects_++;
    const bool normals = !mesh.normals.empty();
    for (size_t k = 0; k + 2 < mesh.indices.size(); k += 3) {
      for (int v = 0; v < 3; ++v) {
        const uint32_t index = mesh.indices[k + v];
        const glm::vec3 local(mesh.positions[index]);
        g_.position.push_back(origin + glm::dvec3(local));
        g_.restPosition.push_back(local);
        g_.normal.push_back(normals ? glm::vec3(glm::normalize(mesh.normals[index]))
                                    : glm::vec3(0.0f));
        g_.texcoord.push_back(glm::vec2(0.0f));
      }
      g_.material.push_back(0);
      g_.phaseId.push_back(object);
      g_.flags.push_back(normals ? runtime::kTriangleHasNormals : 0u);
    }
  }
  runtime::SceneGeometry finish() {
    runtime::Material white;
    white.name = "white";
    g_.materials = {white};
    g_.lights = {runtime::FrameLight{}};  // directional, toward (0, 0, 1), intensity 1
    g_.bounds = runtime::Aabb{};
    for (const auto& p : g_.position) g_.bounds.grow(p);
    runtime::removeTrianglesBehindPlane(g_);
    return std::move(g_);
  }

 private:
  runtime::SceneGeometry g_;
  uint32_t objects_ = 0;
};

glm::dmat3 rotationXY(double aboutX, double aboutY) {
  const double cx = std::cos(aboutX), sx = std::sin(aboutX);
  const double cy = std::cos(aboutY), sy = std::sin(aboutY);
  const glm::dmat3 rx(1, 0, 0, 0, cx, sx, 0, -sx, cx);  // column-major
  const glm::dmat3 ry(cy, 0, -sy, 0, 1, 0, sy, 0, cy);
  return ry * rx;
}

// A latitude-longitude sphere with shared vertices (closed, watertight) and sphere normals.
LocalMesh sphere(double radius, int stacks, int slices) {
  LocalMesh m;
  const uint32_t north = m.vertex({0, 0, radius});
  for (int k = 1; k < stacks; ++k) {
    const double polar = kPi * k / stacks;
    for (int l = 0; l < slices; ++l) {
      const double azimuth = kTwoPi * l / slices;
      m.vertex(radius * glm::dvec3(std::sin(polar) * std::cos(azimuth),
                                   std::sin(polar) * std::sin(azimuth), std::cos(polar)));
    }
  }
  const uint32_t south = m.vertex({0, 0, -radius});
  auto ring = [&](int k, int l) { return uint32_t(1 + (k - 1) * slices + (l % slices)); };
  for (int l = 0; l < slices; ++l) {
    m.triangle(north, ring(1, l), ring(1, l + 1));
    m.triangle(south, ring(stacks - 1, l + 1), ring(stacks - 1, l));
    for (int k = 1; k + 1 < stacks; ++k) {
      m.triangle(ring(k, l), ring(k + 1, l), ring(k + 1, l + 1));
      m.triangle(ring(k, l), ring(k + 1, l + 1), ring(k, l + 1));
    }
  }
  for (const auto& p : m.positions) m.normals.push_back(p / radius);
  return m;
}

// A flat rectangle of segments × segments quads (shared edges), half-sizes hu × hv in the plane
// spanned by rotation·x̂ and rotation·ŷ.
LocalMesh plate(double hu, double hv, int segments, const glm::dmat3& rotation) {
  LocalMesh m;
  for (int b = 0; b <= segments; ++b)
    for (int a = 0; a <= segments; ++a)
      m.vertex(rotation *
               glm::dvec3(hu * (2.0 * a / segments - 1), hv * (2.0 * b / segments - 1), 0.0));
  const uint32_t row = uint32_t(segments + 1);
  for (int b = 0; b < segments; ++b)
    for (int a = 0; a < segments; ++a) {
      const uint32_t v = uint32_t(b) * row + uint32_t(a);
      m.triangle(v, v + 1, v + row + 1);
      m.triangle(v, v + row + 1, v + row);
    }
  return m;
}

// Deterministic uniform numbers in [0, 1) from two keys (the phase lattice's integer hash).
double unitRandom(uint32_t a, uint32_t b) {
  return double(runtime::lowbias32(runtime::lowbias32(a * 0x9e3779b9u + 0x7f4a7c15u) ^ b) >> 8) /
         16777216.0;
}

// The standard object at distance d: a closed sphere (nearest point at d, radius half the fan's
// half-width there) in front of a tilted plate that fills the fan: occlusion edges, shared
// edges, vertex normals, and a background that every other ray hits.
void sphereBeforePlate(GeometryBuilder& b, double d, double tanMax, double apertureHalf) {
  const double radius = 0.5 * d * std::min(tanMax, 2.0);
  b.add(sphere(radius, 12, 24), {0.2 * radius, -0.1 * radius, -(d + radius)});
  const double plateDistance = d + 3 * radius;
  const double half = 1.5 * (plateDistance + radius) * tanMax + apertureHalf;
  b.add(plate(half, half, 4, rotationXY(10 * kDeg, 5 * kDeg)), {0, 0, -plateDistance});
}

// ---- Settings -------------------------------------------------------------------------------
struct Size {
  int quick, normal;
  int pick(NumericsSize s) const { return s == NumericsSize::Quick ? quick : normal; }
};
constexpr Size kSamples{6, 16};   // samples per side of a typical case
constexpr Size kFanRays{20, 48};  // rays per axis of a typical case

// Settings with a fan of exactly `fanN` rays per axis (stride 1).
runtime::HologramSettings settingsWithFan(double wavelength, double pitch, int samples, int fanN) {
  runtime::HologramSettings s;
  s.width = s.height = samples;
  s.wavelength = wavelength;
  s.pitch = pitch;
  s.stride = 1;
  s.thetaStep = 2.0 * std::asin(wavelength / (2.0 * pitch)) / (fanN + 0.5);
  return s;
}

double tanThetaMax(const runtime::HologramSettings& s) {
  return std::tan(std::asin(s.wavelength / (2.0 * s.pitch)));
}

double apertureHalf(const runtime::HologramSettings& s) {
  return 0.5 * std::max(s.width, s.height) * s.pitch;
}

std::vector<std::array<int, 2>> centreAndCorner(const runtime::HologramSettings& s) {
  if (s.width == 1 && s.height == 1) return {{0, 0}};
  return {{s.width / 2, s.height / 2}, {0, 0}};
}

NumericsCase standardCase(const std::string& name, const std::string& stresses, double distance,
                          runtime::HologramSettings s) {
  NumericsCase c;
  c.name = name;
  c.stresses = stresses;
  c.distance = distance;
  GeometryBuilder b;
  sphereBeforePlate(b, distance, tanThetaMax(s), apertureHalf(s));
  c.geometry = b.finish();
  c.traced = centreAndCorner(s);
  c.settings = s;
  return c;
}

// ---- The special scenes ---------------------------------------------------------------------
NumericsCase bandEdgeCase(NumericsSize size) {
  // λ/2p = 0.969: θmax = 75.6°, the fan's corners are evanescent and its edge rays run at
  // 14° to the plane, so dz = sqrt(1 − sx² − sy²) cancels and t = d/|dz| is long.
  runtime::HologramSettings s =
      settingsWithFan(1550e-9, 0.8e-6, kSamples.pick(size), kFanRays.pick(size));
  GeometryBuilder b;
  b.add(sphere(3e-3, 12, 24), {1e-3, 0, -8e-3});
  b.add(plate(2.0, 2.0, 8, rotationXY(2 * kDeg, 1 * kDeg)), {0, 0, -10e-3});
  NumericsCase c{"band-edge-1550nm-0.8um",
                 "direction cosines at the band edge (lambda/2p = 0.97), evanescent corners",
                 5e-3,
                 b.finish(),
                 s,
                 centreAndCorner(s)};
  return c;
}

NumericsCase fullFanCase(NumericsSize size) {
  // The paper's full quality: HEO 1080P, Δθ = 0.01°, N = 454, 206,116 rays per sample.
  runtime::HologramSettings s;
  s.width = s.height = size == NumericsSize::Quick ? 1 : 2;
  s.pitch = 8e-6;
  s.wavelength = 635e-9;
  s.thetaStep = 0.01 * kDeg;
  s.stride = 1;
  NumericsCase c = standardCase(
      "full-fan-heo1080p", "the paper's full fan: 206,116 rays per sample (0.01 deg)", 0.125, s);
  c.traced = {{0, 0}};
  return c;
}

NumericsCase grazingWallCase(NumericsSize size, runtime::PhaseField field) {
  // A wall that contains the y axis' direction and leans 1e-3 rad less than one of the fan's
  // angles θ_k (θ_k ≈ 1.5°), 0.1 mm beside the hologram and 1–300 mm deep: the rays of angle
  // θ_k meet it at 1e-3 rad, 40–160 mm away, those of the next angles at a few mrad, where t
  // is ill-conditioned (dt/dθ ≈ t / angle ≈ 100 m/rad).
  runtime::HologramSettings s =
      settingsWithFan(635e-9, 8e-6, kSamples.pick(size), kFanRays.pick(size));
  s.phaseField = field;
  const runtime::Fan fan = runtime::makeFan(s);
  const double centre = 0.5 * (fan.n - 1);
  const double rayIndex = std::round(1.5 * kDeg / s.thetaStep + centre);
  const double alpha = (rayIndex - centre) * s.thetaStep - 1e-3;
  const double depth0 = 1e-3, depth1 = 0.3;
  LocalMesh wall;
  const int segments = 32;
  for (int k = 0; k <= segments; ++k) {
    const double depth = depth0 + (depth1 - depth0) * k / segments;
    for (double y : {-0.02, 0.02})
      wall.vertex({depth * std::sin(alpha), y, -depth * std::cos(alpha)});
  }
  for (uint32_t k = 0; k < uint32_t(segments); ++k) {
    wall.triangle(2 * k, 2 * k + 2, 2 * k + 3);
    wall.triangle(2 * k, 2 * k + 3, 2 * k + 1);
  }
  GeometryBuilder b;
  b.add(wall, {0.1e-3, 0, 0});
  b.add(plate(0.02, 0.02, 2, glm::dmat3(1.0)), {0, 0, -0.31});
  NumericsCase c{field == runtime::PhaseField::Zero ? "grazing-wall-zero" : "grazing-wall",
                 "a wall nearly parallel to the rays: hits at grazing angles from 1e-3 rad",
                 0.04,
                 b.finish(),
                 s,
                 centreAndCorner(s)};
  return c;
}

NumericsCase inPlaneWallCase(NumericsSize size) {
  // The wall x = 0 contains the centre column's centre rays exactly (odd sizes: sample x = 0,
  // sin θ = 0): the watertight test must reject them the same way on both paths.
  const int samples = kSamples.pick(size) | 1, fanN = kFanRays.pick(size) | 1;
  runtime::HologramSettings s = settingsWithFan(635e-9, 8e-6, samples, fanN);
  LocalMesh wall = plate(0.1, 0.02, 8, rotationXY(0, 90 * kDeg));
  for (auto& p : wall.positions) p.x = 0;  // exactly in the plane x = 0
  GeometryBuilder b;
  b.add(wall, {0, 0, -0.101});
  b.add(plate(0.02, 0.02, 2, glm::dmat3(1.0)), {0, 0, -0.2});
  NumericsCase c{
      "in-plane-wall",   "rays lying exactly in a wall's plane (x = 0)", 1e-3, b.finish(), s,
      centreAndCorner(s)};
  return c;
}

NumericsCase sliverCase(NumericsSize size) {
  // A tilted strip of 1024 slivers 12 mm long, of widths spread log-uniformly from 0.3 nm to
  // 50 µm (aspect up to 4e7; the strip is about 4 mm wide), with zero-area triangles (collinear,
  // and with coincident vertices) along every 32nd shared edge: many rays land within
  // nanometres of an edge.
  runtime::HologramSettings s =
      settingsWithFan(635e-9, 8e-6, kSamples.pick(size), kFanRays.pick(size));
  const double half = 6e-3;
  const uint32_t slivers = 1024;
  std::vector<double> edges = {0.0};
  for (uint32_t k = 0; k < slivers; ++k)
    edges.push_back(edges.back() + 0.3e-9 * std::pow(50e-6 / 0.3e-9, unitRandom(k, 7)));
  LocalMesh m;
  for (double x : edges) {
    m.vertex({x - 0.5 * edges.back(), -half, 0});
    m.vertex({x - 0.5 * edges.back(), half, 0});
  }
  for (uint32_t k = 0; k < slivers; ++k) {
    m.triangle(2 * k, 2 * k + 2, 2 * k + 1);
    m.triangle(2 * k + 1, 2 * k + 2, 2 * k + 3);
    if (k % 32 == 0) {
      const uint32_t mid = m.vertex(0.5 * (m.positions[2 * k] + m.positions[2 * k + 1]));
      m.triangle(2 * k, mid, 2 * k + 1);    // collinear: zero area
      m.triangle(2 * k, 2 * k, 2 * k + 1);  // two coincident vertices
    }
  }
  const glm::dmat3 tilt = rotationXY(0, 20 * kDeg);
  for (auto& p : m.positions) p = tilt * p;
  GeometryBuilder b;
  b.add(m, {0, 0, -0.125});
  b.add(plate(0.01, 0.01, 2, glm::dmat3(1.0)), {0, 0, -0.13});
  NumericsCase c{"slivers", "slivers of aspect up to 4e7 and zero-area triangles at 125 mm",
                 0.124,     b.finish(),
                 s,         centreAndCorner(s)};
  return c;
}

NumericsCase needleCase(NumericsSize size) {
  // A hedgehog of 300 needles (20–60 µm long, 10 nm–5 µm wide) and three thin cones pointing
  // at the hologram (rays run at ~1e-2 rad to their sides), 2 mm away, with rays 350 nm apart.
  runtime::HologramSettings s;
  s.width = s.height = size == NumericsSize::Quick ? 2 : 4;
  s.pitch = 20e-6;
  s.wavelength = 635e-9;
  s.thetaStep = 0.01 * kDeg;  // N = 181
  s.stride = 1;
  LocalMesh needles;
  for (uint32_t k = 0; k < 300; ++k) {
    const double z = 2 * unitRandom(k, 1) - 1, azimuth = kTwoPi * unitRandom(k, 2);
    const double r = std::sqrt(1 - z * z);
    const glm::dvec3 u(r * std::cos(azimuth), r * std::sin(azimuth), z);
    const glm::dvec3 side = glm::normalize(glm::cross(u, glm::dvec3(0.3, 0.5, 0.8)));
    const double length = 20e-6 + 40e-6 * unitRandom(k, 3);
    const double width = 10e-9 * std::pow(500.0, unitRandom(k, 4));
    const uint32_t a = needles.vertex(length * u);
    const uint32_t p = needles.vertex(0.5 * width * side);
    const uint32_t q = needles.vertex(-0.5 * width * side);
    needles.triangle(a, p, q);
  }
  GeometryBuilder b;
  b.add(needles, {0, 0, -2e-3});
  for (int k = 0; k < 3; ++k) {
    LocalMesh cone;
    const uint32_t apex = cone.vertex({0, 0, 0});
    const uint32_t centre = cone.vertex({0, 0, -100e-6});
    const int sides = 12;
    for (int l = 0; l < sides; ++l)
      cone.vertex(
          {1e-6 * std::cos(kTwoPi * l / sides), 1e-6 * std::sin(kTwoPi * l / sides), -100e-6});
    for (uint32_t l = 0; l < uint32_t(sides); ++l) {
      const uint32_t v0 = 2 + l, v1 = 2 + (l + 1) % uint32_t(sides);
      cone.triangle(apex, v0, v1);
      cone.triangle(centre, v1, v0);
    }
    b.add(cone, {(k - 1) * 12e-6, (k % 2) * 8e-6 - 4e-6, -1.95e-3});
  }
  b.add(plate(1e-3, 1e-3, 2, rotationXY(5 * kDeg, 0)), {0, 0, -2.2e-3});
  NumericsCase c{"needles", "needle triangles (10 nm wide) and thin cones at 2 mm",
                 1.95e-3,   b.finish(),
                 s,         centreAndCorner(s)};
  return c;
}

NumericsCase groundCase(NumericsSize size, runtime::PhaseField field) {
  // A 2 km × 1 km ground plane 0.5 m below the hologram and a 1 km wall at its end: the rays
  // that look down meet the ground from 12 m to hundreds of metres away, at angles down to half
  // the fan's step (2e-3 rad quick, 8e-4 default); those that look up meet the wall at 1 km; a
  // sphere sits on the ground at 10 m.
  runtime::HologramSettings s =
      settingsWithFan(635e-9, 8e-6, kSamples.pick(size), kFanRays.pick(size));
  s.phaseField = field;
  GeometryBuilder b;
  b.add(plate(1000, 500, 8, rotationXY(90 * kDeg, 0)), {0, -0.5, -500.1});
  b.add(plate(1000, 500, 8, glm::dmat3(1.0)), {0, 499.5, -1000.1});
  b.add(sphere(0.1, 12, 24), {0.02, -0.4, -10});
  NumericsCase c{field == runtime::PhaseField::Zero ? "ground-1km-zero" : "ground-1km",
                 "a kilometre ground plane and wall: hits from 10 m to 1 km, grazing",
                 9.9,
                 b.finish(),
                 s,
                 centreAndCorner(s)};
  return c;
}

NumericsCase tinyTriangleCase(NumericsSize size) {
  // A bumpy patch of 200 nm triangles (a third of a wavelength) at 1 mm, hit by the full
  // 0.01° fan, whose rays land 175 nm apart: nearly every ray meets a different triangle and
  // many pass within nanometres of an edge.
  runtime::HologramSettings s;
  s.width = s.height = size == NumericsSize::Quick ? 2 : 3;
  s.pitch = 8e-6;
  s.wavelength = 635e-9;
  s.thetaStep = 0.01 * kDeg;
  s.stride = 1;
  const int cells = size == NumericsSize::Quick ? 48 : 64;
  const double cell = 200e-9;
  LocalMesh m;
  for (int y = 0; y <= cells; ++y)
    for (int x = 0; x <= cells; ++x)
      m.vertex({(x - 0.5 * cells) * cell, (y - 0.5 * cells) * cell,
                50e-9 * (2 * unitRandom(uint32_t(x), uint32_t(y)) - 1)});
  const uint32_t row = uint32_t(cells + 1);
  for (uint32_t y = 0; y < uint32_t(cells); ++y)
    for (uint32_t x = 0; x < uint32_t(cells); ++x) {
      const uint32_t v = y * row + x;
      m.triangle(v, v + 1, v + row + 1);
      m.triangle(v, v + row + 1, v + row);
    }
  GeometryBuilder b;
  b.add(m, {0, 0, -1e-3});
  b.add(plate(60e-6, 60e-6, 2, rotationXY(0, 8 * kDeg)), {0, 0, -1.05e-3});
  NumericsCase c{"tiny-triangles",
                 "sub-wavelength triangles (200 nm) at 1 mm, full 0.01 deg fan",
                 1e-3,
                 b.finish(),
                 s,
                 centreAndCorner(s)};
  return c;
}

NumericsCase nearCase(NumericsSize size) {
  runtime::HologramSettings s =
      settingsWithFan(635e-9, 8e-6, kSamples.pick(size), kFanRays.pick(size));
  GeometryBuilder b;
  b.add(sphere(30e-6, 12, 24), {3e-6, -2e-6, -40e-6});
  b.add(plate(200e-6, 200e-6, 4, rotationXY(10 * kDeg, 0)), {0, 0, -100e-6});
  NumericsCase c{"near-10um",       "a sphere 10 um from the hologram plane", 10e-6, b.finish(), s,
                 centreAndCorner(s)};
  return c;
}

NumericsCase crossingCase(NumericsSize size) {
  // A sphere centred on the hologram plane (every sample inside it; its half at z ≥ 0 is removed
  // as the render job removes it) and a plate at 30° that crosses the plane 0.2 µm below the
  // line y = 0: the samples of row y = 0 see it 0.2 µm away, nearer than one wavelength (those
  // hits are dropped and counted), the rows y < 0 see it microns away, the rows y > 0 only the
  // sphere's inside.
  const int samples = kSamples.pick(size) | 1;
  runtime::HologramSettings s = settingsWithFan(635e-9, 8e-6, samples, kFanRays.pick(size));
  GeometryBuilder b;
  b.add(sphere(60e-6 + samples * 8e-6, 12, 24), {5e-6, 3e-6, 0});
  b.add(plate(100e-6, 100e-6, 4, rotationXY(30 * kDeg, 0)), {0, 0, -0.2e-6});
  NumericsCase c{"crossing-plane",
                 "a sphere and a plate that cross the hologram plane",
                 0,
                 b.finish(),
                 s,
                 {{samples / 2, samples / 2}, {0, 0}, {samples / 2, samples - 1}}};
  return c;
}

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

bool recordsFinite(const std::vector<gpu::RayRecord>& records) {
  for (const auto& r : records)
    if (!std::isfinite(r.t) || !std::isfinite(r.cycles)) return false;
  return true;
}

const char* fieldName(runtime::PhaseField f) {
  return f == runtime::PhaseField::Zero ? "zero" : "lattice";
}

}  // namespace

void compareRays(const std::vector<gpu::RayRecord>& reference,
                 const std::vector<gpu::RayRecord>& other, PathComparison& into) {
  const size_t common = std::min(reference.size(), other.size());
  for (size_t k = 0; k < common; ++k) {
    const gpu::RayRecord& a = reference[k];
    const gpu::RayRecord& b = other[k];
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

std::vector<std::string> numericsCaseNames() {
  // Kept in step with numericsCases (a test checks that the two agree).
  return {"distance-1mm",      "distance-1mm-zero", "distance-125mm",
          "distance-1m",       "distance-10m",      "distance-10m-zero",
          "lambda-405nm",      "lambda-532nm",      "lambda-1064nm",
          "lambda-1550nm",     "pitch-1um",         "pitch-3.74um",
          "pitch-20um",        "pitch-1um-1550nm",  "band-edge-1550nm-0.8um",
          "full-fan-heo1080p", "grazing-wall",      "grazing-wall-zero",
          "in-plane-wall",     "slivers",           "needles",
          "ground-1km",        "ground-1km-zero",   "tiny-triangles",
          "near-10um",         "crossing-plane"};
}

std::vector<NumericsCase> numericsCases(NumericsSize size) {
  const int samples = kSamples.pick(size), fanN = kFanRays.pick(size);
  auto typical = [&](double wavelength, double pitch) {
    return settingsWithFan(wavelength, pitch, samples, fanN);
  };
  std::vector<NumericsCase> cases;
  auto distance = [&](const std::string& name, double d, runtime::PhaseField field,
                      const std::string& what) {
    runtime::HologramSettings s = typical(635e-9, 8e-6);
    s.phaseField = field;
    cases.push_back(standardCase(name, what, d, s));
  };
  distance("distance-1mm", 1e-3, runtime::PhaseField::Lattice, "object 1 mm from the plane");
  distance("distance-1mm-zero", 1e-3, runtime::PhaseField::Zero,
           "1 mm, phase field zero: k*t alone");
  distance("distance-125mm", 0.125, runtime::PhaseField::Lattice,
           "the paper's distance: float32 k*t spacing 0.125 rad");
  distance("distance-1m", 1.0, runtime::PhaseField::Lattice, "1 m: k*t = 1e7 rad");
  distance("distance-10m", 10.0, runtime::PhaseField::Lattice, "10 m: k*t = 1e8 rad");
  distance("distance-10m-zero", 10.0, runtime::PhaseField::Zero, "10 m, phase field zero");
  for (auto [name, wavelength] : {std::pair{"lambda-405nm", 405e-9},
                                  {"lambda-532nm", 532e-9},
                                  {"lambda-1064nm", 1064e-9},
                                  {"lambda-1550nm", 1550e-9}})
    cases.push_back(standardCase(name, "wavelength at 125 mm (635 nm: distance-125mm)", 0.125,
                                 typical(wavelength, 8e-6)));
  for (auto [name, pitch, what] : {std::tuple{"pitch-1um", 1e-6, "wide fan: theta_max 18.5 deg"},
                                   {"pitch-3.74um", 3.74e-6, "theta_max 4.9 deg"},
                                   {"pitch-20um", 20e-6, "narrow fan: theta_max 0.91 deg"}})
    cases.push_back(standardCase(name, what, 0.125, typical(635e-9, pitch)));
  cases.push_back(standardCase("pitch-1um-1550nm",
                               "theta_max 50.8 deg: evanescent fan corners, at 125 mm", 0.125,
                               typical(1550e-9, 1e-6)));
  cases.push_back(bandEdgeCase(size));
  cases.push_back(fullFanCase(size));
  cases.push_back(grazingWallCase(size, runtime::PhaseField::Lattice));
  cases.push_back(grazingWallCase(size, runtime::PhaseField::Zero));
  cases.push_back(inPlaneWallCase(size));
  cases.push_back(sliverCase(size));
  cases.push_back(needleCase(size));
  cases.push_back(groundCase(size, runtime::PhaseField::Lattice));
  cases.push_back(groundCase(size, runtime::PhaseField::Zero));
  cases.push_back(tinyTriangleCase(size));
  cases.push_back(nearCase(size));
  cases.push_back(crossingCase(size));
  return cases;
}

NumericsFields computeNumericsFields(gpu::VulkanContext& ctx, const NumericsCase& c,
                                     gpu::HologramKernel kernel) {
  using clock = std::chrono::steady_clock;
  auto since = [](clock::time_point t) {
    return std::chrono::duration<double>(clock::now() - t).count();
  };
  const runtime::SceneGeometry& g = c.geometry;
  const runtime::HologramSettings& s = c.settings;
  const runtime::Fan fan = runtime::makeFan(s);
  const runtime::Bvh bvh = runtime::buildBvh(g.position);
  NumericsFields f;

  auto t0 = clock::now();
  runtime::CpuHologram cpu = runtime::computeHologramCpu(g, bvh, s, fan);
  f.reference = std::move(cpu.field);
  f.referenceCast = cpu.raysCast;
  f.referenceHit = cpu.raysHit;
  f.referenceNear = cpu.raysNear;
  for (auto [i, j] : c.traced)
    f.referenceRays.push_back(runtime::traceSampleCpu(g, bvh, s, fan, i, j));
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
  const runtime::Float32Scene scene = runtime::makeFloat32Scene(g);
  runtime::Float32Hologram contrast = runtime::computeHologramFloat32(g, scene, s, fan);
  f.float32 = std::move(contrast.field);
  f.float32Cast = contrast.raysCast;
  f.float32Hit = contrast.raysHit;
  f.float32Near = contrast.raysNear;
  for (auto [i, j] : c.traced)
    f.float32Rays.push_back(runtime::traceSampleFloat32(g, scene, s, fan, i, j));
  f.float32Seconds = since(t0);
  return f;
}

NumericsResult evaluateNumericsCase(const NumericsCase& c, const NumericsFields& f) {
  const runtime::HologramSettings& s = c.settings;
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
  const runtime::Fan fan = runtime::makeFan(s);
  r.fanN = fan.n;
  r.raysPerSample = runtime::stridedRaysPerSample(s, fan);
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

  auto compare = [&](const auto& field, const std::vector<std::vector<gpu::RayRecord>>& rays,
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
  runtime::ProgressBar bar("check-numerics", runtime::stderrIsTerminal());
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

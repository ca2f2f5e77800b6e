// The stiffness suite's scenes (cgh/stiff_cases.h).
#include "holocast/cgh/stiff_cases.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <tuple>

#include "holocast/cgh/error.h"
#include "holocast/cgh/geometry_filter.h"
#include "holocast/cgh/phase_field.h"

namespace holocast::cgh {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kDeg = kPi / 180.0;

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
// `origin`; the rest pose is the object space (spec §5). One white material, spec §3's default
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
      g_.flags.push_back(normals ? kTriangleHasNormals : 0u);
    }
  }
  SceneGeometry finish() {
    Material white;
    white.name = "white";
    g_.materials = {white};
    g_.lights = {FrameLight{}};  // directional, toward (0, 0, 1), intensity 1
    g_.bounds = Aabb{};
    for (const auto& p : g_.position) g_.bounds.grow(p);
    removeTrianglesBehindPlane(g_);
    return std::move(g_);
  }

 private:
  SceneGeometry g_;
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
  return double(lowbias32(lowbias32(a * 0x9e3779b9u + 0x7f4a7c15u) ^ b) >> 8) /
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
HologramSettings settingsWithFan(double wavelength, double pitch, int samples, int fanN) {
  HologramSettings s;
  s.width = s.height = samples;
  s.wavelength = wavelength;
  s.pitch = pitch;
  s.stride = 1;
  s.thetaStep = 2.0 * std::asin(wavelength / (2.0 * pitch)) / (fanN + 0.5);
  return s;
}

double tanThetaMax(const HologramSettings& s) {
  return std::tan(std::asin(s.wavelength / (2.0 * s.pitch)));
}

double apertureHalf(const HologramSettings& s) {
  return 0.5 * std::max(s.width, s.height) * s.pitch;
}

std::vector<std::array<int, 2>> centreAndCorner(const HologramSettings& s) {
  if (s.width == 1 && s.height == 1) return {{0, 0}};
  return {{s.width / 2, s.height / 2}, {0, 0}};
}

NumericsCase standardCase(const std::string& name, const std::string& stresses, double distance,
                          HologramSettings s) {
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
  HologramSettings s =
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
  HologramSettings s;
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

NumericsCase grazingWallCase(NumericsSize size, PhaseField field) {
  // A wall that contains the y axis' direction and leans 1e-3 rad less than one of the fan's
  // angles θ_k (θ_k ≈ 1.5°), 0.1 mm beside the hologram and 1–300 mm deep: the rays of angle
  // θ_k meet it at 1e-3 rad, 40–160 mm away, those of the next angles at a few mrad, where t
  // is ill-conditioned (dt/dθ ≈ t / angle ≈ 100 m/rad).
  HologramSettings s =
      settingsWithFan(635e-9, 8e-6, kSamples.pick(size), kFanRays.pick(size));
  s.phaseField = field;
  const Fan fan = makeFan(s);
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
  NumericsCase c{field == PhaseField::Zero ? "grazing-wall-zero" : "grazing-wall",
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
  HologramSettings s = settingsWithFan(635e-9, 8e-6, samples, fanN);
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
  HologramSettings s =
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
  HologramSettings s;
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

NumericsCase groundCase(NumericsSize size, PhaseField field) {
  // A 2 km × 1 km ground plane 0.5 m below the hologram and a 1 km wall at its end: the rays
  // that look down meet the ground from 12 m to hundreds of metres away, at angles down to half
  // the fan's step (2e-3 rad quick, 8e-4 default); those that look up meet the wall at 1 km; a
  // sphere sits on the ground at 10 m.
  HologramSettings s =
      settingsWithFan(635e-9, 8e-6, kSamples.pick(size), kFanRays.pick(size));
  s.phaseField = field;
  GeometryBuilder b;
  b.add(plate(1000, 500, 8, rotationXY(90 * kDeg, 0)), {0, -0.5, -500.1});
  b.add(plate(1000, 500, 8, glm::dmat3(1.0)), {0, 499.5, -1000.1});
  b.add(sphere(0.1, 12, 24), {0.02, -0.4, -10});
  NumericsCase c{field == PhaseField::Zero ? "ground-1km-zero" : "ground-1km",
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
  HologramSettings s;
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
  HologramSettings s =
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
  HologramSettings s = settingsWithFan(635e-9, 8e-6, samples, kFanRays.pick(size));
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

}  // namespace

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
  auto distance = [&](const std::string& name, double d, PhaseField field,
                      const std::string& what) {
    HologramSettings s = typical(635e-9, 8e-6);
    s.phaseField = field;
    cases.push_back(standardCase(name, what, d, s));
  };
  distance("distance-1mm", 1e-3, PhaseField::Lattice, "object 1 mm from the plane");
  distance("distance-1mm-zero", 1e-3, PhaseField::Zero,
           "1 mm, phase field zero: k*t alone");
  distance("distance-125mm", 0.125, PhaseField::Lattice,
           "the paper's distance: float32 k*t spacing 0.125 rad");
  distance("distance-1m", 1.0, PhaseField::Lattice, "1 m: k*t = 1e7 rad");
  distance("distance-10m", 10.0, PhaseField::Lattice, "10 m: k*t = 1e8 rad");
  distance("distance-10m-zero", 10.0, PhaseField::Zero, "10 m, phase field zero");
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
  cases.push_back(grazingWallCase(size, PhaseField::Lattice));
  cases.push_back(grazingWallCase(size, PhaseField::Zero));
  cases.push_back(inPlaneWallCase(size));
  cases.push_back(sliverCase(size));
  cases.push_back(needleCase(size));
  cases.push_back(groundCase(size, PhaseField::Lattice));
  cases.push_back(groundCase(size, PhaseField::Zero));
  cases.push_back(tinyTriangleCase(size));
  cases.push_back(nearCase(size));
  cases.push_back(crossingCase(size));
  return cases;
}

}  // namespace holocast::cgh

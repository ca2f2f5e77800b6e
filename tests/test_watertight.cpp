// The watertight ray/triangle test (cgh/ray_triangle.h): no leaks through shared edges and
// vertices of closed meshes, exact hit geometry, and no NaN or false hit from grazing rays and
// degenerate triangles.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/glm.hpp>
#include <iomanip>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "holocast/cgh/bvh.h"
#include "holocast/cgh/ray_triangle.h"

namespace holocast::cgh {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// An icosphere of the given radius: a subdivided icosahedron whose triangles share their vertices
// bit for bit (each midpoint is computed once and reused), expanded to 3 positions per triangle.
struct Icosphere {
  std::vector<glm::dvec3> vertices;
  std::vector<std::array<int, 3>> faces;
  std::vector<std::pair<int, int>> edges;  // unique, i < j
  std::vector<glm::dvec3> positions;       // 3 per face
};

Icosphere makeIcosphere(int subdivisions, double radius, const glm::dvec3& centre) {
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<glm::dvec3> v = {{-1, phi, 0}, {1, phi, 0}, {-1, -phi, 0}, {1, -phi, 0},
                               {0, -1, phi}, {0, 1, phi}, {0, -1, -phi}, {0, 1, -phi},
                               {phi, 0, -1}, {phi, 0, 1}, {-phi, 0, -1}, {-phi, 0, 1}};
  for (auto& p : v) p = glm::normalize(p);
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const std::pair<int, int> key{std::min(a, b), std::max(a, b)};
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      v.push_back(glm::normalize(v[size_t(key.first)] + v[size_t(key.second)]));
      midpoint[key] = int(v.size()) - 1;
      return int(v.size()) - 1;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& t : f) {
      const int ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
      next.push_back({t[0], ab, ca});
      next.push_back({t[1], bc, ab});
      next.push_back({t[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    f = std::move(next);
  }
  Icosphere sphere;
  for (const auto& p : v) sphere.vertices.push_back(centre + radius * p);
  sphere.faces = f;
  std::map<std::pair<int, int>, int> edgeSet;
  for (const auto& t : f) {
    for (int e = 0; e < 3; ++e) {
      const int a = t[size_t(e)], b = t[size_t((e + 1) % 3)];
      edgeSet[{std::min(a, b), std::max(a, b)}] = 0;
    }
    for (int k = 0; k < 3; ++k) sphere.positions.push_back(sphere.vertices[size_t(t[size_t(k)])]);
  }
  for (const auto& [edge, unused] : edgeSet) sphere.edges.push_back(edge);
  return sphere;
}

// True when some triangle is hit at t within relTolerance of expectedT.
bool hitsNear(const std::vector<glm::dvec3>& positions, const glm::dvec3& origin,
              const glm::dvec3& direction, double expectedT, double relTolerance) {
  const WatertightRay ray = prepareWatertightRay(origin, direction);
  for (size_t t = 0; t + 2 < positions.size(); t += 3) {
    RayHit hit;
    if (intersectWatertight(ray, positions[t], positions[t + 1], positions[t + 2], 0.0, kInf,
                            hit) &&
        std::abs(hit.t - expectedT) <= relTolerance * expectedT)
      return true;
  }
  return false;
}

glm::dvec3 randomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  for (;;) {
    const glm::dvec3 v{normal(rng), normal(rng), normal(rng)};
    if (glm::length(v) > 1e-3) return glm::normalize(v);
  }
}

// Points exactly on the mesh: every vertex, and points along every edge.
std::vector<glm::dvec3> aimPoints(const Icosphere& sphere, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> along(0.0, 1.0);
  std::vector<glm::dvec3> points = sphere.vertices;
  for (const auto& [i, j] : sphere.edges) {
    const glm::dvec3 a = sphere.vertices[size_t(i)], b = sphere.vertices[size_t(j)];
    points.push_back(0.5 * (a + b));
    const double s = along(rng);
    points.push_back(a + s * (b - a));
  }
  return points;
}

TEST(WatertightIntersection, ClosedIcosphereHasNoLeakAtVerticesAndEdgesFromOutside) {
  std::mt19937_64 rng(7);
  const Icosphere sphere = makeIcosphere(2, 0.05, {0.01, -0.02, -0.3});
  const glm::dvec3 centre{0.01, -0.02, -0.3};
  const std::vector<glm::dvec3> points = aimPoints(sphere, rng);

  std::vector<glm::dvec3> origins = {
      centre + glm::dvec3(0.2, 0, 0), centre + glm::dvec3(0, -0.2, 0),
      centre + glm::dvec3(0, 0, 0.2), centre + glm::dvec3(0.1, 0.1, 0.1), glm::dvec3(0, 0, 0)};
  for (int k = 0; k < 12; ++k)
    origins.push_back(centre + 0.05 * (1.5 + 4.0 * k / 12.0) * randomUnit(rng));

  int rays = 0;
  for (const glm::dvec3& origin : origins) {
    for (const glm::dvec3& p : points) {
      const glm::dvec3 toPoint = p - origin;
      const glm::dvec3 direction = glm::normalize(toPoint);
      // Skip rays that only graze the sphere at p: there a polyhedron may rightly be missed.
      if (std::abs(glm::dot(direction, glm::normalize(p - centre))) < 0.2) continue;
      ++rays;
      ASSERT_TRUE(hitsNear(sphere.positions, origin, direction, glm::length(toPoint), 1e-9))
          << "leak at (" << p.x << ", " << p.y << ", " << p.z << ") from (" << origin.x << ", "
          << origin.y << ", " << origin.z << ")";
    }
  }
  EXPECT_GT(rays, 5000);
}

TEST(WatertightIntersection, ClosedIcosphereHasNoLeakFromTheCentreOutward) {
  std::mt19937_64 rng(11);
  const glm::dvec3 centre{-0.003, 0.002, -0.125};
  const Icosphere sphere = makeIcosphere(2, 0.01, centre);
  const std::vector<glm::dvec3> points = aimPoints(sphere, rng);
  const std::vector<glm::dvec3> origins = {centre, centre + glm::dvec3(0.001, 0.002, -0.003),
                                           centre + glm::dvec3(-0.004, 0.0, 0.0)};
  for (const glm::dvec3& origin : origins) {
    for (const glm::dvec3& p : points) {
      const glm::dvec3 toPoint = p - origin;
      ASSERT_TRUE(
          hitsNear(sphere.positions, origin, glm::normalize(toPoint), glm::length(toPoint), 1e-9))
          << "leak at (" << p.x << ", " << p.y << ", " << p.z << ")";
    }
  }
}

// Rays swept across an edge of the icosphere in steps of a few ulps: each one hits.
TEST(WatertightIntersection, RaysSweptAcrossIcosphereEdgesInUlpStepsAllHit) {
  std::mt19937_64 rng(5);
  const glm::dvec3 centre{0, 0, -1};
  const Icosphere sphere = makeIcosphere(1, 0.25, centre);
  for (size_t e = 0; e < sphere.edges.size(); e += 3) {
    const glm::dvec3 a = sphere.vertices[size_t(sphere.edges[e].first)];
    const glm::dvec3 b = sphere.vertices[size_t(sphere.edges[e].second)];
    const glm::dvec3 p = 0.5 * (a + b);
    const glm::dvec3 origin = centre + 1.5 * randomUnit(rng);
    const glm::dvec3 direction = glm::normalize(p - origin);
    if (std::abs(glm::dot(direction, glm::normalize(p - centre))) < 0.2) continue;
    // Across the edge: perpendicular to both the edge and the ray.
    const glm::dvec3 across = glm::normalize(glm::cross(b - a, direction));
    const double step = 4.0 * std::ldexp(1.0, -52) * glm::length(origin);
    for (int k = -40; k <= 40; ++k) {
      const glm::dvec3 o = origin + (double(k) * step) * across;
      ASSERT_TRUE(hitsNear(sphere.positions, o, direction, glm::length(p - origin), 1e-9))
          << "edge " << e << " step " << k;
    }
  }
}

TEST(WatertightIntersection, ClosedIcosphereHasNoLeakThroughTheBvh) {
  std::mt19937_64 rng(3);
  const glm::dvec3 centre{0.002, 0.001, -0.5};
  const Icosphere sphere = makeIcosphere(3, 0.1, centre);
  const Bvh bvh = buildBvh(sphere.positions);
  const glm::dvec3 hologramSample{0.004, -0.003, 0.0};
  for (const glm::dvec3& p : sphere.vertices) {
    for (const glm::dvec3& origin : {hologramSample, centre}) {
      const glm::dvec3 direction = glm::normalize(p - origin);
      if (origin != centre && std::abs(glm::dot(direction, glm::normalize(p - centre))) < 0.2)
        continue;
      const BvhHit hit = traverseBvh(bvh, sphere.positions, origin, direction, 0.0, kInf);
      ASSERT_NE(hit.triangle, UINT32_MAX);
      const BvhHit oracle = intersectBruteForce(sphere.positions, origin, direction, 0.0, kInf);
      EXPECT_EQ(hit.triangle, oracle.triangle);
      EXPECT_EQ(hit.hit.t, oracle.hit.t);
    }
  }
}

// Quad (p0, p1, p2, p3) split along p0-p2 into (p0, p1, p2) and (p0, p2, p3).
std::vector<glm::dvec3> quad(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& p2,
                             const glm::dvec3& p3) {
  return {p0, p1, p2, p0, p2, p3};
}

TEST(WatertightIntersection, RayExactlyThroughSharedDiagonalHitsBothTrianglesOfAQuad) {
  const std::vector<glm::dvec3> q = quad({0, 0, -1}, {1, 0, -1}, {1, 1, -1}, {0, 1, -1});
  for (double s : {0.1, 0.25, 0.3, 0.5, 0.7, 1.0 / 3.0, 0.999}) {
    for (const glm::dvec3 direction : {glm::dvec3(0, 0, -1), glm::dvec3(0, 0, 1)}) {
      const glm::dvec3 origin{s, s, direction.z < 0 ? 0.0 : -2.0};
      const WatertightRay ray = prepareWatertightRay(origin, direction);
      RayHit first, second;
      EXPECT_TRUE(intersectWatertight(ray, q[0], q[1], q[2], 0.0, kInf, first)) << s;
      EXPECT_TRUE(intersectWatertight(ray, q[3], q[4], q[5], 0.0, kInf, second)) << s;
      EXPECT_EQ(first.t, 1.0);
      EXPECT_EQ(second.t, 1.0);
      // Both at t = 1: the tie goes to the lower triangle index.
      const BvhHit hit = intersectBruteForce(q, origin, direction, 0.0, kInf);
      EXPECT_EQ(hit.triangle, 0u);
      const Bvh bvh = buildBvh(q, {.bins = 16, .maxLeafSize = 1});
      EXPECT_EQ(traverseBvh(bvh, q, origin, direction, 0.0, kInf).triangle, 0u);
    }
  }
}

TEST(WatertightIntersection, RaysSweptAcrossATiltedQuadsDiagonalInUlpStepsAllHit) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 20; ++trial) {
    const glm::dvec3 u = randomUnit(rng);
    const glm::dvec3 v = glm::normalize(glm::cross(u, randomUnit(rng)));
    const glm::dvec3 c = glm::dvec3(0.01, 0.02, -0.2) + 0.01 * randomUnit(rng);
    const double size = 0.003;
    const glm::dvec3 p0 = c - size * u - size * v, p1 = c + size * u - size * v,
                     p2 = c + size * u + size * v, p3 = c - size * u + size * v;
    const std::vector<glm::dvec3> q = quad(p0, p1, p2, p3);
    const glm::dvec3 origin = glm::dvec3(0.005, -0.004, 0.0);
    std::uniform_real_distribution<double> along(0.1, 0.9);
    const glm::dvec3 target = p0 + along(rng) * (p2 - p0);
    const glm::dvec3 direction = glm::normalize(target - origin);
    const glm::dvec3 across = glm::normalize(glm::cross(p2 - p0, direction));
    const double step = std::ldexp(1.0, -52) * 0.2;
    for (int k = -200; k <= 200; ++k) {
      const glm::dvec3 o = origin + (double(k) * step) * across;
      const WatertightRay ray = prepareWatertightRay(o, direction);
      RayHit first, second;
      const bool hitFirst = intersectWatertight(ray, q[0], q[1], q[2], 0.0, kInf, first);
      const bool hitSecond = intersectWatertight(ray, q[3], q[4], q[5], 0.0, kInf, second);
      ASSERT_TRUE(hitFirst || hitSecond) << "trial " << trial << " step " << k;
    }
  }
}

// The plane of a tilted quad: n·x = n·p0.
TEST(WatertightIntersection, HitDistanceEqualsAnalyticPlaneDistanceForATiltedQuad) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const glm::dvec3 u = glm::normalize(glm::dvec3(1.0, 0.2, 0.5));
  const glm::dvec3 v = glm::normalize(glm::cross(u, glm::dvec3(0.3, 1.0, -0.2)));
  const glm::dvec3 n = glm::normalize(glm::cross(u, v));
  const glm::dvec3 c{0.003, -0.002, -0.125};
  const double size = 0.02;
  const std::vector<glm::dvec3> q = quad(c - size * u - size * v, c + size * u - size * v,
                                         c + size * u + size * v, c - size * u + size * v);
  double worst = 0;
  for (int k = 0; k < 2000; ++k) {
    const glm::dvec3 target = c + (0.95 * size * unit(rng)) * u + (0.95 * size * unit(rng)) * v;
    const glm::dvec3 origin{0.005 * unit(rng), 0.005 * unit(rng), 0.0};
    const glm::dvec3 direction = glm::normalize(target - origin);
    const BvhHit hit = intersectBruteForce(q, origin, direction, 0.0, kInf);
    ASSERT_NE(hit.triangle, UINT32_MAX);
    const double analytic = glm::dot(c - origin, n) / glm::dot(direction, n);
    worst = std::max(worst, std::abs(hit.hit.t - analytic) / analytic);
  }
  EXPECT_LT(worst, 4e-15);  // measured: 6e-16
}

TEST(WatertightIntersection, BarycentricsReconstructTheHitPointAndMapToTheVertices) {
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worst = 0, worstWeights = 0;
  for (int k = 0; k < 4000; ++k) {
    const glm::dvec3 centre = glm::dvec3(0.0, 0.0, -0.5) + 0.3 * randomUnit(rng);
    const glm::dvec3 a = centre + 0.05 * randomUnit(rng), b = centre + 0.05 * randomUnit(rng),
                     c = centre + 0.05 * randomUnit(rng);
    // Known weights, away from the edges; rays from all sides (every kz, both signs).
    double w0 = 0.05 + unit(rng), w1 = 0.05 + unit(rng), w2 = 0.05 + unit(rng);
    const double sum = w0 + w1 + w2;
    w0 /= sum, w1 /= sum, w2 /= sum;
    const glm::dvec3 target = w0 * a + w1 * b + w2 * c;
    const glm::dvec3 origin = target + 0.4 * randomUnit(rng);
    const glm::dvec3 direction = glm::normalize(target - origin);
    const glm::dvec3 normal = glm::normalize(glm::cross(b - a, c - a));
    if (std::abs(glm::dot(normal, direction)) < 0.05) continue;
    const WatertightRay ray = prepareWatertightRay(origin, direction);
    RayHit hit;
    ASSERT_TRUE(intersectWatertight(ray, a, b, c, 0.0, kInf, hit));
    const glm::dvec3 fromWeights = hit.b0 * a + hit.b1 * b + hit.b2 * c;
    const glm::dvec3 onRay = origin + hit.t * direction;
    const double scale = std::max({glm::length(a), glm::length(b), glm::length(c)});
    worst = std::max(worst, glm::length(fromWeights - onRay) / scale);
    worstWeights = std::max(
        {worstWeights, std::abs(hit.b0 - w0), std::abs(hit.b1 - w1), std::abs(hit.b2 - w2)});
    EXPECT_GE(hit.b0, 0.0);
    EXPECT_GE(hit.b1, 0.0);
    EXPECT_GE(hit.b2, 0.0);
  }
  EXPECT_LT(worst, 1e-15);
  EXPECT_LT(worstWeights, 1e-12);
}

TEST(WatertightIntersection, TMinAndTMaxAreExclusive) {
  const glm::dvec3 a{-1, -1, -2}, b{1, -1, -2}, c{0, 1, -2};
  const glm::dvec3 origin{0, 0, 0}, direction{0, 0, -1};
  const WatertightRay ray = prepareWatertightRay(origin, direction);
  RayHit hit;
  ASSERT_TRUE(intersectWatertight(ray, a, b, c, 0.0, kInf, hit));
  EXPECT_EQ(hit.t, 2.0);
  EXPECT_FALSE(intersectWatertight(ray, a, b, c, 2.0, kInf, hit));
  EXPECT_FALSE(intersectWatertight(ray, a, b, c, 0.0, 2.0, hit));
  EXPECT_TRUE(
      intersectWatertight(ray, a, b, c, std::nextafter(2.0, 0.0), std::nextafter(2.0, 3.0), hit));
  // Behind the origin: t = -2 is outside (0, inf).
  const WatertightRay back = prepareWatertightRay(origin, -direction);
  EXPECT_FALSE(intersectWatertight(back, a, b, c, 0.0, kInf, hit));
}

// Distance between the ray's line and the triangle, computed robustly for any shape: the
// triangle projected orthogonally onto the plane through the origin perpendicular to the ray
// (no division by anything small), then the distance of the origin to that 2-D triangle.
double lineTriangleDistance(const glm::dvec3& origin, const glm::dvec3& direction,
                            const std::array<glm::dvec3, 3>& v) {
  const glm::dvec3 helper = std::abs(direction.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 e1 = glm::normalize(glm::cross(direction, helper));
  const glm::dvec3 e2 = glm::cross(direction, e1);
  std::array<glm::dvec2, 3> p;
  for (int i = 0; i < 3; ++i)
    p[size_t(i)] = {glm::dot(v[size_t(i)] - origin, e1), glm::dot(v[size_t(i)] - origin, e2)};
  auto cross2 = [](const glm::dvec2& a, const glm::dvec2& b) { return a.x * b.y - a.y * b.x; };
  double minSide = kInf, maxSide = -kInf, distance = kInf;
  for (int i = 0; i < 3; ++i) {
    const glm::dvec2 a = p[size_t(i)], b = p[size_t((i + 1) % 3)];
    const double side = cross2(b - a, -a);
    minSide = std::min(minSide, side);
    maxSide = std::max(maxSide, side);
    const glm::dvec2 edge = b - a;
    const double lengthSquared = glm::dot(edge, edge);
    const double s =
        lengthSquared > 0 ? std::clamp(glm::dot(-a, edge) / lengthSquared, 0.0, 1.0) : 0.0;
    distance = std::min(distance, glm::length(a + s * edge));
  }
  const bool inside = (minSide > 0 && maxSide > 0) || (minSide < 0 && maxSide < 0);
  return inside ? 0.0 : distance;
}

// A reported hit must be real: finite; weights in [0, 1] summing to 1; the ray's line passes
// within rounding of the triangle; and t lies within the triangle's extent along the ray (where
// the ray crosses the vertices' planes of constant kz). For an edge-on or zero-area triangle t is
// only that well determined: the weights are then rounding noise (see cgh/bvh.h).
// lineMustMeet = false for a ray that lies in the triangle's plane up to rounding: there all
// three edge functions are rounding noise, and the test (as the paper's) may accept a line that
// passes beside the triangle in its plane. Only the bounds on t and the weights still hold.
void expectRealHit(const RayHit& hit, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                   const glm::dvec3& origin, const glm::dvec3& direction,
                   bool lineMustMeet = true) {
  ASSERT_TRUE(std::isfinite(hit.t) && std::isfinite(hit.b0) && std::isfinite(hit.b1) &&
              std::isfinite(hit.b2));
  EXPECT_GE(hit.b0, 0.0);
  EXPECT_GE(hit.b1, 0.0);
  EXPECT_GE(hit.b2, 0.0);
  EXPECT_NEAR(hit.b0 + hit.b1 + hit.b2, 1.0, 1e-12);
  const double scale =
      std::max({glm::length(a - origin), glm::length(b - origin), glm::length(c - origin)});
  if (lineMustMeet) {
    EXPECT_LE(lineTriangleDistance(origin, direction, {a, b, c}), 1e-13 * scale)
        << std::setprecision(17) << "t " << hit.t << " origin " << origin.x << " " << origin.y
        << " " << origin.z << " direction " << direction.x << " " << direction.y << " "
        << direction.z;
  }
  const int kz = prepareWatertightRay(origin, direction).kz;
  double tLo = kInf, tHi = -kInf;
  for (const glm::dvec3& v : {a, b, c}) {
    const double t = (v[kz] - origin[kz]) / direction[kz];
    tLo = std::min(tLo, t);
    tHi = std::max(tHi, t);
  }
  EXPECT_GE(hit.t, tLo - 1e-13 * scale);
  EXPECT_LE(hit.t, tHi + 1e-13 * scale);
}

TEST(WatertightIntersection, GrazingRaysGiveNoNaNAndNoFalseHit) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int expectedHits = 0, reportedHits = 0;
  for (int trial = 0; trial < 200; ++trial) {
    // A triangle of size ~1 cm in a random plane (axis-aligned for the first trials).
    const glm::dvec3 e1 = trial < 20 ? glm::dvec3(1, 0, 0) : randomUnit(rng);
    const glm::dvec3 e2 =
        trial < 20 ? glm::dvec3(0, 1, 0) : glm::normalize(glm::cross(e1, randomUnit(rng)));
    const glm::dvec3 normal = glm::normalize(glm::cross(e1, e2));
    const glm::dvec3 centre = glm::dvec3(0, 0, -0.1) + 0.01 * randomUnit(rng);
    const glm::dvec3 a = centre - 0.01 * e1 - 0.01 * e2, b = centre + 0.01 * e1 - 0.01 * e2,
                     c = centre + 0.01 * e2;
    for (int k = 0; k < 60; ++k) {
      // Cross the plane at a point inside (by a margin) or outside the triangle, at elevation
      // angle 10^-k/4 down to 1e-15, and exactly in the plane.
      const double wa = unit(rng), wb = unit(rng);
      const bool inside = (k % 2) == 0;
      const double w0 = inside ? 0.2 + 0.2 * std::abs(wa) : -0.2 - std::abs(wa);
      const double w1 = inside ? 0.2 + 0.2 * std::abs(wb) : 0.5;
      const glm::dvec3 crossing = w0 * a + w1 * b + (1.0 - w0 - w1) * c;
      const double elevation = k == 59 ? 0.0 : std::pow(10.0, -double(k) / 4.0);
      const glm::dvec3 inPlane = glm::normalize(unit(rng) * e1 + unit(rng) * e2 + 1e-3 * e1);
      const glm::dvec3 direction =
          glm::normalize(std::cos(elevation) * inPlane + std::sin(elevation) * normal);
      const glm::dvec3 origin = crossing - 0.05 * direction;
      const WatertightRay ray = prepareWatertightRay(origin, direction);
      RayHit hit;
      const bool hitReported = intersectWatertight(ray, a, b, c, 0.0, kInf, hit);
      const bool inPlaneUpToRounding = elevation == 0.0 && trial >= 20;
      if (hitReported) {
        ++reportedHits;
        expectRealHit(hit, a, b, c, origin, direction, !inPlaneUpToRounding);
      }
      // Where the ray's crossing is well determined (its lateral uncertainty ~1e-17/elevation
      // is far below the 2 mm margin), the answer must be right.
      if (elevation > 1e-9) {
        if (inside) ++expectedHits;
        EXPECT_EQ(hitReported, inside) << "trial " << trial << " elevation " << elevation;
        if (hitReported && inside) {
          EXPECT_NEAR(hit.t, 0.05, 1e-9 / elevation);
        }
      }
      if (elevation == 0.0 && trial < 20) {
        EXPECT_FALSE(hitReported);  // in an axis-aligned plane: det == 0 exactly
      }
    }
  }
  EXPECT_GT(expectedHits, 1000);
  EXPECT_GE(reportedHits, expectedHits);
}

TEST(WatertightIntersection, TrianglesWithCoincidentVerticesAreNeverHit) {
  std::mt19937_64 rng(37);
  for (int trial = 0; trial < 500; ++trial) {
    const glm::dvec3 p = glm::dvec3(0, 0, -0.2) + 0.05 * randomUnit(rng);
    const glm::dvec3 q = p + 0.01 * randomUnit(rng);
    const glm::dvec3 origin = 0.01 * randomUnit(rng);
    const std::array<std::array<glm::dvec3, 3>, 4> triangles = {
        {{p, p, q}, {p, q, q}, {q, p, q}, {p, p, p}}};
    for (const auto& t : triangles) {
      for (const glm::dvec3& target : {p, q, 0.5 * (p + q), 0.3 * p + 0.7 * q}) {
        const WatertightRay ray = prepareWatertightRay(origin, glm::normalize(target - origin));
        RayHit hit;
        EXPECT_FALSE(intersectWatertight(ray, t[0], t[1], t[2], 0.0, kInf, hit)) << trial;
      }
    }
  }
}

TEST(WatertightIntersection, CollinearTrianglesGiveNoNaNAndNoFalseHit) {
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int farRays = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const glm::dvec3 a = glm::dvec3(0, 0, -0.2) + 0.05 * randomUnit(rng);
    const glm::dvec3 along = randomUnit(rng);
    const glm::dvec3 b = a + 0.01 * along, c = a + 0.03 * along;  // collinear up to rounding
    const glm::dvec3 origin = 0.01 * randomUnit(rng);
    for (int k = 0; k < 8; ++k) {
      // Aimed at the segment (may touch it), or passing it by at least 1 mm.
      const glm::dvec3 onSegment = a + unit(rng) * (c - a);
      const glm::dvec3 side = glm::normalize(glm::cross(along, onSegment - origin));
      const bool miss = (k % 2) == 1;
      const glm::dvec3 target = miss ? onSegment + 0.001 * (1.0 + unit(rng)) * side : onSegment;
      const glm::dvec3 direction = glm::normalize(target - origin);
      const WatertightRay ray = prepareWatertightRay(origin, direction);
      for (const auto& t :
           {std::array{a, b, c}, std::array{b, c, a}, std::array{c, a, b}, std::array{a, c, b}}) {
        RayHit hit;
        const bool hitReported = intersectWatertight(ray, t[0], t[1], t[2], 0.0, kInf, hit);
        if (miss) {
          ++farRays;
          EXPECT_FALSE(hitReported);
        }
        if (hitReported) expectRealHit(hit, t[0], t[1], t[2], origin, direction);
      }
    }
  }
  EXPECT_GT(farRays, 1000);
}

TEST(WatertightIntersection, AxisAlignedAndSignedDirectionsKeepBothWindings) {
  // The same triangle seen along each axis from both sides, and with both windings.
  const std::array<glm::dvec3, 6> directions = {glm::dvec3(1, 0, 0), glm::dvec3(-1, 0, 0),
                                                glm::dvec3(0, 1, 0), glm::dvec3(0, -1, 0),
                                                glm::dvec3(0, 0, 1), glm::dvec3(0, 0, -1)};
  for (const glm::dvec3& d : directions) {
    // A triangle in the plane perpendicular to d, 2 m ahead, with the ray through (0.2, 0.3).
    const glm::dvec3 e1 = std::abs(d.x) > 0 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
    const glm::dvec3 e2 = glm::cross(d, e1);
    const glm::dvec3 a = 2.0 * d, b = 2.0 * d + e1, c = 2.0 * d + e2;
    const glm::dvec3 origin = 0.2 * e1 + 0.3 * e2;
    const WatertightRay ray = prepareWatertightRay(origin, d);
    RayHit front, back;
    ASSERT_TRUE(intersectWatertight(ray, a, b, c, 0.0, kInf, front));
    ASSERT_TRUE(intersectWatertight(ray, a, c, b, 0.0, kInf, back));
    EXPECT_EQ(front.t, 2.0);
    EXPECT_DOUBLE_EQ(front.b0, 0.5);
    EXPECT_DOUBLE_EQ(front.b1, 0.2);
    EXPECT_DOUBLE_EQ(front.b2, 0.3);
    EXPECT_EQ(back.t, 2.0);
    EXPECT_DOUBLE_EQ(back.b0, 0.5);
    EXPECT_DOUBLE_EQ(back.b1, 0.3);
    EXPECT_DOUBLE_EQ(back.b2, 0.2);
  }
}

}  // namespace
}  // namespace holocast::cgh

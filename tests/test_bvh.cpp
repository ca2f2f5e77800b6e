// The BVH (cgh/bvh.h): traversal equals brute force exactly, and the built tree keeps the
// layout the GPU relies on (parents before children, child pairs, leaves tiling primIndex, padded
// bounds, bounded depth).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <glm/glm.hpp>
#include <random>
#include <vector>

#include "holocast/cgh/bvh.h"

namespace holocast::cgh {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

glm::dvec3 randomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  for (;;) {
    const glm::dvec3 v{normal(rng), normal(rng), normal(rng)};
    if (glm::length(v) > 1e-3) return glm::normalize(v);
  }
}

// A triangle soup in the box centre ± halfSize with every kind of trouble: ordinary triangles,
// tiny ones (1e-9 of the box), slivers (width 1e-12), huge ones (1000x the box), zero-area ones,
// exact duplicates (same vertices, sometimes in another order: equal t, so ties) and
// axis-aligned flat ones (their boxes are as thin as the pad).
std::vector<glm::dvec3> makeSoup(std::mt19937_64& rng, size_t count, const glm::dvec3& centre,
                                 double halfSize, bool withHuge = true) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 11);
  auto point = [&] { return centre + halfSize * glm::dvec3(unit(rng), unit(rng), unit(rng)); };
  std::vector<glm::dvec3> p;
  for (size_t t = 0; t < count; ++t) {
    const glm::dvec3 a = point();
    const int k = (t == 0) ? 0 : kind(rng);
    if (k <= 3) {  // ordinary, up to a fifth of the box
      const double size = 0.2 * halfSize * std::abs(unit(rng));
      p.insert(p.end(), {a, a + size * randomUnit(rng), a + size * randomUnit(rng)});
    } else if (k == 4) {  // tiny
      const double size = 1e-9 * halfSize;
      p.insert(p.end(), {a, a + size * randomUnit(rng), a + size * randomUnit(rng)});
    } else if (k == 5) {  // sliver: long and 1e-12 wide
      const glm::dvec3 along = halfSize * randomUnit(rng);
      p.insert(p.end(), {a, a + along, a + 0.5 * along + 1e-12 * halfSize * randomUnit(rng)});
    } else if (k == 6 && withHuge) {  // huge
      const double size = 1000.0 * halfSize;
      p.insert(p.end(), {a + size * randomUnit(rng), a + size * randomUnit(rng),
                         a + size * randomUnit(rng)});
    } else if (k == 6 || k == 7) {  // zero area: coincident or collinear vertices
      const glm::dvec3 b = a + 0.1 * halfSize * randomUnit(rng);
      if (unit(rng) > 0) {
        p.insert(p.end(), {a, a, b});
      } else {
        p.insert(p.end(), {a, b, a + 2.0 * (b - a)});
      }
    } else if (k >= 10) {  // flat in a plane of constant x, y or z
      const int axis = int(t % 3);
      glm::dvec3 b = a + 0.2 * halfSize * randomUnit(rng), c = a + 0.2 * halfSize * randomUnit(rng);
      b[axis] = a[axis];
      c[axis] = a[axis];
      p.insert(p.end(), {a, b, c});
    } else {  // exact duplicate of an earlier triangle, vertices possibly rotated
      std::uniform_int_distribution<size_t> pick(0, t - 1);
      const size_t s = pick(rng);
      const glm::dvec3 v0 = p[3 * s], v1 = p[3 * s + 1], v2 = p[3 * s + 2];
      if (k == 8) {
        p.insert(p.end(), {v0, v1, v2});
      } else {
        p.insert(p.end(), {v1, v2, v0});
      }
    }
  }
  return p;
}

struct RayCase {
  glm::dvec3 origin, direction;
  double tMin, tMax;
};

// Random rays around the soup; half of them aimed at a point of a random triangle, so that many
// hit (and, through duplicates, tie).
std::vector<RayCase> makeRays(std::mt19937_64& rng, const std::vector<glm::dvec3>& soup,
                              size_t count, const glm::dvec3& centre, double halfSize) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0), weight(0.0, 1.0);
  std::uniform_int_distribution<size_t> pick(0, soup.size() / 3 - 1);
  std::vector<RayCase> rays;
  for (size_t r = 0; r < count; ++r) {
    RayCase ray;
    ray.origin = centre + 2.0 * halfSize * glm::dvec3(unit(rng), unit(rng), unit(rng));
    if (r % 2 == 0) {
      const size_t t = pick(rng);
      double w0 = weight(rng), w1 = weight(rng);
      if (w0 + w1 > 1) w0 = 1 - w0, w1 = 1 - w1;
      const glm::dvec3 target =
          soup[3 * t] + w0 * (soup[3 * t + 1] - soup[3 * t]) + w1 * (soup[3 * t + 2] - soup[3 * t]);
      const glm::dvec3 toTarget = target - ray.origin;
      ray.direction = glm::length(toTarget) > 0 ? glm::normalize(toTarget) : randomUnit(rng);
    } else if (r % 7 == 1) {  // axis-aligned: zero direction components
      ray.direction = glm::dvec3(0.0);
      ray.direction[int(r / 7) % 3] = (r % 3 == 0) ? -1.0 : 1.0;
    } else {
      ray.direction = randomUnit(rng);
    }
    ray.tMin = (r % 5 == 3) ? halfSize * weight(rng) : 0.0;
    ray.tMax = (r % 5 == 4) ? 3.0 * halfSize * weight(rng) : kInf;
    rays.push_back(ray);
  }
  return rays;
}

struct Tally {
  int hits = 0;
  int ties = 0;  // rays whose nearest t is shared by more than one triangle
};

void expectSameAsBruteForce(const std::vector<glm::dvec3>& soup, const Bvh& bvh,
                            const std::vector<RayCase>& rays, Tally& tally) {
  for (const RayCase& ray : rays) {
    const BvhHit expected =
        intersectBruteForce(soup, ray.origin, ray.direction, ray.tMin, ray.tMax);
    const BvhHit actual = traverseBvh(bvh, soup, ray.origin, ray.direction, ray.tMin, ray.tMax);
    ASSERT_EQ(actual.triangle, expected.triangle)
        << "origin (" << ray.origin.x << ", " << ray.origin.y << ", " << ray.origin.z
        << ") direction (" << ray.direction.x << ", " << ray.direction.y << ", " << ray.direction.z
        << ")";
    ASSERT_EQ(std::bit_cast<uint64_t>(actual.hit.t), std::bit_cast<uint64_t>(expected.hit.t));
    ASSERT_EQ(std::bit_cast<uint64_t>(actual.hit.b0), std::bit_cast<uint64_t>(expected.hit.b0));
    ASSERT_EQ(std::bit_cast<uint64_t>(actual.hit.b1), std::bit_cast<uint64_t>(expected.hit.b1));
    ASSERT_EQ(std::bit_cast<uint64_t>(actual.hit.b2), std::bit_cast<uint64_t>(expected.hit.b2));
    if (expected.triangle == UINT32_MAX) continue;
    ++tally.hits;
    // Does a later triangle tie with the winner?
    const WatertightRay w = prepareWatertightRay(ray.origin, ray.direction);
    for (size_t t = expected.triangle + 1; t < soup.size() / 3; ++t) {
      RayHit hit;
      if (intersectWatertight(w, soup[3 * t], soup[3 * t + 1], soup[3 * t + 2], ray.tMin, ray.tMax,
                              hit) &&
          hit.t == expected.hit.t) {
        ++tally.ties;
        break;
      }
    }
  }
}

TEST(BvhTraversal, EqualsBruteForceOnRandomSoups) {
  Tally tally;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    for (size_t size : {1, 2, 3, 5, 17, 100, 500, 2000}) {
      std::mt19937_64 rng(seed * 1000 + size);
      const glm::dvec3 centre = seed % 2 ? glm::dvec3(0.0) : glm::dvec3(0.01, -0.02, -0.3);
      const double halfSize = seed % 2 ? 1.0 : 0.05;
      const std::vector<glm::dvec3> soup = makeSoup(rng, size, centre, halfSize);
      const Bvh bvh = buildBvh(soup);
      const size_t rayCount = size >= 500 ? 300 : 600;
      expectSameAsBruteForce(soup, bvh, makeRays(rng, soup, rayCount, centre, halfSize), tally);
      if (HasFatalFailure()) return;
    }
  }
  // The comparison means something only if many rays hit and some tie.
  EXPECT_GT(tally.hits, 5000);
  EXPECT_GT(tally.ties, 50);
}

TEST(BvhTraversal, EqualsBruteForceWithOtherBuildOptions) {
  Tally tally;
  std::mt19937_64 rng(99);
  const std::vector<glm::dvec3> soup = makeSoup(rng, 700, glm::dvec3(0.0), 1.0);
  const std::vector<RayCase> rays = makeRays(rng, soup, 400, glm::dvec3(0.0), 1.0);
  for (const BvhBuildOptions& options :
       {BvhBuildOptions{.bins = 2, .maxLeafSize = 1, .maxSahLeafSize = 1},
        BvhBuildOptions{.bins = 64, .maxLeafSize = 8, .maxSahLeafSize = 32},
        BvhBuildOptions{.bins = 16, .maxLeafSize = 2, .maxSahLeafSize = 16, .maxDepth = 9}}) {
    const Bvh bvh = buildBvh(soup, options);
    expectSameAsBruteForce(soup, bvh, rays, tally);
  }
}

// Hologram rays (spec §1-2): from samples of the z = 0 plane into the fan's cone, toward scenes
// within 1 mm of the plane and 10 m away.
TEST(BvhTraversal, EqualsBruteForceForHologramRaysNearAndFar) {
  Tally tally;
  std::mt19937_64 rng(123);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const auto& [depth, halfSize] : {std::pair{0.0006, 0.0004}, std::pair{10.0, 0.5}}) {
    const glm::dvec3 centre{0.001, -0.002, -depth};
    const std::vector<glm::dvec3> soup = makeSoup(rng, 600, centre, halfSize);
    const Bvh bvh = buildBvh(soup);
    std::vector<RayCase> rays;
    const double sinMax = 0.3;
    for (int r = 0; r < 1500; ++r) {
      const glm::dvec3 origin{0.008 * unit(rng), 0.008 * unit(rng), 0.0};
      const double sx = sinMax * unit(rng), sy = sinMax * unit(rng);
      const glm::dvec3 direction{sx, sy, -std::sqrt(1.0 - sx * sx - sy * sy)};
      rays.push_back({origin, direction, 1e-9, kInf});
    }
    expectSameAsBruteForce(soup, bvh, rays, tally);
  }
  EXPECT_GT(tally.hits, 300);
}

// A 10 cm scene at the frame's origin seen from 20 m to 1 km: the slab test's rounding is then
// far larger than the pad (and so is a float origin's), so only the widening and the double
// offsets keep the traversal conservative; the flat triangles' boxes are as thin as the pad.
TEST(BvhTraversal, EqualsBruteForceForRayOriginsFarFromTheScene) {
  Tally tally;
  std::mt19937_64 rng(321);
  std::uniform_real_distribution<double> weight(0.0, 1.0);
  const std::vector<glm::dvec3> soup = makeSoup(rng, 800, glm::dvec3(0.0), 0.05, false);
  const Bvh bvh = buildBvh(soup);
  std::uniform_int_distribution<size_t> pick(0, soup.size() / 3 - 1);
  std::vector<RayCase> rays;
  for (int r = 0; r < 1500; ++r) {
    // At a vertex or an edge (on the box's surface, where rounding the wrong way would miss),
    // or inside.
    const size_t t = pick(rng);
    double w0 = weight(rng), w1 = weight(rng);
    if (w0 + w1 > 1) w0 = 1 - w0, w1 = 1 - w1;
    if (r % 3 == 0) w0 = double(r % 2), w1 = 0;
    if (r % 3 == 1) w1 = 0;
    const glm::dvec3 target =
        soup[3 * t] + w0 * (soup[3 * t + 1] - soup[3 * t]) + w1 * (soup[3 * t + 2] - soup[3 * t]);
    const glm::dvec3 origin = (20.0 + 980.0 * weight(rng)) * randomUnit(rng);
    rays.push_back({origin, glm::normalize(target - origin), 0.0, kInf});
  }
  expectSameAsBruteForce(soup, bvh, rays, tally);
  EXPECT_GT(tally.hits, 700);
}

TEST(BvhTraversal, EmptySceneMissesEverything) {
  const std::vector<glm::dvec3> none;
  const Bvh bvh = buildBvh(none);
  EXPECT_TRUE(bvh.empty());
  ASSERT_EQ(bvh.nodes.size(), 1u);
  EXPECT_EQ(bvh.nodes[0].count, 0u);
  EXPECT_GT(bvh.nodes[0].minX, bvh.nodes[0].maxX);
  EXPECT_EQ(bvh.sahCost, 0.0);
  EXPECT_EQ(bvh.depth, 0);
  const BvhHit hit = traverseBvh(bvh, none, {0, 0, 0}, {0, 0, -1}, 0.0, kInf);
  EXPECT_EQ(hit.triangle, UINT32_MAX);
  EXPECT_EQ(intersectBruteForce(none, {0, 0, 0}, {0, 0, -1}, 0.0, kInf).triangle, UINT32_MAX);
}

TEST(BvhTraversal, OneTriangleIsHitInsideAndMissedOutside) {
  const std::vector<glm::dvec3> one = {{-1, -1, -2}, {1, -1, -2}, {0, 1, -2}};
  const Bvh bvh = buildBvh(one);
  ASSERT_EQ(bvh.nodes.size(), 1u);
  EXPECT_EQ(bvh.nodes[0].count, 1u);
  EXPECT_EQ(bvh.sahCost, 1.0);
  const BvhHit hit = traverseBvh(bvh, one, {0, 0, 0}, {0, 0, -1}, 0.0, kInf);
  EXPECT_EQ(hit.triangle, 0u);
  EXPECT_EQ(hit.hit.t, 2.0);
  EXPECT_EQ(traverseBvh(bvh, one, {0, 0, 0}, {0, 0, 1}, 0.0, kInf).triangle, UINT32_MAX);
  EXPECT_EQ(traverseBvh(bvh, one, {5, 0, 0}, {0, 0, -1}, 0.0, kInf).triangle, UINT32_MAX);
  EXPECT_EQ(traverseBvh(bvh, one, {0, 0, 0}, {0, 0, -1}, 0.0, 2.0).triangle, UINT32_MAX);
  const BvhHit miss = traverseBvh(bvh, one, {5, 0, 0}, {0, 0, -1}, 0.0, kInf);
  EXPECT_EQ(miss.hit.t, 0.0);  // a miss carries no hit data
}

TEST(BvhTraversal, DuplicateTrianglesTieToTheLowestOriginalIndex) {
  std::vector<glm::dvec3> soup;
  for (int k = 0; k < 40; ++k) {  // 40 copies of one triangle, far ones first
    const double z = k < 20 ? -3.0 : -2.0;
    soup.insert(soup.end(), {{-1, -1, z}, {1, -1, z}, {0, 1, z}});
  }
  const Bvh bvh = buildBvh(soup);
  const BvhHit hit = traverseBvh(bvh, soup, {0, 0, 0}, {0, 0, -1}, 0.0, kInf);
  EXPECT_EQ(hit.triangle, 20u);
  EXPECT_EQ(hit.hit.t, 2.0);
  EXPECT_EQ(traverseBvh(bvh, soup, {0, 0, 0}, {0, 0, -1}, 2.0, kInf).triangle, 0u);
}

// A collinear triangle X (a segment in the plane y = 0) that the ray crosses: the watertight
// test's weights are then rounding noise, and its t lands anywhere along the segment's extent,
// often before the ray even reaches X's box. A triangle Y just in front of the crossing makes
// the difference visible: brute force keeps X's early t; a traversal that clipped the box's
// three-slab interval at Y's t would skip X (cgh/bvh.h explains the kz-slab rule).
TEST(BvhTraversal, CollinearTrianglesWithArbitraryTStillMatchBruteForce) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Tally tally;
  int collinearWins = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const glm::dvec3 p1{-1, 0, -1}, p2{1, 0, -3};
    const glm::dvec3 crossing = p1 + (0.2 + 0.6 * unit(rng)) * (p2 - p1);
    const glm::dvec3 origin{0.01 * unit(rng), 0.3 + 0.01 * unit(rng), 0};
    const glm::dvec3 direction = glm::normalize(crossing - origin);
    const glm::dvec3 q = origin + (glm::length(crossing - origin) - 0.2) * direction;
    const std::vector<glm::dvec3> soup = {q + glm::dvec3(-0.5, -0.5, 0.01),
                                          q + glm::dvec3(0.5, -0.5, 0.01),
                                          q + glm::dvec3(0, 0.7, -0.01),
                                          p1,
                                          p1 + 0.37 * (p2 - p1),
                                          p2};
    const Bvh bvh = buildBvh(soup, {.bins = 16, .maxLeafSize = 1, .maxSahLeafSize = 1});
    ASSERT_EQ(bvh.nodes.size(), 3u);
    expectSameAsBruteForce(soup, bvh, {{origin, direction, 0.0, kInf}}, tally);
    if (HasFatalFailure()) return;
    collinearWins += intersectBruteForce(soup, origin, direction, 0.0, kInf).triangle == 1;
  }
  EXPECT_GT(collinearWins, 20);  // the case the rule is for did occur
}

// --- structure --------------------------------------------------------------------------------

void expectValidTree(const std::vector<glm::dvec3>& soup, const Bvh& bvh,
                     const BvhBuildOptions& options) {
  const size_t triangleCount = soup.size() / 3;
  ASSERT_EQ(bvh.primIndex.size(), triangleCount);
  // primIndex is a permutation: every triangle in exactly one slot.
  std::vector<int> seen(triangleCount, 0);
  for (uint32_t t : bvh.primIndex) {
    ASSERT_LT(t, triangleCount);
    ++seen[t];
  }
  for (size_t t = 0; t < triangleCount; ++t) ASSERT_EQ(seen[t], 1) << "triangle " << t;

  const std::vector<cgh::BvhNode>& nodes = bvh.nodes;
  ASSERT_FALSE(nodes.empty());
  std::vector<int> parentCount(nodes.size(), 0), depth(nodes.size(), 0);
  std::vector<std::pair<uint32_t, uint32_t>> leafRanges;
  int maxDepth = 0;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const cgh::BvhNode& n = nodes[i];
    if (n.count > 0) {
      leafRanges.push_back({n.first, n.count});
      EXPECT_LE(n.count, uint32_t(std::max(options.maxLeafSize, options.maxSahLeafSize)));
      // Leaf bounds hold their triangles, in double, with the pad of bvh.h to spare.
      for (uint32_t k = n.first; k < n.first + n.count; ++k) {
        for (int v = 0; v < 3; ++v) {
          const glm::dvec3 p = soup[3 * size_t(bvh.primIndex[k]) + size_t(v)];
          const double pad = 1e-6 * std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}) + 1e-9;
          ASSERT_LE(double(n.minX), p.x - pad);
          ASSERT_LE(double(n.minY), p.y - pad);
          ASSERT_LE(double(n.minZ), p.z - pad);
          ASSERT_GE(double(n.maxX), p.x + pad);
          ASSERT_GE(double(n.maxY), p.y + pad);
          ASSERT_GE(double(n.maxZ), p.z + pad);
        }
      }
      continue;
    }
    // Inner: a pair of children after the parent, inside its bounds.
    ASSERT_GT(n.first, i) << "node " << i;
    ASSERT_LT(size_t(n.first) + 1, nodes.size());
    for (uint32_t c = n.first; c <= n.first + 1; ++c) {
      ++parentCount[c];
      depth[c] = depth[i] + 1;
      maxDepth = std::max(maxDepth, depth[c]);
      const cgh::BvhNode& child = nodes[c];
      EXPECT_GE(child.minX, n.minX);
      EXPECT_GE(child.minY, n.minY);
      EXPECT_GE(child.minZ, n.minZ);
      EXPECT_LE(child.maxX, n.maxX);
      EXPECT_LE(child.maxY, n.maxY);
      EXPECT_LE(child.maxZ, n.maxZ);
    }
  }
  EXPECT_EQ(parentCount[0], 0);
  for (size_t i = 1; i < nodes.size(); ++i) ASSERT_EQ(parentCount[i], 1) << "node " << i;
  // Leaves tile [0, triangleCount) without overlap or gap.
  std::sort(leafRanges.begin(), leafRanges.end());
  uint32_t next = 0;
  for (const auto& [first, count] : leafRanges) {
    ASSERT_EQ(first, next);
    next += count;
  }
  EXPECT_EQ(next, triangleCount);
  EXPECT_EQ(nodes.size(), 2 * leafRanges.size() - 1);
  EXPECT_EQ(bvh.depth, maxDepth);
  EXPECT_LE(bvh.depth, options.maxDepth);
  EXPECT_LE(bvh.depth, kBvhStack - 1);
  EXPECT_TRUE(std::isfinite(bvh.sahCost));
  EXPECT_GE(bvh.sahCost, 1.0);
}

TEST(BvhBuild, TreesKeepTheGpuLayoutInvariants) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    for (size_t size : {1, 2, 4, 5, 9, 64, 333, 2000}) {
      std::mt19937_64 rng(seed * 7 + size);
      const std::vector<glm::dvec3> soup = makeSoup(rng, size, {0.0, 0.0, -1.0}, 0.5);
      const BvhBuildOptions options;
      expectValidTree(soup, buildBvh(soup, options), options);
      if (HasFatalFailure()) return;
    }
  }
}

TEST(BvhBuild, CoincidentCentroidsFallBackToMedianSplits) {
  // 1000 copies of one triangle and 1000 triangles spun around one centroid.
  std::vector<glm::dvec3> copies, spun;
  for (int k = 0; k < 1000; ++k) {
    copies.insert(copies.end(), {{0, 0, -1}, {1, 0, -1}, {0, 1, -1}});
    const double a = 0.001 * k;
    const glm::dvec3 u{std::cos(a), std::sin(a), 0}, v{-std::sin(a), std::cos(a), 0};
    const glm::dvec3 c{0, 0, -1};
    spun.insert(spun.end(), {c + u, c - 0.5 * u + v, c - 0.5 * u - v});
  }
  const BvhBuildOptions options;
  for (const auto* soup : {&copies, &spun}) {
    const Bvh bvh = buildBvh(*soup, options);
    expectValidTree(*soup, bvh, options);
    EXPECT_GT(bvh.nodes.size(), 1u);
    const BvhHit hit = traverseBvh(bvh, *soup, {0.1, 0.1, 0}, {0, 0, -1}, 0.0, kInf);
    EXPECT_EQ(hit.triangle,
              intersectBruteForce(*soup, {0.1, 0.1, 0}, {0, 0, -1}, 0.0, kInf).triangle);
  }
}

TEST(BvhBuild, DepthStaysWithinTheGpuStackForAdversarialInput) {
  // Triangles of size ~x at x = 2.5^k, up to 1e35, binned with 2 bins: each split peels off one
  // triangle, a chain of 86 levels unless the build switches to median splits in time.
  std::vector<glm::dvec3> soup;
  for (int k = 0; k < 90; ++k) {
    const double x = std::pow(2.5, k);
    soup.insert(soup.end(), {{x, 0, -1}, {x, x, -1}, {1.3 * x, 0, -1 - x}});
  }
  const BvhBuildOptions options{.bins = 2};
  BvhBuildOptions unlimited = options;
  unlimited.maxDepth = 1000;
  EXPECT_GT(buildBvh(soup, unlimited).depth, kBvhStack);
  const Bvh bvh = buildBvh(soup, options);
  expectValidTree(soup, bvh, options);
  EXPECT_EQ(bvh.depth, kBvhStack - 1);  // the limit was reached, and held
  Tally tally;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<RayCase> rays;
  for (int k = 0; k < 90; ++k) {
    const double x = std::pow(2.5, k);
    rays.push_back({{1.1 * x, 0.25 * x, 0.0}, {0, 0, -1}, 0.0, kInf});           // hits triangle k
    rays.push_back({{0.9 * x, 0.25 * x, -1 - 0.25 * x}, {1, 0, 0}, 0.0, kInf});  // hits triangle k
    const glm::dvec3 tilted{0.1 * unit(rng), 0.1 * unit(rng), -1.0};
    rays.push_back({{1.1 * x, 0.25 * x, 0.0}, glm::normalize(tilted), 0.0, kInf});
  }
  expectSameAsBruteForce(soup, bvh, rays, tally);
  EXPECT_GT(tally.hits, 180);
}

TEST(BvhBuild, SmallDepthLimitIsHonoured) {
  std::mt19937_64 rng(8);
  const std::vector<glm::dvec3> soup = makeSoup(rng, 2000, {0, 0, -1}, 0.5);
  const BvhBuildOptions options{.bins = 16, .maxLeafSize = 4, .maxSahLeafSize = 16, .maxDepth = 9};
  const Bvh bvh = buildBvh(soup, options);
  expectValidTree(soup, bvh, options);
  EXPECT_LE(bvh.depth, 9);
}

TEST(BvhBuild, IsDeterministic) {
  std::mt19937_64 rng(77);
  const std::vector<glm::dvec3> soup = makeSoup(rng, 1500, {0, 0, -1}, 0.5);
  const Bvh first = buildBvh(soup), second = buildBvh(soup);
  ASSERT_EQ(first.nodes.size(), second.nodes.size());
  EXPECT_EQ(std::memcmp(first.nodes.data(), second.nodes.data(),
                        first.nodes.size() * sizeof(cgh::BvhNode)),
            0);
  EXPECT_EQ(first.primIndex, second.primIndex);
  EXPECT_EQ(first.sahCost, second.sahCost);
}

TEST(BvhBuild, SahCostOfASplitSceneIsBelowTheLeafCost) {
  // Two far-apart clusters: the SAH tree must beat one big leaf (cost = triangle count).
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> unit(-0.1, 0.1);
  std::vector<glm::dvec3> soup;
  for (int k = 0; k < 1000; ++k) {
    const glm::dvec3 a =
        glm::dvec3(k < 500 ? -5 : 5, 0, -1) + glm::dvec3(unit(rng), unit(rng), unit(rng));
    soup.insert(soup.end(), {a, a + 0.01 * randomUnit(rng), a + 0.01 * randomUnit(rng)});
  }
  const Bvh bvh = buildBvh(soup);
  EXPECT_LT(bvh.sahCost, 100.0);
  EXPECT_GT(bvh.sahCost, 1.0);
}

}  // namespace
}  // namespace holocast::cgh

// The BVH refit (cgh/bvh.h): refitting to the build's positions reproduces the build bit for
// bit; under deformation the refitted boxes stay conservative, so traversal still equals brute
// force exactly; the SAH ratio tracks the tree's degradation and a rebuild resets it.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <glm/glm.hpp>
#include <limits>
#include <random>
#include <vector>

#include "holocast/cgh/bvh.h"
#include "holocast/cgh/error.h"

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

// A triangle soup in the box centre ± halfSize: ordinary triangles, tiny ones, slivers,
// zero-area ones, axis-aligned flat ones and exact duplicates (vertices sometimes rotated), so
// that rays tie.
std::vector<glm::dvec3> makeSoup(std::mt19937_64& rng, size_t count, const glm::dvec3& centre,
                                 double halfSize) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 9);
  auto point = [&] { return centre + halfSize * glm::dvec3(unit(rng), unit(rng), unit(rng)); };
  std::vector<glm::dvec3> p;
  for (size_t t = 0; t < count; ++t) {
    const glm::dvec3 a = point();
    const int k = (t == 0) ? 0 : kind(rng);
    if (k <= 3) {  // ordinary, up to a tenth of the box
      const double size = 0.1 * halfSize * std::abs(unit(rng));
      p.insert(p.end(), {a, a + size * randomUnit(rng), a + size * randomUnit(rng)});
    } else if (k == 4) {  // tiny
      const double size = 1e-9 * halfSize;
      p.insert(p.end(), {a, a + size * randomUnit(rng), a + size * randomUnit(rng)});
    } else if (k == 5) {  // sliver
      const glm::dvec3 along = 0.3 * halfSize * randomUnit(rng);
      p.insert(p.end(), {a, a + along, a + 0.5 * along + 1e-12 * halfSize * randomUnit(rng)});
    } else if (k == 6) {  // zero area
      p.insert(p.end(), {a, a, a + 0.1 * halfSize * randomUnit(rng)});
    } else if (k == 7) {  // flat in a plane of constant x, y or z
      const int axis = int(t % 3);
      glm::dvec3 b = a + 0.1 * halfSize * randomUnit(rng), c = a + 0.1 * halfSize * randomUnit(rng);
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

// A 2D grid of small triangles in the plane z = -1 (a coherent mesh, as an imported one is).
std::vector<glm::dvec3> makeGrid(int n, double cell) {
  std::vector<glm::dvec3> p;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const glm::dvec3 o{(i - n / 2) * cell, (j - n / 2) * cell, -1.0};
      const glm::dvec3 dx{cell, 0, 0}, dy{0, cell, 0};
      p.insert(p.end(), {o, o + dx, o + dx + dy});
      p.insert(p.end(), {o, o + dx + dy, o + dy});
    }
  }
  return p;
}

uint64_t splitMix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

double hashUnit(uint64_t& state) {  // in [-1, 1)
  state = splitMix(state);
  return double(state >> 11) * 0x1p-52 - 1.0;
}

glm::dvec3 rotate(const glm::dvec3& v, const glm::dvec3& axis, double angle) {  // Rodrigues
  const double c = std::cos(angle), s = std::sin(angle);
  return v * c + glm::cross(axis, v) * s + axis * (glm::dot(axis, v) * (1.0 - c));
}

// Frame `frame` of a deterministic animation of `rest`. Each triangle moves rigidly about its
// lexicographically smallest vertex (so exact duplicates, whatever their vertex order, move
// identically and keep tying): it spins about a random axis (up to `spin` radians per frame) and
// flies off at a random velocity (up to scatter x halfSize per frame and axis); with `spin`,
// every fourth triangle also shrinks to a zero-area point by frame 8. Then the whole scene
// twists about the z axis through `centre`, vertex by vertex (`twist` radians per frame across
// halfSize in z).
std::vector<glm::dvec3> deform(const std::vector<glm::dvec3>& rest, int frame,
                               const glm::dvec3& centre, double halfSize, double scatter,
                               double spin = 0.3, double twist = 0.05) {
  std::vector<glm::dvec3> p(rest.size());
  auto less = [](const glm::dvec3& a, const glm::dvec3& b) {
    return a.x < b.x || (a.x == b.x && (a.y < b.y || (a.y == b.y && a.z < b.z)));
  };
  for (size_t t = 0; t < rest.size() / 3; ++t) {
    const glm::dvec3* v = &rest[3 * t];
    glm::dvec3 pivot = v[0];
    if (less(v[1], pivot)) pivot = v[1];
    if (less(v[2], pivot)) pivot = v[2];
    uint64_t state = std::bit_cast<uint64_t>(pivot.x) ^ splitMix(std::bit_cast<uint64_t>(pivot.y)) ^
                     splitMix(splitMix(std::bit_cast<uint64_t>(pivot.z)));
    const glm::dvec3 axis = glm::normalize(
        glm::dvec3(hashUnit(state), hashUnit(state), hashUnit(state)) + glm::dvec3(0, 0, 1e-3));
    const glm::dvec3 velocity{hashUnit(state), hashUnit(state), hashUnit(state)};
    const double angle = spin * hashUnit(state) * frame;
    const bool shrinks = spin > 0.0 && (state >> 3) % 4 == 0;
    const double size = shrinks ? std::max(0.0, 1.0 - frame / 8.0) : 1.0;
    const glm::dvec3 offset = scatter * halfSize * double(frame) * velocity;
    for (int k = 0; k < 3; ++k) {
      p[3 * t + k] = pivot + offset + rotate(size * (v[k] - pivot), axis, angle);
    }
  }
  for (glm::dvec3& q : p) {
    const double angle = twist * frame * (q.z - centre.z) / halfSize;
    q = centre + rotate(q - centre, {0, 0, 1}, angle);
  }
  return p;
}

struct RayCase {
  glm::dvec3 origin, direction;
  double tMin, tMax;
};

// Random rays around the scene's current bounding box; half of them aimed at a point of a
// random triangle, so that many hit (and, through duplicates, tie).
std::vector<RayCase> makeRays(std::mt19937_64& rng, const std::vector<glm::dvec3>& p,
                              size_t count) {
  glm::dvec3 lo{kInf}, hi{-kInf};
  for (const glm::dvec3& q : p) lo = glm::min(lo, q), hi = glm::max(hi, q);
  const glm::dvec3 centre = 0.5 * (lo + hi), half = 0.5 * (hi - lo) + 1e-3;
  std::uniform_real_distribution<double> unit(-1.0, 1.0), weight(0.0, 1.0);
  std::uniform_int_distribution<size_t> pick(0, p.size() / 3 - 1);
  std::vector<RayCase> rays;
  for (size_t r = 0; r < count; ++r) {
    RayCase ray;
    ray.origin = centre + 1.5 * half * glm::dvec3(unit(rng), unit(rng), unit(rng));
    if (r % 2 == 0) {
      const size_t t = pick(rng);
      double w0 = weight(rng), w1 = weight(rng);
      if (w0 + w1 > 1) w0 = 1 - w0, w1 = 1 - w1;
      const glm::dvec3 target =
          p[3 * t] + w0 * (p[3 * t + 1] - p[3 * t]) + w1 * (p[3 * t + 2] - p[3 * t]);
      const glm::dvec3 toTarget = target - ray.origin;
      ray.direction = glm::length(toTarget) > 0 ? glm::normalize(toTarget) : randomUnit(rng);
    } else if (r % 7 == 1) {  // axis-aligned: zero direction components
      ray.direction = glm::dvec3(0.0);
      ray.direction[int(r / 7) % 3] = (r % 3 == 0) ? -1.0 : 1.0;
    } else {
      ray.direction = randomUnit(rng);
    }
    ray.tMin = (r % 5 == 3) ? glm::length(half) * weight(rng) : 0.0;
    ray.tMax = (r % 5 == 4) ? 3.0 * glm::length(half) * weight(rng) : kInf;
    rays.push_back(ray);
  }
  return rays;
}

// traverseBvh equals intersectBruteForce bit for bit; returns the number of hits.
int expectSameAsBruteForce(const std::vector<glm::dvec3>& p, const Bvh& bvh,
                           const std::vector<RayCase>& rays) {
  int hits = 0;
  for (const RayCase& ray : rays) {
    const BvhHit expected = intersectBruteForce(p, ray.origin, ray.direction, ray.tMin, ray.tMax);
    const BvhHit actual = traverseBvh(bvh, p, ray.origin, ray.direction, ray.tMin, ray.tMax);
    EXPECT_EQ(actual.triangle, expected.triangle)
        << "origin (" << ray.origin.x << ", " << ray.origin.y << ", " << ray.origin.z
        << ") direction (" << ray.direction.x << ", " << ray.direction.y << ", " << ray.direction.z
        << ")";
    EXPECT_EQ(std::bit_cast<uint64_t>(actual.hit.t), std::bit_cast<uint64_t>(expected.hit.t));
    EXPECT_EQ(std::bit_cast<uint64_t>(actual.hit.b0), std::bit_cast<uint64_t>(expected.hit.b0));
    EXPECT_EQ(std::bit_cast<uint64_t>(actual.hit.b1), std::bit_cast<uint64_t>(expected.hit.b1));
    EXPECT_EQ(std::bit_cast<uint64_t>(actual.hit.b2), std::bit_cast<uint64_t>(expected.hit.b2));
    if (::testing::Test::HasFailure()) return hits;
    hits += expected.triangle != UINT32_MAX;
  }
  return hits;
}

bool sameNodes(const Bvh& a, const Bvh& b) {
  return a.nodes.size() == b.nodes.size() &&
         std::memcmp(a.nodes.data(), b.nodes.data(), a.nodes.size() * sizeof(cgh::BvhNode)) == 0;
}

bool sameTopology(const Bvh& a, const Bvh& b) {
  if (a.nodes.size() != b.nodes.size() || a.primIndex != b.primIndex || a.depth != b.depth) {
    return false;
  }
  for (size_t i = 0; i < a.nodes.size(); ++i) {
    if (a.nodes[i].first != b.nodes[i].first || a.nodes[i].count != b.nodes[i].count) return false;
  }
  return true;
}

// Every leaf's float box holds its triangles' vertices with the pad of bvh.h to spare, and
// every inner node's box holds its children's.
void expectConservativeBoxes(const std::vector<glm::dvec3>& p, const Bvh& bvh) {
  for (size_t i = 0; i < bvh.nodes.size(); ++i) {
    const cgh::BvhNode& n = bvh.nodes[i];
    if (n.count > 0) {
      for (uint32_t k = n.first; k < n.first + n.count; ++k) {
        for (int v = 0; v < 3; ++v) {
          const glm::dvec3 q = p[3 * size_t(bvh.primIndex[k]) + size_t(v)];
          const double pad = 1e-6 * std::max({std::abs(q.x), std::abs(q.y), std::abs(q.z)}) + 1e-9;
          ASSERT_LE(double(n.minX), q.x - pad) << "leaf " << i;
          ASSERT_LE(double(n.minY), q.y - pad) << "leaf " << i;
          ASSERT_LE(double(n.minZ), q.z - pad) << "leaf " << i;
          ASSERT_GE(double(n.maxX), q.x + pad) << "leaf " << i;
          ASSERT_GE(double(n.maxY), q.y + pad) << "leaf " << i;
          ASSERT_GE(double(n.maxZ), q.z + pad) << "leaf " << i;
        }
      }
      continue;
    }
    for (uint32_t c = n.first; c <= n.first + 1; ++c) {
      const cgh::BvhNode& child = bvh.nodes[c];
      ASSERT_GE(child.minX, n.minX) << "node " << i;
      ASSERT_GE(child.minY, n.minY) << "node " << i;
      ASSERT_GE(child.minZ, n.minZ) << "node " << i;
      ASSERT_LE(child.maxX, n.maxX) << "node " << i;
      ASSERT_LE(child.maxY, n.maxY) << "node " << i;
      ASSERT_LE(child.maxZ, n.maxZ) << "node " << i;
    }
  }
}

TEST(BvhRefit, UnchangedPositionsGiveTheBuildsNodesBitForBit) {
  BvhRefitter refitter;  // one scratch across trees of different sizes
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    for (size_t size : {1, 2, 3, 5, 17, 100, 1000, 3000, 40}) {
      std::mt19937_64 rng(seed * 1000 + size);
      const double halfSize = seed % 2 ? 1.0 : 0.002;
      const glm::dvec3 centre = seed % 2 ? glm::dvec3(0.0) : glm::dvec3(0.01, -0.02, -0.3);
      const std::vector<glm::dvec3> soup = makeSoup(rng, size, centre, halfSize);
      for (const BvhBuildOptions& options :
           {BvhBuildOptions{}, BvhBuildOptions{.bins = 2, .maxLeafSize = 1, .maxSahLeafSize = 1},
            BvhBuildOptions{.bins = 16, .maxLeafSize = 2, .maxSahLeafSize = 16, .maxDepth = 6}}) {
        const Bvh built = buildBvh(soup, options);
        EXPECT_EQ(built.refitSahCost, built.sahCost);
        Bvh bvh = built;
        const BvhQuality quality = refitter.refit(bvh, soup);
        ASSERT_TRUE(sameNodes(bvh, built)) << "seed " << seed << " size " << size;
        ASSERT_TRUE(sameTopology(bvh, built));
        EXPECT_EQ(bvh.sahCost, built.sahCost);
        EXPECT_EQ(bvh.refitSahCost, built.sahCost);  // exactly: the same sum in the same order
        EXPECT_EQ(quality.buildCost, built.sahCost);
        EXPECT_EQ(quality.currentCost, built.sahCost);
        EXPECT_EQ(quality.ratio(), 1.0);
        EXPECT_FALSE(quality.needsRebuild());

        // Moved away and back: no state survives a refit but the boxes.
        const std::vector<glm::dvec3> moved = deform(soup, 5, centre, halfSize, 0.2);
        refitBvh(bvh, moved);
        EXPECT_TRUE(sameTopology(bvh, built));
        refitBvh(bvh, soup);
        ASSERT_TRUE(sameNodes(bvh, built));
        EXPECT_EQ(bvh.refitSahCost, built.sahCost);
      }
    }
  }
}

TEST(BvhRefit, DeformedTreesStayConservativeAndTraversalEqualsBruteForce) {
  int hits = 0;
  struct Scene {
    std::vector<glm::dvec3> rest;
    glm::dvec3 centre;
    double halfSize;
  };
  std::mt19937_64 rng(2024);
  std::vector<Scene> scenes;
  scenes.push_back({makeSoup(rng, 1500, glm::dvec3(0.0, 0.0, -1.0), 0.5), {0, 0, -1}, 0.5});
  scenes.push_back({makeSoup(rng, 800, glm::dvec3(0.001, -0.002, -0.0006), 0.0004),
                    {0.001, -0.002, -0.0006},
                    0.0004});
  {
    std::vector<glm::dvec3> grid = makeGrid(24, 0.04);  // 1152 triangles
    scenes.push_back({grid, {0, 0, -1}, 0.5});
  }
  for (const Scene& scene : scenes) {
    const Bvh built = buildBvh(scene.rest);
    Bvh bvh = built;
    BvhRefitter refitter;
    double lastRatio = 1.0;
    for (int frame = 1; frame <= 24; ++frame) {
      const std::vector<glm::dvec3> p =
          deform(scene.rest, frame, scene.centre, scene.halfSize, 0.1);
      const BvhQuality quality = refitter.refit(bvh, p);
      ASSERT_TRUE(sameTopology(bvh, built));
      EXPECT_EQ(bvh.sahCost, built.sahCost);
      EXPECT_EQ(quality.currentCost, bvh.refitSahCost);
      EXPECT_TRUE(std::isfinite(bvh.refitSahCost));
      expectConservativeBoxes(p, bvh);
      if (HasFatalFailure()) return;
      hits += expectSameAsBruteForce(p, bvh, makeRays(rng, p, 300));
      if (HasFailure()) {
        ADD_FAILURE() << "frame " << frame;
        return;
      }
      lastRatio = quality.ratio();
    }
    EXPECT_GT(lastRatio, 2.0);  // the motion did degrade the tree: the test is not trivial
  }
  EXPECT_GT(hits, 5000);
}

TEST(BvhRefit, SahRatioGrowsAsTrianglesScatterAndARebuildResetsIt) {
  const std::vector<glm::dvec3> rest = makeGrid(40, 0.025);  // 3200 triangles, 1 m across
  const glm::dvec3 centre{0, 0, -1};
  Bvh bvh = buildBvh(rest);
  BvhRefitter refitter;
  // Scatter without rebuilding: the ratio grows and crosses the threshold.
  std::vector<double> ratio;
  for (int frame = 0; frame <= 20; ++frame) {
    const std::vector<glm::dvec3> p = deform(rest, frame, centre, 0.5, 0.01, 0.0, 0.0);
    ratio.push_back(refitter.refit(bvh, p).ratio());
    EXPECT_EQ(ratio.back(), bvhQuality(bvh).ratio());
    EXPECT_EQ(bvhNeedsRebuild(bvh), ratio.back() > kBvhRebuildThreshold);
  }
  EXPECT_EQ(ratio[0], 1.0);
  EXPECT_LT(ratio[1], kBvhRebuildThreshold);  // small motion: keep refitting
  for (size_t f = 1; f < ratio.size(); ++f) EXPECT_GT(ratio[f], ratio[f - 1]) << "frame " << f;
  EXPECT_GT(ratio[20], 4.0);
  EXPECT_TRUE(bvhNeedsRebuild(bvh));
  EXPECT_FALSE(bvhNeedsRebuild(bvh, 1e6));

  // The same positions rebuilt: ratio 1 again, and a cheaper tree than the refitted one (both
  // costs are relative to the same root box, that of all the triangles).
  const std::vector<glm::dvec3> last = deform(rest, 20, centre, 0.5, 0.01, 0.0, 0.0);
  const Bvh rebuilt = buildBvh(last);
  EXPECT_EQ(bvhQuality(rebuilt).ratio(), 1.0);
  EXPECT_FALSE(bvhNeedsRebuild(rebuilt));
  EXPECT_LT(rebuilt.sahCost, bvh.refitSahCost / 2.0);

  // The caller's loop: refit every frame, rebuild when asked to.
  bvh = buildBvh(rest);
  int refits = 0, rebuilds = 0;
  for (int frame = 1; frame <= 20; ++frame) {
    const std::vector<glm::dvec3> p = deform(rest, frame, centre, 0.5, 0.01, 0.0, 0.0);
    const BvhQuality quality = refitter.refit(bvh, p);
    ++refits;
    EXPECT_LE(bvhQuality(bvh).ratio(), quality.ratio());
    if (quality.needsRebuild()) {
      bvh = buildBvh(p);
      ++rebuilds;
      EXPECT_EQ(bvhQuality(bvh).ratio(), 1.0);
      EXPECT_EQ(refitter.refit(bvh, p).ratio(), 1.0);  // and refitting it changes nothing
    }
    EXPECT_LE(bvhQuality(bvh).ratio(), kBvhRebuildThreshold);
  }
  EXPECT_EQ(refits, 20);
  EXPECT_GE(rebuilds, 2);
  EXPECT_LT(rebuilds, 20);
}

TEST(BvhRefit, SahRatioIgnoresAUniformScale) {
  // The costs are relative to the root box: scaling the whole scene by 2 (exact in binary)
  // leaves the refitted cost exactly the build's.
  std::mt19937_64 rng(5);
  const std::vector<glm::dvec3> soup = makeSoup(rng, 2000, glm::dvec3(0.1, 0.2, -1.0), 0.5);
  Bvh bvh = buildBvh(soup);
  std::vector<glm::dvec3> scaled = soup;
  for (glm::dvec3& q : scaled) q *= 2.0;
  EXPECT_EQ(refitBvh(bvh, scaled).ratio(), 1.0);
  EXPECT_EQ(bvh.refitSahCost, bvh.sahCost);
}

TEST(BvhRefit, QualityThresholdSemantics) {
  EXPECT_EQ(kBvhRebuildThreshold, 1.3);
  EXPECT_FALSE((BvhQuality{10.0, 13.0}.needsRebuild()));  // exactly 1.3: not above it
  EXPECT_TRUE((BvhQuality{10.0, 13.001}.needsRebuild()));
  EXPECT_FALSE((BvhQuality{10.0, 13.001}.needsRebuild(1.5)));
  EXPECT_FALSE((BvhQuality{10.0, 9.0}.needsRebuild()));  // a refit can also improve the cost
  EXPECT_EQ((BvhQuality{0.0, 0.0}.ratio()), 1.0);        // the empty tree
  EXPECT_FALSE((BvhQuality{0.0, 0.0}.needsRebuild()));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE((BvhQuality{10.0, nan}.needsRebuild()));
  EXPECT_TRUE((BvhQuality{10.0, kInf}.needsRebuild()));
}

TEST(BvhRefit, EmptyTreeRefitIsANoOp) {
  const std::vector<glm::dvec3> none;
  const Bvh built = buildBvh(none);
  Bvh bvh = built;
  const BvhQuality quality = refitBvh(bvh, none);
  EXPECT_TRUE(bvh.empty());
  EXPECT_TRUE(sameNodes(bvh, built));
  ASSERT_EQ(bvh.nodes.size(), 1u);
  EXPECT_GT(bvh.nodes[0].minX, bvh.nodes[0].maxX);  // still the inverted box of bvh.h
  EXPECT_EQ(bvh.sahCost, 0.0);
  EXPECT_EQ(bvh.refitSahCost, 0.0);
  EXPECT_EQ(quality.ratio(), 1.0);
  EXPECT_FALSE(quality.needsRebuild());
  EXPECT_FALSE(bvhNeedsRebuild(bvh));
  EXPECT_EQ(traverseBvh(bvh, none, {0, 0, 0}, {0, 0, -1}, 0.0, kInf).triangle, UINT32_MAX);

  // A refitter that has seen a bigger tree handles the empty one too.
  BvhRefitter refitter;
  std::mt19937_64 rng(3);
  const std::vector<glm::dvec3> soup = makeSoup(rng, 50, glm::dvec3(0.0), 1.0);
  Bvh other = buildBvh(soup);
  refitter.refit(other, soup);
  EXPECT_EQ(refitter.refit(bvh, none).ratio(), 1.0);
  EXPECT_TRUE(sameNodes(bvh, built));
}

TEST(BvhRefit, WrongTriangleCountThrowsAndLeavesTheTree) {
  std::mt19937_64 rng(4);
  const std::vector<glm::dvec3> soup = makeSoup(rng, 30, glm::dvec3(0.0), 1.0);
  const Bvh built = buildBvh(soup);
  Bvh bvh = built;
  const std::vector<glm::dvec3> fewer(soup.begin(), soup.end() - 3);
  EXPECT_THROW(refitBvh(bvh, fewer), Error);
  std::vector<glm::dvec3> more = soup;
  more.insert(more.end(), {glm::dvec3(0.0), glm::dvec3(1.0), glm::dvec3(2.0)});
  EXPECT_THROW(refitBvh(bvh, more), Error);
  EXPECT_THROW(refitBvh(bvh, std::vector<glm::dvec3>{}), Error);
  EXPECT_TRUE(sameNodes(bvh, built));
  Bvh empty = buildBvh(std::vector<glm::dvec3>{});
  EXPECT_THROW(refitBvh(empty, soup), Error);
}

TEST(BvhRefit, NonFinitePositionsDoNotCrash) {
  // Outside the precondition: only "no crash, no out-of-bounds read" is promised (run under a
  // sanitizer to see the latter). An infinite vertex makes the root's cost meaningless, which
  // the quality watch reports as a rebuild.
  std::mt19937_64 rng(6);
  const std::vector<glm::dvec3> soup = makeSoup(rng, 200, glm::dvec3(0.0, 0.0, -1.0), 0.5);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const glm::dvec3& bad : {glm::dvec3(nan, 0, 0), glm::dvec3(kInf, 0, 0),
                                glm::dvec3(-kInf, kInf, nan), glm::dvec3(1e300, -1e300, 0)}) {
    Bvh bvh = buildBvh(soup);
    std::vector<glm::dvec3> p = soup;
    for (size_t k = 0; k < p.size(); k += 37) p[k] = bad;
    const BvhQuality quality = refitBvh(bvh, p);
    if (std::isinf(bad.x)) {
      EXPECT_TRUE(std::isnan(bvh.refitSahCost));
      EXPECT_TRUE(quality.needsRebuild());
    }
    (void)traverseBvh(bvh, p, {0, 0, 0}, {0, 0, -1}, 0.0, kInf);
    refitBvh(bvh, soup);  // and back to finite positions: the build's tree again
    EXPECT_TRUE(sameNodes(bvh, buildBvh(soup)));
  }
  // A flat scene (no extent in z) with an infinite x: the root's area is inf * 0 = NaN.
  const std::vector<glm::dvec3> grid = makeGrid(8, 0.1);
  Bvh bvh = buildBvh(grid);
  std::vector<glm::dvec3> p = grid;
  p[4].x = kInf;
  EXPECT_TRUE(refitBvh(bvh, p).needsRebuild());
  EXPECT_TRUE(std::isnan(bvh.refitSahCost));
}

}  // namespace
}  // namespace holocast::cgh

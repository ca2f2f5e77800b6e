// Bounding volume hierarchy over triangles: binned SAH build (Wald 2007, "On fast Construction
// of SAH-based Bounding Volume Hierarchies"), plain-data layout read directly by the GPU,
// a CPU traversal, and a per-frame refit for animated scenes with a quality watch that says when
// the refitted tree has degraded enough to be rebuilt.
//
// Layout: nodes[0] is the root; an inner node (count == 0) has the children nodes[first] and
// nodes[first+1], always allocated as a consecutive pair at indices greater than the parent's.
// Parents come before children, so a refit is one reverse loop:
//   for (i = nodes.size(); i-- > 0;) nodes[i] = leaf ? bounds(its triangles)
//                                                    : union(nodes[first], nodes[first+1]);
// A leaf (count > 0) covers the leaf-order slots [first, first+count); slot k holds the original
// triangle primIndex[k] (the GPU's triangle arrays are stored in slot order). Every triangle is in
// exactly one leaf, and the leaves tile [0, triangleCount) in order of their `first`.
//
// Empty tree (zero triangles): primIndex is empty and nodes holds one node, {first 0, count 0,
// min = +inf, max = -inf}. It looks like an inner node and no slab test can be relied on to
// reject an inverted box (min/max-style slab tests turn it into the whole space), so every
// traversal must test the triangle count first (Bvh::empty(), HologramParams::triangleCount)
// and report a miss without reading nodes[]. Nothing else in a built tree has count == 0 and no
// children.
//
// Depth: no leaf is deeper than BvhBuildOptions::maxDepth (default kBvhStack - 1 edges from
// the root): the build switches from SAH to median splits when the SAH would go too deep. So a
// stack traversal that pushes the root and then both children of each inner node (at most
// depth + 1 entries) never needs more than kBvhStack entries. Bvh::depth reports the actual
// depth.
//
// Bounds and why a float box test is safe. Node bounds are computed in double from the
// triangles' vertices, padded per axis by pad = 1e-6 * m + 1e-9 metres (m = the largest |coord|
// of the node's double box), then rounded outward to float (std::nextafter toward -inf/+inf),
// so the float box contains the padded double box. Triangles are tested in double; boxes in float
// (u = 2^-24 below), against the ray with its inverse direction rounded once to float:
//  - Relative errors in t: the direction's rounding (at distance t the float ray is off
//    laterally by about t·6e-8 = t·u, which along each axis is crossing the slab plane at
//    t(1 ± u)), and the slab arithmetic's own rounding. traverseBvh widens every slab interval by
//    the relative 2^-21 = 8u (Ize 2013, "Robust BVH Ray Traversal"), which covers them. It forms
//    the offsets box - origin in double and rounds them once, so it has no other error: it is
//    conservative for every ray origin.
//  - The origin's rounding, for a traversal that subtracts a float-rounded origin (the GPU's):
//    a shift of at most u·|o_i| per axis, the same for every t; testing the shifted ray against
//    the box is testing the double ray against the box shifted back, so the pad covers it
//    whenever u·|o| <= 1e-6·m + 1e-9, i.e. for |o| up to about 16·m + 16 mm. Hologram rays start
//    in the hologram's aperture and reach a point P of the scene at an angle of at most θmax from
//    -Z, so |o| <= |P| (1 + tan θmax) <= sqrt(3)·m·(1 + tan θmax): inside the bound for every
//    θmax below about 80°. Ray origins far from the scene (|o| >> m, e.g. a 1 mm object at the
//    frame's origin seen from 1 m) are not covered there: the pad would have to grow with |o|.
//
// What the traversal tests, so that it returns exactly what brute force returns: (1) the ray's
// line meets the box (the three widened slab intervals overlap, for any t), and (2) the box's
// slab along the watertight test's axis kz meets [tMin, best t] (closed: a tie is visited).
// (1) holds for every triangle that the double test accepts: its sign tests accept only a line
// that passes within a few double ulps of the triangle, far inside the pad. (2) holds because
// the double test's t = (U·Az + V·Bz + W·Cz)/det, with U, V, W of one sign, is a convex
// combination of where the ray crosses the vertices' kz planes. The usual test, "the three-slab
// interval meets [tMin, best t]", is NOT enough: for a zero-area or edge-on triangle the weights
// U, V, W are rounding noise and t lands anywhere in the kz interval, possibly before the line
// enters the box; the kz slab is the thinnest in t, so (2) culls almost as much.
//
// Refit (refitBvh, BvhRefitter): the same topology (nodes' first/count, primIndex, depth) with
// every node's bounds recomputed from new vertex positions, exactly as the build computes them
// (double box, the pad above, outward rounding to float), so everything above holds for a
// refitted tree as for a built one: traversal still equals brute force bit for bit, whatever
// the motion. Only the speed suffers: boxes of triangles that have moved apart grow and overlap.
// The SAH cost of the current boxes (Bvh::refitSahCost) against the one at build (Bvh::sahCost)
// measures that; bvhNeedsRebuild compares their ratio with a threshold. The hologram does not
// depend on whether a tree was refitted or rebuilt, only the time it takes.
//
// Preconditions: finite coordinates with |coord| < 3e38 (float range); ray directions non-zero
// (unit in the engine). Thread safety: buildBvh and the queries are pure; a built Bvh can be
// queried from many threads at once. refitBvh writes the Bvh in place: no query of that Bvh may
// run during a refit (one frame's refit before that frame's queries).
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <vector>

#include "holocast/cgh/ray_triangle.h"

namespace holocast::cgh {

// Entries of a stack traversal (the CPU's and the shaders' HC_BVH_STACK, checked equal in
// gpu/hologram_pass.cpp): buildBvh keeps every leaf shallower.
constexpr int kBvhStack = 64;

// One node: count == 0 -> inner node with children first, first + 1; else a leaf over
// primitives [first, first + count) of primIndex. Float boxes, rounded outward (above). The GPU
// passes upload these as their own std430 node type (gpu/shared_types.h), whose layout
// gpu/hologram_pass.cpp checks against this one.
struct BvhNode {
  float minX, minY, minZ;
  uint32_t first;
  float maxX, maxY, maxZ;
  uint32_t count;
};

struct Bvh {
  std::vector<BvhNode> nodes;
  std::vector<uint32_t> primIndex;  // leaf order -> original triangle index
  double sahCost = 0;               // SAH cost of the tree at build (traversal 1, triangle 1),
                                    // areas relative to the root (all 1 if the root has none);
                                    // 0 for the empty tree. A refit leaves it unchanged.
  int depth = 0;                    // edges from the root to the deepest leaf
  double refitSahCost = 0;          // the same cost of the current boxes: equal to sahCost after
                                    // buildBvh, recomputed by every refit

  bool empty() const { return primIndex.empty(); }
};

struct BvhBuildOptions {
  int bins = 16;                    // SAH bins per axis (at least 2)
  int maxLeafSize = 4;              // a node with this many triangles or fewer is always a leaf
  int maxSahLeafSize = 16;          // the SAH may stop early with up to this many triangles
  int maxDepth = kBvhStack - 1;  // deepest leaf allowed (see "Depth" above)
};

// positions: 3 per triangle (SceneGeometry::position). Degenerate triangles are kept (the ray
// test rejects them). Zero triangles give the empty tree described above. Deterministic: the
// same input gives the same tree.
Bvh buildBvh(std::span<const glm::dvec3> positions, const BvhBuildOptions& options = {});

struct BvhHit {
  uint32_t triangle = UINT32_MAX;  // original index; UINT32_MAX = miss
  RayHit hit;
};

// Nearest hit with t in (tMin, tMax); ties in t go to the lowest original triangle index, the
// same rule as brute force and the GPU. The result (triangle, t, barycentrics) is bit-identical
// to intersectBruteForce's. positions must be the array the tree was built from. No allocation.
BvhHit traverseBvh(const Bvh& bvh, std::span<const glm::dvec3> positions, const glm::dvec3& origin,
                   const glm::dvec3& direction, double tMin, double tMax);

// Brute force over all triangles with the same tie rule: the oracle for traverseBvh.
BvhHit intersectBruteForce(std::span<const glm::dvec3> positions, const glm::dvec3& origin,
                           const glm::dvec3& direction, double tMin, double tMax);

// --- refit and quality watch ------------------------------------------------------------------

// Default for bvhNeedsRebuild: rebuild when the refitted tree's SAH cost exceeds 1.3x its cost at
// build. The SAH cost estimates the node visits and triangle tests of a ray through the root, so
// the ratio is roughly the factor by which traversal has slowed, and a rebuild pays once
// (ratio - 1) x (the frame's traversal time) exceeds the build time. A hologram frame casts far
// more rays than the scene has triangles (every sample of the plane casts a fan of rays), so its
// traversal time dwarfs a build, O(n log n) in the triangles, and a degraded tree soon costs more
// than a rebuild: hence a low threshold, where a real-time ray tracer, with about one ray per
// pixel, can afford to let its trees degrade much further. Not 1.0: the SAH is only a proxy for
// traversal time (Aila, Karras, Laine 2013, "On Quality Metrics of Bounding Volume Hierarchies"),
// so a small rise says little, and almost any motion raises it a little, so 1.0 would rebuild
// nearly every frame. 1.3 is a judgement, not a measurement on this engine; a caller that knows
// its frame and build times can pass its own threshold.
inline constexpr double kBvhRebuildThreshold = 1.3;

struct BvhQuality {
  double buildCost = 0;    // Bvh::sahCost
  double currentCost = 0;  // Bvh::refitSahCost
  // currentCost / buildCost: 1 for a tree just built and for the empty tree (buildCost 0);
  // possibly NaN or inf after a refit with non-finite positions. May drop below 1 (motion can
  // also tighten boxes).
  double ratio() const { return buildCost > 0.0 ? currentCost / buildCost : 1.0; }
  // ratio() > threshold, or the ratio is NaN.
  bool needsRebuild(double threshold = kBvhRebuildThreshold) const {
    return !(ratio() <= threshold);
  }
};

inline BvhQuality bvhQuality(const Bvh& bvh) { return {bvh.sahCost, bvh.refitSahCost}; }
inline bool bvhNeedsRebuild(const Bvh& bvh, double threshold = kBvhRebuildThreshold) {
  return bvhQuality(bvh).needsRebuild(threshold);
}

// Refits a tree to new vertex positions in one bottom-up pass (a reverse loop over nodes[]):
// a leaf gets the double box of its triangles, an inner node the union of its children's double
// (unpadded) boxes, and each node is then padded and rounded outward to float exactly as
// buildBvh does. So refitting with the positions the tree was built from gives nodes bit-identical
// to the build's and refitSahCost == sahCost. Updates nodes[] bounds and refitSahCost; nodes'
// first/count, primIndex, depth and sahCost are unchanged. Returns bvhQuality(bvh) afterwards: a
// caller counting refits and rebuilds does
//   if (refitter.refit(bvh, positions).needsRebuild()) { bvh = buildBvh(positions); ++rebuilds; }
//   else { ++refits; }
//
// positions: 3 per triangle in ORIGINAL triangle order, metres (the array layout buildBvh takes;
// SceneGeometry::position), with the same triangle count as at build (positions.size() / 3 ==
// primIndex.size(); otherwise throws holocast::Error, Internal, and leaves bvh unchanged). The
// same triangles, moved: nothing else ties a tree to its geometry. The empty tree stays the empty
// tree (a no-op, refitSahCost 0).
//
// Precondition: finite coordinates (|coord| < 3e38), as for buildBvh; the caller checks them.
// Non-finite positions do not crash or read out of bounds (every index read comes from the
// tree), but the boxes they touch are then meaningless (an infinite vertex makes refitSahCost
// NaN, so needsRebuild() is true; a NaN vertex is silently left out of the boxes), and traversal
// is no longer guaranteed to equal brute force.
//
// Cost: O(nodes), no allocation once the scratch (one double box per node, 48 bytes) has grown to
// the tree's size. Thread safety: a BvhRefitter holds scratch: one refit at a time per refitter;
// refits of different trees with different refitters may run at once.
class BvhRefitter {
 public:
  BvhQuality refit(Bvh& bvh, std::span<const glm::dvec3> positions);

 private:
  std::vector<glm::dvec3> box_;  // 2 per node: lo, hi of its unpadded double box
};

// The simple entry: refits with a temporary BvhRefitter, so it allocates the scratch (48 bytes
// per node) on every call; a per-frame loop should keep a BvhRefitter instead.
BvhQuality refitBvh(Bvh& bvh, std::span<const glm::dvec3> positions);

}  // namespace holocast::cgh

// Binned SAH BVH build, refit and CPU traversal.
// Wald, "On fast Construction of SAH-based Bounding Volume Hierarchies", IEEE RT 2007 (binning);
// Ize, "Robust BVH Ray Traversal", JCGT 2(2), 2013 (widening the float slab interval).
// cgh/bvh.h states the layout, the padding argument and the depth guarantee.
#include "holocast/cgh/bvh.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cfloat>
#include <cmath>
#include <limits>
#include <string>

#include "holocast/cgh/error.h"

#if defined(__SSE2__) && !defined(HOLOCAST_BVH_SCALAR)
#include <emmintrin.h>
#endif

namespace holocast::cgh {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr float kInfinityF = std::numeric_limits<float>::infinity();

// The pad of bvh.h: relative to the node's largest |coord|, plus an absolute floor.
constexpr double kPadRelative = 1e-6;
constexpr double kPadAbsolute = 1e-9;  // metres

// Relative widening of a float slab interval: 2^-21 = 8 float ulps of t, against 3 roundings in
// the slab arithmetic, 1 in the direction and 1 in the widening itself (bvh.h).
constexpr float kWidenUp = 1.0f + 0x1p-21f;
constexpr float kWidenDown = 1.0f - 0x1p-21f;

// Smallest |direction component| used for the reciprocal: keeps 0 * inf = NaN out of the slab
// test, and |1/d| <= 1e30 inside float range.
constexpr double kMinDirection = 1e-30;

struct Box {
  glm::dvec3 lo{kInfinity};
  glm::dvec3 hi{-kInfinity};

  void grow(const glm::dvec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  void grow(const Box& b) {
    lo = glm::min(lo, b.lo);
    hi = glm::max(hi, b.hi);
  }
  bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  // Half the surface area: the SAH only uses ratios.
  double halfArea() const {
    if (empty()) return 0.0;
    const glm::dvec3 e = hi - lo;
    return e.x * e.y + e.y * e.z + e.z * e.x;
  }
};

// Outward rounding of the padded box to float: the largest float <= x (roundDown) and the
// smallest float >= x (roundUp = -roundDown(-x), the float grid being symmetric). This is
// std::nextafter(float(x), -inf) when float(x), the nearest float, lies above x, done on the bits
// and without branches on the data: the refit rounds six coordinates per node, and whether
// float(x) rounded up or down is a coin toss that a branch predictor loses. The step subtracts
// one from the bits of a positive f and adds one to those of a negative f; f = -0 (a tiny
// negative x) steps to -denorm_min (0x80000001), and f = +0 never steps (x >= 0 then). x above
// float range gives FLT_MAX; x below it is clamped to one double ulp below -FLT_MAX, whose nearest
// float -FLT_MAX steps to -inf. NaN passes through (it fails every comparison).
constexpr double kBelowFloatRange = -0x1.fffffe0000001p+127;

[[maybe_unused]] inline float roundDown(double x) {
  x = double(FLT_MAX) < x ? double(FLT_MAX) : x;
  x = kBelowFloatRange > x ? kBelowFloatRange : x;
  const float f = float(x);
  const uint32_t bits = std::bit_cast<uint32_t>(f);
  const uint32_t sign = uint32_t(int32_t(bits) >> 31);  // all ones if f is negative (or -0)
  const uint32_t step = 0u - (sign | 1u);               // -1 (mod 2^32) if not, else +1
  const uint32_t take = 0u - uint32_t(double(f) > x);   // all ones if f is above x
  return std::bit_cast<float>(bits + (step & take));
}

[[maybe_unused]] inline float roundUp(double x) { return -roundDown(-x); }

#if defined(__SSE2__) && !defined(HOLOCAST_BVH_SCALAR)
// roundDown on two lanes with SSE2 (every x86-64): the same operations (minpd/maxpd keep a NaN of
// x as the scalar comparisons do), so the same bits; about half the instructions of the scalar
// code for a node's six coordinates. Returns the two floats in the low lanes.
inline __m128 roundDown2(__m128d x) {
  x = _mm_min_pd(_mm_set1_pd(double(FLT_MAX)), x);  // FLT_MAX < x ? FLT_MAX : x
  x = _mm_max_pd(_mm_set1_pd(kBelowFloatRange), x);
  const __m128 f = _mm_cvtpd_ps(x);
  const __m128d above = _mm_cmpgt_pd(_mm_cvtps_pd(f), x);
  const __m128i take = _mm_castps_si128(
      _mm_shuffle_ps(_mm_castpd_ps(above), _mm_castpd_ps(above), _MM_SHUFFLE(2, 0, 2, 0)));
  const __m128i bits = _mm_castps_si128(f);
  const __m128i sign = _mm_srai_epi32(bits, 31);
  const __m128i step = _mm_sub_epi32(_mm_setzero_si128(), _mm_or_si128(sign, _mm_set1_epi32(1)));
  return _mm_castsi128_ps(_mm_add_epi32(bits, _mm_and_si128(step, take)));
}
#endif

inline void setNodeBounds(BvhNode& node, const Box& box) {
  if (box.empty()) {  // only the empty tree's root
    node.minX = node.minY = node.minZ = kInfinityF;
    node.maxX = node.maxY = node.maxZ = -kInfinityF;
    return;
  }
  const glm::dvec3 m{std::max(std::abs(box.lo.x), std::abs(box.hi.x)),
                     std::max(std::abs(box.lo.y), std::abs(box.hi.y)),
                     std::max(std::abs(box.lo.z), std::abs(box.hi.z))};
  const double pad = kPadRelative * std::max(std::max(m.x, m.y), m.z) + kPadAbsolute;
#if defined(__SSE2__) && !defined(HOLOCAST_BVH_SCALAR)
  // roundUp(hi + pad) = -roundDown(-hi - pad): six roundDowns, two per register.
  const __m128d padding = _mm_set1_pd(pad);
  alignas(16) float r[12];
  _mm_store_ps(r, roundDown2(_mm_sub_pd(_mm_set_pd(box.lo.y, box.lo.x), padding)));
  _mm_store_ps(r + 4, roundDown2(_mm_sub_pd(_mm_set_pd(-box.hi.x, box.lo.z), padding)));
  _mm_store_ps(r + 8, roundDown2(_mm_sub_pd(_mm_set_pd(-box.hi.z, -box.hi.y), padding)));
  node.minX = r[0];
  node.minY = r[1];
  node.minZ = r[4];
  node.maxX = -r[5];
  node.maxY = -r[8];
  node.maxZ = -r[9];
#else
  node.minX = roundDown(box.lo.x - pad);
  node.minY = roundDown(box.lo.y - pad);
  node.minZ = roundDown(box.lo.z - pad);
  node.maxX = roundUp(box.hi.x + pad);
  node.maxY = roundUp(box.hi.y + pad);
  node.maxZ = roundUp(box.hi.z + pad);
#endif
}

// The SAH cost of bvh.h (traversal 1, triangle 1), from each node's unpadded double box:
//   sum over nodes of (half area / the root's half area) x (1 for an inner node, else its count),
// with every ratio 1 if the root has no area (then no node has any). The build and the refit
// compute it with the same operations in the same order, so that a refit to unchanged positions
// gives the build's cost exactly: the sum of halfArea * sahWeight for node nodes.size() - 1 down
// to 0, then sahCostFromSum.
inline double sahWeight(const BvhNode& node) {
  return node.count == 0 ? 1.0 : double(node.count);
}
inline double sahCostFromSum(double weightedAreaSum, double rootArea, size_t nodeCount,
                             size_t triangleCount) {
  if (triangleCount == 0) return 0.0;
  if (rootArea == 0.0) return double((nodeCount - 1) / 2 + triangleCount);  // inner + triangles
  return weightedAreaSum / rootArea;  // NaN if a vertex is infinite (rootArea inf or NaN)
}

// Smallest k with count <= leafSize * 2^k: the levels a median split needs to reach leaves.
int medianLevels(uint32_t count, uint32_t leafSize) {
  int levels = 0;
  for (uint64_t covered = leafSize; covered < count; covered *= 2) ++levels;
  return levels;
}

class Builder {
 public:
  Builder(std::span<const glm::dvec3> positions, const BvhBuildOptions& options)
      : bins_(std::max(options.bins, 2)),
        leafSize_(uint32_t(std::max(options.maxLeafSize, 1))),
        sahLeafSize_(uint32_t(std::max(options.maxSahLeafSize, 1))),
        maxDepth_(std::max(options.maxDepth, 0)) {
    const size_t triangleCount = positions.size() / 3;
    triangleBox_.resize(triangleCount);
    centroid_.resize(triangleCount);
    index_.resize(triangleCount);
    for (size_t t = 0; t < triangleCount; ++t) {
      const glm::dvec3 &a = positions[3 * t], &b = positions[3 * t + 1], &c = positions[3 * t + 2];
      triangleBox_[t].grow(a);
      triangleBox_[t].grow(b);
      triangleBox_[t].grow(c);
      centroid_[t] = (a + b + c) / 3.0;
      index_[t] = uint32_t(t);
    }
    binCount_.resize(size_t(bins_));
    binBox_.resize(size_t(bins_));
    rightArea_.resize(size_t(bins_));
    rightCount_.resize(size_t(bins_));
  }

  Bvh run() {
    Bvh bvh;
    const uint32_t count = uint32_t(index_.size());
    nodes_.reserve(count == 0 ? 1 : 2 * size_t(count) - 1);
    nodeBox_.reserve(nodes_.capacity());
    nodes_.push_back({});
    nodeBox_.push_back({});
    if (count == 0) {
      setNodeBounds(nodes_[0], Box{});  // the empty tree of bvh.h
    } else {
      buildNode(0, 0, count, 0);
    }
    bvh.sahCost = sahCost();
    bvh.refitSahCost = bvh.sahCost;
    bvh.depth = depth_;
    bvh.nodes = std::move(nodes_);
    bvh.primIndex = std::move(index_);
    return bvh;
  }

 private:
  struct Split {
    bool found = false;
    int axis = 0;
    int bin = 0;      // SAH: triangles in bins [0, bin) go left
    double cost = 0;  // A_L N_L + A_R N_R (unnormalised)
  };

  int binOf(double c, double cMin, double extent) const {
    const double x = (c - cMin) / extent * double(bins_);
    if (!(x > 0.0)) return 0;
    if (x >= double(bins_)) return bins_ - 1;
    return int(x);
  }

  // Binned SAH over all three axes (Wald 2007): the cheapest plane between bins.
  Split bestSahSplit(uint32_t begin, uint32_t end, const Box& centroids) {
    Split best;
    for (int axis = 0; axis < 3; ++axis) {
      const double cMin = centroids.lo[axis];
      const double extent = centroids.hi[axis] - centroids.lo[axis];
      if (!(extent > 0.0)) continue;
      std::fill(binCount_.begin(), binCount_.end(), 0u);
      std::fill(binBox_.begin(), binBox_.end(), Box{});
      for (uint32_t k = begin; k < end; ++k) {
        const uint32_t t = index_[k];
        const int bin = binOf(centroid_[t][axis], cMin, extent);
        ++binCount_[size_t(bin)];
        binBox_[size_t(bin)].grow(triangleBox_[t]);
      }
      Box right;
      uint32_t rightCount = 0;
      for (int bin = bins_ - 1; bin > 0; --bin) {
        right.grow(binBox_[size_t(bin)]);
        rightCount += binCount_[size_t(bin)];
        rightArea_[size_t(bin)] = right.halfArea();
        rightCount_[size_t(bin)] = rightCount;
      }
      Box left;
      uint32_t leftCount = 0;
      for (int bin = 1; bin < bins_; ++bin) {
        left.grow(binBox_[size_t(bin - 1)]);
        leftCount += binCount_[size_t(bin - 1)];
        if (leftCount == 0 || rightCount_[size_t(bin)] == 0) continue;
        const double cost = left.halfArea() * double(leftCount) +
                            rightArea_[size_t(bin)] * double(rightCount_[size_t(bin)]);
        if (!best.found || cost < best.cost) best = {true, axis, bin, cost};
      }
    }
    return best;
  }

  // Median split along the largest centroid extent; with coincident centroids, by index order.
  uint32_t medianSplit(uint32_t begin, uint32_t end, const Box& centroids) {
    const uint32_t mid = begin + (end - begin) / 2;
    const glm::dvec3 extent = centroids.hi - centroids.lo;
    int axis = extent.x >= extent.y ? 0 : 1;
    if (extent.z > extent[axis]) axis = 2;
    if (extent[axis] > 0.0) {
      std::nth_element(index_.begin() + begin, index_.begin() + mid, index_.begin() + end,
                       [&](uint32_t p, uint32_t q) {
                         const double cp = centroid_[p][axis], cq = centroid_[q][axis];
                         return cp < cq || (cp == cq && p < q);
                       });
    }
    return mid;
  }

  double unionArea(uint32_t begin, uint32_t end) const {
    Box box;
    for (uint32_t k = begin; k < end; ++k) box.grow(triangleBox_[index_[k]]);
    return box.halfArea();
  }

  void buildNode(uint32_t nodeIndex, uint32_t begin, uint32_t end, int depth) {
    Box box, centroids;
    for (uint32_t k = begin; k < end; ++k) {
      box.grow(triangleBox_[index_[k]]);
      centroids.grow(centroid_[index_[k]]);
    }
    setNodeBounds(nodes_[nodeIndex], box);
    nodeBox_[nodeIndex] = box;
    depth_ = std::max(depth_, depth);

    const uint32_t count = end - begin;
    auto makeLeaf = [&] {
      nodes_[nodeIndex].first = begin;
      nodes_[nodeIndex].count = count;
    };
    if (count <= leafSize_) return makeLeaf();

    // SAH while a median split could still finish within maxDepth from the children; after
    // that, median splits, which need exactly medianLevels more levels.
    const bool sahAllowed = depth + medianLevels(count, leafSize_) < maxDepth_;
    uint32_t mid = 0;
    double splitCost = 0;  // A_L N_L + A_R N_R
    const Split sah = sahAllowed ? bestSahSplit(begin, end, centroids) : Split{};
    if (sah.found) {
      const double cMin = centroids.lo[sah.axis];
      const double extent = centroids.hi[sah.axis] - centroids.lo[sah.axis];
      const auto split = std::partition(
          index_.begin() + begin, index_.begin() + end,
          [&](uint32_t t) { return binOf(centroid_[t][sah.axis], cMin, extent) < sah.bin; });
      mid = uint32_t(split - index_.begin());
      splitCost = sah.cost;
    }
    if (!sah.found || mid == begin || mid == end) {  // coincident centroids, or too deep
      mid = medianSplit(begin, end, centroids);
      splitCost =
          unionArea(begin, mid) * double(mid - begin) + unionArea(mid, end) * double(end - mid);
    }

    // SAH termination (traversal cost 1, triangle cost 1): leaf when 1 + splitCost/A >= count,
    // written without the division so that a zero-area node is handled.
    const double area = box.halfArea();
    if (count <= sahLeafSize_ && area + splitCost >= double(count) * area) return makeLeaf();

    const uint32_t children = uint32_t(nodes_.size());
    nodes_.emplace_back();
    nodes_.emplace_back();
    nodeBox_.emplace_back();
    nodeBox_.emplace_back();
    nodes_[nodeIndex].first = children;
    nodes_[nodeIndex].count = 0;
    buildNode(children, begin, mid, depth + 1);
    buildNode(children + 1, mid, end, depth + 1);
  }

  double sahCost() const {
    double sum = 0;
    for (size_t i = nodes_.size(); i-- > 0;) sum += nodeBox_[i].halfArea() * sahWeight(nodes_[i]);
    return sahCostFromSum(sum, nodeBox_[0].halfArea(), nodes_.size(), index_.size());
  }

  int bins_;
  uint32_t leafSize_, sahLeafSize_;
  int maxDepth_;
  int depth_ = 0;
  std::vector<Box> triangleBox_;
  std::vector<glm::dvec3> centroid_;
  std::vector<uint32_t> index_;  // becomes primIndex
  std::vector<BvhNode> nodes_;
  std::vector<Box> nodeBox_;  // unpadded double bounds, for sahCost
  std::vector<uint32_t> binCount_;
  std::vector<Box> binBox_;
  std::vector<double> rightArea_;
  std::vector<uint32_t> rightCount_;
};

// The ray of the slab test (bvh.h): the double origin, and the inverse direction rounded once to
// float.
struct SlabRay {
  glm::dvec3 origin;
  glm::vec3 inverseDirection;
  int kz = 2;  // the watertight test's axis of largest |direction| (ray_triangle.cpp)
};

SlabRay makeSlabRay(const glm::dvec3& origin, const glm::dvec3& direction, int kz) {
  SlabRay ray;
  ray.origin = origin;
  for (int i = 0; i < 3; ++i) {
    double d = direction[i];
    if (std::abs(d) < kMinDirection) d = std::copysign(kMinDirection, d);
    ray.inverseDirection[i] = float(1.0 / d);
  }
  ray.kz = kz;
  return ray;
}

float widenTowardPlus(float t) { return t * (t >= 0.0f ? kWidenUp : kWidenDown); }
float widenTowardMinus(float t) { return t * (t >= 0.0f ? kWidenDown : kWidenUp); }

// Float slab test, widened (Ize 2013), in two parts:
//  - the ray's LINE meets the box: the three slab intervals overlap, for any t;
//  - the box's kz slab interval meets [tLo, tHi] (closed, so a possible tie at tHi is visited).
// Why not the usual "the three-slab interval meets [tLo, tHi]": the watertight test's t is
// (U*Az + V*Bz + W*Cz)/det with U, V, W of one sign, a convex combination of the distances at
// which the ray crosses the vertices' kz planes, so it always lies in the triangle's kz slab
// interval; but for a zero-area or edge-on triangle the weights are rounding noise, and t can
// be anywhere in that interval, away from where the line actually meets the box. Clipping the
// kz slab alone keeps the traversal exactly equal to brute force for those too; for every other
// triangle it culls almost as much, since the kz slab is the thinnest in t. enter is the widened
// kz entry distance, the bound that the stack's pops compare with the best t.
//
// The offsets box - origin are formed in double and rounded once to float, so that the test has
// only relative errors in t (that rounding, the reciprocal's, the multiplication's and the
// widening's own: 4u), which the 8u widening covers for ANY ray origin. (A GPU that subtracts a
// float-rounded origin adds an absolute error u·|o| that only the pad absorbs: see bvh.h.)
bool hitBox(const BvhNode& n, const SlabRay& ray, double tLo, double tHi, float& enter) {
  const glm::dvec3& o = ray.origin;
  const glm::vec3& inv = ray.inverseDirection;
  const glm::vec3 lo{float(double(n.minX) - o.x), float(double(n.minY) - o.y),
                     float(double(n.minZ) - o.z)};
  const glm::vec3 hi{float(double(n.maxX) - o.x), float(double(n.maxY) - o.y),
                     float(double(n.maxZ) - o.z)};
  const glm::vec3 t0 = lo * inv, t1 = hi * inv;
  const glm::vec3 tNear = glm::min(t0, t1), tFar = glm::max(t0, t1);
  const float lineEnter = widenTowardMinus(std::max({tNear.x, tNear.y, tNear.z}));
  const float lineLeave = widenTowardPlus(std::min({tFar.x, tFar.y, tFar.z}));
  enter = widenTowardMinus(tNear[ray.kz]);
  const float leave = widenTowardPlus(tFar[ray.kz]);
  return lineEnter <= lineLeave && double(enter) <= tHi && double(leave) >= tLo;
}

// The tie rule shared by every path: nearer wins, equal t goes to the lower original index.
bool better(double t, uint32_t triangle, const BvhHit& best) {
  return t < best.hit.t || (t == best.hit.t && triangle < best.triangle);
}

}  // namespace

Bvh buildBvh(std::span<const glm::dvec3> positions, const BvhBuildOptions& options) {
  return Builder(positions, options).run();
}

BvhQuality BvhRefitter::refit(Bvh& bvh, std::span<const glm::dvec3> positions) {
  const size_t triangleCount = positions.size() / 3;
  if (triangleCount != bvh.primIndex.size()) {
    throw Error(ErrorKind::Internal, "refitBvh: " + std::to_string(triangleCount) +
                                         " triangles for a tree built over " +
                                         std::to_string(bvh.primIndex.size()));
  }
  if (bvh.empty()) {  // the empty tree's root has no children to read: nothing to refit
    bvh.refitSahCost = 0.0;
    return bvhQuality(bvh);
  }
  std::vector<BvhNode>& nodes = bvh.nodes;
  if (box_.size() < 2 * nodes.size()) box_.resize(2 * nodes.size());
  glm::dvec3* const box = box_.data();
  double weightedAreaSum = 0;  // the SAH cost's, in the build's order (sahCostFromSum)
  const uint32_t* const primIndex = bvh.primIndex.data();
  const glm::dvec3* const p = positions.data();
  // Children have higher indices than their parent: one reverse pass sees them first. The leaves
  // gather positions through primIndex, which misses the cache when the original triangle order
  // is not spatial, so the vertices of the leaf kPrefetchAhead nodes further on are prefetched.
  constexpr size_t kPrefetchAhead = 8;
  for (size_t i = nodes.size(); i-- > 0;) {
#if defined(__GNUC__)
    if (i >= kPrefetchAhead) {
      const BvhNode& ahead = nodes[i - kPrefetchAhead];
      for (uint32_t k = ahead.first, end = ahead.first + ahead.count; k < end; ++k) {
        const char* v = reinterpret_cast<const char*>(p + 3 * size_t(primIndex[k]));
        __builtin_prefetch(v);
        __builtin_prefetch(v + 3 * sizeof(glm::dvec3) - 1);
      }
    }
#endif
    BvhNode& node = nodes[i];
    Box b;
    if (node.count > 0) {
      // Each triangle's own box, then their union, as the build does (for any coordinates but
      // NaN, min(min(v0, v1), v2) is the build's min(min(min(+inf, v0), v1), v2)).
      for (uint32_t k = node.first, end = node.first + node.count; k < end; ++k) {
        const glm::dvec3* v = p + 3 * size_t(primIndex[k]);
        b.grow(Box{glm::min(glm::min(v[0], v[1]), v[2]), glm::max(glm::max(v[0], v[1]), v[2])});
      }
    } else {
      const size_t a = 2 * size_t(node.first);
      b.lo = glm::min(box[a], box[a + 2]);
      b.hi = glm::max(box[a + 1], box[a + 3]);
    }
    box[2 * i] = b.lo;
    box[2 * i + 1] = b.hi;
    weightedAreaSum += b.halfArea() * sahWeight(node);
    setNodeBounds(node, b);
  }
  bvh.refitSahCost = sahCostFromSum(weightedAreaSum, Box{box[0], box[1]}.halfArea(), nodes.size(),
                                    bvh.primIndex.size());
  return bvhQuality(bvh);
}

BvhQuality refitBvh(Bvh& bvh, std::span<const glm::dvec3> positions) {
  return BvhRefitter().refit(bvh, positions);
}

BvhHit traverseBvh(const Bvh& bvh, std::span<const glm::dvec3> positions, const glm::dvec3& origin,
                   const glm::dvec3& direction, double tMin, double tMax) {
  if (bvh.empty()) return {};

  const WatertightRay ray = prepareWatertightRay(origin, direction);
  const SlabRay slab = makeSlabRay(origin, direction, ray.kz);

  struct Entry {
    uint32_t node;
    float enter;
  };
  std::array<Entry, kBvhStack> stack;
  int size = 0;

  float enter = 0;
  if (!hitBox(bvh.nodes[0], slab, tMin, tMax, enter)) return {};
  BvhHit best;
  best.hit.t = tMax;  // the current limit; reset below if nothing is hit
  uint32_t current = 0;
  for (;;) {
    const BvhNode& node = bvh.nodes[current];
    bool descended = false;
    if (node.count > 0) {
      for (uint32_t k = node.first; k < node.first + node.count; ++k) {
        const uint32_t triangle = bvh.primIndex[k];
        RayHit hit;
        if (intersectWatertight(ray, positions[3 * size_t(triangle)],
                                positions[3 * size_t(triangle) + 1],
                                positions[3 * size_t(triangle) + 2], tMin, tMax, hit) &&
            better(hit.t, triangle, best)) {
          best.triangle = triangle;
          best.hit = hit;
        }
      }
    } else {
      float enterA = 0, enterB = 0;
      const bool hitA = hitBox(bvh.nodes[node.first], slab, tMin, best.hit.t, enterA);
      const bool hitB = hitBox(bvh.nodes[node.first + 1], slab, tMin, best.hit.t, enterB);
      if (hitA && hitB) {
        // Near child first; the far one waits on the stack with its entry distance.
        const bool aFirst = enterA <= enterB;
        if (size == int(stack.size())) {
          // Only a tree deeper than buildBvh makes: stay correct rather than fast.
          return intersectBruteForce(positions, origin, direction, tMin, tMax);
        }
        stack[size++] = {aFirst ? node.first + 1 : node.first, aFirst ? enterB : enterA};
        current = aFirst ? node.first : node.first + 1;
        descended = true;
      } else if (hitA || hitB) {
        current = hitA ? node.first : node.first + 1;
        descended = true;
      }
    }
    if (descended) continue;
    // Pop the next subtree that can still hold a hit at t <= best (ties included).
    bool popped = false;
    while (size > 0) {
      const Entry entry = stack[--size];
      if (double(entry.enter) <= best.hit.t) {
        current = entry.node;
        popped = true;
        break;
      }
    }
    if (!popped) break;
  }
  if (best.triangle == UINT32_MAX) best.hit = RayHit{};
  return best;
}

BvhHit intersectBruteForce(std::span<const glm::dvec3> positions, const glm::dvec3& origin,
                           const glm::dvec3& direction, double tMin, double tMax) {
  BvhHit best;
  best.hit.t = tMax;  // the current limit; reset below if nothing is hit
  const WatertightRay ray = prepareWatertightRay(origin, direction);
  const size_t triangleCount = positions.size() / 3;
  for (size_t t = 0; t < triangleCount; ++t) {
    RayHit hit;
    if (intersectWatertight(ray, positions[3 * t], positions[3 * t + 1], positions[3 * t + 2], tMin,
                            tMax, hit) &&
        better(hit.t, uint32_t(t), best)) {
      best.triangle = uint32_t(t);
      best.hit = hit;
    }
  }
  if (best.triangle == UINT32_MAX) best.hit = RayHit{};
  return best;
}

}  // namespace holocast::cgh

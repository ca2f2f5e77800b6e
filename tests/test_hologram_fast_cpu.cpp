// The fast CPU path (cgh/hologram_fast_cpu.h) against the double reference, for both source
// models of spec §5b: the same rays cast, hit and dropped as near, ‖ΔH‖/‖H‖ ≤ 1e-4 with its
// reciprocals and polynomial cis (spec §9), and, with the reference's arithmetic
// (FastCpuOptions::referenceArithmetic), the reference's field bit for bit: every hit decision,
// t, weight, amplitude, phase and Kahan sum is the reference's.
#include <cmath>
#include <cstdio>
#include <cstring>

#include <gtest/gtest.h>

#include "holocast/cgh/bvh.h"
#include "holocast/cgh/hologram_cpu.h"
#include "holocast/cgh/hologram_fast_cpu.h"
#include "tests/test_support.h"

namespace holocast::test {
namespace {

using cgh::FastCpuOptions;
using cgh::HologramSettings;
using cgh::PhaseField;
using cgh::SceneGeometry;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

HologramSettings smallSettings() {
  HologramSettings s;
  s.width = 20;
  s.height = 12;
  s.pitch = 8e-6;
  s.wavelength = 635e-9;
  s.thetaStep = 0.1 * kDeg;  // N = 45
  s.stride = 1;
  return s;
}

bool sameBytes(const std::vector<std::complex<double>>& a,
               const std::vector<std::complex<double>>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0;
}

struct Outcome {
  cgh::FastCpuHologram fast;
  double error = 0;
};

// Fast (reciprocals, polynomial cis) and fast (the reference's arithmetic) against the
// reference, for the source model of s; returns the first.
Outcome expectMatchesReferenceFor(const SceneGeometry& g, const HologramSettings& s,
                                  FastCpuOptions options = {}) {
  const auto fan = cgh::makeFan(s);
  const cgh::Bvh bvh = cgh::buildBvh(g.position);
  const auto ref = cgh::computeHologramCpu(g, bvh, s, fan);
  Outcome o;
  o.fast = cgh::computeHologramFastCpu(g, bvh, s, fan, {}, options);
  EXPECT_EQ(o.fast.raysCast, ref.raysCast);
  EXPECT_EQ(o.fast.raysHit, ref.raysHit);
  EXPECT_EQ(o.fast.raysNear, ref.raysNear);
  o.error = relativeError(o.fast.field, ref.field);
  EXPECT_LE(o.error, 1e-4);
  // Tighter than spec §9: the fast arithmetic differs from the reference's only by the rounding
  // of its reciprocals and its polynomial cis (about 1e-10 here), while a single hit given
  // another triangle or another phase cell than the reference's (a filter decision gone wrong)
  // moves ‖ΔH‖/‖H‖ of these small holograms by about 1e-3.
  EXPECT_LE(o.error, 1e-9) << "a decision differs from the reference's";
  std::printf("    [fast-cpu] %dx%d stride %d offset %d,%d phase %s source %s: rays hit %llu, "
              "||dH||/||H|| = %.3g, exact fallbacks %llu of %llu tests, filter left %llu tests and %llu "
              "cells to the reference\n",
              s.width, s.height, s.stride, s.offsetA, s.offsetB,
              s.phaseField == PhaseField::Zero ? "zero" : "lattice",
              s.source == cgh::SourceModel::Cell ? "cell" : "hit", (unsigned long long)ref.raysHit, o.error, (unsigned long long)o.fast.exactFallbacks,
              (unsigned long long)o.fast.candidateTests, (unsigned long long)o.fast.filterExactTests,
              (unsigned long long)o.fast.exactCells);
  options.referenceArithmetic = true;
  const auto exact = cgh::computeHologramFastCpu(g, bvh, s, fan, {}, options);
  EXPECT_TRUE(sameBytes(exact.field, ref.field)) << "with the reference's arithmetic the field is the reference's";
  EXPECT_EQ(exact.raysHit, ref.raysHit);
  EXPECT_EQ(exact.raysNear, ref.raysNear);
  return o;
}

// Both source models (spec §5b); for `cell`, cells of several pitches (a cell distance of
// 5 cm: about 11 pitches at Δθ = 0.1°), so that many samples and directions share a cell.
// Returns the outcome of the last (cell).
Outcome expectMatchesReference(const SceneGeometry& g, HologramSettings s, FastCpuOptions options = {}) {
  Outcome o;
  for (cgh::SourceModel model : {cgh::SourceModel::Hit, cgh::SourceModel::Cell}) {
    s.source = model;
    s.cellDistance = model == cgh::SourceModel::Cell ? 0.05 : 0.0;
    SCOPED_TRACE(model == cgh::SourceModel::Cell ? "source cell" : "source hit");
    o = expectMatchesReferenceFor(g, s, options);
  }
  return o;
}

void expectBothPhaseFields(const SceneGeometry& g, HologramSettings s) {
  for (PhaseField field : {PhaseField::Lattice, PhaseField::Zero}) {
    s.phaseField = field;
    SCOPED_TRACE(field == PhaseField::Zero ? "phase field zero" : "phase field lattice");
    Outcome o = expectMatchesReference(g, s);
    EXPECT_GT(o.fast.raysHit, 0u) << "the scene must be seen by the hologram";
  }
}

void addQuad(cgh::GltfBuilder& b, const std::string& name, double width, double height,
             int material, const glm::dvec3& position) {
  auto quad = cgh::makeQuad(name, width, height);
  quad.material = material;
  cgh::NodeData node{name, b.addMesh(quad)};
  node.translation = position;
  b.addNode(node);
}

cgh::GltfBuilder pyramids() {
  cgh::GltfBuilder b;
  cgh::buildPyramidsScene(b);
  return b;
}

TEST(HologramFastCpu, PyramidsMatchReference) {
  expectBothPhaseFields(geometryOf(pyramids()), smallSettings());
}

TEST(HologramFastCpu, StridesAndOffsetsMatchReference) {
  SceneGeometry g = geometryOf(pyramids());
  HologramSettings s = smallSettings();
  s.stride = 3;
  for (auto [a, b] : {std::pair{0, 0}, {1, 2}, {2, 1}}) {
    s.offsetA = a;
    s.offsetB = b;
    SCOPED_TRACE("offset " + std::to_string(a) + "," + std::to_string(b));
    expectBothPhaseFields(g, s);
  }
}

TEST(HologramFastCpu, TiltedPlaneMatchesReference) {
  cgh::GltfBuilder b;
  cgh::NodeData node{"tilted", b.addMesh(cgh::makeQuad("plane", 0.04, 0.04))};
  node.translation = {0.0, 0.0, -0.06};
  node.rotation = glm::angleAxis(30.0 * kDeg, glm::dvec3(0, 1, 0)) *
                  glm::angleAxis(10.0 * kDeg, glm::dvec3(1, 0, 0));
  b.addNode(node);
  expectBothPhaseFields(geometryOf(b), smallSettings());
}

TEST(HologramFastCpu, OccludingPairMatchesReference) {
  cgh::GltfBuilder b;
  int dark = b.addMaterial({"dark", {0.3, 0.3, 0.3, 1.0}, -1});
  int light = b.addMaterial({"light", {1.0, 0.9, 0.8, 1.0}, -1});
  addQuad(b, "front", 0.004, 0.004, light, {-0.0008, 0.0003, -0.05});
  addQuad(b, "back", 0.012, 0.012, dark, {0.0, 0.0, -0.08});
  expectBothPhaseFields(geometryOf(b), smallSettings());
}

TEST(HologramFastCpu, TexturedQuadMatchesReference) {
  cgh::GltfBuilder b;
  cgh::TextureData checker{"checker", 8, 8, {}, false, false};
  std::mt19937 rng(7);
  for (int p = 0; p < 64; ++p) {
    for (int c = 0; c < 3; ++c) checker.rgba.push_back(uint8_t(rng() % 256));
    checker.rgba.push_back(255);
  }
  cgh::TextureData nearest = checker;
  nearest.name = "nearest";
  nearest.nearest = true;
  nearest.clampToEdge = true;
  int bilinearMat = b.addMaterial({"bilinear", {0.9, 1.0, 0.8, 1.0}, b.addTexture(checker)});
  int nearestMat = b.addMaterial({"nearest", {1.0, 1.0, 1.0, 1.0}, b.addTexture(nearest)});
  addQuad(b, "left", 0.006, 0.008, bilinearMat, {-0.003, 0.0, -0.04});
  addQuad(b, "right", 0.006, 0.008, nearestMat, {0.003, 0.0, -0.045});
  SceneGeometry g = geometryOf(b);
  ASSERT_EQ(g.textures.size(), 2u);
  expectBothPhaseFields(g, smallSettings());
}

TEST(HologramFastCpu, PointLitSphereWithNormalsMatchesReference) {
  cgh::GltfBuilder b;
  auto sphere = cgh::makeIcosphere("sphere", 0.003, 2);
  sphere.normals.clear();
  for (auto& p : sphere.positions) sphere.normals.push_back(glm::normalize(p));
  cgh::NodeData ns{"sphere", b.addMesh(sphere)};
  ns.translation = {0.0005, -0.0002, -0.05};
  b.addNode(ns);
  cgh::LightData lamp{"lamp", true, {1.0, 0.8, 0.6}, 4e-4, 0.2};
  cgh::NodeData nl{"lamp"};
  nl.light = b.addLight(lamp);
  nl.translation = {0.006, 0.004, -0.03};
  b.addNode(nl);
  expectBothPhaseFields(geometryOf(b), smallSettings());
}

// spec §3's spot light (its cone edge across a sphere with normals), emission and a transformed
// texture: the fast path shades with the reference's shadingAmplitude.
TEST(HologramFastCpu, SpotLitAndEmissiveSceneMatchesReference) {
  SceneGeometry g = geometryOf(spotAndEmissionBuilder());
  ASSERT_EQ(g.lights.size(), 1u);
  ASSERT_EQ(g.lights[0].type, cgh::LightType::Spot);
  expectBothPhaseFields(g, smallSettings());
}

// Flat triangles under directional light only: the fast path's constant amplitude per (triangle,
// direction), which must carry the emission.
TEST(HologramFastCpu, EmissiveFlatPyramidMatchesReference) {
  cgh::GltfBuilder b;
  auto pyramid = cgh::makePyramid("pyramid", 0.004, 0.002);
  pyramid.material = b.addMaterial({.name = "ember",
                                    .baseColorFactor = {0.2, 0.1, 0.05, 1},
                                    .emissiveFactor = {1.0, 0.4, 0.1},
                                    .emissiveStrength = 2});
  cgh::NodeData node{"pyramid", b.addMesh(pyramid)};
  node.translation = {0.0002, -0.0001, -0.05};
  b.addNode(node);
  expectBothPhaseFields(geometryOf(b), smallSettings());
}

TEST(HologramFastCpu, MeshCrossingThePlaneDropsTheSameNearHits) {
  cgh::GltfBuilder b;
  cgh::NodeData plane{"crossing", b.addMesh(cgh::makeQuad("crossing", 0.02, 0.02))};
  plane.translation = {3.5e-6, 0.0, 0.0};
  plane.rotation = glm::angleAxis(30.0 * kDeg, glm::dvec3(0, 1, 0));
  b.addNode(plane);
  HologramSettings s = smallSettings();
  s.width = 24;
  s.height = 4;
  Outcome o = expectMatchesReference(geometryOf(b), s);
  EXPECT_GT(o.fast.raysNear, 0u);
}

// Edges, vertices and coplanar ties on the rays: pitch 2^-17 m and odd sizes put samples at
// exact multiples of the pitch; the fan (N odd) has the direction (0, 0, -1) and directions with
// one zero sine. A closed pyramid and two coincident quads (equal t everywhere: the lower index
// wins) have all their vertices on multiples of the pitch, so those rays pass exactly through
// edges and vertices (U, V or W exactly 0). The separable evaluation is the reference's
// arithmetic, so it decides these as the reference does without any fallback.
TEST(HologramFastCpu, EdgesVerticesAndTiesOnTheRaysMatchReferenceExactly) {
  const double p = std::ldexp(1.0, -17);
  cgh::GltfBuilder b;
  cgh::NodeData pyramid{"pyramid", b.addMesh(cgh::makePyramid("pyramid", 16 * p, 8 * p))};
  pyramid.translation = {4 * p, -2 * p, -0.03};
  b.addNode(pyramid);
  int red = b.addMaterial({"red", {1.0, 0.2, 0.2, 1.0}, -1});
  int blue = b.addMaterial({"blue", {0.2, 0.2, 1.0, 1.0}, -1});
  addQuad(b, "first", 8 * p, 8 * p, red, {-12 * p, 4 * p, -0.04});
  addQuad(b, "second", 8 * p, 8 * p, blue, {-12 * p, 4 * p, -0.04});
  SceneGeometry g = geometryOf(b);
  HologramSettings s = smallSettings();
  s.pitch = p;
  s.width = 41;
  s.height = 33;
  const auto fan = cgh::makeFan(s);
  ASSERT_EQ(fan.n % 2, 1) << "the fan must have the direction (0, 0, -1)";
  ASSERT_EQ(fan.sines[fan.n / 2], 0.0);
  for (PhaseField field : {PhaseField::Lattice, PhaseField::Zero}) {
    s.phaseField = field;
    Outcome o = expectMatchesReference(g, s);
    EXPECT_GT(o.fast.raysHit, 0u);
    EXPECT_EQ(o.fast.exactFallbacks, 0u);
  }
  // The vertical rays of the pyramid's footprint: every sample inside or on the boundary of the
  // 16p x 16p base (17 x 17 samples) hits, none slips through an edge (watertight).
  HologramSettings one = s;
  one.thetaStep = 4.0 * kDeg;  // N = 1: the single direction (0, 0, -1)
  const auto fan1 = cgh::makeFan(one);
  ASSERT_EQ(fan1.n, 1);
  const cgh::Bvh bvh = cgh::buildBvh(g.position);
  const auto h = cgh::computeHologramFastCpu(g, bvh, one, fan1);
  EXPECT_EQ(h.raysHit, 17u * 17u + 9u * 9u);
}

// Wide fans (λ/2p > 0.7): 1550 nm over 1 µm gives θmax = 50.8°; directions whose dominant axis
// is x or y take the reference's scalar test (exact fallbacks), the others the separable one.
TEST(HologramFastCpu, WideFanFallsBackToTheReferenceTestForOffAxisDirections) {
  cgh::GltfBuilder b;
  addQuad(b, "near", 0.0002, 0.0002, -1, {0.00002, 0.0, -0.0001});
  cgh::NodeData ball{"ball", b.addMesh(cgh::makeIcosphere("ball", 0.00004, 1))};
  ball.translation = {-0.00003, 0.00002, -0.00006};
  b.addNode(ball);
  HologramSettings s = smallSettings();
  s.pitch = 1e-6;
  s.wavelength = 1550e-9;
  s.thetaStep = 4.0 * kDeg;
  s.width = 16;
  s.height = 10;
  for (PhaseField field : {PhaseField::Lattice, PhaseField::Zero}) {
    s.phaseField = field;
    Outcome o = expectMatchesReference(geometryOf(b), s);
    EXPECT_GT(o.fast.exactFallbacks, 0u);
    EXPECT_LT(o.fast.exactFallbacks, o.fast.candidateTests);
  }
}

TEST(HologramFastCpu, ThreadsAndTilesDoNotChangeABit) {
  SceneGeometry g = geometryOf(pyramids());
  HologramSettings s = smallSettings();
  s.width = 45;
  s.height = 21;
  s.stride = 2;
  s.offsetA = 1;
  const cgh::Bvh bvh = cgh::buildBvh(g.position);
  for (cgh::SourceModel model : {cgh::SourceModel::Hit, cgh::SourceModel::Cell}) {
    s.source = model;
    s.cellDistance = model == cgh::SourceModel::Cell ? 0.05 : 0.0;
    const auto fanOfModel = cgh::makeFan(s);
    FastCpuOptions one;
    one.threads = 1;
    const auto a = cgh::computeHologramFastCpu(g, bvh, s, fanOfModel, {}, one);
    for (auto [threads, tw, th] : {std::tuple{3u, 32, 8}, {2u, 7, 5}, {4u, 64, 64}, {2u, 1, 1}, {2u, 256, 3}}) {
      FastCpuOptions o;
      o.threads = threads;
      o.tileWidth = tw;
      o.tileHeight = th;
      const auto c = cgh::computeHologramFastCpu(g, bvh, s, fanOfModel, {}, o);
      EXPECT_TRUE(sameBytes(a.field, c.field))
          << (model == cgh::SourceModel::Cell ? "cell, " : "hit, ") << threads << " threads, tile " << tw << "x" << th;
      EXPECT_EQ(a.raysHit, c.raysHit);
      EXPECT_EQ(a.raysNear, c.raysNear);
    }
  }
}

TEST(HologramFastCpu, EmptySceneCastsTheFanAndHitsNothing) {
  SceneGeometry g;
  HologramSettings s = smallSettings();
  const auto fan = cgh::makeFan(s);
  const cgh::Bvh bvh = cgh::buildBvh(g.position);
  const auto ref = cgh::computeHologramCpu(g, bvh, s, fan);
  const auto h = cgh::computeHologramFastCpu(g, bvh, s, fan);
  EXPECT_EQ(h.raysCast, ref.raysCast);
  EXPECT_EQ(h.raysHit, 0u);
  for (auto& v : h.field) EXPECT_EQ(v, std::complex<double>(0.0));
}

TEST(HologramFastCpu, CisFractionMatchesPolar) {
  double worst = 0;
  for (int k = 0; k < 100000; ++k) {
    const double f = (k + 0.37) / 100000.0;
    const std::complex<double> e = cgh::cisFraction(f);
    worst = std::max(worst, std::abs(e - std::polar(1.0, 6.283185307179586 * f)));
  }
  EXPECT_LT(worst, 1e-13);
}

}  // namespace
}  // namespace holocast::test

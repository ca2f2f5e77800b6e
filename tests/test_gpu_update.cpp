// HologramPass::update: per-frame geometry updates upload only what changed, and a pass that was
// updated to a frame computes the same field, bit for bit, as a fresh pass built from that frame.
// With the validation layer on, like every Vulkan test.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>

#include <glm/gtc/quaternion.hpp>
#include <gtest/gtest.h>

#include "holocast/gpu/hologram_pass.h"
#include "holocast/gpu/shared_types.h"
#include "holocast/cgh/bvh.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/hologram_cpu.h"
#include "tests/vulkan_support.h"

namespace holocast::test {
namespace {

using gpu::GeometryChange;
using gpu::HologramPass;
using gpu::UploadStats;
using cgh::Bvh;
using cgh::HologramSettings;
using cgh::SceneGeometry;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

HologramSettings updateSettings() {
  HologramSettings s;
  s.width = 16;
  s.height = 16;
  s.pitch = 8e-6;
  s.wavelength = 635e-9;
  s.thetaStep = 0.1 * kDeg;  // N = 45: fast on lavapipe, small enough for the CPU reference
  s.stride = 1;
  return s;
}

// A small sphere with vertex normals in front of a tilted quad, lit by a point lamp: small
// enough in the fan that culling matters (a stale culling window would drop hits).
SceneGeometry sceneA() {
  cgh::GltfBuilder b;
  cgh::NodeData ball{"ball", b.addMesh(cgh::makeIcosphere("ball", 0.001, 1))};
  ball.translation = {0.0003, 0.0, -0.1};
  b.addNode(ball);
  cgh::NodeData card{"card", b.addMesh(cgh::makeQuad("card", 0.003, 0.002))};
  card.translation = {-0.001, 0.0005, -0.11};
  card.rotation = glm::angleAxis(25.0 * kDeg, glm::dvec3(0, 1, 0));
  b.addNode(card);
  cgh::NodeData lamp{"lamp"};
  lamp.light = b.addLight({"lamp", true, {1.0, 0.9, 0.8}, 4e-4, 0.0});
  lamp.translation = {0.006, 0.004, -0.05};
  b.addNode(lamp);
  return geometryOf(b);
}

// The same triangles moved rigidly: rotated by R about `centre`, then translated.
SceneGeometry moved(const SceneGeometry& a, const glm::dmat3& R, const glm::dvec3& centre,
                    const glm::dvec3& offset) {
  SceneGeometry b = a;
  b.bounds = {};
  for (auto& p : b.position) {
    p = centre + R * (p - centre) + offset;
    b.bounds.grow(p);
  }
  for (auto& n : b.normal) n = glm::vec3(R * glm::dvec3(n));
  return b;
}

SceneGeometry sceneB(const SceneGeometry& a) {
  glm::dmat3 R =
      glm::mat3_cast(glm::angleAxis(20.0 * kDeg, glm::normalize(glm::dvec3(0.3, 1, 0.2))));
  return moved(a, R, {0.0003, 0.0, -0.1}, {0.0012, -0.0008, 0.01});
}

// The tree of `bvh` refitted to new positions (same topology).
Bvh refitted(Bvh bvh, const std::vector<glm::dvec3>& position) {
  cgh::refitBvh(bvh, position);
  return bvh;
}

bool sameBytes(const gpu::GpuHologram& a, const gpu::GpuHologram& b) {
  return a.field.size() == b.field.size() &&
         std::memcmp(a.field.data(), b.field.data(), a.field.size() * sizeof(a.field[0])) == 0;
}

// The field of a fresh pass over (g, bvh), on its own context.
gpu::GpuHologram freshField(const SceneGeometry& g, const Bvh& bvh, const HologramSettings& s) {
  auto ctx = makeValidatedContext();
  gpu::GpuHologram h;
  {
    HologramPass pass(*ctx, g, bvh);
    h = pass.compute(s, cgh::makeFan(s));
  }
  EXPECT_NO_VALIDATION(*ctx);
  return h;
}

template <class F>
void expectInternalError(F&& f, const char* what) {
  try {
    f();
    ADD_FAILURE() << what << ": no error thrown";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Internal) << what << ": " << e.what();
  }
}

constexpr GeometryChange kMoved{.positions = true, .normals = true, .nodes = true};
constexpr GeometryChange kRebuilt{.topology = true};

TEST(GpuUpdate, RefitFrameMatchesFreshPassAndUploadsOnlyMovingData) {
  const SceneGeometry a = sceneA(), b = sceneB(a);
  const Bvh bvhA = cgh::buildBvh(a.position);
  const Bvh bvhB = refitted(bvhA, b.position);
  const HologramSettings s = updateSettings();
  const auto fan = cgh::makeFan(s);
  const uint64_t n = a.triangleCount();
  ASSERT_GT(n, 0u);
  const gpu::GpuHologram expected = freshField(b, bvhB, s);
  auto ctx = makeValidatedContext();
  {
    HologramPass pass(*ctx, a, bvhA);
    // The float-float variant (no FP64) keeps the positions twice: as pairs and as doubles.
    const uint64_t positionBytes = pass.floatFloat() ? 144 : 72;
    const uint32_t positionBuffers = pass.floatFloat() ? 2 : 1;
    ASSERT_EQ(pass.features().vertexNormals, gpu::sceneFeatures(b).vertexNormals);
    const gpu::GpuHologram first = pass.compute(s, fan);
    const uint64_t before = pass.bytesUploaded();
    UploadStats stats = pass.update(b, bvhB, kMoved);
    EXPECT_EQ(stats.bytes, n * positionBytes + n * sizeof(gpu::TriangleNormals) +
                               bvhB.nodes.size() * sizeof(cgh::BvhNode));
    EXPECT_EQ(stats.bytes, n * (positionBytes + 40) + bvhB.nodes.size() * 32);
    EXPECT_EQ(stats.buffers, 2u + positionBuffers);
    EXPECT_EQ(pass.bytesUploaded(), before + stats.bytes);
    const gpu::GpuHologram second = pass.compute(s, fan);
    EXPECT_TRUE(sameBytes(second, expected)) << "an updated pass must equal a fresh one";
    EXPECT_FALSE(sameBytes(second, first)) << "the frame must have moved in the hologram";
    // The moved frame against the CPU reference: the culling window followed the bounds.
    const auto cpu = cgh::computeHologramCpu(b, cgh::buildBvh(b.position), s, fan);
    EXPECT_GT(cpu.raysHit, 0u);
    EXPECT_EQ(second.raysHit, cpu.raysHit);
    EXPECT_LE(relativeError(second.field, cpu.field), 1e-4);
    // And back to the first frame (the staging buffer is reused): the first field again.
    stats = pass.update(a, bvhA, kMoved);
    EXPECT_EQ(stats.bytes, n * (positionBytes + 40) + bvhA.nodes.size() * 32);
    EXPECT_TRUE(sameBytes(pass.compute(s, fan), first));
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(GpuUpdate, RebuiltFrameMatchesFreshPass) {
  const SceneGeometry a = sceneA(), b = sceneB(a);
  const Bvh bvhA = cgh::buildBvh(a.position);
  const Bvh bvhB = cgh::buildBvh(b.position);
  const HologramSettings s = updateSettings();
  const auto fan = cgh::makeFan(s);
  const uint64_t n = a.triangleCount();
  const gpu::GpuHologram expected = freshField(b, bvhB, s);
  auto ctx = makeValidatedContext();
  {
    HologramPass pass(*ctx, a, bvhA);
    const uint64_t positionBytes = pass.floatFloat() ? 144 : 72;  // float-float: twice
    const gpu::GpuHologram first = pass.compute(s, fan);
    const UploadStats stats = pass.update(b, bvhB, kRebuilt);
    // Positions, normals, the re-sorted static shading and the new nodes; no materials, lights.
    EXPECT_EQ(stats.bytes, n * positionBytes + n * sizeof(gpu::TriangleNormals) +
                               n * sizeof(gpu::TriangleShading) +
                               bvhB.nodes.size() * sizeof(cgh::BvhNode));
    EXPECT_EQ(stats.buffers, pass.floatFloat() ? 5u : 4u);
    EXPECT_EQ(pass.nodeCount(), bvhB.nodes.size());
    const gpu::GpuHologram second = pass.compute(s, fan);
    EXPECT_TRUE(sameBytes(second, expected));
    EXPECT_FALSE(sameBytes(second, first));
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(GpuUpdate, TopologyChangeGrowsAndShrinksTheNodeBuffer) {
  const SceneGeometry a = sceneA();
  const Bvh coarse = cgh::buildBvh(a.position);
  cgh::BvhBuildOptions fine;
  fine.maxLeafSize = 1;
  fine.maxSahLeafSize = 1;
  const Bvh deep = cgh::buildBvh(a.position, fine);
  ASSERT_GT(deep.nodes.size(), coarse.nodes.size());
  ASSERT_NE(deep.primIndex, coarse.primIndex);
  const HologramSettings s = updateSettings();
  const auto fan = cgh::makeFan(s);
  const gpu::GpuHologram expectedDeep = freshField(a, deep, s);
  auto ctx = makeValidatedContext();
  {
    HologramPass pass(*ctx, a, coarse);
    const gpu::GpuHologram first = pass.compute(s, fan);
    pass.update(a, deep, kRebuilt);
    EXPECT_TRUE(sameBytes(pass.compute(s, fan), expectedDeep));
    pass.update(a, coarse, kRebuilt);
    EXPECT_EQ(pass.nodeCount(), coarse.nodes.size());
    EXPECT_TRUE(sameBytes(pass.compute(s, fan), first));
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(GpuUpdate, EmptyChangeUploadsNothing) {
  const SceneGeometry a = sceneA(), b = sceneB(a);
  const Bvh bvhA = cgh::buildBvh(a.position);
  const Bvh bvhB = cgh::buildBvh(b.position);
  const HologramSettings s = updateSettings();
  const auto fan = cgh::makeFan(s);
  auto ctx = makeValidatedContext();
  {
    HologramPass pass(*ctx, a, bvhA);
    const gpu::GpuHologram first = pass.compute(s, fan);
    const uint64_t before = pass.bytesUploaded();
    // Another frame's data with nothing flagged: nothing is read, nothing is sent.
    const UploadStats stats = pass.update(b, bvhB, GeometryChange{});
    EXPECT_EQ(stats.bytes, 0u);
    EXPECT_EQ(stats.buffers, 0u);
    EXPECT_EQ(pass.bytesUploaded(), before);
    EXPECT_TRUE(sameBytes(pass.compute(s, fan), first));
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(GpuUpdate, EachFlagUploadsItsBufferOnly) {
  const SceneGeometry a = sceneA(), b = sceneB(a);
  const Bvh bvhA = cgh::buildBvh(a.position);
  const Bvh bvhB = refitted(bvhA, b.position);
  const uint64_t n = a.triangleCount(), nodes = bvhA.nodes.size(), lights = a.lights.size();
  ASSERT_GT(lights, 0u);
  auto ctx = makeValidatedContext();
  {
    HologramPass pass(*ctx, a, bvhA);
    const uint64_t positionBytes = pass.floatFloat() ? 144 : 72;  // float-float: twice
    // Construction: every buffer (no textures here: no texels).
    EXPECT_EQ(pass.bytesUploaded(), n * positionBytes + n * sizeof(gpu::TriangleNormals) +
                                        n * sizeof(gpu::TriangleShading) + nodes * 32 +
                                        a.materials.size() * sizeof(gpu::MaterialGpu) +
                                        lights * sizeof(gpu::LightGpu));
    struct Case {
      const char* name;
      GeometryChange change;
      uint64_t bytes;
      uint32_t buffers;
    };
    const Case cases[] = {
        {"positions", {.positions = true}, n * positionBytes, pass.floatFloat() ? 2u : 1u},
        {"normals", {.normals = true}, n * 40, 1u},
        {"nodes", {.nodes = true}, nodes * 32, 1u},
        {"lights", {.lights = true}, lights * 48, 1u},
    };
    uint64_t total = pass.bytesUploaded();
    for (const Case& c : cases) {
      SCOPED_TRACE(c.name);
      const UploadStats stats = pass.update(b, bvhB, c.change);
      EXPECT_EQ(stats.bytes, c.bytes);
      EXPECT_EQ(stats.buffers, c.buffers);
      total += c.bytes;
      EXPECT_EQ(pass.bytesUploaded(), total);
    }
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(GpuUpdate, WrongTriangleCountOrTopologyThrows) {
  const SceneGeometry a = sceneA();
  const Bvh bvhA = cgh::buildBvh(a.position);
  SceneGeometry fewer = a;
  const size_t n = a.triangleCount() - 1;
  fewer.position.resize(3 * n);
  fewer.normal.resize(3 * n);
  fewer.texcoord.resize(3 * n);
  fewer.restPosition.resize(3 * n);
  fewer.material.resize(n);
  fewer.phaseId.resize(n);
  fewer.flags.resize(n);
  const Bvh bvhFewer = cgh::buildBvh(fewer.position);
  Bvh permuted = bvhA;
  std::swap(permuted.primIndex[0], permuted.primIndex[1]);
  Bvh extraNode = bvhA;
  extraNode.nodes.push_back(extraNode.nodes.back());
  const HologramSettings s = updateSettings();
  const auto fan = cgh::makeFan(s);
  auto ctx = makeValidatedContext();
  {
    HologramPass pass(*ctx, a, bvhA);
    const gpu::GpuHologram first = pass.compute(s, fan);
    const uint64_t before = pass.bytesUploaded();
    expectInternalError([&] { pass.update(fewer, bvhFewer, kMoved); }, "fewer triangles, moved");
    expectInternalError([&] { pass.update(fewer, bvhFewer, kRebuilt); },
                        "fewer triangles, rebuilt");
    expectInternalError([&] { pass.update(fewer, bvhFewer, GeometryChange{}); },
                        "fewer, no change");
    // A rebuilt tree passed as a refit: another slot order, another node count.
    expectInternalError([&] { pass.update(a, permuted, kMoved); }, "slot order without topology");
    expectInternalError([&] { pass.update(a, extraNode, {.nodes = true}); },
                        "node count without topology");
    // Refused updates leave the pass as it was.
    EXPECT_EQ(pass.bytesUploaded(), before);
    EXPECT_TRUE(sameBytes(pass.compute(s, fan), first));
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(GpuUpdate, NormalsAppearingWidenTheShaderVariant) {
  // The first frame has no vertex normals (the variant without them); the next one has.
  const SceneGeometry withNormals = sceneA();
  SceneGeometry without = withNormals;
  for (auto& nrm : without.normal) nrm = glm::vec3(0.0f);
  for (auto& f : without.flags) f &= ~uint32_t(cgh::kTriangleHasNormals);
  ASSERT_FALSE(gpu::sceneFeatures(without).vertexNormals);
  ASSERT_TRUE(gpu::sceneFeatures(withNormals).vertexNormals);
  const Bvh bvh = cgh::buildBvh(withNormals.position);
  const HologramSettings s = updateSettings();
  const auto fan = cgh::makeFan(s);
  const gpu::GpuHologram expected = freshField(withNormals, bvh, s);
  auto ctx = makeValidatedContext();
  {
    HologramPass pass(*ctx, without, bvh);
    EXPECT_FALSE(pass.features().vertexNormals);
    const gpu::GpuHologram flat = pass.compute(s, fan);
    const UploadStats stats = pass.update(withNormals, bvh, {.normals = true});
    EXPECT_EQ(stats.bytes, withNormals.triangleCount() * sizeof(gpu::TriangleNormals));
    EXPECT_TRUE(pass.features().vertexNormals);
    const gpu::GpuHologram smooth = pass.compute(s, fan);
    EXPECT_TRUE(sameBytes(smooth, expected));
    EXPECT_FALSE(sameBytes(smooth, flat));
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(GpuUpdate, PointLightAppearingWidensTheShaderVariant) {
  const SceneGeometry lit = sceneA();
  SceneGeometry unlit = lit;
  unlit.lights.clear();
  unlit.lights.push_back(cgh::FrameLight{});  // one directional light along -Z
  ASSERT_TRUE(gpu::sceneFeatures(lit).pointLights);
  ASSERT_FALSE(gpu::sceneFeatures(unlit).pointLights);
  const Bvh bvh = cgh::buildBvh(lit.position);
  const HologramSettings s = updateSettings();
  const auto fan = cgh::makeFan(s);
  const gpu::GpuHologram expected = freshField(lit, bvh, s);
  auto ctx = makeValidatedContext();
  {
    HologramPass pass(*ctx, unlit, bvh);
    EXPECT_FALSE(pass.features().pointLights);
    pass.compute(s, fan);
    const UploadStats stats = pass.update(lit, bvh, {.lights = true});
    EXPECT_EQ(stats.bytes, lit.lights.size() * sizeof(gpu::LightGpu));
    EXPECT_TRUE(pass.features().pointLights);
    EXPECT_TRUE(sameBytes(pass.compute(s, fan), expected));
  }
  EXPECT_NO_VALIDATION(*ctx);
}

// A spot light that appears widens the variant, and one that turns (an animated spot's node)
// is uploaded with the lights: both frames equal a fresh pass's bit for bit.
TEST(GpuUpdate, SpotLightAppearingAndTurningMatchesAFreshPass) {
  const SceneGeometry lit = sceneA();
  SceneGeometry unlit = lit;
  unlit.lights = {cgh::FrameLight{}};  // one directional light along -Z
  SceneGeometry spot = lit;
  ASSERT_EQ(spot.lights.size(), 1u);
  cgh::FrameLight& lamp = spot.lights[0];
  lamp.type = cgh::LightType::Spot;
  lamp.direction = glm::normalize(glm::dvec3(0.0003, 0.0, -0.1) - lamp.position);  // at the ball
  lamp.coneScale = 1 / (std::cos(0.01) - std::cos(0.04));
  lamp.coneOffset = -std::cos(0.04) * lamp.coneScale;
  SceneGeometry turned = spot;
  turned.lights[0].direction = glm::normalize(glm::dvec3(-0.001, 0.0005, -0.11) - lamp.position);
  const gpu::SceneFeatures features = gpu::sceneFeatures(spot);
  ASSERT_TRUE(features.spotLights);
  ASSERT_FALSE(features.pointLights);
  const Bvh bvh = cgh::buildBvh(lit.position);
  const HologramSettings s = updateSettings();
  const auto fan = cgh::makeFan(s);
  const gpu::GpuHologram expectedSpot = freshField(spot, bvh, s);
  const gpu::GpuHologram expectedTurned = freshField(turned, bvh, s);
  EXPECT_FALSE(sameBytes(expectedSpot, expectedTurned)) << "the turn must change the field";
  auto ctx = makeValidatedContext();
  {
    HologramPass pass(*ctx, unlit, bvh);
    EXPECT_FALSE(pass.features().spotLights);
    pass.compute(s, fan);
    pass.update(spot, bvh, {.lights = true});
    EXPECT_TRUE(pass.features() == features);
    EXPECT_TRUE(sameBytes(pass.compute(s, fan), expectedSpot));
    const UploadStats stats = pass.update(turned, bvh, {.lights = true});
    EXPECT_EQ(stats.bytes, sizeof(gpu::LightGpu));
    EXPECT_TRUE(sameBytes(pass.compute(s, fan), expectedTurned));
  }
  EXPECT_NO_VALIDATION(*ctx);
}

}  // namespace
}  // namespace holocast::test

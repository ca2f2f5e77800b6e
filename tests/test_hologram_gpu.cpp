// The Vulkan hologram pass against the double CPU reference (spec §9: ‖ΔH‖/‖H‖ ≤ 1e-4), on
// scenes that exercise each part of spec §2–§6, with the validation layer on.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "holocast/anim/scene_posing.h"
#include "holocast/gpu/hologram_pass.h"
#include "holocast/cgh/bvh.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/hologram_cpu.h"
#include "tests/vulkan_support.h"

namespace holocast::test {
namespace {

using cgh::HologramSettings;
using cgh::PhaseField;
using cgh::SceneGeometry;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Every test runs on both exact kernels: they must give the reference's answer.
gpu::HologramKernel gKernel = gpu::HologramKernel::Coherent;

class HologramGpu : public ::testing::TestWithParam<gpu::HologramKernel> {
 protected:
  void SetUp() override { gKernel = GetParam(); }
};

HologramSettings smallSettings() {
  HologramSettings s;
  s.width = 20;
  s.height = 12;
  s.pitch = 8e-6;
  s.wavelength = 635e-9;
  s.thetaStep = 0.1 * kDeg;  // N = 45: small enough for the CPU reference in a test
  s.stride = 1;
  return s;
}

struct Comparison {
  double error = 0;
  uint64_t gpuCast = 0, cpuCast = 0, gpuHit = 0, cpuHit = 0;
  double norm = 0;
};

Comparison compareWithReference(const SceneGeometry& g, const HologramSettings& s,
                                int maxTileRows = 0) {
  auto fan = cgh::makeFan(s);
  cgh::Bvh bvh = cgh::buildBvh(g.position);
  auto cpu = cgh::computeHologramCpu(g, bvh, s, fan);
  auto ctx = makeValidatedContext();
  Comparison c;
  {
    gpu::HologramPass pass(*ctx, g, bvh, gKernel);
    auto gpuField = pass.compute(s, fan, {}, maxTileRows);
    c.error = relativeError(gpuField.field, cpu.field);
    c.gpuCast = gpuField.raysCast;
    c.gpuHit = gpuField.raysHit;
  }
  EXPECT_NO_VALIDATION(*ctx);
  c.cpuCast = cpu.raysCast;
  c.cpuHit = cpu.raysHit;
  for (auto& v : cpu.field) c.norm += std::norm(v);
  return c;
}

// Both phase fields and both source models of spec §5b (cell: the auto cell at the scene's
// distance, so every sample sees each cell along about one ray).
void expectWithinSpec(const SceneGeometry& g, HologramSettings s) {
  s.cellDistance = cgh::cellReferenceDistance(g.bounds);
  for (cgh::SourceModel source : {cgh::SourceModel::Hit, cgh::SourceModel::Cell})
  for (PhaseField field : {PhaseField::Lattice, PhaseField::Zero}) {
    s.phaseField = field;
    s.source = source;
    Comparison c = compareWithReference(g, s);
    SCOPED_TRACE(field == PhaseField::Zero ? "phase field zero" : "phase field lattice");
    SCOPED_TRACE(source == cgh::SourceModel::Cell ? "source cell" : "source hit");
    EXPECT_GT(c.norm, 0.0) << "the scene must be seen by the hologram";
    EXPECT_GT(c.cpuHit, 0u);
    EXPECT_LE(c.error, 1e-4);
    // Culling must be lossless: the same rays hit, fewer (or as many) are cast.
    EXPECT_EQ(c.gpuHit, c.cpuHit);
    EXPECT_LE(c.gpuCast, c.cpuCast);
  }
}

// A quad node of the given size and material at `position` (facing +z, toward the hologram).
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

TEST_P(HologramGpu, PyramidsMatchReference) {
  SceneGeometry g = geometryOf(pyramids());
  expectWithinSpec(g, smallSettings());
}

TEST_P(HologramGpu, SmallObjectCastsOnlyRaysThatCanReachIt) {
  // A 2 mm sphere at 100 mm subtends about a quarter of the fan's width on each axis: the
  // window of directions toward its bounds skips most rays, and none that would hit.
  cgh::GltfBuilder b;
  cgh::NodeData ball{"ball", b.addMesh(cgh::makeIcosphere("ball", 0.001, 1))};
  ball.translation = {0.0003, 0.0, -0.1};
  b.addNode(ball);
  Comparison c = compareWithReference(geometryOf(b), smallSettings());
  EXPECT_LT(c.gpuCast, c.cpuCast / 5);
  EXPECT_EQ(c.gpuHit, c.cpuHit);
  EXPECT_LE(c.error, 1e-4);
}

TEST_P(HologramGpu, StridesAndOffsetsMatchReference) {
  SceneGeometry g = geometryOf(pyramids());
  HologramSettings s = smallSettings();
  s.stride = 3;
  for (auto [a, b] : {std::pair{0, 0}, {1, 2}, {2, 1}}) {
    s.offsetA = a;
    s.offsetB = b;
    SCOPED_TRACE("offset " + std::to_string(a) + "," + std::to_string(b));
    expectWithinSpec(g, s);
  }
}

TEST_P(HologramGpu, TilingDoesNotChangeTheField) {
  SceneGeometry g = geometryOf(pyramids());
  HologramSettings s = smallSettings();
  s.stride = 2;
  auto fan = cgh::makeFan(s);
  cgh::Bvh bvh = cgh::buildBvh(g.position);
  auto ctx = makeValidatedContext();
  {
    gpu::HologramPass pass(*ctx, g, bvh, gKernel);
    auto whole = pass.compute(s, fan);
    auto tiled = pass.compute(s, fan, {}, 3);
    EXPECT_GT(tiled.tiles, 3);
    ASSERT_EQ(whole.field.size(), tiled.field.size());
    EXPECT_EQ(0, std::memcmp(whole.field.data(), tiled.field.data(),
                             whole.field.size() * sizeof(whole.field[0])));
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST_P(HologramGpu, SameInputsGiveIdenticalBytes) {
  SceneGeometry g = geometryOf(pyramids());
  HologramSettings s = smallSettings();
  s.stride = 2;
  auto fan = cgh::makeFan(s);
  cgh::Bvh bvh = cgh::buildBvh(g.position);
  auto ctx = makeValidatedContext();
  {
    gpu::HologramPass first(*ctx, g, bvh, gKernel);
    auto a = first.compute(s, fan);
    gpu::HologramPass second(*ctx, g, bvh, gKernel);
    auto b = second.compute(s, fan);
    ASSERT_EQ(a.field.size(), b.field.size());
    EXPECT_EQ(0, std::memcmp(a.field.data(), b.field.data(), a.field.size() * sizeof(a.field[0])));
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST_P(HologramGpu, TiltedPlaneMatchesReference) {
  cgh::GltfBuilder b;
  int mesh = b.addMesh(cgh::makeQuad("plane", 0.04, 0.04));
  cgh::NodeData node;
  node.name = "tilted";
  node.mesh = mesh;
  node.translation = {0.0, 0.0, -0.06};
  node.rotation = glm::angleAxis(30.0 * kDeg, glm::dvec3(0, 1, 0)) *
                  glm::angleAxis(10.0 * kDeg, glm::dvec3(1, 0, 0));
  b.addNode(node);
  expectWithinSpec(geometryOf(b), smallSettings());
}

TEST_P(HologramGpu, OccludingPairMatchesReference) {
  cgh::GltfBuilder b;
  int dark = b.addMaterial({"dark", {0.3, 0.3, 0.3, 1.0}, -1});
  int light = b.addMaterial({"light", {1.0, 0.9, 0.8, 1.0}, -1});
  addQuad(b, "front", 0.004, 0.004, light, {-0.0008, 0.0003, -0.05});
  addQuad(b, "back", 0.012, 0.012, dark, {0.0, 0.0, -0.08});
  SceneGeometry g = geometryOf(b);
  expectWithinSpec(g, smallSettings());
}

TEST_P(HologramGpu, TexturedQuadMatchesReference) {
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
  EXPECT_TRUE(gpu::sceneFeatures(g).textures);
  expectWithinSpec(g, smallSettings());
}

TEST_P(HologramGpu, PointLitSphereWithNormalsMatchesReference) {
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
  SceneGeometry g = geometryOf(b);
  auto features = gpu::sceneFeatures(g);
  EXPECT_TRUE(features.pointLights);
  EXPECT_TRUE(features.vertexNormals);
  EXPECT_FALSE(features.textures);
  EXPECT_FALSE(features.spotLights);  // scenes without them pay for neither
  EXPECT_FALSE(features.emission);
  expectWithinSpec(g, smallSettings());
}

// spec §4 closed form: an (effectively infinite) plane z = −D facing the hologram, phase zero,
// default light along −Z: every ray hits at t = D / cos, with A = sqrt(ka + kd) = 1, so
// H = Σ s²Δθ² exp(i k t) / t over the fan, the same at every sample.
std::complex<double> closedFormPlane(const HologramSettings& s, const cgh::Fan& fan, double D) {
  std::complex<double> sum = 0;
  const double k = 2 * 3.14159265358979323846 / s.wavelength;
  for (int n = s.offsetB; n < fan.n; n += s.stride)
    for (int m = s.offsetA; m < fan.n; m += s.stride) {
      double q = 1 - fan.sines[m] * fan.sines[m] - fan.sines[n] * fan.sines[n];
      if (q <= 0) continue;
      double t = D / std::sqrt(q);
      sum += std::polar(fan.weight / t, k * t);
    }
  return sum;
}

TEST_P(HologramGpu, InfinitePlaneEqualsClosedFormFanSum) {
  const double D = 0.1;
  cgh::GltfBuilder b;
  cgh::NodeData plane{"plane", b.addMesh(cgh::makeQuad("plane", 1.0, 1.0))};
  plane.translation = {0.0, 0.0, -D};
  b.addNode(plane);
  SceneGeometry g = geometryOf(b);
  HologramSettings s = smallSettings();
  s.phaseField = PhaseField::Zero;
  for (int stride : {1, 4}) {
    s.stride = stride;
    s.offsetA = stride - 1;
    s.offsetB = 0;
    auto fan = cgh::makeFan(s);
    const std::complex<double> expected = closedFormPlane(s, fan, D);
    cgh::Bvh bvh = cgh::buildBvh(g.position);
    auto cpu = cgh::computeHologramCpu(g, bvh, s, fan);
    auto ctx = makeValidatedContext();
    {
      gpu::HologramPass pass(*ctx, g, bvh, gKernel);
      auto gpuField = pass.compute(s, fan);
      for (size_t k = 0; k < cpu.field.size(); ++k) {
        ASSERT_LE(std::abs(cpu.field[k] - expected), 1e-9 * std::abs(expected)) << "sample " << k;
        std::complex<double> v(gpuField.field[k].real(), gpuField.field[k].imag());
        ASSERT_LE(std::abs(v - expected), 1e-5 * std::abs(expected)) << "sample " << k;
      }
    }
    EXPECT_NO_VALIDATION(*ctx);
  }
}

TEST_P(HologramGpu, MeshCrossingThePlaneDropsHitsWithinAWavelength) {
  // A plane tilted 30° that crosses z = 0 at x = 3.5 µm: the samples at x = 4 µm see it
  // 0.29 µm away (within a wavelength: dropped and counted), samples further right see it as
  // usual, samples left of the line have it behind them; nothing is inf or NaN.
  cgh::GltfBuilder b;
  cgh::NodeData plane{"crossing", b.addMesh(cgh::makeQuad("crossing", 0.02, 0.02))};
  plane.translation = {3.5e-6, 0.0, 0.0};
  plane.rotation = glm::angleAxis(30.0 * kDeg, glm::dvec3(0, 1, 0));
  b.addNode(plane);
  SceneGeometry g = geometryOf(b);
  ASSERT_GT(g.bounds.max.z, 0.0);
  HologramSettings s = smallSettings();
  s.width = 24;
  s.height = 4;
  auto fan = cgh::makeFan(s);
  cgh::Bvh bvh = cgh::buildBvh(g.position);
  auto cpu = cgh::computeHologramCpu(g, bvh, s, fan);
  EXPECT_GT(cpu.raysNear, 0u);
  auto ctx = makeValidatedContext();
  {
    gpu::HologramPass pass(*ctx, g, bvh, gKernel);
    auto h = pass.compute(s, fan);
    EXPECT_EQ(h.raysNear, cpu.raysNear);
    EXPECT_EQ(h.raysHit, cpu.raysHit);
    for (auto& v : h.field) ASSERT_TRUE(std::isfinite(v.real()) && std::isfinite(v.imag()));
    EXPECT_LE(relativeError(h.field, cpu.field), 1e-4);
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST_P(HologramGpu, HologramBeyondTheStorageBufferRangeIsComputedInTiles) {
  // 4096 x 1024 samples of 40-byte accumulators (168 MB) exceed lavapipe's 128 MiB storage
  // buffer range: the pass must band the rows, not refuse (and not trip the validation layer).
  cgh::GltfBuilder b;
  cgh::NodeData ball{"ball", b.addMesh(cgh::makeIcosphere("ball", 0.0002, 1))};
  ball.translation = {0.01, 0.003, -0.02};
  b.addNode(ball);
  SceneGeometry g = geometryOf(b);
  HologramSettings s = smallSettings();
  s.width = 4096;
  s.height = 1024;
  s.thetaStep = 0.2 * kDeg;
  auto fan = cgh::makeFan(s);
  cgh::Bvh bvh = cgh::buildBvh(g.position);
  auto ctx = makeValidatedContext();
  ASSERT_LT(ctx->info().maxStorageBufferRange, uint64_t(s.width) * s.height * 40);
  {
    gpu::HologramPass pass(*ctx, g, bvh, gKernel);
    auto h = pass.compute(s, fan);
    EXPECT_GT(h.tiles, 1);
    EXPECT_GT(h.raysHit, 0u);
    // Spot checks against the reference where the ball is seen (x ≈ 9.2–10.8 mm, y ≈ 2.2–3.8 mm:
    // rows 36–236) and in rows that must stay zero.
    double diff = 0, norm = 0;
    for (int j : {0, 100, 136, 200, 700, 1023})
      for (int i = 3100; i < 3500; i += 5) {
        std::complex<double> ref = cgh::hologramSampleCpu(g, bvh, s, fan, i, j);
        std::complex<float> v = h.field[size_t(j) * s.width + i];
        diff += std::norm(std::complex<double>(v.real(), v.imag()) - ref);
        norm += std::norm(ref);
      }
    ASSERT_GT(norm, 0.0);
    EXPECT_LE(std::sqrt(diff / norm), 1e-4);
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST_P(HologramGpu, EmptySceneGivesZeroFieldAndCastsNothing) {
  cgh::GltfBuilder b;
  cgh::NodeData empty{"empty"};
  b.addNode(empty);
  SceneGeometry g = geometryOf(b);
  ASSERT_EQ(g.triangleCount(), 0u);
  HologramSettings s = smallSettings();
  auto fan = cgh::makeFan(s);
  cgh::Bvh bvh = cgh::buildBvh(g.position);
  auto ctx = makeValidatedContext();
  {
    gpu::HologramPass pass(*ctx, g, bvh, gKernel);
    auto h = pass.compute(s, fan);
    EXPECT_EQ(h.raysCast, 0u);
    for (auto& v : h.field) ASSERT_EQ(v, std::complex<float>(0, 0));
  }
  EXPECT_NO_VALIDATION(*ctx);
}

// The two exact kernels give the same field (the same double terms in the same order per
// sample), the same counts, and the coherent kernel runs the streaming path (accumulate over a
// stride's offsets, update() of moved geometry) like the per-ray one.
TEST(HologramKernels, CoherentEqualsPerRayInComputeAccumulateAndUpdate) {
  SceneGeometry g = geometryOf(pyramids());
  HologramSettings s = smallSettings();
  s.width = 40;  // several 8x8 tiles, a partial one at the edge
  s.height = 20;
  s.stride = 2;
  auto fan = cgh::makeFan(s);
  cgh::Bvh bvh = cgh::buildBvh(g.position);
  auto ctx = makeValidatedContext();
  {
    gpu::HologramPass perRay(*ctx, g, bvh, gpu::HologramKernel::PerRay);
    gpu::HologramPass coherent(*ctx, g, bvh, gpu::HologramKernel::Coherent);
    auto a = perRay.compute(s, fan);
    auto b = coherent.compute(s, fan, {}, 9);  // bands that cut tiles
    EXPECT_EQ(b.kernel, gpu::HologramKernel::Coherent);
    EXPECT_EQ(a.raysCast, b.raysCast);
    EXPECT_EQ(a.raysHit, b.raysHit);
    EXPECT_EQ(a.raysNear, b.raysNear);
    EXPECT_LE(test::relativeError(b.field, a.field), 1e-6);

    // Streaming: the mean of the 4 offsets, on both kernels.
    gpu::DeviceField fa(*ctx, s.width, s.height), fb(*ctx, s.width, s.height);
    for (int o = 0; o < 4; ++o) {
      HologramSettings so = s;
      so.offsetA = o % 2;
      so.offsetB = o / 2;
      perRay.accumulate(so, fan, fa, o == 0);
      coherent.accumulate(so, fan, fb, o == 0);
    }
    EXPECT_LE(test::relativeError(fb.download(), fa.download()), 1e-6);

    // update(): the geometry moved 1 mm; the coherent pass equals a fresh per-ray pass.
    for (auto& p : g.position) p.x += 1e-3;
    g.bounds.min.x += 1e-3;
    g.bounds.max.x += 1e-3;
    cgh::refitBvh(bvh, g.position);
    gpu::GeometryChange change;
    change.positions = change.nodes = true;
    coherent.update(g, bvh, change);
    gpu::HologramPass fresh(*ctx, g, bvh, gpu::HologramKernel::PerRay);
    auto c = coherent.compute(s, fan);
    auto d = fresh.compute(s, fan);
    EXPECT_EQ(c.raysHit, d.raysHit);
    EXPECT_LE(test::relativeError(c.field, d.field), 1e-6);
  }
  EXPECT_NO_VALIDATION(*ctx);
}

// Without FP64: HOLOCAST_NO_FP64=1 makes the context treat the device as lacking shaderFloat64
// (the feature is not enabled, so a double left in a shader would be a validation error) and
// the pass runs its float-float variant. Set for one scope, then restored.
class NoFp64 {
 public:
  NoFp64() {
    const char* old = std::getenv("HOLOCAST_NO_FP64");
    had_ = old != nullptr;
    if (had_) old_ = old;
    setenv("HOLOCAST_NO_FP64", "1", 1);
  }
  ~NoFp64() {
    if (had_) setenv("HOLOCAST_NO_FP64", old_.c_str(), 1);
    else unsetenv("HOLOCAST_NO_FP64");
  }

 private:
  bool had_ = false;
  std::string old_;
};

// The float-float kernels against the double CPU reference, both source models, on the
// pyramids (rays through shared edges and the apex included) and the textured CesiumMan: the
// field within spec §9's 1e-4, the same rays cast as the fp64 kernel, and the same rays hit
// (a ray that the 48-bit test decides differently from the 53-bit one near a silhouette edge
// would change the count by one: docs/precision.md measures none on these scenes).
TEST_P(HologramGpu, FloatFloatWithoutFp64MatchesReference) {
  struct Case {
    const char* name;
    SceneGeometry geometry;
    int width, height;  // CesiumMan smaller: its CPU reference costs 400 times the triangles
  };
  std::vector<Case> cases;
  cases.push_back({"pyramids", geometryOf(pyramids()), 20, 12});
  {
    // CesiumMan (4.7k textured, skinned triangles) fitted to the fan at 50 mm, as --fit does.
    anim::PlacementOptions placement;
    placement.fitDistance = 0.05;
    placement.fitHalfAngle = cgh::makeFan(smallSettings()).thetaMax;
    cases.push_back({"CesiumMan", anim::buildSceneGeometry(
                                      cgh::importGltf(std::string(HOLOCAST_TEST_DATA) +
                                                          "/gltf-samples/CesiumMan/CesiumMan.glb"),
                                      placement),
                     12, 8});
  }
  for (Case& c : cases) {
    SCOPED_TRACE(c.name);
    HologramSettings s = smallSettings();
    s.width = c.width;
    s.height = c.height;
    s.cellDistance = cgh::cellReferenceDistance(c.geometry.bounds);
    const auto fan = cgh::makeFan(s);
    const cgh::Bvh bvh = cgh::buildBvh(c.geometry.position);
    for (cgh::SourceModel source : {cgh::SourceModel::Hit, cgh::SourceModel::Cell}) {
      SCOPED_TRACE(source == cgh::SourceModel::Cell ? "source cell" : "source hit");
      s.source = source;
      const auto cpu = cgh::computeHologramCpu(c.geometry, bvh, s, fan);
      gpu::GpuHologram fp64;
      {
        auto ctx = makeValidatedContext();
        gpu::HologramPass pass(*ctx, c.geometry, bvh, gKernel);
        fp64 = pass.compute(s, fan);
      }
      NoFp64 off;
      auto ctx = makeValidatedContext();
      EXPECT_FALSE(ctx->info().float64);
      {
        gpu::HologramPass pass(*ctx, c.geometry, bvh, gKernel);
        EXPECT_TRUE(pass.floatFloat());
        EXPECT_THROW(gpu::HologramPass(*ctx, c.geometry, bvh, gKernel, gpu::KernelPrecision::Float64),
                     Error);
        const auto ff = pass.compute(s, fan);
        EXPECT_TRUE(ff.floatFloat);
        const double error = relativeError(ff.field, cpu.field);
        std::printf("  [%s, %s, %s] float-float |dH|/|H| = %.3g against the cpu (fp64 kernel: "
                    "%.3g); rays cast %llu, hit %llu (cpu %llu)\n",
                    c.name, gpu::kernelName(gKernel),
                    source == cgh::SourceModel::Cell ? "cell" : "hit", error,
                    relativeError(fp64.field, cpu.field), (unsigned long long)ff.raysCast,
                    (unsigned long long)ff.raysHit, (unsigned long long)cpu.raysHit);
        EXPECT_GT(cpu.raysHit, 0u);
        EXPECT_LE(error, 1e-4);
        EXPECT_EQ(ff.raysCast, fp64.raysCast);
        EXPECT_EQ(ff.raysHit, cpu.raysHit);
        EXPECT_EQ(ff.raysNear, cpu.raysNear);

        // The streaming path (the float-float resolve): one sub-frame's mean is the field.
        gpu::DeviceField field(*ctx, s.width, s.height);
        pass.accumulate(s, fan, field, true);
        EXPECT_LE(relativeError(field.download(), ff.field), 1e-6);
      }
      EXPECT_NO_VALIDATION(*ctx);
    }
  }
}

// spec §3's spot light (its cone edge across a sphere with normals), emission and a transformed
// texture, on both precisions (fp64, and float-float without FP64) against the reference, for
// both source models and phase fields; prints ‖ΔH‖/‖H‖ of each.
TEST_P(HologramGpu, SpotLitAndEmissiveSceneMatchesReferenceInBothPrecisions) {
  const SceneGeometry g = geometryOf(spotAndEmissionBuilder());
  const gpu::SceneFeatures features = gpu::sceneFeatures(g);
  EXPECT_TRUE(features.spotLights);
  EXPECT_TRUE(features.emission);
  EXPECT_FALSE(features.pointLights);
  EXPECT_TRUE(features.textures);
  HologramSettings s = smallSettings();
  s.cellDistance = cgh::cellReferenceDistance(g.bounds);
  const auto fan = cgh::makeFan(s);
  const cgh::Bvh bvh = cgh::buildBvh(g.position);
  for (cgh::SourceModel source : {cgh::SourceModel::Hit, cgh::SourceModel::Cell})
    for (PhaseField field : {PhaseField::Lattice, PhaseField::Zero}) {
      s.source = source;
      s.phaseField = field;
      const char* sourceName = source == cgh::SourceModel::Cell ? "cell" : "hit";
      const char* fieldName = field == PhaseField::Zero ? "zero" : "lattice";
      SCOPED_TRACE(std::string("source ") + sourceName + ", phase field " + fieldName);
      const auto cpu = cgh::computeHologramCpu(g, bvh, s, fan);
      EXPECT_GT(cpu.raysHit, 0u);
      for (bool floatFloat : {false, true}) {
        std::optional<NoFp64> off;
        if (floatFloat) off.emplace();
        auto ctx = makeValidatedContext();
        {
          gpu::HologramPass pass(*ctx, g, bvh, gKernel);
          EXPECT_EQ(pass.floatFloat(), floatFloat);
          const auto h = pass.compute(s, fan);
          const double error = relativeError(h.field, cpu.field);
          std::printf("  [spot+emission, %s, %s, source %s, phase %s] |dH|/|H| = %.3g\n",
                      gpu::kernelName(gKernel), floatFloat ? "float-float" : "fp64", sourceName,
                      fieldName, error);
          EXPECT_LE(error, 1e-4);
          // Tighter than spec §9: the cone of this spot is narrow (a ≈ 950), and cd·a + b in
          // float would lose about 2e-5 here; the shader's form of it keeps the output's
          // rounding (about 1e-7).
          EXPECT_LE(error, 1e-6);
          EXPECT_EQ(h.raysHit, cpu.raysHit);
        }
        EXPECT_NO_VALIDATION(*ctx);
      }
    }
}

INSTANTIATE_TEST_SUITE_P(Kernels, HologramGpu,
                         ::testing::Values(gpu::HologramKernel::PerRay, gpu::HologramKernel::Coherent),
                         [](const ::testing::TestParamInfo<gpu::HologramKernel>& info) {
                           return info.param == gpu::HologramKernel::PerRay ? std::string("PerRay")
                                                                            : std::string("Coherent");
                         });

}  // namespace
}  // namespace holocast::test

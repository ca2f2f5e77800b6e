// glTF animation (glTF 2.0 §3.11, Appendix C): keyframes read back from the Khronos sample models
// by the test's own small decoder (JSON + buffers), interpolated by the test's own code, and
// composed into world matrices with glm's quaternions; the engine's poses must agree. Also the
// edge cases: clamping, --loop, slerp across a negative dot product, normalized integer keys,
// malformed animation data, and `holocast scene --json`.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "holocast/anim/scene_posing.h"
#include "holocast/anim/animation_sampler.h"
#include "holocast/anim/animation_selection.h"
#include "holocast/anim/pose.h"
#include "holocast/cgh/error.h"
#include "holocast/runtime/cli/render_job.h"
#include "holocast/cgh/gltf_import.h"
#include "holocast/cgh/hologram_cpu.h"
#include "holocast/cgh/scene_geometry.h"
#include "tests/cli_support.h"
#include "tests/gltf_bytes.h"

namespace holocast::test {
namespace {

using json = nlohmann::json;

const std::string kSamples = std::string(HOLOCAST_TEST_DATA) + "/gltf-samples/";
const std::string kTriangle = kSamples + "AnimatedTriangle/AnimatedTriangle.gltf";
const std::string kBox = kSamples + "BoxAnimated/BoxAnimated.gltf";
const std::string kInterpolation = kSamples + "InterpolationTest/InterpolationTest.gltf";


// --- the test's own glTF reader: enough for float accessors of the sample files ------------------

std::vector<uint8_t> decodeBase64(const std::string& text) {
  std::vector<uint8_t> out;
  uint32_t bits = 0;
  int count = 0;
  for (char c : text) {
    int v = c >= 'A' && c <= 'Z'   ? c - 'A'
            : c >= 'a' && c <= 'z' ? c - 'a' + 26
            : c >= '0' && c <= '9' ? c - '0' + 52
            : c == '+'             ? 62
            : c == '/'             ? 63
                                   : -1;
    if (v < 0) continue;  // '=' padding
    bits = bits << 6 | uint32_t(v);
    if (++count == 4) {
      out.push_back(uint8_t(bits >> 16));
      out.push_back(uint8_t(bits >> 8));
      out.push_back(uint8_t(bits));
      bits = 0;
      count = 0;
    }
  }
  if (count == 2) out.push_back(uint8_t(bits >> 4));
  if (count == 3) {
    out.push_back(uint8_t(bits >> 10));
    out.push_back(uint8_t(bits >> 2));
  }
  return out;
}

struct GltfFile {
  json doc;
  std::vector<std::vector<uint8_t>> buffers;

  explicit GltfFile(const std::string& path) {
    doc = json::parse(slurp(path));
    const std::string dir = std::filesystem::path(path).parent_path().string();
    for (const json& b : doc["buffers"]) {
      const std::string uri = b["uri"];
      if (uri.rfind("data:", 0) == 0) {
        buffers.push_back(decodeBase64(uri.substr(uri.find(',') + 1)));
      } else {
        const std::string bytes = slurp(dir + "/" + uri);
        buffers.emplace_back(bytes.begin(), bytes.end());
      }
    }
  }

  // A tightly packed float accessor, flattened.
  std::vector<double> floats(int accessorIndex) const {
    const json& a = doc["accessors"][size_t(accessorIndex)];
    EXPECT_EQ(a["componentType"].get<int>(), 5126);
    const json& view = doc["bufferViews"][a["bufferView"].get<size_t>()];
    const std::string type = a["type"];
    const size_t components = type == "SCALAR" ? 1 : type == "VEC3" ? 3 : 4;
    const size_t offset = view.value("byteOffset", size_t(0)) + a.value("byteOffset", size_t(0));
    const std::vector<uint8_t>& buffer = buffers[view["buffer"].get<size_t>()];
    std::vector<double> out(a["count"].get<size_t>() * components);
    for (size_t i = 0; i < out.size(); ++i) {
      float f;
      std::memcpy(&f, buffer.data() + offset + 4 * i, 4);
      out[i] = f;
    }
    return out;
  }

  // Keyframes of channel c of animation a.
  struct Keys {
    std::vector<double> times, values;
    std::string interpolation, path;
    int node = -1;
  };
  Keys keys(size_t animation, size_t channel = 0) const {
    const json& anim = doc["animations"][animation];
    const json& ch = anim["channels"][channel];
    const json& sampler = anim["samplers"][ch["sampler"].get<size_t>()];
    Keys k;
    k.times = floats(sampler["input"]);
    k.values = floats(sampler["output"]);
    k.interpolation = sampler.value("interpolation", std::string("LINEAR"));
    k.path = ch["target"]["path"];
    k.node = ch["target"]["node"];
    return k;
  }

  // The node's rest TRS as glm values (translation, quaternion, scale).
  void rest(int node, glm::dvec3& t, glm::dquat& r, glm::dvec3& s) const {
    const json& n = doc["nodes"][size_t(node)];
    t = glm::dvec3(0.0);
    r = glm::dquat(1, 0, 0, 0);
    s = glm::dvec3(1.0);
    if (n.contains("translation"))
      t = {n["translation"][0], n["translation"][1], n["translation"][2]};
    if (n.contains("scale")) s = {n["scale"][0], n["scale"][1], n["scale"][2]};
    if (n.contains("rotation"))
      r = glm::normalize(
          glm::dquat(n["rotation"][3], n["rotation"][0], n["rotation"][1], n["rotation"][2]));
  }
};

glm::dmat4 trsMatrix(const glm::dvec3& t, const glm::dquat& r, const glm::dvec3& s) {
  return glm::translate(glm::dmat4(1.0), t) * glm::mat4_cast(r) * glm::scale(glm::dmat4(1.0), s);
}

glm::dquat quatAt(const std::vector<double>& v, size_t element) {
  return glm::normalize(
      glm::dquat(v[4 * element + 3], v[4 * element], v[4 * element + 1], v[4 * element + 2]));
}

// Interpolates keys at t by the spec, written here independently of anim/: returns the values
// (components of one key) as doubles; rotations as (x, y, z, w).
std::vector<double> expectedValue(const GltfFile::Keys& k, double t) {
  const size_t n = k.path == "rotation" ? 4 : 3;
  const bool cubic = k.interpolation == "CUBICSPLINE";
  auto value = [&](size_t key, size_t c) { return k.values[(cubic ? 3 * key + 1 : key) * n + c]; };
  const size_t last = k.times.size() - 1;
  std::vector<double> out(n);
  auto take = [&](size_t key) {
    for (size_t c = 0; c < n; ++c) out[c] = value(key, c);
    return out;
  };
  if (t <= k.times[0]) return take(0);
  if (t >= k.times[last]) return take(last);
  size_t key = 0;
  while (k.times[key + 1] <= t) ++key;
  if (k.interpolation == "STEP") return take(key);
  const double delta = k.times[key + 1] - k.times[key];
  const double s = (t - k.times[key]) / delta;
  if (!cubic) {
    if (n == 4) {
      glm::dquat q = glm::slerp(quatAt(k.values, key), quatAt(k.values, key + 1), s);  // shortest
      return {q.x, q.y, q.z, q.w};
    }
    for (size_t c = 0; c < n; ++c) out[c] = value(key, c) + s * (value(key + 1, c) - value(key, c));
    return out;
  }
  for (size_t c = 0; c < n; ++c) {
    const double p0 = value(key, c), p1 = value(key + 1, c);
    const double m0 = delta * k.values[(3 * key + 2) * n + c];  // out-tangent of key
    const double m1 = delta * k.values[(3 * key + 3) * n + c];  // in-tangent of key + 1
    out[c] = (2 * s * s * s - 3 * s * s + 1) * p0 + (s * s * s - 2 * s * s + s) * m0 +
             (-2 * s * s * s + 3 * s * s) * p1 + (s * s * s - s * s) * m1;
  }
  return out;
}

// The node's local matrix with the keys' path replaced by its value at t.
glm::dmat4 expectedLocal(const GltfFile& file, int node,
                         const std::vector<const GltfFile::Keys*>& channels, double t) {
  glm::dvec3 translation, scale;
  glm::dquat rotation;
  file.rest(node, translation, rotation, scale);
  for (const GltfFile::Keys* k : channels) {
    if (k->node != node) continue;
    std::vector<double> v = expectedValue(*k, t);
    if (k->path == "translation") translation = {v[0], v[1], v[2]};
    if (k->path == "scale") scale = {v[0], v[1], v[2]};
    if (k->path == "rotation") rotation = glm::normalize(glm::dquat(v[3], v[0], v[1], v[2]));
  }
  return trsMatrix(translation, rotation, scale);
}

const cgh::Node& nodeByGltfIndex(const cgh::Scene& scene, int index) {
  for (const cgh::Node& n : scene.nodes)
    if (n.gltfIndex == index) return n;
  ADD_FAILURE() << "no node " << index;
  return scene.nodes.front();
}

void expectMatrixNear(const glm::dmat4& actual, const glm::dmat4& expected, double tolerance,
                      const std::string& what) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      EXPECT_NEAR(actual[c][r], expected[c][r], tolerance) << what << " [" << c << "][" << r << "]";
}

cgh::Scene posed(const std::string& path, double t, const std::string& animation = "",
                     bool loop = false) {
  cgh::Scene scene = cgh::importGltf(path);
  anim::AnimationSelection selection = anim::AnimationSelection::parse(animation);
  selection.loop = loop;
  anim::poseScene(scene, t, selection);
  return scene;
}

glm::dmat4 rotationZ(double degrees) {
  return glm::rotate(glm::dmat4(1.0), glm::radians(degrees), glm::dvec3(0, 0, 1));
}

// --- import
// ---------------------------------------------------------------------------------------

TEST(AnimationImport, ReadsChannelsSamplersAndRestTrs) {
  cgh::Scene scene = cgh::importGltf(kBox);
  ASSERT_EQ(scene.animations.size(), 1u);
  const cgh::Animation& a = scene.animations[0];
  ASSERT_EQ(a.channels.size(), 2u);
  EXPECT_EQ(a.channels[0].gltfNode, 2);
  EXPECT_EQ(a.channels[0].path, cgh::AnimationPath::Rotation);
  EXPECT_EQ(a.channels[1].gltfNode, 0);
  EXPECT_EQ(a.channels[1].path, cgh::AnimationPath::Translation);
  EXPECT_EQ(a.samplers[0].times.size(), 2u);
  EXPECT_EQ(a.samplers[1].times.size(), 4u);
  EXPECT_EQ(a.samplers[0].components, 4);
  EXPECT_NEAR(a.duration, 3.708329916000366, 1e-6);
  // Rest pose kept: node 2's rotation [-0, -0, -0, -1] (the identity).
  const cgh::Node& box = nodeByGltfIndex(scene, 2);
  EXPECT_FALSE(box.hasMatrix);
  EXPECT_DOUBLE_EQ(box.rotation.w, -1.0);

  cgh::Scene interpolation = cgh::importGltf(kInterpolation);
  ASSERT_EQ(interpolation.animations.size(), 9u);
  EXPECT_EQ(interpolation.animations[2].name, "CubicSpline Scale");
  EXPECT_EQ(interpolation.animations[2].samplers[0].interpolation,
            cgh::Interpolation::CubicSpline);
  EXPECT_EQ(interpolation.animations[2].samplers[0].values.size(), 5u * 3u * 3u);
}

TEST(AnimationImport, PoseAtRestEqualsTheImportedTransforms) {
  cgh::Scene scene = cgh::importGltf(kInterpolation);
  cgh::Scene rest = scene;
  anim::AnimationSelection none = anim::AnimationSelection::parse("all");
  scene.animations.clear();  // nothing plays: the pose is the rest pose
  anim::poseScene(scene, 0.0, none);
  for (size_t i = 0; i < scene.nodes.size(); ++i)
    expectMatrixNear(scene.nodes[i].world, rest.nodes[i].world, 1e-15, "node " + std::to_string(i));
}

// --- sampling against the sample files -----------------------------------------------------------

TEST(AnimationPose, AnimatedTriangleRotationLinearAlongTheShortestPath) {
  GltfFile file(kTriangle);
  GltfFile::Keys keys = file.keys(0);
  ASSERT_EQ(keys.times.size(), 5u);
  // Keys 3 -> 4 ((0, 0, 0.707, -0.707) -> (0, 0, 0, 1)) have a negative dot product.
  const double dot = keys.values[14] * keys.values[18] + keys.values[15] * keys.values[19];
  ASSERT_LT(dot, 0.0);
  // The keys turn the triangle about +Z by 90 degrees per 0.25 s.
  for (double t : {0.0, 0.125, 0.25, 0.4, 0.5, 0.625, 0.875, 1.0}) {
    cgh::Scene scene = posed(kTriangle, t);
    const glm::dmat4 expected = expectedLocal(file, 0, {&keys}, t);
    expectMatrixNear(scene.nodes[0].world, expected, 1e-6, "t = " + std::to_string(t));
    expectMatrixNear(scene.nodes[0].world, rotationZ(360.0 * t), 1e-6,
                     "analytic, t = " + std::to_string(t));
  }
}

TEST(AnimationFit, FitFromTheFirstFrameKeepsTheMotion) {
  // --fit on an animated scene is computed once from t = 0: the first frame is centred at
  // (0, 0, -D); a later frame keeps the same scale and offset, so its bounds move with the
  // animation instead of being re-centred.
  cgh::Scene rest = cgh::importGltf(kBox);
  ASSERT_FALSE(rest.animations.empty());
  const double D = 0.08;
  anim::PlacementOptions placement;
  placement.fitDistance = D;
  placement.fitHalfAngle = 0.0397;
  cgh::Scene first = rest;
  anim::poseScene(first, 0.0, {});
  cgh::Aabb reference = anim::buildSceneGeometry(first, {}).bounds;
  placement.fitReference = &reference;
  cgh::SceneGeometry atStart = anim::buildSceneGeometry(first, placement);
  EXPECT_NEAR(atStart.bounds.centre().x, 0.0, 1e-12);
  EXPECT_NEAR(atStart.bounds.centre().z, -D, 1e-12);
  cgh::Scene later = rest;
  anim::poseScene(later, 1.2, {});
  cgh::SceneGeometry moved = anim::buildSceneGeometry(later, placement);
  cgh::SceneGeometry recentred = anim::buildSceneGeometry(later, [&] {
    anim::PlacementOptions own = placement;
    own.fitReference = nullptr;
    return own;
  }());
  EXPECT_NEAR(recentred.bounds.centre().z, -D, 1e-12);
  const double shift = glm::length(moved.bounds.centre() - recentred.bounds.centre());
  EXPECT_GT(shift, 1e-4) << "the posed frame must not be re-centred";
  // The render job does the same: its field at t = 1.2 s is the one of the frame fitted from
  // t = 0, not of the re-centred frame.
  cli::RenderRequest q;
  q.scenePath = kBox;
  q.settings.width = 8;
  q.settings.height = 6;
  q.settings.thetaStep = 0.5 * 3.14159265358979 / 180;
  q.settings.stride = 1;
  q.placement.fitDistance = D;
  q.backend = cli::Backend::Cpu;
  q.timeSeconds = 1.2;
  cli::RenderResult r = cli::runRender(q);
  auto fieldOf = [&](const cgh::Aabb* fitReference) {
    anim::PlacementOptions p = placement;
    p.fitHalfAngle = r.fan.thetaMax;
    p.fitReference = fitReference;
    cgh::SceneGeometry g = anim::buildSceneGeometry(later, p);
    cgh::Bvh bvh = cgh::buildBvh(g.position);
    auto h = cgh::computeHologramCpu(g, bvh, q.settings, r.fan);
    std::vector<std::complex<float>> f;
    for (auto& v : h.field) f.emplace_back(float(v.real()), float(v.imag()));
    return f;
  };
  EXPECT_EQ(r.field, fieldOf(&reference));
  EXPECT_NE(r.field, fieldOf(nullptr));
}

TEST(AnimationPose, BoxAnimatedHierarchyAndChannelsOfUnequalLength) {
  GltfFile file(kBox);
  GltfFile::Keys rotation = file.keys(0, 0), translation = file.keys(0, 1);
  ASSERT_EQ(rotation.node, 2);
  ASSERT_EQ(translation.node, 0);
  ASSERT_EQ(rotation.times.size(), 2u);     // 1.25 .. 2.5 s
  ASSERT_EQ(translation.times.size(), 4u);  // 0 .. 3.708 s
  const std::vector<const GltfFile::Keys*> channels = {&rotation, &translation};
  // 0.5: before the rotation's first key; 1.875: both animate; 3.0: the rotation has ended;
  // 10: after every key.
  for (double t : {0.0, 0.5, 1.25, 1.875, 2.5, 3.0, 10.0}) {
    cgh::Scene scene = posed(kBox, t);
    const glm::dmat4 world0 = expectedLocal(file, 0, channels, t);
    const glm::dmat4 world2 =
        world0 * expectedLocal(file, 1, channels, t) * expectedLocal(file, 2, channels, t);
    const std::string at = "t = " + std::to_string(t);
    expectMatrixNear(nodeByGltfIndex(scene, 0).world, world0, 1e-9, at + " node 0");
    expectMatrixNear(nodeByGltfIndex(scene, 2).world, world2, 1e-9, at + " node 2");
    expectMatrixNear(nodeByGltfIndex(scene, 3).world, glm::dmat4(1.0), 0, at + " node 3");
  }
  // Hand-derived: at 1.875 s, halfway through the rotation from (0, 0, 0, -1) to
  // (1, 0, 0, ~0), whose dot product is -4.5e-11 < 0: the shortest path turns +90 deg about X.
  cgh::Scene mid = posed(kBox, 1.875);
  const glm::dmat4 local2 = nodeByGltfIndex(mid, 2).local;
  expectMatrixNear(local2, glm::rotate(glm::dmat4(1.0), glm::radians(90.0), glm::dvec3(1, 0, 0)),
                   1e-6, "node 2 at 1.875 s");
  // Clamped: before 1.25 s the first key (identity), after 2.5 s the last (180 deg about X).
  expectMatrixNear(nodeByGltfIndex(posed(kBox, 0.5), 2).local, glm::dmat4(1.0), 1e-9, "before");
  expectMatrixNear(nodeByGltfIndex(posed(kBox, 100.0), 2).local,
                   glm::rotate(glm::dmat4(1.0), glm::radians(180.0), glm::dvec3(1, 0, 0)), 1e-6,
                   "after");
}

TEST(AnimationPose, InterpolationTestEveryClipAtAKeyAndBetweenKeys) {
  GltfFile file(kInterpolation);
  cgh::Scene rest = cgh::importGltf(kInterpolation);
  const json& animations = file.doc["animations"];
  ASSERT_EQ(animations.size(), 9u);
  int seen = 0;
  for (size_t a = 0; a < animations.size(); ++a) {
    GltfFile::Keys keys = file.keys(a);
    const std::string name = animations[a]["name"];
    ASSERT_GE(keys.times.size(), 3u);
    const double atKey = keys.times[2];
    const double between = 0.5 * (keys.times[1] + keys.times[2]);
    const double early = 0.3 * keys.times[1] + 0.7 * keys.times[2];
    for (double t : {atKey, between, early, -1.0, 0.0, 100.0}) {
      cgh::Scene scene = posed(kInterpolation, t, name);
      const glm::dmat4 expected = expectedLocal(file, keys.node, {&keys}, t);
      expectMatrixNear(nodeByGltfIndex(scene, keys.node).world, expected, 2e-6,
                       name + " at t = " + std::to_string(t));
      // Only the clip's node moves.
      for (size_t i = 0; i < scene.nodes.size(); ++i)
        if (scene.nodes[i].gltfIndex != keys.node)
          expectMatrixNear(scene.nodes[i].world, rest.nodes[i].world, 1e-12, name + " other node");
    }
    // The same clip by index.
    cgh::Scene byIndex = posed(kInterpolation, between, std::to_string(a));
    expectMatrixNear(nodeByGltfIndex(byIndex, keys.node).world,
                     expectedLocal(file, keys.node, {&keys}, between), 2e-6, name + " by index");
    ++seen;
  }
  EXPECT_EQ(seen, 9);
  // The STEP clip holds key 1 until key 2's time: not the same as LINEAR there.
  GltfFile::Keys step = file.keys(0), linear = file.keys(1);
  const double between = 0.5 * (step.times[1] + step.times[2]);
  EXPECT_NE(expectedValue(step, between)[0], expectedValue(linear, between)[0]);
}

TEST(AnimationPose, AllAnimationsAtOnce) {
  GltfFile file(kInterpolation);
  std::vector<GltfFile::Keys> keys;
  for (size_t a = 0; a < 9; ++a) keys.push_back(file.keys(a));
  std::vector<const GltfFile::Keys*> channels;
  for (const auto& k : keys) channels.push_back(&k);
  const double t = 0.9;
  cgh::Scene scene = posed(kInterpolation, t, "all");
  for (const auto& k : keys)
    expectMatrixNear(nodeByGltfIndex(scene, k.node).world, expectedLocal(file, k.node, channels, t),
                     2e-6, "node " + std::to_string(k.node));
}

TEST(AnimationPose, LoopWrapsIntoTheDuration) {
  cgh::Scene scene = cgh::importGltf(kBox);
  const double duration = scene.animations[0].duration;
  const cgh::Scene reference = posed(kBox, 1.875);
  for (double t : {duration + 1.875, 3 * duration + 1.875, 1.875 - duration}) {
    cgh::Scene looped = posed(kBox, t, "", true);
    for (size_t i = 0; i < looped.nodes.size(); ++i)
      expectMatrixNear(looped.nodes[i].world, reference.nodes[i].world, 1e-9,
                       "t = " + std::to_string(t));
  }
  // Without --loop the same time clamps to the last keys.
  cgh::Scene clamped = posed(kBox, duration + 1.875);
  const cgh::Scene end = posed(kBox, duration);
  for (size_t i = 0; i < clamped.nodes.size(); ++i)
    expectMatrixNear(clamped.nodes[i].world, end.nodes[i].world, 0, "clamped");
  EXPECT_DOUBLE_EQ(anim::animationTime(2.5, 2.0, true), 0.5);
  EXPECT_DOUBLE_EQ(anim::animationTime(-0.5, 2.0, true), 1.5);
  EXPECT_DOUBLE_EQ(anim::animationTime(4.0, 2.0, true), 0.0);
  EXPECT_DOUBLE_EQ(anim::animationTime(2.5, 2.0, false), 2.5);
  EXPECT_DOUBLE_EQ(anim::animationTime(2.5, 0.0, true), 2.5);
}

// --- the sampler on its own ----------------------------------------------------------------------

cgh::AnimationSampler rotationSampler(cgh::Interpolation interpolation,
                                          std::vector<float> times, std::vector<float> values) {
  cgh::AnimationSampler s;
  s.interpolation = interpolation;
  s.components = 4;
  s.times = std::move(times);
  s.values = std::move(values);
  return s;
}

TEST(AnimationSampler, SlerpTakesTheShortestPathForANegativeDotProduct) {
  // 0 deg, then -(90 deg about Z): the same rotation as +90 deg, with a negative dot product.
  const float h = float(std::sqrt(0.5));
  cgh::AnimationSampler s =
      rotationSampler(cgh::Interpolation::Linear, {0.0f, 1.0f}, {0, 0, 0, 1, 0, 0, -h, -h});
  for (double t : {0.25, 0.5, 0.75}) {
    double q[4];
    anim::sampleAnimation(s, true, t, q);
    // +90 deg * t about Z (up to the sign of the quaternion), never the long way round.
    const double half = glm::radians(90.0 * t) / 2;
    const double agreement = q[2] * std::sin(half) + q[3] * std::cos(half);
    EXPECT_NEAR(std::abs(agreement), 1.0, 1e-7) << "t = " << t;
    EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-12);
  }
  // Directly: slerpShortest of q and -q' equals slerp of q and q'.
  glm::dvec4 a{0, 0, 0, 1}, b{0, 0, -h, -h};
  glm::dvec4 mid = anim::slerpShortest(a, b, 0.5);
  EXPECT_NEAR(std::abs(mid.z), std::sin(glm::radians(22.5)), 1e-7);
  EXPECT_NEAR(std::abs(mid.w), std::cos(glm::radians(22.5)), 1e-7);
  EXPECT_GT(mid.z * mid.w, 0.0);  // the same sense of rotation as +Z
}

TEST(AnimationSampler, ClampsBeforeTheFirstAndAfterTheLastKey) {
  cgh::AnimationSampler s;
  s.interpolation = cgh::Interpolation::Linear;
  s.components = 3;
  s.times = {1.0f, 2.0f};
  s.values = {1, 2, 3, 5, 6, 7};
  double v[3];
  anim::sampleAnimation(s, false, -10.0, v);
  EXPECT_EQ(v[0], 1.0);
  anim::sampleAnimation(s, false, 0.999, v);
  EXPECT_EQ(v[2], 3.0);
  anim::sampleAnimation(s, false, 1.5, v);
  EXPECT_DOUBLE_EQ(v[1], 4.0);
  anim::sampleAnimation(s, false, 2.0, v);
  EXPECT_EQ(v[0], 5.0);
  anim::sampleAnimation(s, false, 1e9, v);
  EXPECT_EQ(v[2], 7.0);
  // CUBICSPLINE clamps to the value, not to a tangent.
  s.interpolation = cgh::Interpolation::CubicSpline;
  s.values = {9, 9, 9, 1, 2, 3, 8, 8, 8, /**/ 7, 7, 7, 5, 6, 7, 4, 4, 4};
  anim::sampleAnimation(s, false, 0.0, v);
  EXPECT_EQ(v[0], 1.0);
  anim::sampleAnimation(s, false, 3.0, v);
  EXPECT_EQ(v[0], 5.0);
  // Hermite at s = 0.5 with interval 1: (v0 + v1) / 2 + (b0 - a1) / 8.
  anim::sampleAnimation(s, false, 1.5, v);
  EXPECT_DOUBLE_EQ(v[0], (1.0 + 5.0) / 2 + (8.0 - 7.0) / 8);
}

TEST(AnimationSampler, RepeatedKeyTimesJumpToTheLaterKey) {
  cgh::AnimationSampler s;
  s.interpolation = cgh::Interpolation::Linear;
  s.components = 3;
  s.times = {0.0f, 1.0f, 1.0f, 2.0f};
  s.values = {0, 0, 0, 1, 1, 1, 10, 10, 10, 20, 20, 20};
  double v[3];
  anim::sampleAnimation(s, false, 1.0, v);
  EXPECT_EQ(v[0], 10.0);
  anim::sampleAnimation(s, false, 0.5, v);
  EXPECT_DOUBLE_EQ(v[0], 0.5);
  anim::sampleAnimation(s, false, 1.5, v);
  EXPECT_DOUBLE_EQ(v[0], 15.0);
}

TEST(PoseJob, ValidateRefusesSpansOfTheWrongSize) {
  cgh::Scene scene = cgh::importGltf(kBox);
  std::vector<anim::LocalTrs> trs(scene.nodes.size());
  std::vector<glm::dmat4> local(scene.nodes.size()), world(scene.nodes.size() - 1);
  const int animations[] = {0};
  anim::PoseJob job;
  job.scene = &scene;
  job.animations = animations;
  job.trs = trs;
  job.local = local;
  job.world = world;
  EXPECT_FALSE(job.Validate());
  EXPECT_FALSE(job.Run());
  world.resize(scene.nodes.size());
  job.world = world;
  EXPECT_TRUE(job.Run());
  const int outOfRange[] = {1};
  job.animations = outOfRange;
  EXPECT_FALSE(job.Validate());
}

TEST(AnimationSelection, UnknownNameOrIndexIsAUsageError) {
  cgh::Scene scene = cgh::importGltf(kInterpolation);
  auto select = [&](const std::string& text) {
    return anim::selectAnimations(scene, anim::AnimationSelection::parse(text));
  };
  // Its nine animations move nine different cubes: by default they all play.
  EXPECT_EQ(select("").size(), 9u);
  EXPECT_EQ(select("all").size(), 9u);
  EXPECT_EQ(select("Linear Rotation"), std::vector<int>{5});
  EXPECT_EQ(select("4"), std::vector<int>{4});
  try {
    select("Jump");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Usage);
    EXPECT_NE(std::string(e.what()).find("--animation"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("Step Scale"), std::string::npos) << e.what();
  }
  EXPECT_THROW(select("9"), Error);
}

// Two objects, each with its own action (what Blender's exporter writes for two animated
// objects): "Cube" slides along x, "Sphere" along y; `shared` makes the second action also move
// the cube (overlapping targets).
std::string twoActionsGltf(bool shared) {
  std::vector<uint8_t> bytes;
  for (float t : {0.0f, 1.0f}) append(bytes, t);
  for (float v : {0.0f, 0.0f, 0.0f, 0.01f, 0.0f, 0.0f}) append(bytes, v);  // x: 0 -> 10 mm
  for (float v : {0.0f, 0.0f, 0.0f, 0.0f, 0.02f, 0.0f}) append(bytes, v);  // y: 0 -> 20 mm
  json doc = {
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0, 1}}}}},
      {"nodes", {{{"name", "Cube"}}, {{"name", "Sphere"}}}},
      {"animations",
       {{{"name", "CubeAction"},
         {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}}},
         {"samplers", {{{"input", 0}, {"output", 1}}}}},
        {{"name", "SphereAction"},
         {"channels", {{{"sampler", 0}, {"target", {{"node", shared ? 0 : 1}, {"path", "translation"}}}},
                       {{"sampler", 0}, {"target", {{"node", 1}, {"path", "translation"}}}}}},
         {"samplers", {{{"input", 0}, {"output", 2}}}}}}},
      {"accessors",
       {{{"bufferView", 0}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"},
         {"min", {0.0}}, {"max", {1.0}}},
        {{"bufferView", 1}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}},
        {{"bufferView", 2}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 8}},
        {{"buffer", 0}, {"byteOffset", 8}, {"byteLength", 24}},
        {{"buffer", 0}, {"byteOffset", 32}, {"byteLength", 24}}}},
      {"buffers",
       {{{"byteLength", bytes.size()},
         {"uri", "data:application/octet-stream;base64," + base64(bytes)}}}}};
  return doc.dump();
}

TEST(AnimationSelection, OneActionPerObjectPlaysEveryActionByDefault) {
  TempDir dir;
  const std::string path = dir.file("two-actions.gltf");
  std::ofstream(path) << twoActionsGltf(false);
  cgh::Scene scene = cgh::importGltf(path);
  const anim::AnimationSelection byDefault = anim::AnimationSelection::parse("");
  EXPECT_EQ(anim::selectAnimations(scene, byDefault), (std::vector<int>{0, 1}));
  const std::string note = anim::defaultSelectionNote(scene, byDefault);
  EXPECT_NE(note.find("playing all 2 animations ('CubeAction', 'SphereAction')"), std::string::npos)
      << note;
  anim::poseScene(scene, 0.5, byDefault);
  EXPECT_NEAR(scene.nodes[0].world[3][0], 0.005, 1e-9);  // the cube moved along x
  EXPECT_NEAR(scene.nodes[1].world[3][1], 0.010, 1e-9);  // and the sphere along y
  // An explicit choice is kept, and says nothing.
  EXPECT_EQ(anim::selectAnimations(scene, anim::AnimationSelection::parse("1")), std::vector<int>{1});
  EXPECT_EQ(anim::defaultSelectionNote(scene, anim::AnimationSelection::parse("1")), "");
  // `holocast scene` marks both as playing and prints the line.
  const CliRun r = runCli(dir, "scene '" + path + "' --time 0.5s");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("playing all 2 animations"), std::string::npos) << r.err;
}

TEST(AnimationSelection, OverlappingActionsPlayTheFirstWithAHint) {
  TempDir dir;
  const std::string path = dir.file("overlap.gltf");
  std::ofstream(path) << twoActionsGltf(true);
  const cgh::Scene scene = cgh::importGltf(path);
  const anim::AnimationSelection byDefault = anim::AnimationSelection::parse("");
  EXPECT_EQ(anim::selectAnimations(scene, byDefault), std::vector<int>{0});
  const std::string note = anim::defaultSelectionNote(scene, byDefault);
  EXPECT_NE(note.find("playing animation 0 of 2"), std::string::npos) << note;
  EXPECT_NE(note.find("--animation all"), std::string::npos) << note;
  EXPECT_NE(note.find("'SphereAction'"), std::string::npos) << note;
  EXPECT_EQ(note.find('\n'), std::string::npos);
}

// --- synthetic files: normalized keys and malformed data
// ------------------------------------------

// One node animated by one channel: `times` (floats) then the output bytes, as accessors 0 and 1.
std::string animatedNodeGltf(const std::vector<float>& times, const std::vector<uint8_t>& output,
                             const std::string& outputAccessor, const std::string& path,
                             const std::string& interpolation = "LINEAR",
                             const std::string& node = "{}") {
  std::vector<uint8_t> bytes;
  for (float t : times) append(bytes, t);
  const size_t outputOffset = bytes.size();
  bytes.insert(bytes.end(), output.begin(), output.end());
  while (bytes.size() % 4) bytes.push_back(0);
  std::ostringstream j;
  j << R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[)" << node << "],"
    << R"("animations":[{"name":"Wave","channels":[{"sampler":0,"target":{"node":0,"path":")"
    << path << R"("}}],"samplers":[{"input":0,"output":1,"interpolation":")" << interpolation
    << R"("}]}],)"
    << R"("accessors":[{"bufferView":0,"componentType":5126,"count":)" << times.size()
    << R"(,"type":"SCALAR"},)" << outputAccessor << "],"
    << R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":)" << outputOffset
    << R"(},{"buffer":0,"byteOffset":)" << outputOffset << R"(,"byteLength":)" << output.size()
    << "}],"
    << R"("buffers":[{"byteLength":)" << bytes.size()
    << R"(,"uri":"data:application/octet-stream;base64,)" << base64(bytes) << R"("}]})";
  return j.str();
}

std::vector<uint8_t> floatBytes(const std::vector<float>& values) {
  std::vector<uint8_t> bytes;
  for (float v : values) append(bytes, v);
  return bytes;
}

std::string importError(const std::string& gltf) {
  TempDir dir;
  const std::string path = dir.file("anim.gltf");
  std::ofstream(path) << gltf;
  try {
    cgh::importGltf(path);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Input);
    return e.what();
  }
  return "";
}

TEST(AnimationImport, NormalizedShortRotationKeysDecodeAsTheSpecSays) {
  // 90 deg about Z as normalized shorts: (0, 0, 23170, 23170) / 32767; -32768 clamps to -1.
  std::vector<uint8_t> output;
  for (int16_t v :
       {int16_t(0), int16_t(0), int16_t(0), int16_t(32767), int16_t(0), int16_t(0), int16_t(23170),
        int16_t(23170), int16_t(0), int16_t(0), int16_t(-32768), int16_t(0)})
    append(output, v);
  const std::string gltf = animatedNodeGltf(
      {0.0f, 1.0f, 2.0f}, output,
      R"({"bufferView":1,"componentType":5122,"normalized":true,"count":3,"type":"VEC4"})",
      "rotation");
  TempDir dir;
  const std::string path = dir.file("short.gltf");
  std::ofstream(path) << gltf;
  cgh::Scene scene = cgh::importGltf(path);
  const cgh::AnimationSampler& s = scene.animations[0].samplers[0];
  EXPECT_FLOAT_EQ(s.values[3], 1.0f);
  EXPECT_FLOAT_EQ(s.values[6], float(23170.0 / 32767.0));
  EXPECT_FLOAT_EQ(s.values[10], -1.0f);
  anim::poseScene(scene, 1.0, {});
  expectMatrixNear(scene.nodes[0].world, rotationZ(90.0), 1e-6, "90 deg");
  anim::poseScene(scene, 2.0, {});
  expectMatrixNear(scene.nodes[0].world, rotationZ(180.0), 1e-6, "-Z: 180 deg");
}

TEST(AnimationImport, MalformedAnimationDataIsAnErrorNamingTheAnimationAndChannel) {
  const std::string vec3Output = R"({"bufferView":1,"componentType":5126,"count":2,"type":"VEC3"})";
  const std::vector<uint8_t> twoVec3 = floatBytes({0, 0, 0, 1, 1, 1});
  struct Case {
    std::string gltf, expected;
  };
  const float nan = std::nanf("");
  const std::vector<Case> cases = {
      {animatedNodeGltf({1.0f, 0.5f}, twoVec3, vec3Output, "translation"),
       "keyframe times decrease at key 1"},
      {animatedNodeGltf({0.0f, nan}, twoVec3, vec3Output, "translation"), "is not finite"},
      {animatedNodeGltf({0.0f, 1.0f}, floatBytes({0, 0, 0, 1, 1, nan}), vec3Output, "scale"),
       "is not finite"},
      {animatedNodeGltf({0.0f, 1.0f, 2.0f}, floatBytes({0, 0, 0, 1, 1, 1}), vec3Output,
                        "translation"),
       "has 2 elements; 3 keys need 3"},
      {animatedNodeGltf({0.0f, 1.0f}, twoVec3, vec3Output, "translation", "CUBICSPLINE"),
       "has 2 elements; 2 keys need 6"},
      {animatedNodeGltf({0.0f, 1.0f}, twoVec3, vec3Output, "rotation"), "must be VEC4"},
      {animatedNodeGltf({0.0f, 1.0f}, twoVec3, vec3Output, "translation", "SMOOTH"),
       "is not STEP, LINEAR or CUBICSPLINE"},
      {animatedNodeGltf({0.0f, 1.0f}, twoVec3, vec3Output, "weights"), "has no morph targets"},
      {animatedNodeGltf({0.0f, 1.0f}, twoVec3, vec3Output, "translation", "LINEAR",
                        R"({"matrix":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1]})"),
       "targets a node with a matrix"},
  };
  for (const Case& c : cases) {
    const std::string message = importError(c.gltf);
    SCOPED_TRACE(c.expected);
    EXPECT_NE(message.find(c.expected), std::string::npos) << message;
    EXPECT_NE(message.find("animations[0] ('Wave')"), std::string::npos) << message;
    EXPECT_NE(message.find("channels[0]"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
}

// --- holocast scene
// ---------------------------------------------------------------------------------



TEST(SceneCommand, JsonListsNodesAnimationsMeshesAndStagesAtTheGivenTime) {
  TempDir dir;
  CliRun r = runCli(dir, "scene '" + kBox + "' --time 1875ms --json");
  ASSERT_EQ(r.status, 0) << r.err;
  json j = json::parse(r.out);
  for (const char* key : {"nodes", "animations", "meshes", "lights", "cameras", "stages"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_DOUBLE_EQ(j["time_s"].get<double>(), 1.875);
  EXPECT_TRUE(j["stages"]["animation"].get<bool>());
  EXPECT_FALSE(j["stages"]["skinning"].get<bool>());
  EXPECT_FALSE(j["stages"]["morphing"].get<bool>());
  EXPECT_FALSE(j["stages"]["point_lights"].get<bool>());
  ASSERT_EQ(j["animations"].size(), 1u);
  const json& channels = j["animations"][0]["channels"];
  ASSERT_EQ(channels.size(), 2u);
  EXPECT_EQ(channels[0]["node"], 2);
  EXPECT_EQ(channels[0]["path"], "rotation");
  EXPECT_EQ(channels[0]["interpolation"], "LINEAR");
  EXPECT_EQ(channels[1]["keys"], 4);
  EXPECT_NEAR(j["animations"][0]["duration_s"].get<double>(), 3.70833, 1e-5);

  // Node 2's world matrix, hand-derived from the keys: translation of node 0 at 1.875 s times
  // +90 deg about X.
  GltfFile file(kBox);
  GltfFile::Keys translation = file.keys(0, 1);
  const std::vector<double> t = expectedValue(translation, 1.875);
  const glm::dmat4 expected = glm::translate(glm::dmat4(1.0), glm::dvec3(t[0], t[1], t[2])) *
                              glm::rotate(glm::dmat4(1.0), glm::radians(90.0), glm::dvec3(1, 0, 0));
  bool found = false;
  for (const json& node : j["nodes"]) {
    ASSERT_EQ(node["world"].size(), 16u);
    if (node["index"] != 2) continue;
    found = true;
    for (int c = 0; c < 4; ++c)
      for (int row = 0; row < 4; ++row)
        EXPECT_NEAR(node["world"][size_t(4 * c + row)].get<double>(), expected[c][row], 1e-6);
  }
  EXPECT_TRUE(found);
  // Mesh 0 (inner_box: |x|, |z| <= 0.33504, |y| <= 0.5, at node 2) turned +90 deg about X: its
  // world y extent is its z extent, about the translation.
  const json& instance = j["meshes"][0]["instances"][0];
  EXPECT_EQ(instance["node"], 2);
  EXPECT_NEAR(instance["bounds"]["min"][1].get<double>(), t[1] - 0.33504, 1e-5);
  EXPECT_NEAR(instance["bounds"]["max"][1].get<double>(), t[1] + 0.33504, 1e-5);
  EXPECT_NEAR(instance["bounds"]["max"][2].get<double>(), 0.5, 1e-5);
  EXPECT_EQ(j["meshes"][0]["triangles"], 62);
}

TEST(SceneCommand, HumanSummaryAndUsageErrors) {
  TempDir dir;
  CliRun r =
      runCli(dir, "scene '" + kInterpolation + "' --animation 'Linear Rotation' --time 0.5s");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("Linear Rotation: 1 channels"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stages: animation"), std::string::npos) << r.out;
  r = runCli(dir, "scene '" + kBox + "' --time 2");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("holocast: error: --time"), std::string::npos) << r.err;
  r = runCli(dir, "scene '" + kBox + "' --animation Jump --json");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--animation"), std::string::npos) << r.err;
  r = runCli(dir, "scene '" + dir.file("missing.gltf") + "' --json");
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(r.out.empty());
}

}  // namespace
}  // namespace holocast::test

// Skins, morph targets, the per-frame runtime (pose, update, refit) and baking, on the
// Khronos sample models in tests/data/gltf-samples (licences in its SOURCES.md).
//
// The expected values come from an evaluation written here from the glTF 2.0 specification and
// independent of holocast's importer, sampler and deformer: tinygltf parses the file, the test
// reads the accessors itself, samples LINEAR keys with glm (slerp for rotations), composes
// T·R·S with glm and skins with glm, in double.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sys/wait.h>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "holocast/anim/bake_pose.h"
#include "holocast/anim/scene_posing.h"
#include "holocast/anim/animated_scene.h"
#include "holocast/anim/pose.h"
#include "holocast/cgh/bvh.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/gltf_import.h"
#include "holocast/cgh/hologram_cpu.h"
#include "holocast/cgh/scene_geometry.h"
#include "holocast/cgh/tiny_gltf_include.h"
#include "holocast/cgh/scene_builder.h"
#include "gltf_bytes.h"
#include "tests/vulkan_support.h"

namespace holocast {
namespace {

const std::string kSamples = std::string(HOLOCAST_TEST_DATA) + "/gltf-samples/";

// --- the independent evaluation ------------------------------------------------------------

struct Reference {
  tinygltf::Model model;

  explicit Reference(const std::string& path) {
    tinygltf::TinyGLTF loader;
    std::string err, warn;
    const bool binary = path.size() > 4 && path.substr(path.size() - 4) == ".glb";
    const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                           : loader.LoadASCIIFromFile(&model, &err, &warn, path);
    if (!ok) ADD_FAILURE() << "tinygltf: " << err;
  }

  // Accessor elements as doubles (float, or normalized/plain unsigned integers), no sparse.
  std::vector<double> read(int index) const {
    const tinygltf::Accessor& a = model.accessors[size_t(index)];
    EXPECT_FALSE(a.sparse.isSparse);
    const tinygltf::BufferView& view = model.bufferViews[size_t(a.bufferView)];
    const unsigned char* base =
        model.buffers[size_t(view.buffer)].data.data() + view.byteOffset + a.byteOffset;
    const int components = tinygltf::GetNumComponentsInType(uint32_t(a.type));
    const int size = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
    const size_t stride = view.byteStride ? view.byteStride : size_t(components * size);
    std::vector<double> out;
    for (size_t e = 0; e < a.count; ++e)
      for (int c = 0; c < components; ++c) {
        const unsigned char* p = base + e * stride + size_t(c * size);
        double v = 0;
        if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) {
          float f;
          std::memcpy(&f, p, 4);
          v = f;
        } else if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
          v = a.normalized ? p[0] / 255.0 : p[0];
        } else if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
          uint16_t u;
          std::memcpy(&u, p, 2);
          v = a.normalized ? u / 65535.0 : u;
        } else {
          ADD_FAILURE() << "component type " << a.componentType;
        }
        out.push_back(v);
      }
    return out;
  }

  // LINEAR sampling at t, clamped (the samples these tests use are all LINEAR).
  std::vector<double> sample(const tinygltf::Animation& animation, int samplerIndex, double t,
                             bool rotation) const {
    const tinygltf::AnimationSampler& s = animation.samplers[size_t(samplerIndex)];
    EXPECT_EQ(s.interpolation, "LINEAR");
    const std::vector<double> times = read(s.input);
    const std::vector<double> values = read(s.output);
    const size_t n = values.size() / times.size();
    auto key = [&](size_t k) {
      return std::vector<double>(values.begin() + std::ptrdiff_t(k * n),
                                 values.begin() + std::ptrdiff_t((k + 1) * n));
    };
    if (t <= times.front()) return key(0);
    if (t >= times.back()) return key(times.size() - 1);
    size_t k = 0;
    while (times[k + 1] <= t) ++k;
    const double s01 = (t - times[k]) / (times[k + 1] - times[k]);
    std::vector<double> a = key(k), b = key(k + 1), out(n);
    if (rotation) {
      glm::dquat qa = glm::normalize(glm::dquat(a[3], a[0], a[1], a[2]));
      glm::dquat qb = glm::normalize(glm::dquat(b[3], b[0], b[1], b[2]));
      glm::dquat q = glm::normalize(glm::slerp(qa, qb, s01));  // glm: the shortest path
      return {q.x, q.y, q.z, q.w};
    }
    for (size_t c = 0; c < n; ++c) out[c] = a[c] + s01 * (b[c] - a[c]);
    return out;
  }

  // World matrices of every file node at time t (animation 0), and the node's morph weights.
  std::vector<glm::dmat4> worlds(double t, std::map<int, std::vector<double>>* weights = nullptr) const {
    const size_t n = model.nodes.size();
    std::vector<glm::dvec3> T(n), S(n, glm::dvec3(1.0));
    std::vector<glm::dquat> R(n, glm::dquat(1, 0, 0, 0));
    for (size_t i = 0; i < n; ++i) {
      const tinygltf::Node& node = model.nodes[i];
      if (node.translation.size() == 3) T[i] = {node.translation[0], node.translation[1], node.translation[2]};
      if (node.scale.size() == 3) S[i] = {node.scale[0], node.scale[1], node.scale[2]};
      if (node.rotation.size() == 4)
        R[i] = glm::normalize(glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]));
      if (weights && node.mesh >= 0) {
        (*weights)[int(i)] = node.weights.empty() ? model.meshes[size_t(node.mesh)].weights : node.weights;
        if ((*weights)[int(i)].empty())
          (*weights)[int(i)].assign(model.meshes[size_t(node.mesh)].primitives[0].targets.size(), 0.0);
      }
    }
    if (!model.animations.empty()) {
      const tinygltf::Animation& animation = model.animations[0];
      for (const tinygltf::AnimationChannel& c : animation.channels) {
        const size_t i = size_t(c.target_node);
        std::vector<double> v = sample(animation, c.sampler, t, c.target_path == "rotation");
        if (c.target_path == "translation") T[i] = {v[0], v[1], v[2]};
        if (c.target_path == "scale") S[i] = {v[0], v[1], v[2]};
        if (c.target_path == "rotation") R[i] = glm::dquat(v[3], v[0], v[1], v[2]);
        if (c.target_path == "weights" && weights) (*weights)[int(i)] = v;
      }
    }
    std::vector<glm::dmat4> local(n), world(n);
    for (size_t i = 0; i < n; ++i) {
      const tinygltf::Node& node = model.nodes[i];
      if (node.matrix.size() == 16) {
        for (int c = 0; c < 4; ++c)
          for (int r = 0; r < 4; ++r) local[i][c][r] = node.matrix[size_t(4 * c + r)];
      } else {
        local[i] = glm::translate(glm::dmat4(1.0), T[i]) * glm::mat4_cast(R[i]) *
                   glm::scale(glm::dmat4(1.0), S[i]);
      }
    }
    // Recursive from the scene's roots.
    std::vector<std::pair<int, glm::dmat4>> stack;
    for (int root : model.scenes[size_t(std::max(model.defaultScene, 0))].nodes)
      stack.push_back({root, glm::dmat4(1.0)});
    while (!stack.empty()) {
      auto [i, parent] = stack.back();
      stack.pop_back();
      world[size_t(i)] = parent * local[size_t(i)];
      for (int child : model.nodes[size_t(i)].children) stack.push_back({child, world[size_t(i)]});
    }
    return world;
  }

  // The world-space position of every triangle corner of file node `nodeIndex`'s mesh at t,
  // primitive after primitive: skinned (§3.7.3) or morphed (§3.7.2.2) or rigid.
  std::vector<glm::dvec3> corners(int nodeIndex, double t) const {
    std::map<int, std::vector<double>> weights;
    const std::vector<glm::dmat4> world = worlds(t, &weights);
    const tinygltf::Node& node = model.nodes[size_t(nodeIndex)];
    std::vector<glm::dmat4> jointMatrix;
    if (node.skin >= 0) {
      const tinygltf::Skin& skin = model.skins[size_t(node.skin)];
      const std::vector<double> ibm = read(skin.inverseBindMatrices);
      for (size_t j = 0; j < skin.joints.size(); ++j) {
        glm::dmat4 m;
        for (int c = 0; c < 4; ++c)
          for (int r = 0; r < 4; ++r) m[c][r] = ibm[16 * j + size_t(4 * c + r)];
        jointMatrix.push_back(world[size_t(skin.joints[j])] * m);
      }
    }
    std::vector<glm::dvec3> out;
    for (const tinygltf::Primitive& p : model.meshes[size_t(node.mesh)].primitives) {
      std::vector<double> pos = read(p.attributes.at("POSITION"));
      const std::vector<double>& w = weights[nodeIndex];
      for (size_t k = 0; k < p.targets.size(); ++k) {
        auto found = p.targets[k].find("POSITION");
        if (found == p.targets[k].end() || w[k] == 0) continue;
        std::vector<double> delta = read(found->second);
        for (size_t i = 0; i < pos.size(); ++i) pos[i] += w[k] * delta[i];
      }
      std::vector<double> joints, skinWeights;
      if (node.skin >= 0) {
        joints = read(p.attributes.at("JOINTS_0"));
        skinWeights = read(p.attributes.at("WEIGHTS_0"));
      }
      const std::vector<double> indices = read(p.indices);
      for (double index : indices) {
        const size_t v = size_t(index);
        glm::dvec4 rest(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2], 1.0);
        glm::dvec3 q;
        if (node.skin >= 0) {
          glm::dvec4 sum(0.0);
          for (size_t k = 0; k < 4; ++k)
            sum += skinWeights[4 * v + k] * (jointMatrix[size_t(joints[4 * v + k])] * rest);
          q = glm::dvec3(sum);
        } else {
          q = glm::dvec3(world[size_t(nodeIndex)] * rest);
        }
        out.push_back(q);
      }
    }
    return out;
  }
};

cgh::SceneGeometry posedGeometry(const std::string& path, double t) {
  cgh::Scene scene = cgh::importGltf(path);
  anim::poseScene(scene, t, {});
  return anim::buildSceneGeometry(scene, {});
}

double extentOf(const std::vector<glm::dvec3>& points) {
  cgh::Aabb box;
  for (const glm::dvec3& p : points) box.grow(p);
  return glm::length(box.extent());
}

// The file node of the scene's first mesh instance with a skin (or any mesh).
int meshNode(const tinygltf::Model& model) {
  for (size_t i = 0; i < model.nodes.size(); ++i)
    if (model.nodes[i].mesh >= 0) return int(i);
  return -1;
}

void expectCornersMatch(const std::string& file, const std::vector<double>& times) {
  const std::string path = kSamples + file;
  Reference reference(path);
  const int node = meshNode(reference.model);
  ASSERT_GE(node, 0);
  for (double t : times) {
    SCOPED_TRACE(file + " at t = " + std::to_string(t));
    const std::vector<glm::dvec3> expected = reference.corners(node, t);
    const cgh::SceneGeometry g = posedGeometry(path, t);
    ASSERT_EQ(g.position.size(), expected.size());
    // The engine stores a deformed vertex as float32 in world space (anim/deform.h): half
    // a float ulp of the scene's size, and the test's own rounding; 1e-6 of the size bounds both.
    const double tolerance = 1e-6 * extentOf(expected);
    double worst = 0;
    for (size_t k = 0; k < expected.size(); ++k)
      worst = std::max(worst, glm::length(g.position[k] - expected[k]));
    EXPECT_LE(worst, tolerance);
  }
}

// --- skins -----------------------------------------------------------------------------------

TEST(Skinning, SimpleSkinMatchesAnIndependentEvaluation) {
  expectCornersMatch("SimpleSkin/SimpleSkin.gltf", {0.0, 0.7, 1.5, 2.25, 4.9, 9.0});
}

TEST(Skinning, RiggedSimpleMatchesAnIndependentEvaluation) {
  expectCornersMatch("RiggedSimple/RiggedSimple.glb", {0.0, 0.3, 1.04, 1.9, 5.0});
}

TEST(Skinning, CesiumManMatchesAnIndependentEvaluation) {
  expectCornersMatch("CesiumMan/CesiumMan.glb", {0.0, 0.41, 1.0, 1.63, 3.0});
}

TEST(Skinning, TheVerticesActuallyMoveAndTheRestPoseStays) {
  // Not a test that cannot fail: the skinned corners at two times differ by a visible amount,
  // while the rest positions (spec §5) stay the bind pose.
  const std::string path = kSamples + "CesiumMan/CesiumMan.glb";
  cgh::SceneGeometry a = posedGeometry(path, 0.0), b = posedGeometry(path, 0.5);
  double moved = 0;
  for (size_t k = 0; k < a.position.size(); ++k) moved = std::max(moved, glm::length(a.position[k] - b.position[k]));
  EXPECT_GT(moved, 0.05);  // metres: the man walks
  EXPECT_EQ(a.restPosition, b.restPosition);
  cgh::Scene scene = cgh::importGltf(path);
  const cgh::Primitive& p = scene.meshes[0].primitives[0];
  EXPECT_EQ(a.restPosition[0], p.positions[p.indices[0]]);
}

TEST(Skinning, SkinnedNormalsGoByTheInverseTranspose) {
  // A joint with a non-uniform scale: normals must stay perpendicular to the skinned surface.
  // Built in code: one triangle, one joint scaled (1, 4, 1) and rotated.
  cgh::Scene scene;
  scene.sourcePath = "code";
  cgh::Mesh mesh;
  cgh::Primitive p;
  p.positions = {{0, 0, 0}, {1, 1, 0}, {0, 1, 1}};
  const glm::dvec3 n = glm::normalize(glm::cross(glm::dvec3(1, 1, 0), glm::dvec3(0, 1, 1)));
  p.normals.assign(3, glm::vec3(n));
  p.indices = {0, 1, 2};
  p.influenceSets = 2;  // two sets, the second one carrying the weight
  p.joints = {0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0};
  p.weights = {0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0};
  mesh.primitives.push_back(p);
  scene.meshes.push_back(mesh);
  cgh::Node skinned;
  skinned.mesh = 0;
  skinned.skin = 0;
  cgh::Node joint0, joint1;
  joint1.world = glm::scale(glm::rotate(glm::dmat4(1.0), 0.4, glm::dvec3(0, 0, 1)), glm::dvec3(1, 4, 1));
  joint1.world[3] = glm::dvec4(0.1, 0.2, -1.0, 1.0);
  scene.nodes = {skinned, joint0, joint1};
  scene.skins.push_back(cgh::Skin{"s", {1, 2}, {glm::dmat4(1.0), glm::dmat4(1.0)}});
  const cgh::SceneGeometry g = anim::buildSceneGeometry(scene, {});
  ASSERT_EQ(g.position.size(), 3u);
  for (int v = 0; v < 3; ++v)
    EXPECT_LT(glm::length(g.position[size_t(v)] - glm::dvec3(joint1.world * glm::dvec4(glm::dvec3(p.positions[size_t(v)]), 1))), 1e-6);
  const glm::dvec3 e1 = g.position[1] - g.position[0], e2 = g.position[2] - g.position[0];
  const glm::dvec3 normal(g.normal[0]);
  EXPECT_NEAR(glm::length(normal), 1.0, 1e-6);
  EXPECT_LT(std::abs(glm::dot(normal, glm::normalize(e1))), 1e-6);
  EXPECT_LT(std::abs(glm::dot(normal, glm::normalize(e2))), 1e-6);
  // The plain linear part would not be perpendicular: the test can tell.
  const glm::dvec3 wrong = glm::normalize(glm::dmat3(joint1.world) * n);
  EXPECT_GT(std::abs(glm::dot(wrong, glm::normalize(e1))), 1e-2);
}

// --- morph targets -----------------------------------------------------------------------------

TEST(Morphing, AnimatedMorphCubeWeightsAndPositionsMatchAnIndependentEvaluation) {
  const std::string file = "AnimatedMorphCube/AnimatedMorphCube.glb";
  expectCornersMatch(file, {0.0, 0.6, 1.37, 2.0, 3.3, 10.0});
  Reference reference(kSamples + file);
  for (double t : {0.6, 1.37, 3.3}) {
    std::map<int, std::vector<double>> expected;
    reference.worlds(t, &expected);
    cgh::Scene scene = cgh::importGltf(kSamples + file);
    anim::poseScene(scene, t, {});
    ASSERT_EQ(scene.nodes[0].weights.size(), 2u);
    for (size_t k = 0; k < 2; ++k) EXPECT_NEAR(scene.nodes[0].weights[k], expected[0][k], 1e-6);
  }
  // Weights really change through the clip (so the position check above means something).
  cgh::Scene scene = cgh::importGltf(kSamples + file);
  anim::poseScene(scene, 1.37, {});
  EXPECT_GT(std::abs(scene.nodes[0].weights[0]) + std::abs(scene.nodes[0].weights[1]), 0.1);
}

TEST(Morphing, SimpleMorphDefaultMeshWeightsApplyAtRest) {
  const std::string path = kSamples + "SimpleMorph/SimpleMorph.gltf";
  cgh::Scene scene = cgh::importGltf(path);
  ASSERT_EQ(scene.meshes[0].morphTargets, 2);
  EXPECT_EQ(scene.meshes[0].weights, (std::vector<double>{0.5, 0.5}));
  EXPECT_EQ(scene.nodes[0].restWeights, (std::vector<double>{0.5, 0.5}));
  // No animation playing: the mesh's default weights displace the rest pose.
  cgh::Scene unposed = scene;
  unposed.animations.clear();
  const cgh::SceneGeometry g = anim::buildSceneGeometry(unposed, {});
  const cgh::Primitive& p = scene.meshes[0].primitives[0];
  for (size_t k = 0; k < 3; ++k) {
    const uint32_t v = p.indices[k];
    glm::dvec3 expected(p.positions[v]);
    for (size_t i = 0; i < 2; ++i) expected += 0.5 * glm::dvec3(p.targets[i].positions[v]);
    EXPECT_LT(glm::length(g.position[k] - expected), 1e-6);
  }
  expectCornersMatch("SimpleMorph/SimpleMorph.gltf", {0.0, 0.5, 1.25, 3.0, 5.0});
}

// --- malformed skin and morph data -------------------------------------------------------------

std::string importError(const std::string& gltf) {
  test::TempDir dir;
  const std::string path = dir.file("bad.gltf");
  { std::FILE* f = std::fopen(path.c_str(), "wb"); std::fwrite(gltf.data(), 1, gltf.size(), f); std::fclose(f); }
  try {
    cgh::Scene scene = cgh::importGltf(path);
    anim::buildSceneGeometry(scene, {});
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string skinnedTriangle(uint8_t joint, const std::string& weightsAccessor = "") {
  std::vector<uint8_t> bytes;
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) test::append(bytes, v);  // 36
  for (int v = 0; v < 3; ++v)
    for (uint8_t j : {joint, uint8_t(0), uint8_t(0), uint8_t(0)}) test::append(bytes, j);  // 12
  for (int v = 0; v < 3; ++v)
    for (float w : {1.f, 0.f, 0.f, 0.f}) test::append(bytes, w);  // 48
  const std::string weights = weightsAccessor.empty()
      ? R"({"bufferView":2,"componentType":5126,"count":3,"type":"VEC4"})" : weightsAccessor;
  return R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0,1]}],
    "nodes":[{"mesh":0,"skin":0},{"name":"bone"}],
    "skins":[{"name":"rig","joints":[1]}],
    "meshes":[{"primitives":[{"attributes":{"POSITION":0,"JOINTS_0":1,"WEIGHTS_0":2}}]}],
    "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
                 {"bufferView":1,"componentType":5121,"count":3,"type":"VEC4"},)" + weights + R"(],
    "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":12},
                   {"buffer":0,"byteOffset":48,"byteLength":48}],
    "buffers":[{"byteLength":96,"uri":"data:application/octet-stream;base64,)" + test::base64(bytes) + R"("}]})";
}

TEST(SkinImport, JointOutOfRangeIsAnErrorNamingMeshSkinAndNode) {
  EXPECT_EQ(importError(skinnedTriangle(0)), "");
  const std::string message = importError(skinnedTriangle(3));
  EXPECT_NE(message.find("JOINTS_0"), std::string::npos) << message;
  EXPECT_NE(message.find("joint 3 at vertex 0 is out of range for skins[0] ('rig') (1 joints)"), std::string::npos) << message;
  EXPECT_NE(message.find("nodes[0]"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

TEST(SkinImport, WeightsOfTheWrongCountOrTypeAreRefused) {
  std::string m = importError(skinnedTriangle(0, R"({"bufferView":2,"componentType":5126,"count":2,"type":"VEC4"})"));
  EXPECT_NE(m.find("WEIGHTS_0"), std::string::npos) << m;
  EXPECT_NE(m.find("has 2 elements, POSITION has 3"), std::string::npos) << m;
  m = importError(skinnedTriangle(0, R"({"bufferView":2,"componentType":5126,"count":3,"type":"VEC3"})"));
  EXPECT_NE(m.find("must be VEC4"), std::string::npos) << m;
}

// --- the frame runtime -----------------------------------------------------------------------

// Every node's box contains its subtree's triangles, and traversal equals brute force.
void expectBvhSound(const cgh::Bvh& bvh, const cgh::SceneGeometry& g, std::mt19937& rng) {
  const auto& nodes = bvh.nodes;
  std::vector<int> parent(nodes.size(), -1);
  for (size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].count == 0 && !bvh.empty()) parent[nodes[i].first] = parent[nodes[i].first + 1] = int(i);
  auto contains = [&](const cgh::BvhNode& n, const glm::dvec3& p) {
    return p.x >= n.minX && p.x <= n.maxX && p.y >= n.minY && p.y <= n.maxY && p.z >= n.minZ && p.z <= n.maxZ;
  };
  for (size_t i = 0; i < nodes.size() && !bvh.empty(); ++i) {
    if (nodes[i].count == 0) continue;
    for (uint32_t k = nodes[i].first; k < nodes[i].first + nodes[i].count; ++k)
      for (int v = 0; v < 3; ++v) {
        const glm::dvec3& p = g.position[3 * size_t(bvh.primIndex[k]) + size_t(v)];
        for (int a = int(i); a >= 0; a = parent[size_t(a)])
          ASSERT_TRUE(contains(nodes[size_t(a)], p)) << "node " << a << " misses a vertex";
      }
  }
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const glm::dvec3 lo = g.bounds.min, extent = g.bounds.extent();
  for (int r = 0; r < 120; ++r) {
    const glm::dvec3 target = lo + glm::dvec3(u(rng), u(rng), u(rng)) * extent;
    const glm::dvec3 origin = target + glm::dvec3(u(rng) - 0.5, u(rng) - 0.5, 1.0) * (glm::length(extent) + 0.1);
    const glm::dvec3 dir = glm::normalize(target - origin);
    const cgh::BvhHit a = cgh::traverseBvh(bvh, g.position, origin, dir, 0.0, 1e30);
    const cgh::BvhHit b = cgh::intersectBruteForce(g.position, origin, dir, 0.0, 1e30);
    ASSERT_EQ(a.triangle, b.triangle);
    if (a.triangle != UINT32_MAX) {
      ASSERT_EQ(a.hit.t, b.hit.t);
    }
  }
}

TEST(AnimatedScene, RefitKeepsTheBvhSoundAndEqualsAFreshBuildOfEachFrame) {
  std::mt19937 rng(7);
  for (const char* file : {"CesiumMan/CesiumMan.glb", "RiggedSimple/RiggedSimple.glb", "SimpleSkin/SimpleSkin.gltf",
                           "AnimatedMorphCube/AnimatedMorphCube.glb", "BoxAnimated/BoxAnimated.gltf",
                           "InterpolationTest/InterpolationTest.gltf"}) {
    SCOPED_TRACE(file);
    const std::string path = kSamples + file;
    anim::AnimatedSceneOptions options;
    options.selection = anim::AnimationSelection::parse("all");
    anim::AnimatedScene animated(cgh::importGltf(path), options);
    uint64_t refits = 0;
    for (int frame = 0; frame < 24; ++frame) {
      const double t = 0.173 * frame;
      const anim::FrameStats& stats = animated.advance(t);
      refits += stats.refitted;
      expectBvhSound(animated.bvh(), animated.geometry(), rng);
      // The incremental update equals a fresh build of the scene posed at t, bit for bit.
      cgh::Scene fresh = cgh::importGltf(path);
      anim::poseScene(fresh, t, options.selection);
      const cgh::SceneGeometry expected = anim::buildSceneGeometry(fresh, {});
      ASSERT_EQ(animated.geometry().position, expected.position) << "frame " << frame;
      ASSERT_EQ(animated.geometry().normal, expected.normal) << "frame " << frame;
      ASSERT_EQ(animated.geometry().flags, expected.flags) << "frame " << frame;
    }
    EXPECT_GT(refits, 0u);
    EXPECT_EQ(animated.totals().refits, refits);
    EXPECT_EQ(animated.totals().frames, 24u);
  }
}

TEST(AnimatedScene, AStaticSceneDoesNothingAfterItsFirstFrame) {
  anim::AnimatedScene still(cgh::importGltf(std::string(HOLOCAST_SOURCE_DIR) + "/samples/scenes/pyramids.gltf"), {});
  const anim::FrameStats first = still.advance(0.0);
  EXPECT_TRUE(first.posed);
  EXPECT_TRUE(first.change.any());
  EXPECT_FALSE(still.stages().animation);
  EXPECT_FALSE(still.stages().skinning);
  EXPECT_FALSE(still.stages().morphing);
  EXPECT_FALSE(still.stages().refit);
  for (double t : {0.1, 1.0, 7.0}) {
    const anim::FrameStats& s = still.advance(t);
    EXPECT_FALSE(s.posed);
    EXPECT_EQ(s.instancesUpdated, 0u);
    EXPECT_FALSE(s.refitted);
    EXPECT_FALSE(s.change.any());
  }
  EXPECT_EQ(still.totals().poses, 1u);
  EXPECT_EQ(still.totals().refits, 0u);
  EXPECT_EQ(still.totals().rebuilds, 1u);  // the first build
}

TEST(AnimatedScene, OnlyTheInstancesAChannelDrivesAreRecomputed) {
  // InterpolationTest: one cube per clip; playing one clip moves one cube of nine.
  anim::AnimatedSceneOptions options;
  options.selection = anim::AnimationSelection::parse("0");
  anim::AnimatedScene scene(cgh::importGltf(kSamples + "InterpolationTest/InterpolationTest.gltf"), options);
  scene.advance(0.0);
  const size_t instances = scene.geometry().instances.size();
  ASSERT_GT(instances, 2u);
  const anim::FrameStats& s = scene.advance(0.5);
  EXPECT_EQ(s.instancesUpdated, 1u);
  EXPECT_TRUE(s.refitted);
  EXPECT_TRUE(s.change.positions);
  EXPECT_FALSE(s.change.lights);
  // A skinned scene reports its stages; a morphed one does no skinning work.
  anim::AnimatedScene skinned(cgh::importGltf(kSamples + "CesiumMan/CesiumMan.glb"), {});
  skinned.advance(0);
  EXPECT_TRUE(skinned.stages().skinning);
  EXPECT_FALSE(skinned.stages().morphing);
  anim::AnimatedScene morphed(cgh::importGltf(kSamples + "AnimatedMorphCube/AnimatedMorphCube.glb"), {});
  morphed.advance(0);
  EXPECT_FALSE(morphed.stages().skinning);
  EXPECT_TRUE(morphed.stages().morphAnimation);
}

TEST(AnimatedScene, ADegradedTreeIsRebuiltAndCounted) {
  // A threshold just above 1 makes any loss of quality trigger a rebuild.
  anim::AnimatedSceneOptions options;
  options.rebuildThreshold = 1.0 + 1e-9;
  anim::AnimatedScene scene(cgh::importGltf(kSamples + "CesiumMan/CesiumMan.glb"), options);
  scene.advance(0.0);
  uint64_t rebuilt = 0;
  for (int f = 1; f <= 10; ++f) rebuilt += scene.advance(0.1 * f).rebuilt;
  EXPECT_GT(rebuilt, 0u);
  EXPECT_EQ(scene.totals().rebuilds, rebuilt + 1);
  EXPECT_EQ(scene.totals().refits, 10u);
  // The default threshold keeps the tree for a short walk.
  anim::AnimatedScene relaxed(cgh::importGltf(kSamples + "CesiumMan/CesiumMan.glb"), {});
  relaxed.advance(0.0);
  for (int f = 1; f <= 3; ++f) relaxed.advance(0.01 * f);
  EXPECT_EQ(relaxed.totals().rebuilds, 1u);
  EXPECT_LT(relaxed.last().sahRatio, cgh::kBvhRebuildThreshold);
}

// --- baking: the animated hologram equals the baked one ------------------------------------

TEST(Bake, HologramOfAnAnimatedSceneEqualsTheHologramOfItsBakedPose) {
  cgh::HologramSettings s;
  s.width = 12;
  s.height = 10;
  s.pitch = 8e-6;
  s.wavelength = 532e-9;
  s.thetaStep = 0.12 * 3.14159265358979323846 / 180.0;
  s.stride = 1;
  const cgh::Fan fan = cgh::makeFan(s);
  for (const char* file : {"RiggedSimple/RiggedSimple.glb", "AnimatedMorphCube/AnimatedMorphCube.glb",
                           "BoxAnimated/BoxAnimated.gltf", "SimpleSkin/SimpleSkin.gltf"}) {
    SCOPED_TRACE(file);
    const std::string path = kSamples + file;
    cgh::Scene scene = cgh::importGltf(path);
    anim::PlacementOptions placement;
    placement.fitDistance = 0.02;
    placement.fitHalfAngle = fan.thetaMax;
    const cgh::Aabb reference = anim::fitReferenceBounds(scene, {}, placement);
    placement.fitReference = &reference;
    const double t = 0.83;
    anim::poseScene(scene, t, {});
    const cgh::SceneGeometry animated = anim::buildSceneGeometry(scene, placement);

    test::TempDir dir;
    cgh::GltfBuilder builder;
    anim::bakePose(scene, builder);
    builder.write(dir.file("baked.gltf"));
    cgh::Scene baked = cgh::importGltf(dir.file("baked.gltf"));
    EXPECT_TRUE(baked.animations.empty());
    EXPECT_TRUE(baked.skins.empty());
    const cgh::SceneGeometry still = anim::buildSceneGeometry(baked, placement);
    ASSERT_EQ(still.position.size(), animated.position.size());
    EXPECT_EQ(still.restPosition, animated.restPosition);

    const auto a = cgh::computeHologramCpu(animated, cgh::buildBvh(animated.position), s, fan);
    const auto b = cgh::computeHologramCpu(still, cgh::buildBvh(still.position), s, fan);
    EXPECT_GT(a.raysHit, 0u);
    const double error = test::relativeError(b.field, a.field);
    EXPECT_LE(error, 1e-4);  // spec §9
    std::printf("[ bake     ] %s: %llu rays hit, baked against animated %.3g\n", file,
                static_cast<unsigned long long>(a.raysHit), error);
  }
}

}  // namespace
}  // namespace holocast

namespace holocast {
namespace {

struct Cli {
  int status = -1;
  std::string out;
};

Cli runCli(const test::TempDir& dir, const std::string& args) {
  const std::string out = dir.file("stdout.txt");
  const std::string command = std::string("'") + HOLOCAST_CLI + "' " + args + " >'" + out + "' 2>&1";
  const int raw = std::system(command.c_str());
  Cli r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128;
  std::FILE* f = std::fopen(out.c_str(), "rb");
  if (f) {
    char buffer[4096];
    size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) r.out.append(buffer, n);
    std::fclose(f);
  }
  return r;
}

TEST(SceneCommand, JsonGivesMorphWeightsSkinsAndStagesAndBakes) {
  test::TempDir dir;
  Cli r = runCli(dir, "scene '" + kSamples + "AnimatedMorphCube/AnimatedMorphCube.glb' --time 1.37s --json");
  ASSERT_EQ(r.status, 0) << r.out;
  nlohmann::json j = nlohmann::json::parse(r.out);
  cgh::Scene scene = cgh::importGltf(kSamples + "AnimatedMorphCube/AnimatedMorphCube.glb");
  anim::poseScene(scene, 1.37, {});
  ASSERT_EQ(j["nodes"][0]["weights"].size(), 2u);
  for (size_t k = 0; k < 2; ++k)
    EXPECT_DOUBLE_EQ(j["nodes"][0]["weights"][k].get<double>(), scene.nodes[0].weights[k]);
  EXPECT_TRUE(j["stages"]["morphing"].get<bool>());
  EXPECT_TRUE(j["stages"]["morph_animation"].get<bool>());
  EXPECT_FALSE(j["stages"]["skinning"].get<bool>());

  const std::string baked = dir.file("man.gltf");
  r = runCli(dir, "scene '" + kSamples + "RiggedSimple/RiggedSimple.glb' --time 0.5s --json --bake '" + baked + "'");
  ASSERT_EQ(r.status, 0) << r.out;
  j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["stages"]["skinning"].get<bool>());
  EXPECT_TRUE(j["stages"]["refit"].get<bool>());
  ASSERT_EQ(j["skins"].size(), 1u);
  EXPECT_EQ(j["skins"][0]["joints"], nlohmann::json::array({3, 4}));
  cgh::Scene still = cgh::importGltf(baked);
  EXPECT_TRUE(still.animations.empty());
  EXPECT_TRUE(still.skins.empty());
  // The skinned instance's bounds in the JSON are those of the posed (skinned) vertices.
  const cgh::SceneGeometry g = anim::buildSceneGeometry(still, {});
  const nlohmann::json& box = j["meshes"][0]["instances"][0]["bounds"];
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(box["min"][c].get<double>(), g.bounds.min[c], 1e-6);
    EXPECT_NEAR(box["max"][c].get<double>(), g.bounds.max[c], 1e-6);
  }
}

}  // namespace
}  // namespace holocast

#include "holocast/gpu/hologram_pass.h"

namespace holocast {
namespace {

TEST(AnimatedScene, TheGpuGetsOnlyWhatChangedAndMatchesAFreshPassEveryFrame) {
  cgh::HologramSettings s;
  s.width = 10;
  s.height = 8;
  s.thetaStep = 0.15 * 3.14159265358979323846 / 180.0;
  s.stride = 1;
  const cgh::Fan fan = cgh::makeFan(s);
  auto ctx = test::makeValidatedContext();
  {
    anim::AnimatedSceneOptions options;
    options.placement.fitDistance = 0.02;
    options.placement.fitHalfAngle = fan.thetaMax;
    anim::AnimatedScene scene(cgh::importGltf(kSamples + "RiggedSimple/RiggedSimple.glb"), options);
    scene.advance(0.0);
    gpu::HologramPass pass(*ctx, scene.geometry(), scene.bvh());
    for (int f = 1; f <= 3; ++f) {
      const anim::FrameStats& stats = scene.advance(0.3 * f);
      ASSERT_TRUE(stats.change.positions);
      const uint64_t before = pass.bytesUploaded();
      pass.update(scene.geometry(), scene.bvh(), stats.change);
      const uint64_t sent = pass.bytesUploaded() - before;
      const uint64_t triangles = scene.geometry().triangleCount();
      // Positions, normals and nodes; never the static per-triangle data, materials or texels.
      EXPECT_EQ(sent, triangles * (72 + 40) + scene.bvh().nodes.size() * sizeof(cgh::BvhNode) +
                          (stats.change.topology ? triangles * 72 : 0));
      const gpu::GpuHologram updated = pass.compute(s, fan);
      gpu::HologramPass fresh(*ctx, scene.geometry(), scene.bvh());
      const gpu::GpuHologram expected = fresh.compute(s, fan);
      EXPECT_EQ(updated.field, expected.field) << "frame " << f;
      EXPECT_GT(updated.raysHit, 0u);
    }
  }
  {
    // A still scene: nothing to send after the first frame.
    anim::AnimatedScene still(cgh::importGltf(std::string(HOLOCAST_SOURCE_DIR) + "/samples/scenes/pyramids.gltf"), {});
    still.advance(0.0);
    gpu::HologramPass pass(*ctx, still.geometry(), still.bvh());
    const uint64_t atStart = pass.bytesUploaded();
    for (int f = 1; f <= 3; ++f) pass.update(still.geometry(), still.bvh(), still.advance(0.5 * f).change);
    EXPECT_EQ(pass.bytesUploaded(), atStart);
  }
  EXPECT_NO_VALIDATION(*ctx);
}

}  // namespace
}  // namespace holocast

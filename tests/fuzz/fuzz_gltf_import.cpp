// The glTF import (cgh/gltf_import.h), .gltf and .glb alike (told by the magic, as importGltf
// does): the input is the file. An accepted scene must keep the Scene contract (cgh/scene.h:
// indices in range, arrays of matching sizes, finite geometry, checked keyframes), and is then
// posed as `holocast stream` poses it (anim::AnimatedScene, every animation playing), which
// reads all of it: skins, morph targets, animation samplers, the BVH.
// External URIs resolve inside a directory that does not exist, so no input reads a file.
#include <cmath>
#include <cstdint>
#include <vector>

#include "holocast/anim/animated_scene.h"
#include "holocast/cgh/gltf_import.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

using namespace holocast;
using fuzz::require;

// Posing is linear in the triangles; beyond this the run would test speed, not the parser.
constexpr size_t kMaxPosedTriangles = size_t(1) << 16;

bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

void checkScene(const cgh::Scene& scene) {
  const size_t nodes = scene.nodes.size();
  auto optionalIndex = [](int index, size_t count) {
    return index == -1 || (index >= 0 && size_t(index) < count);
  };
  for (size_t i = 0; i < nodes; ++i) {
    const cgh::Node& node = scene.nodes[i];
    require(node.parent < int(i) && node.parent >= -1, "a node's parent is not before it");
    require(optionalIndex(node.mesh, scene.meshes.size()), "a node's mesh is out of range");
    require(optionalIndex(node.camera, scene.cameras.size()), "a node's camera is out of range");
    require(optionalIndex(node.skin, scene.skins.size()), "a node's skin is out of range");
    if (node.mesh >= 0) {
      const size_t targets = size_t(scene.meshes[size_t(node.mesh)].morphTargets);
      require(node.weights.size() == targets && node.restWeights.size() == targets,
              "a node's morph weights are not one per target");
    }
  }
  for (const cgh::Mesh& mesh : scene.meshes) {
    require(mesh.morphTargets >= 0 && mesh.weights.size() == size_t(mesh.morphTargets),
            "a mesh's default weights are not one per target");
    for (const cgh::Primitive& p : mesh.primitives) {
      const size_t n = p.positions.size();
      require(p.indices.size() % 3 == 0, "a primitive's indices are not whole triangles");
      for (uint32_t index : p.indices) require(index < n, "an index is out of range");
      for (const glm::vec3& v : p.positions) require(finite(v), "a position is not finite");
      require(p.normals.empty() || p.normals.size() == n, "normals are not one per vertex");
      for (const glm::vec3& v : p.normals) require(finite(v), "a normal is not finite");
      require(p.restPositions.empty() || p.restPositions.size() == n,
              "rest positions are not one per vertex");
      require(p.texcoords.empty() || p.texcoords.size() == n, "texcoords are not one per vertex");
      for (const glm::vec2& t : p.texcoords)
        require(std::isfinite(t.x) && std::isfinite(t.y), "a texcoord is not finite");
      require(p.targets.size() == size_t(mesh.morphTargets) || p.targets.empty(),
              "a primitive's morph targets are not the mesh's count");
      for (const cgh::MorphTarget& t : p.targets) {
        require(t.positions.empty() || t.positions.size() == n, "a morph target's size");
        require(t.normals.empty() || t.normals.size() == n, "a morph target's size");
      }
      const size_t influences = n * size_t(p.influenceSets) * 4;
      require(
          p.influenceSets >= 0 && p.joints.size() == influences && p.weights.size() == influences,
          "joints and weights are not 4 per set per vertex");
      require(p.material == -1 || (p.material >= 0 && size_t(p.material) < scene.materials.size()),
              "a primitive's material is out of range");
    }
  }
  // The joint numbers of a skinned mesh index the joints of every skin it is drawn with.
  for (const cgh::Node& node : scene.nodes) {
    if (node.mesh < 0 || node.skin < 0) continue;
    const size_t joints = scene.skins[size_t(node.skin)].joints.size();
    for (const cgh::Primitive& p : scene.meshes[size_t(node.mesh)].primitives)
      for (uint16_t j : p.joints) require(j < joints || p.influenceSets == 0, "a joint number");
  }
  for (const cgh::Skin& skin : scene.skins) {
    require(skin.inverseBind.size() == skin.joints.size(), "inverse binds are not one per joint");
    for (int joint : skin.joints)
      require(joint >= 0 && size_t(joint) < nodes, "a skin's joint is not a scene node");
  }
  for (const cgh::Material& m : scene.materials)
    require(optionalIndex(m.baseColorTexture, scene.textures.size()),
            "a material's texture is out of range");
  for (const cgh::Texture& t : scene.textures)
    require(t.linearRgb.size() == size_t(t.width) * size_t(t.height) * 3,
            "a texture's texels are not width x height");
  for (const cgh::Animation& a : scene.animations) {
    require(std::isfinite(a.duration) && a.duration >= 0, "an animation's duration");
    for (const cgh::AnimationSampler& s : a.samplers) {
      for (size_t k = 0; k < s.times.size(); ++k)
        require(std::isfinite(s.times[k]) && (k == 0 || s.times[k - 1] <= s.times[k]),
                "keyframe times are not finite and non-decreasing");
      const size_t perKey = s.interpolation == cgh::Interpolation::CubicSpline ? 3 : 1;
      require(s.values.size() == s.times.size() * size_t(s.components) * perKey,
              "a sampler's values are not one per key");
    }
    for (const cgh::AnimationChannel& c : a.channels) {
      require(c.sampler >= 0 && size_t(c.sampler) < a.samplers.size(),
              "a channel's sampler is out of range");
      require(optionalIndex(c.node, nodes), "a channel's node is out of range");
      require(!a.samplers[size_t(c.sampler)].times.empty(), "a channel's sampler is empty");
    }
  }
}

size_t posedTriangles(const cgh::Scene& scene) {
  size_t triangles = 0;
  for (const cgh::Node& node : scene.nodes) {
    if (node.mesh < 0) continue;
    for (const cgh::Primitive& p : scene.meshes[size_t(node.mesh)].primitives)
      triangles += p.indices.size() / 3;
  }
  return triangles;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  cgh::Scene scene;
  if (!fuzz::attempt([&] {
        scene = cgh::importGltfFromMemory(std::vector<unsigned char>(data, data + size),
                                          "/nonexistent-holocast-fuzz/scene.gltf");
      }))
    return 0;
  checkScene(scene);
  if (posedTriangles(scene) > kMaxPosedTriangles) return 0;

  anim::AnimatedSceneOptions options;
  options.selection = anim::AnimationSelection::parse("all");
  options.placement.fitDistance = 0.1;
  options.placement.fitHalfAngle = 0.2;
  fuzz::attempt([&] {
    anim::AnimatedScene animated(std::move(scene), options);
    animated.advance(0.0);
    animated.advance(0.37);
    animated.advance(1e6);
  });
  return 0;
}

// glTF 2.0 import (Khronos glTF 2.0 specification, sections cited inline).
//
// tinygltf parses the structure (nodes, meshes, accessors, materials, ...). The container (.glb
// chunks), the buffers and the images are handled by holocast (cgh/gltf_container.cpp), the
// accessors are checked and decoded by cgh/gltf_accessors.cpp, and this file reads the objects;
// everything read from the buffers is checked: tinygltf 2.7 does not bounds-check accessors, buffer views or index values, reads
// past the end of a .glb whose BIN chunk overruns the file, hands image bufferViews to the
// decoder unchecked, and recurses without limit into nested JSON.
#include "holocast/cgh/gltf_import.h"
#include "holocast/cgh/tiny_gltf_include.h"

#include <fcntl.h>
#include <stb_image.h>  // the decoder is libstb (Debian's stb package)
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <new>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <system_error>

#include "holocast/cgh/error.h"
#include "holocast/cgh/gltf_detail.h"
#include "holocast/cgh/png_check.h"
#include "holocast/cgh/system_memory.h"
namespace holocast::cgh {

namespace {

using namespace gltf_detail;

// --- the importer --------------------------------------------------------------------------------

class Importer {
 public:
  Importer(std::string file, std::string baseDir, const tinygltf::Model& model,
           std::vector<SourceBuffer> buffers, std::vector<SourceImage> images,
           DetachedIndices detachedIndices)
      : file_(std::move(file)),
        baseDir_(std::move(baseDir)),
        model_(model),
        buffers_(std::move(buffers)),
        images_(std::move(images)),
        detachedIndices_(std::move(detachedIndices)),
        quantized_(std::find(model.extensionsUsed.begin(), model.extensionsUsed.end(),
                             "KHR_mesh_quantization") != model.extensionsUsed.end()) {}

  Scene run();

 private:
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throwInput(oneLine(file_ + ": " + where + ": " + what));
  }
  void warn(const std::string& what) { scene_.warnings.push_back(oneLine(what)); }

  template <typename Vector>
  size_t checkIndex(int index, const Vector& array, const char* arrayName,
                    const std::string& where) const {
    if (index < 0 || size_t(index) >= array.size())
      fail(where, std::to_string(index) + " is not an index into " + arrayName + " (" +
                      std::to_string(array.size()) + " " + arrayName + ")");
    return size_t(index);
  }

  // Counts `bytes` more of decoded vertex and index data against kMaxDecodedBytes, and with the
  // textures' against half the memory available at the start of the import (the other half is
  // for the scene they become: flattened, a triangle takes 180 bytes against the ~48 of its
  // decoded vertices and indices), refused before they are allocated; the array read is
  // converted into a second one of its size, held with it for a moment.
  void spend(uint64_t bytes, const std::string& where) {
    decodedBytes_ += bytes;
    if (decodedBytes_ > kMaxDecodedBytes)
      fail(where, "the meshes decode to more than holocast's limit of " +
                      std::to_string(kMaxDecodedBytes >> 30) + " GiB");
    checkMemory(where, bytes);
  }
  void checkMemory(const std::string& where, uint64_t transient = 0) const {
    const uint64_t total = decodedBytes_ + textureBytes_ + transient;
    if (memory_.known() && total > memory_.bytes / 2)
      fail(where, "the meshes and textures decode to more than half the memory available (the rest is "
                  "for their scene): they need " + describeShortfall(total, memory_));
  }

  void checkFinite(const std::vector<double>& values, const std::string& where) const {
    for (size_t i = 0; i < values.size(); ++i)
      if (!std::isfinite(values[i])) fail(where + "[" + std::to_string(i) + "]", "is not finite");
  }

  std::vector<int> sceneRoots();
  std::vector<int> importNodes();  // returns file node -> Scene::nodes index (-1: not in scene)
  glm::dmat4 localTransform(const tinygltf::Node& node, const std::string& at) const;
  void importLights();
  int nodeLight(const tinygltf::Node& node, const std::string& at) const;
  void importMaterials();
  bool importTexture(size_t textureIndex);  // false: unusable, with a warning
  void readTextureTransform(size_t materialIndex, const tinygltf::TextureInfo& info,
                            const std::string& at, Material& material);
  void transformTexcoords(int materialIndex, std::vector<glm::vec2>& texcoords) const;
  void importMesh(size_t meshIndex);
  void importSkins(const std::vector<int>& sceneIndexOf);
  void importAnimations();
  void importSampler(size_t animationIndex, size_t samplerIndex, AnimationPath path, int components,
                     const std::string& at);
  void decodeMeshoptViews();
  void decodeDraco(const tinygltf::Primitive& source, int indicesAccessor, const std::string& at);
  std::optional<Primitive> importPrimitive(size_t meshIndex, size_t primitiveIndex);
  ViewBytes viewBytes(int viewIndex, const std::string& where) const;
  template <typename T>
  std::vector<T> readAccessor(int accessorIndex, const std::string& where,
                              const AccessorRequirement& requirement);

  std::string file_;
  std::string baseDir_;  // external URIs are relative to it
  const tinygltf::Model& model_;
  std::vector<SourceBuffer> buffers_;  // the file's buffers, by index (tinygltf's are empty)
  std::vector<SourceImage> images_;    // the file's images, by index (tinygltf's are empty)
  DetachedIndices detachedIndices_;   // indices that tinygltf was not shown
  Scene scene_;
  std::vector<int> lightSlot_;  // file light -> Scene::lights index; -1: skipped
  // Per material, the KHR_texture_transform of its base colour texture as the affine map
  // uv' = (m[0] u + m[1] v + m[2], m[3] u + m[4] v + m[5]); empty = none.
  std::vector<std::vector<double>> uvTransform_;
  uint64_t decodedBytes_ = 0;   // vertex and index data decoded so far (kMaxDecodedBytes)
  uint64_t texturePixels_ = 0;  // texels decoded so far (kMaxTotalTexturePixels)
  uint64_t textureBytes_ = 0;   // what their decoding holds: the image and its linear RGB
  AvailableMemory memory_ = availableMemory();
  bool quantized_ = false;      // the file declares KHR_mesh_quantization
  // EXT_meshopt_compression views, decoded (by view index), and accessors that a Draco
  // primitive decoded (by accessor index): they stand in for the file's bytes.
  std::map<size_t, std::vector<unsigned char>> decodedViews_;
  std::map<int, std::vector<unsigned char>> decodedAccessors_;
};

Scene Importer::run() {
  scene_.sourcePath = file_;
  scene_.cameras.reserve(model_.cameras.size());
  for (const tinygltf::Camera& camera : model_.cameras)
    scene_.cameras.push_back(Camera{camera.name, camera.type != "orthographic"});
  // Every material, light and mesh is read and checked, whether the scene uses it or not.
  decodeMeshoptViews();
  importMaterials();
  importLights();
  scene_.meshes.resize(model_.meshes.size());
  for (size_t i = 0; i < model_.meshes.size(); ++i) importMesh(i);
  importSkins(importNodes());
  importAnimations();
  return std::move(scene_);
}

// Spec §3.5.1: the default scene, else scene 0, else (no scenes) every node that is no
// node's child.
std::vector<int> Importer::sceneRoots() {
  if (!model_.scenes.empty()) {
    size_t sceneIndex = model_.defaultScene == -1
                            ? 0
                            : checkIndex(model_.defaultScene, model_.scenes, "scenes", "scene");
    return model_.scenes[sceneIndex].nodes;
  }
  std::vector<bool> isChild(model_.nodes.size(), false);
  for (const tinygltf::Node& node : model_.nodes)
    for (int child : node.children)
      if (child >= 0 && size_t(child) < isChild.size()) isChild[size_t(child)] = true;
  std::vector<int> roots;
  for (size_t i = 0; i < model_.nodes.size(); ++i)
    if (!isChild[i]) roots.push_back(int(i));
  return roots;
}

// Depth-first and iterative (a hostile file may nest nodes deeper than the stack), so the
// nodes come out parents first and world transforms are one forward pass.
std::vector<int> Importer::importNodes() {
  std::vector<int> roots = sceneRoots();
  const std::string sceneWhere =
      model_.scenes.empty()
          ? std::string("nodes")
          : "scenes[" + std::to_string(std::max(model_.defaultScene, 0)) + "].nodes";
  std::vector<int> sceneIndexOf(model_.nodes.size(), -1);  // file node -> Scene::nodes index
  struct Pending {
    int fileIndex;
    int parent;  // Scene::nodes index
    std::string where;
  };
  std::vector<Pending> stack;
  for (size_t i = roots.size(); i-- > 0;)
    stack.push_back({roots[i], -1, sceneWhere + "[" + std::to_string(i) + "]"});
  while (!stack.empty()) {
    Pending item = std::move(stack.back());
    stack.pop_back();
    size_t fileIndex = checkIndex(item.fileIndex, model_.nodes, "nodes", item.where);
    const tinygltf::Node& source = model_.nodes[fileIndex];
    const std::string at = pointer("nodes", fileIndex);
    const std::string named = pointer("nodes", fileIndex, source.name);
    if (sceneIndexOf[fileIndex] >= 0) {
      // Spec §3.5.3: the node hierarchy is a set of disjoint trees.
      bool cycle = false;
      for (int a = item.parent; a >= 0; a = scene_.nodes[size_t(a)].parent)
        if (scene_.nodes[size_t(a)].gltfIndex == int(fileIndex)) cycle = true;
      fail(named, cycle ? "is its own ancestor (the node hierarchy has a cycle)"
                        : "is reached twice from the scene (a node has at most one parent)");
    }
    Node node;
    node.name = source.name;
    node.parent = item.parent;
    node.gltfIndex = int(fileIndex);
    node.local = localTransform(source, at);
    node.hasMatrix = !source.matrix.empty();
    if (!node.hasMatrix) {
      // localTransform has checked the sizes and the finiteness.
      if (!source.translation.empty())
        node.translation = {source.translation[0], source.translation[1], source.translation[2]};
      if (!source.scale.empty()) node.scale = {source.scale[0], source.scale[1], source.scale[2]};
      if (!source.rotation.empty()) {
        glm::dvec4 q{source.rotation[0], source.rotation[1], source.rotation[2],
                     source.rotation[3]};
        node.rotation = q / std::sqrt(glm::dot(q, q));
      }
    }
    node.world =
        item.parent >= 0 ? scene_.nodes[size_t(item.parent)].world * node.local : node.local;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        if (!std::isfinite(node.world[c][r])) fail(named, "its world transform is not finite");
    if (source.mesh != -1)
      node.mesh = int(checkIndex(source.mesh, model_.meshes, "meshes", at + ".mesh"));
    if (source.camera != -1)
      node.camera = int(checkIndex(source.camera, model_.cameras, "cameras", at + ".camera"));
    node.light = nodeLight(source, at);
    if (source.skin != -1)  // the file's index; importSkins maps it to Scene::skins
      node.skin = int(checkIndex(source.skin, model_.skins, "skins", at + ".skin"));
    if (node.mesh >= 0) {
      // Spec §3.7.2.2: node.weights overrides mesh.weights, with one weight per target.
      const Mesh& mesh = scene_.meshes[size_t(node.mesh)];
      node.restWeights = mesh.weights;
      if (!source.weights.empty()) {
        if (source.weights.size() != size_t(mesh.morphTargets))
          fail(named + ".weights", "has " + std::to_string(source.weights.size()) +
                                       " weights; its mesh has " +
                                       std::to_string(mesh.morphTargets) + " morph targets");
        checkFinite(source.weights, at + ".weights");
        node.restWeights = source.weights;
      }
      node.weights = node.restWeights;
    }
    int self = int(scene_.nodes.size());
    sceneIndexOf[fileIndex] = self;
    scene_.nodes.push_back(std::move(node));
    for (size_t i = source.children.size(); i-- > 0;)
      stack.push_back({source.children[i], self, at + ".children[" + std::to_string(i) + "]"});
  }
  return sceneIndexOf;
}

// Spec §3.7.3: the skins the scene's nodes use. A skin is applied where it can be: its joints
// are nodes of the scene and its mesh has JOINTS_0/WEIGHTS_0; otherwise the mesh is drawn
// unskinned, with a warning. Joint numbers beyond the skin's joints are refused.
void Importer::importSkins(const std::vector<int>& sceneIndexOf) {
  std::vector<int> slot(model_.skins.size(), -2);  // -2: not read yet; -1: unusable
  for (Node& node : scene_.nodes) {
    if (node.skin < 0) {
      if (node.mesh >= 0) {
        const Mesh& mesh = scene_.meshes[size_t(node.mesh)];
        for (const Primitive& p : mesh.primitives)
          if (p.influenceSets > 0) {
            warn(described("node", size_t(node.gltfIndex), node.name) + ": " +
                 described("mesh", size_t(node.mesh), mesh.name) +
                 " has JOINTS/WEIGHTS but the node has no skin; drawn unskinned");
            break;
          }
      }
      continue;
    }
    const size_t fileSkin = size_t(node.skin);
    const tinygltf::Skin& source = model_.skins[fileSkin];
    const std::string at = pointer("skins", fileSkin, source.name);
    if (slot[fileSkin] == -2) {
      slot[fileSkin] = -1;
      Skin skin;
      skin.name = source.name;
      if (source.joints.empty()) fail(at + ".joints", "is empty");
      bool usable = true;
      for (size_t j = 0; j < source.joints.size(); ++j) {
        size_t joint =
            checkIndex(source.joints[j], model_.nodes, "nodes", at + ".joints[" + std::to_string(j) + "]");
        if (sceneIndexOf[joint] < 0) usable = false;
        skin.joints.push_back(sceneIndexOf[joint]);
      }
      if (source.inverseBindMatrices != -1) {
        std::vector<float> m = readAccessor<float>(source.inverseBindMatrices,
                                                   at + ".inverseBindMatrices", kInverseBindRequirement);
        if (m.size() != 16 * source.joints.size())
          fail(at + ".inverseBindMatrices",
               "has " + std::to_string(m.size() / 16) + " matrices for " +
                   std::to_string(source.joints.size()) + " joints");
        for (size_t j = 0; j < source.joints.size(); ++j) {
          glm::dmat4 inverse(1.0);
          for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) inverse[c][r] = m[16 * j + size_t(4 * c + r)];
          skin.inverseBind.push_back(inverse);
        }
      } else {
        skin.inverseBind.assign(source.joints.size(), glm::dmat4(1.0));  // spec: identity
      }
      if (!usable) {
        warn(described("skin", fileSkin, source.name) +
             ": a joint is not in the scene; its meshes are drawn unskinned");
      } else {
        slot[fileSkin] = int(scene_.skins.size());
        scene_.skins.push_back(std::move(skin));
      }
    }
    const std::string named = pointer("nodes", size_t(node.gltfIndex), node.name);
    node.skin = slot[fileSkin];
    if (node.skin < 0) continue;
    bool influenced = false;
    if (node.mesh >= 0) {
      const Mesh& mesh = scene_.meshes[size_t(node.mesh)];
      const size_t jointCount = scene_.skins[size_t(node.skin)].joints.size();
      for (size_t p = 0; p < mesh.primitives.size(); ++p) {
        const Primitive& primitive = mesh.primitives[p];
        influenced |= primitive.influenceSets > 0;
        for (size_t k = 0; k < primitive.joints.size(); ++k)
          if (primitive.joints[k] >= jointCount) {
            const size_t perVertex = size_t(primitive.influenceSets) * 4;
            fail(pointer("meshes", size_t(node.mesh), mesh.name) + " primitive " +
                     std::to_string(p) + ": JOINTS_" + std::to_string(k % perVertex / 4),
                 "joint " + std::to_string(primitive.joints[k]) + " at vertex " +
                     std::to_string(k / perVertex) + " is out of range for " + at + " (" +
                     std::to_string(jointCount) + " joints), used by " + named);
          }
      }
    }
    if (!influenced) {
      warn(described("node", size_t(node.gltfIndex), node.name) +
           ": has a skin but its mesh has no JOINTS_0/WEIGHTS_0; the skin is not applied");
      node.skin = -1;
    }
  }
}

// Spec §3.5.2: a column-major matrix, or T * R * S.
glm::dmat4 Importer::localTransform(const tinygltf::Node& node, const std::string& at) const {
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16)
      fail(at + ".matrix", "has " + std::to_string(node.matrix.size()) + " numbers, not 16");
    checkFinite(node.matrix, at + ".matrix");
    glm::dmat4 m(1.0);
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m[c][r] = node.matrix[size_t(4 * c + r)];
    return m;
  }
  auto sized = [&](const std::vector<double>& v, size_t n, const char* field) {
    if (!v.empty() && v.size() != n)
      fail(at + "." + field,
           "has " + std::to_string(v.size()) + " numbers, not " + std::to_string(n));
    checkFinite(v, at + "." + field);
  };
  sized(node.translation, 3, "translation");
  sized(node.rotation, 4, "rotation");
  sized(node.scale, 3, "scale");
  glm::dvec3 t(0.0), s(1.0);
  if (!node.translation.empty())
    t = {node.translation[0], node.translation[1], node.translation[2]};
  if (!node.scale.empty()) s = {node.scale[0], node.scale[1], node.scale[2]};
  double x = 0, y = 0, z = 0, w = 1;
  if (!node.rotation.empty()) {
    x = node.rotation[0], y = node.rotation[1], z = node.rotation[2], w = node.rotation[3];
    // Spec: unit quaternions; a slightly denormalized one (float round-off in exporters) is
    // normalized rather than allowed to scale.
    double length = std::sqrt(x * x + y * y + z * z + w * w);
    if (!(length > 0) || !std::isfinite(length))
      fail(at + ".rotation", "is not a rotation quaternion");
    x /= length, y /= length, z /= length, w /= length;
  }
  return composeTrs(t, {x, y, z, w}, s);
}

// Spec §3.11. Every channel that targets a node is read and checked, whether the node is in
// the scene or not; samplers are read through the channels that use them, so that a message
// names both ("animations[0] ('Walk').channels[2] (nodes[4] rotation): samplers[1].output: ...").
void Importer::importAnimations() {
  std::vector<int> sceneIndexOf(model_.nodes.size(), -1);
  for (size_t i = 0; i < scene_.nodes.size(); ++i)
    sceneIndexOf[size_t(scene_.nodes[i].gltfIndex)] = int(i);
  scene_.animations.resize(model_.animations.size());
  for (size_t a = 0; a < model_.animations.size(); ++a) {
    const tinygltf::Animation& source = model_.animations[a];
    Animation& animation = scene_.animations[a];
    animation.name = source.name;
    animation.samplers.resize(source.samplers.size());
    const std::string animationAt = pointer("animations", a, source.name);
    for (size_t c = 0; c < source.channels.size(); ++c) {
      const tinygltf::AnimationChannel& channel = source.channels[c];
      std::string at = animationAt + ".channels[" + std::to_string(c) + "]";
      // Spec §3.11: without a target node the channel is an extension's (KHR_animation_pointer)
      // and is ignored here.
      if (channel.target_node == -1) {
        warn(described("animation", a, source.name) + " channel " + std::to_string(c) +
             ": no target node (path " + quoted(channel.target_path) + "); ignored");
        continue;
      }
      const size_t nodeIndex =
          checkIndex(channel.target_node, model_.nodes, "nodes", at + ".target.node");
      AnimationPath path;
      int components = 0;
      if (channel.target_path == "translation") {
        path = AnimationPath::Translation, components = 3;
      } else if (channel.target_path == "rotation") {
        path = AnimationPath::Rotation, components = 4;
      } else if (channel.target_path == "scale") {
        path = AnimationPath::Scale, components = 3;
      } else if (channel.target_path == "weights") {
        path = AnimationPath::Weights;
        const tinygltf::Node& target = model_.nodes[nodeIndex];
        if (target.mesh >= 0 && size_t(target.mesh) < scene_.meshes.size())
          components = scene_.meshes[size_t(target.mesh)].morphTargets;
        if (components == 0)
          fail(at + ".target", "animates the morph weights of " + pointer("nodes", nodeIndex) +
                                   ", whose mesh has no morph targets");
      } else {
        warn(described("animation", a, source.name) + " channel " + std::to_string(c) + ": path " +
             quoted(channel.target_path) + " not supported; ignored");
        continue;
      }
      at += " (" + pointer("nodes", nodeIndex, model_.nodes[nodeIndex].name) + " " +
            channel.target_path + ")";
      // Spec §3.11: an animated node has TRS properties, never a matrix.
      if (!model_.nodes[nodeIndex].matrix.empty() && path != AnimationPath::Weights)
        fail(at, "targets a node with a matrix (glTF allows only TRS on animated nodes)");
      const size_t samplerIndex =
          checkIndex(channel.sampler, source.samplers, "samplers", at + ".sampler");
      importSampler(a, samplerIndex, path, components, at);
      AnimationChannel out;
      out.sampler = int(samplerIndex);
      out.node = sceneIndexOf[nodeIndex];
      out.gltfNode = int(nodeIndex);
      out.path = path;
      animation.channels.push_back(out);
      animation.duration =
          std::max(animation.duration, double(animation.samplers[samplerIndex].times.back()));
    }
  }
}

void Importer::importSampler(size_t animationIndex, size_t samplerIndex, AnimationPath path,
                             int components, const std::string& channelAt) {
  const tinygltf::AnimationSampler& source =
      model_.animations[animationIndex].samplers[samplerIndex];
  AnimationSampler& sampler = scene_.animations[animationIndex].samplers[samplerIndex];
  const std::string at = channelAt + ": samplers[" + std::to_string(samplerIndex) + "]";
  if (!sampler.times.empty()) {  // read for an earlier channel
    if (sampler.components != components)
      fail(at, "is shared by channels whose values have " + std::to_string(sampler.components) +
                   " and " + std::to_string(components) + " components");
    return;
  }
  if (source.interpolation == "STEP") {
    sampler.interpolation = Interpolation::Step;
  } else if (source.interpolation == "LINEAR") {
    sampler.interpolation = Interpolation::Linear;
  } else if (source.interpolation == "CUBICSPLINE") {
    sampler.interpolation = Interpolation::CubicSpline;
  } else {
    fail(at + ".interpolation",
         quoted(source.interpolation) + " is not STEP, LINEAR or CUBICSPLINE");
  }
  // readAccessor refuses non-finite values.
  std::vector<float> times =
      readAccessor<float>(source.input, at + ".input", kAnimationInputRequirement);
  // Spec §3.11: times strictly increase. A decrease is refused; an equal pair (which an
  // accessor without a bufferView, all zeros, cannot avoid) makes a jump: the later key wins.
  bool repeated = false;
  for (size_t k = 1; k < times.size(); ++k) {
    if (times[k] < times[k - 1])
      fail(at + ".input", "keyframe times decrease at key " + std::to_string(k) + " (" +
                              formatNumber(times[k - 1]) + " s, then " + formatNumber(times[k]) +
                              " s)");
    repeated |= times[k] == times[k - 1];
  }
  if (repeated)
    warn(described("animation", animationIndex, model_.animations[animationIndex].name) +
         " sampler " + std::to_string(samplerIndex) +
         ": keyframe times repeat; the later key of each pair wins");
  const AccessorRequirement& requirement =
      path == AnimationPath::Rotation  ? kAnimationRotationRequirement
      : path == AnimationPath::Weights ? kAnimationWeightsRequirement
                                       : kAnimationVec3Requirement;
  std::vector<float> values = readAccessor<float>(source.output, at + ".output", requirement);
  const size_t perKey =
      size_t(components) * (sampler.interpolation == Interpolation::CubicSpline ? 3 : 1);
  if (values.size() != times.size() * perKey) {
    const size_t typeComponents = path == AnimationPath::Weights ? 1 : size_t(components);
    fail(at + ".output", "has " + std::to_string(values.size() / typeComponents) + " elements; " +
                             std::to_string(times.size()) + " keys need " +
                             std::to_string(times.size() * perKey / typeComponents));
  }
  sampler.components = components;
  sampler.times = std::move(times);
  sampler.values = std::move(values);
}

// KHR_lights_punctual lights (directional, point and spot; other types are skipped with a
// warning).
void Importer::importLights() {
  lightSlot_.assign(model_.lights.size(), -1);
  for (size_t i = 0; i < model_.lights.size(); ++i) {
    const tinygltf::Light& source = model_.lights[i];
    const std::string at = "extensions.KHR_lights_punctual.lights[" + std::to_string(i) + "]";
    Light light;
    light.name = source.name;
    if (source.type == "directional") {
      light.type = LightType::Directional;
    } else if (source.type == "point") {
      light.type = LightType::Point;
    } else if (source.type == "spot") {
      light.type = LightType::Spot;
      // The extension: 0 <= innerConeAngle < outerConeAngle <= pi/2. An outer angle past pi/2
      // by no more than a float's rounding of it (exporters that write floats) is pi/2.
      constexpr double kHalfPi = 1.57079632679489661923;
      const double inner = source.spot.innerConeAngle, outer = source.spot.outerConeAngle;
      if (!std::isfinite(inner) || !std::isfinite(outer) || !(inner >= 0) || !(inner < outer) ||
          !(outer <= kHalfPi + 1e-7))
        fail(at + ".spot", "innerConeAngle " + formatNumber(inner) + " and outerConeAngle " +
                               formatNumber(outer) +
                               " are not 0 <= inner < outer <= pi/2 (radians)");
      light.innerConeAngle = inner;
      light.outerConeAngle = std::min(outer, kHalfPi);
    } else {
      warn(described("light", i, source.name) + ": type " + quoted(source.type) +
           " not supported, skipped");
      continue;
    }
    if (!source.color.empty()) {
      if (source.color.size() != 3)
        fail(at + ".color", "has " + std::to_string(source.color.size()) + " numbers, not 3");
      checkFinite(source.color, at + ".color");
      light.color = {source.color[0], source.color[1], source.color[2]};
      if (light.color.r < 0 || light.color.g < 0 || light.color.b < 0)
        fail(at + ".color", "has a negative component");
    }
    if (!std::isfinite(source.intensity) || source.intensity < 0)
      fail(at + ".intensity", formatNumber(source.intensity) + " is not a non-negative number");
    if (!std::isfinite(source.range) || source.range < 0)
      fail(at + ".range", formatNumber(source.range) + " is not a non-negative number");
    light.intensity = source.intensity;
    light.range = source.range;
    lightSlot_[i] = int(scene_.lights.size());
    scene_.lights.push_back(std::move(light));
  }
}

// KHR_lights_punctual on a node: {"light": index}. Returns the Scene::lights index, or -1 for
// none or a skipped light.
int Importer::nodeLight(const tinygltf::Node& node, const std::string& at) const {
  auto found = node.extensions.find("KHR_lights_punctual");
  if (found == node.extensions.end()) return -1;
  const std::string where = at + ".extensions.KHR_lights_punctual.light";
  const tinygltf::Value& ext = found->second;
  if (!ext.IsObject() || !ext.Has("light") || !ext.Get("light").IsNumber())
    fail(where, "is missing or not a number");
  double value = ext.Get("light").GetNumberAsDouble();
  if (!(value >= 0 && value < double(INT_MAX)) || value != std::floor(value))
    fail(where, formatNumber(value) + " is not a light index");
  return lightSlot_[checkIndex(int(value), model_.lights, "lights", where)];
}

void Importer::importMaterials() {
  scene_.textures.resize(model_.textures.size());
  std::vector<bool> textureDone(model_.textures.size(), false);
  std::vector<bool> textureUsable(model_.textures.size(), false);
  scene_.materials.reserve(model_.materials.size());
  for (size_t i = 0; i < model_.materials.size(); ++i) {
    const tinygltf::Material& source = model_.materials[i];
    const std::string at = pointer("materials", i) + ".pbrMetallicRoughness";
    Material material;
    material.name = source.name;
    const std::vector<double>& factor = source.pbrMetallicRoughness.baseColorFactor;
    if (factor.size() != 4)
      fail(at + ".baseColorFactor", "has " + std::to_string(factor.size()) + " numbers, not 4");
    checkFinite(factor, at + ".baseColorFactor");
    material.baseColorFactor = {factor[0], factor[1], factor[2], factor[3]};
    const tinygltf::TextureInfo& info = source.pbrMetallicRoughness.baseColorTexture;
    if (info.index != -1) {
      size_t texture =
          checkIndex(info.index, model_.textures, "textures", at + ".baseColorTexture.index");
      if (info.texCoord < 0 || info.texCoord > 255)
        fail(at + ".baseColorTexture.texCoord",
             std::to_string(info.texCoord) + " is not a TEXCOORD set");
      if (!textureDone[texture]) {
        textureUsable[texture] = importTexture(texture);
        textureDone[texture] = true;
      }
      if (textureUsable[texture]) {
        material.baseColorTexture = int(texture);
        material.texCoord = info.texCoord;
        readTextureTransform(i, info, at + ".baseColorTexture", material);
      }
    }

    // spec §3's self-luminous term: emissiveFactor × KHR_materials_emissive_strength.
    const std::string materialAt = pointer("materials", i);
    const std::vector<double>& emissive = source.emissiveFactor;
    if (emissive.size() != 3)
      fail(materialAt + ".emissiveFactor",
           "has " + std::to_string(emissive.size()) + " numbers, not 3");
    checkFinite(emissive, materialAt + ".emissiveFactor");
    if (emissive[0] < 0 || emissive[1] < 0 || emissive[2] < 0)
      fail(materialAt + ".emissiveFactor", "has a negative component");
    material.emissiveFactor = {emissive[0], emissive[1], emissive[2]};
    if (auto found = source.extensions.find("KHR_materials_emissive_strength");
        found != source.extensions.end()) {
      const std::string where = materialAt + ".extensions.KHR_materials_emissive_strength";
      if (!found->second.IsObject()) fail(where, "is not an object");
      if (found->second.Has("emissiveStrength")) {
        const tinygltf::Value& value = found->second.Get("emissiveStrength");
        const double strength = value.IsNumber() ? value.GetNumberAsDouble() : -1.0;
        if (!std::isfinite(strength) || strength < 0)
          fail(where + ".emissiveStrength", "is not a non-negative number");
        material.emissiveStrength = strength;
      }
    }
    // An emissive texture would need its own texture coordinates and sampling on every
    // backend; without it the factor alone would light the whole surface, so the material
    // does not emit.
    if (source.emissiveTexture.index != -1 && material.emissiveStrength > 0 &&
        material.emissiveFactor != glm::dvec3(0.0)) {
      warn(described("material", i, source.name) +
           ": emissiveTexture not supported; the material's emission is left out");
      material.emissiveFactor = glm::dvec3(0.0);
    }
    scene_.materials.push_back(std::move(material));
  }
}

// --- KHR_texture_transform -----------------------------------------------------------------------
// The base colour texture is the only one holocast samples, so its transform is applied to the
// primitives' texcoords once, at import (exact: the map is affine and the texture the only user).

// The extension on a base colour texture: offset, rotation and scale as the affine map
// T(offset) · R(rotation) · S(scale) with the rows R = [[cos, sin], [−sin, cos]], so that
// u' = cos·su·u + sin·sv·v + ou and v' = −sin·su·u + cos·sv·v + ov: the rotation of the
// extension's sample model (TextureTransformTest) and of its implementations (the extension's
// GLSL listing, read column-major, is the transpose); and texCoord, which overrides the
// TextureInfo's set.
void Importer::readTextureTransform(size_t materialIndex, const tinygltf::TextureInfo& info,
                                    const std::string& at, Material& material) {
  auto found = info.extensions.find("KHR_texture_transform");
  if (found == info.extensions.end()) return;
  const std::string where = at + ".extensions.KHR_texture_transform";
  const tinygltf::Value& ext = found->second;
  if (!ext.IsObject()) fail(where, "is not an object");
  auto pair = [&](const char* field, double fallback) {
    std::array<double, 2> v{fallback, fallback};
    if (!ext.Has(field)) return v;
    const tinygltf::Value& array = ext.Get(field);
    if (!array.IsArray() || array.ArrayLen() != 2)
      fail(where + "." + field, "is not an array of 2 numbers");
    for (int k = 0; k < 2; ++k) {
      const tinygltf::Value& x = array.Get(k);
      if (!x.IsNumber() || !std::isfinite(x.GetNumberAsDouble()))
        fail(where + "." + field, "is not an array of 2 finite numbers");
      v[size_t(k)] = x.GetNumberAsDouble();
    }
    return v;
  };
  const std::array<double, 2> offset = pair("offset", 0.0), scale = pair("scale", 1.0);
  double rotation = 0.0;
  if (ext.Has("rotation")) {
    const tinygltf::Value& r = ext.Get("rotation");
    if (!r.IsNumber() || !std::isfinite(r.GetNumberAsDouble()))
      fail(where + ".rotation", "is not a finite number");
    rotation = r.GetNumberAsDouble();
  }
  if (ext.Has("texCoord")) {
    const tinygltf::Value& t = ext.Get("texCoord");
    const double set = t.IsNumber() ? t.GetNumberAsDouble() : -1.0;
    if (!(set >= 0 && set <= 255) || set != std::floor(set))
      fail(where + ".texCoord", "is not a TEXCOORD set");
    material.texCoord = int(set);
  }
  const double c = std::cos(rotation), s = std::sin(rotation);
  if (uvTransform_.size() <= materialIndex) uvTransform_.resize(materialIndex + 1);
  uvTransform_[materialIndex] = {c * scale[0],  s * scale[1], offset[0],
                                 -s * scale[0], c * scale[1], offset[1]};
}

// The material's texture transform applied to a primitive's texcoords (in double, rounded once).
void Importer::transformTexcoords(int materialIndex, std::vector<glm::vec2>& texcoords) const {
  if (materialIndex < 0 || size_t(materialIndex) >= uvTransform_.size()) return;
  const std::vector<double>& m = uvTransform_[size_t(materialIndex)];
  if (m.empty()) return;
  for (glm::vec2& uv : texcoords) {
    const double u = uv.x, v = uv.y;
    uv = glm::vec2(float(m[0] * u + m[1] * v + m[2]), float(m[3] * u + m[4] * v + m[5]));
  }
}

// Decodes a baseColor texture's image (PNG or JPEG, spec §3.8.2) to linear RGB.
bool Importer::importTexture(size_t textureIndex) {
  const tinygltf::Texture& source = model_.textures[textureIndex];
  const std::string at = pointer("textures", textureIndex);
  // Spec §3.8.3: without a source an extension supplies the image; none that holocast knows.
  if (source.source == -1) {
    warn(described("texture", textureIndex, source.name) +
         ": no image source; materials using it are untextured");
    return false;
  }
  size_t imageIndex = checkIndex(source.source, images_, "images", at + ".source");
  const SourceImage& image = images_[imageIndex];
  const std::string imageAt = pointer("textures", textureIndex, source.name) + ": " +
                              pointer("images", imageIndex, image.name);
  std::vector<unsigned char> encoded;
  const unsigned char* bytes = nullptr;
  size_t byteCount = 0;
  if (image.bufferView != -1) {
    if (!image.uri.empty()) fail(imageAt, "has both uri and bufferView");
    ViewBytes view = viewBytes(image.bufferView, imageAt);
    bytes = view.data;
    byteCount = view.size;
  } else if (!image.uri.empty()) {
    std::string why;
    if (!readUri(baseDir_, image.uri, &encoded, &why)) fail(imageAt, why);
    bytes = encoded.data();
    byteCount = encoded.size();
  } else {
    fail(imageAt, "has neither uri nor bufferView");
  }
  if (byteCount == 0) fail(imageAt, "the image data is empty");
  if (byteCount > size_t(INT_MAX)) fail(imageAt, "the image data is larger than 2 GiB");
  const int size = int(byteCount);

  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  bool png = size >= 8 && std::memcmp(bytes, kPng, 8) == 0;
  bool jpeg = size >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF;
  // Only the formats glTF 2.0 allows reach stb_image, which decodes many more.
  if (!png && !jpeg) fail(imageAt, "is neither PNG nor JPEG (the image formats of glTF 2.0)");
  if (png)
    if (const std::string problem = pngChunkProblem({bytes, byteCount}); !problem.empty())
      fail(imageAt, "cannot be decoded: " + problem);
  int width = 0, height = 0, channels = 0;
  if (!stbi_info_from_memory(bytes, size, &width, &height, &channels))
    fail(imageAt, std::string("cannot be decoded: ") + stbi_failure_reason());
  if (width <= 0 || height <= 0 || uint64_t(width) * uint64_t(height) > kMaxTexturePixels)
    fail(imageAt, std::to_string(width) + "x" + std::to_string(height) +
                      " pixels is outside holocast's limit of " +
                      std::to_string(kMaxTexturePixels) + " pixels");
  texturePixels_ += uint64_t(width) * uint64_t(height);
  if (texturePixels_ > kMaxTotalTexturePixels)
    fail(imageAt, "the textures decode to more than holocast's limit of " +
                      std::to_string(kMaxTotalTexturePixels) + " pixels in all");
  // 12 bytes a texel of linear RGB, beside up to 8 of the decoded image while it is converted.
  textureBytes_ += uint64_t(width) * uint64_t(height) * 20;
  checkMemory(imageAt);
  stbi_set_flip_vertically_on_load_thread(0);  // row 0 at the top, as glTF addresses v = 0
  const bool sixteenBit = stbi_is_16_bit_from_memory(bytes, size) != 0;
  std::unique_ptr<void, void (*)(void*)> pixels(
      sixteenBit
          ? static_cast<void*>(stbi_load_16_from_memory(bytes, size, &width, &height, &channels, 0))
          : static_cast<void*>(stbi_load_from_memory(bytes, size, &width, &height, &channels, 0)),
      stbi_image_free);
  if (!pixels) fail(imageAt, std::string("cannot be decoded: ") + stbi_failure_reason());
  if (width <= 0 || height <= 0 || uint64_t(width) * uint64_t(height) > kMaxTexturePixels ||
      channels < 1 || channels > 4)
    fail(imageAt, "decodes to an unexpected size");

  // One table per bit depth: the sRGB EOTF of every code value.
  const int levels = sixteenBit ? 65536 : 256;
  std::vector<float> linear(static_cast<size_t>(levels));
  for (int v = 0; v < levels; ++v)
    linear[size_t(v)] = float(srgbToLinear(double(v) / (levels - 1)));

  Texture texture;
  texture.name = !source.name.empty() ? source.name : image.name;
  texture.width = width;
  texture.height = height;
  const size_t texels = size_t(width) * size_t(height);
  texture.linearRgb.resize(texels * 3);
  // 1 channel: grey; 2: grey, alpha; 3: RGB; 4: RGBA. Alpha is not used (spec §3).
  const int colourChannels = channels >= 3 ? 3 : 1;
  for (size_t t = 0; t < texels; ++t) {
    for (int c = 0; c < 3; ++c) {
      size_t sample = t * size_t(channels) + size_t(colourChannels == 3 ? c : 0);
      unsigned code = sixteenBit ? static_cast<const uint16_t*>(pixels.get())[sample]
                                 : static_cast<const unsigned char*>(pixels.get())[sample];
      texture.linearRgb[t * 3 + size_t(c)] = linear[code];
    }
  }

  if (source.sampler != -1) {
    size_t samplerIndex = checkIndex(source.sampler, model_.samplers, "samplers", at + ".sampler");
    const tinygltf::Sampler& sampler = model_.samplers[samplerIndex];
    const std::string samplerAt = pointer("samplers", samplerIndex);
    auto wrap = [&](int mode, const char* field) {
      switch (mode) {
        case TINYGLTF_TEXTURE_WRAP_REPEAT:
          return TextureWrap::Repeat;
        case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE:
          return TextureWrap::ClampToEdge;
        case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT:
          return TextureWrap::MirroredRepeat;
        default:
          fail(samplerAt + "." + field, std::to_string(mode) + " is not a glTF wrap mode");
      }
    };
    texture.wrapS = wrap(sampler.wrapS, "wrapS");
    texture.wrapT = wrap(sampler.wrapT, "wrapT");
    if (sampler.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST) {
      texture.nearest = true;
    } else if (sampler.magFilter != -1 && sampler.magFilter != TINYGLTF_TEXTURE_FILTER_LINEAR) {
      fail(samplerAt + ".magFilter",
           std::to_string(sampler.magFilter) + " is not a glTF magnification filter");
    }
  }
  scene_.textures[textureIndex] = std::move(texture);
  return true;
}

void Importer::importMesh(size_t meshIndex) {
  const tinygltf::Mesh& source = model_.meshes[meshIndex];
  Mesh& mesh = scene_.meshes[meshIndex];
  mesh.name = source.name;
  const std::string at = pointer("meshes", meshIndex, source.name);
  for (size_t p = 0; p < source.primitives.size(); ++p) {
    const int targets = int(source.primitives[p].targets.size());
    // Spec §3.7.2.2: every primitive of a mesh has the same number of morph targets.
    if (p > 0 && targets != mesh.morphTargets)
      fail(at + ".primitives[" + std::to_string(p) + "].targets",
           "has " + std::to_string(targets) + " morph targets; primitive 0 has " +
               std::to_string(mesh.morphTargets));
    mesh.morphTargets = targets;
  }
  mesh.weights.assign(size_t(mesh.morphTargets), 0.0);
  if (!source.weights.empty()) {
    if (source.weights.size() != size_t(mesh.morphTargets))
      fail(at + ".weights", "has " + std::to_string(source.weights.size()) +
                                " weights for " + std::to_string(mesh.morphTargets) +
                                " morph targets");
    checkFinite(source.weights, at + ".weights");
    mesh.weights = source.weights;
  }
  for (size_t p = 0; p < source.primitives.size(); ++p)
    if (std::optional<Primitive> primitive = importPrimitive(meshIndex, p))
      mesh.primitives.push_back(std::move(*primitive));
}

std::optional<Primitive> Importer::importPrimitive(size_t meshIndex, size_t primitiveIndex) {
  const tinygltf::Mesh& mesh = model_.meshes[meshIndex];
  const tinygltf::Primitive& source = mesh.primitives[primitiveIndex];
  const std::string at =
      pointer("meshes", meshIndex) + ".primitives[" + std::to_string(primitiveIndex) + "]";
  const std::string name =
      described("mesh", meshIndex, mesh.name) + " primitive " + std::to_string(primitiveIndex);

  static const char* const kModeNames[] = {"POINTS", "LINES", "LINE_LOOP", "LINE_STRIP"};
  if (source.mode >= TINYGLTF_MODE_POINTS && source.mode <= TINYGLTF_MODE_LINE_STRIP) {
    warn(name + ": mode " + kModeNames[source.mode] + " not supported, skipped");
    return std::nullopt;
  }
  if (source.mode < TINYGLTF_MODE_TRIANGLES || source.mode > TINYGLTF_MODE_TRIANGLE_FAN)
    fail(at + ".mode", std::to_string(source.mode) + " is not a glTF primitive mode");

  auto attribute = [&](const std::string& semantic) -> int {
    auto found = source.attributes.find(semantic);
    return found == source.attributes.end() ? -1 : found->second;
  };
  int indicesAccessor = source.indices;
  if (auto detached = detachedIndices_.find({meshIndex, primitiveIndex});
      detached != detachedIndices_.end())
    indicesAccessor = detached->second;
  if (source.extensions.count("KHR_draco_mesh_compression") != 0)
    decodeDraco(source, indicesAccessor, at);

  // Spec §3.7.2.1: without POSITION the primitive is not rendered.
  int positionAccessor = attribute("POSITION");
  if (positionAccessor == -1) {
    warn(name + ": no POSITION attribute, skipped");
    return std::nullopt;
  }

  Primitive primitive;
  const std::string positionAt = at + ".attributes.POSITION";
  std::vector<float> positions =
      readAccessor<float>(positionAccessor, positionAt, kPositionRequirement);
  const size_t vertexCount = positions.size() / 3;
  if (vertexCount > size_t(UINT32_MAX)) fail(positionAt, "has more than 2^32 - 1 vertices");
  primitive.positions.resize(vertexCount);
  for (size_t v = 0; v < vertexCount; ++v)
    primitive.positions[v] = {positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]};
  positions = {};

  auto sameCount = [&](size_t count, const std::string& where) {
    if (count != vertexCount)
      fail(where, "has " + std::to_string(count) + " elements, POSITION has " +
                      std::to_string(vertexCount));
  };
  if (int normalAccessor = attribute("NORMAL"); normalAccessor != -1) {
    const std::string normalAt = at + ".attributes.NORMAL";
    std::vector<float> normals = readAccessor<float>(normalAccessor, normalAt, kNormalRequirement);
    sameCount(normals.size() / 3, normalAt);
    primitive.normals.resize(vertexCount);
    for (size_t v = 0; v < vertexCount; ++v)
      primitive.normals[v] = {normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]};
  }

  // holocast's own attribute (glTF allows application-specific ones named "_..."): the rest pose
  // of a baked frame, so that its phase field stays where the animated scene had it (spec §5).
  if (int restAccessor = attribute("_REST_POSITION"); restAccessor != -1) {
    const std::string restAt = at + ".attributes._REST_POSITION";
    std::vector<float> rest = readAccessor<float>(restAccessor, restAt, kPositionRequirement);
    sameCount(rest.size() / 3, restAt);
    primitive.restPositions.resize(vertexCount);
    for (size_t v = 0; v < vertexCount; ++v)
      primitive.restPositions[v] = {rest[3 * v], rest[3 * v + 1], rest[3 * v + 2]};
  }

  // Spec §3.7.2.2: morph targets displace POSITION and NORMAL (others are not used here).
  for (size_t t = 0; t < source.targets.size(); ++t) {
    MorphTarget target;
    for (const auto& [semantic, accessor] : source.targets[t]) {
      const std::string targetAt =
          at + ".targets[" + std::to_string(t) + "]." + semantic;
      if (semantic != "POSITION" && semantic != "NORMAL") continue;
      std::vector<float> deltas = readAccessor<float>(
          accessor, targetAt,
          semantic == "POSITION" ? kMorphDeltaRequirement : kMorphNormalDeltaRequirement);
      sameCount(deltas.size() / 3, targetAt);
      std::vector<glm::vec3>& out = semantic == "POSITION" ? target.positions : target.normals;
      out.resize(vertexCount);
      for (size_t v = 0; v < vertexCount; ++v)
        out[v] = {deltas[3 * v], deltas[3 * v + 1], deltas[3 * v + 2]};
    }
    if (!target.normals.empty() && primitive.normals.empty()) target.normals.clear();
    primitive.targets.push_back(std::move(target));
  }

  // Spec §3.7.3.1: JOINTS_n / WEIGHTS_n, sets 0, 1, ... without gaps, in pairs.
  int sets = 0;
  while (attribute("JOINTS_" + std::to_string(sets)) != -1 ||
         attribute("WEIGHTS_" + std::to_string(sets)) != -1)
    ++sets;
  for (int set = 0; set < sets; ++set) {
    const std::string n = std::to_string(set);
    const int jointsAccessor = attribute("JOINTS_" + n), weightsAccessor = attribute("WEIGHTS_" + n);
    if (jointsAccessor == -1 || weightsAccessor == -1)
      fail(at + ".attributes", "has " + std::string(jointsAccessor == -1 ? "WEIGHTS_" : "JOINTS_") +
                                   n + " without " + (jointsAccessor == -1 ? "JOINTS_" : "WEIGHTS_") + n);
  }
  if (sets > 0) {
    primitive.influenceSets = sets;
    spend(uint64_t(vertexCount) * uint64_t(sets) * 4 * (sizeof(uint16_t) + sizeof(float)), at);
    primitive.joints.resize(vertexCount * size_t(sets) * 4);
    primitive.weights.resize(vertexCount * size_t(sets) * 4);
    for (int set = 0; set < sets; ++set) {
      const std::string n = std::to_string(set);
      const std::string jointsAt = at + ".attributes.JOINTS_" + n;
      const std::string weightsAt = at + ".attributes.WEIGHTS_" + n;
      std::vector<uint32_t> joints =
          readAccessor<uint32_t>(attribute("JOINTS_" + n), jointsAt, kJointsRequirement);
      sameCount(joints.size() / 4, jointsAt);
      std::vector<float> weights =
          readAccessor<float>(attribute("WEIGHTS_" + n), weightsAt, kWeightsRequirement);
      sameCount(weights.size() / 4, weightsAt);
      for (size_t v = 0; v < vertexCount; ++v)
        for (size_t k = 0; k < 4; ++k) {
          const size_t slot = (v * size_t(sets) + size_t(set)) * 4 + k;
          primitive.joints[slot] = uint16_t(joints[4 * v + k]);  // unsigned short at most
          if (weights[4 * v + k] < 0)
            fail(weightsAt, "weight " + formatNumber(weights[4 * v + k]) + " at vertex " +
                                std::to_string(v) + " is negative");
          primitive.weights[slot] = weights[4 * v + k];
        }
    }
  }

  if (source.material != -1) {
    primitive.material =
        int(checkIndex(source.material, model_.materials, "materials", at + ".material"));
    const Material& material = scene_.materials[size_t(primitive.material)];
    if (material.baseColorTexture >= 0) {
      const std::string semantic = "TEXCOORD_" + std::to_string(material.texCoord);
      if (int texcoordAccessor = attribute(semantic); texcoordAccessor != -1) {
        const std::string texcoordAt = at + ".attributes." + semantic;
        std::vector<float> texcoords =
            readAccessor<float>(texcoordAccessor, texcoordAt, kTexcoordRequirement);
        sameCount(texcoords.size() / 2, texcoordAt);
        primitive.texcoords.resize(vertexCount);
        for (size_t v = 0; v < vertexCount; ++v)
          primitive.texcoords[v] = {texcoords[2 * v], texcoords[2 * v + 1]};
        transformTexcoords(primitive.material, primitive.texcoords);  // KHR_texture_transform
      } else {
        warn(name + ": no " + semantic + " for the base colour texture of " +
             described("material", size_t(primitive.material), material.name) +
             "; the primitive has no texture coordinates");
      }
    }
  }

  std::vector<uint32_t> indices;
  const std::string indicesAt = at + ".indices";
  if (indicesAccessor != -1) {
    indices = readAccessor<uint32_t>(indicesAccessor, indicesAt, kIndexRequirement);
    for (size_t i = 0; i < indices.size(); ++i)
      if (indices[i] >= vertexCount)
        fail(indicesAt, "index " + std::to_string(indices[i]) + " at element " + std::to_string(i) +
                            " is out of range (" + std::to_string(vertexCount) + " vertices)");
  } else {
    spend(vertexCount * sizeof(uint32_t), positionAt);
    indices.resize(vertexCount);
    for (size_t v = 0; v < vertexCount; ++v) indices[v] = uint32_t(v);
  }

  // Spec §3.7.2.1 gives each topology's triangles. Vertices left over from whole triangles are
  // dropped, as a GPU draw would (the validator only warns of them).
  const size_t n = indices.size();
  if (source.mode == TINYGLTF_MODE_TRIANGLES) {
    if (n % 3 != 0)
      warn(name + ": " + std::to_string(n) +
           " vertices are not a whole number of triangles; the last " + std::to_string(n % 3) +
           " dropped");
    indices.resize(n - n % 3);
    primitive.indices = std::move(indices);
  } else {
    if (n < 3) warn(name + ": " + std::to_string(n) + " vertices are too few for a triangle");
    spend(n >= 3 ? (n - 2) * 3 * sizeof(uint32_t) : 0, at);
    primitive.indices.reserve(n >= 3 ? (n - 2) * 3 : 0);
    for (size_t i = 0; i + 2 < n; ++i) {
      if (source.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        // p_i = {v_i, v_{i+(1+i%2)}, v_{i+(2-i%2)}}: every triangle keeps the first one's winding.
        primitive.indices.insert(primitive.indices.end(),
                                 {indices[i], indices[i + 1 + i % 2], indices[i + 2 - i % 2]});
      } else {
        // p_i = {v_{i+1}, v_{i+2}, v_0}
        primitive.indices.insert(primitive.indices.end(),
                                 {indices[i + 1], indices[i + 2], indices[0]});
      }
    }
  }
  return primitive;
}

// Every EXT_meshopt_compression buffer view, decoded once before anything reads it.
void Importer::decodeMeshoptViews() {
  for (size_t v = 0; v < model_.bufferViews.size(); ++v) {
    const tinygltf::BufferView& view = model_.bufferViews[v];
    if (view.extensions.count("EXT_meshopt_compression") == 0) continue;
    std::vector<unsigned char> bytes =
        decodeMeshoptView(file_, v, view, buffers_, kMaxDecodedBytes - decodedBytes_);
    spend(bytes.size(), pointer("bufferViews", v));
    decodedViews_[v] = std::move(bytes);
  }
}

// A KHR_draco_mesh_compression primitive: its accessors decoded, for readAccessor.
void Importer::decodeDraco(const tinygltf::Primitive& source, int indicesAccessor,
                           const std::string& at) {
  const tinygltf::Value& ext = source.extensions.at("KHR_draco_mesh_compression");
  const std::string where = at + ".extensions.KHR_draco_mesh_compression.bufferView";
  if (!ext.IsObject() || !ext.Has("bufferView") || !ext.Get("bufferView").IsNumber())
    fail(where, "is missing or not a number");
  const double view = ext.Get("bufferView").GetNumberAsDouble();
  if (!(view >= 0 && view < double(INT_MAX)) || view != std::floor(view))
    fail(where, formatNumber(view) + " is not a buffer view index");
  const ViewBytes compressed = viewBytes(int(view), where);
  for (auto& [accessor, bytes] : decodeDracoPrimitive(file_, at, model_, source, indicesAccessor,
                                                      compressed, kMaxDecodedBytes - decodedBytes_)) {
    spend(bytes.size(), at);
    decodedAccessors_[accessor] = std::move(bytes);
  }
}

// The bytes of a buffer view, checked to lie inside its buffer (or decoded, for a compressed
// one).
ViewBytes Importer::viewBytes(int viewIndex, const std::string& where) const {
  size_t v = checkIndex(viewIndex, model_.bufferViews, "bufferViews", where + ".bufferView");
  if (auto decoded = decodedViews_.find(v); decoded != decodedViews_.end())
    return {decoded->second.data(), decoded->second.size()};
  const tinygltf::BufferView& view = model_.bufferViews[v];
  const std::string viewAt = where + ": " + pointer("bufferViews", v);
  size_t b = checkIndex(view.buffer, buffers_, "buffers", viewAt + ".buffer");
  const SourceBuffer& buffer = buffers_[b];
  if (!buffer.unavailable.empty()) fail(viewAt + ": " + pointer("buffers", b), buffer.unavailable);
  if (view.byteOffset > buffer.byteLength ||
      view.byteLength > buffer.byteLength - view.byteOffset) {
    std::string needs = view.byteOffset > SIZE_MAX - view.byteLength
                            ? "more than 2^64"
                            : std::to_string(view.byteOffset + view.byteLength);
    fail(viewAt, "range exceeds buffers[" + std::to_string(b) + "] (needs " + needs +
                     " bytes, has " + std::to_string(buffer.byteLength) + ")");
  }
  return {buffer.storage->data() + view.byteOffset, view.byteLength};
}

// Reads an accessor (spec §3.6) into count * components values of T, after checking its type
// against `requirement` and every byte it touches against its buffer view and buffer; applies
// sparse substitution (spec §3.6.2.3). Floats must be finite.
template <typename T>
std::vector<T> Importer::readAccessor(int accessorIndex, const std::string& where,
                                      const AccessorRequirement& requirement) {
  size_t index = checkIndex(accessorIndex, model_.accessors, "accessors", where);
  const tinygltf::Accessor& accessor = model_.accessors[index];
  const std::string at = where + ": " + pointer("accessors", index);
  auto allows = [&](const AccessorRequirement& r) {
    bool componentAllowed = false;
    for (auto [componentType, normalized] : r.components)
      componentAllowed |=
          accessor.componentType == componentType && accessor.normalized == normalized;
    return accessor.type == r.type && componentAllowed;
  };
  const AccessorRequirement& allowed =
      quantized_ && requirement.withQuantization ? *requirement.withQuantization : requirement;
  if (!allows(allowed)) {
    const bool hint = !quantized_ && requirement.withQuantization &&
                      allows(*requirement.withQuantization);
    fail(at, "must be " + std::string(allowed.description) + ", is " + typeName(accessor.type) +
                 " " + componentName(accessor.componentType, accessor.normalized) +
                 (hint ? " (allowed by KHR_mesh_quantization, which the file does not declare in "
                         "extensionsUsed)"
                       : ""));
  }
  const size_t components = size_t(typeComponents(accessor.type));
  const size_t bytesPerComponent = size_t(componentBytes(accessor.componentType));
  const size_t elementBytes = components * bytesPerComponent;
  const size_t count = accessor.count;
  if (count < 1) fail(at + ".count", "must be at least 1");

  std::vector<T> values;
  if (auto decoded = decodedAccessors_.find(int(index)); decoded != decodedAccessors_.end()) {
    // Decoded from a Draco primitive, tightly packed, count elements (decodeDracoPrimitive).
    const std::vector<unsigned char>& bytes = decoded->second;
    if (bytes.size() != count * elementBytes)
      fail(at, "decodes to " + std::to_string(bytes.size()) + " bytes, not " +
                   std::to_string(count) + " elements of " + std::to_string(elementBytes));
    spend(count * components * sizeof(T), at);
    values.resize(count * components);
    for (size_t e = 0; e < count; ++e)
      for (size_t c = 0; c < components; ++c)
        values[e * components + c] =
            readComponent<T>(bytes.data() + e * elementBytes + c * bytesPerComponent,
                             accessor.componentType, accessor.normalized);
  } else if (accessor.bufferView == -1) {
    if (count > kMaxZeroAccessorElements)
      fail(at + ".count", std::to_string(count) +
                              " elements without a bufferView exceed holocast's limit of " +
                              std::to_string(kMaxZeroAccessorElements));
    spend(count * components * sizeof(T), at);
    values.assign(count * components, T(0));
  } else {
    ViewBytes view = viewBytes(accessor.bufferView, at);
    const tinygltf::BufferView& bufferView = model_.bufferViews[size_t(accessor.bufferView)];
    size_t stride = elementBytes;
    if (bufferView.byteStride != 0) {
      // tinygltf has checked 4 <= byteStride <= 252, a multiple of 4 (spec §3.6.2.2).
      stride = bufferView.byteStride;
      if (stride < elementBytes)
        fail(at, "bufferViews[" + std::to_string(accessor.bufferView) + "].byteStride " +
                     std::to_string(stride) + " is less than the element size " +
                     std::to_string(elementBytes));
      if (stride % bytesPerComponent != 0)
        fail(at, "bufferViews[" + std::to_string(accessor.bufferView) + "].byteStride " +
                     std::to_string(stride) + " is not a multiple of the component size");
    }
    // byteOffset + stride * (count - 1) + elementBytes <= view.size, without overflow.
    bool fits = accessor.byteOffset <= view.size &&
                elementBytes <= view.size - accessor.byteOffset &&
                count - 1 <= (view.size - accessor.byteOffset - elementBytes) / stride;
    if (!fits) {
      unsigned long long needs = 0;
      bool overflow = __builtin_mul_overflow(stride, count - 1, &needs) ||
                      __builtin_add_overflow(needs, accessor.byteOffset, &needs) ||
                      __builtin_add_overflow(needs, elementBytes, &needs);
      fail(at, "elements exceed bufferViews[" + std::to_string(accessor.bufferView) + "] (needs " +
                   (overflow ? std::string("more than 2^64") : std::to_string(needs)) +
                   " bytes, has " + std::to_string(view.size) + ")");
    }
    spend(count * components * sizeof(T), at);  // count <= view.size: no overflow
    values.resize(count * components);
    const unsigned char* base = view.data + accessor.byteOffset;
    for (size_t e = 0; e < count; ++e)
      for (size_t c = 0; c < components; ++c)
        values[e * components + c] =
            readComponent<T>(base + e * stride + c * bytesPerComponent, accessor.componentType,
                            accessor.normalized);
  }

  if (accessor.sparse.isSparse) {
    const std::string sparseAt = at + ".sparse";
    const int sparseCount = accessor.sparse.count;
    if (sparseCount < 1 || size_t(sparseCount) > count)
      fail(sparseAt + ".count",
           std::to_string(sparseCount) + " is not in [1, " + std::to_string(count) + "]");
    const int indexType = accessor.sparse.indices.componentType;
    if (indexType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        indexType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        indexType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      fail(sparseAt + ".indices.componentType",
           componentName(indexType, false) + " is not an unsigned index type");
    // Sparse indices and values are tightly packed (spec §3.6.2.3).
    auto range = [&](int viewIndex, int byteOffset, size_t bytesPerItem,
                     const std::string& where2) {
      ViewBytes view = viewBytes(viewIndex, where2);
      if (byteOffset < 0) fail(where2 + ".byteOffset", "is negative");
      size_t needs = size_t(byteOffset) + size_t(sparseCount) * bytesPerItem;  // both < 2^31 * 16
      if (needs > view.size)
        fail(where2, "elements exceed bufferViews[" + std::to_string(viewIndex) + "] (needs " +
                         std::to_string(needs) + " bytes, has " + std::to_string(view.size) + ")");
      return view.data + byteOffset;
    };
    const unsigned char* sparseIndices =
        range(accessor.sparse.indices.bufferView, accessor.sparse.indices.byteOffset,
              size_t(componentBytes(indexType)), sparseAt + ".indices");
    const unsigned char* sparseValues =
        range(accessor.sparse.values.bufferView, accessor.sparse.values.byteOffset, elementBytes,
              sparseAt + ".values");
    for (size_t k = 0; k < size_t(sparseCount); ++k) {
      uint32_t target =
          readUnsigned(sparseIndices + k * size_t(componentBytes(indexType)), indexType);
      if (target >= count)
        fail(sparseAt + ".indices", "index " + std::to_string(target) + " at element " +
                                        std::to_string(k) + " is out of range (count " +
                                        std::to_string(count) + ")");
      for (size_t c = 0; c < components; ++c)
        values[size_t(target) * components + c] =
            readComponent<T>(sparseValues + k * elementBytes + c * bytesPerComponent,
                             accessor.componentType, accessor.normalized);
    }
  }

  if constexpr (std::is_same_v<T, float>) {
    for (size_t i = 0; i < values.size(); ++i)
      if (!std::isfinite(values[i]))
        fail(at, "element " + std::to_string(i / components) + " is not finite (" +
                     formatNumber(double(values[i])) + ")");
  }
  return values;
}

}  // namespace

Scene importGltf(const std::string& path) {
  std::vector<unsigned char> bytes;
  std::string why;
  // A .glb is read as far as its header's length (spec §4.4.2: what follows is not glTF), so
  // that a file padded with gigabytes costs no more than its glTF.
  if (!readRegularFile(path, &bytes, &why, 12)) throwInput(oneLine(path + ": cannot read: " + why));
  const bool glbHeader = bytes.size() == 12 && readLe32(bytes.data()) == kGlbMagic;
  if (!readRegularFile(path, &bytes, &why,
                       glbHeader ? std::optional<uint64_t>(std::max<uint32_t>(12, readLe32(&bytes[8])))
                                 : std::nullopt))
    throwInput(oneLine(path + ": cannot read: " + why));
  return importGltfFromMemory(std::move(bytes), path);
}

Scene importGltfFromMemory(std::vector<unsigned char> bytes, const std::string& path) {
  if (bytes.empty()) throwInput(oneLine(path + ": the file is empty"));
  if (bytes.size() > kMaxFileBytes)
    throwInput(oneLine(path + ": larger than holocast's limit of " + std::to_string(kMaxFileBytes) +
                       " bytes"));
  auto fail = [&](const std::string& what) { throwInput(oneLine(path + ": " + what)); };

  // The container is told by its first four bytes, not by the file name (spec §4.4.2).
  const bool binary = bytes.size() >= 4 && readLe32(bytes.data()) == kGlbMagic;
  GlbChunks glb;
  const unsigned char* text = bytes.data();
  size_t textSize = bytes.size();
  if (binary) {
    glb = splitGlb(path, bytes);
    text = glb.json;
    textSize = glb.jsonSize;
  }
  if (jsonDepth(text, textSize) > kMaxJsonDepth)
    fail("JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");

  const std::string baseDir = std::filesystem::path(path).parent_path().string();
  tinygltf::Model model;
  std::vector<SourceBuffer> buffers;
  std::vector<SourceImage> images;
  DetachedIndices detached;
  std::vector<std::string> warnings;  // of the checks before tinygltf parses
  std::string err, warn;
  bool loaded = false;
  try {
    json doc;
    try {
      doc = json::parse(text, text + textSize);
    } catch (const json::exception& e) {
      fail(std::string("not valid JSON: ") + e.what());
    }
    if (!doc.is_object()) fail("the JSON is not an object");
    if (!doc.contains("asset") || !doc["asset"].is_object())
      fail("asset: is missing (every glTF has an asset object with its version)");
    checkAssetAndExtensions(path, doc, &warnings);
    buffers = loadBuffers(path, doc, binary ? &glb : nullptr, baseDir);
    images = collectImages(path, doc);
    detached = detachViewlessIndices(doc);
    doc.erase("buffers");
    doc.erase("images");
    integralFloatsToIntegers(doc);
    bytes = {};
    const std::string structure = doc.dump();
    doc = {};

    tinygltf::TinyGLTF loader;
    loader.SetFsCallbacks(
        {&fsFileExists, &fsExpandFilePath, &fsReadWholeFile, &fsWriteWholeFile, nullptr});
    loaded = loader.LoadASCIIFromString(&model, &err, &warn, structure.data(),
                                        unsigned(structure.size()), "");
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    fail("out of memory while parsing");
  } catch (const std::exception& e) {
    fail(std::string("cannot parse glTF: ") + e.what());
  }
  if (!loaded) {
    std::string message = oneLine(err);
    fail("cannot parse glTF: " +
         (message.empty() ? std::string("unknown tinygltf error") : message));
  }

  // On success tinygltf's messages (err, warn) are left out: they complain of properties that
  // it wants and glTF makes optional (a skin without inverseBindMatrices, ...), in objects that
  // holocast does not read.
  Scene scene = Importer(path, baseDir, model, std::move(buffers), std::move(images),
                         std::move(detached))
                    .run();
  scene.warnings.insert(scene.warnings.begin(), warnings.begin(), warnings.end());
  return scene;
}

}  // namespace holocast::cgh

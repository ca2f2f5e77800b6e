#include "holocast/anim/scene_posing.h"
#include "holocast/anim/animated_scene.h"

#include <chrono>
#include <cmath>

#include "holocast/cgh/error.h"

namespace holocast::anim {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

std::vector<uint8_t> movingNodes(const cgh::Scene& scene, const std::vector<int>& playing) {
  std::vector<uint8_t> moving(scene.nodes.size(), 0);
  for (int a : playing)
    for (const cgh::AnimationChannel& c : scene.animations[size_t(a)].channels)
      if (c.node >= 0 && c.path != cgh::AnimationPath::Weights) moving[size_t(c.node)] = 1;
  for (size_t i = 0; i < scene.nodes.size(); ++i)  // parents first
    if (scene.nodes[i].parent >= 0 && moving[size_t(scene.nodes[i].parent)]) moving[i] = 1;
  return moving;
}

namespace {

std::vector<uint8_t> weightAnimatedNodes(const cgh::Scene& scene, const std::vector<int>& playing) {
  std::vector<uint8_t> animated(scene.nodes.size(), 0);
  for (int a : playing)
    for (const cgh::AnimationChannel& c : scene.animations[size_t(a)].channels)
      if (c.node >= 0 && c.path == cgh::AnimationPath::Weights) animated[size_t(c.node)] = 1;
  return animated;
}

// Whether a node's mesh instance can change with the playing animations.
bool instanceMoves(const cgh::Scene& scene, const cgh::Node& node, size_t nodeIndex,
                   const std::vector<uint8_t>& moving, const std::vector<uint8_t>& weighted) {
  if (node.mesh < 0) return false;
  if (scene.meshes[size_t(node.mesh)].morphTargets > 0 && weighted[nodeIndex]) return true;
  if (node.skin >= 0) {
    // A skinned vertex follows its joints only (glTF §3.7.3).
    for (int joint : scene.skins[size_t(node.skin)].joints)
      if (moving[size_t(joint)]) return true;
    return false;
  }
  return moving[nodeIndex] != 0;
}

}  // namespace

SceneStages sceneStages(const cgh::Scene& scene, const std::vector<int>& playing,
                        int frameCamera) {
  SceneStages s;
  const std::vector<uint8_t> moving = movingNodes(scene, playing);
  const std::vector<uint8_t> weighted = weightAnimatedNodes(scene, playing);
  for (size_t i = 0; i < scene.nodes.size(); ++i) {
    const cgh::Node& node = scene.nodes[i];
    s.animation |= moving[i] != 0 || weighted[i] != 0;
    if (node.light >= 0) {
      s.pointLights |= scene.lights[size_t(node.light)].type == cgh::LightType::Point;
      s.spotLights |= scene.lights[size_t(node.light)].type == cgh::LightType::Spot;
      s.movingLights |= moving[i] != 0;
    }
    if (node.mesh < 0) continue;
    const cgh::Mesh& mesh = scene.meshes[size_t(node.mesh)];
    s.skinning |= node.skin >= 0;
    s.morphing |= mesh.morphTargets > 0;
    s.morphAnimation |= mesh.morphTargets > 0 && weighted[i] != 0;
    s.refit |= instanceMoves(scene, node, i, moving, weighted);
    for (const cgh::Primitive& p : mesh.primitives)
      s.textures |= p.material >= 0 && scene.materials[size_t(p.material)].baseColorTexture >= 0 &&
                    !p.texcoords.empty();
  }
  s.movingFrame = frameCamera >= 0 && moving[size_t(frameCamera)] != 0;
  if (s.movingFrame) {
    s.refit = false;
    for (const cgh::Node& node : scene.nodes) s.refit |= node.mesh >= 0;
    s.movingLights = s.movingLights || !scene.lights.empty();
  }
  return s;
}

cgh::Aabb fitReferenceBounds(const cgh::Scene& scene, const AnimationSelection& selection,
                                 const anim::PlacementOptions& placement) {
  cgh::Scene first = scene;
  poseScene(first, 0.0, selection);
  anim::PlacementOptions unfitted = placement;
  unfitted.fitDistance = 0;
  unfitted.fitReference = nullptr;
  return anim::buildSceneGeometry(first, unfitted).bounds;
}

AnimatedScene::AnimatedScene(cgh::Scene scene, AnimatedSceneOptions options)
    : scene_(std::move(scene)), options_(std::move(options)) {
  playing_ = selectAnimations(scene_, options_.selection);
  const size_t n = scene_.nodes.size();
  trs_.resize(n);
  local_.resize(n);
  world_.resize(n);
  weights_.resize(morphWeightCount(scene_));
}

void AnimatedScene::pose(double t) {
  PoseJob job;
  job.scene = &scene_;
  job.animations = playing_;
  job.time = t;
  job.loop = options_.selection.loop;
  job.trs = trs_;
  job.local = local_;
  job.world = world_;
  job.weights = weights_;
  if (!job.Run()) throw Error(ErrorKind::Internal, "AnimatedScene: invalid pose job");
  size_t offset = 0;
  for (size_t i = 0; i < scene_.nodes.size(); ++i) {
    cgh::Node& node = scene_.nodes[i];
    const glm::dmat4& w = world_[i];
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        if (!std::isfinite(w[c][r]))
          throwInput(scene_.sourcePath + ": nodes[" + std::to_string(node.gltfIndex) + "]" +
                     (node.name.empty() ? std::string() : " ('" + node.name + "')") +
                     ": its world transform at " + std::to_string(t) + " s is not finite");
    node.local = local_[i];
    node.world = w;
    for (double& weight : node.weights) weight = weights_[offset++];
  }
  applyOffsets();
}

void applyNodeOffsets(cgh::Scene& scene, std::span<const glm::dmat4> offsets) {
  if (offsets.empty()) return;
  // eff[i] = offset[i] · eff[parent]: parents come first in Scene::nodes.
  std::vector<glm::dmat4> eff(scene.nodes.size(), glm::dmat4(1.0));
  for (size_t i = 0; i < scene.nodes.size(); ++i) {
    cgh::Node& node = scene.nodes[i];
    const glm::dmat4 inherited = node.parent >= 0 ? eff[size_t(node.parent)] : glm::dmat4(1.0);
    eff[i] = (i < offsets.size() ? offsets[i] : glm::dmat4(1.0)) * inherited;
    if (eff[i] != glm::dmat4(1.0)) node.world = eff[i] * node.world;
  }
}

void AnimatedScene::applyOffsets() { applyNodeOffsets(scene_, offsets_); }

void AnimatedScene::setNodeOffset(size_t node, const glm::dmat4& worldOffset) {
  if (node >= scene_.nodes.size())
    throwUsage("node " + std::to_string(node) + ": the scene has " +
               std::to_string(scene_.nodes.size()) + " nodes");
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(worldOffset[c][r]))
        throwUsage("node " + std::to_string(node) + ": the offset transform is not finite");
  if (offsets_.empty()) offsets_.assign(scene_.nodes.size(), glm::dmat4(1.0));
  if (offsets_[node] == worldOffset) return;
  offsets_[node] = worldOffset;
  offsetsChanged_ = true;
  if (!built_) return;  // the first advance() builds everything with the offsets on
  // Which instances this node's subtree reaches (sticky: taking an offset away moves them too).
  std::vector<uint8_t> inTree(scene_.nodes.size(), 0);
  for (size_t i = 0; i < scene_.nodes.size(); ++i) {
    const int parent = scene_.nodes[i].parent;
    inTree[i] = i == node || (parent >= 0 && inTree[size_t(parent)]);
  }
  const bool frameMoves = geometry_.frameCamera >= 0 && inTree[size_t(geometry_.frameCamera)];
  offsetReach_.resize(geometry_.instances.size(), 0);
  for (size_t k = 0; k < geometry_.instances.size(); ++k) {
    const cgh::Node& n = scene_.nodes[geometry_.instances[k].node];
    bool reached = frameMoves || inTree[geometry_.instances[k].node];
    if (n.skin >= 0) {
      reached = frameMoves;
      for (int joint : scene_.skins[size_t(n.skin)].joints) reached = reached || inTree[size_t(joint)];
    }
    if (reached) offsetReach_[k] = 1;
  }
}

const glm::dmat4& AnimatedScene::nodeOffset(size_t node) const {
  static const glm::dmat4 kIdentity(1.0);
  return node < offsets_.size() ? offsets_[node] : kIdentity;
}

int AnimatedScene::findNode(const std::string& name) const {
  for (size_t i = 0; i < scene_.nodes.size(); ++i)
    if (scene_.nodes[i].name == name) return int(i);
  return -1;
}

const FrameStats& AnimatedScene::advance(double t) {
  FrameStats stats;
  stats.frame = totals_.frames;
  if (!built_) {
    auto start = Clock::now();
    anim::PlacementOptions placement = options_.placement;
    placement.fitReference = nullptr;
    if (placement.fitDistance > 0 && !playing_.empty()) {
      fitReference_ = fitReferenceBounds(scene_, options_.selection, placement);
      placement.fitReference = &fitReference_;
    }
    pose(t);
    stats.posed = true;
    stats.poseSeconds = since(start);
    start = Clock::now();
    geometry_ = anim::buildSceneGeometry(scene_, placement);
    stages_ = sceneStages(scene_, playing_, geometry_.frameCamera);
    // Which instances an advance must recompute.
    const std::vector<uint8_t> moving = movingNodes(scene_, playing_);
    std::vector<uint8_t> weighted(scene_.nodes.size(), 0);
    for (int a : playing_)
      for (const cgh::AnimationChannel& c : scene_.animations[size_t(a)].channels)
        if (c.node >= 0 && c.path == cgh::AnimationPath::Weights) weighted[size_t(c.node)] = 1;
    dirty_.assign(geometry_.instances.size(), 0);
    for (size_t i = 0; i < geometry_.instances.size(); ++i) {
      const uint32_t node = geometry_.instances[i].node;
      dirty_[i] = stages_.movingFrame ||
                  instanceMoves(scene_, scene_.nodes[node], node, moving, weighted);
    }
    stats.instancesUpdated = uint32_t(geometry_.instances.size());
    stats.geometrySeconds = since(start);
    start = Clock::now();
    bvh_ = cgh::buildBvh(geometry_.position);
    stats.bvhSeconds = since(start);
    stats.rebuilt = true;
    stats.change = {true, true, true, true, true};
    built_ = true;
    offsetsChanged_ = false;
    ++totals_.poses;
    ++totals_.rebuilds;
  } else if (stages_.animation || offsetsChanged_) {
    auto start = Clock::now();
    pose(t);
    stats.posed = true;
    stats.poseSeconds = since(start);
    start = Clock::now();
    // dirty_ has one entry per instance: the instances no channel drives are left as they are,
    // but for those a changed offset reaches.
    mask_ = dirty_;
    if (offsetsChanged_)
      for (size_t k = 0; k < offsetReach_.size() && k < mask_.size(); ++k) mask_[k] |= offsetReach_[k];
    for (uint8_t d : mask_) stats.instancesUpdated += d;
    const bool lights = stages_.movingLights || (offsetsChanged_ && !geometry_.lights.empty());
    if (stats.instancesUpdated > 0 || lights)
      anim::updateSceneGeometry(scene_, geometry_, mask_, geometryScratch_);
    stats.geometrySeconds = since(start);
    stats.change.lights = lights;
    offsetsChanged_ = false;
    if (stats.instancesUpdated > 0) {
      start = Clock::now();
      stats.change.positions = stats.change.normals = stats.change.nodes = true;
      const cgh::BvhQuality quality = refitter_.refit(bvh_, geometry_.position);
      stats.refitted = true;
      ++totals_.refits;
      if (quality.needsRebuild(options_.rebuildThreshold)) {
        bvh_ = cgh::buildBvh(geometry_.position);
        stats.rebuilt = true;
        stats.change.topology = true;
        ++totals_.rebuilds;
      }
      stats.bvhSeconds = since(start);
    }
    ++totals_.poses;
  }
  stats.sahRatio = bvh_.sahCost > 0 ? bvh_.refitSahCost / bvh_.sahCost : 1.0;
  totals_.instancesUpdated += stats.instancesUpdated;
  ++totals_.frames;
  last_ = stats;
  return last_;
}

}  // namespace holocast::anim

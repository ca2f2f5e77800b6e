#include "holocast/anim/pose.h"

#include <array>
#include <cmath>
#include <vector>

#include "holocast/anim/animation_sampler.h"
#include "holocast/cgh/error.h"

namespace holocast::anim {

size_t morphWeightCount(const cgh::Scene& scene) {
  size_t count = 0;
  for (const cgh::Node& node : scene.nodes) count += node.restWeights.size();
  return count;
}

bool PoseJob::Validate() const {
  if (!scene) return false;
  const size_t nodes = scene->nodes.size();
  if (trs.size() != nodes || local.size() != nodes || world.size() != nodes) return false;
  if (weights.size() != morphWeightCount(*scene)) return false;
  for (int a : animations)
    if (a < 0 || size_t(a) >= scene->animations.size()) return false;
  return true;
}

bool PoseJob::Run() const {
  if (!Validate()) return false;
  const std::vector<cgh::Node>& nodes = scene->nodes;
  for (size_t i = 0; i < nodes.size(); ++i)
    trs[i] = {nodes[i].translation, nodes[i].rotation, nodes[i].scale};
  size_t offset = 0;
  for (const cgh::Node& node : nodes) {
    std::copy(node.restWeights.begin(), node.restWeights.end(), weights.begin() + std::ptrdiff_t(offset));
    offset += node.restWeights.size();
  }
  for (int a : animations) {
    const cgh::Animation& animation = scene->animations[size_t(a)];
    const double t = animationTime(time, animation.duration, loop);
    for (const cgh::AnimationChannel& channel : animation.channels) {
      if (channel.node < 0) continue;
      const cgh::AnimationSampler& sampler = animation.samplers[size_t(channel.sampler)];
      if (channel.path == cgh::AnimationPath::Weights) {
        const cgh::Node& target = nodes[size_t(channel.node)];
        if (target.restWeights.size() != size_t(sampler.components)) continue;  // importer-checked
        size_t start = 0;
        for (size_t i = 0; i < size_t(channel.node); ++i) start += nodes[i].restWeights.size();
        sampleAnimation(sampler, false, t, weights.subspan(start, target.restWeights.size()));
        continue;
      }
      std::array<double, 4> value{};
      const bool rotation = channel.path == cgh::AnimationPath::Rotation;
      sampleAnimation(sampler, rotation, t, std::span<double>(value.data(), rotation ? 4 : 3));
      LocalTrs& target = trs[size_t(channel.node)];
      switch (channel.path) {
        case cgh::AnimationPath::Translation:
          target.translation = {value[0], value[1], value[2]};
          break;
        case cgh::AnimationPath::Rotation:
          target.rotation = {value[0], value[1], value[2], value[3]};
          break;
        case cgh::AnimationPath::Scale:
          target.scale = {value[0], value[1], value[2]};
          break;
        case cgh::AnimationPath::Weights:
          break;
      }
    }
  }
  for (size_t i = 0; i < nodes.size(); ++i) {
    local[i] = nodes[i].hasMatrix
                   ? nodes[i].local
                   : cgh::composeTrs(trs[i].translation, trs[i].rotation, trs[i].scale);
    world[i] = nodes[i].parent >= 0 ? world[size_t(nodes[i].parent)] * local[i] : local[i];
  }
  return true;
}

void poseScene(cgh::Scene& scene, double t, const AnimationSelection& selection) {
  const std::vector<int> animations = selectAnimations(scene, selection);
  const size_t count = scene.nodes.size();
  std::vector<LocalTrs> trs(count);
  std::vector<glm::dmat4> local(count), world(count);
  std::vector<double> weights(morphWeightCount(scene));
  PoseJob job;
  job.scene = &scene;
  job.animations = animations;
  job.time = t;
  job.loop = selection.loop;
  job.trs = trs;
  job.local = local;
  job.world = world;
  job.weights = weights;
  if (!job.Run()) throw Error(ErrorKind::Internal, "poseScene: invalid pose job");
  for (size_t i = 0; i < count; ++i) {
    cgh::Node& node = scene.nodes[i];
    // A matrix node keeps its matrix as local; see PoseJob.
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        if (!std::isfinite(world[i][c][r]))
          throwInput(scene.sourcePath + ": nodes[" + std::to_string(node.gltfIndex) + "]" +
                     (node.name.empty() ? std::string() : " ('" + node.name + "')") +
                     ": its world transform at " + std::to_string(t) + " s is not finite");
    node.local = local[i];
    node.world = world[i];
  }
  size_t offset = 0;
  for (cgh::Node& node : scene.nodes) {
    const auto first = weights.begin() + std::ptrdiff_t(offset);
    node.weights.assign(first, first + std::ptrdiff_t(node.restWeights.size()));
    offset += node.restWeights.size();
  }
}

}  // namespace holocast::anim

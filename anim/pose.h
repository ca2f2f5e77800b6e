// Posing a scene at a time t: animation channels applied to the nodes' local TRS, then world
// transforms in one forward pass (Scene::nodes are parents first). The ozz-animation shape: a
// job of input and output spans, Validate() and Run(), no allocation inside.
//
// Contract: units are seconds and metres. Each chosen animation is sampled at its own time
// (animationTime: t, or t wrapped into its duration with loop); its channels overwrite the
// rest pose's translation, rotation or scale of their target node, in order (a later channel on
// the same target wins). Nodes with a matrix keep it (glTF forbids animating them; the importer
// refuses such channels). Morph weights start from each node's rest weights (node.weights, else
// its mesh's) and a weights channel overwrites all of its node's weights. Channels whose target
// is not in the scene have no effect.
// Thread safety: Run() reads the scene and writes only the caller's spans.
#pragma once

#include <span>

#include "holocast/anim/animation_selection.h"
#include "holocast/cgh/scene.h"

namespace holocast::anim {

// A node's local transform as translation, rotation (unit quaternion x, y, z, w), scale.
struct LocalTrs {
  glm::dvec3 translation{0.0};
  glm::dvec4 rotation{0.0, 0.0, 0.0, 1.0};
  glm::dvec3 scale{1.0};
};

struct PoseJob {
  // Inputs.
  const cgh::Scene* scene = nullptr;
  std::span<const int> animations;  // indices into scene->animations (selectAnimations)
  double time = 0.0;                // seconds
  bool loop = false;
  // Caller-owned, scene->nodes.size() each: scratch (the posed TRS, left filled in), then the
  // outputs.
  std::span<LocalTrs> trs;
  std::span<glm::dmat4> local;
  std::span<glm::dmat4> world;
  // Morph weights of every node, node after node, Node::restWeights.size() each
  // (morphWeightCount(scene) in all).
  std::span<double> weights;

  // The spans have the scene's node count and the animation indices are in range.
  bool Validate() const;
  // false (and nothing written) when Validate() fails.
  bool Run() const;
};

// The length of PoseJob::weights for a scene.
size_t morphWeightCount(const cgh::Scene& scene);

// Poses `scene` in place at time t: overwrites every Node::local, Node::world and Node::weights
// (the rest
// TRS stay, so it may be posed again at another time). Throws holocast::Error(Usage) for a
// selection the scene does not have, and Error(Input) naming the node when a posed world
// transform is not finite.
void poseScene(cgh::Scene& scene, double t, const AnimationSelection& selection);

}  // namespace holocast::anim

// The animation runtime of one scene: every frame it poses the glTF scene at a time t, re-poses
// only the mesh instances that can have moved, and refits the BVH over the same topology,
// rebuilding it when the refitted tree has lost too much quality.
//
// What a scene does not need costs nothing: the stages a scene uses are worked
// out once (sceneStages); a scene without playing animation poses, updates and refits nothing
// after its first frame; instances whose nodes, joints and weights no channel drives are never
// recomputed; skinning and morphing run only for skinned and morphed instances.
//
// Frames: advance(t) poses the scene at t (seconds; the selection's loop wraps it), updates the
// geometry (anim::updateSceneGeometry) and the BVH, and returns what it did and what changed,
// so that the GPU is sent only that (FrameChange). The triangle set and order never change: a
// triangle behind the hologram plane stays in (it can never be hit; spec §1), so the BVH's
// topology survives from frame to frame.
// --fit on an animated scene is computed once from the pose at t = 0 (fitReferenceBounds), so
// the motion shows instead of being re-centred every frame.
// Ownership: owns its Scene, geometry and BVH. Not thread-safe; one frame at a time.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "holocast/anim/scene_posing.h"
#include "holocast/anim/animation_selection.h"
#include "holocast/anim/pose.h"
#include "holocast/cgh/bvh.h"
#include "holocast/cgh/scene.h"
#include "holocast/cgh/scene_geometry.h"

namespace holocast::anim {

// Which stages of the engine a scene uses, with the playing animations.
struct SceneStages {
  bool animation = false;       // a playing channel drives a node of the scene
  bool skinning = false;        // a mesh instance is skinned (joint matrices, skinning)
  bool morphing = false;        // a mesh instance has morph targets
  bool morphAnimation = false;  // a playing channel drives morph weights
  bool movingFrame = false;     // the camera node that sets the hologram frame moves
  bool movingLights = false;    // a light's node moves
  bool textures = false;        // a textured material is used with texture coordinates
  bool pointLights = false;     // a point light is placed (otherwise lighting is directional)
  bool spotLights = false;      // a spot light is placed
  bool refit = false;           // geometry moves, so the BVH is refitted per frame
};

// playing: selectAnimations(scene, selection); frameCamera: the Scene::nodes index of the node
// that sets the hologram frame, or -1 (SceneGeometry::frameCamera).
SceneStages sceneStages(const cgh::Scene& scene, const std::vector<int>& playing,
                        int frameCamera);

// Per node: whether a playing channel drives it or an ancestor (its world transform can change).
std::vector<uint8_t> movingNodes(const cgh::Scene& scene, const std::vector<int>& playing);

// The bounds (hologram frame, unfitted) that --fit of an animated scene is computed from: the
// scene posed at t = 0. `scene` is not modified.
cgh::Aabb fitReferenceBounds(const cgh::Scene& scene, const AnimationSelection& selection,
                                 const anim::PlacementOptions& placement);

// AnimatedScene::setNodeOffset's transforms applied to a posed scene: offsets[i] (a Scene::nodes
// index; fewer entries than nodes: identity for the rest) is applied in the world frame to node
// i and everything under it, on top of the pose (Node::world only). What a render of the scene
// with those offsets poses (runtime/cli/render_job.h), as the animation runtime does per frame.
void applyNodeOffsets(cgh::Scene& scene, std::span<const glm::dmat4> offsets);

// What a frame changed, for the uploads of the hologram pass.
using FrameChange = cgh::GeometryChange;

struct FrameStats {
  uint64_t frame = 0;               // 0 for the first advance()
  bool posed = false;               // the pose ran
  uint32_t instancesUpdated = 0;    // mesh instances recomputed
  bool refitted = false, rebuilt = false;
  double sahRatio = 1.0;            // the tree's SAH cost now, over its cost at build
  double poseSeconds = 0, geometrySeconds = 0, bvhSeconds = 0;
  FrameChange change;
};

struct FrameTotals {
  uint64_t frames = 0, poses = 0, refits = 0, rebuilds = 0;
  uint64_t instancesUpdated = 0;
};

struct AnimatedSceneOptions {
  AnimationSelection selection;
  anim::PlacementOptions placement;  // fitReference is set by the runtime itself
  double rebuildThreshold = cgh::kBvhRebuildThreshold;
};

class AnimatedScene {
 public:
  // Throws what selectAnimations and buildSceneGeometry throw (on the first advance()).
  AnimatedScene(cgh::Scene scene, AnimatedSceneOptions options);

  const FrameStats& advance(double t);

  // Interactive control (the demo in samples/, a user's own loop): an extra transform in the
  // scene's world frame (glTF units, before --fit's placement) applied to `node` and everything
  // under it, on top of the pose, from the next advance() on; identity takes it away. The
  // instances it can move (the node's subtree, skinned meshes whose joints are in it; all of them
  // when the hologram frame's camera is in it) are re-posed and the BVH refitted at that
  // advance(), whether or not an animation plays. node: a Scene::nodes index (else Error(Usage)).
  void setNodeOffset(size_t node, const glm::dmat4& worldOffset);
  const glm::dmat4& nodeOffset(size_t node) const;
  // The Scene::nodes index of the first node named `name`, or -1.
  int findNode(const std::string& name) const;

  const cgh::Scene& scene() const { return scene_; }
  const cgh::SceneGeometry& geometry() const { return geometry_; }
  const cgh::Bvh& bvh() const { return bvh_; }
  const SceneStages& stages() const { return stages_; }
  const FrameStats& last() const { return last_; }
  const FrameTotals& totals() const { return totals_; }
  const std::vector<int>& playing() const { return playing_; }

 private:
  void pose(double t);
  void applyOffsets();

  cgh::Scene scene_;
  AnimatedSceneOptions options_;
  std::vector<int> playing_;
  cgh::Aabb fitReference_;
  cgh::SceneGeometry geometry_;
  cgh::Bvh bvh_;
  SceneStages stages_;
  std::vector<uint8_t> dirty_;  // per GeometryInstance: moves when the animation plays
  bool built_ = false;
  FrameStats last_;
  FrameTotals totals_;
  // Work space, kept from frame to frame: the PoseJob spans and the geometry update's.
  std::vector<LocalTrs> trs_;
  std::vector<glm::dmat4> local_, world_;
  std::vector<double> weights_;
  anim::GeometryScratch geometryScratch_;
  cgh::BvhRefitter refitter_;
  // setNodeOffset: per node (empty until first used), and per instance whether an offset ever
  // reached it (those are updated when an offset changes).
  std::vector<glm::dmat4> offsets_;
  std::vector<uint8_t> offsetReach_;
  bool offsetsChanged_ = false;
  std::vector<uint8_t> mask_;  // work space: the instances one advance() recomputes
};

}  // namespace holocast::anim

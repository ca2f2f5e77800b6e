// Posing a scene into geometry: the scene's node transforms, skins and morph weights as they
// are now, flattened into the hologram frame's triangles (cgh/scene_geometry.h), and updated in
// place when the scene is posed again (the animation runtime's per-frame step).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "holocast/cgh/scene.h"
#include "holocast/cgh/scene_geometry.h"

namespace holocast::anim {

using cgh::Aabb;
using cgh::Scene;
using cgh::SceneGeometry;

// Reusable work space of updateSceneGeometry (so a frame loop does not allocate).
struct GeometryScratch {
  std::vector<glm::vec3> deformedPositions, deformedNormals;
  std::vector<glm::dmat4> jointMatrices;
  std::vector<glm::dvec3> framePositions;
  std::vector<glm::vec3> frameNormals;
  std::vector<uint8_t> normalUsable;
};

// Options that place the scene in front of the hologram.
struct PlacementOptions {
  std::string cameraName;  // --camera: empty = the scene's only camera, or identity
  double fitDistance = 0;  // --fit D in metres; 0 = no fit
  double fitHalfAngle = 0; // θmax of the fan, used by --fit (radians)
  // The bounds (hologram frame, before --fit) that --fit is computed from; null = the geometry's
  // own. An animated scene passes its first frame's, so it is fitted once and then moves.
  const Aabb* fitReference = nullptr;
};

// Flattens the scene's mesh instances into the hologram frame (spec §1), applies --fit, and
// resolves lights (spec §3).
//
// Hologram frame: the world transform of a camera node, or the identity. `cameraName` picks the
// camera node whose node name, else whose camera's name, matches; empty picks the scene's only
// camera node if it has exactly one. Only the camera node's rigid part is used (its scale is
// dropped, so the frame stays in metres): p_h = inverse(cameraRigid) * node.world * p.
// Triangles: one per three Primitive::indices, in node order (Scene::nodes) then primitive order;
// phaseId = the index of the node instance among the nodes with a mesh. Normals go by the inverse
// transpose and are normalized; a triangle with a zero-length (or singular-transform) normal at
// any vertex has none (kTriangleHasNormals clear, normals zero). Primitives with material -1 get
// the default white material appended after the scene's.
// Lights: each node with a light gives one FrameLight: a directional light shines along its
// node's -Z (towardLight is the opposite), a point light sits at its node's origin, a spot light
// sits there and shines along its node's -Z (direction) with its cone's scale and offset;
// intensity = Light::intensity × luminance(color). A scene with none gets spec §3's default light.
// --fit D (fitDistance > 0): the scene is scaled by s about its bounding-box centre c and moved,
// p' = s (p - c) + (0, 0, -D), with s the smaller of
//   s_lateral = D · tan(fitHalfAngle) · 0.9 / max(hx, hy)   (the box's lateral half-size fills
//               90% of the fan's half-width at distance D) and
//   s_depth   = (D / 2) / hz                                (the box's depth stays within D ± D/2),
// hx, hy, hz the box's half-extents (a zero one imposes no constraint; a single point is only
// moved). Point and spot lights move with the scene, their range scales by s and their
// intensity by s², so every surface keeps its illumination. An empty scene is left as it is.
// Throws Error(Usage) for an unknown or ambiguous --camera name ("--camera: no camera named 'x'
// in scene.gltf (cameras: a, b)") or bad --fit values, and Error(Input) for non-finite geometry or
// coordinates beyond the float range in the hologram frame (the BVH is float), or more than 2^26
// triangles (instancing can multiply a small file's triangles); Error(Internal) for
// a Scene whose indices are inconsistent (one built in code; importGltf's always are).
// Skinned and morphed meshes (anim/deform.h) are posed from the nodes' world transforms and
// weights as they are in `scene`; the triangles keep their rest-pose (bind-pose, un-morphed)
// object-space positions in restPosition (spec §5), times the instance's uniform scale at build:
// cbrt|det| of its node's world transform (1 for a skinned instance, which its node does not
// transform) times --fit's scale. So the phase lattice's cell is a size on the surface in the
// hologram frame, whatever units or scales the file uses (docs/phase-field.md).
SceneGeometry buildSceneGeometry(const Scene& scene, const PlacementOptions& placement);

// Recomputes what moves when `scene` is posed again: the positions, normals and normal flags of
// the instances marked in `dirtyInstances` (by GeometryInstance index; empty = all), the lights
// and the bounds. `geometry` must come from buildSceneGeometry of the same scene and placement;
// its --fit transform is kept (an animated scene is fitted once and then moves). The result is
// bit-identical to a fresh buildSceneGeometry of the posed scene with the same fit. Throws like
// buildSceneGeometry for non-finite or out-of-range positions.
void updateSceneGeometry(const Scene& scene, SceneGeometry& geometry,
                         std::span<const uint8_t> dirtyInstances, GeometryScratch& scratch);

}  // namespace holocast::anim

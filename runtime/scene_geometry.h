// The scene flattened for the hologram pass: world-space triangles expressed in the hologram
// frame (SPEC §1: hologram in z = 0, objects at z < 0), plus everything shading needs.
//
// Positions are double (they set the phase k·t: SPEC §9); normals, texcoords and rest-pose
// positions keep the file's float32. Triangle t owns entries [3t, 3t+3) of the per-vertex arrays.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "runtime/scene.h"

namespace holocast::runtime {

struct Aabb {
  glm::dvec3 min{1e300, 1e300, 1e300};
  glm::dvec3 max{-1e300, -1e300, -1e300};
  void grow(const glm::dvec3& p) {
    min = glm::min(min, p);
    max = glm::max(max, p);
  }
  void grow(const Aabb& b) {
    min = glm::min(min, b.min);
    max = glm::max(max, b.max);
  }
  bool empty() const { return min.x > max.x; }
  glm::dvec3 centre() const { return 0.5 * (min + max); }
  glm::dvec3 extent() const { return max - min; }
  double halfArea() const {
    if (empty()) return 0.0;
    glm::dvec3 e = extent();
    return e.x * e.y + e.y * e.z + e.z * e.x;
  }
};

enum TriangleFlags : uint32_t {
  kTriangleHasNormals = 1u << 0,
  kTriangleHasTexcoords = 1u << 1,
};

// A light in the hologram frame, ready for shading (SPEC §3).
struct FrameLight {
  LightType type = LightType::Directional;
  glm::dvec3 towardLight{0, 0, 1};  // directional: unit vector from the surface toward the light
  glm::dvec3 position{0, 0, 0};     // point: position in the hologram frame
  double intensity = 1.0;           // I_l: intensity times the luminance of the light's colour
  double range = 0.0;               // 0 = unlimited
};

// The triangles of one node instance: [firstTriangle, firstTriangle + triangleCount).
struct GeometryInstance {
  uint32_t node = 0;           // index into Scene::nodes
  uint32_t firstTriangle = 0;
  uint32_t triangleCount = 0;
  bool skinned = false;        // the node has a skin that applies (Node::skin >= 0)
  bool morphed = false;        // the node's mesh has morph targets
};

// --fit's transform, p' = scale (p - centre) + target, fixed when the geometry is built.
struct FitTransform {
  bool active = false;
  double scale = 1.0;
  glm::dvec3 centre{0.0};
  glm::dvec3 target{0.0};
};

// The distance at which `--phase-cell auto` sizes SPEC §5b's cells: the depth (−z) of the
// bounds' farthest side, where the strided fan's hits are sparsest (a cell smaller than the
// hit spacing is missed by some samples, and its wave reaches the hologram as a comb), or 0 for
// an empty scene or one not in front of the hologram.
inline double cellReferenceDistance(const Aabb& bounds) {
  if (bounds.empty()) return 0.0;
  const double d = -bounds.min.z;
  return d > 0 ? d : 0.0;
}

struct SceneGeometry {
  std::vector<glm::dvec3> position;  // 3 per triangle, hologram frame, metres
  std::vector<glm::vec3> normal;     // 3 per triangle, hologram frame, unit (zero when absent)
  std::vector<glm::vec2> texcoord;   // 3 per triangle (zero when absent)
  // 3 per triangle: the rest pose (SPEC §5: bind-pose, un-morphed, object space as in the file),
  // scaled by the instance's uniform scale at build (node and --fit; see buildSceneGeometry).
  std::vector<glm::vec3> restPosition;
  std::vector<uint32_t> material;    // per triangle, index into SceneGeometry::materials
  std::vector<uint32_t> phaseId;     // per triangle: the "mesh" of SPEC §5 (one per node instance)
  std::vector<uint32_t> flags;       // per triangle, TriangleFlags

  std::vector<Material> materials;   // the scene's, plus a default white one at the end
  std::vector<Texture> textures;     // the scene's (Material::baseColorTexture indexes these)
  std::vector<FrameLight> lights;    // the scene's lights, or SPEC §3's default one
  Aabb bounds;                       // of all positions

  std::vector<GeometryInstance> instances;  // in node order
  FitTransform fit;
  int frameCamera = -1;  // the Scene::nodes index of the camera node that sets the frame, or -1

  size_t triangleCount() const { return material.size(); }
};

// What changed in a SceneGeometry (and its BVH) since it was last handed on: what an animated
// frame changed (anim::AnimatedScene::advance) is what the hologram pass uploads
// (gpu::HologramPass::update).
struct GeometryChange {
  bool positions = false;  // vertex positions (SceneGeometry::position) and bounds
  bool normals = false;    // vertex normals and per-triangle flags (SceneGeometry::normal, flags)
  bool nodes = false;      // BVH node boxes, same topology (a refit): same node count and primIndex
  bool lights = false;     // SceneGeometry::lights (their count may change)
  // The BVH was rebuilt: primIndex (the slot order) and the node count may have changed. Implies
  // positions, normals and nodes, and re-sorts and re-uploads the static per-triangle data
  // (texcoords, rest positions, material, phase id, original index) too.
  bool topology = false;

  bool any() const { return positions || normals || nodes || lights || topology; }
};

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

// Flattens the scene's mesh instances into the hologram frame (SPEC §1), applies --fit, and
// resolves lights (SPEC §3).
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
// node's -Z (towardLight is the opposite), a point light sits at its node's origin; intensity =
// Light::intensity × luminance(color). A scene with none gets SPEC §3's default light.
// --fit D (fitDistance > 0): the scene is scaled by s about its bounding-box centre c and moved,
// p' = s (p - c) + (0, 0, -D), with s the smaller of
//   s_lateral = D · tan(fitHalfAngle) · 0.9 / max(hx, hy)   (the box's lateral half-size fills
//               90% of the fan's half-width at distance D) and
//   s_depth   = (D / 2) / hz                                (the box's depth stays within D ± D/2),
// hx, hy, hz the box's half-extents (a zero one imposes no constraint; a single point is only
// moved). Point lights move with the scene, their range scales by s and their intensity by s²,
// so every surface keeps its illumination. An empty scene is left as it is.
// Throws Error(Usage) for an unknown or ambiguous --camera name ("--camera: no camera named 'x'
// in scene.gltf (cameras: a, b)") or bad --fit values, and Error(Input) for non-finite geometry or
// coordinates beyond the float range in the hologram frame (the BVH is float), or more than 2^26
// triangles (instancing can multiply a small file's triangles); Error(Internal) for
// a Scene whose indices are inconsistent (one built in code; importGltf's always are).
// Skinned and morphed meshes (runtime/deform.h) are posed from the nodes' world transforms and
// weights as they are in `scene`; the triangles keep their rest-pose (bind-pose, un-morphed)
// object-space positions in restPosition (SPEC §5), times the instance's uniform scale at build:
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

}  // namespace holocast::runtime

// The scene flattened for the hologram pass: world-space triangles expressed in the hologram
// frame (spec §1: hologram in z = 0, objects at z < 0), plus everything shading needs.
//
// Positions are double (they set the phase k·t: spec §9); normals, texcoords and rest-pose
// positions keep the file's float32. Triangle t owns entries [3t, 3t+3) of the per-vertex arrays.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "holocast/cgh/scene.h"

namespace holocast::cgh {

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

// A light in the hologram frame, ready for shading (spec §3).
struct FrameLight {
  LightType type = LightType::Directional;
  glm::dvec3 towardLight{0, 0, 1};  // directional: unit vector from the surface toward the light
  glm::dvec3 position{0, 0, 0};     // point, spot: position in the hologram frame
  glm::dvec3 direction{0, 0, -1};   // spot: unit vector it shines along
  double intensity = 1.0;           // I_l: intensity times the luminance of the light's colour
  double range = 0.0;               // 0 = unlimited
  // Spot: the cone factor clamp(cd·coneScale + coneOffset, 0, 1)² of spec §3, cd the cosine
  // between `direction` and the light-to-point direction.
  double coneScale = 0.0;
  double coneOffset = 0.0;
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

// The distance at which `--phase-cell auto` sizes spec §5b's cells: the depth (−z) of the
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
  // 3 per triangle: the rest pose (spec §5: bind-pose, un-morphed, object space as in the file),
  // scaled by the instance's uniform scale at build (node and --fit; see buildSceneGeometry).
  std::vector<glm::vec3> restPosition;
  std::vector<uint32_t> material;    // per triangle, index into SceneGeometry::materials
  std::vector<uint32_t> phaseId;     // per triangle: the "mesh" of spec §5 (one per node instance)
  std::vector<uint32_t> flags;       // per triangle, TriangleFlags

  std::vector<Material> materials;   // the scene's, plus a default white one at the end
  std::vector<Texture> textures;     // the scene's (Material::baseColorTexture indexes these)
  std::vector<FrameLight> lights;    // the scene's lights, or spec §3's default one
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

}  // namespace holocast::cgh

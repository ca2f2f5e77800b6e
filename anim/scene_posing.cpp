// Scene flattening into the hologram frame (spec §1), light resolution (spec §3) and --fit.
#include "holocast/anim/scene_posing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "holocast/anim/deform.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/system_memory.h"

namespace holocast::anim {

using namespace holocast::cgh;  // the scene model and its geometry types

namespace {

double luminance(const glm::dvec3& rgb) { return 0.2126 * rgb.r + 0.7152 * rgb.g + 0.0722 * rgb.b; }

bool finite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Messages are one line (spec §10), whatever names the file or the command line holds.
std::string oneLine(std::string text) {
  for (char& c : text)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
  return text;
}

[[noreturn]] void failInput(const Scene& scene, const std::string& what) {
  throwInput(oneLine(scene.sourcePath + ": " + what));
}

std::string nodeLabel(const Node& node) {
  std::string label = "nodes[" + std::to_string(node.gltfIndex) + "]";
  if (!node.name.empty()) label += " ('" + node.name + "')";
  return label;
}

// The name --camera knows a camera node by: the node's, else its camera's.
std::string cameraNodeName(const Scene& scene, const Node& node) {
  if (!node.name.empty()) return node.name;
  const std::string& cameraName = scene.cameras[size_t(node.camera)].name;
  return cameraName.empty() ? "node " + std::to_string(node.gltfIndex) : cameraName;
}

// The camera node that sets the hologram frame, or -1 for the identity (spec §1).
int frameCameraNode(const Scene& scene, const std::string& requested) {
  std::vector<int> cameraNodes;
  for (size_t i = 0; i < scene.nodes.size(); ++i)
    if (scene.nodes[i].camera >= 0) cameraNodes.push_back(int(i));
  if (requested.empty()) return cameraNodes.size() == 1 ? cameraNodes[0] : -1;

  // A node name is the more specific match; a camera's name may be shared by several nodes.
  for (bool byNodeName : {true, false}) {
    std::vector<int> matches;
    for (int i : cameraNodes) {
      const Node& node = scene.nodes[size_t(i)];
      const std::string& name = byNodeName ? node.name : scene.cameras[size_t(node.camera)].name;
      if (name == requested) matches.push_back(i);
    }
    if (matches.size() == 1) return matches[0];
    if (matches.size() > 1)
      throwUsage(oneLine("--camera: '" + requested + "' names " + std::to_string(matches.size()) +
                         " camera nodes in " + scene.sourcePath + "; name one node instead"));
  }
  std::string known;
  for (int i : cameraNodes) {
    if (!known.empty()) known += ", ";
    known += cameraNodeName(scene, scene.nodes[size_t(i)]);
  }
  throwUsage(oneLine("--camera: no camera named '" + requested + "' in " + scene.sourcePath +
                     " (cameras: " + (known.empty() ? std::string("none") : known) + ")"));
}

// World -> hologram frame: the inverse of the camera node's rigid world transform. Scale is
// dropped from the camera (glTF cameras are not meant to be scaled) so that the hologram frame
// stays in metres; the rotation is re-orthonormalized by Gram-Schmidt on its -Z (view) and +Y
// (up) axes, which keeps the view direction exact.
glm::dmat4 worldToHologram(const Scene& scene, int cameraNode) {
  if (cameraNode < 0) return glm::dmat4(1.0);
  const Node& node = scene.nodes[size_t(cameraNode)];
  const glm::dmat4& m = node.world;
  glm::dvec3 back(m[2]), up(m[1]);
  double backLength = glm::length(back);
  if (!(backLength > 0)) failInput(scene, nodeLabel(node) + ": camera transform is degenerate");
  glm::dvec3 z = back / backLength;
  glm::dvec3 y = up - glm::dot(up, z) * z;
  double yLength = glm::length(y);
  if (!(yLength > 0)) failInput(scene, nodeLabel(node) + ": camera transform is degenerate");
  y /= yLength;
  glm::dvec3 x = glm::cross(y, z);
  glm::dvec3 origin(m[3]);
  // Inverse of [x y z origin]: rows x, y, z and translation -R^T origin.
  glm::dmat4 inverse(1.0);
  for (int c = 0; c < 3; ++c) inverse[c] = glm::dvec4(x[c], y[c], z[c], 0.0);
  inverse[3] = glm::dvec4(-glm::dot(x, origin), -glm::dot(y, origin), -glm::dot(z, origin), 1.0);
  return inverse;
}

constexpr double kMaxCoordinate = double(std::numeric_limits<float>::max());
// Instancing multiplies triangles (a small file may instance a big mesh many times); about
// 180 bytes each are stored, so the flattened scene is bounded before anything is allocated:
// by a count, and by the memory available.
constexpr size_t kMaxTriangles = size_t(1) << 26;
constexpr uint64_t kBytesPerTriangle = 3 * (sizeof(glm::dvec3) + sizeof(glm::vec3) + sizeof(glm::vec2) +
                                            sizeof(glm::vec3)) + 3 * sizeof(uint32_t);
static_assert(kBytesPerTriangle == 180);

// The indices a Scene holds are the importer's to get right, but scenes are also built in code
// (tests, samples): a wrong one is caught here, before it is used to index an array.
void checkSceneIndices(const Scene& scene) {
  auto fail = [&](const std::string& what) {
    throw Error(ErrorKind::Internal, oneLine(scene.sourcePath + ": inconsistent scene: " + what));
  };
  for (size_t i = 0; i < scene.nodes.size(); ++i) {
    const Node& node = scene.nodes[i];
    if (node.parent >= int(i)) fail("a node's parent does not come before it");
    if (node.mesh >= int(scene.meshes.size())) fail("a node's mesh is out of range");
    if (node.light >= int(scene.lights.size())) fail("a node's light is out of range");
    if (node.camera >= int(scene.cameras.size())) fail("a node's camera is out of range");
    if (node.skin >= int(scene.skins.size())) fail("a node's skin is out of range");
    if (node.mesh >= 0) {
      const Mesh& mesh = scene.meshes[size_t(node.mesh)];
      if (node.weights.size() != size_t(mesh.morphTargets) && mesh.morphTargets > 0)
        fail("a node's morph weights do not match its mesh's targets");
      if (node.skin >= 0) {
        const size_t joints = scene.skins[size_t(node.skin)].joints.size();
        for (const Primitive& p : mesh.primitives)
          for (uint16_t j : p.joints)
            if (j >= joints) fail("mesh '" + mesh.name + "': a joint number is out of range");
      }
    }
  }
  for (const Skin& skin : scene.skins) {
    if (skin.inverseBind.size() != skin.joints.size()) fail("a skin's inverse bind matrices do not match its joints");
    for (int j : skin.joints)
      if (j < 0 || j >= int(scene.nodes.size())) fail("a skin's joint is out of range");
  }
  for (const Mesh& mesh : scene.meshes)
    for (const Primitive& p : mesh.primitives) {
      const size_t n = p.positions.size();
      if ((!p.normals.empty() && p.normals.size() != n) ||
          (!p.texcoords.empty() && p.texcoords.size() != n) ||
          (!p.restPositions.empty() && p.restPositions.size() != n) ||
          p.joints.size() != n * size_t(p.influenceSets) * 4 ||
          p.weights.size() != p.joints.size())
        fail("mesh '" + mesh.name + "': attribute counts differ");
      if (p.targets.size() != size_t(mesh.morphTargets) && !p.targets.empty())
        fail("mesh '" + mesh.name + "': morph target counts differ");
      for (const MorphTarget& target : p.targets)
        if ((!target.positions.empty() && target.positions.size() != n) ||
            (!target.normals.empty() && target.normals.size() != n))
          fail("mesh '" + mesh.name + "': morph target sizes differ");
      if (p.material >= int(scene.materials.size()))
        fail("mesh '" + mesh.name + "': material out of range");
      for (uint32_t k : p.indices)
        if (k >= n) fail("mesh '" + mesh.name + "': index out of range");
    }
}

}  // namespace

namespace {

// Bounds of every position, and the frame's checks, in one pass.
void boundAndCheck(const Scene& scene, SceneGeometry& g) {
  glm::dvec3 lo(1e300), hi(-1e300);
  bool outside = false;
  for (const glm::dvec3& p : g.position) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
    // NaN fails every comparison: !(|x| <= max) catches it with the range.
    outside |= !(std::abs(p.x) <= kMaxCoordinate && std::abs(p.y) <= kMaxCoordinate &&
                 std::abs(p.z) <= kMaxCoordinate);
  }
  if (outside)
    failInput(scene, "the scene reaches beyond the float range (3.4e38 m) in the hologram frame");
  g.bounds = Aabb{};
  if (!g.position.empty()) g.bounds.min = lo, g.bounds.max = hi;
  for (const FrameLight& light : g.lights)
    if (!finite(light.position) || !finite(light.towardLight) || !finite(light.direction) ||
        !std::isfinite(light.intensity) || !std::isfinite(light.range) ||
        !std::isfinite(light.coneScale) || !std::isfinite(light.coneOffset))
      failInput(scene, "a light is not finite in the hologram frame");
}

glm::dvec3 applyFit(const FitTransform& fit, const glm::dvec3& p) {
  return fit.scale * (p - fit.centre) + fit.target;
}

// Lights in the hologram frame (spec §3), fitted.
void computeLights(const Scene& scene, const glm::dmat4& toHologram, SceneGeometry& g) {
  g.lights.clear();
  for (const Node& node : scene.nodes) {
    if (node.light < 0) continue;
    const Light& light = scene.lights[size_t(node.light)];
    const glm::dmat4 m = toHologram * node.world;
    FrameLight frame;
    frame.type = light.type;
    frame.intensity = light.intensity * luminance(light.color);
    frame.range = light.range;
    if (light.type != LightType::Point) {
      // KHR_lights_punctual: a directional or spot light shines along its node's -Z.
      glm::dvec3 shines = glm::dmat3(m) * glm::dvec3(0, 0, -1);
      double length = glm::length(shines);
      if (!(length > 0) || !std::isfinite(length))
        failInput(scene, nodeLabel(node) + ": the light's direction is degenerate");
      frame.towardLight = -shines / length;
      frame.direction = shines / length;
    }
    if (light.type == LightType::Spot) {
      // spec §3: KHR_lights_punctual's smooth cone falloff.
      const double cosOuter = std::cos(light.outerConeAngle);
      frame.coneScale = 1.0 / std::max(0.001, std::cos(light.innerConeAngle) - cosOuter);
      frame.coneOffset = -cosOuter * frame.coneScale;
    }
    if (light.type != LightType::Directional) {
      frame.position = glm::dvec3(m * glm::dvec4(0, 0, 0, 1));
      if (!finite(frame.position))
        failInput(scene, nodeLabel(node) + ": the light's position is not finite");
      if (g.fit.active) {
        // The scene keeps its look: a point or spot light moves with it (a spot's direction is
        // unchanged by the uniform scale) and its 1/d² falloff is rescaled.
        frame.position = applyFit(g.fit, frame.position);
        frame.intensity *= g.fit.scale * g.fit.scale;
        frame.range *= g.fit.scale;
      }
    }
    g.lights.push_back(frame);
  }
  if (g.lights.empty()) g.lights.push_back(FrameLight{});  // spec §3: along -Z, intensity 1
}

// Positions and normals of one instance's triangles, from the posed scene.
void poseInstance(const Scene& scene, const glm::dmat4& toHologram, const GeometryInstance& instance,
                  SceneGeometry& g, GeometryScratch& scratch) {
  const Node& node = scene.nodes[instance.node];
  const Mesh& mesh = scene.meshes[size_t(node.mesh)];
  // A skinned vertex is already in world space (glTF §3.7.3: the mesh node's transform does
  // not apply); any other is in its node's object space.
  const glm::dmat4 m = instance.skinned ? toHologram : toHologram * node.world;
  const glm::dmat3 linear(m);
  const bool identity = m == glm::dmat4(1.0);
  // Normals go by the inverse transpose (spec §3); a singular transform has none.
  const double det = glm::determinant(linear);
  const bool normalsUsable = det != 0 && std::isfinite(det);
  const glm::dmat3 normalMatrix =
      normalsUsable ? glm::transpose(glm::inverse(linear)) : glm::dmat3(1.0);
  std::span<const glm::dmat4> joints;
  if (instance.skinned) {
    const Skin& skin = scene.skins[size_t(node.skin)];
    scratch.jointMatrices.resize(skin.joints.size());
    skinJointMatrices(scene, skin, scratch.jointMatrices);
    joints = scratch.jointMatrices;
  }
  bool anyWeight = false;
  for (double w : node.weights) anyWeight |= w != 0;
  const std::span<const double> weights =
      instance.morphed && anyWeight ? std::span<const double>(node.weights) : std::span<const double>();

  size_t triangle = instance.firstTriangle;
  for (const Primitive& p : mesh.primitives) {
    const size_t vertices = p.positions.size();
    const glm::vec3* positions = p.positions.data();
    const glm::vec3* normals = p.normals.data();
    if (!joints.empty() || !weights.empty()) {
      scratch.deformedPositions.resize(vertices);
      scratch.deformedNormals.resize(p.normals.empty() ? 0 : vertices);
      deformPrimitive(p, weights, joints, scratch.deformedPositions, scratch.deformedNormals);
      positions = scratch.deformedPositions.data();
      normals = scratch.deformedNormals.data();
    }
    // Each vertex once into the frame, then gathered per triangle corner.
    scratch.framePositions.resize(vertices);
    scratch.frameNormals.resize(vertices);
    scratch.normalUsable.resize(vertices);
    const bool hasNormals = normalsUsable && !p.normals.empty();
    for (size_t v = 0; v < vertices; ++v) {
      // (A skinned mesh seen without a camera: its world space is the frame.)
      glm::dvec3 position = identity ? glm::dvec3(positions[v])
                                     : glm::dvec3(m * glm::dvec4(glm::dvec3(positions[v]), 1.0));
      if (!finite(position))
        failInput(scene, nodeLabel(node) + ": a vertex in the hologram frame is not finite");
      scratch.framePositions[v] = g.fit.active ? applyFit(g.fit, position) : position;
      scratch.normalUsable[v] = 0;
      if (hasNormals) {
        glm::dvec3 n = identity ? glm::dvec3(normals[v]) : normalMatrix * glm::dvec3(normals[v]);
        double length = glm::length(n);
        if (length > 0 && std::isfinite(length)) {
          scratch.frameNormals[v] = glm::vec3(n / length);
          scratch.normalUsable[v] = 1;
        }
      }
    }
    for (size_t t = 0; t + 2 < p.indices.size(); t += 3, ++triangle) {
      const uint32_t k[3] = {p.indices[t], p.indices[t + 1], p.indices[t + 2]};
      // A zero-length normal anywhere in the triangle: shade it by its geometric normal.
      const bool triangleNormals =
          hasNormals && scratch.normalUsable[k[0]] && scratch.normalUsable[k[1]] && scratch.normalUsable[k[2]];
      for (int v = 0; v < 3; ++v) {
        g.position[3 * triangle + size_t(v)] = scratch.framePositions[k[v]];
        g.normal[3 * triangle + size_t(v)] =
            triangleNormals ? scratch.frameNormals[k[v]] : glm::vec3(0.0f);
      }
      g.flags[triangle] = (g.flags[triangle] & ~uint32_t(kTriangleHasNormals)) |
                          (triangleNormals ? uint32_t(kTriangleHasNormals) : 0u);
    }
  }
}

}  // namespace

void updateSceneGeometry(const Scene& scene, SceneGeometry& g,
                         std::span<const uint8_t> dirtyInstances, GeometryScratch& scratch) {
  const glm::dmat4 toHologram = worldToHologram(scene, g.frameCamera);
  for (size_t i = 0; i < g.instances.size(); ++i)
    if (dirtyInstances.empty() || (i < dirtyInstances.size() && dirtyInstances[i]))
      poseInstance(scene, toHologram, g.instances[i], g, scratch);
  computeLights(scene, toHologram, g);
  boundAndCheck(scene, g);
}

SceneGeometry buildSceneGeometry(const Scene& scene, const PlacementOptions& placement) {
  const bool fit = placement.fitDistance != 0;
  if (fit) {
    if (!(placement.fitDistance > 0) || !std::isfinite(placement.fitDistance))
      throwUsage("--fit: the distance must be a positive length");
    if (!(placement.fitHalfAngle > 0 && placement.fitHalfAngle < 1.5707963267948966))
      throwUsage("--fit: the fan's half angle must be in (0, 90°)");
  }
  checkSceneIndices(scene);

  SceneGeometry g;
  g.frameCamera = frameCameraNode(scene, placement.cameraName);
  g.materials = scene.materials;
  const uint32_t defaultMaterial = uint32_t(g.materials.size());
  g.materials.push_back(Material{"default", glm::dvec4(1.0), -1, 0});  // glTF §3.9.6: white
  g.textures = scene.textures;

  size_t triangles = 0;
  for (size_t i = 0; i < scene.nodes.size(); ++i) {
    const Node& node = scene.nodes[i];
    if (node.mesh < 0) continue;
    GeometryInstance instance;
    instance.node = uint32_t(i);
    instance.firstTriangle = uint32_t(triangles);
    for (const Primitive& p : scene.meshes[size_t(node.mesh)].primitives)
      triangles += p.indices.size() / 3;
    if (triangles > kMaxTriangles)
      failInput(scene, "the scene flattens to more than holocast's limit of " +
                           std::to_string(kMaxTriangles) + " triangles");
    instance.triangleCount = uint32_t(triangles - instance.firstTriangle);
    instance.skinned = node.skin >= 0;
    instance.morphed = scene.meshes[size_t(node.mesh)].morphTargets > 0;
    g.instances.push_back(instance);
  }
  if (const cgh::AvailableMemory memory = cgh::availableMemory();
      memory.known() && triangles * kBytesPerTriangle > memory.bytes)
    failInput(scene, "the scene flattens to " + std::to_string(triangles) + " triangles, which need " +
                         cgh::describeShortfall(triangles * kBytesPerTriangle, memory,
                                                std::to_string(kBytesPerTriangle) + " a triangle"));
  g.position.resize(3 * triangles);
  g.normal.resize(3 * triangles);
  g.texcoord.reserve(3 * triangles);
  g.restPosition.reserve(3 * triangles);
  g.material.reserve(triangles);
  g.phaseId.reserve(triangles);
  g.flags.reserve(triangles);

  // What does not move: rest positions (spec §5), texture coordinates, materials.
  for (size_t instance = 0; instance < g.instances.size(); ++instance) {
    const Node& node = scene.nodes[g.instances[instance].node];
    for (const Primitive& p : scene.meshes[size_t(node.mesh)].primitives) {
      const uint32_t material = p.material >= 0 ? uint32_t(p.material) : defaultMaterial;
      const bool hasTexcoords = !p.texcoords.empty();
      for (size_t t = 0; t + 2 < p.indices.size(); t += 3) {
        for (int v = 0; v < 3; ++v) {
          const uint32_t k = p.indices[t + size_t(v)];
          g.restPosition.push_back(p.restPositions.empty() ? p.positions[k] : p.restPositions[k]);
          g.texcoord.push_back(hasTexcoords ? p.texcoords[k] : glm::vec2(0.0f));
        }
        g.material.push_back(material);
        g.phaseId.push_back(uint32_t(instance));
        g.flags.push_back(hasTexcoords ? uint32_t(kTriangleHasTexcoords) : 0u);
      }
    }
  }

  GeometryScratch scratch;
  const glm::dmat4 toHologram = worldToHologram(scene, g.frameCamera);
  for (const GeometryInstance& instance : g.instances) poseInstance(scene, toHologram, instance, g, scratch);
  for (const glm::dvec3& p : g.position) g.bounds.grow(p);

  const Aabb& reference = placement.fitReference ? *placement.fitReference : g.bounds;
  if (fit && !reference.empty()) {
    const glm::dvec3 half = 0.5 * reference.extent();
    const double lateral = std::max(half.x, half.y);
    const double distance = placement.fitDistance;
    const double infinity = std::numeric_limits<double>::infinity();
    const double lateralScale =
        lateral > 0 ? distance * std::tan(placement.fitHalfAngle) * 0.9 / lateral : infinity;
    const double depthScale = half.z > 0 ? 0.5 * distance / half.z : infinity;
    double scale = std::min(lateralScale, depthScale);
    if (scale == infinity) scale = 1;  // a single point: only moved
    g.fit.active = true;
    g.fit.scale = scale;
    g.fit.centre = reference.centre();
    g.fit.target = glm::dvec3(0, 0, -distance);
    for (glm::dvec3& p : g.position) p = applyFit(g.fit, p);
    g.bounds = Aabb{};
    for (const glm::dvec3& p : g.position) g.bounds.grow(p);
  }
  // The phase lattice's rest space (spec §5) in hologram-frame units: each instance's rest
  // positions scaled by the uniform scale of its node's transform at build (a skinned mesh's
  // node does not transform it) and --fit's, so that --phase-cell is a size on the surface as the
  // hologram sees it (docs/phase-field.md). Fixed at build: the diffuser stays on the surface.
  for (const GeometryInstance& instance : g.instances) {
    const Node& node = scene.nodes[instance.node];
    double scale = 1.0;
    if (!instance.skinned) {
      const double det = std::abs(glm::determinant(glm::dmat3(node.world)));
      if (det > 0 && std::isfinite(det)) scale = std::cbrt(det);
    }
    if (g.fit.active) scale *= g.fit.scale;
    if (scale == 1.0) continue;
    for (size_t k = 3 * size_t(instance.firstTriangle);
         k < 3 * size_t(instance.firstTriangle + instance.triangleCount); ++k)
      g.restPosition[k] = glm::vec3(scale * glm::dvec3(g.restPosition[k]));
  }
  computeLights(scene, toHologram, g);
  boundAndCheck(scene, g);
  return g;
}

}  // namespace holocast::anim

// The imported glTF scene as plain data (indices, not pointers; nodes parents-first).
//
// Units: metres, radians (glTF 2.0: +Y up, right-handed). Object-space vertex data is kept
// exactly as the file stores it (float32); transforms are double.
// Ownership: a Scene owns all its arrays; it is a value type, safe to copy and move.
// Thread safety: immutable after import; concurrent reads are fine.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace holocast::cgh {

enum class TextureWrap : uint32_t { Repeat = 0, ClampToEdge = 1, MirroredRepeat = 2 };

// A decoded baseColor texture. Texels are linear RGB (decoded from sRGB as glTF stores them),
// row 0 is the top row of the image, which glTF addresses as v = 0.
struct Texture {
  std::string name;
  int width = 0;
  int height = 0;
  std::vector<float> linearRgb;  // width * height * 3
  TextureWrap wrapS = TextureWrap::Repeat;
  TextureWrap wrapT = TextureWrap::Repeat;
  bool nearest = false;  // sampler magFilter NEAREST; otherwise bilinear
};

struct Material {
  std::string name;
  glm::dvec4 baseColorFactor{1.0, 1.0, 1.0, 1.0};  // linear RGBA
  int baseColorTexture = -1;                       // index into Scene::textures, -1 = none
  // TEXCOORD_n set the texture uses (KHR_texture_transform's texCoord where it gives one). The
  // texture's KHR_texture_transform is already applied to Primitive::texcoords by the importer.
  int texCoord = 0;
  // The self-luminous term of spec §3: emissiveFactor (linear RGB) times
  // KHR_materials_emissive_strength's emissiveStrength.
  glm::dvec3 emissiveFactor{0.0, 0.0, 0.0};
  double emissiveStrength = 1.0;
};

// glTF 2.0 §3.7.2.2 morph target: per-vertex displacements (deltas) of the primitive's
// attributes; an empty array = the target does not displace that attribute.
struct MorphTarget {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
};

// One triangle list. Non-indexed primitives get indices 0..n-1; strips and fans are
// converted to lists by the importer.
struct Primitive {
  std::vector<glm::vec3> positions;  // object space, as in the file
  std::vector<glm::vec3> normals;    // empty when the primitive has no NORMAL
  // The rest pose the phase field follows (spec §5) where it is not `positions`: the
  // application-specific attribute _REST_POSITION, which baked poses carry. Empty = positions.
  std::vector<glm::vec3> restPositions;
  std::vector<glm::vec2> texcoords;  // of the material's texCoord set; empty when unused
  std::vector<uint32_t> indices;     // 3 per triangle, all < positions.size()
  int material = -1;                 // -1: the glTF default material (white)
  std::vector<MorphTarget> targets;  // glTF §3.7.2.2; Mesh::morphTargets of them, or none
  // Skinning (glTF §3.7.3): `influenceSets` sets of JOINTS_n / WEIGHTS_n, 4 influences each.
  // Influence k of set s of vertex v is at (v * influenceSets + s) * 4 + k. Joint numbers index
  // Skin::joints of the node's skin (the importer checks them against every skin that uses the
  // mesh); weights are decoded floats (normalized integers per §3.7.2.1).
  int influenceSets = 0;
  std::vector<uint16_t> joints;
  std::vector<float> weights;
};

struct Mesh {
  std::string name;
  std::vector<Primitive> primitives;
  int morphTargets = 0;         // morph targets of every primitive (glTF: all have the same count)
  std::vector<double> weights;  // default morph weights: mesh.weights, else zeros (morphTargets)
};

// glTF 2.0 §3.7.3: a skin. The joint matrix of joint j is world(joints[j]) * inverseBind[j];
// a skinned vertex is sum over its influences of weight * jointMatrix * position, in world space
// (the skinned mesh node's own transform does not apply).
struct Skin {
  std::string name;
  std::vector<int> joints;               // Scene::nodes indices
  std::vector<glm::dmat4> inverseBind;   // one per joint (identity when the file gives none)
};

enum class LightType : uint32_t { Directional = 0, Point = 1, Spot = 2 };

// KHR_lights_punctual light. A directional light shines along -Z of its node; a point light
// sits at its node's origin; a spot light sits there and shines along its node's -Z.
struct Light {
  std::string name;
  LightType type = LightType::Directional;
  glm::dvec3 color{1.0, 1.0, 1.0};
  double intensity = 1.0;
  double range = 0.0;  // metres; 0 = unlimited
  // Spot: the cone's half-angles from its axis, radians, 0 <= inner < outer <= pi/2
  // (importer-checked); full intensity within inner, none beyond outer (spec §3).
  double innerConeAngle = 0.0;
  double outerConeAngle = 0.78539816339744830962;  // pi/4, the extension's default
};

struct Camera {
  std::string name;
  bool perspective = true;
};

// The local transform of a node from translation, rotation (a unit quaternion in glTF's order
// x, y, z, w; the caller normalizes it) and scale: T * R * S (glTF 2.0 §3.5.2).
inline glm::dmat4 composeTrs(const glm::dvec3& translation, const glm::dvec4& rotationXyzw,
                             const glm::dvec3& scale) {
  const double x = rotationXyzw.x, y = rotationXyzw.y, z = rotationXyzw.z, w = rotationXyzw.w;
  // The rotation matrix written out, so that glm's quaternion constructor order (w first)
  // cannot be confused with glTF's [x, y, z, w].
  glm::dmat3 r;
  r[0] = {1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)};
  r[1] = {2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)};
  r[2] = {2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)};
  glm::dmat4 m(1.0);
  for (int c = 0; c < 3; ++c) m[c] = glm::dvec4(r[c] * scale[c], 0.0);
  m[3] = glm::dvec4(translation, 1.0);
  return m;
}

struct Node {
  std::string name;
  int parent = -1;  // always < this node's index (parents first)
  int mesh = -1;
  int camera = -1;
  int light = -1;
  int skin = -1;                        // index into Scene::skins; -1 = not skinned
  int gltfIndex = -1;                   // the node's index in the file
  // The rest pose as the file gives it. With hasMatrix the file gave a matrix (which glTF
  // forbids on animated nodes) and the TRS below are identity and unused.
  bool hasMatrix = false;
  glm::dvec3 translation{0.0};
  glm::dvec4 rotation{0.0, 0.0, 0.0, 1.0};  // unit quaternion x, y, z, w (glTF order)
  glm::dvec3 scale{1.0};
  glm::dmat4 local{1.0};                // from TRS or matrix (anim:: poses overwrite it)
  glm::dmat4 world{1.0};                // parent.world * local
  // Morph weights of the node's mesh (Mesh::morphTargets of them; empty without targets): the
  // rest values (node.weights, else the mesh's defaults) and the posed ones (anim:: poses
  // overwrite `weights`).
  std::vector<double> restWeights;
  std::vector<double> weights;
};

// glTF 2.0 §3.11 animations. Times are seconds, as the file stores them (float).
enum class AnimationPath : uint32_t { Translation = 0, Rotation = 1, Scale = 2, Weights = 3 };
enum class Interpolation : uint32_t { Step = 0, Linear = 1, CubicSpline = 2 };

struct AnimationSampler {
  Interpolation interpolation = Interpolation::Linear;
  int components = 0;        // per value: 3 (translation, scale), 4 (rotation), targets (weights)
  std::vector<float> times;  // keyframe times: finite, non-decreasing (importer-checked)
  // times.size() * components values; CUBICSPLINE stores three per key, in order in-tangent,
  // value, out-tangent. Normalized integer outputs are decoded (glTF 2.0 §3.11).
  std::vector<float> values;
};

struct AnimationChannel {
  int sampler = -1;   // index into Animation::samplers
  int node = -1;      // index into Scene::nodes; -1: the target is not in the scene (no effect)
  int gltfNode = -1;  // the target's index in the file
  AnimationPath path = AnimationPath::Translation;
};

struct Animation {
  std::string name;
  // By the file's index; a sampler that no channel uses is left empty (not read).
  std::vector<AnimationSampler> samplers;
  std::vector<AnimationChannel> channels;
  double duration = 0.0;  // seconds: the last keyframe time of any channel (0 without channels)
};

struct Scene {
  std::string sourcePath;
  std::vector<Node> nodes;  // the default scene's nodes, parents before children
  std::vector<Mesh> meshes;        // the file's, by index; skipped primitives left out
  std::vector<Material> materials;  // the file's, by index
  std::vector<Texture> textures;    // the file's, by index; only baseColor ones decoded (others 0x0)
  std::vector<Light> lights;        // the file's punctual lights (unknown types skipped)
  std::vector<Camera> cameras;      // the file's, by index
  std::vector<Skin> skins;          // the skins the scene's nodes use (Node::skin indexes these)
  std::vector<Animation> animations;  // the file's, by index; channels that holocast cannot apply
                                      // (KHR_animation_pointer, no target node) left out
  std::vector<std::string> warnings;  // what was not supported, by name ("mesh 'x' primitive 1: mode POINTS skipped")
};

}  // namespace holocast::cgh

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

namespace holocast::runtime {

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
  int texCoord = 0;                                // TEXCOORD_n set the texture uses
};

// One triangle list. Non-indexed primitives get indices 0..n-1; strips and fans are
// converted to lists by the importer.
struct Primitive {
  std::vector<glm::vec3> positions;  // object space, as in the file
  std::vector<glm::vec3> normals;    // empty when the primitive has no NORMAL
  std::vector<glm::vec2> texcoords;  // of the material's texCoord set; empty when unused
  std::vector<uint32_t> indices;     // 3 per triangle, all < positions.size()
  int material = -1;                 // -1: the glTF default material (white)
};

struct Mesh {
  std::string name;
  std::vector<Primitive> primitives;
};

enum class LightType : uint32_t { Directional = 0, Point = 1 };

// KHR_lights_punctual light. A directional light shines along -Z of its node; a point light
// sits at its node's origin.
struct Light {
  std::string name;
  LightType type = LightType::Directional;
  glm::dvec3 color{1.0, 1.0, 1.0};
  double intensity = 1.0;
  double range = 0.0;  // metres; 0 = unlimited
};

struct Camera {
  std::string name;
  bool perspective = true;
};

struct Node {
  std::string name;
  int parent = -1;  // always < this node's index (parents first)
  int mesh = -1;
  int camera = -1;
  int light = -1;
  int gltfIndex = -1;                   // the node's index in the file
  glm::dmat4 local{1.0};                // from TRS or matrix
  glm::dmat4 world{1.0};                // parent.world * local
};

struct Scene {
  std::string sourcePath;
  std::vector<Node> nodes;  // the default scene's nodes, parents before children
  std::vector<Mesh> meshes;        // the file's, by index; skipped primitives left out
  std::vector<Material> materials;  // the file's, by index
  std::vector<Texture> textures;    // the file's, by index; only baseColor ones decoded (others 0x0)
  std::vector<Light> lights;        // the file's directional and point lights (others skipped)
  std::vector<Camera> cameras;      // the file's, by index
  std::vector<std::string> warnings;  // what was not supported, by name ("mesh 'x' primitive 1: mode POINTS skipped")
};

}  // namespace holocast::runtime

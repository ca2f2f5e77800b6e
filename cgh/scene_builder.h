// A small glTF 2.0 writer for the sample scenes and for the tests' analytic scenes.
// Writes a self-contained .gltf (buffers and PNG images embedded as data URIs) with tinygltf.
// Units: metres; glTF frame (+Y up, right-handed). Not thread-safe.
// Every member below has a default, so partial aggregate initialization (NodeData{"n", mesh})
// stays clean under -Wextra's -Wmissing-field-initializers.
//
// The builder writes valid glTF only: addMesh/addTexture and write() throw Error(Internal) for
// data glTF cannot hold (empty meshes, attribute counts that differ from the positions, corner
// counts that are not triangles, indices past the vertices or not fitting the index type, whose
// largest value is the restart index, dangling mesh/material/texture/light/camera/child
// indices, zero rotations); write() throws Error(Input) when the file cannot be written. The
// file is written atomically (cgh::writeFileAtomically); no directory is created.
// Materials are dielectric (metallicFactor 0). Textures are embedded as PNG data URIs; their
// samplers have no mipmaps. Cameras also get zfar 1 km, since tinygltf always writes zfar.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace holocast::cgh {

struct MeshData {
  std::string name{};
  std::vector<glm::vec3> positions{};
  std::vector<glm::vec3> normals{};    // empty: no NORMAL attribute
  std::vector<glm::vec2> texcoords{};  // empty: no TEXCOORD_0
  std::vector<uint32_t> indices{};     // empty: non-indexed
  // Written as the application-specific attribute _REST_POSITION (glTF §3.7.2.1 allows names
  // starting with "_"): the rest pose the phase field follows (spec §5), for baked poses.
  std::vector<glm::vec3> restPositions{};
  int material = -1;
  int indexComponentBytes = 4;     // 1, 2 or 4: the index accessor's component type
};

struct MaterialData {
  std::string name{};
  glm::dvec4 baseColorFactor{1, 1, 1, 1};
  int texture = -1;  // index of a TextureData
  glm::dvec3 emissiveFactor{0, 0, 0};  // linear RGB, each in [0, 1]
  double emissiveStrength = 1;         // written as KHR_materials_emissive_strength unless 1
  // KHR_texture_transform on the texture (written when textureTransform is set).
  bool textureTransform = false;
  glm::dvec2 uvOffset{0, 0};
  double uvRotation = 0;  // radians
  glm::dvec2 uvScale{1, 1};
};

struct TextureData {
  std::string name{};
  int width = 0, height = 0;
  std::vector<uint8_t> rgba{};  // sRGB-encoded 8-bit RGBA, row 0 at the top
  bool nearest = false;
  bool clampToEdge = false;
};

struct LightData {
  std::string name{};
  bool point = false;  // false: directional (unless spot)
  glm::dvec3 color{1, 1, 1};
  double intensity = 1;
  double range = 0;    // 0: not written (unlimited)
  bool spot = false;   // a spot light (`point` is then not read)
  double innerConeAngle = 0;                       // spot: radians, 0 <= inner < outer <= pi/2
  double outerConeAngle = 0.78539816339744830962;  // pi/4
};

struct NodeData {
  std::string name{};
  int mesh = -1, light = -1, camera = -1;
  glm::dvec3 translation{0, 0, 0};
  glm::dquat rotation{1, 0, 0, 0};  // w, x, y, z
  glm::dvec3 scale{1, 1, 1};
  std::vector<int> children{};
  bool useMatrix = false;      // write `matrix` (glTF node.matrix) instead of the TRS above
  glm::dmat4 matrix{1.0};
};

class GltfBuilder {
 public:
  int addMesh(MeshData mesh);
  // A mesh of several primitives (each MeshData one primitive; the first one's name is the mesh's).
  int addMesh(std::vector<MeshData> primitives);
  int addMaterial(MaterialData material);
  int addTexture(TextureData texture);
  int addLight(LightData light);
  int addCamera(const std::string& name);  // perspective, yfov 0.7, znear 1 mm
  int addNode(NodeData node, bool root = true);  // root: listed in the scene
  void write(const std::string& path) const;     // throws holocast::Error(Input) on failure

 private:
  std::vector<std::vector<MeshData>> meshes_;
  std::vector<MaterialData> materials_;
  std::vector<TextureData> textures_;
  std::vector<LightData> lights_;
  std::vector<std::string> cameras_;
  std::vector<NodeData> nodes_;
  std::vector<int> roots_;
};

}  // namespace holocast::cgh

namespace holocast::cgh {
struct Scene;
}

namespace holocast::cgh {

// `copies` copies of a scene's node trees side by side (copy k's roots under a new root node
// translated by spacing · (k mod columns, k div columns, 0), columns = ceil(sqrt(copies))), with
// their skins and animation channels (every animation drives all the copies), sharing meshes,
// materials and samplers. For benchmarks of many animated objects (holocast bench --anim).
cgh::Scene replicateScene(const cgh::Scene& scene, int copies, double spacing);

// Geometry helpers (object space, metres). Triangles wind counter-clockwise seen from outside
// (glTF front faces); indices are 16-bit where they fit.
// A square pyramid with its base in the z = 0 plane centred at the origin and its apex at
// (0, 0, +height): placed with z toward the hologram, the apex points at it. Closed (base
// included), flat, no normals.
MeshData makePyramid(const std::string& name, double base, double height);
// A rectangle in the z = 0 plane facing +z, centred at the origin, with texcoords (0,0) at the
// top-left corner (-w/2, +h/2), and normals +z.
MeshData makeQuad(const std::string& name, double width, double height);
// A closed icosphere of the given radius (0 <= subdivisions <= 10), indexed, shared vertices,
// with the exact sphere normals: 20·4^s triangles, 10·4^s + 2 vertices.
MeshData makeIcosphere(const std::string& name, double radius, int subdivisions);

// The paper's experiment: two pyramids, a directional light from the upper left
// front, a camera named "hologram" at the origin.
void buildPyramidsScene(GltfBuilder& builder);

}  // namespace holocast::cgh

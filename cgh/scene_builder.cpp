// glTF 2.0 writer for sample and test scenes (Khronos glTF 2.0 specification; lights from
// KHR_lights_punctual). tinygltf serializes; this file lays out the one buffer and checks that
// what it is asked to write is valid glTF, since the tests that read these scenes trust them.
#include "holocast/cgh/scene_builder.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <utility>

#include "holocast/cgh/tiny_gltf_include.h"

#include "holocast/cgh/error.h"
#include "holocast/cgh/scene.h"
#include "holocast/cgh/hologram_output.h"

namespace holocast::cgh {
namespace {

[[noreturn]] void invalid(const std::string& message) {
  throw Error(ErrorKind::Internal, "GltfBuilder: " + message);
}

// Appends `bytes` to the buffer at a 4-byte aligned offset (glTF §3.6.2.4: an accessor's offset
// must be a multiple of its component size) and returns the new buffer view's index.
int appendBufferView(tinygltf::Model& model, const void* bytes, size_t size, int target) {
  std::vector<unsigned char>& data = model.buffers[0].data;
  data.resize((data.size() + 3) / 4 * 4, 0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = data.size();
  view.byteLength = size;
  view.target = target;
  const auto* begin = static_cast<const unsigned char*>(bytes);
  data.insert(data.end(), begin, begin + size);
  model.bufferViews.push_back(view);
  return static_cast<int>(model.bufferViews.size() - 1);
}

template <typename Vec>
int appendFloatAccessor(tinygltf::Model& model, const std::vector<Vec>& values, int type,
                        bool withBounds) {
  constexpr int kComponents = Vec::length();
  tinygltf::Accessor accessor;
  accessor.bufferView = appendBufferView(model, values.data(), values.size() * sizeof(Vec),
                                         TINYGLTF_TARGET_ARRAY_BUFFER);
  accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  accessor.type = type;
  accessor.count = values.size();
  if (withBounds) {  // required for POSITION (glTF §3.7.2.1)
    accessor.minValues.assign(kComponents, std::numeric_limits<double>::infinity());
    accessor.maxValues.assign(kComponents, -std::numeric_limits<double>::infinity());
    for (const Vec& value : values) {
      for (int c = 0; c < kComponents; ++c) {
        accessor.minValues[c] = std::min(accessor.minValues[c], double(value[c]));
        accessor.maxValues[c] = std::max(accessor.maxValues[c], double(value[c]));
      }
    }
  }
  model.accessors.push_back(accessor);
  return static_cast<int>(model.accessors.size() - 1);
}

template <typename Index>
std::vector<unsigned char> packIndices(const std::vector<uint32_t>& indices) {
  std::vector<unsigned char> bytes(indices.size() * sizeof(Index));
  for (size_t i = 0; i < indices.size(); ++i) {
    auto value = static_cast<Index>(indices[i]);
    std::memcpy(bytes.data() + i * sizeof(Index), &value, sizeof(Index));
  }
  return bytes;
}

int appendIndexAccessor(tinygltf::Model& model, const MeshData& mesh) {
  std::vector<unsigned char> bytes;
  int componentType = 0;
  switch (mesh.indexComponentBytes) {
    case 1:
      bytes = packIndices<uint8_t>(mesh.indices);
      componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
      break;
    case 2:
      bytes = packIndices<uint16_t>(mesh.indices);
      componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
      break;
    default:
      bytes = packIndices<uint32_t>(mesh.indices);
      componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
      break;
  }
  tinygltf::Accessor accessor;
  accessor.bufferView =
      appendBufferView(model, bytes.data(), bytes.size(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  accessor.componentType = componentType;
  accessor.type = TINYGLTF_TYPE_SCALAR;
  accessor.count = mesh.indices.size();
  model.accessors.push_back(accessor);
  return static_cast<int>(model.accessors.size() - 1);
}

void checkMesh(const MeshData& mesh) {
  const std::string what = "mesh '" + mesh.name + "': ";
  if (mesh.positions.empty()) invalid(what + "no positions (glTF accessors need count >= 1)");
  if (!mesh.normals.empty() && mesh.normals.size() != mesh.positions.size()) {
    invalid(what + std::to_string(mesh.normals.size()) + " normals for " +
            std::to_string(mesh.positions.size()) + " positions");
  }
  if (!mesh.texcoords.empty() && mesh.texcoords.size() != mesh.positions.size()) {
    invalid(what + std::to_string(mesh.texcoords.size()) + " texcoords for " +
            std::to_string(mesh.positions.size()) + " positions");
  }
  if (mesh.indexComponentBytes != 1 && mesh.indexComponentBytes != 2 &&
      mesh.indexComponentBytes != 4) {
    invalid(what + "indexComponentBytes must be 1, 2 or 4, not " +
            std::to_string(mesh.indexComponentBytes));
  }
  size_t corners = mesh.indices.empty() ? mesh.positions.size() : mesh.indices.size();
  if (corners % 3 != 0) invalid(what + std::to_string(corners) + " corners is not triangles");
  // glTF reserves the largest value of each index type as primitive restart.
  const uint64_t limit = (uint64_t(1) << (8 * mesh.indexComponentBytes)) - 1;
  for (uint32_t index : mesh.indices) {
    if (index >= mesh.positions.size()) {
      invalid(what + "index " + std::to_string(index) +
              " >= " + std::to_string(mesh.positions.size()) + " vertices");
    }
    if (index >= limit) {
      invalid(what + "index " + std::to_string(index) + " does not fit " +
              std::to_string(mesh.indexComponentBytes) + "-byte indices");
    }
  }
}

void checkIndex(int index, size_t count, const std::string& what) {
  if (index < -1 || (index >= 0 && static_cast<size_t>(index) >= count)) {
    invalid(what + " " + std::to_string(index) + " does not exist (" + std::to_string(count) +
            " defined)");
  }
}

bool isFinite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Smallest index type that holds every index of a mesh with this many vertices (the largest
// value of a type is the restart index, so it is never used).
int indexBytesFor(size_t vertexCount) { return vertexCount < 65535 ? 2 : 4; }

}  // namespace

int GltfBuilder::addMesh(MeshData mesh) {
  std::vector<MeshData> primitives;
  primitives.push_back(std::move(mesh));
  return addMesh(std::move(primitives));
}

int GltfBuilder::addMesh(std::vector<MeshData> primitives) {
  if (primitives.empty()) invalid("a mesh needs at least one primitive");
  for (const MeshData& mesh : primitives) checkMesh(mesh);
  meshes_.push_back(std::move(primitives));
  return static_cast<int>(meshes_.size() - 1);
}

int GltfBuilder::addMaterial(MaterialData material) {
  materials_.push_back(std::move(material));
  return static_cast<int>(materials_.size() - 1);
}

int GltfBuilder::addTexture(TextureData texture) {
  if (texture.width < 1 || texture.height < 1 ||
      texture.rgba.size() != size_t(texture.width) * size_t(texture.height) * 4) {
    invalid("texture '" + texture.name + "': " + std::to_string(texture.rgba.size()) +
            " bytes for " + std::to_string(texture.width) + "x" + std::to_string(texture.height) +
            " RGBA");
  }
  textures_.push_back(std::move(texture));
  return static_cast<int>(textures_.size() - 1);
}

int GltfBuilder::addLight(LightData light) {
  lights_.push_back(std::move(light));
  return static_cast<int>(lights_.size() - 1);
}

int GltfBuilder::addCamera(const std::string& name) {
  cameras_.push_back(name);
  return static_cast<int>(cameras_.size() - 1);
}

int GltfBuilder::addNode(NodeData node, bool root) {
  nodes_.push_back(std::move(node));
  int index = static_cast<int>(nodes_.size() - 1);
  if (root) roots_.push_back(index);
  return index;
}

void GltfBuilder::write(const std::string& path) const {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "holocast GltfBuilder (tinygltf)";
  model.buffers.emplace_back();

  for (const std::vector<MeshData>& primitives : meshes_) {
    tinygltf::Mesh out;
    out.name = primitives.front().name;
    for (const MeshData& mesh : primitives) {
    checkIndex(mesh.material, materials_.size(), "mesh '" + mesh.name + "': material");
    tinygltf::Primitive primitive;
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    primitive.material = mesh.material;
    primitive.attributes["POSITION"] =
        appendFloatAccessor(model, mesh.positions, TINYGLTF_TYPE_VEC3, true);
    if (!mesh.normals.empty()) {
      primitive.attributes["NORMAL"] =
          appendFloatAccessor(model, mesh.normals, TINYGLTF_TYPE_VEC3, false);
    }
    if (!mesh.texcoords.empty()) {
      primitive.attributes["TEXCOORD_0"] =
          appendFloatAccessor(model, mesh.texcoords, TINYGLTF_TYPE_VEC2, false);
    }
    if (!mesh.restPositions.empty()) {
      primitive.attributes["_REST_POSITION"] =
          appendFloatAccessor(model, mesh.restPositions, TINYGLTF_TYPE_VEC3, false);
    }
    if (!mesh.indices.empty()) primitive.indices = appendIndexAccessor(model, mesh);
    out.primitives.push_back(std::move(primitive));
    }
    model.meshes.push_back(std::move(out));
  }
  model.buffers[0].data.resize((model.buffers[0].data.size() + 3) / 4 * 4, 0);
  if (model.buffers[0].data.empty()) {
    model.buffers.clear();  // glTF buffers need byteLength >= 1
    model.bufferViews.clear();
  }

  bool usesEmissiveStrength = false, usesTextureTransform = false;
  for (const MaterialData& material : materials_) {
    checkIndex(material.texture, textures_.size(), "material '" + material.name + "': texture");
    tinygltf::Material out;
    out.name = material.name;
    const glm::dvec4& color = material.baseColorFactor;
    out.pbrMetallicRoughness.baseColorFactor = {color.r, color.g, color.b, color.a};
    // A diffuser, not a metal (glTF's default metallicFactor is 1).
    out.pbrMetallicRoughness.metallicFactor = 0.0;
    out.pbrMetallicRoughness.roughnessFactor = 1.0;
    out.pbrMetallicRoughness.baseColorTexture.index = material.texture;
    const glm::dvec3& emissive = material.emissiveFactor;
    for (int c = 0; c < 3; ++c)
      if (!(emissive[c] >= 0 && emissive[c] <= 1))
        invalid("material '" + material.name + "': emissiveFactor outside [0, 1]");
    out.emissiveFactor = {emissive.r, emissive.g, emissive.b};
    if (material.emissiveStrength != 1) {
      if (!(material.emissiveStrength >= 0) || !std::isfinite(material.emissiveStrength))
        invalid("material '" + material.name + "': emissiveStrength is not a non-negative number");
      tinygltf::Value::Object strength;
      strength["emissiveStrength"] = tinygltf::Value(material.emissiveStrength);
      out.extensions["KHR_materials_emissive_strength"] = tinygltf::Value(std::move(strength));
      usesEmissiveStrength = true;
    }
    if (material.textureTransform) {
      if (material.texture < 0)
        invalid("material '" + material.name + "': a texture transform without a texture");
      auto pair = [](const glm::dvec2& v) {
        return tinygltf::Value(tinygltf::Value::Array{tinygltf::Value(v.x), tinygltf::Value(v.y)});
      };
      tinygltf::Value::Object transform;
      transform["offset"] = pair(material.uvOffset);
      transform["rotation"] = tinygltf::Value(material.uvRotation);
      transform["scale"] = pair(material.uvScale);
      out.pbrMetallicRoughness.baseColorTexture.extensions["KHR_texture_transform"] =
          tinygltf::Value(std::move(transform));
      usesTextureTransform = true;
    }
    model.materials.push_back(std::move(out));
  }
  if (usesEmissiveStrength) model.extensionsUsed.push_back("KHR_materials_emissive_strength");
  if (usesTextureTransform) model.extensionsUsed.push_back("KHR_texture_transform");

  for (size_t i = 0; i < textures_.size(); ++i) {
    const TextureData& texture = textures_[i];
    // tinygltf 2.7 encodes Image::image as PNG into a data URI when embedding, choosing the
    // format from the file name it derives from `name` and `mimeType` (name + ".png").
    tinygltf::Image image;
    image.name = texture.name.empty() ? "texture" + std::to_string(i) : texture.name;
    image.width = texture.width;
    image.height = texture.height;
    image.component = 4;
    image.bits = 8;
    image.pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    image.mimeType = "image/png";
    image.image = texture.rgba;
    model.images.push_back(std::move(image));

    tinygltf::Sampler sampler;
    sampler.magFilter =
        texture.nearest ? TINYGLTF_TEXTURE_FILTER_NEAREST : TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.minFilter = sampler.magFilter;  // no mipmaps are written
    sampler.wrapS = sampler.wrapT =
        texture.clampToEdge ? TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE : TINYGLTF_TEXTURE_WRAP_REPEAT;
    model.samplers.push_back(sampler);

    tinygltf::Texture out;
    out.name = texture.name;
    out.sampler = static_cast<int>(i);
    out.source = static_cast<int>(i);
    model.textures.push_back(std::move(out));
  }

  for (const LightData& light : lights_) {
    tinygltf::Light out;
    out.name = light.name;
    out.type = light.spot ? "spot" : light.point ? "point" : "directional";
    out.color = {light.color.r, light.color.g, light.color.b};
    out.intensity = light.intensity;
    // Directional: no range.
    if ((light.point || light.spot) && light.range > 0) out.range = light.range;
    if (light.spot) {
      if (!(light.innerConeAngle >= 0 && light.innerConeAngle < light.outerConeAngle &&
            light.outerConeAngle <= std::numbers::pi / 2))
        invalid("light '" + light.name + "': cone angles are not 0 <= inner < outer <= pi/2");
      out.spot.innerConeAngle = light.innerConeAngle;
      out.spot.outerConeAngle = light.outerConeAngle;
    }
    model.lights.push_back(std::move(out));
  }
  if (!lights_.empty()) model.extensionsUsed.push_back("KHR_lights_punctual");

  for (const std::string& name : cameras_) {
    tinygltf::Camera camera;
    camera.name = name;
    camera.type = "perspective";
    camera.perspective.yfov = 0.7;
    camera.perspective.znear = 0.001;
    // tinygltf 2.7 always writes zfar, and glTF requires zfar > znear when present.
    camera.perspective.zfar = 1000.0;
    model.cameras.push_back(std::move(camera));
  }

  for (const NodeData& node : nodes_) {
    const std::string what = "node '" + node.name + "':";
    checkIndex(node.mesh, meshes_.size(), what + " mesh");
    checkIndex(node.light, lights_.size(), what + " light");
    checkIndex(node.camera, cameras_.size(), what + " camera");
    tinygltf::Node out;
    out.name = node.name;
    out.mesh = node.mesh;
    out.camera = node.camera;
    for (int child : node.children) {
      if (child < 0 || static_cast<size_t>(child) >= nodes_.size()) {
        invalid(what + " child " + std::to_string(child) + " does not exist (" +
                std::to_string(nodes_.size()) + " nodes)");
      }
      out.children.push_back(child);
    }
    if (node.useMatrix) {
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) {
          if (!std::isfinite(node.matrix[c][r])) invalid(what + " matrix must be finite");
          out.matrix.push_back(node.matrix[c][r] + 0.0);
        }
      if (node.light >= 0) {
        tinygltf::Value::Object light;
        light["light"] = tinygltf::Value(node.light);
        out.extensions["KHR_lights_punctual"] = tinygltf::Value(std::move(light));
      }
      model.nodes.push_back(std::move(out));
      continue;
    }
    if (!isFinite(node.translation) || !isFinite(node.scale)) {
      invalid(what + " translation and scale must be finite");
    }
    // "+ 0.0" writes -0 as 0: a cross product's -0 components are noise in the file.
    if (node.translation != glm::dvec3(0)) {
      out.translation = {node.translation.x + 0.0, node.translation.y + 0.0,
                         node.translation.z + 0.0};
    }
    double rotationLength = glm::length(node.rotation);
    if (!std::isfinite(rotationLength) || rotationLength < 1e-12) {
      invalid(what + " rotation is not a rotation quaternion");
    }
    glm::dquat rotation = node.rotation / rotationLength;  // glTF requires unit quaternions
    if (rotation != glm::dquat(1, 0, 0, 0)) {
      // glTF order: x, y, z, w.
      out.rotation = {rotation.x + 0.0, rotation.y + 0.0, rotation.z + 0.0, rotation.w + 0.0};
    }
    if (node.scale != glm::dvec3(1)) {
      out.scale = {node.scale.x + 0.0, node.scale.y + 0.0, node.scale.z + 0.0};
    }
    if (node.light >= 0) {
      tinygltf::Value::Object light;
      light["light"] = tinygltf::Value(node.light);
      out.extensions["KHR_lights_punctual"] = tinygltf::Value(std::move(light));
    }
    model.nodes.push_back(std::move(out));
  }

  tinygltf::Scene scene;
  scene.nodes = roots_;
  model.scenes.push_back(std::move(scene));
  model.defaultScene = 0;

  // The stream writer gives the same JSON as WriteGltfSceneToFile(embedImages = embedBuffers =
  // true, prettyPrint = true, writeBinary = false), but lets the file be written atomically and
  // its write errors be seen (tinygltf's file writer ignores them).
  tinygltf::TinyGLTF writer;
  std::ostringstream text;
  if (!writer.WriteGltfSceneToStream(&model, text, true, false) || !text) {
    throwInput("cannot encode glTF for '" + path + "'");
  }
  cgh::writeFileAtomically(path, text.str());
}

MeshData makePyramid(const std::string& name, double base, double height) {
  const float half = static_cast<float>(base / 2);
  MeshData mesh;
  mesh.name = name;
  // Base corners counter-clockwise seen from +z, then the apex.
  mesh.positions = {{-half, -half, 0},
                    {half, -half, 0},
                    {half, half, 0},
                    {-half, half, 0},
                    {0, 0, static_cast<float>(height)}};
  // Counter-clockwise from outside (glTF's front face): four sides, then the base facing -z.
  mesh.indices = {0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4, 0, 2, 1, 0, 3, 2};
  mesh.indexComponentBytes = 2;
  return mesh;
}

MeshData makeQuad(const std::string& name, double width, double height) {
  const float x = static_cast<float>(width / 2), y = static_cast<float>(height / 2);
  MeshData mesh;
  mesh.name = name;
  // Top-left, top-right, bottom-right, bottom-left; texcoord (0,0) is the image's first texel.
  mesh.positions = {{-x, y, 0}, {x, y, 0}, {x, -y, 0}, {-x, -y, 0}};
  mesh.normals.assign(4, glm::vec3(0, 0, 1));
  mesh.texcoords = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  mesh.indices = {0, 3, 2, 0, 2, 1};
  mesh.indexComponentBytes = 2;
  return mesh;
}

MeshData makeIcosphere(const std::string& name, double radius, int subdivisions) {
  // 20 · 4^10 triangles is already 21 million; beyond that uint32 indices run out soon.
  if (subdivisions < 0 || subdivisions > 10) {
    invalid("icosphere '" + name + "': subdivisions must be 0 to 10, not " +
            std::to_string(subdivisions));
  }
  const double golden = (1 + std::sqrt(5.0)) / 2;
  std::vector<glm::dvec3> unit = {
      {-1, golden, 0}, {1, golden, 0}, {-1, -golden, 0}, {1, -golden, 0},
      {0, -1, golden}, {0, 1, golden}, {0, -1, -golden}, {0, 1, -golden},
      {golden, 0, -1}, {golden, 0, 1}, {-golden, 0, -1}, {-golden, 0, 1},
  };
  for (glm::dvec3& v : unit) v = glm::normalize(v);
  std::vector<uint32_t> triangles = {
      0, 11, 5,  0, 5,  1, 0, 1, 7, 0, 7,  10, 0, 10, 11, 1, 5, 9, 5, 11,
      4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3,  9,  4, 3,  4,  2, 3, 2, 6, 3,
      6, 8,  3,  8, 9,  4, 9, 5, 2, 4, 11, 6,  2, 10, 8,  6, 7, 9, 8, 1,
  };
  for (int level = 0; level < subdivisions; ++level) {
    // Each edge's midpoint is made once, so neighbouring triangles share it: the mesh stays
    // closed and indexed.
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> midpoints;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      auto key = std::minmax(a, b);
      auto [it, inserted] = midpoints.try_emplace({key.first, key.second}, 0);
      if (inserted) {
        unit.push_back(glm::normalize(unit[a] + unit[b]));
        it->second = static_cast<uint32_t>(unit.size() - 1);
      }
      return it->second;
    };
    std::vector<uint32_t> finer;
    finer.reserve(triangles.size() * 4);
    for (size_t t = 0; t < triangles.size(); t += 3) {
      uint32_t a = triangles[t], b = triangles[t + 1], c = triangles[t + 2];
      uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      finer.insert(finer.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    triangles = std::move(finer);
  }
  MeshData mesh;
  mesh.name = name;
  for (const glm::dvec3& v : unit) {
    mesh.positions.push_back(glm::vec3(v * radius));
    mesh.normals.push_back(glm::vec3(v));
  }
  mesh.indices = std::move(triangles);
  mesh.indexComponentBytes = indexBytesFor(mesh.positions.size());
  return mesh;
}

void buildPyramidsScene(GltfBuilder& builder) {
  // spec §1: the hologram is the z = 0 plane of the camera "hologram", facing -Z; the pyramids
  // stand in front of it (z < 0) with their apexes toward it.
  int material = builder.addMaterial({.name = "gray_white", .baseColorFactor = {0.9, 0.9, 0.9, 1}});

  MeshData front = makePyramid("front_pyramid", 0.008, 0.006);
  front.material = material;
  MeshData back = makePyramid("back_pyramid", 0.010, 0.008);
  back.material = material;
  int frontMesh = builder.addMesh(std::move(front));
  int backMesh = builder.addMesh(std::move(back));
  NodeData frontNode;
  frontNode.name = "front_pyramid";
  frontNode.mesh = frontMesh;
  frontNode.translation = {-0.002, 0, -0.125};  // base plane z = -125 mm, apex z = -119 mm
  builder.addNode(std::move(frontNode));
  NodeData backNode;
  backNode.name = "back_pyramid";
  backNode.mesh = backMesh;
  backNode.translation = {0.0025, 0, -0.175};  // base plane z = -175 mm, apex z = -167 mm
  builder.addNode(std::move(backNode));

  // A directional light shines along its node's -Z; the sun stands at the upper left front
  // (-x, +y, +z), so it shines along normalize(+1, -1, -1).
  int sun = builder.addLight({.name = "sun", .point = false, .color = {1, 1, 1}, .intensity = 1});
  const glm::dvec3 from(0, 0, -1);
  const glm::dvec3 to = glm::normalize(glm::dvec3(1, -1, -1));
  // Shortest-arc rotation taking `from` onto `to`: q = normalize(1 + from·to, from × to).
  glm::dvec3 axis = glm::cross(from, to);
  glm::dquat rotation = glm::normalize(glm::dquat(1 + glm::dot(from, to), axis.x, axis.y, axis.z));
  NodeData sunNode;
  sunNode.name = "sun";
  sunNode.light = sun;
  sunNode.rotation = rotation;
  builder.addNode(std::move(sunNode));

  int camera = builder.addCamera("hologram");
  NodeData cameraNode;
  cameraNode.name = "hologram";
  cameraNode.camera = camera;
  builder.addNode(std::move(cameraNode));
}

cgh::Scene replicateScene(const cgh::Scene& scene, int copies, double spacing) {
  if (copies < 1) throwUsage("replicateScene: at least one copy");
  cgh::Scene out = scene;
  out.nodes.clear();
  out.skins.clear();
  for (cgh::Animation& animation : out.animations) animation.channels.clear();
  const int columns = int(std::ceil(std::sqrt(double(copies))));
  for (int k = 0; k < copies; ++k) {
    cgh::Node root;
    root.name = "copy " + std::to_string(k);
    root.translation = spacing * glm::dvec3(k % columns, k / columns, 0);
    root.local = cgh::composeTrs(root.translation, root.rotation, root.scale);
    root.world = root.local;
    const int rootIndex = int(out.nodes.size());
    out.nodes.push_back(root);
    const int offset = int(out.nodes.size());
    const int skinOffset = int(out.skins.size());
    for (cgh::Node node : scene.nodes) {
      node.parent = node.parent >= 0 ? node.parent + offset : rootIndex;
      if (node.skin >= 0) node.skin += skinOffset;
      out.nodes.push_back(std::move(node));
    }
    for (cgh::Skin skin : scene.skins) {
      for (int& joint : skin.joints) joint += offset;
      out.skins.push_back(std::move(skin));
    }
    for (size_t a = 0; a < scene.animations.size(); ++a)
      for (cgh::AnimationChannel channel : scene.animations[a].channels) {
        if (channel.node >= 0) channel.node += offset;
        out.animations[a].channels.push_back(channel);
      }
  }
  // World transforms of the rest pose, parents first.
  for (cgh::Node& node : out.nodes)
    if (node.parent >= 0) node.world = out.nodes[size_t(node.parent)].world * node.local;
  return out;
}

}  // namespace holocast::cgh

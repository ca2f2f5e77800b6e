// cgh/scene_builder.h: what GltfBuilder writes, read back with tinygltf directly (not with
// holocast's importer, so that the two check each other), and the geometry helpers.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/gtc/quaternion.hpp>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "holocast/cgh/scene_builder.h"

#include "holocast/cgh/tiny_gltf_include.h"

#include "holocast/cgh/error.h"

namespace holocast::cgh {
namespace {

namespace fs = std::filesystem;

// A file name in the system temp directory, removed afterwards.
class TempFile {
 public:
  explicit TempFile(const std::string& extension) {
    static int counter = 0;
    const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = (fs::temp_directory_path() /
             ("holocast-" + std::string(test->name()) + "-" + std::to_string(::getpid()) + "-" +
              std::to_string(counter++) + extension))
                .string();
  }
  ~TempFile() {
    std::error_code ignored;
    fs::remove(path_, ignored);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

tinygltf::Model load(const std::string& path) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string error, warning;
  bool ok = loader.LoadASCIIFromFile(&model, &error, &warning, path);
  EXPECT_TRUE(ok) << error;
  EXPECT_EQ(error, "");
  EXPECT_EQ(warning, "");
  return model;
}

tinygltf::Model writeAndLoad(const GltfBuilder& builder, const std::string& path) {
  builder.write(path);
  return load(path);
}

const unsigned char* accessorData(const tinygltf::Model& model, int accessorIndex) {
  const tinygltf::Accessor& accessor = model.accessors.at(accessorIndex);
  const tinygltf::BufferView& view = model.bufferViews.at(accessor.bufferView);
  return model.buffers.at(view.buffer).data.data() + view.byteOffset + accessor.byteOffset;
}

std::vector<glm::vec3> readVec3(const tinygltf::Model& model, int accessorIndex) {
  const tinygltf::Accessor& accessor = model.accessors.at(accessorIndex);
  EXPECT_EQ(accessor.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  EXPECT_EQ(accessor.type, TINYGLTF_TYPE_VEC3);
  std::vector<glm::vec3> values(accessor.count);
  std::memcpy(values.data(), accessorData(model, accessorIndex), accessor.count * 12);
  return values;
}

std::vector<uint32_t> readIndices(const tinygltf::Model& model, int accessorIndex) {
  const tinygltf::Accessor& accessor = model.accessors.at(accessorIndex);
  const unsigned char* data = accessorData(model, accessorIndex);
  std::vector<uint32_t> indices(accessor.count);
  for (size_t i = 0; i < accessor.count; ++i) {
    switch (accessor.componentType) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        indices[i] = data[i];
        break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t value;
        std::memcpy(&value, data + 2 * i, 2);
        indices[i] = value;
        break;
      }
      default:
        std::memcpy(&indices[i], data + 4 * i, 4);
        break;
    }
  }
  return indices;
}

const tinygltf::Node& nodeNamed(const tinygltf::Model& model, const std::string& name) {
  for (const tinygltf::Node& node : model.nodes) {
    if (node.name == name) return node;
  }
  ADD_FAILURE() << "no node named " << name;
  static const tinygltf::Node none;
  return none;
}

glm::dquat nodeRotation(const tinygltf::Node& node) {
  if (node.rotation.empty()) return glm::dquat(1, 0, 0, 0);
  return glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
}

glm::dvec3 nodeTranslation(const tinygltf::Node& node) {
  if (node.translation.empty()) return glm::dvec3(0);
  return glm::dvec3(node.translation[0], node.translation[1], node.translation[2]);
}

// Counts each undirected edge; also checks that each directed edge occurs once, which for a
// closed surface means the triangles are consistently wound.
void expectClosedAndConsistentlyWound(const MeshData& mesh) {
  std::map<std::pair<uint32_t, uint32_t>, int> undirected, directed;
  ASSERT_EQ(mesh.indices.size() % 3, 0u);
  for (size_t t = 0; t < mesh.indices.size(); t += 3) {
    for (int corner = 0; corner < 3; ++corner) {
      uint32_t a = mesh.indices[t + corner], b = mesh.indices[t + (corner + 1) % 3];
      ++undirected[std::minmax(a, b)];
      ++directed[{a, b}];
    }
  }
  for (const auto& [edge, count] : undirected) {
    EXPECT_EQ(count, 2) << mesh.name << ": edge " << edge.first << "-" << edge.second;
  }
  for (const auto& [edge, count] : directed) {
    EXPECT_EQ(count, 1) << mesh.name << ": directed edge " << edge.first << "-" << edge.second;
  }
}

// Sum over triangles of the signed tetrahedron volumes with the origin: positive when the
// triangles wind counter-clockwise seen from outside.
double signedVolume(const MeshData& mesh) {
  double volume = 0;
  for (size_t t = 0; t < mesh.indices.size(); t += 3) {
    glm::dvec3 a = mesh.positions[mesh.indices[t]], b = mesh.positions[mesh.indices[t + 1]],
               c = mesh.positions[mesh.indices[t + 2]];
    volume += glm::dot(a, glm::cross(b, c)) / 6;
  }
  return volume;
}

template <typename Call>
ErrorKind errorKind(Call call) {
  try {
    call();
  } catch (const Error& error) {
    return error.kind();
  }
  ADD_FAILURE() << "no holocast::Error thrown";
  return ErrorKind::Internal;
}

TEST(PyramidsScene, HasTwoPyramidMeshesWithOneGrayWhiteMaterial) {
  TempFile file(".gltf");
  GltfBuilder builder;
  buildPyramidsScene(builder);
  tinygltf::Model model = writeAndLoad(builder, file.path());
  ASSERT_EQ(model.meshes.size(), 2u);
  ASSERT_EQ(model.materials.size(), 1u);
  const auto& pbr = model.materials[0].pbrMetallicRoughness;
  EXPECT_EQ(pbr.baseColorFactor, (std::vector<double>{0.9, 0.9, 0.9, 1.0}));
  EXPECT_EQ(pbr.metallicFactor, 0.0);
  for (const tinygltf::Mesh& mesh : model.meshes) {
    ASSERT_EQ(mesh.primitives.size(), 1u);
    EXPECT_EQ(mesh.primitives[0].mode, TINYGLTF_MODE_TRIANGLES);
    EXPECT_EQ(mesh.primitives[0].material, 0);
    EXPECT_EQ(mesh.primitives[0].attributes.count("NORMAL"), 0u);  // flat: geometric normals
    EXPECT_EQ(model.accessors[mesh.primitives[0].indices].count, 18u);
  }
  EXPECT_EQ(model.scenes.size(), 1u);
  EXPECT_EQ(model.defaultScene, 0);
  EXPECT_EQ(model.scenes[0].nodes.size(), model.nodes.size());
}

struct PyramidPlacement {
  const char* node;
  double base, height, centreX, baseZ;
};

TEST(PyramidsScene, PyramidsStandWhereThePaperPutsThemApexTowardTheHologram) {
  TempFile file(".gltf");
  GltfBuilder builder;
  buildPyramidsScene(builder);
  tinygltf::Model model = writeAndLoad(builder, file.path());
  const PyramidPlacement expected[] = {
      {"front_pyramid", 0.008, 0.006, -0.002, -0.125},
      {"back_pyramid", 0.010, 0.008, 0.0025, -0.175},
  };
  for (const PyramidPlacement& pyramid : expected) {
    const tinygltf::Node& node = nodeNamed(model, pyramid.node);
    ASSERT_GE(node.mesh, 0);
    EXPECT_TRUE(node.rotation.empty() && node.scale.empty() && node.matrix.empty());
    glm::dvec3 offset = nodeTranslation(node);
    std::vector<glm::vec3> positions =
        readVec3(model, model.meshes[node.mesh].primitives[0].attributes.at("POSITION"));
    ASSERT_EQ(positions.size(), 5u);
    glm::dvec3 minimum(1e9), maximum(-1e9);
    for (const glm::vec3& p : positions) {
      minimum = glm::min(minimum, glm::dvec3(p) + offset);
      maximum = glm::max(maximum, glm::dvec3(p) + offset);
    }
    const double tolerance = 1e-9;  // float storage of millimetre coordinates
    EXPECT_NEAR(minimum.z, pyramid.baseZ, tolerance) << pyramid.node;
    EXPECT_NEAR(maximum.z, pyramid.baseZ + pyramid.height, tolerance) << pyramid.node;
    EXPECT_NEAR(minimum.x, pyramid.centreX - pyramid.base / 2, tolerance) << pyramid.node;
    EXPECT_NEAR(maximum.x, pyramid.centreX + pyramid.base / 2, tolerance) << pyramid.node;
    EXPECT_NEAR(minimum.y, -pyramid.base / 2, tolerance) << pyramid.node;
    EXPECT_NEAR(maximum.y, pyramid.base / 2, tolerance) << pyramid.node;
    // The apex is the one vertex off the base plane, above the base's centre.
    int apexCount = 0;
    for (const glm::vec3& p : positions) {
      glm::dvec3 world = glm::dvec3(p) + offset;
      if (std::abs(world.z - pyramid.baseZ) > tolerance) {
        ++apexCount;
        EXPECT_NEAR(world.x, pyramid.centreX, tolerance);
        EXPECT_NEAR(world.y, 0, tolerance);
        EXPECT_NEAR(world.z, pyramid.baseZ + pyramid.height, tolerance);
      }
    }
    EXPECT_EQ(apexCount, 1) << pyramid.node;
    // The accessor bounds that glTF requires match the data.
    const tinygltf::Accessor& accessor =
        model.accessors[model.meshes[node.mesh].primitives[0].attributes.at("POSITION")];
    EXPECT_NEAR(accessor.maxValues[2], pyramid.height, 1e-9);
    EXPECT_EQ(accessor.minValues[2], 0.0);
  }
  // Front apex at -119 mm, back apex at -167 mm.
  EXPECT_NEAR(nodeTranslation(nodeNamed(model, "front_pyramid")).z + 0.006, -0.119, 1e-12);
  EXPECT_NEAR(nodeTranslation(nodeNamed(model, "back_pyramid")).z + 0.008, -0.167, 1e-12);
}

TEST(PyramidsScene, SunIsADirectionalLightShiningFromTheUpperLeftFront) {
  TempFile file(".gltf");
  GltfBuilder builder;
  buildPyramidsScene(builder);
  tinygltf::Model model = writeAndLoad(builder, file.path());
  ASSERT_EQ(model.lights.size(), 1u);
  EXPECT_EQ(model.lights[0].name, "sun");
  EXPECT_EQ(model.lights[0].type, "directional");
  EXPECT_EQ(model.lights[0].intensity, 1.0);
  EXPECT_EQ(model.lights[0].color, (std::vector<double>{1, 1, 1}));
  EXPECT_NE(
      std::find(model.extensionsUsed.begin(), model.extensionsUsed.end(), "KHR_lights_punctual"),
      model.extensionsUsed.end());

  const tinygltf::Node& sun = nodeNamed(model, "sun");
  ASSERT_EQ(sun.extensions.count("KHR_lights_punctual"), 1u);
  const tinygltf::Value& extension = sun.extensions.at("KHR_lights_punctual");
  ASSERT_TRUE(extension.Has("light"));
  EXPECT_EQ(extension.Get("light").GetNumberAsInt(), 0);

  ASSERT_EQ(sun.rotation.size(), 4u);
  glm::dquat rotation = nodeRotation(sun);
  EXPECT_NEAR(glm::length(rotation), 1.0, 1e-15);
  // KHR_lights_punctual: a directional light shines along its node's local -Z.
  glm::dvec3 shines = rotation * glm::dvec3(0, 0, -1);
  glm::dvec3 expected = glm::normalize(glm::dvec3(1, -1, -1));
  EXPECT_NEAR(shines.x, expected.x, 1e-12);
  EXPECT_NEAR(shines.y, expected.y, 1e-12);
  EXPECT_NEAR(shines.z, expected.z, 1e-12);
  // So it lights faces turned toward the viewer (+z), the left (-x) and up (+y).
  EXPECT_GT(glm::dot(-shines, glm::dvec3(-1, 1, 1)), 0.99);
}

TEST(PyramidsScene, HologramCameraSitsAtTheOriginUnrotated) {
  TempFile file(".gltf");
  GltfBuilder builder;
  buildPyramidsScene(builder);
  tinygltf::Model model = writeAndLoad(builder, file.path());
  ASSERT_EQ(model.cameras.size(), 1u);
  EXPECT_EQ(model.cameras[0].name, "hologram");
  EXPECT_EQ(model.cameras[0].type, "perspective");
  EXPECT_EQ(model.cameras[0].perspective.yfov, 0.7);
  EXPECT_EQ(model.cameras[0].perspective.znear, 0.001);
  EXPECT_GT(model.cameras[0].perspective.zfar, model.cameras[0].perspective.znear);
  const tinygltf::Node& camera = nodeNamed(model, "hologram");
  EXPECT_EQ(camera.camera, 0);
  EXPECT_EQ(nodeTranslation(camera), glm::dvec3(0));
  EXPECT_EQ(nodeRotation(camera), glm::dquat(1, 0, 0, 0));
  EXPECT_TRUE(camera.scale.empty() && camera.matrix.empty());
}

#ifndef HOLOCAST_SOURCE_DIR
#error "tests/CMakeLists.txt defines HOLOCAST_SOURCE_DIR: the tests compare against committed files"
#endif

TEST(PyramidsScene, CommittedSampleFileIsWhatMakePyramidsWrites) {
  const std::string committed = std::string(HOLOCAST_SOURCE_DIR) + "/samples/scenes/pyramids.gltf";
  ASSERT_TRUE(fs::exists(committed)) << committed << " is part of the repository";
  TempFile file(".gltf");
  GltfBuilder builder;
  buildPyramidsScene(builder);
  builder.write(file.path());
  auto slurp = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(slurp(file.path()), slurp(committed))
      << "regenerate with ./build/make_pyramids samples/scenes/pyramids.gltf";
}

TEST(MakePyramid, IsClosedOutwardWoundAndApexUp) {
  MeshData pyramid = makePyramid("p", 0.008, 0.006);
  ASSERT_EQ(pyramid.positions.size(), 5u);
  EXPECT_EQ(pyramid.indices.size(), 18u);
  EXPECT_TRUE(pyramid.normals.empty());
  expectClosedAndConsistentlyWound(pyramid);
  // base² · height / 3, to the float precision of the stored vertices
  EXPECT_NEAR(signedVolume(pyramid), 0.008 * 0.008 * 0.006 / 3, 1e-6 * 0.008 * 0.008 * 0.006);
  EXPECT_EQ(pyramid.positions[4], glm::vec3(0, 0, 0.006f));
}

TEST(MakeQuad, TexcoordOriginIsTheTopLeftCornerAndFacesPlusZ) {
  MeshData quad = makeQuad("q", 0.04, 0.02);
  ASSERT_EQ(quad.positions.size(), 4u);
  ASSERT_EQ(quad.texcoords.size(), 4u);
  ASSERT_EQ(quad.normals.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    const glm::vec2 uv = quad.texcoords[i];
    const glm::vec3 p = quad.positions[i];
    // u grows with x, v grows downward (-y): texel row 0 is the top of the quad.
    EXPECT_FLOAT_EQ(p.x, (uv.x - 0.5f) * 0.04f) << i;
    EXPECT_FLOAT_EQ(p.y, (0.5f - uv.y) * 0.02f) << i;
    EXPECT_EQ(p.z, 0.0f);
    EXPECT_EQ(quad.normals[i], glm::vec3(0, 0, 1));
    if (uv == glm::vec2(0, 0)) {
      EXPECT_EQ(p, glm::vec3(-0.02f, 0.01f, 0));
    }
  }
  for (size_t t = 0; t < quad.indices.size(); t += 3) {
    glm::vec3 a = quad.positions[quad.indices[t]], b = quad.positions[quad.indices[t + 1]],
              c = quad.positions[quad.indices[t + 2]];
    EXPECT_GT(glm::cross(b - a, c - a).z, 0) << "triangle " << t / 3 << " faces -z";
  }
}

TEST(MakeIcosphere, IsClosedEveryEdgeSharedByExactlyTwoTriangles) {
  for (int subdivisions = 0; subdivisions <= 3; ++subdivisions) {
    MeshData sphere = makeIcosphere("s", 0.01, subdivisions);
    size_t faces = 20u << (2 * subdivisions);
    EXPECT_EQ(sphere.indices.size(), 3 * faces);
    EXPECT_EQ(sphere.positions.size(), 10 * (faces / 20) + 2);  // Euler: V = F/2 + 2
    expectClosedAndConsistentlyWound(sphere);
    EXPECT_GT(signedVolume(sphere), 0) << "wound inward";
    for (size_t i = 0; i < sphere.positions.size(); ++i) {
      EXPECT_NEAR(glm::length(sphere.positions[i]), 0.01f, 1e-8f);
      EXPECT_NEAR(glm::dot(sphere.normals[i], glm::normalize(sphere.positions[i])), 1.0f, 1e-6f);
    }
  }
  EXPECT_EQ(errorKind([] { makeIcosphere("s", 1, -1); }), ErrorKind::Internal);
}

TEST(GltfBuilder, WritesEachIndexComponentTypeAndTheIndicesRoundTrip) {
  TempFile file(".gltf");
  GltfBuilder builder;
  const std::pair<int, int> sizes[] = {{1, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE},
                                       {2, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                                       {4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT}};
  for (auto [bytes, type] : sizes) {
    MeshData mesh = makePyramid("pyramid" + std::to_string(bytes), 1, 1);
    mesh.indexComponentBytes = bytes;
    NodeData node;
    node.mesh = builder.addMesh(mesh);
    builder.addNode(node);
  }
  tinygltf::Model model = writeAndLoad(builder, file.path());
  ASSERT_EQ(model.meshes.size(), 3u);
  const std::vector<uint32_t> expected = makePyramid("p", 1, 1).indices;
  for (size_t m = 0; m < 3; ++m) {
    int accessor = model.meshes[m].primitives[0].indices;
    EXPECT_EQ(model.accessors[accessor].componentType, sizes[m].second);
    EXPECT_EQ(readIndices(model, accessor), expected);
    // glTF: an accessor's offset is a multiple of its component size.
    int view = model.accessors[accessor].bufferView;
    EXPECT_EQ(model.bufferViews[view].byteOffset % 4, 0u);
  }
}

TEST(GltfBuilder, RefusesIndicesThatDoNotFitOrPointPastTheVertices) {
  GltfBuilder builder;
  MeshData big;
  big.positions.assign(300, glm::vec3(0));
  big.indices = {0, 1, 255};
  big.indexComponentBytes = 1;  // 255 is the restart value of 1-byte indices
  EXPECT_EQ(errorKind([&] { builder.addMesh(big); }), ErrorKind::Internal);
  big.indexComponentBytes = 2;
  builder.addMesh(big);
  MeshData past = makePyramid("p", 1, 1);
  past.indices[0] = 5;
  EXPECT_EQ(errorKind([&] { builder.addMesh(past); }), ErrorKind::Internal);
  MeshData odd = makePyramid("p", 1, 1);
  odd.indexComponentBytes = 3;
  EXPECT_EQ(errorKind([&] { builder.addMesh(odd); }), ErrorKind::Internal);
  EXPECT_EQ(errorKind([&] { builder.addMesh(MeshData{}); }), ErrorKind::Internal);
}

TEST(GltfBuilder, EmbedsTexturesAsPngDataUrisThatDecodeToTheSamePixels) {
  TempFile file(".gltf");
  GltfBuilder builder;
  TextureData texture;
  texture.name = "checker";
  texture.width = 3;
  texture.height = 2;
  for (int i = 0; i < 6; ++i) {
    texture.rgba.insert(texture.rgba.end(), {uint8_t(40 * i), uint8_t(255 - 40 * i), 7, 255});
  }
  texture.nearest = true;
  texture.clampToEdge = true;
  int textureIndex = builder.addTexture(texture);
  int material = builder.addMaterial({.name = "textured", .texture = textureIndex});
  MeshData quad = makeQuad("quad", 0.03, 0.02);
  quad.material = material;
  NodeData node;
  node.mesh = builder.addMesh(quad);
  builder.addNode(node);
  builder.write(file.path());

  std::ifstream in(file.path());
  nlohmann::json json = nlohmann::json::parse(in);
  ASSERT_EQ(json["images"].size(), 1u);
  EXPECT_EQ(json["images"][0]["uri"].get<std::string>().rfind("data:image/png;base64,", 0), 0u);
  EXPECT_FALSE(json["images"][0].contains("bufferView"));

  tinygltf::Model model = load(file.path());
  ASSERT_EQ(model.images.size(), 1u);
  EXPECT_EQ(model.images[0].width, 3);
  EXPECT_EQ(model.images[0].height, 2);
  EXPECT_EQ(model.images[0].component, 4);
  EXPECT_EQ(model.images[0].image, texture.rgba);  // row 0 stays the top row
  ASSERT_EQ(model.samplers.size(), 1u);
  EXPECT_EQ(model.samplers[0].magFilter, TINYGLTF_TEXTURE_FILTER_NEAREST);
  EXPECT_EQ(model.samplers[0].wrapS, TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE);
  EXPECT_EQ(model.samplers[0].wrapT, TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE);
  EXPECT_EQ(model.materials[0].pbrMetallicRoughness.baseColorTexture.index, 0);
  EXPECT_EQ(model.meshes[0].primitives[0].attributes.count("TEXCOORD_0"), 1u);
  EXPECT_EQ(model.meshes[0].primitives[0].attributes.count("NORMAL"), 1u);
}

TEST(GltfBuilder, WritesPointLightsWithRangeAndChildNodesOutsideTheSceneList) {
  TempFile file(".gltf");
  GltfBuilder builder;
  int lamp = builder.addLight(
      {.name = "lamp", .point = true, .color = {1, 0.5, 0.25}, .intensity = 2, .range = 0.5});
  NodeData child;
  child.name = "lamp";
  child.light = lamp;
  child.translation = {0, 0.1, -0.05};
  int childIndex = builder.addNode(child, false);
  NodeData parent;
  parent.name = "rig";
  parent.scale = {2, 2, 2};
  parent.children = {childIndex};
  int parentIndex = builder.addNode(parent);
  tinygltf::Model model = writeAndLoad(builder, file.path());
  ASSERT_EQ(model.lights.size(), 1u);
  EXPECT_EQ(model.lights[0].type, "point");
  EXPECT_EQ(model.lights[0].range, 0.5);
  EXPECT_EQ(model.lights[0].intensity, 2.0);
  EXPECT_EQ(model.lights[0].color, (std::vector<double>{1, 0.5, 0.25}));
  EXPECT_EQ(model.scenes[0].nodes, std::vector<int>{parentIndex});
  EXPECT_EQ(model.nodes[parentIndex].children, std::vector<int>{childIndex});
  EXPECT_EQ(model.nodes[parentIndex].scale, (std::vector<double>{2, 2, 2}));
  EXPECT_EQ(model.nodes[childIndex].translation, (std::vector<double>{0, 0.1, -0.05}));
  EXPECT_TRUE(model.buffers.empty());  // no mesh, no buffer (glTF needs byteLength >= 1)
}

TEST(GltfBuilder, RefusesDanglingReferences) {
  {
    GltfBuilder builder;
    NodeData node;
    node.mesh = 0;
    builder.addNode(node);
    EXPECT_EQ(errorKind([&] { builder.write("/nonexistent/never.gltf"); }), ErrorKind::Internal);
  }
  {
    GltfBuilder builder;
    NodeData node;
    node.children = {3};
    builder.addNode(node);
    EXPECT_EQ(errorKind([&] { builder.write("/nonexistent/never.gltf"); }), ErrorKind::Internal);
  }
}

TEST(GltfBuilder, WritingIntoAMissingDirectoryIsAnInputError) {
  GltfBuilder builder;
  buildPyramidsScene(builder);
  const std::string path =
      (fs::temp_directory_path() / ("holocast-missing-" + std::to_string(::getpid())) / "a.gltf")
          .string();
  EXPECT_EQ(errorKind([&] { builder.write(path); }), ErrorKind::Input);
  EXPECT_FALSE(fs::exists(fs::path(path).parent_path()));
}

}  // namespace
}  // namespace holocast::cgh

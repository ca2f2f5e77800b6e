// cgh/gltf_import.h and cgh/scene_geometry.h: glTF files written by the tests themselves
// (JSON with base64 data URIs), each checking one behaviour against a hand-computed answer.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/glm.hpp>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "holocast/anim/scene_posing.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/gltf_import.h"
#include "holocast/cgh/scene_geometry.h"
#include "tests/gltf_bytes.h"

namespace holocast::cgh {

using anim::buildSceneGeometry;
using anim::PlacementOptions;
namespace {

using holocast::test::base64;

using nlohmann::json;

constexpr int kByte = 5121;   // UNSIGNED_BYTE
constexpr int kShort = 5123;  // UNSIGNED_SHORT
constexpr int kInt = 5125;    // UNSIGNED_INT
constexpr int kFloat = 5126;

// --- writing test files --------------------------------------------------------------------------

// A folder per test process, removed at exit; files are named after the running test.
class TempFolder : public ::testing::Environment {
 public:
  static std::filesystem::path path() {
    static const std::filesystem::path dir = [] {
      auto d = std::filesystem::temp_directory_path() /
               ("holocast-gltf-import-" + std::to_string(::getpid()));
      std::filesystem::create_directories(d);
      return d;
    }();
    return dir;
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(path(), ec);
  }
};
[[maybe_unused]] ::testing::Environment* const kTempFolder =
    ::testing::AddGlobalTestEnvironment(new TempFolder);

std::string writeFile(const std::string& suffix, const std::string& bytes) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "." + info->name() + suffix;
  std::string path = (TempFolder::path() / name).string();
  std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
  return path;
}

template <typename T>
std::vector<uint8_t> bytesOf(const std::vector<T>& values) {
  std::vector<uint8_t> bytes(values.size() * sizeof(T));
  if (!bytes.empty()) std::memcpy(bytes.data(), values.data(), bytes.size());
  return bytes;
}

// A glTF document under construction: JSON plus one binary buffer.
class TestGltf {
 public:
  json doc = {{"asset", {{"version", "2.0"}}}};
  std::vector<uint8_t> bin;

  // Appends bytes (4-byte aligned) as a new bufferView.
  int view(const std::vector<uint8_t>& bytes, int byteStride = 0) {
    while (bin.size() % 4) bin.push_back(0);
    json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes.size()}};
    if (byteStride) v["byteStride"] = byteStride;
    bin.insert(bin.end(), bytes.begin(), bytes.end());
    return push("bufferViews", v);
  }
  int accessor(int bufferView, int componentType, size_t count, const std::string& type,
               json extra = json::object()) {
    json a = {{"componentType", componentType}, {"count", count}, {"type", type}};
    if (bufferView >= 0) a["bufferView"] = bufferView;
    a.update(extra);
    return push("accessors", a);
  }
  int positions(const std::vector<glm::vec3>& p) {
    return accessor(view(bytesOf(p)), kFloat, p.size(), "VEC3");
  }
  int normals(const std::vector<glm::vec3>& n) { return positions(n); }
  template <typename T>
  int indices(const std::vector<T>& i, int componentType) {
    return accessor(view(bytesOf(i)), componentType, i.size(), "SCALAR");
  }
  int mesh(const std::string& name, json primitives) {
    json m = {{"primitives", primitives}};
    if (!name.empty()) m["name"] = name;
    return push("meshes", m);
  }
  int node(json n) { return push("nodes", n); }
  void scene(std::vector<int> roots) {
    doc["scenes"] = json::array({{{"nodes", roots}}});
    doc["scene"] = 0;
  }
  int push(const char* array, json value) {
    doc[array].push_back(std::move(value));
    return int(doc[array].size()) - 1;
  }

  std::string gltf() const {
    json d = doc;
    if (!bin.empty())
      d["buffers"] =
          json::array({{{"byteLength", bin.size()},
                        {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
    return d.dump();
  }
  // The same document as a .glb: the buffer in the BIN chunk (spec §4.4).
  std::string glb() const {
    json d = doc;
    if (!bin.empty()) d["buffers"] = json::array({{{"byteLength", bin.size()}}});
    std::string text = d.dump();
    while (text.size() % 4) text += ' ';
    std::vector<uint8_t> data = bin;
    while (data.size() % 4) data.push_back(0);
    std::string out;
    auto u32 = [&](uint32_t v) {
      for (int i = 0; i < 4; ++i) out += char(v >> (8 * i));
    };
    out += "glTF";
    u32(2);
    u32(uint32_t(12 + 8 + text.size() + (data.empty() ? 0 : 8 + data.size())));
    u32(uint32_t(text.size()));
    u32(0x4E4F534A);
    out += text;
    if (!data.empty()) {
      u32(uint32_t(data.size()));
      u32(0x004E4942);
      out.append(reinterpret_cast<const char*>(data.data()), data.size());
    }
    return out;
  }
  std::string write() const { return writeFile(".gltf", gltf()); }
};

// One triangle in the z = 0 plane, one node, one scene.
TestGltf oneTriangle() {
  TestGltf g;
  int p = g.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  g.mesh("Triangle", json::array({{{"attributes", {{"POSITION", p}}}}}));
  g.scene({g.node({{"mesh", 0}})});
  return g;
}

// The message of the holocast::Error (of `kind`) that `f` throws; checks it is one line that
// starts with `prefix`.
template <typename F>
std::string errorOf(F f, const std::string& prefix, ErrorKind kind = ErrorKind::Input) {
  try {
    f();
  } catch (const Error& e) {
    std::string message = e.what();
    EXPECT_EQ(int(e.kind()), int(kind)) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_EQ(message.rfind(prefix, 0), 0u) << message;
    return message;
  }
  ADD_FAILURE() << "no holocast::Error thrown";
  return {};
}

std::string importError(const std::string& path) {
  return errorOf([&] { importGltf(path); }, path + ": ");
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A PNG (8 or 16 bits per channel, 1-4 channels) with a stored (uncompressed) zlib stream, so
// the test controls every sample, including 16-bit ones that stb_image_write cannot write.
std::vector<uint8_t> png(int width, int height, int channels, int bits,
                         const std::vector<uint16_t>& samples) {
  auto crc32 = [](const std::vector<uint8_t>& data, size_t from) {
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = from; i < data.size(); ++i) {
      c ^= data[i];
      for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xFFFFFFFFu;
  };
  std::vector<uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  auto be32 = [](std::vector<uint8_t>& v, uint32_t x) {
    for (int i = 3; i >= 0; --i) v.push_back(uint8_t(x >> (8 * i)));
  };
  auto chunk = [&](const char* type, const std::vector<uint8_t>& data) {
    be32(out, uint32_t(data.size()));
    size_t start = out.size();
    out.insert(out.end(), type, type + 4);
    out.insert(out.end(), data.begin(), data.end());
    std::vector<uint8_t> body(out.begin() + long(start), out.end());
    be32(out, crc32(body, 0));
  };
  static const uint8_t kColourType[5] = {0, 0, 4, 2, 6};
  std::vector<uint8_t> header;
  be32(header, uint32_t(width));
  be32(header, uint32_t(height));
  header.insert(header.end(), {uint8_t(bits), kColourType[channels], 0, 0, 0});
  chunk("IHDR", header);
  std::vector<uint8_t> raw;
  size_t s = 0;
  for (int y = 0; y < height; ++y) {
    raw.push_back(0);  // filter: none
    for (int x = 0; x < width * channels; ++x, ++s) {
      if (bits == 16) raw.push_back(uint8_t(samples[s] >> 8));
      raw.push_back(uint8_t(samples[s]));
    }
  }
  std::vector<uint8_t> z = {0x78,
                            0x01,
                            0x01,
                            uint8_t(raw.size()),
                            uint8_t(raw.size() >> 8),
                            uint8_t(~raw.size()),
                            uint8_t(~raw.size() >> 8)};
  z.insert(z.end(), raw.begin(), raw.end());
  uint32_t a = 1, b = 0;
  for (uint8_t byte : raw) a = (a + byte) % 65521, b = (b + a) % 65521;
  be32(z, (b << 16) | a);
  chunk("IDAT", z);
  chunk("IEND", {});
  return out;
}

// A textured triangle whose material samples `image` through a sampler.
TestGltf texturedTriangle(const std::vector<uint8_t>& image, json sampler = json::object()) {
  TestGltf g;
  int p = g.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  std::vector<float> uv = {0, 0, 1, 0, 0, 1};
  int t = g.accessor(g.view(bytesOf(uv)), kFloat, 3, "VEC2");
  g.mesh("Quad",
         json::array({{{"attributes", {{"POSITION", p}, {"TEXCOORD_0", t}}}, {"material", 0}}}));
  g.push("materials",
         {{"name", "Painted"}, {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
  json texture = {{"source", 0}, {"name", "Checker"}};
  if (!sampler.empty()) {
    g.push("samplers", sampler);
    texture["sampler"] = 0;
  }
  g.push("textures", texture);
  g.push("images", {{"uri", "data:image/png;base64," + base64(image)}});
  g.scene({g.node({{"mesh", 0}})});
  return g;
}

double srgbEotf(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }

void expectNear(const glm::dvec3& actual, const glm::dvec3& expected, double tolerance) {
  EXPECT_NEAR(actual.x, expected.x, tolerance);
  EXPECT_NEAR(actual.y, expected.y, tolerance);
  EXPECT_NEAR(actual.z, expected.z, tolerance);
}

// --- meshes --------------------------------------------------------------------------------------

TEST(GltfImport, ReadsUnsignedByteShortAndIntIndices) {
  TestGltf g;
  int p = g.positions({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}});
  int i8 = g.indices(std::vector<uint8_t>{0, 1, 2, 0, 2, 3}, kByte);
  int i16 = g.indices(std::vector<uint16_t>{3, 2, 0, 2, 1, 0}, kShort);
  int i32 = g.indices(std::vector<uint32_t>{1, 2, 3, 3, 0, 1}, kInt);
  g.mesh("Quads", json::array({{{"attributes", {{"POSITION", p}}}, {"indices", i8}},
                               {{"attributes", {{"POSITION", p}}}, {"indices", i16}},
                               {{"attributes", {{"POSITION", p}}}, {"indices", i32}}}));
  g.scene({g.node({{"mesh", 0}})});
  Scene scene = importGltf(g.write());
  ASSERT_EQ(scene.meshes.size(), 1u);
  const Mesh& mesh = scene.meshes[0];
  EXPECT_EQ(mesh.name, "Quads");
  ASSERT_EQ(mesh.primitives.size(), 3u);
  EXPECT_EQ(mesh.primitives[0].indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(mesh.primitives[1].indices, (std::vector<uint32_t>{3, 2, 0, 2, 1, 0}));
  EXPECT_EQ(mesh.primitives[2].indices, (std::vector<uint32_t>{1, 2, 3, 3, 0, 1}));
  EXPECT_EQ(mesh.primitives[0].positions[2], glm::vec3(1, 1, 0));
  EXPECT_TRUE(mesh.primitives[0].normals.empty());
  EXPECT_EQ(mesh.primitives[0].material, -1);
}

TEST(GltfImport, NumbersTheVerticesOfANonIndexedPrimitive) {
  Scene scene = importGltf(oneTriangle().write());
  ASSERT_EQ(scene.meshes[0].primitives.size(), 1u);
  EXPECT_EQ(scene.meshes[0].primitives[0].indices, (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_TRUE(scene.warnings.empty());
}

TEST(GltfImport, ConvertsTriangleStripsAndFansToLists) {
  TestGltf g;
  int p = g.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 2, 0}});
  int i = g.indices(std::vector<uint16_t>{4, 3, 2, 1, 0}, kShort);
  g.mesh("", json::array({{{"attributes", {{"POSITION", p}}}, {"mode", 5}},
                          {{"attributes", {{"POSITION", p}}}, {"mode", 6}},
                          {{"attributes", {{"POSITION", p}}}, {"mode", 5}, {"indices", i}}}));
  g.scene({g.node({{"mesh", 0}})});
  Scene scene = importGltf(g.write());
  const auto& primitives = scene.meshes[0].primitives;
  ASSERT_EQ(primitives.size(), 3u);
  // Strip (spec §3.7.2.1): {v_i, v_{i+1+i%2}, v_{i+2-i%2}}.
  EXPECT_EQ(primitives[0].indices, (std::vector<uint32_t>{0, 1, 2, 1, 3, 2, 2, 3, 4}));
  // Fan: {v_{i+1}, v_{i+2}, v_0}.
  EXPECT_EQ(primitives[1].indices, (std::vector<uint32_t>{1, 2, 0, 2, 3, 0, 3, 4, 0}));
  // An indexed strip goes through the index list.
  EXPECT_EQ(primitives[2].indices, (std::vector<uint32_t>{4, 3, 2, 3, 1, 2, 2, 1, 0}));
}

TEST(GltfImport, SkipsLinePrimitivesWithAWarningNamingMeshAndPrimitive) {
  TestGltf g;
  int p = g.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  g.mesh("Cube", json::array({{{"attributes", {{"POSITION", p}}}},
                              {{"attributes", {{"POSITION", p}}}, {"mode", 1}},
                              {{"attributes", {{"POSITION", p}}}, {"mode", 0}}}));
  g.scene({g.node({{"mesh", 0}})});
  Scene scene = importGltf(g.write());
  EXPECT_EQ(scene.meshes[0].primitives.size(), 1u);
  ASSERT_EQ(scene.warnings.size(), 2u);
  EXPECT_EQ(scene.warnings[0], "mesh 'Cube' primitive 1: mode LINES not supported, skipped");
  EXPECT_EQ(scene.warnings[1], "mesh 'Cube' primitive 2: mode POINTS not supported, skipped");
}

TEST(GltfImport, DropsVerticesLeftOverFromWholeTrianglesWithAWarning) {
  TestGltf g;
  int p = g.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}});
  g.mesh("Ragged",
         json::array({{{"attributes", {{"POSITION", p}}}}, {{"attributes", json::object()}}}));
  g.scene({g.node({{"mesh", 0}})});
  Scene scene = importGltf(g.write());
  ASSERT_EQ(scene.meshes[0].primitives.size(), 1u);
  EXPECT_EQ(scene.meshes[0].primitives[0].indices, (std::vector<uint32_t>{0, 1, 2}));
  ASSERT_EQ(scene.warnings.size(), 2u);
  EXPECT_EQ(scene.warnings[0],
            "mesh 'Ragged' primitive 0: 4 vertices are not a whole number of triangles; the last 1 "
            "dropped");
  EXPECT_EQ(scene.warnings[1], "mesh 'Ragged' primitive 1: no POSITION attribute, skipped");
}

TEST(GltfImport, ReadsIntegersWrittenAsFloats) {
  TestGltf g = oneTriangle();
  std::string text = g.gltf();
  for (const char* field : {"\"count\":3", "\"componentType\":5126", "\"mesh\":0"}) {
    size_t at = text.find(field);
    ASSERT_NE(at, std::string::npos) << field;
    text.insert(at + std::strlen(field), ".0");
  }
  Scene scene = importGltf(writeFile(".gltf", text));
  EXPECT_EQ(scene.meshes[0].primitives[0].positions.size(), 3u);
}

TEST(GltfImport, HonoursTheDefaultScene) {
  TestGltf g = oneTriangle();
  g.doc["scenes"].push_back({{"nodes", {g.node({{"name", "Other"}})}}});
  g.doc["scene"] = 1;
  Scene scene = importGltf(g.write());
  ASSERT_EQ(scene.nodes.size(), 1u);
  EXPECT_EQ(scene.nodes[0].name, "Other");
  g.doc["scene"] = 2;
  EXPECT_TRUE(contains(importError(g.write()), "scene: 2 is not an index into scenes (2 scenes)"));
}

// --- buffers -------------------------------------------------------------------------------------

TEST(GltfImport, ReadsExternalAndPercentEncodedBuffers) {
  TestGltf g = oneTriangle();
  std::string text = g.gltf();
  std::string bin(g.bin.begin(), g.bin.end());
  writeFile(" data.bin", bin);
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string uri = std::string(info->test_suite_name()) + "." + info->name() + "%20data.bin";
  json doc = json::parse(text);
  doc["buffers"][0]["uri"] = uri;
  // An unused buffer that cannot be read is no error.
  doc["buffers"].push_back({{"byteLength", 8}, {"uri", "missing.bin"}});
  Scene scene = importGltf(writeFile(".gltf", doc.dump()));
  EXPECT_EQ(scene.meshes[0].primitives[0].positions[2], glm::vec3(0, 1, 0));

  // RFC 2397 data URIs need not be base64: %-escaped bytes.
  std::string escaped;
  for (unsigned char c : bin) {
    char hex[4];
    std::snprintf(hex, sizeof hex, "%%%02X", c);
    escaped += hex;
  }
  doc["buffers"][0]["uri"] = "data:application/octet-stream," + escaped;
  EXPECT_EQ(importGltf(writeFile(".gltf", doc.dump())).meshes[0].primitives[0].positions[1],
            glm::vec3(1, 0, 0));
}

TEST(GltfImport, RefusesAUsedBufferThatCannotBeHad) {
  TestGltf g = oneTriangle();
  json doc = json::parse(g.gltf());
  doc["buffers"][0].erase("uri");
  EXPECT_TRUE(contains(importError(writeFile(".gltf", doc.dump())),
                       "bufferViews[0]: buffers[0]: has no uri"));
  doc["buffers"][0]["uri"] = "https://example.com/triangle.bin";
  EXPECT_TRUE(contains(
      importError(writeFile(".gltf", doc.dump())),
      "buffers[0]: URI 'https://example.com/triangle.bin' is not a relative reference to a file"));
  doc["buffers"][0]["uri"] = "missing.bin";
  EXPECT_TRUE(contains(importError(writeFile(".gltf", doc.dump())),
                       "buffers[0]: cannot read URI 'missing.bin': No such file or directory"));
  doc["buffers"][0]["uri"] = "data:application/octet-stream;base64,AAAA";
  EXPECT_TRUE(contains(importError(writeFile(".gltf", doc.dump())),
                       "buffers[0]: holds 3 bytes, byteLength says 36"));
}

TEST(GltfImport, DecodesSparseAccessorsOverABufferAndOverZeros) {
  TestGltf g;
  int base = g.view(bytesOf(std::vector<glm::vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}));
  int sparseIndices = g.view(bytesOf(std::vector<uint16_t>{2, 0}));
  int sparseValues = g.view(bytesOf(std::vector<glm::vec3>{{0, 5, 0}, {-1, -1, 0}}));
  json sparse = {{"count", 1},
                 {"indices", {{"bufferView", sparseIndices}, {"componentType", kShort}}},
                 {"values", {{"bufferView", sparseValues}}}};
  int p = g.accessor(base, kFloat, 3, "VEC3", {{"sparse", sparse}});
  json sparse2 = sparse;
  sparse2["count"] = 2;
  int zeros = g.accessor(-1, kFloat, 3, "VEC3", {{"sparse", sparse2}});
  g.mesh("", json::array(
                 {{{"attributes", {{"POSITION", p}}}}, {{"attributes", {{"POSITION", zeros}}}}}));
  g.scene({g.node({{"mesh", 0}})});
  Scene scene = importGltf(g.write());
  const auto& primitives = scene.meshes[0].primitives;
  EXPECT_EQ(primitives[0].positions, (std::vector<glm::vec3>{{0, 0, 0}, {1, 0, 0}, {0, 5, 0}}));
  EXPECT_EQ(primitives[1].positions, (std::vector<glm::vec3>{{-1, -1, 0}, {0, 0, 0}, {0, 5, 0}}));
}

TEST(GltfImport, ReadsInterleavedAttributesThroughByteStride) {
  TestGltf g;
  // position, normal interleaved: 24-byte stride.
  std::vector<float> interleaved = {0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 1};
  int v = g.view(bytesOf(interleaved), 24);
  int p = g.accessor(v, kFloat, 3, "VEC3");
  int n = g.accessor(v, kFloat, 3, "VEC3", {{"byteOffset", 12}});
  g.mesh("", json::array({{{"attributes", {{"POSITION", p}, {"NORMAL", n}}}}}));
  g.scene({g.node({{"mesh", 0}})});
  Scene scene = importGltf(g.write());
  const Primitive& primitive = scene.meshes[0].primitives[0];
  EXPECT_EQ(primitive.positions, (std::vector<glm::vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}));
  EXPECT_EQ(primitive.normals, (std::vector<glm::vec3>(3, glm::vec3(0, 0, 1))));
}

TEST(GltfImport, ReadsNormalizedUnsignedShortTexcoords) {
  TestGltf g = texturedTriangle(png(1, 1, 3, 8, {255, 255, 255}));
  std::vector<uint16_t> uv = {0, 0, 65535, 0, 0, 32768};
  g.doc["accessors"][1] = {{"bufferView", g.view(bytesOf(uv))},
                           {"componentType", kShort},
                           {"normalized", true},
                           {"count", 3},
                           {"type", "VEC2"}};
  Scene scene = importGltf(g.write());
  const Primitive& primitive = scene.meshes[0].primitives[0];
  ASSERT_EQ(primitive.texcoords.size(), 3u);
  EXPECT_EQ(primitive.texcoords[1], glm::vec2(1, 0));
  EXPECT_EQ(primitive.texcoords[2].y, float(32768.0 / 65535.0));
}

// --- nodes ---------------------------------------------------------------------------------------

TEST(GltfImport, ComposesTrsAndMatrixTransformsParentsFirst) {
  TestGltf g = oneTriangle();
  g.doc.erase("nodes");
  // The child comes first in the file; Scene::nodes must still put the parent first.
  int child = g.node(
      {{"name", "Child"},
       {"mesh", 0},
       {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 6, 7, 1}}});  // translate (5, 6, 7)
  const double h = std::sqrt(0.5);
  int parent = g.node({{"name", "Parent"},
                       {"children", {child}},
                       {"translation", {1, 2, 3}},
                       {"rotation", {0, 0, h, h}},  // 90° about +Z
                       {"scale", {2, 2, 2}}});
  g.scene({parent});
  Scene scene = importGltf(g.write());
  ASSERT_EQ(scene.nodes.size(), 2u);
  EXPECT_EQ(scene.nodes[0].name, "Parent");
  EXPECT_EQ(scene.nodes[0].gltfIndex, 1);
  EXPECT_EQ(scene.nodes[1].parent, 0);
  EXPECT_EQ(scene.nodes[1].gltfIndex, 0);
  // Parent: x' = T + 2 R_z(90°) x, so (5, 6, 7) goes to (1, 2, 3) + 2 (-6, 5, 7) = (-11, 12, 17).
  const glm::dmat4& world = scene.nodes[1].world;
  expectNear(glm::dvec3(world[3]), {-11, 12, 17}, 1e-12);
  expectNear(glm::dvec3(world[0]), {0, 2, 0}, 1e-12);
  expectNear(glm::dvec3(world[1]), {-2, 0, 0}, 1e-12);
  expectNear(glm::dvec3(world[2]), {0, 0, 2}, 1e-12);
  // And the flattened triangle: vertex (1, 0, 0) lands at (-11, 12, 17) + (0, 2, 0).
  SceneGeometry geometry = buildSceneGeometry(scene, {});
  ASSERT_EQ(geometry.triangleCount(), 1u);
  expectNear(geometry.position[1], {-11, 14, 17}, 1e-12);
  // The rest pose stays object space, in hologram-frame units: times the node's uniform scale 2.
  EXPECT_EQ(geometry.restPosition[1], glm::vec3(2, 0, 0));
}

TEST(GltfImport, TakesAllRootNodesWhenTheFileHasNoScenes) {
  TestGltf g = oneTriangle();
  g.doc.erase("scenes");
  g.doc.erase("scene");
  g.node({{"mesh", 0}, {"children", {2}}});
  g.node({{"name", "Grandchild"}});
  Scene scene = importGltf(g.write());
  ASSERT_EQ(scene.nodes.size(), 3u);
  EXPECT_EQ(scene.nodes[2].name, "Grandchild");
  EXPECT_EQ(scene.nodes[2].parent, 1);
}

TEST(GltfImport, RefusesANodeReachedTwiceOrACycle) {
  TestGltf twice = oneTriangle();
  twice.doc["nodes"].push_back({{"name", "Shared"}});
  twice.doc["nodes"][0]["children"] = {1};
  twice.scene({0, 1});
  EXPECT_TRUE(contains(importError(twice.write()), "nodes[1] ('Shared'): is reached twice"));

  TestGltf cycle = oneTriangle();
  cycle.doc["nodes"].push_back({{"name", "Loop"}, {"children", {0}}});
  cycle.doc["nodes"][0]["children"] = {1};
  EXPECT_TRUE(contains(importError(cycle.write()), "nodes[0]: is its own ancestor"));
}

TEST(GltfImport, RefusesNonFiniteTransforms) {
  TestGltf g = oneTriangle();
  g.doc["nodes"][0]["scale"] = {1, 1e308, 1};
  g.doc["nodes"][0]["children"] = {1};
  g.node({{"scale", {1, 1e308, 1}}});  // finite locally, infinite in the world
  EXPECT_TRUE(contains(importError(g.write()), "nodes[1]: its world transform is not finite"));
}

// --- malformed files -----------------------------------------------------------------------------

TEST(GltfImport, RefusesMissingEmptyAndNonJsonFiles) {
  std::string missing = (TempFolder::path() / "no-such-file.gltf").string();
  EXPECT_TRUE(contains(importError(missing), "No such file or directory"));
  EXPECT_TRUE(contains(importError(writeFile(".gltf", "")), "empty"));
  EXPECT_TRUE(
      contains(importError(writeFile(".gltf", "this is not JSON at all")), "not valid JSON"));
  EXPECT_TRUE(contains(importError(writeFile(".gltf", "[1, 2, 3]")), "the JSON is not an object"));
  EXPECT_TRUE(
      contains(importError(writeFile(
                   ".gltf", "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [{\"mesh\": \"x\"}")),
               "not valid JSON"));
  importError(TempFolder::path().string());  // a directory
  // Broken bytes that the JSON parser quotes come back as printable text on one line.
  std::string broken =
      importError(writeFile(".gltf", "{\"asset\": {\"version\": \"2.0\xff\x01\n\"}}"));
  EXPECT_EQ(broken.find('\xff'), std::string::npos) << broken;
  EXPECT_EQ(broken.find('\x01'), std::string::npos) << broken;
}

TEST(GltfImport, RefusesJsonNestedDeeperThanTheParserCanRecurse) {
  TestGltf g = oneTriangle();
  std::string text = g.gltf();
  text.insert(1, "\"extras\": " + std::string(100000, '[') + std::string(100000, ']') + ",");
  EXPECT_TRUE(contains(importError(writeFile(".gltf", text)), "nested deeper"));
}

TEST(GltfImport, ChoosesBinaryByMagicBytesNotByExtension) {
  TestGltf g = oneTriangle();
  Scene scene = importGltf(writeFile(".gltf", g.glb()));
  EXPECT_EQ(scene.meshes[0].primitives[0].positions[1], glm::vec3(1, 0, 0));
  Scene text = importGltf(writeFile(".glb", g.gltf()));
  EXPECT_EQ(text.meshes[0].primitives.size(), 1u);
}

TEST(GltfImport, RefusesEveryTruncationOfAGlb) {
  std::string glb = oneTriangle().glb();
  ASSERT_NO_THROW(importGltf(writeFile(".glb", glb)));
  for (size_t length = 0; length < glb.size(); ++length) {
    SCOPED_TRACE(length);
    importError(writeFile(".glb", glb.substr(0, length)));
  }
}

TEST(GltfImport, RefusesAGlbChunkThatRunsPastTheFile) {
  std::string glb = oneTriangle().glb();
  uint32_t jsonLength;
  std::memcpy(&jsonLength, &glb[12], 4);
  size_t binHeader = 20 + jsonLength;
  uint32_t binLength;
  std::memcpy(&binLength, &glb[binHeader], 4);
  binLength += 4;  // within the 8 bytes that tinygltf 2.7 forgets to count
  std::memcpy(&glb[binHeader], &binLength, 4);
  EXPECT_TRUE(contains(importError(writeFile(".glb", glb)), "truncated .glb: chunk 1"));
}

TEST(GltfImport, RefusesAnAccessorOutsideItsBufferView) {
  TestGltf g = oneTriangle();
  g.doc["accessors"][0]["count"] = 4;
  std::string message = importError(g.write());
  EXPECT_TRUE(contains(message,
                       "meshes[0].primitives[0].attributes.POSITION: accessors[0]: elements exceed "
                       "bufferViews[0] (needs 48 bytes, has 36)"))
      << message;

  TestGltf offset = oneTriangle();
  offset.doc["accessors"][0]["byteOffset"] = 4;
  EXPECT_TRUE(contains(importError(offset.write()), "needs 40 bytes, has 36"));

  TestGltf huge = oneTriangle();
  huge.doc["accessors"][0]["count"] = 1ull << 62;
  EXPECT_TRUE(contains(importError(huge.write()), "more than 2^64"));
}

TEST(GltfImport, RefusesABufferViewOutsideItsBuffer) {
  TestGltf g = oneTriangle();
  g.doc["bufferViews"][0]["byteLength"] = 40;
  EXPECT_TRUE(contains(importError(g.write()),
                       "bufferViews[0]: range exceeds buffers[0] (needs 40 bytes, has 36)"));
}

TEST(GltfImport, RefusesAByteStrideSmallerThanTheElement) {
  TestGltf g = oneTriangle();
  g.doc["bufferViews"][0]["byteStride"] = 8;
  EXPECT_TRUE(contains(importError(g.write()), "byteStride 8 is less than the element size 12"));
}

TEST(GltfImport, RefusesAnIndexOutOfRange) {
  TestGltf g;
  int p = g.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  int i = g.indices(std::vector<uint16_t>{0, 1, 3}, kShort);
  g.mesh("", json::array({{{"attributes", {{"POSITION", p}}}, {"indices", i}}}));
  g.scene({g.node({{"mesh", 0}})});
  EXPECT_TRUE(contains(
      importError(g.write()),
      "meshes[0].primitives[0].indices: index 3 at element 2 is out of range (3 vertices)"));
}

TEST(GltfImport, RefusesASparseIndexOutOfRange) {
  TestGltf g = oneTriangle();
  int indices = g.view(bytesOf(std::vector<uint8_t>{3, 0, 0, 0}));
  int values = g.view(bytesOf(std::vector<glm::vec3>{{0, 0, 0}}));
  g.doc["accessors"][0]["sparse"] = {
      {"count", 1},
      {"indices", {{"bufferView", indices}, {"componentType", kByte}}},
      {"values", {{"bufferView", values}}}};
  EXPECT_TRUE(
      contains(importError(g.write()), "sparse.indices: index 3 at element 0 is out of range"));
}

TEST(GltfImport, RefusesWrongAccessorTypes) {
  TestGltf g = oneTriangle();
  g.doc["accessors"][0]["type"] = "VEC2";
  g.doc["accessors"][0]["count"] = 4;
  EXPECT_TRUE(contains(importError(g.write()), "accessors[0]: must be VEC3 float, is VEC2 float"));

  TestGltf indices = oneTriangle();
  int i = indices.accessor(indices.view(bytesOf(std::vector<float>{0, 1, 2})), kFloat, 3, "SCALAR");
  indices.doc["meshes"][0]["primitives"][0]["indices"] = i;
  EXPECT_TRUE(contains(importError(indices.write()),
                       "must be SCALAR unsigned byte, unsigned short or unsigned int"));
}

TEST(GltfImport, RefusesNonFinitePositionsAndNormals) {
  TestGltf g;
  int p = g.positions({{0, 0, 0}, {std::numeric_limits<float>::quiet_NaN(), 0, 0}, {0, 1, 0}});
  g.mesh("", json::array({{{"attributes", {{"POSITION", p}}}}}));
  g.scene({g.node({{"mesh", 0}})});
  EXPECT_TRUE(
      contains(importError(g.write()), "POSITION: accessors[0]: element 1 is not finite (nan)"));

  TestGltf n = oneTriangle();
  int normal = n.normals({{0, 0, 1}, {0, 0, 1}, {0, 0, std::numeric_limits<float>::infinity()}});
  n.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = normal;
  EXPECT_TRUE(
      contains(importError(n.write()), "NORMAL: accessors[1]: element 2 is not finite (inf)"));
}

TEST(GltfImport, RefusesUnknownRequiredExtensionsAndWarnsOfUnknownUsedOnes) {
  TestGltf g = oneTriangle();
  g.doc["extensionsUsed"] = {"EXT_foo", "KHR_lights_punctual"};
  g.doc["extensionsRequired"] = {"KHR_lights_punctual", "EXT_foo"};
  std::string path = g.write();
  EXPECT_EQ(importError(path), path + ": extension 'EXT_foo' is required but not supported");

  g.doc["extensionsRequired"] = {"KHR_lights_punctual"};
  Scene scene = importGltf(g.write());
  ASSERT_EQ(scene.warnings.size(), 1u);
  EXPECT_EQ(scene.warnings[0], "extension 'EXT_foo' is not supported: unknown to holocast: what "
                               "it adds to the file is left out");
  // A known one says what the hologram would have shown with it, once however often it is used.
  g.doc["extensionsUsed"] = {"KHR_materials_unlit", "KHR_mesh_quantization"};
  g.doc["materials"] = {{{"extensions", {{"KHR_materials_unlit", json::object()}}}},
                        {{"extensions", {{"KHR_materials_unlit", json::object()}}}}};
  scene = importGltf(g.write());
  ASSERT_EQ(scene.warnings.size(), 1u);
  EXPECT_EQ(scene.warnings[0], "extension 'KHR_materials_unlit' is not supported: the material "
                               "would be unlit; holocast shades it by spec §3");
}

TEST(GltfImport, RefusesGltfVersionsOtherThan2) {
  TestGltf g = oneTriangle();
  g.doc["asset"]["version"] = "1.0";
  EXPECT_TRUE(contains(importError(g.write()), "asset.version: glTF 1.0 is not supported"));
  g.doc["asset"]["version"] = "2.1";
  EXPECT_NO_THROW(importGltf(g.write()));
  g.doc["asset"]["minVersion"] = "2.1";
  EXPECT_TRUE(contains(importError(g.write()), "asset.minVersion"));
}

// --- materials and textures ----------------------------------------------------------------------

TEST(GltfImport, DecodesSrgbTexelsToLinearWithTheExactEotf) {
  // 2x1 RGB: codes 0, 10 (linear segment), 11 (power segment) | 128, 200, 255.
  TestGltf g = texturedTriangle(png(2, 1, 3, 8, {0, 10, 11, 128, 200, 255}),
                                {{"magFilter", 9728}, {"wrapS", 33071}, {"wrapT", 33648}});
  Scene scene = importGltf(g.write());
  ASSERT_EQ(scene.textures.size(), 1u);
  const Texture& t = scene.textures[0];
  EXPECT_EQ(t.name, "Checker");
  ASSERT_EQ(t.width, 2);
  ASSERT_EQ(t.height, 1);
  const int codes[6] = {0, 10, 11, 128, 200, 255};
  for (int i = 0; i < 6; ++i)
    EXPECT_EQ(t.linearRgb[size_t(i)], float(srgbEotf(codes[i] / 255.0))) << codes[i];
  EXPECT_EQ(t.linearRgb[0], 0.0f);
  EXPECT_FLOAT_EQ(t.linearRgb[1], 10 / 255.0 / 12.92);
  EXPECT_FLOAT_EQ(t.linearRgb[3], 0.21586050011389926f);  // the textbook value of sRGB 128
  EXPECT_EQ(t.linearRgb[5], 1.0f);
  EXPECT_TRUE(t.nearest);
  EXPECT_EQ(t.wrapS, TextureWrap::ClampToEdge);
  EXPECT_EQ(t.wrapT, TextureWrap::MirroredRepeat);
  EXPECT_EQ(scene.materials[0].baseColorTexture, 0);
  EXPECT_EQ(scene.meshes[0].primitives[0].texcoords[1], glm::vec2(1, 0));
}

TEST(GltfImport, DecodesGreyAndSixteenBitTextures) {
  // Grey + alpha, 8 bits: every channel gets the grey value; alpha is dropped.
  Scene grey = importGltf(texturedTriangle(png(1, 2, 2, 8, {128, 7, 255, 0})).write());
  const Texture& g = grey.textures[0];
  ASSERT_EQ(g.linearRgb.size(), 6u);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(g.linearRgb[size_t(c)], float(srgbEotf(128 / 255.0)));
    EXPECT_EQ(g.linearRgb[size_t(3 + c)], 1.0f);
  }
  // 16-bit RGB: each code over 65535.
  Scene deep = importGltf(texturedTriangle(png(1, 1, 3, 16, {0, 1000, 40000})).write());
  const Texture& d = deep.textures[0];
  EXPECT_EQ(d.linearRgb[0], 0.0f);
  EXPECT_EQ(d.linearRgb[1], float(srgbEotf(1000 / 65535.0)));
  EXPECT_EQ(d.linearRgb[2], float(srgbEotf(40000 / 65535.0)));
  EXPECT_FALSE(d.nearest);
  EXPECT_EQ(d.wrapS, TextureWrap::Repeat);
}

TEST(GltfImport, RefusesABaseColorTextureWhoseImageCannotBeDecoded) {
  std::vector<uint8_t> broken = png(2, 2, 3, 8, std::vector<uint16_t>(12, 9));
  broken.resize(40);  // cut inside IDAT
  std::string message = importError(texturedTriangle(broken).write());
  EXPECT_TRUE(contains(message, "textures[0] ('Checker'): images[0]: cannot be decoded"))
      << message;

  // A chunk that states more bytes than follow is refused before stb_image allocates them.
  std::vector<uint8_t> overrun = png(2, 2, 3, 8, std::vector<uint16_t>(12, 9));
  const size_t idat = 8 + 25;  // the IDAT chunk, after the signature and IHDR
  overrun[idat] = 0x7f;
  message = importError(texturedTriangle(overrun).write());
  EXPECT_TRUE(contains(message, "images[0]: cannot be decoded: truncated PNG (chunk IDAT"))
      << message;

  TestGltf gif = texturedTriangle({'G', 'I', 'F', '8', '9', 'a', 0, 0});
  gif.doc["images"][0]["uri"] =
      "data:image/gif;base64," + base64({'G', 'I', 'F', '8', '9', 'a', 0, 0});
  EXPECT_TRUE(contains(importError(gif.write()), "is neither PNG nor JPEG"));

  TestGltf missing = texturedTriangle(png(1, 1, 3, 8, {1, 2, 3}));
  missing.doc["images"][0]["uri"] = "no-such-image.png";
  EXPECT_TRUE(
      contains(importError(missing.write()),
               "images[0]: cannot read URI 'no-such-image.png': No such file or directory"));
}

TEST(GltfImport, DecodesAnImageStoredInABufferViewOfAGlb) {
  std::vector<uint8_t> image = png(1, 1, 3, 8, {255, 128, 0});
  TestGltf g = texturedTriangle(image);
  g.doc["images"][0] = {{"bufferView", g.view(image)}, {"mimeType", "image/png"}};
  Scene scene = importGltf(writeFile(".glb", g.glb()));
  ASSERT_EQ(scene.textures[0].width, 1);
  EXPECT_EQ(scene.textures[0].linearRgb[1], float(srgbEotf(128 / 255.0)));

  g.doc["bufferViews"][size_t(g.doc["images"][0]["bufferView"])]["byteLength"] = 4096;
  std::string message = importError(writeFile(".glb", g.glb()));
  EXPECT_TRUE(contains(
      message, "textures[0] ('Checker'): images[0]: bufferViews[2]: range exceeds buffers[0]"))
      << message;
}

TEST(GltfImport, KeepsMaterialFactorsAndWarnsOfAMissingTexcoordSet) {
  TestGltf g = texturedTriangle(png(1, 1, 3, 8, {1, 2, 3}));
  g.doc["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = {0.5, 0.25, 1, 1};
  g.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["texCoord"] = 1;
  Scene scene = importGltf(g.write());
  EXPECT_EQ(scene.materials[0].baseColorFactor, glm::dvec4(0.5, 0.25, 1, 1));
  EXPECT_EQ(scene.materials[0].texCoord, 1);
  EXPECT_TRUE(scene.meshes[0].primitives[0].texcoords.empty());
  ASSERT_EQ(scene.warnings.size(), 1u);
  EXPECT_EQ(
      scene.warnings[0],
      "mesh 'Quad' primitive 0: no TEXCOORD_1 for the base colour texture of material 'Painted'; "
      "the primitive has no texture coordinates");
}

TEST(GltfImport, AppliesTheBaseColourTextureTransformToTheTexcoords) {
  TestGltf g = texturedTriangle(png(1, 1, 3, 8, {1, 2, 3}));
  g.doc["extensionsUsed"] = {"KHR_texture_transform"};
  g.doc["extensionsRequired"] = {"KHR_texture_transform"};
  const double rotation = 0.3;
  g.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["extensions"] = {
      {"KHR_texture_transform",
       {{"offset", {0.25, -0.5}}, {"rotation", rotation}, {"scale", {2, 3}}}}};
  Scene scene = importGltf(g.write());
  EXPECT_TRUE(scene.warnings.empty()) << scene.warnings[0];
  // uv' = T(offset) · R(rotation) · S(scale) · uv with R's rows [cos, sin], [-sin, cos].
  const double c = std::cos(rotation), s = std::sin(rotation);
  const std::vector<glm::vec2>& uv = scene.meshes[0].primitives[0].texcoords;
  ASSERT_EQ(uv.size(), 3u);
  EXPECT_EQ(uv[0], glm::vec2(0.25f, -0.5f));                              // (0, 0)
  EXPECT_EQ(uv[1], glm::vec2(float(2 * c + 0.25), float(-2 * s - 0.5)));  // (1, 0)
  EXPECT_EQ(uv[2], glm::vec2(float(3 * s + 0.25), float(3 * c - 0.5)));   // (0, 1)

  // A quarter turn takes (1, 0) to (0, -1): the rotation's sense, as the extension's sample model.
  g.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["extensions"] = {
      {"KHR_texture_transform", {{"rotation", std::acos(0.0)}}}};
  Scene turned = importGltf(g.write());
  EXPECT_NEAR(turned.meshes[0].primitives[0].texcoords[1].x, 0, 1e-7);
  EXPECT_EQ(turned.meshes[0].primitives[0].texcoords[1].y, -1.0f);
  EXPECT_EQ(turned.meshes[0].primitives[0].texcoords[2].x, 1.0f);
}

TEST(GltfImport, TextureTransformTexCoordChoosesTheSetAndBadValuesAreRefused) {
  TestGltf g = texturedTriangle(png(1, 1, 3, 8, {1, 2, 3}));
  std::vector<float> second = {0.5f, 0.5f, 0.75f, 0.5f, 0.5f, 0.25f};
  g.doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_1"] =
      g.accessor(g.view(bytesOf(second)), kFloat, 3, "VEC2");
  json& info = g.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"];
  info["extensions"] = {{"KHR_texture_transform", {{"texCoord", 1}, {"offset", {1, 0}}}}};
  Scene scene = importGltf(g.write());
  EXPECT_EQ(scene.materials[0].texCoord, 1);
  const std::vector<glm::vec2>& uv = scene.meshes[0].primitives[0].texcoords;
  ASSERT_EQ(uv.size(), 3u);
  EXPECT_EQ(uv[0], glm::vec2(1.5f, 0.5f));
  EXPECT_EQ(uv[1], glm::vec2(1.75f, 0.5f));
  EXPECT_EQ(uv[2], glm::vec2(1.5f, 0.25f));

  const std::string at =
      "materials[0].pbrMetallicRoughness.baseColorTexture.extensions.KHR_texture_transform";
  info["extensions"] = {{"KHR_texture_transform", {{"offset", {1}}}}};
  EXPECT_TRUE(contains(importError(g.write()), at + ".offset: is not an array of 2 numbers"));
  info["extensions"] = {{"KHR_texture_transform", {{"rotation", "left"}}}};
  EXPECT_TRUE(contains(importError(g.write()), at + ".rotation: is not a finite number"));
  info["extensions"] = {{"KHR_texture_transform", {{"texCoord", -1}}}};
  EXPECT_TRUE(contains(importError(g.write()), at + ".texCoord: is not a TEXCOORD set"));
}

TEST(GltfImport, ReadsEmissiveFactorAndStrength) {
  TestGltf g = oneTriangle();
  g.doc["extensionsUsed"] = {"KHR_materials_emissive_strength"};
  g.push("materials",
         {{"name", "Glow"},
          {"emissiveFactor", {0.5, 0.25, 1}},
          {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4}}}}}});
  g.push("materials", {{"name", "Matte"}});
  Scene scene = importGltf(g.write());
  EXPECT_TRUE(scene.warnings.empty()) << scene.warnings[0];
  ASSERT_EQ(scene.materials.size(), 2u);
  EXPECT_EQ(scene.materials[0].emissiveFactor, glm::dvec3(0.5, 0.25, 1));
  EXPECT_EQ(scene.materials[0].emissiveStrength, 4);
  EXPECT_EQ(scene.materials[1].emissiveFactor, glm::dvec3(0.0));
  EXPECT_EQ(scene.materials[1].emissiveStrength, 1);

  json& glow = g.doc["materials"][0];
  glow["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"] = -1;
  EXPECT_TRUE(contains(importError(g.write()),
                       "materials[0].extensions.KHR_materials_emissive_strength.emissiveStrength: "
                       "is not a non-negative number"));
  glow["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"] = 4;
  glow["emissiveFactor"] = {0.5, -0.25, 1};
  EXPECT_TRUE(
      contains(importError(g.write()), "materials[0].emissiveFactor: has a negative component"));
}

TEST(GltfImport, AnEmissiveTextureIsWarnedOfAndTheMaterialDoesNotEmit) {
  TestGltf g = texturedTriangle(png(1, 1, 3, 8, {1, 2, 3}));
  g.doc["materials"][0]["emissiveFactor"] = {1, 1, 1};
  g.doc["materials"][0]["emissiveTexture"] = {{"index", 0}};
  Scene scene = importGltf(g.write());
  ASSERT_EQ(scene.warnings.size(), 1u);
  EXPECT_EQ(
      scene.warnings[0],
      "material 'Painted': emissiveTexture not supported; the material's emission is left out");
  EXPECT_EQ(scene.materials[0].emissiveFactor, glm::dvec3(0.0));
  EXPECT_EQ(scene.materials[0].baseColorTexture, 0);  // the base colour is still textured
}

// --- lights --------------------------------------------------------------------------------------

TEST(GltfImport, AttachesDirectionalPointAndSpotLightsAndSkipsUnknownTypes) {
  TestGltf g = oneTriangle();
  g.doc["extensionsUsed"] = {"KHR_lights_punctual"};
  g.doc["extensions"]["KHR_lights_punctual"]["lights"] = {
      {{"name", "Sun"}, {"type", "directional"}, {"color", {1, 0.5, 0.25}}, {"intensity", 3}},
      {{"name", "Bulb"}, {"type", "point"}, {"intensity", 10}, {"range", 5}},
      {{"name", "Lamp"},
       {"type", "spot"},
       {"intensity", 2},
       {"range", 4},
       {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.5}}}},
      {{"name", "Plain"}, {"type", "spot"}, {"spot", json::object()}},
      {{"name", "x"}, {"type", "area"}}};
  const double h = std::sqrt(0.5);
  auto lightNode = [&](int light, json extra) {
    extra["extensions"] = {{"KHR_lights_punctual", {{"light", light}}}};
    return g.node(extra);
  };
  int sun = lightNode(0, {{"rotation", {-h, 0, 0, h}}});  // -90° about X: shines along -Y
  int bulb = lightNode(1, {{"translation", {0, 1, -2}}});
  // -90° about X, at (1, 2, 3): the spot shines along -Y from there.
  int lamp = lightNode(2, {{"translation", {1, 2, 3}}, {"rotation", {-h, 0, 0, h}}});
  int plain = lightNode(3, json::object());
  int area = lightNode(4, json::object());
  g.scene({0, sun, bulb, lamp, plain, area});
  Scene scene = importGltf(g.write());
  ASSERT_EQ(scene.lights.size(), 4u);
  EXPECT_EQ(scene.lights[0].name, "Sun");
  EXPECT_EQ(scene.lights[0].type, LightType::Directional);
  EXPECT_EQ(scene.lights[1].type, LightType::Point);
  EXPECT_EQ(scene.lights[1].range, 5);
  EXPECT_EQ(scene.lights[2].type, LightType::Spot);
  EXPECT_EQ(scene.lights[2].innerConeAngle, 0.2);
  EXPECT_EQ(scene.lights[2].outerConeAngle, 0.5);
  EXPECT_EQ(scene.lights[2].range, 4);
  EXPECT_EQ(scene.lights[3].type, LightType::Spot);
  EXPECT_EQ(scene.lights[3].innerConeAngle, 0.0);
  EXPECT_NEAR(scene.lights[3].outerConeAngle, std::atan(1.0), 1e-9);  // the default, pi/4
  EXPECT_EQ(scene.nodes[1].light, 0);
  EXPECT_EQ(scene.nodes[2].light, 1);
  EXPECT_EQ(scene.nodes[3].light, 2);
  EXPECT_EQ(scene.nodes[4].light, 3);
  EXPECT_EQ(scene.nodes[5].light, -1);
  ASSERT_EQ(scene.warnings.size(), 1u);  // spot lights import without one
  EXPECT_EQ(scene.warnings[0], "light 'x': type 'area' not supported, skipped");

  SceneGeometry geometry = buildSceneGeometry(scene, {});
  ASSERT_EQ(geometry.lights.size(), 4u);
  EXPECT_EQ(geometry.lights[0].type, LightType::Directional);
  expectNear(geometry.lights[0].towardLight, {0, 1, 0}, 1e-15);
  EXPECT_DOUBLE_EQ(geometry.lights[0].intensity, 3 * (0.2126 + 0.7152 * 0.5 + 0.0722 * 0.25));
  EXPECT_EQ(geometry.lights[1].type, LightType::Point);
  expectNear(geometry.lights[1].position, {0, 1, -2}, 0);
  EXPECT_DOUBLE_EQ(geometry.lights[1].intensity, 10 * (0.2126 + 0.7152 + 0.0722));
  EXPECT_EQ(geometry.lights[1].range, 5);
  const FrameLight& spot = geometry.lights[2];
  EXPECT_EQ(spot.type, LightType::Spot);
  expectNear(spot.position, {1, 2, 3}, 1e-15);
  expectNear(spot.direction, {0, -1, 0}, 1e-15);  // the node's -Z
  EXPECT_DOUBLE_EQ(spot.intensity, 2 * (0.2126 + 0.7152 + 0.0722));
  EXPECT_EQ(spot.range, 4);
  // spec §3: a = 1 / (cos 0.2 - cos 0.5), b = -cos 0.5 · a.
  EXPECT_DOUBLE_EQ(spot.coneScale, 1 / (std::cos(0.2) - std::cos(0.5)));
  EXPECT_DOUBLE_EQ(spot.coneOffset, -std::cos(0.5) / (std::cos(0.2) - std::cos(0.5)));
  expectNear(geometry.lights[3].direction, {0, 0, -1}, 0);
}

TEST(GltfImport, RefusesSpotConeAnglesOutsideTheExtensionsRange) {
  struct Case {
    json spot;
    const char* numbers;
  };
  const Case cases[] = {
      {{{"innerConeAngle", 0.5}, {"outerConeAngle", 0.5}},
       "innerConeAngle 0.5 and outerConeAngle 0.5"},
      {{{"innerConeAngle", 0.6}, {"outerConeAngle", 0.4}},
       "innerConeAngle 0.59999999999999998 and"},
      {{{"innerConeAngle", -0.1}}, "innerConeAngle -0.10000000000000001 and"},
      {{{"outerConeAngle", 2}}, "and outerConeAngle 2 are"},
      {{{"outerConeAngle", 0}}, "innerConeAngle 0 and outerConeAngle 0 are"},
  };
  for (const Case& c : cases) {
    TestGltf g = oneTriangle();
    g.doc["extensions"]["KHR_lights_punctual"]["lights"] = {{{"type", "spot"}, {"spot", c.spot}}};
    const std::string message = importError(g.write());
    SCOPED_TRACE(message);
    EXPECT_TRUE(contains(message, ": extensions.KHR_lights_punctual.lights[0].spot: "));
    EXPECT_TRUE(contains(message, c.numbers));
    EXPECT_TRUE(contains(message, "are not 0 <= inner < outer <= pi/2 (radians)"));
  }
  // pi/2 as a float (an exporter that writes floats) is pi/2.
  TestGltf g = oneTriangle();
  g.doc["extensions"]["KHR_lights_punctual"]["lights"] = {
      {{"type", "spot"}, {"spot", {{"outerConeAngle", double(float(std::acos(0.0)))}}}}};
  Scene scene = importGltf(g.write());
  ASSERT_EQ(scene.lights.size(), 1u);
  EXPECT_EQ(scene.lights[0].outerConeAngle, std::acos(0.0));
}

TEST(SceneGeometry, GivesASceneWithoutLightsOneAlongMinusZ) {
  SceneGeometry geometry = buildSceneGeometry(importGltf(oneTriangle().write()), {});
  ASSERT_EQ(geometry.lights.size(), 1u);
  EXPECT_EQ(geometry.lights[0].type, LightType::Directional);
  EXPECT_EQ(geometry.lights[0].towardLight, glm::dvec3(0, 0, 1));
  EXPECT_EQ(geometry.lights[0].intensity, 1.0);
}

// --- the hologram frame --------------------------------------------------------------------------

// A camera at (1, 2, 3) turned 90° about +Y looks along world -X; the triangle is 4-5 m in front.
TestGltf cameraScene() {
  TestGltf g;
  int p = g.positions({{0, 0, 0}, {0, 1, 1}, {1, 0, 0}});
  g.mesh("", json::array({{{"attributes", {{"POSITION", p}}}}}));
  g.push("cameras", {{"name", "Lens"},
                     {"type", "perspective"},
                     {"perspective", {{"yfov", 0.5}, {"znear", 0.01}}}});
  const double h = std::sqrt(0.5);
  int camera = g.node(
      {{"name", "Eye"}, {"camera", 0}, {"translation", {1, 2, 3}}, {"rotation", {0, h, 0, h}}});
  int mesh = g.node({{"mesh", 0}, {"translation", {-4, 2, 3}}});
  g.scene({camera, mesh});
  return g;
}

TEST(SceneGeometry, ExpressesVerticesInTheOnlyCamerasFrame) {
  Scene scene = importGltf(cameraScene().write());
  ASSERT_EQ(scene.cameras.size(), 1u);
  EXPECT_EQ(scene.cameras[0].name, "Lens");
  EXPECT_TRUE(scene.cameras[0].perspective);
  SceneGeometry geometry = buildSceneGeometry(scene, {});
  ASSERT_EQ(geometry.triangleCount(), 1u);
  // Camera axes in the world: x = (0, 0, -1), y = (0, 1, 0), z = (1, 0, 0); p_h = R^T (p - (1, 2,
  // 3)).
  expectNear(geometry.position[0], {0, 0, -5}, 1e-12);   // world (-4, 2, 3)
  expectNear(geometry.position[1], {-1, 1, -5}, 1e-12);  // world (-4, 3, 4)
  expectNear(geometry.position[2], {0, 0, -4}, 1e-12);   // world (-3, 2, 3)
  // The default light follows the frame: it still shines along the hologram's -Z.
  EXPECT_EQ(geometry.lights[0].towardLight, glm::dvec3(0, 0, 1));
}

TEST(SceneGeometry, FindsTheCameraByNodeOrCameraNameAndListsThemWhenUnknown) {
  Scene scene = importGltf(cameraScene().write());
  PlacementOptions byNode, byCamera, unknown;
  byNode.cameraName = "Eye";
  byCamera.cameraName = "Lens";
  unknown.cameraName = "Nope";
  expectNear(buildSceneGeometry(scene, byNode).position[0], {0, 0, -5}, 1e-12);
  expectNear(buildSceneGeometry(scene, byCamera).position[0], {0, 0, -5}, 1e-12);
  std::string message =
      errorOf([&] { buildSceneGeometry(scene, unknown); }, "--camera: ", ErrorKind::Usage);
  EXPECT_EQ(message, "--camera: no camera named 'Nope' in " + scene.sourcePath + " (cameras: Eye)");
}

TEST(SceneGeometry, UsesTheIdentityFrameWithTwoCamerasAndNoChoice) {
  TestGltf g = cameraScene();
  g.doc["scenes"][0]["nodes"].push_back(g.node({{"name", "Other"}, {"camera", 0}}));
  SceneGeometry geometry = buildSceneGeometry(importGltf(g.write()), {});
  expectNear(geometry.position[0], {-4, 2, 3}, 0);
}

TEST(SceneGeometry, TransformsNormalsByTheInverseTransposeAndDropsZeroOnes) {
  TestGltf g;
  int p = g.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  const float r = float(std::sqrt(0.5));
  int n = g.normals({{r, r, 0}, {r, r, 0}, {r, r, 0}, {0, 0, 1}, {0, 0, 0}, {0, 0, 1}});
  g.mesh("", json::array({{{"attributes", {{"POSITION", p}, {"NORMAL", n}}}}}));
  g.scene({g.node({{"mesh", 0}, {"scale", {2, 1, 1}}})});
  SceneGeometry geometry = buildSceneGeometry(importGltf(g.write()), {});
  ASSERT_EQ(geometry.triangleCount(), 2u);
  // Stretching x by 2 tilts the normal (1, 1, 0) toward y: (1/2, 1, 0), normalized.
  const double norm = std::sqrt(1.25);
  EXPECT_TRUE(geometry.flags[0] & kTriangleHasNormals);
  expectNear(glm::dvec3(geometry.normal[0]), {0.5 / norm, 1 / norm, 0}, 1e-7);
  EXPECT_FALSE(geometry.flags[1] & kTriangleHasNormals);
  EXPECT_EQ(geometry.normal[3], glm::vec3(0.0f));
  // One phase id per node instance; the default material is appended after the scene's.
  EXPECT_EQ(geometry.phaseId, (std::vector<uint32_t>{0, 0}));
  EXPECT_EQ(geometry.materials.size(), 1u);
  EXPECT_EQ(geometry.material[0], 0u);
  EXPECT_EQ(geometry.materials[0].baseColorFactor, glm::dvec4(1.0));
}

TEST(SceneGeometry, GivesEachNodeInstanceItsOwnPhaseId) {
  TestGltf g = oneTriangle();
  g.scene({0, g.node({{"mesh", 0}, {"translation", {0, 0, -1}}}), g.node({{"name", "Empty"}}),
           g.node({{"mesh", 0}})});
  SceneGeometry geometry = buildSceneGeometry(importGltf(g.write()), {});
  EXPECT_EQ(geometry.phaseId, (std::vector<uint32_t>{0, 1, 2}));
}

TEST(SceneGeometry, RefusesToFlattenMoreTrianglesThanItsLimit) {
  // 2^22 zero vertices (no bufferView) make 1398101 triangles; 49 instances pass 2^26.
  TestGltf g;
  int p = g.accessor(-1, kFloat, size_t(1) << 22, "VEC3");
  g.mesh("Big", json::array({{{"attributes", {{"POSITION", p}}}}}));
  std::vector<int> roots;
  for (int i = 0; i < 49; ++i) roots.push_back(g.node({{"mesh", 0}}));
  g.scene(roots);
  Scene scene = importGltf(g.write());
  std::string message = errorOf([&] { buildSceneGeometry(scene, {}); }, scene.sourcePath + ": ");
  EXPECT_TRUE(contains(message, "more than holocast's limit of 67108864 triangles")) << message;
}

// --- --fit ---------------------------------------------------------------------------------------

TestGltf box(glm::vec3 lo, glm::vec3 hi) {
  TestGltf g;
  int p = g.positions(
      {lo, {hi.x, lo.y, lo.z}, {lo.x, hi.y, hi.z}, hi, {hi.x, lo.y, hi.z}, {lo.x, hi.y, lo.z}});
  g.mesh("", json::array({{{"attributes", {{"POSITION", p}}}}}));
  g.scene({g.node({{"mesh", 0}})});
  return g;
}

TEST(SceneGeometry, FitCentresTheSceneAtMinusDWithTheStatedLateralSize) {
  Scene scene = importGltf(box({0, 0, 0}, {2, 1, 0.5f}).write());
  PlacementOptions fit;
  fit.fitDistance = 0.5;
  fit.fitHalfAngle = 0.04;
  SceneGeometry geometry = buildSceneGeometry(scene, fit);
  const double lateral = 0.5 * std::tan(0.04) * 0.9;
  expectNear(geometry.bounds.centre(), {0, 0, -0.5}, 1e-15);
  EXPECT_NEAR(0.5 * geometry.bounds.extent().x, lateral, 1e-15);
  EXPECT_NEAR(0.5 * geometry.bounds.extent().y, lateral / 2, 1e-15);
  EXPECT_NEAR(0.5 * geometry.bounds.extent().z, lateral / 4, 1e-15);
}

TEST(SceneGeometry, FitMovesPointLightsWithTheSceneAndKeepsTheirIllumination) {
  TestGltf g = box({0, 0, 0}, {2, 1, 0.5f});
  g.doc["extensions"]["KHR_lights_punctual"]["lights"] = {
      {{"type", "point"}, {"intensity", 2}, {"range", 10}}};
  g.doc["scenes"][0]["nodes"].push_back(g.node(
      {{"translation", {1, 0.5, 3}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}}));
  PlacementOptions fit;
  fit.fitDistance = 0.5;
  fit.fitHalfAngle = 0.04;
  SceneGeometry geometry = buildSceneGeometry(importGltf(g.write()), fit);
  const double s = 0.5 * std::tan(0.04) * 0.9;  // lateral half-size 1 becomes this
  ASSERT_EQ(geometry.lights.size(), 1u);
  // The light sat 2.75 m in front of the box centre (1, 0.5, 0.25).
  expectNear(geometry.lights[0].position, {0, 0, -0.5 + 2.75 * s}, 1e-15);
  EXPECT_NEAR(geometry.lights[0].intensity, 2 * s * s, 1e-18);
  EXPECT_NEAR(geometry.lights[0].range, 10 * s, 1e-15);
}

TEST(SceneGeometry, FitKeepsADeepSceneWithinHalfTheDistance) {
  Scene scene = importGltf(box({0, 0, 0}, {0.1f, 0.1f, 10}).write());
  PlacementOptions fit;
  fit.fitDistance = 0.5;
  fit.fitHalfAngle = 0.04;
  SceneGeometry geometry = buildSceneGeometry(scene, fit);
  expectNear(geometry.bounds.centre(), {0, 0, -0.5}, 1e-15);
  EXPECT_NEAR(0.5 * geometry.bounds.extent().z, 0.25, 1e-15);
  EXPECT_LT(0.5 * geometry.bounds.extent().x, 0.5 * std::tan(0.04) * 0.9);
}

}  // namespace
}  // namespace holocast::cgh

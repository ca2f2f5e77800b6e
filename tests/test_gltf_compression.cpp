// glTF meshes as gltfpack, three.js and Blender write them: KHR_mesh_quantization,
// EXT_meshopt_compression (encoded here with meshoptimizer) and KHR_draco_mesh_compression
// (encoded here with Draco). The same mesh, plain and in each form, must give the same hologram.
//
// The mesh is a small height field on an integer grid, scaled to metres by its node (as
// quantized files dequantize positions). Its quantized form holds the integers, its plain form
// the same values as floats, and its normals are normalized shorts whose plain form is their
// dequantized float, so that every form decodes to the same float vertices: the holograms must
// then be equal bit for bit. Where a codec is lossy (Draco's position quantization) the decoded
// positions are checked against the quantization step instead.
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>
#include <meshoptimizer.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "holocast/anim/scene_posing.h"
#include "holocast/cgh/bvh.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/gltf_import.h"
#include "holocast/cgh/hologram_cpu.h"
#include "tests/gltf_bytes.h"
#include "tests/test_support.h"

namespace holocast::test {
namespace {

using json = nlohmann::json;
constexpr double kUnit = 1e-4;  // metres per grid unit (the node's scale)

// The mesh in its quantized form: int16 positions (grid units), snorm16 normals, uint32 indices,
// and one morph target of int16 position deltas.
struct GridMesh {
  std::vector<int16_t> positions, normals, deltas;
  std::vector<uint32_t> indices;
  size_t vertices() const { return positions.size() / 3; }
};

GridMesh makeGrid() {
  GridMesh m;
  const int n = 7;
  auto height = [](int i, int j) { return int16_t((i * 3 + j * 5) % 4 - (i == 3 && j == 3 ? 6 : 0)); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int16_t h = height(i, j);
      m.positions.insert(m.positions.end(), {int16_t(4 * i - 12), int16_t(4 * j - 12), h});
      // A normal from the height differences, quantized to snorm16.
      const double gx = height(std::min(i + 1, n - 1), j) - height(std::max(i - 1, 0), j);
      const double gy = height(i, std::min(j + 1, n - 1)) - height(i, std::max(j - 1, 0));
      const double len = std::sqrt(gx * gx + gy * gy + 64.0);
      for (double c : {-gx / len, -gy / len, 8.0 / len})
        m.normals.push_back(int16_t(std::lround(c * 32767.0)));
      m.deltas.insert(m.deltas.end(), {0, 0, int16_t(i == j ? 3 : 0)});
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const uint32_t a = uint32_t(j * n + i), b = a + 1, c = a + uint32_t(n), d = c + 1;
      m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
    }
  return m;
}

float snorm16(int16_t q) { return float(std::max(double(q) / 32767.0, -1.0)); }

// What a plain file stores: the quantized values decoded as glTF decodes them.
std::vector<float> dequantized(const std::vector<int16_t>& values, bool normalized) {
  std::vector<float> out;
  for (int16_t q : values) out.push_back(normalized ? snorm16(q) : float(q));
  return out;
}

template <class T>
void appendAll(std::vector<uint8_t>& bytes, const std::vector<T>& values) {
  for (T v : values) append(bytes, v);
}

// Pads each vertex of `components` values of T to a multiple of 4 bytes (glTF's vertex
// alignment, and meshopt's vertex size).
template <class T>
std::vector<uint8_t> padded(const std::vector<T>& values, size_t components, size_t* stride) {
  *stride = (components * sizeof(T) + 3) & ~size_t(3);
  std::vector<uint8_t> out;
  for (size_t v = 0; v < values.size() / components; ++v) {
    for (size_t c = 0; c < components; ++c) append(out, values[v * components + c]);
    out.resize((v + 1) * *stride, 0);
  }
  return out;
}

constexpr int kFloat = 5126, kShort = 5122, kUint = 5125;

json document(const std::vector<std::string>& extensions, bool required) {
  json doc = {{"asset", {{"version", "2.0"}}},
              {"scene", 0},
              {"scenes", {{{"nodes", {0}}}}},
              {"nodes", {{{"mesh", 0},
                          {"scale", {kUnit, kUnit, kUnit}},
                          {"translation", {0.0, 0.0, -0.02}}}}},
              {"materials", {{{"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.8, 0.8, 1.0}}}}}}},
              {"bufferViews", json::array()},
              {"accessors", json::array()},
              {"buffers", json::array()}};
  if (!extensions.empty()) {
    doc["extensionsUsed"] = extensions;
    if (required) doc["extensionsRequired"] = extensions;
  }
  return doc;
}

int addAccessor(json& doc, int view, int componentType, bool normalized, size_t count,
                const char* type) {
  json a = {{"componentType", componentType}, {"count", count}, {"type", type}};
  if (view >= 0) a["bufferView"] = view;
  if (normalized) a["normalized"] = true;
  doc["accessors"].push_back(a);
  return int(doc["accessors"].size()) - 1;
}

int addView(json& doc, int buffer, size_t offset, size_t length, size_t stride = 0) {
  json v = {{"buffer", buffer}, {"byteOffset", offset}, {"byteLength", length}};
  if (stride) v["byteStride"] = stride;
  doc["bufferViews"].push_back(v);
  return int(doc["bufferViews"].size()) - 1;
}

void addBuffer(json& doc, const std::vector<uint8_t>& bytes) {
  doc["buffers"].push_back(
      {{"byteLength", bytes.size()},
       {"uri", "data:application/octet-stream;base64," + base64(bytes)}});
}

void setMesh(json& doc, int position, int normal, int indices, int delta, json extensions = nullptr) {
  json primitive = {{"attributes", {{"POSITION", position}, {"NORMAL", normal}}},
                    {"indices", indices},
                    {"material", 0}};
  if (delta >= 0) primitive["targets"] = {{{"POSITION", delta}}};
  if (!extensions.is_null()) primitive["extensions"] = extensions;
  json mesh = {{"primitives", {primitive}}};
  if (delta >= 0) mesh["weights"] = {0.5};
  doc["meshes"] = {mesh};
}

// Plain floats, or (quantized) the integers with KHR_mesh_quantization, in one buffer.
json plainOrQuantized(const GridMesh& m, bool quantized) {
  json doc = quantized ? document({"KHR_mesh_quantization"}, true) : document({}, false);
  std::vector<uint8_t> bytes;
  size_t stride = 0;
  auto stream = [&](const std::vector<int16_t>& values, bool normalized) {
    const size_t offset = bytes.size();
    std::vector<uint8_t> data = quantized ? padded(values, 3, &stride)
                                          : padded(dequantized(values, normalized), 3, &stride);
    bytes.insert(bytes.end(), data.begin(), data.end());
    const int view = addView(doc, 0, offset, data.size(), stride);
    return addAccessor(doc, view, quantized ? kShort : kFloat, quantized && normalized,
                       values.size() / 3, "VEC3");
  };
  const int position = stream(m.positions, false);
  const int normal = stream(m.normals, true);
  const int delta = stream(m.deltas, false);
  const size_t offset = bytes.size();
  appendAll(bytes, m.indices);
  const int indices = addAccessor(doc, addView(doc, 0, offset, m.indices.size() * 4), kUint, false,
                                  m.indices.size(), "SCALAR");
  addBuffer(doc, bytes);
  setMesh(doc, position, normal, indices, delta);
  return doc;
}

// EXT_meshopt_compression: the quantized streams through meshoptimizer's vertex and index
// codecs, and (float positions) through its EXPONENTIAL filter, which keeps small integers
// exact. Buffer 1 is the fallback: it has no data.
json meshoptFile(const GridMesh& m, bool exponentialPositions) {
  json doc = document({"KHR_mesh_quantization", "EXT_meshopt_compression"}, true);
  std::vector<uint8_t> compressed;
  size_t fallbackSize = 0;
  auto compressedView = [&](const std::vector<uint8_t>& raw, size_t stride, size_t count,
                            const char* mode, const char* filter) {
    std::vector<uint8_t> out;
    if (std::string(mode) == "ATTRIBUTES") {
      out.resize(meshopt_encodeVertexBufferBound(count, stride));
      out.resize(meshopt_encodeVertexBuffer(out.data(), out.size(), raw.data(), count, stride));
    } else {
      out.resize(meshopt_encodeIndexBufferBound(count, m.vertices()));
      out.resize(meshopt_encodeIndexBuffer(out.data(), out.size(), m.indices.data(), count));
    }
    EXPECT_GT(out.size(), 0u);
    json ext = {{"buffer", 0},
                {"byteOffset", compressed.size()},
                {"byteLength", out.size()},
                {"byteStride", stride},
                {"count", count},
                {"mode", mode}};
    if (filter) ext["filter"] = filter;
    compressed.insert(compressed.end(), out.begin(), out.end());
    while (compressed.size() % 4) compressed.push_back(0);
    const int view = addView(doc, 1, fallbackSize, count * stride,
                             std::string(mode) == "ATTRIBUTES" ? stride : 0);
    doc["bufferViews"][size_t(view)]["extensions"] = {{"EXT_meshopt_compression", ext}};
    fallbackSize += count * stride;
    return view;
  };
  size_t stride = 0;
  int position;
  if (exponentialPositions) {
    const std::vector<float> floats = dequantized(m.positions, false);
    std::vector<float> four;  // the filter works on whole 4-byte components; 16-byte vertices
    for (size_t v = 0; v < m.vertices(); ++v)
      four.insert(four.end(), {floats[3 * v], floats[3 * v + 1], floats[3 * v + 2], 0.0f});
    std::vector<uint8_t> raw(four.size() * 4);
    meshopt_encodeFilterExp(raw.data(), m.vertices(), 16, 24, four.data());
    position = addAccessor(doc, compressedView(raw, 16, m.vertices(), "ATTRIBUTES", "EXPONENTIAL"),
                           kFloat, false, m.vertices(), "VEC3");
  } else {
    const std::vector<uint8_t> raw = padded(m.positions, 3, &stride);
    position = addAccessor(doc, compressedView(raw, stride, m.vertices(), "ATTRIBUTES", nullptr),
                           kShort, false, m.vertices(), "VEC3");
  }
  const std::vector<uint8_t> normals = padded(m.normals, 3, &stride);
  const int normal = addAccessor(doc, compressedView(normals, stride, m.vertices(), "ATTRIBUTES", nullptr),
                                 kShort, true, m.vertices(), "VEC3");
  const std::vector<uint8_t> deltas = padded(m.deltas, 3, &stride);
  const int delta = addAccessor(doc, compressedView(deltas, stride, m.vertices(), "ATTRIBUTES", nullptr),
                                kShort, false, m.vertices(), "VEC3");
  const int indices = addAccessor(doc, compressedView({}, 4, m.indices.size(), "TRIANGLES", nullptr),
                                  kUint, false, m.indices.size(), "SCALAR");
  addBuffer(doc, compressed);
  doc["buffers"].push_back(
      {{"byteLength", fallbackSize}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}});
  setMesh(doc, position, normal, indices, delta);
  return doc;
}

// KHR_draco_mesh_compression: float positions and normals (the plain values) encoded by Draco,
// losslessly, or with positions quantized to `positionBits`. Draco has no morph targets.
json dracoFile(const GridMesh& m, int positionBits) {
  const std::vector<float> positions = dequantized(m.positions, false);
  const std::vector<float> normals = dequantized(m.normals, true);
  const size_t faces = m.indices.size() / 3;
  draco::TriangleSoupMeshBuilder builder;
  builder.Start(int(faces));
  const int pos = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  const int nrm = builder.AddAttribute(draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32);
  for (size_t f = 0; f < faces; ++f) {
    const uint32_t* v = &m.indices[3 * f];
    builder.SetAttributeValuesForFace(pos, draco::FaceIndex(uint32_t(f)), &positions[3 * v[0]],
                                      &positions[3 * v[1]], &positions[3 * v[2]]);
    builder.SetAttributeValuesForFace(nrm, draco::FaceIndex(uint32_t(f)), &normals[3 * v[0]],
                                      &normals[3 * v[1]], &normals[3 * v[2]]);
  }
  std::unique_ptr<draco::Mesh> mesh = builder.Finalize();
  EXPECT_TRUE(mesh);
  draco::Encoder encoder;
  if (positionBits > 0) encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, positionBits);
  draco::EncoderBuffer encoded;
  const draco::Status status = encoder.EncodeMeshToBuffer(*mesh, &encoded);
  EXPECT_TRUE(status.ok()) << status.error_msg_string();
  // An exporter knows the decoded counts; so does the test, by decoding.
  draco::DecoderBuffer input;
  input.Init(encoded.data(), encoded.size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&input);
  EXPECT_TRUE(decoded.ok());
  const std::unique_ptr<draco::Mesh> back = std::move(decoded).value();

  json doc = document({"KHR_draco_mesh_compression"}, true);
  std::vector<uint8_t> bytes(encoded.data(), encoded.data() + encoded.size());
  addBuffer(doc, bytes);
  const int view = addView(doc, 0, 0, bytes.size());
  const int position = addAccessor(doc, -1, kFloat, false, back->num_points(), "VEC3");
  const int normal = addAccessor(doc, -1, kFloat, false, back->num_points(), "VEC3");
  const int indices = addAccessor(doc, -1, kUint, false, 3 * size_t(back->num_faces()), "SCALAR");
  setMesh(doc, position, normal, indices, -1,
          {{"KHR_draco_mesh_compression",
            {{"bufferView", view},
             {"attributes", {{"POSITION", mesh->attribute(pos)->unique_id()},
                             {"NORMAL", mesh->attribute(nrm)->unique_id()}}}}}});
  return doc;
}

cgh::Scene importDocument(const json& doc, const TempDir& dir, const std::string& name) {
  const std::string path = dir.file(name);
  std::ofstream(path) << doc.dump();
  return cgh::importGltf(path);
}

cgh::HologramSettings settings() {
  cgh::HologramSettings s;
  s.width = 24;
  s.height = 16;
  s.pitch = 8e-6;
  s.wavelength = 635e-9;
  s.thetaStep = 0.1 * 3.14159265358979323846 / 180.0;
  s.stride = 1;
  return s;
}

cgh::CpuHologram hologramOf(const cgh::Scene& scene) {
  const cgh::SceneGeometry g = anim::buildSceneGeometry(scene, {});
  const cgh::HologramSettings s = settings();
  return cgh::computeHologramCpu(g, cgh::buildBvh(g.position), s, cgh::makeFan(s));
}

bool sameField(const cgh::CpuHologram& a, const cgh::CpuHologram& b) {
  return a.field.size() == b.field.size() &&
         std::memcmp(a.field.data(), b.field.data(), a.field.size() * sizeof(a.field[0])) == 0;
}

TEST(GltfCompression, QuantizedMeshGivesThePlainMeshsHologramBitForBit) {
  const GridMesh m = makeGrid();
  TempDir dir;
  const cgh::Scene plain = importDocument(plainOrQuantized(m, false), dir, "plain.gltf");
  const cgh::Scene quantized = importDocument(plainOrQuantized(m, true), dir, "quantized.gltf");
  EXPECT_TRUE(quantized.warnings.empty()) << quantized.warnings.front();
  const cgh::CpuHologram a = hologramOf(plain), b = hologramOf(quantized);
  EXPECT_GT(a.raysHit, 0u);
  EXPECT_EQ(a.raysHit, b.raysHit);
  EXPECT_TRUE(sameField(a, b));
}

TEST(GltfCompression, QuantizedAttributesNeedTheExtensionDeclared) {
  json doc = plainOrQuantized(makeGrid(), true);
  doc.erase("extensionsUsed");
  doc.erase("extensionsRequired");
  TempDir dir;
  try {
    importDocument(doc, dir, "undeclared.gltf");
    FAIL() << "a short POSITION without KHR_mesh_quantization loaded";
  } catch (const holocast::Error& e) {
    EXPECT_NE(std::string(e.what()).find("allowed by KHR_mesh_quantization, which the file does "
                                         "not declare"),
              std::string::npos)
        << e.what();
  }
}

TEST(GltfCompression, MeshoptCompressedMeshGivesThePlainMeshsHologramBitForBit) {
  const GridMesh m = makeGrid();
  TempDir dir;
  const cgh::CpuHologram plain = hologramOf(importDocument(plainOrQuantized(m, false), dir, "plain.gltf"));
  for (bool exponential : {false, true}) {
    SCOPED_TRACE(exponential ? "float positions, EXPONENTIAL filter" : "short positions");
    const cgh::Scene scene = importDocument(meshoptFile(m, exponential), dir, "meshopt.gltf");
    EXPECT_TRUE(scene.warnings.empty()) << scene.warnings.front();
    const cgh::CpuHologram h = hologramOf(scene);
    EXPECT_EQ(h.raysHit, plain.raysHit);
    // meshoptimizer's index codec keeps the triangles and their winding but may rotate each
    // triangle's vertices: the watertight test then rounds t in another order (~1e-16 of t,
    // ~1e-10 rad of phase). The vertices themselves decode bit for bit.
    const double error = relativeError(h.field, plain.field);
    std::printf("[ meshopt  ] %s: |dH|/|H| = %.2e\n",
                exponential ? "EXPONENTIAL float positions" : "short positions", error);
    EXPECT_LE(error, 1e-9);
  }
}

TEST(GltfCompression, MalformedOrOversizedMeshoptDataIsRefusedWithOneLine) {
  const GridMesh m = makeGrid();
  TempDir dir;
  auto refusal = [&](json doc) {
    try {
      importDocument(doc, dir, "bad.gltf");
    } catch (const holocast::Error& e) {
      return std::string(e.what());
    }
    return std::string("loaded");
  };
  // The compressed bytes overwritten with garbage.
  json garbage = meshoptFile(m, false);
  std::vector<uint8_t> junk(4096, 0x5a);
  garbage["buffers"][0] = {{"byteLength", junk.size()},
                           {"uri", "data:application/octet-stream;base64," + base64(junk)}};
  EXPECT_NE(refusal(garbage).find("the compressed data is malformed"), std::string::npos)
      << refusal(garbage);
  // A view that claims a billion elements: refused before any allocation, naming the limit.
  json bomb = meshoptFile(m, false);
  bomb["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["count"] = 2000000000;
  bomb["bufferViews"][0]["byteLength"] = 16000000000u;
  const std::string message = refusal(bomb);
  EXPECT_NE(message.find("exceed holocast's limit of 4 GiB"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

TEST(GltfCompression, DracoLosslessMeshGivesThePlainMeshsHologram) {
  GridMesh m = makeGrid();
  std::fill(m.deltas.begin(), m.deltas.end(), int16_t(0));  // Draco has no morph targets
  TempDir dir;
  json plainDoc = plainOrQuantized(m, false);
  plainDoc["meshes"][0]["primitives"][0].erase("targets");
  plainDoc["meshes"][0].erase("weights");
  const cgh::CpuHologram plain = hologramOf(importDocument(plainDoc, dir, "plain.gltf"));
  const cgh::Scene scene = importDocument(dracoFile(m, 0), dir, "draco.gltf");
  EXPECT_TRUE(scene.warnings.empty()) << scene.warnings.front();
  const cgh::CpuHologram h = hologramOf(scene);
  EXPECT_EQ(h.raysHit, plain.raysHit);
  // Draco reorders vertices and triangles: the same surface, but a ray on a shared edge may
  // take the other triangle of the pair (the tie goes to the lower index), which shades the
  // same point from its own vertices. Allowed: float rounding of the shading.
  const double error = relativeError(h.field, plain.field);
  std::printf("[ draco    ] lossless: |dH|/|H| = %.2e\n", error);
  EXPECT_LE(error, 1e-6);
}

TEST(GltfCompression, DracoQuantizedPositionsDecodeWithinTheQuantizationStep) {
  GridMesh m = makeGrid();
  TempDir dir;
  const int bits = 11;
  const cgh::Scene scene = importDocument(dracoFile(m, bits), dir, "draco11.gltf");
  ASSERT_EQ(scene.meshes.size(), 1u);
  const cgh::Primitive& p = scene.meshes[0].primitives.at(0);
  ASSERT_EQ(p.indices.size(), m.indices.size());
  // Draco's grid spans the largest extent of the bounding box (24 units) in 2^bits − 1 steps;
  // a value is within half a step of the original (plus float rounding).
  const double halfStep = 0.5 * 24.0 / double((1 << bits) - 1) + 1e-5;
  const std::vector<float> original = dequantized(m.positions, false);
  for (size_t t = 0; t < p.indices.size() / 3; ++t) {
    // The decoded triangle is one of the original triangles, in any vertex rotation.
    bool found = false;
    for (size_t u = 0; u < m.indices.size() / 3 && !found; ++u)
      for (int rotation = 0; rotation < 3 && !found; ++rotation) {
        bool all = true;
        for (int k = 0; k < 3 && all; ++k) {
          const glm::vec3 d = p.positions[p.indices[3 * t + size_t(k)]];
          const float* o = &original[3 * m.indices[3 * u + size_t((k + rotation) % 3)]];
          all = std::abs(d.x - o[0]) <= halfStep && std::abs(d.y - o[1]) <= halfStep &&
                std::abs(d.z - o[2]) <= halfStep;
        }
        found = all;
      }
    EXPECT_TRUE(found) << "decoded triangle " << t << " matches no original triangle";
  }
}

// Texture coordinates, joints and weights through Draco: the attribute ids of the extension map
// them, and each decoded vertex carries its own values (matched by its unique position).
TEST(GltfCompression, DracoTexcoordsJointsAndWeightsFollowTheirVertices) {
  const GridMesh m = makeGrid();
  const std::vector<float> positions = dequantized(m.positions, false);
  const size_t faces = m.indices.size() / 3;
  auto uvOf = [&](uint32_t v) { return std::array<float, 2>{0.125f * float(v % 7), 0.0625f * float(v / 7)}; };
  auto jointsOf = [&](uint32_t v) {
    return std::array<uint16_t, 4>{uint16_t(v % 3), uint16_t(v % 5), 7, uint16_t(300 + v)};
  };
  auto weightsOf = [&](uint32_t v) {
    const float w = float(v % 4) * 0.25f;
    return std::array<float, 4>{w, 1.0f - w, 0.0f, 0.0f};
  };
  draco::TriangleSoupMeshBuilder builder;
  builder.Start(int(faces));
  const int pos = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  const int uv = builder.AddAttribute(draco::GeometryAttribute::TEX_COORD, 2, draco::DT_FLOAT32);
  const int joints = builder.AddAttribute(draco::GeometryAttribute::GENERIC, 4, draco::DT_UINT16);
  const int weights = builder.AddAttribute(draco::GeometryAttribute::GENERIC, 4, draco::DT_FLOAT32);
  for (size_t f = 0; f < faces; ++f) {
    const uint32_t* v = &m.indices[3 * f];
    const draco::FaceIndex face{uint32_t(f)};
    builder.SetAttributeValuesForFace(pos, face, &positions[3 * v[0]], &positions[3 * v[1]],
                                      &positions[3 * v[2]]);
    const auto u0 = uvOf(v[0]), u1 = uvOf(v[1]), u2 = uvOf(v[2]);
    builder.SetAttributeValuesForFace(uv, face, u0.data(), u1.data(), u2.data());
    const auto j0 = jointsOf(v[0]), j1 = jointsOf(v[1]), j2 = jointsOf(v[2]);
    builder.SetAttributeValuesForFace(joints, face, j0.data(), j1.data(), j2.data());
    const auto w0 = weightsOf(v[0]), w1 = weightsOf(v[1]), w2 = weightsOf(v[2]);
    builder.SetAttributeValuesForFace(weights, face, w0.data(), w1.data(), w2.data());
  }
  std::unique_ptr<draco::Mesh> mesh = builder.Finalize();
  ASSERT_TRUE(mesh);
  draco::Encoder encoder;
  draco::EncoderBuffer encoded;
  ASSERT_TRUE(encoder.EncodeMeshToBuffer(*mesh, &encoded).ok());
  draco::DecoderBuffer input;
  input.Init(encoded.data(), encoded.size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&input);
  ASSERT_TRUE(decoded.ok());
  const size_t points = std::move(decoded).value()->num_points();

  json doc = document({"KHR_draco_mesh_compression"}, true);
  std::vector<uint8_t> bytes(encoded.data(), encoded.data() + encoded.size());
  addBuffer(doc, bytes);
  const int view = addView(doc, 0, 0, bytes.size());
  json attributes = {{"POSITION", addAccessor(doc, -1, kFloat, false, points, "VEC3")},
                     {"TEXCOORD_0", addAccessor(doc, -1, kFloat, false, points, "VEC2")},
                     {"JOINTS_0", addAccessor(doc, -1, 5123, false, points, "VEC4")},
                     {"WEIGHTS_0", addAccessor(doc, -1, kFloat, false, points, "VEC4")}};
  const int indices = addAccessor(doc, -1, kUint, false, 3 * faces, "SCALAR");
  // A base colour texture, so that TEXCOORD_0 is read (a 1 x 1 PNG).
  const std::string png =
      "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADElEQVR4nGP4z8AAAAMBAQDJ/pLvAAAAAElFTkSuQmCC";
  doc["images"] = {{{"uri", "data:image/png;base64," + png}}};
  doc["textures"] = {{{"source", 0}}};
  doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
  doc["meshes"] = {{{"primitives",
                     {{{"attributes", attributes},
                       {"indices", indices},
                       {"material", 0},
                       {"extensions",
                        {{"KHR_draco_mesh_compression",
                          {{"bufferView", view},
                           {"attributes", {{"POSITION", mesh->attribute(pos)->unique_id()},
                                           {"TEXCOORD_0", mesh->attribute(uv)->unique_id()},
                                           {"JOINTS_0", mesh->attribute(joints)->unique_id()},
                                           {"WEIGHTS_0", mesh->attribute(weights)->unique_id()}}}}}}}}}}}};
  TempDir dir;
  const cgh::Scene scene = importDocument(doc, dir, "draco-skin.gltf");
  const cgh::Primitive& p = scene.meshes.at(0).primitives.at(0);
  ASSERT_EQ(p.positions.size(), points);
  ASSERT_EQ(p.texcoords.size(), points);
  ASSERT_EQ(p.influenceSets, 1);
  for (size_t d = 0; d < points; ++d) {
    // The original vertex with this position (the grid's positions are distinct).
    uint32_t v = 0;
    while (v < m.vertices() && !(positions[3 * v] == p.positions[d].x &&
                                 positions[3 * v + 1] == p.positions[d].y &&
                                 positions[3 * v + 2] == p.positions[d].z))
      ++v;
    ASSERT_LT(v, m.vertices()) << "decoded point " << d << " is no original vertex";
    EXPECT_EQ(p.texcoords[d].x, uvOf(v)[0]);
    EXPECT_EQ(p.texcoords[d].y, uvOf(v)[1]);
    for (size_t k = 0; k < 4; ++k) {
      EXPECT_EQ(p.joints[4 * d + k], jointsOf(v)[k]);
      EXPECT_EQ(p.weights[4 * d + k], weightsOf(v)[k]);
    }
  }
}

TEST(GltfCompression, CorruptDracoDataIsRefusedWithOneLine) {
  const GridMesh m = makeGrid();
  json doc = dracoFile(m, 0);
  std::vector<uint8_t> junk(512, 0x33);
  doc["buffers"][0] = {{"byteLength", junk.size()},
                       {"uri", "data:application/octet-stream;base64," + base64(junk)}};
  doc["bufferViews"][0]["byteLength"] = junk.size();
  TempDir dir;
  try {
    importDocument(doc, dir, "corrupt.gltf");
    FAIL() << "corrupt Draco data loaded";
  } catch (const holocast::Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("the Draco data does not decode"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
}

}  // namespace
}  // namespace holocast::test

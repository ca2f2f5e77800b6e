// glTF import, compressed meshes: EXT_meshopt_compression buffer views (meshoptimizer's vertex
// and index codecs and filters) and KHR_draco_mesh_compression primitives (Google's Draco).
// Both decode into plain bytes laid out as the file's accessors describe them, so that the
// accessor checks and readers of cgh/gltf_import.cpp apply to them unchanged.
#include <draco/compression/decode.h>
#include <meshoptimizer.h>

#include <cmath>
#include <cstring>
#include <map>

#include "holocast/cgh/error.h"
#include "holocast/cgh/gltf_detail.h"

namespace holocast::cgh::gltf_detail {

namespace {

[[noreturn]] void refuse(const std::string& file, const std::string& where, const std::string& what) {
  throwInput(oneLine(file + ": " + where + ": " + what));
}

// An integer property of an extension object, checked to lie in [lo, hi].
uint64_t integerField(const std::string& file, const std::string& at, const tinygltf::Value& ext,
                      const char* name, bool required, uint64_t fallback, uint64_t lo, uint64_t hi) {
  if (!ext.Has(name)) {
    if (required) refuse(file, at + "." + name, "is missing");
    return fallback;
  }
  const tinygltf::Value& v = ext.Get(name);
  const double d = v.IsNumber() ? v.GetNumberAsDouble() : -1.0;
  if (!v.IsNumber() || d != std::floor(d) || d < double(lo) || d > double(hi))
    refuse(file, at + "." + name,
           "is not an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return uint64_t(d);
}

std::string stringField(const std::string& file, const std::string& at, const tinygltf::Value& ext,
                        const char* name, bool required, const char* fallback) {
  if (!ext.Has(name)) {
    if (required) refuse(file, at + "." + name, "is missing");
    return fallback;
  }
  const tinygltf::Value& v = ext.Get(name);
  if (!v.IsString()) refuse(file, at + "." + name, "is not a string");
  return v.Get<std::string>();
}

}  // namespace

// EXT_meshopt_compression on a buffer view: `count` elements of `byteStride` bytes, encoded by
// meshoptimizer's vertex codec (mode ATTRIBUTES, then optionally a filter), index codec
// (TRIANGLES) or index sequence codec (INDICES), stored in another buffer's range. The view's
// own buffer is then a fallback, often without data.
std::vector<unsigned char> decodeMeshoptView(const std::string& file, size_t viewIndex,
                                             const tinygltf::BufferView& view,
                                             const std::vector<SourceBuffer>& buffers,
                                             uint64_t decodedLimit) {
  const std::string at =
      pointer("bufferViews", viewIndex) + ".extensions.EXT_meshopt_compression";
  const tinygltf::Value& ext = view.extensions.at("EXT_meshopt_compression");
  if (!ext.IsObject()) refuse(file, at, "is not an object");
  const uint64_t b = integerField(file, at, ext, "buffer", true, 0, 0, uint64_t(INT_MAX));
  if (b >= buffers.size())
    refuse(file, at + ".buffer",
           std::to_string(b) + " is not an index into buffers (" + std::to_string(buffers.size()) +
               " buffers)");
  const SourceBuffer& buffer = buffers[b];
  if (!buffer.unavailable.empty()) refuse(file, at + ": " + pointer("buffers", b), buffer.unavailable);
  const uint64_t offset = integerField(file, at, ext, "byteOffset", false, 0, 0, kMaxFileBytes);
  const uint64_t length = integerField(file, at, ext, "byteLength", true, 0, 1, kMaxFileBytes);
  if (offset + length > buffer.byteLength)
    refuse(file, at, "range exceeds buffers[" + std::to_string(b) + "] (needs " +
                         std::to_string(offset + length) + " bytes, has " +
                         std::to_string(buffer.byteLength) + ")");
  const uint64_t stride = integerField(file, at, ext, "byteStride", true, 0, 1, 256);
  const uint64_t count = integerField(file, at, ext, "count", true, 0, 1, uint64_t(UINT32_MAX));
  const std::string mode = stringField(file, at, ext, "mode", true, "");
  const std::string filter = stringField(file, at, ext, "filter", false, "NONE");

  // The decoded size is checked before anything is allocated (a file cannot make holocast
  // allocate more than its decode limit by declaring a large count).
  if (count * stride > decodedLimit)
    refuse(file, at, std::to_string(count) + " elements of " + std::to_string(stride) +
                         " bytes exceed holocast's limit of " + std::to_string(decodedLimit >> 30) +
                         " GiB of decoded mesh data");
  if (count * stride != view.byteLength)
    refuse(file, at, std::to_string(count) + " elements of " + std::to_string(stride) +
                         " bytes do not fill the buffer view's byteLength " +
                         std::to_string(view.byteLength));
  const unsigned char* source = buffer.storage->data() + offset;
  std::vector<unsigned char> out(size_t(count * stride));
  int result = 0;
  if (mode == "ATTRIBUTES") {
    if (stride % 4 != 0)
      refuse(file, at + ".byteStride", std::to_string(stride) + " is not a multiple of 4 (mode ATTRIBUTES)");
    result = meshopt_decodeVertexBuffer(out.data(), size_t(count), size_t(stride), source, size_t(length));
  } else if (mode == "TRIANGLES" || mode == "INDICES") {
    if (stride != 2 && stride != 4)
      refuse(file, at + ".byteStride", std::to_string(stride) + " is not 2 or 4 (mode " + mode + ")");
    if (mode == "TRIANGLES" && count % 3 != 0)
      refuse(file, at + ".count", std::to_string(count) + " is not a multiple of 3 (mode TRIANGLES)");
    result = mode == "TRIANGLES"
                 ? meshopt_decodeIndexBuffer(out.data(), size_t(count), size_t(stride), source, size_t(length))
                 : meshopt_decodeIndexSequence(out.data(), size_t(count), size_t(stride), source, size_t(length));
  } else {
    refuse(file, at + ".mode", quoted(mode) + " is not ATTRIBUTES, TRIANGLES or INDICES");
  }
  if (result != 0)
    refuse(file, at, "the compressed data is malformed (meshoptimizer's decoder returned " +
                         std::to_string(result) + ")");

  if (filter != "NONE" && mode != "ATTRIBUTES")
    refuse(file, at + ".filter", quoted(filter) + " applies to mode ATTRIBUTES only");
  if (filter == "OCTAHEDRAL") {
    if (stride != 4 && stride != 8)
      refuse(file, at + ".byteStride", std::to_string(stride) + " is not 4 or 8 (filter OCTAHEDRAL)");
    meshopt_decodeFilterOct(out.data(), size_t(count), size_t(stride));
  } else if (filter == "QUATERNION") {
    if (stride != 8) refuse(file, at + ".byteStride", std::to_string(stride) + " is not 8 (filter QUATERNION)");
    meshopt_decodeFilterQuat(out.data(), size_t(count), size_t(stride));
  } else if (filter == "EXPONENTIAL") {
    meshopt_decodeFilterExp(out.data(), size_t(count), size_t(stride));  // stride % 4 == 0
  } else if (filter != "NONE") {
    refuse(file, at + ".filter", quoted(filter) + " is not NONE, OCTAHEDRAL, QUATERNION or EXPONENTIAL");
  }
  return out;
}

namespace {

// Writes one component of an accessor's type, little-endian, from Draco's value converted to
// that type (Draco converts between normalized integers and floats as glTF does).
template <typename T>
void putComponent(unsigned char* p, T value) {
  std::memcpy(p, &value, sizeof value);  // x86 and ARM hosts are little-endian, as glTF is
}

bool convertComponents(const draco::PointAttribute& attribute, draco::AttributeValueIndex index,
                       int componentType, int components, unsigned char* out) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v[4];
      if (!attribute.ConvertValue<float>(index, int8_t(components), v)) return false;
      for (int c = 0; c < components; ++c) putComponent(out + 4 * c, v[c]);
      return true;
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v[4];
      if (!attribute.ConvertValue<int8_t>(index, int8_t(components), v)) return false;
      for (int c = 0; c < components; ++c) putComponent(out + c, v[c]);
      return true;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      uint8_t v[4];
      if (!attribute.ConvertValue<uint8_t>(index, int8_t(components), v)) return false;
      for (int c = 0; c < components; ++c) putComponent(out + c, v[c]);
      return true;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v[4];
      if (!attribute.ConvertValue<int16_t>(index, int8_t(components), v)) return false;
      for (int c = 0; c < components; ++c) putComponent(out + 2 * c, v[c]);
      return true;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v[4];
      if (!attribute.ConvertValue<uint16_t>(index, int8_t(components), v)) return false;
      for (int c = 0; c < components; ++c) putComponent(out + 2 * c, v[c]);
      return true;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v[4];
      if (!attribute.ConvertValue<uint32_t>(index, int8_t(components), v)) return false;
      for (int c = 0; c < components; ++c) putComponent(out + 4 * c, v[c]);
      return true;
    }
    default:
      return false;
  }
}

}  // namespace

// KHR_draco_mesh_compression on a primitive: the bufferView holds a Draco mesh; its attributes
// (by Draco unique id) are the primitive's, in the type and count of the primitive's accessors,
// which have no bufferView of their own; its faces are the indices accessor's.
std::map<int, std::vector<unsigned char>> decodeDracoPrimitive(
    const std::string& file, const std::string& primitiveAt, const tinygltf::Model& model,
    const tinygltf::Primitive& primitive, int indicesAccessor, ViewBytes compressed,
    uint64_t decodedLimit) {
  const std::string at = primitiveAt + ".extensions.KHR_draco_mesh_compression";
  const tinygltf::Value& ext = primitive.extensions.at("KHR_draco_mesh_compression");
  if (!ext.IsObject() || !ext.Has("attributes") || !ext.Get("attributes").IsObject())
    refuse(file, at + ".attributes", "is missing or not an object");
  // Draco decodes to a list of triangles: a TRIANGLE_STRIP primitive's strip is not recoverable.
  if (primitive.mode != TINYGLTF_MODE_TRIANGLES)
    refuse(file, at, "is on a primitive of mode " + std::to_string(primitive.mode) +
                         "; holocast decodes Draco meshes of mode TRIANGLES (4)");

  draco::DecoderBuffer input;
  input.Init(reinterpret_cast<const char*>(compressed.data), compressed.size);
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&input);
  if (!decoded.ok())
    refuse(file, at, "the Draco data does not decode (" + decoded.status().error_msg_string() + ")");
  const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  const uint64_t points = mesh->num_points();

  std::map<int, std::vector<unsigned char>> out;
  auto accessorOf = [&](int index, const std::string& where) -> const tinygltf::Accessor& {
    if (index < 0 || size_t(index) >= model.accessors.size())
      refuse(file, where, std::to_string(index) + " is not an index into accessors (" +
                              std::to_string(model.accessors.size()) + " accessors)");
    return model.accessors[size_t(index)];
  };
  uint64_t spent = 0;
  auto allocate = [&](uint64_t bytes, const std::string& where) {
    spent += bytes;
    if (spent > decodedLimit)
      refuse(file, where, "decodes to more than holocast's limit of " +
                              std::to_string(decodedLimit >> 30) + " GiB of mesh data");
    return std::vector<unsigned char>(size_t(bytes));
  };

  const tinygltf::Value::Object& attributes = ext.Get("attributes").Get<tinygltf::Value::Object>();
  for (const auto& [semantic, idValue] : attributes) {
    const std::string where = at + ".attributes." + semantic;
    const double id = idValue.IsNumber() ? idValue.GetNumberAsDouble() : -1.0;
    if (!idValue.IsNumber() || id != std::floor(id) || id < 0 || id > double(UINT32_MAX))
      refuse(file, where, "is not a Draco attribute id");
    auto found = primitive.attributes.find(semantic);
    if (found == primitive.attributes.end())
      refuse(file, where, "names an attribute the primitive does not have");
    const std::string accessorAt = primitiveAt + ".attributes." + semantic;
    const tinygltf::Accessor& accessor = accessorOf(found->second, accessorAt);
    const draco::PointAttribute* attribute = mesh->GetAttributeByUniqueId(uint32_t(id));
    if (!attribute)
      refuse(file, where, "Draco attribute id " + std::to_string(uint64_t(id)) + " is not in the mesh");
    const int components = typeComponents(accessor.type);
    const int bytes = componentBytes(accessor.componentType);
    if (components < 1 || components > 4 || bytes == 0)
      refuse(file, accessorAt, "is " + typeName(accessor.type) + " " +
                                   componentName(accessor.componentType, accessor.normalized) +
                                   ", not a vertex attribute type");
    if (attribute->num_components() != components)
      refuse(file, where, "the Draco attribute has " + std::to_string(attribute->num_components()) +
                              " components, the accessor's " + typeName(accessor.type) + " " +
                              std::to_string(components));
    if (accessor.count != points)
      refuse(file, accessorAt, "count " + std::to_string(accessor.count) + " is not the Draco mesh's " +
                                   std::to_string(points) + " points");
    const size_t element = size_t(components * bytes);
    std::vector<unsigned char> data = allocate(points * element, where);
    for (uint32_t p = 0; p < points; ++p)
      if (!convertComponents(*attribute, attribute->mapped_index(draco::PointIndex(p)),
                             accessor.componentType, components, data.data() + p * element))
        refuse(file, where, "the Draco attribute's values do not convert to " +
                                componentName(accessor.componentType, accessor.normalized));
    out[found->second] = std::move(data);
  }

  if (indicesAccessor != -1) {
    const std::string indicesAt = primitiveAt + ".indices";
    const tinygltf::Accessor& accessor = accessorOf(indicesAccessor, indicesAt);
    const uint64_t faces = mesh->num_faces();
    if (accessor.count != 3 * faces)
      refuse(file, indicesAt, "count " + std::to_string(accessor.count) + " is not 3 x the Draco mesh's " +
                                  std::to_string(faces) + " faces");
    const int bytes = componentBytes(accessor.componentType);
    if (accessor.type != TINYGLTF_TYPE_SCALAR ||
        (accessor.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
         accessor.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
         accessor.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
      refuse(file, indicesAt, "must be SCALAR unsigned byte, unsigned short or unsigned int");
    const uint64_t largest = bytes == 1 ? 0xFFu : bytes == 2 ? 0xFFFFu : 0xFFFFFFFFu;
    std::vector<unsigned char> data = allocate(3 * faces * uint64_t(bytes), indicesAt);
    for (uint32_t f = 0; f < faces; ++f) {
      const draco::Mesh::Face& face = mesh->face(draco::FaceIndex(f));
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = face[k].value();
        if (v > largest)
          refuse(file, indicesAt, "Draco point " + std::to_string(v) + " does not fit " +
                                      componentName(accessor.componentType, false));
        unsigned char* p = data.data() + (3 * size_t(f) + size_t(k)) * size_t(bytes);
        if (bytes == 1) putComponent(p, uint8_t(v));
        else if (bytes == 2) putComponent(p, uint16_t(v));
        else putComponent(p, v);
      }
    }
    out[indicesAccessor] = std::move(data);
  }
  return out;
}

}  // namespace holocast::cgh::gltf_detail

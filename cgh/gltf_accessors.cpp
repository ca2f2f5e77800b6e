// glTF import, accessors (glTF 2.0 §3.6.2): component types and sizes, what each use requires
// of an accessor, and the reading of normalized and unnormalized components.
#include <fcntl.h>
#include <stb_image.h>  // the decoder is libstb (Debian's stb package)
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <new>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <system_error>

#include "holocast/cgh/error.h"
#include "holocast/cgh/gltf_detail.h"
#include "holocast/cgh/tiny_gltf_include.h"

namespace holocast::cgh::gltf_detail {

int componentBytes(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

int typeComponents(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    case TINYGLTF_TYPE_MAT2:
      return 4;
    case TINYGLTF_TYPE_MAT3:
      return 9;
    case TINYGLTF_TYPE_MAT4:
      return 16;
    default:
      return 0;
  }
}

std::string typeName(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    case TINYGLTF_TYPE_MAT2:
      return "MAT2";
    case TINYGLTF_TYPE_MAT3:
      return "MAT3";
    case TINYGLTF_TYPE_MAT4:
      return "MAT4";
    default:
      return "type " + std::to_string(type);
  }
}

std::string componentName(int componentType, bool normalized) {
  std::string n = normalized ? "normalized " : "";
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return n + "byte";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return n + "unsigned byte";
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return n + "short";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return n + "unsigned short";
    case TINYGLTF_COMPONENT_TYPE_INT:
      return n + "int";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return n + "unsigned int";
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return n + "float";
    default:
      return "component type " + std::to_string(componentType);
  }
}

const AccessorRequirement kPositionRequirement{TINYGLTF_TYPE_VEC3,
                                               {{TINYGLTF_COMPONENT_TYPE_FLOAT, false}},
                                               "VEC3 float", &kQuantizedPositionRequirement};

const AccessorRequirement kNormalRequirement{TINYGLTF_TYPE_VEC3,
                                             {{TINYGLTF_COMPONENT_TYPE_FLOAT, false}},
                                             "VEC3 float", &kQuantizedNormalRequirement};

const AccessorRequirement kTexcoordRequirement{
    TINYGLTF_TYPE_VEC2,
    {{TINYGLTF_COMPONENT_TYPE_FLOAT, false},
     {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, true},
     {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, true}},
    "VEC2 float, normalized unsigned byte or normalized unsigned short",
    &kQuantizedTexcoordRequirement};

const AccessorRequirement kMorphDeltaRequirement{TINYGLTF_TYPE_VEC3,
                                                 {{TINYGLTF_COMPONENT_TYPE_FLOAT, false}},
                                                 "VEC3 float", &kQuantizedMorphPositionRequirement};

const AccessorRequirement kMorphNormalDeltaRequirement{TINYGLTF_TYPE_VEC3,
                                                       {{TINYGLTF_COMPONENT_TYPE_FLOAT, false}},
                                                       "VEC3 float", &kQuantizedMorphNormalRequirement};

const AccessorRequirement kQuantizedPositionRequirement{
    TINYGLTF_TYPE_VEC3,
    {{TINYGLTF_COMPONENT_TYPE_FLOAT, false},
     {TINYGLTF_COMPONENT_TYPE_BYTE, false},
     {TINYGLTF_COMPONENT_TYPE_BYTE, true},
     {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, false},
     {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, true},
     {TINYGLTF_COMPONENT_TYPE_SHORT, false},
     {TINYGLTF_COMPONENT_TYPE_SHORT, true},
     {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, false},
     {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, true}},
    "VEC3 float, byte, unsigned byte, short or unsigned short (KHR_mesh_quantization)"};

const AccessorRequirement kQuantizedNormalRequirement{
    TINYGLTF_TYPE_VEC3,
    {{TINYGLTF_COMPONENT_TYPE_FLOAT, false},
     {TINYGLTF_COMPONENT_TYPE_BYTE, true},
     {TINYGLTF_COMPONENT_TYPE_SHORT, true}},
    "VEC3 float, normalized byte or normalized short (KHR_mesh_quantization)"};

const AccessorRequirement kQuantizedTexcoordRequirement{
    TINYGLTF_TYPE_VEC2,
    {{TINYGLTF_COMPONENT_TYPE_FLOAT, false},
     {TINYGLTF_COMPONENT_TYPE_BYTE, false},
     {TINYGLTF_COMPONENT_TYPE_BYTE, true},
     {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, false},
     {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, true},
     {TINYGLTF_COMPONENT_TYPE_SHORT, false},
     {TINYGLTF_COMPONENT_TYPE_SHORT, true},
     {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, false},
     {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, true}},
    "VEC2 float, byte, unsigned byte, short or unsigned short (KHR_mesh_quantization)"};

const AccessorRequirement kQuantizedMorphPositionRequirement{
    TINYGLTF_TYPE_VEC3,
    {{TINYGLTF_COMPONENT_TYPE_FLOAT, false},
     {TINYGLTF_COMPONENT_TYPE_BYTE, false},
     {TINYGLTF_COMPONENT_TYPE_BYTE, true},
     {TINYGLTF_COMPONENT_TYPE_SHORT, false},
     {TINYGLTF_COMPONENT_TYPE_SHORT, true}},
    "VEC3 float, byte or short (KHR_mesh_quantization)"};

const AccessorRequirement kQuantizedMorphNormalRequirement{
    TINYGLTF_TYPE_VEC3,
    {{TINYGLTF_COMPONENT_TYPE_FLOAT, false},
     {TINYGLTF_COMPONENT_TYPE_BYTE, true},
     {TINYGLTF_COMPONENT_TYPE_SHORT, true}},
    "VEC3 float, normalized byte or normalized short (KHR_mesh_quantization)"};

const AccessorRequirement kJointsRequirement{TINYGLTF_TYPE_VEC4,
                                             {{TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, false},
                                              {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, false}},
                                             "VEC4 unsigned byte or unsigned short"};

const AccessorRequirement kWeightsRequirement{
    TINYGLTF_TYPE_VEC4,
    {{TINYGLTF_COMPONENT_TYPE_FLOAT, false},
     {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, true},
     {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, true}},
    "VEC4 float, normalized unsigned byte or normalized unsigned short"};

const AccessorRequirement kInverseBindRequirement{
    TINYGLTF_TYPE_MAT4, {{TINYGLTF_COMPONENT_TYPE_FLOAT, false}}, "MAT4 float"};

const AccessorRequirement kIndexRequirement{TINYGLTF_TYPE_SCALAR,
                                            {{TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, false},
                                             {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, false},
                                             {TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, false},
                                             {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, true},
                                             {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, true},
                                             {TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, true}},
                                            "SCALAR unsigned byte, unsigned short or unsigned int"};

const AccessorRequirement kAnimationInputRequirement{
    TINYGLTF_TYPE_SCALAR, {{TINYGLTF_COMPONENT_TYPE_FLOAT, false}}, "SCALAR float"};

const AccessorRequirement kAnimationVec3Requirement{
    TINYGLTF_TYPE_VEC3, {{TINYGLTF_COMPONENT_TYPE_FLOAT, false}}, "VEC3 float"};

const AccessorRequirement kAnimationRotationRequirement{
    TINYGLTF_TYPE_VEC4,
    {{TINYGLTF_COMPONENT_TYPE_FLOAT, false},
     {TINYGLTF_COMPONENT_TYPE_BYTE, true},
     {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, true},
     {TINYGLTF_COMPONENT_TYPE_SHORT, true},
     {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, true}},
    "VEC4 float or normalized byte, unsigned byte, short or unsigned short"};

const AccessorRequirement kAnimationWeightsRequirement{
    TINYGLTF_TYPE_SCALAR,
    {{TINYGLTF_COMPONENT_TYPE_FLOAT, false},
     {TINYGLTF_COMPONENT_TYPE_BYTE, true},
     {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, true},
     {TINYGLTF_COMPONENT_TYPE_SHORT, true},
     {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, true}},
    "SCALAR float or normalized byte, unsigned byte, short or unsigned short"};

uint32_t readUnsigned(const unsigned char* p, int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return p[0];
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return uint32_t(p[0]) | uint32_t(p[1]) << 8;
    default:
      return readLe32(p);
  }
}

float readFloatComponent(const unsigned char* p, int componentType, bool normalized) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      uint32_t bits = readLe32(p);
      float v;
      std::memcpy(&v, &bits, sizeof v);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? float(double(p[0]) / 255.0) : float(p[0]);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      const uint32_t v = readUnsigned(p, componentType);
      return normalized ? float(double(v) / 65535.0) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE: {  // max(c / 127, -1)
      const int8_t v = static_cast<int8_t>(p[0]);
      return normalized ? float(std::max(double(v) / 127.0, -1.0)) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {  // max(c / 32767, -1)
      const int16_t v = static_cast<int16_t>(uint16_t(readUnsigned(p, componentType)));
      return normalized ? float(std::max(double(v) / 32767.0, -1.0)) : float(v);
    }
    default:
      return 0.0f;  // excluded by AccessorRequirement
  }
}

}  // namespace holocast::cgh::gltf_detail

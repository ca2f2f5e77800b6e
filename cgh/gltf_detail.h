// The glTF importer's parts, shared by its four files (internal to cgh/, not an interface):
// cgh/gltf_container.cpp reads the file, the .glb container, the buffers and the images with
// their URIs; cgh/gltf_accessors.cpp checks and decodes accessors; cgh/gltf_compression.cpp
// decodes meshopt buffer views and Draco primitives; cgh/gltf_import.cpp turns the
// objects (nodes, meshes, materials, textures, skins, animations, lights, cameras) into a Scene.
// Every message is one line that names the file and the object at fault (spec §10).
#pragma once

#include <climits>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <map>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "holocast/cgh/tiny_gltf_include.h"

namespace holocast::cgh::gltf_detail {

// stb_image takes sizes as int, tinygltf the JSON's as unsigned int.
constexpr uint64_t kMaxFileBytes = uint64_t(INT_MAX);

// An accessor without a bufferView is all zeros (spec §3.6.2.3); nothing in the file bounds its
// count, so holocast does.
constexpr uint64_t kMaxZeroAccessorElements = uint64_t(1) << 24;

// linearRgb holds 12 bytes per texel.
constexpr uint64_t kMaxTexturePixels = uint64_t(1) << 26;

constexpr uint64_t kMaxTotalTexturePixels = uint64_t(1) << 28;

// Accessors may share bytes, and many primitives may read one accessor: the arrays decoded from
// the buffers are bounded as a whole, not by the file's size.
constexpr uint64_t kMaxDecodedBytes = uint64_t(1) << 32;

// tinygltf converts extras recursively, and so do nlohmann's dump and integralFloatsToIntegers;
// this bounds their stack use. Real glTF JSON nests less than 20 deep.
constexpr int kMaxJsonDepth = 256;

constexpr uint32_t kGlbMagic = 0x46546C67;      // "glTF"
constexpr uint32_t kGlbChunkJson = 0x4E4F534A;  // "JSON"
constexpr uint32_t kGlbChunkBin = 0x004E4942;   // "BIN\0"

// The length of the valid UTF-8 sequence at p (RFC 3629: no overlongs, surrogates or code
// points above U+10FFFF), or 0.
size_t utf8SequenceLength(const unsigned char* p, size_t left);

// Messages are one line of text (spec §10): tinygltf's messages, names from the file and the
// bytes that nlohmann quotes from broken JSON may hold newlines, control characters and bytes that
// are not UTF-8. Lines are joined with "; ", other control characters become spaces and stray
// bytes '?'.
std::string oneLine(std::string_view text);

// Appended rather than `"'" + ... + "'"`, which trips GCC 12's -Wrestrict false positive
// (GCC bug 105651) at -O2.
std::string quoted(const std::string& name);

// "nodes[3] ('Arm')", or "nodes[3]" for an unnamed one.
std::string pointer(const char* array, size_t index, const std::string& name = {});

// "mesh 'Cube'", or "mesh 0" for an unnamed one: the form of Scene::warnings.
std::string described(const char* kind, size_t index, const std::string& name);

std::string formatNumber(double v);

// --- file access -------------------------------------------------------------------------------

// Reads a regular file: the whole of it (above kMaxFileBytes: refused), or with `prefix` only its
// first *prefix bytes (what a buffer or a .glb's header says it uses: the rest, however large,
// is never read). O_NONBLOCK and the regular-file check keep a FIFO or a device named by a path
// or a URI from blocking the import. More bytes than the memory available
// (cgh/system_memory.h) are refused, naming both, before they are allocated.
bool readRegularFile(const std::string& path, std::vector<unsigned char>* out, std::string* why,
                     std::optional<uint64_t> prefix = std::nullopt);

// tinygltf's file-system callbacks, replaced by ones that refuse: holocast loads buffers and
// images itself (see "buffers and images" below), so tinygltf never touches the file system.
bool fsFileExists(const std::string&, void*);

std::string fsExpandFilePath(const std::string& path, void*);

bool fsReadWholeFile(std::vector<unsigned char>*, std::string* err, const std::string&, void*);

bool fsWriteWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&,
                      void*);

// --- the container: .gltf text or .glb chunks ----------------------------------------------------

// The deepest array/object nesting of a JSON text (strings skipped), to keep tinygltf's
// recursive conversion of extras from overflowing the stack.
int jsonDepth(const unsigned char* text, size_t size);

uint32_t readLe32(const unsigned char* p);

struct GlbChunks {
  const unsigned char* json = nullptr;
  size_t jsonSize = 0;
  const unsigned char* bin = nullptr;  // null: no BIN chunk
  size_t binSize = 0;
};

// Splits a .glb (spec §4.4) into its JSON and BIN chunks, checking every length against the
// file. (tinygltf 2.7 checks the BIN chunk's end without its 8-byte header; it never sees the
// .glb.)
GlbChunks splitGlb(const std::string& file, const std::vector<unsigned char>& bytes);

// --- buffers and images: loaded here, not by tinygltf --------------------------------------------
//
// tinygltf 2.7 loads every buffer and image while it parses, fails the whole file on one it cannot
// read (a .gltf buffer without uri, a URL, a non-base64 data URI) even when nothing uses it, and
// hands an image's bufferView bytes to the decoder without a range check. So `buffers` and
// `images` are taken out of the JSON before tinygltf parses it; buffers are loaded here and one
// that cannot be loaded is refused only when an accessor or an image reads from it; images are
// read only for the textures a material uses.

struct SourceBuffer {
  // The bytes are (*storage)[0, byteLength). Buffers that name the same file share its storage,
  // so that a file of many buffers cannot multiply the memory an import takes.
  std::shared_ptr<const std::vector<unsigned char>> storage;
  size_t byteLength = 0;
  std::string unavailable;  // why the data cannot be had; empty when available
};

struct SourceImage {
  std::string name;
  std::string uri;      // empty when absent
  int bufferView = -1;  // -1 when absent
};

bool startsWithNoCase(const std::string& text, std::string_view prefix);

bool isDataUri(const std::string& uri);

// "data URI" or the reference itself, shortened, for messages.
std::string uriLabel(const std::string& uri);

int hexDigit(char c);

// RFC 3986 §2.1 percent-decoding.
bool percentDecode(std::string_view in, std::string* out);

int base64Digit(char c);

// RFC 4648 base64; '=' padding optional; any other character is an error.
bool base64Decode(std::string_view in, std::vector<unsigned char>* out);

// RFC 2397: data:[<mediatype>][;base64],<data>
bool decodeDataUri(const std::string& uri, std::vector<unsigned char>* out, std::string* why);

// A URI with a scheme ("http:", "file:") is not a relative reference (RFC 3986 §4.2), and
// holocast reads nothing but files next to the glTF.
bool hasScheme(const std::string& uri);

// The file a (non-data) URI names, relative to the glTF's directory.
bool uriPath(const std::string& baseDir, const std::string& uri, std::string* path,
             std::string* why);

// The bytes a buffer's or an image's uri names: a data URI, or a file relative to the glTF.
bool readUri(const std::string& baseDir, const std::string& uri, std::vector<unsigned char>* out,
             std::string* why);

using json = nlohmann::json;

// JSON has one number type, and glTF integers written as 1.0 are valid (the validator accepts
// them); tinygltf 2.7 refuses them where it expects an integer. So integral floats become
// integers. Recursion is bounded by kMaxJsonDepth.
void integralFloatsToIntegers(json& value);

// Spec §3.2: a 2.0 client loads any 2.x asset unless minVersion asks for more than 2.0.
// Spec §3.12: a required extension that holocast does not implement means the asset cannot be
// shown as meant, so it is refused; an unknown used one is ignored with a warning. Checked before
// anything else is read: a glTF 1.0 or an extension may give the other properties another form.
// What the hologram would show with an extension holocast does not implement (for warnings).
std::string ignoredExtensionEffect(const std::string& name);

void checkAssetAndExtensions(const std::string& file, const json& doc,
                             std::vector<std::string>* warnings);

// Loads every buffer of the document (spec §3.6.1): data URI, external file, or (the first
// buffer of a .glb without uri) the BIN chunk.
std::vector<SourceBuffer> loadBuffers(const std::string& file, const json& doc,
                                      const GlbChunks* glb, const std::string& baseDir);

std::vector<SourceImage> collectImages(const std::string& file, const json& doc);

// Primitives whose indices accessor has no bufferView (valid glTF: zeros or sparse, and every
// Draco primitive's), keyed by (mesh, primitive), with that accessor; their "indices" are taken
// out of doc, since tinygltf 2.7 refuses such files whole.
using DetachedIndices = std::map<std::pair<size_t, size_t>, int>;
DetachedIndices detachViewlessIndices(json& doc);

// --- images -------------------------------------------------------------------------------------

// The sRGB EOTF (IEC 61966-2-1), exact in double.
double srgbToLinear(double encoded);

// --- accessors ----------------------------------------------------------------------------------

int componentBytes(int componentType);

int typeComponents(int type);

std::string typeName(int type);

std::string componentName(int componentType, bool normalized);

// What a use of an accessor requires of it.
struct AccessorRequirement {
  int type;                                      // TINYGLTF_TYPE_*
  std::vector<std::pair<int, bool>> components;  // allowed (componentType, normalized)
  const char* description;                       // for messages: "VEC3 float"
  // What the use allows where the file declares KHR_mesh_quantization; null: the same.
  const AccessorRequirement* withQuantization = nullptr;
};

extern const AccessorRequirement kPositionRequirement;

extern const AccessorRequirement kNormalRequirement;

extern const AccessorRequirement kTexcoordRequirement;

// Morph target displacements (spec §3.7.2.2): of POSITION, and of NORMAL.
extern const AccessorRequirement kMorphDeltaRequirement;
extern const AccessorRequirement kMorphNormalDeltaRequirement;

// What KHR_mesh_quantization allows besides, where a file declares it: integer positions
// (normalized or not, dequantized by the node transforms), normalized byte and short normals,
// and integer texture coordinates; morph target deltas likewise (signed only).
extern const AccessorRequirement kQuantizedPositionRequirement;
extern const AccessorRequirement kQuantizedNormalRequirement;
extern const AccessorRequirement kQuantizedTexcoordRequirement;
extern const AccessorRequirement kQuantizedMorphPositionRequirement;
extern const AccessorRequirement kQuantizedMorphNormalRequirement;

// Skinning (spec §3.7.3.1): joint numbers are unsigned byte or short, weights float or
// normalized unsigned byte or short; inverse bind matrices MAT4 float.
extern const AccessorRequirement kJointsRequirement;

extern const AccessorRequirement kWeightsRequirement;

extern const AccessorRequirement kInverseBindRequirement;

// Index accessors are never normalized; the flag is ignored rather than refused.
extern const AccessorRequirement kIndexRequirement;

// Animation samplers (spec §3.11): input times are float; outputs float, and rotations and
// morph weights also normalized integers.
extern const AccessorRequirement kAnimationInputRequirement;

extern const AccessorRequirement kAnimationVec3Requirement;

extern const AccessorRequirement kAnimationRotationRequirement;

extern const AccessorRequirement kAnimationWeightsRequirement;

uint32_t readUnsigned(const unsigned char* p, int componentType);

// One component as float: float as stored, a normalized integer by spec §3.11's rules, or an
// unnormalized integer as its value (KHR_mesh_quantization).
float readFloatComponent(const unsigned char* p, int componentType, bool normalized);

template <typename T>
T readComponent(const unsigned char* p, int componentType, bool normalized) {
  if constexpr (std::is_same_v<T, float>) {
    return readFloatComponent(p, componentType, normalized);
  } else {
    return readUnsigned(p, componentType);
  }
}

// A checked byte range of a buffer view: [offset, offset + size) inside its buffer.
struct ViewBytes {
  const unsigned char* data = nullptr;
  size_t size = 0;
};

// --- compressed meshes (cgh/gltf_compression.cpp) ---------------------------------------------

// The decoded bytes of an EXT_meshopt_compression buffer view (its byteLength of them), or
// Error(Input) naming what is wrong. decodedLimit bounds what may be allocated.
std::vector<unsigned char> decodeMeshoptView(const std::string& file, size_t viewIndex,
                                             const tinygltf::BufferView& view,
                                             const std::vector<SourceBuffer>& buffers,
                                             uint64_t decodedLimit);

// The accessors a KHR_draco_mesh_compression primitive decodes to (its attributes' and its
// indices'), each as tightly packed bytes of the accessor's type and count.
std::map<int, std::vector<unsigned char>> decodeDracoPrimitive(
    const std::string& file, const std::string& primitiveAt, const tinygltf::Model& model,
    const tinygltf::Primitive& primitive, int indicesAccessor, ViewBytes compressed,
    uint64_t decodedLimit);

}  // namespace holocast::cgh::gltf_detail

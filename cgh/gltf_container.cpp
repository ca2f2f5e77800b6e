// glTF import, the file and its container: reading the file, the .gltf text or .glb chunks, and
// the buffers and images with their URIs (data URIs, files beside the glTF), loaded here rather
// than by tinygltf (cgh/gltf_detail.h says why).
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
#include "holocast/cgh/system_memory.h"
#include "holocast/cgh/tiny_gltf_include.h"

namespace holocast::cgh::gltf_detail {


// The length of the valid UTF-8 sequence at p (RFC 3629: no overlongs, surrogates or code
// points above U+10FFFF), or 0.
size_t utf8SequenceLength(const unsigned char* p, size_t left) {
  if (p[0] < 0x80) return 1;
  size_t length = p[0] >= 0xF0 ? 4 : p[0] >= 0xE0 ? 3 : p[0] >= 0xC2 ? 2 : 0;
  if (length == 0 || length > left || p[0] > 0xF4) return 0;
  for (size_t i = 1; i < length; ++i)
    if ((p[i] & 0xC0) != 0x80) return 0;
  if (p[0] == 0xE0 && p[1] < 0xA0) return 0;  // overlong
  if (p[0] == 0xED && p[1] > 0x9F) return 0;  // surrogate
  if (p[0] == 0xF0 && p[1] < 0x90) return 0;  // overlong
  if (p[0] == 0xF4 && p[1] > 0x8F) return 0;  // above U+10FFFF
  return length;
}

std::string oneLine(std::string_view text) {
  std::string out;
  std::string line;
  auto flush = [&] {
    size_t first = line.find_first_not_of(' ');
    size_t last = line.find_last_not_of(' ');
    if (first != std::string::npos) {
      if (!out.empty()) out += "; ";
      out += line.substr(first, last - first + 1);
    }
    line.clear();
  };
  const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
  for (size_t i = 0; i < text.size();) {
    unsigned char c = bytes[i];
    if (c == '\n' || c == '\r') {
      flush();
      ++i;
    } else if (c < 0x20 || c == 0x7f) {
      line += ' ';
      ++i;
    } else if (size_t length = utf8SequenceLength(bytes + i, text.size() - i)) {
      line.append(text.data() + i, length);
      i += length;
    } else {
      line += '?';
      ++i;
    }
  }
  flush();
  return out;
}

std::string quoted(const std::string& name) {
  std::string s(1, '\'');
  s += oneLine(name);
  s += '\'';
  return s;
}

std::string pointer(const char* array, size_t index, const std::string& name) {
  std::string s = std::string(array) + "[" + std::to_string(index) + "]";
  if (!name.empty()) s += " (" + quoted(name) + ")";
  return s;
}

std::string described(const char* kind, size_t index, const std::string& name) {
  return std::string(kind) + " " + (name.empty() ? std::to_string(index) : quoted(name));
}

std::string formatNumber(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

bool readRegularFile(const std::string& path, std::vector<unsigned char>* out, std::string* why,
                     std::optional<uint64_t> prefix) {
  int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    *why = std::error_code(errno, std::generic_category()).message();
    return false;
  }
  struct FdCloser {
    int fd;
    ~FdCloser() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    *why = std::error_code(errno, std::generic_category()).message();
    return false;
  }
  if (S_ISDIR(st.st_mode)) {
    *why = "is a directory";
    return false;
  }
  if (!S_ISREG(st.st_mode)) {
    *why = "not a regular file";
    return false;
  }
  const uint64_t wanted = prefix ? std::min<uint64_t>(*prefix, uint64_t(st.st_size)) : uint64_t(st.st_size);
  if (wanted > kMaxFileBytes) {
    *why = "larger than holocast's limit of " + std::to_string(kMaxFileBytes) + " bytes";
    return false;
  }
  if (const AvailableMemory memory = availableMemory(); memory.known() && wanted > memory.bytes) {
    *why = std::to_string(wanted) + " bytes to read need " + describeShortfall(wanted, memory);
    return false;
  }
  out->resize(size_t(wanted));
  size_t done = 0;
  while (done < out->size()) {
    ssize_t n = ::read(fd, out->data() + done, out->size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      *why = std::error_code(errno, std::generic_category()).message();
      return false;
    }
    if (n == 0) break;  // the file shrank while being read
    done += size_t(n);
  }
  out->resize(done);
  return true;
}

bool fsFileExists(const std::string&, void*) { return false; }

std::string fsExpandFilePath(const std::string& path, void*) { return path; }

bool fsReadWholeFile(std::vector<unsigned char>*, std::string* err, const std::string&, void*) {
  if (err) *err += "holocast reads buffers and images itself";
  return false;
}

bool fsWriteWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&,
                      void*) {
  if (err) *err += "holocast does not write glTF files";
  return false;
}

int jsonDepth(const unsigned char* text, size_t size) {
  int depth = 0, deepest = 0;
  bool inString = false;
  for (size_t i = 0; i < size; ++i) {
    unsigned char c = text[i];
    if (inString) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        inString = false;
      }
    } else if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
      if (deepest > kMaxJsonDepth) return deepest;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

uint32_t readLe32(const unsigned char* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

GlbChunks splitGlb(const std::string& file, const std::vector<unsigned char>& bytes) {
  auto fail = [&](const std::string& what) { throwInput(oneLine(file + ": " + what)); };
  if (bytes.size() < 12)
    fail("truncated .glb: the 12-byte header is cut off at " + std::to_string(bytes.size()) +
         " bytes");
  uint32_t version = readLe32(&bytes[4]);
  uint32_t length = readLe32(&bytes[8]);
  if (version != 2) fail("glb version " + std::to_string(version) + " is not supported (2 is)");
  if (length > bytes.size())
    fail("truncated .glb: the header says " + std::to_string(length) + " bytes, the file has " +
         std::to_string(bytes.size()));
  if (length < 12)
    fail("glb header length " + std::to_string(length) + " is shorter than the header");
  // Bytes past `length` are not part of the glTF (spec §4.4.2): ignored.
  GlbChunks chunks;
  size_t offset = 12;
  int index = 0;
  while (offset < length) {
    if (length - offset < 8)
      fail("truncated .glb: chunk " + std::to_string(index) + " header at byte " +
           std::to_string(offset) + " is cut off");
    uint32_t chunkLength = readLe32(&bytes[offset]);
    uint32_t chunkType = readLe32(&bytes[offset + 4]);
    if (chunkLength > length - offset - 8)
      fail("truncated .glb: chunk " + std::to_string(index) + " at byte " + std::to_string(offset) +
           " claims " + std::to_string(chunkLength) + " bytes, only " +
           std::to_string(length - offset - 8) + " remain");
    const unsigned char* data = &bytes[offset + 8];
    if (index == 0) {
      if (chunkType != kGlbChunkJson) fail("glb: the first chunk is not the JSON chunk");
      chunks.json = data;
      chunks.jsonSize = chunkLength;
    } else if (chunkType == kGlbChunkJson) {
      fail("glb: chunk " + std::to_string(index) + " is a second JSON chunk");
    } else if (chunkType == kGlbChunkBin) {
      if (index != 1) fail("glb: the BIN chunk must directly follow the JSON chunk");
      chunks.bin = data;
      chunks.binSize = chunkLength;
    }
    // Chunks of other types are skipped (spec §4.4.3.1).
    offset += 8 + size_t(chunkLength);
    ++index;
  }
  if (!chunks.json) fail("glb: no JSON chunk");
  if (chunks.jsonSize == 0) fail("glb: the JSON chunk is empty");
  return chunks;
}

bool startsWithNoCase(const std::string& text, std::string_view prefix) {
  if (text.size() < prefix.size()) return false;
  for (size_t i = 0; i < prefix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(text[i])) != prefix[i]) return false;
  return true;
}

bool isDataUri(const std::string& uri) { return startsWithNoCase(uri, "data:"); }

std::string uriLabel(const std::string& uri) {
  return isDataUri(uri) ? std::string("data URI") : "URI " + quoted(uri.substr(0, 200));
}

int hexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool percentDecode(std::string_view in, std::string* out) {
  out->clear();
  for (size_t i = 0; i < in.size(); ++i) {
    if (in[i] != '%') {
      *out += in[i];
      continue;
    }
    if (i + 2 >= in.size()) return false;
    int hi = hexDigit(in[i + 1]), lo = hexDigit(in[i + 2]);
    if (hi < 0 || lo < 0) return false;
    *out += char(hi * 16 + lo);
    i += 2;
  }
  return true;
}

int base64Digit(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

bool base64Decode(std::string_view in, std::vector<unsigned char>* out) {
  while (!in.empty() && in.back() == '=') in.remove_suffix(1);
  if (in.size() % 4 == 1) return false;
  out->clear();
  out->reserve(in.size() / 4 * 3 + 2);
  uint32_t bits = 0;
  int count = 0;
  for (char c : in) {
    int v = base64Digit(c);
    if (v < 0) return false;
    bits = (bits << 6) | uint32_t(v);
    if (++count == 4) {
      out->push_back(static_cast<unsigned char>(bits >> 16));
      out->push_back(static_cast<unsigned char>(bits >> 8));
      out->push_back(static_cast<unsigned char>(bits));
      bits = 0;
      count = 0;
    }
  }
  if (count == 2) out->push_back(static_cast<unsigned char>(bits >> 4));
  if (count == 3) {
    out->push_back(static_cast<unsigned char>(bits >> 10));
    out->push_back(static_cast<unsigned char>(bits >> 2));
  }
  return true;
}

bool decodeDataUri(const std::string& uri, std::vector<unsigned char>* out, std::string* why) {
  size_t comma = uri.find(',');
  if (comma == std::string::npos) {
    *why = "data URI without ','";
    return false;
  }
  std::string_view header(uri.data() + 5, comma - 5);
  std::string_view payload(uri.data() + comma + 1, uri.size() - comma - 1);
  const bool base64 = header.size() >= 7 && header.substr(header.size() - 7) == ";base64";
  if (base64) {
    if (!base64Decode(payload, out)) {
      *why = "data URI with invalid base64";
      return false;
    }
    return true;
  }
  std::string text;
  if (!percentDecode(payload, &text)) {
    *why = "data URI with a malformed %-escape";
    return false;
  }
  out->assign(text.begin(), text.end());
  return true;
}

bool hasScheme(const std::string& uri) {
  size_t colon = uri.find(':');
  if (colon == std::string::npos || colon == 0) return false;
  if (uri.find_first_of("/?#") < colon) return false;
  if (!std::isalpha(static_cast<unsigned char>(uri[0]))) return false;
  for (size_t i = 1; i < colon; ++i) {
    unsigned char c = static_cast<unsigned char>(uri[i]);
    if (!std::isalnum(c) && c != '+' && c != '-' && c != '.') return false;
  }
  return true;
}

bool uriPath(const std::string& baseDir, const std::string& uri, std::string* path,
             std::string* why) {
  if (hasScheme(uri)) {
    *why = uriLabel(uri) + " is not a relative reference to a file";
    return false;
  }
  std::string relative;
  if (!percentDecode(uri, &relative) || relative.find('\0') != std::string::npos) {
    *why = uriLabel(uri) + " is malformed";
    return false;
  }
  *path = baseDir.empty() ? relative : (std::filesystem::path(baseDir) / relative).string();
  return true;
}

bool readUri(const std::string& baseDir, const std::string& uri, std::vector<unsigned char>* out,
             std::string* why) {
  if (isDataUri(uri)) return decodeDataUri(uri, out, why);
  std::string path, reason;
  if (!uriPath(baseDir, uri, &path, why)) return false;
  if (!readRegularFile(path, out, &reason)) {
    *why = "cannot read " + uriLabel(uri) + ": " + reason;
    return false;
  }
  return true;
}

void integralFloatsToIntegers(json& value) {
  if (value.is_number_float()) {
    double v = value.get<double>();
    if (v == std::floor(v) && std::abs(v) < 9007199254740992.0) value = int64_t(v);
  } else if (value.is_array() || value.is_object()) {
    for (json& child : value) integralFloatsToIntegers(child);
  }
}

void checkAssetAndExtensions(const std::string& file, const json& doc,
                             std::vector<std::string>* warnings) {
  auto fail = [&](const std::string& where, const std::string& what) {
    throwInput(oneLine(file + ": " + where + ": " + what));
  };
  auto version = [&](const char* field, int* major, int* minor) {
    const json& asset = doc.at("asset");
    auto found = asset.find(field);
    if (found == asset.end()) return false;
    const std::string where = std::string("asset.") + field;
    if (!found->is_string()) fail(where, "is not a string");
    const std::string v = found->get<std::string>();
    size_t dot = v.find('.');
    bool wellFormed =
        dot != std::string::npos && dot > 0 && dot < 7 && dot + 1 < v.size() && v.size() - dot < 8;
    for (size_t i = 0; wellFormed && i < v.size(); ++i)
      wellFormed = i == dot || (v[i] >= '0' && v[i] <= '9');
    if (!wellFormed) fail(where, quoted(v) + " is not of the form <major>.<minor>");
    *major = std::stoi(v.substr(0, dot));
    *minor = std::stoi(v.substr(dot + 1));
    return true;
  };
  int major = 0, minor = 0;
  if (!version("version", &major, &minor)) fail("asset.version", "is missing");
  if (major != 2)
    fail("asset.version", "glTF " + std::to_string(major) + "." + std::to_string(minor) +
                              " is not supported (holocast reads glTF 2.x)");
  if (version("minVersion", &major, &minor) && (major != 2 || minor != 0))
    fail("asset.minVersion", "the asset needs glTF " + std::to_string(major) + "." +
                                 std::to_string(minor) + "; holocast implements glTF 2.0");

  static const std::array<std::string_view, 6> kImplemented = {
      "KHR_lights_punctual",        "KHR_mesh_quantization",           "EXT_meshopt_compression",
      "KHR_draco_mesh_compression", "KHR_materials_emissive_strength", "KHR_texture_transform"};
  auto names = [&](const char* field) {
    std::vector<std::string> list;
    auto found = doc.find(field);
    if (found == doc.end()) return list;
    if (!found->is_array()) fail(field, "is not an array");
    for (size_t i = 0; i < found->size(); ++i) {
      if (!(*found)[i].is_string())
        fail(std::string(field) + "[" + std::to_string(i) + "]", "is not a string");
      std::string name = (*found)[i].get<std::string>();
      if (std::find(kImplemented.begin(), kImplemented.end(), name) == kImplemented.end())
        list.push_back(std::move(name));
    }
    return list;
  };
  for (const std::string& name : names("extensionsRequired"))
    throwInput(oneLine(file + ": extension " + quoted(name) + " is required but not supported"));
  for (const std::string& name : names("extensionsUsed"))
    warnings->push_back(oneLine("extension " + quoted(name) + " is not supported: " +
                                ignoredExtensionEffect(name)));
}

std::string ignoredExtensionEffect(const std::string& name) {
  // What the hologram would have shown with the extension, for those a user is likely to meet.
  static const std::map<std::string, std::string, std::less<>> kEffects = {
      {"KHR_materials_unlit", "the material would be unlit; holocast shades it by spec §3"},
      {"KHR_materials_pbrSpecularGlossiness",
       "the diffuse factor and texture would be the base colour; the material's own "
       "baseColorFactor is used"},
      {"KHR_materials_transmission", "light would pass through the surface; it is shaded opaque"},
      {"KHR_materials_volume", "the volume's attenuation would tint what lies behind; it is shaded opaque"},
      {"KHR_materials_ior", "the index of refraction only matters for specular and transmitted "
                            "light, which spec §3's diffuse model has none of"},
      {"KHR_materials_clearcoat", "a specular coat would add glints; shading is diffuse only"},
      {"KHR_materials_sheen", "a sheen would brighten grazing angles; shading is diffuse only"},
      {"KHR_materials_specular", "the specular strength only matters for glints; shading is diffuse only"},
      {"KHR_materials_iridescence", "thin-film colours only matter for glints; shading is diffuse only"},
      {"KHR_materials_anisotropy", "anisotropic glints; shading is diffuse only"},
      {"KHR_materials_dispersion", "dispersion only matters for transmitted light; it is shaded opaque"},
      {"KHR_materials_variants", "other material variants could be chosen; the default materials are used"},
      {"KHR_texture_basisu", "its KTX2 textures would be used; holocast decodes PNG and JPEG, so "
                             "materials whose only image is KTX2 are untextured"},
      {"EXT_texture_webp", "its WebP textures would be used; holocast decodes PNG and JPEG, so "
                           "materials whose only image is WebP are untextured"},
      {"EXT_texture_avif", "its AVIF textures would be used; holocast decodes PNG and JPEG, so "
                           "materials whose only image is AVIF are untextured"},
      {"KHR_animation_pointer", "animations of material, light and camera properties would play; "
                                "only node transforms and morph weights play"},
      {"KHR_node_visibility", "hidden nodes would not be rendered; every node is"},
      {"EXT_mesh_gpu_instancing", "the mesh would appear once per instance transform; it appears "
                                  "once, at its node"},
      {"MSFT_lod", "coarser levels of detail would be available; the finest is used"},
      {"KHR_xmp_json_ld", "metadata only: the hologram is the same"},
  };
  auto found = kEffects.find(name);
  return found != kEffects.end() ? found->second
                                 : "unknown to holocast: what it adds to the file is left out";
}

std::vector<SourceBuffer> loadBuffers(const std::string& file, const json& doc,
                                      const GlbChunks* glb, const std::string& baseDir) {
  auto fail = [&](const std::string& where, const std::string& what) {
    throwInput(oneLine(file + ": " + where + ": " + what));
  };
  std::vector<SourceBuffer> buffers;
  using FileId = std::pair<uint64_t, uint64_t>;  // st_dev, st_ino
  // A file is read as far as its buffers reach (byteLength), never whole: a .bin of gigabytes
  // behind a buffer of a few bytes costs those bytes. `whole`: the read reached the file's end.
  struct Read {
    std::shared_ptr<const std::vector<unsigned char>> data;
    bool whole = false;
  };
  std::map<FileId, Read> files;
  auto found = doc.find("buffers");
  if (found == doc.end()) return buffers;
  if (!found->is_array()) fail("buffers", "is not an array");
  for (size_t i = 0; i < found->size(); ++i) {
    const json& source = (*found)[i];
    const std::string at = "buffers[" + std::to_string(i) + "]";
    if (!source.is_object()) fail(at, "is not an object");
    auto byteLength = source.find("byteLength");
    if (byteLength == source.end() || !byteLength->is_number())
      fail(at + ".byteLength", "is missing or not a number");
    const double length = byteLength->get<double>();
    if (!(length >= 1 && length <= double(kMaxFileBytes)) || length != std::floor(length))
      fail(at + ".byteLength", formatNumber(length) + " is not a byte count in [1, 2^31)");
    SourceBuffer buffer;
    buffer.byteLength = size_t(length);
    auto uri = source.find("uri");
    if (uri != source.end()) {
      if (!uri->is_string()) fail(at + ".uri", "is not a string");
      const std::string& text = uri->get_ref<const std::string&>();
      std::string why, path;
      if (isDataUri(text)) {
        auto data = std::make_shared<std::vector<unsigned char>>();
        if (decodeDataUri(text, data.get(), &why)) buffer.storage = std::move(data);
      } else if (uriPath(baseDir, text, &path, &why)) {
        // One read per file, however many buffers (and spellings of its path) name it, unless
        // a later buffer reaches further than the first read did.
        struct stat st {};
        const bool known = ::stat(path.c_str(), &st) == 0;
        const FileId id{uint64_t(st.st_dev), uint64_t(st.st_ino)};
        if (auto cached = files.find(id); known && cached != files.end() &&
                                          (cached->second.whole || cached->second.data->size() >= buffer.byteLength)) {
          buffer.storage = cached->second.data;
        } else {
          auto data = std::make_shared<std::vector<unsigned char>>();
          std::string reason;
          if (readRegularFile(path, data.get(), &reason, buffer.byteLength)) {
            const bool whole = data->size() < buffer.byteLength;
            buffer.storage = std::move(data);
            if (known) files[id] = {buffer.storage, whole};
          } else {
            why = "cannot read " + uriLabel(text) + ": " + reason;
          }
        }
      }
      if (!buffer.storage) buffer.unavailable = why;
    } else if (glb && i == 0) {
      if (glb->bin)
        buffer.storage =
            std::make_shared<std::vector<unsigned char>>(glb->bin, glb->bin + glb->binSize);
      else
        buffer.unavailable = "the .glb has no BIN chunk";
    } else {
      buffer.unavailable =
          glb ? "has no uri (only the first buffer of a .glb is its BIN chunk)" : "has no uri";
    }
    // A .glb's BIN chunk may carry up to 3 bytes of padding past byteLength (spec §4.4.3.3), and
    // a file may hold more than its buffer.
    if (buffer.storage && buffer.storage->size() < buffer.byteLength) {
      buffer.unavailable = "holds " + std::to_string(buffer.storage->size()) +
                           " bytes, byteLength says " + std::to_string(buffer.byteLength);
      buffer.storage = nullptr;
    }
    buffers.push_back(std::move(buffer));
  }
  return buffers;
}

std::vector<SourceImage> collectImages(const std::string& file, const json& doc) {
  auto fail = [&](const std::string& where, const std::string& what) {
    throwInput(oneLine(file + ": " + where + ": " + what));
  };
  std::vector<SourceImage> images;
  auto found = doc.find("images");
  if (found == doc.end()) return images;
  if (!found->is_array()) fail("images", "is not an array");
  for (size_t i = 0; i < found->size(); ++i) {
    const json& source = (*found)[i];
    const std::string at = "images[" + std::to_string(i) + "]";
    if (!source.is_object()) fail(at, "is not an object");
    SourceImage image;
    if (auto name = source.find("name"); name != source.end() && name->is_string())
      image.name = name->get<std::string>();
    if (auto uri = source.find("uri"); uri != source.end()) {
      if (!uri->is_string()) fail(at + ".uri", "is not a string");
      image.uri = uri->get<std::string>();
    }
    if (auto view = source.find("bufferView"); view != source.end()) {
      if (!view->is_number_integer() || view->get<int64_t>() < 0 || view->get<int64_t>() > INT_MAX)
        fail(at + ".bufferView", "is not an index");
      image.bufferView = int(view->get<int64_t>());
    }
    images.push_back(std::move(image));
  }
  return images;
}

DetachedIndices detachViewlessIndices(json& doc) {
  DetachedIndices detached;
  auto meshes = doc.find("meshes");
  auto accessors = doc.find("accessors");
  if (meshes == doc.end() || !meshes->is_array() || accessors == doc.end() || !accessors->is_array())
    return detached;  // tinygltf and the importer report what is wrong
  for (size_t m = 0; m < meshes->size(); ++m) {
    json& mesh = (*meshes)[m];
    if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
    json& primitives = mesh["primitives"];
    for (size_t p = 0; p < primitives.size(); ++p) {
      json& primitive = primitives[p];
      if (!primitive.is_object()) continue;
      auto indices = primitive.find("indices");
      if (indices == primitive.end() || !indices->is_number_integer()) continue;
      const int64_t a = indices->get<int64_t>();
      if (a < 0 || size_t(a) >= accessors->size() || !(*accessors)[size_t(a)].is_object() ||
          (*accessors)[size_t(a)].contains("bufferView"))
        continue;
      detached[{m, p}] = int(a);
      primitive.erase(indices);
    }
  }
  return detached;
}

double srgbToLinear(double encoded) {
  return encoded <= 0.04045 ? encoded / 12.92 : std::pow((encoded + 0.055) / 1.055, 2.4);
}

}  // namespace holocast::cgh::gltf_detail

// Reading PREFIX.npy / PREFIX.png back with PREFIX.json (spec §7, §8); see hologram_input.h.
// The .npy layout follows numpy's format description (numpy/lib/format.py, versions 1.0–3.0):
// the magic "\x93NUMPY", a major and minor version byte, the header length (uint16 LE for 1.x,
// uint32 LE for 2.x and 3.x), the header — a Python dict literal with the keys 'descr',
// 'fortran_order' and 'shape' — and the raw data.
#include "holocast/cgh/hologram_input.h"

#include <stb_image.h>  // the decoder is libstb (Debian's stb package)

#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <numbers>
#include <optional>
#include <span>
#include <string_view>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

#include "holocast/cgh/error.h"
#include "holocast/cgh/png_check.h"

namespace holocast::cgh {
namespace {

namespace fs = std::filesystem;

// Far beyond any SLM (a 16384² complex128 field is 4 GiB), and within what a PNG decoder takes.
constexpr uint64_t kMaxFileBytes = uint64_t(1) << 34;
constexpr uint64_t kMaxPngBytes = uint64_t(INT_MAX);

[[noreturn]] void fail(const std::string& path, const std::string& problem) {
  throwInput("'" + path + "' " + problem);
}

std::string lowerExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

std::vector<uint8_t> readWholeFile(const std::string& path, uint64_t limit) {
  std::error_code ec;
  fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) fail(path, "cannot be read: no such file");
  if (fs::is_directory(status)) fail(path, "is a directory, not a file");
  std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!file) fail(path, std::string("cannot be read: ") + std::strerror(errno));
  std::vector<uint8_t> bytes;
  uint8_t chunk[1 << 16];
  for (;;) {
    size_t got = std::fread(chunk, 1, sizeof chunk, file.get());
    if (got > 0) {
      if (bytes.size() + got > limit) {
        fail(path, "is larger than holocast's limit of " + std::to_string(limit) + " bytes");
      }
      bytes.insert(bytes.end(), chunk, chunk + got);
    }
    if (got < sizeof chunk) {
      if (std::ferror(file.get())) fail(path, std::string("cannot be read: ") + std::strerror(errno));
      break;
    }
  }
  return bytes;
}

// --- the sidecar -------------------------------------------------------------------------------

struct Sidecar {
  double wavelength = 0, pitch = 0;
  std::optional<int64_t> width, height;
};

double positiveLength(const nlohmann::json& doc, const char* key, const std::string& path) {
  auto it = doc.find(key);
  if (it == doc.end()) fail(path, std::string("has no \"") + key + "\"");
  if (!it->is_number()) fail(path, std::string("\"") + key + "\" is not a number");
  double value = it->get<double>();
  if (!std::isfinite(value) || value <= 0) {
    fail(path, std::string("\"") + key + "\" is " + it->dump() + ", not a positive length");
  }
  return value;
}

std::optional<int64_t> optionalSide(const nlohmann::json& doc, const char* key,
                                    const std::string& path) {
  auto it = doc.find(key);
  if (it == doc.end() || it->is_null()) return std::nullopt;
  if (!it->is_number_integer()) fail(path, std::string("\"") + key + "\" is not an integer");
  return it->get<int64_t>();
}

Sidecar parseSidecar(std::string_view text, const std::string& path) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    fail(path, "is not valid JSON (at byte " + std::to_string(e.byte) + ")");
  } catch (const nlohmann::json::exception& e) {
    // A number beyond a double (1e400) is an out_of_range, not a parse_error.
    fail(path, std::string("is not valid JSON: ") + e.what());
  }
  if (!doc.is_object()) fail(path, "is not a JSON object");
  Sidecar sidecar;
  sidecar.wavelength = positiveLength(doc, "wavelength_m", path);
  sidecar.pitch = positiveLength(doc, "pitch_m", path);
  sidecar.width = optionalSide(doc, "width", path);
  sidecar.height = optionalSide(doc, "height", path);
  return sidecar;
}

Sidecar readSidecar(const std::string& path, const std::string& imagePath) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    fail(path, "is missing: it gives the wavelength and pitch of '" + imagePath + "'");
  }
  const std::vector<uint8_t> bytes = readWholeFile(path, uint64_t(1) << 26);
  return parseSidecar(
      std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path);
}

void checkSizeAgainstSidecar(const Sidecar& sidecar, const std::string& sidecarPath,
                             const std::string& imagePath, int width, int height) {
  if ((sidecar.width && *sidecar.width != width) || (sidecar.height && *sidecar.height != height)) {
    fail(imagePath, "is " + std::to_string(width) + "x" + std::to_string(height) + " but '" +
                        sidecarPath + "' says " +
                        (sidecar.width ? std::to_string(*sidecar.width) : std::string("?")) + "x" +
                        (sidecar.height ? std::to_string(*sidecar.height) : std::string("?")));
  }
}

// --- .npy --------------------------------------------------------------------------------------

// The header dict, as numpy writes it: {'descr': '<c8', 'fortran_order': False, 'shape': (H, W), }
struct NpyHeader {
  std::string descr;
  bool fortranOrder = false;
  std::vector<int64_t> shape;
};

class HeaderParser {
 public:
  HeaderParser(std::string_view text, const std::string& path) : s_(text), path_(path) {}

  NpyHeader parse() {
    NpyHeader header;
    bool haveDescr = false, haveOrder = false, haveShape = false;
    expect('{');
    for (;;) {
      skipSpace();
      if (peek() == '}') break;
      std::string key = quoted();
      expect(':');
      skipSpace();
      if (key == "descr") {
        if (peek() != '\'' && peek() != '"') bad("its dtype is not a simple type");
        header.descr = quoted();
        haveDescr = true;
      } else if (key == "fortran_order") {
        header.fortranOrder = boolean();
        haveOrder = true;
      } else if (key == "shape") {
        header.shape = tuple();
        haveShape = true;
      } else {
        bad("has the unexpected header key '" + printable(key) + "'");
      }
      skipSpace();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      skipSpace();
      if (peek() != '}') bad("has a malformed header");
      break;
    }
    expect('}');
    if (!haveDescr || !haveOrder || !haveShape) {
      bad("has a header without 'descr', 'fortran_order' and 'shape'");
    }
    return header;
  }

 private:
  [[noreturn]] void bad(const std::string& problem) const { fail(path_, problem); }
  char peek() const { return pos_ < s_.size() ? s_[pos_] : '\0'; }
  void skipSpace() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  void expect(char c) {
    skipSpace();
    if (peek() != c) bad("has a malformed header");
    ++pos_;
  }
  std::string quoted() {
    skipSpace();
    char quote = peek();
    if (quote != '\'' && quote != '"') bad("has a malformed header");
    size_t end = s_.find(quote, pos_ + 1);
    if (end == std::string_view::npos) bad("has a malformed header");
    std::string value(s_.substr(pos_ + 1, end - pos_ - 1));
    pos_ = end + 1;
    return value;
  }
  bool boolean() {
    if (s_.substr(pos_, 4) == "True") {
      pos_ += 4;
      return true;
    }
    if (s_.substr(pos_, 5) == "False") {
      pos_ += 5;
      return false;
    }
    bad("has a malformed 'fortran_order'");
  }
  std::vector<int64_t> tuple() {
    std::vector<int64_t> values;
    expect('(');
    for (;;) {
      skipSpace();
      if (peek() == ')') break;
      if (!std::isdigit(static_cast<unsigned char>(peek()))) bad("has a malformed 'shape'");
      int64_t value = 0;
      while (std::isdigit(static_cast<unsigned char>(peek()))) {
        value = value * 10 + (peek() - '0');
        if (value > INT_MAX) bad("has a side beyond " + std::to_string(INT_MAX) + " in 'shape'");
        ++pos_;
      }
      values.push_back(value);
      skipSpace();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      if (peek() != ')') bad("has a malformed 'shape'");
    }
    expect(')');
    return values;
  }
  // The key in an error message, with anything unprintable replaced, so it stays one line.
  static std::string printable(const std::string& text) {
    std::string out = text.substr(0, 40);
    for (char& c : out) {
      if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
    }
    return out;
  }

  std::string_view s_;
  const std::string& path_;
  size_t pos_ = 0;
};

template <class T>
T loadLittleOrBig(const uint8_t* p, bool bigEndian) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (bigEndian != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
  T value;
  std::memcpy(&value, b, sizeof(T));
  return value;
}

ComplexField decodeNpy(std::span<const uint8_t> bytes, const std::string& path,
                       const Sidecar& sidecar, const std::string& sidecarPath) {
  static const uint8_t kMagic[6] = {0x93, 'N', 'U', 'M', 'P', 'Y'};
  if (bytes.size() < 10 || std::memcmp(bytes.data(), kMagic, 6) != 0) {
    fail(path, "is not a .npy file (no \\x93NUMPY magic)");
  }
  const int major = bytes[6];
  size_t headerLength = 0, headerStart = 0;
  if (major == 1) {
    headerLength = size_t(bytes[8]) | size_t(bytes[9]) << 8;
    headerStart = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) fail(path, "is truncated in its header");
    headerLength = size_t(bytes[8]) | size_t(bytes[9]) << 8 | size_t(bytes[10]) << 16 |
                   size_t(bytes[11]) << 24;
    headerStart = 12;
  } else {
    fail(path, "has .npy format version " + std::to_string(major) + "." +
                   std::to_string(bytes[7]) + " (1.0 to 3.0 are read)");
  }
  if (headerLength > bytes.size() - headerStart) fail(path, "is truncated in its header");
  std::string_view headerText(reinterpret_cast<const char*>(bytes.data() + headerStart),
                              headerLength);
  NpyHeader header = HeaderParser(headerText, path).parse();

  size_t itemSize = 0;
  bool bigEndian = false;
  if (header.descr == "<c8" || header.descr == ">c8") {
    itemSize = 8;
  } else if (header.descr == "<c16" || header.descr == ">c16") {
    itemSize = 16;
  } else {
    std::string shown = header.descr.substr(0, 16);
    for (char& c : shown) {
      if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
    }
    fail(path, "has dtype '" + shown + "', expected '<c8' (complex64) or '<c16' (complex128)");
  }
  bigEndian = header.descr[0] == '>';
  if (header.shape.size() != 2) {
    fail(path, "has " + std::to_string(header.shape.size()) +
                   " dimensions, expected 2 (height, width)");
  }
  const int64_t height = header.shape[0], width = header.shape[1];
  if (height < 1 || width < 1) {
    fail(path, "is empty (shape (" + std::to_string(height) + ", " + std::to_string(width) + "))");
  }
  const uint64_t count = uint64_t(height) * uint64_t(width);
  const uint64_t available = bytes.size() - (headerStart + headerLength);
  if (count > available / itemSize) {
    fail(path, "is truncated: " + std::to_string(available) + " bytes of data, expected " +
                   std::to_string(count) + " x " + std::to_string(itemSize));
  }
  if (count * itemSize != available) {
    fail(path, "has " + std::to_string(available - count * itemSize) +
                   " bytes after the data of shape (" + std::to_string(height) + ", " +
                   std::to_string(width) + ")");
  }
  checkSizeAgainstSidecar(sidecar, sidecarPath, path, int(width), int(height));

  ComplexField field;
  field.width = int(width);
  field.height = int(height);
  field.pitch = sidecar.pitch;
  field.wavelength = sidecar.wavelength;
  field.values.resize(count);
  const uint8_t* data = bytes.data() + headerStart + headerLength;
  for (uint64_t k = 0; k < count; ++k) {
    const uint8_t* p = data + k * itemSize;
    double re, im;
    if (itemSize == 8) {
      re = loadLittleOrBig<float>(p, bigEndian);
      im = loadLittleOrBig<float>(p + 4, bigEndian);
    } else {
      re = loadLittleOrBig<double>(p, bigEndian);
      im = loadLittleOrBig<double>(p + 8, bigEndian);
    }
    // Fortran order stores column i (all rows) contiguously: element k is (row k % H, col k / H).
    const uint64_t row = header.fortranOrder ? k % uint64_t(height) : k / uint64_t(width);
    const uint64_t col = header.fortranOrder ? k / uint64_t(height) : k % uint64_t(width);
    if (!std::isfinite(re) || !std::isfinite(im)) {
      fail(path, "has a sample that is not finite at row " + std::to_string(row) + ", column " +
                     std::to_string(col));
    }
    field.values[row * uint64_t(width) + col] = {re, im};
  }
  return field;
}

// --- .png --------------------------------------------------------------------------------------

ComplexField decodeKinoform(std::span<const uint8_t> bytes, const std::string& path,
                            const Sidecar& sidecar, const std::string& sidecarPath) {
  if (bytes.size() > kMaxPngBytes) {
    fail(path, "is larger than holocast's limit of " + std::to_string(kMaxPngBytes) + " bytes");
  }
  static const uint8_t kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kPng, 8) != 0) {
    fail(path, "is not a PNG file");
  }
  if (const std::string problem = pngChunkProblem(bytes); !problem.empty()) {
    fail(path, "cannot be decoded: " + problem);
  }
  const int size = int(bytes.size());
  int width = 0, height = 0, channels = 0;
  if (!stbi_info_from_memory(bytes.data(), size, &width, &height, &channels)) {
    fail(path, std::string("cannot be decoded: ") + stbi_failure_reason());
  }
  if (stbi_is_16_bit_from_memory(bytes.data(), size)) {
    fail(path, "is a 16-bit PNG, expected an 8-bit gray kinoform");
  }
  if (channels != 1) {
    fail(path, "has " + std::to_string(channels) + " channels, expected an 8-bit gray kinoform");
  }
  stbi_set_flip_vertically_on_load_thread(0);  // row 0 at the top
  std::unique_ptr<stbi_uc, void (*)(void*)> pixels(
      stbi_load_from_memory(bytes.data(), size, &width, &height, &channels, 1), stbi_image_free);
  if (!pixels) fail(path, std::string("cannot be decoded: ") + stbi_failure_reason());
  if (width < 1 || height < 1) fail(path, "decodes to an empty image");
  checkSizeAgainstSidecar(sidecar, sidecarPath, path, width, height);

  // spec §7: g = round(256 · phase / 2π) mod 256, so gray level g is the phase 2π g / 256.
  std::complex<double> levels[256];
  for (int g = 0; g < 256; ++g) levels[g] = std::polar(1.0, 2 * std::numbers::pi * g / 256.0);
  ComplexField field;
  field.width = width;
  field.height = height;
  field.pitch = sidecar.pitch;
  field.wavelength = sidecar.wavelength;
  const size_t count = size_t(width) * size_t(height);
  field.values.resize(count);
  for (size_t k = 0; k < count; ++k) field.values[k] = levels[pixels.get()[k]];
  return field;
}

}  // namespace

ComplexField loadHologram(const std::string& path) {
  if (path.empty()) throwUsage("hologram path is empty");
  const std::string ext = lowerExtension(path);
  std::string imagePath;
  std::string prefix;
  if (ext == ".npy" || ext == ".png") {
    imagePath = path;
    prefix = path.substr(0, path.size() - ext.size());
  } else {
    // PREFIX.json, or a bare PREFIX (which may itself contain dots: out/v1.2).
    std::error_code ec;
    if (ext != ".json" && fs::is_regular_file(path, ec)) {
      throwUsage("'" + path + "' is neither a .npy field nor a .png kinoform");
    }
    prefix = ext == ".json" ? path.substr(0, path.size() - ext.size()) : path;
    if (fs::exists(prefix + ".npy", ec)) {
      imagePath = prefix + ".npy";
    } else if (fs::exists(prefix + ".png", ec)) {
      imagePath = prefix + ".png";
    } else {
      throwInput("'" + path + "': neither '" + prefix + ".npy' nor '" + prefix + ".png' exists");
    }
  }
  const std::string sidecarPath = prefix + ".json";
  // The image is checked first: a missing image is a clearer message than a missing sidecar.
  std::error_code ec;
  if (!fs::exists(imagePath, ec)) fail(imagePath, "cannot be read: no such file");
  const Sidecar sidecar = readSidecar(sidecarPath, imagePath);
  const bool npy = lowerExtension(imagePath) == ".npy";
  const std::vector<uint8_t> bytes = readWholeFile(imagePath, npy ? kMaxFileBytes : kMaxPngBytes);
  return npy ? decodeNpy(bytes, imagePath, sidecar, sidecarPath)
             : decodeKinoform(bytes, imagePath, sidecar, sidecarPath);
}

ComplexField decodeHologram(std::span<const uint8_t> image, const std::string& imagePath,
                            std::string_view sidecar, const std::string& sidecarPath) {
  const std::string ext = lowerExtension(imagePath);
  if (ext != ".npy" && ext != ".png") {
    throwUsage("'" + imagePath + "' is neither a .npy field nor a .png kinoform");
  }
  const Sidecar parsed = parseSidecar(sidecar, sidecarPath);
  return ext == ".npy" ? decodeNpy(image, imagePath, parsed, sidecarPath)
                       : decodeKinoform(image, imagePath, parsed, sidecarPath);
}

}  // namespace holocast::cgh

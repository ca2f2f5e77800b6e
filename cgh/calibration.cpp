#include "holocast/cgh/calibration.h"

#include <stb_image.h>  // the decoder is libstb (Debian's stb package)

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "holocast/cgh/error.h"
#include "holocast/cgh/png_check.h"
#include "holocast/cgh/text.h"

namespace holocast::cgh {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kResponseEntries = 4096;  // entries of a LUT inverted from a measured response

[[noreturn]] void failAt(const std::string& origin, size_t line, const std::string& what) {
  throwInput(concat(origin, ":", std::to_string(line), ": ", what));
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

struct Line {
  size_t number;
  std::vector<std::string_view> fields;
};

// Non-blank, non-comment lines split at `separators` (runs of spaces/tabs count once; a comma
// separates exactly one field, so "1,,2" has an empty field and is refused by the caller).
std::vector<Line> splitLines(std::string_view text, bool commaOnly, bool comments) {
  std::vector<Line> lines;
  size_t number = 0;
  while (!text.empty()) {
    size_t end = text.find('\n');
    std::string_view raw = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view() : text.substr(end + 1);
    ++number;
    std::string_view line = trim(raw);
    if (line.empty()) continue;
    if (comments && (line.front() == '#' || line.front() == ';')) continue;
    Line out{number, {}};
    if (commaOnly || line.find(',') != std::string_view::npos) {
      size_t start = 0;
      while (true) {
        size_t comma = line.find(',', start);
        out.fields.push_back(trim(line.substr(start, comma - start)));
        if (comma == std::string_view::npos) break;
        start = comma + 1;
      }
    } else {
      size_t k = 0;
      while (k < line.size()) {
        while (k < line.size() && (line[k] == ' ' || line[k] == '\t')) ++k;
        size_t start = k;
        while (k < line.size() && line[k] != ' ' && line[k] != '\t') ++k;
        if (k > start) out.fields.push_back(line.substr(start, k - start));
      }
    }
    lines.push_back(std::move(out));
  }
  return lines;
}

bool parseUnsigned(std::string_view s, unsigned long& value) {
  if (s.empty()) return false;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && ptr == s.data() + s.size();
}

uint16_t levelField(std::string_view s, const std::string& origin, size_t line) {
  unsigned long v = 0;
  if (!parseUnsigned(s, v) || v > 65535)
    failAt(origin, line, concat("level '", std::string(s), "' is not an integer 0..65535"));
  return uint16_t(v);
}

double realField(std::string_view s, const std::string& origin, size_t line, const char* what) {
  std::string_view digits = s;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  double v = 0;
  auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (digits.empty() || ec != std::errc() || ptr != digits.data() + digits.size() ||
      !std::isfinite(v))
    failAt(origin, line, concat(what, " '", std::string(s), "' is not a finite number"));
  return v;
}

void checkEntries(const PhaseLut& lut, const std::string& origin) {
  if (lut.levels.size() < 2)
    throwInput(concat(origin, ": a LUT needs at least 2 entries, this one has ",
                      std::to_string(lut.levels.size())));
  if (lut.levels.size() > 65536)
    throwInput(concat(origin, ": a LUT has at most 65536 entries, this one has ",
                      std::to_string(lut.levels.size())));
}

// Rows "index<sep>value" with index 0, 1, 2, ... or rows of one value.
PhaseLut indexedOrSingleColumn(const std::vector<Line>& lines, size_t first,
                               const std::string& origin) {
  PhaseLut lut;
  lut.origin = origin;
  if (first >= lines.size()) throwInput(concat(origin, ": holds no LUT entries"));
  const size_t columns = lines[first].fields.size();
  if (columns != 1 && columns != 2)
    failAt(origin, lines[first].number,
           concat("expected 'index value' or 'value', found ", std::to_string(columns), " fields"));
  for (size_t k = first; k < lines.size(); ++k) {
    const Line& line = lines[k];
    if (line.fields.size() != columns)
      failAt(origin, line.number,
             concat("has ", std::to_string(line.fields.size()), " fields, the first row has ",
                    std::to_string(columns)));
    if (columns == 2) {
      unsigned long index = 0;
      if (!parseUnsigned(line.fields[0], index) || index != lut.levels.size())
        failAt(origin, line.number,
               concat("index '", std::string(line.fields[0]), "' should be ",
                      std::to_string(lut.levels.size()), " (indices count 0, 1, 2, ... in order)"));
    }
    lut.levels.push_back(levelField(line.fields[columns - 1], origin, line.number));
  }
  checkEntries(lut, origin);
  return lut;
}

PhaseLut parseCsv(std::string_view text, const std::string& origin) {
  std::vector<Line> lines = splitLines(text, true, false);
  if (lines.empty()) throwInput(concat(origin, ": is empty"));
  std::vector<std::string> header;
  for (std::string_view f : lines[0].fields) header.emplace_back(f);
  const bool numeric = !header.empty() && !header[0].empty() &&
                       std::isdigit(static_cast<unsigned char>(header[0][0]));
  if (numeric) return indexedOrSingleColumn(lines, 0, origin);

  PhaseLut lut;
  lut.origin = origin;
  const auto row = [&](const Line& line, size_t columns) {
    if (line.fields.size() != columns)
      failAt(origin, line.number,
             concat("has ", std::to_string(line.fields.size()), " fields, the header has ",
                    std::to_string(columns)));
  };
  if (header == std::vector<std::string>{"level"}) {
    for (size_t k = 1; k < lines.size(); ++k) {
      row(lines[k], 1);
      lut.levels.push_back(levelField(lines[k].fields[0], origin, lines[k].number));
    }
    checkEntries(lut, origin);
    return lut;
  }
  if (header == std::vector<std::string>{"phase_rad", "level"}) {
    const size_t n = lines.size() - 1;
    for (size_t k = 1; k < lines.size(); ++k) {
      row(lines[k], 2);
      double phase = realField(lines[k].fields[0], origin, lines[k].number, "phase_rad");
      double expected = kTwoPi * double(k - 1) / double(n);
      if (std::abs(phase - expected) > 1e-6)
        failAt(origin, lines[k].number,
               concat("phase_rad ", std::string(lines[k].fields[0]), " should be 2*pi*",
                      std::to_string(k - 1), "/", std::to_string(n),
                      " (rows must sample [0, 2*pi) uniformly from 0)"));
      lut.levels.push_back(levelField(lines[k].fields[1], origin, lines[k].number));
    }
    checkEntries(lut, origin);
    return lut;
  }
  if (header == std::vector<std::string>{"level", "phase_rad"}) {
    std::vector<double> phases;
    for (size_t k = 1; k < lines.size(); ++k) {
      row(lines[k], 2);
      unsigned long level = levelField(lines[k].fields[0], origin, lines[k].number);
      if (level != phases.size())
        failAt(origin, lines[k].number,
               concat("level ", std::to_string(level), " should be ", std::to_string(phases.size()),
                      " (a response lists levels 0, 1, 2, ... in order)"));
      phases.push_back(realField(lines[k].fields[1], origin, lines[k].number, "phase_rad"));
    }
    if (phases.size() < 2) throwInput(concat(origin, ": a response needs at least 2 levels"));
    return lutFromLevelPhases(phases, kResponseEntries, origin);
  }
  std::string joined;
  for (const std::string& h : header) joined.append(joined.empty() ? "" : ",").append(h);
  failAt(origin, lines[0].number,
         concat("header '", joined,
                "' is not one of 'level', 'phase_rad,level', 'level,phase_rad' (or no header)"));
}

PhaseLut parseJson(std::string_view text, const std::string& origin) {
  using nlohmann::json;
  json doc = json::parse(text.begin(), text.end(), nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) throwInput(concat(origin, ": is not a JSON object"));
  for (auto it = doc.begin(); it != doc.end(); ++it)
    if (it.key() != "levels" && it.key() != "level_phase_rad" && it.key() != "wavelength_m")
      throwInput(concat(origin, ": \"", it.key(),
                        "\" is not a LUT key (levels, level_phase_rad, wavelength_m)"));
  if (doc.contains("levels") == doc.contains("level_phase_rad"))
    throwInput(concat(origin, ": needs exactly one of \"levels\" and \"level_phase_rad\""));
  double wavelength = 0;
  if (doc.contains("wavelength_m")) {
    const json& w = doc["wavelength_m"];
    if (!w.is_number() || !std::isfinite(w.get<double>()) || w.get<double>() <= 0)
      throwInput(concat(origin, ": \"wavelength_m\" must be a finite number > 0"));
    wavelength = w.get<double>();
  }
  PhaseLut lut;
  if (doc.contains("levels")) {
    const json& levels = doc["levels"];
    if (!levels.is_array()) throwInput(concat(origin, ": \"levels\" must be an array"));
    lut.origin = origin;
    for (size_t k = 0; k < levels.size(); ++k) {
      const json& v = levels[k];
      if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() > 65535)
        throwInput(concat(origin, ": \"levels\"[", std::to_string(k), "] = ", v.dump(),
                          " is not an integer 0..65535"));
      lut.levels.push_back(uint16_t(v.get<long long>()));
    }
    checkEntries(lut, origin);
  } else {
    const json& phases = doc["level_phase_rad"];
    if (!phases.is_array() || phases.size() < 2 || phases.size() > 65536)
      throwInput(concat(origin, ": \"level_phase_rad\" must be an array of 2..65536 numbers"));
    std::vector<double> values;
    for (size_t k = 0; k < phases.size(); ++k) {
      if (!phases[k].is_number() || !std::isfinite(phases[k].get<double>()))
        throwInput(concat(origin, ": \"level_phase_rad\"[", std::to_string(k),
                          "] is not a finite number"));
      values.push_back(phases[k].get<double>());
    }
    lut = lutFromLevelPhases(values, kResponseEntries, origin);
  }
  lut.wavelengthMetres = wavelength;
  return lut;
}

std::string extensionOf(const std::string& path) {
  size_t dot = path.find_last_of('.');
  size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

std::string readWholeFile(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throwInput(concat(path, ": cannot open the ", what));
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) throwInput(concat(path, ": cannot read the ", what));
  return bytes.str();
}

// The correction image formats: those vendors ship (PNG, BMP) and binary PGM/PPM. stb_image
// decodes more, but no other of its decoders needs to see a file given as --correction.
enum class CorrectionFormat { Png, Bmp, Pnm, Other };

CorrectionFormat correctionFormat(std::span<const uint8_t> bytes) {
  static const uint8_t kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), kPng, 8) == 0) return CorrectionFormat::Png;
  if (bytes.size() >= 2 && bytes[0] == 'B' && bytes[1] == 'M') return CorrectionFormat::Bmp;
  if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '6'))
    return CorrectionFormat::Pnm;
  return CorrectionFormat::Other;
}

// stb_image 2.27 reads the width, height and maximum value of a PNM header into an int with no
// overflow check: 10 digits or more overflow it (undefined behaviour). The header is scanned here
// as stbi__pnm_info scans it (whitespace, '#' comments to the end of the line, digits), and such
// a number refused before stb sees it.
bool pnmNumbersFit(std::span<const uint8_t> bytes) {
  auto space = [](uint8_t c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r';
  };
  size_t at = 2;  // after "P5" or "P6"
  for (int number = 0; number < 3; ++number) {
    for (;;) {
      while (at < bytes.size() && space(bytes[at])) ++at;
      if (at >= bytes.size() || bytes[at] != '#') break;
      while (at < bytes.size() && bytes[at] != '\n' && bytes[at] != '\r') ++at;
    }
    size_t digits = 0;
    for (; at < bytes.size() && bytes[at] >= '0' && bytes[at] <= '9'; ++at) ++digits;
    if (digits > 9) return false;
  }
  return true;
}

}  // namespace

uint16_t PhaseLut::levelFor(double cycles) const {
  const double n = double(levels.size());
  size_t index = size_t(std::llround(n * cycles)) % levels.size();
  return levels[index];
}

uint16_t PhaseLut::maxLevel() const {
  return levels.empty() ? 0 : *std::max_element(levels.begin(), levels.end());
}

PhaseLut lutFromLevelPhases(std::span<const double> phaseOfLevel, int entries,
                            const std::string& origin) {
  if (phaseOfLevel.size() < 2 || phaseOfLevel.size() > 65536)
    throwInput(concat(origin, ": a response needs 2..65536 levels, not ",
                      std::to_string(phaseOfLevel.size())));
  if (entries < 2 || entries > 65536)
    throw Error(ErrorKind::Internal,
                concat("lutFromLevelPhases: ", std::to_string(entries), " entries"));
  std::vector<double> cycles(phaseOfLevel.size());
  for (size_t l = 0; l < cycles.size(); ++l) {
    if (!std::isfinite(phaseOfLevel[l]))
      throwInput(concat(origin, ": the phase of level ", std::to_string(l), " is not finite"));
    double c = phaseOfLevel[l] / kTwoPi;
    cycles[l] = c - std::floor(c);
  }
  PhaseLut lut;
  lut.origin = origin;
  lut.levels.resize(size_t(entries));
  for (int k = 0; k < entries; ++k) {
    const double target = double(k) / double(entries);
    size_t best = 0;
    double bestDistance = 2;
    for (size_t l = 0; l < cycles.size(); ++l) {
      double d = std::abs(cycles[l] - target);
      d = std::min(d, 1 - d);
      if (d < bestDistance) {  // strict: ties keep the lower level
        bestDistance = d;
        best = l;
      }
    }
    lut.levels[size_t(k)] = uint16_t(best);
  }
  return lut;
}

PhaseLut parsePhaseLut(std::string_view text, const std::string& extension,
                       const std::string& origin) {
  PhaseLut lut;
  if (extension == ".csv") {
    lut = parseCsv(text, origin);
  } else if (extension == ".json") {
    lut = parseJson(text, origin);
  } else if (extension == ".lut" || extension == ".blt" || extension == ".txt") {
    lut = indexedOrSingleColumn(splitLines(text, false, true), 0, origin);
  } else {
    throwUsage(
        concat(origin, ": unknown LUT format '", extension, "' (.csv, .json, .lut, .blt, .txt)"));
  }
  lut.origin = origin;
  return lut;
}

PhaseLut loadPhaseLut(const std::string& path) {
  std::string ext = extensionOf(path);
  if (ext != ".csv" && ext != ".json" && ext != ".lut" && ext != ".blt" && ext != ".txt")
    throwUsage(
        concat("--lut: '", path, "' has an unknown LUT format (.csv, .json, .lut, .blt, .txt)"));
  return parsePhaseLut(readWholeFile(path, "phase LUT"), ext, path);
}

CorrectionMap correctionFromLevels(std::span<const uint16_t> levels, int width, int height,
                                   int bits, double twoPiLevel, const std::string& origin) {
  if (width < 1 || height < 1 || levels.size() != size_t(width) * size_t(height))
    throw Error(ErrorKind::Internal,
                concat("correctionFromLevels: ", std::to_string(levels.size()), " levels for ",
                       std::to_string(width), "x", std::to_string(height)));
  if (twoPiLevel == 0) twoPiLevel = bits == 16 ? 65536.0 : 256.0;
  if (!std::isfinite(twoPiLevel) || twoPiLevel <= 0)
    throwUsage(concat(origin, ": the 2*pi level must be finite and > 0"));
  CorrectionMap map;
  map.width = width;
  map.height = height;
  map.origin = origin;
  map.cycles.resize(levels.size());
  for (size_t k = 0; k < levels.size(); ++k) {
    double c = double(levels[k]) / twoPiLevel;
    c -= std::floor(c);
    float f = float(c);
    map.cycles[k] = f >= 1.0f ? 0.0f : f;  // a value just below 1 may round up to 1 in float
  }
  return map;
}

CorrectionMap loadCorrectionMap(const std::string& path, int width, int height, double twoPiLevel) {
  const std::string bytes = readWholeFile(path, "correction image");
  return decodeCorrectionMap(
      std::span(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()), width, height,
      twoPiLevel, path);
}

CorrectionMap decodeCorrectionMap(std::span<const uint8_t> bytes, int width, int height,
                                  double twoPiLevel, const std::string& origin) {
  const auto* data = reinterpret_cast<const stbi_uc*>(bytes.data());
  if (bytes.size() > size_t(INT32_MAX)) throwInput(concat(origin, ": correction image too large"));
  const int size = int(bytes.size());
  const CorrectionFormat format = correctionFormat(bytes);
  if (format == CorrectionFormat::Other)
    throwInput(concat(origin, ": cannot be decoded: not a PNG, BMP or binary PGM/PPM image"));
  if (format == CorrectionFormat::Png)
    if (const std::string problem = pngChunkProblem(bytes); !problem.empty())
      throwInput(concat(origin, ": cannot be decoded: ", problem));
  if (format == CorrectionFormat::Pnm && !pnmNumbersFit(bytes))
    throwInput(concat(origin, ": cannot be decoded: a PNM header number has 10 digits or more"));
  int w = 0, h = 0, channels = 0;
  if (!stbi_info_from_memory(data, size, &w, &h, &channels))
    throwInput(concat(origin, ": cannot be decoded as an image: ", stbi_failure_reason()));
  if (w != width || h != height)
    throwInput(concat(origin, ": the correction is ", std::to_string(w), "x", std::to_string(h),
                      ", the SLM is ", std::to_string(width), "x", std::to_string(height)));
  if (channels != 1 && channels != 3)
    throwInput(concat(origin, ": has ", std::to_string(channels),
                      " channels; a correction is gray (1 channel, or RGB with R = G = B)"));
  const bool sixteen = stbi_is_16_bit_from_memory(data, size);
  if (sixteen && format != CorrectionFormat::Png)
    throwInput(concat(origin,
                      ": 16-bit corrections must be PNG (this stb reads 16-bit PNM byte-swapped)"));
  stbi_set_flip_vertically_on_load_thread(0);  // row 0 at the top
  std::vector<uint16_t> levels(size_t(w) * size_t(h));
  if (sixteen) {
    std::unique_ptr<stbi_us, void (*)(void*)> pixels(
        stbi_load_16_from_memory(data, size, &w, &h, &channels, 0), stbi_image_free);
    if (!pixels) throwInput(concat(origin, ": cannot be decoded: ", stbi_failure_reason()));
    for (size_t k = 0; k < levels.size(); ++k) {
      const stbi_us* p = pixels.get() + k * size_t(channels);
      if (channels == 3 && (p[0] != p[1] || p[0] != p[2]))
        throwInput(concat(origin, ": pixel (", std::to_string(k % size_t(w)), ", ",
                          std::to_string(k / size_t(w)), ") is not gray (R, G, B differ)"));
      levels[k] = p[0];
    }
  } else {
    std::unique_ptr<stbi_uc, void (*)(void*)> pixels(
        stbi_load_from_memory(data, size, &w, &h, &channels, 0), stbi_image_free);
    if (!pixels) throwInput(concat(origin, ": cannot be decoded: ", stbi_failure_reason()));
    for (size_t k = 0; k < levels.size(); ++k) {
      const stbi_uc* p = pixels.get() + k * size_t(channels);
      if (channels == 3 && (p[0] != p[1] || p[0] != p[2]))
        throwInput(concat(origin, ": pixel (", std::to_string(k % size_t(w)), ", ",
                          std::to_string(k / size_t(w)), ") is not gray (R, G, B differ)"));
      levels[k] = p[0];
    }
  }
  return correctionFromLevels(levels, width, height, sixteen ? 16 : 8, twoPiLevel, origin);
}

}  // namespace holocast::cgh

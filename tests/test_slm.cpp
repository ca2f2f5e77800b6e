// The SLM device layer: cgh/slm_profile.h (profiles), cgh/calibration.h
// (phase LUTs, correction maps), cgh/slm_encoding.h (carriers, quantisation, packings; the CPU
// reference), gpu/slm_encode_pass.h (the same on the device, against the reference on lavapipe
// with validation), and a reconstruction that shows the blaze moving the image by the grating
// equation's angle.
#include <gtest/gtest.h>
#include <stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <iostream>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "holocast/cgh/calibration.h"
#include "holocast/cgh/slm_encoding.h"
#include "holocast/cgh/slm_profile.h"
#include "holocast/gpu/encode_pass.h"
#include "holocast/gpu/slm_encode_pass.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/hologram_output.h"
#include "holocast/cgh/propagation.h"
#include "holocast/cgh/reconstruction.h"
#include "tests/vulkan_support.h"

namespace holocast {
namespace {

using Complex = std::complex<float>;
using cgh::Packing;
using cgh::PackingKind;
using cgh::SlmEncoding;

constexpr double kPi = std::numbers::pi;

void writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A 16-bit gray PNG (stored, uncompressed deflate blocks): stb_image_write writes 8 bits only.
uint32_t crc32(const std::string& bytes, size_t from) {
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t k = from; k < bytes.size(); ++k) {
    crc ^= uint8_t(bytes[k]);
    for (int b = 0; b < 8; ++b) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

void putBigEndian(std::string& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out += char((v >> shift) & 0xFF);
}

std::string png16(const std::vector<uint16_t>& levels, int width, int height) {
  std::string raw;
  for (int j = 0; j < height; ++j) {
    raw += '\0';  // filter: none
    for (int i = 0; i < width; ++i) {
      uint16_t v = levels[size_t(j) * size_t(width) + size_t(i)];
      raw += char(v >> 8);
      raw += char(v & 0xFF);
    }
  }
  std::string zlib = "\x78\x01";
  zlib += '\x01';  // one final stored block (raw.size() < 65536 here)
  zlib += char(raw.size() & 0xFF);
  zlib += char(raw.size() >> 8);
  zlib += char(~raw.size() & 0xFF);
  zlib += char((~raw.size() >> 8) & 0xFF);
  zlib += raw;
  uint32_t a = 1, b = 0;
  for (char c : raw) {
    a = (a + uint8_t(c)) % 65521;
    b = (b + a) % 65521;
  }
  putBigEndian(zlib, (b << 16) | a);
  std::string png = "\x89PNG\r\n\x1a\n";
  const auto chunk = [&](const char* type, const std::string& data) {
    putBigEndian(png, uint32_t(data.size()));
    size_t start = png.size();
    png += type;
    png += data;
    putBigEndian(png, crc32(png, start));
  };
  std::string header;
  putBigEndian(header, uint32_t(width));
  putBigEndian(header, uint32_t(height));
  header +=
      std::string("\x10\x00\x00\x00\x00", 5);  // 16 bits, gray, deflate, no filter, no interlace
  chunk("IHDR", header);
  chunk("IDAT", zlib);
  chunk("IEND", "");
  return png;
}

// Runs `f`, expects holocast::Error of `kind` whose message contains every one of `parts`.
template <class F>
void expectError(F&& f, ErrorKind kind, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one containing '" << *parts.begin() << "'";
  } catch (const Error& e) {
    EXPECT_EQ(int(e.kind()), int(kind)) << e.what();
    std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    for (const std::string& part : parts)
      EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
  }
}

std::vector<Complex> randomField(int width, int height, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal;
  std::vector<Complex> field(size_t(width) * size_t(height));
  for (Complex& c : field) c = {normal(rng), normal(rng)};
  return field;
}

SlmEncoding plainEncoding(int width, int height, int levels, Packing packing = {}) {
  SlmEncoding e;
  e.width = width;
  e.height = height;
  e.pitchMetres = 8e-6;
  e.wavelengthMetres = 633e-9;
  e.phaseLevels = levels;
  e.packing = packing;
  return e;
}

// --- profiles ------------------------------------------------------------------------------------

TEST(SlmProfile, BuiltInsLoadWithSaneValues) {
  std::vector<std::string> names = cgh::listSlmProfiles();
  EXPECT_EQ(names,
            (std::vector<std::string>{"holoeye-gaea-2", "holoeye-heo-1080p", "holoeye-pluto-2.1",
                                      "meadowlark-1920x1152", "santec-slm-200", "ti-dlp6750-plm"}));
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    cgh::SlmProfile p = cgh::loadSlmProfile(name);
    EXPECT_EQ(p.name, name);
    EXPECT_GE(p.width, 640);
    EXPECT_GE(p.height, 480);
    EXPECT_GE(p.pitchMetres, 1e-6);
    EXPECT_LE(p.pitchMetres, 20e-6);
    EXPECT_LE(p.phaseLevels, p.packing.capacity());
    EXPECT_LE(p.phaseLevels, 1 << p.bitDepth);
    EXPECT_GE(p.wavelengthMinMetres, 350e-9);
    EXPECT_LE(p.wavelengthMaxMetres, 2e-6);
    EXPECT_GE(p.refreshHz, 30);
    // A PLM's largest displacement gives (N − 1)/N of 2π (TI's convention), the others 2π.
    EXPECT_NEAR(p.phaseStrokeRadians, p.packing.kind == PackingKind::Plm ? 2 * kPi * 15 / 16 : 2 * kPi,
                1e-9);
    EXPECT_TRUE(p.hasDisplay || p.usbVendorId.has_value());
    if (p.fillFactor) {
      EXPECT_GT(*p.fillFactor, 0.5);
    }
    EXPECT_GT(p.source.size(), 40u);
  }
  cgh::SlmProfile heo = cgh::loadSlmProfile("holoeye-heo-1080p");  // the paper's SLM
  EXPECT_EQ(heo.width, 1920);
  EXPECT_EQ(heo.height, 1080);
  EXPECT_DOUBLE_EQ(heo.pitchMetres, 8e-6);
  EXPECT_EQ(heo.phaseLevels, 256);
  EXPECT_EQ(heo.packing, (Packing{PackingKind::Gray8, 1}));
  cgh::SlmProfile gaea = cgh::loadSlmProfile("holoeye-gaea-2");
  EXPECT_EQ(gaea.width, 4160);
  EXPECT_DOUBLE_EQ(gaea.pitchMetres, 3.74e-6);
  cgh::SlmProfile meadowlark = cgh::loadSlmProfile("meadowlark-1920x1152");
  EXPECT_EQ(meadowlark.height, 1152);
  EXPECT_DOUBLE_EQ(meadowlark.pitchMetres, 9.2e-6);
  EXPECT_EQ(meadowlark.packing.kind, PackingKind::Gray8);  // the HDMI SLM reads 8 bits, red channel
  EXPECT_EQ(meadowlark.phaseLevels, 256);
  cgh::SlmProfile plm = cgh::loadSlmProfile("ti-dlp6750-plm");
  EXPECT_EQ(plm.packing.kind, PackingKind::Plm);
  EXPECT_EQ(plm.phaseLevels, 16);
  EXPECT_EQ(plm.packing.capacity(), 16);
  EXPECT_EQ(plm.usbVendorId, uint16_t(0x0451));
  EXPECT_EQ(plm.usbProductId, uint16_t(0xC900));
  EXPECT_NE(plm.notes.find("not uniformly spaced"), std::string::npos);
}

TEST(SlmProfile, NamesAreCaseInsensitiveAndUnknownNamesListTheKnownOnes) {
  EXPECT_EQ(cgh::loadSlmProfile("HOLOEYE-PLUTO-2.1").name, "holoeye-pluto-2.1");
  expectError([] { cgh::loadSlmProfile("pluto3"); }, ErrorKind::Usage,
              {"--slm", "'pluto3'", "holoeye-heo-1080p", "ti-dlp6750-plm"});
  expectError([] { cgh::loadSlmProfile("/nonexistent/slm.json"); }, ErrorKind::Input,
              {"/nonexistent/slm.json", "cannot open"});
}

TEST(SlmProfile, LoadsFromAPathAndRefusesMalformedProfiles) {
  test::TempDir dir;
  const std::string good = R"({"name": "lab", "vendor": "v", "model": "m", "resolution": [64, 32],
    "pitch_m": 4e-6, "bit_depth": 10, "phase_levels": 1024, "packing": "rgb10", "refresh_hz": 120,
    "wavelength_range_m": [5e-7, 6e-7], "fill_factor": null, "phase_stroke_rad": 6.3,
    "phase_stroke_wavelength_m": 5.32e-7, "display": null,
    "usb": {"vendor_id": "0x1234", "product_id": "0xABCD"}, "source": "lab measurement"})";
  const std::string path = dir.file("lab.json");
  writeText(path, good);
  cgh::SlmProfile p = cgh::loadSlmProfile(path);
  EXPECT_EQ(p.width, 64);
  EXPECT_EQ(p.usbProductId, uint16_t(0xABCD));
  EXPECT_FALSE(p.hasDisplay);
  EXPECT_FALSE(p.fillFactor.has_value());

  struct Case {
    std::string from, to, expected;
  };
  const Case cases[] = {
      {"\"pitch_m\": 4e-6,", "", "\"pitch_m\" is missing"},
      {"\"model\": \"m\",", "\"model\": \"m\", \"colour\": 1,", "\"colour\" is not a profile key"},
      {"\"rgb10\"", "\"rgb12\"", "'rgb12' is not a packing"},
      {"\"phase_levels\": 1024", "\"phase_levels\": 2048", "exceeds the 1024 levels"},
      {"[64, 32]", "[64, 0]", "\"resolution[1]\" must be in 1 .. 65536"},
      {"\"pitch_m\": 4e-6", "\"pitch_m\": -4e-6", "\"pitch_m\" must be finite and > 0"},
      {"[5e-7, 6e-7]", "[6e-7, 5e-7]", "min <= max"},
      {"\"0xABCD\"", "\"ABCD\"", "\"usb.product_id\" must be a 16-bit hex id"},
      {"{\"vendor_id\": \"0x1234\", \"product_id\": \"0xABCD\"}", "null",
       "say where the device lives"},
      {"\"bit_depth\": 10", "\"bit_depth\": 10.5", "\"bit_depth\" must be an integer"},
      {"\"source\": \"lab measurement\"}", "\"source\": \"lab measurement\"", "is not valid JSON"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.expected);
    std::string text = good;
    size_t at = text.find(c.from);
    ASSERT_NE(at, std::string::npos);
    text.replace(at, c.from.size(), c.to);
    writeText(path, text);
    expectError([&] { cgh::loadSlmProfile(path); }, ErrorKind::Input, {path, c.expected});
  }
  writeText(path, "");
  expectError([&] { cgh::loadSlmProfile(path); }, ErrorKind::Input, {path, "not valid JSON"});
  writeText(path, "[1, 2]");
  expectError([&] { cgh::loadSlmProfile(path); }, ErrorKind::Input, {path, "JSON object"});
}

TEST(SlmPacking, ParsesNamesAndKnowsItsCapacity) {
  EXPECT_EQ(cgh::parsePacking("gray8", "--packing"), (Packing{PackingKind::Gray8, 1}));
  EXPECT_EQ(cgh::parsePacking("bitplane", "--packing"), (Packing{PackingKind::Bitplane, 1}));
  Packing four = cgh::parsePacking("bitplane:4", "--packing");
  EXPECT_EQ(four.capacity(), 16);
  EXPECT_EQ(four.slots(), 6);
  EXPECT_EQ(four.channels(), 3);
  EXPECT_EQ(cgh::packingName(four), "bitplane:4");
  EXPECT_EQ(cgh::parsePacking("rgb10", "x").capacity(), 1024);
  EXPECT_EQ(cgh::parsePacking("rg16", "x").capacity(), 65536);
  EXPECT_EQ(cgh::parsePacking("bitplane:3", "x").slots(), 8);
  for (const char* bad : {"", "gray", "bitplane:0", "bitplane:9", "bitplane:", "RGB10", "rg16 "})
    expectError([&] { cgh::parsePacking(bad, "--packing"); }, ErrorKind::Usage, {"--packing"});
}

// --- LUTs ----------------------------------------------------------------------------------------

TEST(SlmLut, ReadsEachFormat) {
  test::TempDir dir;
  const auto load = [&](const std::string& name, const std::string& text) {
    writeText(dir.file(name), text);
    return cgh::loadPhaseLut(dir.file(name));
  };
  const std::vector<uint16_t> expected = {0, 300, 700, 1023};
  EXPECT_EQ(load("a.csv", "level\n0\n300\n700\n1023\n").levels, expected);
  EXPECT_EQ(load("b.csv",
                 "phase_rad,level\r\n0,0\r\n1.5707963267948966, 300\r\n3.141592653589793,700\r\n"
                 "4.71238898038469,1023\r\n")
                .levels,
            expected);
  EXPECT_EQ(load("c.csv", "0,0\n1,300\n2,700\n3,1023\n").levels, expected);  // headerless
  EXPECT_EQ(load("meadowlark.lut", "0 0\n1 300\n2\t700\n3 1023\n\n").levels, expected);
  EXPECT_EQ(load("meadowlark.blt", "0 0\n1 300\n2 700\n3 1023").levels, expected);
  EXPECT_EQ(
      load("gamma.txt", "# HOLOEYE-style gamma export\n0\n300\n; comment\n700\n1023\n").levels,
      expected);
  cgh::PhaseLut json =
      load("lut.json", R"({"levels": [0, 300, 700, 1023], "wavelength_m": 6.33e-7})");
  EXPECT_EQ(json.levels, expected);
  EXPECT_DOUBLE_EQ(json.wavelengthMetres, 6.33e-7);
  EXPECT_EQ(json.levelFor(0.0), 0);
  EXPECT_EQ(json.levelFor(0.24), 300);
  EXPECT_EQ(json.levelFor(0.51), 700);
  EXPECT_EQ(json.levelFor(0.9), 0);  // round(4·0.9) = 4 -> entry 0
}

TEST(SlmLut, InvertsAMeasuredResponseToTheNearestLevel) {
  test::TempDir dir;
  // 4 levels at 0, 0.2, 0.55, 0.8 cycles (non-uniform, as on TI's PLM).
  std::string csv = "level,phase_rad\n";
  const double cycles[] = {0, 0.2, 0.55, 0.8};
  for (int l = 0; l < 4; ++l)
    csv += std::to_string(l) + "," + std::to_string(2 * kPi * cycles[l] + (l == 3 ? 2 * kPi : 0)) +
           "\n";
  writeText(dir.file("plm.csv"), csv);
  cgh::PhaseLut lut = cgh::loadPhaseLut(dir.file("plm.csv"));
  ASSERT_EQ(lut.levels.size(), 4096u);
  EXPECT_EQ(lut.levelFor(0.05), 0);
  EXPECT_EQ(lut.levelFor(0.15), 1);
  EXPECT_EQ(lut.levelFor(0.37), 1);  // 0.17 from 0.2, 0.18 from 0.55
  EXPECT_EQ(lut.levelFor(0.38), 2);
  EXPECT_EQ(lut.levelFor(0.7), 3);
  EXPECT_EQ(lut.levelFor(0.95), 0);  // circular: 0.05 from 0 (= 1)
  writeText(
      dir.file("plm.json"),
      R"({"level_phase_rad": [0, 1.2566370614359172, 3.4557519189487724, 5.026548245743669]})");
  EXPECT_EQ(cgh::loadPhaseLut(dir.file("plm.json")).levels, lut.levels);
}

TEST(SlmLut, RefusesMalformedFilesNamingFileAndLine) {
  test::TempDir dir;
  struct Case {
    std::string name, text, expected;
  };
  const Case cases[] = {
      {"a.csv", "level\n0\n2.5\n", "a.csv:3: level '2.5' is not an integer 0..65535"},
      {"b.csv", "level\n0\n70000\n", "b.csv:3: level '70000'"},
      {"c.csv", "level\n0\n-1\n", "c.csv:3: level '-1'"},
      {"d.csv", "phase_rad,level\n0,0\n1,5\n", "d.csv:3: phase_rad 1 should be 2*pi*1/2"},
      {"e.csv", "phase_rad,level\n0,0\n3.14159\n", "e.csv:3: has 1 fields, the header has 2"},
      {"f.csv", "phase,level\n0,0\n", "f.csv:1: header 'phase,level' is not one of"},
      {"g.csv", "level\n7\n", "g.csv: a LUT needs at least 2 entries"},
      {"h.csv", "", "h.csv: is empty"},
      {"i.csv", "0,0\n2,5\n", "i.csv:2: index '2' should be 1"},
      {"j.lut", "0 0\n1 5 6\n", "j.lut:2: has 3 fields, the first row has 2"},
      {"k.lut", "0 0\n1 x\n", "k.lut:2: level 'x'"},
      {"l.txt", "# only a comment\n", "l.txt: holds no LUT entries"},
      {"m.csv", "level,phase_rad\n0,0\n2,1\n", "m.csv:3: level 2 should be 1"},
      {"n.csv", "level,phase_rad\n0,0\n1,nan\n", "n.csv:3: phase_rad 'nan' is not a finite number"},
      {"o.json", R"({"levels": [0, 1.5]})", "o.json: \"levels\"[1] = 1.5 is not an integer"},
      {"p.json", R"({"levels": [0, 1], "gamma": 2})", "p.json: \"gamma\" is not a LUT key"},
      {"q.json", R"({"levels": [0, 1)", "q.json: is not a JSON object"},
      {"r.csv", "level\n1\n\n2\n3,4\n", "r.csv:5: has 2 fields, the header has 1"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    writeText(dir.file(c.name), c.text);
    expectError([&] { cgh::loadPhaseLut(dir.file(c.name)); }, ErrorKind::Input, {c.expected});
  }
  expectError([&] { cgh::loadPhaseLut(dir.file("x.lut")); }, ErrorKind::Input,
              {"x.lut", "cannot open"});
  expectError([&] { cgh::loadPhaseLut(dir.file("x.xlsx")); }, ErrorKind::Usage,
              {"x.xlsx", "unknown LUT format"});
}

// --- correction maps -----------------------------------------------------------------------------

TEST(SlmCorrection, ReadsGrayImagesOfTheSlmSizeOnly) {
  test::TempDir dir;
  const int w = 6, h = 4;
  std::vector<uint8_t> gray(w * h);
  for (int k = 0; k < w * h; ++k) gray[size_t(k)] = uint8_t(k * 10);
  ASSERT_TRUE(stbi_write_png(dir.file("c8.png").c_str(), w, h, 1, gray.data(), w));
  cgh::CorrectionMap map = cgh::loadCorrectionMap(dir.file("c8.png"), w, h);
  ASSERT_EQ(map.cycles.size(), size_t(w * h));
  EXPECT_FLOAT_EQ(map.cycles[0], 0.f);
  EXPECT_FLOAT_EQ(map.cycles[5], 50.f / 256.f);
  EXPECT_FLOAT_EQ(map.cycles[23], 230.f / 256.f);
  // A 2π level of 200 (a vendor's value for the wavelength): 230 -> 230/200 - 1.
  map = cgh::loadCorrectionMap(dir.file("c8.png"), w, h, 200);
  EXPECT_FLOAT_EQ(map.cycles[23], float(230.0 / 200.0 - 1.0));
  // The same as a 24-bit BMP (R = G = B), as vendors ship them.
  std::vector<uint8_t> rgb;
  for (uint8_t g : gray) rgb.insert(rgb.end(), 3, g);
  ASSERT_TRUE(stbi_write_bmp(dir.file("c8.bmp").c_str(), w, h, 3, rgb.data()));
  EXPECT_EQ(cgh::loadCorrectionMap(dir.file("c8.bmp"), w, h).cycles,
            cgh::loadCorrectionMap(dir.file("c8.png"), w, h).cycles);
  // 16-bit PNG: level v is v / 65536 cycles.
  std::vector<uint16_t> wide(size_t(w * h));
  for (int k = 0; k < w * h; ++k) wide[size_t(k)] = uint16_t(k * 2731);
  writeText(dir.file("c16.png"), png16(wide, w, h));
  map = cgh::loadCorrectionMap(dir.file("c16.png"), w, h);
  EXPECT_FLOAT_EQ(map.cycles[1], float(2731 / 65536.0));
  EXPECT_FLOAT_EQ(map.cycles[23], float(23 * 2731 / 65536.0));
  // 16-bit PNM is refused (Debian's stb 2.27 reads its big-endian samples byte-swapped).
  std::string pgm = "P5\n6 4\n65535\n" + std::string(size_t(2 * w * h), '\x01');
  writeText(dir.file("c16.pgm"), pgm);
  expectError([&] { cgh::loadCorrectionMap(dir.file("c16.pgm"), w, h); }, ErrorKind::Input,
              {"c16.pgm", "16-bit corrections must be PNG"});

  expectError([&] { cgh::loadCorrectionMap(dir.file("c8.png"), 8, 4); }, ErrorKind::Input,
              {"c8.png", "the correction is 6x4, the SLM is 8x4"});
  rgb[4] = 99;  // pixel 1: R = G != B
  ASSERT_TRUE(stbi_write_png(dir.file("colour.png").c_str(), w, h, 3, rgb.data(), 3 * w));
  expectError([&] { cgh::loadCorrectionMap(dir.file("colour.png"), w, h); }, ErrorKind::Input,
              {"colour.png", "pixel (1, 0) is not gray"});
  writeText(dir.file("junk.png"), "not an image");
  expectError([&] { cgh::loadCorrectionMap(dir.file("junk.png"), w, h); }, ErrorKind::Input,
              {"junk.png", "cannot be decoded"});
  // Only PNG, BMP and PNM reach stb_image (a GIF is another decoder of it), and a PNM header
  // number of 10 digits is refused before stb reads it into an int (found by tests/fuzz).
  writeText(dir.file("c.gif"), "GIF89a\x06\x00\x04\x00\x00\x00\x00;");
  expectError([&] { cgh::loadCorrectionMap(dir.file("c.gif"), w, h); }, ErrorKind::Input,
              {"c.gif", "not a PNG, BMP or binary PGM/PPM image"});
  std::string idat = readText(dir.file("c8.png"));
  idat.replace(idat.find("IDAT") - 4, 4, std::string("\x7f\xff\xff\xf0", 4));
  writeText(dir.file("idat.png"), idat);
  expectError([&] { cgh::loadCorrectionMap(dir.file("idat.png"), w, h); }, ErrorKind::Input,
              {"idat.png", "cannot be decoded: truncated PNG (chunk IDAT"});
  writeText(dir.file("huge.pgm"), "P5\n3 33333333333\n255\n");
  expectError([&] { cgh::loadCorrectionMap(dir.file("huge.pgm"), w, h); }, ErrorKind::Input,
              {"huge.pgm", "10 digits"});
  // An encoding refuses a correction of another size.
  SlmEncoding e = plainEncoding(8, 4, 256);
  e.correction = cgh::loadCorrectionMap(dir.file("c8.png"), w, h);
  expectError([&] { e.validate(); }, ErrorKind::Usage, {"--correction", "6x4, the SLM is 8x4"});
}

// --- carriers ------------------------------------------------------------------------------------

TEST(SlmCarrier, BlazeAndLensHaveTheirKnownValues) {
  SlmEncoding e = plainEncoding(4, 3, 256);
  e.blaze = {0.25, 0.125};
  // x = i − 1.5, y = 1 − j: 0.25·x + 0.125·y, wrapped.
  EXPECT_DOUBLE_EQ(cgh::carrierCycles(e, 0, 0), 0.25 * -1.5 + 0.125 + 1);  // 0.75
  EXPECT_DOUBLE_EQ(cgh::carrierCycles(e, 3, 0), 0.375 + 0.125);
  EXPECT_DOUBLE_EQ(cgh::carrierCycles(e, 3, 2), 0.375 - 0.125);
  // The lens: −r²/(2λF) cycles, r = p·(x, y).
  SlmEncoding lens = plainEncoding(5, 5, 256);
  lens.lensFocalMetres = 0.1;
  const double r2 = 2 * (2 * 8e-6) * (2 * 8e-6);  // corner pixel (0, 0): x = −2, y = 2
  double expected = -r2 / (2 * 633e-9 * 0.1);
  expected -= std::floor(expected);
  EXPECT_NEAR(cgh::carrierCycles(lens, 0, 0), expected, 1e-15);
  EXPECT_DOUBLE_EQ(cgh::carrierCycles(lens, 2, 2), 0.0);  // the centre
  // The grating equation: sin θ = λ f / p.
  cgh::Blaze b = cgh::blazeFromAngles(0.5 * kPi / 180, 0, 633e-9, 8e-6);
  EXPECT_NEAR(b.cyclesPerPixelX, 8e-6 * std::sin(0.5 * kPi / 180) / 633e-9, 1e-15);
  EXPECT_NEAR(cgh::blazeAngle(b.cyclesPerPixelX, 633e-9, 8e-6), 0.5 * kPi / 180, 1e-15);
}

TEST(SlmCarrier, LosesNothingAtLargeCoordinates) {
  SlmEncoding e = plainEncoding(65536, 1, 256);
  e.blaze = {0.1234567890123, 0};
  e.lensFocalMetres = 0.05;
  const long double a = 8e-6L * 8e-6L / (2 * 633e-9L * 0.05L);
  double worst = 0;
  for (int i : {0, 1, 777, 32767, 32768, 50000, 65535}) {
    long double x = i - 32767.5L;
    long double c = (long double)(e.blaze.cyclesPerPixelX) * x - a * x * x;
    c -= std::floor(c);
    double d = std::abs(double(c) - cgh::carrierCycles(e, i, 0));
    worst = std::max(worst, std::min(d, 1 - d));
  }
  // ~2.7e5 cycles of lens at the edge: double keeps ~1e-11 cycles there (a float would lose all).
  EXPECT_LT(worst, 1e-9);
}

TEST(SlmCarrier, ParsesBlazeAndLensOptions) {
  cgh::Blaze b = cgh::parseBlaze("0.125,-0.0625", 0, 0, "--blaze");
  EXPECT_EQ(b, (cgh::Blaze{0.125, -0.0625}));
  EXPECT_EQ(cgh::parseBlaze("0.2", 0, 0, "--blaze"), (cgh::Blaze{0.2, 0}));
  b = cgh::parseBlaze("0.5deg,2mrad", 633e-9, 8e-6, "--blaze");
  EXPECT_NEAR(b.cyclesPerPixelX, 8e-6 * std::sin(0.5 * kPi / 180) / 633e-9, 1e-15);
  EXPECT_NEAR(b.cyclesPerPixelY, 8e-6 * std::sin(2e-3) / 633e-9, 1e-15);
  EXPECT_DOUBLE_EQ(cgh::parseLensFocal("250mm", "--lens"), 0.25);
  EXPECT_DOUBLE_EQ(cgh::parseLensFocal("-1m", "--lens"), -1.0);
  expectError([] { cgh::parseBlaze("0.6", 0, 0, "--blaze"); }, ErrorKind::Usage,
              {"--blaze", "0.5"});
  expectError([] { cgh::parseBlaze("5deg", 633e-9, 8e-6, "--blaze"); }, ErrorKind::Usage,
              {"--blaze"});
  expectError([] { cgh::parseBlaze("1deg", 0, 0, "--blaze"); }, ErrorKind::Usage,
              {"--blaze", "wavelength"});
  expectError([] { cgh::parseBlaze("0.1,0.1,0.1", 0, 0, "--blaze"); }, ErrorKind::Usage,
              {"--blaze"});
  expectError([] { cgh::parseBlaze("abc", 0, 0, "--blaze"); }, ErrorKind::Usage, {"--blaze"});
  expectError([] { cgh::parseBlaze(",0.1", 0, 0, "--blaze"); }, ErrorKind::Usage, {"--blaze"});
  expectError([] { cgh::parseLensFocal("0mm", "--lens"); }, ErrorKind::Usage,
              {"--lens", "nonzero"});
  expectError([] { cgh::parseLensFocal("250", "--lens"); }, ErrorKind::Usage, {"--lens"});
}

// --- quantisation and packing
// ----------------------------------------------------------------------

TEST(SlmEncoding, PlainEncodingIsTheSpecKinoformBitForBit) {
  std::vector<Complex> field = randomField(97, 61, 1);
  const float inf = std::numeric_limits<float>::infinity();
  field[0] = {0.f, 0.f};
  field[1] = {-0.f, -0.f};
  field[2] = {-1.f, 0.f};
  field[3] = {-1.f, -0.f};
  field[4] = {inf, 1.f};
  field[5] = {std::nanf(""), 1.f};
  field[6] = {1.f, -1e-30f};
  SlmEncoding e = plainEncoding(97, 61, 256);
  EXPECT_TRUE(e.plainKinoform());
  EXPECT_EQ(cgh::encodeFrame(e, field), cgh::encodeKinoform(field));
}

TEST(SlmEncoding, QuantisesCarriersToKnownLevels) {
  // H = 1 (phase 0), 4 levels, blaze 1/4 cycle per pixel: u = 0.25·(i − 1.5) wrapped =
  // 0.625, 0.875, 0.125, 0.375 -> floor(4u + ½) mod 4 = 3, 0, 1, 2.
  SlmEncoding e = plainEncoding(4, 1, 4);
  e.blaze = {0.25, 0};
  std::vector<Complex> ones(4, Complex(1.f, 0.f));
  EXPECT_EQ(cgh::encodeFrame(e, ones), (std::vector<uint8_t>{3, 0, 1, 2}));
  // With a LUT mapping index k to 10·k + 1.
  e.lut.levels = {1, 11, 21, 31};
  e.lut.origin = "test";
  EXPECT_EQ(cgh::encodeFrame(e, ones), (std::vector<uint8_t>{31, 1, 11, 21}));
  // A correction of half a cycle everywhere moves every index by 2.
  e.lut = {};
  e.correction = cgh::correctionFromLevels(std::vector<uint16_t>(4, 128), 4, 1, 8, 0, "half");
  EXPECT_EQ(cgh::encodeFrame(e, ones), (std::vector<uint8_t>{1, 2, 3, 0}));
  // H = i (phase π/2) on 256 levels with no carrier: 64; with a correction of 1/256 cycle: 65.
  SlmEncoding k = plainEncoding(1, 1, 256);
  std::vector<Complex> i1{Complex(0.f, 1.f)};
  EXPECT_EQ(cgh::encodeFrame(k, i1), (std::vector<uint8_t>{64}));
  k.correction = cgh::correctionFromLevels(std::vector<uint16_t>{1}, 1, 1, 8, 0, "one");
  EXPECT_EQ(cgh::encodeFrame(k, i1), (std::vector<uint8_t>{65}));
}

TEST(SlmPacking, PacksKnownBytes) {
  const std::vector<uint16_t> levels = {1023, 682, 0, 1};
  std::vector<uint8_t> frame(12, 0xEE);
  cgh::packLevels({PackingKind::Rgb10, 1}, levels, 0, frame);
  EXPECT_EQ(frame, (std::vector<uint8_t>{255, 0, 3, 170, 0, 2, 0, 0, 0, 0, 0, 1}));
  const std::vector<uint16_t> wide = {0xBEEF, 0x0102, 0xFFFF, 0};
  cgh::packLevels({PackingKind::Rg16, 1}, wide, 0, frame);
  EXPECT_EQ(frame, (std::vector<uint8_t>{0xBE, 0xEF, 0, 1, 2, 0, 255, 255, 0, 0, 0, 0}));
  // bitplane:1: slot 0 -> G bit 0, slot 8 -> R bit 0, slot 23 -> B bit 7.
  std::vector<uint8_t> planes(3, 0);
  const std::vector<uint16_t> one = {1};
  cgh::packLevels({PackingKind::Bitplane, 1}, one, 0, planes);
  EXPECT_EQ(planes, (std::vector<uint8_t>{0, 1, 0}));
  cgh::packLevels({PackingKind::Bitplane, 1}, one, 8, planes);
  cgh::packLevels({PackingKind::Bitplane, 1}, one, 23, planes);
  EXPECT_EQ(planes, (std::vector<uint8_t>{1, 1, 0x80}));
  // bitplane:4: slot k holds planes 4k..4k+3: slot 1 -> G bits 4..7, slot 2 -> R bits 0..3,
  // slot 5 -> B bits 4..7; other slots' bits are kept.
  std::vector<uint8_t> four(3, 0);
  const std::vector<uint16_t> ten = {0xA}, five = {0x5}, three = {0x3};
  cgh::packLevels({PackingKind::Bitplane, 4}, ten, 1, four);
  cgh::packLevels({PackingKind::Bitplane, 4}, five, 2, four);
  cgh::packLevels({PackingKind::Bitplane, 4}, three, 5, four);
  EXPECT_EQ(four, (std::vector<uint8_t>{0x05, 0xA0, 0x30}));
  cgh::packLevels({PackingKind::Bitplane, 4}, three, 1, four);  // rewrite slot 1 only
  EXPECT_EQ(four, (std::vector<uint8_t>{0x05, 0x30, 0x30}));
  std::vector<uint8_t> gray(4);
  cgh::packLevels({PackingKind::Gray8, 1}, std::vector<uint16_t>{0, 7, 128, 255}, 0, gray);
  EXPECT_EQ(gray, (std::vector<uint8_t>{0, 7, 128, 255}));
}

TEST(SlmPacking, EveryPackingRoundTripsThroughItsDecoder) {
  std::mt19937 rng(5);
  const size_t pixels = 333;
  for (const char* name : {"gray8", "rgb10", "rg16", "bitplane:1", "bitplane:2", "bitplane:3",
                           "bitplane:4", "bitplane:5", "bitplane:8"}) {
    SCOPED_TRACE(name);
    Packing packing = cgh::parsePacking(name, "test");
    std::uniform_int_distribution<int> level(0, packing.capacity() - 1);
    std::vector<uint8_t> frame(pixels * size_t(packing.channels()), 0);
    std::vector<std::vector<uint16_t>> slots(size_t(packing.slots()));
    for (int s = 0; s < packing.slots(); ++s) {
      for (size_t p = 0; p < pixels; ++p) slots[size_t(s)].push_back(uint16_t(level(rng)));
      cgh::packLevels(packing, slots[size_t(s)], s, frame);
    }
    for (int s = 0; s < packing.slots(); ++s)
      EXPECT_EQ(cgh::unpackLevels(packing, frame, s, pixels), slots[size_t(s)]) << "slot " << s;
  }
}

TEST(SlmEncoding, ValidateRefusesWhatThePackingCannotCarry) {
  SlmEncoding e = plainEncoding(8, 8, 1024);
  expectError([&] { e.validate(); }, ErrorKind::Usage, {"1024 phase levels", "gray8"});
  e.packing = {PackingKind::Rgb10, 1};
  e.validate();
  e.lut.levels = {0, 2000};
  e.lut.origin = "big.lut";
  expectError([&] { e.validate(); }, ErrorKind::Usage, {"big.lut", "level 2000", "rgb10"});
  e.lut = {};
  e.blaze = {0.7, 0};
  expectError([&] { e.validate(); }, ErrorKind::Usage, {"--blaze"});
  e.blaze = {};
  e.lensFocalMetres = 0.2;
  e.wavelengthMetres = 0;
  expectError([&] { e.validate(); }, ErrorKind::Usage, {"--lens", "wavelength"});
  SlmEncoding fromProfile =
      cgh::encodingForProfile(cgh::loadSlmProfile("ti-dlp6750-plm"), 633e-9);
  EXPECT_EQ(fromProfile.width, 1358);
  EXPECT_EQ(fromProfile.phaseLevels, 16);
  EXPECT_EQ(fromProfile.frameWidth(), 2716);  // the PLM's 2x2 memory cells per pixel
  EXPECT_EQ(fromProfile.frameHeight(), 1600);
  EXPECT_EQ(fromProfile.frameBytes(), size_t(2716) * 1600 * 3);
  EXPECT_EQ(fromProfile.indexCount(), 65536);  // the state LUT
  fromProfile.validate();
}

// --- GPU against the CPU reference
// -----------------------------------------------------------------

// Adversarial samples: zeros of both signs, non-finite values, denormals, phases at and a few
// ulps around level centres and spec §7's boundaries.
std::vector<Complex> adversarialField(int width, int* height) {
  const float inf = std::numeric_limits<float>::infinity();
  const float tiny = std::numeric_limits<float>::denorm_min();
  std::vector<Complex> s;
  for (float z : {0.f, -0.f})
    for (float w : {0.f, -0.f, 1.f, -1.f, tiny, -tiny}) {
      s.push_back({z, w});
      s.push_back({w, z});
    }
  for (float bad : {inf, -inf, std::nanf("")}) {
    s.push_back({bad, 1.f});
    s.push_back({1.f, bad});
  }
  for (int k = 0; k < 2048; ++k) {
    double phase = k * kPi / 1024;
    float re = float(std::cos(phase)), im = float(std::sin(phase));
    for (int d = -2; d <= 2; ++d) {
      float r = re, i = im;
      for (int n = 0; n < std::abs(d); ++n) {
        r = std::nextafter(r, d > 0 ? inf : -inf);
        i = std::nextafter(i, d > 0 ? -inf : inf);
      }
      s.push_back({r, i});
      s.push_back({r * 1e-39f, i * 1e-39f});  // subnormal
    }
  }
  std::mt19937 rng(11);
  std::uniform_int_distribution<uint32_t> mantissa(0x800000u, 0xffffffu);
  for (int j = 0; j < 32; ++j) {
    long double t = std::tan((2 * j + 1) * std::numbers::pi_v<long double> / 256);
    for (int n = 0; n < 50; ++n) {
      float re = float(mantissa(rng));
      float im = float(re * t);
      for (float c : {std::nextafter(im, 0.f), im, std::nextafter(im, inf)}) {
        s.push_back({re, c});
        s.push_back({-c, re});
        s.push_back({-re, -c});
      }
    }
  }
  *height = int((s.size() + size_t(width) - 1) / size_t(width));
  s.resize(size_t(width) * size_t(*height), Complex(0.5f, 0.25f));
  return s;
}

TEST(SlmGpu, PlainEncodingMatchesTheKinoformEncoderBitForBit) {
  auto ctx = test::makeValidatedContext();
  int height = 0;
  std::vector<Complex> field = adversarialField(113, &height);
  std::vector<Complex> random = randomField(113, height, 2);
  gpu::KinoformEncoder kinoform(*ctx, 113, height);
  SlmEncoding e = plainEncoding(113, height, 256);
  gpu::SlmEncoder encoder(*ctx, e);
  for (const auto* f : {&field, &random}) {
    std::vector<uint8_t> expected = kinoform.encode(*f);
    EXPECT_EQ(expected, cgh::encodeKinoform(*f));
    EXPECT_EQ(encoder.encode(*f), expected);
  }
  // The exact path with a LUT and a 16-bit packing: LUT[kinoform level], bit for bit.
  SlmEncoding lut = plainEncoding(113, height, 256, {PackingKind::Rg16, 1});
  for (int k = 0; k < 256; ++k) lut.lut.levels.push_back(uint16_t(65535 - 251 * k));
  gpu::SlmEncoder lutEncoder(*ctx, lut);
  EXPECT_EQ(lutEncoder.encode(field), cgh::encodeFrame(lut, field));
  // The field already on the device.
  gpu::Buffer onDevice =
      gpu::uploadStorageBuffer(*ctx, random.data(), random.size() * sizeof(Complex));
  EXPECT_EQ(encoder.encode(onDevice), cgh::encodeKinoform(random));
  EXPECT_NO_VALIDATION(*ctx);
}

struct Agreement {
  size_t samples = 0, differing = 0;
  int maxIndexStep = 0;
};

// GPU frame against the CPU frame, per slot, as level indices (the encodings here have no LUT,
// so a level is its index).
Agreement compareFrames(const SlmEncoding& e, const std::vector<uint8_t>& gpu,
                        const std::vector<uint8_t>& cpu, int slot) {
  Agreement a;
  const size_t pixels = size_t(e.width) * size_t(e.height);
  std::vector<uint16_t> g = cgh::unpackLevels(e.packing, gpu, slot, pixels);
  std::vector<uint16_t> c = cgh::unpackLevels(e.packing, cpu, slot, pixels);
  const int n = e.indexCount();
  for (size_t p = 0; p < pixels; ++p) {
    ++a.samples;
    if (g[p] == c[p]) continue;
    ++a.differing;
    int d = std::abs(int(g[p]) - int(c[p]));
    a.maxIndexStep = std::max(a.maxIndexStep, std::min(d, n - d));
  }
  return a;
}

TEST(SlmGpu, CarriersCorrectionAndPackingsAgreeWithTheCpuWithinOneLevel) {
  auto ctx = test::makeValidatedContext();
  const int w = 257, h = 131;  // odd: the last word of the frame is partly outside
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> level8(0, 255);
  std::vector<uint16_t> correctionLevels(size_t(w) * h);
  for (uint16_t& v : correctionLevels) v = uint16_t(level8(rng));
  const cgh::CorrectionMap correction =
      cgh::correctionFromLevels(correctionLevels, w, h, 8, 0, "random");

  struct Config {
    const char* packing;
    int levels;
    cgh::Blaze blaze;
    double lens;
    bool correction;
  };
  const Config configs[] = {
      {"gray8", 256, {0.13, -0.07}, 0, false},
      {"gray8", 256, {0, 0}, 0, true},
      {"rgb10", 1024, {0.13, -0.07}, 0.3, true},
      {"rg16", 65536, {-0.41, 0.0123456789}, -0.5, true},
      {"gray8", 200, {0, 0}, 0, false},  // no carrier, but not the 256-level exact path
      {"bitplane:1", 2, {0.25, 0.25}, 0.1, false},
      {"bitplane:4", 16, {0.05, 0}, 0, true},
  };
  size_t total = 0, totalDiffering = 0;
  for (const Config& config : configs) {
    SlmEncoding e =
        plainEncoding(w, h, config.levels, cgh::parsePacking(config.packing, "test"));
    SCOPED_TRACE(std::string(config.packing) + " L=" + std::to_string(config.levels));
    e.blaze = config.blaze;
    e.lensFocalMetres = config.lens;
    if (config.correction) e.correction = correction;
    gpu::SlmEncoder encoder(*ctx, e);
    std::vector<uint8_t> cpuFrame(e.frameBytes(), 0), gpuFrame;
    for (int slot = 0; slot < std::min(e.packing.slots(), 3); ++slot) {
      std::vector<Complex> field = randomField(w, h, 100 + uint32_t(slot));
      cgh::packLevels(e.packing, cgh::encodeLevels(e, field), slot, cpuFrame);
      gpuFrame = encoder.encode(field, slot);
      for (int s = 0; s <= slot; ++s) {
        Agreement a = compareFrames(e, gpuFrame, cpuFrame, s);
        EXPECT_LE(a.maxIndexStep, 1);
        EXPECT_LE(double(a.differing), 1e-4 * double(a.samples));
        if (s == slot) {
          total += a.samples;
          totalDiffering += a.differing;
        }
      }
    }
    if (e.packing.slots() > 1) {
      encoder.clearFrame();
      std::vector<uint8_t> cleared = encoder.encode(randomField(w, h, 7), 1);
      EXPECT_EQ(cgh::unpackLevels(e.packing, cleared, 0, size_t(w) * h),
                std::vector<uint16_t>(size_t(w) * h, 0));
    }
  }
  std::cout << "[ measured ] GPU vs CPU: " << totalDiffering << " of " << total
            << " samples differ (all within one level)\n";
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(SlmGpu, RefusesWrongSizesAndSlots) {
  auto ctx = test::makeValidatedContext();
  gpu::SlmEncoder encoder(*ctx, plainEncoding(8, 4, 16, {PackingKind::Bitplane, 4}));
  expectError([&] { encoder.encode(std::vector<Complex>(31)); }, ErrorKind::Internal,
              {"31 samples", "8x4"});
  expectError([&] { encoder.encode(std::vector<Complex>(32), 6); }, ErrorKind::Internal,
              {"slot 6 of 6"});
  expectError([&] { gpu::SlmEncoder bad(*ctx, plainEncoding(8, 4, 512)); }, ErrorKind::Usage,
              {"512 phase levels"});
  EXPECT_NO_VALIDATION(*ctx);
}

// --- reconstruction: the blaze moves the image by the grating equation's angle
// ---------------------

struct Peak {
  double x = 0, y = 0;  // metres, spec §1 frame
  double value = 0;
};

// The brightest pixel, refined by the intensity centroid of the 7×7 pixels around it.
Peak findPeak(const std::vector<double>& image, int width, int height, double pitch) {
  size_t best = size_t(std::max_element(image.begin(), image.end()) - image.begin());
  const int bi = int(best % size_t(width)), bj = int(best / size_t(width));
  double sum = 0, si = 0, sj = 0;
  for (int j = std::max(0, bj - 3); j <= std::min(height - 1, bj + 3); ++j)
    for (int i = std::max(0, bi - 3); i <= std::min(width - 1, bi + 3); ++i) {
      double v = image[size_t(j) * size_t(width) + size_t(i)];
      sum += v;
      si += v * i;
      sj += v * j;
    }
  return {(si / sum - 0.5 * (width - 1)) * pitch, (0.5 * (height - 1) - sj / sum) * pitch,
          image[best]};
}

// The hologram of a point at (0, 0, −depth) — exp(ikr), phase formed in double — encoded for the
// SLM, turned back into the field the SLM shows (exp(2πi·level/L)), refocused at the point's
// depth (cgh/reconstruction.h) and the image's peak found.
Peak reconstructedPeak(const SlmEncoding& e, double depth, double focusDepth) {
  std::vector<Complex> field(size_t(e.width) * size_t(e.height));
  for (int j = 0; j < e.height; ++j)
    for (int i = 0; i < e.width; ++i) {
      double x = (i - 0.5 * (e.width - 1)) * e.pitchMetres,
             y = (0.5 * (e.height - 1) - j) * e.pitchMetres;
      double cycles = std::sqrt(x * x + y * y + depth * depth) / e.wavelengthMetres;
      cycles -= std::floor(cycles);
      field[size_t(j) * size_t(e.width) + size_t(i)] =
          Complex(float(std::cos(2 * kPi * cycles)), float(std::sin(2 * kPi * cycles)));
    }
  std::vector<uint16_t> levels = cgh::encodeLevels(e, field);
  cgh::ComplexField slm;
  slm.width = e.width;
  slm.height = e.height;
  slm.pitch = e.pitchMetres;
  slm.wavelength = e.wavelengthMetres;
  for (uint16_t l : levels) slm.values.push_back(std::polar(1.0, 2 * kPi * l / e.indexCount()));
  cgh::Propagator propagate = [](const cgh::ComplexField& f, double distance) {
    return cgh::propagate(f, distance);
  };
  std::vector<double> image =
      cgh::reconstructIntensity(slm, focusDepth, cgh::Pupil{}, propagate);
  return findPeak(image, e.width, e.height, e.pitchMetres);
}

TEST(SlmReconstruction, TheBlazeMovesTheImageByTheGratingAngle) {
  // 256×256 at 8 µm, 633 nm, a point 50 mm behind the SLM: its hologram's local frequency
  // reaches 0.26 cycles/pixel at the edge, so a 0.1 blaze stays below the 0.5 the SLM samples.
  const double depth = 0.05;
  SlmEncoding e = plainEncoding(256, 256, 256);
  const Peak still = reconstructedPeak(e, depth, depth);
  EXPECT_NEAR(still.x, 0, 0.1 * e.pitchMetres);
  EXPECT_NEAR(still.y, 0, 0.1 * e.pitchMetres);

  // Refocusing at z = −depth (a virtual image behind the SLM) carries the tilted wave back by
  // depth, so the image moves by −depth·tan θ, sin θ = λ f / p.
  const double tolerance = 0.125 * e.pitchMetres;  // 1 µm; the displacements are 0.2 .. 0.6 mm
  for (cgh::Blaze blaze :
       {cgh::Blaze{0.1, 0}, cgh::Blaze{0, -0.15}, cgh::Blaze{0.07, 0.05},
        cgh::parseBlaze("0.3deg,0deg", e.wavelengthMetres, e.pitchMetres, "--blaze")}) {
    SCOPED_TRACE(std::to_string(blaze.cyclesPerPixelX) + "," +
                 std::to_string(blaze.cyclesPerPixelY));
    e.blaze = blaze;
    const Peak moved = reconstructedPeak(e, depth, depth);
    const double expectedX =
        -depth *
        std::tan(cgh::blazeAngle(blaze.cyclesPerPixelX, e.wavelengthMetres, e.pitchMetres));
    const double expectedY =
        -depth *
        std::tan(cgh::blazeAngle(blaze.cyclesPerPixelY, e.wavelengthMetres, e.pitchMetres));
    std::cout << "[ measured ] blaze (" << blaze.cyclesPerPixelX << ", " << blaze.cyclesPerPixelY
              << ") c/px: image at (" << moved.x * 1e6 << ", " << moved.y * 1e6
              << ") um, grating equation (" << expectedX * 1e6 << ", " << expectedY * 1e6
              << ") um\n";
    EXPECT_NEAR(moved.x, expectedX, tolerance);
    EXPECT_NEAR(moved.y, expectedY, tolerance);
    EXPECT_GT(moved.value, 0.5 * still.value);  // the first order takes most of the light
  }
}

TEST(SlmReconstruction, TheLensMovesTheFocusWhereTheLensEquationSays) {
  // A point 50 mm behind the SLM and a lens of F = 200 mm: the wavefront's curvature becomes
  // 1/50 − 1/200 per mm, a virtual point at 66.7 mm, where the image is now sharpest.
  const double depth = 0.05, focal = 0.2;
  const double image = 1 / (1 / depth - 1 / focal);
  SlmEncoding e = plainEncoding(256, 256, 256);
  e.lensFocalMetres = focal;
  const Peak atImage = reconstructedPeak(e, depth, image);
  const Peak atObject = reconstructedPeak(e, depth, depth);
  std::cout << "[ measured ] lens F = 200 mm: peak at 66.7 mm / at 50 mm = "
            << atImage.value / atObject.value << "\n";
  EXPECT_GT(atImage.value, 4 * atObject.value);
  EXPECT_NEAR(atImage.x, 0, 0.25 * e.pitchMetres);
  e.lensFocalMetres = 0;
  EXPECT_GT(reconstructedPeak(e, depth, depth).value, 4 * reconstructedPeak(e, depth, image).value);
}

}  // namespace
}  // namespace holocast

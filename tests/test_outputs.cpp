// cgh/hologram_output.h (spec §7 kinoform, §8 files, §10 no partial output) and the
// progress line of cgh/progress.h.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <complex>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <numbers>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "holocast/cgh/hologram_output.h"

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#endif
#include <stb_image.h>
#include <xxhash.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include "holocast/cgh/error.h"
#include "holocast/cgh/progress.h"

namespace holocast::cgh {
namespace {

namespace fs = std::filesystem;
using Complex = std::complex<float>;
constexpr double kTwoPi = 2 * std::numbers::pi;

// A fresh directory under the system temp directory, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ =
        fs::temp_directory_path() / ("holocast-" + std::string(test->name()) + "-" +
                                     std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }
  std::set<std::string> entries() const {
    std::set<std::string> names;
    for (const auto& entry : fs::directory_iterator(path_)) {
      names.insert(entry.path().filename().string());
    }
    return names;
  }

 private:
  fs::path path_;
};

std::vector<uint8_t> readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string readText(const std::string& path) {
  std::vector<uint8_t> bytes = readBytes(path);
  return {bytes.begin(), bytes.end()};
}

Complex unitPhasor(double phase) {
  return Complex(static_cast<float>(std::cos(phase)), static_cast<float>(std::sin(phase)));
}

uint8_t level(Complex sample) { return encodeKinoform(std::span(&sample, 1))[0]; }

// A small field with every kind of sample: phases all round the circle, zeros, amplitudes.
std::vector<Complex> testField(int width, int height) {
  std::vector<Complex> field(static_cast<size_t>(width) * height);
  for (size_t i = 0; i < field.size(); ++i) {
    field[i] = std::polar(0.5f + 0.01f * float(i % 7), float(0.37 * double(i)));
  }
  if (!field.empty()) field[0] = 0;
  return field;
}

std::string validationMessage(const std::function<void()>& call, ErrorKind kind) {
  try {
    call();
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), kind) << error.what();
    return error.what();
  }
  ADD_FAILURE() << "no holocast::Error thrown";
  return "";
}

TEST(Kinoform, QuarterTurnsGiveQuarterLevels) {
  EXPECT_EQ(level(Complex(1, 0)), 0);
  EXPECT_EQ(level(Complex(0, 1)), 64);
  EXPECT_EQ(level(Complex(-1, 0)), 128);
  EXPECT_EQ(level(Complex(0, -1)), 192);
  EXPECT_EQ(level(Complex(1, 1)), 32);
}

TEST(Kinoform, EveryLevelCentreMapsToItsLevel) {
  for (int k = 0; k < 256; ++k) {
    EXPECT_EQ(level(unitPhasor(kTwoPi * k / 256)), k) << k;
    // arg in (-π, π]: the same phase written below zero wraps to the same level.
    EXPECT_EQ(level(unitPhasor(kTwoPi * k / 256 - kTwoPi)), k) << k;
  }
}

TEST(Kinoform, RoundsToTheNearestLevel) {
  const double step = kTwoPi / 256;
  EXPECT_EQ(level(unitPhasor(0.4 * step)), 0);
  EXPECT_EQ(level(unitPhasor(0.6 * step)), 1);
  EXPECT_EQ(level(unitPhasor(10.4 * step)), 10);
  EXPECT_EQ(level(unitPhasor(10.6 * step)), 11);
}

TEST(Kinoform, PhasesJustBelowTwoPiWrapToLevelZero) {
  const double step = kTwoPi / 256;
  EXPECT_EQ(level(unitPhasor(-1e-6)), 0);          // 255.99996 rounds to 256 = 0 mod 256
  EXPECT_EQ(level(unitPhasor(-0.4 * step)), 0);    // 255.6 -> 256 -> 0
  EXPECT_EQ(level(unitPhasor(-0.6 * step)), 255);  // 255.4 -> 255
  EXPECT_EQ(level(Complex(1.0f, -1e-30f)), 0);     // arg is a tiny negative number
}

TEST(Kinoform, MinusPiAndPiAreTheSameLevel) {
  EXPECT_EQ(level(Complex(-1.0f, 0.0f)), 128);
  EXPECT_EQ(level(Complex(-1.0f, -0.0f)), 128);  // atan2 gives -π here
}

TEST(Kinoform, ZeroSamplesGiveLevelZero) {
  EXPECT_EQ(level(Complex(0.0f, 0.0f)), 0);
  EXPECT_EQ(level(Complex(-0.0f, -0.0f)), 0);  // atan2(-0, -0) would be -π, i.e. 128
  EXPECT_EQ(level(Complex(-0.0f, 0.0f)), 0);
}

TEST(Kinoform, DependsOnPhaseOnlyNotAmplitude) {
  for (float scale : {1e-30f, 1e-3f, 1.0f, 1e20f}) {
    EXPECT_EQ(level(Complex(0, scale)), 64) << scale;
    EXPECT_EQ(level(Complex(-scale, -scale)), 160) << scale;
  }
  EXPECT_EQ(level(Complex(1e-45f, 1e-45f)), 32);  // denormals still have a phase
}

TEST(Kinoform, NonFiniteSamplesGiveLevelZero) {
  EXPECT_EQ(level(Complex(std::nanf(""), 1)), 0);
  EXPECT_EQ(level(Complex(1, INFINITY)), 0);
}

TEST(Kinoform, KeepsRowMajorOrder) {
  std::vector<Complex> field = {Complex(1, 0), Complex(0, 1), Complex(-1, 0), Complex(0, -1)};
  EXPECT_EQ(encodeKinoform(field), (std::vector<uint8_t>{0, 64, 128, 192}));
  EXPECT_TRUE(encodeKinoform({}).empty());
}

TEST(FieldHash, IsXxh3OfTheComplex64BytesAsSixteenLowercaseHexDigits) {
  std::vector<Complex> field = testField(5, 3);
  XXH64_hash_t expected = XXH3_64bits(field.data(), field.size() * sizeof(Complex));
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(expected));
  EXPECT_EQ(fieldHash(field), hex);
  EXPECT_EQ(fieldHash(field).size(), 16u);
  for (char c : fieldHash(field)) EXPECT_TRUE(std::isxdigit(c) && !std::isupper(c)) << c;
  EXPECT_EQ(fieldHash({}), "2d06800538d394c2");  // XXH3-64 of no bytes, seed 0
}

TEST(FieldHash, ChangesWithOneBitOfTheField) {
  std::vector<Complex> field = testField(4, 4);
  std::string before = fieldHash(field);
  field[7] = Complex(std::nextafter(field[7].real(), 2.0f), field[7].imag());
  EXPECT_NE(fieldHash(field), before);
}

struct NpyParts {
  std::string magic;
  int major = -1, minor = -1;
  size_t headerLength = 0;
  std::string header;
};

NpyParts splitNpy(const std::vector<uint8_t>& bytes) {
  NpyParts parts;
  if (bytes.size() < 10) return parts;
  parts.magic.assign(bytes.begin(), bytes.begin() + 6);
  parts.major = bytes[6];
  parts.minor = bytes[7];
  parts.headerLength = bytes[8] | (size_t(bytes[9]) << 8);
  if (bytes.size() >= 10 + parts.headerLength) {
    parts.header.assign(bytes.begin() + 10, bytes.begin() + 10 + long(parts.headerLength));
  }
  return parts;
}

TEST(Npy, HeaderIsVersionOneWithNumpysDictAndShapeHeightByWidth) {
  std::vector<Complex> field = testField(5, 3);
  std::vector<uint8_t> npy = npyComplex64(field, 5, 3);
  NpyParts parts = splitNpy(npy);
  EXPECT_EQ(parts.magic, "\x93NUMPY");
  EXPECT_EQ(parts.major, 1);
  EXPECT_EQ(parts.minor, 0);
  const std::string dict = "{'descr': '<c8', 'fortran_order': False, 'shape': (3, 5), }";
  ASSERT_EQ(parts.header.rfind(dict, 0), 0u) << parts.header;
  // Then only spaces, and the newline that numpy ends the header with.
  EXPECT_EQ(parts.header.back(), '\n');
  EXPECT_EQ(parts.header.find_first_not_of(' ', dict.size()), parts.header.size() - 1);
  EXPECT_EQ((10 + parts.headerLength) % 64, 0u);
  EXPECT_EQ(npy.size(), 10 + parts.headerLength + 8 * field.size());
}

TEST(Npy, DataIsTheFieldsLittleEndianBytesInRowMajorOrder) {
  std::vector<Complex> field = testField(7, 2);
  field[1] = Complex(1.0f, -2.0f);
  std::vector<uint8_t> npy = npyComplex64(field, 7, 2);
  size_t dataStart = npy.size() - 8 * field.size();
  EXPECT_EQ(std::memcmp(npy.data() + dataStart, field.data(), 8 * field.size()), 0);
  // 1.0f is 0x3f800000, stored low byte first.
  const uint8_t one[4] = {0x00, 0x00, 0x80, 0x3f};
  EXPECT_EQ(std::memcmp(npy.data() + dataStart + 8, one, 4), 0);
}

TEST(Npy, DataStartsOnA64ByteBoundaryForEveryShape) {
  // Shapes whose header text lengths cover several remainders mod 64, and empty arrays.
  const std::pair<int, int> shapes[] = {{0, 0},       {1, 1},     {9, 1},     {10, 10},   {99, 100},
                                        {1920, 1080}, {65536, 1}, {1, 65536}, {12345, 3}, {0, 7}};
  for (auto [width, height] : shapes) {
    std::vector<Complex> field(size_t(width) * size_t(height));
    std::vector<uint8_t> npy = npyComplex64(field, width, height);
    NpyParts parts = splitNpy(npy);
    EXPECT_EQ((10 + parts.headerLength) % 64, 0u) << width << "x" << height;
    EXPECT_EQ(parts.header.back(), '\n');
    std::string shape =
        "'shape': (" + std::to_string(height) + ", " + std::to_string(width) + "), }";
    EXPECT_NE(parts.header.find(shape), std::string::npos) << parts.header;
    EXPECT_EQ(npy.size(), 10 + parts.headerLength + 8 * field.size());
  }
}

TEST(Npy, RefusesAFieldThatDoesNotMatchTheShape) {
  std::vector<Complex> field(6);
  validationMessage([&] { npyComplex64(field, 4, 2); }, ErrorKind::Internal);
  validationMessage([&] { npyComplex64(field, -2, -3); }, ErrorKind::Internal);
}

TEST(GrayPng, RoundTripsThroughStbImage) {
  TempDir dir;
  const int width = 17, height = 5;
  std::vector<uint8_t> pixels(width * height);
  for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<uint8_t>(i * 37 + 11);
  writeGrayPng(dir / "gray.png", pixels, width, height);
  int w = 0, h = 0, channels = 0;
  stbi_uc* loaded = stbi_load((dir / "gray.png").c_str(), &w, &h, &channels, 0);
  ASSERT_NE(loaded, nullptr) << stbi_failure_reason();
  EXPECT_EQ(w, width);
  EXPECT_EQ(h, height);
  EXPECT_EQ(channels, 1);
  EXPECT_EQ(std::vector<uint8_t>(loaded, loaded + w * h), pixels);
  stbi_image_free(loaded);
  EXPECT_EQ(dir.entries(), std::set<std::string>{"gray.png"});
}

TEST(GrayPng, RefusesEmptyOrMismatchedImages) {
  TempDir dir;
  std::vector<uint8_t> pixels(6);
  validationMessage([&] { writeGrayPng(dir / "a.png", pixels, 0, 0); }, ErrorKind::Internal);
  validationMessage([&] { writeGrayPng(dir / "a.png", pixels, 4, 2); }, ErrorKind::Internal);
  EXPECT_TRUE(dir.entries().empty());
}

nlohmann::json sampleMetadata() {
  return {{"wavelength_m", 635e-9},
          {"pitch_m", 8e-6},
          {"width", 6},
          {"height", 4},
          {"scene", "pyramids.gltf"}};
}

TEST(HologramFiles, WritesNpyPngAndJsonThatAgreeWithTheField) {
  TempDir dir;
  const int width = 6, height = 4;
  std::vector<Complex> field = testField(width, height);
  writeHologramFiles(dir / "holo", field, width, height, sampleMetadata());
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"holo.json", "holo.npy", "holo.png"}));

  EXPECT_EQ(readBytes(dir / "holo.npy"), npyComplex64(field, width, height));

  int w = 0, h = 0, channels = 0;
  stbi_uc* png = stbi_load((dir / "holo.png").c_str(), &w, &h, &channels, 0);
  ASSERT_NE(png, nullptr);
  EXPECT_EQ(w, width);
  EXPECT_EQ(h, height);
  EXPECT_EQ(channels, 1);
  EXPECT_EQ(std::vector<uint8_t>(png, png + w * h), encodeKinoform(field));
  stbi_image_free(png);

  std::string text = readText(dir / "holo.json");
  nlohmann::json json = nlohmann::json::parse(text);
  EXPECT_EQ(json["field_hash"], fieldHash(field));
  EXPECT_EQ(json["scene"], "pyramids.gltf");
  EXPECT_EQ(json["width"], 6);
  EXPECT_EQ(json["wavelength_m"].get<double>(), 635e-9);
  EXPECT_EQ(text, json.dump(2) + "\n");  // pretty, two spaces, one final newline
}

TEST(HologramFiles, ReplacesExistingFiles) {
  TempDir dir;
  for (const char* ext : {".npy", ".png", ".json"})
    writeText(dir / ("holo" + std::string(ext)), "old");
  std::vector<Complex> field = testField(3, 2);
  writeHologramFiles(dir / "holo", field, 3, 2, sampleMetadata());
  EXPECT_EQ(readBytes(dir / "holo.npy"), npyComplex64(field, 3, 2));
  EXPECT_NE(readText(dir / "holo.json"), "old");
  EXPECT_EQ(dir.entries().size(), 3u);
}

TEST(HologramFiles, AMissingDirectoryIsAnErrorNamingItAndCreatesNothing) {
  TempDir dir;
  std::vector<Complex> field = testField(3, 2);
  std::string message = validationMessage(
      [&] { writeHologramFiles(dir / "missing/holo", field, 3, 2, sampleMetadata()); },
      ErrorKind::Input);
  EXPECT_NE(message.find("directory '" + (dir / "missing") + "' does not exist"), std::string::npos)
      << message;
  EXPECT_TRUE(dir.entries().empty());
}

TEST(HologramFiles, ATargetThatIsADirectoryLeavesEveryOldFileAsItWas) {
  TempDir dir;
  writeText(dir / "holo.npy", "old npy");
  writeText(dir / "holo.json", "old json");
  fs::create_directory(dir / "holo.png");
  std::vector<Complex> field = testField(3, 2);
  std::string message = validationMessage(
      [&] { writeHologramFiles(dir / "holo", field, 3, 2, sampleMetadata()); }, ErrorKind::Input);
  EXPECT_NE(message.find(dir / "holo.png"), std::string::npos) << message;
  EXPECT_EQ(readText(dir / "holo.npy"), "old npy");
  EXPECT_EQ(readText(dir / "holo.json"), "old json");
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"holo.json", "holo.npy", "holo.png"}));
}

TEST(HologramFiles, AFailureAfterTheFirstTemporaryRemovesIt) {
  TempDir dir;
  // The PNG's temporary cannot be created (a directory has its name): the NPY's temporary,
  // already written by then, must go too.
  std::string blocker = dir / ("holo.png.tmp-" + std::to_string(::getpid()));
  fs::create_directory(blocker);
  std::vector<Complex> field = testField(3, 2);
  std::string message = validationMessage(
      [&] { writeHologramFiles(dir / "holo", field, 3, 2, sampleMetadata()); }, ErrorKind::Input);
  EXPECT_NE(message.find("holo.png"), std::string::npos) << message;
  EXPECT_EQ(dir.entries(), std::set<std::string>{fs::path(blocker).filename().string()});
}

TEST(HologramFiles, RefusesMismatchedSizesBeforeWritingAnything) {
  TempDir dir;
  std::vector<Complex> field(5);
  validationMessage([&] { writeHologramFiles(dir / "holo", field, 3, 2, sampleMetadata()); },
                    ErrorKind::Internal);
  validationMessage([&] { writeHologramFiles(dir / "holo", {}, 0, 0, sampleMetadata()); },
                    ErrorKind::Internal);
  EXPECT_TRUE(dir.entries().empty());
}

TEST(HologramFiles, NonUtf8MetadataIsWrittenNotThrown) {
  TempDir dir;
  nlohmann::json metadata = sampleMetadata();
  metadata["scene"] = std::string("scene-\xff.gltf");  // a file name need not be UTF-8
  std::vector<Complex> field = testField(2, 2);
  writeHologramFiles(dir / "holo", field, 2, 2, metadata);
  EXPECT_EQ(nlohmann::json::parse(readText(dir / "holo.json"))["field_hash"], fieldHash(field));
}

TEST(AtomicFile, WritesTheBytesAndLeavesNoTemporary) {
  TempDir dir;
  std::string bytes("a\0b\nc", 5);
  writeFileAtomically(dir / "f.bin", bytes);
  EXPECT_EQ(readText(dir / "f.bin"), bytes);
  writeFileAtomically(dir / "f.bin", "");
  EXPECT_EQ(readText(dir / "f.bin"), "");
  EXPECT_EQ(dir.entries(), std::set<std::string>{"f.bin"});
}

TEST(ProgressLine, ShowsBarPercentElapsedAndEta) {
  EXPECT_EQ(formatProgressLine("render", 0.5, 12.3, false),
            "render [##########----------]  50%  12.3 s elapsed, ETA 12.3 s");
  EXPECT_EQ(formatProgressLine("render", 0.25, 10.0, false),
            "render [#####---------------]  25%  10.0 s elapsed, ETA 30.0 s");
  EXPECT_EQ(formatProgressLine("render", 0.0, 0.2, false),
            "render [--------------------]   0%  0.2 s elapsed, ETA --");
}

TEST(ProgressLine, ShowsOneHundredPercentOnlyWhenDone) {
  EXPECT_EQ(formatProgressLine("render", 0.9999, 5.0, false).find("100%"), std::string::npos);
  EXPECT_EQ(formatProgressLine("render", 1.0, 24.44, true),
            "render [####################] 100%  24.4 s");
}

TEST(ProgressLine, ClampsFractionsOutsideZeroToOne) {
  EXPECT_EQ(formatProgressLine("x", 2.0, 1.0, true), formatProgressLine("x", 1.0, 1.0, true));
  EXPECT_EQ(formatProgressLine("x", -1.0, 1.0, false), formatProgressLine("x", 0.0, 1.0, false));
  EXPECT_EQ(formatProgressLine("x", std::nan(""), 1.0, false),
            formatProgressLine("x", 0.0, 1.0, false));
}

TEST(ProgressLine, LongDurationsUseMinutesAndHours) {
  EXPECT_EQ(formatDuration(0.04), "0.0 s");
  EXPECT_EQ(formatDuration(59.9), "59.9 s");
  EXPECT_EQ(formatDuration(59.96), "1 min 00 s");
  EXPECT_EQ(formatDuration(125), "2 min 05 s");
  EXPECT_EQ(formatDuration(3599.6), "1 h 00 min");
  EXPECT_EQ(formatDuration(3720), "1 h 02 min");
  EXPECT_EQ(formatDuration(-3), "0.0 s");
  EXPECT_EQ(formatDuration(INFINITY), "0.0 s");
}

TEST(ProgressBar, WritesNothingWhenStderrIsNotATerminal) {
  ::testing::internal::CaptureStderr();  // stderr becomes a file, so not a terminal
  {
    ProgressBar bar("render", true);
    bar.update(0.5);
    bar.finish();
  }
  {
    ProgressBar disabled("render", false);
    disabled.update(0.5);
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

}  // namespace
}  // namespace holocast::cgh

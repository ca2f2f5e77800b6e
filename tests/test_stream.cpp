// The frame loop through the CLI: record and replay bit for bit,
// replay naming the first differing frame, progressive accumulation of a still scene, sinks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <vector>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <sys/wait.h>

#include <stb_image.h>

#include "tests/cli_support.h"
#include "holocast/cgh/slm_encoding.h"
#include "holocast/cgh/hologram_input.h"

namespace holocast {
namespace {

using test::cli;
using test::CliRun;
using test::slurp;




const std::string kBox = std::string(HOLOCAST_TEST_DATA) + "/gltf-samples/BoxAnimated/BoxAnimated.gltf";
const std::string kPyramids = std::string(HOLOCAST_SOURCE_DIR) + "/samples/scenes/pyramids.gltf";
const std::string kSmall = "--fit 20mm --size 32x24 --theta-step 0.2deg";

// On both streaming backends: the Vulkan device (lavapipe in CI, the deterministic path of the
// replays) and the CPU fast path (the default without a GPU).
class StreamBackend : public ::testing::TestWithParam<const char*> {};

TEST_P(StreamBackend, RecordThenReplayMatchesEveryFrameAndAChangedOptionIsCaught) {
  test::TempDir dir;
  const std::string rec = dir.file("rec");
  const std::string backend = std::string(" --backend ") + GetParam();
  CliRun r = cli(dir, "record '" + kBox + "' --frames 30 --fps 30 " + kSmall + backend +
                          " --quality balanced --out '" + rec + "'");
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json record = nlohmann::json::parse(slurp(rec + "/record.json"));
  EXPECT_EQ(record["options"]["backend"], GetParam()) << "the replay runs on the recorded backend";
  ASSERT_EQ(record["frame_log"].size(), 30u);
  const nlohmann::json manifest = nlohmann::json::parse(slurp(rec + "/manifest.json"));
  ASSERT_EQ(manifest["frames"].size(), 30u);
  EXPECT_EQ(manifest["frames"][7]["xxh3"], record["frame_log"][7]["xxh3"]);
  // The box moves: frames differ (not all: the inner box turns where the outer one hides it),
  // and every frame starts its accumulation over.
  std::set<std::string> distinct;
  for (const auto& f : record["frame_log"]) distinct.insert(f["xxh3"].get<std::string>());
  EXPECT_GT(distinct.size(), 10u);
  for (const auto& f : record["frame_log"]) EXPECT_EQ(f["accumulated"], 1);

  r = cli(dir, "replay '" + rec + "'");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("all 30 frames match"), std::string::npos) << r.out;

  // One option changed (the diffuse constant): the first frame already differs.
  nlohmann::json changed = record;
  changed["options"]["kd"] = 0.7;
  std::ofstream(rec + "/record.json") << changed.dump(2);
  r = cli(dir, "replay '" + rec + "'");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("frame 0 differs"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(rec + "/diff-000000.png"));
  // A change that only shows later: the recorded hash of frame 12 altered.
  changed = record;
  changed["frame_log"][12]["xxh3"] = "0000000000000000";
  std::ofstream(rec + "/record.json") << changed.dump(2);
  r = cli(dir, "replay '" + rec + "' --check");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("frame 12 differs"), std::string::npos) << r.out;
  EXPECT_EQ(cli(dir, "replay '" + dir.file("nothing") + "'").status, 1);
}

INSTANTIATE_TEST_SUITE_P(Backends, StreamBackend, ::testing::Values("vulkan", "fast-cpu"),
                         [](const auto& info) { return std::string(info.param) == "vulkan" ? "Vulkan" : "FastCpu"; });

// The two backends stream the same frames: their fields agree to far inside spec §9, so a
// level can differ only where a sample lies within that of a level boundary, and by one.
TEST(Stream, FastCpuFramesAreTheVulkanFramesButAtLevelBoundaries) {
  test::TempDir dir;
  for (const char* backend : {"vulkan", "fast-cpu"}) {
    const CliRun r = cli(dir, "stream '" + kBox + "' --sink files:'" + dir.file(backend) + "' --frames 6 --fps 30 " +
                                  kSmall + " --quality balanced --backend " + backend);
    ASSERT_EQ(r.status, 0) << r.out;
  }
  size_t levels = 0, differ = 0;
  for (int k = 0; k < 6; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "/frame-%06d.png", k);
    int w = 0, h = 0, c = 0, w2 = 0, h2 = 0, c2 = 0;
    unsigned char* a = stbi_load((dir.file("vulkan") + name).c_str(), &w, &h, &c, 1);
    unsigned char* b = stbi_load((dir.file("fast-cpu") + name).c_str(), &w2, &h2, &c2, 1);
    ASSERT_TRUE(a && b) << name;
    ASSERT_EQ(w * h, w2 * h2);
    for (int p = 0; p < w * h; ++p) {
      const int d = std::abs(int(a[p]) - int(b[p]));
      EXPECT_LE(std::min(d, 256 - d), 1) << name << " pixel " << p;
      differ += d != 0;
    }
    levels += size_t(w) * size_t(h);
    stbi_image_free(a);
    stbi_image_free(b);
  }
  EXPECT_LE(double(differ), 1e-3 * double(levels)) << differ << " of " << levels << " levels differ";
}

// The streaming engine on the coherent kernel. The recording stores the kernel, so
// the replay runs it again and every frame matches bit for bit.
TEST(Stream, CoherentKernelRecordsAndReplaysBitForBit) {
  test::TempDir dir;
  const std::string rec = dir.file("rec");
  CliRun r = cli(dir, "record '" + kBox + "' --frames 6 --fps 30 " + kSmall +
                          " --quality balanced --kernel coherent --out '" + rec + "'");
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json record = nlohmann::json::parse(slurp(rec + "/record.json"));
  EXPECT_EQ(record["options"]["kernel"], "coherent");
  ASSERT_EQ(record["frame_log"].size(), 6u);
  r = cli(dir, "replay '" + rec + "'");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("all 6 frames match"), std::string::npos) << r.out;
}

// spec §6 for both models of spec §5b: the running mean of the s² offsets is the full fan's
// field of the same model (for cell, with the same cells: docs/spec.md §6).
TEST(Stream, AStillSceneConvergesToFullQualityAfterStrideSquaredFrames) {
  test::TempDir dir;
  CliRun r;
  for (const std::string model : {"--source hit", "--source cell --phase-cell 100um"}) {
    SCOPED_TRACE(model);
    const std::string frames = dir.file("frames" + std::to_string(model.size()));
    r = cli(dir, "stream '" + kPyramids + "' --sink files:'" + frames + "' --sink null --frames 6 --fps 10 " +
                         kSmall + " --stride 2 " + model);
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("6 frames"), std::string::npos) << r.out;
    r = cli(dir, "render '" + kPyramids + "' --backend vulkan " + kSmall + " --quality full " + model + " --out '" + dir.file("full") + "'");
    ASSERT_EQ(r.status, 0) << r.out;
    // The kinoform of the running mean after 2² = 4 frames (and after, held) against the
    // full-quality render's: the same levels, up to a level where float rounding of the two sums
    // lands a phase on the other side of a level boundary.
    auto load = [](const std::string& path, int* w, int* h) {
      int channels = 0;
      unsigned char* pixels = stbi_load(path.c_str(), w, h, &channels, 1);
      std::vector<uint8_t> out;
      if (pixels) out.assign(pixels, pixels + size_t(*w) * size_t(*h));
      stbi_image_free(pixels);
      return out;
    };
    int w = 0, h = 0, w2 = 0, h2 = 0;
    const std::vector<uint8_t> full = load(dir.file("full.png"), &w, &h);
    const std::vector<uint8_t> converged = load(frames + "/frame-000003.png", &w2, &h2);
    ASSERT_EQ(full.size(), size_t(32 * 24));
    ASSERT_EQ(converged.size(), full.size());
    size_t same = 0;
    int worst = 0;
    for (size_t k = 0; k < full.size(); ++k) {
      const int d = std::abs(int(full[k]) - int(converged[k]));
      worst = std::max(worst, std::min(d, 256 - d));
      same += d == 0;
    }
    EXPECT_LE(worst, 1);
    EXPECT_GE(same, full.size() * 99 / 100);
    // And a strided frame alone is far from it (the test can tell).
    const std::vector<uint8_t> first = load(frames + "/frame-000000.png", &w2, &h2);
    size_t firstSame = 0;
    for (size_t k = 0; k < full.size(); ++k) firstSame += first[k] == full[k];
    EXPECT_LT(firstSame, full.size() / 2);
    const nlohmann::json manifest = nlohmann::json::parse(slurp(frames + "/manifest.json"));
    ASSERT_EQ(manifest["frames"].size(), 6u);
    // Frames 3, 4 and 5 show the converged mean: identical to each other; frame 0..2 differ.
    EXPECT_EQ(manifest["frames"][3]["xxh3"], manifest["frames"][5]["xxh3"]);
    EXPECT_NE(manifest["frames"][0]["xxh3"], manifest["frames"][3]["xxh3"]);
    EXPECT_NE(manifest["frames"][2]["xxh3"], manifest["frames"][3]["xxh3"]);
  }
  r = cli(dir, "stream '" + kPyramids + "' --sink bogus --frames 1 " + kSmall);
  EXPECT_EQ(r.status, 2) << r.out;
  // No display to open a window on (the tests' environment has none): one clear line, status 1.
  const std::string log = dir.file("display.txt");
  const int raw = std::system(("env -u DISPLAY -u WAYLAND_DISPLAY '" + std::string(HOLOCAST_CLI) + "' stream '" +
                               kPyramids + "' --sink display --frames 1 " + kSmall + " >'" + log + "' 2>&1")
                                  .c_str());
  const std::string out = slurp(log);
  EXPECT_EQ(WIFEXITED(raw) ? WEXITSTATUS(raw) : 128, 1) << out;
  EXPECT_NE(out.find("holocast: error: display: no window system"), std::string::npos) << out;
}

TEST(Stream, APlmStreamsItsMemoryCellImageWithTheHologramInEveryBitplane) {
  // --slm ti-dlp6750-plm at 32x24 phase pixels: the frames are the 64x48 memory-cell image, and
  // with --planes repeat (the default) each of the 24 bitplanes holds the CPU reference's states
  // of the rendered field; --planes cycle fills slot n mod 24 only.
  test::TempDir dir;
  const std::string plm = " --slm ti-dlp6750-plm --size 32x24 --theta-step 0.2deg --fit 20mm";
  CliRun r = cli(dir, "stream '" + kPyramids + "' --sink files:'" + dir.file("repeat") +
                          "' --frames 2 --fps 10 --quality full" + plm);
  ASSERT_EQ(r.status, 0) << r.out;
  r = cli(dir, "stream '" + kPyramids + "' --sink files:'" + dir.file("cycle") +
                   "' --frames 2 --fps 10 --quality full --planes cycle" + plm);
  ASSERT_EQ(r.status, 0) << r.out;
  r = cli(dir, "render '" + kPyramids + "' --backend vulkan --quality full --out '" + dir.file("full") + "'" + plm);
  ASSERT_EQ(r.status, 0) << r.out;
  const cgh::ComplexField field = cgh::loadHologram(dir.file("full.npy"));
  const cgh::SlmEncoding e =
      [] {
        cgh::SlmEncoding x = cgh::encodingForProfile(cgh::loadSlmProfile("ti-dlp6750-plm"), 635e-9);
        x.width = 32;
        x.height = 24;
        return x;
      }();
  const std::vector<std::complex<float>> samples(field.values.begin(), field.values.end());
  const std::vector<uint16_t> expected = cgh::encodeLevels(e, samples);
  auto load = [&](const std::string& path) {
    int w = 0, h = 0, channels = 0;
    unsigned char* pixels = stbi_load(path.c_str(), &w, &h, &channels, 3);
    EXPECT_NE(pixels, nullptr) << path;
    EXPECT_EQ(w, 64);
    EXPECT_EQ(h, 48);
    std::vector<uint8_t> rgb;
    if (pixels) rgb.assign(pixels, pixels + size_t(w) * size_t(h) * 3);
    stbi_image_free(pixels);
    return rgb;
  };
  const std::vector<uint8_t> repeat = load(dir.file("repeat") + "/frame-000000.png");
  ASSERT_EQ(repeat.size(), e.frameBytes());
  for (int s = 0; s < 24; ++s) {
    const std::vector<uint16_t> got = cgh::unpackLevels(e.packing, repeat, s, 32, 24);
    size_t differ = 0;
    for (size_t k = 0; k < got.size(); ++k) differ += got[k] != expected[k];
    // The GPU's double atan may put a phase on the other side of a state edge: within 1e-4.
    EXPECT_LE(double(differ), 1e-4 * double(got.size())) << "slot " << s << ": " << differ;
  }
  // Cycle: frame 0 fills slot 0; the still scene converged at once (full quality), so frame 1 is
  // not recomputed and slot 1 keeps the cleared frame's memory value 0: state 4 everywhere.
  const std::vector<uint8_t> cycle = load(dir.file("cycle") + "/frame-000001.png");
  ASSERT_EQ(cycle.size(), e.frameBytes());
  EXPECT_EQ(cgh::unpackLevels(e.packing, cycle, 0, 32, 24),
            cgh::unpackLevels(e.packing, repeat, 0, 32, 24));
  EXPECT_EQ(cgh::unpackLevels(e.packing, cycle, 1, 32, 24), std::vector<uint16_t>(32 * 24, 4));
  const nlohmann::json manifest = nlohmann::json::parse(slurp(dir.file("repeat") + "/manifest.json"));
  EXPECT_EQ(manifest["width"], 64);
  EXPECT_EQ(manifest["height"], 48);
  r = cli(dir, "stream '" + kPyramids + "' --sink null --frames 1 --planes sometimes" + plm);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--planes"), std::string::npos) << r.out;
}

TEST(Stream, AnSlmEncodingReachesTheSinksPackedAsTheDeviceTakesIt) {
  // rgb10 with a blaze and a lens, at full quality (one frame is the whole field): the frame the
  // files sink gets is the CPU reference encoding (cgh/slm_encoding.h) of the rendered field.
  test::TempDir dir;
  const std::string frames = dir.file("frames");
  const std::string encoding = " --packing rgb10 --blaze 0.1,-0.05 --lens 200mm";
  CliRun r = cli(dir, "stream '" + kPyramids + "' --sink files:'" + frames + "' --frames 1 --fps 10 " + kSmall +
                       " --quality full" + encoding);
  ASSERT_EQ(r.status, 0) << r.out;
  r = cli(dir, "render '" + kPyramids + "' --backend vulkan " + kSmall + " --quality full --out '" + dir.file("full") + "'");
  ASSERT_EQ(r.status, 0) << r.out;
  const cgh::ComplexField field = cgh::loadHologram(dir.file("full.npy"));
  cgh::SlmEncoding e;
  e.width = 32;
  e.height = 24;
  e.pitchMetres = 8e-6;
  e.wavelengthMetres = 635e-9;
  e.packing = cgh::parsePacking("rgb10", "--packing");
  e.phaseLevels = 1024;  // all that rgb10 carries (the CLI's default without --slm)
  e.blaze = cgh::parseBlaze("0.1,-0.05", e.wavelengthMetres, e.pitchMetres, "--blaze");
  e.lensFocalMetres = 0.2;
  std::vector<std::complex<float>> samples(field.values.begin(), field.values.end());
  const std::vector<uint16_t> expected = cgh::encodeLevels(e, samples);
  int w = 0, h = 0, channels = 0;
  unsigned char* pixels = stbi_load((frames + "/frame-000000.png").c_str(), &w, &h, &channels, 3);
  ASSERT_NE(pixels, nullptr);
  ASSERT_EQ(w * h, 32 * 24);
  const std::vector<uint8_t> rgb(pixels, pixels + size_t(w) * h * 3);
  stbi_image_free(pixels);
  const std::vector<uint16_t> got = cgh::unpackLevels(e.packing, rgb, 0, size_t(w) * h);
  size_t differ = 0;
  for (size_t k = 0; k < got.size(); ++k) {
    const int d = std::abs(int(got[k]) - int(expected[k]));
    EXPECT_LE(std::min(d, 1024 - d), 1) << "sample " << k << ": " << got[k] << " vs " << expected[k];
    differ += d != 0;
  }
  // The GPU's double atan and the CPU's atan2 may round a phase onto the other side of a level
  // boundary: the SLM encoder's stated bound is 1e-4 of the samples (none of these 768).
  EXPECT_LE(double(differ), 1e-4 * double(got.size())) << differ << " samples differ";
  // The 10-bit levels use the range (not only 8 bits of it): the packing is not gray.
  EXPECT_GT(*std::max_element(got.begin(), got.end()), 255);
  const nlohmann::json manifest = nlohmann::json::parse(slurp(frames + "/manifest.json"));
  EXPECT_EQ(manifest["channels"], 3);
  // A bad encoding option is one usage line.
  r = cli(dir, "stream '" + kPyramids + "' --sink null --frames 1 " + kSmall + " --blaze 0.7");
  EXPECT_EQ(r.status, 2) << r.out;
  r = cli(dir, "stream '" + kPyramids + "' --sink null --frames 1 " + kSmall + " --slm no-such-slm");
  EXPECT_EQ(r.status, 2) << r.out;
}

TEST(Stream, BenchStreamReportsTheStagesAndTheOverheadAsJson) {
  test::TempDir dir;
  const CliRun r = cli(dir, "bench --stream '" + kPyramids + "' " + kSmall + " --frames 3 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(j["frames"], 3);
  EXPECT_EQ(j["width"], 32);
  EXPECT_EQ(j["frames_measured"], 2);  // the first frame (pipeline creation) is left out
  for (const char* key : {"hologram_ms", "encode_ms", "upload_ms", "sinks_ms", "frame_ms", "overhead_ms"})
    ASSERT_TRUE(j.contains(key) && j[key].is_number()) << key;
  // Every stage that does work takes time, and the frame holds them: the pass, the encoding and
  // the sinks run within it, and the overhead is the frame beyond the pass (medians, so with
  // some slack).
  EXPECT_GT(j["hologram_ms"].get<double>(), 0.0);
  EXPECT_GT(j["encode_ms"].get<double>(), 0.0);
  EXPECT_GE(j["frame_ms"].get<double>(), j["hologram_ms"].get<double>());
  EXPECT_GE(j["frame_ms"].get<double>(), j["encode_ms"].get<double>());
  EXPECT_LE(j["overhead_ms"].get<double>(), j["frame_ms"].get<double>());
  // The overhead is the frame beyond the pass: it covers the encoding at least.
  EXPECT_GE(j["overhead_ms"].get<double>(), j["encode_ms"].get<double>() * 0.99);
  EXPECT_EQ(j["target_overhead_ms"], 2.0);
}

}  // namespace
}  // namespace holocast

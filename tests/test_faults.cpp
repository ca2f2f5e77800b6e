// Faults that must end cleanly (spec §10): one line `holocast: error: ...`, the exit status of
// spec §10, nothing half-written and the last good state intact. SIGINT and SIGTERM during a
// render and a stream.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <stb_image.h>

#include "holocast/cgh/error.h"
#include "holocast/device/sink.h"
#include "holocast/gpu/vulkan_context.h"
#include "tests/cli_support.h"
#include "tests/gltf_bytes.h"

namespace holocast::test {
namespace {

namespace fs = std::filesystem;

const std::string kPyramids = std::string(HOLOCAST_SOURCE_DIR) + "/samples/scenes/pyramids.gltf";
// A stream whose frames take a few milliseconds each on the CPU fast path.
const std::string kSmallStream =
    "--size 16x16 --theta-step 0.5deg --fit 20mm --fps 30 --backend fast-cpu";

std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) names.insert(e.path().filename().string());
  return names;
}

size_t lines(const std::string& text) { return size_t(std::count(text.begin(), text.end(), '\n')); }

// The manifest of a files sink's DIR: valid JSON whose frames are exactly the frame files on disk,
// each whole (its pixels hash to the manifest's xxh3); returns the frame indices it lists.
std::vector<uint64_t> checkManifest(const fs::path& dir) {
  std::vector<uint64_t> indices;
  std::ifstream in(dir / "manifest.json");
  EXPECT_TRUE(in) << "no manifest in " << dir;
  if (!in) return indices;
  nlohmann::json manifest;
  try {
    manifest = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "manifest.json is not JSON: " << e.what();
    return indices;
  }
  std::set<std::string> listed;
  for (const auto& f : manifest["frames"]) {
    const std::string file = f["file"];
    listed.insert(file);
    indices.push_back(f["index"].get<uint64_t>());
    int w = 0, h = 0, channels = 0;
    stbi_uc* pixels = stbi_load((dir / file).string().c_str(), &w, &h, &channels, 0);
    EXPECT_NE(pixels, nullptr) << file << " is listed but not a whole PNG";
    if (!pixels) continue;
    std::vector<uint8_t> bytes(pixels, pixels + size_t(w) * size_t(h) * size_t(channels));
    stbi_image_free(pixels);
    EXPECT_EQ(device::hashHex(bytes), f["xxh3"].get<std::string>()) << file;
  }
  std::set<std::string> onDisk;
  for (const std::string& name : entries(dir))
    if (name != "manifest.json") onDisk.insert(name);
  EXPECT_EQ(onDisk, listed) << "the manifest lists other files than the frames on disk";
  return indices;
}

// --- SIGINT and SIGTERM -------------------------------------------------------------------------

// CPU seconds process `pid` has used (utime + stime of /proc/PID/stat).
double cpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const size_t close = text.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream fields(text.substr(close + 2));
  std::string field;
  unsigned long long utime = 0, stime = 0;
  for (int k = 3; k <= 15 && fields >> field; ++k) {
    if (k == 14) utime = std::stoull(field);
    if (k == 15) stime = std::stoull(field);
  }
  return double(utime + stime) / double(sysconf(_SC_CLK_TCK));
}

class FaultsSignal : public ::testing::TestWithParam<int> {};

TEST_P(FaultsSignal, ARenderStoppedWhileComputingLeavesNoOutput) {
  const int signal = GetParam();
  TempDir dir;
  // About a minute of work at 128x128 and stride 1 on one core: it is computing when signalled.
  CliProcess p = startCli(dir, "render '" + kPyramids + "' --size 128x128 --quality full --backend fast-cpu "
                               "--out '" + (dir.path() / "out" / "r").string() + "'");
  ASSERT_TRUE(waitFor([&] { return catchesInterrupts(p.pid) && cpuSeconds(p.pid) >= 0.3; }))
      << "the render never started: " << p.err();
  ASSERT_EQ(::kill(p.pid, signal), 0);
  EXPECT_EQ(p.wait(), 128 + signal);
  EXPECT_EQ(p.err(), std::string("holocast: error: interrupted by ") +
                         (signal == SIGINT ? "SIGINT" : "SIGTERM") + "\n");
  EXPECT_TRUE(entries(dir.path() / "out").empty());
}

TEST_P(FaultsSignal, ARenderStoppedWhileWritingRemovesWhatItWrote) {
  const int signal = GetParam();
  TempDir dir;
  const fs::path out = dir.path() / "out";
  // The PNG's temporary is a FIFO nobody reads: the render blocks opening it, with the .npy's
  // temporary written; the signal then comes while the outputs are half written.
  CliProcess p = startCli(dir, "render '" + kPyramids + "' --size 8x8 --theta-step 0.5deg --fit 20mm "
                               "--backend fast-cpu --out '" + (out / "r").string() + "'",
                          "mkdir -p '" + out.string() + "' && mkfifo '" + dir.file("fifo") + "' && ln -s '" +
                              dir.file("fifo") + "' '" + out.string() + "/r.png.tmp-'$$");
  const std::string npyTemporary = (out / ("r.npy.tmp-" + std::to_string(p.pid))).string();
  ASSERT_TRUE(waitFor([&] { return fs::exists(npyTemporary) && catchesInterrupts(p.pid); }))
      << "the render never wrote: " << p.err();
  ASSERT_EQ(::kill(p.pid, signal), 0);
  EXPECT_EQ(p.wait(), 128 + signal);
  EXPECT_EQ(lines(p.err()), 1u) << p.err();
  EXPECT_NE(p.err().find("interrupted by"), std::string::npos) << p.err();
  EXPECT_TRUE(entries(out).empty()) << "left behind: " << *entries(out).begin();
}

TEST_P(FaultsSignal, AStreamStopsAfterTheFrameInFlightWithItsSummaryAndManifest) {
  const int signal = GetParam();
  TempDir dir;
  const fs::path frames = dir.path() / "frames";
  CliProcess p = startCli(dir, "stream '" + kPyramids + "' --sink 'files:" + frames.string() +
                                   "' --sink null --frames 100000000 " + kSmallStream);
  ASSERT_TRUE(waitFor([&] { return fs::exists(frames / "frame-000002.png"); })) << p.err();
  ASSERT_EQ(::kill(p.pid, signal), 0);
  EXPECT_EQ(p.wait(), 128 + signal);
  const std::string name = signal == SIGINT ? "SIGINT" : "SIGTERM";
  EXPECT_EQ(p.err(), "holocast: error: interrupted by " + name + "\n");
  EXPECT_NE(p.out().find("frames in"), std::string::npos) << p.out();
  EXPECT_NE(p.out().find("stopped by " + name), std::string::npos) << p.out();
  // Every frame on disk is whole and listed, in order from 0; no temporary is left.
  const std::vector<uint64_t> listed = checkManifest(frames);
  ASSERT_GE(listed.size(), 3u);
  for (size_t k = 0; k < listed.size(); ++k) EXPECT_EQ(listed[k], k);
}

INSTANTIATE_TEST_SUITE_P(Faults, FaultsSignal, ::testing::Values(SIGINT, SIGTERM),
                         [](const auto& info) { return info.param == SIGINT ? "Sigint" : "Sigterm"; });

}  // namespace
}  // namespace holocast::test

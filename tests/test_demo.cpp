// The interactive demo (samples/holocast_demo.cpp), run as its own executable:
// with --auto on a private Xorg server (dummy driver) it streams a fixed number of frames to a
// files sink while the node moves along its path, the manifest shows the accumulation of the
// still frames restarting at each move, the frames at each restart differ only by the node's
// position and differ, and the control window on the screen shows the last frame's levels
// (read back from the X server). An unknown --node is a usage error in one line, before any
// window or device.
#include <gtest/gtest.h>
#include <stb_image.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "tests/test_support.h"
#include "tests/x_server.h"

namespace holocast::test {
namespace {

#define REQUIRE_SERVER(server)                                               \
  do {                                                                       \
    if (skipDisplayTests()) GTEST_SKIP() << "HOLOCAST_SKIP_DISPLAY_TESTS=1"; \
    ASSERT_TRUE((server).ok()) << (server).error();                          \
    setenv("DISPLAY", (server).display().c_str(), 1);                        \
  } while (0)

struct DemoRun {
  int status = -1;
  std::string out;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// `prefix` goes before the executable (e.g. "env -u DISPLAY").
DemoRun demo(const TempDir& dir, const std::string& args, const std::string& prefix = "") {
  const std::string log = dir.file("demo-log.txt");
  const std::string command =
      prefix + " '" + std::string(HOLOCAST_DEMO) + "' " + args + " >'" + log + "' 2>&1";
  const int raw = std::system(command.c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : 128, slurp(log)};
}

const std::string kSmall = "--size 32x24 --theta-step 0.2deg --fit 20mm";
// The demo's preview of a 32x24 frame: 16-fold, 512x384, at the window's top-left.
constexpr int kW = 32, kH = 24, kScale = 16;

TEST(Demo, AutoPathMovesTheNodeRestartsTheAccumulationAndTheWindowShowsTheFrame) {
  DummyXServer server({{640, 480}});
  REQUIRE_SERVER(server);
  TempDir dir;
  const std::string frames = dir.file("frames");
  // The demo runs beside this thread, which reads the screen back until it ends (the window
  // stays up for --hold after the last frame).
  std::atomic<bool> done{false};
  DemoRun run;
  std::thread runner([&] {
    run = demo(dir, "--auto --frames 12 --hold 3s --sink 'files:" + frames + "' " + kSmall);
    done = true;
  });
  std::deque<std::vector<uint8_t>> shown;  // the latest screens that showed anything
  const auto start = std::chrono::steady_clock::now();
  while (!done && std::chrono::steady_clock::now() - start < std::chrono::seconds(240)) {
    std::vector<uint8_t> rgb = server.grab(0, 0, kW * kScale, kH * kScale);
    bool lit = false;
    for (uint8_t v : rgb) lit = lit || v != 0;
    if (lit) {
      shown.push_back(std::move(rgb));
      if (shown.size() > 20) shown.pop_front();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  runner.join();
  ASSERT_EQ(run.status, 0) << run.out;
  EXPECT_NE(run.out.find("12 frames"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("'front_pyramid' moved 2 times"), std::string::npos) << run.out;

  const nlohmann::json manifest = nlohmann::json::parse(slurp(frames + "/manifest.json"));
  EXPECT_EQ(manifest["width"], kW);
  EXPECT_EQ(manifest["height"], kH);
  ASSERT_EQ(manifest["frames"].size(), 12u);
  std::set<std::string> hashes;
  for (size_t k = 0; k < 12; ++k) {
    const nlohmann::json& f = manifest["frames"][k];
    EXPECT_EQ(f["index"], k);
    EXPECT_TRUE(std::filesystem::exists(frames + "/" + f["file"].get<std::string>())) << f.dump();
    // --auto holds each corner of its path for 4 frames: the accumulation steps through the
    // stride's offsets (row-major) while the node is still and starts over when it moves.
    EXPECT_EQ(f["stride"], 10) << f.dump();
    const int expected = int(k % 4);
    EXPECT_EQ(f["offset"], nlohmann::json::array({expected / 10, expected % 10})) << "frame " << k;
    hashes.insert(f["xxh3"].get<std::string>());
  }
  EXPECT_EQ(hashes.size(), 12u);  // every frame shows something new
  // Frames 0, 4 and 8 are each one sub-frame at offset 0,0: only the node's position differs.
  EXPECT_NE(manifest["frames"][0]["xxh3"], manifest["frames"][4]["xxh3"]);
  EXPECT_NE(manifest["frames"][4]["xxh3"], manifest["frames"][8]["xxh3"]);
  EXPECT_NE(manifest["frames"][0]["xxh3"], manifest["frames"][8]["xxh3"]);

  // The control window showed the last frame's levels, 16-fold, as (g, g, g).
  const std::string lastFile = frames + "/" + manifest["frames"][11]["file"].get<std::string>();
  int w = 0, h = 0, channels = 0;
  unsigned char* last = stbi_load(lastFile.c_str(), &w, &h, &channels, 1);
  ASSERT_NE(last, nullptr) << lastFile;
  ASSERT_EQ(w, kW);
  ASSERT_EQ(h, kH);
  std::vector<uint8_t> expected(size_t(kW * kScale) * size_t(kH * kScale) * 3);
  for (int y = 0; y < kH * kScale; ++y)
    for (int x = 0; x < kW * kScale; ++x)
      for (int c = 0; c < 3; ++c)
        expected[(size_t(y) * size_t(kW * kScale) + size_t(x)) * 3 + size_t(c)] =
            last[size_t(y / kScale) * size_t(kW) + size_t(x / kScale)];
  stbi_image_free(last);
  ASSERT_FALSE(shown.empty()) << "the demo's window never showed anything on the screen";
  bool match = false;
  size_t fewest = expected.size(), compared = 0;
  for (const std::vector<uint8_t>& rgb : shown) {
    if (rgb.size() != expected.size()) continue;
    ++compared;
    size_t bad = 0;
    for (size_t k = 0; k < rgb.size(); ++k) bad += rgb[k] != expected[k];
    fewest = std::min(fewest, bad);
    match = match || bad == 0;
  }
  EXPECT_TRUE(match)
      << "no screen read back showed the last frame's preview; fewest differing bytes " << fewest
      << " of " << expected.size() << " (" << compared << " screens)";
}

TEST(Demo, AnUnknownNodeIsAUsageErrorInOneLine) {
  TempDir dir;
  // No display at all: the node is checked before any window or device is opened.
  DemoRun run =
      demo(dir, "--node no_such_node --frames 1 " + kSmall, "env -u DISPLAY -u WAYLAND_DISPLAY");
  EXPECT_EQ(run.status, 2) << run.out;
  EXPECT_EQ(run.out.rfind("holocast-demo: error: --node: no node named 'no_such_node'", 0), 0u)
      << run.out;
  EXPECT_NE(run.out.find("front_pyramid"), std::string::npos) << run.out;  // names what there is
  ASSERT_FALSE(run.out.empty());
  EXPECT_EQ(run.out.find('\n'), run.out.size() - 1) << run.out;  // one line
  // A step without a unit is refused the same way.
  run = demo(dir, "--step 1 --frames 1 " + kSmall, "env -u DISPLAY -u WAYLAND_DISPLAY");
  EXPECT_EQ(run.status, 2) << run.out;
  EXPECT_EQ(run.out.rfind("holocast-demo: error: --step:", 0), 0u) << run.out;
}

}  // namespace
}  // namespace holocast::test

// The display sink (device/display.h) on a private Xorg server with the dummy driver and two
// monitors: the bytes read back from the X server equal the frames' levels exactly, the window
// lands on the monitor the spec names, the primary is refused unless allowed, and a window closed
// or a monitor unplugged mid-stream ends the stream with a message and a summary (no hang).
// Vulkan on lavapipe with the validation layer on the display's own instance.
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <sys/wait.h>
#include <thread>

#include <gtest/gtest.h>

#include "holocast/device/display.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/hologram_output.h"
#include "tests/test_support.h"
#include "tests/x_server.h"

namespace holocast::test {
namespace {

// DUMMY0 (primary) 640x480, DUMMY1 320x240 to its right.
const std::vector<DummyMonitor> kTwoMonitors = {{640, 480}, {320, 240}};

#define REQUIRE_SERVER(server)                                                          \
  do {                                                                                  \
    if (skipDisplayTests()) GTEST_SKIP() << "HOLOCAST_SKIP_DISPLAY_TESTS=1";            \
    ASSERT_TRUE((server).ok()) << (server).error();                                     \
    setenv("DISPLAY", (server).display().c_str(), 1);                                   \
  } while (0)

// Whether the X server shows `levels` (gray, w x h) at (x, y) exactly, as (g, g, g); waits up to
// 3 s for the frame to reach the screen (FIFO presentation).
bool showsExactly(const DummyXServer& server, int x, int y, int w, int h,
                  const std::vector<uint8_t>& levels, size_t* mismatches = nullptr) {
  size_t bad = levels.size();
  for (int attempt = 0; attempt < 60 && bad != 0; ++attempt) {
    if (attempt > 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const std::vector<uint8_t> rgb = server.grab(x, y, w, h);
    if (rgb.size() != levels.size() * 3) continue;
    bad = 0;
    for (size_t k = 0; k < levels.size(); ++k)
      bad += rgb[3 * k] != levels[k] || rgb[3 * k + 1] != levels[k] || rgb[3 * k + 2] != levels[k];
  }
  if (mismatches) *mismatches = bad;
  return bad == 0;
}

device::Frame frameOf(const std::vector<uint8_t>& levels, int w, int h, uint64_t index) {
  device::Frame f;
  f.index = index;
  f.width = w;
  f.height = h;
  f.pixels = levels;
  return f;
}

TEST(DisplayMonitors, ChoosesByNameIndexPositionAndResolution) {
  std::vector<device::MonitorInfo> m(3);
  m[0] = {0, "HDMI-1", 0, 0, 1920, 1080, 60, 500, 280, true};
  m[1] = {1, "DP-2", 1920, 0, 1920, 1080, 60, 15, 9, false};
  m[2] = {2, "DP-3", 3840, 0, 1280, 1024, 60, 15, 9, false};
  EXPECT_EQ(device::chooseMonitor(m, "DP-2", false).index, 1);
  EXPECT_EQ(device::chooseMonitor(m, "dp-3", false).index, 2);  // case-insensitive
  EXPECT_EQ(device::chooseMonitor(m, "#2", false).index, 2);
  EXPECT_EQ(device::chooseMonitor(m, "1", false).index, 1);
  EXPECT_EQ(device::chooseMonitor(m, "@3840,0", false).index, 2);
  EXPECT_EQ(device::chooseMonitor(m, "1280x1024", false).index, 2);
  EXPECT_THROW(device::chooseMonitor(m, "1920x1080", false), Error);  // two of that mode
  EXPECT_THROW(device::chooseMonitor(m, "DP", false), Error);         // ambiguous substring
  EXPECT_THROW(device::chooseMonitor(m, "VGA-9", false), Error);
  EXPECT_THROW(device::chooseMonitor(m, "#7", false), Error);
  EXPECT_THROW(device::chooseMonitor(m, "@1,2,3", false), Error);
  EXPECT_THROW(device::chooseMonitor(m, "", false), Error);  // two non-primary ones
  try {
    device::chooseMonitor(m, "HDMI-1", false);
    ADD_FAILURE() << "the primary was not refused";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Usage);
    EXPECT_NE(std::string(e.what()).find("--allow-primary"), std::string::npos) << e.what();
  }
  EXPECT_EQ(device::chooseMonitor(m, "HDMI-1", true).index, 0);
  m.pop_back();
  EXPECT_EQ(device::chooseMonitor(m, "", false).index, 1);  // the only one that is not primary
}

TEST(Display, BytesOnTheScreenAreTheFramesLevelsExactly) {
  DummyXServer server(kTwoMonitors);
  REQUIRE_SERVER(server);
  const std::vector<device::MonitorInfo> monitors = device::listMonitors();
  ASSERT_EQ(monitors.size(), 2u);
  device::DisplaySink sink({"DUMMY1", false, true});
  const int w = 320, h = 240;
  sink.open(w, h);
  EXPECT_EQ(sink.monitor().name, "DUMMY1");
  // A sequence: every level in a ramp, random levels, a kinoform, and the ramp reversed.
  std::vector<std::vector<uint8_t>> frames;
  std::vector<uint8_t> ramp(size_t(w) * h);
  for (size_t k = 0; k < ramp.size(); ++k) ramp[k] = uint8_t(k % 256);
  frames.push_back(ramp);
  std::mt19937 rng(3);
  std::vector<uint8_t> noise(ramp.size());
  for (auto& v : noise) v = uint8_t(rng());
  frames.push_back(noise);
  std::vector<std::complex<float>> field(ramp.size());
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const double r2 = double((i - w / 2) * (i - w / 2) + (j - h / 2) * (j - h / 2));
      field[size_t(j) * w + i] = std::polar(1.0f, float(r2 * 0.01));  // a lens phase
    }
  frames.push_back(cgh::encodeKinoform(field));
  frames.push_back(std::vector<uint8_t>(ramp.rbegin(), ramp.rend()));
  for (size_t f = 0; f < frames.size(); ++f) {
    sink.present(frameOf(frames[f], w, h, f));
    sink.poll();
    size_t bad = 0;
    EXPECT_TRUE(showsExactly(server, server.left(1), 0, w, h, frames[f], &bad))
        << "frame " << f << ": " << bad << " of " << frames[f].size() << " pixels differ";
  }
  // A packed frame (3 channels, e.g. rgb10 or bitplanes): each channel reaches its own colour.
  std::vector<uint8_t> rgb(size_t(w) * h * 3);
  for (size_t k = 0; k < rgb.size(); ++k) rgb[k] = uint8_t(rng());
  device::Frame packed = frameOf(rgb, w, h, frames.size());
  packed.channels = 3;
  sink.present(packed);
  bool same = false;
  for (int attempt = 0; attempt < 60 && !same; ++attempt) {
    if (attempt > 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    same = server.grab(server.left(1), 0, w, h) == rgb;
  }
  EXPECT_TRUE(same) << "the RGB frame did not reach the screen byte for byte";
  // Nothing of it on the primary monitor.
  const std::vector<uint8_t> primary = server.grab(0, 0, 640, 480);
  size_t lit = 0;
  for (uint8_t v : primary) lit += v != 0;
  EXPECT_EQ(lit, 0u);
  EXPECT_EQ(sink.dropped(), 0u);
  sink.close();  // throws on any validation message
}

TEST(Display, TheWindowLandsOnTheMonitorTheSpecNames) {
  DummyXServer server(kTwoMonitors);
  REQUIRE_SERVER(server);
  std::vector<uint8_t> levels(320 * 240);
  for (size_t k = 0; k < levels.size(); ++k) levels[k] = uint8_t(37 + (k * 7) % 200);
  for (const std::string spec : {"DUMMY1", "dummy1", "#1", "1", "@640,0", "320x240", ""}) {
    device::DisplaySink sink({spec, false, true});
    sink.open(320, 240);
    EXPECT_EQ(sink.monitor().name, "DUMMY1") << spec;
    sink.present(frameOf(levels, 320, 240, 0));
    EXPECT_TRUE(showsExactly(server, 640, 0, 320, 240, levels)) << "spec '" << spec << "'";
    sink.close();
  }
  // The primary is refused, unless allowed; and a frame that is not the monitor's size is refused.
  {
    device::DisplaySink sink({"DUMMY0", false, true});
    EXPECT_THROW(sink.open(640, 480), Error);
  }
  {
    device::DisplaySink sink({"DUMMY1", false, true});
    try {
      sink.open(640, 480);
      ADD_FAILURE() << "a 640x480 frame on a 320x240 monitor was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::Usage);
      EXPECT_NE(std::string(e.what()).find("320x240"), std::string::npos) << e.what();
    }
  }
  {
    std::vector<uint8_t> big(640 * 480, 200);
    device::DisplaySink sink({"DUMMY0", true, true});
    sink.open(640, 480);
    EXPECT_EQ(sink.monitor().name, "DUMMY0");
    sink.present(frameOf(big, 640, 480, 0));
    EXPECT_TRUE(showsExactly(server, 0, 0, 640, 480, big));
    sink.close();
  }
}

struct StreamRun {
  int status = -1;
  std::string out;
};

// holocast stream on DUMMY1 for up to 10 minutes of scene time, in the background; `fault` runs
// once the window is up; the stream must end by itself within 60 s.
StreamRun streamUntilFault(const DummyXServer& server, const std::function<void()>& fault) {
  TempDir dir;
  const std::string log = dir.file("log.txt"), pidFile = dir.file("pid");
  const std::string pyramids = std::string(HOLOCAST_SOURCE_DIR) + "/samples/scenes/pyramids.gltf";
  const std::string cmd = std::string("'") + HOLOCAST_CLI + "' stream '" + pyramids +
                          "' --sink display:DUMMY1 --sink null --duration 600s --size 320x240 "
                          "--fit 20mm --theta-step 0.5deg --quality preview >'" + log +
                          "' 2>&1 & echo $! > '" + pidFile + "'; wait $!; echo \"exit $?\" >> '" + log + "'";
  std::thread runner([cmd] { std::system(cmd.c_str()); });
  // Wait for the window (its first frame on the screen: anything but black on DUMMY1).
  bool up = false;
  for (int k = 0; k < 400 && !up; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    for (uint8_t v : server.grab(640, 0, 320, 240))
      if (v != 0) {
        up = true;
        break;
      }
  }
  EXPECT_TRUE(up) << "the stream's window never showed a frame";
  if (up) fault();
  const auto start = std::chrono::steady_clock::now();
  StreamRun r;
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::ifstream in(log);
    r.out.assign(std::istreambuf_iterator<char>(in), {});
    const size_t at = r.out.rfind("exit ");
    if (at != std::string::npos) {
      r.status = std::atoi(r.out.c_str() + at + 5);
      break;
    }
    if (std::chrono::steady_clock::now() - start > std::chrono::seconds(60)) {
      std::ifstream p(pidFile);
      int pid = 0;
      p >> pid;
      if (pid > 0) kill(pid, SIGKILL);
      ADD_FAILURE() << "the stream did not stop within 60 s of the fault (a hang)";
    }
  }
  runner.join();
  return r;
}

// The faults of the display sink (ctest -L faults): the window or the monitor gone mid-stream.
TEST(FaultsDisplay, ClosingTheWindowEndsTheStreamWithASummary) {
  DummyXServer server(kTwoMonitors);
  REQUIRE_SERVER(server);
  const StreamRun r = streamUntilFault(server, [&] { EXPECT_GE(server.closeWindows("holocast"), 1); });
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("the window was closed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("frames in"), std::string::npos) << r.out;  // the summary
  EXPECT_EQ(r.out.find("Segmentation"), std::string::npos) << r.out;
}

TEST(FaultsDisplay, UnpluggingTheMonitorEndsTheStreamWithASummary) {
  DummyXServer server(kTwoMonitors);
  REQUIRE_SERVER(server);
  const StreamRun r = streamUntilFault(server, [&] { EXPECT_EQ(server.xrandr("--output DUMMY1 --off"), 0); });
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("disconnected"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("frames in"), std::string::npos) << r.out;
}

TEST(Display, NoDisplayIsAClearError) {
  unsetenv("DISPLAY");
  unsetenv("WAYLAND_DISPLAY");
  try {
    device::listMonitors();
    ADD_FAILURE() << "no error without a display";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no window system"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace holocast::test

// Faults that must end cleanly (spec §10): one line `holocast: error: ...`, the exit status of
// spec §10, nothing half-written and the last good state intact. The files sink's disk full
// (a real ENOSPC: a frame's temporary is a symlink to /dev/full), SIGINT and SIGTERM during a
// render and a stream, holograms and scenes too large for the memory or the device (a real
// limit: `ulimit -v` in the shell that becomes holocast), and the files sink's rotation.
// `ctest -L faults` runs these with the display's and the USB controller's (FaultsDisplay*,
// FaultsUsbMock*) and the importer's (FaultsGltf*).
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

// --- the files sink's disk full ----------------------------------------------------------------

TEST(FaultsDiskFull, AFrameThatCannotBeWrittenEndsTheStreamAndEveryFrameBeforeStaysListed) {
  TempDir dir;
  const fs::path frames = dir.path() / "frames";
  // Frame 3's temporary is /dev/full: its write fails with ENOSPC, as on a full disk.
  CliProcess p = startCli(dir, "stream '" + kPyramids + "' --sink 'files:" + frames.string() +
                                   "' --frames 8 " + kSmallStream,
                          "mkdir -p '" + frames.string() + "' && ln -s /dev/full '" + frames.string() +
                              "/frame-000003.png.tmp-'$$");
  const int status = p.wait();
  const std::string err = p.err(), out = p.out();
  EXPECT_EQ(status, 1) << err;
  EXPECT_EQ(err, "holocast: error: files sink: cannot write '" + (frames / "frame-000003.png").string() +
                     "': No space left on device\n");
  EXPECT_NE(out.find("frames in"), std::string::npos) << "no summary: " << out;
  // Frames 0, 1 and 2, whole and listed; no partial frame 3 (its temporary went too).
  EXPECT_EQ(checkManifest(frames), (std::vector<uint64_t>{0, 1, 2}));
  EXPECT_EQ(entries(frames), (std::set<std::string>{"frame-000000.png", "frame-000001.png",
                                                    "frame-000002.png", "manifest.json"}));
}

std::vector<uint8_t> grayFrame(int w, int h, int seed) {
  std::vector<uint8_t> levels(size_t(w) * size_t(h));
  for (size_t k = 0; k < levels.size(); ++k) levels[k] = uint8_t(k * 31 + size_t(seed) * 7);
  return levels;
}

TEST(FaultsDiskFull, AManifestThatCannotBeWrittenIsNotLeftHalfWrittenAndSaysWhy) {
  TempDir dir;
  const fs::path frames = dir.path() / "frames";
  fs::create_directories(frames);
  // An older manifest would describe frames this stream overwrites: open() removes it.
  std::ofstream(frames / "manifest.json") << "{\"frames\": []}\n";
  const std::string pid = std::to_string(::getpid());
  fs::create_symlink("/dev/full", frames / ("frame-000002.png.tmp-" + pid));
  fs::create_symlink("/dev/full", frames / ("manifest.json.tmp-" + pid));
  device::FilesSink sink(frames.string());
  sink.open(4, 3);
  EXPECT_FALSE(fs::exists(frames / "manifest.json"));
  const std::vector<uint8_t> levels = grayFrame(4, 3, 1);
  for (uint64_t f = 0; f < 2; ++f) sink.present({f, 0.0, 4, 3, 1, levels, 1, 0, 0});
  try {
    sink.present({2, 0.0, 4, 3, 1, levels, 1, 0, 0});
    ADD_FAILURE() << "no error from a frame on a full disk";
  } catch (const device::SinkGone& e) {
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
  }
  try {
    sink.close();
    ADD_FAILURE() << "no error from a manifest on a full disk";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    // Both failures in the one line: the manifest's, after the frame's.
    EXPECT_NE(what.find("manifest.json': No space left on device"), std::string::npos) << what;
    EXPECT_NE(what.find("frame-000002.png': No space left on device"), std::string::npos) << what;
  }
  EXPECT_EQ(entries(frames), (std::set<std::string>{"frame-000000.png", "frame-000001.png"}));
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

// --- too large for the memory or the device --------------------------------------------------

// holocast ARGS in a shell whose address space is limited to 1 GB (RLIMIT_AS, which the memory
// checks read): sizes that need more are refused however much memory the machine has.
CliRun underOneGigabyte(const TempDir& dir, const std::string& args) {
  CliProcess p = startCli(dir, args, "ulimit -v 1000000");
  const int status = p.wait();
  return {status, p.out(), p.err()};
}

void expectRefusedForMemory(const CliRun& r, int status, const std::vector<std::string>& mentions) {
  EXPECT_EQ(r.status, status) << r.err;
  EXPECT_EQ(r.err.rfind("holocast: error: ", 0), 0u) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  for (const std::string& m : mentions) EXPECT_NE(r.err.find(m), std::string::npos) << m << " in " << r.err;
}

TEST(FaultsMemory, ARenderLargerThanTheMemoryIsRefusedWithTheBytesNeededAndAvailable) {
  for (const char* backend : {"fast-cpu", "cpu", "vulkan"}) {
    SCOPED_TRACE(backend);
    TempDir dir;
    const CliRun r = underOneGigabyte(dir, "render '" + kPyramids + "' --size 8192x8192 --theta-step 2deg "
                                           "--fit 20mm --backend " + backend + " --out '" + dir.file("r") + "'");
    // 24 bytes a sample: 8192 x 8192 x 24.
    expectRefusedForMemory(r, 2, {"--size 8192x8192", std::string("the ") + backend + " render",
                                  "1610612736 bytes", "is available (RLIMIT_AS: "});
    for (const std::string& name : entries(dir.path())) EXPECT_NE(name.rfind("r.", 0), 0u) << name;
  }
}

TEST(FaultsMemory, AStreamLargerThanTheMemoryOrTheDeviceIsRefusedWithTheSizes) {
  TempDir dir;
  const CliRun cpu = underOneGigabyte(dir, "stream '" + kPyramids + "' --sink null --frames 2 --size 8192x8192 "
                                           "--theta-step 2deg --fit 20mm --backend fast-cpu");
  expectRefusedForMemory(cpu, 2, {"--size 8192x8192: the stream on the CPU fast path", "RLIMIT_AS"});
  // A Vulkan device: its field is two buffers of 16 and 8 bytes a sample, 4 GB and 2 GB here;
  // lavapipe allocates at most 2 GiB at once, a GPU has less memory than that or refuses too.
  const CliRun gpu = runCli(dir, "stream '" + kPyramids + "' --sink null --frames 2 --size 16384x16384 "
                                 "--theta-step 2deg --fit 20mm --backend vulkan");
  expectRefusedForMemory(gpu, 2, {"--size 16384x16384", "bytes"});
  EXPECT_TRUE(gpu.err.find("maxMemoryAllocationSize") != std::string::npos ||
              gpu.err.find("device-local heap") != std::string::npos ||
              gpu.err.find("is available") != std::string::npos)
      << gpu.err;
}

TEST(FaultsMemory, AnAbsurdSizeIsRefusedByTheSideLimitBeforeAnythingElse) {
  TempDir dir;
  const CliRun r = runCli(dir, "render '" + kPyramids + "' --size 200000x200000 --backend fast-cpu --out '" +
                                   dir.file("r") + "'");
  expectRefusedForMemory(r, 2, {"200000x200000", "1 to 65536 samples"});
}

TEST(FaultsMemory, AStorageBufferBeyondTheDevicesLimitsIsRefusedBeforeAllocating) {
  gpu::DeviceInfo device;
  device.name = "test device";
  device.maxStorageBufferRange = 128u << 20;
  device.maxMemoryAllocationSize = 1u << 30;
  EXPECT_NO_THROW(gpu::requireStorageBuffer(device, 128u << 20, "the scene's textures"));
  try {
    gpu::requireStorageBuffer(device, (128u << 20) + 4, "the scene's textures");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Device);
    EXPECT_EQ(std::string(e.what()),
              "the scene's textures need one storage buffer of 134217732 bytes; test device binds at most "
              "134217728 bytes (maxStorageBufferRange); the CPU fast path (--backend fast-cpu) has no such "
              "limit");
  }
  device.maxStorageBufferRange = uint64_t(4) << 30;
  try {
    gpu::requireStorageBuffer(device, uint64_t(2) << 30, "the scene's triangles");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("allocates at most 1073741824 bytes at once (maxMemoryAllocationSize)"),
              std::string::npos)
        << e.what();
  }
}

// A glTF of `nodes` instances of one mesh whose POSITION is an accessor of `vertices` zeros
// (no bufferView, spec §3.6.2.3): a few hundred bytes that flatten to vertices / 3 triangles an
// instance.
std::string instancedZeros(int primitives, uint64_t vertices, int nodes) {
  nlohmann::json doc = {{"asset", {{"version", "2.0"}}}};
  for (int k = 0; k < primitives; ++k) {
    doc["accessors"].push_back({{"componentType", 5126}, {"count", vertices}, {"type", "VEC3"},
                                {"min", {0, 0, 0}}, {"max", {0, 0, 0}}});
    doc["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", k}}}});
  }
  std::vector<int> roots;
  for (int n = 0; n < nodes; ++n) {
    doc["nodes"].push_back({{"mesh", 0}, {"translation", {0, 0, -0.1}}});
    roots.push_back(n);
  }
  doc["scenes"] = {{{"nodes", roots}}};
  doc["scene"] = 0;
  return doc.dump();
}

TEST(FaultsMemory, AGltfWhoseMeshesDecodeOrFlattenBeyondTheMemoryIsRefusedBeforeAllocating) {
  TempDir dir;
  const std::string args = " --size 8x8 --theta-step 0.5deg --backend fast-cpu --out '" + dir.file("r") + "'";
  // 24 primitives of 2^22 zero vertices each: 1.6 GB decoded (positions and their indices) from
  // a file of a few kilobytes.
  std::ofstream(dir.file("decode.gltf")) << instancedZeros(24, uint64_t(1) << 22, 1);
  const CliRun decode = underOneGigabyte(dir, "render '" + dir.file("decode.gltf") + "'" + args);
  expectRefusedForMemory(decode, 1, {"decode.gltf: ", "the meshes and textures decode to more than half the "
                                     "memory available", "RLIMIT_AS"});
  // One mesh of 2^22 zero vertices (1.4 million triangles) in four instances: 5.6 million
  // triangles, 1 GB flattened.
  std::ofstream(dir.file("instances.gltf")) << instancedZeros(1, uint64_t(1) << 22, 4);
  const CliRun flatten = underOneGigabyte(dir, "render '" + dir.file("instances.gltf") + "'" + args);
  expectRefusedForMemory(flatten, 1, {"instances.gltf: ", "the scene flattens to 5592404 triangles, which need",
                                      "180 a triangle", "RLIMIT_AS"});
  for (const std::string& name : entries(dir.path())) EXPECT_NE(name.rfind("r.", 0), 0u) << name;
}

// --- the files sink's rotation ------------------------------------------------------------------

TEST(FaultsRotation, AFilesSinkWithKeepHoldsTheLastFramesAndItsManifestListsExactlyThem) {
  TempDir dir;
  const fs::path frames = dir.path() / "frames";
  const CliRun r = runCli(dir, "stream '" + kPyramids + "' --sink 'files:" + frames.string() +
                                   ":keep=5' --frames 12 " + kSmallStream);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(checkManifest(frames), (std::vector<uint64_t>{7, 8, 9, 10, 11}));
  EXPECT_EQ(entries(frames).size(), 6u);
}

TEST(FaultsRotation, TheKeepOptionIsParsedAtTheEndOfTheSpecOnly) {
  auto keep = [](const std::string& spec) {
    auto sink = device::makeSink(spec);
    auto* files = dynamic_cast<device::FilesSink*>(sink.get());
    EXPECT_NE(files, nullptr) << spec;
    return std::make_pair(files ? files->describe() : "", files ? files->keep() : size_t(0));
  };
  EXPECT_EQ(keep("files:out:keep=3"), std::make_pair(std::string("files:out"), size_t(3)));
  EXPECT_EQ(keep("files:a:b"), std::make_pair(std::string("files:a:b"), size_t(0)));
  EXPECT_EQ(keep("files:/x/keep=2"), std::make_pair(std::string("files:/x/keep=2"), size_t(0)));
  for (const char* bad : {"files:out:keep=0", "files:out:keep=", "files:out:keep=-1", "files:out:keep=2x",
                          "files::keep=3", "files:out:keep=9999999999"}) {
    try {
      device::makeSink(bad);
      ADD_FAILURE() << bad << ": no error";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::Usage) << bad;
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << bad;
    }
  }
}

}  // namespace
}  // namespace holocast::test

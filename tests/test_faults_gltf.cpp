// glTF memory bombs (spec §10; the importer's limits are cgh/gltf_detail.h's): a file whose
// buffers or accessors claim gigabytes is refused before anything of that size is allocated,
// naming the limit; and a buffer's file, or a .glb, padded with gigabytes is read only as far as
// the glTF uses it. The padding is sparse (ftruncate): no disk is used. The memory a read costs
// is measured in a child process (its peak resident set). Part of `ctest -L faults`; the
// importer's other refusals are in test_gltf_import.cpp, the memory-bound ones that need a
// process limit in test_faults.cpp.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "holocast/cgh/error.h"
#include "holocast/cgh/gltf_import.h"
#include "tests/gltf_bytes.h"
#include "tests/test_support.h"

namespace holocast::test {
namespace {

using nlohmann::json;

constexpr uint64_t kPadding = uint64_t(1536) << 20;  // 1.5 GiB, sparse

// One triangle: positions (36 bytes) in buffer 0, which `buffer` describes.
json oneTriangle(const json& buffer) {
  return {{"asset", {{"version", "2.0"}}},
          {"buffers", {buffer}},
          {"bufferViews", {{{"buffer", 0}, {"byteLength", 36}}}},
          {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
                          {"min", {0, 0, -1}}, {"max", {1, 1, -1}}}}},
          {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}}}}}}},
          {"nodes", {{{"mesh", 0}}}},
          {"scenes", {{{"nodes", {0}}}}},
          {"scene", 0}};
}

std::vector<uint8_t> trianglePositions() {
  std::vector<uint8_t> bytes;
  for (float v : {0.f, 0.f, -1.f, 1.f, 0.f, -1.f, 0.f, 1.f, -1.f}) append(bytes, v);
  return bytes;
}

void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

void padSparse(const std::string& path, uint64_t size) {
  ASSERT_EQ(::truncate(path.c_str(), off_t(size)), 0) << path;
}

std::string importError(const std::string& path) {
  try {
    cgh::importGltf(path);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Input);
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    return e.what();
  }
  ADD_FAILURE() << path << ": imported";
  return {};
}

// How much the peak resident set of a child process grows while it runs `work` (bytes); -1 when
// the work threw or the child failed.
long long peakGrowth(const std::function<void()>& work) {
  int pipeFds[2];
  if (::pipe(pipeFds) != 0) return -1;
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(pipeFds[0]);
    rusage before{}, after{};
    getrusage(RUSAGE_SELF, &before);
    long long growth = -1;
    try {
      work();
      getrusage(RUSAGE_SELF, &after);
      growth = (after.ru_maxrss - before.ru_maxrss) * 1024LL;
    } catch (...) {
    }
    ssize_t ignored = ::write(pipeFds[1], &growth, sizeof growth);
    (void)ignored;
    ::_exit(0);
  }
  ::close(pipeFds[1]);
  long long growth = -1;
  if (::read(pipeFds[0], &growth, sizeof growth) != sizeof growth) growth = -1;
  ::close(pipeFds[0]);
  ::waitpid(child, nullptr, 0);
  return growth;
}

TEST(FaultsGltf, ABufferClaimingGigabytesIsRefusedBeforeItsDataIsRead) {
  TempDir dir;
  // 50 GB claimed, 36 bytes given.
  json doc = oneTriangle({{"byteLength", 50000000000LL},
                          {"uri", "data:application/octet-stream;base64," + base64(trianglePositions())}});
  writeBytes(dir.file("claims.gltf"), doc.dump());
  const std::string message = importError(dir.file("claims.gltf"));
  EXPECT_NE(message.find("buffers[0].byteLength: 50000000000 is not a byte count in [1, 2^31)"), std::string::npos)
      << message;
}

TEST(FaultsGltf, AnAccessorClaimingGigabytesIsRefusedAgainstItsBufferView) {
  TempDir dir;
  json doc = oneTriangle({{"byteLength", 36},
                          {"uri", "data:application/octet-stream;base64," + base64(trianglePositions())}});
  doc["accessors"][0]["count"] = uint64_t(1) << 32;  // 48 GiB of VEC3 floats in 36 bytes
  writeBytes(dir.file("count.gltf"), doc.dump());
  const std::string message = importError(dir.file("count.gltf"));
  EXPECT_NE(message.find("accessors[0]: elements exceed bufferViews[0] (needs 51539607552 bytes, has 36)"),
            std::string::npos)
      << message;
}

TEST(FaultsGltf, AGlbChunkThatClaimsMoreThanTheFileHoldsIsRefused) {
  TempDir dir;
  std::vector<uint8_t> glb;
  const std::string text = R"({"asset":{"version":"2.0"}})";
  append(glb, uint32_t(0x46546C67));  // "glTF"
  append(glb, uint32_t(2));
  append(glb, uint32_t(12 + 8 + text.size()));
  append(glb, uint32_t(0xF0000000));  // a JSON chunk of 4 GB, in a file of 47 bytes
  append(glb, uint32_t(0x4E4F534A));
  glb.insert(glb.end(), text.begin(), text.end());
  writeBytes(dir.file("lies.glb"), std::string(glb.begin(), glb.end()));
  const std::string message = importError(dir.file("lies.glb"));
  EXPECT_NE(message.find("chunk 0 at byte 12 claims 4026531840 bytes, only 27 remain"), std::string::npos)
      << message;
}

TEST(FaultsGltf, ABinFileOfGigabytesBehindASmallBufferIsReadOnlyAsFarAsTheBuffer) {
  TempDir dir;
  const std::vector<uint8_t> positions = trianglePositions();
  writeBytes(dir.file("big.bin"), std::string(positions.begin(), positions.end()));
  padSparse(dir.file("big.bin"), kPadding);
  writeBytes(dir.file("big.gltf"), oneTriangle({{"byteLength", 36}, {"uri", "big.bin"}}).dump());
  size_t triangles = 0;
  const long long growth = peakGrowth([&] {
    const cgh::Scene scene = cgh::importGltf(dir.file("big.gltf"));
    if (scene.meshes.size() != 1 || scene.meshes[0].primitives[0].indices.size() != 3) throw 0;
    triangles = 1;
  });
  (void)triangles;
  ASSERT_GE(growth, 0) << "the import failed";
  EXPECT_LT(growth, 64LL << 20) << "the import held " << growth << " bytes for a 36-byte buffer";
}

TEST(FaultsGltf, AGlbPaddedWithGigabytesIsReadOnlyAsFarAsItsHeaderSays) {
  TempDir dir;
  json doc = oneTriangle({{"byteLength", 36}});
  std::string text = doc.dump();
  while (text.size() % 4) text += ' ';
  const std::vector<uint8_t> positions = trianglePositions();
  std::vector<uint8_t> glb;
  append(glb, uint32_t(0x46546C67));
  append(glb, uint32_t(2));
  append(glb, uint32_t(12 + 8 + text.size() + 8 + positions.size()));
  append(glb, uint32_t(text.size()));
  append(glb, uint32_t(0x4E4F534A));
  glb.insert(glb.end(), text.begin(), text.end());
  append(glb, uint32_t(positions.size()));
  append(glb, uint32_t(0x004E4942));
  glb.insert(glb.end(), positions.begin(), positions.end());
  writeBytes(dir.file("padded.glb"), std::string(glb.begin(), glb.end()));
  padSparse(dir.file("padded.glb"), kPadding);  // past the glTF's length: not part of it
  const long long growth = peakGrowth([&] {
    const cgh::Scene scene = cgh::importGltf(dir.file("padded.glb"));
    if (scene.meshes.size() != 1) throw 0;
  });
  ASSERT_GE(growth, 0) << "the import failed";
  EXPECT_LT(growth, 64LL << 20) << "the import held " << growth << " bytes for a 180-byte .glb";
}

}  // namespace
}  // namespace holocast::test

// The command line as a user meets it (spec §8, §10): bad inputs give exit 2 (usage) or 1
// (anything else) with one `holocast: error:` line and leave no output files; a good render
// writes the three files of spec §8.
#include <sys/wait.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/gltf_bytes.h"
#include "tests/cli_support.h"

namespace holocast::test {
namespace {




// A one-triangle glTF whose buffer holds `positions` (floats) then `indices` (u16); the
// accessors claim `vertexCount` vertices and 3 indices.
std::string triangleGltf(const std::vector<float>& positions, const std::vector<uint16_t>& indices,
                         int vertexCount, const std::string& extra = "") {
  std::vector<uint8_t> bytes;
  for (float p : positions) append(bytes, p);
  size_t indexOffset = bytes.size();
  for (uint16_t i : indices) append(bytes, i);
  while (bytes.size() % 4) bytes.push_back(0);
  std::ostringstream j;
  j << R"({"asset":{"version":"2.0"},)" << extra
    << R"("scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0,"translation":[0,0,-0.1]}],)"
    << R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],)"
    << R"("buffers":[{"byteLength":)" << bytes.size()
    << R"(,"uri":"data:application/octet-stream;base64,)" << base64(bytes) << R"("}],)"
    << R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":)" << indexOffset
    << R"(},{"buffer":0,"byteOffset":)" << indexOffset << R"(,"byteLength":)" << indices.size() * 2
    << R"(}],"accessors":[{"bufferView":0,"componentType":5126,"count":)" << vertexCount
    << R"(,"type":"VEC3","min":[-1,-1,0],"max":[1,1,0]},)"
    << R"({"bufferView":1,"componentType":5123,"count":)" << indices.size()
    << R"(,"type":"SCALAR"}]})";
  return j.str();
}

const std::vector<float> kTriangle = {-0.001f, -0.001f, 0, 0.001f, -0.001f, 0, 0, 0.001f, 0};

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

// The render must fail with `status`, one error line, and no file under the output prefix.
void expectRefused(const TempDir& dir, const std::string& args, int status,
                   const std::string& mention) {
  CliRun r = runCli(dir, "render " + args + " --size 8x8 --theta-step 0.5deg --out '" +
                          dir.file("result") + "'");
  SCOPED_TRACE("holocast render " + args);
  EXPECT_EQ(r.status, status) << r.err;
  EXPECT_EQ(r.err.rfind("holocast: error: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(mention), std::string::npos) << "expected '" << mention << "' in: " << r.err;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(entry.path().filename().string().find("result"), std::string::npos)
        << "left behind: " << entry.path();
}

TEST(Cli, RefusesMissingFile) {
  TempDir dir;
  expectRefused(dir, "'" + dir.file("missing.gltf") + "'", 1, "missing.gltf");
}

TEST(Cli, RefusesFileThatIsNotJson) {
  TempDir dir;
  writeFile(dir.file("text.gltf"), "this is not json {");
  expectRefused(dir, "'" + dir.file("text.gltf") + "'", 1, "text.gltf");
}

TEST(Cli, RefusesTruncatedGlb) {
  TempDir dir;
  std::vector<uint8_t> glb;
  append(glb, uint32_t(0x46546C67));  // "glTF"
  append(glb, uint32_t(2));
  append(glb, uint32_t(1000));        // claims 1000 bytes
  append(glb, uint32_t(200));         // JSON chunk of 200 bytes...
  append(glb, uint32_t(0x4E4F534A));
  std::string text(glb.begin(), glb.end());
  text += R"({"asset":{"vers)";       // ...cut short
  writeFile(dir.file("cut.glb"), text);
  expectRefused(dir, "'" + dir.file("cut.glb") + "'", 1, "cut.glb");
}

TEST(Cli, RefusesAccessorOutOfRange) {
  TempDir dir;
  writeFile(dir.file("range.gltf"), triangleGltf(kTriangle, {0, 1, 2}, 30));
  expectRefused(dir, "'" + dir.file("range.gltf") + "'", 1, "accessor");
}

TEST(Cli, RefusesIndexOutOfRange) {
  TempDir dir;
  writeFile(dir.file("index.gltf"), triangleGltf(kTriangle, {0, 1, 7}, 3));
  expectRefused(dir, "'" + dir.file("index.gltf") + "'", 1, "index");
}

TEST(Cli, RefusesNanInPositions) {
  TempDir dir;
  std::vector<float> bad = kTriangle;
  bad[4] = std::nanf("");
  writeFile(dir.file("nan.gltf"), triangleGltf(bad, {0, 1, 2}, 3));
  expectRefused(dir, "'" + dir.file("nan.gltf") + "'", 1, "nan.gltf");
}

TEST(Cli, RefusesUnknownRequiredExtension) {
  TempDir dir;
  writeFile(dir.file("ext.gltf"),
            triangleGltf(kTriangle, {0, 1, 2}, 3,
                         R"("extensionsUsed":["EXT_holocast_unknown"],"extensionsRequired":["EXT_holocast_unknown"],)"));
  expectRefused(dir, "'" + dir.file("ext.gltf") + "'", 1, "EXT_holocast_unknown");
}

class CliOptions : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_ = dir_.file("ok.gltf");
    writeFile(scene_, triangleGltf(kTriangle, {0, 1, 2}, 3));
  }
  void refused(const std::string& options, const std::string& mention) {
    expectRefused(dir_, "'" + scene_ + "' " + options, 2, mention);
  }
  TempDir dir_;
  std::string scene_;
};

TEST_F(CliOptions, RefuseWavelengthWiderThanTwicePitch) {
  refused("--wavelength 635nm --pitch 300nm", "--wavelength");
}
TEST_F(CliOptions, RefuseZeroOrNegativeSize) {
  refused("--size 0x8", "--size");
  refused("--size=-4x8", "--size");
}
TEST_F(CliOptions, RefuseZeroOrNegativePitch) {
  refused("--pitch 0um", "--pitch");
  refused("--pitch=-8um", "--pitch");
}
TEST_F(CliOptions, RefuseZeroOrNegativeThetaStep) {
  refused("--theta-step 0deg", "--theta-step");
  refused("--theta-step=-0.1deg", "--theta-step");
}
TEST_F(CliOptions, RefuseThetaStepWiderThanTheFan) {
  refused("--theta-step 5deg", "--theta-step");  // 2·θmax = 4.55° for 635 nm over 8 µm
}
TEST_F(CliOptions, RefuseNonFiniteShadingConstants) {
  refused("--ka nan", "--ka");
  refused("--kd inf", "--kd");
}
TEST_F(CliOptions, RefuseNonFiniteLengths) {
  refused("--pitch nanum", "--pitch");
  refused("--wavelength infnm", "--wavelength");
}
TEST_F(CliOptions, RefuseUnknownCamera) { refused("--camera nowhere", "nowhere"); }
TEST_F(CliOptions, RefuseStrideZero) { refused("--stride 0", "--stride"); }
TEST_F(CliOptions, RefuseUnknownOption) { refused("--frobnicate 3", "frobnicate"); }
TEST_F(CliOptions, RefuseBareNumberWithoutUnit) { refused("--pitch 8", "--pitch"); }

TEST(Cli, RenderWritesTheThreeFilesOfSpec8) {
  TempDir dir;
  cgh::GltfBuilder b;
  cgh::NodeData quad{"quad", b.addMesh(cgh::makeQuad("quad", 0.01, 0.01))};
  quad.translation = {0, 0, -0.05};
  b.addNode(quad);
  b.write(dir.file("quad.gltf"));
  CliRun r = runCli(dir, "render '" + dir.file("quad.gltf") +
                          "' --size 12x8 --theta-step 0.2deg --quality balanced --out '" +
                          dir.file("holo") + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("device: "), std::string::npos) << "the chosen device is printed";
  auto meta = nlohmann::json::parse(slurp(dir.file("holo.json")));
  for (const char* key : {"wavelength_m", "pitch_m", "width", "height", "theta_step_rad", "fan_n",
                          "stride", "offset", "rays_cast", "rays_hit", "seconds", "device", "scene",
                          "time_s", "seed", "phase_field", "phase_cell_m", "field_hash"})
    EXPECT_TRUE(meta.contains(key)) << key;
  EXPECT_EQ(meta["width"], 12);
  EXPECT_EQ(meta["height"], 8);
  EXPECT_EQ(meta["stride"], 3);
  EXPECT_NEAR(meta["wavelength_m"].get<double>(), 635e-9, 1e-18);
  EXPECT_GT(meta["rays_hit"].get<uint64_t>(), 0u);
  std::string npy = slurp(dir.file("holo.npy"));
  ASSERT_GT(npy.size(), 12 * 8 * 8u);
  size_t header = npy.size() - 12 * 8 * 8;
  EXPECT_EQ(header % 64, 0u);
  EXPECT_NE(npy.find("'descr': '<c8'"), std::string::npos);
  EXPECT_NE(npy.find("(8, 12)"), std::string::npos);
  std::string png = slurp(dir.file("holo.png"));
  ASSERT_GT(png.size(), 24u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
}

TEST(Cli, HelpNamesEveryOptionWithItsUnit) {
  TempDir dir;
  CliRun r = runCli(dir, "render --help");
  EXPECT_EQ(r.status, 0);
  for (const char* option : {"--size", "--pitch", "--wavelength", "--theta-step", "--quality",
                             "--stride", "--offset", "--phase-field", "--phase-cell", "--seed",
                             "--camera", "--ka", "--kd", "--backend", "--device", "--fit", "--out"})
    EXPECT_NE(r.out.find(option), std::string::npos) << option;
  for (const char* unit : {"length", "angle", "8um", "635nm", "0.01deg"})
    EXPECT_NE(r.out.find(unit), std::string::npos) << unit;
}

}  // namespace
}  // namespace holocast::test

namespace holocast::test {
namespace {

TEST_F(CliOptions, RefuseWorkThatWouldTakeFarTooLongUnlessForced) {
  // 1e-4 deg over the HEO 1080P's fan: 45 000² rays per sample at 1920x1080.
  CliRun r = runCli(dir_, "render '" + scene_ + "' --theta-step 0.0001deg --stride 1 --out '" +
                              dir_.file("result") + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("would cast about"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir_.file("result.json")));
}

TEST(Cli, RefusesGeometryBeyondTheReachOfThePhasePrecision) {
  TempDir dir;
  cgh::GltfBuilder b;
  cgh::NodeData far{"far", b.addMesh(cgh::makeQuad("far", 10.0, 10.0))};
  far.translation = {0, 0, -2e5};  // 200 km
  b.addNode(far);
  b.write(dir.file("far.gltf"));
  expectRefused(dir, "'" + dir.file("far.gltf") + "'", 1, "100 km");
}

TEST(Cli, TrianglesBehindThePlaneAreRemovedAndCounted) {
  TempDir dir;
  cgh::GltfBuilder b;
  cgh::NodeData front{"front", b.addMesh(cgh::makeQuad("front", 0.01, 0.01))};
  front.translation = {0, 0, -0.05};
  cgh::NodeData behind{"behind", b.addMesh(cgh::makeQuad("behind", 0.01, 0.01))};
  behind.translation = {0, 0, 0.02};  // at z > 0: behind the hologram, never hit
  b.addNode(front);
  b.addNode(behind);
  b.write(dir.file("two.gltf"));
  CliRun r = runCli(dir, "render '" + dir.file("two.gltf") +
                             "' --size 6x4 --theta-step 0.5deg --out '" + dir.file("h") + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  auto meta = nlohmann::json::parse(slurp(dir.file("h.json")));
  EXPECT_EQ(meta["triangles_behind_plane"], 2);
  EXPECT_EQ(meta["triangles"], 2);
  EXPECT_GT(meta["rays_hit"].get<uint64_t>(), 0u);
}

}  // namespace
}  // namespace holocast::test

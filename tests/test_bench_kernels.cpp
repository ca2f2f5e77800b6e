// The plain seed-method kernel (gpu/plain_pass.h) against the CPU reference, and the benches
// that time the kernels side by side (holocast bench --kernels, --scaling).
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "holocast/gpu/plain_pass.h"
#include "holocast/cgh/bvh.h"
#include "holocast/cgh/hologram_cpu.h"
#include "tests/cli_support.h"
#include "tests/vulkan_support.h"

namespace holocast {
namespace {

using test::cli;
using test::CliRun;
using test::slurp;

cgh::HologramSettings smallSettings(double thetaStepDegrees) {
  cgh::HologramSettings s;
  s.width = 24;
  s.height = 16;
  s.thetaStep = thetaStepDegrees * 3.14159265358979323846 / 180.0;
  s.stride = 1;
  return s;
}

TEST(PlainKernel, FieldFollowsTheCpuReferenceWithinFloatError) {
  const cgh::SceneGeometry g = test::geometryOf(test::ballAndCardBuilder());
  const cgh::HologramSettings s = smallSettings(0.2);  // 22 x 22 rays
  const cgh::Fan fan = cgh::makeFan(s);
  const cgh::CpuHologram ref = cgh::computeHologramCpu(g, cgh::buildBvh(g.position), s, fan);
  auto ctx = test::makeValidatedContext();
  gpu::PlainPass pass(*ctx, g);
  const gpu::GpuHologram h = pass.compute(s, fan);
  // No culling on either path: the same rays are cast.
  EXPECT_EQ(h.raysCast, ref.raysCast);
  ASSERT_GT(ref.raysHit, 0u);
  // Float Möller–Trumbore decides a few rays near edges differently.
  EXPECT_NEAR(double(h.raysHit), double(ref.raysHit), 0.01 * double(ref.raysHit));
  // The baseline is not exact (float t and phase: a few hundredths of a cycle at 50 mm), but it
  // is the same hologram.
  const double err = test::relativeError(h.field, ref.field);
  std::printf("plain kernel vs CPU reference: |dH|/|H| = %.3g, rays hit %llu vs %llu\n", err,
              static_cast<unsigned long long>(h.raysHit), static_cast<unsigned long long>(ref.raysHit));
  EXPECT_LT(err, 0.2);  // measured 0.038 on lavapipe
  EXPECT_GT(err, 1e-6);  // and it is float: far from the exact kernels' 1e-7
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(PlainKernel, SplittingRaysAndTrianglesOverDispatchesChangesNothing) {
  const cgh::SceneGeometry g = test::geometryOf(test::ballAndCardBuilder());
  const cgh::HologramSettings s = smallSettings(0.5);  // 9 x 9 rays
  const cgh::Fan fan = cgh::makeFan(s);
  auto ctx = test::makeValidatedContext();
  gpu::PlainPass pass(*ctx, g);
  const gpu::GpuHologram whole = pass.compute(s, fan);
  // The dispatch count depends on the budget; the field must not.
  for (uint32_t budget : {200u, 20u}) {  // rays two at a time; triangles in chunks of 17
    pass.setLoopBudget(budget);
    const gpu::GpuHologram split = pass.compute(s, fan);
    EXPECT_GT(split.dispatches, whole.dispatches) << budget;
    EXPECT_EQ(split.raysHit, whole.raysHit) << budget;
    EXPECT_EQ(split.field, whole.field) << budget;
  }
  pass.setLoopBudget(0);
  // Part of the samples: the same values there, zeros beyond.
  const gpu::GpuHologram part = pass.compute(s, fan, {}, 100);
  EXPECT_EQ(part.raysCast, whole.raysCast / size_t(s.width * s.height) * 100);
  for (size_t k = 0; k < whole.field.size(); ++k)
    ASSERT_EQ(part.field[k], k < 100 ? whole.field[k] : std::complex<float>{}) << k;
  EXPECT_NO_VALIDATION(*ctx);
}



nlohmann::json jsonOf(const CliRun& r) { return nlohmann::json::parse(r.out.substr(r.out.find('{'))); }

const std::string kPyramids = std::string(HOLOCAST_SOURCE_DIR) + "/samples/scenes/pyramids.gltf";
const std::string kTiny = "--size 16x8 --theta-step 0.5deg --stride 1";

const char* const kKernelFields[] = {"name", "backend", "device", "exact", "skipped", "note",
                                     "samples", "samples_timed", "seconds", "seconds_all",
                                     "setup_seconds", "rays_cast", "rays_hit", "rays_per_second",
                                     "ratio_vs_plain", "ratio_vs_per_ray"};

TEST(BenchKernels, TimesEveryKernelOnTheSameSceneWithRatiosAndAccuracy) {
  test::TempDir dir;
  const CliRun r = cli(dir, "bench '" + kPyramids + "' " + kTiny + " --fit 20mm --repeat 3 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json j = jsonOf(r);
  // The single-kernel fields of the default bench stay, for the default kernel.
  for (const char* key : {"scene", "device", "backend", "width", "height", "stride", "fan_n", "quality",
                          "rays_cast", "rays_hit", "repeat", "seconds_median", "seconds_all",
                          "setup_seconds", "rays_per_second", "samples_per_second"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["kernel"], "per-ray");
  EXPECT_EQ(j["width"], 16);
  EXPECT_EQ(j["triangles"], 12);
  ASSERT_EQ(j["kernels"].size(), 4u);
  EXPECT_EQ(j["kernels"][0]["name"], "plain");
  EXPECT_EQ(j["kernels"][1]["name"], "per-ray");
  EXPECT_EQ(j["kernels"][2]["name"], "coherent");
  EXPECT_EQ(j["kernels"][3]["name"], "fast-cpu");
  for (const nlohmann::json& k : j["kernels"]) {
    for (const char* key : kKernelFields) EXPECT_TRUE(k.contains(key)) << k["name"] << " " << key;
    EXPECT_FALSE(k["skipped"].get<bool>());
    EXPECT_EQ(k["seconds_all"].size(), 3u);
    EXPECT_GT(k["seconds"].get<double>(), 0.0);
    EXPECT_GT(k["rays_hit"].get<uint64_t>(), 0u);
    EXPECT_GT(k["rays_per_second"].get<double>(), 0.0);
    EXPECT_FALSE(k["device"].get<std::string>().empty());
    ASSERT_TRUE(k["rel_error_vs_cpu"].is_number()) << k["name"];
  }
  const nlohmann::json& plain = j["kernels"][0];
  const nlohmann::json& perRay = j["kernels"][1];
  EXPECT_DOUBLE_EQ(plain["ratio_vs_plain"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(perRay["ratio_vs_per_ray"].get<double>(), 1.0);
  EXPECT_NEAR(plain["ratio_vs_per_ray"].get<double>() * perRay["ratio_vs_plain"].get<double>(), 1.0, 1e-9);
  // The plain kernel casts the whole fan; the per-ray kernel culls.
  EXPECT_EQ(plain["rays_cast"].get<uint64_t>(), 16u * 8u * j["rays_per_sample"].get<uint64_t>());
  EXPECT_LE(perRay["rays_cast"].get<uint64_t>(), plain["rays_cast"].get<uint64_t>());
  EXPECT_LT(perRay["rel_error_vs_cpu"].get<double>(), 1e-4);  // spec §9
  EXPECT_LT(plain["rel_error_vs_cpu"].get<double>(), 0.5);
  EXPECT_EQ(j["accuracy"]["width"], 16);

  // --kernels picks; an unknown name is a usage error; so is an unknown --kernel.
  CliRun one = cli(dir, "bench '" + kPyramids + "' " + kTiny + " --kernels per-ray --no-accuracy --json");
  ASSERT_EQ(one.status, 0) << one.out;
  EXPECT_EQ(jsonOf(one)["kernels"].size(), 1u);
  EXPECT_TRUE(jsonOf(one)["kernels"][0]["ratio_vs_plain"].is_null());
  EXPECT_EQ(cli(dir, "bench " + kTiny + " --kernels per-ray,warp").status, 2);
  EXPECT_EQ(cli(dir, "render '" + kPyramids + "' " + kTiny + " --kernel warp --out '" + dir.file("x") + "'").status, 2);
}

TEST(BenchKernels, RenderRunsThePlainKernelOnRequest) {
  test::TempDir dir;
  const CliRun r = cli(dir, "render '" + kPyramids + "' " + kTiny + " --fit 20mm --kernel plain --out '" +
                                dir.file("plain") + "'");
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream in(dir.file("plain.json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["kernel"], "plain");
  EXPECT_GT(j["rays_hit"].get<uint64_t>(), 0u);
}

TEST(BenchKernels, ScalingCoversFourScenesAndCapsThePlainKernel) {
  test::TempDir dir;
  const CliRun r = cli(dir, "bench --scaling " + kTiny + " --plain-cap 1e7 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json j = jsonOf(r);
  EXPECT_EQ(j["width"], 16);
  EXPECT_DOUBLE_EQ(j["fit_m"].get<double>(), 0.15);
  ASSERT_EQ(j["scenes"].size(), 4u);
  const char* names[] = {"pyramids", "fox", "cesium-man", "cesium-man-x22"};
  const size_t minTriangles[] = {12, 576, 4000, 100000};
  for (size_t n = 0; n < 4; ++n) {
    const nlohmann::json& sc = j["scenes"][n];
    EXPECT_EQ(sc["name"], names[n]);
    EXPECT_GE(sc["triangles"].get<size_t>(), minTriangles[n]) << names[n];
    ASSERT_EQ(sc["kernels"].size(), 4u);
    for (const nlohmann::json& k : sc["kernels"]) {
      for (const char* key : kKernelFields) EXPECT_TRUE(k.contains(key)) << names[n] << " " << key;
      EXPECT_TRUE(k.contains("ratio_vs_12_triangles"));
    }
    const nlohmann::json& perRay = sc["kernels"][1];
    EXPECT_EQ(perRay["name"], "per-ray");
    EXPECT_FALSE(perRay["skipped"].get<bool>()) << names[n];
    EXPECT_GT(perRay["rays_per_second"].get<double>(), 0.0) << names[n];
    EXPECT_TRUE(perRay["ratio_vs_12_triangles"].is_number()) << names[n];
  }
  EXPECT_DOUBLE_EQ(j["scenes"][0]["kernels"][1]["ratio_vs_12_triangles"].get<double>(), 1.0);
  // 128 samples x 81 rays: the plain kernel runs the small scenes whole, CesiumMan on part of
  // the samples, and skips 100k triangles (64 samples alone exceed 4x the cap).
  EXPECT_EQ(j["scenes"][0]["kernels"][0]["samples_timed"], 128);
  const nlohmann::json& cesium = j["scenes"][2]["kernels"][0];
  EXPECT_FALSE(cesium["skipped"].get<bool>());
  EXPECT_LT(cesium["samples_timed"].get<size_t>(), 128u);
  EXPECT_NE(cesium["note"].get<std::string>().find("timed on the first"), std::string::npos);
  const nlohmann::json& many = j["scenes"][3]["kernels"][0];
  EXPECT_TRUE(many["skipped"].get<bool>());
  EXPECT_NE(many["note"].get<std::string>().find("skipped"), std::string::npos);
  EXPECT_TRUE(many["seconds"].is_null());
}

// scripts/gpu-check --dry-run: on a machine with a GPU it names it; without one it refuses in
// one line (exit 1), before building or running anything.
TEST(GpuCheck, DryRunNamesTheGpuOrRefusesInOneLine) {
  test::TempDir dir;
  const std::string binary = HOLOCAST_CLI;
  const std::string buildDir = binary.substr(0, binary.rfind('/'));
  const std::string log = dir.file("gpu-check.txt");
  const int raw = std::system(("env -u HOLOCAST_DEVICE '" + std::string(HOLOCAST_SOURCE_DIR) +
                               "/scripts/gpu-check' --no-build --dry-run --build-dir '" + buildDir +
                               "' >'" + log + "' 2>&1").c_str());
  ASSERT_TRUE(WIFEXITED(raw));
  std::ifstream in(log);
  const std::string out((std::istreambuf_iterator<char>(in)), {});
  if (WEXITSTATUS(raw) == 0) {
    const nlohmann::json j = nlohmann::json::parse(out);
    EXPECT_NE(j["device"]["type"], "cpu");
    EXPECT_EQ(j["steps"].size(), 4u);
  } else {
    EXPECT_EQ(WEXITSTATUS(raw), 1) << out;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
    EXPECT_EQ(out.rfind("gpu-check: error: no non-CPU Vulkan device", 0), 0u) << out;
  }
}

}  // namespace
}  // namespace holocast

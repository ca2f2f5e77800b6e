// The stiffness suite (holocast check-numerics, spec §9) at its --quick sizes, with the
// validation layer on: on every case the Vulkan field stays within 1e-4 of the double
// reference, decides every traced ray as the reference does, and nothing is NaN/Inf; the naive
// float32 k·t kernel fails where its rounding scale says it must and holds where it says it
// can; and the suite's verdict does fail on a perturbed, NaN or empty field, so it cannot pass
// vacuously.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "holocast/runtime/cli/check_numerics.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/hologram_settings.h"
#include "tests/vulkan_support.h"

namespace holocast::test {
namespace {

using cli::NumericsCase;
using cli::NumericsFields;
using cli::NumericsResult;
using cli::NumericsSize;
constexpr double kPi = 3.14159265358979323846;

NumericsCase quickCase(const std::string& name) {
  for (auto& c : cli::numericsCases(NumericsSize::Quick))
    if (c.name == name) return c;
  ADD_FAILURE() << "no case " << name;
  return {};
}

std::string failuresOf(const NumericsResult& r) {
  std::string all;
  for (const auto& f : r.failures) all += f + "; ";
  return all;
}

template <class T>
bool allFinite(const std::vector<std::complex<T>>& field) {
  for (const auto& v : field)
    if (!std::isfinite(v.real()) || !std::isfinite(v.imag())) return false;
  return true;
}

// ---- Every case ----------------------------------------------------------------------------
class NumericsCaseTest : public ::testing::TestWithParam<std::string> {};

TEST_P(NumericsCaseTest, VulkanMatchesReferenceAndFloat32ShowsWhy) {
  const NumericsCase c = quickCase(GetParam());
  auto ctx = makeValidatedContext();
  const NumericsFields fields = cli::computeNumericsFields(*ctx, c);
  const NumericsResult r = cli::evaluateNumericsCase(c, fields);
  EXPECT_NO_VALIDATION(*ctx);

  // The case sees something, and nothing the engine outputs is NaN/Inf.
  EXPECT_GT(r.referenceNorm, 0.0);
  EXPECT_GT(r.referenceHit, 0u);
  EXPECT_TRUE(allFinite(fields.reference));
  EXPECT_TRUE(allFinite(fields.vulkan));
  EXPECT_TRUE(r.referenceFinite);
  EXPECT_TRUE(r.vulkan.finite);

  // spec §9, and the design's stronger claim (docs/precision.md): same decisions, same hits.
  EXPECT_LE(r.vulkan.fieldError, cli::kNumericsTolerance);
  EXPECT_TRUE(r.passed()) << failuresOf(r);
  EXPECT_GT(r.vulkan.tracedRays, 0u);
  EXPECT_EQ(r.vulkan.disagreeRays, 0u) << "of " << r.vulkan.tracedRays << " traced rays";
  EXPECT_EQ(r.vulkan.raysHit, r.referenceHit);
  EXPECT_EQ(r.vulkan.raysNear, r.referenceNear);
  // Double t and cycles on both paths: what is left is the records' own resolution
  // (1.5e-6 rad at 1 km, 635 nm, where t/λ = 1.6e9 cycles).
  EXPECT_LE(r.vulkan.worstPhase, 1e-5);

  // The contrast. q = k·t_max·2⁻²⁴ is float32's rounding scale of k·t at the farthest hit
  // (spec §9's "0.1 rad at 125 mm": q = 0.079 there). Measured on lavapipe (docs/numerics.md):
  // at q ≥ 0.025 (every case at 125 mm or more, and the band edge) the float32 kernel loses at
  // least 0.18 rad on some ray and 0.059 of the field; at q ≥ 0.5 (635 nm at 1 m and beyond) whole
  // radians and at least 0.9 of the field. The thresholds below leave a factor 2 or more.
  const double q = r.float32PhaseQuantum;
  SCOPED_TRACE("float32 rounding scale of k*t: " + std::to_string(q) + " rad");
  if (q >= 0.025) {
    EXPECT_GT(r.float32.worstPhase, 0.08);
    EXPECT_GT(r.float32.fieldError, 1e-2);
    EXPECT_GT(r.float32.fieldError, 100 * r.vulkan.fieldError);
  }
  if (q >= 0.5) {
    EXPECT_GT(r.float32.worstPhase, 1.0);
    EXPECT_GT(r.float32.fieldError, 0.4);
  }
  // Where k·t is small (objects within 0.2 mm), float32 is good enough, so the contrast is a
  // faithful float kernel and not merely a broken one (measured 6e-6 and 2e-5).
  if (q < 1e-4) {
    EXPECT_LT(r.float32.fieldError, 1e-3);
  }
}

INSTANTIATE_TEST_SUITE_P(Numerics, NumericsCaseTest, ::testing::ValuesIn(cli::numericsCaseNames()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = info.param;
                           for (char& ch : name)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return name;
                         });

// ---- The suite itself ----------------------------------------------------------------------
TEST(NumericsSuite, CaseNamesListTheCasesAndTheSettingsAreValid) {
  const auto cases = cli::numericsCases(NumericsSize::Quick);
  const auto names = cli::numericsCaseNames();
  ASSERT_EQ(cases.size(), names.size());
  std::set<std::string> unique;
  uint64_t fullFan = 0;
  for (size_t k = 0; k < cases.size(); ++k) {
    EXPECT_EQ(cases[k].name, names[k]);
    unique.insert(names[k]);
    EXPECT_NO_THROW(cgh::makeFan(cases[k].settings)) << names[k];
    EXPECT_GT(cases[k].geometry.triangleCount(), 0u) << names[k];
    EXPECT_FALSE(cases[k].traced.empty()) << names[k];
    const cgh::Fan fan = cgh::makeFan(cases[k].settings);
    fullFan = std::max(fullFan, uint64_t(fan.n) * uint64_t(fan.n));
  }
  EXPECT_EQ(unique.size(), names.size());
  EXPECT_EQ(fullFan, 206116u) << "the paper's full fan (0.01 deg, HEO 1080P) is one case";
  // The default sizes build the same cases.
  const auto larger = cli::numericsCases(NumericsSize::Default);
  ASSERT_EQ(larger.size(), names.size());
  for (size_t k = 0; k < larger.size(); ++k) EXPECT_EQ(larger[k].name, names[k]);
}

TEST(NumericsSuite, RayComparisonWrapsPhaseAndCountsDisagreements) {
  using cgh::RayRecord;
  const uint32_t miss = 0xFFFFFFFFu;
  std::vector<RayRecord> reference = {
      {3, 1, 0.1, 1000.0},   // hit
      {3, 1, 0.1, 2000.25},  // hit
      {miss, 1, 0.0, 0.0},   // miss
      {miss, 0, 0.0, 0.0},   // evanescent: not counted
      {5, 1, 0.2, 7.0},      // hit
  };
  std::vector<RayRecord> other = reference;
  other[0].cycles = 1001.0 + 1e-3;  // a whole cycle plus 1e-3: 2π·1e-3 rad
  other[1].cycles = 2000.75;        // half a cycle off: π
  cli::PathComparison same;
  cli::compareRays(reference, reference, same);
  EXPECT_EQ(same.tracedRays, 4u);
  EXPECT_EQ(same.disagreeRays, 0u);
  EXPECT_EQ(same.worstPhase, 0.0);

  cli::PathComparison shifted;
  other[1].cycles = 2000.25 + 0.4;
  cli::compareRays(reference, other, shifted);
  EXPECT_NEAR(shifted.worstPhase, 2 * kPi * 0.4, 1e-9);
  other[1].cycles = 2000.25 - 0.6;  // wraps to +0.4 cycles
  cli::PathComparison wrapped;
  cli::compareRays(reference, other, wrapped);
  EXPECT_NEAR(wrapped.worstPhase, 2 * kPi * 0.4, 1e-9);
  EXPECT_LE(wrapped.worstPhase, kPi);

  other = reference;
  other[2].triangle = 7;  // a hit where the reference missed
  other[4].triangle = 6;  // another triangle
  other[3].wasCast = 1;   // cast where the reference found the ray evanescent
  cli::PathComparison decided;
  cli::compareRays(reference, other, decided);
  EXPECT_EQ(decided.tracedRays, 5u);
  EXPECT_EQ(decided.disagreeRays, 3u);
  EXPECT_DOUBLE_EQ(decided.disagreeShare, 0.6);

  cli::PathComparison shorter;
  cli::compareRays(reference, {reference.begin(), reference.begin() + 2}, shorter);
  EXPECT_EQ(shorter.disagreeRays, 3u) << "missing records count as rays decided differently";
}

TEST(NumericsSuite, ReportsPerturbedNanAndEmptyFields) {
  const NumericsCase c = quickCase("distance-1mm");
  auto ctx = makeValidatedContext();
  const NumericsFields fields = cli::computeNumericsFields(*ctx, c);
  EXPECT_NO_VALIDATION(*ctx);
  ASSERT_TRUE(cli::evaluateNumericsCase(c, fields).passed());

  auto scaled = [&](double factor) {
    NumericsFields f = fields;
    for (auto& v : f.vulkan) v *= float(factor);
    return cli::evaluateNumericsCase(c, f);
  };
  // The tolerance is where spec §9 puts it: 3e-5 passes, 3e-4 fails.
  EXPECT_TRUE(scaled(1 + 3e-5).passed());
  const NumericsResult off = scaled(1 + 3e-4);
  EXPECT_FALSE(off.passed());
  EXPECT_NEAR(off.vulkan.fieldError, 3e-4, 1e-5);
  ASSERT_FALSE(off.failures.empty());
  EXPECT_NE(off.failures[0].find("exceeds"), std::string::npos) << off.failures[0];

  {
    NumericsFields f = fields;
    f.vulkan[f.vulkan.size() / 2] = {std::nanf(""), 0.0f};
    NumericsResult r = cli::evaluateNumericsCase(c, f);
    EXPECT_FALSE(r.passed());
    EXPECT_FALSE(r.vulkan.finite);
  }
  {
    NumericsFields f = fields;
    for (auto& ray : f.vulkanRays[0])
      if (ray.triangle != 0xFFFFFFFFu) {
        ray.cycles = INFINITY;
        break;
      }
    EXPECT_FALSE(cli::evaluateNumericsCase(c, f).passed()) << "an infinite phase on one ray";
  }
  {
    NumericsFields f = fields;
    f.reference[0] = {INFINITY, 0.0};
    EXPECT_FALSE(cli::evaluateNumericsCase(c, f).passed());
  }
  {
    NumericsFields f = fields;
    for (auto& v : f.reference) v = 0;
    for (auto& v : f.vulkan) v = 0;
    NumericsResult r = cli::evaluateNumericsCase(c, f);
    EXPECT_FALSE(r.passed()) << "a case that sees nothing tests nothing";
  }
  {
    NumericsFields f = fields;
    f.vulkan.pop_back();
    EXPECT_FALSE(cli::evaluateNumericsCase(c, f).passed()) << "a field of the wrong size";
  }
  {
    NumericsFields f = fields;
    f.validationMessages = {"VUID-something"};
    EXPECT_FALSE(cli::evaluateNumericsCase(c, f).passed());
  }
  {
    // A broken float32 contrast never fails the case: it is not the engine.
    NumericsFields f = fields;
    for (auto& v : f.float32) v = {std::nanf(""), 0.0f};
    EXPECT_TRUE(cli::evaluateNumericsCase(c, f).passed());
  }
}

TEST(NumericsSuite, RunsOneCaseByNameAndRefusesUnknownNames) {
  auto ctx = makeValidatedContext();
  auto results = cli::runNumericsSuite(*ctx, NumericsSize::Quick, gpu::HologramKernel::Coherent, "distance-1mm");
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].name, "distance-1mm");
  EXPECT_TRUE(results[0].passed()) << failuresOf(results[0]);
  try {
    cli::runNumericsSuite(*ctx, NumericsSize::Quick, gpu::HologramKernel::Coherent, "no-such-case");
    ADD_FAILURE() << "an unknown case must be refused";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Usage);
    EXPECT_NE(std::string(e.what()).find("distance-1mm"), std::string::npos) << e.what();
  }
  EXPECT_NO_VALIDATION(*ctx);
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(NumericsSuite, CommandLinePrintsJsonAndExitStatus) {
  TempDir dir;
  auto run = [&](const std::string& args, std::string& out, std::string& err) {
    const std::string o = dir.file("out.txt"), e = dir.file("err.txt");
    const std::string command = std::string("'") + HOLOCAST_CLI + "' check-numerics " + args +
                                " >'" + o + "' 2>'" + e + "'";
    const int raw = std::system(command.c_str());
    out = slurp(o);
    err = slurp(e);
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  };
  std::string out, err;
  ASSERT_EQ(run("--quick --case near-10um --json", out, err), 0) << err;
  nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_TRUE(j["passed"].get<bool>());
  ASSERT_EQ(j["cases"].size(), 1u);
  EXPECT_EQ(j["cases"][0]["name"], "near-10um");
  EXPECT_LE(j["cases"][0]["vulkan"]["field_error"].get<double>(), 1e-4);

  ASSERT_EQ(run("--quick --case near-10um", out, err), 0) << err;
  EXPECT_NE(out.find("vk dH/H"), std::string::npos) << out;
  EXPECT_NE(out.find("1 of 1 cases pass"), std::string::npos) << out;

  EXPECT_EQ(run("--quick --case no-such-case", out, err), 2);
  EXPECT_NE(err.find("holocast: error: --case"), std::string::npos) << err;
}

}  // namespace
}  // namespace holocast::test

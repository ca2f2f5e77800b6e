// `holocast report` end to end through the CLI binary (tiny sizes), and the plotting helper
// (cgh/plot.h) it draws its chart with.
#include <gtest/gtest.h>
#include <stb_image.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "holocast/cgh/error.h"
#include "holocast/cgh/plot.h"
#include "tests/test_support.h"

namespace holocast::test {
namespace {

struct ReportRun {
  int status = -1;
  std::string out, err;
};

std::string readAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

ReportRun runHolocast(const TempDir& dir, const std::string& args) {
  const std::string out = dir.file("stdout.txt"), err = dir.file("stderr.txt");
  const std::string command =
      std::string("'") + HOLOCAST_CLI + "' " + args + " >'" + out + "' 2>'" + err + "'";
  const int raw = std::system(command.c_str());
  ReportRun r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  r.out = readAll(out);
  r.err = readAll(err);
  return r;
}

const std::string kPyramids = std::string(HOLOCAST_SOURCE_DIR) + "/samples/scenes/pyramids.gltf";
// A few seconds on two cores under validation: 24x16 samples, a 22-ray fan per axis.
const std::string kTiny = "--fit 20mm --size 24x16 --theta-step 0.2deg --average 1";

size_t lineCount(const std::string& text) {
  return size_t(std::count(text.begin(), text.end(), '\n'));
}

void expectPng(const std::string& path, int width, int height) {
  int w = 0, h = 0, channels = 0;
  stbi_uc* pixels = stbi_load(path.c_str(), &w, &h, &channels, 0);
  ASSERT_NE(pixels, nullptr) << path << ": " << stbi_failure_reason();
  EXPECT_EQ(w, width);
  EXPECT_EQ(h, height);
  EXPECT_EQ(channels, 3);
  // Not blank: the chart has black axes and coloured curves on white.
  size_t dark = 0, coloured = 0;
  for (int k = 0; k < w * h; ++k) {
    const stbi_uc* p = pixels + 3 * k;
    if (p[0] < 60 && p[1] < 60 && p[2] < 60) ++dark;
    if (std::abs(int(p[0]) - int(p[1])) > 60 || std::abs(int(p[1]) - int(p[2])) > 60) ++coloured;
  }
  stbi_image_free(pixels);
  EXPECT_GT(dark, 1000u);
  EXPECT_GT(coloured, 50u);
}

// The default without a GPU: the sweep on the CPU fast path, its field checked against the
// double reference at every density (the fast path makes the reference's decisions).
TEST(Report, FastCpuSweepComparesWithTheReference) {
  TempDir dir;
  const std::string prefix = dir.file("fast");
  ReportRun r = runHolocast(dir, "report '" + kPyramids + "' " + kTiny +
                                     " --strides 3,1 --backend fast-cpu --progressive 0 --json --out '" +
                                     prefix + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(readAll(prefix + ".json"));
  EXPECT_EQ(j["backend"], "fast-cpu");
  EXPECT_EQ(j["rating_detail"]["mode"], "common") << "one detail for the whole sweep by default";
  ASSERT_EQ(j["densities"].size(), 4u);
  for (const auto& d : j["densities"]) {
    SCOPED_TRACE("stride " + std::to_string(d["stride"].get<int>()) + ", source " +
                 d["source"].get<std::string>());
    // The same decisions as the reference; the wave's arithmetic differs in the last bits and
    // both fields are compared as complex64 (the file's precision): far inside spec §9's 1e-4.
    ASSERT_TRUE(d["numerical_error"].is_number());
    EXPECT_LE(d["numerical_error"].get<double>(), 1e-7);
    EXPECT_GT(d["rays_cast"].get<uint64_t>(), 0u);
    ASSERT_TRUE(d["image_error"].is_number());
  }
}

TEST(Report, VulkanSweepMeasuresEveryDensityAndTheProgressiveCurve) {
  TempDir dir;
  const std::string prefix = dir.file("sweep");
  ReportRun r =
      runHolocast(dir, "report '" + kPyramids + "' " + kTiny +
                           " --strides 3,1 --backend vulkan --json --out '" + prefix + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(readAll(prefix + ".json"));
  EXPECT_EQ(nlohmann::json::parse(r.out), j) << "--json prints what PREFIX.json holds";
  EXPECT_EQ(j["backend"], "vulkan");
  EXPECT_EQ(j["width"], 24);
  EXPECT_EQ(j["height"], 16);
  EXPECT_TRUE(j["reduced"].get<bool>());
  ASSERT_EQ(j["objects"].size(), 2u) << "the two pyramids";
  for (const auto& ob : j["objects"]) EXPECT_GT(ob["depth_m"].get<double>(), 0.0);
  EXPECT_LT(j["objects"][0]["depth_m"].get<double>(), j["objects"][1]["depth_m"].get<double>())
      << "the front pyramid is nearer";

  ASSERT_EQ(j["densities"].size(), 4u) << "one entry per density and model: strides 3 and 1, hit and cell";
  int references = 0;
  for (const auto& d : j["densities"]) {
    SCOPED_TRACE("stride " + std::to_string(d["stride"].get<int>()) + ", source " +
                 d["source"].get<std::string>());
    // The main axis, image quality: a correlation (null where the true image has no contrast
    // in the objects' images, as a face filling this tiny window may) and an error.
    ASSERT_TRUE(d["image_correlation"].is_number() || d["image_correlation"].is_null());
    if (d["image_correlation"].is_number()) {
      EXPECT_LE(d["image_correlation"].get<double>(), 1.0);
    }
    ASSERT_TRUE(d["image_error"].is_number());
    EXPECT_GE(d["image_error"].get<double>(), 0.0);
    ASSERT_EQ(d["image_correlation_per_object"].size(), 2u);
    EXPECT_GT(d["phase_cell_m"].get<double>(), 0.0);
    EXPECT_GT(d["rays_cast"].get<uint64_t>(), 0u);
    EXPECT_GT(d["seconds_per_frame"].get<double>(), 0.0);
    ASSERT_TRUE(d["numerical_error"].is_number());
    EXPECT_LE(d["numerical_error"].get<double>(), 1e-4) << "spec §9";
    ASSERT_EQ(d["reconstruction_error_per_object"].size(), 2u);
    if (d["reference"].get<bool>()) {
      ++references;
      EXPECT_EQ(d["stride"], 1);
      EXPECT_EQ(d["field_error"].get<double>(), 0.0);
      EXPECT_EQ(d["reconstruction_error"].get<double>(), 0.0);
      EXPECT_EQ(d["reconstruction_shape_error"].get<double>(), 0.0);
    } else if (d["source"] == "hit") {
      EXPECT_EQ(d["stride"], 3);
      EXPECT_GT(d["field_error"].get<double>(), 1e-3)
          << "a third of the rays per axis is not full quality";
      EXPECT_GT(d["reconstruction_error"].get<double>(), 0.0);
    } else {
      EXPECT_EQ(d["source"], "cell");
      EXPECT_TRUE(d["field_error"].is_null()) << "a cell-model field is not the hit field";
      EXPECT_GT(d["reconstruction_error"].get<double>(), 0.0);
    }
  }
  EXPECT_EQ(references, 1);
  EXPECT_LT(j["densities"][0]["rays_cast"].get<uint64_t>(),
            j["densities"][2]["rays_cast"].get<uint64_t>())
      << "coarse to fine";
  EXPECT_EQ(j["densities"][0]["source"], "hit") << "each density: hit, then cell";
  EXPECT_EQ(j["densities"][1]["source"], "cell");

  const auto& p = j["progressive"];
  ASSERT_TRUE(p.is_object());
  EXPECT_EQ(p["stride"], 3) << "the coarsest stride <= 5 of the sweep";
  const auto& points = p["points"];
  ASSERT_EQ(points.size(), 9u) << "s^2 sub-frames";
  double elapsed = 0;
  for (size_t k = 0; k < points.size(); ++k) {
    EXPECT_EQ(points[k]["k"], int(k + 1));
    EXPECT_EQ(points[k]["offset"][0], int(k / 3)) << "row-major offsets";
    EXPECT_EQ(points[k]["offset"][1], int(k % 3));
    EXPECT_GT(points[k]["elapsed_s"].get<double>(), elapsed);
    elapsed = points[k]["elapsed_s"].get<double>();
  }
  EXPECT_GT(points[0]["field_error"].get<double>(), 1e-3);
  EXPECT_LE(points.back()["field_error"].get<double>(), 1e-5)
      << "spec §6: the mean of s^2 sub-frames is the full field";
  EXPECT_TRUE(points[0]["reconstruction_error"].is_number());
  EXPECT_TRUE(points.back()["reconstruction_error"].is_number());
  EXPECT_LT(points.back()["reconstruction_error"].get<double>(), 1e-4);
  EXPECT_TRUE(points[2]["reconstruction_error"].is_null())
      << "reconstructed at k = 1, 2, 4, 8, 9 only";

  const std::string csv = readAll(prefix + ".csv");
  EXPECT_EQ(lineCount(csv), 1u + 4u + 9u) << csv;
  EXPECT_EQ(csv.rfind("kind,stride,theta_step_rad,", 0), 0u);
  expectPng(prefix + ".png", 1000, 720);
}

TEST(Report, CpuTableWithAFinerThetaStepAsReference) {
  TempDir dir;
  const std::string prefix = dir.file("out/cpu");  // the folder is created
  ReportRun r = runHolocast(dir, "report '" + kPyramids + "' " + kTiny +
                                     " --strides 2 --theta-steps 0.15deg --sources hit --backend cpu --out '" +
                                     prefix + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("(reference)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("reduced"), std::string::npos) << "says the size is reduced: " << r.out;
  EXPECT_NE(r.out.find("progressive accumulation at stride 2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pick"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(readAll(prefix + ".json"));
  // stride 2 and stride 1 at 0.2deg, stride 1 at 0.15deg (the reference, the finest step).
  ASSERT_EQ(j["densities"].size(), 3u);
  for (const auto& d : j["densities"]) {
    EXPECT_TRUE(d["numerical_error"].is_null()) << "no Vulkan result to compare with";
    const bool finest =
        std::fabs(d["theta_step_rad"].get<double>() - 0.15 * std::numbers::pi / 180) < 1e-12;
    EXPECT_EQ(d["reference"].get<bool>(), finest);
    if (!finest) {
      EXPECT_GT(d["field_error"].get<double>(), 0.0);
    }
  }
  EXPECT_NEAR(j["reference"]["theta_step_rad"].get<double>(), 0.15 * std::numbers::pi / 180, 1e-15);
  const auto& points = j["progressive"]["points"];
  ASSERT_EQ(points.size(), 4u);
  EXPECT_LE(points.back()["field_error"].get<double>(), 1e-5)
      << "against stride 1 at the same step, not the finer reference";
  expectPng(prefix + ".png", 1000, 720);
  EXPECT_TRUE(std::filesystem::exists(prefix + ".csv"));
}

TEST(Report, SkipsTheNumericalErrorAndTheProgressiveCurveOnRequest) {
  TempDir dir;
  const std::string prefix = dir.file("lean");
  ReportRun r = runHolocast(
      dir, "report '" + kPyramids + "' " + kTiny +
               " --strides 2 --repeat 2 --no-numerical --progressive 0 --sources cell --out '" +
               prefix + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(readAll(prefix + ".json"));
  // Stride 2 with the cell model; stride 1, always measured, with both (the reference is hit's).
  ASSERT_EQ(j["densities"].size(), 3u) << "stride 1 is always measured";
  for (const auto& d : j["densities"]) {
    EXPECT_TRUE(d["numerical_error"].is_null());
    EXPECT_EQ(d["seconds_all"].size(), 2u) << "K = 1 seed x R = 2 repeats";
  }
  EXPECT_TRUE(j["progressive"].is_null());
  EXPECT_EQ(lineCount(readAll(prefix + ".csv")), 4u);
  expectPng(prefix + ".png", 1000, 720);
}

TEST(Report, RefusesWhatItCannotSweep) {
  TempDir dir;
  struct Case {
    std::string args, mention;
  };
  const Case cases[] = {{"--stride 3", "--strides"},
                        {"--quality full", "--strides"},
                        {"--strides 0", "--strides"},
                        {"--theta-steps 0.1", "--theta-steps"},
                        {"--theta-steps=-0.1deg", "--theta-steps"},
                        {"--offset 1,0", "--offset"},
                        {"--average 0", "--average"},
                        {"--source cell", "--sources"},
                        {"--sources pixel", "--sources"}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    ReportRun r = runHolocast(
        dir, "report '" + kPyramids + "' " + c.args + " --out '" + dir.file("refused") + "'");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(r.err.rfind("holocast: error: ", 0), 0u) << r.err;
    EXPECT_EQ(lineCount(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find(c.mention), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("refused.json")));
  }
}

TEST(ReportPlot, DecadeLabels) {
  EXPECT_EQ(cgh::decadeLabel(-5), "1e-5");
  EXPECT_EQ(cgh::decadeLabel(-2), "0.01");
  EXPECT_EQ(cgh::decadeLabel(0), "1");
  EXPECT_EQ(cgh::decadeLabel(2), "100");
  EXPECT_EQ(cgh::decadeLabel(3), "1e3");
}

TEST(ReportPlot, CanvasDrawsClippedLinesMarkersAndText) {
  cgh::Canvas c(40, 30);
  const cgh::Rgb red{255, 0, 0}, white{255, 255, 255};
  c.line(0, 5, 39, 5, red);
  for (int x = 0; x < 40; ++x) EXPECT_EQ(c.at(x, 5), red) << x;
  EXPECT_EQ(c.at(0, 6), white);
  c.line(-1000, -1000, 1000, 1000, red, 3);  // far outside: clipped, no crash
  EXPECT_EQ(c.at(20, 20), red);
  c.marker(30, 20, cgh::Marker::Square, {0, 0, 255}, 5);
  EXPECT_EQ(c.at(30, 20), (cgh::Rgb{0, 0, 255}));
  c.clip(0, 0, 9, 9);
  c.fillRect(0, 0, 39, 29, {1, 2, 3});
  EXPECT_EQ(c.at(9, 9), (cgh::Rgb{1, 2, 3}));
  EXPECT_EQ(c.at(10, 10), red) << "outside the clip rectangle";
  c.resetClip();
  cgh::Canvas t(60, 12);
  t.text(1, 1, "1e-3 µ", {0, 0, 0});
  int ink = 0;
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 60; ++x) ink += t.at(x, y) == cgh::Rgb{0, 0, 0};
  EXPECT_GT(ink, 10);
  EXPECT_GT(cgh::Canvas::textWidth("1e-3"), 10);
  EXPECT_THROW(cgh::Canvas(0, 10), Error);
}

TEST(ReportPlot, LogLogChartPutsPointsOnTheirDecades) {
  cgh::LogLogChart chart;
  chart.title = "t";
  chart.xLabel = "x (s)";
  chart.yLabel = "error";
  cgh::PlotSeries s{
      "a", {0.01, 0.1, 1}, {1e-1, 1e-2, 0.0}, {200, 0, 0}, cgh::Marker::Circle};
  chart.series.push_back(s);  // the 0 is left out (log axis)
  chart.width = 400;
  chart.height = 300;
  const cgh::Canvas c = cgh::renderLogLogChart(chart);
  EXPECT_EQ(c.width(), 400);
  EXPECT_EQ(c.height(), 300);
  int red = 0;
  for (int y = 0; y < c.height(); ++y)
    for (int x = 0; x < c.width(); ++x) red += c.at(x, y) == cgh::Rgb{200, 0, 0};
  EXPECT_GT(red, 50);
  const std::vector<uint8_t> png = cgh::rgbPng(c);
  int w = 0, h = 0, n = 0;
  stbi_uc* back = stbi_load_from_memory(png.data(), int(png.size()), &w, &h, &n, 3);
  ASSERT_NE(back, nullptr);
  EXPECT_EQ(w, 400);
  EXPECT_EQ(h, 300);
  EXPECT_EQ(std::memcmp(back, c.pixels().data(), c.pixels().size()), 0);
  stbi_image_free(back);
}

}  // namespace
}  // namespace holocast::test

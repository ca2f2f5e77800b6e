// The two depth cues the paper claims, shown on numerical reconstructions of holograms
// rendered by the engine (the CPU reference; the Vulkan pass equals it to spec §9 elsewhere).
//   - Accommodation: each of two textured patches at two depths is sharpest when the camera
//     focuses at that patch's depth.
//   - Occlusion with motion parallax: a black strip in front of a diffuse patch hides a band of
//     it that moves, as the camera's pupil moves, by what the geometry predicts; with occlusion
//     switched off (every surface's hologram summed) there is no such band, and the check fails.
// Sizes: 4 µm pitch (θmax = 4.55° at 635 nm, so a small hologram sees a wide field), 256 × 128
// samples, a coarse fan; each render is a few seconds on 2 cores.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "holocast/gpu/hologram_pass.h"
#include "holocast/cgh/bvh.h"
#include "holocast/cgh/hologram_cpu.h"
#include "holocast/cgh/hologram_output.h"
#include "holocast/cgh/propagation.h"
#include "holocast/cgh/reconstruction.h"
#include "holocast/cgh/scene_builder.h"
#include "tests/vulkan_support.h"

namespace holocast {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

cgh::HologramSettings settings(uint32_t seed, int height = 64, double thetaStepDeg = 0.08) {
  cgh::HologramSettings s;
  s.width = 256;
  s.height = height;
  s.pitch = 8e-6;
  s.wavelength = 635e-9;
  s.thetaStep = thetaStepDeg * kDeg;
  s.stride = 1;
  s.seed = seed;
  return s;
}

cgh::ComplexField render(const cgh::GltfBuilder& builder, const cgh::HologramSettings& s) {
  const cgh::SceneGeometry g = test::geometryOf(builder);
  const cgh::Fan fan = cgh::makeFan(s);
  const cgh::CpuHologram h = cgh::computeHologramCpu(g, cgh::buildBvh(g.position), s, fan);
  cgh::ComplexField field;
  field.width = s.width;
  field.height = s.height;
  field.pitch = s.pitch;
  field.wavelength = s.wavelength;
  field.values.assign(h.field.begin(), h.field.end());
  return field;
}

const cgh::Propagator kCpu = [](const cgh::ComplexField& f, double z) {
  return cgh::propagate(f, z);
};

// A quad facing the hologram, centred at (x, y, -depth).
void addQuad(cgh::GltfBuilder& builder, const std::string& name, double x, double y,
             double depth, double width, double height, int material) {
  cgh::MeshData quad = cgh::makeQuad(name, width, height);
  quad.material = material;
  cgh::NodeData node;
  node.name = name;
  node.mesh = builder.addMesh(quad);
  node.translation = {x, y, -depth};
  builder.addNode(node);
}

// --- accommodation -----------------------------------------------------------------------------

// The focus measure of a 2 x 2 checkered patch of side L centred at (cx, cy): the contrast
// (B - D) / (B + D) of the mean intensities of its bright and dark quadrants (the inner 60% of
// each, away from the edges), which the defocus blur mixes. Quadrants as the texture lies on
// makeQuad: texel (0, 0), dark, at the top left; (1, 0) bright at the top right.
double checkerContrast(const std::vector<double>& image, const cgh::HologramSettings& s,
                       double cx, double cy, double side) {
  double bright = 0, dark = 0;
  int nb = 0, nd = 0;
  for (int j = 0; j < s.height; ++j)
    for (int i = 0; i < s.width; ++i) {
      const double x = (i - 0.5 * (s.width - 1)) * s.pitch - cx;
      const double y = (0.5 * (s.height - 1) - j) * s.pitch - cy;
      const double q = side / 2;
      const double ux = std::abs(x) / q, uy = std::abs(y) / q;  // 0 .. 1 across a quadrant
      if (ux < 0.2 || ux > 0.8 || uy < 0.2 || uy > 0.8) continue;
      const bool isBright = (x > 0) == (y > 0);  // top right or bottom left
      (isBright ? bright : dark) += image[size_t(j) * size_t(s.width) + size_t(i)];
      ++(isBright ? nb : nd);
    }
  bright /= std::max(nb, 1);
  dark /= std::max(nd, 1);
  return bright + dark > 0 ? (bright - dark) / (bright + dark) : 0.0;
}

TEST(Reconstruction, EachPatchIsSharpestAtItsOwnDepth) {
  constexpr double kNear = 10e-3, kFar = 15e-3;
  cgh::GltfBuilder builder;
  cgh::TextureData stripes;
  stripes.name = "stripes";
  stripes.width = stripes.height = 2;
  // A 2 x 2 checkerboard, RGBA: dark (30) at the top left and bottom right.
  stripes.rgba = {30, 30, 30, 255, 255, 255, 255, 255, 255, 255, 255, 255, 30, 30, 30, 255};
  stripes.nearest = true;
  const int texture = builder.addTexture(stripes);
  const int material = builder.addMaterial({"checker", glm::dvec4(1.0), texture});
  // The fan's step makes ghost copies of each patch λ/Δθ = 0.52 mm away (the ray-sampling
  // replicas, docs/reconstruction.md): the patches sit under half that apart, so that neither
  // one's ghosts land on the other.
  addQuad(builder, "near", -0.1125e-3, 0, kNear, 0.15e-3, 0.15e-3, material);
  addQuad(builder, "far", 0.1125e-3, 0, kFar, 0.15e-3, 0.15e-3, material);

  const int rows = 64;
  const double step = 0.07;  // degrees: ghosts λ/Δθ = 0.52 mm away
  const cgh::HologramSettings s0 = settings(1, rows, step);
  std::vector<cgh::ComplexField> holograms;
  for (uint32_t seed : {1u, 2u, 3u, 4u}) holograms.push_back(render(builder, settings(seed, rows, step)));
  std::vector<double> depths, nearCurve, farCurve;
  for (double depth = 8e-3; depth <= 17.01e-3; depth += 0.25e-3) {
    std::vector<double> mean(size_t(s0.width) * size_t(s0.height), 0.0);
    for (const cgh::ComplexField& h : holograms) {
      const std::vector<double> image = cgh::reconstructIntensity(h, depth, {}, kCpu);
      for (size_t k = 0; k < mean.size(); ++k) mean[k] += image[k];
    }
    const double near = checkerContrast(mean, s0, -0.1125e-3, 0, 0.15e-3);
    const double far = checkerContrast(mean, s0, 0.1125e-3, 0, 0.15e-3);
    depths.push_back(depth);
    nearCurve.push_back(near);
    farCurve.push_back(far);
  }
  // The peak of each curve after a 3-point running mean (the speckle left after averaging
  // makes single points noisy).
  auto peak = [&](const std::vector<double>& curve) {
    size_t best = 1;
    double bestValue = -1e300;
    for (size_t k = 1; k + 1 < curve.size(); ++k) {
      const double v = (curve[k - 1] + curve[k] + curve[k + 1]) / 3;
      if (v > bestValue) bestValue = v, best = k;
    }
    return depths[best];
  };
  const double nearAt = peak(nearCurve), farAt = peak(farCurve);
  std::printf("[ focus    ] near patch at %.2f mm sharpest at %.2f mm; far patch at %.2f mm at %.2f mm\n",
              kNear * 1e3, nearAt * 1e3, kFar * 1e3, farAt * 1e3);
  EXPECT_NEAR(nearAt, kNear, 0.05 * kNear);
  EXPECT_NEAR(farAt, kFar, 0.05 * kFar);
}

// --- occlusion with motion parallax -----------------------------------------------------------
//
// 4 µm pitch: θmax = 4.55°, so a pupil sees the back plane 1.2 mm either side; the fan's step
// 0.03° puts the ray-sampling ghosts λ/Δθ = 1.2 mm away, beyond the back patch's width. The
// patches are thin in y, so the Vulkan pass's culling casts only the rays toward them.

constexpr double kStripDepth = 10e-3, kBackDepth = 15e-3;
constexpr double kStripHalfWidth = 0.15e-3, kBackHalfWidth = 0.55e-3;
constexpr double kPupilX = 0.25e-3, kPupilRadius = 0.2e-3;

cgh::HologramSettings parallaxSettings(uint32_t seed) {
  cgh::HologramSettings s;
  s.width = 384;
  s.height = 16;
  s.pitch = 4e-6;
  s.wavelength = 635e-9;
  s.thetaStep = 0.03 * kDeg;
  s.stride = 1;
  s.seed = seed;
  return s;
}

cgh::ComplexField renderVulkan(gpu::VulkanContext& ctx, const cgh::GltfBuilder& builder,
                                   const cgh::HologramSettings& s) {
  const cgh::SceneGeometry g = test::geometryOf(builder);
  const cgh::Fan fan = cgh::makeFan(s);
  const cgh::Bvh bvh = cgh::buildBvh(g.position);
  gpu::HologramPass pass(ctx, g, bvh);
  const gpu::GpuHologram h = pass.compute(s, fan);
  cgh::ComplexField field;
  field.width = s.width;
  field.height = s.height;
  field.pitch = s.pitch;
  field.wavelength = s.wavelength;
  field.values.assign(h.field.begin(), h.field.end());
  return field;
}

struct Band {
  bool found = false;
  double centre = 0;    // metres on the back plane
  double darkness = 1;  // mean level of the band's middle half over the visible level
};

// The hidden band in the column profile (mean over rows) of an intensity image: the run of
// columns around `expected` whose smoothed level stays under half the visible level (the median
// of the profile over the rest of the back patch).
Band findBand(const std::vector<double>& image, const cgh::HologramSettings& s, double expected,
              double expectedHalfWidth) {
  const int w = s.width, h = s.height;
  std::vector<double> profile(size_t(w), 0.0);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) profile[size_t(i)] += image[size_t(j) * size_t(w) + size_t(i)] / h;
  std::vector<double> smooth(size_t(w), 0.0);
  for (int i = 0; i < w; ++i) {
    double sum = 0;
    int n = 0;
    for (int k = std::max(0, i - 5); k <= std::min(w - 1, i + 5); ++k) sum += profile[size_t(k)], ++n;
    smooth[size_t(i)] = sum / n;
  }
  auto x = [&](int i) { return (i - 0.5 * (w - 1)) * s.pitch; };
  std::vector<double> visible;
  for (int i = 0; i < w; ++i)
    if (std::abs(x(i)) < kBackHalfWidth - 0.03e-3 && std::abs(x(i) - expected) > expectedHalfWidth + 0.02e-3)
      visible.push_back(smooth[size_t(i)]);
  Band band;
  if (visible.empty()) return band;
  std::nth_element(visible.begin(), visible.begin() + std::ptrdiff_t(visible.size() / 2), visible.end());
  const double level = visible[visible.size() / 2];
  // The darkest column near the expectation, and the run under half the visible level around it.
  const int centre = std::clamp(int(std::lround(expected / s.pitch + 0.5 * (w - 1))), 0, w - 1);
  const int reach = int(expectedHalfWidth / s.pitch);
  int darkest = centre;
  for (int i = std::max(0, centre - reach); i <= std::min(w - 1, centre + reach); ++i)
    if (smooth[size_t(i)] < smooth[size_t(darkest)]) darkest = i;
  if (!(smooth[size_t(darkest)] < 0.5 * level)) return band;
  int left = darkest, right = darkest;
  while (left > 0 && smooth[size_t(left - 1)] < 0.5 * level) --left;
  while (right < w - 1 && smooth[size_t(right + 1)] < 0.5 * level) ++right;
  // A band is dark between visible parts of the patch on both sides.
  if (x(left) < -kBackHalfWidth || x(right) > kBackHalfWidth) return band;
  band.found = true;
  // The centre: the darkness-weighted centroid (level − profile, clipped at 0) over the run and
  // its penumbra, steadier under speckle than the two threshold crossings.
  double weight = 0, moment = 0;
  for (int i = 0; i < w; ++i) {
    if (std::abs(x(i)) > kBackHalfWidth || std::abs(x(i) - 0.5 * (x(left) + x(right))) > expectedHalfWidth)
      continue;
    const double d = std::max(0.0, level - smooth[size_t(i)]);
    weight += d;
    moment += d * x(i);
  }
  band.centre = moment / weight;
  double sum = 0;
  int n = 0;
  for (int i = left + (right - left) / 4; i <= right - (right - left) / 4; ++i) sum += profile[size_t(i)], ++n;
  band.darkness = sum / n / level;
  return band;
}

// The parallax check: through pupils at ±kPupilX, focused on the back patch, the hidden band is
// found, dark, and moves between them by what the geometry predicts.
// quantum: the grid that positions snap to (spec §5b's cell with --source cell, else 0): each
// band edge may move by up to one cell, so the shift of the band between two pupils by two.
bool parallaxHolds(const std::vector<cgh::ComplexField>& holograms, const char* what,
                   double quantum = 0) {
  const cgh::HologramSettings s = parallaxSettings(1);
  // A back-plane point x_b is hidden from the pupil centre X when the line to it crosses the
  // strip: x_b = X + (x_s − X)·d2/d1 for x_s in the strip, so the band is centred at X·(1 − d2/d1)
  // and 2·w·d2/d1 wide, widened by the pupil's own size: ±R·(d2/d1 − 1).
  const double ratio = kBackDepth / kStripDepth;
  const double halfWidth = kStripHalfWidth * ratio + kPupilRadius * (ratio - 1);
  std::vector<Band> bands;
  for (double X : {-kPupilX, kPupilX}) {
    std::vector<double> mean(size_t(s.width) * size_t(s.height), 0.0);
    for (const cgh::ComplexField& h : holograms) {
      const std::vector<double> image =
          cgh::reconstructIntensity(h, kBackDepth, {X, 0, kPupilRadius, ""}, kCpu);
      for (size_t k = 0; k < mean.size(); ++k) mean[k] += image[k];
    }
    bands.push_back(findBand(mean, s, X * (1 - ratio), halfWidth));
  }
  const double predicted = 2 * kPupilX * (1 - ratio);
  if (!bands[0].found || !bands[1].found) {
    std::printf("[ parallax ] %s: no hidden band found\n", what);
    return false;
  }
  const double shift = bands[1].centre - bands[0].centre;
  std::printf("[ parallax ] %s: band moves %.1f um for a pupil move of %.0f um (predicted %.1f um); "
              "hidden part at %.0f%% and %.0f%% of the visible level\n",
              what, shift * 1e6, 2 * kPupilX * 1e6, predicted * 1e6, 100 * bands[0].darkness,
              100 * bands[1].darkness);
  return std::abs(shift - predicted) <= 0.1 * std::abs(predicted) + 2 * quantum &&
         bands[0].darkness < 0.2 &&
         bands[1].darkness < 0.2;
}

TEST(Reconstruction, OcclusionHidesABandThatMovesWithThePupil) {
  cgh::GltfBuilder occluded, backOnly;
  for (cgh::GltfBuilder* b : {&occluded, &backOnly}) {
    const int white = b->addMaterial({"white", glm::dvec4(1.0), -1});
    addQuad(*b, "back", 0, 0, kBackDepth, 2 * kBackHalfWidth, 0.1e-3, white);
  }
  const int black = occluded.addMaterial({"black", glm::dvec4(0, 0, 0, 1), -1});
  addQuad(occluded, "strip", 0, 0, kStripDepth, 2 * kStripHalfWidth, 0.2e-3, black);

  auto ctx = test::makeValidatedContext();
  // Both source models of spec §5b: with `cell` the ray still decides visibility, so the strip
  // hides the same band (cells sized for the back patch's distance, as --phase-cell auto does).
  for (cgh::SourceModel model : {cgh::SourceModel::Hit, cgh::SourceModel::Cell}) {
    const std::string name = model == cgh::SourceModel::Cell ? "cell" : "hit";
    SCOPED_TRACE("source " + name);
    auto settingsOf = [&](uint32_t seed) {
      cgh::HologramSettings s = parallaxSettings(seed);
      s.source = model;
      s.cellDistance = kBackDepth;
      return s;
    };
    const double quantum = model == cgh::SourceModel::Cell ? cgh::makeFan(settingsOf(1)).phaseCell : 0.0;
    std::vector<cgh::ComplexField> withOcclusion, summed;
    for (uint32_t seed : {1u, 2u, 3u}) {
      withOcclusion.push_back(renderVulkan(*ctx, occluded, settingsOf(seed)));
      // Occlusion switched off: each surface's hologram on its own, summed. The strip is black,
      // so its own hologram is zero and the sum is the back patch's alone.
      summed.push_back(renderVulkan(*ctx, backOnly, settingsOf(seed)));
    }
    EXPECT_TRUE(parallaxHolds(withOcclusion, ("occlusion on, " + name).c_str(), quantum));
    EXPECT_FALSE(parallaxHolds(summed, ("occlusion off, " + name).c_str(), quantum));
  }
  EXPECT_NO_VALIDATION(*ctx);
}

}  // namespace
}  // namespace holocast

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

namespace holocast {
namespace {

int runCli(const std::string& args, const std::string& log) {
  const std::string command = std::string("'") + HOLOCAST_CLI + "' " + args + " >'" + log + "' 2>&1";
  const int raw = std::system(command.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : 128;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(ReconstructCommand, WritesEachImageAContactSheetAndJson) {
  test::TempDir dir;
  const std::string scene = std::string(HOLOCAST_SOURCE_DIR) + "/samples/scenes/pyramids.gltf";
  const std::string log = dir.file("log.txt");
  const std::string render = "--fit 20mm --size 32x24 --theta-step 0.2deg --quality full";
  ASSERT_EQ(runCli("render '" + scene + "' " + render + " --out '" + dir.file("h") + "'", log), 0) << slurp(log);
  // A hologram file, two depths, a 2x1 eye grid, through VkFFT.
  ASSERT_EQ(runCli("reconstruct '" + dir.file("h.npy") + "' --depth 17mm,23mm --eyes 2x1 --out '" +
                       dir.file("r.png") + "' --json", log), 0) << slurp(log);
  const nlohmann::json j = nlohmann::json::parse(slurp(dir.file("r.json")));
  ASSERT_EQ(j["images"].size(), 4u);
  for (const auto& image : j["images"]) EXPECT_TRUE(std::filesystem::exists(image["file"].get<std::string>()));
  EXPECT_TRUE(std::filesystem::exists(dir.file("r-17mm-r0c0.png")));
  EXPECT_GT(std::filesystem::file_size(dir.file("r.png")), 0u);
  EXPECT_GT(j["tone_map"]["white"].get<double>(), 0.0);
  // --truth: the scene named in h.json, drawn from each pupil, and each image rated against it.
  ASSERT_EQ(runCli("reconstruct '" + dir.file("h.npy") + "' --depth 20mm --propagation cpu --truth --out '" +
                       dir.file("t.png") + "'", log), 0) << slurp(log);
  EXPECT_NE(slurp(log).find("with the true image"), std::string::npos) << slurp(log);
  const nlohmann::json t = nlohmann::json::parse(slurp(dir.file("t.json")));
  ASSERT_EQ(t["images"].size(), 1u);
  EXPECT_TRUE(std::filesystem::exists(t["images"][0]["truth_file"].get<std::string>()));
  EXPECT_TRUE(t["images"][0]["quality"]["error"].is_number());
  EXPECT_GT(t["images"][0]["quality"]["blur_fwhm_m"].get<double>(), 0.0);
  // --detail rates at a given scale instead (holograms of different densities at one scale).
  ASSERT_EQ(runCli("reconstruct '" + dir.file("h.npy") + "' --depth 20mm --propagation cpu --truth "
                       "--detail 50um --out '" + dir.file("d.png") + "'", log), 0) << slurp(log);
  const nlohmann::json dq = nlohmann::json::parse(slurp(dir.file("d.json")))["images"][0]["quality"];
  EXPECT_DOUBLE_EQ(dq["blur_fwhm_m"].get<double>(), 50e-6);
  ASSERT_TRUE(dq["error"].is_number());
  EXPECT_NE(dq["error"].get<double>(), t["images"][0]["quality"]["error"].get<double>()) << "another scale, another rating";
  EXPECT_EQ(runCli("reconstruct '" + dir.file("h.npy") + "' --depth 20mm --detail 50um --out '" +
                       dir.file("x.png") + "'", log), 2) << "--detail without --truth";
  // The kinoform PNG, on the CPU path; a scene averaged over sub-frames.
  ASSERT_EQ(runCli("reconstruct '" + dir.file("h.png") + "' --depth 20mm --propagation cpu --out '" +
                       dir.file("k.png") + "'", log), 0) << slurp(log);
  ASSERT_EQ(runCli("reconstruct '" + scene + "' " + "--fit 20mm --size 32x24 --theta-step 0.2deg --stride 2 "
                       "--average 4 --average-over subframes --depth 20mm --out '" + dir.file("s.png") + "'", log), 0)
      << slurp(log);
  EXPECT_EQ(nlohmann::json::parse(slurp(dir.file("s.json")))["holograms_averaged"], 4);
  // One-line usage errors.
  EXPECT_EQ(runCli("reconstruct '" + dir.file("h.npy") + "' --depth 20mm --out '" + dir.file("x.jpg") + "'", log), 2);
  EXPECT_NE(slurp(log).find("must name a .png file"), std::string::npos) << slurp(log);
  EXPECT_EQ(runCli("reconstruct '" + dir.file("h.npy") + "' --depth 20mm --eye 0,0 --eyes 2x2 --out '" +
                       dir.file("x.png") + "'", log), 2);
  EXPECT_EQ(runCli("reconstruct '" + dir.file("h.npy") + "' --depth 20mm --eyes 0x3 --out '" + dir.file("x.png") + "'", log), 2);
  EXPECT_EQ(runCli("reconstruct '" + dir.file("missing.npy") + "' --depth 20mm --out '" + dir.file("x.png") + "'", log), 1);
}

}  // namespace
}  // namespace holocast

// A strided (interactive) hologram must still show the scene. A checkerboard of
// 0.1 mm squares on a plane at 10 mm, 256 x 256 samples at 8 µm, 635 nm, Δθ = 0.03°: the
// reconstruction through the quality pupil at the plane's depth, rated against the true image
// (cgh/image_quality.h) inside the board (its envelope left out, so that only the pattern
// counts), for the default source model of each stride and for the paper's hit model.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include "holocast/cgh/bvh.h"
#include "holocast/cgh/hologram_cpu.h"
#include "holocast/cgh/hologram_output.h"
#include "holocast/cgh/image_quality.h"
#include "holocast/cgh/propagation.h"
#include "holocast/cgh/reconstruction.h"
#include "holocast/cgh/scene_builder.h"
#include "test_support.h"

namespace holocast {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kDepth = 10e-3;
constexpr int kSquares = 12;          // per side
constexpr double kSquare = 0.1e-3;    // metres

cgh::GltfBuilder checkerboard() {
  cgh::GltfBuilder b;
  cgh::TextureData board{"board", kSquares, kSquares, {}, true, true};
  for (int y = 0; y < kSquares; ++y)
    for (int x = 0; x < kSquares; ++x) {
      const uint8_t v = (x + y) % 2 ? 255 : 40;
      board.rgba.insert(board.rgba.end(), {v, v, v, 255});
    }
  const int material = b.addMaterial({"board", glm::dvec4(1.0), b.addTexture(board)});
  auto quad = cgh::makeQuad("board", kSquares * kSquare, kSquares * kSquare);
  quad.material = material;
  cgh::NodeData node{"board", b.addMesh(quad)};
  node.translation = {0.0, 0.0, -kDepth};
  b.addNode(node);
  return b;
}

cgh::HologramSettings settings(int stride, cgh::SourceModel source) {
  cgh::HologramSettings s;
  s.width = s.height = 256;
  s.pitch = 8e-6;
  s.wavelength = 635e-9;
  s.thetaStep = 0.03 * kDeg;
  s.stride = stride;
  s.source = source;
  return s;
}

struct Rated {
  cgh::ImageQuality quality;  // inside the board's inner squares: the pattern alone
  cgh::ImageQuality whole;    // over the whole plane: the pattern and the board's outline
  double cell = 0;
};

// The intensity averaged over `seeds` holograms with independent random phases (speckle).
Rated rate(const cgh::SceneGeometry& g, const cgh::Bvh& bvh, cgh::HologramSettings s,
           int seeds) {
  s.cellDistance = cgh::cellReferenceDistance(g.bounds);
  const cgh::Fan fan = cgh::makeFan(s);
  const cgh::Pupil pupil = cgh::qualityPupil(s);
  const auto propagate = [](const cgh::ComplexField& f, double z) { return cgh::propagate(f, z); };
  std::vector<double> image(size_t(s.width) * size_t(s.height), 0.0);
  for (int k = 0; k < seeds; ++k) {
    s.seed = uint32_t(1 + k);
    const cgh::CpuHologram h = cgh::computeHologramCpu(g, bvh, s, fan);
    cgh::ComplexField field{s.width, s.height, s.pitch, s.wavelength, h.field};
    const std::vector<double> one = cgh::reconstructIntensity(field, kDepth, pupil, propagate);
    for (size_t n = 0; n < one.size(); ++n) image[n] += one[n] / seeds;
  }
  const std::vector<double> truth = cgh::trueImage(g, bvh, s, kDepth, pupil);
  // The inner 10 x 10 squares of the board: the pattern, not the board's outline.
  const int half = int(5 * kSquare / s.pitch);
  const cgh::PixelRegion inner{s.width / 2 - half, s.height / 2 - half, s.width / 2 + half,
                                   s.height / 2 + half};
  if (const char* dump = std::getenv("HOLOCAST_TEST_DUMP")) {
    // For a look at what the numbers rate: the blurred reconstruction and truth as PNGs.
    const double blur = cgh::qualityBlur(s, kDepth, pupil.radius) / s.pitch;
    for (const auto& [name, img] : {std::pair<const char*, const std::vector<double>*>{"recon", &image}, {"truth", &truth}}) {
      const std::vector<double> b = cgh::gaussianBlur(*img, s.width, s.height, blur);
      const std::vector<double> raw = *img;
      const double white = cgh::whiteLevel(std::span(&raw, 1), 99.5);
      const std::string stem = std::string(dump) + "-s" + std::to_string(s.stride) +
                               (s.source == cgh::SourceModel::Cell ? "-cell-" : "-hit-") + name;
      cgh::writeGrayPng(stem + ".png", cgh::toneMap(raw, white), s.width, s.height);
      const double bw = cgh::whiteLevel(std::span(&b, 1), 99.5);
      cgh::writeGrayPng(stem + "-blur.png", cgh::toneMap(b, bw), s.width, s.height);
    }
  }
  Rated r;
  const double blur = cgh::qualityBlur(s, kDepth, pupil.radius);
  r.quality = cgh::compareImages(image, truth, s.width, s.height, s.pitch, blur, inner);
  r.whole = cgh::compareImages(image, truth, s.width, s.height, s.pitch, blur);
  r.cell = fan.phaseCell;
  std::printf("[ quality  ] stride %2d, source %-4s (cell %5.1f um), %d seed(s), at %.0f um detail: "
              "inner squares correlation %.3f, error %.3f; whole plane %.3f, %.3f\n",
              s.stride, s.source == cgh::SourceModel::Cell ? "cell" : "hit", r.cell * 1e6,
              seeds, blur * 1e6, r.quality.correlation, r.quality.error, r.whole.correlation,
              r.whole.error);
  return r;
}

TEST(ImageQuality, StridedCheckerboardIsAnImageWithTheDefaultModel) {
  const cgh::SceneGeometry g = test::geometryOf(checkerboard());
  const cgh::Bvh bvh = cgh::buildBvh(g.position);
  // Two seeds, as holocast report averages by default (speckle).
  const Rated at4 = rate(g, bvh, settings(4, cgh::defaultSource(4)), 2);
  const Rated at10 = rate(g, bvh, settings(10, cgh::defaultSource(10)), 2);
  // Over the whole plane (the outline counts, as in the issue's own measurement).
  EXPECT_GE(at4.whole.correlation, 0.95);
  EXPECT_GE(at10.whole.correlation, 0.90);
  // The pattern alone, inside the board (the grid of cells and the samples that miss a cell
  // leave some noise: see the numbers this test prints).
  EXPECT_GE(at4.quality.correlation, 0.88);
  EXPECT_GE(at10.quality.correlation, 0.90);
  // The measure tells a haze from an image: the paper's model at stride 10 is far worse.
  const Rated hit10 = rate(g, bvh, settings(10, cgh::SourceModel::Hit), 1);
  EXPECT_LT(hit10.quality.correlation, at10.quality.correlation - 0.3);
}

TEST(ImageQuality, TrueImageIsTheBoardSeenFromThePupil) {
  const cgh::SceneGeometry g = test::geometryOf(checkerboard());
  const cgh::Bvh bvh = cgh::buildBvh(g.position);
  const cgh::HologramSettings s = settings(1, cgh::SourceModel::Hit);
  const std::vector<double> truth = cgh::trueImage(g, bvh, s, kDepth, cgh::qualityPupil(s));
  // Seen face on, the board at its own depth: squares of 12.5 pixels, bright and dark in turn,
  // nothing outside it.
  auto at = [&](double x, double y) {
    const int i = int(x / s.pitch + 0.5 * (s.width - 1) + 0.5);
    const int j = int(0.5 * (s.height - 1) - y / s.pitch + 0.5);
    return truth[size_t(j) * s.width + i];
  };
  const double a = at(0.5 * kSquare, 0.5 * kSquare), b = at(1.5 * kSquare, 0.5 * kSquare);
  EXPECT_GT(std::max(a, b), 10 * std::min(a, b));
  EXPECT_EQ(at(0.9e-3, 0.9e-3), 0.0);
  // A perfect reconstruction rates 1 and 0; an unrelated image does not.
  const cgh::ImageQuality same = cgh::compareImages(truth, truth, s.width, s.height, s.pitch, 20e-6);
  EXPECT_NEAR(same.correlation, 1.0, 1e-12);
  EXPECT_NEAR(same.error, 0.0, 1e-6);
  std::vector<double> flat(truth.size(), 1.0);
  const cgh::ImageQuality none = cgh::compareImages(flat, truth, s.width, s.height, s.pitch, 20e-6);
  EXPECT_NEAR(none.correlation, 0.0, 1e-6);
}

}  // namespace
}  // namespace holocast

// Shared helpers of the tests: temporary folders, scenes written with the glTF builder and
// imported back, and field comparisons. CPU only (the CPU test binary uses it); Vulkan contexts
// with validation are in tests/vulkan_support.h.
#pragma once

#include <complex>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "holocast/anim/scene_posing.h"
#include "holocast/cgh/gltf_import.h"
#include "holocast/cgh/scene_geometry.h"
#include "holocast/cgh/scene_builder.h"

namespace holocast::test {

// A fresh folder under the system temp dir, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("holocast-test-" + std::to_string(rd()) + "-" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// Writes the builder's scene to a temporary .gltf and imports it back.
inline cgh::Scene roundTrip(const cgh::GltfBuilder& builder) {
  TempDir dir;
  std::string path = dir.file("scene.gltf");
  builder.write(path);
  return cgh::importGltf(path);
}

inline cgh::SceneGeometry geometryOf(const cgh::GltfBuilder& builder,
                                         const anim::PlacementOptions& placement = {}) {
  return anim::buildSceneGeometry(roundTrip(builder), placement);
}

// A small two-object scene in front of the plane: an icosphere "ball" (1 mm, at 50 mm) and a
// 4 x 3 mm quad "card" at 60 mm behind it, each its own node (the streaming tests move "ball").
inline cgh::GltfBuilder ballAndCardBuilder() {
  cgh::GltfBuilder b;
  cgh::NodeData ball{"ball", b.addMesh(cgh::makeIcosphere("ball", 0.001, 1))};
  ball.translation = {0.0003, 0.0, -0.05};
  b.addNode(ball);
  cgh::NodeData card{"card", b.addMesh(cgh::makeQuad("card", 0.004, 0.003))};
  card.translation = {-0.0005, 0.0005, -0.06};
  b.addNode(card);
  return b;
}

// spec §3's spot light and emission, and a texture through KHR_texture_transform, in the fan of
// the backend tests (20 x 12 samples at 8 µm, Δθ = 0.1°: ±2 mm at 50 mm): a white 1.5 mm sphere
// with normals at 50 mm, lit by a slightly tilted spot 10 mm in front of it whose cone edge (inner
// 0.02, outer 0.05 rad) crosses the sphere and, 20 mm further back, an emissive grey card; and a
// textured card, its texture turned, scaled and offset.
inline cgh::GltfBuilder spotAndEmissionBuilder() {
  cgh::GltfBuilder b;
  auto sphere = cgh::makeIcosphere("sphere", 0.0015, 2);
  sphere.normals.clear();
  for (auto& p : sphere.positions) sphere.normals.push_back(glm::normalize(p));
  cgh::NodeData ball{"sphere", b.addMesh(sphere)};
  ball.translation = {0.0005, -0.0002, -0.05};
  b.addNode(ball);

  auto card = cgh::makeQuad("card", 0.006, 0.006);
  card.material = b.addMaterial({.name = "glow",
                                 .baseColorFactor = {0.5, 0.5, 0.5, 1},
                                 .emissiveFactor = {0.3, 0.6, 0.9},
                                 .emissiveStrength = 0.5});
  cgh::NodeData back{"card", b.addMesh(card)};
  back.translation = {0.0, 0.0, -0.06};
  b.addNode(back);

  cgh::TextureData texture{"noise", 8, 8, {}, false, false};
  std::mt19937 rng(11);
  for (int p = 0; p < 64; ++p) {
    for (int c = 0; c < 3; ++c) texture.rgba.push_back(uint8_t(rng() % 256));
    texture.rgba.push_back(255);
  }
  auto label = cgh::makeQuad("label", 0.0015, 0.0015);
  label.material = b.addMaterial({.name = "label",
                                  .texture = b.addTexture(texture),
                                  .textureTransform = true,
                                  .uvOffset = {0.3, -0.2},
                                  .uvRotation = 0.4,
                                  .uvScale = {1.5, 0.7}});
  cgh::NodeData front{"label", b.addMesh(label)};
  front.translation = {-0.0012, 0.0008, -0.045};
  b.addNode(front);

  cgh::NodeData lamp{"lamp"};
  lamp.light = b.addLight({.name = "lamp",
                           .color = {1.0, 0.9, 0.8},
                           .intensity = 1e-4,
                           .spot = true,
                           .innerConeAngle = 0.02,
                           .outerConeAngle = 0.05});
  lamp.translation = {0.0006, -0.0001, -0.04};
  lamp.rotation =
      glm::angleAxis(0.01, glm::dvec3(0, 1, 0)) * glm::angleAxis(-0.005, glm::dvec3(1, 0, 0));
  b.addNode(lamp);
  return b;
}

// ‖a − b‖₂ / ‖b‖₂ over two fields of equal size.
template <class A, class B>
double relativeError(const std::vector<std::complex<A>>& a, const std::vector<std::complex<B>>& b) {
  EXPECT_EQ(a.size(), b.size());
  double diff = 0, norm = 0;
  for (size_t k = 0; k < a.size() && k < b.size(); ++k) {
    std::complex<double> x(a[k].real(), a[k].imag()), y(b[k].real(), b[k].imag());
    diff += std::norm(x - y);
    norm += std::norm(y);
  }
  return norm > 0 ? std::sqrt(diff / norm) : std::sqrt(diff);
}

}  // namespace holocast::test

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

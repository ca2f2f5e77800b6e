// spec §3's spot lights, emission and base colour texture transform on the double CPU reference,
// against closed forms: a fan of one ray per sample, straight down onto a plane z = −D, makes
// sample i see the point (x_i, 0, −D) at t = D, so that with φ = 0 its field is
// H = ΔΩ · A · exp(ikD) / D and the reference's amplitude there is A = |H| · D / ΔΩ.
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>
#include <glm/gtc/quaternion.hpp>

#include "holocast/anim/animated_scene.h"
#include "holocast/cgh/bvh.h"
#include "holocast/cgh/hologram_cpu.h"
#include "tests/test_support.h"

namespace holocast::test {
namespace {

using cgh::HologramSettings;
using cgh::SceneGeometry;

// One ray per sample along −z: Δθ between θmax and 2θmax gives N = 1, the ray at θ = 0.
HologramSettings oneRayPerSample(int width, int height, double pitch) {
  HologramSettings s;
  s.width = width;
  s.height = height;
  s.pitch = pitch;
  s.wavelength = 635e-9;
  s.thetaStep = 1.5 * std::asin(s.wavelength / (2 * pitch));
  s.stride = 1;
  s.phaseField = cgh::PhaseField::Zero;
  return s;
}

// The reference's amplitude at every sample (row-major), for a scene seen at depth D.
std::vector<double> amplitudes(const SceneGeometry& g, const HologramSettings& s, double D) {
  const cgh::Fan fan = cgh::makeFan(s);
  EXPECT_EQ(fan.n, 1);
  const cgh::Bvh bvh = cgh::buildBvh(g.position);
  const cgh::CpuHologram h = cgh::computeHologramCpu(g, bvh, s, fan);
  EXPECT_EQ(h.raysHit, uint64_t(s.width) * uint64_t(s.height)) << "every sample sees the plane";
  std::vector<double> a;
  for (const auto& v : h.field) a.push_back(std::abs(v) * D / fan.weight);
  return a;
}

// The sample's point on the plane z = −D (spec §1's sample position).
glm::dvec3 planePoint(const HologramSettings& s, int i, int j, double D) {
  return {(i - (s.width - 1) / 2.0) * s.pitch, ((s.height - 1) / 2.0 - j) * s.pitch, -D};
}

void addPlane(cgh::GltfBuilder& b, double D, int material = -1) {
  auto quad = cgh::makeQuad("plane", 1.0, 1.0);  // normals +z, toward the hologram
  quad.material = material;
  cgh::NodeData plane{"plane", b.addMesh(quad)};
  plane.translation = {0, 0, -D};
  b.addNode(plane);
}

TEST(Shading, SpotLitPlaneHasTheConesClosedFormAmplitude) {
  // A spot 50 mm in front of a white plane at 100 mm, turned 0.1 rad about +y (its axis, the
  // node's −Z, becomes (−sin 0.1, 0, −cos 0.1)); the samples cross its inner cone, its falloff
  // and the dark beyond it.
  const double D = 0.1, h = 0.05, inner = 0.1, outer = 0.3, tilt = 0.1, intensity = 2.5e-3;
  cgh::GltfBuilder b;
  addPlane(b, D);
  cgh::NodeData lamp{"lamp"};
  lamp.light = b.addLight({.name = "lamp",
                           .intensity = intensity,
                           .range = 1.0,
                           .spot = true,
                           .innerConeAngle = inner,
                           .outerConeAngle = outer});
  lamp.translation = {0, 0, -D + h};
  lamp.rotation = glm::angleAxis(tilt, glm::dvec3(0, 1, 0));
  b.addNode(lamp);
  const SceneGeometry g = geometryOf(b);
  const HologramSettings s = oneRayPerSample(41, 1, 1e-3);  // x from −20 to 20 mm
  const std::vector<double> a = amplitudes(g, s, D);

  const glm::dvec3 axis(-std::sin(tilt), 0, -std::cos(tilt)), light(0, 0, -D + h);
  int inside = 0, falloff = 0, outside = 0;
  for (int i = 0; i < s.width; ++i) {
    const glm::dvec3 toLight = light - planePoint(s, i, 0, D);
    const double r = glm::length(toLight);
    const double angle = std::acos(glm::dot(axis, -toLight / r));  // off the spot's axis
    double cone = (std::cos(angle) - std::cos(outer)) / (std::cos(inner) - std::cos(outer));
    cone = std::clamp(cone, 0.0, 1.0);
    inside += angle < inner;
    falloff += angle > inner && angle < outer;
    outside += angle > outer;
    const double direct = intensity / (r * r) * cone * cone * (toLight.z / r);  // n = +z
    const double expected = std::sqrt(s.ka * s.ambient + s.kd * direct);        // ρ = 1
    EXPECT_NEAR(a[size_t(i)], expected, 1e-9 * expected)
        << "sample " << i << ", " << angle << " rad off the axis";
  }
  EXPECT_GE(inside, 5);
  EXPECT_GE(falloff, 5);
  EXPECT_GE(outside, 5);
}

TEST(Shading, AnimatedSpotLightMovesAndTurnsWithItsNode) {
  // A channel turns the spot's node 0.2 rad about +y and moves it 10 mm along +x over 1 s; at
  // t = 0.5 its axis (the node's −Z) is (−sin 0.1, 0, −cos 0.1) and it stands at x = 5 mm.
  cgh::GltfBuilder b;
  addPlane(b, 0.1);
  cgh::NodeData lamp{"lamp"};
  lamp.light = b.addLight({.name = "lamp", .intensity = 1e-3, .spot = true});
  lamp.translation = {0, 0, -0.05};
  b.addNode(lamp);
  cgh::Scene scene = roundTrip(b);
  const int node = 1;
  ASSERT_EQ(scene.nodes[node].light, 0);
  cgh::Animation animation;
  animation.name = "swing";
  cgh::AnimationSampler turn;
  turn.components = 4;
  turn.times = {0, 1};
  turn.values = {0, 0, 0, 1, 0, float(std::sin(0.1)), 0, float(std::cos(0.1))};
  cgh::AnimationSampler slide;
  slide.components = 3;
  slide.times = {0, 1};
  slide.values = {0, 0, -0.05f, 0.01f, 0, -0.05f};
  animation.samplers = {turn, slide};
  animation.channels = {{0, node, node, cgh::AnimationPath::Rotation},
                        {1, node, node, cgh::AnimationPath::Translation}};
  animation.duration = 1;
  scene.animations = {animation};

  anim::AnimatedScene animated(scene, {});
  animated.advance(0.0);
  EXPECT_TRUE(animated.stages().spotLights);
  EXPECT_TRUE(animated.stages().movingLights);
  const anim::FrameStats& frame = animated.advance(0.5);
  EXPECT_TRUE(frame.change.lights);
  ASSERT_EQ(animated.geometry().lights.size(), 1u);
  const cgh::FrameLight& spot = animated.geometry().lights[0];
  EXPECT_EQ(spot.type, cgh::LightType::Spot);
  EXPECT_NEAR(spot.direction.x, -std::sin(float(0.1)), 1e-6);  // the keys are floats
  EXPECT_NEAR(spot.direction.y, 0, 1e-12);
  EXPECT_NEAR(spot.direction.z, -std::cos(float(0.1)), 1e-6);
  EXPECT_NEAR(glm::length(spot.direction), 1, 1e-12);
  EXPECT_NEAR(spot.position.x, 0.005, 1e-9);
  EXPECT_NEAR(spot.position.z, -0.05, 1e-9);
}

TEST(Shading, SpotLightIsDarkBeyondItsRange) {
  const double D = 0.1;
  cgh::GltfBuilder b;
  addPlane(b, D);
  cgh::NodeData lamp{"lamp"};
  lamp.light = b.addLight({.name = "lamp", .intensity = 1, .range = 0.04, .spot = true});
  lamp.translation = {0, 0, -D + 0.05};
  b.addNode(lamp);
  const HologramSettings s = oneRayPerSample(3, 1, 1e-3);
  for (double a : amplitudes(geometryOf(b), s, D)) EXPECT_NEAR(a, std::sqrt(s.ka), 1e-12);
}

TEST(Shading, EmissionAddsItsLuminanceWhateverTheLightsAndKaKd) {
  // The default light (along −z, n·L = 1) lights a plane facing the hologram with ka + kd; the
  // emission E = strength · luminance(emissiveFactor) adds to that, and alone is left by a black
  // base colour, or with ka = kd = 0.
  const double D = 0.08;
  const glm::dvec3 emissive(0.5, 0.25, 1.0);
  const double luminance = 0.2126 * 0.5 + 0.7152 * 0.25 + 0.0722 * 1.0;
  for (double strength : {1.0, 3.0}) {
    for (double base : {0.0, 1.0}) {
      cgh::GltfBuilder b;
      addPlane(b, D, b.addMaterial({.name = "glow",
                                    .baseColorFactor = {base, base, base, 1},
                                    .emissiveFactor = emissive,
                                    .emissiveStrength = strength}));
      const SceneGeometry g = geometryOf(b);
      for (double k : {1.0, 0.0}) {
        HologramSettings s = oneRayPerSample(3, 2, 1e-3);
        s.ka *= k;
        s.kd *= k;
        const double E = strength * luminance;
        const double expected = std::sqrt(base * (s.ka + s.kd) + E);
        SCOPED_TRACE("strength " + std::to_string(strength) + ", base " + std::to_string(base) +
                     ", ka " + std::to_string(s.ka));
        for (double a : amplitudes(g, s, D)) EXPECT_NEAR(a, expected, 1e-12 * expected);
      }
    }
  }
}

// A 2 mm textured square at 50 mm seen by 8 x 8 samples 0.2 mm apart (its texcoords u = x/2 mm +
// 0.5, v = 0.5 − y/2 mm; no sample on a texel edge).
std::vector<double> texturedAmplitudes(const cgh::TextureData& texture,
                                       const cgh::MaterialData& transform) {
  const double D = 0.05;
  cgh::GltfBuilder b;
  cgh::MaterialData material = transform;
  material.name = "painted";
  material.texture = b.addTexture(texture);
  auto quad = cgh::makeQuad("square", 0.002, 0.002);
  quad.material = b.addMaterial(material);
  cgh::NodeData node{"square", b.addMesh(quad)};
  node.translation = {0, 0, -D};
  b.addNode(node);
  return amplitudes(geometryOf(b), oneRayPerSample(8, 8, 2e-4), D);
}

cgh::TextureData texels(int width, int height, const std::vector<uint8_t>& grey) {
  cgh::TextureData t{"texels", width, height, {}, true, false};  // nearest, repeat
  for (uint8_t g : grey) t.rgba.insert(t.rgba.end(), {g, g, g, 255});
  return t;
}

TEST(Shading, TextureTransformOffsetShiftsACheckerboard) {
  // Offset 0.5 in u moves a 2 x 2 checkerboard by one square: the inverted board, untransformed.
  const cgh::TextureData board = texels(2, 2, {255, 0, 0, 255});
  const cgh::TextureData inverted = texels(2, 2, {0, 255, 255, 0});
  const std::vector<double> shifted =
      texturedAmplitudes(board, {.textureTransform = true, .uvOffset = {0.5, 0}});
  const std::vector<double> expected = texturedAmplitudes(inverted, {});
  const std::vector<double> plain = texturedAmplitudes(board, {});
  int differ = 0;
  for (size_t k = 0; k < shifted.size(); ++k) {
    EXPECT_EQ(shifted[k], expected[k]) << "sample " << k;
    differ += shifted[k] != plain[k];
  }
  EXPECT_EQ(differ, int(shifted.size())) << "the offset must move every square";
}

TEST(Shading, TextureTransformRotationTurnsTheTextureTheExtensionsWay) {
  // A quarter turn makes u' = v, v' = −u: a texture dark on its left half (u < 0.5) is then dark
  // on the top half (v < 0.5) — the 1 x 2 texture dark on top; the opposite sense (u' = −v) would
  // give the bottom. With scale (1, 0.5) before the turn and offset (−0.25, 0) after it,
  // u' = 0.5 v − 0.25 picks the same halves from texels 3 (dark, wrapped) and 0 (light) of 4.
  const cgh::TextureData leftDark = texels(2, 1, {0, 255});
  const cgh::TextureData topDark = texels(1, 2, {0, 255});
  const std::vector<double> turned = texturedAmplitudes(
      leftDark, {.textureTransform = true, .uvRotation = std::acos(0.0)});
  const std::vector<double> expected = texturedAmplitudes(topDark, {});
  for (size_t k = 0; k < turned.size(); ++k) EXPECT_EQ(turned[k], expected[k]) << "sample " << k;

  const std::vector<double> all = texturedAmplitudes(
      texels(4, 1, {255, 0, 255, 0}),
      {.textureTransform = true, .uvOffset = {-0.25, 0}, .uvRotation = std::acos(0.0),
       .uvScale = {1, 0.5}});
  for (size_t k = 0; k < all.size(); ++k) EXPECT_EQ(all[k], expected[k]) << "sample " << k;
}

}  // namespace
}  // namespace holocast::test

// gpu::KinoformEncoder (the spec §7 kinoform on the device) against cgh::encodeKinoform, bit
// for bit; device/sink.h: FilesSink, NullSink, makeSink.
#include <cmath>
#include <complex>
#include <cstring>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <stb_image.h>

#include "holocast/device/display.h"
#include "holocast/device/dlpc900_sink.h"
#include "holocast/device/sink.h"
#include "holocast/gpu/encode_pass.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/hologram_output.h"
#include "tests/vulkan_support.h"

namespace holocast {
namespace {

using Complex = std::complex<float>;

// Index and values of the first difference, or "" when equal.
std::string firstDifference(const std::vector<Complex>& field, const std::vector<uint8_t>& gpu,
                            const std::vector<uint8_t>& cpu) {
  if (gpu.size() != cpu.size()) return "sizes differ";
  for (size_t k = 0; k < gpu.size(); ++k) {
    if (gpu[k] != cpu[k]) {
      char text[160];
      std::snprintf(text, sizeof text, "sample %zu (%a, %a): gpu %d, cpu %d", k,
                    double(field[k].real()), double(field[k].imag()), gpu[k], cpu[k]);
      return text;
    }
  }
  return "";
}

void expectMatchesCpu(gpu::VulkanContext& ctx, const std::vector<Complex>& field, int width,
                      int height) {
  ASSERT_EQ(field.size(), size_t(width) * size_t(height));
  gpu::KinoformEncoder encoder(ctx, width, height);
  std::vector<uint8_t> gpu = encoder.encode(field);
  std::vector<uint8_t> cpu = cgh::encodeKinoform(field);
  EXPECT_EQ(firstDifference(field, gpu, cpu), "");
}

// Pads a list of samples to a width·height rectangle (padding with zeros).
std::vector<Complex> padded(std::vector<Complex> samples, int width, int* height) {
  *height = int((samples.size() + size_t(width) - 1) / size_t(width));
  samples.resize(size_t(width) * size_t(*height));
  return samples;
}

// The 8 images of (re, im) under the quadrant/octant symmetries (sign flips and the swap).
void addSymmetric(std::vector<Complex>& out, float re, float im) {
  for (int s = 0; s < 8; ++s) {
    float a = (s & 1) ? -re : re, b = (s & 2) ? -im : im;
    out.push_back((s & 4) ? Complex(b, a) : Complex(a, b));
  }
}

TEST(KinoformGpu, MatchesCpuOnRandomFields) {
  auto ctx = test::makeValidatedContext();
  std::mt19937 rng(6);
  std::uniform_real_distribution<float> uniform(-1.f, 1.f);
  std::uniform_int_distribution<int> exponent(-140, 120);
  for (auto [w, h] : {std::pair{1, 1}, {3, 5}, {37, 23}, {64, 64}}) {
    std::vector<Complex> field(size_t(w) * h);
    for (size_t k = 0; k < field.size(); ++k) {
      float scale = (k % 3 == 0) ? std::ldexp(1.f, exponent(rng)) : 1.f;
      field[k] = {uniform(rng) * scale, uniform(rng) * scale};
    }
    expectMatchesCpu(*ctx, field, w, h);
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(KinoformGpu, MatchesCpuOnEdgeCases) {
  auto ctx = test::makeValidatedContext();
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float tiny = std::numeric_limits<float>::denorm_min();
  const float least = std::numeric_limits<float>::min();
  const float big = std::numeric_limits<float>::max();
  std::vector<Complex> s;
  for (float z : {0.f, -0.f})
    for (float w : {0.f, -0.f, 1.f, -1.f, tiny, -tiny, big, -big}) {
      s.push_back({z, w});
      s.push_back({w, z});
    }
  for (float bad : {inf, -inf, nan, -nan}) {
    s.push_back({bad, 1.f});
    s.push_back({1.f, bad});
    s.push_back({bad, bad});
    s.push_back({bad, 0.f});
  }
  for (float a : {tiny, 3 * tiny, least, 1e-30f, 1.f, 1e30f, big})
    for (float b : {tiny, 7 * tiny, least, 1e-20f, 0.5f, 1.f, 3e25f, big}) addSymmetric(s, a, b);
  // arg = ±π and thereabouts.
  for (float im : {0.f, -0.f, tiny, -tiny, 1e-8f, -1e-8f}) s.push_back({-1.f, im});
  // Phases at level centres k·2π/256 and at the boundaries (k + ½)·2π/256, with neighbours a
  // few ulps away in both components.
  for (int k = 0; k < 512; ++k) {
    double phase = k * std::numbers::pi / 256;
    float re = float(std::cos(phase)), im = float(std::sin(phase));
    for (int dr = -2; dr <= 2; ++dr)
      for (int di = -2; di <= 2; ++di) {
        float r = re, i = im;
        for (int n = 0; n < std::abs(dr); ++n) r = std::nextafter(r, dr > 0 ? inf : -inf);
        for (int n = 0; n < std::abs(di); ++n) i = std::nextafter(i, di > 0 ? inf : -inf);
        s.push_back({r, i});
        s.push_back({r * 1e-38f, i * 1e-38f});
      }
  }
  // For each boundary in the first octant and many re mantissas, the floats im nearest
  // re·tan(boundary): the pairs whose angle comes closest to a level boundary.
  std::mt19937 rng(7);
  std::uniform_int_distribution<uint32_t> mantissa(0x800000u, 0xffffffu);
  for (int j = 0; j < 32; ++j) {
    long double t = std::tan((2 * j + 1) * std::numbers::pi_v<long double> / 256);
    for (int n = 0; n < 200; ++n) {
      float re = float(mantissa(rng));
      float im = float(re * t);
      for (float c : {std::nextafter(im, 0.f), im, std::nextafter(im, inf)}) addSymmetric(s, re, c);
    }
  }
  int height = 0;
  std::vector<Complex> field = padded(s, 61, &height);
  expectMatchesCpu(*ctx, field, 61, height);
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(KinoformGpu, EncodesAFieldAlreadyOnTheDevice) {
  auto ctx = test::makeValidatedContext();
  std::mt19937 rng(8);
  std::normal_distribution<float> normal;
  const int w = 19, h = 11;
  std::vector<Complex> field(w * h);
  for (Complex& c : field) c = {normal(rng), normal(rng)};
  gpu::Buffer buffer = gpu::uploadStorageBuffer(*ctx, field.data(), field.size() * sizeof(Complex));
  gpu::KinoformEncoder encoder(*ctx, w, h);
  EXPECT_EQ(encoder.encode(buffer), cgh::encodeKinoform(field));
  // Encoding again (the encoder keeps its buffers) gives the same levels.
  EXPECT_EQ(encoder.encode(field), cgh::encodeKinoform(field));
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(KinoformGpu, RefusesAFieldOfTheWrongSize) {
  auto ctx = test::makeValidatedContext();
  gpu::KinoformEncoder encoder(*ctx, 4, 3);
  try {
    encoder.encode(std::vector<Complex>(11));
    FAIL() << "no error";
  } catch (const Error& e) {
    std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos);
    EXPECT_NE(message.find("4x3"), std::string::npos) << message;
  }
  gpu::Buffer small = gpu::uploadStorageBuffer(*ctx, nullptr, 0);
  EXPECT_THROW(encoder.encode(small), Error);
  EXPECT_THROW(gpu::KinoformEncoder(*ctx, 0, 3), Error);
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(SinkFiles, WritesPngsAndAManifestWithTheirHashes) {
  test::TempDir tmp;
  const std::string dir = tmp.file("frames");  // created by open()
  const int w = 7, h = 5;
  std::vector<std::vector<uint8_t>> frames(3, std::vector<uint8_t>(w * h));
  for (size_t f = 0; f < frames.size(); ++f)
    for (size_t k = 0; k < frames[f].size(); ++k) frames[f][k] = uint8_t(k * 37 + f * 101);
  auto sink = device::makeSink("files:" + dir);
  EXPECT_EQ(sink->describe(), "files:" + dir);
  sink->open(w, h);
  for (size_t f = 0; f < frames.size(); ++f) {
    device::Frame frame{f, 0.25 * double(f), w, h, 1, frames[f], 2, uint32_t(f % 2), uint32_t(f / 2)};
    sink->present(frame);
  }
  sink->close();

  std::ifstream in(dir + "/manifest.json");
  ASSERT_TRUE(in) << "no manifest";
  nlohmann::json manifest = nlohmann::json::parse(in);
  ASSERT_EQ(manifest["frames"].size(), frames.size());
  EXPECT_EQ(manifest["width"], w);
  EXPECT_EQ(manifest["height"], h);
  for (size_t f = 0; f < frames.size(); ++f) {
    const auto& entry = manifest["frames"][f];
    char name[32];
    std::snprintf(name, sizeof name, "frame-%06zu.png", f);
    EXPECT_EQ(entry["index"], f);
    EXPECT_DOUBLE_EQ(entry["time_s"].get<double>(), 0.25 * double(f));
    EXPECT_EQ(entry["file"], name);
    EXPECT_EQ(entry["stride"], 2);
    EXPECT_EQ(entry["offset"], nlohmann::json::array({f % 2, f / 2}));
    int pw = 0, ph = 0, channels = 0;
    stbi_uc* pixels = stbi_load((dir + "/" + name).c_str(), &pw, &ph, &channels, 0);
    ASSERT_NE(pixels, nullptr) << name;
    EXPECT_EQ(pw, w);
    EXPECT_EQ(ph, h);
    EXPECT_EQ(channels, 1);
    std::vector<uint8_t> decoded(pixels, pixels + w * h);
    stbi_image_free(pixels);
    EXPECT_EQ(decoded, frames[f]);
    std::string hash = entry["xxh3"];
    EXPECT_EQ(hash, device::hashHex(decoded));
    EXPECT_EQ(hash.size(), 16u);
  }
}

TEST(SinkFiles, RefusesAFrameOfAnotherSize) {
  test::TempDir tmp;
  device::FilesSink sink(tmp.file("out"));
  std::vector<uint8_t> gray(6);
  EXPECT_THROW(sink.present({0, 0, 3, 2, 1, gray, 1, 0, 0}), Error);  // before open
  sink.open(2, 3);
  EXPECT_THROW(sink.present({0, 0, 3, 3, 1, gray, 1, 0, 0}), Error);
}

TEST(SinkNull, CountsFramesAndBytes) {
  auto sink = device::makeSink("null");
  EXPECT_EQ(sink->describe(), "null");
  auto* null = dynamic_cast<device::NullSink*>(sink.get());
  ASSERT_NE(null, nullptr);
  std::vector<uint8_t> gray(12, 9);
  sink->open(4, 3);
  for (uint64_t f = 0; f < 5; ++f) sink->present({f, 0, 4, 3, 1, gray, 1, 0, 0});
  sink->close();
  EXPECT_EQ(null->frames(), 5u);
  EXPECT_EQ(null->bytes(), 60u);
}

TEST(SinkSpec, ParsesAndRefuses) {
  EXPECT_NE(dynamic_cast<device::FilesSink*>(device::makeSink("files:/tmp/x").get()), nullptr);
  EXPECT_NE(dynamic_cast<device::NullSink*>(device::makeSink("null").get()), nullptr);
  // A display sink is made without touching the window system (that happens at open()).
  EXPECT_NE(dynamic_cast<device::DisplaySink*>(device::makeSink("display:DP-1").get()), nullptr);
  EXPECT_NE(dynamic_cast<device::DisplaySink*>(device::makeSink("display").get()), nullptr);
  for (const char* spec : {"usb:holoeye", "files:", "bogus", "", "nul", "displayx"}) {
    try {
      device::makeSink(spec);
      ADD_FAILURE() << spec << ": no error";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::Usage) << spec;
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << spec;
    }
  }
  try {
    device::makeSink("usb:x");
    ADD_FAILURE() << "usb:x: no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("usb:dlpc900"), std::string::npos) << e.what();
  }
  // The DLPC900 sink is made without touching USB (that happens at open()).
  EXPECT_NE(dynamic_cast<device::Dlpc900Sink*>(device::makeSink("usb:dlpc900:HC0001").get()), nullptr);
}

}  // namespace
}  // namespace holocast

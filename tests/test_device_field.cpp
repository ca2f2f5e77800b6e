// HologramPass::accumulate and DeviceField: the streaming path keeps the field on the device. One
// sub-frame's mean is bit for bit compute()'s field; the mean over a stride's s² offsets is the
// full-quality field; tiles and counts agree with the host path. Validation layer on.
#include <cstdio>
#include <cstring>

#include <gtest/gtest.h>

#include "holocast/gpu/encode_pass.h"
#include "holocast/gpu/hologram_pass.h"
#include "holocast/cgh/bvh.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/hologram_output.h"
#include "tests/vulkan_support.h"

namespace holocast::test {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

cgh::HologramSettings fieldSettings(int stride) {
  cgh::HologramSettings s;
  s.width = 24;
  s.height = 20;
  s.pitch = 8e-6;
  s.wavelength = 635e-9;
  s.thetaStep = 0.1 * kDeg;
  s.stride = stride;
  return s;
}

cgh::SceneGeometry ballAndCard() { return geometryOf(ballAndCardBuilder()); }

TEST(DeviceField, OneSubFrameIsComputesFieldBitForBit) {
  auto ctx = makeValidatedContext();
  {
    const cgh::SceneGeometry g = ballAndCard();
    const cgh::Bvh bvh = cgh::buildBvh(g.position);
    gpu::HologramPass pass(*ctx, g, bvh);
    cgh::HologramSettings s = fieldSettings(3);
    s.offsetA = 1;
    s.offsetB = 2;
    const cgh::Fan fan = cgh::makeFan(s);
    // Small tiles: several bands, each resolved on the device.
    const gpu::GpuHologram host = pass.compute(s, fan, {}, 8);
    gpu::DeviceField field(*ctx, s.width, s.height);
    EXPECT_EQ(field.accumulated(), 0);
    const gpu::GpuHologram resident = pass.accumulate(s, fan, field, false, 8);
    EXPECT_EQ(field.accumulated(), 1);
    EXPECT_TRUE(resident.field.empty());  // nothing of the field came back
    EXPECT_EQ(resident.raysCast, host.raysCast);
    EXPECT_EQ(resident.raysHit, host.raysHit);
    EXPECT_EQ(resident.raysNear, host.raysNear);
    EXPECT_GT(host.raysHit, 0u);
    const std::vector<std::complex<float>> mean = field.download();
    ASSERT_EQ(mean.size(), host.field.size());
    EXPECT_EQ(std::memcmp(mean.data(), host.field.data(), mean.size() * sizeof(mean[0])), 0);
    // The encoder reads the device field: the same levels as the host encoding of compute()'s.
    gpu::KinoformEncoder encoder(*ctx, s.width, s.height);
    EXPECT_EQ(encoder.encode(field.mean()), cgh::encodeKinoform(host.field));
    // A second, reset accumulation of the same sub-frame: the same bytes again (deterministic).
    pass.accumulate(s, fan, field, true, 0);
    EXPECT_EQ(field.accumulated(), 1);
    EXPECT_EQ(field.download(), mean);
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(DeviceField, MeanOverAllOffsetsIsTheFullQualityField) {
  auto ctx = makeValidatedContext();
  {
    const cgh::SceneGeometry g = ballAndCard();
    const cgh::Bvh bvh = cgh::buildBvh(g.position);
    gpu::HologramPass pass(*ctx, g, bvh);
    cgh::HologramSettings full = fieldSettings(1);
    const gpu::GpuHologram reference = pass.compute(full, cgh::makeFan(full));
    const int s = 3;
    cgh::HologramSettings strided = fieldSettings(s);
    const cgh::Fan fan = cgh::makeFan(strided);
    gpu::DeviceField field(*ctx, strided.width, strided.height);
    double firstError = 0;
    for (int k = 0; k < s * s; ++k) {
      strided.offsetA = k / s;
      strided.offsetB = k % s;
      pass.accumulate(strided, fan, field, k == 0);
      if (k == 0) firstError = relativeError(field.download(), reference.field);
    }
    EXPECT_EQ(field.accumulated(), s * s);
    // Each sub-frame carries the weight s²Δθ² (spec §6), so the mean of the s² offsets sums
    // every ray of the full fan once at Δθ²: the full-quality field.
    const double error = relativeError(field.download(), reference.field);
    std::printf("[ measured ] mean of %d offsets vs full quality: %.3g (one offset alone: %.3g)\n", s * s,
                error, firstError);
    EXPECT_LE(error, 1e-5);
    EXPECT_GT(firstError, 0.1);  // one offset alone is far from it: the check can fail
    // Starting over: the mean is one sub-frame's again.
    pass.accumulate(strided, fan, field, true);
    EXPECT_EQ(field.accumulated(), 1);
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(DeviceField, RefusesAFieldOfAnotherSize) {
  auto ctx = makeValidatedContext();
  {
    const cgh::SceneGeometry g = ballAndCard();
    const cgh::Bvh bvh = cgh::buildBvh(g.position);
    gpu::HologramPass pass(*ctx, g, bvh);
    const cgh::HologramSettings s = fieldSettings(4);
    gpu::DeviceField field(*ctx, s.width + 1, s.height);
    EXPECT_THROW(pass.accumulate(s, cgh::makeFan(s), field, true), Error);
    EXPECT_THROW(gpu::DeviceField(*ctx, 0, 3), Error);
  }
  EXPECT_NO_VALIDATION(*ctx);
}

}  // namespace
}  // namespace holocast::test

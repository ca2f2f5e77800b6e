// The Vulkan angular-spectrum propagation (gpu/propagation_pass.h, VkFFT in double) against the
// CPU path (cgh::propagate, KISS FFT in float), with the validation layer on.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "holocast/gpu/propagation_pass.h"
#include "holocast/cgh/error.h"
#include "holocast/cgh/propagation.h"
#include "tests/vulkan_support.h"

namespace holocast::test {
namespace {

using cgh::ComplexField;
using cgh::PropagationOptions;

constexpr double kPitch = 8e-6, kWavelength = 635e-9;

// A sum of `waves` plane waves of random complex amplitude whose spatial frequencies lie in the
// disc of radius maxCycles (cycles per sample), optionally times a Gaussian envelope of sigma
// samples centred on the window (then nearly all its light stays inside the window for a
// propagation of a few millimetres).
ComplexField randomField(int width, int height, unsigned seed, double maxCycles, int waves,
                         double sigma = 0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  struct Wave {
    std::complex<double> a;
    double fx, fy;
  };
  std::vector<Wave> list;
  while (int(list.size()) < waves) {
    double fx = uniform(rng), fy = uniform(rng);
    if (fx * fx + fy * fy > 1) continue;
    list.push_back({{normal(rng), normal(rng)}, fx * maxCycles, fy * maxCycles});
  }
  ComplexField f;
  f.width = width;
  f.height = height;
  f.pitch = kPitch;
  f.wavelength = kWavelength;
  f.values.assign(size_t(width) * size_t(height), {0, 0});
  constexpr double kTwoPi = 2 * std::numbers::pi;
  for (int j = 0; j < height; ++j)
    for (int i = 0; i < width; ++i) {
      std::complex<double> u = 0;
      for (const Wave& w : list) u += w.a * std::polar(1.0, kTwoPi * (w.fx * i + w.fy * j));
      if (sigma > 0) {
        const double dx = i - 0.5 * (width - 1), dy = j - 0.5 * (height - 1);
        u *= std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
      }
      f.values[size_t(j) * size_t(width) + size_t(i)] = u;
    }
  return f;
}

template <class F>
void expectError(ErrorKind kind, F&& f) {
  try {
    f();
    ADD_FAILURE() << "expected holocast::Error";
  } catch (const Error& e) {
    EXPECT_EQ(int(e.kind()), int(kind)) << e.what();
  }
}

// 96 × 72 (padded 192 × 144), distances from 1 mm, where the band limit is inactive, to 0.2 m,
// where it keeps about a fifth of the padded grid's band, both signs.
TEST(PropagationGpu, MatchesCpuOnNonSquareGrid) {
  const ComplexField field = randomField(96, 72, 7, 0.15, 40);
  auto ctx = makeValidatedContext();
  {
    gpu::PropagationPass pass(*ctx, 96, 72);
    EXPECT_EQ(pass.paddedWidth(), 192);
    EXPECT_EQ(pass.paddedHeight(), 144);
    for (double z : {1e-3, -3e-3, 20e-3, -50e-3, 0.2, -0.2}) {
      SCOPED_TRACE("distance " + std::to_string(z));
      ComplexField gpu = pass.propagate(field, z);
      ComplexField cpu = cgh::propagate(field, z);
      EXPECT_EQ(gpu.width, 96);
      EXPECT_EQ(gpu.height, 72);
      EXPECT_EQ(gpu.pitch, kPitch);
      EXPECT_EQ(gpu.wavelength, kWavelength);
      const double error = relativeError(gpu.values, cpu.values);
      std::printf("[ propagation ] 96x72 z=%+.3f m: GPU vs CPU %.2e, |U| ratio %.3f\n", z, error,
                  std::sqrt(cgh::energy(gpu) / cgh::energy(field)));
      EXPECT_LE(error, 1e-5);
    }
  }
  EXPECT_NO_VALIDATION(*ctx);
}

// The discrete operation itself, evaluated directly in double on the host (separable DFTs with
// exact twiddles, the transfer function written out again here): the GPU must agree to double
// precision, not just to the CPU path's float rounding.
std::vector<std::complex<double>> directPropagation(const ComplexField& f, double z, int nx, int ny,
                                                    bool bandLimit) {
  using C = std::complex<double>;
  constexpr double kTwoPi = 2 * std::numbers::pi;
  auto twiddle = [&](long long kn, int n, double sign) {
    return std::polar(1.0, sign * kTwoPi * double(kn % n) / double(n));
  };
  const int w = f.width, h = f.height;
  // Rows along x (rows ≥ h are zero), then columns along y.
  std::vector<C> rows(size_t(h) * size_t(nx)), spectrum(size_t(ny) * size_t(nx));
  for (int y = 0; y < h; ++y)
    for (int kx = 0; kx < nx; ++kx) {
      C sum = 0;
      for (int x = 0; x < w; ++x)
        sum += f.values[size_t(y) * size_t(w) + size_t(x)] * twiddle(1LL * kx * x, nx, -1);
      rows[size_t(y) * size_t(nx) + size_t(kx)] = sum;
    }
  const double du = 1 / (nx * f.pitch), dv = 1 / (ny * f.pitch), lambda = f.wavelength;
  const double uLimit = 1 / (lambda * std::sqrt(std::pow(2 * du * z, 2) + 1));
  const double vLimit = 1 / (lambda * std::sqrt(std::pow(2 * dv * z, 2) + 1));
  for (int ky = 0; ky < ny; ++ky)
    for (int kx = 0; kx < nx; ++kx) {
      C sum = 0;
      for (int y = 0; y < h; ++y)
        sum += rows[size_t(y) * size_t(nx) + size_t(kx)] * twiddle(1LL * ky * y, ny, -1);
      const double fx = (kx < nx - kx ? kx : kx - nx) * du, fy = (ky < ny - ky ? ky : ky - ny) * dv;
      const double s = 1 / (lambda * lambda) - fx * fx - fy * fy;
      C transfer = 0;
      if (s > 0 && (!bandLimit || (std::abs(fx) <= uLimit && std::abs(fy) <= vLimit))) {
        const double cycles = z * std::sqrt(s);
        transfer = std::polar(1.0, kTwoPi * (cycles - std::nearbyint(cycles)));
      }
      spectrum[size_t(ky) * size_t(nx) + size_t(kx)] = sum * transfer;
    }
  // Inverse: columns back for the rows y < h only, then rows for x < w only.
  std::vector<C> back(size_t(h) * size_t(nx)), out(size_t(h) * size_t(w));
  for (int y = 0; y < h; ++y)
    for (int kx = 0; kx < nx; ++kx) {
      C sum = 0;
      for (int ky = 0; ky < ny; ++ky)
        sum += spectrum[size_t(ky) * size_t(nx) + size_t(kx)] * twiddle(1LL * ky * y, ny, +1);
      back[size_t(y) * size_t(nx) + size_t(kx)] = sum;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      C sum = 0;
      for (int kx = 0; kx < nx; ++kx)
        sum += back[size_t(y) * size_t(nx) + size_t(kx)] * twiddle(1LL * kx * x, nx, +1);
      out[size_t(y) * size_t(w) + size_t(x)] = sum / double(nx * ny);
    }
  return out;
}

TEST(PropagationGpu, MatchesDirectDoubleEvaluation) {
  const ComplexField field = randomField(30, 21, 4, 0.3, 20);
  auto ctx = makeValidatedContext();
  {
    gpu::PropagationPass pass(*ctx, 30, 21);
    ASSERT_EQ(pass.paddedWidth(), 60);
    ASSERT_EQ(pass.paddedHeight(), 45);
    for (double z : {2e-3, -0.01, 0.05}) {
      auto direct = directPropagation(field, z, 60, 45, true);
      const double error = relativeError(pass.propagate(field, z).values, direct);
      std::printf("[ propagation ] 30x21 z=%+.3f m: GPU vs direct double evaluation %.2e\n", z,
                  error);
      EXPECT_LE(error, 1e-12) << "distance " << z;
    }
  }
  EXPECT_NO_VALIDATION(*ctx);
}

// Sizes that the 2·3·5 rounding changes (45 × 33 at padFactor 3: 135 × 99 -> 135 × 100), no
// band limit, and padFactor 1 (36 × 33 -> 36 × 36: no padding, light wraps around) against the CPU.
TEST(PropagationGpu, OptionsAndRoundedSizesMatchCpu) {
  auto ctx = makeValidatedContext();
  {
    const ComplexField field = randomField(45, 33, 11, 0.2, 30);
    PropagationOptions options;
    options.padFactor = 3;
    options.bandLimit = false;
    gpu::PropagationPass pass(*ctx, 45, 33, options);
    EXPECT_EQ(pass.paddedWidth(), 135);
    EXPECT_EQ(pass.paddedHeight(), 100);
    for (double z : {2e-3, -0.03}) {
      const double error = relativeError(pass.propagate(field, z).values,
                                         cgh::propagate(field, z, options).values);
      std::printf("[ propagation ] 45x33 pad 3, no band limit, z=%+.3f m: GPU vs CPU %.2e\n", z,
                  error);
      EXPECT_LE(error, 1e-5) << "distance " << z;
    }
  }
  {
    const ComplexField field = randomField(36, 33, 12, 0.2, 30);
    PropagationOptions options;
    options.padFactor = 1;
    gpu::PropagationPass pass(*ctx, 36, 33, options);
    EXPECT_EQ(pass.paddedWidth(), 36);
    EXPECT_EQ(pass.paddedHeight(), 36);
    const double z = 5e-3;
    const double error = relativeError(pass.propagate(field, z).values,
                                       cgh::propagate(field, z, options).values);
    std::printf("[ propagation ] 36x33 pad 1, z=%+.3f m: GPU vs CPU %.2e\n", z, error);
    EXPECT_LE(error, 1e-5);
  }
  EXPECT_NO_VALIDATION(*ctx);
}

// The focal stack reuses one forward FFT; each plane must be what propagate() gives (the same
// device operations on the same spectrum: identical bits are expected, 1e-14 is allowed).
TEST(PropagationGpu, StackEqualsPropagateForEachDistance) {
  const ComplexField field = randomField(96, 72, 8, 0.15, 40);
  const std::vector<double> distances = {-0.05, -4e-3, 1e-3, 0.03, 0.2};
  auto ctx = makeValidatedContext();
  {
    gpu::PropagationPass pass(*ctx, 96, 72);
    auto stack = pass.propagateStack(field, distances);
    ASSERT_EQ(stack.size(), distances.size());
    for (size_t k = 0; k < distances.size(); ++k) {
      ComplexField single = pass.propagate(field, distances[k]);
      const double error = relativeError(stack[k].values, single.values);
      std::printf("[ propagation ] stack plane %zu (z=%+.3f m) vs propagate: %.2e\n", k,
                  distances[k], error);
      EXPECT_LE(error, 1e-14) << "distance " << distances[k];
    }
    // A second stack on the same pass (the spectrum buffer is reused) and an empty one.
    auto again = pass.propagateStack(field, {distances[4], distances[0]});
    ASSERT_EQ(again.size(), 2u);
    EXPECT_LE(relativeError(again[0].values, stack[4].values), 1e-14);
    EXPECT_LE(relativeError(again[1].values, stack[0].values), 1e-14);
    EXPECT_TRUE(pass.propagateStack(field, {}).empty());
  }
  EXPECT_NO_VALIDATION(*ctx);
}

// +z then −z on the GPU alone gives the field back to double precision when its light stays in
// the window (a Gaussian envelope of 4 samples, frequencies up to 0.1 cycle per sample, a few
// millimetres: the spread is a few samples and the edge is 9 sigma away).
TEST(PropagationGpu, RoundTripIsExactToDoublePrecision) {
  const ComplexField field = randomField(96, 72, 9, 0.1, 12, 4.0);
  auto ctx = makeValidatedContext();
  {
    gpu::PropagationPass pass(*ctx, 96, 72);
    for (double z : {2e-3, -1e-3, 4e-3}) {
      ComplexField there = pass.propagate(field, z);
      ComplexField back = pass.propagate(there, -z);
      const double error = relativeError(back.values, field.values);
      const double moved = relativeError(there.values, field.values);
      std::printf("[ propagation ] round trip z=%+.3f m: %.2e (the field moved by %.2e)\n", z,
                  error, moved);
      EXPECT_GT(moved, 1e-2) << "the propagation must change the field";
      EXPECT_LT(error, 1e-10) << "distance " << z;
    }
  }
  EXPECT_NO_VALIDATION(*ctx);
}

TEST(PropagationGpu, BadSizesAndInputsThrow) {
  auto ctx = makeValidatedContext();
  expectError(ErrorKind::Usage, [&] { gpu::PropagationPass pass(*ctx, 0, 72); });
  expectError(ErrorKind::Usage, [&] { gpu::PropagationPass pass(*ctx, 96, -1); });
  for (int pad : {0, 17, -2}) {
    PropagationOptions options;
    options.padFactor = pad;
    expectError(ErrorKind::Usage, [&] { gpu::PropagationPass pass(*ctx, 96, 72, options); });
  }
  // 16384 × 16384 complex doubles = 4 GiB: beyond any device's maxStorageBufferRange (a uint32).
  expectError(ErrorKind::Device, [&] { gpu::PropagationPass pass(*ctx, 8192, 8192); });
  {
    gpu::PropagationPass pass(*ctx, 24, 16);
    ComplexField field = randomField(24, 16, 3, 0.2, 4);
    // Another size than the pass's.
    ComplexField wrong = randomField(16, 24, 3, 0.2, 4);
    expectError(ErrorKind::Usage, [&] { pass.propagate(wrong, 1e-3); });
    expectError(ErrorKind::Usage, [&] { pass.propagateStack(wrong, {1e-3}); });
    // Inconsistent struct, as on the CPU.
    ComplexField truncated = field;
    truncated.values.pop_back();
    expectError(ErrorKind::Internal, [&] { pass.propagate(truncated, 1e-3); });
    // Bad physical inputs, as on the CPU.
    const double nan = std::numeric_limits<double>::quiet_NaN();
    expectError(ErrorKind::Usage, [&] { pass.propagate(field, nan); });
    expectError(ErrorKind::Usage, [&] { pass.propagateStack(field, {1e-3, INFINITY}); });
    ComplexField badPitch = field;
    badPitch.pitch = 0;
    expectError(ErrorKind::Usage, [&] { pass.propagate(badPitch, 1e-3); });
    ComplexField badWavelength = field;
    badWavelength.wavelength = -635e-9;
    expectError(ErrorKind::Usage, [&] { pass.propagate(badWavelength, 1e-3); });
    ComplexField badSample = field;
    badSample.values[5] = {nan, 0};
    expectError(ErrorKind::Usage, [&] { pass.propagate(badSample, 1e-3); });
    // The pass still works after the refusals.
    EXPECT_LE(
        relativeError(pass.propagate(field, 1e-3).values, cgh::propagate(field, 1e-3).values),
        1e-5);
  }
  EXPECT_NO_VALIDATION(*ctx);
}

}  // namespace
}  // namespace holocast::test

// Band-limited angular spectrum propagation (Matsushima & Shimobaba, Opt. Express 17, 19662
// (2009)) on KISS FFT; see propagation.h for the conventions and the precision.
//
// The 2-D transform is done as rows then columns, and only where it matters:
//   1. the H rows of the field, zero padded to Nx, are transformed along x (the Ny − H padding
//      rows are zero and stay zero under a row transform, so they are not stored at all);
//   2. each column is gathered (zero padded to Ny), transformed along y, multiplied by the
//      transfer function, transformed back along y, and only its first H samples — the rows
//      that survive the crop — are kept; columns that the transfer function zeroes entirely
//      (beyond the band limit or evanescent) are skipped;
//   3. the H rows are transformed back along x and cropped to W.
// The columns are processed in blocks so that the gather and scatter read whole cache lines.
#include "holocast/cgh/propagation.h"

#include <kiss_fft.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <numbers>
#include <string>

#include "holocast/cgh/error.h"

namespace holocast::cgh {
namespace {

constexpr int kMaxPadFactor = 16;
constexpr int kMaxPaddedSide = 1 << 24;
constexpr int kColumnBlock = 8;  // 8 complex floats = 64 bytes, one cache line per row

struct KissDeleter {
  void operator()(kiss_fft_state* cfg) const { kiss_fft_free(cfg); }
};
using KissPlan = std::unique_ptr<kiss_fft_state, KissDeleter>;

KissPlan makePlan(int n, bool inverse) {
  KissPlan plan(kiss_fft_alloc(n, inverse ? 1 : 0, nullptr, nullptr));
  if (!plan) {
    throw Error(ErrorKind::Internal, "propagate: cannot allocate an FFT of " + std::to_string(n) +
                                         " points");
  }
  return plan;
}

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", value);
  return text;
}

void validate(const ComplexField& field, double distance, const PropagationOptions& options) {
  if (field.width < 1 || field.height < 1 ||
      field.values.size() != static_cast<size_t>(field.width) * static_cast<size_t>(field.height)) {
    throw Error(ErrorKind::Internal, "propagate: field has " + std::to_string(field.values.size()) +
                                         " samples, expected " + std::to_string(field.width) +
                                         "x" + std::to_string(field.height));
  }
  if (!std::isfinite(field.pitch) || field.pitch <= 0) {
    throwUsage("propagate: pitch " + number(field.pitch) + " m is not a positive length");
  }
  if (!std::isfinite(field.wavelength) || field.wavelength <= 0) {
    throwUsage("propagate: wavelength " + number(field.wavelength) +
               " m is not a positive length");
  }
  if (!std::isfinite(distance)) {
    throwUsage("propagate: distance " + number(distance) + " m is not finite");
  }
  if (options.padFactor < 1 || options.padFactor > kMaxPadFactor) {
    throwUsage("propagate: pad factor " + std::to_string(options.padFactor) +
               " is outside 1 to " + std::to_string(kMaxPadFactor));
  }
  if (int64_t(options.padFactor) * std::max(field.width, field.height) > kMaxPaddedSide) {
    throwUsage("propagate: padded size " + std::to_string(options.padFactor) + " x " +
               std::to_string(std::max(field.width, field.height)) + " exceeds " +
               std::to_string(kMaxPaddedSide) + " samples");
  }
  for (size_t k = 0; k < field.values.size(); ++k) {
    if (!std::isfinite(field.values[k].real()) || !std::isfinite(field.values[k].imag())) {
      throwUsage("propagate: sample " + std::to_string(k % size_t(field.width)) + "," +
                 std::to_string(k / size_t(field.width)) + " is not finite");
    }
  }
}

// The transfer function on the quadrant |kx| ≤ Nx/2, |ky| ≤ Ny/2 (it is even in fx and in fy;
// the frequency of index k is k/(N·p) for k ≤ N/2 and (k − N)/(N·p) above, so index k and N − k
// have the same |f|, exactly). Row mx of the table holds the ky = 0 … Ny/2 values for |kx| = mx.
struct Transfer {
  int halfX = 0, halfY = 0;
  std::vector<kiss_fft_cpx> values;  // (halfX + 1) × (halfY + 1)
  std::vector<char> columnActive;    // any non-zero value for this |kx|
};

Transfer makeTransfer(int nx, int ny, double pitch, double wavelength, double z, bool bandLimit) {
  Transfer t;
  t.halfX = nx / 2;
  t.halfY = ny / 2;
  const size_t stride = size_t(t.halfY) + 1;
  t.values.assign((size_t(t.halfX) + 1) * stride, kiss_fft_cpx{0.0f, 0.0f});
  t.columnActive.assign(size_t(t.halfX) + 1, 0);

  const double inverseLambdaSquared = 1.0 / (wavelength * wavelength);
  const double du = 1.0 / (double(nx) * pitch), dv = 1.0 / (double(ny) * pitch);
  // Matsushima & Shimobaba, Eq. (13): u_limit = 1/(λ sqrt((2 Δu z)² + 1)).
  const double uLimit = bandLimit ? 1.0 / (wavelength * std::sqrt(std::pow(2 * du * z, 2) + 1))
                                  : INFINITY;
  const double vLimit = bandLimit ? 1.0 / (wavelength * std::sqrt(std::pow(2 * dv * z, 2) + 1))
                                  : INFINITY;
  constexpr double kTwoPi = 2 * std::numbers::pi;
  for (int mx = 0; mx <= t.halfX; ++mx) {
    const double fx = mx * du;
    if (fx > uLimit) continue;
    const double fx2 = fx * fx;
    kiss_fft_cpx* row = &t.values[size_t(mx) * stride];
    for (int my = 0; my <= t.halfY; ++my) {
      const double fy = my * dv;
      if (fy > vLimit) break;
      const double s = inverseLambdaSquared - fx2 - fy * fy;
      if (!(s > 0)) break;  // evanescent from here on in this row
      // Phase in cycles, z·kz, reduced to [−½, ½] before it becomes an angle.
      const double cycles = z * std::sqrt(s);
      const double phase = kTwoPi * (cycles - std::nearbyint(cycles));
      row[my] = kiss_fft_cpx{float(std::cos(phase)), float(std::sin(phase))};
      t.columnActive[size_t(mx)] = 1;
    }
  }
  return t;
}

}  // namespace

ComplexField propagate(const ComplexField& field, double distance,
                       const PropagationOptions& options) {
  validate(field, distance, options);
  const int w = field.width, h = field.height;
  const int nx = kiss_fft_next_fast_size(options.padFactor * w);
  const int ny = kiss_fft_next_fast_size(options.padFactor * h);
  const size_t rowStride = size_t(nx);

  KissPlan forwardX = makePlan(nx, false), inverseX = makePlan(nx, true);
  KissPlan forwardY = makePlan(ny, false), inverseY = makePlan(ny, true);
  const Transfer transfer =
      makeTransfer(nx, ny, field.pitch, field.wavelength, distance, options.bandLimit);

  // 1. Rows along x.
  std::vector<kiss_fft_cpx> rows(size_t(h) * rowStride);
  std::vector<kiss_fft_cpx> line(size_t(std::max(nx, ny)), kiss_fft_cpx{0.0f, 0.0f});
  for (int j = 0; j < h; ++j) {
    const std::complex<double>* in = &field.values[size_t(j) * size_t(w)];
    for (int i = 0; i < w; ++i) line[size_t(i)] = {float(in[i].real()), float(in[i].imag())};
    std::fill(line.begin() + w, line.begin() + nx, kiss_fft_cpx{0.0f, 0.0f});
    kiss_fft(forwardX.get(), line.data(), &rows[size_t(j) * rowStride]);
  }

  // 2. Columns along y, the transfer function, and back.
  const size_t ny_ = size_t(ny);
  std::vector<kiss_fft_cpx> block(size_t(kColumnBlock) * ny_);
  std::vector<kiss_fft_cpx> spectrum(ny_), back(ny_);
  const size_t transferStride = size_t(transfer.halfY) + 1;
  for (int c0 = 0; c0 < nx; c0 += kColumnBlock) {
    const int count = std::min(kColumnBlock, nx - c0);
    bool anyActive = false;
    for (int b = 0; b < count; ++b) {
      const int c = c0 + b;
      anyActive |= transfer.columnActive[size_t(std::min(c, nx - c))] != 0;
    }
    if (!anyActive) {
      for (int j = 0; j < h; ++j) {
        std::fill_n(&rows[size_t(j) * rowStride + size_t(c0)], count, kiss_fft_cpx{0.0f, 0.0f});
      }
      continue;
    }
    // Gather: block[b·Ny + j] = rows[j][c0 + b], zero below row H.
    for (int j = 0; j < h; ++j) {
      const kiss_fft_cpx* src = &rows[size_t(j) * rowStride + size_t(c0)];
      for (int b = 0; b < count; ++b) block[size_t(b) * ny_ + size_t(j)] = src[b];
    }
    for (int b = 0; b < count; ++b) {
      kiss_fft_cpx* column = &block[size_t(b) * ny_];
      const int c = c0 + b;
      const int mx = std::min(c, nx - c);
      if (!transfer.columnActive[size_t(mx)]) {
        std::fill_n(column, h, kiss_fft_cpx{0.0f, 0.0f});
        continue;
      }
      std::fill(column + h, column + ny, kiss_fft_cpx{0.0f, 0.0f});
      kiss_fft(forwardY.get(), column, spectrum.data());
      const kiss_fft_cpx* t = &transfer.values[size_t(mx) * transferStride];
      for (int ky = 0; ky < ny; ++ky) {
        const kiss_fft_cpx a = spectrum[size_t(ky)], m = t[std::min(ky, ny - ky)];
        spectrum[size_t(ky)] = {a.r * m.r - a.i * m.i, a.r * m.i + a.i * m.r};
      }
      kiss_fft(inverseY.get(), spectrum.data(), back.data());
      std::copy_n(back.begin(), h, column);
    }
    // Scatter the first H rows back.
    for (int j = 0; j < h; ++j) {
      kiss_fft_cpx* dst = &rows[size_t(j) * rowStride + size_t(c0)];
      for (int b = 0; b < count; ++b) dst[b] = block[size_t(b) * ny_ + size_t(j)];
    }
  }

  // 3. Rows back along x, cropped and normalised (KISS's inverse is unscaled).
  ComplexField out;
  out.width = w;
  out.height = h;
  out.pitch = field.pitch;
  out.wavelength = field.wavelength;
  out.values.resize(size_t(w) * size_t(h));
  const double scale = 1.0 / (double(nx) * double(ny));
  for (int j = 0; j < h; ++j) {
    kiss_fft(inverseX.get(), &rows[size_t(j) * rowStride], line.data());
    std::complex<double>* dst = &out.values[size_t(j) * size_t(w)];
    for (int i = 0; i < w; ++i) {
      dst[i] = {double(line[size_t(i)].r) * scale, double(line[size_t(i)].i) * scale};
    }
  }
  return out;
}

std::vector<double> intensity(const ComplexField& field) {
  std::vector<double> out(field.values.size());
  for (size_t k = 0; k < out.size(); ++k) out[k] = std::norm(field.values[k]);
  return out;
}

double energy(const ComplexField& field) {
  double sum = 0;
  for (const std::complex<double>& u : field.values) sum += std::norm(u);
  return sum * field.pitch * field.pitch;
}

}  // namespace holocast::cgh

#include "holocast/cgh/image_quality.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "holocast/cgh/hologram_cpu.h"

namespace holocast::cgh {

std::vector<double> trueImage(const SceneGeometry& g, const Bvh& bvh, const HologramSettings& s,
                              double depth, const Pupil& pupil) {
  const int W = s.width, H = s.height;
  std::vector<double> image(size_t(W) * size_t(H), 0.0);
  // The samples of the pupil, as a summed-area table over the hologram's grid: how many of them
  // see a point is then the count inside its footprint, O(1) per pixel.
  std::vector<double> table(size_t(W + 1) * size_t(H + 1), 0.0);
  auto at = [&](int i, int j) -> double& { return table[size_t(j) * size_t(W + 1) + size_t(i)]; };
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      const glm::dvec3 x = samplePosition(s, i, j);
      const double dx = x.x - pupil.x, dy = x.y - pupil.y;
      const bool inside = pupil.radius <= 0 || dx * dx + dy * dy <= pupil.radius * pupil.radius;
      at(i + 1, j + 1) = (inside ? 1.0 : 0.0) + at(i, j + 1) + at(i + 1, j) - at(i, j);
    }
  const double total = at(W, H);
  if (!(total > 0)) return image;
  const double tanMax = std::tan(std::asin(s.wavelength / (2.0 * s.pitch)));
  const double cw = 0.5 * (W - 1), ch = 0.5 * (H - 1);
  const glm::dvec3 eye(pupil.x, pupil.y, 0.0);
  const double inf = std::numeric_limits<double>::infinity();
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      glm::dvec3 target = samplePosition(s, i, j);
      target.z = -depth;
      const glm::dvec3 d = glm::normalize(target - eye);
      const BvhHit h = traverseBvh(bvh, g.position, eye, d, s.tMin, inf);
      if (h.triangle == UINT32_MAX) continue;
      const double w[3] = {h.hit.b0, h.hit.b1, h.hit.b2};
      const glm::dvec3 q = eye + h.hit.t * d;
      const double a = shadingAmplitude(g, s, h.triangle, w, q, d);
      // The samples that can see q: those from which it lies inside the fan (spec §2), a square
      // of half-side depth·tan θmax around it on the hologram plane.
      const double half = -q.z * tanMax;
      const int i0 = std::clamp(int(std::ceil((q.x - half) / s.pitch + cw)), 0, W);
      const int i1 = std::clamp(int(std::floor((q.x + half) / s.pitch + cw)) + 1, 0, W);
      const int j0 = std::clamp(int(std::ceil(ch - (q.y + half) / s.pitch)), 0, H);
      const int j1 = std::clamp(int(std::floor(ch - (q.y - half) / s.pitch)) + 1, 0, H);
      const double seen = (i1 > i0 && j1 > j0) ? at(i1, j1) - at(i0, j1) - at(i1, j0) + at(i0, j0) : 0.0;
      image[size_t(j) * W + i] = a * a * seen / total;
    }
  return image;
}

double qualityBlur(const HologramSettings& s, double depth, double pupilRadius) {
  const double spacing = depth * double(s.stride) * s.thetaStep;
  const double diffraction = pupilRadius > 0 ? s.wavelength * depth / (2.0 * pupilRadius) : 0.0;
  return std::max({spacing, diffraction, 2.0 * s.pitch});
}

std::vector<double> gaussianBlur(std::span<const double> image, int w, int h, double fwhm) {
  std::vector<double> out(image.begin(), image.end());
  if (!(fwhm > 0) || w < 1 || h < 1) return out;
  const double sigma = fwhm / 2.3548200450309493;
  const int radius = std::max(1, int(std::ceil(3.0 * sigma)));
  std::vector<double> kernel(2 * radius + 1);
  double total = 0;
  for (int k = -radius; k <= radius; ++k) total += kernel[k + radius] = std::exp(-0.5 * k * k / (sigma * sigma));
  for (double& k : kernel) k /= total;
  std::vector<double> tmp(out.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double sum = 0;
      for (int k = -radius; k <= radius; ++k)
        sum += kernel[k + radius] * out[size_t(y) * w + std::clamp(x + k, 0, w - 1)];
      tmp[size_t(y) * w + x] = sum;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double sum = 0;
      for (int k = -radius; k <= radius; ++k)
        sum += kernel[k + radius] * tmp[size_t(std::clamp(y + k, 0, h - 1)) * w + x];
      out[size_t(y) * w + x] = sum;
    }
  return out;
}

ImageQuality compareImages(std::span<const double> reconstruction, std::span<const double> truth,
                           int w, int h, double pitch, double blurMetres, const PixelRegion& region) {
  ImageQuality q;
  q.blurMetres = blurMetres;
  const std::vector<double> r = gaussianBlur(reconstruction, w, h, blurMetres / pitch);
  const std::vector<double> t = gaussianBlur(truth, w, h, blurMetres / pitch);
  int x0 = 0, y0 = 0, x1 = w, y1 = h;
  if (region.x1 > region.x0 && region.y1 > region.y0) {
    x0 = std::clamp(region.x0, 0, w);
    x1 = std::clamp(region.x1, 0, w);
    y0 = std::clamp(region.y0, 0, h);
    y1 = std::clamp(region.y1, 0, h);
  }
  double sr = 0, st = 0, srr = 0, stt = 0, srt = 0;
  size_t n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const double a = r[size_t(y) * w + x], b = t[size_t(y) * w + x];
      sr += a;
      st += b;
      srr += a * a;
      stt += b * b;
      srt += a * b;
      ++n;
    }
  q.pixels = n;
  if (n == 0) return q;
  const double N = double(n);
  const double cov = srt - sr * st / N, vr = srr - sr * sr / N, vt = stt - st * st / N;
  // A truth without contrast in the region (one flat face filling it) has no shape to match:
  // the correlation is undefined there (NaN), not 0.
  if (!(vt > 1e-300 * N)) q.correlation = std::numeric_limits<double>::quiet_NaN();
  else q.correlation = vr > 0 ? cov / std::sqrt(vr * vt) : 0.0;
  if (srr > 0 && stt > 0) {
    const double a = srt / srr;  // least-squares scale of R onto T
    const double residual = std::max(0.0, stt - 2 * a * srt + a * a * srr);
    q.error = std::sqrt(residual / stt);
  }
  return q;
}

Pupil qualityPupil(const HologramSettings& s) {
  Pupil p;
  p.radius = std::min(2e-3, 0.25 * std::min(s.width, s.height) * s.pitch);
  p.label = "centre";
  return p;
}

}  // namespace holocast::cgh

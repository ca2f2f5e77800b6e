#include "holocast/cgh/reconstruction.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include <stb_easy_font.h>

#include "holocast/cgh/error.h"
#include "holocast/cgh/units.h"

namespace holocast::cgh {

namespace {

double sampleX(int i, int width, double pitch) { return (i - 0.5 * (width - 1)) * pitch; }
double sampleY(int j, int height, double pitch) { return (0.5 * (height - 1) - j) * pitch; }

}  // namespace

std::vector<Pupil> eyePupils(const std::string& spec, int width, int height, double pitch,
                             double radius) {
  const double w = width * pitch, h = height * pitch;
  std::vector<Pupil> pupils;
  if (spec == "paper") {
    const double a = std::min(w, h) / 4;
    const double r = radius > 0 ? radius : 0.7 * a;
    if (a + r > std::min(w, h) / 2 + 1e-12)
      throwUsage("--pupil: a radius of " + formatLength(r) +
                 " takes the paper's eyes outside the aperture");
    pupils = {{0, a, r, "top"}, {0, -a, r, "bottom"}, {-a, 0, r, "left"}, {a, 0, r, "right"}};
    return pupils;
  }
  int columns = 0, rows = 0;
  char x = 0, tail = 0;
  if (std::sscanf(spec.c_str(), "%d%c%d%c", &columns, &x, &rows, &tail) != 3 || (x != 'x' && x != 'X') ||
      columns < 1 || rows < 1 || columns > 16 || rows > 16)
    throwUsage("--eyes: '" + spec + "' is not NxM (1 to 16 each) or paper");
  const double dx = w / columns, dy = h / rows;
  const double r = radius > 0 ? radius : 0.5 * std::min(dx, dy);
  for (int row = 0; row < rows; ++row)
    for (int c = 0; c < columns; ++c) {
      const double cx = (c - 0.5 * (columns - 1)) * dx, cy = (0.5 * (rows - 1) - row) * dy;
      if (std::abs(cx) + r > w / 2 + 1e-12 || std::abs(cy) + r > h / 2 + 1e-12)
        throwUsage("--pupil: a radius of " + formatLength(r) +
                   " takes the eye grid outside the aperture");
      std::string label = "r";
      label += std::to_string(row);
      label += 'c';
      label += std::to_string(c);
      pupils.push_back({cx, cy, r, label});
    }
  return pupils;
}

ComplexField applyPupil(const ComplexField& hologram, const Pupil& pupil) {
  ComplexField out = hologram;
  if (pupil.radius <= 0) return out;
  const double r2 = pupil.radius * pupil.radius;
  for (int j = 0; j < out.height; ++j) {
    const double dy = sampleY(j, out.height, out.pitch) - pupil.y;
    for (int i = 0; i < out.width; ++i) {
      const double dx = sampleX(i, out.width, out.pitch) - pupil.x;
      if (dx * dx + dy * dy > r2) out.values[size_t(j) * size_t(out.width) + size_t(i)] = 0.0;
    }
  }
  return out;
}

std::vector<double> reconstructIntensity(const ComplexField& hologram, double depth,
                                         const Pupil& pupil, const Propagator& propagate) {
  if (!(depth > 0) || !std::isfinite(depth)) throwUsage("--depth: must be a positive length");
  const ComplexField image = propagate(applyPupil(hologram, pupil), -depth);
  std::vector<double> intensity(image.values.size());
  for (size_t k = 0; k < intensity.size(); ++k) intensity[k] = std::norm(image.values[k]);
  return intensity;
}

double whiteLevel(std::span<const std::vector<double>> images, double percentile) {
  std::vector<double> all;
  for (const std::vector<double>& image : images) all.insert(all.end(), image.begin(), image.end());
  if (all.empty()) return 1.0;
  const double rank = std::clamp(percentile, 0.0, 100.0) / 100.0 * double(all.size() - 1);
  const size_t k = std::min(all.size() - 1, size_t(std::lround(rank)));
  std::nth_element(all.begin(), all.begin() + std::ptrdiff_t(k), all.end());
  const double white = all[k];
  return white > 0 ? white : 1.0;
}

std::vector<uint8_t> toneMap(std::span<const double> intensity, double white) {
  std::vector<uint8_t> out(intensity.size());
  for (size_t k = 0; k < intensity.size(); ++k) {
    const double v = std::clamp(intensity[k] / white, 0.0, 1.0);
    out[k] = uint8_t(std::lround(255.0 * std::pow(v, 1.0 / 2.2)));
  }
  return out;
}

GrayImage contactSheet(const std::vector<GrayImage>& tiles, const std::vector<std::string>& labels,
                       int columns) {
  GrayImage sheet;
  if (tiles.empty()) return sheet;
  const int tw = tiles[0].width, th = tiles[0].height;
  const int scale = std::max(1, tw / 160);
  const int labelHeight = 12 * scale, gap = 4;
  columns = std::max(1, std::min(columns, int(tiles.size())));
  const int rows = int((tiles.size() + size_t(columns) - 1) / size_t(columns));
  sheet.width = columns * (tw + gap) + gap;
  sheet.height = rows * (th + labelHeight + gap) + gap;
  sheet.pixels.assign(size_t(sheet.width) * size_t(sheet.height), 40);  // dark grey frame
  std::vector<char> quads(64 * 1024);
  for (size_t t = 0; t < tiles.size(); ++t) {
    const int ox = gap + int(t % size_t(columns)) * (tw + gap);
    const int oy = gap + int(t / size_t(columns)) * (th + labelHeight + gap);
    for (int y = 0; y < th && y < tiles[t].height; ++y)
      for (int x = 0; x < tw && x < tiles[t].width; ++x)
        sheet.pixels[size_t(oy + y) * size_t(sheet.width) + size_t(ox + x)] =
            tiles[t].pixels[size_t(y) * size_t(tiles[t].width) + size_t(x)];
    if (t >= labels.size()) continue;
    // stb_easy_font: quads of 4 vertices (x, y, z, colour), 16 bytes each, in font units (a
    // character is about 6 wide and 7 high).
    std::string text = labels[t];
    const int count = stb_easy_font_print(0, 0, text.data(), nullptr, quads.data(), int(quads.size()));
    for (int q = 0; q < count; ++q) {
      const float* v = reinterpret_cast<const float*>(quads.data() + size_t(q) * 64);
      const int x0 = int(v[0]) * scale, y0 = int(v[1]) * scale;
      const int x1 = int(v[8]) * scale, y1 = int(v[9]) * scale;
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
          const int px = ox + 2 + x, py = oy + th + 2 + y;
          if (px >= ox + tw || py >= sheet.height || px >= sheet.width) continue;
          sheet.pixels[size_t(py) * size_t(sheet.width) + size_t(px)] = 255;
        }
    }
  }
  return sheet;
}

}  // namespace holocast::cgh

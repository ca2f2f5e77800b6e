#include "holocast/cgh/plot.h"

#include <stb_easy_font.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include "holocast/cgh/error.h"
#include "holocast/cgh/hologram_output.h"

namespace holocast::cgh {

namespace {

constexpr int kMaxSide = 16384;

std::string printable(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char ch : text) {
    const unsigned char u = static_cast<unsigned char>(ch);
    out += (u >= 32 && u < 127) ? ch : '?';
  }
  return out;
}

}  // namespace

Canvas::Canvas(int width, int height, Rgb background) : width_(width), height_(height) {
  if (width < 1 || height < 1 || width > kMaxSide || height > kMaxSide)
    throw Error(ErrorKind::Internal,
                "Canvas: size " + std::to_string(width) + "x" + std::to_string(height));
  pixels_.resize(size_t(width) * size_t(height) * 3);
  for (size_t k = 0; k < pixels_.size(); k += 3) {
    pixels_[k] = background.r;
    pixels_[k + 1] = background.g;
    pixels_[k + 2] = background.b;
  }
  resetClip();
}

Rgb Canvas::at(int x, int y) const {
  if (x < 0 || y < 0 || x >= width_ || y >= height_)
    throw Error(ErrorKind::Internal, "Canvas::at: (" + std::to_string(x) + ", " +
                                         std::to_string(y) + ") is outside the canvas");
  const size_t k = (size_t(y) * size_t(width_) + size_t(x)) * 3;
  return {pixels_[k], pixels_[k + 1], pixels_[k + 2]};
}

void Canvas::clip(int x0, int y0, int x1, int y1) {
  cx0_ = std::max(0, std::min(x0, x1));
  cy0_ = std::max(0, std::min(y0, y1));
  cx1_ = std::min(width_ - 1, std::max(x0, x1));
  cy1_ = std::min(height_ - 1, std::max(y0, y1));
}

void Canvas::resetClip() {
  cx0_ = 0;
  cy0_ = 0;
  cx1_ = width_ - 1;
  cy1_ = height_ - 1;
}

void Canvas::set(int x, int y, Rgb c) {
  if (x < cx0_ || y < cy0_ || x > cx1_ || y > cy1_) return;
  const size_t k = (size_t(y) * size_t(width_) + size_t(x)) * 3;
  pixels_[k] = c.r;
  pixels_[k + 1] = c.g;
  pixels_[k + 2] = c.b;
}

void Canvas::fillRect(int x0, int y0, int x1, int y1, Rgb c) {
  if (x0 > x1) std::swap(x0, x1);
  if (y0 > y1) std::swap(y0, y1);
  x0 = std::max(x0, cx0_);
  y0 = std::max(y0, cy0_);
  x1 = std::min(x1, cx1_);
  y1 = std::min(y1, cy1_);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) set(x, y, c);
}

void Canvas::rect(int x0, int y0, int x1, int y1, Rgb c) {
  fillRect(x0, y0, x1, y0, c);
  fillRect(x0, y1, x1, y1, c);
  fillRect(x0, y0, x0, y1, c);
  fillRect(x1, y0, x1, y1, c);
}

void Canvas::line(double x0, double y0, double x1, double y1, Rgb c, int thickness, int dash) {
  if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) return;
  // Far-away end points are pulled in along the line so that the step count stays bounded.
  const double limit = 4.0 * kMaxSide;
  auto pull = [&](double& ax, double& ay, double bx, double by) {
    const double m = std::max(std::fabs(ax), std::fabs(ay));
    if (m <= limit) return;
    // Bisect toward b until inside (b itself may be far too: then both end up near the box).
    for (int i = 0; i < 64 && std::max(std::fabs(ax), std::fabs(ay)) > limit; ++i) {
      ax = 0.5 * (ax + bx);
      ay = 0.5 * (ay + by);
    }
  };
  pull(x0, y0, x1, y1);
  pull(x1, y1, x0, y0);
  const double dx = x1 - x0, dy = y1 - y0;
  const int steps = std::max(1, int(std::ceil(std::max(std::fabs(dx), std::fabs(dy)))));
  const int lo = -(thickness - 1) / 2, hi = thickness / 2;
  const double length = std::hypot(dx, dy);
  for (int s = 0; s <= steps; ++s) {
    const double t = double(s) / steps;
    if (dash > 0) {
      const int along = int(t * length);
      if ((along / dash) % 2 == 1) continue;
    }
    const int px = int(std::lround(x0 + t * dx)), py = int(std::lround(y0 + t * dy));
    for (int oy = lo; oy <= hi; ++oy)
      for (int ox = lo; ox <= hi; ++ox) set(px + ox, py + oy, c);
  }
}

void Canvas::marker(double x, double y, Marker shape, Rgb c, int size, bool filled) {
  if (!std::isfinite(x) || !std::isfinite(y) || std::fabs(x) > kMaxSide || std::fabs(y) > kMaxSide)
    return;
  const int r = std::max(1, size / 2);
  const int cx = int(std::lround(x)), cy = int(std::lround(y));
  for (int oy = -r; oy <= r; ++oy)
    for (int ox = -r; ox <= r; ++ox) {
      bool inside = false, edge = false;
      switch (shape) {
        case Marker::Circle: {
          const double d = std::sqrt(double(ox * ox + oy * oy));
          inside = d <= r + 0.3;
          edge = inside && d > r - 1.2;
          break;
        }
        case Marker::Square:
          inside = true;
          edge = std::abs(ox) == r || std::abs(oy) == r;
          break;
        case Marker::Diamond: {
          const int d = std::abs(ox) + std::abs(oy);
          inside = d <= r;
          edge = d >= r - 1 && inside;
          break;
        }
        case Marker::Triangle: {
          // Apex up: rows from -r (apex) to +r (base), half-width growing linearly.
          const double half = 0.5 * (oy + r);
          inside = std::fabs(double(ox)) <= half + 0.25;
          edge = inside && (oy == r || std::fabs(double(ox)) > half - 1.0);
          break;
        }
        case Marker::Cross:
          inside = std::abs(ox) == std::abs(oy) || std::abs(std::abs(ox) - std::abs(oy)) == 1;
          inside = inside && std::abs(std::abs(ox) - std::abs(oy)) <= (r > 3 ? 1 : 0);
          edge = inside;
          break;
      }
      if (inside && (filled || edge)) set(cx + ox, cy + oy, c);
    }
}

int Canvas::textWidth(const std::string& text, int scale) {
  std::string t = printable(text);
  return stb_easy_font_width(t.data()) * std::max(1, scale);
}

void Canvas::text(int x, int y, const std::string& text, Rgb c, int scale, bool vertical) {
  std::string t = printable(text);
  if (t.empty()) return;
  scale = std::max(1, scale);
  // stb_easy_font: quads of 4 vertices (x, y, z, colour), 16 bytes each; about 270 bytes of
  // vertex data per character at most.
  std::vector<char> quads(t.size() * 300 + 64);
  const int count = stb_easy_font_print(0, 0, t.data(), nullptr, quads.data(), int(quads.size()));
  for (int q = 0; q < count; ++q) {
    const float* v = reinterpret_cast<const float*>(quads.data() + size_t(q) * 64);
    const int qx0 = int(std::lround(v[0])) * scale, qy0 = int(std::lround(v[1])) * scale;
    const int qx1 = int(std::lround(v[8])) * scale, qy1 = int(std::lround(v[9])) * scale;
    for (int gy = qy0; gy < qy1; ++gy)
      for (int gx = qx0; gx < qx1; ++gx) {
        if (vertical)
          set(x + gy, y - gx, c);
        else
          set(x + gx, y + gy, c);
      }
  }
}

std::string decadeLabel(int k) {
  switch (k) {
    case -2:
      return "0.01";
    case -1:
      return "0.1";
    case 0:
      return "1";
    case 1:
      return "10";
    case 2:
      return "100";
    default:
      return "1e" + std::to_string(k);
  }
}

Canvas renderLogLogChart(const LogLogChart& chart) {
  Canvas canvas(chart.width, chart.height);
  const Rgb black{0, 0, 0}, grid{225, 225, 225}, minorGrid{242, 242, 242}, grey{90, 90, 90};
  const int scale = chart.width >= 700 ? 2 : 1;
  const int charH = Canvas::textHeight(scale);
  const int left = 14 * scale + charH + 6 * scale * 5, right = chart.width - 12 * scale;
  const int top = 2 * charH + 14;

  // The legend goes under the axes, in as many columns as fit the canvas's width.
  auto valid = [](double x, double y) {
    return std::isfinite(x) && std::isfinite(y) && x > 0 && y > 0;
  };
  std::vector<std::string> labels;
  int labelWidth = 0;
  for (const PlotSeries& s : chart.series) {
    bool any = false;
    for (size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) any = any || valid(s.x[k], s.y[k]);
    labels.push_back(any ? s.label : s.label + " (no data)");
    labelWidth = std::max(labelWidth, Canvas::textWidth(labels.back(), scale));
  }
  const int rowH = charH + 6 * scale, swatch = 30 * scale, margin = 8 * scale;
  const int columnWidth = swatch + 6 * scale + labelWidth + 16 * scale;
  const int columns = std::max(
      1, std::min(int(labels.size()), (chart.width - 2 * margin) / std::max(1, columnWidth)));
  const int seriesRows = labels.empty() ? 0 : (int(labels.size()) + columns - 1) / columns;
  const int legendHeight = (seriesRows + int(chart.notes.size())) * rowH;
  const int bottom = chart.height - (3 * charH + 24 + legendHeight + (legendHeight > 0 ? 8 : 0));
  if (right - left < 20 || bottom - top < 20)
    throw Error(ErrorKind::Internal, "renderLogLogChart: canvas too small");

  // Data range in decades.
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (const PlotSeries& s : chart.series)
    for (size_t k = 0; k < s.x.size() && k < s.y.size(); ++k)
      if (valid(s.x[k], s.y[k])) {
        xmin = std::min(xmin, s.x[k]);
        xmax = std::max(xmax, s.x[k]);
        ymin = std::min(ymin, s.y[k]);
        ymax = std::max(ymax, s.y[k]);
      }
  int dx0 = -1, dx1 = 0, dy0 = -1, dy1 = 0;
  if (std::isfinite(xmin)) {
    // A point within 3% of a decade from the frame gets one more decade, so that its marker shows.
    const double pad = 0.03;
    dx0 = int(std::floor(std::log10(xmin) - pad));
    dx1 = std::max(dx0 + 1, int(std::ceil(std::log10(xmax) + pad)));
    dy0 = int(std::floor(std::log10(ymin) - pad));
    dy1 = std::max(dy0 + 1, int(std::ceil(std::log10(ymax) + pad)));
  }
  auto px = [&](double x) {
    return left + (std::log10(x) - dx0) / double(dx1 - dx0) * (right - left);
  };
  auto py = [&](double y) {
    return bottom - (std::log10(y) - dy0) / double(dy1 - dy0) * (bottom - top);
  };

  // Grid, ticks and labels.
  for (int k = dx0; k <= dx1; ++k) {
    const int x = int(std::lround(px(std::pow(10.0, k))));
    if (k < dx1)
      for (int m = 2; m <= 9; ++m) {
        const int xm = int(std::lround(px(m * std::pow(10.0, k))));
        canvas.fillRect(xm, top, xm, bottom, minorGrid);
        canvas.fillRect(xm, bottom - 3 * scale, xm, bottom, black);
      }
    canvas.fillRect(x, top, x, bottom, grid);
    canvas.fillRect(x, bottom - 6 * scale, x, bottom + 3 * scale, black);
    const std::string label = decadeLabel(k);
    canvas.text(x - Canvas::textWidth(label, scale) / 2, bottom + 6 * scale, label, black, scale);
  }
  for (int k = dy0; k <= dy1; ++k) {
    const int y = int(std::lround(py(std::pow(10.0, k))));
    if (k < dy1)
      for (int m = 2; m <= 9; ++m) {
        const int ym = int(std::lround(py(m * std::pow(10.0, k))));
        canvas.fillRect(left, ym, right, ym, minorGrid);
        canvas.fillRect(left, ym, left + 3 * scale, ym, black);
      }
    canvas.fillRect(left, y, right, y, grid);
    canvas.fillRect(left - 3 * scale, y, left + 6 * scale, y, black);
    const std::string label = decadeLabel(k);
    canvas.text(left - 6 * scale - Canvas::textWidth(label, scale), y - charH / 2, label, black,
                scale);
  }
  canvas.rect(left, top, right, bottom, black);

  // Titles.
  canvas.text((chart.width - Canvas::textWidth(chart.title, scale)) / 2, 8, chart.title, black,
              scale);
  canvas.text((left + right - Canvas::textWidth(chart.xLabel, scale)) / 2,
              bottom + 6 * scale + charH + 10, chart.xLabel, black, scale);
  canvas.text(6, (top + bottom + Canvas::textWidth(chart.yLabel, scale)) / 2, chart.yLabel, black,
              scale, true);

  // Curves, clipped to the plot area.
  canvas.clip(left + 1, top + 1, right - 1, bottom - 1);
  for (const PlotSeries& s : chart.series) {
    bool havePrevious = false;
    double lx = 0, ly = 0;
    for (size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
      if (!valid(s.x[k], s.y[k])) {
        havePrevious = false;
        continue;
      }
      const double x = px(s.x[k]), y = py(s.y[k]);
      if (s.line && havePrevious) canvas.line(lx, ly, x, y, s.color, scale, s.dash * scale);
      lx = x;
      ly = y;
      havePrevious = true;
    }
    for (size_t k = 0; k < s.x.size() && k < s.y.size(); ++k)
      if (valid(s.x[k], s.y[k]))
        canvas.marker(px(s.x[k]), py(s.y[k]), s.marker, s.color, 5 + 2 * scale);
  }

  canvas.resetClip();

  // Legend, under the x label.
  const int legendTop = bottom + 6 * scale + 2 * charH + 22;
  for (size_t k = 0; k < labels.size(); ++k) {
    const PlotSeries& s = chart.series[k];
    const int x0 = margin + int(k % size_t(columns)) * columnWidth;
    const int y = legendTop + int(k / size_t(columns)) * rowH + rowH / 2;
    if (s.line) canvas.line(x0, y, x0 + swatch, y, s.color, scale, s.dash * scale);
    canvas.marker(x0 + swatch / 2, y, s.marker, s.color, 5 + 2 * scale);
    canvas.text(x0 + swatch + 6 * scale, y - charH / 2, labels[k], black, scale);
  }
  for (size_t k = 0; k < chart.notes.size(); ++k) {
    const int y = legendTop + (seriesRows + int(k)) * rowH + rowH / 2;
    canvas.text(margin, y - charH / 2, chart.notes[k], grey, scale);
  }
  return canvas;
}

std::vector<uint8_t> rgbPng(const Canvas& canvas) {
  return pngBytes(canvas.pixels(), canvas.width(), canvas.height(), 3);
}

}  // namespace holocast::cgh

// A small raster plotting helper for reports: an 8-bit RGB canvas with lines, markers and text,
// and a log-log chart of a few series (polyline + markers per series, decade ticks, a legend),
// written as PNG with stb_image_write. Text is stb_easy_font's (ASCII 32..126; anything else is
// drawn as '?'), scaled by an integer factor.
//
// Coordinates are pixels, x to the right, y down, (0, 0) the top-left pixel's centre. Everything
// drawn is clipped to the canvas (and a chart's curves to its plot area). No anti-aliasing: the
// output is deterministic and exact, which tests can check pixel by pixel.
// Thread safety: no shared state; a Canvas is used from one thread.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace holocast::cgh {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

enum class Marker { Circle, Square, Triangle, Diamond, Cross };

class Canvas {
 public:
  // A width × height canvas (each side 1 .. 16384, else Error(Internal)) filled with `background`.
  Canvas(int width, int height, Rgb background = {255, 255, 255});

  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<uint8_t>& pixels() const { return pixels_; }  // RGB, row-major, row 0 on top
  Rgb at(int x, int y) const;  // Error(Internal) outside the canvas

  void set(int x, int y, Rgb c);  // ignored outside the canvas (or outside the clip rectangle)
  void fillRect(int x0, int y0, int x1, int y1, Rgb c);  // inclusive corners, any order
  void rect(int x0, int y0, int x1, int y1, Rgb c);      // outline
  // A line from (x0, y0) to (x1, y1) (pixel centres, sub-pixel positions rounded per step),
  // `thickness` pixels wide (a square brush); dashed: `dash` pixels on, `dash` off (0: solid).
  void line(double x0, double y0, double x1, double y1, Rgb c, int thickness = 1, int dash = 0);
  // A marker of about `size` pixels across, centred on (x, y), outlined or filled.
  void marker(double x, double y, Marker shape, Rgb c, int size = 7, bool filled = true);
  // Text with its top-left corner at (x, y), stb_easy_font glyphs scaled by `scale` (a glyph is
  // about 6·scale wide and 7·scale high; a line is 12·scale). vertical: rotated 90° counter-
  // clockwise, reading bottom to top, (x, y) then being the bottom-left corner.
  void text(int x, int y, const std::string& text, Rgb c, int scale = 1, bool vertical = false);
  static int textWidth(const std::string& text, int scale = 1);
  static int textHeight(int scale = 1) { return 7 * scale; }

  // Restrict drawing to [x0, x1] × [y0, y1] (inclusive) until resetClip().
  void clip(int x0, int y0, int x1, int y1);
  void resetClip();

 private:
  int width_, height_;
  std::vector<uint8_t> pixels_;
  int cx0_, cy0_, cx1_, cy1_;
};

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;  // points that are not finite and positive are left out (log axes),
                             // and break the polyline there
  Rgb color;
  Marker marker = Marker::Circle;
  bool line = true;  // join consecutive points
  int dash = 0;      // 0: solid line
};

struct LogLogChart {
  std::string title, xLabel, yLabel;
  std::vector<PlotSeries> series;
  std::vector<std::string> notes;  // extra lines under the legend
  int width = 1000, height = 720;
};

// The chart on a canvas of chart.width × chart.height: axes spanning whole decades around all
// the valid points (at least one decade per axis; one more where a point is within 3% of a
// decade of the frame), major ticks, grid lines and labels (10^k
// written as "1e-3", "0.01", "1", "100", ...) at every decade, minor ticks at 2..9 × 10^k,
// one polyline + markers per series, the title on top; under the axes a legend (a swatch and the
// label of each series, "(no data)" added where it has no valid point, in as many columns as fit)
// and the notes, one line each.
Canvas renderLogLogChart(const LogLogChart& chart);

// PNG bytes of the canvas (8-bit RGB).
std::vector<uint8_t> rgbPng(const Canvas& canvas);

// The label of the decade 10^k on an axis: "1e-5" … "0.001", "0.01", "0.1", "1", "10", "100",
// "1e3" ….
std::string decadeLabel(int k);

}  // namespace holocast::cgh

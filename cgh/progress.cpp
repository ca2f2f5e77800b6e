#include "holocast/cgh/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace holocast::cgh {
namespace {

constexpr int kBarCells = 20;
constexpr auto kRedrawInterval = std::chrono::milliseconds(100);

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

bool stderrIsTerminal() { return ::isatty(STDERR_FILENO) == 1; }

std::string formatDuration(double seconds) {
  char buffer[48];
  if (!std::isfinite(seconds) || seconds < 0) seconds = 0;
  if (seconds < 59.95) {
    std::snprintf(buffer, sizeof buffer, "%.1f s", seconds);
  } else if (seconds < 3599.5) {
    long whole = std::lround(seconds);
    std::snprintf(buffer, sizeof buffer, "%ld min %02ld s", whole / 60, whole % 60);
  } else {
    double minutesTotal = std::min(std::round(seconds / 60), 1e9);  // keeps the %ld in range
    long minutes = static_cast<long>(minutesTotal);
    std::snprintf(buffer, sizeof buffer, "%ld h %02ld min", minutes / 60, minutes % 60);
  }
  return buffer;
}

std::string formatProgressLine(const std::string& label, double fraction, double elapsedSeconds,
                               bool done) {
  if (!(fraction >= 0)) fraction = 0;  // also NaN
  fraction = std::min(fraction, 1.0);
  // Cells and percent are floored, so the bar shows 100% only when the work is complete.
  int filled = static_cast<int>(std::floor(fraction * kBarCells));
  int percent = static_cast<int>(std::floor(fraction * 100));
  std::string line =
      label + " [" + std::string(filled, '#') + std::string(kBarCells - filled, '-') + "] ";
  char percentText[8];
  std::snprintf(percentText, sizeof percentText, "%3d%%", percent);
  line += percentText;
  line += "  " + formatDuration(elapsedSeconds);
  if (done) return line;
  line += " elapsed, ETA ";
  if (fraction > 0) {
    line += formatDuration(elapsedSeconds * (1 - fraction) / fraction);
  } else {
    line += "--";
  }
  return line;
}

ProgressBar::ProgressBar(std::string label, bool enabled)
    : label_(std::move(label)),
      enabled_(enabled && stderrIsTerminal()),
      start_(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() {
  if (enabled_ && !finished_ && drawnWidth_ > 0) std::fputc('\n', stderr);
}

void ProgressBar::draw(const std::string& line) {
  // Pads over the tail of a longer previous line ("ETA 1 min 40 s" -> "ETA 9.9 s").
  std::string padded = line;
  if (padded.size() < drawnWidth_) padded.append(drawnWidth_ - padded.size(), ' ');
  std::fprintf(stderr, "\r%s", padded.c_str());
  std::fflush(stderr);
  drawnWidth_ = std::max<std::size_t>(line.size(), 1);
  lastDraw_ = std::chrono::steady_clock::now();
}

void ProgressBar::update(double fraction) {
  if (!enabled_ || finished_) return;
  auto now = std::chrono::steady_clock::now();
  if (drawnWidth_ > 0 && now - lastDraw_ < kRedrawInterval) return;
  draw(formatProgressLine(label_, fraction, secondsSince(start_), false));
}

void ProgressBar::finish() {
  if (finished_) return;
  finished_ = true;
  if (!enabled_) return;
  draw(formatProgressLine(label_, 1.0, secondsSince(start_), true));
  std::fputc('\n', stderr);
  std::fflush(stderr);
}

}  // namespace holocast::cgh

// A progress bar with ETA for long work, drawn on stderr only when stderr is a terminal.
// Not thread-safe: update from one thread.
//
// The bar draws only when `enabled` (the caller's choice, e.g. not --quiet) and stderr is a
// terminal, so logs and pipes never get '\r' lines. It redraws in place with '\r', at most 10
// times a second, as
//   render [##########----------]  50%  12.3 s elapsed, ETA 12.1 s
// finish() draws 100% and ends the line; the destructor ends a line left open (e.g. by an
// exception) without claiming completion, so an error message starts on a line of its own.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace holocast::cgh {

class ProgressBar {
 public:
  ProgressBar(std::string label, bool enabled);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  // fraction in [0, 1]; redraws at most 10 times a second.
  void update(double fraction);
  void finish();

 private:
  void draw(const std::string& line);

  std::string label_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point lastDraw_;
  std::size_t drawnWidth_ = 0;  // characters on the line now, 0: nothing drawn
};

bool stderrIsTerminal();

// One line of the bar, without '\r' or '\n': fraction is clamped to [0, 1] (NaN reads as 0);
// done drops the ETA. Exposed for tests.
std::string formatProgressLine(const std::string& label, double fraction, double elapsedSeconds,
                               bool done);

// "0.4 s", "12.3 s", "2 min 05 s", "1 h 02 min": how the bar writes a duration.
std::string formatDuration(double seconds);

}  // namespace holocast::cgh

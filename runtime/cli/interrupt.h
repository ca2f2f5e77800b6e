// SIGINT and SIGTERM (spec §10): an interrupted command exits with 128 + the signal (130, 143),
// prints one line `holocast: error: interrupted by SIGINT` on stderr and leaves nothing
// half-written behind.
//
// installSignalHandlers(), once at the start of main: a signal ends the process at once, after
// removing the files being written (cgh::removeFilesInFlight: a render interrupted before its
// renames leaves no output file; outputs are written to temporaries and renamed at the end).
// StopOnSignal, while one lives (the streaming commands): the first signal only asks the loop to
// stop after the frame in flight (flag()), so that the sinks are closed (a files sink writes its
// manifest) and the summary is printed; a second signal ends the process as above.
// Thread safety: the handlers may run on any thread; a StopOnSignal is made and destroyed on
// the main thread, one at a time.
#pragma once

#include <atomic>

namespace holocast::cli {

void installSignalHandlers();

class StopOnSignal {
 public:
  StopOnSignal();
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;
  // Becomes true at the first signal.
  const std::atomic<bool>* flag() const;
  // The signal that set the flag (SIGINT or SIGTERM), 0 while none came.
  int signal() const;
};

// "SIGINT", "SIGTERM", else "a signal".
const char* signalName(int signal);

// 128 + signal, the exit status of spec §10; prints the one line first (after flushing stdout,
// so that a summary printed before it comes first).
int interruptedStatus(int signal);

}  // namespace holocast::cli

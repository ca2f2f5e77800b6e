// See runtime/cli/interrupt.h.
#include "holocast/runtime/cli/interrupt.h"

#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstring>

#include "holocast/cgh/hologram_output.h"

namespace holocast::cli {
namespace {

std::atomic<bool> gStopMode{false};
std::atomic<bool> gStop{false};
std::atomic<int> gSignal{0};

const char* lineFor(int signal) {
  return signal == SIGINT ? "holocast: error: interrupted by SIGINT\n"
                          : "holocast: error: interrupted by SIGTERM\n";
}

// Only async-signal-safe calls: unlink (in removeFilesInFlight), write, _exit.
extern "C" void onSignal(int signal) {
  if (gStopMode.load()) {
    int none = 0;
    if (gSignal.compare_exchange_strong(none, signal)) {
      gStop = true;
      return;
    }
  }
  cgh::removeFilesInFlight();
  const char* line = lineFor(signal);
  ssize_t ignored = ::write(STDERR_FILENO, line, std::strlen(line));
  (void)ignored;
  ::_exit(128 + signal);
}

}  // namespace

void installSignalHandlers() {
  struct sigaction action {};
  action.sa_handler = onSignal;
  sigemptyset(&action.sa_mask);
  // A stopping stream goes on with its frame: interrupted system calls resume.
  action.sa_flags = SA_RESTART;
  for (int signal : {SIGINT, SIGTERM}) sigaction(signal, &action, nullptr);
}

StopOnSignal::StopOnSignal() {
  gStop = false;
  gSignal = 0;
  gStopMode = true;
}

StopOnSignal::~StopOnSignal() { gStopMode = false; }

const std::atomic<bool>* StopOnSignal::flag() const { return &gStop; }

int StopOnSignal::signal() const { return gSignal.load(); }

const char* signalName(int signal) {
  if (signal == SIGINT) return "SIGINT";
  if (signal == SIGTERM) return "SIGTERM";
  return "a signal";
}

int interruptedStatus(int signal) {
  std::fflush(stdout);
  std::fputs(lineFor(signal), stderr);
  return 128 + signal;
}

}  // namespace holocast::cli

// What this process holds of the system, for soak runs of the frame loop (a test, bench --soak):
// resident memory (/proc/self/statm) and open file descriptors (the entries of /proc/self/fd).
// Linux only; where /proc cannot be read, both are 0.
#pragma once

#include <cstdint>

namespace holocast::engine {

struct ProcessUsage {
  uint64_t residentBytes = 0;
  int openFiles = 0;  // not counting the one the count itself opens
};

ProcessUsage processUsage();

}  // namespace holocast::engine

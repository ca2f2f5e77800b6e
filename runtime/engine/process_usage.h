// What this process holds of the system, for soak runs of the frame loop (a test, bench --soak,
// stream --usage-every, scripts/long-run): resident memory (/proc/self/statm), open file
// descriptors (the entries of /proc/self/fd) and threads (/proc/self/status). Linux only; where
// /proc cannot be read, all are 0. And the refusal of a hologram whose memory the machine does
// not have (cgh/system_memory.h), before any of it is allocated.
#pragma once

#include <cstdint>
#include <string>

namespace holocast::engine {

struct ProcessUsage {
  uint64_t residentBytes = 0;
  int openFiles = 0;  // not counting the one the count itself opens
  int threads = 0;
};

ProcessUsage processUsage();

// Error(Usage) when `bytes` exceed cgh::availableMemory(): "--size WxH: <what> needs N GB of
// memory (B bytes, P a sample), only M GB is available (<source>: A bytes); choose a smaller
// --size". Nothing when the available memory is unknown.
void requireMemory(uint64_t bytes, const std::string& what, int width, int height, double perSample);

}  // namespace holocast::engine

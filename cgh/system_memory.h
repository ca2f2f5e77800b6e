// The memory this process may still take, for refusing work that cannot fit before allocating
// it (spec §10: an input or a size too large for the machine is an error, never the out-of-memory
// killer): the kernel's MemAvailable (/proc/meminfo), lowered to what a cgroup v2 limit
// (memory.max less memory.current) or an address-space limit (RLIMIT_AS, `ulimit -v`, less what
// the process maps) leaves. Linux only; elsewhere, or where none can be read, it is unknown.
// Thread-safe (reads /proc and /sys on each call, a few system calls).
#pragma once

#include <cstdint>
#include <string>

namespace holocast::cgh {

struct AvailableMemory {
  uint64_t bytes = 0;
  std::string source;  // "MemAvailable", "the cgroup's memory.max", "RLIMIT_AS"; empty: unknown
  bool known() const { return !source.empty(); }
};
AvailableMemory availableMemory();

// "103 GB of memory (103079215104 bytes<, note>), only 23.6 GB is available (MemAvailable:
// 23619665920 bytes)": the two sides of a refusal, in a message's words.
std::string describeShortfall(uint64_t needed, const AvailableMemory& available,
                              const std::string& note = {});

}  // namespace holocast::cgh

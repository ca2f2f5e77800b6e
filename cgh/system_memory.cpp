// See cgh/system_memory.h.
#include "holocast/cgh/system_memory.h"

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "holocast/cgh/units.h"

namespace holocast::cgh {
namespace {

// The number after `key` in a "Key:   value" file (/proc/meminfo, /proc/self/status), or -1.
long long fieldOf(const char* path, const char* key) {
  std::FILE* f = std::fopen(path, "r");
  if (!f) return -1;
  char line[256];
  long long value = -1;
  const size_t n = std::strlen(key);
  while (std::fgets(line, sizeof line, f))
    if (std::strncmp(line, key, n) == 0 && line[n] == ':') {
      value = std::atoll(line + n + 1);
      break;
    }
  std::fclose(f);
  return value;
}

// The number a one-line file holds ("max", or unreadable: -1).
long long numberIn(const std::string& path) {
  std::ifstream in(path);
  std::string text;
  if (!(in >> text) || text.empty() || text.find_first_not_of("0123456789") != std::string::npos)
    return -1;
  return std::atoll(text.c_str());
}

}  // namespace

AvailableMemory availableMemory() {
  AvailableMemory a;
  auto lower = [&](uint64_t bytes, const char* source) {
    if (!a.known() || bytes < a.bytes) a = {bytes, source};
  };
  if (const long long kb = fieldOf("/proc/meminfo", "MemAvailable"); kb >= 0)
    lower(uint64_t(kb) * 1024, "MemAvailable");
  // cgroup v2: the group of this process, where it has a limit (a container, a systemd slice).
  std::ifstream cgroup("/proc/self/cgroup");
  std::string line;
  while (std::getline(cgroup, line)) {
    if (line.rfind("0::", 0) != 0) continue;
    const std::string dir = "/sys/fs/cgroup" + line.substr(3);
    const long long limit = numberIn(dir + "/memory.max"), current = numberIn(dir + "/memory.current");
    if (limit >= 0 && current >= 0) lower(uint64_t(std::max(0LL, limit - current)), "the cgroup's memory.max");
  }
  rlimit as{};
  if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY) {
    const long long mappedKb = fieldOf("/proc/self/status", "VmSize");
    const uint64_t mapped = mappedKb > 0 ? uint64_t(mappedKb) * 1024 : 0;
    lower(as.rlim_cur > mapped ? uint64_t(as.rlim_cur) - mapped : 0, "RLIMIT_AS");
  }
  return a;
}

std::string describeShortfall(uint64_t needed, const AvailableMemory& available, const std::string& note) {
  return formatCount(double(needed), "B") + " of memory (" + std::to_string(needed) + " bytes" +
         (note.empty() ? "" : ", " + note) + "), only " + formatCount(double(available.bytes), "B") +
         " is available (" + available.source + ": " + std::to_string(available.bytes) + " bytes)";
}

}  // namespace holocast::cgh

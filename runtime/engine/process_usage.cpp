#include "holocast/runtime/engine/process_usage.h"

#include <dirent.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "holocast/cgh/error.h"
#include "holocast/cgh/system_memory.h"

namespace holocast::engine {

ProcessUsage processUsage() {
  ProcessUsage u;
  // statm: size resident shared text lib data dt, in pages.
  if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
    unsigned long long size = 0, resident = 0;
    if (std::fscanf(f, "%llu %llu", &size, &resident) == 2)
      u.residentBytes = resident * uint64_t(sysconf(_SC_PAGESIZE));
    std::fclose(f);
  }
  if (DIR* d = opendir("/proc/self/fd")) {
    const int own = dirfd(d);
    while (const dirent* e = readdir(d))
      if (e->d_name[0] != '.' && std::atoi(e->d_name) != own) ++u.openFiles;
    closedir(d);
  }
  if (std::FILE* f = std::fopen("/proc/self/status", "r")) {
    char line[256];
    while (std::fgets(line, sizeof line, f))
      if (std::strncmp(line, "Threads:", 8) == 0) u.threads = std::atoi(line + 8);
    std::fclose(f);
  }
  return u;
}

void requireMemory(uint64_t bytes, const std::string& what, int width, int height, double perSample) {
  const cgh::AvailableMemory a = cgh::availableMemory();
  if (!a.known() || bytes <= a.bytes) return;
  char per[32];
  std::snprintf(per, sizeof per, "%.4g", perSample);
  throwUsage("--size " + std::to_string(width) + "x" + std::to_string(height) + ": " + what + " needs " +
             cgh::describeShortfall(bytes, a, std::string(per) + " a sample") + "; choose a smaller --size");
}

}  // namespace holocast::engine

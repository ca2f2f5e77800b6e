#include "holocast/runtime/engine/process_usage.h"

#include <dirent.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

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
  return u;
}

}  // namespace holocast::engine

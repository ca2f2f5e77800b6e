// Running the holocast executable (HOLOCAST_CLI) from a test: its exit status and what it
// printed, as a user's shell would see them.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

#include "tests/test_support.h"

namespace holocast::test {

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

struct CliRun {
  int status = -1;  // the exit status, or 128 + the signal that ended it
  std::string out;  // stdout; with cli(), stdout and stderr together
  std::string err;  // stderr (runCli only)
};

// holocast ARGS, its stdout and stderr kept apart.
inline CliRun runCli(const TempDir& dir, const std::string& args) {
  const std::string out = dir.file("stdout.txt"), err = dir.file("stderr.txt");
  const int raw = std::system(
      (std::string("'") + HOLOCAST_CLI + "' " + args + " >'" + out + "' 2>'" + err + "'").c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw), slurp(out), slurp(err)};
}

// holocast ARGS, stdout and stderr in one (the order a terminal shows them).
inline CliRun cli(const TempDir& dir, const std::string& args) {
  const std::string log = dir.file("log.txt");
  const int raw = std::system((std::string("'") + HOLOCAST_CLI + "' " + args + " >'" + log + "' 2>&1").c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw), slurp(log), {}};
}

}  // namespace holocast::test

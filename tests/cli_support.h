// Running the holocast executable (HOLOCAST_CLI) from a test: its exit status and what it
// printed, as a user's shell would see them.
#pragma once

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>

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

// holocast started in the background through `/bin/sh -c 'SETUP exec holocast ARGS'`: the shell
// runs SETUP (which may use $$, the pid holocast will have) and then becomes holocast, so that
// `pid` is holocast's own, for signals. stdout and stderr go to files in the TempDir.
struct CliProcess {
  pid_t pid = -1;
  std::string outPath, errPath;

  // Waits for the end (at most `seconds`, then SIGKILL and a failure): the exit status, or
  // 128 + the signal that ended it.
  int wait(int seconds = 120) {
    const auto start = std::chrono::steady_clock::now();
    int raw = 0;
    for (;;) {
      const pid_t done = ::waitpid(pid, &raw, WNOHANG);
      if (done == pid) break;
      if (done < 0) return -1;
      if (std::chrono::steady_clock::now() - start > std::chrono::seconds(seconds)) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &raw, 0);
        ADD_FAILURE() << "holocast did not end within " << seconds << " s";
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    pid = -1;
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  }
  std::string out() const { return slurp(outPath); }
  std::string err() const { return slurp(errPath); }
  ~CliProcess() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
};

inline CliProcess startCli(const TempDir& dir, const std::string& args, const std::string& setup = "") {
  CliProcess p;
  p.outPath = dir.file("stdout.txt");
  p.errPath = dir.file("stderr.txt");
  const std::string script = setup + (setup.empty() ? "" : "; ") + "exec '" + HOLOCAST_CLI + "' " + args +
                             " >'" + p.outPath + "' 2>'" + p.errPath + "'";
  const char* argv[] = {"/bin/sh", "-c", script.c_str(), nullptr};
  if (posix_spawn(&p.pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ) != 0) p.pid = -1;
  return p;
}

// Polls `ready` every 10 ms for up to `seconds`; whether it became true.
inline bool waitFor(const std::function<bool()>& ready, int seconds = 60) {
  const auto start = std::chrono::steady_clock::now();
  while (!ready()) {
    if (std::chrono::steady_clock::now() - start > std::chrono::seconds(seconds)) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

// Whether process `pid` is holocast with its handlers for SIGINT and SIGTERM in place (SigCgt of
// /proc/PID/status): a signal sent now reaches holocast's own handling, not the default one.
inline bool catchesInterrupts(pid_t pid) {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/" + std::to_string(pid) + "/exe", ec);
  if (ec || !std::filesystem::equivalent(exe, HOLOCAST_CLI, ec)) return false;
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("SigCgt:", 0) == 0) {
      const unsigned long long mask = std::stoull(line.substr(7), nullptr, 16);
      return (mask >> (SIGINT - 1) & 1) && (mask >> (SIGTERM - 1) & 1);
    }
  return false;
}

}  // namespace holocast::test

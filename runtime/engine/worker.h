// A persistent thread that runs one fixed job when asked (the frame loop's posing and
// presenting threads): start() hands the job over, wait() blocks until it has run and rethrows
// what it threw. Nothing is created or allocated per run; a start() -> wait() round costs two
// hand-offs through a mutex and condition variables instead of a thread's creation and join.
// The job reads its inputs from and writes its results to its owner's memory: what the owner
// writes before start() the job sees, what the job writes the owner sees after wait().
// Thread safety: start() and wait() are the owner's, called from one thread, in turn.
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace holocast::engine {

class Worker {
 public:
  explicit Worker(std::function<void()> job);
  // Waits for a started job (its exception dropped), then joins the thread.
  ~Worker();
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;

  // Runs the job once on the thread; the previous start() must have been waited for.
  void start();
  // Until the started job has run; rethrows its exception. Nothing started: returns at once.
  void wait();
  bool started() const { return started_; }

 private:
  void loop();

  std::function<void()> job_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  bool requested_ = false, finished_ = false, quit_ = false;  // under mutex_
  std::exception_ptr failure_;                                 // under mutex_
  bool started_ = false;                                       // the owner's
  std::thread thread_;  // last: starts once the rest is made
};

}  // namespace holocast::engine

#include "holocast/runtime/engine/worker.h"

#include <utility>

namespace holocast::engine {

Worker::Worker(std::function<void()> job) : job_(std::move(job)), thread_([this] { loop(); }) {}

Worker::~Worker() {
  try {
    wait();
  } catch (...) {
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void Worker::start() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    requested_ = true;
    finished_ = false;
  }
  started_ = true;
  wake_.notify_one();
}

void Worker::wait() {
  if (!started_) return;
  started_ = false;
  std::exception_ptr failure;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return finished_; });
    failure = std::exchange(failure_, nullptr);
  }
  if (failure) std::rethrow_exception(failure);
}

void Worker::loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return requested_ || quit_; });
    if (!requested_) return;
    requested_ = false;
    lock.unlock();
    std::exception_ptr failure;
    try {
      job_();
    } catch (...) {
      failure = std::current_exception();
    }
    lock.lock();
    failure_ = failure;
    finished_ = true;
    done_.notify_one();
  }
}

}  // namespace holocast::engine

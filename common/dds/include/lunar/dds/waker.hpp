#pragma once
/// One condition variable a node waits on; every reader and the shutdown handler notify it.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>

namespace lunar::dds {

class Waker {
 public:
  /// Wakes every waiter (called from DDS listener threads and the signal thread).
  void notify() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++generation_;
    }
    cv_.notify_all();
  }

  /// Waits until pred() holds or the timeout passes; pred is evaluated with no lock held and
  /// re-evaluated after every notify. Returns pred()'s last value.
  template <class Pred>
  bool wait_for(Pred pred, std::chrono::nanoseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      std::uint64_t seen = 0;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        seen = generation_;
      }
      if (pred()) {
        return true;
      }
      std::unique_lock<std::mutex> lock(mutex_);
      if (!cv_.wait_until(lock, deadline, [&] { return generation_ != seen; })) {
        lock.unlock();
        return pred();
      }
    }
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::uint64_t generation_ = 0;
};

}  // namespace lunar::dds

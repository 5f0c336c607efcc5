#pragma once
/// One condition variable a node waits on; every reader and the shutdown handler notify it.

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>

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
  ///
  /// With spin > 0, pred is first polled for up to that long (yielding the core between polls)
  /// before the thread blocks: an answer expected within microseconds then costs no sleep and
  /// wake-up of this thread.
  template <class Pred>
  bool wait_for(Pred pred, std::chrono::nanoseconds timeout,
                std::chrono::nanoseconds spin = std::chrono::nanoseconds::zero()) {
    const auto now = std::chrono::steady_clock::now();
    const auto deadline = now + timeout;
    if (spin > std::chrono::nanoseconds::zero()) {
      const auto spin_end = now + std::min(spin, timeout);
      while (true) {
        if (pred()) {
          return true;
        }
        if (std::chrono::steady_clock::now() >= spin_end) {
          break;
        }
        std::this_thread::yield();
      }
    }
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

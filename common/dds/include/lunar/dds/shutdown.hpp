#pragma once
/// Clean shutdown on SIGINT/SIGTERM: the signals are blocked in every thread (install before any
/// DDS entity exists, so Fast DDS's threads inherit the mask) and a dedicated thread waits for
/// them, sets the flag and wakes the node, which then deletes its entities in order.

#include <atomic>
#include <thread>

#include "lunar/dds/waker.hpp"

namespace lunar::dds {

class ShutdownSignal {
 public:
  /// Blocks SIGINT and SIGTERM process-wide and starts the waiting thread.
  explicit ShutdownSignal(Waker* waker);
  ~ShutdownSignal();
  ShutdownSignal(const ShutdownSignal&) = delete;
  ShutdownSignal& operator=(const ShutdownSignal&) = delete;

  /// True once a signal arrived (or request() was called).
  bool requested() const { return requested_.load(); }
  /// The signal number received (0 if none).
  int signal_number() const { return signo_.load(); }
  /// Requests shutdown from inside the process.
  void request();

 private:
  Waker* waker_;
  std::atomic<bool> requested_{false};
  std::atomic<int> signo_{0};
  std::thread thread_;
};

}  // namespace lunar::dds

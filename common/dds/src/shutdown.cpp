#include "lunar/dds/shutdown.hpp"

#include <pthread.h>
#include <signal.h>

namespace lunar::dds {

namespace {
sigset_t shutdown_set() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGUSR2);  // internal wake-up to end the waiting thread
  return set;
}
}  // namespace

ShutdownSignal::ShutdownSignal(Waker* waker) : waker_(waker) {
  sigset_t set = shutdown_set();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  thread_ = std::thread([this] {
    sigset_t s = shutdown_set();
    while (true) {
      int sig = 0;
      if (sigwait(&s, &sig) != 0) {
        continue;
      }
      if (sig == SIGUSR2) {
        return;
      }
      signo_.store(sig);
      requested_.store(true);
      if (waker_ != nullptr) {
        waker_->notify();
      }
    }
  });
}

void ShutdownSignal::request() {
  requested_.store(true);
  if (waker_ != nullptr) {
    waker_->notify();
  }
}

ShutdownSignal::~ShutdownSignal() {
  pthread_kill(thread_.native_handle(), SIGUSR2);
  thread_.join();
}

}  // namespace lunar::dds

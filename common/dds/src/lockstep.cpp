#include "lunar/dds/lockstep.hpp"

#include <spdlog/spdlog.h>

#include <cerrno>
#include <cstdlib>

#include "lunar/common/errors.hpp"

namespace lunar::dds {

RunControl::RunControl(Participant& p, std::uint64_t run_id, Waker* waker, CommandHandler on_command)
    : reader_(p, "lunar_control_reader", waker), run_id_(run_id), on_command_(std::move(on_command)) {}

void RunControl::poll() {
  if (reader_.queued() == 0) {
    return;
  }
  batch_.clear();
  reader_.take_all(batch_);
  for (const auto& c : batch_) {
    if (run_id_ != 0 && c.run_id() != run_id_) {
      continue;
    }
    if (c.command() == msg::CMD_START) {
      started_ = true;
    } else if (c.command() == msg::CMD_STOP) {
      if (!stop_ && c.header().sim_time_ns() > 0) {
        stop_at_ns_ = c.header().sim_time_ns();
      }
      stop_ = true;
    } else if (on_command_) {
      on_command_(c);
    }
  }
}

LockstepTuning lockstep_tuning_from_env() {
  LockstepTuning t;
  if (const char* s = std::getenv("LUNAR_LOCKSTEP_SPIN_US"); s != nullptr && *s != '\0') {
    char* end = nullptr;
    errno = 0;
    const long us = std::strtol(s, &end, 10);
    if (errno != 0 || *end != '\0' || us < 0 || us > 100000) {
      throw ConfigError(std::string("LUNAR_LOCKSTEP_SPIN_US: '") + s +
                        "' is not a whole number of microseconds in [0, 100000]");
    }
    t.spin = std::chrono::microseconds(us);
  }
  return t;
}

Lockstep::Lockstep(Waker& waker, const ShutdownSignal& shutdown, RunControl& control, HeartbeatPublisher& heartbeat,
                   Role role, LockstepTuning tuning)
    : waker_(waker), shutdown_(shutdown), control_(control), heartbeat_(heartbeat), role_(role), tuning_(tuning) {}

bool Lockstep::await_start(const std::function<std::string()>& missing, std::chrono::nanoseconds timeout) {
  using namespace std::chrono_literals;
  const auto t0 = std::chrono::steady_clock::now();
  while (!ended() && !control_.started()) {
    if (std::chrono::steady_clock::now() - t0 >= timeout) {
      return false;
    }
    const std::string m = missing();
    heartbeat_.set_state(m.empty() ? msg::PROC_READY : msg::PROC_STARTING, m.empty() ? "" : "waiting for" + m);
    heartbeat_.tick(0, 0, 0, 0);
    waker_.wait_for(
        [&] {
          control_.poll();
          return ended() || control_.started();
        },
        100ms);
  }
  return !ended() && control_.started();
}

bool Lockstep::finished(std::int64_t done_ns) {
  if (shutdown_.requested()) {
    return true;
  }
  if (!control_.stop_requested()) {
    return false;
  }
  const std::optional<std::int64_t> at = control_.stop_at_ns();
  if (!at || done_ns >= *at) {
    return true;
  }
  const auto now = std::chrono::steady_clock::now();
  if (!stop_seen_) {
    stop_seen_ = now;
  }
  if (now - *stop_seen_ >= tuning_.drain_timeout) {
    spdlog::error("leaving {:.1f} s after STOP with inputs processed to t = {} ns of the run's {} ns",
                  std::chrono::duration<double>(tuning_.drain_timeout).count(), done_ns, *at);
    drain_timed_out_ = true;
    return true;
  }
  return false;
}

int Lockstep::exit_code(const std::string& unacknowledged) const {
  if (!unacknowledged.empty()) {
    spdlog::error("{}: not every sample was acknowledged by every reader (the recording may lack the last ones)",
                  unacknowledged);
  }
  return unacknowledged.empty() && !drain_timed_out_ ? kExitOk : kExitServiceFailed;
}

}  // namespace lunar::dds

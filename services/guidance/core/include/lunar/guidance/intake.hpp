#pragma once
/// The sensor intake's rule: what a guidance cycle does with the sample at the head of a sensor's
/// queue. Queues are in arrival order, so one sample that can never be taken (stamped far in the
/// future by a faulty writer, or a replay of an old one) must not stay at the head: it would hold
/// every sample behind it, and lockstep would wait for them forever. Pure, allocation-free (the
/// board build uses it too).

#include <cstdint>

namespace lunar::guidance {

/// How far ahead of the cycle being assembled a sample may be stamped and still wait for its own
/// cycle: 1 s of sim time, fifty guidance cycles. In lockstep the sensors run at most a bus step
/// ahead of the flight computer; in real time a flight computer a second behind its sensors has
/// failed anyway.
inline constexpr std::int64_t kMaxSampleLeadNs = 1'000'000'000;

enum class SampleIntake {
  kTake,          ///< stamped up to the cycle's time: into this cycle
  kLater,         ///< stamped after it, within kMaxSampleLeadNs: waits at the head for its cycle
  kRejectFuture,  ///< stamped beyond the lead: taken off the queue, rejected and counted
  kRejectStale,   ///< not after the newest sample taken (a repeat, out of order) or before 0: the same
};

/// newest_taken_ns: the stamp of the newest sample of that sensor taken into a cycle, -1 for none.
constexpr SampleIntake classify_sample(std::int64_t t_sample_ns, std::int64_t t_cycle_ns,
                                       std::int64_t newest_taken_ns) noexcept {
  if (t_sample_ns < 0 || t_sample_ns <= newest_taken_ns) {
    return SampleIntake::kRejectStale;
  }
  if (t_sample_ns <= t_cycle_ns) {
    return SampleIntake::kTake;
  }
  // t_sample_ns - t_cycle_ns > 0 here; no overflow for any t_cycle_ns >= 0
  return t_sample_ns - t_cycle_ns <= kMaxSampleLeadNs ? SampleIntake::kLater : SampleIntake::kRejectFuture;
}

}  // namespace lunar::guidance

#include "lunar/imu/resume.hpp"

namespace lunar::imu {

void ResumeIntake::offer(std::uint32_t seq, const TruthInput& truth, bool replayed) {
  if (!first_ && replayed) {
    first_ = seq;
    next_ = seq;
    // Live samples that came before the replay: those before its start are not answered (the
    // killed emulator answered them, or they precede the flight computer's last command).
    for (auto it = held_.begin(); it != held_.end() && it->first < seq;) {
      it = held_.erase(it);
      ++duplicates_;
    }
  }
  if (first_ && seq < next_) {
    ++duplicates_;
    return;
  }
  if (held_.count(seq) != 0) {
    ++duplicates_;
    return;
  }
  if (held_.size() >= capacity_) {
    ++overflows_;
    return;
  }
  held_.emplace(seq, truth);
}

std::optional<std::pair<std::uint32_t, TruthInput>> ResumeIntake::next() {
  if (!open_ || !first_) {
    return std::nullopt;
  }
  const auto it = held_.find(next_);
  if (it == held_.end()) {
    return std::nullopt;
  }
  std::pair<std::uint32_t, TruthInput> t{next_, it->second};
  held_.erase(it);
  ++next_;
  ++answered_;
  return t;
}

}  // namespace lunar::imu

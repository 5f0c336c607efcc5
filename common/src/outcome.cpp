#include "lunar/common/outcome.hpp"

#include <cmath>
#include <limits>

namespace lunar {

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::kLanded:
      return "landed";
    case Verdict::kCrashed:
      return "crashed";
    case Verdict::kNoTouchdown:
      return "no_touchdown";
    case Verdict::kAborted:
      return "aborted";
    case Verdict::kFailed:
      return "failed";
  }
  return "failed";
}

Verdict judge(const Touchdown& td, const CrashConfig& crash) {
  if (td.reason != EndReason::kContact) {
    return Verdict::kNoTouchdown;
  }
  const bool survived = std::fabs(td.vertical_speed_mps) <= crash.vertical_speed_mps &&
                        td.horizontal_speed_mps <= crash.horizontal_speed_mps && td.tilt_deg <= crash.tilt_deg;
  return survived ? Verdict::kLanded : Verdict::kCrashed;
}

std::vector<LimitResult> check_limits(const Touchdown* td, const LimitsConfig& limits) {
  std::vector<LimitResult> out;
  const bool contact = td != nullptr && td->reason == EndReason::kContact;
  const auto add = [&](const char* name, const std::optional<double>& limit, double value) {
    if (!limit) {
      return;
    }
    const double v = contact ? value : std::numeric_limits<double>::quiet_NaN();
    out.push_back({name, *limit, v, contact && std::fabs(v) <= *limit});
  };
  add("vertical_speed_mps", limits.vertical_speed_mps, contact ? td->vertical_speed_mps : 0.0);
  add("horizontal_speed_mps", limits.horizontal_speed_mps, contact ? td->horizontal_speed_mps : 0.0);
  add("tilt_deg", limits.tilt_deg, contact ? td->tilt_deg : 0.0);
  add("miss_distance_m", limits.miss_distance_m, contact ? td->miss_distance_m : 0.0);
  return out;
}

}  // namespace lunar

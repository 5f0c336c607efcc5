#pragma once
/// How a run ended and how it is judged: the touchdown record, the verdict and the limits.
/// Pure functions, shared by the plant (which measures), the bench (which judges) and tests.

#include <string>
#include <vector>

#include "lunar/common/scenario.hpp"

namespace lunar {

/// What ended the run, as the plant saw it.
enum class EndReason { kContact, kTimeLimit, kPropellantExhausted };

/// Touchdown record (speeds relative to the surface).
struct Touchdown {
  EndReason reason = EndReason::kContact;
  bool propellant_exhausted = false;
  double vertical_speed_mps = 0.0;  ///< downward positive
  double horizontal_speed_mps = 0.0;
  double tilt_deg = 0.0;
  double miss_distance_m = 0.0;
  double downrange_error_m = 0.0;
  double crossrange_error_m = 0.0;
  double propellant_used_kg = 0.0;
  double propellant_left_kg = 0.0;
  double time_s = 0.0;
  double altitude_m = 0.0;
};

/// Verdict words of the JSON summary.
enum class Verdict { kLanded, kCrashed, kNoTouchdown, kAborted, kFailed };

/// "landed", "crashed", "no_touchdown", "aborted", "failed".
const char* verdict_name(Verdict v);

/// One scenario limit and whether the run met it.
struct LimitResult {
  std::string name;  ///< e.g. "vertical_speed_mps"
  double limit = 0.0;
  double value = 0.0;
  bool pass = false;
};

/// Landed or crashed (against the vehicle's crash envelope), or no touchdown.
Verdict judge(const Touchdown& td, const CrashConfig& crash);

/// Every limit the scenario sets, checked against the touchdown; with no touchdown every limit
/// fails (value NaN).
std::vector<LimitResult> check_limits(const Touchdown* td, const LimitsConfig& limits);

}  // namespace lunar

#pragma once
/// The reference trajectory the console overlays on the flown one: the seed paper's gravity turn
/// (lunar::descent's numerical solution, Eqs. (1)-(6)) from the navigated state at the entry into
/// BRAKING and the thrust/mass guidance commands there, laid back into MCI along the great circle
/// of the horizontal velocity and turned with the Moon. Pure: no DDS, no clock.

#include <cstdint>
#include <string>
#include <vector>

#include "lunar/common/geometry.hpp"
#include "lunar/common/moon.hpp"

namespace lunar::monitor {

/// Where the turn starts: a state (MCI) at a sim time, and the thrust/mass it is flown at.
struct ReferenceStart {
  std::int64_t t_ns = 0;
  Vec3 r_I_m = Vec3::Zero();
  Vec3 v_I_mps = Vec3::Zero();  ///< inertial; the turn is flown relative to the surface
  double N_mps2 = 0.0;          ///< thrust/mass (the paper's N)
};

/// One point of the turn.
struct ReferencePoint {
  double t_s = 0.0;          ///< since the start
  double downrange_m = 0.0;  ///< along the surface from the start point
  double altitude_m = 0.0;
  double speed_mps = 0.0;  ///< relative to the surface
  double alpha_deg = 0.0;  ///< velocity pitch from the local vertical
  Vec3 r_I_m = Vec3::Zero();
};

struct ReferenceTrajectory {
  bool ok = false;
  std::string error;  ///< why there is none (the quantity, its value and the bound), when !ok
  ReferenceStart start;
  double alpha0_deg = 0.0;
  double u0_mps = 0.0;
  double y0_m = 0.0;
  double g_mps2 = 0.0;
  std::vector<ReferencePoint> points;  ///< from the start, alpha decreasing, to the turn's end
};

/// The turn from start, sampled every alpha_step_deg of pitch (and at its end: the vertical
/// limit, or the surface if it reaches it first).
ReferenceTrajectory solve_reference(const MoonModel& moon, const ReferenceStart& start, double alpha_step_deg = 0.5);

/// The trajectory as the JSON message of the monitor's reference channel (kReferenceSchema).
std::string reference_json(const ReferenceTrajectory& ref, const std::string& reason);

/// Topic, schema name and JSON Schema of that channel.
inline constexpr const char* kReferenceTopic = "lunar/monitor/ReferenceTrajectory";
inline constexpr const char* kReferenceSchemaName = "lunar.monitor.ReferenceTrajectory";
extern const char* const kReferenceSchema;

}  // namespace lunar::monitor

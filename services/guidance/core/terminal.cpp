#include "lunar/guidance/terminal.hpp"

#include <algorithm>
#include <cmath>

#include "lunar/common/constants.hpp"
#include "lunar/common/time.hpp"

namespace lunar::guidance {
namespace {

/// The tilt limit in the last metres [deg] ...
constexpr double kFinalTiltLimit_deg = 3.0;
/// ... below this altitude [m], widening to max_tilt_deg ...
constexpr double kTiltBlendStart_m = 5.0;
/// ... over this height above it [m].
constexpr double kTiltBlendHeight_m = 45.0;
/// Damping ratio of the horizontal position loop [-].
constexpr double kPositionDamping = 0.9;
/// The speed toward the site is capped so that this fraction of the tilt-limited horizontal
/// acceleration stops it in the distance left [-].
constexpr double kStoppingAccelFraction = 0.5;
/// The hover holds while the horizontal speed exceeds this [m/s].
constexpr double kHoverSpeedThreshold_mps = 0.3;
/// Divert arrival time: the capped speed counts as at least this [m/s] ...
constexpr double kMinDivertSpeed_mps = 0.5;
/// ... and the time at least this [s].
constexpr double kMinArrivalTime_s = 1.0;

}  // namespace

TerminalState enter_terminal(const Frame& f, const Eigen::Matrix3d& P_r_m2, const GuidanceConfig& g) noexcept {
  // With the horizontal position unobservable (no terrain-relative sensor) its uncertainty is
  // kilometres, a divert toward the site would chase the estimate's corrections, and the
  // terminal phase nulls the horizontal velocity instead.
  const double var_h = P_r_m2.trace() - f.up.dot(P_r_m2 * f.up);  // the horizontal part
  TerminalState s;
  s.pinpoint = std::sqrt(std::max(var_h, 0.0)) <= g.pinpoint_sigma_m;
  return s;
}

std::optional<Site> limit_divert(const Frame& f, const MoonModel& moon, const Site& site, double max_divert_m,
                                 std::int64_t t_ns) noexcept {
  // Its propellant is for a vertical descent and a short divert; the miss is still measured from
  // the site.
  const Vec3 site_now = moon.surface_unit_I(site.lat_deg, site.lon_deg, t_ns);
  const double dist = moon.surface_range_m(f.up, site_now);
  if (dist <= max_divert_m) {
    return std::nullopt;
  }
  Vec3 toward = site_now - site_now.dot(f.up) * f.up;
  toward = toward.norm() > 1e-12 ? Vec3(toward.normalized()) : Vec3::Zero();
  const double k = max_divert_m / moon.radius_m();
  const Vec3 aim = (f.up * std::cos(k) + toward * std::sin(k)).normalized();
  Site s;
  s.lat_deg = std::asin(std::clamp(aim.z(), -1.0, 1.0)) * kRadToDeg;
  s.lon_deg = (std::atan2(aim.y(), aim.x()) - moon.omega_I().z() * ns_to_s(t_ns)) * kRadToDeg;
  return s;
}

PhaseResult terminal_descent(const Frame& f, const GuidanceConfig& g, double radius_m, const TerminalState& s,
                             const CommandBuilder& engine) noexcept {
  const double h = std::max(f.altitude, 0.0);
  // Tilt limit: max_tilt_deg down to 3 deg in the last 5 m.
  const double blend = std::clamp((h - kTiltBlendStart_m) / kTiltBlendHeight_m, 0.0, 1.0);
  const double tilt = (kFinalTiltLimit_deg + (g.max_tilt_deg - kFinalTiltLimit_deg) * blend) * kDegToRad;
  // Horizontal: over the site. A velocity command toward it (the position loop, bandwidth w),
  // limited so that the tilt-limited acceleration can always stop in the distance left (no
  // overshoot when saturated), tracked by the velocity loop (gain 2 zeta w, zeta 0.9).
  const Vec3 S = radius_m * f.site;
  Vec3 e = f.r_I_m - S;
  e -= e.dot(f.up) * f.up;
  if (!s.pinpoint) {
    e.setZero();  // the horizontal velocity nulled, wherever that is
  }
  const double w = g.position_bandwidth_radps;
  const double kv = 2.0 * kPositionDamping * w;
  const double a_h_lim = f.gravity * std::tan(tilt);
  const double dist = e.norm();
  const double v_cap = std::sqrt(2.0 * kStoppingAccelFraction * a_h_lim * dist);
  Vec3 v_h_ref = -(w / (2.0 * kPositionDamping)) * e;
  if (v_h_ref.norm() > v_cap) {
    v_h_ref *= v_cap / v_h_ref.norm();
  }
  const Vec3 a_h = kv * (v_h_ref - f.v_h);
  // Vertical: the profile v_down = sqrt(v_td^2 + 2 a h), capped; hover below the hold altitude
  // until over the site.
  // Below terminal_constant_rate_altitude_m the rate is held at the touchdown speed.
  const double h_profile = std::max(h - g.terminal_constant_rate_altitude_m, 0.0);
  const double v_profile =
      std::sqrt(g.touchdown_speed_mps * g.touchdown_speed_mps + 2.0 * g.terminal_decel_mps2 * h_profile);
  double v_ref = std::min(v_profile, g.terminal_max_descent_mps);
  // The profile's own deceleration as it is flown: d(v_profile)/dt = -a v_down / v_profile. The
  // full a only at the profile's speed; none when not descending. (A constant a_ff balanced the
  // velocity loop short of the profile: where velocity_gain * v_profile = a the lander hovered
  // for good, 3.9 m up in a smoke-campaign run.)
  double a_ff = v_profile < g.terminal_max_descent_mps && h_profile > 0.0
                    ? g.terminal_decel_mps2 * std::clamp(f.v_down / v_profile, 0.0, 1.0)
                    : 0.0;
  // A long divert is flown while descending, where the tilt limit is wide, not in the hover:
  // descend no faster than reaching the hold altitude when over the site allows.
  const double t_arrive = 2.0 * dist / std::max(v_cap, kMinDivertSpeed_mps);
  const double v_divert = std::max(h - g.hold_altitude_m, 0.0) / std::max(t_arrive, kMinArrivalTime_s);
  if (dist > g.hold_radius_m && v_divert < v_ref) {
    v_ref = v_divert;
    a_ff = 0.0;
  }
  PhaseResult out;
  const bool hold = h < g.hold_altitude_m && (dist > g.hold_radius_m || f.v_h.norm() > kHoverSpeedThreshold_mps);
  if (hold) {
    v_ref = 0.0;
    a_ff = 0.0;
    out.message = s.pinpoint ? "terminal: hover, translating over the site" : "terminal: hover, nulling the velocity";
  } else {
    out.message =
        s.pinpoint ? "terminal: vertical descent" : "terminal: vertical descent, velocity nulled (no pinpoint)";
  }
  double a_up = f.gravity + a_ff - g.velocity_gain_per_s * (v_ref - f.v_down);
  a_up = std::clamp(a_up, f.a_min, f.a_max);
  out.command = engine.thrust(a_up * f.up + a_h, f, tilt);
  return out;
}

}  // namespace lunar::guidance

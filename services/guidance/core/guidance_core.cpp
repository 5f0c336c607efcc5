#include "lunar/guidance/guidance_core.hpp"

#include <algorithm>
#include <cmath>

#include "lunar/common/constants.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/common/time.hpp"

namespace lunar::guidance {

void Config::validate() const {
  if (scenario.rates.guidance_period_ns % scenario.rates.imu_period_ns != 0) {
    throw ConfigError(scenario.file + ": rates.guidance_hz: period must be a multiple of the IMU period");
  }
}

GuidanceCore::GuidanceCore(const Config& cfg) : cfg_(cfg), moon_(cfg.scenario.moon) {
  cfg_.validate();
  reset(0);
}

void GuidanceCore::reset(std::int64_t t0_ns) {
  const VehicleState s0 = initial_state(cfg_.scenario);  // the handover state (exact: ideal)
  nav_ = Nav{};
  nav_.r_I_m = s0.r_I_m;
  nav_.v_I_mps = s0.v_I_mps;
  nav_.q_IB = s0.q_IB;
  nav_.mass_kg = s0.mass_kg;
  nav_.altitude_m = moon_.altitude_m(s0.r_I_m);
  status_ = Status{};
  contact_ = false;
  nav_t_ns_ = t0_ns;
  last_step_ns_ = t0_ns;
  last_thrust_N_ = 0.0;
}

void GuidanceCore::propagate(const ImuInput& s) noexcept {
  const double dt = ns_to_s(s.interval_ns);
  const Vec3 dv_I = nav_.q_IB * s.dv_B_mps;  // increments are in the body frame at interval start
  nav_.q_IB = (nav_.q_IB * quat_from_rotvec(s.dtheta_B_rad)).normalized();
  const Vec3 r0 = nav_.r_I_m;
  const Vec3 v0 = nav_.v_I_mps;
  const Vec3 g0 = moon_.gravity_I(r0);
  const Vec3 r_pred = r0 + v0 * dt + 0.5 * (dv_I + g0 * dt) * dt;
  const Vec3 g1 = moon_.gravity_I(r_pred);
  nav_.v_I_mps = v0 + dv_I + 0.5 * (g0 + g1) * dt;
  nav_.r_I_m = r0 + 0.5 * (v0 + nav_.v_I_mps) * dt;
  nav_t_ns_ = s.t_ns;
}

Command GuidanceCore::steer(std::int64_t t_ns, const Vec3& v_rel, const Vec3& up, double altitude) noexcept {
  const auto& g = cfg_.scenario.guidance;
  const auto& veh = cfg_.scenario.vehicle;
  const double speed = v_rel.norm();
  const double gravity = moon_.gravity_I(nav_.r_I_m).norm();
  const double a_max = veh.max_thrust_N * veh.throttle_max / std::max(nav_.mass_kg, 1.0);
  const double v_down = -v_rel.dot(up);
  Command c;
  c.u_thrust_I = speed > 1e-6 ? Vec3(-v_rel / speed) : up;

  if (status_.phase == Phase::kCoast && ns_to_s(t_ns) >= g.ignition_time_s) {
    status_.phase = Phase::kBraking;
  }
  if (status_.phase == Phase::kBraking) {
    const bool slow = speed < g.terminal_speed_mps;
    // Safety net: switch early when the vertical speed could no longer be stopped in time.
    const bool must_stop = v_down > 0.0 && a_max > gravity &&
                           altitude < 1.5 * v_down * v_down / (2.0 * (a_max - gravity));
    if (slow || must_stop) {
      status_.phase = Phase::kTerminal;
    }
  }
  if (status_.phase == Phase::kTerminal && (altitude <= 0.2 || contact_)) {
    status_.phase = Phase::kTouchdown;  // engine cut on the contact signal (or 0.2 m navigated)
  }

  switch (status_.phase) {
    case Phase::kBraking: {
      c.engine_on = true;
      c.throttle = g.braking_thrust_to_mass_mps2 * nav_.mass_kg / veh.max_thrust_N;
      status_.message = "braking: gravity turn";
      break;
    }
    case Phase::kTerminal: {
      // Vertical channel: track v_down = sqrt(v_td^2 + 2 a h), its deceleration fed forward,
      // gravity compensated. Horizontal channel: null the surface-relative horizontal velocity,
      // the tilt it asks for limited to kMaxTiltRad. No dither at the throttle floor: the vertical
      // demand is clamped at what the engine's minimum thrust gives.
      constexpr double kMaxTiltRad = 0.5;  // about 29 deg
      const double h = std::max(altitude, 0.0);
      const double v_ref_down = std::sqrt(g.touchdown_speed_mps * g.touchdown_speed_mps + 2.0 * g.terminal_decel_mps2 * h);
      const double a_min = veh.max_thrust_N * veh.throttle_min / nav_.mass_kg;
      double a_up = gravity + g.terminal_decel_mps2 - g.velocity_gain_per_s * (v_ref_down - v_down);
      a_up = std::clamp(a_up, a_min, a_max);
      const Vec3 v_h = v_rel + v_down * up;  // v_rel = v_h - v_down up
      Vec3 a_h = -g.velocity_gain_per_s * v_h;
      const double a_h_max = a_up * std::tan(kMaxTiltRad);
      if (a_h.norm() > a_h_max) {
        a_h *= a_h_max / a_h.norm();
      }
      const Vec3 a_cmd = a_up * up + a_h;
      c.u_thrust_I = a_cmd.normalized();
      c.engine_on = true;
      c.throttle = a_cmd.norm() * nav_.mass_kg / veh.max_thrust_N;
      status_.message = "terminal: vertical descent";
      break;
    }
    case Phase::kTouchdown:
      c.engine_on = false;
      c.u_thrust_I = up;
      status_.message = "touchdown: engine cut";
      break;
    default:
      c.engine_on = false;
      status_.message = "coast";
      break;
  }
  if (c.engine_on) {
    c.throttle = std::clamp(c.throttle, veh.throttle_min, veh.throttle_max);
  } else {
    c.throttle = 0.0;
  }
  return c;
}

Outputs GuidanceCore::step(std::int64_t t_ns, const Inputs& in) noexcept {
  // Mass: the rocket equation with the thrust commanded over the last cycle.
  const auto& veh = cfg_.scenario.vehicle;
  nav_.mass_kg -= last_thrust_N_ * ns_to_s(t_ns - last_step_ns_) / (veh.isp_s * kG0_mps2);
  nav_.mass_kg = std::max(nav_.mass_kg, veh.dry_mass_kg);
  last_step_ns_ = t_ns;

  const std::size_t n = std::min(in.imu_count, kMaxImuPerCycle);
  for (std::size_t i = 0; i < n; ++i) {
    const ImuInput& s = in.imu[i];
    if (!s.dv_B_mps.allFinite() || !s.dtheta_B_rad.allFinite() || s.interval_ns <= 0 || s.t_ns <= nav_t_ns_) {
      ++status_.rejected_samples;
      continue;
    }
    if ((s.status & 1U) == 0U) {  // not VALID (dropout): no increments for that interval
      ++status_.imu_gaps;
      continue;
    }
    if (s.t_ns - s.interval_ns != nav_t_ns_) {
      ++status_.imu_gaps;  // a missed interval: propagate across it with this sample's increments
    }
    propagate(s);
  }
  if (in.altimeter && !std::isfinite(in.altimeter->range_m)) {
    ++status_.rejected_samples;
  }
  if (in.altimeter && in.altimeter->contact) {
    contact_ = true;
  }
  if (in.velocimeter && !in.velocimeter->v_rel_B_mps.allFinite()) {
    ++status_.rejected_samples;
  }

  nav_.altitude_m = moon_.altitude_m(nav_.r_I_m);
  const Vec3 up = nav_.r_I_m.normalized();
  const Vec3 v_rel = moon_.v_rel_I(nav_.r_I_m, nav_.v_I_mps);
  const double speed = v_rel.norm();

  Outputs out;
  out.command = steer(t_ns, v_rel, up, nav_.altitude_m);
  last_thrust_N_ = out.command.engine_on ? out.command.throttle * veh.max_thrust_N : 0.0;

  status_.altitude_m = nav_.altitude_m;
  status_.speed_mps = speed;
  status_.alpha_deg = speed > 1e-9 ? std::acos(std::clamp(-v_rel.dot(up) / speed, -1.0, 1.0)) * kRadToDeg : 0.0;
  status_.thrust_to_mass_mps2 = last_thrust_N_ / nav_.mass_kg;
  const Vec3 site = moon_.surface_unit_I(cfg_.scenario.site.lat_deg, cfg_.scenario.site.lon_deg, t_ns);
  status_.range_to_site_m = moon_.radius_m() * std::atan2(up.cross(site).norm(), up.dot(site));
  out.nav = nav_;
  out.status = status_;
  return out;
}

}  // namespace lunar::guidance

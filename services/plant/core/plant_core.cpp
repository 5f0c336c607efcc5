#include "lunar/plant/plant_core.hpp"

#include <algorithm>
#include <cmath>

#include "lunar/common/constants.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/common/time.hpp"

namespace lunar::plant {

void Config::validate() const {
  const auto& r = scenario.rates;
  if (r.plant_substep_ns <= 0 || r.bus_step_ns % r.plant_substep_ns != 0) {
    throw ConfigError(scenario.file + ": rates.plant_hz: substep must divide the bus step");
  }
}

PlantCore::PlantCore(const Config& cfg) : cfg_(cfg), moon_(cfg.scenario.moon) {
  cfg_.validate();
  reset(0);
}

void PlantCore::reset(std::int64_t t0_ns) {
  const VehicleState s0 = initial_state(cfg_.scenario);
  truth_ = Truth{};
  truth_.t_ns = t0_ns;
  truth_.interval_start_ns = t0_ns;
  truth_.r_I_m = s0.r_I_m;
  truth_.v_I_mps = s0.v_I_mps;
  truth_.q_IB = s0.q_IB;
  truth_.mass_kg = s0.mass_kg;
  truth_.propellant_kg = cfg_.scenario.vehicle.propellant_kg;
  truth_.altitude_m = moon_.altitude_m(s0.r_I_m);
  truth_.v_rel_I_mps = moon_.v_rel_I(s0.r_I_m, s0.v_I_mps);
  last_cmd_ = Command{};
  last_cmd_.u_thrust_I = s0.q_IB * Vec3::UnitX();
  end_.reset();
  counters_ = Counters{};
  w_I_.setZero();
  propellant_exhausted_ = false;
}

Command PlantCore::sanitize(const Command& cmd) {
  if (!std::isfinite(cmd.throttle) || !cmd.u_thrust_I.allFinite() || cmd.u_thrust_I.norm() < 1e-9) {
    ++counters_.rejected_commands;
    return last_cmd_;
  }
  Command c = cmd;
  c.u_thrust_I.normalize();
  if (c.engine_on) {
    const auto& v = cfg_.scenario.vehicle;
    if (c.throttle < v.throttle_min || c.throttle > v.throttle_max) {
      ++counters_.throttle_limited;  // the engine cannot do it: it runs at its nearest limit
      c.throttle = std::clamp(c.throttle, v.throttle_min, v.throttle_max);
    }
  } else {
    c.throttle = 0.0;
  }
  last_cmd_ = c;
  return c;
}

namespace {

/// Translational state integrated by RK4 within one substep.
struct State {
  Vec3 r;
  Vec3 v;
  double m;
  Vec3 w;  ///< integral of thrust acceleration (what an ideal accelerometer senses), MCI
};

}  // namespace

void PlantCore::substep(double h_s, const Vec3& omega_B, double thrust_N) {
  const Quat q0 = truth_.q_IB;
  const double mdot = thrust_N / (cfg_.scenario.vehicle.isp_s * kG0_mps2);
  // Attitude within the substep: q(s) = q0 * exp(omega_B s / 2), exact for a constant rate.
  const auto thrust_dir = [&](double s) { return (q0 * quat_from_rotvec(omega_B * s)) * Vec3::UnitX(); };
  const auto f = [&](const State& x, double s) {
    const Vec3 a_thrust = thrust_N > 0.0 ? Vec3(thrust_dir(s) * (thrust_N / x.m)) : Vec3::Zero();
    return State{x.v, moon_.gravity_I(x.r) + a_thrust, -mdot, a_thrust};
  };
  const auto add = [](const State& x, const State& k, double c) {
    return State{x.r + c * k.r, x.v + c * k.v, x.m + c * k.m, x.w + c * k.w};
  };
  const State x0{truth_.r_I_m, truth_.v_I_mps, truth_.mass_kg, w_I_};
  const State k1 = f(x0, 0.0);
  const State k2 = f(add(x0, k1, 0.5 * h_s), 0.5 * h_s);
  const State k3 = f(add(x0, k2, 0.5 * h_s), 0.5 * h_s);
  const State k4 = f(add(x0, k3, h_s), h_s);
  truth_.r_I_m = x0.r + (h_s / 6.0) * (k1.r + 2.0 * k2.r + 2.0 * k3.r + k4.r);
  truth_.v_I_mps = x0.v + (h_s / 6.0) * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v);
  truth_.mass_kg = x0.m - mdot * h_s;
  w_I_ = x0.w + (h_s / 6.0) * (k1.w + 2.0 * k2.w + 2.0 * k3.w + k4.w);
  truth_.q_IB = (q0 * quat_from_rotvec(omega_B * h_s)).normalized();
  truth_.propellant_kg = std::max(0.0, truth_.propellant_kg - mdot * h_s);
}

const Truth& PlantCore::step(std::int64_t t_next_ns, const Command& cmd_in) {
  const std::int64_t t0 = truth_.t_ns;
  LUNAR_ASSERT(t_next_ns > t0);
  const std::int64_t sub_ns = cfg_.scenario.rates.plant_substep_ns;
  LUNAR_ASSERT((t_next_ns - t0) % sub_ns == 0);
  const Command cmd = sanitize(cmd_in);
  truth_.interval_start_ns = t0;
  if (end_) {
    truth_.t_ns = t_next_ns;
    truth_.dv_B_mps.setZero();
    truth_.dtheta_B_rad.setZero();
    truth_.omega_B_radps.setZero();
    return truth_;
  }
  const auto& veh = cfg_.scenario.vehicle;
  const Quat q_start = truth_.q_IB;
  const Vec3 w_start = w_I_;
  const double h = ns_to_s(sub_ns);
  const double max_rate = veh.max_slew_rate_dps * kDegToRad;
  for (std::int64_t t = t0; t < t_next_ns; t += sub_ns) {
    // Attitude: slew the thrust axis toward the commanded direction, rate limited.
    const Vec3 x_B_I = truth_.q_IB * Vec3::UnitX();
    const Vec3 axis = x_B_I.cross(cmd.u_thrust_I);
    const double angle = std::atan2(axis.norm(), x_B_I.dot(cmd.u_thrust_I));
    Vec3 omega_I = Vec3::Zero();
    if (angle > 1e-12) {
      const double rate = std::min(max_rate, angle / veh.slew_time_constant_s);
      omega_I = axis.normalized() * rate;
    }
    const Vec3 omega_B = truth_.q_IB.conjugate() * omega_I;
    // Engine: throttle within range while propellant lasts; the last drop burns out mid-substep.
    double thrust = cmd.engine_on ? cmd.throttle * veh.max_thrust_N : 0.0;
    const double mdot = thrust / (veh.isp_s * kG0_mps2);
    if (thrust > 0.0 && truth_.propellant_kg <= mdot * h) {
      thrust = truth_.propellant_kg * veh.isp_s * kG0_mps2 / h;
      propellant_exhausted_ = true;
    }
    if (truth_.propellant_kg <= 0.0) {
      thrust = 0.0;
    }
    const Vec3 r_prev = truth_.r_I_m;
    const Vec3 v_prev = truth_.v_I_mps;
    const double alt_prev = moon_.altitude_m(r_prev);
    substep(h, omega_B, thrust);
    truth_.omega_B_radps = omega_B;
    truth_.thrust_N = thrust;
    truth_.engine_on = thrust > 0.0;
    if (moon_.altitude_m(truth_.r_I_m) <= 0.0) {
      finish_contact(r_prev, v_prev, alt_prev, t, t + sub_ns);
      break;
    }
  }
  truth_.t_ns = t_next_ns;
  truth_.altitude_m = moon_.altitude_m(truth_.r_I_m);
  truth_.v_rel_I_mps = moon_.v_rel_I(truth_.r_I_m, truth_.v_I_mps);
  truth_.dv_B_mps = q_start.conjugate() * (w_I_ - w_start);
  truth_.dtheta_B_rad = rotvec_from_quat(q_start.conjugate() * truth_.q_IB);
  if (!end_ && t_next_ns >= cfg_.scenario.duration_ns) {
    finish_time_limit();
  }
  return truth_;
}

void PlantCore::finish_contact(const Vec3& r_prev, const Vec3& v_prev, double alt_prev,
                               std::int64_t t_prev_ns, std::int64_t t_ns) {
  // Contact inside the last substep: interpolate linearly to the instant altitude was 0.
  const double alt_now = moon_.altitude_m(truth_.r_I_m);
  const double frac = alt_prev > alt_now ? std::clamp(alt_prev / (alt_prev - alt_now), 0.0, 1.0) : 1.0;
  const Vec3 r_c = r_prev + frac * (truth_.r_I_m - r_prev);
  const Vec3 v_c = v_prev + frac * (truth_.v_I_mps - v_prev);
  const auto t_c_ns = t_prev_ns + static_cast<std::int64_t>(std::llround(frac * static_cast<double>(t_ns - t_prev_ns)));
  const Vec3 up = r_c.normalized();
  const Vec3 v_rel = moon_.v_rel_I(r_c, v_c);
  Touchdown td;
  td.reason = EndReason::kContact;
  td.propellant_exhausted = propellant_exhausted_;
  td.vertical_speed_mps = -v_rel.dot(up);
  td.horizontal_speed_mps = (v_rel - v_rel.dot(up) * up).norm();
  const Vec3 x_B = truth_.q_IB * Vec3::UnitX();
  td.tilt_deg = std::atan2(x_B.cross(up).norm(), x_B.dot(up)) * kRadToDeg;
  const SiteError e = site_error(moon_, cfg_.scenario, r_c, t_c_ns);
  td.miss_distance_m = e.miss_distance_m;
  td.downrange_error_m = e.downrange_m;
  td.crossrange_error_m = e.crossrange_m;
  td.propellant_used_kg = cfg_.scenario.vehicle.propellant_kg - truth_.propellant_kg;
  td.propellant_left_kg = truth_.propellant_kg;
  td.time_s = ns_to_s(t_c_ns);
  td.altitude_m = 0.0;
  // The vehicle rests on the surface from here on.
  truth_.r_I_m = up * moon_.radius_m();
  truth_.v_I_mps = moon_.omega_I().cross(truth_.r_I_m);
  truth_.contact = true;
  truth_.thrust_N = 0.0;
  truth_.engine_on = false;
  end_ = td;
}

void PlantCore::finish_time_limit() {
  Touchdown td;
  td.reason = EndReason::kTimeLimit;
  td.propellant_exhausted = propellant_exhausted_;
  const Vec3 up = truth_.r_I_m.normalized();
  const Vec3 v_rel = truth_.v_rel_I_mps;
  td.vertical_speed_mps = -v_rel.dot(up);
  td.horizontal_speed_mps = (v_rel - v_rel.dot(up) * up).norm();
  const SiteError e = site_error(moon_, cfg_.scenario, truth_.r_I_m, truth_.t_ns);
  td.miss_distance_m = e.miss_distance_m;
  td.downrange_error_m = e.downrange_m;
  td.crossrange_error_m = e.crossrange_m;
  td.propellant_used_kg = cfg_.scenario.vehicle.propellant_kg - truth_.propellant_kg;
  td.propellant_left_kg = truth_.propellant_kg;
  td.time_s = ns_to_s(truth_.t_ns);
  td.altitude_m = truth_.altitude_m;
  end_ = td;
}

}  // namespace lunar::plant

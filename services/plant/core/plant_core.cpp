#include "lunar/plant/plant_core.hpp"

#include <algorithm>
#include <cmath>

#include "lunar/common/applied.hpp"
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
  omega_I_.setZero();
  propellant_exhausted_ = false;
  initial_ = truth_;
}

Command PlantCore::sanitize(const Command& cmd) {
  const bool by_accel = cmd.mode != ThrustMode::kThrottle;
  if (!std::isfinite(cmd.throttle) || !std::isfinite(cmd.thrust_to_mass_mps2) || cmd.thrust_to_mass_mps2 < 0.0 ||
      !cmd.u_thrust_I.allFinite() || (cmd.mode != ThrustMode::kGravityTurn && cmd.u_thrust_I.norm() < 1e-9)) {
    ++counters_.rejected_commands;
    return last_cmd_;
  }
  Command c = cmd;
  if (c.u_thrust_I.norm() >= 1e-9) {
    c.u_thrust_I.normalize();
  } else {
    c.u_thrust_I = last_cmd_.u_thrust_I;
  }
  if (!c.engine_on) {
    c.throttle = 0.0;
    c.thrust_to_mass_mps2 = 0.0;
  } else if (!by_accel) {
    c.throttle = engine_throttle(c.throttle);
  }
  last_cmd_ = c;
  return c;
}

double PlantCore::engine_throttle(double throttle) {
  const auto& v = cfg_.scenario.vehicle;
  if (throttle < v.throttle_min || throttle > v.throttle_max) {
    ++counters_.throttle_limited;  // the engine cannot do it: it runs at its nearest limit
    throttle = std::clamp(throttle, v.throttle_min, v.throttle_max);
  }
  if (v.throttle_forbidden_max > v.throttle_forbidden_min && throttle > v.throttle_forbidden_min &&
      throttle < v.throttle_forbidden_max) {
    ++counters_.forbidden_band;  // held at the nearer edge of the band
    throttle = throttle - v.throttle_forbidden_min < v.throttle_forbidden_max - throttle ? v.throttle_forbidden_min
                                                                                         : v.throttle_forbidden_max;
  }
  return throttle;
}

double PlantCore::max_thrust_N(std::int64_t t_ns) const {
  double f = cfg_.scenario.vehicle.max_thrust_N;
  for (const auto& fault : cfg_.scenario.faults) {
    if (ns_to_s(t_ns) + 1e-12 < fault.t_s) {
      continue;
    }
    if (fault.type == "engine_out") {
      f = 0.0;
    } else if (fault.type == "thrust_loss") {
      f *= 1.0 - fault.fraction;
    }
  }
  return f;
}

namespace {

/// Translational state integrated by RK4 within one substep.
struct State {
  Vec3 r;
  Vec3 v;
  double m;
  Vec3 w;    ///< integral of thrust acceleration (what an ideal accelerometer senses), MCI
  double T;  ///< thrust [N] (first-order engine lag)
};

}  // namespace

void PlantCore::substep(double h_s, const Vec3& omega_B, double thrust_cmd_N, const Command& cmd) {
  const auto& veh = cfg_.scenario.vehicle;
  const Quat q0 = truth_.q_IB;
  const double isp_g0 = veh.isp_s * kG0_mps2;
  const double tau = veh.thrust_time_constant_s;
  const bool turn = cmd.mode == ThrustMode::kGravityTurn;
  const bool by_mass = cmd.mode != ThrustMode::kThrottle;
  const double cap = max_thrust_N(truth_.t_ns) * veh.throttle_max;
  const auto f = [&](const State& x, double s) {
    // The commanded thrust (N x m follows the mass), then the engine's lag toward it.
    const double target = by_mass ? std::min(cmd.thrust_to_mass_mps2 * x.m, cap) : thrust_cmd_N;
    const double T = tau > 0.0 ? x.T : target;
    const double dT = tau > 0.0 ? (target - x.T) / tau : 0.0;
    Vec3 dir;
    if (turn) {
      const Vec3 vr = moon_.v_rel_I(x.r, x.v);
      dir = vr.norm() > 1e-9 ? Vec3(-vr.normalized()) : Vec3(x.r.normalized());
    } else {
      dir = (q0 * quat_from_rotvec(omega_B * s)) * Vec3::UnitX();
    }
    const Vec3 a_thrust = T > 0.0 ? Vec3(dir * (T / x.m)) : Vec3::Zero();
    return State{x.v, moon_.gravity_I(x.r) + a_thrust, -T / isp_g0, a_thrust, dT};
  };
  const auto add = [](const State& x, const State& k, double c) {
    return State{x.r + c * k.r, x.v + c * k.v, x.m + c * k.m, x.w + c * k.w, x.T + c * k.T};
  };
  const State x0{truth_.r_I_m, truth_.v_I_mps, truth_.mass_kg, w_I_, truth_.thrust_N};
  const State k1 = f(x0, 0.0);
  const State k2 = f(add(x0, k1, 0.5 * h_s), 0.5 * h_s);
  const State k3 = f(add(x0, k2, 0.5 * h_s), 0.5 * h_s);
  const State k4 = f(add(x0, k3, h_s), h_s);
  const State x1 = add(x0,
                       State{k1.r + 2.0 * k2.r + 2.0 * k3.r + k4.r, k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v,
                             k1.m + 2.0 * k2.m + 2.0 * k3.m + k4.m, k1.w + 2.0 * k2.w + 2.0 * k3.w + k4.w,
                             k1.T + 2.0 * k2.T + 2.0 * k3.T + k4.T},
                       h_s / 6.0);
  const double burned = std::max(0.0, x0.m - x1.m);
  truth_.r_I_m = x1.r;
  truth_.v_I_mps = x1.v;
  truth_.mass_kg = x1.m;
  w_I_ = x1.w;
  truth_.propellant_kg = std::max(0.0, truth_.propellant_kg - burned);
  if (tau > 0.0) {
    truth_.thrust_N = std::max(0.0, x1.T);
  } else {
    truth_.thrust_N = by_mass ? std::min(cmd.thrust_to_mass_mps2 * x1.m, cap) : thrust_cmd_N;
  }
  if (turn) {
    // Ideal pointing: the body x axis is carried onto the new thrust direction by the shortest arc.
    const Vec3 vr = moon_.v_rel_I(x1.r, x1.v);
    const Vec3 dir = vr.norm() > 1e-9 ? Vec3(-vr.normalized()) : Vec3(x1.r.normalized());
    truth_.q_IB = (quat_between(q0 * Vec3::UnitX(), dir) * q0).normalized();
    truth_.omega_B_radps = rotvec_from_quat(q0.conjugate() * truth_.q_IB) / h_s;
  } else {
    truth_.q_IB = (q0 * quat_from_rotvec(omega_B * h_s)).normalized();
    truth_.omega_B_radps = omega_B;
  }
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
  const double max_accel = veh.max_angular_accel_dps2 * kDegToRad;
  for (std::int64_t t = t0; t < t_next_ns; t += sub_ns) {
    // Attitude: a rate command toward the commanded direction (rate limited), followed by the
    // body rate within the angular-acceleration limit.
    const Vec3 x_B_I = truth_.q_IB * Vec3::UnitX();
    const Vec3 axis = x_B_I.cross(cmd.u_thrust_I);
    const double angle = std::atan2(axis.norm(), x_B_I.dot(cmd.u_thrust_I));
    Vec3 omega_cmd = Vec3::Zero();
    if (angle > 1e-12) {
      omega_cmd = axis.normalized() * std::min(max_rate, angle / veh.slew_time_constant_s);
    }
    const Vec3 d_omega = omega_cmd - omega_I_;
    const double d_max = max_accel * h;
    omega_I_ += d_omega.norm() > d_max ? Vec3(d_omega.normalized() * d_max) : d_omega;
    const Vec3 omega_B = truth_.q_IB.conjugate() * omega_I_;
    // Engine: throttle x the (possibly faulted) maximum; the last drop burns out mid-substep.
    const double cap = max_thrust_N(t);
    double thrust_cmd = cmd.engine_on ? cmd.throttle * cap : 0.0;
    Command c = cmd;
    const double expected =
        c.mode == ThrustMode::kThrottle ? thrust_cmd : std::min(c.thrust_to_mass_mps2 * truth_.mass_kg, cap);
    if (cmd.engine_on && (truth_.propellant_kg <= 0.0 ||
                          truth_.propellant_kg <= std::max(expected, truth_.thrust_N) * h / (veh.isp_s * kG0_mps2))) {
      // Burn-out within this substep: the remaining propellant at the current thrust, then nothing.
      thrust_cmd = truth_.propellant_kg > 0.0 ? truth_.propellant_kg * veh.isp_s * kG0_mps2 / h : 0.0;
      c.mode = ThrustMode::kThrottle;
      truth_.thrust_N = thrust_cmd;
      c.u_thrust_I = cmd.u_thrust_I;
      propellant_exhausted_ = true;
    }
    if (!cmd.engine_on) {
      thrust_cmd = 0.0;
      c.thrust_to_mass_mps2 = 0.0;
      c.mode = ThrustMode::kThrottle;
    }
    const Vec3 r_prev = truth_.r_I_m;
    const Vec3 v_prev = truth_.v_I_mps;
    const double alt_prev = moon_.altitude_m(r_prev);
    substep(h, omega_B, thrust_cmd, c);
    if (propellant_exhausted_ && truth_.propellant_kg <= 1e-9) {
      truth_.propellant_kg = 0.0;
      truth_.mass_kg = veh.dry_mass_kg;
      truth_.thrust_N = 0.0;
    }
    if (c.mode == ThrustMode::kGravityTurn) {
      omega_I_ = truth_.q_IB * truth_.omega_B_radps;
    }
    truth_.engine_on = truth_.thrust_N > 0.0;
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
  if (!end_ && propellant_exhausted_) {
    finish_without_contact(EndReason::kPropellantExhausted);  // the run ends: no engine left
  } else if (!end_ && t_next_ns >= cfg_.scenario.duration_ns) {
    finish_time_limit();
  }
  return truth_;
}

void PlantCore::finish_contact(const Vec3& r_prev, const Vec3& v_prev, double alt_prev, std::int64_t t_prev_ns,
                               std::int64_t t_ns) {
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
  finish_without_contact(EndReason::kTimeLimit);
}

void PlantCore::finish_without_contact(EndReason reason) {
  Touchdown td;
  td.reason = reason;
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

std::map<std::string, double> PlantCore::applied_values() const {
  std::map<std::string, double> applied;
  for (const auto& [k, v] : scenario_values(cfg_.scenario)) {
    if (k.rfind("vehicle.", 0) == 0 || k.rfind("start.", 0) == 0 || k.rfind("orbit.", 0) == 0 ||
        k.rfind("moon.", 0) == 0) {
      applied[k] = v;
    }
  }
  applied["vehicle.propellant_kg"] = initial_.propellant_kg;
  applied["vehicle.dry_mass_kg"] = initial_.mass_kg - initial_.propellant_kg;
  if (cfg_.scenario.start.given) {
    applied["start.altitude_m"] = initial_.altitude_m;
    applied["start.speed_mps"] = initial_.v_I_mps.norm();
  }
  return applied;
}

TruthHistory::TruthHistory(std::size_t capacity) : ring_(std::max<std::size_t>(capacity, 1)) {}

void TruthHistory::push(std::uint32_t seq, const Truth& t) {
  ring_[next_] = Entry{seq, t};
  next_ = (next_ + 1) % ring_.size();
  size_ = std::min(size_ + 1, ring_.size());
}

bool TruthHistory::since(std::int64_t t_ns, std::vector<Entry>& out) const {
  out.clear();
  if (size_ == 0) {
    return true;
  }
  const std::size_t oldest = (next_ + ring_.size() - size_) % ring_.size();
  for (std::size_t k = 0; k < size_; ++k) {
    const Entry& e = ring_[(oldest + k) % ring_.size()];
    if (e.truth.t_ns > t_ns) {
      out.push_back(e);
    }
  }
  // Complete when the oldest kept is at or before t_ns, or nothing was ever overwritten.
  const bool complete = size_ < ring_.size() || ring_[oldest].truth.t_ns <= t_ns;
  if (out.empty()) {
    out.push_back(ring_[(next_ + ring_.size() - 1) % ring_.size()]);
  }
  return complete;
}

}  // namespace lunar::plant

#include "lunar/guidance/guidance_core.hpp"

#include <algorithm>
#include <cmath>

#include "lunar/common/constants.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/common/time.hpp"

namespace lunar::guidance {
namespace {

constexpr std::uint32_t kImuValid = 1U;
constexpr std::int64_t kNoticeHold_ns = 2'000'000'000;  // a command's outcome stays in the status 2 s
const Vec3 kAltimeterBeam_B = -Vec3::UnitX();           // the altimeter looks along the thrust axis, down
/// Engine performance estimate: the measured specific force over the modelled thrust/mass,
/// low-passed with this time constant [s], within these bounds, from cycles where the command
/// held within this fraction of the previous one.
constexpr double kThrustScaleTimeConstant_s = 5.0;
constexpr double kThrustScaleMin = 0.5;
constexpr double kThrustScaleMax = 1.5;
constexpr double kThrustSteadyFraction = 0.02;
/// A handover quaternion must be of unit norm to this tolerance.
constexpr double kHandoverQuatNormTolerance = 1e-6;

/// The filter's tuning from the sensor specifications of the flight configuration.
NavConfig nav_config(const SensorSpecs& z) {
  NavConfig n;
  n.accel_sigma_mps2 = z.accel_sigma_mps2;
  n.accel_bias_sigma_mps2 = z.accel_bias_sigma_mps2;
  n.accel_bias_walk = z.accel_bias_walk;
  n.gyro_sigma_radps = z.gyro_arw_dpsh * kDegToRad / 60.0;               // [deg/sqrt(h)] -> [rad/sqrt(s)]
  n.gyro_bias_sigma_radps = z.gyro_bias_sigma_dph * kDegToRad / 3600.0;  // [deg/h] -> [rad/s]
  n.gyro_bias_walk = z.gyro_bias_walk * kDegToRad / 3600.0;
  n.zero_g_calibration = z.zero_g_calibration;
  n.altimeter_sigma_m = z.altimeter_noise_m;
  n.altimeter_bias_m = z.altimeter_bias_m;
  n.altimeter_max_range_m = z.altimeter_max_range_m;
  n.velocimeter_sigma_mps = z.velocimeter_noise_mps;
  n.velocimeter_bias_mps = z.velocimeter_bias_mps;
  return n;
}

Predictor make_predictor(const Config& cfg) {
  const MoonConfig& m = cfg.moon;
  return Predictor(cfg.guidance.predictor, surface_gravity_mps2(m), m.radius_m, m.mu_m3ps2, m.paper_mode,
                   cfg.guidance.gate_speed_mps);
}

}  // namespace

const char* phase_name(Phase p) {
  switch (p) {
    case Phase::kCoast:
      return "coast";
    case Phase::kIgnitionWait:
      return "ignition_wait";
    case Phase::kBraking:
      return "braking";
    case Phase::kTerminal:
      return "terminal";
    case Phase::kTouchdown:
      return "touchdown";
    case Phase::kAbort:
      return "abort";
    case Phase::kFault:
      return "fault";
  }
  return "?";
}

const char* handover_check_name(HandoverCheck c) {
  switch (c) {
    case HandoverCheck::kAccepted:
      return "accepted";
    case HandoverCheck::kNotFinite:
      return "a value is not finite";
    case HandoverCheck::kBelowSurface:
      return "the position is below the surface";
    case HandoverCheck::kBadAttitude:
      return "the attitude quaternion is not of unit norm";
    case HandoverCheck::kBadCovariance:
      return "the covariance is not a covariance";
    case HandoverCheck::kInFlight:
      return "refused in powered flight";
  }
  return "?";
}

GuidanceCore::GuidanceCore(const Config& cfg)
    : cfg_(cfg), moon_(cfg.moon), nav_(moon_, nav_config(cfg.sensors)), fit_{make_predictor(cfg)} {
#if defined(__cpp_exceptions)
  cfg_.validate();
#endif
  config_error_ = cfg_.check();
  reset(0);
}

void GuidanceCore::reset(std::int64_t t0_ns) noexcept {
  initialised_ = false;
  mass_kg_ = cfg_.vehicle.dry_mass_kg + cfg_.vehicle.propellant_kg;
  thrust_scale_ = 1.0;
  prev_thrust_N_ = 0.0;
  thrust_steady_since_ns_ = t0_ns;
  status_ = Status{};
  flight_phase_ = Phase::kCoast;
  open_loop_ = cfg_.guidance.mode == GuidanceMode::kOpenLoop;
  contact_ = false;
  last_step_ns_ = t0_ns;
  last_imu_ns_ = t0_ns;
  engine_off_since_ns_ = t0_ns;
  last_thrust_N_ = 0.0;
  last_u_thrust_I_ = Vec3::UnitX();
  site_ = cfg_.site;
  t_go_s_ = 0.0;
  a_lat_mps2_ = 0.0;
  notice_ = "";
  notice_until_ns_ = 0;
  commands_.clear();
  wait_ = IgnitionWaitState{};
  pitched_ = PitchedState{};
  braking_ = BrakingState{};
  terminal_ = TerminalState{};
  abort_ = AbortState{};
  burn_ = OpenLoopState{};
}

HandoverCheck GuidanceCore::handover(const Handover& h) noexcept {
  if (flight_phase_ != Phase::kCoast && flight_phase_ != Phase::kIgnitionWait) {
    return HandoverCheck::kInFlight;
  }
  bool finite =
      h.r_I_m.allFinite() && h.v_I_mps.allFinite() && h.q_IB.coeffs().allFinite() && h.attitude_sigma_rad.allFinite();
  for (double c : h.cov_rv) {
    finite = finite && std::isfinite(c);
  }
  if (!finite) {
    return HandoverCheck::kNotFinite;
  }
  if (h.r_I_m.norm() <= cfg_.moon.radius_m) {
    return HandoverCheck::kBelowSurface;
  }
  if (std::fabs(h.q_IB.norm() - 1.0) > kHandoverQuatNormTolerance) {
    return HandoverCheck::kBadAttitude;
  }
  Mat6 P;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      P(i, j) = h.cov_rv[(6 * static_cast<std::size_t>(i)) + static_cast<std::size_t>(j)];
    }
  }
  bool cov_ok = (h.attitude_sigma_rad.array() >= 0.0).all();
  for (int i = 0; i < 6 && cov_ok; ++i) {
    cov_ok = P(i, i) >= 0.0;
    for (int j = 0; j < i && cov_ok; ++j) {
      cov_ok = P(i, j) == P(j, i) && P(i, j) * P(i, j) <= P(i, i) * P(j, j);
    }
  }
  if (!cov_ok) {
    return HandoverCheck::kBadCovariance;
  }
  nav_.init(h.t_ns, h.r_I_m, h.v_I_mps, h.q_IB.normalized(), P, h.attitude_sigma_rad);
  last_u_thrust_I_ = h.q_IB.normalized() * Vec3::UnitX();
  last_step_ns_ = h.t_ns;
  last_imu_ns_ = h.t_ns;
  engine_off_since_ns_ = h.t_ns;
  initialised_ = true;
  return HandoverCheck::kAccepted;
}

bool GuidanceCore::enqueue(const OperatorCommand& c) noexcept {
  if (!commands_.push(c)) {
    ++status_.rejected_commands;  // the queue is full, or the site is not one
    return false;
  }
  return true;
}

bool GuidanceCore::retarget_reachable(const Frame& f, const OperatorCommand& c, std::int64_t t_ns,
                                      const CommandBuilder& engine) const noexcept {
  if (flight_phase_ != Phase::kBraking) {
    return flight_phase_ == Phase::kCoast || flight_phase_ == Phase::kIgnitionWait;
  }
  const Vec3 site = moon_.surface_unit_I(c.lat_deg, c.lon_deg, t_ns + s_to_ns(t_go_s_));
  const double range = moon_.surface_range_m(f.up, site);
  if (pitched_.active) {
    return pitched_retarget_reachable(f, range, cfg_, fit_.predictor, engine, pitched_);
  }
  return braking_retarget_reachable(f, range, cfg_.guidance, fit_.predictor);
}

void GuidanceCore::execute(const OperatorCommand& c, const Frame& f, std::int64_t t_ns,
                           const CommandBuilder& engine) noexcept {
  switch (c.type) {
    case OperatorCommandType::kArm:
      if (flight_phase_ == Phase::kCoast && !open_loop_) {
        status_.armed = true;
        flight_phase_ = Phase::kIgnitionWait;
      } else {
        ++status_.rejected_commands;  // armed already, or flying
      }
      break;
    case OperatorCommandType::kDescend:
      if (status_.armed && flight_phase_ == Phase::kIgnitionWait) {
        status_.descent_authorised = true;
      } else {
        ++status_.rejected_commands;  // not armed
      }
      break;
    case OperatorCommandType::kAbort:
      if (flight_phase_ != Phase::kTouchdown && flight_phase_ != Phase::kAbort) {
        abort_ = enter_abort(flight_phase_ == Phase::kBraking || flight_phase_ == Phase::kTerminal, f, cfg_.guidance);
        flight_phase_ = Phase::kAbort;
      } else {
        ++status_.rejected_commands;
      }
      break;
    case OperatorCommandType::kRetarget:
      if (retarget_reachable(f, c, t_ns, engine)) {
        site_.lat_deg = c.lat_deg;
        site_.lon_deg = c.lon_deg;
        wait_.next_reachability_check_ns = t_ns;  // a new site: ask the gravity turn again at once
      } else {
        ++status_.rejected_commands;
        notice_ = "retarget rejected: out of reach";
        notice_until_ns_ = t_ns + kNoticeHold_ns;
      }
      break;
  }
}

Command GuidanceCore::apply(const PhaseResult& r) noexcept {
  if (r.message != nullptr) {
    status_.message = r.message;
  }
  if (r.gate) {
    t_go_s_ = r.gate->t_go_s;
    status_.time_to_go_s = r.gate->t_go_s;
    status_.predicted_gate_altitude_m = r.gate->altitude_m;
  }
  if (r.lateral_accel_mps2) {
    a_lat_mps2_ = *r.lateral_accel_mps2;
    status_.lateral_accel_mps2 = *r.lateral_accel_mps2;
  }
  return r.command;
}

void GuidanceCore::ignite(const Frame& f, double N_mps2, std::int64_t t_ns) noexcept {
  flight_phase_ = Phase::kBraking;
  start_braking(braking_, fit_, f, N_mps2, t_ns);
}

Command GuidanceCore::braking(std::int64_t t_ns, const Frame& f, const CommandBuilder& engine) noexcept {
  if (pitched_.active) {
    const PhaseResult r = pitched_braking(t_ns, f, cfg_, fit_, engine, t_go_s_, pitched_);
    if (r.event != PhaseEvent::kHandOver) {
      return apply(r);
    }
    pitched_.active = false;  // the gravity turn takes over, from this cycle
    ignite(f, r.N_mps2, t_ns);
  }
  return apply(gravity_turn_braking(t_ns, f, cfg_.guidance, fit_, engine, a_lat_mps2_, braking_));
}

Command GuidanceCore::open_loop_mode(std::int64_t t_ns, const Frame& f, const CommandBuilder& engine) noexcept {
  const auto& g = cfg_.guidance;
  if (flight_phase_ == Phase::kCoast) {
    const PhaseResult r = open_loop_coast(t_ns, f, g, burn_);
    if (r.event != PhaseEvent::kStartBurn) {
      return apply(r);
    }
    flight_phase_ = Phase::kBraking;
  }
  if (flight_phase_ == Phase::kBraking) {
    const PhaseResult r = open_loop_burn(f, g, engine);
    if (r.event != PhaseEvent::kTerminal) {
      if (r.event == PhaseEvent::kBurnComplete) {
        flight_phase_ = Phase::kCoast;
        burn_.burn_done = true;
      }
      return apply(r);
    }
    flight_phase_ = Phase::kTerminal;
  }
  if (flight_phase_ == Phase::kTerminal) {
    return apply(terminal_descent(f, g, cfg_.moon.radius_m, terminal_, engine));
  }
  return coast_command(f);
}

Command GuidanceCore::steer(std::int64_t t_ns, const Frame& f, const CommandBuilder& engine) noexcept {
  const auto& g = cfg_.guidance;
  if (flight_phase_ == Phase::kTerminal && (contact_ || (g.cut_altitude_m > 0.0 && f.altitude <= g.cut_altitude_m))) {
    flight_phase_ = Phase::kTouchdown;
  }
  if (flight_phase_ == Phase::kTouchdown) {
    status_.message = "touchdown: engine cut";
    Command c;
    c.engine_on = false;
    c.u_thrust_I = f.up;
    return c;
  }
  if (flight_phase_ == Phase::kAbort) {
    return apply(abort_climb(f, abort_, engine));
  }
  if (open_loop_) {
    return open_loop_mode(t_ns, f, engine);
  }
  if (flight_phase_ == Phase::kBraking && terminal_gate_reached(f, g)) {
    flight_phase_ = Phase::kTerminal;
    terminal_ = enter_terminal(f, nav_.P().topLeftCorner<3, 3>(), g);
    if (terminal_.pinpoint) {
      if (const std::optional<Site> aim = limit_divert(f, moon_, site_, g.max_divert_m, t_ns)) {
        site_ = *aim;
        ++status_.diverts_limited;
      }
    }
  }
  switch (flight_phase_) {
    case Phase::kIgnitionWait: {
      const PhaseResult r = ignition_wait(t_ns, f, cfg_, status_.descent_authorised, fit_, engine, pitched_, wait_);
      status_.wait_range_m = wait_.wait_range_m;
      if (r.event == PhaseEvent::kIgnite) {
        ignite(f, r.N_mps2, t_ns);
      } else if (r.event == PhaseEvent::kIgnitePitched) {
        flight_phase_ = Phase::kBraking;
        start_pitched(pitched_, f, cfg_);
      }
      return apply(r);
    }
    case Phase::kBraking:
      return braking(t_ns, f, engine);
    case Phase::kTerminal:
      return apply(terminal_descent(f, g, cfg_.moon.radius_m, terminal_, engine));
    default:
      status_.message = "coast: disarmed";
      return coast_command(f);
  }
}

void GuidanceCore::update_thrust_scale(std::int64_t t_ns, const Vec3& sf_dv_B, double sf_dt_s, double mass_kg,
                                       double dt_cycle_s) noexcept {
  // The engine as flown: the accelerometers measure the thrust acceleration directly (specific
  // force), so its ratio to the model's (commanded thrust over the modelled mass) absorbs a
  // thrust, mass or throttle-response mismatch. Only from cycles with the engine on, settled
  // (past its lag) and a command that held, and only from a cycle's whole set of samples.
  const double settle_s = std::max(0.5, 5.0 * cfg_.vehicle.thrust_time_constant_s);
  const bool steady = last_thrust_N_ > 0.0 && ns_to_s(t_ns - thrust_steady_since_ns_) >= settle_s;
  if (!steady || sf_dt_s < 0.5 * dt_cycle_s || dt_cycle_s <= 0.0) {
    return;
  }
  const double f_model = last_thrust_N_ / mass_kg;
  const double ratio = sf_dv_B.norm() / sf_dt_s / f_model;
  if (!std::isfinite(ratio)) {
    return;
  }
  const double k = dt_cycle_s / (kThrustScaleTimeConstant_s + dt_cycle_s);
  thrust_scale_ = std::clamp(thrust_scale_ + k * (ratio - thrust_scale_), kThrustScaleMin, kThrustScaleMax);
}

bool GuidanceCore::navigate(std::int64_t t_ns, const Inputs& in, double dt_cycle_s, double mass_start_kg) noexcept {
  const auto& veh = cfg_.vehicle;
  // Aiding measurements are applied when the navigation reaches their time stamp (between the
  // IMU samples of this cycle), not at the cycle time: at orbital speed 10 ms of skew is metres.
  bool alt_pending = false;
  bool vel_pending = false;
  if (in.altimeter) {
    if (!std::isfinite(in.altimeter->range_m)) {
      ++status_.rejected_samples;
    } else {
      alt_pending = in.altimeter->valid;
    }
    contact_ = contact_ || in.altimeter->contact;
  }
  if (in.velocimeter) {
    if (!in.velocimeter->v_rel_B_mps.allFinite()) {
      ++status_.rejected_samples;
    } else {
      vel_pending = in.velocimeter->valid;
    }
  }
  const auto apply_due = [&](std::int64_t upto_ns) {
    if (alt_pending && in.altimeter->t_ns <= upto_ns) {
      nav_.update_altimeter(in.altimeter->range_m, kAltimeterBeam_B);
      alt_pending = false;
    }
    if (vel_pending && in.velocimeter->t_ns <= upto_ns) {
      nav_.update_velocimeter(in.velocimeter->v_rel_B_mps);
      vel_pending = false;
    }
  };

  // Free fall: in orbit with the engine commanded off for longer than its tail-off (five lag
  // time constants, at least 2 s), never on the ground. Then the accelerometers read their bias.
  const bool unpowered_phase = flight_phase_ == Phase::kCoast || flight_phase_ == Phase::kIgnitionWait ||
                               (flight_phase_ == Phase::kAbort && !abort_.powered);
  const double tail_off_s = std::max(2.0, 5.0 * veh.thrust_time_constant_s);
  nav_.set_free_fall(unpowered_phase && last_thrust_N_ == 0.0 && !contact_ &&
                     ns_to_s(t_ns - engine_off_since_ns_) > tail_off_s);

  const std::size_t n = std::min(in.imu_count, kMaxImuPerCycle);
  Vec3 sf_dv_B = Vec3::Zero();  // bias-corrected specific force of the cycle, integrated
  double sf_dt_s = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const ImuInput& s = in.imu[i];
    if (!s.dv_B_mps.allFinite() || !s.dtheta_B_rad.allFinite() || s.interval_ns <= 0 || s.t_ns <= nav_.t_ns()) {
      ++status_.rejected_samples;
      continue;
    }
    if ((s.status & kImuValid) == 0U) {  // not VALID (dropout): no increments for that interval
      ++status_.imu_gaps;
      continue;
    }
    apply_due(nav_.t_ns());  // measurements stamped at or before the navigation time
    if (s.t_ns - s.interval_ns != nav_.t_ns()) {
      ++status_.imu_gaps;  // a missed interval: propagate across it with this sample's increments
    }
    const double dt_s = ns_to_s(s.t_ns - nav_.t_ns());
    sf_dv_B += s.dv_B_mps - nav_.accel_bias_B() * dt_s;
    sf_dt_s += dt_s;
    nav_.propagate_imu(s.t_ns, dt_s, s.dv_B_mps, s.dtheta_B_rad);
    last_imu_ns_ = s.t_ns;
  }
  update_thrust_scale(t_ns, sf_dv_B, sf_dt_s, 0.5 * (mass_start_kg + mass_kg_), dt_cycle_s);
  // Watchdog: no valid IMU data for imu_timeout_s puts the computer in safe mode.
  const bool stale = ns_to_s(t_ns - last_imu_ns_) > cfg_.guidance.imu_timeout_s;
  if (stale && nav_.t_ns() < t_ns) {
    // Dead reckoning on the model: gravity and the commanded thrust along the commanded axis.
    const Vec3 a = thrust_scale_ * last_thrust_N_ / mass_kg_ * last_u_thrust_I_;
    nav_.propagate_model(t_ns, ns_to_s(t_ns - nav_.t_ns()), a, quat_between(Vec3::UnitX(), last_u_thrust_I_),
                         0.05 * a.norm());
  }
  status_.safe_mode = stale;
  apply_due(t_ns);
  return stale;
}

Outputs GuidanceCore::step(std::int64_t t_ns, const Inputs& in) noexcept {
  const auto& veh = cfg_.vehicle;
  if (config_error_ != nullptr || !initialised_) {
    // No navigation yet (waiting for the ground's handover), or a configuration the board build
    // could not refuse at construction: engine off, nothing flown, say why.
    Outputs out;
    out.command.engine_on = false;
    out.command.u_thrust_I = last_u_thrust_I_;
    status_.phase = config_error_ != nullptr ? Phase::kFault : Phase::kCoast;
    status_.safe_mode = config_error_ != nullptr;
    status_.message =
        config_error_ != nullptr ? "safe mode: bad flight configuration" : "waiting for the handover state";
    out.nav.mass_kg = mass_kg_;
    out.nav.initialised = false;
    out.status = status_;
    return out;
  }
  // Mass: the rocket equation with the thrust of the last cycle as flown (the command times the
  // measured engine performance). With it the performance estimate stays constant under a thrust
  // or a mass mismatch: k = F_true / F_model with the mass right, or m_model / m_true.
  const double dt_cycle = ns_to_s(t_ns - last_step_ns_);
  const double mass_start_kg = mass_kg_;
  mass_kg_ -= thrust_scale_ * last_thrust_N_ * dt_cycle / (veh.isp_s * kG0_mps2);
  mass_kg_ = std::max(mass_kg_, veh.dry_mass_kg);
  const bool stale = navigate(t_ns, in, dt_cycle, mass_start_kg);

  // The cycle's geometry, the site where it will be at the gate: braking t + t_go; waiting,
  // after the coast as well.
  const CommandBuilder engine{mass_kg_, max_thrust_N()};
  Frame f = make_frame(moon_, nav_, engine.thrust_to_mass(veh.throttle_min), engine.thrust_to_mass(veh.throttle_max));
  std::int64_t t_site = t_ns;
  if (flight_phase_ == Phase::kBraking) {
    t_site += s_to_ns(t_go_s_);
  } else if (flight_phase_ == Phase::kIgnitionWait && f.speed > 1.0) {
    t_site += s_to_ns(t_go_s_ + wait_.wait_range_m / f.speed);
  }
  aim_frame(f, moon_, site_.lat_deg, site_.lon_deg, t_site);

  commands_.run_due(t_ns, [&](const OperatorCommand& c) { execute(c, f, t_ns, engine); });
  Outputs out;
  out.command = steer(t_ns, f, engine);
  if (stale && flight_phase_ == Phase::kIgnitionWait) {
    out.command = coast_command(f);  // no ignition in safe mode
  }
  record_command(t_ns, f, out.command);
  report(t_ns, f, stale, out);
  return out;
}

void GuidanceCore::record_command(std::int64_t t_ns, const Frame& f, Command& c) noexcept {
  const auto& veh = cfg_.vehicle;
  if (c.engine_on) {
    c.throttle = std::clamp(c.throttle, veh.throttle_min, veh.throttle_max);
  } else {
    c.throttle = 0.0;
  }
  if (!c.u_thrust_I.allFinite()) {
    c.u_thrust_I = f.up;
    ++status_.rejected_samples;
  }
  prev_thrust_N_ = last_thrust_N_;
  last_thrust_N_ = c.engine_on ? c.throttle * veh.max_thrust_N : 0.0;
  if (last_thrust_N_ == 0.0 || std::fabs(last_thrust_N_ - prev_thrust_N_) > kThrustSteadyFraction * last_thrust_N_) {
    thrust_steady_since_ns_ = t_ns;  // a new command: the engine settles from here
  }
  if (last_thrust_N_ > 0.0) {
    engine_off_since_ns_ = t_ns;
  }
  last_u_thrust_I_ = c.u_thrust_I;
  last_step_ns_ = t_ns;
}

void GuidanceCore::report(std::int64_t t_ns, const Frame& f, bool stale, Outputs& out) noexcept {
  status_.phase = stale ? Phase::kFault : flight_phase_;
  if (t_ns < notice_until_ns_) {
    status_.message = notice_;  // an operator command's outcome, held so telemetry shows it
  }
  if (stale) {
    status_.message = "safe mode: IMU data stale, dead reckoning";
  }
  status_.altitude_m = f.altitude;
  status_.speed_mps = f.speed;
  status_.alpha_deg = f.alpha * kRadToDeg;
  status_.crossing_angle_deg = f.psi * kRadToDeg;
  status_.thrust_to_mass_mps2 = thrust_scale_ * last_thrust_N_ / mass_kg_;
  status_.thrust_scale = thrust_scale_;
  status_.range_to_site_m = f.range;
  status_.site_lat_deg = site_.lat_deg;
  status_.site_lon_deg = site_.lon_deg;
  status_.altimeter_updates = nav_.counters().altimeter_used;
  status_.velocimeter_updates = nav_.counters().velocimeter_used;
  status_.rejected_innovations = nav_.counters().rejected_innovations;
  out.nav.r_I_m = nav_.r_I_m();
  out.nav.v_I_mps = nav_.v_I_mps();
  out.nav.q_IB = nav_.q_IB();
  out.nav.mass_kg = mass_kg_;
  out.nav.altitude_m = f.altitude;
  out.nav.initialised = true;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      out.nav.cov_rv[(6 * static_cast<std::size_t>(i)) + static_cast<std::size_t>(j)] = nav_.P()(i, j);
    }
  }
  out.status = status_;
}

}  // namespace lunar::guidance

#include "lunar/imu/imu_core.hpp"

#include <cmath>
#include <numbers>

#include "lunar/common/applied.hpp"
#include "lunar/common/constants.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/common/schedule.hpp"
#include "lunar/common/time.hpp"

namespace lunar::imu {
namespace {

/// The error parameters the emulator flies: the IMU class's, with the gyro turn-on bias replaced
/// by the in-orbit calibration's residual where the scenario states one, and the white noise and
/// the biases scaled where the scenario makes the unit worse (or better) than its datasheet.
ImuSpec flight_imu_spec(const SensorsConfig& sensors) {
  ImuSpec spec = imu_spec(sensors.imu);
  if (sensors.imu_gyro_calibrated_bias_dph) {
    spec.gyro.turn_on_bias = *sensors.imu_gyro_calibrated_bias_dph * kDegToRad / 3600.0;
  }
  for (TriadSpec* t : {&spec.gyro, &spec.accel}) {
    t->random_walk *= sensors.imu_noise_scale;
    t->turn_on_bias *= sensors.imu_bias_scale;
    t->bias_instability *= sensors.imu_bias_scale;
  }
  return spec;
}

}  // namespace

void Config::validate() const {
  if (scenario.rates.imu_period_ns % scenario.rates.bus_step_ns != 0) {
    throw ConfigError(scenario.file + ": rates.imu_hz: period must be a multiple of the bus step");
  }
}

ImuCore::ImuCore(const Config& cfg)
    : cfg_(cfg),
      moon_(cfg.scenario.moon),
      errors_(flight_imu_spec(cfg.scenario.sensors), cfg.scenario.seed * 2 + 1),
      rng_(cfg.scenario.seed * 2 + 2) {
  cfg_.validate();
  bias_jump_done_.assign(cfg_.scenario.faults.size(), false);
  // Beams canted from the -x_B boresight, spread evenly in azimuth.
  const int n = cfg_.scenario.sensors.velocimeter_beams;
  const double cant = cfg_.scenario.sensors.velocimeter_beam_cant_deg * kDegToRad;
  for (int i = 0; i < n; ++i) {
    const double az = 2.0 * std::numbers::pi * i / n;
    beams_B_[i] = Vec3(-std::cos(cant), std::sin(cant) * std::cos(az), std::sin(cant) * std::sin(az));
  }
  reset(0);
}

namespace {
/// Distance along the unit direction d from r to the sphere of radius R (nearest hit), or -1.
double ray_to_sphere(const Vec3& r, const Vec3& d, double R) {
  const double b = r.dot(d);
  const double c = r.squaredNorm() - R * R;
  const double disc = b * b - c;
  if (disc < 0.0) {
    return -1.0;
  }
  const double s = -b - std::sqrt(disc);
  return s > 0.0 ? s : -1.0;
}
}  // namespace

VelocimeterOutput ImuCore::velocimeter(std::int64_t t_ns, const TruthInput& truth) {
  const auto& sn = cfg_.scenario.sensors;
  VelocimeterOutput v;
  v.t_ns = t_ns;
  const Vec3 v_rel_B = truth.q_IB.conjugate() * moon_.v_rel_I(truth.r_I_m, truth.v_I_mps);
  const int n = sn.velocimeter_beams;
  Eigen::Matrix<double, 4, 3> A = Eigen::Matrix<double, 4, 3>::Zero();
  Eigen::Vector4d m = Eigen::Vector4d::Zero();
  int valid = 0;
  for (int i = 0; i < 4; ++i) {
    const double noise = normal_(rng_);  // drawn for every beam slot: the streams stay aligned
    if (i >= n) {
      continue;
    }
    const double range = ray_to_sphere(truth.r_I_m, truth.q_IB * beams_B_[i], moon_.radius_m());
    if (range < 0.0 || range > sn.velocimeter_max_range_m) {
      continue;
    }
    v.beam_los_mps[i] = beams_B_[i].dot(v_rel_B) + sn.velocimeter_bias_mps + sn.velocimeter_noise_mps * noise;
    v.beam_valid_mask |= 1U << i;
    A.row(valid) = beams_B_[i].transpose();
    m(valid) = v.beam_los_mps[i];
    ++valid;
  }
  const double drop = uniform_(rng_);
  v.valid = valid >= 3;
  if (v.valid) {
    // Least squares over the valid beams (unused rows of A are zero): fixed size, no allocation.
    const Eigen::Matrix3d AtA = A.transpose() * A;
    v.v_rel_B_mps = AtA.ldlt().solve(A.transpose() * m);
  }
  v.status = v.valid ? kStatusValid : kStatusOutOfRange;
  if (v.valid && drop < sn.velocimeter_dropout_probability) {
    v.valid = false;
    v.status = kStatusDropout;
  }
  return v;
}

bool ImuCore::fault_active(const std::string& type, std::int64_t t_ns) const {
  const double t = ns_to_s(t_ns);
  for (const auto& f : cfg_.scenario.faults) {
    if (f.type == type && t >= f.t_s && (f.duration_s <= 0.0 || t < f.t_s + f.duration_s)) {
      return true;
    }
  }
  return false;
}

void ImuCore::reset(std::int64_t t0_ns) {
  last_t_ns_ = t0_ns;
  acc_start_ns_ = t0_ns;
  acc_dv_B_.setZero();
  acc_q_ = Quat::Identity();
  rejected_ = 0;
}

namespace {
bool finite(const TruthInput& in) {
  return in.r_I_m.allFinite() && in.v_I_mps.allFinite() && in.q_IB.coeffs().allFinite() && in.dv_B_mps.allFinite() &&
         in.dtheta_B_rad.allFinite() && std::fabs(in.q_IB.norm() - 1.0) < 1e-6;
}
}  // namespace

Outputs ImuCore::step(std::int64_t t_ns, const TruthInput& truth) {
  Outputs out;
  if (t_ns == last_t_ns_ && truth.t_ns == t_ns && truth.interval_start_ns == t_ns && finite(truth)) {
    return out;  // the initial state: no interval to integrate yet
  }
  if (!finite(truth) || truth.t_ns != t_ns || truth.interval_start_ns != last_t_ns_ || t_ns <= last_t_ns_) {
    ++rejected_;
    return out;
  }
  // Compose this bus step's increments onto the running IMU interval.
  acc_dv_B_ += acc_q_ * truth.dv_B_mps;
  acc_q_ = (acc_q_ * quat_from_rotvec(truth.dtheta_B_rad)).normalized();
  last_t_ns_ = t_ns;

  const Schedule sched(cfg_.scenario.rates);
  if (sched.imu_due(t_ns)) {
    ImuOutput s;
    s.t_ns = t_ns;
    s.interval_ns = t_ns - acc_start_ns_;
    s.status = kStatusValid;
    for (std::size_t i = 0; i < cfg_.scenario.faults.size(); ++i) {  // bias jumps, once each
      const auto& f = cfg_.scenario.faults[i];
      if (f.type == "imu_bias_jump" && !bias_jump_done_[i] && ns_to_s(t_ns) >= f.t_s) {
        errors_.add_bias(Vec3::Constant(f.gyro_dph * kDegToRad / 3600.0), Vec3::Constant(f.accel_ug * 9.80665e-6));
        bias_jump_done_[i] = true;
      }
    }
    errors_.apply(ns_to_s(s.interval_ns), acc_dv_B_, rotvec_from_quat(acc_q_), s.dv_B_mps, s.dtheta_B_rad, s.status);
    s.compensated = true;  // coning and sculling are in the exact increments the errors act on
    if (fault_active("imu_dropout", t_ns)) {
      s.dv_B_mps.setZero();  // the interval is lost: no measurement, flagged
      s.dtheta_B_rad.setZero();
      s.status = kStatusDropout;
    } else if (fault_active("imu_stuck", t_ns)) {
      s.dv_B_mps = last_imu_.dv_B_mps;  // frozen output
      s.dtheta_B_rad = last_imu_.dtheta_B_rad;
      s.status = kStatusValid | kStatusStuck;
    } else {
      last_imu_ = s;
    }
    out.imu = s;
    acc_start_ns_ = t_ns;
    acc_dv_B_.setZero();
    acc_q_ = Quat::Identity();
  }
  if (sched.altimeter_due(t_ns)) {
    AltimeterOutput a;
    a.t_ns = t_ns;
    a.beam_B = -Vec3::UnitX();
    a.contact = truth.contact;
    // Slant range along the beam to the sphere |r + s d| = R (smallest positive root).
    const Vec3 d = truth.q_IB * a.beam_B;
    const double R = moon_.radius_m();
    const double b = truth.r_I_m.dot(d);
    const double c = truth.r_I_m.squaredNorm() - R * R;
    const double disc = b * b - c;
    const auto& sn = cfg_.scenario.sensors;
    const double noise = normal_(rng_);  // drawn every sample: the streams stay aligned
    const double drop = uniform_(rng_);
    if (disc >= 0.0 && -b - std::sqrt(disc) > 0.0) {
      a.range_m = -b - std::sqrt(disc) + sn.altimeter_bias_m + sn.altimeter_noise_m * noise;
      a.valid = a.range_m <= sn.altimeter_max_range_m;
    }
    a.status = a.valid ? kStatusValid : kStatusOutOfRange;
    if (a.valid && (drop < sn.altimeter_dropout_probability || fault_active("altimeter_invalid", t_ns))) {
      a.valid = false;
      a.status = kStatusDropout;
    }
    out.altimeter = a;
  }
  if (sched.velocimeter_due(t_ns)) {
    out.velocimeter = velocimeter(t_ns, truth);
  }
  return out;
}

std::map<std::string, double> ImuCore::applied_values() const {
  std::map<std::string, double> applied;
  for (const auto& [k, v] : scenario_values(cfg_.scenario)) {
    if (k.rfind("sensors.", 0) == 0) {
      applied[k] = v;
    }
  }
  return applied;
}

}  // namespace lunar::imu

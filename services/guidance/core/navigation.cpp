#include "lunar/guidance/navigation.hpp"

#include <algorithm>
#include <cmath>

namespace lunar::guidance {

void Navigator::init(std::int64_t t_ns, const Vec3& r_I_m, const Vec3& v_I_mps, const Quat& q_IB, double sigma_r_m,
                     double sigma_v_mps) noexcept {
  r_ = r_I_m;
  v_ = v_I_mps;
  q_ = q_IB;
  t_ns_ = t_ns;
  b_.setZero();
  P_.setZero();
  P_.block<3, 3>(0, 0).diagonal().setConstant(sigma_r_m * sigma_r_m);
  P_.block<3, 3>(3, 3).diagonal().setConstant(sigma_v_mps * sigma_v_mps);
  P_.block<3, 3>(6, 6).diagonal().setConstant(cfg_.accel_bias_sigma_mps2 * cfg_.accel_bias_sigma_mps2);
  counters_ = NavCounters{};
}

void Navigator::propagate_covariance(double dt_s, double accel_sigma) noexcept {
  const double r = r_.norm();
  const Vec3 u = r_ / r;
  const double mu = moon_.config().paper_mode ? moon_.config().paper_g_mps2 * r * r : moon_.config().mu_m3ps2;
  const Eigen::Matrix3d G = mu / (r * r * r) * (3.0 * u * u.transpose() - Eigen::Matrix3d::Identity());
  Mat9 F = Mat9::Identity();
  F.block<3, 3>(0, 3).diagonal().setConstant(dt_s);
  F.block<3, 3>(3, 0) = G * dt_s;
  F.block<3, 3>(3, 6) = -q_.toRotationMatrix() * dt_s;
  // White acceleration noise of density q over dt: the classic constant-velocity block; the bias
  // walks.
  const double q = accel_sigma * accel_sigma;
  Mat9 Q = Mat9::Zero();
  Q.block<3, 3>(0, 0).diagonal().setConstant(q * dt_s * dt_s * dt_s / 3.0);
  Q.block<3, 3>(0, 3).diagonal().setConstant(q * dt_s * dt_s / 2.0);
  Q.block<3, 3>(3, 0).diagonal().setConstant(q * dt_s * dt_s / 2.0);
  Q.block<3, 3>(3, 3).diagonal().setConstant(q * dt_s);
  Q.block<3, 3>(6, 6).diagonal().setConstant(cfg_.accel_bias_walk * cfg_.accel_bias_walk * dt_s);
  P_ = F * P_ * F.transpose() + Q;
  P_ = 0.5 * (P_ + P_.transpose()).eval();
}

void Navigator::propagate_imu(std::int64_t t_ns, double dt_s, const Vec3& dv_B_mps, const Vec3& dtheta_B_rad) noexcept {
  // Increments in the body frame at the interval start; trapezoidal gravity.
  const Vec3 dv_I = q_ * (dv_B_mps - b_ * dt_s);  // the estimated bias removed
  q_ = (q_ * quat_from_rotvec(dtheta_B_rad)).normalized();
  const Vec3 r0 = r_;
  const Vec3 v0 = v_;
  const Vec3 g0 = moon_.gravity_I(r0);
  const Vec3 r_pred = r0 + v0 * dt_s + 0.5 * (dv_I + g0 * dt_s) * dt_s;
  const Vec3 g1 = moon_.gravity_I(r_pred);
  v_ = v0 + dv_I + 0.5 * (g0 + g1) * dt_s;
  r_ = r0 + 0.5 * (v0 + v_) * dt_s;
  propagate_covariance(dt_s, cfg_.accel_sigma_mps2);
  t_ns_ = t_ns;
}

void Navigator::propagate_model(std::int64_t t_ns, double dt_s, const Vec3& a_thrust_I_mps2, const Quat& q_IB,
                                double extra_sigma_mps2) noexcept {
  const Vec3 r0 = r_;
  const Vec3 v0 = v_;
  const Vec3 g0 = moon_.gravity_I(r0);
  const Vec3 r_pred = r0 + v0 * dt_s + 0.5 * (a_thrust_I_mps2 + g0) * dt_s * dt_s;
  const Vec3 g1 = moon_.gravity_I(r_pred);
  v_ = v0 + (a_thrust_I_mps2 + 0.5 * (g0 + g1)) * dt_s;
  r_ = r0 + 0.5 * (v0 + v_) * dt_s;
  q_ = q_IB;
  const double s = std::hypot(cfg_.accel_sigma_mps2, extra_sigma_mps2);
  propagate_covariance(dt_s, s);
  t_ns_ = t_ns;
}

bool Navigator::scalar_update(const Row9& H, double nu, double R) noexcept {
  const Eigen::Matrix<double, 9, 1> PHt = P_ * H.transpose();
  const double S = H.dot(PHt) + R;
  if (!(S > 0.0) || !std::isfinite(nu) || nu * nu > cfg_.gate_chi2 * S) {
    ++counters_.rejected_innovations;
    return false;
  }
  const Eigen::Matrix<double, 9, 1> K = PHt / S;
  r_ += K.segment<3>(0) * nu;
  v_ += K.segment<3>(3) * nu;
  b_ += K.segment<3>(6) * nu;
  // Joseph form: stays symmetric positive semi-definite.
  const Mat9 IKH = Mat9::Identity() - K * H;
  P_ = IKH * P_ * IKH.transpose() + K * R * K.transpose();
  return true;
}

void Navigator::update_altimeter(double range_m, const Vec3& beam_B) noexcept {
  if (!std::isfinite(range_m) || range_m <= 0.0 || range_m > cfg_.altimeter_max_range_m) {
    return;
  }
  const Vec3 d = q_ * beam_B;
  const double R = moon_.radius_m();
  const double b = r_.dot(d);
  const double c = r_.squaredNorm() - R * R;
  const double disc = b * b - c;
  if (disc <= 0.0 || -b - std::sqrt(disc) <= 0.0) {
    return;  // the beam misses the surface in the estimate: nothing to compare
  }
  const double sq = std::sqrt(disc);
  const double predicted = -b - sq;
  // Only the radial part of the gradient: the slant range's dependence on horizontal position
  // (through the incidence angle, rho tan(theta) / |r| per metre) is of the order of its
  // dependence on the attitude, which the filter does not estimate; letting it through would
  // move the horizontal position by kilometres to explain an attitude error.
  const Vec3 up = r_.normalized();
  const Vec3 grad = -d - (b * d - r_) / sq;
  Row9 H = Row9::Zero();
  H.segment<3>(0) = (grad.dot(up) * up).transpose();
  const double sigma = std::max(cfg_.altimeter_sigma_m, 0.1);  // floor: the sphere is a model too
  // An attitude error tilts the beam: at incidence theta the slant range moves by rho tan(theta)
  // per radian.
  const double cos_inc = std::clamp(-d.dot(r_.normalized()), 1e-3, 1.0);
  const double tan_inc = std::sqrt(1.0 - cos_inc * cos_inc) / cos_inc;
  const double att = predicted * tan_inc * cfg_.attitude_sigma_rad;
  const double var = sigma * sigma + cfg_.altimeter_bias_m * cfg_.altimeter_bias_m + att * att;
  if (scalar_update(H, range_m - predicted, var)) {
    ++counters_.altimeter_used;
  }
}

void Navigator::update_velocimeter(const Vec3& v_rel_B_mps) noexcept {
  if (!v_rel_B_mps.allFinite()) {
    return;
  }
  const Eigen::Matrix3d C_BI = q_.conjugate().toRotationMatrix();
  const Vec3 w = moon_.omega_I();
  Eigen::Matrix3d W;  // [w x]
  W << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  const double sigma = std::max(cfg_.velocimeter_sigma_mps, 0.01);
  // An attitude error rotates the measured vector: |v| sigma_attitude per axis.
  const double att = moon_.v_rel_I(r_, v_).norm() * cfg_.attitude_sigma_rad;
  const double var = sigma * sigma + cfg_.velocimeter_bias_mps * cfg_.velocimeter_bias_mps + att * att;
  bool all = true;
  for (int i = 0; i < 3; ++i) {
    const Vec3 predicted = C_BI * moon_.v_rel_I(r_, v_);  // recomputed after each row's update
    Row9 H = Row9::Zero();
    H.segment<3>(0) = -(C_BI.row(i) * W);
    H.segment<3>(3) = C_BI.row(i);
    all = scalar_update(H, v_rel_B_mps(i) - predicted(i), var) && all;
  }
  if (all) {
    ++counters_.velocimeter_used;
  }
}

}  // namespace lunar::guidance

#pragma once
/// Navigation of the flight computer: strapdown integration of the IMU's body-frame delta-v and
/// delta-angle in the inertial frame (MCI) with the guidance's own gravity model, and an extended
/// Kalman filter on the position and velocity errors aided by the altimeter's slant range and the
/// Doppler velocimeter's surface-relative velocity. Fixed-size Eigen matrices: no allocation after
/// construction, nothing throws.
///
/// Error state x = [dr_I (3), dv_I (3), b_B (3)], b_B the accelerometer bias in the body frame;
/// covariance P (9 x 9). Propagation: F = [[I, I dt, 0], [G dt, I, -C_IB dt], [0, 0, I]] with G
/// the gravity gradient, Q from the accelerometer noise density and the bias random walk. A
/// turn-on bias of 2 mg grows into kilometres of position error before the altimeter is in
/// range: without the bias states the filter would think itself right and gate the altimeter out.
/// Updates:
/// sequential scalar updates (altimeter: one row; velocimeter: three rows in body axes), each
/// gated on its normalised innovation (chi-square, 1 degree of freedom, 25 = 5 sigma).

#include <Eigen/Dense>
#include <cstdint>

#include "lunar/common/geometry.hpp"
#include "lunar/common/moon.hpp"

namespace lunar::guidance {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat9 = Eigen::Matrix<double, 9, 9>;
using Row9 = Eigen::Matrix<double, 1, 9>;

struct NavConfig {
  double accel_sigma_mps2 = 1e-4;       ///< accelerometer error density [m/s^2/sqrt(Hz)]
  double accel_bias_sigma_mps2 = 0.0;   ///< initial accelerometer bias uncertainty, per axis
  double accel_bias_walk = 1e-6;        ///< bias random walk [m/s^2/sqrt(s)]
  double attitude_sigma_rad = 0.0;      ///< attitude uncertainty: widens the altimeter (rho tan(incidence) sigma) and
                                        ///< velocimeter (|v| sigma) variances
  double altimeter_sigma_m = 0.0;       ///< range noise (a floor of 10 cm is applied)
  double altimeter_bias_m = 0.0;        ///< known bias magnitude, added as uncertainty
  double altimeter_max_range_m = 20e3;  ///< beyond this a sample is not used
  double velocimeter_sigma_mps = 0.0;   ///< per axis (a floor of 1 cm/s is applied)
  double velocimeter_bias_mps = 0.0;
  double gate_chi2 = 25.0;  ///< innovation gate
};

struct NavCounters {
  std::uint32_t altimeter_used = 0;
  std::uint32_t velocimeter_used = 0;
  std::uint32_t rejected_innovations = 0;
};

class Navigator {
 public:
  Navigator(const MoonModel& moon, const NavConfig& cfg) : moon_(moon), cfg_(cfg) {}

  /// Initial estimate and its 1-sigma uncertainties.
  void init(std::int64_t t_ns, const Vec3& r_I_m, const Vec3& v_I_mps, const Quat& q_IB, double sigma_r_m,
            double sigma_v_mps) noexcept;

  /// One IMU interval ending at t_ns: increments in the body frame at the interval start.
  void propagate_imu(std::int64_t t_ns, double dt_s, const Vec3& dv_B_mps, const Vec3& dtheta_B_rad) noexcept;

  /// Without IMU data (safe mode): the model's own acceleration a_I (thrust/mass along the
  /// commanded direction) plus gravity; the attitude is taken as q_IB (the command's).
  void propagate_model(std::int64_t t_ns, double dt_s, const Vec3& a_thrust_I_mps2, const Quat& q_IB,
                       double extra_sigma_mps2) noexcept;

  /// Altimeter slant range along beam_B (body frame) to the spherical surface.
  void update_altimeter(double range_m, const Vec3& beam_B) noexcept;

  /// Velocimeter: velocity relative to the surface in the body frame.
  void update_velocimeter(const Vec3& v_rel_B_mps) noexcept;

  const Vec3& r_I_m() const { return r_; }
  const Vec3& v_I_mps() const { return v_; }
  const Quat& q_IB() const { return q_; }
  /// Covariance of position and velocity.
  Mat6 P() const { return P_.topLeftCorner<6, 6>(); }
  const Vec3& accel_bias_B() const { return b_; }
  std::int64_t t_ns() const { return t_ns_; }
  const NavCounters& counters() const { return counters_; }

 private:
  void propagate_covariance(double dt_s, double accel_sigma) noexcept;
  /// Scalar update with measurement row H, innovation nu and variance R; false when gated out.
  bool scalar_update(const Row9& H, double nu, double R) noexcept;

  MoonModel moon_;
  NavConfig cfg_;
  Vec3 r_ = Vec3::Zero();
  Vec3 v_ = Vec3::Zero();
  Quat q_ = Quat::Identity();
  Vec3 b_ = Vec3::Zero();
  Mat9 P_ = Mat9::Zero();
  std::int64_t t_ns_ = 0;
  NavCounters counters_;
};

}  // namespace lunar::guidance

#include "lunar/guidance/navigation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lunar/common/constants.hpp"
#include "lunar/common/geometry.hpp"
#include "lunar/common/moon.hpp"
#include "lunar/common/time.hpp"

// The navigation filter against a truth flown by the same strapdown integrator fed with ideal
// increments: what differs is only what the test injects (biases, attitude and position errors).
namespace lunar::guidance {
namespace {

constexpr double kDt = 0.005;  // 200 Hz IMU
constexpr std::int64_t kDtNs = 5'000'000;

MoonConfig moon_config() {
  MoonConfig m;
  m.rotation = true;
  return m;
}

/// Attitude error of the estimate, in the inertial frame: q_true = exp(dtheta) q_nav.
Vec3 attitude_error(const Quat& q_true, const Quat& q_nav) {
  return rotvec_from_quat(q_true * q_nav.conjugate());
}

// GIVEN a vehicle in a 100 km orbit with a 2 mg accelerometer bias per axis and white noise
// WHEN the filter is told it is in free fall for 120 s THEN it estimates the bias to the noise
// level (sigma / sqrt(T)) and its position stays within a tenth of the error the same bias makes
// without the calibration.
TEST(NavigationTest, ZeroGCalibrationEstimatesTheAccelerometerBiasInOrbit) {
  const MoonModel moon(moon_config());
  const double r0 = moon.radius_m() + 100e3;
  const Vec3 r_I(r0, 0.0, 0.0);
  const Vec3 v_I(0.0, std::sqrt(moon.config().mu_m3ps2 / r0), 0.0);
  NavConfig cfg;
  cfg.accel_sigma_mps2 = 1e-3;
  cfg.accel_bias_sigma_mps2 = 0.02;
  const Vec3 b_true(0.0196, -0.0150, 0.0100);

  Navigator truth(moon, NavConfig{});
  Navigator calibrated(moon, cfg);
  NavConfig off = cfg;
  off.zero_g_calibration = false;
  Navigator uncalibrated(moon, off);
  truth.init(0, r_I, v_I, Quat::Identity(), 0.0, 0.0, 0.0);
  calibrated.init(0, r_I, v_I, Quat::Identity(), 1.0, 0.01, 1e-4);
  uncalibrated.init(0, r_I, v_I, Quat::Identity(), 1.0, 0.01, 1e-4);
  calibrated.set_free_fall(true);
  uncalibrated.set_free_fall(true);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int k = 1; k <= 120 * 200; ++k) {
    const std::int64_t t = k * kDtNs;
    const Vec3 noise(n01(rng), n01(rng), n01(rng));
    const Vec3 dv = b_true * kDt + cfg.accel_sigma_mps2 * std::sqrt(kDt) * noise;
    truth.propagate_imu(t, kDt, Vec3::Zero(), Vec3::Zero());
    calibrated.propagate_imu(t, kDt, dv, Vec3::Zero());
    uncalibrated.propagate_imu(t, kDt, dv, Vec3::Zero());
  }
  const double sigma_mean = cfg.accel_sigma_mps2 / std::sqrt(120.0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(calibrated.accel_bias_B()(i), b_true(i), 5.0 * sigma_mean) << "axis " << i;
  }
  EXPECT_GE(calibrated.counters().zero_g_used, 119u);
  EXPECT_EQ(uncalibrated.counters().zero_g_used, 0u);
  EXPECT_EQ(uncalibrated.accel_bias_B(), Vec3::Zero());
  const double err_cal = (calibrated.r_I_m() - truth.r_I_m()).norm();
  const double err_uncal = (uncalibrated.r_I_m() - truth.r_I_m()).norm();
  EXPECT_GT(err_uncal, 100.0);  // 0.5 |b| T^2 = 198 m
  EXPECT_LT(err_cal, 0.1 * err_uncal);
}

// GIVEN a braking vehicle (3 m/s^2 along its body axis, against its 150 m/s velocity, 10 km up,
// attitude held) whose navigated attitude is 0.5 deg off WHEN the velocimeter aids the filter for
// 60 s THEN the attitude is estimated to 0.03 deg on every axis, the errors within 4 sigma of the
// filter's own covariance: the tilt from the velocity error the thrust builds, the rotation
// about the thrust axis from the measured velocity vector, which gravity turns away from it.
TEST(NavigationTest, VelocimeterUnderThrustEstimatesTheAttitude) {
  const MoonModel moon(moon_config());
  const Vec3 r_I(moon.radius_m() + 10e3, 0.0, 0.0);
  const Vec3 v_I = Vec3(0.0, 150.0, 0.0) + moon.omega_I().cross(r_I);
  const Vec3 x_B_I = -moon.v_rel_I(r_I, v_I).normalized();  // thrust axis against the velocity
  const Quat q_true = quat_between(Vec3::UnitX(), x_B_I);
  const Vec3 dtheta0 = Vec3(0.3, -0.4, 0.2) * kDegToRad;
  const Quat q_nav = (quat_from_rotvec(-dtheta0) * q_true).normalized();
  NavConfig cfg;
  cfg.velocimeter_sigma_mps = 0.05;
  const double sigma_att = 0.5 * kDegToRad;  // 1-sigma per axis, the error's order
  Navigator truth(moon, NavConfig{});
  Navigator nav(moon, cfg);
  truth.init(0, r_I, v_I, q_true, 0.0, 0.0, 0.0);
  nav.init(0, r_I, v_I, q_nav, 10.0, 0.1, sigma_att);
  const Vec3 dv_B(3.0 * kDt, 0.0, 0.0);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int k = 1; k <= 60 * 200; ++k) {
    const std::int64_t t = k * kDtNs;
    truth.propagate_imu(t, kDt, dv_B, Vec3::Zero());
    nav.propagate_imu(t, kDt, dv_B, Vec3::Zero());
    if (k % 10 == 0) {  // 20 Hz
      const Vec3 noise(n01(rng), n01(rng), n01(rng));
      const Vec3 z = truth.q_IB().conjugate() * moon.v_rel_I(truth.r_I_m(), truth.v_I_mps()) + 0.05 * noise;
      nav.update_velocimeter(z);
    }
  }
  EXPECT_EQ(nav.counters().rejected_innovations, 0u);
  EXPECT_EQ(nav.counters().velocimeter_used, 1200u);
  const Vec3 err = attitude_error(truth.q_IB(), nav.q_IB());
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::fabs(err(i)), 0.03 * kDegToRad) << "axis " << i << ": " << err(i) * kRadToDeg << " deg";
    EXPECT_LT(std::fabs(err(i)), 4.0 * std::sqrt(nav.P_full()(6 + i, 6 + i))) << "axis " << i;
  }
  EXPECT_LT((nav.v_I_mps() - truth.v_I_mps()).norm(), 0.05);
}

// GIVEN the altimeter's first sample at 18 km with the navigated altitude 3 km high and the
// attitude 1.5 deg off (the beam 40 deg from the vertical, where the slant range is far from
// linear in the attitude) WHEN the samples come in at 20 Hz for 5 s THEN the first is absorbed
// completely (the iterated update leaves no residual, a single linearised step would leave tens
// of metres) and none of the following is gated out.
TEST(NavigationTest, AltimeterAcquisitionFromKilometresOfErrorConverges) {
  MoonConfig mc = moon_config();
  mc.rotation = false;
  const MoonModel moon(mc);
  const Vec3 up = Vec3::UnitX();
  const Vec3 r_I = (moon.radius_m() + 18e3) * up;
  const Vec3 v_I(-100.0, 200.0, 0.0);
  const Vec3 beam_B = -Vec3::UnitX();
  const double inc = 40.0 * kDegToRad;
  const Vec3 x_B_I(std::cos(inc), std::sin(inc), 0.0);  // the beam -x_B points 40 deg off the nadir
  const Quat q_true = quat_between(Vec3::UnitX(), x_B_I);
  const Quat q_nav = (quat_from_rotvec(Vec3(0.0, 0.0, 1.5 * kDegToRad)) * q_true).normalized();
  NavConfig cfg;
  cfg.altimeter_sigma_m = 0.5;
  cfg.altimeter_max_range_m = 50e3;  // the slant range is 23.5 km
  Navigator truth(moon, NavConfig{});
  Navigator nav(moon, cfg);
  truth.init(0, r_I, v_I, q_true, 0.0, 0.0, 0.0);
  nav.init(0, r_I + 3000.0 * up, v_I, q_nav, 4000.0, 1.0, 2.0 * kDegToRad);
  const auto slant_range = [&](const Vec3& r, const Quat& q) {
    const Vec3 d = q * beam_B;
    const double b = r.dot(d);
    return -b - std::sqrt(b * b - (r.squaredNorm() - moon.radius_m() * moon.radius_m()));
  };
  nav.update_altimeter(slant_range(r_I, q_true), beam_B);
  ASSERT_EQ(nav.counters().altimeter_used, 1u);
  EXPECT_NEAR(slant_range(nav.r_I_m(), nav.q_IB()), slant_range(r_I, q_true), 0.05);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int k = 1; k <= 5 * 200; ++k) {
    const std::int64_t t = k * kDtNs;
    truth.propagate_imu(t, kDt, Vec3::Zero(), Vec3::Zero());
    nav.propagate_imu(t, kDt, Vec3::Zero(), Vec3::Zero());
    if (k % 10 == 0) {
      nav.update_altimeter(slant_range(truth.r_I_m(), truth.q_IB()) + 0.5 * n01(rng), beam_B);
    }
  }
  EXPECT_EQ(nav.counters().rejected_innovations, 0u);
  EXPECT_EQ(nav.counters().altimeter_used, 101u);
  EXPECT_NEAR(slant_range(nav.r_I_m(), nav.q_IB()), slant_range(truth.r_I_m(), truth.q_IB()), 2.0);
}

}  // namespace
}  // namespace lunar::guidance

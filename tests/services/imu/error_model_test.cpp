#include "lunar/imu/error_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "lunar/common/allan.hpp"
#include "lunar/common/constants.hpp"
#include "lunar/common/errors.hpp"

namespace lunar::imu {
namespace {

struct AllanCheck {
  double random_walk_estimate;  ///< sigma_A(tau) * sqrt(tau) where white noise dominates
  double floor_estimate;        ///< minimum of sigma_A over tau
  double floor_tau_s;
};

/// GIVEN a static IMU WHEN it is simulated for hours_h at 10 Hz THEN its Allan curve, per triad.
AllanCheck simulate(const ImuSpec& spec, bool gyro, double hours_h, std::uint64_t seed, double dt = 0.1) {
  ImuErrorModel m(spec, seed);
  const auto n = static_cast<std::size_t>(hours_h * 3600.0 / dt);
  std::vector<double> x(n);
  Vec3 dv;
  Vec3 dth;
  std::uint32_t status = 0;
  const Vec3 g_dv(0.0, 0.0, 1.62 * dt);  // standing on the Moon: the accelerometers sense gravity
  for (std::size_t i = 0; i < n; ++i) {
    m.apply(dt, g_dv, Vec3::Zero(), dv, dth, status);
    x[i] = gyro ? dth.x() : dv.x();
  }
  const auto c = cumulative_sum(x);
  // The random walk is read where white noise dominates: tau = min(1 s, 0.1 (N/B)^2).
  const TriadSpec& t = gyro ? spec.gyro : spec.accel;
  const double ratio = t.random_walk / t.bias_instability;
  const double tau_rw = std::min(1.0, 0.1 * ratio * ratio);
  const auto m_rw = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(tau_rw / dt)));
  AllanCheck r{allan_deviation(c, m_rw, dt) * std::sqrt(static_cast<double>(m_rw) * dt), 1e300, 0.0};
  const double T = bias_time_constant(gyro ? spec.gyro : spec.accel);
  const double tau_end = std::min(hours_h * 3600.0 / 9.0, kFloorSearchEnd * T);  // >= 9 clusters
  for (double lt = 0.0; lt <= std::log10(tau_end); lt += 0.05) {
    const auto mm = static_cast<std::size_t>(std::llround(std::pow(10.0, lt) / dt));
    const double a = allan_deviation(c, mm, dt);
    if (a < r.floor_estimate) {
      r.floor_estimate = a;
      r.floor_tau_s = static_cast<double>(mm) * dt;
    }
  }
  return r;
}

TEST(ImuErrorModelTest, AllanDeviationOfAStaticStim300MatchesTheDatasheet) {
  const ImuSpec s = imu_spec("stim300");
  const AllanCheck g = simulate(s, true, 100.0, 7);  // the gyro floor lies near 2000-3600 s: 100 h
  const AllanCheck a = simulate(s, false, 10.0, 8);
  const double deg_rth = kDegToRad / 60.0;  // rad/sqrt(s) per deg/sqrt(h)
  const double deg_h = kDegToRad / 3600.0;
  std::printf("STIM300 (gyro 100 h, accel 10 h): ARW %.4f deg/sqrt(h) (datasheet 0.15), gyro floor %.4f deg/h at %.0f s (0.3); "
              "VRW %.5f m/s/sqrt(h) (0.06), accel floor %.2f ug at %.0f s (50)\n",
              g.random_walk_estimate / deg_rth, g.floor_estimate / deg_h, g.floor_tau_s, a.random_walk_estimate * 60.0,
              a.floor_estimate / 9.80665e-6, a.floor_tau_s);
  EXPECT_NEAR(g.random_walk_estimate / s.gyro.random_walk, 1.0, 0.10);
  EXPECT_NEAR(g.floor_estimate / s.gyro.bias_instability, 1.0, 0.10);
  EXPECT_NEAR(a.random_walk_estimate / s.accel.random_walk, 1.0, 0.10);
  EXPECT_NEAR(a.floor_estimate / s.accel.bias_instability, 1.0, 0.10);
}

TEST(ImuErrorModelTest, Ln200sRandomWalksMatchTheDatasheet) {
  const ImuSpec s = imu_spec("ln200s");
  const AllanCheck g = simulate(s, true, 2.0, 9);
  const AllanCheck a = simulate(s, false, 0.5, 10, 0.005);  // white noise meets the floor at 1 s: read at 0.1 s
  EXPECT_NEAR(g.random_walk_estimate / s.gyro.random_walk, 1.0, 0.10);
  EXPECT_NEAR(a.random_walk_estimate / s.accel.random_walk, 1.0, 0.10);
}

TEST(ImuErrorModelTest, AnalyticFloorEqualsTheRequestedBiasInstability) {
  const ImuSpec s = imu_spec("stim300");
  const double T = bias_time_constant(s.gyro);
  const double sigma = gauss_markov_sigma_for_floor(s.gyro.random_walk, s.gyro.bias_instability, T);
  double best = 1e300;
  double best_tau = 0.0;
  for (double lt = -1.0; lt <= std::log10(kFloorSearchEnd * T); lt += 0.01) {
    const double a = model_allan_deviation(s.gyro.random_walk, sigma, T, std::pow(10.0, lt));
    if (a < best) {
      best = a;
      best_tau = std::pow(10.0, lt);
    }
  }
  EXPECT_LT(best_tau, 0.95 * T);  // a true local minimum, not the end of the search
  EXPECT_NEAR(best / s.gyro.bias_instability, 1.0, 1e-6);
  // White noise alone: sigma_A(tau) = N / sqrt(tau).
  EXPECT_NEAR(model_allan_deviation(2.0, 0.0, 10.0, 4.0), 1.0, 1e-12);
}

TEST(ImuErrorModelTest, SameSeedSameSamplesOtherSeedOtherSamples) {
  const ImuSpec s = imu_spec("stim300");
  ImuErrorModel a(s, 1);
  ImuErrorModel b(s, 1);
  ImuErrorModel c(s, 2);
  Vec3 va, ta, vb, tb, vc, tc;
  std::uint32_t st = 0;
  bool all_equal = true;
  bool any_diff = false;
  for (int i = 0; i < 100; ++i) {
    a.apply(0.005, Vec3(0, 0, 0.008), Vec3(1e-4, 0, 0), va, ta, st);
    b.apply(0.005, Vec3(0, 0, 0.008), Vec3(1e-4, 0, 0), vb, tb, st);
    c.apply(0.005, Vec3(0, 0, 0.008), Vec3(1e-4, 0, 0), vc, tc, st);
    all_equal = all_equal && va == vb && ta == tb;
    any_diff = any_diff || va != vc || ta != tc;
  }
  EXPECT_TRUE(all_equal);
  EXPECT_TRUE(any_diff);
}

TEST(ImuErrorModelTest, SaturationQuantisationAndBiasSteps) {
  ImuSpec s;
  s.name = "custom";
  s.gyro.range = 1.0;       // rad/s
  s.gyro.lsb = 1e-3;        // rad
  s.accel.lsb = 1e-2;       // m/s
  ImuErrorModel m(s, 3);
  Vec3 dv, dth;
  std::uint32_t status = 0;
  m.apply(0.01, Vec3::Zero(), Vec3(0.02, 0.0, 0.0), dv, dth, status);  // 2 rad/s: saturated
  EXPECT_DOUBLE_EQ(dth.x(), 0.01);
  EXPECT_TRUE(status & kImuSaturated);
  // Quantised with the remainder carried: the sum of outputs tracks the sum of inputs.
  double in = 0.0;
  double out = 0.0;
  status = 0;
  for (int i = 0; i < 1000; ++i) {
    m.apply(0.01, Vec3(0.0037, 0, 0), Vec3::Zero(), dv, dth, status);
    in += 0.0037;
    out += dv.x();
    EXPECT_NEAR(std::remainder(dv.x(), 1e-2), 0.0, 1e-12);
  }
  EXPECT_NEAR(out, in, 1e-2);
  EXPECT_EQ(status & kImuSaturated, 0u);
  m.add_bias(Vec3(0.1, 0, 0), Vec3::Zero());
  m.apply(1.0, Vec3::Zero(), Vec3::Zero(), dv, dth, status);
  EXPECT_NEAR(dth.x(), 0.1, 1e-3);
}

TEST(ImuErrorModelTest, BadParametersAndUnknownModelsAreRejected) {
  EXPECT_THROW(imu_spec("mpu6050"), ConfigError);
  ImuSpec s = imu_spec("stim300");
  s.gyro.random_walk = -1.0;
  try {
    validate(s, "sensors.imu");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "sensors.imu.gyro.random_walk = -1.000000: must be a finite number >= 0");
  }
}

}  // namespace
}  // namespace lunar::imu

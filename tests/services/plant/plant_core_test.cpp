#include "lunar/plant/plant_core.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "lunar/common/constants.hpp"
#include "lunar/common/time.hpp"

namespace lunar::plant {
namespace {

Scenario base() {
  Scenario sc;
  sc.moon.rotation = false;
  sc.duration_ns = 20000LL * kNsPerS;
  return sc;
}

Command hold(const PlantCore& p, bool on, double throttle) {
  Command c;
  c.engine_on = on;
  c.throttle = throttle;
  c.u_thrust_I = p.truth().q_IB * Vec3::UnitX();
  return c;
}

TEST(PlantCoreTest, EngineOffOrbitMatchesKeplerOverOnePeriodAndConservesEnergy) {
  const Scenario sc = base();
  PlantCore p(Config{sc});
  const Vec3 r0 = p.truth().r_I_m;
  const double a = r0.norm();
  const double n = std::sqrt(sc.moon.mu_m3ps2 / (a * a * a));
  const double period_s = 2.0 * std::numbers::pi / n;
  const auto energy = [&](const Truth& t) { return 0.5 * t.v_I_mps.squaredNorm() - sc.moon.mu_m3ps2 / t.r_I_m.norm(); };
  const double e0 = energy(p.truth());
  const Command off = hold(p, false, 0.0);
  const std::int64_t end_ns = static_cast<std::int64_t>(period_s * 1e9) / 1'000'000 * 1'000'000;
  std::int64_t t = 0;
  while (t < end_ns) {
    const std::int64_t next = std::min(t + sc.rates.bus_step_ns, end_ns);
    p.step(next, off);
    t = next;
  }
  const double ts = ns_to_s(end_ns);
  const Vec3 kepler = Eigen::AngleAxisd(n * ts, Vec3::UnitZ()) * r0;  // circular, equatorial
  const double closure_m = (p.truth().r_I_m - kepler).norm();
  const double energy_rel = std::fabs((energy(p.truth()) - e0) / e0);
  std::printf("one period (%.1f s): position vs Kepler %.3e m, relative energy error %.3e\n", ts, closure_m,
              energy_rel);
  EXPECT_LT(closure_m, 1e-3);
  EXPECT_LT(energy_rel, 1e-12);
  EXPECT_FALSE(p.end().has_value());
}

TEST(PlantCoreTest, SensedDeltaVFollowsTheRocketEquationUnderConstantThrust) {
  const Scenario sc = base();
  PlantCore p(Config{sc});
  const double m0 = p.truth().mass_kg;
  const Command burn = hold(p, true, 1.0);
  Vec3 sum_dv_B = Vec3::Zero();
  for (int k = 1; k <= 2000; ++k) {  // 10 s
    p.step(k * sc.rates.bus_step_ns, burn);
    sum_dv_B += p.truth().dv_B_mps;  // attitude is held: body axes do not move
    EXPECT_LT(p.truth().dtheta_B_rad.norm(), 1e-12);
  }
  const double m1 = p.truth().mass_kg;
  const double mdot = sc.vehicle.max_thrust_N / (sc.vehicle.isp_s * kG0_mps2);
  EXPECT_NEAR(m0 - m1, mdot * 10.0, 1e-9);
  const double rocket = sc.vehicle.isp_s * kG0_mps2 * std::log(m0 / m1);
  EXPECT_NEAR(sum_dv_B.norm(), rocket, 1e-9 * rocket);
  EXPECT_NEAR(sum_dv_B.normalized().dot(Vec3::UnitX()), 1.0, 1e-12);  // along the thrust axis
}

TEST(PlantCoreTest, AttitudeSlewIsRateLimitedAndDeltaAngleIsExact) {
  Scenario sc = base();
  sc.vehicle.max_slew_rate_dps = 10.0;
  sc.vehicle.max_angular_accel_dps2 = 1e9;  // rate limit only here
  PlantCore p(Config{sc});
  const Quat q0 = p.truth().q_IB;
  Command c = hold(p, false, 0.0);
  c.u_thrust_I = q0 * Vec3::UnitY();  // 90 deg away
  Quat q_acc = q0;
  for (int k = 1; k <= 200; ++k) {  // 1 s
    p.step(k * sc.rates.bus_step_ns, c);
    q_acc = q_acc * quat_from_rotvec(p.truth().dtheta_B_rad);
  }
  const Vec3 x_B = p.truth().q_IB * Vec3::UnitX();
  const double moved = std::acos(std::clamp(x_B.dot(q0 * Vec3::UnitX()), -1.0, 1.0)) * kRadToDeg;
  EXPECT_NEAR(moved, 10.0, 1e-6);
  EXPECT_LT(q_acc.angularDistance(p.truth().q_IB), 1e-12);
}

TEST(PlantCoreTest, BodyRateBuildsUpWithinTheAngularAccelerationLimit) {
  Scenario sc = base();
  sc.vehicle.max_slew_rate_dps = 10.0;
  sc.vehicle.max_angular_accel_dps2 = 5.0;
  PlantCore p(Config{sc});
  const Quat q0 = p.truth().q_IB;
  Command c = hold(p, false, 0.0);
  c.u_thrust_I = q0 * Vec3::UnitY();
  for (int k = 1; k <= 200; ++k) {  // 1 s: the rate reaches 5 deg/s, the angle 2.5 deg
    p.step(k * sc.rates.bus_step_ns, c);
  }
  EXPECT_NEAR(p.truth().omega_B_radps.norm() * kRadToDeg, 5.0, 0.01);
  const double moved =
      std::acos(std::clamp((p.truth().q_IB * Vec3::UnitX()).dot(q0 * Vec3::UnitX()), -1.0, 1.0)) * kRadToDeg;
  EXPECT_NEAR(moved, 2.5, 0.01);
}

TEST(PlantCoreTest, EngineLagFollowsAFirstOrderResponse) {
  Scenario sc = base();
  sc.vehicle.thrust_time_constant_s = 0.5;
  PlantCore p(Config{sc});
  const Command burn = hold(p, true, 1.0);
  for (int k = 1; k <= 100; ++k) {  // 0.5 s = one time constant
    p.step(k * sc.rates.bus_step_ns, burn);
  }
  EXPECT_NEAR(p.truth().thrust_N / sc.vehicle.max_thrust_N, 1.0 - std::exp(-1.0), 1e-9);
}

TEST(PlantCoreTest, ForbiddenThrottleBandHoldsTheNearerEdge) {
  Scenario sc = base();
  sc.vehicle.throttle_forbidden_min = 0.65;
  sc.vehicle.throttle_forbidden_max = 0.925;
  PlantCore p(Config{sc});
  p.step(sc.rates.bus_step_ns, hold(p, true, 0.7));
  EXPECT_NEAR(p.truth().thrust_N, 0.65 * sc.vehicle.max_thrust_N, 1e-9);
  p.step(2 * sc.rates.bus_step_ns, hold(p, true, 0.9));
  EXPECT_NEAR(p.truth().thrust_N, 0.925 * sc.vehicle.max_thrust_N, 1e-9);
  EXPECT_EQ(p.counters().forbidden_band, 2u);
}

TEST(PlantCoreTest, EngineOutAndThrustLossFaultsActAtTheirTime) {
  Scenario sc = base();
  sc.faults.push_back(FaultConfig{"thrust_loss", 1.0, 0.0, 0.25, 0.0, 0.0, ""});
  sc.faults.push_back(FaultConfig{"engine_out", 2.0, 0.0, 0.0, 0.0, 0.0, ""});
  PlantCore p(Config{sc});
  const Command burn = hold(p, true, 1.0);
  p.step(sc.rates.bus_step_ns, burn);
  EXPECT_NEAR(p.truth().thrust_N, sc.vehicle.max_thrust_N, 1e-9);
  for (int k = 2; k <= 300; ++k) {
    p.step(k * sc.rates.bus_step_ns, burn);
    if (k == 250) {
      EXPECT_NEAR(p.truth().thrust_N, 0.75 * sc.vehicle.max_thrust_N, 1e-9);  // t = 1.25 s
    }
  }
  EXPECT_NEAR(p.truth().thrust_N, 0.75 * sc.vehicle.max_thrust_N, 1e-9);  // t = 1.5 s: still a quarter lost
  for (int k = 301; k <= 500; ++k) {
    p.step(k * sc.rates.bus_step_ns, burn);
  }
  EXPECT_EQ(p.truth().thrust_N, 0.0);
  EXPECT_FALSE(p.truth().engine_on);
}

TEST(PlantCoreTest, RungeKuttaErrorFallsWithTheFourthPowerOfTheStep) {
  // Engine off, one tenth of an orbit, at coarse steps so truncation dominates rounding.
  double errors[3];
  const std::int64_t steps_ns[3] = {4'000'000'000, 2'000'000'000, 1'000'000'000};
  for (int i = 0; i < 3; ++i) {
    Scenario sc = base();
    sc.rates.bus_step_ns = 4'000'000'000;
    sc.rates.plant_substep_ns = steps_ns[i];
    PlantCore p(Config{sc});
    const Vec3 r0 = p.truth().r_I_m;
    const double n = std::sqrt(sc.moon.mu_m3ps2 / std::pow(r0.norm(), 3));
    const Command off = hold(p, false, 0.0);
    const std::int64_t end_ns = 680LL * kNsPerS;
    for (std::int64_t t = sc.rates.bus_step_ns; t <= end_ns; t += sc.rates.bus_step_ns) {
      p.step(t, off);
    }
    const Vec3 kepler = Eigen::AngleAxisd(n * ns_to_s(end_ns), Vec3::UnitZ()) * r0;
    errors[i] = (p.truth().r_I_m - kepler).norm();
  }
  std::printf("RK4 position error after 680 s at h = 4, 2, 1 s: %.3e %.3e %.3e m (ratios %.2f %.2f)\n", errors[0],
              errors[1], errors[2], errors[0] / errors[1], errors[1] / errors[2]);
  EXPECT_NEAR(errors[0] / errors[1], 16.0, 2.0);
  EXPECT_NEAR(errors[1] / errors[2], 16.0, 2.0);
}

TEST(PlantCoreTest, ThrustTowardTheSurfaceEndsInContactWithAFrozenState) {
  const Scenario sc = base();
  PlantCore p(Config{sc});
  Command down;
  down.engine_on = true;
  down.throttle = 1.0;
  std::int64_t t = 0;
  while (!p.end() && t < 2000LL * kNsPerS) {
    down.u_thrust_I = -p.truth().r_I_m.normalized();
    t += sc.rates.bus_step_ns;
    p.step(t, down);
  }
  ASSERT_TRUE(p.end().has_value());
  EXPECT_EQ(p.end()->reason, EndReason::kContact);
  EXPECT_GT(p.end()->vertical_speed_mps, 0.0);
  EXPECT_GT(p.end()->horizontal_speed_mps, 100.0);
  EXPECT_TRUE(p.truth().contact);
  EXPECT_NEAR(p.truth().altitude_m, 0.0, 1e-6);
  const Vec3 r = p.truth().r_I_m;
  p.step(t + sc.rates.bus_step_ns, down);
  EXPECT_EQ(p.truth().r_I_m, r);
}

TEST(PlantCoreTest, PropellantRunsOutExactlyAndTheEngineStops) {
  Scenario sc = base();
  sc.vehicle.propellant_kg = 1.0;
  PlantCore p(Config{sc});
  const Command burn = hold(p, true, 1.0);
  for (int k = 1; k <= 400; ++k) {  // 2 s: more than 1 kg at 2.07 kg/s
    p.step(k * sc.rates.bus_step_ns, burn);
  }
  EXPECT_DOUBLE_EQ(p.truth().propellant_kg, 0.0);
  EXPECT_NEAR(p.truth().mass_kg, sc.vehicle.dry_mass_kg, 1e-9);
  EXPECT_EQ(p.truth().thrust_N, 0.0);
  ASSERT_TRUE(p.end().has_value());  // the run ends with "propellant exhausted"
  EXPECT_EQ(p.end()->reason, EndReason::kPropellantExhausted);
  EXPECT_NEAR(p.end()->time_s, 1.0 / (sc.vehicle.max_thrust_N / (sc.vehicle.isp_s * kG0_mps2)), 0.01);
}

TEST(PlantCoreTest, BadCommandsAreCountedAndThePreviousOneKept) {
  const Scenario sc = base();
  PlantCore p(Config{sc});
  Command bad = hold(p, true, std::nan(""));
  p.step(sc.rates.bus_step_ns, bad);
  EXPECT_EQ(p.counters().rejected_commands, 1u);
  EXPECT_EQ(p.truth().thrust_N, 0.0);  // the previous command: engine off
  Command low = hold(p, true, 0.01);   // below throttle_min = 0.1
  p.step(2 * sc.rates.bus_step_ns, low);
  EXPECT_EQ(p.counters().throttle_limited, 1u);
  EXPECT_NEAR(p.truth().thrust_N, 0.1 * sc.vehicle.max_thrust_N, 1e-9);
}

TEST(PlantCoreTest, TimeLimitEndsTheRunWithoutContact) {
  Scenario sc = base();
  sc.duration_ns = 1 * kNsPerS;
  PlantCore p(Config{sc});
  const Command off = hold(p, false, 0.0);
  for (int k = 1; k <= 200; ++k) {
    p.step(k * sc.rates.bus_step_ns, off);
  }
  ASSERT_TRUE(p.end().has_value());
  EXPECT_EQ(p.end()->reason, EndReason::kTimeLimit);
  EXPECT_NEAR(p.end()->altitude_m, 100e3, 1.0);
}

TEST(TruthHistoryTest, GivesTheTruthsAfterAnInstantAndTheNewestWhenNone) {
  TruthHistory h(6);
  std::vector<TruthHistory::Entry> out;
  EXPECT_TRUE(h.since(0, out));
  EXPECT_TRUE(out.empty()) << "nothing published yet";
  for (std::uint32_t k = 1; k <= 9; ++k) {
    Truth t;
    t.t_ns = k * 5'000'000LL;
    h.push(k, t);
  }
  EXPECT_EQ(h.size(), 6u);
  // After the command of 20 ms: 25 to 45 ms, seq 5 to 9, oldest first (4 at 20 ms is kept too).
  EXPECT_TRUE(h.since(20'000'000, out));
  ASSERT_EQ(out.size(), 5u);
  EXPECT_EQ(out.front().seq, 5u);
  EXPECT_EQ(out.back().seq, 9u);
  EXPECT_EQ(out.back().truth.t_ns, 45'000'000);
  // Nothing after 45 ms: the newest alone.
  EXPECT_TRUE(h.since(45'000'000, out));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out.front().seq, 9u);
  // After 10 ms: 15 ms was overwritten (20 ms, seq 4, is the oldest kept): the replay has a gap.
  EXPECT_FALSE(h.since(10'000'000, out));
  EXPECT_EQ(out.front().seq, 4u);
}

}  // namespace
}  // namespace lunar::plant

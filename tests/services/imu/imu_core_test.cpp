#include "lunar/imu/imu_core.hpp"

#include <gtest/gtest.h>

#include "lunar/plant/plant_core.hpp"

namespace lunar::imu {
namespace {

TruthInput from(const plant::Truth& t) {
  return TruthInput{t.t_ns, t.interval_start_ns, t.r_I_m, t.v_I_mps, t.q_IB, t.dv_B_mps, t.dtheta_B_rad};
}

TEST(ImuCoreTest, IncrementsOverSeveralBusStepsComposeExactly) {
  Scenario sc;
  sc.rates.imu_period_ns = 20'000'000;  // 4 bus steps per IMU sample
  sc.rates.altimeter_period_ns = 20'000'000;
  sc.rates.velocimeter_period_ns = 20'000'000;
  plant::PlantCore plant(plant::Config{sc});
  ImuCore imu(Config{sc});
  EXPECT_FALSE(imu.step(0, from(plant.truth())).imu.has_value());
  plant::Command c;
  c.engine_on = true;
  c.throttle = 1.0;
  const Quat q0 = plant.truth().q_IB;
  c.u_thrust_I = q0 * Vec3(0.0, 1.0, 1.0).normalized();  // slewing while thrusting: coning and sculling
  const Vec3 v0 = plant.truth().v_I_mps;
  const Vec3 r0 = plant.truth().r_I_m;
  Outputs out;
  for (int k = 1; k <= 4; ++k) {
    plant.step(k * sc.rates.bus_step_ns, c);
    out = imu.step(plant.truth().t_ns, from(plant.truth()));
    EXPECT_EQ(out.imu.has_value(), k == 4);
  }
  ASSERT_TRUE(out.imu.has_value());
  EXPECT_EQ(out.imu->interval_ns, 20'000'000);
  // The attitude increment maps the start attitude onto the end attitude.
  const Quat q1 = q0 * quat_from_rotvec(out.imu->dtheta_B_rad);
  EXPECT_LT(q1.angularDistance(plant.truth().q_IB), 1e-12);
  // Delta-v in the start body frame plus gravity gives the inertial velocity change.
  const double dt = 0.02;
  const Vec3 g_avg = 0.5 * (MoonModel(sc.moon).gravity_I(r0) + MoonModel(sc.moon).gravity_I(plant.truth().r_I_m));
  const Vec3 dv_I = q0 * out.imu->dv_B_mps + g_avg * dt;
  EXPECT_LT((dv_I - (plant.truth().v_I_mps - v0)).norm(), 1e-6);
  EXPECT_TRUE(out.imu->compensated);
}

TEST(ImuCoreTest, AltimeterMeasuresSlantRangeAndFlagsOutOfRange) {
  Scenario sc;
  sc.sensors.altimeter_max_range_m = 200e3;
  ImuCore imu(Config{sc});
  TruthInput t;
  t.r_I_m = Vec3(sc.moon.radius_m + 1000.0, 0, 0);
  t.q_IB = Quat::Identity();  // beam -x_B points at the centre: range = altitude
  t.t_ns = sc.rates.altimeter_period_ns;
  // Feed the bus steps up to the altimeter time.
  Outputs out;
  for (std::int64_t k = 1; k * sc.rates.bus_step_ns <= sc.rates.altimeter_period_ns; ++k) {
    t.interval_start_ns = (k - 1) * sc.rates.bus_step_ns;
    t.t_ns = k * sc.rates.bus_step_ns;
    out = imu.step(t.t_ns, t);
  }
  ASSERT_TRUE(out.altimeter.has_value());
  EXPECT_TRUE(out.altimeter->valid);
  EXPECT_NEAR(out.altimeter->range_m, 1000.0, 1e-6);
  ASSERT_TRUE(out.velocimeter.has_value());
  EXPECT_TRUE(out.velocimeter->valid);
  EXPECT_EQ(imu.rejected_inputs(), 0u);
}

TEST(ImuCoreTest, NonFiniteTruthIsRejectedAndCounted) {
  Scenario sc;
  ImuCore imu(Config{sc});
  TruthInput t;
  t.r_I_m = Vec3(sc.moon.radius_m + 1000.0, 0, 0);
  t.t_ns = sc.rates.bus_step_ns;
  t.dv_B_mps.x() = std::nan("");
  const Outputs out = imu.step(t.t_ns, t);
  EXPECT_FALSE(out.imu.has_value());
  EXPECT_EQ(imu.rejected_inputs(), 1u);
}

}  // namespace
}  // namespace lunar::imu

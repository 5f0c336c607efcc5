#include "lunar/guidance/guidance_core.hpp"

#include <gtest/gtest.h>

#include "lunar/common/schedule.hpp"
#include "lunar/imu/imu_core.hpp"
#include "lunar/plant/plant_core.hpp"

namespace lunar::guidance {
namespace {

Scenario short_burn() {
  Scenario sc;
  sc.guidance.mode = "open_loop";
  sc.guidance.ignition_time_s = 2.0;
  return sc;
}

TEST(GuidanceCoreTest, StrapdownNavigationFollowsTruthThroughIgnitionAndGravityTurn) {
  const Scenario sc = short_burn();
  plant::PlantCore plant(plant::Config{sc});
  imu::ImuCore sensors(imu::Config{sc});
  GuidanceCore gnc(Config{sc});
  const Schedule sched(sc.rates);
  Inputs in;
  plant::Command cmd;
  Outputs out;
  for (int k = 0; k < 60 * 200; ++k) {  // 60 s, ignition at 2 s
    const std::int64_t t = plant.truth().t_ns;
    if (sched.guidance_due(t)) {
      out = gnc.step(t, in);
      in.imu_count = 0;
      cmd.engine_on = out.command.engine_on;
      cmd.throttle = out.command.throttle;
      cmd.u_thrust_I = out.command.u_thrust_I;
    }
    const auto& truth = plant.step(t + sc.rates.bus_step_ns, cmd);
    const auto so = sensors.step(truth.t_ns, {truth.t_ns, truth.interval_start_ns, truth.r_I_m, truth.v_I_mps,
                                              truth.q_IB, truth.dv_B_mps, truth.dtheta_B_rad, truth.contact});
    if (so.imu) {
      in.imu[in.imu_count++] = ImuInput{so.imu->t_ns, so.imu->interval_ns, so.imu->dv_B_mps, so.imu->dtheta_B_rad, 1};
    }
  }
  EXPECT_EQ(out.status.phase, Phase::kBraking);
  EXPECT_TRUE(out.command.engine_on);
  // The plant is up to one guidance period ahead here: attitude and mass barely move in it.
  EXPECT_LT((out.nav.q_IB.angularDistance(plant.truth().q_IB)), 0.01);
  EXPECT_NEAR(out.nav.mass_kg, plant.truth().mass_kg, 0.5);
  EXPECT_EQ(out.status.rejected_samples, 0u);
  EXPECT_EQ(out.status.imu_gaps, 0u);
  // Thrust opposite the surface-relative velocity: the gravity turn's beta = 0.
  const Vec3 v_rel = MoonModel(sc.moon).v_rel_I(out.nav.r_I_m, out.nav.v_I_mps);
  EXPECT_NEAR(out.command.u_thrust_I.dot(-v_rel.normalized()), 1.0, 1e-12);
}

TEST(GuidanceCoreTest, PositionErrorAtMatchingTimesIsCentimetres) {
  const Scenario sc = short_burn();
  plant::PlantCore plant(plant::Config{sc});
  imu::ImuCore sensors(imu::Config{sc});
  GuidanceCore gnc(Config{sc});
  const Schedule sched(sc.rates);
  Inputs in;
  plant::Command cmd;
  double worst = 0.0;
  for (int k = 0; k < 30 * 200; ++k) {
    const std::int64_t t = plant.truth().t_ns;
    if (sched.guidance_due(t)) {
      const Outputs out = gnc.step(t, in);
      in.imu_count = 0;
      worst = std::max(worst, (out.nav.r_I_m - plant.truth().r_I_m).norm());  // same instant t
      cmd.engine_on = out.command.engine_on;
      cmd.throttle = out.command.throttle;
      cmd.u_thrust_I = out.command.u_thrust_I;
    }
    const auto& truth = plant.step(t + sc.rates.bus_step_ns, cmd);
    const auto so = sensors.step(truth.t_ns, {truth.t_ns, truth.interval_start_ns, truth.r_I_m, truth.v_I_mps,
                                              truth.q_IB, truth.dv_B_mps, truth.dtheta_B_rad, truth.contact});
    if (so.imu) {
      in.imu[in.imu_count++] = ImuInput{so.imu->t_ns, so.imu->interval_ns, so.imu->dv_B_mps, so.imu->dtheta_B_rad, 1};
    }
  }
  EXPECT_LT(worst, 0.05);
}

TEST(GuidanceCoreTest, NonFiniteImuSamplesAreRejectedNotPropagated) {
  const Scenario sc;
  GuidanceCore gnc(Config{sc});
  Inputs in;
  in.imu[0] = ImuInput{5'000'000, 5'000'000, Vec3(std::nan(""), 0, 0), Vec3::Zero(), 1};
  in.imu_count = 1;
  const Outputs out = gnc.step(20'000'000, in);
  EXPECT_EQ(out.status.rejected_samples, 1u);
  EXPECT_TRUE(out.nav.r_I_m.allFinite());
}

}  // namespace
}  // namespace lunar::guidance

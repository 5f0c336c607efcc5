#include "lunar/guidance/guidance_core.hpp"

#include <gtest/gtest.h>

#include <deque>
#include <limits>
#include <vector>

#include "../../support/flight.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/common/schedule.hpp"
#include "lunar/common/time.hpp"
#include "lunar/guidance/intake.hpp"
#include "lunar/imu/imu_core.hpp"
#include "lunar/plant/plant_core.hpp"

namespace lunar::guidance {
namespace {

using test::hand_over;

/// The default world (100 km circular orbit, ideal sensors) and an open-loop flight computer
/// that ignites at 2 s.
Config short_burn() {
  Config f;
  f.guidance.mode = GuidanceMode::kOpenLoop;
  f.guidance.ignition_time_s = 2.0;
  return f;
}

TEST(GuidanceCoreTest, StrapdownNavigationFollowsTruthThroughIgnitionAndGravityTurn) {
  const Scenario sc;
  plant::PlantCore plant(plant::Config{sc});
  imu::ImuCore sensors(imu::Config{sc});
  GuidanceCore gnc(short_burn());
  hand_over(gnc, sc);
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
  const Scenario sc;
  plant::PlantCore plant(plant::Config{sc});
  imu::ImuCore sensors(imu::Config{sc});
  GuidanceCore gnc(short_burn());
  hand_over(gnc, sc);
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
  GuidanceCore gnc{Config{}};
  hand_over(gnc, sc);
  Inputs in;
  in.imu[0] = ImuInput{5'000'000, 5'000'000, Vec3(std::nan(""), 0, 0), Vec3::Zero(), 1};
  in.imu_count = 1;
  const Outputs out = gnc.step(20'000'000, in);
  EXPECT_EQ(out.status.rejected_samples, 1u);
  EXPECT_TRUE(out.nav.r_I_m.allFinite());
}

// The intake rule (intake.hpp) on a queue in arrival order whose head is stamped far in the
// future, then a repeat: the node's loop (take while kTake, reject and pop, stop at kLater).
// Before the rule the head was never taken off and every sample behind it waited forever.
TEST(GuidanceIntakeTest, ASampleStampedInTheFutureLeavesTheHeadOfItsQueueRejected) {
  std::deque<std::int64_t> queue = {
      1'000'000'000'000'000, 5'000'000, 10'000'000, 10'000'000, 15'000'000, 20'000'000, 25'000'000};
  GuidanceCore gnc{Config{}};
  hand_over(gnc, Scenario{});
  std::int64_t newest = -1;
  std::vector<std::int64_t> taken;
  const std::int64_t t_cycle = 20'000'000;
  while (!queue.empty()) {
    const SampleIntake v = classify_sample(queue.front(), t_cycle, newest);
    if (v == SampleIntake::kLater) {
      break;
    }
    if (v == SampleIntake::kTake) {
      taken.push_back(queue.front());
      newest = queue.front();
    } else {
      gnc.reject_sample();
    }
    queue.pop_front();
  }
  EXPECT_EQ(taken, (std::vector<std::int64_t>{5'000'000, 10'000'000, 15'000'000, 20'000'000}));
  EXPECT_EQ(queue, (std::deque<std::int64_t>{25'000'000}));            // its own cycle's, waiting
  EXPECT_EQ(gnc.step(t_cycle, Inputs{}).status.rejected_samples, 2u);  // the future one, the repeat

  EXPECT_EQ(classify_sample(20'000'000 + kMaxSampleLeadNs, 20'000'000, -1), SampleIntake::kLater);
  EXPECT_EQ(classify_sample(20'000'001 + kMaxSampleLeadNs, 20'000'000, -1), SampleIntake::kRejectFuture);
  EXPECT_EQ(classify_sample(0, 20'000'000, -1), SampleIntake::kTake);  // the first, at t = 0
  EXPECT_EQ(classify_sample(-5, 20'000'000, -1), SampleIntake::kRejectStale);
  EXPECT_EQ(classify_sample(std::numeric_limits<std::int64_t>::max(), 0, -1), SampleIntake::kRejectFuture);
}

}  // namespace
}  // namespace lunar::guidance

namespace lunar::guidance {
namespace {

/// The nominal flight computer, handed over in the nominal scenario's orbit (the tests give
/// their own commands).
struct ClosedLoop {
  Scenario sc = test::deploy_scenario("nominal");
  GuidanceCore core{test::flight_of(sc)};
  ClosedLoop() { hand_over(core, sc); }
};

// GIVEN a closed-loop computer in orbit WHEN descend comes before arm THEN it is rejected and the
// engine stays off; after arm and descend it waits for the targeted ignition point (engine off,
// wait range reported).
TEST(GuidanceCommandsTest, DescendNeedsArmAndIgnitionWaitsForTheTargetedPoint) {
  ClosedLoop c;
  GuidanceCore& core = c.core;
  Inputs in;
  core.enqueue({s_to_ns(0.02), OperatorCommandType::kDescend, 0.0, 0.0});
  Outputs out = core.step(s_to_ns(0.02), in);
  EXPECT_EQ(out.status.rejected_commands, 1u);
  EXPECT_FALSE(out.status.descent_authorised);
  EXPECT_EQ(out.status.phase, Phase::kCoast);
  core.enqueue({s_to_ns(0.04), OperatorCommandType::kArm, 0.0, 0.0});
  core.enqueue({s_to_ns(0.06), OperatorCommandType::kDescend, 0.0, 0.0});
  core.step(s_to_ns(0.04), in);
  out = core.step(s_to_ns(0.06), in);
  EXPECT_EQ(out.status.phase, Phase::kIgnitionWait);
  EXPECT_TRUE(out.status.armed);
  EXPECT_TRUE(out.status.descent_authorised);
  EXPECT_FALSE(out.command.engine_on);
  EXPECT_GT(out.status.wait_range_m, 1e4);  // the site is 20 deg ahead: too far, wait
  EXPECT_NEAR(out.status.predicted_gate_altitude_m, 500.0, 5.0);
}

// GIVEN the site 10 deg past the 15 km perilune of a 100 x 15 km orbit (descent-orbit-perilune),
// the lander 60 deg before it WHEN armed and go for descent THEN no gravity turn reaches the site,
// and targeting plans the pitched braking phase: too far, wait, with the wait range the rest of
// the arc and the gate at its altitude; with pitched_braking off the site is unreachable.
TEST(GuidanceCommandsTest, BeyondALowPeriluneTargetingPlansAPitchedBrakingPhase) {
  for (const bool pitched : {true, false}) {
    const Scenario sc = test::deploy_scenario("descent-orbit-perilune");
    Config f = test::flight_of(sc);
    f.guidance.pitched_braking = pitched;
    GuidanceCore core(f);
    hand_over(core, sc);
    Inputs in;
    core.enqueue({s_to_ns(0.02), OperatorCommandType::kArm, 0.0, 0.0});
    core.enqueue({s_to_ns(0.04), OperatorCommandType::kDescend, 0.0, 0.0});
    core.step(s_to_ns(0.02), in);
    core.step(s_to_ns(0.04), in);
    const Outputs out = core.step(s_to_ns(0.06), in);
    EXPECT_EQ(out.status.phase, Phase::kIgnitionWait);
    EXPECT_FALSE(out.command.engine_on);
    if (pitched) {
      EXPECT_STREQ(out.status.message, "go for descent (pitched braking): too far, wait");
      EXPECT_GT(out.status.wait_range_m, 1.5e6);  // 70 deg of arc less the 360 km of the burn
      EXPECT_LT(out.status.wait_range_m, 2.0e6);
      EXPECT_GT(out.status.time_to_go_s, 300.0);  // the leg and the turn: minutes
      EXPECT_LT(out.status.time_to_go_s, 900.0);
    } else {
      EXPECT_STREQ(out.status.message, "unreachable: no thrust/mass meets the gate");
      EXPECT_EQ(out.status.wait_range_m, 0.0);
    }
  }
}

// GIVEN an armed computer WHEN abort comes before ignition THEN it stays in orbit, engine off.
TEST(GuidanceCommandsTest, AbortBeforeIgnitionStaysInOrbit) {
  ClosedLoop c;
  GuidanceCore& core = c.core;
  Inputs in;
  core.enqueue({0, OperatorCommandType::kArm, 0.0, 0.0});
  core.enqueue({s_to_ns(0.04), OperatorCommandType::kAbort, 0.0, 0.0});
  core.step(s_to_ns(0.02), in);
  const Outputs out = core.step(s_to_ns(0.04), in);
  EXPECT_EQ(out.status.phase, Phase::kAbort);
  EXPECT_FALSE(out.command.engine_on);
}

// GIVEN a computer receiving no IMU samples WHEN more than imu_timeout_s passes THEN it reports
// safe mode (phase fault) and navigates on its model; a retarget with a bad site is rejected.
TEST(GuidanceCommandsTest, StaleImuPutsTheComputerInSafeMode) {
  ClosedLoop c;
  GuidanceCore& core = c.core;
  Inputs in;
  Outputs out = core.step(s_to_ns(0.02), in);
  EXPECT_FALSE(out.status.safe_mode);
  out = core.step(s_to_ns(0.2), in);
  EXPECT_TRUE(out.status.safe_mode);
  EXPECT_EQ(out.status.phase, Phase::kFault);
  EXPECT_FALSE(out.command.engine_on);
  EXPECT_FALSE(core.enqueue({s_to_ns(0.3), OperatorCommandType::kRetarget, 95.0, 0.0}));
}

}  // namespace
}  // namespace lunar::guidance

namespace lunar::guidance {
namespace {

// GIVEN a flight computer at power-on WHEN it runs before the ground's handover THEN it commands
// nothing and says it waits; WHEN the handover comes THEN its navigation starts from that state
// and covariance, not from anything else.
TEST(GuidanceHandoverTest, NothingIsFlownBeforeTheHandoverAndNavigationStartsFromIt) {
  const Scenario sc = test::deploy_scenario("nominal-stim300");
  GuidanceCore core(test::flight_of(sc));
  Inputs in;
  Outputs out = core.step(0, in);
  EXPECT_FALSE(core.initialised());
  EXPECT_FALSE(out.nav.initialised);
  EXPECT_FALSE(out.command.engine_on);
  EXPECT_STREQ(out.status.message, "waiting for the handover state");
  Handover h = bench::make_handover(sc);
  h.cov_rv[0] = 4.0e4;  // 200 m along x, correlated with v_x
  h.cov_rv[3] = h.cov_rv[18] = 5.0;
  ASSERT_EQ(core.handover(h), HandoverCheck::kAccepted);
  out = core.step(0, in);
  EXPECT_TRUE(out.nav.initialised);
  EXPECT_EQ(out.nav.r_I_m, h.r_I_m);
  EXPECT_EQ(out.nav.v_I_mps, h.v_I_mps);
  for (std::size_t i = 0; i < 36; ++i) {
    EXPECT_EQ(out.nav.cov_rv[i], h.cov_rv[i]) << i;
  }
  // The dispersion is the scenario's: 100 m 1-sigma, not the truth state.
  EXPECT_DOUBLE_EQ(h.cov_rv[7], 100.0 * 100.0);
}

TEST(GuidanceHandoverTest, ABadHandoverIsRefusedWithItsReason) {
  const Scenario sc = test::deploy_scenario("nominal");
  GuidanceCore core(test::flight_of(sc));
  const Handover good = bench::make_handover(sc);
  Handover h = good;
  h.v_I_mps.x() = std::nan("");
  EXPECT_EQ(core.handover(h), HandoverCheck::kNotFinite);
  h = good;
  h.r_I_m = 0.5 * 1737.4e3 * h.r_I_m.normalized();
  EXPECT_EQ(core.handover(h), HandoverCheck::kBelowSurface);
  h = good;
  h.q_IB.coeffs() *= 1.1;
  EXPECT_EQ(core.handover(h), HandoverCheck::kBadAttitude);
  h = good;
  h.cov_rv[7] = -1.0;
  EXPECT_EQ(core.handover(h), HandoverCheck::kBadCovariance);
  h = good;
  h.cov_rv[1] = 1.0;  // not symmetric
  EXPECT_EQ(core.handover(h), HandoverCheck::kBadCovariance);
  h = good;
  h.attitude_sigma_rad.z() = -1e-3;
  EXPECT_EQ(core.handover(h), HandoverCheck::kBadCovariance);
  EXPECT_FALSE(core.initialised());
  EXPECT_STREQ(handover_check_name(HandoverCheck::kBadCovariance), "the covariance is not a covariance");
  EXPECT_EQ(core.handover(good), HandoverCheck::kAccepted);
  EXPECT_TRUE(core.initialised());
}

// GIVEN a flight computer that ignited WHEN a handover arrives THEN it is refused: in flight the
// estimate is the computer's own.
TEST(GuidanceHandoverTest, AHandoverInPoweredFlightIsRefused) {
  Scenario sc;
  GuidanceCore core(short_burn());
  hand_over(core, sc);
  Inputs in;
  for (std::int64_t t = 0; t <= s_to_ns(2.5); t += 20'000'000) {
    core.step(t, in);
  }
  EXPECT_EQ(core.handover(bench::make_handover(sc)), HandoverCheck::kInFlight);
}

TEST(GuidanceConfigTest, AnInconsistentConfigurationIsRefusedAtConstruction) {
  Config f;
  f.vehicle.max_thrust_N = 200e3;  // 20 kN at 10 % on 1600 kg: 12.5 m/s^2 at least, 10.8 allowed
  EXPECT_STREQ(f.check(), "vehicle.throttle_min: the minimum thrust cannot be held near touchdown");
  EXPECT_THROW(GuidanceCore{f}, ConfigError);
  f = Config{};
  f.rates.guidance_period_ns = 7'000'000;
  EXPECT_STREQ(f.check(), "rates.guidance_hz: the period must be a multiple of the IMU period");
  EXPECT_EQ(Config{}.check(), nullptr);
}

}  // namespace
}  // namespace lunar::guidance

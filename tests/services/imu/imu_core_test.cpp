#include "lunar/imu/imu_core.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <vector>

#include "lunar/common/constants.hpp"
#include "lunar/imu/resume.hpp"
#include "lunar/plant/plant_core.hpp"

namespace lunar::imu {
namespace {

TruthInput from(const plant::Truth& t) {
  return TruthInput{t.t_ns, t.interval_start_ns, t.r_I_m, t.v_I_mps, t.q_IB, t.dv_B_mps, t.dtheta_B_rad, t.contact};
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

namespace lunar::imu {
namespace {

/// Feeds n bus steps of a vehicle hovering 500 m up (nadir-pointing beam) into the core.
std::vector<Outputs> hover(ImuCore& core, const Scenario& sc, int n) {
  std::vector<Outputs> out;
  TruthInput t;
  t.r_I_m = Vec3(sc.moon.radius_m + 500.0, 0, 0);
  t.q_IB = Quat::Identity();
  t.v_I_mps = MoonModel(sc.moon).omega_I().cross(t.r_I_m);
  for (int k = 1; k <= n; ++k) {
    t.interval_start_ns = (k - 1) * sc.rates.bus_step_ns;
    t.t_ns = k * sc.rates.bus_step_ns;
    t.dv_B_mps = Vec3(1.62 * 0.005, 0, 0);
    out.push_back(core.step(t.t_ns, t));
  }
  return out;
}

TEST(ImuCoreTest, AltimeterAndVelocimeterErrorsHaveTheirConfiguredStatistics) {
  Scenario sc;
  sc.sensors.altimeter_noise_m = 2.0;
  sc.sensors.altimeter_bias_m = 1.0;
  sc.sensors.altimeter_dropout_probability = 0.1;
  sc.sensors.velocimeter_noise_mps = 0.05;
  sc.sensors.velocimeter_bias_mps = 0.02;
  ImuCore core(Config{sc});
  double sum = 0.0;
  double sum2 = 0.0;
  int valid = 0;
  int dropped = 0;
  double vsum = 0.0;
  int vn = 0;
  for (const auto& o : hover(core, sc, 200000)) {  // 1000 s: 20000 altimeter samples
    if (o.altimeter) {
      if (o.altimeter->valid) {
        const double e = o.altimeter->range_m - 500.0;
        sum += e;
        sum2 += e * e;
        ++valid;
      } else {
        EXPECT_EQ(o.altimeter->status, kStatusDropout);
        ++dropped;
      }
    }
    if (o.velocimeter && o.velocimeter->valid) {
      vsum += o.velocimeter->v_rel_B_mps.x();
      ++vn;
    }
  }
  const double mean = sum / valid;
  const double sd = std::sqrt(sum2 / valid - mean * mean);
  EXPECT_NEAR(mean, 1.0, 4 * 2.0 / std::sqrt(valid));
  EXPECT_NEAR(sd, 2.0, 0.05);
  EXPECT_NEAR(static_cast<double>(dropped) / (valid + dropped), 0.1, 0.01);
  // A common line-of-sight bias b on every beam is a velocity bias b / cos(cant) along -x_B.
  EXPECT_NEAR(vsum / vn, -0.02 / std::cos(20 * kDegToRad), 4 * 0.05 / std::sqrt(vn));
}

TEST(ImuCoreTest, Stim300IncrementsCarryErrorsAndRepeatWithTheSeed) {
  Scenario sc;
  sc.sensors.imu = "stim300";
  ImuCore a(Config{sc});
  ImuCore b(Config{sc});
  sc.seed = 2;
  ImuCore c(Config{sc});
  const auto oa = hover(a, sc, 400);
  const auto ob = hover(b, sc, 400);
  const auto oc = hover(c, sc, 400);
  double err = 0.0;
  for (std::size_t i = 0; i < oa.size(); ++i) {
    ASSERT_TRUE(oa[i].imu.has_value());
    EXPECT_EQ(oa[i].imu->dv_B_mps, ob[i].imu->dv_B_mps);
    EXPECT_EQ(oa[i].imu->dtheta_B_rad, ob[i].imu->dtheta_B_rad);
    err += (oa[i].imu->dv_B_mps - Vec3(1.62 * 0.005, 0, 0)).norm();
  }
  EXPECT_GT(err, 0.0);
  EXPECT_NE(oa[10].imu->dv_B_mps, oc[10].imu->dv_B_mps);
}

}  // namespace
}  // namespace lunar::imu

namespace lunar::imu {
namespace {

TEST(ImuCoreTest, InjectedSensorFaultsShowInTheSampleStatus) {
  Scenario sc;
  sc.faults.push_back(FaultConfig{"imu_dropout", 1.0, 0.5, 0, 0, 0, ""});
  sc.faults.push_back(FaultConfig{"imu_stuck", 2.0, 0.5, 0, 0, 0, ""});
  sc.faults.push_back(FaultConfig{"altimeter_invalid", 3.0, 0.5, 0, 0, 0, ""});
  sc.faults.push_back(FaultConfig{"imu_bias_jump", 4.0, 0.0, 0, 3600.0, 0, ""});  // 1 deg/s
  ImuCore core(Config{sc});
  const auto out = hover(core, sc, 1000);  // 5 s
  const auto at = [&](double t_s) { return out[static_cast<std::size_t>(t_s * 200) - 1]; };
  EXPECT_EQ(at(0.5).imu->status, kStatusValid);
  EXPECT_EQ(at(1.2).imu->status, kStatusDropout);
  EXPECT_EQ(at(1.2).imu->dv_B_mps, Vec3::Zero());
  EXPECT_EQ(at(2.2).imu->status, kStatusValid | kStatusStuck);
  EXPECT_EQ(at(2.2).imu->dv_B_mps, at(2.3).imu->dv_B_mps);
  EXPECT_EQ(at(2.6).imu->status, kStatusValid);
  ASSERT_TRUE(at(3.2).altimeter.has_value());
  EXPECT_FALSE(at(3.2).altimeter->valid);
  EXPECT_TRUE(at(2.5).altimeter->valid);
  EXPECT_NEAR(at(3.9).imu->dtheta_B_rad.x(), 0.0, 1e-12);
  EXPECT_NEAR(at(4.5).imu->dtheta_B_rad.x(), 1.0 * kDegToRad * 0.005, 1e-9);  // ideal IMU + the jump
}

}  // namespace
}  // namespace lunar::imu

namespace lunar::imu {
namespace {

TEST(ImuCoreTest, VelocimeterSolvesTheVelocityFromItsBeams) {
  Scenario sc;
  sc.sensors.velocimeter_max_range_m = 2000.0;
  ImuCore core(Config{sc});
  TruthInput t;
  t.r_I_m = Vec3(sc.moon.radius_m + 500.0, 0, 0);
  t.q_IB = Quat::Identity();  // boresight -x_B at nadir: every beam hits
  t.v_I_mps = MoonModel(sc.moon).omega_I().cross(t.r_I_m) + Vec3(-3.0, 1.5, -0.5);
  Outputs o;
  for (std::int64_t k = 1; k * sc.rates.bus_step_ns <= sc.rates.velocimeter_period_ns; ++k) {
    t.interval_start_ns = (k - 1) * sc.rates.bus_step_ns;
    t.t_ns = k * sc.rates.bus_step_ns;
    o = core.step(t.t_ns, t);
  }
  ASSERT_TRUE(o.velocimeter && o.velocimeter->valid);
  EXPECT_EQ(o.velocimeter->beam_valid_mask, 0xFu);
  EXPECT_LT((o.velocimeter->v_rel_B_mps - Vec3(-3.0, 1.5, -0.5)).norm(), 1e-9);
  // Each beam saw the line-of-sight component.
  const Vec3 b0(-std::cos(20 * kDegToRad), std::sin(20 * kDegToRad), 0.0);
  EXPECT_NEAR(o.velocimeter->beam_los_mps[0], b0.dot(Vec3(-3.0, 1.5, -0.5)), 1e-9);
}

TEST(ImuCoreTest, VelocimeterNeedsThreeBeamsOnTheSurface) {
  Scenario sc;
  sc.sensors.velocimeter_max_range_m = 2000.0;
  ImuCore core(Config{sc});
  TruthInput t;
  t.r_I_m = Vec3(sc.moon.radius_m + 500.0, 0, 0);
  t.v_I_mps = MoonModel(sc.moon).omega_I().cross(t.r_I_m);
  // Tilted 80 deg: the boresight grazes the horizon, beams on one side miss the surface.
  t.q_IB = Quat(Eigen::AngleAxisd(80 * kDegToRad, Vec3::UnitZ()));
  Outputs o;
  for (std::int64_t k = 1; k * sc.rates.bus_step_ns <= sc.rates.velocimeter_period_ns; ++k) {
    t.interval_start_ns = (k - 1) * sc.rates.bus_step_ns;
    t.t_ns = k * sc.rates.bus_step_ns;
    o = core.step(t.t_ns, t);
  }
  ASSERT_TRUE(o.velocimeter.has_value());
  const int valid = std::popcount(o.velocimeter->beam_valid_mask);
  EXPECT_LT(valid, 3);
  EXPECT_FALSE(o.velocimeter->valid);
  EXPECT_EQ(o.velocimeter->status, kStatusOutOfRange);
}

TruthInput truth_at(std::int64_t t_ns) {
  TruthInput t;
  t.t_ns = t_ns;
  t.interval_start_ns = t_ns - 5'000'000;
  return t;
}

TEST(ResumeIntakeTest, StartsAtTheReplaysFirstAndAnswersInThePlantsOrder) {
  ResumeIntake in;
  // Live samples before the replay: held, those before its start dropped when it comes.
  in.offer(11, truth_at(55'000'000), false);
  in.offer(9, truth_at(45'000'000), false);
  in.open();
  EXPECT_FALSE(in.next().has_value()) << "nothing before the replay's first sample";
  in.offer(10, truth_at(50'000'000), true);
  EXPECT_EQ(in.first_seq(), 10u);
  EXPECT_EQ(in.duplicates(), 1u);  // seq 9, before the replay's start
  auto a = in.next();
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->first, 10u);
  EXPECT_EQ(a->second.t_ns, 50'000'000);
  auto b = in.next();  // 11 came live before the replay's copy of it
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->first, 11u);
  in.offer(11, truth_at(55'000'000), true);  // the replay's copy: a duplicate
  in.offer(13, truth_at(65'000'000), false);
  EXPECT_FALSE(in.next().has_value()) << "12 is not in yet: 13 waits";
  in.offer(12, truth_at(60'000'000), true);
  EXPECT_EQ(in.next()->first, 12u);
  EXPECT_EQ(in.next()->first, 13u);
  EXPECT_FALSE(in.next().has_value());
  EXPECT_EQ(in.duplicates(), 2u);
  EXPECT_EQ(in.answered(), 4u);
  EXPECT_EQ(in.overflows(), 0u);
}

TEST(ResumeIntakeTest, HoldsEverythingUntilOpenAndRefusesBeyondItsCapacity) {
  ResumeIntake in(3);
  in.offer(5, truth_at(25'000'000), true);
  in.offer(6, truth_at(30'000'000), false);
  in.offer(7, truth_at(35'000'000), false);
  EXPECT_FALSE(in.next().has_value()) << "the writers are not matched yet";
  in.offer(8, truth_at(40'000'000), false);
  EXPECT_EQ(in.overflows(), 1u);
  EXPECT_EQ(in.held(), 3u);
  in.open();
  EXPECT_EQ(in.next()->first, 5u);
  EXPECT_EQ(in.next()->first, 6u);
  EXPECT_EQ(in.next()->first, 7u);
  EXPECT_FALSE(in.next().has_value()) << "8 was refused: it never comes out";
}

// A restarted emulator (a fresh core reset at the replay's first interval) gives the same IMU
// increments as the one that was never killed, sample by sample (ideal IMU: no noise to differ).
TEST(ResumeIntakeTest, AResumedCoreAnswersLikeTheUninterruptedOne) {
  Scenario sc;
  sc.rates.imu_period_ns = 10'000'000;  // 2 bus steps per IMU sample
  plant::PlantCore plant(plant::Config{sc});
  ImuCore whole(Config{sc});
  whole.step(0, from(plant.truth()));
  plant::Command c;
  c.engine_on = true;
  c.throttle = 0.7;
  c.u_thrust_I = Vec3(0.3, 1.0, 0.2).normalized();
  std::vector<TruthInput> truths;
  for (int k = 1; k <= 40; ++k) {
    plant.step(k * 5'000'000LL, c);
    truths.push_back(from(plant.truth()));
  }
  std::vector<ImuOutput> expected;
  for (const auto& t : truths) {
    if (auto o = whole.step(t.t_ns, t).imu) {
      expected.push_back(*o);
    }
  }
  // Killed after the sample of 100 ms (the last command's instant): the replay starts at the
  // truth of 105 ms, whose interval starts at 100 ms.
  ImuCore resumed(Config{sc});
  ResumeIntake in;
  in.open();
  for (std::size_t k = 20; k < truths.size(); ++k) {  // truths[k] is at (k + 1) * 5 ms
    in.offer(static_cast<std::uint32_t>(k + 2), truths[k], true);
  }
  bool first = true;
  std::vector<ImuOutput> got;
  while (auto n = in.next()) {
    if (first) {
      resumed.reset(n->second.interval_start_ns);
      first = false;
    }
    if (auto o = resumed.step(n->second.t_ns, n->second).imu) {
      got.push_back(*o);
    }
  }
  ASSERT_EQ(resumed.rejected_inputs(), 0u);
  ASSERT_EQ(got.size(), 10u);  // 110 ms to 200 ms
  for (std::size_t i = 0; i < got.size(); ++i) {
    const ImuOutput& e = expected[expected.size() - got.size() + i];
    EXPECT_EQ(got[i].t_ns, e.t_ns);
    EXPECT_EQ(got[i].interval_ns, e.interval_ns);
    EXPECT_LT((got[i].dv_B_mps - e.dv_B_mps).norm(), 1e-12) << "sample " << i;
    EXPECT_LT((got[i].dtheta_B_rad - e.dtheta_B_rad).norm(), 1e-15) << "sample " << i;
  }
  EXPECT_EQ(got.front().t_ns, 110'000'000);
}

}  // namespace
}  // namespace lunar::imu

// The flight computer allocates nothing after construction: every operator new of this test
// binary is counted around GuidanceCore::step and enqueue through a whole closed-loop descent
// (coast, ignition wait, braking with a retarget, terminal, to contact), with the analytical predictor, and through
// the first seconds of braking with the numerical one.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <set>
#include <string>

#include "lunar/common/schedule.hpp"
#include "lunar/common/time.hpp"
#include "lunar/guidance/guidance_core.hpp"
#include "lunar/imu/imu_core.hpp"
#include "lunar/plant/plant_core.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// The replacement operators below pair malloc with free on purpose.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1);
  if (void* p = std::malloc(n == 0 ? 1 : n)) {
    return p;
  }
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace lunar::guidance {
namespace {

imu::TruthInput to_imu(const plant::Truth& t) {
  imu::TruthInput in;
  in.t_ns = t.t_ns;
  in.interval_start_ns = t.interval_start_ns;
  in.r_I_m = t.r_I_m;
  in.v_I_mps = t.v_I_mps;
  in.q_IB = t.q_IB;
  in.dv_B_mps = t.dv_B_mps;
  in.dtheta_B_rad = t.dtheta_B_rad;
  in.contact = t.contact;
  return in;
}

struct Flight {
  long allocations = 0;
  std::set<std::string> phases;
};

Flight fly(Scenario sc) {
  plant::PlantCore plant(plant::Config{sc});
  imu::ImuCore sensors(imu::Config{sc});
  GuidanceCore gnc(Config{sc});
  const std::vector<OperatorCommand> timeline = timeline_commands(sc);
  const Schedule sched(sc.rates);
  Inputs gin;
  plant::Command cmd;
  cmd.u_thrust_I = plant.truth().q_IB * Vec3::UnitX();
  Flight f;
  sensors.step(0, to_imu(plant.truth()));
  const long before_enqueue = g_allocations.load();
  for (const OperatorCommand& c : timeline) {
    gnc.enqueue(c);
  }
  f.allocations += g_allocations.load() - before_enqueue;
  while (true) {
    const std::int64_t t = plant.truth().t_ns;
    if (sched.guidance_due(t)) {
      const long before = g_allocations.load();
      const Outputs out = gnc.step(t, gin);
      f.allocations += g_allocations.load() - before;
      f.phases.insert(phase_name(out.status.phase));
      gin.imu_count = 0;
      gin.altimeter.reset();
      gin.velocimeter.reset();
      cmd.engine_on = out.command.engine_on;
      cmd.throttle = out.command.throttle;
      cmd.u_thrust_I = out.command.u_thrust_I;
    }
    const plant::Truth& truth = plant.step(t + sched.bus_step_ns(), cmd);
    if (plant.end()) {
      break;
    }
    const imu::Outputs so = sensors.step(truth.t_ns, to_imu(truth));
    if (so.imu) {
      const auto& s = *so.imu;
      gin.imu[gin.imu_count++] = ImuInput{s.t_ns, s.interval_ns, s.dv_B_mps, s.dtheta_B_rad, s.status};
    }
    if (so.altimeter) {
      gin.altimeter =
          AltimeterInput{so.altimeter->t_ns, so.altimeter->range_m, so.altimeter->valid, so.altimeter->contact};
    }
    if (so.velocimeter) {
      gin.velocimeter = VelocimeterInput{so.velocimeter->t_ns, so.velocimeter->v_rel_B_mps, so.velocimeter->valid};
    }
  }
  return f;
}

TEST(GuidanceNoAllocTest, AWholeClosedLoopDescentAllocatesNothingInStep) {
  static_assert(noexcept(std::declval<GuidanceCore&>().step(0, std::declval<const Inputs&>())));
  static_assert(noexcept(std::declval<GuidanceCore&>().enqueue(std::declval<const OperatorCommand&>())));
  const Scenario sc = load_scenario(std::string(LUNAR_SOURCE_DIR) + "/deploy/scenarios/retarget.yaml");
  const Flight f = fly(sc);
  EXPECT_EQ(f.allocations, 0);
  // (The run ends at contact, before a cycle in the touchdown phase.)
  for (const char* p : {"coast", "ignition_wait", "braking", "terminal"}) {
    EXPECT_TRUE(f.phases.count(p)) << "the flight never reached " << p;
  }
}

TEST(GuidanceNoAllocTest, TheNumericalPredictorAllocatesNothingEither) {
  Scenario sc = load_scenario(std::string(LUNAR_SOURCE_DIR) + "/deploy/scenarios/nominal.yaml");
  sc.guidance.predictor = "numerical";
  sc.duration_ns = s_to_ns(90.0);  // ignition near 71 s: some 18 s of braking
  const Flight f = fly(sc);
  EXPECT_EQ(f.allocations, 0);
  EXPECT_TRUE(f.phases.count("braking"));
}

}  // namespace
}  // namespace lunar::guidance

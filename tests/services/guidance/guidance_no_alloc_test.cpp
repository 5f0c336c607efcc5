// The flight computer allocates nothing after construction: every operator new of this test
// binary is counted around GuidanceCore::step and enqueue through a whole closed-loop descent
// (coast, ignition wait, braking with a retarget, terminal, to contact), with the analytical
// predictor, and through the first seconds of braking with the numerical one. The flight is the
// bench's own in-process run, observed through its guidance hook.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "../../support/alloc_counter.hpp"
#include "lunar/bench/inprocess.hpp"
#include "lunar/common/time.hpp"
#include "lunar/guidance/guidance_core.hpp"

namespace lunar::guidance {
namespace {

struct CountingHook : bench::GuidanceHook {
  long allocations = 0;
  long before = 0;
  std::set<std::string> phases;
  void before_call() override { before = test::g_allocations.load(); }
  void after_enqueue() override { allocations += test::g_allocations.load() - before; }
  void after_step(const Outputs& out) override {
    allocations += test::g_allocations.load() - before;
    phases.insert(phase_name(out.status.phase));  // (may allocate: after the count)
  }
};

CountingHook fly(const Scenario& sc) {
  CountingHook hook;
  bench::run_inprocess(sc, nullptr, nullptr, 1000, nullptr, nullptr, &hook);
  return hook;
}

TEST(GuidanceNoAllocTest, AWholeClosedLoopDescentAllocatesNothingInStep) {
  static_assert(noexcept(std::declval<GuidanceCore&>().step(0, std::declval<const Inputs&>())));
  static_assert(noexcept(std::declval<GuidanceCore&>().enqueue(std::declval<const OperatorCommand&>())));
  const Scenario sc = load_scenario(std::string(LUNAR_SOURCE_DIR) + "/deploy/scenarios/retarget.yaml");
  const CountingHook f = fly(sc);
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
  const CountingHook f = fly(sc);
  EXPECT_EQ(f.allocations, 0);
  EXPECT_TRUE(f.phases.count("braking"));
}

}  // namespace
}  // namespace lunar::guidance

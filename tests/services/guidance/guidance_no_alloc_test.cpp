// The flight computer allocates nothing after construction: every allocation of this test
// binary (operator new in all its forms, malloc, calloc, realloc) is counted around
// GuidanceCore::step and enqueue through a whole closed-loop descent (coast, ignition wait,
// braking with a retarget, terminal, to contact), with the analytical predictor, and through the
// first seconds of braking with the numerical one; and a descent with the pitched braking phase
// (descent-orbit-perilune). The flight is the bench's own in-process run, observed through its
// guidance hook.
#include <gtest/gtest.h>

#include <cstdio>
#include <set>
#include <string>

#include "../../support/alloc_counter.hpp"
#include "lunar/bench/flight.hpp"
#include "lunar/bench/inprocess.hpp"
#include "lunar/common/time.hpp"
#include "lunar/guidance/guidance_core.hpp"

namespace lunar::guidance {
namespace {

struct CountingHook : bench::GuidanceHook {
  long allocations = 0;
  long before = 0;
  std::set<std::string> phases;
  std::set<std::string> messages;
  void before_call() override { before = test::g_allocations.load(); }
  void after_enqueue() override { allocations += test::g_allocations.load() - before; }
  void after_step(const Outputs& out) override {
    allocations += test::g_allocations.load() - before;
    phases.insert(phase_name(out.status.phase));  // (may allocate: after the count)
    messages.insert(out.status.message);
  }
  /// Every status message of the flight fits GuidanceStatus.message (string<64>).
  void expect_messages_fit() const {
    for (const std::string& m : messages) {
      EXPECT_LE(m.size(), 64u) << m;
    }
  }
};

CountingHook fly(const Scenario& sc, const Config& flight) {
  CountingHook hook;
  bench::run_inprocess(sc, flight, nullptr, nullptr, 1000, nullptr, nullptr, &hook);
  return hook;
}
CountingHook fly(const Scenario& sc) {
  return fly(sc, bench::load_flight_for(sc));
}

TEST(GuidanceNoAllocTest, TheCounterSeesEveryAllocationFunction) {
  // The positive control: each counted function, called once, moves the counter.
  std::printf("allocation counter: %s\n", test::counting_method());
  for (const auto& [function, moved] : test::count_each_allocation_function()) {
    std::printf("  %s: counter +%ld\n", function.c_str(), moved);
    EXPECT_GE(moved, 1) << function << " was not counted";
  }
}

TEST(GuidanceNoAllocTest, AWholeClosedLoopDescentAllocatesNothingInStep) {
  static_assert(noexcept(std::declval<GuidanceCore&>().step(0, std::declval<const Inputs&>())));
  static_assert(noexcept(std::declval<GuidanceCore&>().enqueue(std::declval<const OperatorCommand&>())));
  static_assert(noexcept(std::declval<GuidanceCore&>().handover(std::declval<const Handover&>())));
  const Scenario sc = load_scenario(std::string(LUNAR_SOURCE_DIR) + "/deploy/scenarios/retarget.yaml");
  const CountingHook f = fly(sc);
  EXPECT_EQ(f.allocations, 0);
  f.expect_messages_fit();
  // (The run ends at contact, before a cycle in the touchdown phase.)
  for (const char* p : {"coast", "ignition_wait", "braking", "terminal"}) {
    EXPECT_TRUE(f.phases.count(p)) << "the flight never reached " << p;
  }
}

TEST(GuidanceNoAllocTest, TheNumericalPredictorAllocatesNothingEither) {
  Scenario sc = load_scenario(std::string(LUNAR_SOURCE_DIR) + "/deploy/scenarios/nominal.yaml");
  Config flight = bench::load_flight_for(sc);
  flight.guidance.predictor = PredictorKind::kNumerical;
  sc.duration_ns = s_to_ns(90.0);  // ignition near 71 s: some 18 s of braking
  const CountingHook f = fly(sc, flight);
  EXPECT_EQ(f.allocations, 0);
  EXPECT_TRUE(f.phases.count("braking"));
}

TEST(GuidanceNoAllocTest, PitchedBrakingAllocatesNothing) {
  // This one flies on the flight build too (FLIGHT_TESTS), whose counter interposes instead of
  // hooking: its positive control first, so a counter that sees nothing cannot pass it.
  for (const auto& [function, moved] : test::count_each_allocation_function()) {
    ASSERT_GE(moved, 1) << function << " was not counted (" << test::counting_method() << ")";
  }
  const Scenario sc = load_scenario(std::string(LUNAR_SOURCE_DIR) + "/deploy/scenarios/descent-orbit-perilune.yaml");
  const CountingHook f = fly(sc);
  EXPECT_EQ(f.allocations, 0);
  f.expect_messages_fit();
  for (const char* m : {"go for descent (pitched braking): too far, wait", "ignition: pitched braking",
                        "braking: pitched, holding the altitude", "braking: predictor-corrector"}) {
    EXPECT_TRUE(f.messages.count(m)) << "the flight never said " << m;
  }
  EXPECT_TRUE(f.phases.count("terminal"));
}

}  // namespace
}  // namespace lunar::guidance

#pragma once
/// The same lockstep schedule as the multi-process bench, with the cores called directly in one
/// process and no DDS: the baseline that tells what the transport costs, and a cross-check that
/// the distributed run reaches the same end state.

#include <cstdint>
#include <map>
#include <optional>
#include <ostream>
#include <string>

#include "lunar/common/outcome.hpp"
#include "lunar/common/scenario.hpp"
#include "lunar/common/trajectory_recorder.hpp"
#include "lunar/guidance/guidance_core.hpp"
#include "lunar/plant/plant_core.hpp"

namespace lunar::bench {

struct InprocessResult {
  std::uint64_t steps = 0;
  double sim_time_s = 0.0;
  std::optional<Touchdown> touchdown;
  plant::Truth final_truth;
  bool guidance_aborted = false;  ///< the flight computer's status reported the abort phase
  /// Times the flight computer entered safe mode (its status's flag rising).
  std::uint64_t safe_mode_entries = 0;
  /// What each core applied of its configuration (plant, imu, guidance: OUT/applied/*.json).
  std::map<std::string, std::map<std::string, double>> applied;
};

/// Observer of the flight computer's calls in an in-process run (benchmarks time them, tests
/// count what they allocate): called right before and right after every enqueue of the
/// scenario's timeline and every GuidanceCore::step.
struct GuidanceHook {
  virtual ~GuidanceHook() = default;
  virtual void before_call() {}
  virtual void after_enqueue() {}
  virtual void after_step(const guidance::Outputs& /*out*/) {}
};

/// The flight computer of an in-process run: the guidance core called directly (the default), or
/// the same core behind something else, e.g. a board's firmware over the CAN codec (tests/hil).
class FlightComputer {
 public:
  virtual ~FlightComputer() = default;
  virtual void handover(const guidance::Handover& h) = 0;
  virtual void enqueue(const guidance::OperatorCommand& c) = 0;
  /// One guidance cycle at t_ns with the samples stamped up to t_ns.
  virtual guidance::Outputs step(std::int64_t t_ns, const guidance::Inputs& in) = 0;
};

/// Runs the scenario to its end. Called every progress_every steps with the current truth.
/// With trace, writes one CSV row per second of sim time (and at every phase change) of truth
/// and guidance status: what a flight-software engineer looks at first.
InprocessResult run_inprocess(const Scenario& sc, void (*progress)(const plant::Truth&, void*) = nullptr,
                              void* user = nullptr, std::uint64_t progress_every = 1000, std::ostream* trace = nullptr,
                              TrajectoryRecorder* trajectory = nullptr, GuidanceHook* hook = nullptr);
/// The same with the flight configuration given (a test's variant of the scenario's file); it
/// must agree with the scenario (check_flight_agrees), else ConfigError.
InprocessResult run_inprocess(const Scenario& sc, const guidance::Config& flight,
                              void (*progress)(const plant::Truth&, void*) = nullptr, void* user = nullptr,
                              std::uint64_t progress_every = 1000, std::ostream* trace = nullptr,
                              TrajectoryRecorder* trajectory = nullptr, GuidanceHook* hook = nullptr);
/// The same with the flight computer given (its configuration must be flight's).
InprocessResult run_inprocess(const Scenario& sc, const guidance::Config& flight, FlightComputer& computer,
                              std::ostream* trace = nullptr);

}  // namespace lunar::bench

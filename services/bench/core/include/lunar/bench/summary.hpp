#pragma once
/// The run summary and its JSON form: a stable schema scripts rely on (see README).

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "lunar/common/outcome.hpp"
#include "lunar/common/scenario.hpp"

namespace lunar::bench {

/// Version of the JSON summary schema; bump on any incompatible change.
inline constexpr int kSummarySchemaVersion = 1;

struct ProcessRecord {
  std::string name;
  int pid = 0;
  std::optional<int> exit_code;  ///< null when it never started
};

struct RunSummary {
  std::string scenario;
  std::string scenario_file;
  std::string mode;  ///< "lockstep", "realtime" or "inprocess"
  int domain_id = 0;
  std::vector<ProcessRecord> processes;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;      ///< the whole run: start-up, discovery, run, shut-down
  double run_wall_time_s = 0.0;  ///< from START to the end of the run: what the real-time factor uses
  std::uint64_t steps = 0;
  std::uint64_t overruns = 0;
  Verdict verdict = Verdict::kFailed;
  std::vector<LimitResult> limits;
  std::optional<Touchdown> touchdown;
  std::string digest;         ///< combined digest of every recorded stream ("" without monitor)
  std::uint64_t samples = 0;  ///< samples recorded by the monitor
  std::uint64_t gaps = 0;     ///< samples the monitor found missing (header.seq gaps)
  std::string message;        ///< one line for people: what happened
  /// The flight computer reported its abort phase during the run (GuidanceStatus telemetry, or
  /// the core's status in process): what makes a run without a landing `aborted`.
  bool guidance_aborted = false;
  /// In process: the times the flight computer entered safe mode (multi-process: the monitor's
  /// digest.json has them; absent here).
  std::optional<std::uint64_t> safe_mode_entries;
  std::string out_dir;
};

/// Real-time factor: simulated seconds per wall second of the run phase (0 when none elapsed).
double real_time_factor(const RunSummary& s);

/// Fills verdict and limits from what happened, unless the verdict is already kFailed or
/// kAborted (an interrupted run): a contact inside the crash envelope is landed, outside it
/// crashed (whatever the timeline said); no contact is aborted when the flight computer flew its
/// abort (s.guidance_aborted), else no_touchdown. The scenario's timeline is not consulted.
void judge_run(RunSummary& s, const Scenario& sc);

/// Exit code of lunar-bench run: 0 the verdict is the expected one (the scenario's
/// expect_verdict, "landed" by default) and all limits passed, 1 otherwise, 3 a service failed.
int exit_code(const RunSummary& s, const std::string& expect_verdict = "landed");

nlohmann::json to_json(const RunSummary& s);

/// The few lines printed at the end of a run.
std::string human_summary(const RunSummary& s);

}  // namespace lunar::bench

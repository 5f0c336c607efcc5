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

/// A service that died mid-run, and what the bench did about it (the scenario's `restart:`).
struct ServiceDeath {
  std::string service;      ///< its name without "lunar-" (monitor, plant, imu, guidance, ...)
  int pid = 0;              ///< the process that died
  int exit_code = 0;        ///< 128 + the signal when a signal killed it
  double sim_time_s = 0.0;  ///< the truth's time when the bench saw the death [s]
  /// From the bench's own SIGKILL (a kill_service fault) to the exit seen [s]; nullopt when the
  /// bench did not kill it.
  std::optional<double> detected_after_s;
  /// From its last heartbeat to the exit seen [s] (nullopt: never heard).
  std::optional<double> since_heartbeat_s;
  std::string action;  ///< "restarted" or "failed"
  int new_pid = 0;     ///< restarted: the new process
  int segment = 0;     ///< restarted monitor: its recording segment
};

/// One segment of the recording: the first, and one more per restart of the monitor.
struct RecordingSegment {
  int segment = 0;                 ///< 0 the first, N after the N-th restart of the monitor
  std::string file;                ///< OUT/recording.mcap, OUT/recording-N.mcap
  bool complete = false;           ///< its monitor wrote the end (digest-N.json); a killed one's is cut short
  std::uint64_t samples = 0;       ///< complete: the samples its digest covers
  std::uint64_t gaps = 0;          ///< complete: samples missing by sequence number inside it
  std::uint64_t before_first = 0;  ///< what its writers sent before it started (earlier segments or lost)
  std::uint64_t non_finite = 0;    ///< complete: its samples with a NaN or an infinity (recorded, counted)
};

struct RunSummary {
  std::string scenario;
  std::string scenario_file;
  std::string mode;  ///< "lockstep", "realtime" or "inprocess"
  int domain_id = 0;
  bool secure = false;     ///< every participant under DDS Security (--secure)
  std::string hosts_file;  ///< --hosts: the services spread over hosts ("": all on the bench's)
  std::vector<ProcessRecord> processes;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;      ///< the whole run: start-up, discovery, run, shut-down
  double run_wall_time_s = 0.0;  ///< from START to the end of the run: what the real-time factor uses
  std::uint64_t steps = 0;
  std::uint64_t overruns = 0;
  Verdict verdict = Verdict::kFailed;
  std::vector<LimitResult> limits;
  std::optional<Touchdown> touchdown;
  std::string digest;                      ///< combined digest of every recorded stream ("" without monitor)
  std::uint64_t samples = 0;               ///< samples recorded by the monitor
  std::uint64_t gaps = 0;                  ///< samples the monitor found missing (header.seq gaps)
  std::uint64_t non_finite = 0;            ///< samples the monitor recorded with a NaN or an infinity in them
  std::string message;                     ///< one line for people: what happened
  std::vector<ServiceDeath> deaths;        ///< every service that died before STOP, in order
  std::vector<RecordingSegment> segments;  ///< multi-process runs with a monitor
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

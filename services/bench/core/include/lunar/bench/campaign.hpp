#pragma once
/// Campaigns (`lunar-bench campaign CAMPAIGN.yaml`): many runs of one base scenario, with sweeps
/// (every combination of listed values), Monte Carlo dispersions (a master seed, uniform, normal
/// and truncated normal draws), faults added to every run and pass criteria beyond the
/// scenario's own limits. This part is pure: the file's validation, the runs' resolved scenarios
/// (YAML text a single `lunar-bench run` replays), each run's judgement from what its bench wrote,
/// and the reports (JUnit XML, CSV, HTML). No processes, no clock (campaign_runner runs them).

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace lunar::bench {

/// A random draw of one scenario field per run.
struct Dispersion {
  enum class Kind { kUniform, kNormal, kTruncatedNormal };
  std::string field;  ///< dotted path in the scenario ("vehicle.isp_s")
  Kind kind = Kind::kNormal;
  double mean = 0.0;  ///< normal, truncated normal (default: the base scenario's value)
  double sigma = 0.0;
  double min = 0.0;  ///< uniform, truncated normal
  double max = 0.0;
};

/// One swept field and its values (the runs take every combination of all sweeps).
struct Sweep {
  std::string field;
  std::vector<double> values;
};

/// A named set of faults: the campaign's `cases` are one more sweep dimension (outermost), each
/// run flying the faults of its case (e.g. none, a thrust loss, an IMU dropout).
struct FaultCase {
  std::string name;
  std::vector<std::string> faults_yaml;  ///< scenario faults, as YAML text of each mapping
};

/// What a run must also meet, beyond the scenario's verdict and limits.
struct PassCriteria {
  std::optional<double> propellant_margin_kg;  ///< at least this much left at touchdown
  bool no_safe_mode = false;                   ///< guidance never entered safe mode
  bool zero_recording_gaps = true;             ///< the recording lost no sample
};

struct Campaign {
  std::string file;  ///< where it was loaded from
  std::string dir;   ///< its folder (paths in it are relative to it)
  std::string name;
  std::string base_file;     ///< the base scenario, absolute
  std::uint64_t seed = 1;    ///< master seed
  int samples = 1;           ///< Monte Carlo samples per sweep point
  double run_timeout_s = 0;  ///< each run's wall limit (0: the bench's default for the scenario)
  std::vector<Sweep> sweeps;
  std::vector<Dispersion> dispersions;
  /// Faults added to every run (the scenario's `faults:` entries, as YAML text of each mapping).
  std::vector<std::string> faults_yaml;
  /// Fault cases (empty: one case, no faults of its own).
  std::vector<FaultCase> cases;
  /// Overrides of the base scenario's touchdown limits (`limits:` fields of the scenario).
  std::map<std::string, double> limits;
  PassCriteria pass;
};

struct RunPlan;

/// The most runs a campaign may have in all (samples x cases x sweep points).
inline constexpr int kMaxCampaignRuns = 100'000;

/// Loads and validates a campaign file: throws ConfigError "FILE: FIELD = VALUE: BOUND" on the first
/// bad field (including a dispersion or sweep of a field the scenario does not have, and any
/// run whose resolved scenario would not load). The validation plans every run: with plans, they
/// are kept there (what plan_runs would give).
Campaign load_campaign(const std::string& path, std::vector<RunPlan>* plans = nullptr);
/// The same from text; file names it in messages, dir resolves its relative paths. max_runs
/// lowers the bound on the runs in all (the fuzz target's, whose every input must plan in well
/// under its time limit: a run takes about 1 ms to plan and check in a release build, 3.5 ms
/// under the sanitizers).
Campaign parse_campaign(const std::string& yaml_text, const std::string& file, const std::string& dir,
                        std::vector<RunPlan>* plans = nullptr, int max_runs = kMaxCampaignRuns);

/// One planned run.
struct RunPlan {
  int index = 0;
  std::string id;          ///< "0042"
  std::string case_name;   ///< its fault case ("" without cases)
  std::uint64_t seed = 1;  ///< the scenario seed of this run (sensor noise, the handover's dispersion)
  /// Every swept and dispersed field and the value this run gives it, in the campaign's order.
  std::vector<std::pair<std::string, double>> params;
  std::string scenario_yaml;  ///< the resolved scenario (its flight file absolute, or "flight.yaml")
  /// The run's flight configuration overlay (runs/ID/flight.yaml: `base:` the scenario's, plus the
  /// run's flight.* fields and its site), "" when the scenario's flight file is flown unchanged.
  std::string flight_yaml;
};

/// Every run of the campaign, deterministic in its seed: sweeps outermost (in file order), then
/// the Monte Carlo samples. Each run's draws come from its own stream (master seed, run index).
std::vector<RunPlan> plan_runs(const Campaign& c);

/// The result of one run, as the campaign judges it.
struct RunResult {
  int index = 0;
  std::string id;
  /// pass, fail (a criterion not met) or error (the run itself broke: crash, hang, bad exit).
  std::string status = "error";
  std::vector<std::string> failures;  ///< each violated criterion with its value and limit
  std::string error;                  ///< why the run broke (status error)
  std::string verdict;                ///< the bench's (landed, crashed, ...), "" when none
  double wall_time_s = 0.0;
  nlohmann::json touchdown;  ///< the bench's touchdown object (null: none)
  nlohmann::json applied;    ///< what the services applied, as they reported it (null: none)
  nlohmann::json end;        ///< the bench's end state (how the run ended, touchdown or not)
  nlohmann::json limits;     ///< the bench's limits: [{name, limit, value, pass}]
  std::vector<std::pair<std::string, double>> params;
  std::string case_name;
  std::uint64_t seed = 0;
  std::uint64_t gaps = 0;
  std::uint64_t safe_mode_entries = 0;
};

/// Judges a run from its bench's exit code and what it wrote (run.json's summary, the monitor's
/// digest.json; either null when missing). error_hint: why the runner thinks it broke ("" when
/// the process exited by itself).
RunResult judge_run(const Campaign& c, const RunPlan& plan, int exit_code, const nlohmann::json& summary,
                    const nlohmann::json& digest, const std::string& error_hint, double wall_time_s);

/// The service that applies a field (plant, imu, guidance), "" for one no service reports (the
/// site, the handover and the crash limits, which the bench itself reads from the scenario).
std::string applying_service(const std::string& field);

/// Checks that every parameter of the run reached the process that flies it. applied is
/// {service: {path: value}} as the services reported it (OUT/applied/*.json); a parameter not
/// reported, or with another value, is a failure of the run naming it, the value drawn and the one
/// applied. Sets r.applied.
void check_applied(const RunPlan& plan, const nlohmann::json& applied, RunResult& r);

/// result.json of a run, and back (for --resume).
nlohmann::json result_to_json(const RunResult& r);
RunResult result_from_json(const nlohmann::json& j);

/// The runs of an in-process campaign to fly again on the multi-process bench: the worst (an
/// error, else a failure, else the hardest touchdown) and k - 1 others drawn from the seed.
/// Returns indices into results.
std::vector<std::size_t> refly_sample(const std::vector<RunResult>& results, int k, std::uint64_t seed);

/// The multi-process re-flight of an in-process run: pass when its touchdown (and end state)
/// is the in-process run's to the last digit, else a failure saying what differs.
RunResult judge_refly(const RunResult& inprocess, const nlohmann::json& inprocess_summary, int exit_code,
                      const nlohmann::json& multiprocess_summary, double wall_time_s);

/// The reports: JUnit XML (one testcase per run; with refly, a second suite of the multi-process
/// re-flights), CSV (inputs and outcomes per run), HTML with the plots' SVG given (name -> SVG
/// text, drawn by the runner) and links to each run's folder.
std::string junit_xml(const Campaign& c, const std::vector<RunResult>& results, double wall_time_s,
                      const std::vector<RunResult>& refly = {});
std::string runs_csv(const Campaign& c, const std::vector<RunResult>& results);
std::string report_html(const Campaign& c, const std::vector<RunResult>& results,
                        const std::vector<std::pair<std::string, std::string>>& plots_svg, double wall_time_s);

/// Counts of a set of results: pass, fail, error.
struct CampaignTally {
  int pass = 0;
  int fail = 0;
  int error = 0;
};
CampaignTally tally(const std::vector<RunResult>& results);

/// Text escaped for XML and HTML (&, <, >, ", ').
std::string xml_escape(const std::string& s);

}  // namespace lunar::bench

#pragma once
/// lunar-bench campaign: runs a campaign's benches side by side as OS processes (each a full
/// `lunar-bench run` in lockstep on a DDS domain of its own slot), or submits them to Slurm as a
/// job array, watches each with a deadline, judges them, and writes the reports. See services/bench/README.md,
/// "Campaigns".

#include <string>
#include <vector>

namespace lunar::bench {

struct CampaignOptions {
  std::string campaign_file;
  std::string out_dir;     ///< default out/campaigns/<name>
  int jobs = 0;            ///< benches at once (0: as many as the processors; on Slurm, as many as it gives)
  bool resume = false;     ///< skip the runs a result.json says are finished (same scenario)
  bool inprocess = false;  ///< fly the runs with `lunar-bench run --inprocess` (no DDS)
  /// With inprocess: fly this many of the runs again on the multi-process bench (the worst and
  /// others at random), which must give the same touchdowns.
  int refly = 3;
  int domain_base = 120;  ///< job slot k flies on domain domain_base + k
  std::string profiles_file;
  /// DDS Security for every multi-process flight (--secure): one set of CAs, certificates and
  /// signed documents for the whole campaign, security_dir's or (when "") made in OUT/security;
  /// each run is `lunar-bench run --secure --security-dir` that folder.
  bool secure = false;
  std::string security_dir;
  std::string bin_dir;  ///< where lunar-bench is (default: this executable's folder)
  bool progress = true;
  /// Only plan the runs, write their folders and check every scenario and flight configuration.
  bool dry_run = false;
  /// Fly only the first N runs of the plan (0: all); the reports cover those.
  int limit = 0;
  /// A bench still running after this many seconds of wall time is hung: killed, an error (0: the
  /// bench's own limit for the scenario + 90 s, for its discovery and stopping).
  double hang_after_s = 0.0;
  /// local: benches side by side on this machine; slurm: a job array, one task per run, each a
  /// full bench (the folder --out must be one every node sees at the same path).
  std::string engine = "local";
  struct Slurm {
    std::string partition;                 ///< "" for the cluster's default
    int cpus_per_task = 1;                 ///< a lockstep bench keeps about one core busy
    int mem_mb = 1024;                     ///< per task
    std::vector<std::string> sbatch_args;  ///< more options for sbatch, as given
    double poll_s = 1.0;                   ///< how often squeue is asked
  } slurm;
};

/// Returns the exit code: 0 every run passed, 1 one failed or broke, 2 bad input, 130 interrupted
/// (what was finished is reported).
int run_campaign(const CampaignOptions& opts);

}  // namespace lunar::bench

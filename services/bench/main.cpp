// lunar-bench: launcher, supervisor and scenario runner of the lunar descent HIL bench.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>

#include "lunar/bench/run.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/common/logging.hpp"
#include "lunar/dds/participant.hpp"
#include "node/bench_node.hpp"
#include "node/campaign_runner.hpp"

namespace {

std::string self_dir() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

}  // namespace

int main(int argc, char** argv) {
  lunar::init_logging("bench");
  CLI::App app("lunar-bench: runs the lunar descent HIL bench");
  app.require_subcommand(1);
  lunar::bench::RunOptions opts;
  auto* run = app.add_subcommand("run", "run one scenario on the multi-process bench");
  run->add_option("scenario", opts.scenario_file, "scenario YAML file")->required()->check(CLI::ExistingFile);
  bool lockstep_flag = false;
  auto* lockstep =
      run->add_flag("--lockstep", lockstep_flag, "lockstep: the plant waits for every due participant (default)");
  auto* realtime = run->add_flag("--realtime", opts.realtime, "real time: the plant paces to the wall clock");
  lockstep->excludes(realtime);
  run->add_flag("--inprocess", opts.inprocess, "run the cores in this process without DDS (baseline)")
      ->excludes(realtime);
  run->add_option("--domain", opts.domain_id, "DDS domain id (default $LUNAR_DOMAIN or 0)")->check(CLI::Range(0, 232));
  run->add_option("--json", opts.json_file, "write the JSON run summary to this file");
  auto* secure = run->add_flag("--secure", opts.secure,
                               "DDS Security for every participant: authentication (PKI-DH), access control "
                               "(signed governance and permissions), encryption (AES-GCM-GMAC)");
  run->add_option("--security-dir", opts.security_dir,
                  "with --secure: the CAs, certificates and signed documents of deploy/security/make-security.sh "
                  "(default: OUT/security, made when it is not complete)")
      ->check(CLI::ExistingDirectory)
      ->needs(secure);
  run->add_option("--out", opts.out_dir, "directory for everything the run produces (default out/<scenario name>)");
  run->add_option("--profiles", opts.profiles_file,
                  "Fast DDS XML profiles (default $LUNAR_DDS_PROFILES or deploy/profiles/lunar.xml)");
  run->add_option("--hosts", opts.hosts_file,
                  "a bench spread over hosts: where each service runs, the command that starts it there, the "
                  "participant profile of all (deploy/hosts/)")
      ->check(CLI::ExistingFile);
  run->add_option("--bin-dir", opts.bin_dir, "directory of the service executables (default: next to lunar-bench)");
  run->add_option("--discovery-timeout-s", opts.discovery_timeout_s, "seconds to wait for every service to be ready")
      ->check(CLI::Range(1.0, 600.0));
  run->add_option("--timeout-s", opts.run_timeout_s, "wall-clock limit of the run in seconds (0: from the scenario)")
      ->check(CLI::Range(0.0, 86400.0));
  bool quiet = false;
  run->add_flag("--quiet", quiet, "no progress line");
  run->add_option("--guidance", opts.guidance,
                  "flight computer: dds (lunar-guidance, the default) or can:IFACE (a guidance board on CAN "
                  "interface IFACE behind lunar-can-bridge)");
  auto* emu =
      run->add_flag("--board-emu", opts.board_emu, "with --guidance can:IFACE: start lunar-board-emu as the board");
  run->add_option("--board-can", opts.board_can, "the board emulator's CAN interface (default: the bridge's)")
      ->needs(emu);
  run->add_flag("--can-fd", opts.can_fd,
                "with --guidance can:IFACE: the CAN FD variant of the message set (bridge and board emulator)");
  run->add_option("--lockstep-timeout-s", opts.lockstep_timeout_s,
                  "lockstep: the plant's wait for a step's answers before the run is called stalled (default 15 s)")
      ->check(CLI::Range(0.1, 3600.0));
  auto* heartbeat_timeout =
      run->add_option("--heartbeat-timeout-s", opts.heartbeat_timeout_s,
                      "a service whose heartbeats stop this long while others' go on is stalled: the run ends failed "
                      "naming it (default 5 s, or --lockstep-timeout-s when that is longer)")
          ->check(CLI::Range(0.5, 3600.0));
  auto* live_port = run->add_option("--live-port", opts.live_port,
                                    "the monitor's live stream (Foxglove WebSocket) port on 127.0.0.1; 0: a free one "
                                    "(default 8765, a free one when taken)")
                        ->check(CLI::Range(0, 65535));
  run->add_flag_callback(
         "--no-live", [&opts] { opts.live_port = -1; }, "no live stream")
      ->excludes(live_port);
  run->add_option("--bridge-arg", opts.bridge_args, "an extra argument of lunar-can-bridge (repeatable)")
      ->allow_extra_args(false);
  lunar::bench::CampaignOptions copts;
  auto* campaign = app.add_subcommand("campaign", "run a campaign of scenarios (sweeps, Monte Carlo, faults)");
  campaign->add_option("campaign", copts.campaign_file, "campaign YAML file")->required()->check(CLI::ExistingFile);
  campaign->add_option("--out", copts.out_dir,
                       "folder of the campaign's runs and reports (default out/campaigns/NAME)");
  campaign->add_option("--jobs", copts.jobs, "benches at once (default: as many as the processors)")
      ->check(CLI::Range(1, 64));
  campaign->add_flag("--resume", copts.resume, "skip the runs already finished in --out (same scenario)");
  campaign->add_flag("--inprocess", copts.inprocess, "fly each run with lunar-bench run --inprocess (no DDS)");
  campaign
      ->add_option("--refly", copts.refly,
                   "with --inprocess: fly this many runs again on the multi-process bench (the worst and others at "
                   "random), which must land them the same (default 3)")
      ->check(CLI::Range(0, 1000));
  campaign->add_option("--domain-base", copts.domain_base, "job slot k flies on DDS domain BASE + k (default 120)")
      ->check(CLI::Range(0, 232));
  campaign->add_option("--profiles", copts.profiles_file, "Fast DDS XML profiles of every run");
  auto* campaign_secure =
      campaign->add_flag("--secure", copts.secure,
                         "DDS Security for every multi-process flight, with one set of certificates for the campaign");
  campaign
      ->add_option("--security-dir", copts.security_dir,
                   "with --secure: the folder of deploy/security/make-security.sh (default: OUT/security, made "
                   "when not complete)")
      ->check(CLI::ExistingDirectory)
      ->needs(campaign_secure);
  campaign->add_option("--bin-dir", copts.bin_dir, "directory of lunar-bench and the services (default: this one's)");
  bool campaign_quiet = false;
  campaign->add_flag("--quiet", campaign_quiet, "no progress line");
  campaign->add_flag("--dry-run", copts.dry_run, "plan and check every run's scenario, fly none");
  campaign->add_option("--limit", copts.limit, "fly only the first N runs of the plan")->check(CLI::Range(1, 100000));
  campaign
      ->add_option("--hang-after-s", copts.hang_after_s,
                   "a bench still running after S s of wall time is hung: killed, an error (default: its own limit "
                   "+ 90 s)")
      ->check(CLI::Range(1.0, 86400.0));
  campaign
      ->add_option("--engine", copts.engine,
                   "local: benches side by side on this machine (default); slurm: a Slurm job array, one task per "
                   "run (sbatch, squeue, scontrol, scancel on the PATH; --out on a folder every node sees)")
      ->check(CLI::IsMember({"local", "slurm"}));
  campaign->add_option("--slurm-partition", copts.slurm.partition,
                       "--engine slurm: the partition (default: the "
                       "cluster's)");
  campaign
      ->add_option("--slurm-cpus-per-task", copts.slurm.cpus_per_task,
                   "--engine slurm: CPUs of each task (default 1: a lockstep bench keeps about one core busy)")
      ->check(CLI::Range(1, 1024));
  campaign->add_option("--slurm-mem-mb", copts.slurm.mem_mb, "--engine slurm: memory of each task, MB (default 1024)")
      ->check(CLI::Range(1, 16 * 1024 * 1024));
  campaign
      ->add_option("--sbatch-arg", copts.slurm.sbatch_args, "--engine slurm: one more option of sbatch (repeatable)")
      ->allow_extra_args(false);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : lunar::kExitBadInput;
  }
  if (campaign->parsed()) {
    copts.progress = !campaign_quiet;
    if (copts.bin_dir.empty()) {
      copts.bin_dir = self_dir();
    }
    try {
      return lunar::bench::run_campaign(copts);
    } catch (const lunar::ConfigError& e) {
      std::cerr << "lunar-bench campaign: " << e.what() << "\n";
      return lunar::kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "lunar-bench campaign: failed: " << e.what() << "\n";
      return lunar::kExitServiceFailed;
    }
  }
  opts.progress = !quiet;
  if (heartbeat_timeout->count() == 0) {
    // a bench given more time for a step (a slow VM) gives its services as long to answer
    opts.heartbeat_timeout_s = std::max(opts.heartbeat_timeout_s, opts.lockstep_timeout_s);
  }
  try {
    const std::string can = lunar::bench::guidance_can_interface(opts);
    if (opts.board_emu && can.empty()) {
      throw lunar::ConfigError("--board-emu: needs --guidance can:IFACE");
    }
    if (opts.can_fd && can.empty()) {
      throw lunar::ConfigError("--can-fd: needs --guidance can:IFACE");
    }
    if (!can.empty() && opts.inprocess) {
      throw lunar::ConfigError("--inprocess: flies the cores without processes; it takes no --guidance " +
                               opts.guidance);
    }
  } catch (const lunar::ConfigError& e) {
    std::cerr << "lunar-bench: " << e.what() << "\n";
    return lunar::kExitBadInput;
  }
  if (opts.bin_dir.empty()) {
    opts.bin_dir = self_dir();
  }
  try {
    lunar::bench::PosixLauncher launcher;
    return lunar::bench::run_bench(opts, launcher);
  } catch (const lunar::ConfigError& e) {
    std::cerr << "lunar-bench: " << e.what() << "\n";
    return lunar::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "lunar-bench: failed: " << e.what() << "\n";
    return lunar::kExitServiceFailed;
  }
}

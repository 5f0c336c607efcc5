#pragma once
/// lunar-bench run without the transport: launching, discovery, the supervised run, stopping
/// and judging, over a ProcessLauncher, a BenchTransport and a Clock (each real or fake).

#include <cstdint>
#include <string>
#include <vector>

#include "lunar/bench/clock.hpp"
#include "lunar/bench/hosts.hpp"
#include "lunar/bench/launcher.hpp"
#include "lunar/bench/summary.hpp"
#include "lunar/bench/transport.hpp"
#include "lunar/common/scenario.hpp"

namespace lunar::bench {

/// The options of `lunar-bench run` (see README).
struct RunOptions {
  std::string scenario_file;
  bool realtime = false;
  bool inprocess = false;
  int domain_id = -1;
  std::string json_file;
  std::string out_dir;
  std::string profiles_file;
  std::string bin_dir;  ///< where the service executables are (default: next to lunar-bench)
  double discovery_timeout_s = 30.0;
  double run_timeout_s = 0.0;  ///< wall-clock limit of the run (0: derived from the scenario)
  bool progress = true;
  /// The flight computer: "dds" (lunar-guidance) or "can:IFACE" (a guidance board on CAN
  /// interface IFACE through lunar-can-bridge).
  std::string guidance = "dds";
  /// With a CAN flight computer: start lunar-board-emu too (else a real board must answer).
  bool board_emu = false;
  /// The emulator's interface (default: the bridge's), e.g. the far side of a fault gateway.
  std::string board_can;
  /// With a CAN flight computer: the CAN FD variant of the message set (hil/dbc/lunar_hil_fd.dbc)
  /// for the bridge and the board emulator.
  bool can_fd = false;
  /// Lockstep: the plant's wait for a step's answers before it calls the run stalled [s] (0: the
  /// plant's default, 15 s). A VM under TCG on a loaded host needs more.
  double lockstep_timeout_s = 0.0;
  /// A service whose heartbeats (every 250 ms) stop for this long while another's go on is
  /// stalled (SIGSTOP, a hang): the run ends failed naming it [s]. A VM under TCG needs more.
  double heartbeat_timeout_s = 5.0;
  /// Extra arguments of lunar-can-bridge (e.g. --cycle-timeout-ms 200).
  std::vector<std::string> bridge_args;
  /// The monitor's live stream port on 127.0.0.1 (0: a free one; -1: no live stream).
  int live_port = 8765;
  /// DDS Security for every participant of the run (--secure): with security_dir's files, or
  /// ("") with OUT/security made by deploy/security/make-security.sh when it is not complete.
  bool secure = false;
  std::string security_dir;
  /// A bench spread over hosts (--hosts FILE, deploy/hosts/): where each service runs and the
  /// participant profile of them all; "": every service on the bench's host, its own profile.
  std::string hosts_file;
};

/// The CAN interface of RunOptions::guidance ("can:IFACE"), "" for "dds". Throws ConfigError
/// naming the option for anything else.
std::string guidance_can_interface(const RunOptions& opts);

/// What the adapter resolved before a supervised run.
struct BenchSetup {
  int domain_id = 0;                 ///< DDS domain of every service
  std::string profiles_file;         ///< Fast DDS XML profiles every service loads
  std::uint64_t run_id = 0;          ///< identifier sent with every control message
  std::string shm_dir = "/dev/shm";  ///< where a killed service leaves its shared memory
  /// What shm_dir held before the bench's own participant existed: never the run's to sweep
  /// (list_dds_shm).
  std::vector<std::string> shm_before;
  /// DDS Security's folder every DDS service is given (--secure DIR); "": none.
  std::string security_dir;
  /// --hosts: each service's command prefix and the participant profile of every participant
  /// (empty dds_profile: none, each its own).
  HostsConfig hosts;
};

/// Stop of the services after STOP: how long the run waits for them to exit on their own [s]
/// before SIGTERM, and how long SIGTERM has before SIGKILL [s].
inline constexpr double kStopWaitS = 20.0;
inline constexpr double kTerminateGraceS = 20.0;

/// Throws ConfigError naming the fault when a kill_service fault cannot apply: in process, or a
/// service this run does not have (guidance in a run with a CAN flight computer).
void check_service_faults(const RunOptions& opts, const Scenario& sc);

/// Throws ConfigError naming the hosts file's field when it places a service this run does not
/// have (guidance in a run with a CAN flight computer, can-bridge in one without).
void check_hosts(const RunOptions& opts, const HostsConfig& hosts);

/// The summary's context (scenario, file, output directory); creates OUT/logs.
RunSummary begin_summary(const RunOptions& opts, const Scenario& sc);

/// `--inprocess`: the cores called directly (run_inprocess), judged and written like a bench
/// run. Returns the exit code (0, 1, 3; see README).
int run_inprocess_mode(const RunOptions& opts, const Scenario& sc, RunSummary& s, Clock& clock);

/// The multi-process run: starts every service, waits until each is ready (up to
/// opts.discovery_timeout_s), sends the scenario's timeline and START, supervises until the end
/// report, a dead or failed service, a shutdown request or the run timeout, sends STOP, waits up
/// to kStopWaitS for every service to exit, stops the rest by PID, judges and writes the summary.
/// Returns the exit code (0, 1, 3; see README).
int run_supervised(const RunOptions& opts, const Scenario& sc, const BenchSetup& setup, ProcessLauncher& launcher,
                   BenchTransport& transport, Clock& clock, RunSummary& s);

/// Writes OUT/summary.json (and opts.json_file) and prints the human summary.
void write_outputs(const RunSummary& s, const RunOptions& opts);

}  // namespace lunar::bench

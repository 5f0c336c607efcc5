#pragma once
/// Liveness of a process: Heartbeat samples on the wall clock and on every state change.

#include <chrono>
#include <cstdint>
#include <string>

#include "lunar/dds/endpoints.hpp"

namespace lunar::dds {

class HeartbeatPublisher {
 public:
  HeartbeatPublisher(Participant& p, std::string process, Waker* waker = nullptr);

  /// Sets the state and info; publishes at once when either changed.
  void set_state(msg::ProcessState state, const std::string& info = "");
  /// Publishes when the period (250 ms of wall time) passed since the last heartbeat.
  void tick(std::uint64_t steps, std::uint64_t overruns, std::uint64_t errors, std::int64_t sim_time_ns);
  msg::ProcessState state() const { return state_; }

 private:
  void publish();
  Writer<msg::Heartbeat> writer_;
  msg::Heartbeat hb_;
  msg::ProcessState state_ = msg::PROC_STARTING;
  std::string info_;
  std::chrono::steady_clock::time_point last_{};
};

/// Common command line of the four services. The world-side services read the scenario
/// (--scenario); the flight computer reads only its flight configuration (--flight).
struct ServiceOptions {
  std::string scenario_file;
  std::string flight_file;
  int domain_id = -1;
  std::string profiles_file;
  std::string out_dir;
  bool realtime = false;
  std::uint64_t run_id = 0;
  /// Lockstep: how long the plant waits for a step's answers before it calls the run stalled [s].
  double lockstep_timeout_s = 15.0;
  /// Monitor: the live stream's TCP port on live_address (0: a free one; -1: no live stream).
  int live_port = 8765;
  std::string live_address = "127.0.0.1";
  /// Monitor: the console's files, served over HTTP on the live port ("": none).
  std::string console_dir;
  /// Monitor: the recording's segment, 1 and up after a restart mid-run (its files get "-N").
  int segment = 0;
  /// DDS Security from this folder (deploy/security/make-security.sh); "": none.
  std::string security_dir;
  /// The participant profile in profiles_file (--dds-profile; "": the service's own, e.g.
  /// lunar_participant): lunar_hosts_participant on a bench spread over hosts.
  std::string participant_profile;
  /// A restarted service (--resume): it joins the running bench without waiting for START, and
  /// the sensor emulator answers the plant's replay (kTruthReplayTopic) first.
  bool resume = false;
  /// The RTPS participant id (--participant-id; -1: the first free one). The bench gives each
  /// restart its own, kRestartParticipantIdBase + 1 to kRestartParticipantIdLast.
  int participant_id = -1;
};

/// opts.participant_profile, or own when none was given.
inline std::string participant_profile(const ServiceOptions& opts, const std::string& own) {
  return opts.participant_profile.empty() ? own : opts.participant_profile;
}

/// Parses the services' common options (exits 2 with one line on bad options, 0 on --help).
/// "guidance" takes --flight FILE and no --scenario; every other process --scenario FILE.
ServiceOptions parse_service_options(const std::string& process, int argc, char** argv);

/// Runs body(options) and maps exceptions to the bench's exit codes: ConfigError -> 2 (one line
/// naming file, field, value and bound), DdsError and other failures -> 3.
int run_service(const std::string& process, int argc, char** argv, int (*body)(const ServiceOptions&));

}  // namespace lunar::dds

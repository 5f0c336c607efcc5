#include "lunar/dds/heartbeat.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "lunar/common/errors.hpp"
#include "lunar/common/logging.hpp"

namespace lunar::dds {

HeartbeatPublisher::HeartbeatPublisher(Participant& p, std::string process, Waker* waker)
    : writer_(p, "lunar_heartbeat_writer", waker) {
  hb_.process(process);
  hb_.header().source(process);
  hb_.pid(static_cast<std::uint32_t>(::getpid()));
}

void HeartbeatPublisher::set_state(msg::ProcessState state, const std::string& info) {
  if (state == state_ && info == info_) {
    return;
  }
  state_ = state;
  info_ = info;
  publish();
}

void HeartbeatPublisher::tick(std::uint64_t steps, std::uint64_t overruns, std::uint64_t errors,
                              std::int64_t sim_time_ns) {
  hb_.steps(steps);
  hb_.overruns(overruns);
  hb_.errors(errors);
  hb_.header().sim_time_ns(sim_time_ns);
  if (std::chrono::steady_clock::now() - last_ >= std::chrono::milliseconds(250)) {
    publish();
  }
}

void HeartbeatPublisher::publish() {
  last_ = std::chrono::steady_clock::now();
  hb_.state(state_);
  hb_.info(info_.substr(0, 127));
  hb_.wall_time_ns(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
  hb_.header().seq(hb_.header().seq() + 1);
  writer_.write(hb_);
}

ServiceOptions parse_service_options(const std::string& process, int argc, char** argv) {
  ServiceOptions o;
  CLI::App app("lunar-" + process + ": one service of the lunar descent HIL bench");
  if (process == "guidance") {
    app.add_option("--flight", o.flight_file, "flight configuration YAML file (deploy/flight/)")
        ->required()
        ->check(CLI::ExistingFile);
  } else {
    app.add_option("--scenario", o.scenario_file, "scenario YAML file")->required()->check(CLI::ExistingFile);
  }
  app.add_option("--domain", o.domain_id, "DDS domain id (default $LUNAR_DOMAIN or 0)")->check(CLI::Range(0, 232));
  app.add_option("--profiles", o.profiles_file, "Fast DDS XML profiles (default $LUNAR_DDS_PROFILES)");
  app.add_option("--out", o.out_dir, "output directory of the run");
  app.add_flag("--realtime", o.realtime, "pace to the wall clock instead of lockstep");
  app.add_option("--run-id", o.run_id, "identifier of the run (BenchControl.run_id)");
  app.add_option("--lockstep-timeout-s", o.lockstep_timeout_s,
                 "lockstep: the longest wait for a step's answers before the run is called stalled [s]")
      ->check(CLI::Range(0.1, 3600.0));
  app.add_option("--secure", o.security_dir,
                 "DDS Security: certificates, governance and permissions in DIR (deploy/security/make-security.sh)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--dds-profile", o.participant_profile,
                 "the participant profile in --profiles (default: the service's own; lunar_hosts_participant on a "
                 "bench spread over hosts)");
  app.add_option("--participant-id", o.participant_id,
                 "the RTPS participant id of a restarted service (the bench gives each restart its own)")
      ->check(CLI::Range(kRestartParticipantIdBase + 1, kRestartParticipantIdLast));
  if (process == "imu") {
    app.add_flag("--resume", o.resume,
                 "a restarted sensor emulator: join the running bench (no START) and answer the plant's replayed "
                 "truth first");
  }
  if (process == "monitor") {
    auto* port = app.add_option("--live-port", o.live_port,
                                "the live stream's port (Foxglove WebSocket + console over HTTP; 0: a free one)")
                     ->check(CLI::Range(0, 65535));
    app.add_flag_callback(
           "--no-live", [&o] { o.live_port = -1; }, "no live stream")
        ->excludes(port);
    app.add_option("--live-address", o.live_address, "the live stream's address (default 127.0.0.1)");
    app.add_option("--console-dir", o.console_dir, "the console's files, served on the live port")
        ->check(CLI::ExistingDirectory);
    app.add_option("--segment", o.segment,
                   "the recording's segment after a restart: OUT/recording-N.mcap, digest-N.json, trajectory-N.csv "
                   "(0: recording.mcap, digest.json, trajectory.csv)")
        ->check(CLI::Range(0, 10));  // restart.max_restarts: at most 10
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    std::exit(app.exit(e) == 0 ? 0 : kExitBadInput);
  }
  if (o.profiles_file.empty()) {
    o.profiles_file = default_profiles_file();
  }
  return o;
}

int run_service(const std::string& process, int argc, char** argv, int (*body)(const ServiceOptions&)) {
  init_logging(process);
  try {
    const ServiceOptions opts = parse_service_options(process, argc, argv);
    return body(opts);
  } catch (const ConfigError& e) {
    std::cerr << "lunar-" << process << ": " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    spdlog::critical("failed: {}", e.what());
    return kExitServiceFailed;
  }
}

}  // namespace lunar::dds

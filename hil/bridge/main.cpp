// lunar-can-bridge: swaps a guidance board on CAN in for lunar-guidance (DDS <-> CAN).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "lunar/common/errors.hpp"
#include "lunar/common/logging.hpp"
#include "lunar/dds/participant.hpp"
#include "node/bridge_node.hpp"

int main(int argc, char** argv) {
  lunar::init_logging("bridge");
  lunar::bridge::BridgeOptions o;
  CLI::App app("lunar-can-bridge: feeds a guidance board on CAN from DDS and publishes its outputs on DDS");
  app.add_option("--can", o.can_interface, "SocketCAN interface of the board (can0, vcan0, ...)")->required();
  app.add_option("--flight", o.service.flight_file, "the board's flight configuration (its rates)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_flag("--fd", o.fd, "the CAN FD variant of the message set (hil/dbc/lunar_hil_fd.dbc; needs an FD interface)");
  app.add_option("--domain", o.service.domain_id, "DDS domain id (default $LUNAR_DOMAIN or 0)")
      ->check(CLI::Range(0, 232));
  app.add_option("--profiles", o.service.profiles_file, "Fast DDS XML profiles (default $LUNAR_DDS_PROFILES)");
  app.add_option("--secure", o.service.security_dir,
                 "DDS Security: certificates, governance and permissions in DIR (deploy/security/make-security.sh)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--dds-profile", o.service.participant_profile,
                 "the participant profile in --profiles (default lunar_participant; lunar_hosts_participant on a bench "
                 "spread over hosts)");
  app.add_option("--out", o.service.out_dir, "output directory of the run (the candump log goes there)");
  app.add_flag("--realtime", o.service.realtime, "real time: no waiting for the board's cycle outputs");
  app.add_option("--run-id", o.service.run_id, "identifier of the run (BenchControl.run_id)");
  app.add_option("--frame-lifetime-ms", o.frame_lifetime_ms,
                 "a board frame older than this is dropped, not used (default: 100 in real time, no limit in lockstep)")
      ->check(CLI::Range(1.0, 10000.0));
  app.add_option("--cycle-timeout-ms", o.cycle_timeout_ms,
                 "lockstep: the longest wait for a cycle's outputs before the last command is held (default: no limit)")
      ->check(CLI::Range(1.0, 60000.0));
  app.add_option("--bitrate", o.bitrate, "nominal bit rate of the bus for the bus-load figure [bit/s]")
      ->check(CLI::Range(10000.0, 8000000.0));
  app.add_option("--data-bitrate", o.data_bitrate, "with --fd: the data-phase bit rate for the bus-load figure [bit/s]")
      ->check(CLI::Range(10000.0, 16000000.0));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : lunar::kExitBadInput;
  }
  if (o.service.profiles_file.empty()) {
    o.service.profiles_file = lunar::dds::default_profiles_file();
  }
  try {
    return lunar::bridge::run_bridge_node(o);
  } catch (const lunar::ConfigError& e) {
    std::cerr << "lunar-can-bridge: " << e.what() << "\n";
    return lunar::kExitBadInput;
  } catch (const std::exception& e) {
    spdlog::critical("failed: {}", e.what());
    return lunar::kExitServiceFailed;
  }
}

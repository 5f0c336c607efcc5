// lunar-board-emu: the guidance core as board firmware on SocketCAN: a main loop around the bus
// interface, no DDS, configured from the flight configuration alone (hil/board/README.md).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "lunar/board/board_firmware.hpp"
#include "lunar/common/duration_stats.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/common/logging.hpp"
#include "lunar/guidance/flight_config.hpp"
#include "lunar/hil/socketcan_bus.hpp"

namespace {

std::atomic<bool> g_stop{false};

void on_signal(int /*sig*/) {
  g_stop.store(true);
}

std::int64_t mono_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

const char* state_name(lunar::hil::BoardState s) {
  switch (s) {
    case lunar::hil::BoardState::kBooting:
      return "booting";
    case lunar::hil::BoardState::kWaitingHandover:
      return "waiting for the handover";
    case lunar::hil::BoardState::kReady:
      return "ready";
    case lunar::hil::BoardState::kRunning:
      return "running";
    case lunar::hil::BoardState::kSafeMode:
      return "safe mode";
    case lunar::hil::BoardState::kConfigError:
      return "configuration error";
  }
  return "?";
}

}  // namespace

int main(int argc, char** argv) {
  lunar::init_logging("board-emu");
  std::string iface;
  std::string flight_file;
  bool fd = false;
  std::string stats_file;
  CLI::App app("lunar-board-emu: the guidance core as board firmware on a CAN bus");
  app.add_option("--can", iface, "SocketCAN interface (can0, vcan0, ...)")->required();
  app.add_option("--flight", flight_file, "the board's flight configuration (deploy/flight/)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_flag("--fd", fd, "the CAN FD variant of the message set (hil/dbc/lunar_hil_fd.dbc; needs an FD interface)");
  app.add_option("--stats", stats_file, "write the board's counters to this JSON file at exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : lunar::kExitBadInput;
  }
  try {
    const lunar::guidance::Config cfg = lunar::guidance::load_flight_config(flight_file);
    std::string error;
    lunar::hil::SocketCanOptions so;
    so.fd = fd;
    so.rcvbuf_bytes = 1 << 20;
    auto bus = lunar::hil::SocketCanBus::open(iface, so, error);
    if (!bus) {
      std::cerr << "lunar-board-emu: --can " << iface << ": " << error << "\n";
      return lunar::kExitBadInput;
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    const lunar::hil::WireFormat wire = fd ? lunar::hil::WireFormat::kFd : lunar::hil::WireFormat::kClassic;
    lunar::board::BoardFirmware fw(cfg, wire);
    fw.reset(mono_ns());
    spdlog::info("board emulator on {} ({}): firmware {}, flight configuration {}", iface,
                 lunar::hil::wire_format_name(wire), static_cast<int>(lunar::board::kFirmwareVersion), flight_file);
    // The board's timing: CycleSync received (kernel time) to its thrust command on the bus.
    lunar::DurationStats response_ns(1'000'000);
    lunar::hil::BoardState last_state = fw.state();
    std::uint64_t tx_dropped = 0;
    std::uint64_t safe_mode_entries = 0;
    double first_safe_mode_t_s = -1.0;
    lunar::hil::RxFrame f;
    while (!g_stop.load()) {
      const lunar::hil::IoStatus s = bus->receive(f, 5'000'000);
      std::int64_t sync_rx_wall = -1;
      if (s == lunar::hil::IoStatus::kOk) {
        const std::uint64_t cycles = fw.counters().cycles;
        fw.on_frame(f.frame, mono_ns());
        if (fw.counters().cycles != cycles) {
          sync_rx_wall = f.rx_time_ns;
        }
      } else if (s != lunar::hil::IoStatus::kTimeout) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));  // bus off or down: retried
      }
      fw.tick(mono_ns());
      lunar::hil::CanFrame out;
      while (fw.pop_tx(out)) {
        lunar::hil::IoStatus ts = bus->send(out);
        for (int retry = 0; ts == lunar::hil::IoStatus::kWouldBlock && retry < 200; ++retry) {
          std::this_thread::sleep_for(std::chrono::microseconds(50));
          ts = bus->send(out);
        }
        if (ts != lunar::hil::IoStatus::kOk) {
          ++tx_dropped;
        }
      }
      if (sync_rx_wall >= 0) {
        response_ns.add(wall_ns() - sync_rx_wall);
      }
      if (fw.state() != last_state) {
        last_state = fw.state();
        if (last_state == lunar::hil::BoardState::kSafeMode) {
          ++safe_mode_entries;
          if (first_safe_mode_t_s < 0.0) {
            first_safe_mode_t_s = static_cast<double>(fw.last_cycle_ns()) * 1e-9;
          }
        }
        spdlog::info("board state: {} ({})", state_name(last_state), fw.last_outputs().status.message);
      }
    }
    const auto& c = fw.counters();
    const lunar::hil::E2eCounters e = fw.receiver().total();
    spdlog::info(
        "board emulator stopped: {} cycles, {} IMU samples ({} incomplete, {} stale), {} commands ({} rejected), "
        "handovers {} accepted {} rejected, {} resets; E2E ok {}, some lost {}, lost {}, repeated {}, wrong sequence "
        "{}, CRC {}, wrong length {}, timeouts {}, unknown ids {}; tx dropped {}, telemetry saturated {}; response "
        "p50 {:.0f} us p99 {:.0f} us",
        c.cycles, c.imu_samples, c.imu_incomplete, c.stale_samples, c.commands, c.commands_rejected,
        c.handovers_accepted, c.handovers_rejected, c.resets, e.ok, e.ok_some_lost, e.lost, e.repeated,
        e.wrong_sequence, e.crc_error, e.wrong_length, e.timeouts, fw.receiver().unknown_ids(), tx_dropped,
        c.telemetry_saturated, response_ns.percentile_us(50), response_ns.percentile_us(99));
    if (!stats_file.empty()) {
      nlohmann::json j;
      j["wire_format"] = lunar::hil::wire_format_name(wire);
      j["cycles"] = c.cycles;
      j["imu_samples"] = c.imu_samples;
      j["imu_incomplete"] = c.imu_incomplete;
      j["stale_samples"] = c.stale_samples;
      j["decode_errors"] = c.decode_errors;
      j["commands"] = c.commands;
      j["commands_rejected"] = c.commands_rejected;
      j["handovers_accepted"] = c.handovers_accepted;
      j["handovers_rejected"] = c.handovers_rejected;
      j["resets"] = c.resets;
      j["tx_overflow"] = c.tx_overflow;
      j["tx_dropped"] = tx_dropped;
      j["encode_errors"] = c.encode_errors;
      j["telemetry_saturated"] = c.telemetry_saturated;
      j["safe_mode_entries"] = safe_mode_entries;
      j["first_safe_mode_t_s"] = first_safe_mode_t_s;
      j["final_state"] = state_name(fw.state());
      j["imu_gaps"] = fw.last_outputs().status.imu_gaps;
      j["response_p50_us"] = response_ns.percentile_us(50);
      j["response_p99_us"] = response_ns.percentile_us(99);
      nlohmann::json e2e = nlohmann::json::object();
      for (const lunar::hil::MsgId id : lunar::hil::kAllMessages) {
        const lunar::hil::E2eCounters& k = fw.receiver().counters(id);
        if (k.ok + k.ok_some_lost + k.repeated + k.wrong_sequence + k.crc_error + k.wrong_length + k.timeouts == 0) {
          continue;
        }
        e2e[lunar::hil::message_name(id)] = {{"ok", k.ok},
                                             {"ok_some_lost", k.ok_some_lost},
                                             {"lost", k.lost},
                                             {"repeated", k.repeated},
                                             {"wrong_sequence", k.wrong_sequence},
                                             {"crc_error", k.crc_error},
                                             {"wrong_length", k.wrong_length},
                                             {"timeouts", k.timeouts}};
      }
      j["e2e"] = e2e;
      j["unknown_ids"] = fw.receiver().unknown_ids();
      std::ofstream out(stats_file);
      out << j.dump(2) << "\n";
      if (!out) {
        std::cerr << "lunar-board-emu: --stats " << stats_file << ": cannot write\n";
        return lunar::kExitServiceFailed;
      }
    }
    return lunar::kExitOk;
  } catch (const lunar::ConfigError& e) {
    std::cerr << "lunar-board-emu: " << e.what() << "\n";
    return lunar::kExitBadInput;
  }
}

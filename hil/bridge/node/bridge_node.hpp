#pragma once
/// lunar-can-bridge's DDS and SocketCAN adapter around BridgeCore.

#include <string>

#include "lunar/dds/heartbeat.hpp"

namespace lunar::bridge {

struct BridgeOptions {
  dds::ServiceOptions service;  ///< --flight (the board's flight configuration: its rates), --domain, ...
  std::string can_interface;    ///< --can IFACE
  bool fd = false;              ///< --fd: CAN FD frames allowed on the socket
  /// A board frame older than this when handled is dropped [ms]; not given: 100 in real time, no
  /// limit in lockstep (the simulation waits for the board: wall time says nothing there).
  double frame_lifetime_ms = 0.0;
  /// Lockstep: the longest wait for a cycle's outputs before the last command is held [ms]; not
  /// given: no limit (lockstep waits for the board, deterministically; a dead board ends in the
  /// bench's run timeout, the bridge's heartbeat naming the cycle it waits for).
  double cycle_timeout_ms = 0.0;
  double bitrate = 1'000'000.0;       ///< nominal bit rate for the bus-load figure [bit/s]
  double data_bitrate = 5'000'000.0;  ///< CAN FD data-phase bit rate for the bus-load figure [bit/s]
};

/// Runs the bridge until STOP or a signal; the exit code.
int run_bridge_node(const BridgeOptions& opts);

}  // namespace lunar::bridge

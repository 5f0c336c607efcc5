#pragma once
/// DDS node around the monitor core: records every topic to MCAP, tracks streams and liveness.

#include "lunar/dds/heartbeat.hpp"

namespace lunar::monitor {

/// Runs the monitor until BenchControl STOP and the end of every stream; returns the exit code.
/// Writes OUT/recording.mcap and OUT/digest.json.
int run_monitor_node(const dds::ServiceOptions& opts);

}  // namespace lunar::monitor

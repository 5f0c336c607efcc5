#pragma once
/// DDS node around the monitor core: records every topic to MCAP, tracks streams and liveness.

#include <filesystem>

#include "lunar/dds/heartbeat.hpp"

namespace lunar::monitor {

/// Runs the monitor until BenchControl STOP and the end of every stream; returns the exit code.
/// Writes OUT/recording.mcap and OUT/digest.json.
int run_monitor_node(const dds::ServiceOptions& opts);

/// The console built next to this executable (<build>/console beside <build>/bin), or "" when
/// there is none (then / answers 404). The run's live stream and `replay` serve it.
std::filesystem::path installed_console_dir();

}  // namespace lunar::monitor

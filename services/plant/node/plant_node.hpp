#pragma once
/// DDS node around PlantCore: the time master of the bench.

#include "lunar/dds/heartbeat.hpp"

namespace lunar::plant {

/// Runs the plant service until the run ends and BenchControl STOP arrives (or a signal).
/// Returns the process exit code.
int run_plant_node(const dds::ServiceOptions& opts);

}  // namespace lunar::plant

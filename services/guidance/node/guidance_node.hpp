#pragma once
/// DDS node around GuidanceCore. Reads sensor samples and bench control only, never TruthState.

#include "lunar/dds/heartbeat.hpp"

namespace lunar::guidance {

/// Runs the flight computer until BenchControl STOP (or a signal); returns the exit code.
int run_guidance_node(const dds::ServiceOptions& opts);

}  // namespace lunar::guidance

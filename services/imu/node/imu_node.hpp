#pragma once
/// DDS node around ImuCore.

#include "lunar/dds/heartbeat.hpp"

namespace lunar::imu {

/// Runs the sensor emulator until BenchControl STOP (or a signal); returns the exit code.
int run_imu_node(const dds::ServiceOptions& opts);

}  // namespace lunar::imu

// lunar-monitor: recorder (MCAP), stream bookkeeping and liveness of the bench.
#include "lunar/dds/heartbeat.hpp"
#include "node/monitor_node.hpp"

int main(int argc, char** argv) { return lunar::dds::run_service("monitor", argc, argv, &lunar::monitor::run_monitor_node); }

// lunar-monitor: recorder (MCAP), stream bookkeeping and liveness of the bench; and, on a
// recording, `info`, `export` and `replay` (tools/mcap_tools.hpp).
#include "lunar/dds/heartbeat.hpp"
#include "node/monitor_node.hpp"
#include "tools/mcap_tools.hpp"

int main(int argc, char** argv) {
  if (lunar::monitor::is_mcap_tool(argc, argv)) {
    return lunar::monitor::run_mcap_tool(argc, argv);
  }
  return lunar::dds::run_service("monitor", argc, argv, &lunar::monitor::run_monitor_node);
}

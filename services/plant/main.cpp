// lunar-plant: the lunar dynamics plant (truth model) and time master of the bench.
#include "lunar/dds/heartbeat.hpp"
#include "node/plant_node.hpp"

int main(int argc, char** argv) {
  return lunar::dds::run_service("plant", argc, argv, &lunar::plant::run_plant_node);
}

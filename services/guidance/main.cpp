// lunar-guidance: the emulated flight computer (navigation, guidance, mode logic).
#include "lunar/dds/heartbeat.hpp"
#include "node/guidance_node.hpp"

int main(int argc, char** argv) {
  return lunar::dds::run_service("guidance", argc, argv, &lunar::guidance::run_guidance_node);
}

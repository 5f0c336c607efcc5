// lunar-imu: IMU, altimeter and Doppler velocimeter emulator.
#include "lunar/dds/heartbeat.hpp"
#include "node/imu_node.hpp"

int main(int argc, char** argv) {
  return lunar::dds::run_service("imu", argc, argv, &lunar::imu::run_imu_node);
}

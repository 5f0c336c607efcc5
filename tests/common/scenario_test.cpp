#include "lunar/common/scenario.hpp"

#include <gtest/gtest.h>

#include <string>

#include "lunar/common/errors.hpp"

namespace lunar {
namespace {

std::string error_of(const std::string& yaml) {
  try {
    parse_scenario(yaml, "test.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioTest, NominalFileLoadsWithItsValues) {
  const Scenario sc = load_scenario(std::string(LUNAR_SOURCE_DIR) + "/deploy/scenarios/nominal.yaml");
  EXPECT_EQ(sc.name, "nominal");
  EXPECT_DOUBLE_EQ(sc.vehicle.isp_s, 320.0);
  EXPECT_EQ(sc.rates.bus_step_ns, 5'000'000);
  EXPECT_EQ(sc.rates.guidance_period_ns, 20'000'000);
  EXPECT_EQ(sc.rates.plant_substep_ns, 1'000'000);
  ASSERT_TRUE(sc.limits.vertical_speed_mps.has_value());
  EXPECT_DOUBLE_EQ(*sc.limits.vertical_speed_mps, 1.0);
  EXPECT_TRUE(sc.moon.rotation);
}

TEST(ScenarioTest, BadFieldNamesFileFieldValueAndBound) {
  EXPECT_EQ(error_of("vehicle: {isp_s: -3}"), "test.yaml: vehicle.isp_s = -3: must be in (0, 10000]");
  EXPECT_EQ(error_of("vehicle: {propellant_kg: -1}"), "test.yaml: vehicle.propellant_kg = -1: must be >= 0");
  EXPECT_EQ(error_of("site: {lat_deg: 91}"), "test.yaml: site.lat_deg = 91: must be in [-90, 90]");
}

TEST(ScenarioTest, CrossFieldBoundsAreChecked) {
  EXPECT_EQ(error_of("vehicle: {throttle_min: 0.8, throttle_max: 0.5}"),
            "test.yaml: vehicle.throttle_min = 0.8: must be <= vehicle.throttle_max (0.5)");
  EXPECT_NE(error_of("rates: {imu_hz: 300}").find("rates.imu_hz"), std::string::npos);
  EXPECT_NE(error_of("rates: {guidance_hz: 30}").find("whole multiple of the IMU period"), std::string::npos);
}

TEST(ScenarioTest, UnknownFieldsAndWrongTypesAreRejected) {
  EXPECT_EQ(error_of("vehicle: {isp: 300}"), "test.yaml: vehicle.isp = 300: unknown field");
  EXPECT_EQ(error_of("durationn_s: 3"), "test.yaml: durationn_s = 3: unknown field");
  EXPECT_EQ(error_of("vehicle: {isp_s: fast}"), "test.yaml: vehicle.isp_s = fast: must be a number");
  EXPECT_EQ(error_of("moon: {rotation: maybe}"), "test.yaml: moon.rotation = maybe: must be true or false");
  EXPECT_EQ(error_of("vehicle: {isp_s: .nan}"), "test.yaml: vehicle.isp_s = .nan: must be a finite number");
  EXPECT_NE(error_of("vehicle: [1, 2]").find("vehicle"), std::string::npos);
  EXPECT_NE(error_of("{{{").find("invalid YAML"), std::string::npos);
}

TEST(ScenarioTest, DefaultsFillAbsentFields) {
  const Scenario sc = parse_scenario("name: x\n", "x.yaml");
  EXPECT_EQ(sc.rates.imu_period_ns, 5'000'000);
  EXPECT_DOUBLE_EQ(sc.moon.radius_m, 1737.4e3);
  EXPECT_FALSE(sc.limits.miss_distance_m.has_value());
}

TEST(ScenarioTest, MissingFileIsAConfigError) {
  EXPECT_THROW(load_scenario("/nonexistent/scenario.yaml"), ConfigError);
}

}  // namespace
}  // namespace lunar

namespace lunar {
namespace {

TEST(ScenarioTest, SensorModelsAndTheirErrorsAreRangeChecked) {
  const Scenario sc =
      parse_scenario("sensors: {imu: stim300, altimeter_noise_m: 1.5, velocimeter_dropout_probability: 0.2}", "s.yaml");
  EXPECT_EQ(sc.sensors.imu, "stim300");
  EXPECT_DOUBLE_EQ(sc.sensors.altimeter_noise_m, 1.5);
  EXPECT_EQ(error_of("sensors: {imu: mpu6050}"),
            "test.yaml: sensors.imu = mpu6050: must be one of ideal, ln200s, stim300");
  EXPECT_EQ(error_of("sensors: {altimeter_noise_m: -1}"),
            "test.yaml: sensors.altimeter_noise_m = -1: must be in [0, 10000]");
  EXPECT_EQ(error_of("sensors: {altimeter_dropout_probability: 1.5}"),
            "test.yaml: sensors.altimeter_dropout_probability = 1.5: must be in [0, 1]");
  EXPECT_FALSE(sc.sensors.imu_gyro_calibrated_bias_dph.has_value());
  EXPECT_DOUBLE_EQ(
      *parse_scenario("sensors: {imu_gyro_calibrated_bias_dph: 0.3}", "s.yaml").sensors.imu_gyro_calibrated_bias_dph,
      0.3);
  EXPECT_EQ(error_of("sensors: {imu_gyro_calibrated_bias_dph: -0.1}"),
            "test.yaml: sensors.imu_gyro_calibrated_bias_dph = -0.1: must be in [0, 3600]");
  EXPECT_EQ(error_of("guidance: {nav_gyro_bias_sigma_dph: 4000}"),
            "test.yaml: guidance.nav_gyro_bias_sigma_dph = 4000: must be in [0, 3600]");
  EXPECT_EQ(error_of("guidance: {nav_zero_g_calibration: sometimes}").find("guidance.nav_zero_g_calibration"), 11u);
  EXPECT_EQ(error_of("guidance: {pinpoint_sigma_m: 0}"),
            "test.yaml: guidance.pinpoint_sigma_m = 0: must be in (0, 1000000]");
  EXPECT_EQ(error_of("guidance: {pitched_braking: maybe}"),
            "test.yaml: guidance.pitched_braking = maybe: must be true or false");
  EXPECT_EQ(error_of("guidance: {pitched_altitude_bandwidth_radps: 0}"),
            "test.yaml: guidance.pitched_altitude_bandwidth_radps = 0: must be in (0, 1]");
}

}  // namespace
}  // namespace lunar

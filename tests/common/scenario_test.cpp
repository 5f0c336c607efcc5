#include "lunar/common/scenario.hpp"

#include <gtest/gtest.h>

#include <string>

#include "../support/config_error.hpp"
#include "lunar/common/errors.hpp"

namespace lunar {
namespace {

/// Every scenario names its flight configuration; the tests' texts add the rest.
std::string with_flight(const std::string& yaml) {
  return "flight: f.yaml\n" + yaml;
}

std::string error_of(const std::string& yaml, bool add_flight = true) {
  try {
    parse_scenario(add_flight ? with_flight(yaml) : yaml, "test.yaml");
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

// A key yaml-cpp cannot read as a name (a list, a mapping) is the file's error with its line, at
// the top level and in a section, never a yaml-cpp exception (which ended the bench with exit 3).
TEST(ScenarioTest, AKeyThatIsNotAScalarIsTheFilesError) {
  EXPECT_EQ(error_of("? [a, b]\n: 1\n"), "test.yaml: <key at line 2> = <a list>: a field's name must be a scalar");
  EXPECT_EQ(error_of("vehicle:\n  ? {x: 1}\n  : 2\n"),
            "test.yaml: vehicle.<key at line 3> = <a mapping>: a field's name must be a scalar");
}

// The name becomes the run's output folder (out/NAME): no path, no "..".
TEST(ScenarioTest, TheNameCannotLeaveTheOutputFolder) {
  for (const char* bad : {"../../evil", "a/b", ".hidden", "..", "with space"}) {
    EXPECT_EQ(error_of(std::string("name: '") + bad + "'")
                  .rfind(std::string("test.yaml: name = ") + bad + ": must be 1 to 80 letters, digits", 0),
              0u)
        << bad;
  }
  EXPECT_EQ(error_of("name: terminal-gate_2.b"), "");
}

// Found by fuzz.config_parse: a value with a line break made a message of two lines.
TEST(ScenarioTest, AnErrorIsOneLineWhateverTheValueHolds) {
  EXPECT_EQ(error_of("name: \"a\\nb\"\n"),
            "test.yaml: name = a\\nb: must be 1 to 80 letters, digits, '_', '.' or "
            "'-', starting with a letter or digit (it names the run's output folder)");
  EXPECT_EQ(error_of("vehicle: {isp_s: \"3\\x01\"}\n"), "test.yaml: vehicle.isp_s = 3\\x01: must be a number");
}

TEST(ScenarioTest, DefaultsFillAbsentFields) {
  const Scenario sc = parse_scenario(with_flight("name: x\n"), "dir/x.yaml");
  EXPECT_EQ(sc.rates.imu_period_ns, 5'000'000);
  EXPECT_DOUBLE_EQ(sc.moon.radius_m, 1737.4e3);
  EXPECT_FALSE(sc.limits.miss_distance_m.has_value());
  EXPECT_EQ(sc.flight_file, "dir/f.yaml");  // relative to the scenario file
}

TEST(ScenarioTest, AKillServiceFaultAndTheRestartPolicyAreRead) {
  const Scenario sc = parse_scenario(
      with_flight(
          "faults:\n  - {type: kill_service, service: monitor, t_s: 30}\nrestart: {monitor: fail, max_restarts: 2}\n"),
      "x.yaml");
  ASSERT_EQ(sc.faults.size(), 1u);
  EXPECT_EQ(sc.faults[0].type, "kill_service");
  EXPECT_EQ(sc.faults[0].service, "monitor");
  EXPECT_DOUBLE_EQ(sc.faults[0].t_s, 30.0);
  EXPECT_FALSE(sc.restart.monitor);
  EXPECT_EQ(sc.restart.max_restarts, 2);
  const Scenario defaults = parse_scenario(with_flight(""), "x.yaml");
  EXPECT_TRUE(defaults.restart.monitor);
  EXPECT_EQ(defaults.restart.max_restarts, 3);
  EXPECT_EQ(error_of("faults:\n  - {type: kill_service, t_s: 3}\n"),
            "test.yaml: faults[0].service = <missing>: kill_service needs the service to kill");
  EXPECT_EQ(error_of("faults:\n  - {type: kill_service, service: bench, t_s: 3}\n"),
            "test.yaml: faults[0].service = bench: must be one of can-bridge, guidance, imu, monitor, plant");
  EXPECT_TRUE(defaults.restart.imu);
  EXPECT_FALSE(parse_scenario(with_flight("restart: {imu: fail}\n"), "x.yaml").restart.imu);
  EXPECT_EQ(error_of("restart: {imu: again}\n"), "test.yaml: restart.imu = again: must be one of fail, restart");
  EXPECT_EQ(error_of("restart: {guidance: restart}\n"),
            "test.yaml: restart.guidance = restart: must be fail (only the monitor and the imu restart so far)");
  EXPECT_EQ(error_of("restart: {monitor: again}\n"),
            "test.yaml: restart.monitor = again: must be one of fail, restart");
  EXPECT_EQ(error_of("restart: {max_restarts: 1.5}\n"),
            "test.yaml: restart.max_restarts = 1.5: must be a whole number");
  EXPECT_EQ(error_of("restart: {max_restarts: 11}\n"), "test.yaml: restart.max_restarts = 11: must be in [0, 10]");
}

TEST(ScenarioTest, TheFlightConfigurationIsRequiredAndTheGuidanceIsNotTheScenarios) {
  EXPECT_EQ(error_of("name: x\n", false),
            "test.yaml: flight = <missing>: must name the flight computer's configuration file (deploy/flight/)");
  // The flight computer's settings live in its own file: a scenario cannot carry them.
  EXPECT_EQ(error_of("guidance: {gate_altitude_m: 500}"), "test.yaml: guidance = ...: unknown field");
  EXPECT_EQ(parse_scenario(with_flight("name: x\n"), "x.yaml").flight_file, "f.yaml");
  EXPECT_EQ(parse_scenario("flight: /abs/f.yaml\n", "d/x.yaml").flight_file, "/abs/f.yaml");
}

TEST(ScenarioTest, CommandsAreParsedWithTheOneNameTable) {
  const Scenario sc = parse_scenario(
      with_flight("commands:\n  - {t_s: 1, command: arm}\n  - {t_s: 2, command: descend}\n"
                  "  - {t_s: 3, command: retarget, lat_deg: 1, lon_deg: 2}\n  - {t_s: 4, command: abort}\n"),
      "c.yaml");
  ASSERT_EQ(sc.commands.size(), 4u);
  EXPECT_EQ(sc.commands[0].command, OperatorCommandType::kArm);
  EXPECT_EQ(sc.commands[1].command, OperatorCommandType::kDescend);
  EXPECT_EQ(sc.commands[2].command, OperatorCommandType::kRetarget);
  EXPECT_EQ(sc.commands[3].command, OperatorCommandType::kAbort);
  EXPECT_EQ(error_of("commands: [{t_s: 1, command: land}]"),
            "test.yaml: commands[0].command = land: must be one of abort, arm, descend, retarget");
  for (const auto& [type, name] : kOperatorCommandNames) {
    EXPECT_EQ(parse_command(name), type);
    EXPECT_EQ(command_name(type), name);
  }
  EXPECT_FALSE(parse_command("ignition-wait").has_value());
}

TEST(ScenarioTest, MissingFileIsAConfigError) {
  EXPECT_THROW(load_scenario("/nonexistent/scenario.yaml"), ConfigError);
}

// GIVEN a folder where a scenario file is expected (it opens, and reads empty) WHEN it is loaded
// THEN it is refused as a folder, not read as an empty scenario.
TEST(ScenarioTest, AFolderIsRefusedAsAFolder) {
  const std::string dir = std::string(LUNAR_SOURCE_DIR) + "/deploy/scenarios";
  EXPECT_EQ(test::config_error_of([&] { return load_scenario(dir); }),
            dir + ": cannot open the scenario file: it is a folder");
}

}  // namespace
}  // namespace lunar

namespace lunar {
namespace {

TEST(ScenarioTest, SensorModelsAndTheirErrorsAreRangeChecked) {
  const Scenario sc = parse_scenario(
      with_flight("sensors: {imu: stim300, altimeter_noise_m: 1.5, velocimeter_dropout_probability: 0.2}"), "s.yaml");
  EXPECT_EQ(sc.sensors.imu, "stim300");
  EXPECT_DOUBLE_EQ(sc.sensors.altimeter_noise_m, 1.5);
  EXPECT_EQ(error_of("sensors: {imu: mpu6050}"),
            "test.yaml: sensors.imu = mpu6050: must be one of ideal, ln200s, stim300");
  EXPECT_EQ(error_of("sensors: {altimeter_noise_m: -1}"),
            "test.yaml: sensors.altimeter_noise_m = -1: must be in [0, 10000]");
  EXPECT_EQ(error_of("sensors: {altimeter_dropout_probability: 1.5}"),
            "test.yaml: sensors.altimeter_dropout_probability = 1.5: must be in [0, 1]");
  EXPECT_FALSE(sc.sensors.imu_gyro_calibrated_bias_dph.has_value());
  EXPECT_DOUBLE_EQ(*parse_scenario(with_flight("sensors: {imu_gyro_calibrated_bias_dph: 0.3}"), "s.yaml")
                        .sensors.imu_gyro_calibrated_bias_dph,
                   0.3);
  EXPECT_EQ(error_of("sensors: {imu_gyro_calibrated_bias_dph: -0.1}"),
            "test.yaml: sensors.imu_gyro_calibrated_bias_dph = -0.1: must be in [0, 3600]");
  EXPECT_EQ(error_of("sensors: {imu_noise_scale: -1}"), "test.yaml: sensors.imu_noise_scale = -1: must be in [0, 100]");
  EXPECT_DOUBLE_EQ(parse_scenario(with_flight("sensors: {imu_bias_scale: 2}"), "s.yaml").sensors.imu_bias_scale, 2.0);
}

}  // namespace
}  // namespace lunar

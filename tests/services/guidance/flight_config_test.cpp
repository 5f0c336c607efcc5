#include "lunar/guidance/flight_config.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "lunar/bench/flight.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/common/scenario.hpp"

namespace lunar::guidance {
namespace {

const std::string kFlightDir = std::string(LUNAR_SOURCE_DIR) + "/deploy/flight/";

std::string error_of(const std::string& yaml) {
  try {
    parse_flight_config(yaml, "f.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(FlightConfigTest, EveryShippedFileLoads) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(kFlightDir)) {
    SCOPED_TRACE(e.path().string());
    EXPECT_NO_THROW(load_flight_config(e.path().string()));
    ++n;
  }
  EXPECT_GE(n, 9);
}

// GIVEN a mission file on a vehicle file on the lander file WHEN loaded THEN each level overrides
// the one below: the datasheet figures of the STIM300 set, the site of the mission.
TEST(FlightConfigTest, AMissionFileOverridesItsBase) {
  const Config f = load_flight_config(kFlightDir + "nominal-stim300.yaml");
  EXPECT_DOUBLE_EQ(f.vehicle.max_thrust_N, 6500.0);  // lander.yaml
  EXPECT_DOUBLE_EQ(f.sensors.gyro_arw_dpsh, 0.15);   // lander-stim300.yaml
  EXPECT_DOUBLE_EQ(f.sensors.altimeter_noise_m, 0.5);
  EXPECT_DOUBLE_EQ(f.guidance.max_divert_m, 300.0);
  EXPECT_DOUBLE_EQ(f.site.lon_deg, 20.0);  // the mission file
  EXPECT_EQ(f.rates.guidance_period_ns, 20'000'000);
  const Config p = load_flight_config(kFlightDir + "paper-open-loop.yaml");
  EXPECT_EQ(p.guidance.mode, GuidanceMode::kOpenLoop);
  EXPECT_TRUE(p.moon.paper_mode);
  EXPECT_EQ(p.rates.guidance_period_ns, 5'000'000);
}

TEST(FlightConfigTest, BadFieldsNameFileFieldValueAndBound) {
  EXPECT_EQ(error_of("vehicle: {isp_s: -3}"), "f.yaml: vehicle.isp_s = -3: must be in (0, 10000]");
  EXPECT_EQ(error_of("sensors: {imu: {gyro_bias_sigma_dph: 4000}}"),
            "f.yaml: sensors.imu.gyro_bias_sigma_dph = 4000: must be in [0, 3600]");
  EXPECT_EQ(error_of("sensors: {altimeter: {bias_m: -0.2}}"),
            "f.yaml: sensors.altimeter.bias_m = -0.2: must be in [0, 10000]");
  EXPECT_EQ(error_of("navigation: {zero_g_calibration: sometimes}"),
            "f.yaml: navigation.zero_g_calibration = sometimes: must be true or false");
  EXPECT_EQ(error_of("guidance: {pinpoint_sigma_m: 0}"),
            "f.yaml: guidance.pinpoint_sigma_m = 0: must be in (0, 1000000]");
  EXPECT_EQ(error_of("guidance: {pitched_braking: maybe}"),
            "f.yaml: guidance.pitched_braking = maybe: must be true or false");
  EXPECT_EQ(error_of("guidance: {predictor: guess}"),
            "f.yaml: guidance.predictor = guess: must be one of analytical, numerical");
  EXPECT_EQ(error_of("rates: {guidance_hz: 30}").find("f.yaml: rates.guidance_hz"), 0u);
  EXPECT_EQ(error_of("vehicle: {throttle_min: 0.8, throttle_max: 0.5}"),
            "f.yaml: vehicle.throttle_min = 0.8: must be <= vehicle.throttle_max (0.5)");
  // Cross-field: a minimum thrust the terminal descent cannot fly under.
  EXPECT_EQ(error_of("vehicle: {max_thrust_N: 200000}"),
            "f.yaml: vehicle.throttle_min: the minimum thrust cannot be held near touchdown");
  // a key that is not a name: the file's error with its line, not a yaml-cpp exception
  EXPECT_EQ(error_of("guidance:\n  ? [a]\n  : 1\n"),
            "f.yaml: guidance.<key at line 2> = <a list>: a field's name must be a scalar");
}

TEST(FlightConfigTest, UnknownFieldsAndTruthFieldsAreRejected) {
  EXPECT_EQ(error_of("vehicle: {isp: 300}"), "f.yaml: vehicle.isp = 300: unknown field");
  // What only the world knows has no place here: the error realisation, its seed, the start.
  EXPECT_EQ(error_of("seed: 3"), "f.yaml: seed = 3: unknown field");
  EXPECT_EQ(error_of("sensors: {imu: {name: stim300}}"), "f.yaml: sensors.imu.name = stim300: unknown field");
  EXPECT_EQ(error_of("handover: {position_sigma_m: 100}"), "f.yaml: handover = ...: unknown field");
  EXPECT_NE(error_of("{{{").find("invalid YAML"), std::string::npos);
}

TEST(FlightConfigTest, BaseFilesAreFoundRelativeAndCyclesStop) {
  const auto dir = std::filesystem::temp_directory_path() / ("flight_cfg_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "a.yaml") << "base: b.yaml\n";
  std::ofstream(dir / "b.yaml") << "base: a.yaml\n";
  std::ofstream(dir / "c.yaml") << "base: missing.yaml\n";
  try {
    load_flight_config((dir / "a.yaml").string());
    ADD_FAILURE() << "a cycle of base files loaded";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("base = "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("at most 8 levels"), std::string::npos) << e.what();
  }
  try {
    load_flight_config((dir / "c.yaml").string());
    ADD_FAILURE() << "a missing base loaded";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("c.yaml: base = missing.yaml: no such flight configuration file"),
              std::string::npos)
        << e.what();
  }
  // A folder as the base (found by fuzz.config_parse: "base: ../" opened and read empty).
  std::ofstream(dir / "d.yaml") << "base: ../\n";
  try {
    load_flight_config((dir / "d.yaml").string());
    ADD_FAILURE() << "a folder loaded as a base";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("d.yaml: base = ../: no such flight configuration file"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

// GIVEN a scenario and a flight configuration that disagree on the site or a rate WHEN checked
// THEN one line names both files and the field.
TEST(FlightConfigTest, AFlightFileThatContradictsTheScenarioIsRefused) {
  const Scenario sc = load_scenario(std::string(LUNAR_SOURCE_DIR) + "/deploy/scenarios/nominal.yaml");
  Config f = bench::load_flight_for(sc);  // agrees
  f.site.lon_deg = 21.0;
  try {
    bench::check_flight_agrees(sc, f, "mission.yaml");
    ADD_FAILURE() << "a different site passed";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), sc.file +
                                         ": site.lon_deg = 20 but mission.yaml: site.lon_deg = 21: the flight "
                                         "computer must be loaded with the scenario's landing site");
  }
  f = bench::load_flight_for(sc);
  f.rates.imu_period_ns = 10'000'000;
  try {
    bench::check_flight_agrees(sc, f, "mission.yaml");
    ADD_FAILURE() << "a different IMU rate passed";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).find(sc.file + ": rates.imu_hz = 200 but mission.yaml: rates.imu_hz = 100: "), 0u)
        << e.what();
  }
}

}  // namespace
}  // namespace lunar::guidance

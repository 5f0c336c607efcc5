#pragma once
/// A scenario: the world of one bench run (truth vehicle, orbit, sensor error models and seeds,
/// faults, the operator timeline, the ground's handover dispersion, limits), loaded from YAML
/// and validated field by field. Every world-side process (plant, sensors, monitor, bench) loads
/// the same file, so all derive the same schedule and state. The flight computer never reads
/// it: it has its own flight configuration (`flight:`, deploy/flight/), and the bench sends it
/// the handover state and the timeline.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "lunar/common/moon.hpp"
#include "lunar/common/operator_command.hpp"

namespace lunar {

/// The lander.
struct VehicleConfig {
  std::string name = "lander";
  double dry_mass_kg = 700.0;
  double propellant_kg = 900.0;
  double max_thrust_N = 6500.0;
  double isp_s = 320.0;
  double throttle_min = 0.1;  ///< fraction of max thrust
  double throttle_max = 1.0;
  double max_slew_rate_dps = 20.0;       ///< attitude slew rate limit
  double max_angular_accel_dps2 = 20.0;  ///< attitude angular acceleration limit
  double slew_time_constant_s = 0.2;     ///< attitude pointing time constant
  double thrust_time_constant_s = 0.0;   ///< first-order engine lag (0: instantaneous)
  double throttle_forbidden_min = 0.0;   ///< throttle band the engine cannot hold (Apollo LM:
  double throttle_forbidden_max = 0.0;   ///< 0.65-0.925); both 0: none
};

/// An explicit start state instead of the orbit (e.g. the paper's Table 1 state). Inertial speed;
/// alpha from the local vertical (90 = horizontal), heading the azimuth of the horizontal velocity
/// (90 = east).
struct StartConfig {
  bool given = false;
  double altitude_m = 100e3;
  double speed_mps = 1688.0;
  double alpha_deg = 90.0;
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double heading_deg = 90.0;
};

/// A fault injected at a sim time.
struct FaultConfig {
  /// engine_out | thrust_loss | imu_dropout | imu_stuck | imu_bias_jump | altimeter_invalid |
  /// kill_service (the bench sends SIGKILL to `service` once the truth reaches t_s)
  std::string type;
  double t_s = 0.0;
  double duration_s = 0.0;  ///< 0: until the end (for interval faults)
  double fraction = 0.0;    ///< thrust_loss: fraction of the maximum thrust lost
  double gyro_dph = 0.0;    ///< imu_bias_jump: added gyro bias, every axis [deg/h]
  double accel_ug = 0.0;    ///< imu_bias_jump: added accel bias, every axis [micro g]
  std::string service;      ///< kill_service: monitor | plant | imu | guidance | can-bridge
};

/// What the bench does when a service dies mid-run (`restart:`): restart it, or end the run
/// failed naming it.
struct RestartConfig {
  /// The monitor restarts and records into a new segment (OUT/recording-N.mcap, N = 1, 2, ...).
  bool monitor = true;
  /// The sensor emulator restarts (lunar-imu --resume) and answers the plant's replay of every
  /// truth after the flight computer's last command, then the live truth: the descent goes on.
  bool imu = true;
  /// Restarts of one service before its next death fails the run.
  int max_restarts = 3;
};

/// Initial orbit, Keplerian elements about the Moon's centre in MCI.
struct OrbitConfig {
  double periapsis_altitude_m = 100e3;
  double apoapsis_altitude_m = 100e3;
  double inclination_deg = 0.0;
  double raan_deg = 0.0;
  double arg_periapsis_deg = 0.0;
  double true_anomaly_deg = 0.0;
};

/// Landing site on the (rotating) spherical surface.
struct SiteConfig {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
};

/// Periods of every periodic activity [ns]; each a multiple of the bus step.
struct RatesConfig {
  std::int64_t bus_step_ns = 5'000'000;
  std::int64_t plant_substep_ns = 1'000'000;
  std::int64_t imu_period_ns = 5'000'000;
  std::int64_t altimeter_period_ns = 50'000'000;
  std::int64_t velocimeter_period_ns = 50'000'000;
  std::int64_t guidance_period_ns = 20'000'000;
};

/// Sensor models: the IMU by name (a datasheet parameter set), altimeter and velocimeter errors.
struct SensorsConfig {
  std::string imu = "ideal";     ///< ideal | stim300 | ln200s
  double imu_noise_scale = 1.0;  ///< the truth IMU's white noise (ARW, VRW) times this (model mismatch)
  double imu_bias_scale = 1.0;   ///< its turn-on bias and bias instability times this
  /// The gyro turn-on bias left by the in-orbit calibration against the star tracker before the
  /// handover (1-sigma per axis, [deg/h]): the IMU then emits the compensated rates, whose
  /// run-to-run bias is this residual instead of the IMU class's own. Absent: uncalibrated.
  std::optional<double> imu_gyro_calibrated_bias_dph;
  double altimeter_max_range_m = 20e3;
  double altimeter_noise_m = 0.0;              ///< 1-sigma range noise
  double altimeter_bias_m = 0.0;               ///< constant range bias
  double altimeter_dropout_probability = 0.0;  ///< chance that a sample is invalid
  double velocimeter_max_range_m = 10e3;
  double velocimeter_noise_mps = 0.0;  ///< 1-sigma per axis
  double velocimeter_bias_mps = 0.0;   ///< constant, per axis
  double velocimeter_dropout_probability = 0.0;
  int velocimeter_beams = 4;  ///< 3 or 4 beams, canted from -x_B
  double velocimeter_beam_cant_deg = 20.0;
};

/// The state ground tracking hands over before ignition: the scenario's initial state plus a
/// seeded dispersion with these 1-sigma values, sent by lunar-bench as the HandoverState message
/// with that covariance (the navigation's initial covariance).
struct HandoverConfig {
  double position_sigma_m = 0.0;
  double velocity_sigma_mps = 0.0;
  double attitude_sigma_deg = 0.0;
};

/// An operator command on the scenario's timeline, sent by lunar-bench time-tagged: the guidance
/// executes it at t_s of sim time.
struct CommandConfig {
  double t_s = 0.0;
  OperatorCommandType command = OperatorCommandType::kArm;  ///< arm | descend | abort | retarget
  double lat_deg = 0.0;                                     ///< retarget only
  double lon_deg = 0.0;
};

/// Pass/fail limits of the run, each optional.
struct LimitsConfig {
  std::optional<double> vertical_speed_mps;
  std::optional<double> horizontal_speed_mps;
  std::optional<double> tilt_deg;
  std::optional<double> miss_distance_m;
  /// Flown trajectory (OUT/trajectory.csv) against the descent library's numerical solution:
  /// the largest difference in percent of each column's range (1 m where a column is zero).
  std::optional<double> trajectory_error_pct;
};

/// What the lander survives: beyond any of these, the touchdown is a crash.
struct CrashConfig {
  double vertical_speed_mps = 3.0;
  double horizontal_speed_mps = 2.0;
  double tilt_deg = 15.0;
};

/// One scenario file.
struct Scenario {
  std::string file;  ///< path it was loaded from
  std::string name;
  std::uint64_t seed = 1;
  std::int64_t duration_ns = 1200LL * 1'000'000'000LL;  ///< sim-time limit of the run
  MoonConfig moon;
  VehicleConfig vehicle;
  OrbitConfig orbit;
  StartConfig start;
  SiteConfig site;
  RatesConfig rates;
  SensorsConfig sensors;
  /// The flight computer's configuration file (`flight:`, relative to the scenario file): the
  /// bench checks it agrees with this scenario (site, rates) and gives it to the guidance.
  std::string flight_file;
  LimitsConfig limits;
  CrashConfig crash;
  std::vector<FaultConfig> faults;
  RestartConfig restart;
  HandoverConfig handover;
  std::vector<CommandConfig> commands;    ///< in time order
  std::string expect_verdict = "landed";  ///< the verdict that passes (e.g. no_touchdown for open loop)
};

/// The landing site at t_ns: the scenario's, or the last retarget on the timeline before t_ns.
SiteConfig site_at(const Scenario& sc, std::int64_t t_ns);

/// Loads and validates a scenario file. Throws ConfigError with one line
/// "FILE: FIELD = VALUE: BOUND" on the first bad or unknown field.
Scenario load_scenario(const std::string& path);

/// Parses and validates a scenario from YAML text; file is used in messages only.
Scenario parse_scenario(const std::string& yaml_text, const std::string& file);

}  // namespace lunar

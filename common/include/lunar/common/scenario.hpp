#pragma once
/// A scenario: everything one bench run needs, loaded from YAML and validated field by field.
/// Every process of a run loads the same file, so all derive the same schedule and state.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace lunar {

/// The Moon model.
struct MoonConfig {
  double mu_m3ps2 = 4.9028e12;                ///< gravitational parameter
  double radius_m = 1737.4e3;                 ///< spherical surface radius
  bool rotation = true;                       ///< the surface (and the site) rotates
  double rotation_rate_radps = 2.6616995e-6;  ///< sidereal rate about MCI z
  bool paper_mode = false;                    ///< constant gravity toward the centre (the paper's model)
  double paper_g_mps2 = 1.623;                ///< gravity in paper mode
};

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
  std::string type;  ///< engine_out | thrust_loss | imu_dropout | imu_stuck | imu_bias_jump | altimeter_invalid
  double t_s = 0.0;
  double duration_s = 0.0;  ///< 0: until the end (for interval faults)
  double fraction = 0.0;    ///< thrust_loss: fraction of the maximum thrust lost
  double gyro_dph = 0.0;    ///< imu_bias_jump: added gyro bias, every axis [deg/h]
  double accel_ug = 0.0;    ///< imu_bias_jump: added accel bias, every axis [micro g]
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
  std::string imu = "ideal";  ///< ideal | stim300 | ln200s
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

/// Guidance settings.
struct GuidanceConfig {
  /// closed_loop: targeting, predictor-corrector braking, terminal descent (the flight software);
  /// open_loop: ignition at ignition_time_s, constant thrust/mass gravity turn, engine cut below
  /// open_loop_stop_speed_mps (the paper's trajectory, for comparison with the descent library).
  std::string mode = "closed_loop";
  double ignition_time_s = 10.0;             ///< open loop: engine ignition [s of sim time]
  double braking_thrust_to_mass_mps2 = 3.0;  ///< open loop: the paper's N
  double open_loop_stop_speed_mps = 1.0;     ///< open loop: engine cut below this speed
  double terminal_speed_mps = 40.0;          ///< open loop: terminal phase below this speed (0: none)
  // Closed loop.
  std::string predictor = "analytical";  ///< analytical (advanced tau solution) | numerical
  double predictor_calibration_s =
      10.0;                        ///< analytical: re-fit to the numerical solution this often (0: at ignition only)
  double gate_altitude_m = 500.0;  ///< terminal gate: altitude over the site
  double gate_speed_mps = 30.0;    ///< terminal gate: speed (the braking burn ends there)
  double throttle_margin = 0.85;   ///< fraction of the current maximum thrust/mass targeting may plan
  double max_crossrange_tilt_deg = 30.0;  ///< largest thrust angle out of the velocity plane
  bool pitched_braking = true;  ///< where no gravity turn reaches the gate: brake pitched, holding the altitude, first
  double pitched_altitude_bandwidth_radps = 0.03;  ///< pitched braking: altitude-hold loop natural frequency
  double corrector_freeze_s = 15.0;                ///< the throttle is held when less time than this is left
  double terminal_decel_mps2 = 0.8;                ///< planned net deceleration of the terminal descent
  double terminal_max_descent_mps = 15.0;          ///< largest commanded descent rate in the terminal phase
  double touchdown_speed_mps = 0.8;                ///< commanded vertical speed at contact
  double velocity_gain_per_s = 0.5;                ///< terminal vertical velocity loop gain
  double position_bandwidth_radps = 0.15;          ///< terminal horizontal position loop natural frequency
  double max_divert_m = 1000.0;          ///< retarget: largest miss at the gate the terminal phase may fly off
  double hold_altitude_m = 30.0;         ///< below this, hover until over the site
  double hold_radius_m = 3.0;            ///< horizontal error that ends the hover
  double pinpoint_sigma_m = 50.0;        ///< terminal: pinpoint only if the horizontal position is known this well
  double max_tilt_deg = 25.0;            ///< terminal tilt limit (3 deg in the last metres)
  double cut_altitude_m = 0.0;           ///< engine cut at this navigated altitude (0: on contact only)
  double abort_altitude_m = 2000.0;      ///< abort: climb to and hold this altitude
  double imu_timeout_s = 0.1;            ///< no valid IMU sample for this long: safe mode
  double nav_gyro_sigma_dpsh = 0.01;     ///< navigation: gyro angle random walk [deg/sqrt(h)]
  double nav_gyro_bias_sigma_dph = 0.0;  ///< navigation: initial gyro bias uncertainty (turn-on bias) [deg/h]
  double nav_gyro_bias_walk = 0.0;       ///< navigation: gyro bias random walk [deg/h/sqrt(s)]
  bool nav_zero_g_calibration = true;    ///< navigation: accelerometer bias from the free-fall readings in orbit
  double nav_accel_bias_walk = 1e-6;     ///< navigation: accelerometer bias random walk [m/s^2/sqrt(s)]
  double nav_accel_bias_sigma_mps2 =
      0.0;                             ///< navigation: initial accelerometer bias uncertainty (turn-on bias) [m/s^2]
  double nav_accel_sigma_mps2 = 1e-3;  ///< navigation process noise (accelerometer errors) [m/s^2/sqrt(Hz)]
};

/// The state ground tracking hands over before ignition: the scenario's initial state plus a
/// seeded dispersion with these 1-sigma values (also the navigation's initial covariance).
struct HandoverConfig {
  double position_sigma_m = 0.0;
  double velocity_sigma_mps = 0.0;
  double attitude_sigma_deg = 0.0;
};

/// An operator command on the scenario's timeline, sent by lunar-bench time-tagged: the guidance
/// executes it at t_s of sim time.
struct CommandConfig {
  double t_s = 0.0;
  std::string command;   ///< arm | descend | abort | retarget
  double lat_deg = 0.0;  ///< retarget only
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
  GuidanceConfig guidance;
  LimitsConfig limits;
  CrashConfig crash;
  std::vector<FaultConfig> faults;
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

#include "lunar/common/applied.hpp"

namespace lunar {

std::map<std::string, double> scenario_values(const Scenario& sc) {
  std::map<std::string, double> v;
  const auto b = [](bool x) { return x ? 1.0 : 0.0; };
  v["moon.mu_m3ps2"] = sc.moon.mu_m3ps2;
  v["moon.radius_m"] = sc.moon.radius_m;
  v["moon.rotation"] = b(sc.moon.rotation);
  v["moon.rotation_rate_radps"] = sc.moon.rotation_rate_radps;
  v["moon.paper_mode"] = b(sc.moon.paper_mode);
  v["moon.paper_g_mps2"] = sc.moon.paper_g_mps2;
  const VehicleConfig& ve = sc.vehicle;
  v["vehicle.dry_mass_kg"] = ve.dry_mass_kg;
  v["vehicle.propellant_kg"] = ve.propellant_kg;
  v["vehicle.max_thrust_N"] = ve.max_thrust_N;
  v["vehicle.isp_s"] = ve.isp_s;
  v["vehicle.throttle_min"] = ve.throttle_min;
  v["vehicle.throttle_max"] = ve.throttle_max;
  v["vehicle.max_slew_rate_dps"] = ve.max_slew_rate_dps;
  v["vehicle.max_angular_accel_dps2"] = ve.max_angular_accel_dps2;
  v["vehicle.slew_time_constant_s"] = ve.slew_time_constant_s;
  v["vehicle.thrust_time_constant_s"] = ve.thrust_time_constant_s;
  v["vehicle.throttle_forbidden_min"] = ve.throttle_forbidden_min;
  v["vehicle.throttle_forbidden_max"] = ve.throttle_forbidden_max;
  const OrbitConfig& o = sc.orbit;
  v["orbit.periapsis_altitude_m"] = o.periapsis_altitude_m;
  v["orbit.apoapsis_altitude_m"] = o.apoapsis_altitude_m;
  v["orbit.inclination_deg"] = o.inclination_deg;
  v["orbit.raan_deg"] = o.raan_deg;
  v["orbit.arg_periapsis_deg"] = o.arg_periapsis_deg;
  v["orbit.true_anomaly_deg"] = o.true_anomaly_deg;
  if (sc.start.given) {
    v["start.altitude_m"] = sc.start.altitude_m;
    v["start.speed_mps"] = sc.start.speed_mps;
    v["start.alpha_deg"] = sc.start.alpha_deg;
    v["start.lat_deg"] = sc.start.lat_deg;
    v["start.lon_deg"] = sc.start.lon_deg;
    v["start.heading_deg"] = sc.start.heading_deg;
  }
  v["site.lat_deg"] = sc.site.lat_deg;
  v["site.lon_deg"] = sc.site.lon_deg;
  const SensorsConfig& s = sc.sensors;
  v["sensors.imu_noise_scale"] = s.imu_noise_scale;
  v["sensors.imu_bias_scale"] = s.imu_bias_scale;
  if (s.imu_gyro_calibrated_bias_dph) {
    v["sensors.imu_gyro_calibrated_bias_dph"] = *s.imu_gyro_calibrated_bias_dph;
  }
  v["sensors.altimeter_max_range_m"] = s.altimeter_max_range_m;
  v["sensors.altimeter_noise_m"] = s.altimeter_noise_m;
  v["sensors.altimeter_bias_m"] = s.altimeter_bias_m;
  v["sensors.altimeter_dropout_probability"] = s.altimeter_dropout_probability;
  v["sensors.velocimeter_max_range_m"] = s.velocimeter_max_range_m;
  v["sensors.velocimeter_noise_mps"] = s.velocimeter_noise_mps;
  v["sensors.velocimeter_bias_mps"] = s.velocimeter_bias_mps;
  v["sensors.velocimeter_dropout_probability"] = s.velocimeter_dropout_probability;
  v["sensors.velocimeter_beams"] = s.velocimeter_beams;
  v["sensors.velocimeter_beam_cant_deg"] = s.velocimeter_beam_cant_deg;
  v["handover.position_sigma_m"] = sc.handover.position_sigma_m;
  v["handover.velocity_sigma_mps"] = sc.handover.velocity_sigma_mps;
  v["handover.attitude_sigma_deg"] = sc.handover.attitude_sigma_deg;
  v["crash.vertical_speed_mps"] = sc.crash.vertical_speed_mps;
  v["crash.horizontal_speed_mps"] = sc.crash.horizontal_speed_mps;
  v["crash.tilt_deg"] = sc.crash.tilt_deg;
  return v;
}

}  // namespace lunar

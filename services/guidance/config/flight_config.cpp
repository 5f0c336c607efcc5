#include "lunar/guidance/flight_config.hpp"

#include <filesystem>
#include <fstream>

#include "lunar/common/errors.hpp"
#include "lunar/common/yaml_fields.hpp"

namespace lunar::guidance {
namespace {

using yaml::kInf;
using yaml::Section;

constexpr int kMaxBaseDepth = 8;

Config parse(const std::string& text, const std::string& file, const Config& defaults, int depth) {
  const YAML::Node root = yaml::load_text(text, file);
  Section top(root, file, "");
  top.text("name", "unnamed");
  Config c = defaults;
  if (root.IsMap() && root["base"]) {
    const std::string base = top.text("base", "");
    if (depth >= kMaxBaseDepth) {
      top.fail("base", base, "at most " + std::to_string(kMaxBaseDepth) + " levels of base files (a cycle?)");
    }
    const std::filesystem::path p = std::filesystem::path(file).parent_path() / base;
    std::error_code kind_ec;
    if (!std::filesystem::is_regular_file(p, kind_ec) || !std::ifstream(p)) {  // a folder opens, and reads empty
      top.fail("base", base, "no such flight configuration file (" + p.string() + ")");
    }
    c = parse(yaml::read_file(p.string(), "base flight configuration named by " + file), p.string(), defaults,
              depth + 1);
  }
  {
    Section s = top.sub("moon");
    MoonConfig& m = c.moon;
    m.mu_m3ps2 = s.number("mu_m3ps2", m.mu_m3ps2, 0.0, kInf, true);
    m.radius_m = s.number("radius_m", m.radius_m, 0.0, kInf, true);
    m.rotation = s.boolean("rotation", m.rotation);
    m.rotation_rate_radps = s.number("rotation_rate_radps", m.rotation_rate_radps, -1e-3, 1e-3);
    m.paper_mode = s.boolean("paper_mode", m.paper_mode);
    m.paper_g_mps2 = s.number("paper_g_mps2", m.paper_g_mps2, 0.0, 100.0, true);
    s.finish();
  }
  {
    Section s = top.sub("vehicle");
    VehicleModel& v = c.vehicle;
    v.dry_mass_kg = s.number("dry_mass_kg", v.dry_mass_kg, 0.0, kInf, true);
    v.propellant_kg = s.number("propellant_kg", v.propellant_kg, 0.0, kInf);
    v.max_thrust_N = s.number("max_thrust_N", v.max_thrust_N, 0.0, kInf, true);
    v.isp_s = s.number("isp_s", v.isp_s, 0.0, 1e4, true);
    v.throttle_min = s.number("throttle_min", v.throttle_min, 0.0, 1.0);
    v.throttle_max = s.number("throttle_max", v.throttle_max, 0.0, 1.0, true);
    if (v.throttle_min > v.throttle_max) {
      s.fail(s.field("throttle_min"), yaml::fmt_number(v.throttle_min),
             "must be <= vehicle.throttle_max (" + yaml::fmt_number(v.throttle_max) + ")");
    }
    v.thrust_time_constant_s = s.number("thrust_time_constant_s", v.thrust_time_constant_s, 0.0, 10.0);
    s.finish();
  }
  {
    Section s = top.sub("rates");
    FlightRates& r = c.rates;
    r.imu_period_ns = s.period_from_hz("imu_hz", r.imu_period_ns, 1e5);
    r.altimeter_period_ns = s.period_from_hz("altimeter_hz", r.altimeter_period_ns, 1e5);
    r.velocimeter_period_ns = s.period_from_hz("velocimeter_hz", r.velocimeter_period_ns, 1e5);
    r.guidance_period_ns = s.period_from_hz("guidance_hz", r.guidance_period_ns, 1e5);
    yaml::check_multiple(s, s.field("altimeter_hz"), r.altimeter_period_ns, r.imu_period_ns, "IMU period");
    yaml::check_multiple(s, s.field("velocimeter_hz"), r.velocimeter_period_ns, r.imu_period_ns, "IMU period");
    yaml::check_multiple(s, s.field("guidance_hz"), r.guidance_period_ns, r.imu_period_ns, "IMU period");
    s.finish();
  }
  {
    Section s = top.sub("sensors");
    SensorSpecs& z = c.sensors;
    {
      Section i = s.sub("imu");
      z.accel_sigma_mps2 = i.number("accel_sigma_mps2", z.accel_sigma_mps2, 0.0, 10.0, true);
      z.accel_bias_sigma_mps2 = i.number("accel_bias_sigma_mps2", z.accel_bias_sigma_mps2, 0.0, 10.0);
      z.accel_bias_walk = i.number("accel_bias_walk", z.accel_bias_walk, 0.0, 1.0);
      z.gyro_arw_dpsh = i.number("gyro_arw_dpsh", z.gyro_arw_dpsh, 0.0, 100.0, true);
      z.gyro_bias_sigma_dph = i.number("gyro_bias_sigma_dph", z.gyro_bias_sigma_dph, 0.0, 3600.0);
      z.gyro_bias_walk = i.number("gyro_bias_walk", z.gyro_bias_walk, 0.0, 100.0);
      i.finish();
    }
    {
      Section a = s.sub("altimeter");
      z.altimeter_noise_m = a.number("noise_m", z.altimeter_noise_m, 0.0, 1e4);
      z.altimeter_bias_m = a.number("bias_m", z.altimeter_bias_m, 0.0, 1e4);
      z.altimeter_max_range_m = a.number("max_range_m", z.altimeter_max_range_m, 0.0, 1e7, true);
      a.finish();
    }
    {
      Section v = s.sub("velocimeter");
      z.velocimeter_noise_mps = v.number("noise_mps", z.velocimeter_noise_mps, 0.0, 1e3);
      z.velocimeter_bias_mps = v.number("bias_mps", z.velocimeter_bias_mps, 0.0, 1e3);
      v.finish();
    }
    s.finish();
  }
  {
    Section s = top.sub("navigation");
    c.sensors.zero_g_calibration = s.boolean("zero_g_calibration", c.sensors.zero_g_calibration);
    s.finish();
  }
  {
    Section s = top.sub("site");
    c.site.lat_deg = s.number("lat_deg", c.site.lat_deg, -90.0, 90.0);
    c.site.lon_deg = s.number("lon_deg", c.site.lon_deg, -180.0, 360.0);
    s.finish();
  }
  {
    Section s = top.sub("guidance");
    GuidanceConfig& g = c.guidance;
    const std::string mode =
        s.text("mode", g.mode == GuidanceMode::kOpenLoop ? "open_loop" : "closed_loop", {"closed_loop", "open_loop"});
    g.mode = mode == "open_loop" ? GuidanceMode::kOpenLoop : GuidanceMode::kClosedLoop;
    g.ignition_time_s = s.number("ignition_time_s", g.ignition_time_s, 0.0, kInf);
    g.braking_thrust_to_mass_mps2 =
        s.number("braking_thrust_to_mass_mps2", g.braking_thrust_to_mass_mps2, 0.0, 100.0, true);
    g.open_loop_stop_speed_mps = s.number("open_loop_stop_speed_mps", g.open_loop_stop_speed_mps, 0.0, 100.0, true);
    g.terminal_speed_mps = s.number("terminal_speed_mps", g.terminal_speed_mps, 0.0, 2000.0);
    const std::string predictor =
        s.text("predictor", g.predictor == PredictorKind::kNumerical ? "numerical" : "analytical",
               {"analytical", "numerical"});
    g.predictor = predictor == "numerical" ? PredictorKind::kNumerical : PredictorKind::kAnalytical;
    g.predictor_calibration_s = s.number("predictor_calibration_s", g.predictor_calibration_s, 0.0, 3600.0);
    g.gate_altitude_m = s.number("gate_altitude_m", g.gate_altitude_m, 10.0, 20000.0);
    g.gate_speed_mps = s.number("gate_speed_mps", g.gate_speed_mps, 1.0, 500.0);
    g.throttle_margin = s.number("throttle_margin", g.throttle_margin, 0.0, 1.0, true);
    g.max_crossrange_tilt_deg = s.number("max_crossrange_tilt_deg", g.max_crossrange_tilt_deg, 0.0, 60.0);
    g.pitched_braking = s.boolean("pitched_braking", g.pitched_braking);
    g.pitched_altitude_bandwidth_radps =
        s.number("pitched_altitude_bandwidth_radps", g.pitched_altitude_bandwidth_radps, 0.0, 1.0, true);
    g.corrector_freeze_s = s.number("corrector_freeze_s", g.corrector_freeze_s, 0.0, 600.0);
    g.terminal_decel_mps2 = s.number("terminal_decel_mps2", g.terminal_decel_mps2, 0.0, 50.0, true);
    g.terminal_max_descent_mps = s.number("terminal_max_descent_mps", g.terminal_max_descent_mps, 0.0, 200.0, true);
    g.touchdown_speed_mps = s.number("touchdown_speed_mps", g.touchdown_speed_mps, 0.0, 20.0, true);
    g.terminal_constant_rate_altitude_m =
        s.number("terminal_constant_rate_altitude_m", g.terminal_constant_rate_altitude_m, 0.0, 1000.0);
    g.velocity_gain_per_s = s.number("velocity_gain_per_s", g.velocity_gain_per_s, 0.0, 100.0, true);
    g.position_bandwidth_radps = s.number("position_bandwidth_radps", g.position_bandwidth_radps, 0.0, 10.0, true);
    g.max_divert_m = s.number("max_divert_m", g.max_divert_m, 0.0, 20000.0);
    g.hold_altitude_m = s.number("hold_altitude_m", g.hold_altitude_m, 0.0, 1000.0);
    g.hold_radius_m = s.number("hold_radius_m", g.hold_radius_m, 0.0, 1000.0, true);
    g.pinpoint_sigma_m = s.number("pinpoint_sigma_m", g.pinpoint_sigma_m, 0.0, 1e6, true);
    g.max_tilt_deg = s.number("max_tilt_deg", g.max_tilt_deg, 3.0, 60.0);
    g.cut_altitude_m = s.number("cut_altitude_m", g.cut_altitude_m, 0.0, 10.0);
    g.abort_altitude_m = s.number("abort_altitude_m", g.abort_altitude_m, 50.0, 200e3);
    g.imu_timeout_s = s.number("imu_timeout_s", g.imu_timeout_s, 0.0, 60.0, true);
    s.finish();
  }
  top.finish();
  c.validate(file.c_str());
  return c;
}

}  // namespace

Config parse_flight_config(const std::string& yaml_text, const std::string& file, const Config& base) {
  return yaml::guarded(file, [&] { return parse(yaml_text, file, base, 0); });
}

Config load_flight_config(const std::string& path) {
  const std::string text = yaml::read_file(path, "flight configuration");
  return yaml::guarded(path, [&] { return parse(text, path, Config{}, 0); });
}

std::map<std::string, double> flight_values(const Config& cfg) {
  std::map<std::string, double> v;
  v["flight.moon.mu_m3ps2"] = cfg.moon.mu_m3ps2;
  v["flight.moon.radius_m"] = cfg.moon.radius_m;
  v["flight.moon.rotation_rate_radps"] = cfg.moon.rotation_rate_radps;
  v["flight.vehicle.dry_mass_kg"] = cfg.vehicle.dry_mass_kg;
  v["flight.vehicle.propellant_kg"] = cfg.vehicle.propellant_kg;
  v["flight.vehicle.max_thrust_N"] = cfg.vehicle.max_thrust_N;
  v["flight.vehicle.isp_s"] = cfg.vehicle.isp_s;
  v["flight.vehicle.throttle_min"] = cfg.vehicle.throttle_min;
  v["flight.vehicle.throttle_max"] = cfg.vehicle.throttle_max;
  v["flight.vehicle.thrust_time_constant_s"] = cfg.vehicle.thrust_time_constant_s;
  v["flight.site.lat_deg"] = cfg.site.lat_deg;
  v["flight.site.lon_deg"] = cfg.site.lon_deg;
  const GuidanceConfig& g = cfg.guidance;
  v["flight.guidance.gate_altitude_m"] = g.gate_altitude_m;
  v["flight.guidance.gate_speed_mps"] = g.gate_speed_mps;
  v["flight.guidance.throttle_margin"] = g.throttle_margin;
  v["flight.guidance.terminal_decel_mps2"] = g.terminal_decel_mps2;
  v["flight.guidance.terminal_max_descent_mps"] = g.terminal_max_descent_mps;
  v["flight.guidance.touchdown_speed_mps"] = g.touchdown_speed_mps;
  v["flight.guidance.terminal_constant_rate_altitude_m"] = g.terminal_constant_rate_altitude_m;
  v["flight.guidance.velocity_gain_per_s"] = g.velocity_gain_per_s;
  v["flight.guidance.max_tilt_deg"] = g.max_tilt_deg;
  v["flight.guidance.abort_altitude_m"] = g.abort_altitude_m;
  return v;
}

}  // namespace lunar::guidance

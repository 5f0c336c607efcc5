#include "lunar/common/scenario.hpp"

#include <cmath>
#include <filesystem>
#include <vector>

#include "lunar/common/errors.hpp"
#include "lunar/common/yaml_fields.hpp"

namespace lunar {
namespace {

using yaml::check_multiple;
using yaml::fmt_number;
using yaml::kInf;
using yaml::Section;

}  // namespace

namespace {

Scenario parse_scenario_unguarded(const std::string& yaml_text, const std::string& file) {
  const YAML::Node root = yaml::load_text(yaml_text, file);
  Scenario sc;
  sc.file = file;
  Section top(root, file, "");
  sc.name = top.text("name", "unnamed");
  if (!yaml::valid_name(sc.name, 80)) {  // it names the run's output folder
    top.fail("name", sc.name,
             "must be 1 to 80 letters, digits, '_', '.' or '-', starting with a letter or digit (it names the "
             "run's output folder)");
  }
  sc.seed = top.uinteger("seed", 1);
  sc.duration_ns = std::llround(top.number("duration_s", 1200.0, 0.0, 86400.0, true) * 1e9);
  {
    const std::string flight = top.text("flight", "");
    if (flight.empty()) {
      top.fail("flight", "<missing>", "must name the flight computer's configuration file (deploy/flight/)");
    }
    const std::filesystem::path p(flight);
    sc.flight_file =
        p.is_absolute() ? flight : (std::filesystem::path(file).parent_path() / p).lexically_normal().string();
  }
  sc.expect_verdict = top.text("expect_verdict", sc.expect_verdict, {"landed", "crashed", "no_touchdown", "aborted"});

  {
    Section s = top.sub("moon");
    sc.moon.mu_m3ps2 = s.number("mu_m3ps2", sc.moon.mu_m3ps2, 0.0, kInf, true);
    sc.moon.radius_m = s.number("radius_m", sc.moon.radius_m, 0.0, kInf, true);
    sc.moon.rotation = s.boolean("rotation", sc.moon.rotation);
    sc.moon.rotation_rate_radps = s.number("rotation_rate_radps", sc.moon.rotation_rate_radps, -1e-3, 1e-3);
    sc.moon.paper_mode = s.boolean("paper_mode", sc.moon.paper_mode);
    sc.moon.paper_g_mps2 = s.number("paper_g_mps2", sc.moon.paper_g_mps2, 0.0, 100.0, true);
    s.finish();
  }
  {
    Section s = top.sub("vehicle");
    VehicleConfig& v = sc.vehicle;
    v.name = s.text("name", v.name);
    if (v.name.empty() || v.name.size() > 15) {
      s.fail(s.field("name"), v.name, "must have 1 to 15 characters");
    }
    v.dry_mass_kg = s.number("dry_mass_kg", v.dry_mass_kg, 0.0, kInf, true);
    v.propellant_kg = s.number("propellant_kg", v.propellant_kg, 0.0, kInf);
    v.max_thrust_N = s.number("max_thrust_N", v.max_thrust_N, 0.0, kInf, true);
    v.isp_s = s.number("isp_s", v.isp_s, 0.0, 1e4, true);
    v.throttle_min = s.number("throttle_min", v.throttle_min, 0.0, 1.0);
    v.throttle_max = s.number("throttle_max", v.throttle_max, 0.0, 1.0, true);
    if (v.throttle_min > v.throttle_max) {
      s.fail(s.field("throttle_min"), fmt_number(v.throttle_min),
             "must be <= vehicle.throttle_max (" + fmt_number(v.throttle_max) + ")");
    }
    v.max_slew_rate_dps = s.number("max_slew_rate_dps", v.max_slew_rate_dps, 0.0, 360.0, true);
    v.max_angular_accel_dps2 = s.number("max_angular_accel_dps2", v.max_angular_accel_dps2, 0.0, 3600.0, true);
    v.slew_time_constant_s = s.number("slew_time_constant_s", v.slew_time_constant_s, 0.0, 100.0, true);
    v.thrust_time_constant_s = s.number("thrust_time_constant_s", v.thrust_time_constant_s, 0.0, 10.0);
    v.throttle_forbidden_min = s.number("throttle_forbidden_min", v.throttle_forbidden_min, 0.0, 1.0);
    v.throttle_forbidden_max = s.number("throttle_forbidden_max", v.throttle_forbidden_max, 0.0, 1.0);
    if (v.throttle_forbidden_max < v.throttle_forbidden_min) {
      s.fail(s.field("throttle_forbidden_max"), fmt_number(v.throttle_forbidden_max),
             "must be >= vehicle.throttle_forbidden_min (" + fmt_number(v.throttle_forbidden_min) + ")");
    }
    s.finish();
  }
  {
    Section s = top.sub("orbit");
    OrbitConfig& o = sc.orbit;
    o.periapsis_altitude_m = s.number("periapsis_altitude_m", o.periapsis_altitude_m, 0.0, 1e8, true);
    o.apoapsis_altitude_m = s.number("apoapsis_altitude_m", o.apoapsis_altitude_m, 0.0, 1e8, true);
    if (o.apoapsis_altitude_m < o.periapsis_altitude_m) {
      s.fail(s.field("apoapsis_altitude_m"), fmt_number(o.apoapsis_altitude_m),
             "must be >= orbit.periapsis_altitude_m (" + fmt_number(o.periapsis_altitude_m) + ")");
    }
    o.inclination_deg = s.number("inclination_deg", o.inclination_deg, 0.0, 180.0);
    o.raan_deg = s.number("raan_deg", o.raan_deg, -360.0, 360.0);
    o.arg_periapsis_deg = s.number("arg_periapsis_deg", o.arg_periapsis_deg, -360.0, 360.0);
    o.true_anomaly_deg = s.number("true_anomaly_deg", o.true_anomaly_deg, -360.0, 360.0);
    s.finish();
  }
  if (root["start"]) {
    Section s = top.sub("start");
    StartConfig& st = sc.start;
    st.given = true;
    st.altitude_m = s.number("altitude_m", st.altitude_m, 0.0, 1e8, true);
    st.speed_mps = s.number("speed_mps", st.speed_mps, 0.0, 1e4);
    st.alpha_deg = s.number("alpha_deg", st.alpha_deg, 0.0, 180.0);
    st.lat_deg = s.number("lat_deg", st.lat_deg, -89.0, 89.0);
    st.lon_deg = s.number("lon_deg", st.lon_deg, -180.0, 360.0);
    st.heading_deg = s.number("heading_deg", st.heading_deg, -360.0, 360.0);
    s.finish();
  }
  {
    const YAML::Node list = root["faults"];
    top.mark("faults");
    if (list && !list.IsSequence()) {
      top.fail("faults", "<not a list>", "must be a list of faults");
    }
    for (std::size_t i = 0; list && i < list.size(); ++i) {
      Section s(list[i], file, "faults[" + std::to_string(i) + "]");
      FaultConfig f;
      f.type = s.text("type", "",
                      {"engine_out", "thrust_loss", "imu_dropout", "imu_stuck", "imu_bias_jump", "altimeter_invalid",
                       "kill_service"});
      if (f.type.empty()) {
        s.fail(s.field("type"), "<missing>", "must be given");
      }
      if (f.type == "kill_service") {
        f.service = s.text("service", "", {"monitor", "plant", "imu", "guidance", "can-bridge"});
        if (f.service.empty()) {
          s.fail(s.field("service"), "<missing>", "kill_service needs the service to kill");
        }
      }
      f.t_s = s.number("t_s", 0.0, 0.0, 86400.0);
      f.duration_s = s.number("duration_s", 0.0, 0.0, 86400.0);
      f.fraction = s.number("fraction", f.type == "thrust_loss" ? 0.5 : 0.0, 0.0, 1.0);
      f.gyro_dph = s.number("gyro_dph", 0.0, -1e6, 1e6);
      f.accel_ug = s.number("accel_ug", 0.0, -1e7, 1e7);
      s.finish();
      sc.faults.push_back(f);
    }
  }
  {
    Section s = top.sub("site");
    sc.site.lat_deg = s.number("lat_deg", sc.site.lat_deg, -90.0, 90.0);
    sc.site.lon_deg = s.number("lon_deg", sc.site.lon_deg, -180.0, 360.0);
    s.finish();
  }
  {
    Section s = top.sub("rates");
    RatesConfig& r = sc.rates;
    const double bus_ms = s.number("bus_step_ms", 5.0, 0.0, 1000.0, true);
    r.bus_step_ns = std::llround(bus_ms * 1e6);
    if (std::fabs(bus_ms * 1e6 - static_cast<double>(r.bus_step_ns)) > 1e-6) {
      s.fail(s.field("bus_step_ms"), fmt_number(bus_ms), "must be a whole number of nanoseconds");
    }
    r.plant_substep_ns = s.period_from_hz("plant_hz", r.plant_substep_ns, 1e6);
    r.imu_period_ns = s.period_from_hz("imu_hz", r.imu_period_ns, 1e5);
    r.altimeter_period_ns = s.period_from_hz("altimeter_hz", r.altimeter_period_ns, 1e5);
    r.velocimeter_period_ns = s.period_from_hz("velocimeter_hz", r.velocimeter_period_ns, 1e5);
    r.guidance_period_ns = s.period_from_hz("guidance_hz", r.guidance_period_ns, 1e5);
    if (r.bus_step_ns % r.plant_substep_ns != 0) {
      s.fail(s.field("plant_hz"), fmt_number(1e9 / static_cast<double>(r.plant_substep_ns)),
             "substep must divide the bus step (" + std::to_string(r.bus_step_ns) + " ns)");
    }
    check_multiple(s, s.field("imu_hz"), r.imu_period_ns, r.bus_step_ns, "bus step");
    check_multiple(s, s.field("altimeter_hz"), r.altimeter_period_ns, r.imu_period_ns, "IMU period");
    check_multiple(s, s.field("velocimeter_hz"), r.velocimeter_period_ns, r.imu_period_ns, "IMU period");
    check_multiple(s, s.field("guidance_hz"), r.guidance_period_ns, r.imu_period_ns, "IMU period");
    s.finish();
  }
  {
    Section s = top.sub("sensors");
    SensorsConfig& z = sc.sensors;
    z.imu = s.text("imu", z.imu, {"ideal", "stim300", "ln200s"});
    z.imu_noise_scale = s.number("imu_noise_scale", z.imu_noise_scale, 0.0, 100.0);
    z.imu_bias_scale = s.number("imu_bias_scale", z.imu_bias_scale, 0.0, 100.0);
    z.imu_gyro_calibrated_bias_dph = s.optional_number("imu_gyro_calibrated_bias_dph", 0.0, 3600.0);
    z.altimeter_max_range_m = s.number("altimeter_max_range_m", z.altimeter_max_range_m, 0.0, 1e7, true);
    z.altimeter_noise_m = s.number("altimeter_noise_m", z.altimeter_noise_m, 0.0, 1e4);
    z.altimeter_bias_m = s.number("altimeter_bias_m", z.altimeter_bias_m, -1e4, 1e4);
    z.altimeter_dropout_probability =
        s.number("altimeter_dropout_probability", z.altimeter_dropout_probability, 0.0, 1.0);
    z.velocimeter_max_range_m = s.number("velocimeter_max_range_m", z.velocimeter_max_range_m, 0.0, 1e7, true);
    z.velocimeter_noise_mps = s.number("velocimeter_noise_mps", z.velocimeter_noise_mps, 0.0, 1e3);
    z.velocimeter_bias_mps = s.number("velocimeter_bias_mps", z.velocimeter_bias_mps, -1e3, 1e3);
    z.velocimeter_dropout_probability =
        s.number("velocimeter_dropout_probability", z.velocimeter_dropout_probability, 0.0, 1.0);
    const double beams = s.number("velocimeter_beams", z.velocimeter_beams, 3.0, 4.0);
    if (beams != std::floor(beams)) {
      s.fail(s.field("velocimeter_beams"), fmt_number(beams), "must be 3 or 4");
    }
    z.velocimeter_beams = static_cast<int>(beams);
    z.velocimeter_beam_cant_deg = s.number("velocimeter_beam_cant_deg", z.velocimeter_beam_cant_deg, 1.0, 60.0);
    s.finish();
  }
  {
    Section s = top.sub("restart");
    sc.restart.monitor = s.text("monitor", "restart", {"restart", "fail"}) == "restart";
    sc.restart.imu = s.text("imu", "restart", {"restart", "fail"}) == "restart";
    // The recorder and the sensor emulator restart so far; a death of the others ends the run
    // (said here, so a scenario never believes it asked for more).
    for (const char* service : {"plant", "guidance", "can-bridge"}) {
      if (const std::string v = s.text(service, "fail"); v != "fail") {
        s.fail(s.field(service), v, "must be fail (only the monitor and the imu restart so far)");
      }
    }
    // (each restart takes a participant id of its own: at most 19 in one run, the bench says)
    const double n = s.number("max_restarts", sc.restart.max_restarts, 0.0, 10.0);
    if (n != std::floor(n)) {
      s.fail(s.field("max_restarts"), fmt_number(n), "must be a whole number");
    }
    sc.restart.max_restarts = static_cast<int>(n);
    s.finish();
  }
  {
    Section s = top.sub("handover");
    sc.handover.position_sigma_m = s.number("position_sigma_m", 0.0, 0.0, 100e3);
    sc.handover.velocity_sigma_mps = s.number("velocity_sigma_mps", 0.0, 0.0, 1000.0);
    sc.handover.attitude_sigma_deg = s.number("attitude_sigma_deg", 0.0, 0.0, 10.0);
    s.finish();
  }
  {
    const YAML::Node list = root["commands"];
    top.mark("commands");
    if (list && !list.IsSequence()) {
      top.fail("commands", "<not a list>", "must be a list of commands");
    }
    double prev_t = 0.0;
    for (std::size_t i = 0; list && i < list.size(); ++i) {
      Section s(list[i], file, "commands[" + std::to_string(i) + "]");
      CommandConfig c;
      std::set<std::string> names;
      for (const auto& [type, name] : kOperatorCommandNames) {
        names.insert(std::string(name));
      }
      const std::string command = s.text("command", "", names);
      if (command.empty()) {
        s.fail(s.field("command"), "<missing>", "must be given");
      }
      c.command = *parse_command(command);
      c.t_s = s.number("t_s", 0.0, prev_t, 86400.0);
      prev_t = c.t_s;
      if (c.command == OperatorCommandType::kRetarget) {
        if (!list[i]["lat_deg"] || !list[i]["lon_deg"]) {
          s.fail(s.field("lat_deg"), "<missing>", "retarget needs lat_deg and lon_deg");
        }
        c.lat_deg = s.number("lat_deg", 0.0, -90.0, 90.0);
        c.lon_deg = s.number("lon_deg", 0.0, -180.0, 360.0);
      }
      s.finish();
      sc.commands.push_back(c);
    }
    if (sc.commands.size() > 32) {
      top.fail("commands", std::to_string(sc.commands.size()) + " commands", "at most 32");
    }
  }
  {
    Section s = top.sub("limits");
    sc.limits.vertical_speed_mps = s.optional_number("vertical_speed_mps", 0.0, kInf, true);
    sc.limits.horizontal_speed_mps = s.optional_number("horizontal_speed_mps", 0.0, kInf, true);
    sc.limits.tilt_deg = s.optional_number("tilt_deg", 0.0, 180.0, true);
    sc.limits.miss_distance_m = s.optional_number("miss_distance_m", 0.0, kInf, true);
    sc.limits.trajectory_error_pct = s.optional_number("trajectory_error_pct", 0.0, 100.0, true);
    s.finish();
  }
  {
    Section s = top.sub("crash");
    sc.crash.vertical_speed_mps = s.number("vertical_speed_mps", sc.crash.vertical_speed_mps, 0.0, kInf, true);
    sc.crash.horizontal_speed_mps = s.number("horizontal_speed_mps", sc.crash.horizontal_speed_mps, 0.0, kInf, true);
    sc.crash.tilt_deg = s.number("tilt_deg", sc.crash.tilt_deg, 0.0, 180.0, true);
    s.finish();
  }
  top.finish();
  if (sc.duration_ns % sc.rates.bus_step_ns != 0) {
    top.fail("duration_s", fmt_number(static_cast<double>(sc.duration_ns) * 1e-9),
             "must be a whole number of bus steps");
  }
  return sc;
}

}  // namespace

Scenario parse_scenario(const std::string& yaml_text, const std::string& file) {
  return yaml::guarded(file, [&] { return parse_scenario_unguarded(yaml_text, file); });
}

SiteConfig site_at(const Scenario& sc, std::int64_t t_ns) {
  SiteConfig site = sc.site;
  for (const CommandConfig& c : sc.commands) {
    if (c.command == OperatorCommandType::kRetarget && std::llround(c.t_s * 1e9) <= t_ns) {
      site.lat_deg = c.lat_deg;
      site.lon_deg = c.lon_deg;
    }
  }
  return site;
}

Scenario load_scenario(const std::string& path) {
  return parse_scenario(yaml::read_file(path, "scenario file"), path);
}

}  // namespace lunar

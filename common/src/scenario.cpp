#include "lunar/common/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <vector>

#include "lunar/common/errors.hpp"

namespace lunar {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string fmt_number(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

/// Reads one YAML mapping, checking every field's type and range, and rejecting unknown keys.
class Section {
 public:
  Section(YAML::Node node, std::string file, std::string path)
      : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) {
      fail(path_.empty() ? "(top level)" : path_, "<not a mapping>", "must be a mapping of fields");
    }
  }

  [[noreturn]] void fail(const std::string& field, const std::string& value, const std::string& bound) const {
    throw ConfigError(file_ + ": " + field + " = " + value + ": " + bound);
  }

  std::string field(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  /// Number in [lo, hi] (lo_open/hi_open for strict bounds); keeps def when absent.
  double number(const std::string& key, double def, double lo, double hi, bool lo_open = false, bool hi_open = false) {
    const YAML::Node n = get(key);
    if (!n) {
      return def;
    }
    double v = 0.0;
    const std::string text = n.IsScalar() ? n.Scalar() : std::string("<not a number>");
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(field(key), text, "must be a number");
    }
    if (!std::isfinite(v)) {
      fail(field(key), text, "must be a finite number");
    }
    const bool below = lo_open ? v <= lo : v < lo;
    const bool above = hi_open ? v >= hi : v > hi;
    if (below || above) {
      fail(field(key), fmt_number(v), bound_text(lo, hi, lo_open, hi_open));
    }
    return v;
  }

  std::optional<double> optional_number(const std::string& key, double lo, double hi, bool lo_open = false) {
    if (!get(key)) {
      return std::nullopt;
    }
    return number(key, 0.0, lo, hi, lo_open);
  }

  std::uint64_t uinteger(const std::string& key, std::uint64_t def) {
    const YAML::Node n = get(key);
    if (!n) {
      return def;
    }
    try {
      const auto v = n.as<long long>();
      if (v < 0) {
        fail(field(key), n.Scalar(), "must be an integer >= 0");
      }
      return static_cast<std::uint64_t>(v);
    } catch (const YAML::Exception&) {
      fail(field(key), n.IsScalar() ? n.Scalar() : "<not a scalar>", "must be an integer >= 0");
    }
  }

  bool boolean(const std::string& key, bool def) {
    const YAML::Node n = get(key);
    if (!n) {
      return def;
    }
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(field(key), n.IsScalar() ? n.Scalar() : "<not a scalar>", "must be true or false");
    }
  }

  std::string text(const std::string& key, const std::string& def, const std::set<std::string>& allowed = {}) {
    const YAML::Node n = get(key);
    if (!n) {
      return def;
    }
    if (!n.IsScalar()) {
      fail(field(key), "<not a scalar>", "must be a string");
    }
    const std::string v = n.Scalar();
    if (!allowed.empty() && allowed.count(v) == 0) {
      std::string list;
      for (const auto& a : allowed) {
        list += (list.empty() ? "" : ", ") + a;
      }
      fail(field(key), v, "must be one of " + list);
    }
    return v;
  }

  /// Period in ns from a rate in Hz; the period must be a whole number of nanoseconds.
  std::int64_t period_from_hz(const std::string& key, std::int64_t def_ns, double max_hz) {
    const double def_hz = 1e9 / static_cast<double>(def_ns);
    const double hz = number(key, def_hz, 0.0, max_hz, true);
    const double period = 1e9 / hz;
    const auto period_ns = static_cast<std::int64_t>(std::llround(period));
    if (std::fabs(period - static_cast<double>(period_ns)) > 1e-6 * period) {
      fail(field(key), fmt_number(hz), "must give a whole number of nanoseconds per period");
    }
    return period_ns;
  }

  Section sub(const std::string& key) { return Section(get(key), file_, field(key)); }

  /// Marks a key read elsewhere (a list), so finish() accepts it.
  void mark(const std::string& key) { used_.insert(key); }

  /// Rejects every key that was never read: a typo never passes silently.
  void finish() const {
    if (!node_ || !node_.IsMap()) {
      return;
    }
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (used_.count(key) == 0) {
        fail(field(key), kv.second.IsScalar() ? kv.second.Scalar() : "...", "unknown field");
      }
    }
  }

 private:
  YAML::Node get(const std::string& key) {
    used_.insert(key);
    if (!node_ || !node_.IsMap()) {
      return YAML::Node(YAML::NodeType::Undefined);
    }
    YAML::Node n = node_[key];
    if (n && n.IsNull()) {
      fail(field(key), "null", "must have a value");
    }
    return n;
  }

  static std::string bound_text(double lo, double hi, bool lo_open, bool hi_open) {
    if (hi == kInf) {
      return std::string("must be ") + (lo_open ? "> " : ">= ") + fmt_number(lo);
    }
    return std::string("must be in ") + (lo_open ? "(" : "[") + fmt_number(lo) + ", " + fmt_number(hi) +
           (hi_open ? ")" : "]");
  }

  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::set<std::string> used_;
};

void check_multiple(const Section& s, const std::string& field, std::int64_t period_ns, std::int64_t base_ns,
                    const std::string& base_name) {
  if (period_ns % base_ns != 0) {
    s.fail(field, std::to_string(1e9 / static_cast<double>(period_ns)) + " Hz",
           "period must be a whole multiple of the " + base_name + " (" + std::to_string(base_ns) + " ns)");
  }
}

}  // namespace

Scenario parse_scenario(const std::string& yaml_text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file + ": line " + std::to_string(e.mark.line + 1) + ": invalid YAML: " + e.msg);
  }
  if (!root || root.IsNull()) {
    throw ConfigError(file + ": (top level) = <empty>: must be a mapping of fields");
  }
  Scenario sc;
  sc.file = file;
  Section top(root, file, "");
  sc.name = top.text("name", "unnamed");
  sc.seed = top.uinteger("seed", 1);
  sc.duration_ns = std::llround(top.number("duration_s", 1200.0, 0.0, 86400.0, true) * 1e9);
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
                      {"engine_out", "thrust_loss", "imu_dropout", "imu_stuck", "imu_bias_jump", "altimeter_invalid"});
      if (f.type.empty()) {
        s.fail(s.field("type"), "<missing>", "must be given");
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
    Section s = top.sub("guidance");
    GuidanceConfig& g = sc.guidance;
    g.mode = s.text("mode", g.mode, {"closed_loop", "open_loop"});
    g.ignition_time_s = s.number("ignition_time_s", g.ignition_time_s, 0.0, kInf);
    g.braking_thrust_to_mass_mps2 =
        s.number("braking_thrust_to_mass_mps2", g.braking_thrust_to_mass_mps2, 0.0, 100.0, true);
    g.open_loop_stop_speed_mps = s.number("open_loop_stop_speed_mps", g.open_loop_stop_speed_mps, 0.0, 100.0, true);
    g.terminal_speed_mps = s.number("terminal_speed_mps", g.terminal_speed_mps, 0.0, 2000.0);
    g.predictor = s.text("predictor", g.predictor, {"analytical", "numerical"});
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
    g.nav_gyro_sigma_dpsh = s.number("nav_gyro_sigma_dpsh", g.nav_gyro_sigma_dpsh, 0.0, 100.0, true);
    g.nav_gyro_bias_sigma_dph = s.number("nav_gyro_bias_sigma_dph", g.nav_gyro_bias_sigma_dph, 0.0, 3600.0);
    g.nav_gyro_bias_walk = s.number("nav_gyro_bias_walk", g.nav_gyro_bias_walk, 0.0, 100.0);
    g.nav_zero_g_calibration = s.boolean("nav_zero_g_calibration", g.nav_zero_g_calibration);
    g.nav_accel_bias_walk = s.number("nav_accel_bias_walk", g.nav_accel_bias_walk, 0.0, 1.0);
    g.nav_accel_bias_sigma_mps2 = s.number("nav_accel_bias_sigma_mps2", g.nav_accel_bias_sigma_mps2, 0.0, 10.0);
    g.nav_accel_sigma_mps2 = s.number("nav_accel_sigma_mps2", g.nav_accel_sigma_mps2, 0.0, 10.0, true);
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
      c.command = s.text("command", "", {"arm", "descend", "abort", "retarget"});
      if (c.command.empty()) {
        s.fail(s.field("command"), "<missing>", "must be given");
      }
      c.t_s = s.number("t_s", 0.0, prev_t, 86400.0);
      prev_t = c.t_s;
      if (c.command == "retarget") {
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

SiteConfig site_at(const Scenario& sc, std::int64_t t_ns) {
  SiteConfig site = sc.site;
  for (const CommandConfig& c : sc.commands) {
    if (c.command == "retarget" && std::llround(c.t_s * 1e9) <= t_ns) {
      site.lat_deg = c.lat_deg;
      site.lon_deg = c.lon_deg;
    }
  }
  return site;
}

Scenario load_scenario(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw ConfigError(path + ": cannot open the scenario file");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scenario(ss.str(), path);
}

}  // namespace lunar

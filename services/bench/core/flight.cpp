#include "lunar/bench/flight.hpp"

#include <cmath>
#include <random>
#include <sstream>

#include "lunar/common/constants.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/common/scenario_state.hpp"
#include "lunar/common/time.hpp"
#include "lunar/guidance/flight_config.hpp"

namespace lunar::bench {
namespace {

std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

[[noreturn]] void disagree(const Scenario& sc, const std::string& flight_file, const std::string& field,
                           const std::string& scenario_value, const std::string& flight_value, const std::string& why) {
  throw ConfigError(sc.file + ": " + field + " = " + scenario_value + " but " + flight_file + ": " + field + " = " +
                    flight_value + ": " + why);
}

}  // namespace

guidance::Handover make_handover(const Scenario& sc) {
  const VehicleState s0 = initial_state(sc);
  // Ground tracking's error: the scenario's state with a seeded dispersion.
  std::mt19937_64 rng(sc.seed ^ 0x68616e646f766572ULL);  // "handover"
  std::normal_distribution<double> normal(0.0, 1.0);
  const Vec3 dr(normal(rng), normal(rng), normal(rng));
  const Vec3 dv(normal(rng), normal(rng), normal(rng));
  const Vec3 dq(normal(rng), normal(rng), normal(rng));
  const HandoverConfig& h = sc.handover;
  guidance::Handover out;
  out.t_ns = 0;
  out.r_I_m = s0.r_I_m + h.position_sigma_m * dr;
  out.v_I_mps = s0.v_I_mps + h.velocity_sigma_mps * dv;
  out.q_IB = (s0.q_IB * quat_from_rotvec(h.attitude_sigma_deg * kDegToRad * dq)).normalized();
  out.cov_rv.fill(0.0);
  for (std::size_t i = 0; i < 3; ++i) {
    out.cov_rv[7 * i] = h.position_sigma_m * h.position_sigma_m;
    out.cov_rv[7 * (i + 3)] = h.velocity_sigma_mps * h.velocity_sigma_mps;
  }
  out.attitude_sigma_rad = Vec3::Constant(h.attitude_sigma_deg * kDegToRad);
  return out;
}

std::vector<guidance::OperatorCommand> timeline_commands(const Scenario& sc) {
  std::vector<guidance::OperatorCommand> out;
  for (const CommandConfig& c : sc.commands) {
    guidance::OperatorCommand o;
    o.t_ns = s_to_ns(c.t_s);
    o.type = c.command;
    o.lat_deg = c.lat_deg;
    o.lon_deg = c.lon_deg;
    out.push_back(o);
  }
  return out;
}

void check_flight_agrees(const Scenario& sc, const guidance::Config& flight, const std::string& flight_file) {
  if (flight.site.lat_deg != sc.site.lat_deg) {
    disagree(sc, flight_file, "site.lat_deg", num(sc.site.lat_deg), num(flight.site.lat_deg),
             "the flight computer must be loaded with the scenario's landing site");
  }
  if (flight.site.lon_deg != sc.site.lon_deg) {
    disagree(sc, flight_file, "site.lon_deg", num(sc.site.lon_deg), num(flight.site.lon_deg),
             "the flight computer must be loaded with the scenario's landing site");
  }
  const auto hz = [](std::int64_t period_ns) { return num(1e9 / static_cast<double>(period_ns)); };
  const struct {
    const char* field;
    std::int64_t bus_ns;
    std::int64_t flight_ns;
  } rates[] = {
      {"rates.imu_hz", sc.rates.imu_period_ns, flight.rates.imu_period_ns},
      {"rates.altimeter_hz", sc.rates.altimeter_period_ns, flight.rates.altimeter_period_ns},
      {"rates.velocimeter_hz", sc.rates.velocimeter_period_ns, flight.rates.velocimeter_period_ns},
      {"rates.guidance_hz", sc.rates.guidance_period_ns, flight.rates.guidance_period_ns},
  };
  for (const auto& r : rates) {
    if (r.bus_ns != r.flight_ns) {
      disagree(sc, flight_file, r.field, hz(r.bus_ns), hz(r.flight_ns),
               "the bench delivers the scenario's rate, the flight software expects its own: they must be equal");
    }
  }
}

guidance::Config load_flight_for(const Scenario& sc) {
  const guidance::Config flight = guidance::load_flight_config(sc.flight_file);
  check_flight_agrees(sc, flight, sc.flight_file);
  return flight;
}

}  // namespace lunar::bench

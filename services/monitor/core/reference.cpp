#include "lunar/monitor/reference.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>

#include "lunar/descent/descent.hpp"

namespace lunar::monitor {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// Below this horizontal speed there is no turn to plan: the descent is vertical [m/s].
constexpr double kMinHorizontalSpeed_mps = 1e-3;

}  // namespace

const char* const kReferenceSchema = R"({
  "title": "lunar.monitor.ReferenceTrajectory",
  "description": "The gravity turn planned at the entry into BRAKING (the seed paper's numerical solution), MCI",
  "type": "object",
  "properties": {
    "reason": {"type": "string"},
    "ok": {"type": "boolean"},
    "error": {"type": "string"},
    "t0_ns": {"type": "integer"},
    "N_mps2": {"type": "number"},
    "g_mps2": {"type": "number"},
    "alpha0_deg": {"type": "number"},
    "u0_mps": {"type": "number"},
    "y0_m": {"type": "number"},
    "t_s": {"type": "array", "items": {"type": "number"}},
    "downrange_m": {"type": "array", "items": {"type": "number"}},
    "altitude_m": {"type": "array", "items": {"type": "number"}},
    "speed_mps": {"type": "array", "items": {"type": "number"}},
    "alpha_deg": {"type": "array", "items": {"type": "number"}},
    "r_I_m": {"type": "array", "items": {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3}}
  },
  "required": ["reason", "ok", "t0_ns"]
})";

ReferenceTrajectory solve_reference(const MoonModel& moon, const ReferenceStart& start, double alpha_step_deg) {
  ReferenceTrajectory ref;
  ref.start = start;
  const auto fail = [&ref](std::string why) {
    ref.error = std::move(why);
    return ref;
  };
  if (!(alpha_step_deg > 0.0 && alpha_step_deg <= 10.0)) {
    return fail("alpha_step_deg = " + std::to_string(alpha_step_deg) + ": must be in (0, 10]");
  }
  if (!start.r_I_m.allFinite() || !start.v_I_mps.allFinite() || !std::isfinite(start.N_mps2)) {
    return fail("the start state or N_mps2 is not finite");
  }
  const double r = start.r_I_m.norm();
  const double R = moon.radius_m();
  if (!(r > 0.0)) {
    return fail("r_I_m is the centre of the Moon");
  }
  const Vec3 up = start.r_I_m / r;
  const Vec3 v_rel = moon.v_rel_I(start.r_I_m, start.v_I_mps);
  const double v_up = v_rel.dot(up);
  const Vec3 h = v_rel - v_up * up;
  const double speed_h = h.norm();
  if (speed_h < kMinHorizontalSpeed_mps) {
    return fail("horizontal speed " + std::to_string(speed_h) + " m/s: below " +
                std::to_string(kMinHorizontalSpeed_mps) + " m/s, the descent is vertical (no turn to plan)");
  }
  const Vec3 east = h / speed_h;  // the direction of the turn along the surface
  const MoonConfig& mc = moon.config();

  descent::Params p;
  p.radius_m = R;
  p.g_mps2 = surface_gravity_mps2(mc);
  p.gravity = mc.paper_mode ? descent::Gravity::kConstant : descent::Gravity::kCentral;
  p.mu_m3ps2 = mc.paper_mode ? 0.0 : mc.mu_m3ps2;
  p.N_mps2 = start.N_mps2;
  p.u0_mps = v_rel.norm();
  p.alpha0_rad = std::atan2(speed_h, -v_up);
  p.y0_m = r - R;
  p.psi_rad = 0.0;  // the turn's plane is the velocity's: the crossing angle only splits x and c
  try {
    descent::validate(p);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  ref.alpha0_deg = p.alpha0_rad / kDeg;
  ref.u0_mps = p.u0_mps;
  ref.y0_m = p.y0_m;
  ref.g_mps2 = p.g_mps2;

  std::vector<double> alphas;
  for (double a = std::floor(ref.alpha0_deg / alpha_step_deg) * alpha_step_deg; a > 0.5 * alpha_step_deg;
       a -= alpha_step_deg) {
    if (a < ref.alpha0_deg) {
      alphas.push_back(a * kDeg);
    }
  }
  std::vector<descent::Point> sampled(alphas.size());
  descent::Point end;
  // Until the speed is gone or the surface is reached, whichever comes first.
  const std::size_t n = descent::numerical(p, alphas, sampled, &end, 1e-10, 1e-3, 0.0);
  std::vector<descent::Point> pts;
  pts.reserve(n + 2);
  pts.push_back(descent::Point{p.alpha0_rad, 0.0, p.u0_mps, p.y0_m, 0.0, 0.0});
  pts.insert(pts.end(), sampled.begin(), sampled.begin() + static_cast<std::ptrdiff_t>(n));
  if (std::isfinite(end.t_s) && end.t_s > pts.back().t_s) {
    pts.push_back(end);
  }
  const double omega = moon.omega_I().z();
  for (const descent::Point& q : pts) {
    if (!std::isfinite(q.t_s) || !std::isfinite(q.x_m) || !std::isfinite(q.y_m)) {
      break;  // a turn that could not be followed further (the solver's collapse): what came before
    }
    const double th = q.x_m / R;
    const Vec3 fixed = (R + q.y_m) * (std::cos(th) * up + std::sin(th) * east);  // at the start
    const double spin = omega * q.t_s;                                           // the Moon turned since
    const Vec3 r_I(std::cos(spin) * fixed.x() - std::sin(spin) * fixed.y(),
                   std::sin(spin) * fixed.x() + std::cos(spin) * fixed.y(), fixed.z());
    ref.points.push_back({q.t_s, q.x_m, q.y_m, q.u_mps, q.alpha_rad / kDeg, r_I});
  }
  ref.ok = ref.points.size() >= 2;
  if (!ref.ok) {
    ref.error = "the turn could not be followed from its start";
  }
  return ref;
}

std::string reference_json(const ReferenceTrajectory& ref, const std::string& reason) {
  nlohmann::json j;
  j["reason"] = reason;
  j["ok"] = ref.ok;
  j["t0_ns"] = ref.start.t_ns;
  j["N_mps2"] = ref.start.N_mps2;
  if (!ref.ok) {
    j["error"] = ref.error;
    return j.dump();
  }
  j["g_mps2"] = ref.g_mps2;
  j["alpha0_deg"] = ref.alpha0_deg;
  j["u0_mps"] = ref.u0_mps;
  j["y0_m"] = ref.y0_m;
  auto& t = j["t_s"] = nlohmann::json::array();
  auto& x = j["downrange_m"] = nlohmann::json::array();
  auto& y = j["altitude_m"] = nlohmann::json::array();
  auto& u = j["speed_mps"] = nlohmann::json::array();
  auto& a = j["alpha_deg"] = nlohmann::json::array();
  auto& rr = j["r_I_m"] = nlohmann::json::array();
  // Millimetres and microseconds are more than the console can show: 0.001 keeps the text short.
  const auto q = [](double v) { return std::round(v * 1000.0) / 1000.0; };
  for (const ReferencePoint& p : ref.points) {
    t.push_back(q(p.t_s));
    x.push_back(q(p.downrange_m));
    y.push_back(q(p.altitude_m));
    u.push_back(q(p.speed_mps));
    a.push_back(q(p.alpha_deg));
    rr.push_back({q(p.r_I_m.x()), q(p.r_I_m.y()), q(p.r_I_m.z())});
  }
  return j.dump();
}

}  // namespace lunar::monitor

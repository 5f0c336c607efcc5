#include "lunar/bench/trajectory_check.hpp"

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "lunar/bench/flight.hpp"
#include "lunar/common/constants.hpp"
#include "lunar/descent/descent.hpp"

namespace lunar::bench {

TrajectoryComparison compare_trajectory(const Scenario& sc, const std::string& csv_file) {
  TrajectoryComparison r;
  if (!sc.start.given) {
    r.message = "no start: state in the scenario to compare the trajectory with";
    return r;
  }
  std::ifstream in(csv_file);
  if (!in) {
    r.message = csv_file + ": no trajectory written";
    return r;
  }
  std::string line;
  std::getline(in, line);
  if (line != "alpha_deg,t_s,u_mps,y_m,x_m,c_m") {
    r.message = csv_file + ": unexpected header '" + line + "'";
    return r;
  }
  std::vector<std::array<double, 6>> flown;
  while (std::getline(in, line)) {
    std::array<double, 6> row{};
    std::istringstream ls(line);
    char comma = 0;
    ls >> row[0];
    for (int i = 1; i < 6; ++i) {
      ls >> comma >> row[static_cast<std::size_t>(i)];
    }
    if (!ls) {
      r.message = csv_file;
      r.message += ": unreadable row '" + line + "'";
      return r;
    }
    flown.push_back(row);
  }
  // The reference: the paper's equations from the start state, sampled at the same alphas.
  descent::Params p;
  // The reference is the open-loop burn the flight computer was configured to fly (its thrust/mass
  // and stop speed) in the scenario's world.
  const guidance::Config flight = load_flight_for(sc);
  p.g_mps2 = surface_gravity_mps2(sc.moon);
  p.gravity = sc.moon.paper_mode ? descent::Gravity::kConstant : descent::Gravity::kCentral;
  p.mu_m3ps2 = sc.moon.paper_mode ? 0.0 : sc.moon.mu_m3ps2;
  p.N_mps2 = flight.guidance.braking_thrust_to_mass_mps2;
  p.u0_mps = sc.start.speed_mps;
  p.alpha0_rad = sc.start.alpha_deg * kDegToRad;
  p.y0_m = sc.start.altitude_m;
  p.radius_m = sc.moon.radius_m;
  std::vector<double> alphas;
  for (const auto& row : flown) {
    if (row[0] < sc.start.alpha_deg - 1e-9) {
      alphas.push_back(row[0] * kDegToRad);  // the start row is the initial state itself
    }
  }
  std::vector<descent::Point> ref(alphas.size());
  descent::Point end;
  const std::size_t n = descent::numerical(p, alphas, ref, &end, 1e-10, flight.guidance.open_loop_stop_speed_mps);
  std::array<double, 5> lo{1e300, 1e300, 1e300, 1e300, 1e300};
  std::array<double, 5> hi{-1e300, -1e300, -1e300, -1e300, -1e300};
  std::array<double, 5> err{};
  std::array<double, 5> err_alpha{};
  const auto cols = [](const descent::Point& q) { return std::array<double, 5>{q.t_s, q.u_mps, q.y_m, q.x_m, q.c_m}; };
  const std::array<double, 5> start{0.0, p.u0_mps, p.y0_m, 0.0, 0.0};
  for (std::size_t c = 0; c < 5; ++c) {
    lo[c] = hi[c] = start[c];
  }
  std::size_t k = 0;
  for (const auto& row : flown) {
    if (row[0] >= sc.start.alpha_deg - 1e-9) {
      continue;
    }
    if (k >= n) {
      break;  // the reference stopped (speed) before this alpha
    }
    const std::array<double, 5> v = cols(ref[k]);
    for (std::size_t c = 0; c < 5; ++c) {
      lo[c] = std::min(lo[c], v[c]);
      hi[c] = std::max(hi[c], v[c]);
      const double e = std::fabs(row[c + 1] - v[c]);
      if (e > err[c]) {
        err[c] = e;
        err_alpha[c] = row[0];
      }
    }
    ++k;
  }
  r.rows = static_cast<int>(k);
  if (k == 0) {
    r.message = csv_file + ": no row below the start pitch to compare";
    return r;
  }
  static constexpr std::array<const char*, 5> kNames{"t_s", "u_mps", "y_m", "x_m", "c_m"};
  for (std::size_t c = 0; c < 5; ++c) {
    const double range = hi[c] - lo[c] > 1e-9 ? hi[c] - lo[c] : 1000.0;
    const double pct = 100.0 * err[c] / range;
    if (pct >= r.error_pct) {
      r.error_pct = pct;
      r.worst_column = kNames[c];
      r.worst_alpha_deg = err_alpha[c];
    }
  }
  r.ok = true;
  std::ostringstream m;
  m << r.rows << " rows against the numerical solution: worst " << r.worst_column << " at alpha " << r.worst_alpha_deg
    << " deg, " << r.error_pct << " % of its range";
  r.message = m.str();
  return r;
}

void judge_trajectory(RunSummary& s, const Scenario& sc) {
  if (!sc.limits.trajectory_error_pct) {
    return;
  }
  TrajectoryComparison c;
  if (s.segments.size() > 1) {
    // each segment's monitor saw only its part of the flight
    c.message =
        "the monitor was restarted mid-run: no whole trajectory (trajectory-N.csv hold what followed each "
        "restart)";
  } else {
    c = compare_trajectory(sc, (std::filesystem::path(s.out_dir) / "trajectory.csv").string());
  }
  LimitResult l;
  l.name = "trajectory_error_pct";
  l.limit = *sc.limits.trajectory_error_pct;
  l.value = c.ok ? c.error_pct : std::nan("");
  l.pass = c.ok && c.error_pct <= l.limit;
  s.limits.push_back(l);
  if (!c.ok || !l.pass) {
    s.message += (s.message.empty() ? "" : "; ") + std::string("trajectory: ") + c.message;
  }
}

}  // namespace lunar::bench

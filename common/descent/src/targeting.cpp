#include "lunar/descent/targeting.hpp"

#include <algorithm>
#include <array>
#include <boost/math/tools/roots.hpp>
#include <cmath>

#include "lunar/descent/descent.hpp"

namespace lunar::descent {
namespace {

/// Descent parameters from the current state, for thrust/mass N and crossing angle psi.
Params params_from(const TargetingInput& in, double N, double psi) noexcept {
  Params p;
  p.g_mps2 = in.g_mps2;
  p.N_mps2 = N;
  p.u0_mps = in.speed_mps;
  p.alpha0_rad = in.alpha_rad;
  p.y0_m = in.altitude_m;
  p.psi_rad = psi;
  p.radius_m = in.radius_m;
  return p;
}

/// Numerical prediction from the state to the gate speed, central gravity.
struct Prediction {
  bool ok = false;
  Point gate;
};

Prediction predict(const TargetingInput& in, double N, double psi, double u_gate, double rtol) noexcept {
  Params p = params_from(in, N, psi);
  p.gravity = Gravity::kCentral;
  p.mu_m3ps2 = in.mu_m3ps2;
  Prediction r;
  r.gate.u_mps = -1.0;
  numerical(p, {}, {}, &r.gate, rtol, u_gate);
  r.ok = std::fabs(r.gate.u_mps - u_gate) < 1e-6 * std::max(1.0, u_gate);
  return r;
}

/// The advanced closed form (integer tau) from the current state.
TauSolution closed_form(const TargetingInput& in, double N, double tau, double psi) noexcept {
  return TauSolution(params_from(in, N, psi), tau);
}

/// Gate altitude on one matrix row: the cells run over final pitch angles (descending); the gate
/// lies where the speed falls through u_gate, interpolated linearly between two cells.
bool row_gate_altitude(const Point* cells, int n, double u_gate, double& y) noexcept {
  for (int k = 0; k + 1 < n; ++k) {
    if (cells[k].u_mps >= u_gate && cells[k + 1].u_mps <= u_gate) {
      const double f = (cells[k].u_mps - u_gate) / (cells[k].u_mps - cells[k + 1].u_mps);
      y = cells[k].y_m + f * (cells[k + 1].y_m - cells[k].y_m);
      return true;
    }
  }
  return false;
}

}  // namespace

const char* verdict_name(TargetingVerdict v) {
  switch (v) {
    case TargetingVerdict::kIgnite:
      return "ignite";
    case TargetingVerdict::kWait:
      return "too far: wait";
    case TargetingVerdict::kNextOrbit:
      return "too close: next orbit";
    case TargetingVerdict::kUnreachable:
      return "unreachable";
  }
  return "?";
}

TargetingResult target(const TargetingInput& in, const TargetingConfig& cfg) noexcept {
  TargetingResult res;
  res.psi_rad = std::atan2(in.crossrange_m, in.range_m);
  const double n_lo = std::max(in.N_min_mps2, in.g_mps2 * (1.0 + 1e-6));  // the turn must end: N > g
  const double n_hi = in.N_max_mps2;
  const double u_gate = cfg.gate_speed_mps;
  const bool sane = in.alpha_rad > 0.0 && in.alpha_rad < 3.14159 && in.g_mps2 > 0.0 && in.radius_m > 0.0 &&
                    in.mu_m3ps2 > 0.0 && std::isfinite(in.range_m) && std::isfinite(in.crossrange_m) && u_gate > 0.0;
  if (!sane) {
    res.reason = "invalid input";
    return res;
  }
  if (!(n_hi > n_lo) || !(in.speed_mps > u_gate) || !(in.altitude_m > cfg.gate_altitude_m)) {
    res.reason = "no thrust/mass above g in the engine's range, or already below the gate";
    return res;
  }
  const auto f = [&](double N) {
    ++res.numerical_evaluations;
    const Prediction pr = predict(in, N, res.psi_rad, u_gate, cfg.rtol);
    return pr.ok ? pr.gate.y_m - cfg.gate_altitude_m : -in.altitude_m;
  };

  // 1. Calibrate the closed form: the integer tau whose gate altitude best matches one numerical
  //    prediction at mid-range N (the real Gamma falls from ~0.95 to 0: no tau is exact).
  constexpr int kMaxN = 64;
  constexpr int kMaxPitch = 32;
  const int nn = std::clamp(cfg.n_thrust, 2, kMaxN);
  const int np = std::clamp(cfg.n_pitch, 2, kMaxPitch);
  const double n_mid = 0.5 * (n_lo + n_hi);
  const double y_mid = f(n_mid) + cfg.gate_altitude_m;
  std::array<Point, kMaxPitch> cells{};
  const auto fill_row = [&](double N, double tau) {
    const TauSolution sol = closed_form(in, N, tau, res.psi_rad);
    for (int k = 0; k < np; ++k) {  // final pitch from the start down to alpha -> 0
      cells[k] = sol.at(in.alpha_rad * (1.0 - static_cast<double>(k) / (np - 1)));
    }
  };
  double best_err = 1e300;
  double y_cal = 0.0;
  for (int tau = static_cast<int>(cfg.tau_min); tau <= static_cast<int>(cfg.tau_max); ++tau) {
    fill_row(n_mid, tau);
    double y = 0.0;
    if (row_gate_altitude(cells.data(), np, u_gate, y) && std::fabs(y - y_mid) < best_err) {
      best_err = std::fabs(y - y_mid);
      res.tau_effective = tau;
      y_cal = y;
    }
  }
  // 2. The trajectory space: N x final-pitch matrix of the calibrated closed form; its gate
  //    altitude (shifted by the calibration offset) brackets N.
  const double offset = y_mid - y_cal;
  double a = n_lo;
  double b = n_hi;
  double prev_y = 0.0;
  bool prev_ok = false;
  for (int i = 0; i < nn && res.tau_effective > 0.0; ++i) {
    const double N = n_lo + (n_hi - n_lo) * i / (nn - 1);
    fill_row(N, res.tau_effective);
    double y = 0.0;
    const bool ok = row_gate_altitude(cells.data(), np, u_gate, y);
    y += offset - cfg.gate_altitude_m;
    if (ok && prev_ok && prev_y <= 0.0 && y >= 0.0) {
      a = n_lo + (n_hi - n_lo) * std::max(0, i - 2) / (nn - 1);
      b = n_lo + (n_hi - n_lo) * std::min(nn - 1, i + 1) / (nn - 1);
      break;
    }
    prev_y = y;
    prev_ok = ok;
  }
  double fa = f(a);
  double fb = f(b);
  if (fa > 0.0 || fb < 0.0) {  // the guess missed: the whole engine range
    a = n_lo;
    b = n_hi;
    fa = f(a);
    fb = f(b);
  }
  if (fa > 0.0) {
    res.reason = "even the lowest thrust/mass stops above the gate";
    return res;
  }
  if (fb < 0.0) {
    res.reason = "even the highest thrust/mass loses too much altitude";
    return res;
  }
  // 4. Close the bracket on the numerical solution.
  const double ytol = 0.25 * cfg.altitude_tolerance * cfg.gate_altitude_m;
  std::uintmax_t iters = 40;
  const auto tol = [&](double l, double r) { return std::fabs(r - l) < 1e-9 * r; };
  double N = 0.0;
  if (std::fabs(fa) <= ytol) {
    N = a;
  } else if (std::fabs(fb) <= ytol) {
    N = b;
  } else {
    using NoThrow =
        boost::math::policies::policy<boost::math::policies::evaluation_error<boost::math::policies::ignore_error>>;
    const auto fy = [&](double n) {
      const double v = f(n);
      return std::fabs(v) <= ytol ? 0.0 : v;  // within tolerance counts as the root
    };
    const auto r = boost::math::tools::toms748_solve(fy, a, b, fa, fb, tol, iters, NoThrow());
    N = 0.5 * (r.first + r.second);
  }
  const Prediction pr = predict(in, N, res.psi_rad, u_gate, cfg.rtol);
  ++res.numerical_evaluations;
  res.N_mps2 = N;
  res.gate_altitude_m = pr.gate.y_m;
  res.gate_alpha_rad = pr.gate.alpha_rad;
  res.time_to_gate_s = pr.gate.t_s;
  res.burn_range_m = pr.gate.x_m;
  if (!pr.ok || std::fabs(pr.gate.y_m - cfg.gate_altitude_m) > cfg.altitude_tolerance * cfg.gate_altitude_m) {
    res.verdict = TargetingVerdict::kUnreachable;
    res.reason = "the gate altitude could not be met within tolerance";
    return res;
  }
  // 5. The ignition point: the burn covers burn_range_m; the site is range_m away.
  const double miss = in.range_m - res.burn_range_m;
  if (std::fabs(miss) <= cfg.range_tolerance * in.range_m) {
    res.verdict = TargetingVerdict::kIgnite;
    res.reason = "ignite now";
  } else if (miss > 0.0) {
    res.verdict = TargetingVerdict::kWait;
    res.wait_range_m = miss;
    res.reason = "too far: coast, then ignite";
  } else {
    res.verdict = TargetingVerdict::kNextOrbit;
    res.reason = "too close: the burn would overshoot the site";
  }
  return res;
}

}  // namespace lunar::descent

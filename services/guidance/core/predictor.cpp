#include "lunar/guidance/predictor.hpp"

#include <algorithm>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <limits>
#include <numbers>

namespace lunar::guidance {

Predictor::Predictor(PredictorKind kind, double g_mps2, double radius_m, double mu_m3ps2, bool constant_gravity,
                     double gate_speed_mps) noexcept
    : kind_(kind),
      g_(g_mps2),
      radius_(radius_m),
      mu_(mu_m3ps2),
      constant_gravity_(constant_gravity),
      u_gate_(gate_speed_mps) {}

descent::Params Predictor::params(const PredictorState& s, double N) const noexcept {
  descent::Params p;
  p.g_mps2 = g_;
  p.N_mps2 = N;
  p.u0_mps = s.speed_mps;
  p.alpha0_rad = std::clamp(s.alpha_rad, 1e-6, 3.14159);
  p.y0_m = std::max(s.altitude_m, 0.0);
  p.psi_rad = 0.0;  // the path is split into x and c here: psi may be any angle
  p.radius_m = radius_;
  p.gravity = constant_gravity_ ? descent::Gravity::kConstant : descent::Gravity::kCentral;
  p.mu_m3ps2 = constant_gravity_ ? 0.0 : mu_;
  return p;
}

bool Predictor::valid(const PredictorState& s, double N) const noexcept {
  return std::isfinite(N) && N > g_ && std::isfinite(s.speed_mps) && s.speed_mps > u_gate_ &&
         std::isfinite(s.altitude_m) && s.altitude_m > 0.0 && std::isfinite(s.alpha_rad) && std::isfinite(s.psi_rad) &&
         N < 1e3;
}

Prediction Predictor::analytical(const PredictorState& s, double N) const noexcept {
  Prediction r;
  if (!valid(s, N)) {
    return r;
  }
  const descent::Params p = params(s, N);
  const double tau = tau_;
  const double rho = N / g_;
  // ln u(alpha) - ln u0 = tau ln(sin a0 / sin a) + tau rho ln(tan(a/2) / tan(a0/2)): increasing in
  // alpha (rho > 1), so the gate pitch is bracketed by (0, alpha0).
  const double a0 = p.alpha0_rad;
  const double target = std::log(u_gate_ / s.speed_mps);
  const auto lnu = [&](double a) {
    return tau * std::log(std::sin(a0) / std::sin(a)) + tau * rho * std::log(std::tan(0.5 * a) / std::tan(0.5 * a0));
  };
  double lo = 0.0;
  double hi = a0;
  for (int i = 0; i < 60 && hi - lo > 1e-13; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= 0.0 || lnu(mid) < target) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  const double a_gate = 0.5 * (lo + hi);
  const descent::TauSolution sol(p, tau);
  const descent::Point pt = sol.at(a_gate);
  const double path = pt.x_m;
  r.ok = std::isfinite(pt.t_s) && std::isfinite(pt.y_m) && std::isfinite(path);
  r.t_go_s = k_t_ * pt.t_s;
  r.altitude_m = s.altitude_m - k_loss_ * (s.altitude_m - pt.y_m);
  r.path_m = k_path_ * path;
  r.x_m = r.path_m * std::cos(s.psi_rad);
  r.c_m = r.path_m * std::sin(s.psi_rad);
  r.alpha_rad = a_gate;
  return r;
}

Prediction Predictor::numerical(const PredictorState& s, double N) const noexcept {
  Prediction r;
  if (!valid(s, N)) {
    return r;
  }
  descent::Point end;
  end.u_mps = -1.0;
  // A turn that would end 20 km under the ground is stopped there: not ok, and cheap.
  descent::numerical(params(s, N), {}, {}, &end, 1e-8, u_gate_, -20e3);
  r.ok = std::fabs(end.u_mps - u_gate_) < 1e-6 * std::max(1.0, u_gate_);
  r.t_go_s = end.t_s;
  r.altitude_m = end.y_m;
  r.path_m = end.x_m;
  r.x_m = end.x_m * std::cos(s.psi_rad);
  r.c_m = end.x_m * std::sin(s.psi_rad);
  r.alpha_rad = end.alpha_rad;
  return r;
}

Prediction Predictor::predict(const PredictorState& s, double N) const noexcept {
  return kind_ == PredictorKind::kAnalytical ? analytical(s, N) : numerical(s, N);
}

void Predictor::calibrate(const PredictorState& s, double N, bool fit_tau) noexcept {
  if (kind_ != PredictorKind::kAnalytical) {
    return;
  }
  const Prediction num = numerical(s, N);
  if (!num.ok) {
    return;
  }
  const double k_t = k_t_;
  const double k_loss = k_loss_;
  const double k_path = k_path_;
  k_t_ = k_loss_ = k_path_ = 1.0;
  if (fit_tau) {
    double best = 1e300;
    int best_tau = 1;
    for (int tau = 1; tau <= 3; ++tau) {
      tau_ = tau;
      const Prediction a = analytical(s, N);
      if (a.ok && std::fabs(a.altitude_m - num.altitude_m) < best) {
        best = std::fabs(a.altitude_m - num.altitude_m);
        best_tau = tau;
      }
    }
    tau_ = best_tau;
  }
  const Prediction a = analytical(s, N);
  if (a.ok && a.t_go_s > 0.0 && a.path_m > 0.0 && s.altitude_m - a.altitude_m > 1.0) {
    k_t_ = num.t_go_s / a.t_go_s;
    k_path_ = num.path_m / a.path_m;
    k_loss_ = (s.altitude_m - num.altitude_m) / (s.altitude_m - a.altitude_m);
  } else {
    k_t_ = k_t;  // keep the last calibration
    k_loss_ = k_loss;
    k_path_ = k_path;
  }
}

template <typename F>
RangeSolution Predictor::solve(F&& f, double N_lo, double N_hi, double tol, const PredictorState& s) const noexcept {
  // f(prediction) grows with N. An invalid prediction (N <= g: the turn never ends, so the path
  // is endless and the altitude loss too) counts as very negative.
  RangeSolution res;
  const auto g = [&](double N) {
    ++res.evaluations;
    const Prediction p = predict(s, N);
    return p.ok ? f(p) : -1e12;
  };
  const double glo = g(N_lo);
  const double ghi = g(N_hi);
  double N = 0.0;
  if (glo >= 0.0) {
    N = N_lo;  // the root lies below the range
    res.saturated = -1;
  } else if (ghi <= 0.0) {
    N = N_hi;  // above it
    res.saturated = +1;
  } else {
    using NoThrow =
        boost::math::policies::policy<boost::math::policies::evaluation_error<boost::math::policies::ignore_error>>;
    std::uintmax_t iters = 40;
    const auto gt = [&](double n) {
      const double v = g(n);
      return std::fabs(v) <= tol ? 0.0 : v;
    };
    const auto stop = [](double l, double r) { return std::fabs(r - l) < 1e-10 * std::fabs(r); };
    const auto r = boost::math::tools::toms748_solve(gt, N_lo, N_hi, glo, ghi, stop, iters, NoThrow());
    N = 0.5 * (r.first + r.second);
  }
  res.N_mps2 = N;
  res.prediction = predict(s, N);
  ++res.evaluations;
  return res;
}

RangeSolution Predictor::solve_range(const PredictorState& s, double x_target_m, double N_lo,
                                     double N_hi) const noexcept {
  // x falls as N grows: f = x_target - x grows with N.
  return solve([&](const Prediction& p) { return x_target_m - p.x_m; }, N_lo, N_hi, 0.5, s);
}

PitchedLeg Predictor::pitched_leg(double altitude_m, double v0_mps, double v1_mps, double thrust_N, double mass_kg,
                                  double exhaust_mps) const noexcept {
  // With the velocity horizontal at radius r, holding the altitude takes an upward acceleration
  // of g(r) - v^2 / r; what the engine has beyond that brakes: a_b = sqrt(N^2 - (g - v^2/r)^2),
  // N = T / m, the vertical part at most kPitchedMaxUpFraction of it (the braking part then at
  // least 44 %: with less, the speed stalls while the mass burns, and the speed is no longer a
  // usable variable). Integrated in the speed (RK4, falling from v0 to v1): dt/dv = -1 / a_b,
  // ds/dv = -(R / r) v / a_b (the surface path), dm/dv = (T / c) / a_b.
  PitchedLeg leg;
  const double r = radius_ + altitude_m;
  const double g = constant_gravity_ ? g_ : mu_ / (r * r);
  if (!(altitude_m >= 0.0 && v1_mps >= 0.0 && v0_mps >= v1_mps && thrust_N > 0.0 && mass_kg > 0.0 &&
        exhaust_mps > 0.0) ||
      !std::isfinite(v0_mps) || !std::isfinite(altitude_m)) {
    return leg;
  }
  struct Y {
    double t, s, m;
  };
  bool ok = true;
  const auto deriv = [&](double v, const Y& y) {
    const double N = thrust_N / y.m;
    const double a_up = g - v * v / r;
    const double b2 = N * N - a_up * a_up;
    if (!(std::fabs(a_up) <= kPitchedMaxUpFraction * N) || !(y.m > 0.0)) {
      ok = false;
      return Y{0.0, 0.0, 0.0};
    }
    const double b = std::sqrt(b2);
    return Y{-1.0 / b, -(radius_ / r) * v / b, thrust_N / exhaust_mps / b};
  };
  constexpr int kSteps = 24;
  const double h = (v1_mps - v0_mps) / kSteps;
  Y y{0.0, 0.0, mass_kg};
  double v = v0_mps;
  for (int i = 0; i < kSteps && ok; ++i) {
    const Y k1 = deriv(v, y);
    const Y k2 = deriv(v + 0.5 * h, Y{y.t + 0.5 * h * k1.t, y.s + 0.5 * h * k1.s, y.m + 0.5 * h * k1.m});
    const Y k3 = deriv(v + 0.5 * h, Y{y.t + 0.5 * h * k2.t, y.s + 0.5 * h * k2.s, y.m + 0.5 * h * k2.m});
    const Y k4 = deriv(v + h, Y{y.t + h * k3.t, y.s + h * k3.s, y.m + h * k3.m});
    y.t += h / 6.0 * (k1.t + 2.0 * k2.t + 2.0 * k3.t + k4.t);
    y.s += h / 6.0 * (k1.s + 2.0 * k2.s + 2.0 * k3.s + k4.s);
    y.m += h / 6.0 * (k1.m + 2.0 * k2.m + 2.0 * k3.m + k4.m);
    v += h;
  }
  leg.ok = ok && std::isfinite(y.t) && std::isfinite(y.s) && y.m > 0.0;
  leg.t_s = y.t;
  leg.path_m = y.s;
  leg.mass_kg = y.m;
  return leg;
}

double Predictor::handover_speed(double altitude_m, double N_mps2, double gate_altitude_m, double v_max_mps,
                                 double hint_mps) const noexcept {
  // The gate altitude of a gravity turn started horizontal falls as the start speed grows (a
  // longer turn loses more height): TOMS 748 on the speed, to 0.01 m/s, in a bracket of 2 m/s
  // around the hint (the last cycle's answer) when it holds the root.
  const auto margin = [&](double v) {
    PredictorState s;
    s.altitude_m = altitude_m;
    s.speed_mps = v;
    s.alpha_rad = 0.5 * std::numbers::pi;
    const Prediction p = predict(s, N_mps2);
    return p.ok ? p.altitude_m - gate_altitude_m : -1e12;
  };
  const double v_min = 1.05 * u_gate_ + 1.0;
  double lo = v_min;
  double hi = v_max_mps;
  if (!(hi > lo)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  double m_lo = 0.0;
  double m_hi = 0.0;
  bool bracketed = false;
  if (hint_mps - 2.0 > v_min && hint_mps + 2.0 < v_max_mps) {
    lo = hint_mps - 2.0;
    hi = hint_mps + 2.0;
    m_lo = margin(lo);
    m_hi = margin(hi);
    bracketed = m_lo >= 0.0 && m_hi < 0.0;
  }
  if (!bracketed) {
    lo = v_min;
    hi = v_max_mps;
    m_hi = margin(hi);
    if (m_hi >= 0.0) {
      return hi;  // the gravity turn reaches the gate from here
    }
    m_lo = margin(lo);
    if (!(m_lo >= 0.0)) {
      return std::numeric_limits<double>::quiet_NaN();
    }
  }
  using NoThrow =
      boost::math::policies::policy<boost::math::policies::evaluation_error<boost::math::policies::ignore_error>>;
  std::uintmax_t iters = 40;
  const auto stop = [](double l, double r) { return std::fabs(r - l) < 0.01; };
  const auto r = boost::math::tools::toms748_solve(margin, lo, hi, m_lo, m_hi, stop, iters, NoThrow());
  return r.first;  // the side that still reaches the gate
}

RangeSolution Predictor::solve_altitude(const PredictorState& s, double altitude_m, double N_lo,
                                        double N_hi) const noexcept {
  return solve([&](const Prediction& p) { return p.altitude_m - altitude_m; }, N_lo, N_hi, 0.5, s);
}

}  // namespace lunar::guidance

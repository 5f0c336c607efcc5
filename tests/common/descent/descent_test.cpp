#include "lunar/descent/descent.hpp"

#include <gtest/gtest.h>

#include <array>
#include <boost/math/quadrature/tanh_sinh.hpp>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <vector>

#include "lunar/common/errors.hpp"

namespace lunar::descent {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double rel(double a, double b, double scale) {
  return std::fabs(a - b) / std::max(std::fabs(scale), 1e-300);
}

/// The tau-family ODEs integrated directly in alpha (independent of the w substitution).
Point tau_by_alpha_quadrature(const Params& p, double tau, double alpha) {
  boost::math::quadrature::tanh_sinh<double> q;
  const double a0 = p.alpha0_rad;
  if (alpha >= a0) {
    return Point{alpha, 0.0, p.u0_mps, p.y0_m, 0.0, 0.0};
  }
  const auto u = [&](double a) {
    if (a <= 0.0) return 0.0;
    // In logarithms: near alpha = 0 the two powers are inf and 0 apart.
    return p.u0_mps * std::exp(tau * std::log(std::sin(a0) / std::sin(a)) +
                               tau * p.rho() * std::log(std::tan(a / 2) / std::tan(a0 / 2)));
  };
  Point r;
  r.alpha_rad = alpha;
  r.u_mps = alpha > 0 ? u(alpha) : 0.0;
  r.t_s = q.integrate([&](double a) { return a > 0 ? tau * u(a) / (p.g_mps2 * std::sin(a)) : 0.0; }, alpha, a0, 1e-14);
  const double loss = q.integrate([&](double a) { return a > 0 ? tau * u(a) * u(a) / (p.g_mps2 * std::tan(a)) : 0.0; },
                                  alpha, a0, 1e-14);
  const double s = q.integrate([&](double a) { return tau * u(a) * u(a) / p.g_mps2; }, alpha, a0, 1e-14);
  r.y_m = p.y0_m - loss;
  r.x_m = s * std::cos(p.psi_rad);
  r.c_m = s * std::sin(p.psi_rad);
  return r;
}

void expect_close(const Point& a, const Point& b, double tol, const Params& p, const char* what) {
  EXPECT_LT(rel(a.t_s, b.t_s, b.t_s), tol) << what << " t at " << a.alpha_rad / kDeg;
  EXPECT_LT(rel(a.u_mps, b.u_mps, p.u0_mps), tol) << what << " u at " << a.alpha_rad / kDeg;
  EXPECT_LT(rel(a.y_m, b.y_m, p.y0_m - b.y_m), tol) << what << " altitude loss at " << a.alpha_rad / kDeg;
  EXPECT_LT(rel(a.x_m, b.x_m, b.x_m), tol) << what << " x at " << a.alpha_rad / kDeg;
  EXPECT_LT(std::fabs(a.c_m - b.c_m), tol * std::max(1.0, std::fabs(b.x_m))) << what << " c at " << a.alpha_rad / kDeg;
}

TEST(DescentTauTest, ClosedFormsAgreeWithQuadratureOfTheirOwnOdes) {
  for (double alpha0_deg : {90.0, 60.0, 120.0}) {
    for (double psi_deg : {0.0, 5.0}) {
      Params p;
      p.alpha0_rad = alpha0_deg * kDeg;
      p.psi_rad = psi_deg * kDeg;
      for (int tau : {1, 2, 3, 5}) {
        const TauSolution s(p, tau);
        ASSERT_TRUE(s.closed_form());
        for (double a_deg : {alpha0_deg, 0.8 * alpha0_deg, 45.0, 10.0, 1.0, 0.01, 0.0}) {
          if (a_deg > alpha0_deg) continue;
          const Point cf = s.at(a_deg * kDeg);
          expect_close(cf, tau_by_alpha_quadrature(p, tau, a_deg * kDeg), 1e-10, p, "alpha quadrature");
          expect_close(cf, s.at_by_quadrature(a_deg * kDeg), 1e-10, p, "r quadrature");
        }
      }
    }
  }
}

TEST(DescentTauTest, NonIntegerTauUsesQuadratureAndMatchesTheOde) {
  Params p;
  const TauSolution s(p, 2.5);
  EXPECT_FALSE(s.closed_form());
  for (double a_deg : {60.0, 20.0, 0.0}) {
    expect_close(s.at(a_deg * kDeg), tau_by_alpha_quadrature(p, 2.5, a_deg * kDeg), 1e-10, p, "tau 2.5");
  }
}

TEST(DescentTauTest, LimitsAndSymmetries) {
  Params p;  // alpha0 = 90 deg, psi = 0
  const TauSolution conv(p, 1.0);
  const Point start = conv.at(p.alpha0_rad);
  EXPECT_DOUBLE_EQ(start.u_mps, p.u0_mps);
  EXPECT_EQ(start.t_s, 0.0);
  EXPECT_EQ(start.y_m, p.y0_m);
  const Point end = conv.at(0.0);
  EXPECT_EQ(end.u_mps, 0.0);
  EXPECT_TRUE(std::isfinite(end.t_s) && end.t_s > 0);
  EXPECT_EQ(end.c_m, 0.0);  // psi = 0: no cross range
  // Approaching alpha -> 0 continuously.
  EXPECT_LT(rel(conv.at(1e-6).t_s, end.t_s, end.t_s), 1e-6);
  // psi only splits the path: c / x = tan psi.
  p.psi_rad = 10 * kDeg;
  const Point e10 = TauSolution(p, 2.0).at(0.0);
  EXPECT_NEAR(e10.c_m / e10.x_m, std::tan(p.psi_rad), 1e-12);
  // Flat-Moon conventional solution: t_end = u0/(g) * ... check against the known u0/(N - g)-like bound:
  // along the whole turn dt/dalpha = u/(g sin a) > 0, and t grows monotonically as alpha falls.
  double prev = -1.0;
  for (double a = 90.0; a >= 0.0; a -= 5.0) {
    const double t = conv.at(a * kDeg).t_s;
    EXPECT_GT(t, prev);
    prev = t;
  }
}

TEST(DescentLambertTest, SpeedSolvesTheEnergyRelationOnTheDescendingBranch) {
  for (double u0 : {1600.0, 1688.0}) {  // v0 < 1 (no turn) and v0 > 1 (starts on W-1)
    Params p;
    p.u0_mps = u0;
    const LambertSolution s(p);
    const double g = p.g_mps2;
    const double R = p.radius_m;
    const double v0 = u0 * u0 / (g * R);
    for (double a_deg : {89.0, 60.0, 20.0, 2.0}) {
      const double a = a_deg * kDeg;
      const double u = s.speed(a);
      // u^2/(2R) - u0^2/(2R) - g ln(u/u0) - g ln(sin a) - N ln((1 + cos a)/sin a) = 0 (alpha0 = 90 deg)
      const double f = u * u / (2 * R) - u0 * u0 / (2 * R) - g * std::log(u / u0) - g * std::log(std::sin(a)) -
                       p.N_mps2 * std::log((1 + std::cos(a)) / std::sin(a));
      EXPECT_NEAR(f, 0.0, 1e-9 * g) << u0 << " " << a_deg;
      EXPECT_LT(u * u / (g * R), 1.0);  // W0: descending branch
    }
    if (v0 > 1.0) {
      EXPECT_GT(s.alpha_max(), p.alpha0_rad);  // the turning point above 90 deg
      EXPECT_NEAR(s.speed(s.alpha_max()), std::sqrt(g * R), 1e-3);
    } else {
      EXPECT_EQ(s.alpha_max(), p.alpha0_rad);
    }
  }
}

/// Section 4's system integrated in alpha (y << R), independent of Lambert W.
struct Sec4 {
  Params p;
  void operator()(const std::array<double, 5>& s, std::array<double, 5>& d, double a) const {
    const double u = s[0];
    const double dtda = u / ((u * u / p.radius_m - p.g_mps2) * std::sin(a));
    d[0] = (p.g_mps2 * std::cos(a) - p.N_mps2) * dtda;
    d[1] = dtda;
    d[2] = -u * std::cos(a) * dtda;
    d[3] = u * std::sin(a) * std::cos(p.psi_rad) * dtda;
    d[4] = u * std::sin(a) * std::sin(p.psi_rad) * dtda;
  }
};

TEST(DescentLambertTest, CumulativeTrajectoryEqualsPointByPointEvaluation) {
  for (double u0 : {1600.0, 1688.0}) {
    Params p;
    p.u0_mps = u0;
    const LambertSolution s(p);
    const std::vector<double> alphas = {90 * kDeg, 70 * kDeg, 30 * kDeg, 5 * kDeg, 0.0};
    std::vector<Point> out(alphas.size());
    s.trajectory(alphas, out);
    for (std::size_t i = 0; i < alphas.size(); ++i) {
      expect_close(out[i], s.at(alphas[i]), 1e-8, p, "lambert cumulative");  // two quadratures at 1e-12 each
    }
  }
}

TEST(DescentLambertTest, QuadratureMatchesIntegrationOfSection4WithoutATurn) {
  Params p;
  p.u0_mps = 1600.0;  // v0 = 0.91: alpha falls from the start
  p.psi_rad = 3 * kDeg;
  const LambertSolution s(p);
  namespace ode = boost::numeric::odeint;
  std::array<double, 5> x = {p.u0_mps, 0.0, p.y0_m, 0.0, 0.0};
  double a = p.alpha0_rad;
  for (double target_deg : {80.0, 45.0, 10.0}) {
    ode::integrate_adaptive(ode::make_controlled(1e-13, 1e-13, ode::runge_kutta_fehlberg78<std::array<double, 5>>()),
                            Sec4{p}, x, a, target_deg * kDeg, -1e-4);
    a = target_deg * kDeg;
    const Point l = s.at(a);
    EXPECT_LT(rel(l.u_mps, x[0], p.u0_mps), 1e-10) << target_deg;
    EXPECT_LT(rel(l.t_s, x[1], x[1]), 1e-9) << target_deg;
    EXPECT_LT(rel(l.y_m, x[2], p.y0_m - x[2]), 1e-9) << target_deg;
    EXPECT_LT(rel(l.x_m, x[3], x[3]), 1e-9) << target_deg;
    EXPECT_LT(rel(l.c_m, x[4], x[4]), 1e-9) << target_deg;
  }
}

/// Eqs. (1)-(6) with alpha as the independent variable, integrated in s = ln(alpha).
struct FullInLogAlpha {
  Params p;
  void operator()(const std::array<double, 5>& s, std::array<double, 5>& d, double la) const {
    const double a = std::exp(la);
    const double u = s[0];
    const double r = p.radius_m + s[2];
    const double g = p.gravity == Gravity::kCentral ? p.mu() / (r * r) : p.g_mps2;
    const double dtda = u / ((u * u / r - g) * std::sin(a));
    d[0] = a * (g * std::cos(a) - p.N_mps2) * dtda;
    d[1] = a * dtda;
    d[2] = -a * u * std::cos(a) * dtda;
    d[3] = a * u * std::sin(a) * std::cos(p.psi_rad) * p.radius_m / r * dtda;
    d[4] = a * u * std::sin(a) * std::sin(p.psi_rad) * p.radius_m / r * dtda;
  }
};

TEST(DescentNumericalTest, AgreesWithAnIndependentIntegrationInLogAlpha) {
  for (Gravity gravity : {Gravity::kConstant, Gravity::kCentral}) {
    Params p;
    p.psi_rad = 5 * kDeg;
    p.gravity = gravity;
    // With central gravity (1.45 m/s^2 at 100 km) 1688 m/s is above circular speed: alpha first
    // rises, and integrating downward in alpha from alpha0 would follow the time-reversed branch.
    // The reference needs a start where alpha falls at once.
    if (gravity == Gravity::kCentral) p.u0_mps = 1600.0;
    const std::vector<double> alphas = {80 * kDeg, 45 * kDeg, 10 * kDeg, 1 * kDeg};
    std::vector<Point> out(alphas.size());
    Point end;
    ASSERT_EQ(numerical(p, alphas, out, &end), alphas.size());
    namespace ode = boost::numeric::odeint;
    std::array<double, 5> x = {p.u0_mps, 0.0, p.y0_m, 0.0, 0.0};
    double la = std::log(p.alpha0_rad);
    for (std::size_t i = 0; i < alphas.size(); ++i) {
      ode::integrate_adaptive(ode::make_controlled(1e-14, 1e-14, ode::runge_kutta_fehlberg78<std::array<double, 5>>()),
                              FullInLogAlpha{p}, x, la, std::log(alphas[i]), -1e-4);
      la = std::log(alphas[i]);
      EXPECT_LT(rel(out[i].u_mps, x[0], x[0]), 1e-8) << alphas[i] / kDeg;
      EXPECT_LT(rel(out[i].t_s, x[1], x[1]), 1e-8) << alphas[i] / kDeg;
      EXPECT_LT(rel(out[i].y_m, x[2], p.y0_m - x[2]), 1e-8) << alphas[i] / kDeg;
      EXPECT_LT(rel(out[i].x_m, x[3], x[3]), 1e-8) << alphas[i] / kDeg;
      EXPECT_LT(rel(out[i].c_m, x[4], x[4]), 1e-8) << alphas[i] / kDeg;
    }
    EXPECT_NEAR(end.u_mps, 1e-3, 1e-9);
    EXPECT_LT(end.alpha_rad, 1 * kDeg);
  }
}

TEST(DescentNumericalTest, CentralGravityLosesAboutAFifthLessAltitude) {
  Params p;
  Point end_const;
  Point end_central;
  numerical(p, {}, {}, &end_const);
  p.gravity = Gravity::kCentral;
  numerical(p, {}, {}, &end_central);
  const double ratio = (p.y0_m - end_central.y_m) / (p.y0_m - end_const.y_m);
  EXPECT_GT(ratio, 0.7);
  EXPECT_LT(ratio, 0.9);
}

// GIVEN a gravity turn from 15 km at 1692 m/s with too little thrust/mass (3 m/s^2: it needs
// 6.4) WHEN integrated with an altitude floor of -20 km THEN it stops at the floor, still fast,
// long before the turn would end; without the floor it ends far under the ground.
TEST(DescentNumericalTest, AnAltitudeFloorStopsATurnThroughTheGround) {
  Params p;
  p.gravity = Gravity::kCentral;
  p.y0_m = 15e3;
  p.u0_mps = 1692.0;
  p.alpha0_rad = 90 * kDeg;
  p.N_mps2 = 3.0;
  Point floor_end;
  numerical(p, {}, {}, &floor_end, 1e-8, 30.0, -20e3);
  EXPECT_NEAR(floor_end.y_m, -20e3, 1e-3);
  EXPECT_GT(floor_end.u_mps, 30.0);
  Point end;
  numerical(p, {}, {}, &end, 1e-8, 30.0);
  EXPECT_NEAR(end.u_mps, 30.0, 1e-6);
  EXPECT_LT(end.y_m, -20e3);
  EXPECT_GT(end.t_s, floor_end.t_s);
}

TEST(DescentParamsTest, BadParametersNameTheFieldAndBound) {
  Params p;
  p.N_mps2 = 1.5;
  try {
    validate(p);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "N_mps2 = 1.5: must be > g_mps2 (1.623): otherwise the turn never ends");
  }
  p = Params{};
  p.alpha0_rad = 0.0;
  EXPECT_THROW(validate(p), ConfigError);
  EXPECT_THROW(TauSolution(p, 1.0), ConfigError);
}

}  // namespace
}  // namespace lunar::descent

#include "lunar/descent/targeting.hpp"

namespace lunar::descent {
namespace {

/// Eqs. (1)-(6), beta = 0, central gravity, in time with a different integrator (RKF78), run to the
/// gate speed: the independent check of every targeting choice.
struct CentralInTime {
  TargetingInput in;
  double N;
  double psi;
  void operator()(const std::array<double, 5>& s, std::array<double, 5>& d, double) const {
    const double r = in.radius_m + s[2];
    const double g = in.mu_m3ps2 / (r * r);
    const double u = s[0];
    d[0] = g * std::cos(s[1]) - N;
    d[1] = (u * u / r - g) * std::sin(s[1]) / u;
    d[2] = -u * std::cos(s[1]);
    d[3] = u * std::sin(s[1]) * std::cos(psi) * in.radius_m / r;
    d[4] = u * std::sin(s[1]) * std::sin(psi) * in.radius_m / r;
  }
};

std::array<double, 5> fly_to_gate(const TargetingInput& in, double N, double psi, double u_gate) {
  namespace ode = boost::numeric::odeint;
  std::array<double, 5> x = {in.speed_mps, in.alpha_rad, in.altitude_m, 0.0, 0.0};
  auto stepper = ode::make_controlled(1e-11, 1e-11, ode::runge_kutta_fehlberg78<std::array<double, 5>>());
  double t = 0.0;
  double dt = 0.5;
  std::array<double, 5> prev = x;
  while (x[0] > u_gate && t < 5000.0) {
    prev = x;
    const double t_prev = t;
    if (stepper.try_step(CentralInTime{in, N, psi}, x, t, dt) != ode::success) {
      continue;
    }
    if (x[0] <= u_gate) {  // refine the last step by bisection on the step length
      double lo = 0.0;
      double hi = t - t_prev;
      for (int i = 0; i < 60; ++i) {
        std::array<double, 5> y = prev;
        double tt = t_prev;
        double h = 0.5 * (lo + hi);
        ode::runge_kutta_fehlberg78<std::array<double, 5>>().do_step(CentralInTime{in, N, psi}, y, tt, h);
        (y[0] > u_gate ? lo : hi) = h;
        if (i == 59) x = y;
      }
    }
  }
  return x;
}

TEST(DescentTargetingTest, HundredsOfStatesEachChoiceMeetsTheGateInTheCentralGravityModel) {
  TargetingConfig cfg;
  std::uint64_t seed = 12345;
  const auto uniform = [&](double lo, double hi) {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * static_cast<double>(seed >> 11) / 9007199254740992.0;
  };
  int ignite = 0, wait = 0, next_orbit = 0, unreachable = 0;
  for (int i = 0; i < 300; ++i) {
    TargetingInput in;
    in.altitude_m = uniform(15e3, 120e3);
    in.speed_mps = uniform(1550.0, 1700.0);
    in.alpha_rad = uniform(86.0, 92.0) * kDeg;
    in.N_min_mps2 = uniform(0.4, 1.0);
    in.N_max_mps2 = uniform(3.0, 7.0);
    in.crossrange_m = uniform(-5e3, 5e3);
    // Ranges around what the burn needs, so all verdicts occur.
    in.range_m = uniform(150e3, 700e3);
    const TargetingResult r = target(in, cfg);
    switch (r.verdict) {
      case TargetingVerdict::kIgnite:
        ++ignite;
        break;
      case TargetingVerdict::kWait:
        ++wait;
        break;
      case TargetingVerdict::kNextOrbit:
        ++next_orbit;
        break;
      case TargetingVerdict::kUnreachable:
        ++unreachable;
        break;
    }
    if (r.verdict == TargetingVerdict::kUnreachable) {
      continue;
    }
    ASSERT_GE(r.N_mps2, in.N_min_mps2);
    ASSERT_LE(r.N_mps2, in.N_max_mps2);
    const auto x = fly_to_gate(in, r.N_mps2, r.psi_rad, cfg.gate_speed_mps);
    EXPECT_LT(std::fabs(x[2] - cfg.gate_altitude_m), cfg.altitude_tolerance * cfg.gate_altitude_m) << i;
    EXPECT_LT(std::fabs(x[3] - r.burn_range_m), 1e-4 * r.burn_range_m) << i;
    if (r.verdict == TargetingVerdict::kIgnite) {
      EXPECT_LT(std::fabs(x[3] - in.range_m), cfg.range_tolerance * in.range_m) << i;
    } else if (r.verdict == TargetingVerdict::kWait) {
      EXPECT_NEAR(r.wait_range_m + r.burn_range_m, in.range_m, 1e-6 * in.range_m);
      EXPECT_GT(in.range_m, r.burn_range_m);
    } else {
      EXPECT_LT(in.range_m, r.burn_range_m);
    }
    EXPECT_LT(r.numerical_evaluations, 60);
  }
  EXPECT_GT(wait, 20);
  EXPECT_GT(next_orbit, 20);
  EXPECT_LT(unreachable, 150);
  std::printf("targeting sweep: %d ignite, %d wait, %d next orbit, %d unreachable\n", ignite, wait, next_orbit,
              unreachable);
}

TEST(DescentTargetingTest, ARangeEqualToTheBurnGivesIgniteAndThePaperStateIsReachable) {
  TargetingConfig cfg;
  TargetingInput in;  // 100 km circular-ish, engine 0.5 - 4 m/s^2
  in.speed_mps = 1633.0;
  in.range_m = 1e9;
  const TargetingResult far = target(in, cfg);
  ASSERT_EQ(far.verdict, TargetingVerdict::kWait) << far.reason;
  in.range_m = far.burn_range_m;
  const TargetingResult now = target(in, cfg);
  EXPECT_EQ(now.verdict, TargetingVerdict::kIgnite) << now.reason;
  EXPECT_NEAR(now.N_mps2, far.N_mps2, 1e-6);
  EXPECT_GT(now.tau_effective, 1.0);
  in.N_max_mps2 = 1.0;  // far too weak to stop above the gate from 100 km
  EXPECT_EQ(target(in, cfg).verdict, TargetingVerdict::kUnreachable);
}

}  // namespace
}  // namespace lunar::descent

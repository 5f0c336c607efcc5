// The pitched braking predictions of the guidance's predictor: the altitude-hold leg (integrated
// in the speed) against the rocket equation in free space and against an independent
// integration in time under lunar gravity; the handover speed against its definition.
#include "lunar/guidance/predictor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "lunar/common/constants.hpp"

namespace lunar::guidance {
namespace {

constexpr double kExhaust_mps = 320.0 * kG0_mps2;

Predictor lunar_predictor(PredictorKind kind = PredictorKind::kNumerical) {
  const double g = kMoonMu_m3ps2 / (kMoonRadius_m * kMoonRadius_m);
  return Predictor(kind, g, kMoonRadius_m, kMoonMu_m3ps2, false, 30.0);
}

// GIVEN no gravity and a radius so large that the centrifugal term vanishes WHEN a leg brakes
// from 1600 to 400 m/s at 5 kN from 1600 kg THEN time, mass and path are the rocket equation's:
// m1 = m0 exp(-dv / c), t = (m0 - m1) / mdot, s = v0 t - (c / mdot) (m0 - m1 - m1 ln(m0 / m1)).
TEST(PitchedLegTest, InFreeSpaceItIsTheRocketEquation) {
  const double R = 1e15;
  const Predictor p(PredictorKind::kNumerical, 0.0, R, 0.0, true, 30.0);
  const double m0 = 1600.0;
  const double T = 5000.0;
  const double v0 = 1600.0;
  const double v1 = 400.0;
  const PitchedLeg leg = p.pitched_leg(0.0, v0, v1, T, m0, kExhaust_mps);
  ASSERT_TRUE(leg.ok);
  const double mdot = T / kExhaust_mps;
  const double m1 = m0 * std::exp(-(v0 - v1) / kExhaust_mps);
  const double t = (m0 - m1) / mdot;
  const double s = v0 * t - kExhaust_mps / mdot * (m0 - m1 - m1 * std::log(m0 / m1));
  EXPECT_NEAR(leg.mass_kg, m1, 1e-6 * m1);
  EXPECT_NEAR(leg.t_s, t, 1e-6 * t);
  EXPECT_NEAR(leg.path_m, s, 1e-6 * s);
}

// GIVEN lunar gravity at 15 km WHEN a leg brakes from 1690 (above circular: the thrust pushes
// down at first) to 860 m/s at 5.5 kN from 1600 kg THEN it matches a time-domain RK4 of the same
// motion (dv/dt = -sqrt(N^2 - (g - v^2/r)^2), ds/dt = v R / r, dm/dt = -T / c) at 1 ms steps,
// to 1e-5.
TEST(PitchedLegTest, UnderLunarGravityItMatchesAnIntegrationInTime) {
  const Predictor p = lunar_predictor();
  const double h = 15e3;
  const double r = kMoonRadius_m + h;
  const double g = kMoonMu_m3ps2 / (r * r);
  const double T = 5525.0;
  const double m0 = 1600.0;
  const double v1 = 860.0;
  const PitchedLeg leg = p.pitched_leg(h, 1690.0, v1, T, m0, kExhaust_mps);
  ASSERT_TRUE(leg.ok);
  struct Y {
    double v, s, m;
  };
  const auto f = [&](const Y& y) {
    const double N = T / y.m;
    const double up = g - y.v * y.v / r;
    return Y{-std::sqrt(N * N - up * up), y.v * kMoonRadius_m / r, -T / kExhaust_mps};
  };
  const double dt = 1e-3;
  Y y{1690.0, 0.0, m0};
  double t = 0.0;
  while (true) {
    const Y k1 = f(y);
    const Y k2 = f({y.v + 0.5 * dt * k1.v, y.s + 0.5 * dt * k1.s, y.m + 0.5 * dt * k1.m});
    const Y k3 = f({y.v + 0.5 * dt * k2.v, y.s + 0.5 * dt * k2.s, y.m + 0.5 * dt * k2.m});
    const Y k4 = f({y.v + dt * k3.v, y.s + dt * k3.s, y.m + dt * k3.m});
    const Y next{y.v + dt / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v), y.s + dt / 6 * (k1.s + 2 * k2.s + 2 * k3.s + k4.s),
                 y.m + dt / 6 * (k1.m + 2 * k2.m + 2 * k3.m + k4.m)};
    if (next.v <= v1) {  // the last fraction of a step, linearly
      const double k = (y.v - v1) / (y.v - next.v);
      t += k * dt;
      y = {v1, y.s + k * (next.s - y.s), y.m + k * (next.m - y.m)};
      break;
    }
    y = next;
    t += dt;
  }
  EXPECT_NEAR(leg.t_s, t, 1e-5 * t);
  EXPECT_NEAR(leg.path_m, y.s, 1e-5 * y.s);
  EXPECT_NEAR(leg.mass_kg, y.m, 1e-5 * y.m);
  EXPECT_GT(leg.path_m, 250e3);  // the leg is most of the braking: hundreds of kilometres
}

// GIVEN an engine that cannot hold the altitude with 90 % of its thrust/mass (the pitch limit)
// WHEN a leg is asked for down to a low speed THEN it is not ok (the speed would stall while the
// mass burns); nor is a leg that would have to speed up.
TEST(PitchedLegTest, AnEngineThatCannotHoldTheAltitudeHasNoLeg) {
  const Predictor p = lunar_predictor();
  EXPECT_FALSE(p.pitched_leg(15e3, 1690.0, 100.0, 1000.0, 1600.0, kExhaust_mps).ok);  // 0.6 m/s^2 < 0.9 x 1.6
  EXPECT_TRUE(p.pitched_leg(15e3, 1690.0, 100.0, 5000.0, 1600.0, kExhaust_mps).ok);   // 3.1 m/s^2
  EXPECT_FALSE(p.pitched_leg(15e3, 100.0, 1690.0, 5000.0, 1600.0, kExhaust_mps).ok);  // v1 > v0
}

// GIVEN 15 km and a gravity turn at 5.4 m/s^2 WHEN the handover speed is found with the
// numerical predictor THEN the descent library's numerical solution (called here directly, central
// gravity) started horizontal at it ends at the gate speed at the gate altitude (within 2 m) and
// one started 5 m/s faster below it; the analytical predictor, fitted 20 m/s above it, finds it
// within 10 m/s; a start below the gate has none (NaN); with v_max below it, v_max.
TEST(HandoverSpeedTest, IsTheFastestStartWhoseGravityTurnStillMeetsTheGate) {
  const Predictor num = lunar_predictor(PredictorKind::kNumerical);
  const double v = num.handover_speed(15e3, 5.4, 500.0, 1690.0);
  ASSERT_TRUE(std::isfinite(v));
  EXPECT_GT(v, 500.0);
  EXPECT_LT(v, 1500.0);
  const auto gate_altitude = [](double start_mps) {
    descent::Params p;
    p.gravity = descent::Gravity::kCentral;
    p.mu_m3ps2 = kMoonMu_m3ps2;
    p.radius_m = kMoonRadius_m;
    p.g_mps2 = kMoonMu_m3ps2 / (kMoonRadius_m * kMoonRadius_m);
    p.N_mps2 = 5.4;
    p.y0_m = 15e3;
    p.u0_mps = start_mps;
    p.alpha0_rad = 0.5 * std::numbers::pi;
    descent::Point end;
    descent::numerical(p, {}, {}, &end, 1e-10, 30.0);
    return end.y_m;
  };
  EXPECT_NEAR(gate_altitude(v), 500.0, 2.0);
  EXPECT_LT(gate_altitude(v + 5.0), 500.0);
  // The warm start (a hint near the answer) finds the same speed.
  EXPECT_NEAR(num.handover_speed(15e3, 5.4, 500.0, 1690.0, v + 1.0), v, 0.02);

  Predictor ana = lunar_predictor(PredictorKind::kAnalytical);
  PredictorState s;
  s.altitude_m = 15e3;
  s.alpha_rad = 0.5 * std::numbers::pi;
  s.speed_mps = v + 20.0;  // fitted near the handover, as in flight (at the last plan's)
  ana.calibrate(s, 5.4, true);
  EXPECT_NEAR(ana.handover_speed(15e3, 5.4, 500.0, 1690.0), v, 10.0);  // 5.9 m/s off, measured

  EXPECT_TRUE(std::isnan(num.handover_speed(400.0, 5.4, 500.0, 1690.0)));
  EXPECT_DOUBLE_EQ(num.handover_speed(15e3, 5.4, 500.0, 0.5 * v), 0.5 * v);
}

}  // namespace
}  // namespace lunar::guidance

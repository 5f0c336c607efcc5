// GIVEN the plant in paper mode (constant g, no rotation) from the paper's Table 1 state, flying the
// ideal gravity turn (beta = 0) at constant N WHEN it flies the whole turn THEN it reproduces the
// descent library's `numerical` solution to 1e-6 relative: two independent implementations (the
// plant's Cartesian RK4 at 1 kHz, the library's (u, alpha, y, x, c) Dormand-Prince).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "lunar/common/constants.hpp"
#include "lunar/common/time.hpp"
#include "lunar/descent/descent.hpp"
#include "lunar/plant/plant_core.hpp"

namespace lunar::plant {
namespace {

Scenario paper(double psi_deg) {
  Scenario sc;
  sc.moon.paper_mode = true;
  sc.moon.rotation = false;
  sc.moon.paper_g_mps2 = 1.623;
  sc.start.given = true;
  sc.start.altitude_m = 100e3;
  sc.start.speed_mps = 1688.0;
  sc.start.alpha_deg = 90.0;
  sc.start.heading_deg = 90.0 - psi_deg;  // psi: crossing angle off the eastward downrange axis
  sc.duration_ns = 2000LL * kNsPerS;
  sc.vehicle.propellant_kg = 1500.0;
  sc.vehicle.max_thrust_N = 20000.0;
  return sc;
}

struct Polar {
  double t_s, u, alpha, y, x, c;
};

Polar polar(const Truth& t, const Vec3& r0, double R) {
  const Vec3 up = t.r_I_m.normalized();
  const double u = t.v_I_mps.norm();
  const Vec3 e0 = r0.normalized();
  const Vec3 east = Vec3::UnitZ().cross(e0).normalized();  // downrange axis at the start
  const Vec3 north = e0.cross(east);
  const double x = R * std::atan2(up.dot(east), up.dot(e0));
  const double c = R * std::asin(std::clamp(up.dot(north), -1.0, 1.0));
  return {ns_to_s(t.t_ns), u, std::acos(std::clamp(-t.v_I_mps.dot(up) / u, -1.0, 1.0)), t.r_I_m.norm() - R, x, c};
}

TEST(PaperModeTest, PlantReproducesTheDescentLibrarysNumericalSolution) {
  const Scenario sc = paper(0.0);
  PlantCore p(Config{sc});
  const Vec3 r0 = p.truth().r_I_m;
  Command c;
  c.engine_on = true;
  c.mode = ThrustMode::kGravityTurn;
  c.thrust_to_mass_mps2 = 4.0;
  descent::Params dp;  // Table 1: g 1.623, N 4, u0 1688, alpha0 90 deg, y0 100 km, R 1737.4 km
  double worst = 0.0;
  int checks = 0;
  for (int k = 1; k <= 470 * 200; ++k) {  // 470 s: the speed is down to a few m/s
    p.step(k * sc.rates.bus_step_ns, c);
    if (k % 2000 != 0) {
      continue;  // every 10 s
    }
    const Polar pl = polar(p.truth(), r0, sc.moon.radius_m);
    descent::Point ref;
    const double alphas[1] = {pl.alpha};
    ASSERT_EQ(descent::numerical(dp, alphas, {&ref, 1}, nullptr), 1u);
    const double e_t = std::fabs(pl.t_s - ref.t_s) / ref.t_s;
    const double e_u = std::fabs(pl.u - ref.u_mps) / dp.u0_mps;
    const double e_y = std::fabs(pl.y - ref.y_m) / (dp.y0_m - ref.y_m);
    const double e_x = std::fabs(pl.x - ref.x_m) / ref.x_m;
    worst = std::max({worst, e_t, e_u, e_y, e_x});
    ++checks;
    EXPECT_LT(e_t, 1e-6) << "t at " << pl.t_s;
    EXPECT_LT(e_u, 1e-6) << "u at " << pl.t_s;
    EXPECT_LT(e_y, 1e-6) << "altitude loss at " << pl.t_s;
    EXPECT_LT(e_x, 1e-6) << "downrange at " << pl.t_s;
    EXPECT_LT(std::fabs(pl.c), 1e-6);
  }
  EXPECT_EQ(checks, 47);
  std::printf("paper mode vs numerical: worst relative difference %.2e over %d checks\n", worst, checks);
}

TEST(PaperModeTest, AtACrossingAngleThePlantFliesAGreatCircleWhileEq6HoldsPsiConstant) {
  const Scenario sc = paper(5.0);
  PlantCore p(Config{sc});
  const Vec3 r0 = p.truth().r_I_m;
  Command c;
  c.engine_on = true;
  c.mode = ThrustMode::kGravityTurn;
  c.thrust_to_mass_mps2 = 4.0;
  for (int k = 1; k <= 470 * 200; ++k) {
    p.step(k * sc.rates.bus_step_ns, c);
  }
  const Polar pl = polar(p.truth(), r0, sc.moon.radius_m);
  descent::Params dp;
  dp.psi_rad = 5.0 * kDegToRad;
  descent::Point ref;
  const double alphas[1] = {pl.alpha};
  ASSERT_EQ(descent::numerical(dp, alphas, {&ref, 1}, nullptr), 1u);
  // Same path length (t, u, y agree); the split into downrange / cross range differs because a
  // great circle's heading changes along the way while Eq. (6) keeps psi.
  EXPECT_LT(std::fabs(pl.u - ref.u_mps) / dp.u0_mps, 1e-6);
  const double path_plant = std::hypot(pl.x, pl.c);
  std::printf("psi = 5 deg at t = %.0f s: plant x %.1f m c %.1f m, Eq. (6) x %.1f m c %.1f m (c differs by %.1f m)\n",
              pl.t_s, pl.x, pl.c, ref.x_m, ref.c_m, pl.c - ref.c_m);
  EXPECT_NEAR(path_plant / std::hypot(ref.x_m, ref.c_m), 1.0, 1e-3);
  EXPECT_GT(std::fabs(pl.c - ref.c_m), 1.0);  // the difference is real, and reported above
}

}  // namespace
}  // namespace lunar::plant

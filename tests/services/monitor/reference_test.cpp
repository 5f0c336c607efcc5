#include "lunar/monitor/reference.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

namespace lunar::monitor {
namespace {

/// The gravity turn integrated on its own: Cartesian 3-D, RK4, thrust/mass N against the velocity
/// in the frame turning with the surface (without its fictitious forces: the paper's model), so an
/// error of the reference's geometry (heading, downrange, altitude, the Moon's turn) shows.
struct Cartesian {
  double mu;
  double N;
  Vec3 r;
  Vec3 v;
  void step(double dt) {
    const auto acc = [this](const Vec3& rr, const Vec3& vv) -> Vec3 {
      return -mu * rr / std::pow(rr.norm(), 3) - N * vv.normalized();
    };
    const Vec3 k1v = acc(r, v);
    const Vec3 k1r = v;
    const Vec3 k2v = acc(r + 0.5 * dt * k1r, v + 0.5 * dt * k1v);
    const Vec3 k2r = v + 0.5 * dt * k1v;
    const Vec3 k3v = acc(r + 0.5 * dt * k2r, v + 0.5 * dt * k2v);
    const Vec3 k3r = v + 0.5 * dt * k2v;
    const Vec3 k4v = acc(r + dt * k3r, v + dt * k3v);
    const Vec3 k4r = v + dt * k3v;
    r += dt / 6.0 * (k1r + 2.0 * k2r + 2.0 * k3r + k4r);
    v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
};

Vec3 rotate_z(const Vec3& p, double a) {
  return {std::cos(a) * p.x() - std::sin(a) * p.y(), std::sin(a) * p.x() + std::cos(a) * p.y(), p.z()};
}

/// A start off every axis: 100 km up at (lat 20, lon 35) deg, 1692 m/s to the north-east, sinking 3 m/s
/// (the paper's Table 1 in speed, altitude and N).
ReferenceStart braking_entry(const MoonModel& moon) {
  const double R = moon.radius_m();
  const double lat = 20.0 * M_PI / 180.0;
  const double lon = 35.0 * M_PI / 180.0;
  const Vec3 up(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
  const Vec3 east = Vec3::UnitZ().cross(up).normalized();
  const Vec3 north = up.cross(east);
  ReferenceStart s;
  s.t_ns = 123'000'000'000;
  s.r_I_m = (R + 100e3) * up;
  const Vec3 v_rel = 1692.0 * (std::cos(0.6) * east + std::sin(0.6) * north) - 3.0 * up;
  s.v_I_mps = v_rel + moon.omega_I().cross(s.r_I_m);
  s.N_mps2 = 4.0;
  return s;
}

void expect_matches_cartesian(const MoonModel& moon, const ReferenceTrajectory& ref) {
  ASSERT_TRUE(ref.ok) << ref.error;
  ASSERT_GT(ref.points.size(), 50u);
  const double omega = moon.omega_I().z();
  Cartesian c{moon.config().mu_m3ps2, ref.start.N_mps2, ref.start.r_I_m,
              moon.v_rel_I(ref.start.r_I_m, ref.start.v_I_mps)};
  double t = 0.0;
  const double dt = 0.005;
  std::size_t compared = 0;
  for (const ReferencePoint& p : ref.points) {
    if (p.speed_mps < 20.0) {
      break;  // the turn's last metres per second: the thrust direction is ill-defined there
    }
    while (t + dt <= p.t_s) {
      c.step(dt);
      t += dt;
    }
    Cartesian last = c;
    last.step(p.t_s - t);
    const Vec3 r_I = rotate_z(last.r, omega * p.t_s);
    EXPECT_LT((r_I - p.r_I_m).norm(), 2.0) << "at t = " << p.t_s << " s";
    EXPECT_NEAR(last.r.norm() - moon.radius_m(), p.altitude_m, 1.0) << "at t = " << p.t_s << " s";
    EXPECT_NEAR(last.v.norm(), p.speed_mps, 0.01) << "at t = " << p.t_s << " s";
    EXPECT_NEAR(moon.surface_range_m(ref.start.r_I_m.normalized(), last.r.normalized()), p.downrange_m, 1.0);
    ++compared;
  }
  EXPECT_GT(compared, 50u);
}

TEST(ReferenceTest, TheTurnMatchesAnIndependentCartesianIntegrationOnAStillMoon) {
  MoonConfig mc;
  mc.rotation = false;
  const MoonModel moon(mc);
  const ReferenceTrajectory ref = solve_reference(moon, braking_entry(moon));
  expect_matches_cartesian(moon, ref);
  EXPECT_NEAR(ref.alpha0_deg, std::atan2(1692.0, 3.0) * 180.0 / M_PI, 1e-9);
  EXPECT_NEAR(ref.points.front().r_I_m.x(), ref.start.r_I_m.x(), 1e-3);
  // alpha falls from the start to the end of the turn
  for (std::size_t i = 1; i < ref.points.size(); ++i) {
    EXPECT_LT(ref.points[i].alpha_deg, ref.points[i - 1].alpha_deg);
    EXPECT_GT(ref.points[i].t_s, ref.points[i - 1].t_s);
  }
}

TEST(ReferenceTest, OnATurningMoonThePathTurnsWithTheSurface) {
  const MoonModel moon{MoonConfig{}};
  ASSERT_GT(moon.omega_I().z(), 0.0);
  const ReferenceTrajectory ref = solve_reference(moon, braking_entry(moon));
  expect_matches_cartesian(moon, ref);
  // the Moon's turn moves the last point by kilometres: leaving it out would show
  const ReferencePoint& last = ref.points.back();
  EXPECT_GT(last.t_s, 100.0);
  MoonConfig still;
  still.rotation = false;
  ReferenceStart s = braking_entry(moon);
  s.v_I_mps = moon.v_rel_I(s.r_I_m, s.v_I_mps);
  const ReferenceTrajectory unturned = solve_reference(MoonModel(still), s);
  ASSERT_TRUE(unturned.ok);
  EXPECT_GT((unturned.points.back().r_I_m - last.r_I_m).norm(), 300.0);
}

TEST(ReferenceTest, NoTurnIsPlannedFromAStateThatHasNone) {
  const MoonModel moon{MoonConfig{}};
  ReferenceStart s = braking_entry(moon);
  s.N_mps2 = 1.0;  // below lunar gravity: the turn never ends
  ReferenceTrajectory ref = solve_reference(moon, s);
  EXPECT_FALSE(ref.ok);
  EXPECT_NE(ref.error.find("N_mps2"), std::string::npos) << ref.error;

  s = braking_entry(moon);
  s.v_I_mps = moon.omega_I().cross(s.r_I_m) - 10.0 * s.r_I_m.normalized();  // straight down
  ref = solve_reference(moon, s);
  EXPECT_FALSE(ref.ok);
  EXPECT_NE(ref.error.find("horizontal speed"), std::string::npos) << ref.error;

  s = braking_entry(moon);
  s.r_I_m.x() = std::nan("");
  ref = solve_reference(moon, s);
  EXPECT_FALSE(ref.ok);
  EXPECT_NE(ref.error.find("not finite"), std::string::npos) << ref.error;

  EXPECT_FALSE(solve_reference(moon, braking_entry(moon), 0.0).ok);
  const nlohmann::json j = nlohmann::json::parse(reference_json(ref, "BRAKING entry"));
  EXPECT_FALSE(j["ok"].get<bool>());
  EXPECT_NE(j["error"].get<std::string>().find("not finite"), std::string::npos);
}

TEST(ReferenceTest, TheJsonCarriesEveryPointInColumnsOfOneLength) {
  const MoonModel moon{MoonConfig{}};
  const ReferenceTrajectory ref = solve_reference(moon, braking_entry(moon));
  ASSERT_TRUE(ref.ok);
  const nlohmann::json j = nlohmann::json::parse(reference_json(ref, "BRAKING entry"));
  const nlohmann::json schema = nlohmann::json::parse(kReferenceSchema);
  for (const auto& key : schema["required"]) {
    EXPECT_TRUE(j.contains(key.get<std::string>())) << key;
  }
  EXPECT_EQ(j["reason"], "BRAKING entry");
  EXPECT_EQ(j["t0_ns"].get<std::int64_t>(), 123'000'000'000);
  const std::size_t n = ref.points.size();
  for (const char* col : {"t_s", "downrange_m", "altitude_m", "speed_mps", "alpha_deg", "r_I_m"}) {
    ASSERT_TRUE(schema["properties"].contains(col)) << col;
    EXPECT_EQ(j[col].size(), n) << col;
  }
  EXPECT_NEAR(j["altitude_m"].back().get<double>(), ref.points.back().altitude_m, 1e-3);
  EXPECT_NEAR(j["r_I_m"][n / 2][1].get<double>(), ref.points[n / 2].r_I_m.y(), 1e-3);
}

}  // namespace
}  // namespace lunar::monitor

#include "lunar/common/trajectory_recorder.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "lunar/common/constants.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/common/time.hpp"
#include "lunar/descent/descent.hpp"

namespace lunar {
namespace {

constexpr double kR = 1737.4e3;

MoonModel moon(bool rotation) {
  MoonConfig c;
  c.radius_m = kR;
  c.rotation = rotation;
  return MoonModel(c);
}

/// The paper's variables prescribed as functions of time.
struct Profile {
  std::function<double(double)> alpha_deg, u_mps, y_m, x_m, c_m;
};

/// Prescribed geometry in the plane spanned by e1 (the start point) and e2 (the first downrange
/// direction), normal n = e1 x e2: the point at downrange x and cross range c on the surface,
/// altitude y, and a velocity relative to the surface of speed u at pitch alpha along the
/// downrange direction. The recorder reads each sample's geometry on its own, so position and
/// velocity are prescribed independently (the velocity is not the position's derivative).
struct Synthetic {
  MoonModel moon;
  Vec3 e1, e2;

  void feed(TrajectoryRecorder& rec, std::int64_t t_ns, double alpha_deg, double u, double y, double x,
            double c) const {
    const Vec3 n = e1.cross(e2);
    const double phi = x / kR;
    const double lam = c / kR;
    const Vec3 p = std::cos(lam) * (std::cos(phi) * e1 + std::sin(phi) * e2) + std::sin(lam) * n;
    const Vec3 along = -std::sin(phi) * e1 + std::cos(phi) * e2;  // horizontal, increasing x
    const Vec3 r = (kR + y) * p;
    const double a = alpha_deg * kDegToRad;
    const Vec3 v_rel = u * (-std::cos(a) * p + std::sin(a) * along);
    rec.add(t_ns, r, v_rel + moon.omega_I().cross(r));
  }
  void feed(TrajectoryRecorder& rec, const Profile& f, double t_s) const {
    feed(rec, s_to_ns(t_s), f.alpha_deg(t_s), f.u_mps(t_s), f.y_m(t_s), f.x_m(t_s), f.c_m(t_s));
  }
};

/// A plane through known, tilted axes (not the MCI axes), with the Moon rotating about z.
Synthetic tilted(bool rotation) {
  return {moon(rotation), Vec3(1.0, 1.0, 0.0).normalized(), Vec3(-1.0, 1.0, 2.0).normalized()};
}

/// alpha 90 -> 18.6 deg at 0.7 deg/s; u, y, x, c linear in time (so in alpha): interpolation is exact.
Profile linear_profile(double alpha0_deg = 90.0) {
  return {[=](double t) { return alpha0_deg - 0.7 * t; }, [](double t) { return 1000.0 - 9.0 * t; },
          [](double t) { return 50000.0 - 400.0 * t; }, [](double t) { return 1500.0 * t; },
          [](double t) { return 20.0 * t; }};
}

void feed_range(TrajectoryRecorder& rec, const Synthetic& s, const Profile& f, int n, double dt_s) {
  for (int i = 0; i <= n; ++i) {
    s.feed(rec, f, i * dt_s);
  }
}

TEST(TrajectoryRecorderTest, RowsAtEveryWholeDegreeMatchTheAnalyticProfileExactly) {
  // GIVEN a rotating Moon, a tilted plane, samples every 0.3 s that straddle the whole degrees
  const Synthetic s = tilted(true);
  TrajectoryRecorder rec(s.moon);
  const Profile f = linear_profile();
  feed_range(rec, s, f, 340, 0.3);  // t 0..102 s, alpha 90 -> 18.6 deg
  // THEN one row per whole degree 90..19, at the analytic values (v relative to the surface)
  const auto rows = rec.rows();
  ASSERT_EQ(rows.size(), 72u);
  EXPECT_EQ(rec.samples(), 341u);
  EXPECT_EQ(rec.ignored(), 0u);
  EXPECT_FALSE(rec.stopped());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const int k = 90 - static_cast<int>(i);
    const double t = (90.0 - k) / 0.7;
    const TrajectoryRow& r = rows[i];
    EXPECT_EQ(r.alpha_deg, k);
    EXPECT_NEAR(r.t_s, t, 1e-9) << k;
    EXPECT_NEAR(r.u_mps, f.u_mps(t), 1e-8) << k;
    EXPECT_NEAR(r.y_m, f.y_m(t), 1e-6) << k;
    EXPECT_NEAR(r.x_m, f.x_m(t), 1e-6) << k;
    EXPECT_NEAR(r.c_m, f.c_m(t), 1e-6) << k;
  }
  // The start row is the first sample itself: alpha0 = 90 exactly, at the start point.
  EXPECT_EQ(rows[0].t_s, 0.0);
  EXPECT_NEAR(rows[0].x_m, 0.0, 1e-9);
  EXPECT_NEAR(rows[0].c_m, 0.0, 1e-9);
  EXPECT_NEAR(rows[0].y_m, 50000.0, 1e-6);
  EXPECT_NEAR(rows[0].u_mps, 1000.0, 1e-9);
}

TEST(TrajectoryRecorderTest, InterpolatesLinearlyInAlphaBetweenTwoSamples) {
  // GIVEN two samples far apart: alpha 50.5 -> 47.25, every quantity different
  const Synthetic s = tilted(false);
  TrajectoryRecorder rec(s.moon);
  s.feed(rec, 0, 50.5, 800.0, 30000.0, 0.0, 0.0);
  s.feed(rec, 2 * kNsPerS, 47.25, 700.0, 29000.0, 4000.0, -100.0);
  // THEN rows at 50, 49, 48, each a fraction (50.5 - k) / 3.25 of the way; no start row (50.5)
  const auto rows = rec.rows();
  ASSERT_EQ(rows.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const int k = 50 - i;
    const double f = (50.5 - k) / 3.25;
    EXPECT_EQ(rows[i].alpha_deg, k);
    EXPECT_NEAR(rows[i].t_s, 2.0 * f, 1e-12);
    EXPECT_NEAR(rows[i].u_mps, 800.0 - 100.0 * f, 1e-9);
    EXPECT_NEAR(rows[i].y_m, 30000.0 - 1000.0 * f, 1e-6);
    EXPECT_NEAR(rows[i].x_m, 4000.0 * f, 1e-6);
    EXPECT_NEAR(rows[i].c_m, -100.0 * f, 1e-6);
  }
}

TEST(TrajectoryRecorderTest, AStartOffAWholeDegreeEmitsNoStartRow) {
  const Synthetic s = tilted(true);
  TrajectoryRecorder rec(s.moon);
  const Profile f = linear_profile(89.5);
  feed_range(rec, s, f, 100, 0.3);
  const auto rows = rec.rows();
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows[0].alpha_deg, 89.0);
  EXPECT_NEAR(rows[0].t_s, 0.5 / 0.7, 1e-9);
  EXPECT_NEAR(rows[0].x_m, f.x_m(0.5 / 0.7), 1e-6);
}

TEST(TrajectoryRecorderTest, NoRowOnceTheSpeedFallsBelowTheStopSpeed) {
  const Synthetic s = tilted(true);
  {
    // GIVEN the default stop speed (1 m/s) and u = 10.6 - 0.25 t at 1 deg/s: u(k) = 0.25 k - 11.9
    TrajectoryRecorder rec(s.moon);
    const Profile f{[](double t) { return 90.0 - t; }, [](double t) { return 10.6 - 0.25 * t; },
                    [](double t) { return 1000.0 - 10.0 * t; }, [](double t) { return 5.0 * t; },
                    [](double) { return 0.0; }};
    feed_range(rec, s, f, 150, 0.3);  // to t = 45 s: u 0.35 m/s
    // THEN the last row is the last degree at or above 1 m/s (52: 1.1 m/s), and the recorder stopped
    ASSERT_EQ(rec.rows().size(), 39u);
    EXPECT_EQ(rec.rows().back().alpha_deg, 52.0);
    EXPECT_NEAR(rec.rows().back().u_mps, 1.1, 1e-9);
    EXPECT_TRUE(rec.stopped());
    // WHEN the speed rises again and alpha keeps falling THEN still no row
    for (int i = 0; i < 100; ++i) {
      s.feed(rec, s_to_ns(46.0 + 0.3 * i), 40.0 - 0.3 * i, 500.0, 500.0, 300.0, 0.0);
    }
    EXPECT_EQ(rec.rows().size(), 39u);
  }
  {
    // GIVEN a stop speed of 500 m/s with u = 1000 - 9 t: u(k) >= 500 down to k = 52 (k = 51: 498.6)
    TrajectoryRecorder::Config cfg;
    cfg.stop_speed_mps = 500.0;
    TrajectoryRecorder rec(s.moon, cfg);
    feed_range(rec, s, linear_profile(), 340, 0.3);
    EXPECT_EQ(rec.rows().size(), 39u);
    EXPECT_EQ(rec.rows().back().alpha_deg, 52.0);
    EXPECT_GE(rec.rows().back().u_mps, 500.0);
    EXPECT_TRUE(rec.stopped());
  }
  TrajectoryRecorder::Config bad;
  bad.stop_speed_mps = -1.0;
  EXPECT_THROW(TrajectoryRecorder(s.moon, bad), ConfigError);
}

TEST(TrajectoryRecorderTest, AlphaClimbingBackEmitsNoDegreeTwice) {
  // GIVEN alpha 90 -> 59.6 (t 0..30.4 s), back up to 75 (t 30.4..45.8 s), down to 38.3 (t 45.8..82.5 s)
  const Synthetic s = tilted(true);
  TrajectoryRecorder rec(s.moon);
  const auto alpha = [](double t) { return t <= 30.4 ? 90.0 - t : t <= 45.8 ? 59.6 + (t - 30.4) : 75.0 - (t - 45.8); };
  const Profile f{alpha, [](double t) { return 1500.0 - t; }, [](double t) { return 9000.0 - 20.0 * t; },
                  [](double t) { return 1400.0 * t; }, [](double t) { return -3.0 * t; }};
  feed_range(rec, s, f, 330, 0.25);
  // THEN 90..39 once each, alpha strictly decreasing; 60 from the first pass, 59 from the second
  const auto rows = rec.rows();
  ASSERT_EQ(rows.size(), 52u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].alpha_deg, 90.0 - static_cast<double>(i));
  }
  EXPECT_NEAR(rows[30].t_s, 30.0, 1e-9);
  EXPECT_NEAR(rows[31].t_s, 45.8 + 16.0, 1e-9);
  EXPECT_NEAR(rows[31].x_m, 1400.0 * 61.8, 1e-6);
  EXPECT_NEAR(rows[50].t_s, 45.8 + 35.0, 1e-9);
}

TEST(TrajectoryRecorderTest, AStraightLineClimbsInAlphaAndEmitsOnlyItsStart) {
  // GIVEN constant-velocity straight-line motion, horizontal at the start, no rotation: the local
  // vertical turns toward the velocity, so alpha rises from 90 (atan(u t / r0) above it)
  const MoonModel m = moon(false);
  TrajectoryRecorder rec(m);
  const double r0 = kR + 15000.0;
  const Vec3 v(0.0, 0.0, 1700.0);
  for (int i = 0; i <= 600; ++i) {
    const double t = 0.1 * i;
    rec.add(s_to_ns(t), Vec3(r0, 0.0, 0.0) + v * t, v);
  }
  ASSERT_EQ(rec.rows().size(), 1u);
  const TrajectoryRow& r = rec.rows()[0];
  EXPECT_EQ(r.alpha_deg, 90.0);
  EXPECT_EQ(r.t_s, 0.0);
  EXPECT_EQ(r.u_mps, 1700.0);
  EXPECT_NEAR(r.y_m, 15000.0, 1e-9);
  EXPECT_NEAR(r.x_m, 0.0, 1e-9);
  EXPECT_NEAR(r.c_m, 0.0, 1e-9);
}

TEST(TrajectoryRecorderTest, IgnoresSamplesWithoutSpeedOrOutOfTimeOrder) {
  const Synthetic s = tilted(false);
  TrajectoryRecorder plain(s.moon);
  TrajectoryRecorder noisy(s.moon);
  const Profile f = linear_profile();
  // GIVEN the same samples, with extra ones at rest (no alpha) and repeated or older times
  noisy.add(-5 * kNsPerS, Vec3(kR, 0.0, 0.0), Vec3::Zero());  // before the reference: not it
  for (int i = 0; i <= 200; ++i) {
    s.feed(plain, f, 0.3 * i);
    s.feed(noisy, f, 0.3 * i);
    if (i % 7 == 3) {
      noisy.add(s_to_ns(0.3 * i + 0.1), Vec3(kR + 10.0, 0.0, 0.0), Vec3::Zero());
      s.feed(noisy, s_to_ns(0.3 * i), 10.0, 1.0, 0.0, 0.0, 0.0);        // same time again
      s.feed(noisy, s_to_ns(0.3 * i - 0.1), 10.0, 1.0, 0.0, 0.0, 0.0);  // older
    }
  }
  // THEN identical rows
  EXPECT_EQ(noisy.ignored(), 1u + 3u * 29u);
  EXPECT_EQ(noisy.samples(), plain.samples());
  ASSERT_EQ(noisy.rows().size(), plain.rows().size());
  for (std::size_t i = 0; i < plain.rows().size(); ++i) {
    EXPECT_EQ(noisy.rows()[i].alpha_deg, plain.rows()[i].alpha_deg);
    EXPECT_EQ(noisy.rows()[i].t_s, plain.rows()[i].t_s);
    EXPECT_EQ(noisy.rows()[i].x_m, plain.rows()[i].x_m);
  }
}

TEST(TrajectoryRecorderTest, SwingsOverTheWholeRangeStayWithinTheFixedCapacity) {
  // GIVEN alpha swinging 179.5 -> 0.5 -> 179.5 -> 0.5 (1 deg/s), a vertical-ish start
  const Synthetic s = tilted(false);
  TrajectoryRecorder rec(s.moon);
  const auto alpha = [](double t) {
    const double ph = std::fmod(t, 358.0);
    return ph <= 179.0 ? 179.5 - ph : 0.5 + (ph - 179.0);
  };
  const Profile f{alpha, [](double) { return 100.0; }, [](double) { return 1000.0; }, [](double t) { return 10.0 * t; },
                  [](double) { return 0.0; }};
  feed_range(rec, s, f, 3 * 358 * 4, 0.25);
  // THEN 179..1 once: within kMaxRows
  ASSERT_EQ(rec.rows().size(), 179u);
  EXPECT_LE(rec.rows().size(), TrajectoryRecorder::kMaxRows);
  EXPECT_EQ(rec.rows().front().alpha_deg, 179.0);
  EXPECT_EQ(rec.rows().back().alpha_deg, 1.0);
}

TEST(TrajectoryRecorderTest, CsvHasThePaperColumnsInLunarTrajNumberFormat) {
  const Synthetic s = tilted(false);
  TrajectoryRecorder rec(s.moon);
  s.feed(rec, 0, 90.0, 1688.0, 100000.0, 0.0, 0.0);
  s.feed(rec, kNsPerS / 3, 88.5, 1687.0, 99990.0, 562.5, 0.0);
  std::ostringstream os;
  rec.write_csv(os);
  const std::string csv = os.str();
  ASSERT_EQ(rec.rows().size(), 2u);
  const TrajectoryRow& r = rec.rows()[1];
  char line[256];
  std::snprintf(line, sizeof line, "%.10g,%.12g,%.12g,%.12g,%.12g,%.12g\n", r.alpha_deg, r.t_s, r.u_mps, r.y_m, r.x_m,
                r.c_m);
  EXPECT_EQ(csv.substr(0, csv.find('\n') + 1), "alpha_deg,t_s,u_mps,y_m,x_m,c_m\n");
  EXPECT_NE(csv.find("\n90,0,1688,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(std::string("\n") + line), std::string::npos) << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);
  EXPECT_EQ(line[0], '8');
  EXPECT_EQ(line[1], '9');
}

// GIVEN the paper's Table 1 gravity turn (constant g toward the centre, N = 4 m/s^2 against the
// velocity, u0 1688 m/s horizontal at 100 km) integrated here in the plane (Cartesian RK4 at 1 ms)
// WHEN the recorder is fed every 5 ms (the bench's truth rate) THEN its rows agree with descent::numerical (Eqs.
// (1)-(6), Dormand-Prince in (u, alpha, y, x, c)) at every whole degree to 0.1 % of each column's range.
TEST(TrajectoryRecorderTest, AgreesWithTheDescentLibrarysNumericalSolution) {
  const descent::Params dp;  // Table 1: N 4, g 1.623, u0 1688, alpha0 90 deg, y0 100 km, psi 0
  const double g = dp.g_mps2;
  const double N = dp.N_mps2;
  using S = std::array<double, 4>;  // x, y, vx, vy (the plane z = 0)
  const auto rhs = [&](const S& s) {
    const double r = std::hypot(s[0], s[1]);
    const double u = std::hypot(s[2], s[3]);
    return S{s[2], s[3], -g * s[0] / r - N * s[2] / u, -g * s[1] / r - N * s[3] / u};
  };
  const auto axpy = [](const S& a, double h, const S& b) {
    return S{a[0] + h * b[0], a[1] + h * b[1], a[2] + h * b[2], a[3] + h * b[3]};
  };
  TrajectoryRecorder rec(moon(false));
  S s{dp.radius_m + dp.y0_m, 0.0, 0.0, dp.u0_mps};
  const double h = 1e-3;
  std::int64_t k = 0;
  rec.add(0, Vec3(s[0], s[1], 0.0), Vec3(s[2], s[3], 0.0));
  while (!rec.stopped() && k < 2'000'000) {
    const S k1 = rhs(s);
    const S k2 = rhs(axpy(s, h / 2, k1));
    const S k3 = rhs(axpy(s, h / 2, k2));
    const S k4 = rhs(axpy(s, h, k3));
    for (int i = 0; i < 4; ++i) {
      s[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
    if (++k % 5 == 0) {
      rec.add(k * kNsPerMs, Vec3(s[0], s[1], 0.0), Vec3(s[2], s[3], 0.0));
    }
  }
  ASSERT_TRUE(rec.stopped());

  std::vector<double> alphas;
  for (int a = 90; a >= 1; --a) {
    alphas.push_back(a * kDegToRad);
  }
  std::vector<descent::Point> ref(alphas.size());
  ref.resize(descent::numerical(dp, alphas, ref, nullptr));
  std::size_t above_stop = 0;
  for (const auto& p : ref) {
    above_stop += p.u_mps >= 1.0 ? 1 : 0;
  }
  const auto rows = rec.rows();
  ASSERT_GE(rows.size(), 80u);
  EXPECT_NEAR(static_cast<double>(rows.size()), static_cast<double>(above_stop), 1.0);
  ASSERT_LE(rows.size(), ref.size());

  // 0.1 % of each column's range over the reference rows (1 m where the column is zero).
  const auto range = [&](double descent::Point::*m) {
    double lo = ref[0].*m;
    double hi = lo;
    for (const auto& p : ref) {
      lo = std::min(lo, p.*m);
      hi = std::max(hi, p.*m);
    }
    return hi - lo > 0.0 ? 1e-3 * (hi - lo) : 1.0;
  };
  const double tol_t = range(&descent::Point::t_s);
  const double tol_u = range(&descent::Point::u_mps);
  const double tol_y = range(&descent::Point::y_m);
  const double tol_x = range(&descent::Point::x_m);
  const double tol_c = range(&descent::Point::c_m);
  EXPECT_EQ(tol_c, 1.0);
  double worst = 0.0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const TrajectoryRow& r = rows[i];
    const descent::Point& p = ref[i];
    ASSERT_NEAR(r.alpha_deg, p.alpha_rad * kRadToDeg, 1e-9);
    EXPECT_NEAR(r.t_s, p.t_s, tol_t) << r.alpha_deg;
    EXPECT_NEAR(r.u_mps, p.u_mps, tol_u) << r.alpha_deg;
    EXPECT_NEAR(r.y_m, p.y_m, tol_y) << r.alpha_deg;
    EXPECT_NEAR(r.x_m, p.x_m, tol_x) << r.alpha_deg;
    EXPECT_NEAR(r.c_m, p.c_m, tol_c) << r.alpha_deg;
    worst = std::max({worst, std::fabs(r.t_s - p.t_s) / tol_t, std::fabs(r.u_mps - p.u_mps) / tol_u,
                      std::fabs(r.y_m - p.y_m) / tol_y, std::fabs(r.x_m - p.x_m) / tol_x,
                      std::fabs(r.c_m - p.c_m) / tol_c});
  }
  std::printf("recorder vs numerical: %zu rows (90..%g deg), worst difference %.2e of the tolerance\n", rows.size(),
              rows.back().alpha_deg, worst);
}

}  // namespace
}  // namespace lunar

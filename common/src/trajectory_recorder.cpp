#include "lunar/common/trajectory_recorder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <ostream>
#include <string>

#include "lunar/common/constants.hpp"
#include "lunar/common/errors.hpp"
#include "lunar/common/time.hpp"

namespace lunar {
namespace {

/// The first sample's alpha counts as a whole degree within this [deg].
constexpr double kWholeDegreeTol_deg = 1e-9;

double lerp(double a, double b, double f) {
  return a + f * (b - a);
}

}  // namespace

void TrajectoryRecorder::Config::validate() const {
  if (!(stop_speed_mps >= 0.0) || !std::isfinite(stop_speed_mps)) {
    char b[64];
    std::snprintf(b, sizeof b, "%.10g", stop_speed_mps);
    throw ConfigError(std::string("TrajectoryRecorder stop_speed_mps = ") + b + ": must be finite and >= 0");
  }
}

TrajectoryRecorder::TrajectoryRecorder(const MoonModel& moon) : TrajectoryRecorder(moon, Config{}) {}

TrajectoryRecorder::TrajectoryRecorder(const MoonModel& moon, const Config& cfg) : moon_(moon), cfg_(cfg) {
  cfg_.validate();
}

void TrajectoryRecorder::reset() noexcept {
  n_rows_ = 0;
  have_ref_ = false;
  stopped_ = false;
  t0_ns_ = 0;
  last_t_ns_ = 0;
  p0_ = n0_ = q0_ = Vec3::Zero();
  theta_rad_ = 0.0;
  prev_ = TrajectoryRow{};
  lowest_k_ = static_cast<int>(kMaxRows);
  samples_ = 0;
  ignored_ = 0;
}

void TrajectoryRecorder::add(std::int64_t t_ns, const Vec3& r_I_m, const Vec3& v_I_mps) noexcept {
  if (stopped_) {
    return;
  }
  const Vec3 v_rel = moon_.v_rel_I(r_I_m, v_I_mps);
  const double u = v_rel.norm();
  const double rn = r_I_m.norm();
  if (!r_I_m.allFinite() || !v_I_mps.allFinite() || !(rn > 0.0) || !(u >= kTinySpeed_mps) ||
      (have_ref_ && t_ns <= last_t_ns_)) {
    ++ignored_;
    return;
  }
  const Vec3 p = r_I_m / rn;
  if (!have_ref_) {
    t0_ns_ = t_ns;
    p0_ = p;
    n0_ = r_I_m.cross(v_rel);
    if (n0_.norm() <= 1e-12 * rn * u) {
      // Radial velocity: no orbit plane; any plane through p0 serves.
      Vec3 e = Vec3::Zero();
      Eigen::Index i = 0;
      p.cwiseAbs().minCoeff(&i);
      e[i] = 1.0;
      n0_ = p.cross(e);
    }
    n0_.normalize();
    q0_ = n0_.cross(p0_);
    theta_rad_ = 0.0;
  }
  const double R = moon_.radius_m();
  TrajectoryRow s;
  s.t_s = ns_to_s(t_ns - t0_ns_);
  s.u_mps = u;
  s.y_m = rn - R;
  s.alpha_deg = std::acos(std::clamp(-v_rel.dot(p) / u, -1.0, 1.0)) * kRadToDeg;
  const double raw = std::atan2(p.dot(q0_), p.dot(p0_));
  theta_rad_ += std::remainder(raw - theta_rad_, 2.0 * std::numbers::pi);
  s.x_m = R * theta_rad_;
  s.c_m = R * std::asin(std::clamp(p.dot(n0_), -1.0, 1.0));

  if (!have_ref_) {
    have_ref_ = true;
    const double k = std::round(s.alpha_deg);
    if (std::fabs(s.alpha_deg - k) <= kWholeDegreeTol_deg && u >= cfg_.stop_speed_mps) {
      rows_[n_rows_] = s;
      rows_[n_rows_].alpha_deg = k;
      ++n_rows_;
      lowest_k_ = static_cast<int>(k);
    }
  } else {
    // Whole degrees k with prev.alpha > k >= s.alpha, below every degree already emitted.
    const int k_hi = std::min(static_cast<int>(std::ceil(prev_.alpha_deg)) - 1, lowest_k_ - 1);
    const int k_lo = static_cast<int>(std::ceil(s.alpha_deg));
    for (int k = k_hi; k >= k_lo; --k) {
      const double f = (prev_.alpha_deg - k) / (prev_.alpha_deg - s.alpha_deg);
      TrajectoryRow row;
      row.alpha_deg = k;
      row.t_s = lerp(prev_.t_s, s.t_s, f);
      row.u_mps = lerp(prev_.u_mps, s.u_mps, f);
      row.y_m = lerp(prev_.y_m, s.y_m, f);
      row.x_m = lerp(prev_.x_m, s.x_m, f);
      row.c_m = lerp(prev_.c_m, s.c_m, f);
      if (row.u_mps < cfg_.stop_speed_mps) {
        stopped_ = true;
        break;
      }
      LUNAR_ASSERT(n_rows_ < kMaxRows);  // k strictly decreases within [0, 180]
      rows_[n_rows_++] = row;
      lowest_k_ = k;
    }
  }
  if (u < cfg_.stop_speed_mps) {
    stopped_ = true;
  }
  prev_ = s;
  last_t_ns_ = t_ns;
  ++samples_;
}

void TrajectoryRecorder::write_csv(std::ostream& os) const {
  os << "alpha_deg,t_s,u_mps,y_m,x_m,c_m\n";
  char b[256];
  for (const TrajectoryRow& r : rows()) {
    std::snprintf(b, sizeof b, "%.10g,%.12g,%.12g,%.12g,%.12g,%.12g\n", r.alpha_deg, r.t_s, r.u_mps, r.y_m, r.x_m,
                  r.c_m);
    os << b;
  }
}

}  // namespace lunar

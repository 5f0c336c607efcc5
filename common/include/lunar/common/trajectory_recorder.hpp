#pragma once
/// The flown trajectory in the seed paper's variables (alpha, t, u, y, x, c), one row at each whole
/// degree of the velocity pitch angle alpha as it decreases, from truth samples in MCI. Pure: no
/// DDS, no clock, no allocation after construction (a fixed array of kMaxRows rows); add() neither
/// throws nor allocates. The rows compare one to one with `lunar-traj solve` (same columns, same
/// number format).

#include <array>
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <span>

#include "lunar/common/geometry.hpp"
#include "lunar/common/moon.hpp"

namespace lunar {

/// One row of the flown trajectory, at a whole degree of alpha.
struct TrajectoryRow {
  double alpha_deg = 0.0;  ///< velocity pitch angle from the local vertical [deg] (90 horizontal, 0 down)
  double t_s = 0.0;        ///< time since the reference sample [s]
  double u_mps = 0.0;      ///< speed relative to the surface [m/s]
  double y_m = 0.0;        ///< altitude above the spherical surface [m]
  double x_m = 0.0;        ///< downrange on the surface from the start point, in the reference plane [m]
  double c_m = 0.0;        ///< cross range on the surface, positive toward the reference normal [m]
};

/// Records the paper's variables at whole degrees of alpha from a time series of truth states.
///
/// The first accepted sample is the reference: t0, start point p0 = r0/|r0| and reference-plane
/// normal n0 = unit(r0 x v_rel0), v_rel = MoonModel::v_rel_I (relative to the surface; when v_rel0
/// is radial, n0 is p0 x the MCI axis least aligned with p0, normalized). For each
/// sample, with p = r/|r|, up = p, u = |v_rel|:
///   t_s = t - t0, u_mps = u, y_m = |r| - R, alpha = acos(-(v_rel . up) / u),
///   x_m = R atan2(p . (n0 x p0), p . p0) (continued past +-pi R, not wrapped), c_m = R asin(p . n0).
/// Rows: the reference sample's when its alpha is within 1e-9 deg of a whole degree; then, for
/// consecutive samples with alpha_prev > k >= alpha_cur (integer k), a row at alpha = k with t, u,
/// y, x, c linearly interpolated in alpha. Each whole degree appears at most once and the rows'
/// alpha strictly decreases (a degree already passed is not emitted again when alpha climbs back).
/// Once the speed falls below Config::stop_speed_mps no row has u below it and no later sample
/// adds one. Samples with u < 1e-9 m/s (alpha undefined) or not later than the previous accepted
/// one are ignored and counted.
class TrajectoryRecorder {
 public:
  /// Whole degrees 180 down to 0.
  static constexpr std::size_t kMaxRows = 181;
  /// Speeds below this are treated as "no velocity": the sample is ignored [m/s].
  static constexpr double kTinySpeed_mps = 1e-9;

  struct Config {
    double stop_speed_mps = 1.0;  ///< no rows once the speed relative to the surface falls below this [m/s]
    /// Throws lunar::ConfigError naming the field, its value and the bound.
    void validate() const;
  };

  /// Records against moon (copied: its radius and rotation define y, u, alpha, x, c), default Config.
  explicit TrajectoryRecorder(const MoonModel& moon);
  /// The same with cfg (validated: throws lunar::ConfigError).
  TrajectoryRecorder(const MoonModel& moon, const Config& cfg);

  /// Forgets every sample and row.
  void reset() noexcept;

  /// Feeds one truth sample: time [ns], position MCI [m], inertial velocity MCI [m/s].
  void add(std::int64_t t_ns, const Vec3& r_I_m, const Vec3& v_I_mps) noexcept;

  /// The rows so far, alpha strictly decreasing.
  std::span<const TrajectoryRow> rows() const noexcept { return {rows_.data(), n_rows_}; }
  /// Samples accepted (including the reference).
  std::uint64_t samples() const noexcept { return samples_; }
  /// Samples ignored (speed below kTinySpeed_mps, or time not after the previous accepted sample).
  std::uint64_t ignored() const noexcept { return ignored_; }
  /// True once the speed has fallen below the stop speed.
  bool stopped() const noexcept { return stopped_; }

  /// Writes the header `alpha_deg,t_s,u_mps,y_m,x_m,c_m` and one line per row (alpha %.10g, the
  /// rest %.12g, as `lunar-traj solve`).
  void write_csv(std::ostream& os) const;

 private:
  MoonModel moon_;
  Config cfg_;
  std::array<TrajectoryRow, kMaxRows> rows_{};
  std::size_t n_rows_ = 0;
  bool have_ref_ = false;
  bool stopped_ = false;
  std::int64_t t0_ns_ = 0;
  std::int64_t last_t_ns_ = 0;
  Vec3 p0_ = Vec3::Zero();
  Vec3 n0_ = Vec3::Zero();
  Vec3 q0_ = Vec3::Zero();  ///< n0 x p0: the downrange direction at the start
  double theta_rad_ = 0.0;  ///< downrange angle, continued (not wrapped) from sample to sample
  TrajectoryRow prev_;      ///< the previous accepted sample in the paper's variables
  /// Lowest whole degree emitted so far (kMaxRows: none yet); only degrees below it are emitted.
  int lowest_k_ = static_cast<int>(kMaxRows);
  std::uint64_t samples_ = 0;
  std::uint64_t ignored_ = 0;
};

}  // namespace lunar

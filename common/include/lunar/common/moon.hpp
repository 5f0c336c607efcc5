#pragma once
/// The Moon: gravity, the rotating surface, landing-site geometry and the initial orbit state.
/// Shared by the plant (truth), the guidance (its own model) and the bench (verdicts).

#include <cstdint>

#include "lunar/common/geometry.hpp"
#include "lunar/common/scenario.hpp"

namespace lunar {

/// Moon model derived from MoonConfig.
class MoonModel {
 public:
  explicit MoonModel(const MoonConfig& cfg) : cfg_(cfg) {}

  /// Gravitational acceleration at r_I_m [m/s^2]: central mu/r^2, or constant g in paper mode.
  Vec3 gravity_I(const Vec3& r_I_m) const {
    const double r = r_I_m.norm();
    if (cfg_.paper_mode) {
      return -cfg_.paper_g_mps2 * r_I_m / r;
    }
    return -cfg_.mu_m3ps2 * r_I_m / (r * r * r);
  }

  /// Moon rotation vector in MCI [rad/s] (zero when rotation is off).
  Vec3 omega_I() const { return Vec3(0.0, 0.0, cfg_.rotation ? cfg_.rotation_rate_radps : 0.0); }

  /// Velocity relative to the rotating surface, MCI axes [m/s].
  Vec3 v_rel_I(const Vec3& r_I_m, const Vec3& v_I_mps) const {
    return v_I_mps - omega_I().cross(r_I_m);
  }

  /// Altitude above the spherical surface [m].
  double altitude_m(const Vec3& r_I_m) const { return r_I_m.norm() - cfg_.radius_m; }

  /// Unit vector of a surface point (lat, lon in the Moon-fixed frame) in MCI at t_ns.
  Vec3 surface_unit_I(double lat_deg, double lon_deg, std::int64_t t_ns) const;

  double radius_m() const { return cfg_.radius_m; }
  const MoonConfig& config() const { return cfg_; }

 private:
  MoonConfig cfg_;
};

/// Position, velocity, attitude and mass of the vehicle.
struct VehicleState {
  Vec3 r_I_m = Vec3::Zero();
  Vec3 v_I_mps = Vec3::Zero();
  Quat q_IB = Quat::Identity();
  double mass_kg = 0.0;
};

/// State at scenario start: on the scenario's orbit, thrust axis pointing against the velocity
/// relative to the surface (ready for a gravity-turn ignition), full propellant.
VehicleState initial_state(const Scenario& sc);

/// Miss of a touchdown point from the site, on the surface [m].
struct SiteError {
  double miss_distance_m = 0.0;
  double downrange_m = 0.0;   ///< positive long (past the site along the initial orbit direction)
  double crossrange_m = 0.0;  ///< positive toward the initial orbit normal
};

/// Great-circle miss of the point r_I_m (at t_ns) from the site, split along the initial orbit.
SiteError site_error(const MoonModel& moon, const Scenario& sc, const Vec3& r_I_m, std::int64_t t_ns);

}  // namespace lunar

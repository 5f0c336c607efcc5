#pragma once
/// The Moon: gravity, the rotating surface and surface geometry. Shared by the plant (truth),
/// the guidance (its own model, from its flight configuration) and the bench (verdicts).

#include <cmath>
#include <cstdint>

#include "lunar/common/geometry.hpp"

namespace lunar {

/// The Moon model.
struct MoonConfig {
  double mu_m3ps2 = 4.9028e12;                ///< gravitational parameter
  double radius_m = 1737.4e3;                 ///< spherical surface radius
  bool rotation = true;                       ///< the surface (and the site) rotates
  double rotation_rate_radps = 2.6616995e-6;  ///< sidereal rate about MCI z
  bool paper_mode = false;                    ///< constant gravity toward the centre (the paper's model)
  double paper_g_mps2 = 1.623;                ///< gravity in paper mode
};

/// Gravity at the surface [m/s^2]: mu/R^2, or the paper's constant g in paper mode.
inline double surface_gravity_mps2(const MoonConfig& m) {
  return m.paper_mode ? m.paper_g_mps2 : m.mu_m3ps2 / (m.radius_m * m.radius_m);
}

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
  Vec3 v_rel_I(const Vec3& r_I_m, const Vec3& v_I_mps) const { return v_I_mps - omega_I().cross(r_I_m); }

  /// Altitude above the spherical surface [m].
  double altitude_m(const Vec3& r_I_m) const { return r_I_m.norm() - cfg_.radius_m; }

  /// Unit vector of a surface point (lat, lon in the Moon-fixed frame) in MCI at t_ns.
  Vec3 surface_unit_I(double lat_deg, double lon_deg, std::int64_t t_ns) const;

  /// Great-circle distance along the surface between the points under unit vectors a and b [m].
  double surface_range_m(const Vec3& a, const Vec3& b) const {
    return cfg_.radius_m * std::atan2(a.cross(b).norm(), a.dot(b));
  }

  double radius_m() const { return cfg_.radius_m; }
  const MoonConfig& config() const { return cfg_; }

 private:
  MoonConfig cfg_;
};

}  // namespace lunar

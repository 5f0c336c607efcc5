#pragma once
/// Flight computer core: strapdown navigation from IMU increments, the mode machine and the
/// steering law. Sees only sensor samples and commands, never truth. Allocates nothing after
/// construction and throws nothing in step(). Pure: no DDS, no clock, no threads.
///
/// Foundation stage: navigation is pure strapdown from the handover state (ideal sensors make
/// it exact to integration error); braking is a constant thrust/mass gravity turn (the paper's
/// beta = 0); the terminal phase tracks a constant-deceleration vertical descent profile with
/// the horizontal velocity nulled. Targeting with the descent library replaces the fixed
/// ignition time in the guidance issue.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "lunar/common/geometry.hpp"
#include "lunar/common/moon.hpp"
#include "lunar/common/scenario.hpp"

namespace lunar::guidance {

struct Config {
  Scenario scenario;
  void validate() const;
};

struct ImuInput {
  std::int64_t t_ns = 0;
  std::int64_t interval_ns = 0;
  Vec3 dv_B_mps = Vec3::Zero();
  Vec3 dtheta_B_rad = Vec3::Zero();
  std::uint32_t status = 0;
};

struct AltimeterInput {
  std::int64_t t_ns = 0;
  double range_m = 0.0;
  bool valid = false;
  bool contact = false;  ///< touchdown probes closed
};

struct VelocimeterInput {
  std::int64_t t_ns = 0;
  Vec3 v_rel_B_mps = Vec3::Zero();
  bool valid = false;
};

/// Maximum IMU samples one guidance cycle consumes.
inline constexpr std::size_t kMaxImuPerCycle = 64;

struct Inputs {
  std::array<ImuInput, kMaxImuPerCycle> imu{};
  std::size_t imu_count = 0;
  std::optional<AltimeterInput> altimeter;
  std::optional<VelocimeterInput> velocimeter;
};

enum class Phase { kCoast, kIgnitionWait, kBraking, kTerminal, kTouchdown, kAbort, kFault };

struct Command {
  bool engine_on = false;
  double throttle = 0.0;
  Vec3 u_thrust_I = Vec3::UnitX();
};

struct Nav {
  Vec3 r_I_m = Vec3::Zero();
  Vec3 v_I_mps = Vec3::Zero();
  Quat q_IB = Quat::Identity();
  double mass_kg = 0.0;
  double altitude_m = 0.0;
  std::array<double, 36> cov_rv{};
};

struct Status {
  Phase phase = Phase::kCoast;
  double altitude_m = 0.0;
  double speed_mps = 0.0;
  double alpha_deg = 0.0;
  double thrust_to_mass_mps2 = 0.0;
  double range_to_site_m = 0.0;
  std::uint32_t rejected_samples = 0;
  std::uint32_t imu_gaps = 0;
  const char* message = "";
};

struct Outputs {
  Command command;
  Nav nav;
  Status status;
};

class GuidanceCore {
 public:
  explicit GuidanceCore(const Config& cfg);
  /// Initialises navigation from the handover state at t0_ns.
  void reset(std::int64_t t0_ns);
  /// Consumes the samples up to t_ns and returns the command that takes effect from the next
  /// bus step, the navigation state and the status. Never throws, never allocates.
  Outputs step(std::int64_t t_ns, const Inputs& in) noexcept;

 private:
  void propagate(const ImuInput& s) noexcept;
  Command steer(std::int64_t t_ns, const Vec3& v_rel, const Vec3& up, double altitude) noexcept;

  Config cfg_;
  MoonModel moon_;
  Nav nav_;
  Status status_;
  std::int64_t nav_t_ns_ = 0;
  double last_thrust_N_ = 0.0;
  std::int64_t last_step_ns_ = 0;
  bool contact_ = false;
};

}  // namespace lunar::guidance

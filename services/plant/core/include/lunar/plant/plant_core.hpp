#pragma once
/// Truth dynamics of the lander: 3-D point mass about a spherical Moon in the Moon-centred
/// inertial frame, engine with throttle range and Isp, mass from the rocket equation, attitude
/// slewed toward the commanded thrust direction at a limited rate. Pure: no DDS, no clock.
///
/// Under the paper's assumptions (constant g in paper mode, constant thrust/mass, thrust
/// opposite the velocity) these equations are Eqs. (1)-(6) of the seed paper written in
/// Cartesian form instead of (u, alpha, psi, y, x, c).

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "lunar/common/geometry.hpp"
#include "lunar/common/moon.hpp"
#include "lunar/common/outcome.hpp"
#include "lunar/common/scenario.hpp"
#include "lunar/common/scenario_state.hpp"

namespace lunar::plant {

/// Everything the plant needs, from the scenario.
struct Config {
  Scenario scenario;
  /// Names the first bad field (throws ConfigError); the scenario loader already checked ranges.
  void validate() const;
};

/// How a command sets the thrust.
enum class ThrustMode {
  kThrottle,      ///< throttle x max thrust, pointed along u_thrust_I
  kThrustToMass,  ///< thrust = N x current mass (the paper's constant N), along u_thrust_I
  kGravityTurn    ///< constant N with the thrust held exactly against the surface-relative
                  ///< velocity (the paper's beta = 0): an ideal gravity-turn autopilot
};

/// Engine and pointing command as the plant applies it.
struct Command {
  bool engine_on = false;
  ThrustMode mode = ThrustMode::kThrottle;
  double throttle = 0.0;             ///< fraction of max thrust, [0, 1] (kThrottle)
  double thrust_to_mass_mps2 = 0.0;  ///< N (kThrustToMass, kGravityTurn)
  Vec3 u_thrust_I = Vec3::UnitX();   ///< desired thrust direction, MCI, unit
};

/// Truth at the end of a bus step.
struct Truth {
  std::int64_t t_ns = 0;
  std::int64_t interval_start_ns = 0;
  Vec3 r_I_m = Vec3::Zero();
  Vec3 v_I_mps = Vec3::Zero();
  Quat q_IB = Quat::Identity();
  Vec3 omega_B_radps = Vec3::Zero();
  double mass_kg = 0.0;
  double propellant_kg = 0.0;
  double thrust_N = 0.0;
  double altitude_m = 0.0;
  Vec3 v_rel_I_mps = Vec3::Zero();
  Vec3 dv_B_mps = Vec3::Zero();      ///< specific-force integral, body frame at interval start
  Vec3 dtheta_B_rad = Vec3::Zero();  ///< rotation vector of q_B0B1
  bool engine_on = false;
  bool contact = false;
};

/// Counters of the plant's input handling.
struct Counters {
  std::uint64_t rejected_commands = 0;  ///< NaN/inf or zero direction: previous command kept
  std::uint64_t throttle_limited = 0;   ///< throttle outside the engine's range: engine limited
  std::uint64_t forbidden_band = 0;     ///< throttle inside the forbidden band: held at its edge
};

class PlantCore {
 public:
  explicit PlantCore(const Config& cfg);

  /// Puts the vehicle on the scenario's initial state at t0_ns.
  void reset(std::int64_t t0_ns);

  /// Integrates from the current time to t_next_ns (a whole number of substeps later) holding
  /// cmd, and returns the truth at t_next_ns. Once the run has ended, the state stays frozen.
  const Truth& step(std::int64_t t_next_ns, const Command& cmd);

  const Truth& truth() const { return truth_; }
  /// Set when the run ended (contact or time limit).
  const std::optional<Touchdown>& end() const { return end_; }
  const Counters& counters() const { return counters_; }
  const MoonModel& moon() const { return moon_; }
  /// The configuration it was made with.
  const Config& config() const { return cfg_; }
  /// What it flies, by scenario path (OUT/applied/plant.json): the vehicle, orbit, start and Moon
  /// of its configuration, with the masses and the start state as its truth has them at t0.
  std::map<std::string, double> applied_values() const;

 private:
  void substep(double h_s, const Vec3& omega_B, double thrust_cmd_N, const Command& cmd);
  double max_thrust_N(std::int64_t t_ns) const;
  double engine_throttle(double throttle);
  void finish_contact(const Vec3& r_prev, const Vec3& v_prev, double alt_prev, std::int64_t t_prev_ns,
                      std::int64_t t_ns);
  void finish_time_limit();
  void finish_without_contact(EndReason reason);
  Command sanitize(const Command& cmd);

  Config cfg_;
  MoonModel moon_;
  Truth truth_;
  Truth initial_;  ///< the truth at the last reset
  Command last_cmd_;
  std::optional<Touchdown> end_;
  Counters counters_;
  Vec3 w_I_ = Vec3::Zero();      ///< running integral of thrust acceleration, MCI [m/s]
  Vec3 omega_I_ = Vec3::Zero();  ///< body rate, MCI axes (acceleration limited)
  bool propellant_exhausted_ = false;
};

/// The plant's last published truths with their header seq, for a restarted sensor emulator:
/// what it must answer first is every truth after the flight computer's last command (the
/// killed emulator may have answered none of them), and lockstep bounds those by one guidance
/// period (the plant waits for each due command). Fixed capacity: no allocation after
/// construction (since() fills a vector the caller reserved).
class TruthHistory {
 public:
  /// One published truth and its header seq.
  struct Entry {
    std::uint32_t seq = 0;
    Truth truth;
  };
  /// capacity >= 1 (0 is taken as 1).
  explicit TruthHistory(std::size_t capacity);
  /// Keeps t (published with seq), overwriting the oldest when full.
  void push(std::uint32_t seq, const Truth& t);
  /// The truths stamped after t_ns, oldest first, into out (cleared first); the newest alone
  /// when none is, so a replay is never empty once anything was published. False when some
  /// truth after t_ns was already overwritten (the capacity was too small: a replay with a gap).
  bool since(std::int64_t t_ns, std::vector<Entry>& out) const;
  /// Truths kept now.
  std::size_t size() const { return size_; }
  /// Truths kept at most.
  std::size_t capacity() const { return ring_.size(); }

 private:
  std::vector<Entry> ring_;
  std::size_t next_ = 0;  ///< where the next push goes
  std::size_t size_ = 0;
};

}  // namespace lunar::plant

#pragma once
/// Flight computer core: navigation (strapdown + Kalman aiding), the mode machine, targeting,
/// the braking predictor-corrector with cross-range steering, the terminal descent, operator
/// commands, abort and safe mode. Built from its flight configuration (Config) alone; sees only
/// the handover state, sensor samples and commands, never truth (this target cannot include the
/// scenario: it links lunar::common_core, not lunar::common). Allocates nothing after
/// construction and throws nothing in step(), handover() or enqueue(). Pure: no DDS, no clock,
/// no threads. See services/guidance/README.md for the laws and their parameters.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "lunar/common/geometry.hpp"
#include "lunar/common/moon.hpp"
#include "lunar/guidance/abort.hpp"
#include "lunar/guidance/braking.hpp"
#include "lunar/guidance/command.hpp"
#include "lunar/guidance/config.hpp"
#include "lunar/guidance/frame.hpp"
#include "lunar/guidance/ignition_wait.hpp"
#include "lunar/guidance/navigation.hpp"
#include "lunar/guidance/open_loop.hpp"
#include "lunar/guidance/operator_commands.hpp"
#include "lunar/guidance/pitched_braking.hpp"
#include "lunar/guidance/predictor.hpp"
#include "lunar/guidance/terminal.hpp"

namespace lunar::guidance {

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
const char* phase_name(Phase p);

/// The initial state estimate ground tracking hands over (the HandoverState message): the
/// navigation starts from it at t_ns.
struct Handover {
  std::int64_t t_ns = 0;
  Vec3 r_I_m = Vec3::Zero();
  Vec3 v_I_mps = Vec3::Zero();
  Quat q_IB = Quat::Identity();
  std::array<double, 36> cov_rv{};         ///< covariance of [r, v], row major [m^2, m^2/s, m^2/s^2]
  Vec3 attitude_sigma_rad = Vec3::Zero();  ///< 1-sigma about the MCI axes
};

/// The verdict on a handover: accepted, or why not.
enum class HandoverCheck {
  kAccepted,
  kNotFinite,      ///< a value is NaN or infinite
  kBelowSurface,   ///< the position is under the Moon's surface of the flight model
  kBadAttitude,    ///< the quaternion is not of unit norm (1e-6)
  kBadCovariance,  ///< not symmetric, a negative variance or sigma, or |correlation| > 1
  kInFlight,       ///< refused once the engine has been lit (the estimate is the computer's own)
};
const char* handover_check_name(HandoverCheck c);

struct Nav {
  Vec3 r_I_m = Vec3::Zero();
  Vec3 v_I_mps = Vec3::Zero();
  Quat q_IB = Quat::Identity();
  double mass_kg = 0.0;
  double altitude_m = 0.0;
  std::array<double, 36> cov_rv{};  ///< row major [r, v]
  bool initialised = false;         ///< a handover was accepted
};

struct Status {
  Phase phase = Phase::kCoast;  ///< kFault while in safe mode
  bool armed = false;
  bool descent_authorised = false;
  bool safe_mode = false;
  double altitude_m = 0.0;
  double speed_mps = 0.0;
  double alpha_deg = 0.0;
  double crossing_angle_deg = 0.0;  ///< the paper's psi toward the site
  double thrust_to_mass_mps2 = 0.0;
  double thrust_scale = 1.0;        ///< engine performance: measured over modelled thrust acceleration
  double lateral_accel_mps2 = 0.0;  ///< braking: cross-range steering, out of the velocity plane
  double range_to_site_m = 0.0;
  double wait_range_m = 0.0;  ///< ignition wait: range to coast before ignition
  double time_to_go_s = 0.0;  ///< braking: predicted time to the gate
  double predicted_gate_altitude_m = 0.0;
  double site_lat_deg = 0.0;
  double site_lon_deg = 0.0;
  std::uint32_t rejected_samples = 0;
  std::uint32_t imu_gaps = 0;
  std::uint32_t rejected_commands = 0;
  std::uint32_t diverts_limited = 0;  ///< the gate was farther from the site than max_divert_m
  std::uint32_t altimeter_updates = 0;
  std::uint32_t velocimeter_updates = 0;
  std::uint32_t rejected_innovations = 0;
  const char* message = "";
};

struct Outputs {
  Command command;
  Nav nav;
  Status status;
};

class GuidanceCore {
 public:
  /// Host build: throws ConfigError when cfg.check() finds an inconsistency. Board build
  /// (no exceptions): the core stays in safe mode, engine off, the reason in the status message.
  explicit GuidanceCore(const Config& cfg);
  /// Back to power-on: no navigation until a handover, coast, nothing queued.
  void reset(std::int64_t t0_ns) noexcept;
  /// Initialises the navigation from the ground's handover state (before ignition).
  HandoverCheck handover(const Handover& h) noexcept;
  bool initialised() const noexcept { return initialised_; }
  /// The configuration's inconsistency the board build could not refuse at construction, else null.
  const char* config_error() const noexcept { return config_error_; }
  /// The flight configuration the core was built from.
  const Config& config() const noexcept { return cfg_; }
  /// Queues an operator command; false (and counted) when the queue is full or it is invalid.
  bool enqueue(const OperatorCommand& c) noexcept;
  /// A sample the intake took off a sensor's queue without giving it to a cycle (intake.hpp:
  /// stamped beyond the lead, or not after the newest taken): counted in Status::rejected_samples.
  void reject_sample() noexcept { ++status_.rejected_samples; }
  /// Consumes the samples up to t_ns and returns the command that takes effect from the next
  /// bus step, the navigation state and the status. Never throws, never allocates.
  Outputs step(std::int64_t t_ns, const Inputs& in) noexcept;

 private:
  // The mode machine: each phase is a free function of its own file (see the README's "Module
  // layout"), given the configuration, the cycle's Frame, its own state and the command builder;
  // the transitions it reports are applied here.
  bool navigate(std::int64_t t_ns, const Inputs& in, double dt_cycle_s, double mass_start_kg) noexcept;
  void update_thrust_scale(std::int64_t t_ns, const Vec3& sf_dv_B, double sf_dt_s, double mass_kg,
                           double dt_cycle_s) noexcept;
  void execute(const OperatorCommand& c, const Frame& f, std::int64_t t_ns, const CommandBuilder& engine) noexcept;
  bool retarget_reachable(const Frame& f, const OperatorCommand& c, std::int64_t t_ns,
                          const CommandBuilder& engine) const noexcept;
  Command steer(std::int64_t t_ns, const Frame& f, const CommandBuilder& engine) noexcept;
  Command braking(std::int64_t t_ns, const Frame& f, const CommandBuilder& engine) noexcept;
  Command open_loop_mode(std::int64_t t_ns, const Frame& f, const CommandBuilder& engine) noexcept;
  void ignite(const Frame& f, double N_mps2, std::int64_t t_ns) noexcept;
  /// The command limited to the engine's range (the commanded thrust and its history kept).
  void record_command(std::int64_t t_ns, const Frame& f, Command& c) noexcept;
  /// The status and the navigation outputs of the cycle.
  void report(std::int64_t t_ns, const Frame& f, bool stale, Outputs& out) noexcept;
  /// A phase's status report taken over; its command returned.
  Command apply(const PhaseResult& r) noexcept;
  /// The engine's maximum thrust as flown: the design value times the measured performance.
  double max_thrust_N() const noexcept { return thrust_scale_ * cfg_.vehicle.max_thrust_N; }

  Config cfg_;
  const char* config_error_ = nullptr;  ///< board build: the configuration's inconsistency
  bool initialised_ = false;            ///< a handover was accepted
  MoonModel moon_;
  Navigator nav_;
  FittedPredictor fit_;
  Status status_;
  Phase flight_phase_ = Phase::kCoast;
  bool open_loop_ = false;  ///< GuidanceMode::kOpenLoop
  // Engine and mass, as flown.
  double mass_kg_ = 0.0;
  double last_thrust_N_ = 0.0;               ///< commanded (design thrust times throttle)
  double prev_thrust_N_ = 0.0;               ///< the command before it
  double thrust_scale_ = 1.0;                ///< measured over modelled thrust acceleration
  std::int64_t thrust_steady_since_ns_ = 0;  ///< the command has held since then
  Vec3 last_u_thrust_I_ = Vec3::UnitX();
  std::int64_t last_step_ns_ = 0;
  std::int64_t last_imu_ns_ = 0;          ///< newest valid IMU sample
  std::int64_t engine_off_since_ns_ = 0;  ///< the engine has been commanded off since then
  bool contact_ = false;
  // The mode machine's own, handed to the phases as arguments.
  Site site_;                         ///< the aim (moved by a retarget or the divert limit)
  double t_go_s_ = 0.0;               ///< the last prediction's time to the gate (where the site will be)
  double a_lat_mps2_ = 0.0;           ///< braking: the last cycle's cross-range acceleration
  const char* notice_ = "";           ///< an operator command's outcome for the status message
  std::int64_t notice_until_ns_ = 0;  ///< shown until then
  CommandQueue commands_;
  // Each phase's own state.
  IgnitionWaitState wait_;
  PitchedState pitched_;
  BrakingState braking_;
  TerminalState terminal_;
  AbortState abort_;
  OpenLoopState burn_;  ///< open loop
};

}  // namespace lunar::guidance

#pragma once
/// The CAN bridge's core: the bench's side of the board protocol (hil/board/README.md). It turns
/// the DDS inputs of a flight computer (sensor samples, operator commands, the handover state)
/// into frames for the board, decides when each guidance cycle may run (CycleSync, with the same
/// rule lunar-guidance applies to its inputs), and assembles the board's frames of a cycle into
/// what lunar-guidance would have published. Pure: no DDS, no sockets, no clock (times are
/// arguments: sim times in ns, wall times in ns since the epoch, the kernel timestamps' clock).

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>

#include "lunar/common/operator_command.hpp"
#include "lunar/guidance/guidance_core.hpp"
#include "lunar/hil/can_frame.hpp"
#include "lunar/hil/e2e.hpp"
#include "lunar/hil/messages.hpp"

namespace lunar::bridge {

struct BridgeConfig {
  guidance::FlightRates rates;  ///< the rates the board flies at (its flight configuration's)
  bool lockstep = true;
  hil::WireFormat wire = hil::WireFormat::kClassic;  ///< classic CAN, or the CAN FD variant
  /// A board frame older than this when handled (kernel receive time to now) is dropped and
  /// counted, never used: after a bus-off recovery old frames are not replayed in a burst [ns];
  /// 0: no limit.
  std::int64_t frame_lifetime_ns = 100'000'000;
  /// Lockstep: the longest wait for a cycle's outputs before the last command is held [ns]; 0:
  /// wait as long as it takes (the simulation waits for the board, deterministically).
  std::int64_t cycle_timeout_ns = 500'000'000;
  /// Repeat period of the handover state and of an unacknowledged command [ns].
  std::int64_t repeat_period_ns = 100'000'000;
  /// The board is lost after this long without a heartbeat [ns].
  std::int64_t heartbeat_timeout_ns = 500'000'000;
  /// Check of config: nullptr or the field and bound that is wrong.
  const char* check() const noexcept;
};

/// One IMU sample as the DDS ImuSample carries it.
struct ImuIn {
  std::int64_t t_ns = 0;
  std::array<double, 3> dv_B_mps{};
  std::array<double, 3> dtheta_B_rad{};
  std::uint32_t status = 0;  ///< SensorStatus bits
};
struct AltimeterIn {
  std::int64_t t_ns = 0;
  double range_m = 0.0;
  bool valid = false;
  bool contact = false;
  std::uint32_t status = 0;
};
struct VelocimeterIn {
  std::int64_t t_ns = 0;
  std::array<double, 3> v_rel_B_mps{};
  bool valid = false;
  std::uint32_t beam_valid_mask = 0;
};

/// One guidance cycle of the board, as lunar-guidance would publish it.
struct BoardCycle {
  std::int64_t t_ns = 0;  ///< the cycle's time (the command takes effect from the next bus step)
  bool held = false;      ///< lockstep: no command came in time, the last one is repeated
  bool engine_on = false;
  double throttle = 0.0;
  std::array<double, 3> u_thrust_I{1.0, 0.0, 0.0};
  /// Which of the status and navigation frames of the cycle arrived (bit per frame, see kAllOutputs).
  std::uint32_t have = 0;
  guidance::Status status;             ///< message: the phase's name (the board sends no text)
  guidance::Nav nav;                   ///< cov_rv: the diagonal only (the board sends 1-sigma values)
  std::int64_t sync_sent_wall_ns = 0;  ///< when the CycleSync went out
  std::int64_t rx_wall_ns = 0;         ///< kernel receive time of the cycle's last frame
};
/// Bits of BoardCycle::have.
inline constexpr std::uint32_t kAllOutputs = (1U << 15) - 1U;

/// What the bridge counted.
struct BridgeCounters {
  std::uint64_t frames_to_board = 0;
  std::uint64_t frames_from_board = 0;
  std::uint64_t cycles_sent = 0;
  std::uint64_t cycles_published = 0;
  std::uint64_t cycles_held = 0;        ///< lockstep timeouts: the last command repeated
  std::uint64_t cycles_incomplete = 0;  ///< published with some status / navigation frame missing
  std::uint64_t stale_dropped = 0;      ///< older than frame_lifetime_ns
  std::uint64_t late_dropped = 0;       ///< a frame of a cycle already published or superseded
  std::uint64_t decode_errors = 0;      ///< E2E good, a value outside its DBC range
  std::uint64_t encode_errors = 0;      ///< an input outside its signal's range, not sent
  std::uint64_t imu_saturated = 0;      ///< an IMU increment beyond the frame's range (sent saturated, flagged)
  std::uint64_t untimed_samples = 0;    ///< a sample not on its period's grid: not sent
  std::uint64_t handovers_sent = 0;     ///< frames of handover states, repeats included
  std::uint64_t commands_sent = 0;      ///< command frames, repeats included
  std::uint64_t board_lost = 0;         ///< heartbeat timeouts
};

class BridgeCore {
 public:
  explicit BridgeCore(const BridgeConfig& cfg);

  // ---- the DDS side ----
  /// The ground's handover state: sent (and repeated) until the board's heartbeat shows it taken.
  void on_handover(const guidance::Handover& h, std::int64_t now_wall_ns) noexcept;
  /// An operator command (time-tagged): sent (and repeated) until the board acknowledges it.
  void on_command(const guidance::OperatorCommand& c, std::int64_t now_wall_ns) noexcept;
  /// BenchControl START: every command sent before it is known; cycles may begin.
  void on_start() noexcept { started_ = true; }
  void on_imu(const ImuIn& s, std::int64_t now_wall_ns) noexcept;
  void on_altimeter(const AltimeterIn& s, std::int64_t now_wall_ns) noexcept;
  void on_velocimeter(const VelocimeterIn& s, std::int64_t now_wall_ns) noexcept;

  // ---- the CAN side ----
  /// A frame from the bus, received at rx_wall_ns (kernel timestamp), handled at now_wall_ns.
  void on_frame(const hil::CanFrame& f, std::int64_t rx_wall_ns, std::int64_t now_wall_ns) noexcept;
  /// Periodic work: repeats, cycle decisions, timeouts. Call after every input and at least every 10 ms.
  void tick(std::int64_t now_wall_ns) noexcept;

  /// The next frame for the bus; false when none is queued.
  bool pop_tx(hil::CanFrame& f) noexcept;
  /// The next complete cycle for DDS; false when none.
  bool pop_cycle(BoardCycle& c) noexcept;

  // ---- state ----
  bool board_seen() const noexcept { return board_seen_; }
  bool board_alive(std::int64_t now_wall_ns) const noexcept;
  /// Kernel receive time of the newest heartbeat [ns since the epoch].
  std::int64_t last_heartbeat_wall_ns() const noexcept { return last_heartbeat_wall_ns_; }
  hil::BoardState board_state() const noexcept { return board_state_; }
  std::uint8_t board_handover_check() const noexcept { return board_handover_check_; }
  bool handover_taken() const noexcept { return handover_taken_; }
  /// Lockstep: the cycle sent and not yet answered (its time), if any.
  std::optional<std::int64_t> waiting_for() const noexcept;
  const BridgeCounters& counters() const noexcept { return c_; }
  /// The signal and bound of the newest encode error (counted in encode_errors).
  const hil::CodecError& last_encode_error() const noexcept { return last_encode_error_; }
  const hil::E2eReceiver& receiver() const noexcept { return rx_; }
  /// The board's own E2E counts (its BoardDiag).
  const hil::BoardDiag& board_diag() const noexcept { return board_diag_; }

 private:
  template <class M>
  void send(const M& m) noexcept;
  bool gather_complete() const noexcept;
  void send_cycle(std::int64_t now_wall_ns) noexcept;
  void send_handover() noexcept;
  void send_command() noexcept;
  void finish_cycle(bool held) noexcept;
  void on_board_output(const hil::CanFrame& f, std::int64_t rx_wall_ns) noexcept;

  BridgeConfig cfg_;
  hil::E2eSender tx_;
  hil::E2eReceiver rx_;
  BridgeCounters c_;
  hil::CodecError last_encode_error_{};
  std::deque<hil::CanFrame> txq_;
  std::deque<BoardCycle> out_;
  // IMU quantisation: the rounding remainder is carried into the next sample (as an IMU's
  // integrating counters do), so the increments' sum is exact to one LSB at any time.
  std::array<double, 3> dv_residual_{};
  std::array<double, 3> dtheta_residual_{};
  // Handover and commands.
  std::optional<guidance::Handover> handover_;
  std::uint8_t handover_sequence_ = 0;
  bool handover_taken_ = false;
  std::int64_t next_handover_ns_ = 0;
  struct PendingCommand {
    guidance::OperatorCommand c;
    std::uint8_t id = 0;
  };
  std::deque<PendingCommand> commands_;  ///< the first is on the bus until acknowledged
  std::uint8_t next_command_id_ = 1;
  std::int64_t next_command_ns_ = 0;
  bool command_on_bus_ = false;
  // The board.
  bool board_seen_ = false;
  std::int64_t last_heartbeat_wall_ns_ = 0;
  bool lost_counted_ = false;
  hil::BoardState board_state_ = hil::BoardState::kBooting;
  std::uint8_t board_handover_check_ = 0;
  hil::BoardDiag board_diag_{};
  // Cycles: the node's gather rule.
  bool started_ = false;
  std::int64_t t_g_ = 0;  ///< the next cycle to send
  std::int64_t imu_done_ns_ = 0;
  std::int64_t newest_alt_ns_ = 0;
  std::int64_t newest_vel_ns_ = 0;
  bool waiting_ = false;            ///< lockstep: a cycle is out, its outputs not all in
  std::int64_t last_sent_ns_ = -1;  ///< the newest cycle sent
  std::int64_t last_published_ns_ = -1;
  BoardCycle assembly_;  ///< the outputs of the newest cycle being received
  bool assembling_ = false;
  BoardCycle last_command_;  ///< for a held cycle
  std::int64_t sync_sent_wall_ns_ = 0;
  // 16-bit counters of the board, unwrapped.
  std::uint32_t unwrap(std::uint32_t prev, std::uint16_t now) const noexcept;
};

}  // namespace lunar::bridge

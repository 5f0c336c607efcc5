#pragma once
/// The guidance board's firmware, without its bus driver: frames in, frames out, the guidance
/// core in between (hil/board/README.md is its specification). The main loop of a board (here
/// lunar-board-emu on SocketCAN) hands it every received frame and the time, and transmits
/// what it queues. Pure: no allocation after construction, no exceptions, no clock, no I/O;
/// built in the board preset.

#include <array>
#include <cstddef>
#include <cstdint>

#include "lunar/guidance/guidance_core.hpp"
#include "lunar/hil/can_frame.hpp"
#include "lunar/hil/e2e.hpp"
#include "lunar/hil/messages.hpp"

namespace lunar::board {

/// Firmware version sent in the heartbeat.
inline constexpr std::uint8_t kFirmwareVersion = 1;
/// Heartbeat and diagnostics periods of the board's own clock [ns].
inline constexpr std::int64_t kHeartbeatPeriod_ns = 100'000'000;
inline constexpr std::int64_t kDiagPeriod_ns = 1'000'000'000;
/// The most frames queued for transmission (one cycle's outputs are 15).
inline constexpr std::size_t kTxQueueCapacity = 64;

/// What the firmware counted (beyond its E2E receiver's counts).
struct FirmwareCounters {
  std::uint64_t cycles = 0;                ///< guidance cycles run
  std::uint64_t cycles_uninitialised = 0;  ///< CycleSync before a handover: outputs sent, nothing flown
  std::uint64_t imu_samples = 0;           ///< complete IMU samples (both frames) taken
  std::uint64_t imu_incomplete = 0;        ///< an IMU frame whose partner never came
  std::uint64_t stale_samples = 0;         ///< a sample at or before one already consumed (mis-tagged or replayed)
  std::uint64_t overflow = 0;              ///< more samples than a cycle holds
  std::uint64_t decode_errors = 0;         ///< E2E good, payload out of its DBC range
  std::uint64_t commands = 0;              ///< operator commands queued
  std::uint64_t commands_rejected = 0;     ///< refused by the core, or a retarget without its site
  std::uint64_t handovers_accepted = 0;
  std::uint64_t handovers_rejected = 0;
  std::uint64_t resets = 0;
  std::uint64_t tx_overflow = 0;          ///< frames not queued: the transmit queue was full
  std::uint64_t encode_errors = 0;        ///< an output refused by the codec (not sent)
  std::uint64_t telemetry_saturated = 0;  ///< a status or navigation value sent as its signal range's end
};

/// The first frame of a two-frame sample, waiting for its partner with the same time tag.
template <class T>
struct HalfSample {
  bool pending = false;
  std::uint8_t tag = 0;
  T value{};
  /// Keeps a first half; true when an earlier one was still waiting (its partner never came).
  bool hold(std::uint8_t t, const T& v) noexcept {
    const bool orphan = pending;
    pending = true;
    tag = t;
    value = v;
    return orphan;
  }
  /// The second half of tag t arrived: true when the first half with that tag waits (taken).
  bool pair(std::uint8_t t) noexcept {
    const bool ok = pending && tag == t;
    pending = false;
    return ok;
  }
};

class BoardFirmware {
 public:
  /// cfg: the board's flight configuration (the same file lunar-guidance flies); wire: the bus's
  /// format (classic CAN, or the CAN FD variant).
  explicit BoardFirmware(const guidance::Config& cfg, hil::WireFormat wire = hil::WireFormat::kClassic);
  /// Power-on at now_ns on the board's clock: nothing flown until a handover.
  void reset(std::int64_t now_ns) noexcept;
  /// One received frame at now_ns (board clock; timeouts only). A CycleSync runs the cycle.
  void on_frame(const hil::CanFrame& f, std::int64_t now_ns) noexcept;
  /// Periodic work at now_ns: heartbeat, diagnostics, timeouts. Call at least every 10 ms.
  void tick(std::int64_t now_ns) noexcept;
  /// The next frame to transmit; false when none is queued.
  bool pop_tx(hil::CanFrame& f) noexcept;

  hil::BoardState state() const noexcept;
  const FirmwareCounters& counters() const noexcept { return c_; }
  const hil::E2eReceiver& receiver() const noexcept { return rx_; }
  /// The last cycle's outputs (for the emulator's log and tests).
  const guidance::Outputs& last_outputs() const noexcept { return last_; }
  bool ran_a_cycle() const noexcept { return ran_cycle_; }
  /// Time of the newest cycle run [ns, sim]; -1 before the first.
  std::int64_t last_cycle_ns() const noexcept { return last_cycle_ns_; }

 private:
  void on_cycle(std::int64_t t_ns) noexcept;
  void on_handover_entry(const hil::HandoverEntry& e) noexcept;
  void on_command(const hil::BenchCommand& c) noexcept;
  void take_command(const hil::BenchCommand& c) noexcept;
  template <class M>
  void send(const M& m) noexcept;
  void send_heartbeat() noexcept;
  void send_diag() noexcept;

  guidance::GuidanceCore core_;
  guidance::FlightRates rates_;
  hil::WireFormat wire_;
  hil::E2eReceiver rx_;
  hil::E2eSender tx_;
  FirmwareCounters c_;
  // Samples received and not yet consumed by a cycle (a cycle takes those stamped <= its time).
  guidance::Inputs pending_;
  guidance::Inputs cycle_in_;
  std::int64_t ref_ns_ = 0;        ///< the newest CycleSync time: the reference of the time tags
  std::int64_t last_imu_ns_ = -1;  ///< newest IMU time taken
  std::int64_t last_cycle_ns_ = -1;
  // An IMU sample is two frames: the delta-velocity waits here for its delta-angle; the
  // velocimeter's x, y for its z.
  HalfSample<std::array<double, 3>> dv_half_;
  HalfSample<std::array<double, 2>> vxy_half_;
  // Retarget: the site frame comes before its command.
  bool site_pending_ = false;
  hil::RetargetSite site_{};
  // Handover assembly: one sequence at a time.
  std::array<double, hil::kHandoverEntries> ho_values_{};
  std::uint64_t ho_have_ = 0;  ///< bit i: entry i received
  std::uint8_t ho_sequence_ = 0;
  bool ho_assembling_ = false;
  bool ho_done_ = false;  ///< the sequence ho_sequence_ was applied (repeats ignored)
  std::uint8_t handover_check_ = 0;
  // Commands: the newest id taken (kept across a reset, so a repeated reset is not taken twice).
  bool command_seen_ = false;
  std::uint8_t last_command_id_ = 0;
  // Transmit ring.
  std::array<hil::CanFrame, kTxQueueCapacity> txq_{};
  std::size_t tx_head_ = 0;
  std::size_t tx_count_ = 0;
  // Board clock.
  std::int64_t boot_ns_ = 0;
  std::int64_t next_heartbeat_ns_ = 0;
  std::int64_t next_diag_ns_ = 0;
  std::int64_t now_ns_ = 0;
  guidance::Outputs last_{};
  bool ran_cycle_ = false;
};

}  // namespace lunar::board

#pragma once
/// The flight computer of an in-process run flown through the CAN protocol: the bridge's core on
/// one side, the board's firmware on the other, every frame encoded, E2E-protected, and decoded
/// on its way (no bus driver in between: the frames are handed across, in order). It shows what
/// the message set's quantisation does to a flight, in seconds instead of a VM's minutes, and
/// lets a test drop or corrupt frames deterministically.

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "lunar/bench/inprocess.hpp"
#include "lunar/board/board_firmware.hpp"
#include "lunar/bridge/bridge_core.hpp"
#include "lunar/hil/signals.hpp"

namespace lunar::hil::test {

class CanLoop final : public bench::FlightComputer {
 public:
  /// Decides a frame's fate on its way: return false to drop it; it may change the frame.
  /// to_board: the direction. Called for every frame.
  using Fault = std::function<bool(CanFrame& f, bool to_board, std::int64_t t_sim_ns)>;

  explicit CanLoop(const guidance::Config& flight, bool lockstep = true, WireFormat wire = WireFormat::kClassic)
      : bridge_(config(flight, lockstep, wire)), board_(flight, wire), wire_(wire) {
    board_.reset(now_ns_);
    exchange();
  }
  void set_fault(Fault f) { fault_ = std::move(f); }
  /// Decides whether a frame is held back, as by a controller that is bus-off or a receive
  /// thread that stalled: held frames cross in one burst, in order, just before the first frame
  /// of their direction that is not held; a board frame keeps the receive time it had when held
  /// (it waited in the bridge's socket). Called after the fault, for the frames it let through.
  using Hold = std::function<bool(const CanFrame& f, bool to_board, std::int64_t t_sim_ns)>;
  void set_hold(Hold h) { hold_ = std::move(h); }

  void handover(const guidance::Handover& h) override {
    bridge_.on_handover(h, now_ns_);
    exchange();
  }
  void enqueue(const guidance::OperatorCommand& c) override {
    bridge_.on_command(c, now_ns_);
    exchange();
  }
  guidance::Outputs step(std::int64_t t_ns, const guidance::Inputs& in) override {
    t_sim_ns_ = t_ns;
    if (!started_) {
      bridge_.on_start();
      started_ = true;
    }
    for (std::size_t i = 0; i < in.imu_count; ++i) {
      const guidance::ImuInput& s = in.imu[i];
      bridge::ImuIn m;
      m.t_ns = s.t_ns;
      m.dv_B_mps = {s.dv_B_mps.x(), s.dv_B_mps.y(), s.dv_B_mps.z()};
      m.dtheta_B_rad = {s.dtheta_B_rad.x(), s.dtheta_B_rad.y(), s.dtheta_B_rad.z()};
      m.status = s.status;
      bridge_.on_imu(m, now_ns_);
    }
    if (in.altimeter) {
      bridge_.on_altimeter(
          bridge::AltimeterIn{in.altimeter->t_ns, in.altimeter->range_m, in.altimeter->valid, in.altimeter->contact, 0},
          now_ns_);
    }
    if (in.velocimeter) {
      const Vec3& v = in.velocimeter->v_rel_B_mps;
      bridge_.on_velocimeter(
          bridge::VelocimeterIn{in.velocimeter->t_ns, {v.x(), v.y(), v.z()}, in.velocimeter->valid, 0xF}, now_ns_);
    }
    bridge::BoardCycle c;
    for (int round = 0; round < 2000; ++round) {
      exchange();
      while (bridge_.pop_cycle(c)) {
        if (c.t_ns == t_ns) {
          return outputs(c);
        }
      }
      now_ns_ += 10'000'000;  // nothing came: let the wall clock run (timeouts, repeats)
    }
    ++missed_;
    guidance::Outputs out;
    out.command.engine_on = false;
    return out;
  }

  const bridge::BridgeCore& bridge() const { return bridge_; }
  const board::BoardFirmware& board() const { return board_; }
  /// Cycles for which no output came back at all.
  std::uint64_t missed() const { return missed_; }
  /// Held board frames that were older than the bridge's frame lifetime when let through.
  std::uint64_t released_past_lifetime() const { return released_past_lifetime_; }
  /// Every frame either side sent was a frame of the wire format (8-byte classic or 12-byte FD).
  bool all_frames_of_the_wire_format() const { return wire_ok_; }

 private:
  static bridge::BridgeConfig config(const guidance::Config& flight, bool lockstep, WireFormat wire) {
    bridge::BridgeConfig c;
    c.rates = flight.rates;
    c.lockstep = lockstep;
    c.wire = wire;
    c.frame_lifetime_ns = kFrameLifetime_ns;
    c.cycle_timeout_ns = kCycleTimeout_ns;
    return c;
  }
  static guidance::Outputs outputs(const bridge::BoardCycle& c) {
    guidance::Outputs o;
    o.command.engine_on = c.engine_on;
    o.command.throttle = c.throttle;
    o.command.u_thrust_I = Vec3(c.u_thrust_I[0], c.u_thrust_I[1], c.u_thrust_I[2]);
    o.nav = c.nav;
    o.status = c.status;
    return o;
  }
  bool is_wire_frame(const CanFrame& f) const {
    return wire_ == WireFormat::kFd ? f.fd() && f.len == kFdFrameBytes && (f.flags & CanFrame::kBrs) != 0
                                    : !f.fd() && f.len == kFrameBytes;
  }
  /// One round: both sides tick, every queued frame crosses; the "wall" clock moves 0.1 ms.
  void exchange() {
    for (int i = 0; i < 50; ++i) {
      now_ns_ += 100'000;
      bridge_.tick(now_ns_);
      board_.tick(now_ns_);
      bool moved = false;
      CanFrame f;
      while (bridge_.pop_tx(f)) {
        moved = true;
        wire_ok_ = wire_ok_ && is_wire_frame(f);
        if (fault_ && !fault_(f, true, t_sim_ns_)) {
          continue;
        }
        if (hold_ && hold_(f, true, t_sim_ns_)) {
          held_to_board_.push_back(f);
          continue;
        }
        for (const CanFrame& h : held_to_board_) {
          board_.on_frame(h, now_ns_);
        }
        held_to_board_.clear();
        board_.on_frame(f, now_ns_);
      }
      while (board_.pop_tx(f)) {
        moved = true;
        wire_ok_ = wire_ok_ && is_wire_frame(f);
        if (fault_ && !fault_(f, false, t_sim_ns_)) {
          continue;
        }
        if (hold_ && hold_(f, false, t_sim_ns_)) {
          held_to_bridge_.push_back({f, now_ns_});
          continue;
        }
        for (const auto& [h, rx_ns] : held_to_bridge_) {
          released_past_lifetime_ += now_ns_ - rx_ns > kFrameLifetime_ns ? 1 : 0;
          bridge_.on_frame(h, rx_ns, now_ns_);
        }
        held_to_bridge_.clear();
        bridge_.on_frame(f, now_ns_, now_ns_);
      }
      if (!moved) {
        return;
      }
    }
  }

  /// The bridge's real-time limits (lunar-can-bridge --realtime), in lockstep too.
  static constexpr std::int64_t kFrameLifetime_ns = 100'000'000;
  static constexpr std::int64_t kCycleTimeout_ns = 500'000'000;

  bridge::BridgeCore bridge_;
  board::BoardFirmware board_;
  std::uint64_t released_past_lifetime_ = 0;
  WireFormat wire_;
  bool wire_ok_ = true;
  Fault fault_;
  Hold hold_;
  std::vector<CanFrame> held_to_board_;
  std::vector<std::pair<CanFrame, std::int64_t>> held_to_bridge_;
  std::int64_t now_ns_ = 1'700'000'000'000'000'000;
  std::int64_t t_sim_ns_ = 0;
  bool started_ = false;
  std::uint64_t missed_ = 0;
};

}  // namespace lunar::hil::test

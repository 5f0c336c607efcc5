#include "lunar/bridge/bridge_core.hpp"

#include <algorithm>
#include <cmath>

#include "lunar/common/time.hpp"

namespace lunar::bridge {
namespace {

using hil::MsgId;

constexpr std::uint32_t kValid = 1U;
constexpr std::uint32_t kSaturated = 2U;
constexpr std::uint32_t kStuck = 8U;
constexpr std::uint32_t kOutOfRange = 16U;

constexpr double kDvMax_mps = 32767 * hil::kImuDvLsb_mps;
constexpr double kDthetaMax_rad = 16383 * hil::kImuDthetaLsb_rad;

/// Bit of BoardCycle::have for each board output frame.
constexpr std::uint32_t output_bit(MsgId id) noexcept {
  switch (id) {
    case MsgId::kStatusPhase:
      return 1U << 0;
    case MsgId::kStatusTrajectory:
      return 1U << 1;
    case MsgId::kStatusSite:
      return 1U << 2;
    case MsgId::kStatusPrediction:
      return 1U << 3;
    case MsgId::kStatusSiteLatLon:
      return 1U << 4;
    case MsgId::kStatusAiding:
      return 1U << 5;
    case MsgId::kStatusRejects:
      return 1U << 6;
    case MsgId::kNavPositionXY:
      return 1U << 7;
    case MsgId::kNavPositionZ:
      return 1U << 8;
    case MsgId::kNavVelocity:
      return 1U << 9;
    case MsgId::kNavAttitude:
      return 1U << 10;
    case MsgId::kNavSigmaR:
      return 1U << 11;
    case MsgId::kNavSigmaV:
      return 1U << 12;
    case MsgId::kThrustDirection:
      return 1U << 13;
    case MsgId::kThrustCommand:
      return 1U << 14;
    default:
      return 0U;
  }
}

guidance::Phase phase_of(hil::PhaseCode p) noexcept {
  switch (p) {
    case hil::PhaseCode::kCoast:
      return guidance::Phase::kCoast;
    case hil::PhaseCode::kIgnitionWait:
      return guidance::Phase::kIgnitionWait;
    case hil::PhaseCode::kBraking:
      return guidance::Phase::kBraking;
    case hil::PhaseCode::kTerminal:
      return guidance::Phase::kTerminal;
    case hil::PhaseCode::kTouchdown:
      return guidance::Phase::kTouchdown;
    case hil::PhaseCode::kAbort:
      return guidance::Phase::kAbort;
    case hil::PhaseCode::kFault:
      return guidance::Phase::kFault;
  }
  return guidance::Phase::kFault;
}

/// v rounded to its LSB with the remainder carried: the value to send; residual updated.
/// Saturated (and true returned) beyond +-max, the excess not carried.
bool quantise_carry(double v, double lsb, double max, double& residual, double& out) noexcept {
  const double want = v + residual;
  double q = std::round(want / lsb) * lsb;
  bool saturated = false;
  if (q > max) {
    q = max;
    saturated = true;
  } else if (q < -max) {
    q = -max;
    saturated = true;
  }
  residual = saturated ? 0.0 : want - q;
  out = q;
  return saturated;
}

}  // namespace

const char* BridgeConfig::check() const noexcept {
  const auto grid_ok = [](std::int64_t p) { return p > 0 && p % 1000 == 0; };
  if (!grid_ok(rates.imu_period_ns) || !grid_ok(rates.altimeter_period_ns) || !grid_ok(rates.velocimeter_period_ns) ||
      !grid_ok(rates.guidance_period_ns)) {
    return "rates: every period must be a positive whole number of microseconds (the CAN time resolution)";
  }
  if (frame_lifetime_ns < 0) {
    return "frame_lifetime_ns: must be >= 0 (0: no limit)";
  }
  if (cycle_timeout_ns < 0) {
    return "cycle_timeout_ns: must be >= 0 (0: no limit)";
  }
  if (repeat_period_ns <= 0) {
    return "repeat_period_ns: must be > 0";
  }
  if (heartbeat_timeout_ns <= 0) {
    return "heartbeat_timeout_ns: must be > 0";
  }
  return nullptr;
}

BridgeCore::BridgeCore(const BridgeConfig& cfg) : cfg_(cfg), rx_(3, cfg.wire) {
  rx_.set_timeout(MsgId::kBoardHeartbeat, cfg_.heartbeat_timeout_ns);
}

template <class M>
void BridgeCore::send(const M& m) noexcept {
  hil::CanFrame f;
  hil::CodecError err;
  if (hil::encode(m, 0, f, &err) != hil::CodecStatus::kOk) {
    ++c_.encode_errors;
    last_encode_error_ = err;
    return;
  }
  const auto id = static_cast<MsgId>(f.id);
  hil::e2e_protect(cfg_.wire, id, tx_.next(id), f);
  txq_.push_back(f);
  ++c_.frames_to_board;
}

bool BridgeCore::pop_tx(hil::CanFrame& f) noexcept {
  if (txq_.empty()) {
    return false;
  }
  f = txq_.front();
  txq_.pop_front();
  return true;
}

bool BridgeCore::pop_cycle(BoardCycle& c) noexcept {
  if (out_.empty()) {
    return false;
  }
  c = out_.front();
  out_.pop_front();
  return true;
}

bool BridgeCore::board_alive(std::int64_t now_wall_ns) const noexcept {
  return board_seen_ && now_wall_ns - last_heartbeat_wall_ns_ <= cfg_.heartbeat_timeout_ns;
}

std::optional<std::int64_t> BridgeCore::waiting_for() const noexcept {
  if (waiting_) {
    return last_sent_ns_;
  }
  return std::nullopt;
}

void BridgeCore::on_handover(const guidance::Handover& h, std::int64_t now_wall_ns) noexcept {
  handover_ = h;
  ++handover_sequence_;
  handover_taken_ = false;
  next_handover_ns_ = now_wall_ns;  // at once (when the board is there)
}

void BridgeCore::on_command(const guidance::OperatorCommand& c, std::int64_t now_wall_ns) noexcept {
  commands_.push_back(PendingCommand{c, next_command_id_});
  next_command_id_ = static_cast<std::uint8_t>(next_command_id_ + 1);
  if (next_command_id_ == 0) {
    next_command_id_ = 1;
  }
  if (commands_.size() == 1) {
    next_command_ns_ = now_wall_ns;
    command_on_bus_ = false;
  }
}

void BridgeCore::on_imu(const ImuIn& s, std::int64_t /*now_wall_ns*/) noexcept {
  if (s.t_ns <= 0 || s.t_ns % cfg_.rates.imu_period_ns != 0) {
    ++c_.untimed_samples;
    return;
  }
  const std::uint8_t tag = hil::time_tag(s.t_ns, cfg_.rates.imu_period_ns);
  hil::ImuDeltaVelocity dv;
  dv.tag = tag;
  hil::ImuDeltaAngle da;
  da.tag = tag;
  bool saturated = (s.status & kSaturated) != 0U;
  const bool valid = (s.status & kValid) != 0U;
  for (std::size_t i = 0; i < 3; ++i) {
    if (valid) {
      saturated =
          quantise_carry(s.dv_B_mps[i], hil::kImuDvLsb_mps, kDvMax_mps, dv_residual_[i], dv.dv_B_mps[i]) || saturated;
      saturated = quantise_carry(s.dtheta_B_rad[i], hil::kImuDthetaLsb_rad, kDthetaMax_rad, dtheta_residual_[i],
                                 da.dtheta_B_rad[i]) ||
                  saturated;
    }
  }
  if (saturated && (s.status & kSaturated) == 0U) {
    ++c_.imu_saturated;
  }
  da.valid = valid;
  da.saturated = saturated;
  da.stuck = (s.status & kStuck) != 0U;
  send(dv);
  send(da);
  imu_done_ns_ = std::max(imu_done_ns_, s.t_ns);
}

void BridgeCore::on_altimeter(const AltimeterIn& s, std::int64_t /*now_wall_ns*/) noexcept {
  if (s.t_ns <= 0 || s.t_ns % cfg_.rates.altimeter_period_ns != 0) {
    ++c_.untimed_samples;
    return;
  }
  hil::Altimeter a;
  a.tag = hil::time_tag(s.t_ns, cfg_.rates.altimeter_period_ns);
  a.range_m = s.valid ? s.range_m : 0.0;
  a.valid = s.valid;
  a.contact = s.contact;
  a.out_of_range = (s.status & kOutOfRange) != 0U;
  send(a);
  newest_alt_ns_ = std::max(newest_alt_ns_, s.t_ns);
}

void BridgeCore::on_velocimeter(const VelocimeterIn& s, std::int64_t /*now_wall_ns*/) noexcept {
  if (s.t_ns <= 0 || s.t_ns % cfg_.rates.velocimeter_period_ns != 0) {
    ++c_.untimed_samples;
    return;
  }
  const std::uint8_t tag = hil::time_tag(s.t_ns, cfg_.rates.velocimeter_period_ns);
  hil::VelocimeterXY xy;
  xy.tag = tag;
  hil::VelocimeterZ z;
  z.tag = tag;
  if (s.valid) {
    xy.vx_B_mps = s.v_rel_B_mps[0];
    xy.vy_B_mps = s.v_rel_B_mps[1];
    z.vz_B_mps = s.v_rel_B_mps[2];
  }
  z.valid = s.valid;
  z.beam_valid_mask = static_cast<std::uint8_t>(s.beam_valid_mask & 0xFU);
  send(xy);
  send(z);
  newest_vel_ns_ = std::max(newest_vel_ns_, s.t_ns);
}

bool BridgeCore::gather_complete() const noexcept {
  const auto due = [](std::int64_t t, std::int64_t p) { return t > 0 && is_due(t, p); };
  const bool imu_ok = !due(t_g_, cfg_.rates.imu_period_ns) || imu_done_ns_ >= t_g_;
  if (!cfg_.lockstep) {
    return imu_ok || imu_done_ns_ > t_g_;
  }
  return imu_ok && (!due(t_g_, cfg_.rates.altimeter_period_ns) || newest_alt_ns_ >= t_g_) &&
         (!due(t_g_, cfg_.rates.velocimeter_period_ns) || newest_vel_ns_ >= t_g_);
}

void BridgeCore::send_cycle(std::int64_t now_wall_ns) noexcept {
  hil::CycleSync s;
  s.t_ns = t_g_;
  send(s);
  ++c_.cycles_sent;
  last_sent_ns_ = t_g_;
  sync_sent_wall_ns_ = now_wall_ns;
  const std::int64_t period = cfg_.rates.guidance_period_ns;
  if (cfg_.lockstep) {
    waiting_ = true;  // t_g_ advances when the outputs are in (the node's rule needs imu_done then)
  } else {
    t_g_ = std::max(t_g_ + period, (imu_done_ns_ / period + 1) * period);
  }
}

void BridgeCore::send_handover() noexcept {
  const guidance::Handover& h = *handover_;
  const auto entry = [&](hil::HandoverIndex i, double v) {
    hil::HandoverEntry e;
    e.index = i;
    e.sequence = handover_sequence_;
    e.value = v;
    send(e);
    ++c_.handovers_sent;
  };
  entry(hil::HandoverIndex::kRx, h.r_I_m.x());
  entry(hil::HandoverIndex::kRy, h.r_I_m.y());
  entry(hil::HandoverIndex::kRz, h.r_I_m.z());
  entry(hil::HandoverIndex::kVx, h.v_I_mps.x());
  entry(hil::HandoverIndex::kVy, h.v_I_mps.y());
  entry(hil::HandoverIndex::kVz, h.v_I_mps.z());
  entry(hil::HandoverIndex::kQw, h.q_IB.w());
  entry(hil::HandoverIndex::kQx, h.q_IB.x());
  entry(hil::HandoverIndex::kQy, h.q_IB.y());
  entry(hil::HandoverIndex::kQz, h.q_IB.z());
  auto k = static_cast<std::uint8_t>(hil::HandoverIndex::kCov0);
  for (std::size_t r = 0; r < 6; ++r) {
    for (std::size_t c = r; c < 6; ++c) {
      entry(static_cast<hil::HandoverIndex>(k++), h.cov_rv[r * 6 + c]);
    }
  }
  const auto a = static_cast<std::uint8_t>(hil::HandoverIndex::kSigmaAtt0);
  for (std::uint8_t i = 0; i < 3; ++i) {
    entry(static_cast<hil::HandoverIndex>(a + i), h.attitude_sigma_rad[i]);
  }
  entry(hil::HandoverIndex::kEpoch, static_cast<double>(h.t_ns) * 1e-9);
  entry(hil::HandoverIndex::kCommit, static_cast<double>(hil::HandoverIndex::kCommit));
}

void BridgeCore::send_command() noexcept {
  const PendingCommand& p = commands_.front();
  hil::BenchCommand b;
  b.command_id = p.id;
  b.t_exec_ns = p.c.t_ns;
  switch (p.c.type) {
    case OperatorCommandType::kArm:
      b.code = hil::BenchCommandCode::kArm;
      break;
    case OperatorCommandType::kDescend:
      b.code = hil::BenchCommandCode::kDescend;
      break;
    case OperatorCommandType::kAbort:
      b.code = hil::BenchCommandCode::kAbort;
      break;
    case OperatorCommandType::kRetarget: {
      b.code = hil::BenchCommandCode::kRetarget;
      hil::RetargetSite s;
      s.command_id_nibble = static_cast<std::uint8_t>(p.id & 0xFU);
      s.lat_deg = p.c.lat_deg;
      s.lon_deg = std::remainder(p.c.lon_deg, 360.0);  // the frame carries -180..180 (a scenario may say 0..360)
      send(s);
      ++c_.commands_sent;
      break;
    }
  }
  send(b);
  ++c_.commands_sent;
}

void BridgeCore::tick(std::int64_t now_wall_ns) noexcept {
  rx_.poll_timeouts(now_wall_ns);
  if (board_seen_ && !board_alive(now_wall_ns)) {
    if (!lost_counted_) {
      ++c_.board_lost;
      lost_counted_ = true;
    }
  }
  const bool board_there = board_alive(now_wall_ns);
  // The handover state, repeated until the board's heartbeat shows it taken.
  if (handover_ && !handover_taken_ && board_there && now_wall_ns >= next_handover_ns_) {
    send_handover();
    next_handover_ns_ = now_wall_ns + cfg_.repeat_period_ns;
  }
  // Commands, one at a time, each repeated until acknowledged.
  if (!commands_.empty() && board_there && now_wall_ns >= next_command_ns_) {
    send_command();
    command_on_bus_ = true;
    next_command_ns_ = now_wall_ns + cfg_.repeat_period_ns;
  }
  // Cycles: after START, once the board flies the handover and knows every command sent before START.
  if (!started_ || !handover_taken_ || (!commands_.empty() && last_sent_ns_ < 0)) {
    return;
  }
  if (waiting_) {
    if (cfg_.cycle_timeout_ns > 0 && now_wall_ns - sync_sent_wall_ns_ > cfg_.cycle_timeout_ns) {
      finish_cycle(true);
    } else {
      return;
    }
  }
  if (cfg_.lockstep) {
    if (gather_complete()) {
      send_cycle(now_wall_ns);
    }
    return;
  }
  // Real time: every cycle whose IMU sample came (or went past), without waiting for the board.
  while (gather_complete()) {
    send_cycle(now_wall_ns);  // advances t_g_ past the newest IMU sample
  }
}

void BridgeCore::finish_cycle(bool held) noexcept {
  BoardCycle c = held ? last_command_ : assembly_;
  c.t_ns = last_sent_ns_;
  c.held = held;
  if (held) {
    ++c_.cycles_held;
    c.have = 0;
  } else {
    if ((assembly_.have & kAllOutputs) != kAllOutputs) {
      ++c_.cycles_incomplete;
    }
    last_command_ = assembly_;
  }
  c.sync_sent_wall_ns = sync_sent_wall_ns_;
  out_.push_back(c);
  ++c_.cycles_published;
  last_published_ns_ = last_sent_ns_;
  assembling_ = false;
  if (cfg_.lockstep) {
    waiting_ = false;
    const std::int64_t period = cfg_.rates.guidance_period_ns;
    t_g_ = std::max(t_g_ + period, (imu_done_ns_ / period + 1) * period);
  }
}

std::uint32_t BridgeCore::unwrap(std::uint32_t prev, std::uint16_t now) const noexcept {
  const std::uint32_t base = prev & ~0xFFFFU;
  std::uint32_t v = base | now;
  if (v < prev) {
    v += 0x10000U;  // the 16-bit counter wrapped
  }
  return v;
}

void BridgeCore::on_frame(const hil::CanFrame& wire_frame, std::int64_t rx_wall_ns, std::int64_t now_wall_ns) noexcept {
  hil::CanFrame f;
  const hil::E2eResult r = rx_.receive(wire_frame, rx_wall_ns, f);
  if (!hil::usable(r)) {
    return;  // counted by the receiver (unknown ids, CRC, sequence, length)
  }
  if (cfg_.frame_lifetime_ns > 0 && now_wall_ns - rx_wall_ns > cfg_.frame_lifetime_ns) {
    ++c_.stale_dropped;
    return;
  }
  ++c_.frames_from_board;
  const auto id = static_cast<MsgId>(f.id);
  if (id == MsgId::kBoardHeartbeat) {
    hil::BoardHeartbeat h;
    if (hil::decode(f, h) != hil::CodecStatus::kOk) {
      ++c_.decode_errors;
      return;
    }
    board_seen_ = true;
    lost_counted_ = false;
    last_heartbeat_wall_ns_ = rx_wall_ns;
    board_state_ = h.state;
    board_handover_check_ = h.handover_check;
    const bool initialised = h.state == hil::BoardState::kReady || h.state == hil::BoardState::kRunning ||
                             h.state == hil::BoardState::kSafeMode;
    if (handover_ && initialised) {
      handover_taken_ = true;
    }
    if (command_on_bus_ && !commands_.empty() && h.last_command == (commands_.front().id & 0xFU)) {
      commands_.pop_front();
      command_on_bus_ = false;
      next_command_ns_ = now_wall_ns;  // the next one at once
    }
    return;
  }
  if (id == MsgId::kBoardDiag) {
    if (hil::decode(f, board_diag_) != hil::CodecStatus::kOk) {
      ++c_.decode_errors;
    }
    return;
  }
  on_board_output(f, rx_wall_ns);
}

void BridgeCore::on_board_output(const hil::CanFrame& f, std::int64_t rx_wall_ns) noexcept {
  const auto id = static_cast<MsgId>(f.id);
  const std::uint32_t bit = output_bit(id);
  if (bit == 0U || last_sent_ns_ < 0) {
    ++c_.late_dropped;  // not a cycle output, or none was asked for
    return;
  }
  const std::uint8_t tag = static_cast<std::uint8_t>(f.data[1] >> 4);
  const std::int64_t t = hil::time_from_tag(tag, cfg_.rates.guidance_period_ns, last_sent_ns_);
  if (t <= last_published_ns_ || t > last_sent_ns_) {
    ++c_.late_dropped;
    return;
  }
  if (!assembling_ || assembly_.t_ns != t) {
    if (assembling_ && assembly_.t_ns > t) {
      ++c_.late_dropped;  // a frame of an older cycle than the one being assembled
      return;
    }
    assembly_ = last_command_;  // values not received this cycle keep the last ones
    assembly_.t_ns = t;
    assembly_.have = 0;
    assembling_ = true;
  }
  BoardCycle& a = assembly_;
  bool ok = true;
  switch (id) {
    case MsgId::kStatusPhase: {
      hil::StatusPhase m;
      ok = hil::decode(f, m) == hil::CodecStatus::kOk;
      if (ok) {
        a.status.phase = phase_of(m.phase);
        a.status.armed = m.armed;
        a.status.descent_authorised = m.descent_authorised;
        a.status.safe_mode = m.safe_mode;
        a.nav.initialised = m.initialised;
        a.status.altitude_m = m.altitude_m;
        a.nav.altitude_m = m.altitude_m;
        a.status.speed_mps = m.speed_mps;
        a.status.message = guidance::phase_name(a.status.phase);
      }
      break;
    }
    case MsgId::kStatusTrajectory: {
      hil::StatusTrajectory m;
      ok = hil::decode(f, m) == hil::CodecStatus::kOk;
      if (ok) {
        a.status.alpha_deg = m.alpha_deg;
        a.status.thrust_to_mass_mps2 = m.thrust_to_mass_mps2;
        a.status.thrust_scale = m.thrust_scale;
      }
      break;
    }
    case MsgId::kStatusSite: {
      hil::StatusSite m;
      ok = hil::decode(f, m) == hil::CodecStatus::kOk;
      if (ok) {
        a.status.range_to_site_m = m.range_to_site_m;
        a.status.crossing_angle_deg = m.crossing_angle_deg;
      }
      break;
    }
    case MsgId::kStatusPrediction: {
      hil::StatusPrediction m;
      ok = hil::decode(f, m) == hil::CodecStatus::kOk;
      if (ok) {
        a.status.time_to_go_s = m.time_to_go_s;
        a.status.predicted_gate_altitude_m = m.predicted_gate_altitude_m;
        a.status.wait_range_m = m.wait_range_m;
      }
      break;
    }
    case MsgId::kStatusSiteLatLon: {
      hil::StatusSiteLatLon m;
      ok = hil::decode(f, m) == hil::CodecStatus::kOk;
      if (ok) {
        a.status.site_lat_deg = m.site_lat_deg;
        a.status.site_lon_deg = m.site_lon_deg;
      }
      break;
    }
    case MsgId::kStatusAiding: {
      hil::StatusAiding m;
      ok = hil::decode(f, m) == hil::CodecStatus::kOk;
      if (ok) {
        a.status.altimeter_updates = unwrap(a.status.altimeter_updates, m.altimeter_updates);
        a.status.velocimeter_updates = unwrap(a.status.velocimeter_updates, m.velocimeter_updates);
        a.status.rejected_innovations = unwrap(a.status.rejected_innovations, m.rejected_innovations);
      }
      break;
    }
    case MsgId::kStatusRejects: {
      hil::StatusRejects m;
      ok = hil::decode(f, m) == hil::CodecStatus::kOk;
      if (ok) {
        a.status.rejected_samples = unwrap(a.status.rejected_samples, m.rejected_samples);
        a.status.imu_gaps = unwrap(a.status.imu_gaps, m.imu_gaps);
        a.status.rejected_commands = unwrap(a.status.rejected_commands, m.rejected_commands);
      }
      break;
    }
    case MsgId::kNavPositionXY: {
      hil::NavPositionXY m;
      ok = hil::decode(f, m) == hil::CodecStatus::kOk;
      if (ok) {
        a.nav.r_I_m.x() = m.rx_I_m;
        a.nav.r_I_m.y() = m.ry_I_m;
      }
      break;
    }
    case MsgId::kNavPositionZ: {
      hil::NavPositionZ m;
      ok = hil::decode(f, m) == hil::CodecStatus::kOk;
      if (ok) {
        a.nav.r_I_m.z() = m.rz_I_m;
        a.nav.mass_kg = m.mass_kg;
        a.nav.initialised = m.initialised;
      }
      break;
    }
    case MsgId::kNavVelocity: {
      hil::NavVelocity m;
      ok = hil::decode(f, m) == hil::CodecStatus::kOk;
      if (ok) {
        a.nav.v_I_mps = Vec3(m.v_I_mps[0], m.v_I_mps[1], m.v_I_mps[2]);
      }
      break;
    }
    case MsgId::kNavAttitude: {
      hil::NavAttitude m;
      ok = hil::decode(f, m) == hil::CodecStatus::kOk;
      if (ok) {
        const double s2 = m.q_xyz[0] * m.q_xyz[0] + m.q_xyz[1] * m.q_xyz[1] + m.q_xyz[2] * m.q_xyz[2];
        a.nav.q_IB = Quat(std::sqrt(std::max(0.0, 1.0 - s2)), m.q_xyz[0], m.q_xyz[1], m.q_xyz[2]).normalized();
      }
      break;
    }
    case MsgId::kNavSigmaR:
    case MsgId::kNavSigmaV: {
      hil::NavSigmaR m;
      hil::NavSigmaV mv;
      const bool r = id == MsgId::kNavSigmaR;
      ok = (r ? hil::decode(f, m) : hil::decode(f, mv)) == hil::CodecStatus::kOk;
      if (ok) {
        const std::array<double, 3>& s = r ? m.sigma : mv.sigma;
        const std::size_t o = r ? 0 : 3;
        for (std::size_t i = 0; i < 3; ++i) {
          a.nav.cov_rv[(o + i) * 6 + o + i] = s[i] * s[i];
        }
      }
      break;
    }
    case MsgId::kThrustDirection: {
      hil::ThrustDirection m;
      ok = hil::decode(f, m) == hil::CodecStatus::kOk;
      if (ok) {
        const Vec3 u = Vec3(m.u_thrust_I[0], m.u_thrust_I[1], m.u_thrust_I[2]);
        const double n = u.norm();
        const Vec3 un = n > 0.0 ? Vec3(u / n) : Vec3(Vec3::UnitX());
        a.u_thrust_I = {un.x(), un.y(), un.z()};
      }
      break;
    }
    case MsgId::kThrustCommand: {
      hil::ThrustCommand m;
      ok = hil::decode(f, m) == hil::CodecStatus::kOk;
      if (ok) {
        a.engine_on = m.engine_on;
        a.throttle = m.throttle;
      }
      break;
    }
    default:
      break;
  }
  if (!ok) {
    ++c_.decode_errors;
    return;
  }
  a.have |= bit;
  a.rx_wall_ns = rx_wall_ns;
  // The thrust command and direction complete a cycle (status and navigation may be missing).
  constexpr std::uint32_t kThrustBits = output_bit(MsgId::kThrustDirection) | output_bit(MsgId::kThrustCommand);
  if ((a.have & kThrustBits) == kThrustBits) {
    if (cfg_.lockstep && !(waiting_ && t == last_sent_ns_)) {
      return;
    }
    const std::int64_t saved = last_sent_ns_;
    last_sent_ns_ = t;  // realtime: the cycle assembled may be older than the newest sent
    finish_cycle(false);
    last_sent_ns_ = saved;
    last_published_ns_ = t;
  }
}

}  // namespace lunar::bridge

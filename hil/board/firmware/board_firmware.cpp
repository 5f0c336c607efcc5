#include "lunar/board/board_firmware.hpp"

#include <algorithm>
#include <cmath>

namespace lunar::board {
namespace {

using hil::MsgId;

constexpr std::uint32_t kImuValid = 1U;
constexpr std::uint32_t kImuSaturated = 2U;
constexpr std::uint32_t kImuDropout = 4U;
constexpr std::uint32_t kImuStuck = 8U;

hil::PhaseCode phase_code(guidance::Phase p) noexcept {
  switch (p) {
    case guidance::Phase::kCoast:
      return hil::PhaseCode::kCoast;
    case guidance::Phase::kIgnitionWait:
      return hil::PhaseCode::kIgnitionWait;
    case guidance::Phase::kBraking:
      return hil::PhaseCode::kBraking;
    case guidance::Phase::kTerminal:
      return hil::PhaseCode::kTerminal;
    case guidance::Phase::kTouchdown:
      return hil::PhaseCode::kTouchdown;
    case guidance::Phase::kAbort:
      return hil::PhaseCode::kAbort;
    case guidance::Phase::kFault:
      return hil::PhaseCode::kFault;
  }
  return hil::PhaseCode::kFault;
}

/// A telemetry value held inside its signal's range (the status and navigation summary are
/// telemetry: a value beyond the range is sent as the range's end, and counted).
double within(double v, double lo, double hi, std::uint64_t& saturated) noexcept {
  if (!std::isfinite(v)) {
    ++saturated;
    return 0.0;
  }
  if (v < lo || v > hi) {
    ++saturated;
    return std::clamp(v, lo, hi);
  }
  return v;
}

}  // namespace

BoardFirmware::BoardFirmware(const guidance::Config& cfg, hil::WireFormat wire)
    : core_(cfg), rates_(cfg.rates), wire_(wire), rx_(3, wire) {
  // No receive timeouts on the board's clock: in lockstep the bench's time runs at its own pace,
  // so staleness is judged on the samples' times, by the guidance core's IMU watchdog.
  reset(0);
}

void BoardFirmware::reset(std::int64_t now_ns) noexcept {
  core_.reset(0);
  rx_.restart_sequences();
  pending_.imu_count = 0;
  pending_.altimeter.reset();
  pending_.velocimeter.reset();
  ref_ns_ = 0;
  last_imu_ns_ = -1;
  last_cycle_ns_ = -1;
  dv_half_.pending = false;
  vxy_half_.pending = false;
  site_pending_ = false;
  ho_have_ = 0;
  ho_assembling_ = false;
  ho_done_ = false;
  handover_check_ = 0;
  boot_ns_ = now_ns;
  now_ns_ = now_ns;
  next_heartbeat_ns_ = now_ns;
  next_diag_ns_ = now_ns;
  ran_cycle_ = false;
  last_ = guidance::Outputs{};
}

hil::BoardState BoardFirmware::state() const noexcept {
  if (core_.config_error() != nullptr) {
    return hil::BoardState::kConfigError;
  }
  if (!core_.initialised()) {
    return hil::BoardState::kWaitingHandover;
  }
  if (!ran_cycle_) {
    return hil::BoardState::kReady;
  }
  return last_.status.safe_mode ? hil::BoardState::kSafeMode : hil::BoardState::kRunning;
}

template <class M>
void BoardFirmware::send(const M& m) noexcept {
  if (tx_count_ == kTxQueueCapacity) {
    ++c_.tx_overflow;
    return;
  }
  hil::CanFrame f;
  if (hil::encode(m, 0, f) != hil::CodecStatus::kOk) {
    ++c_.encode_errors;
    return;
  }
  // The counter advances only for a frame that is sent.
  const auto id = static_cast<MsgId>(f.id);
  hil::e2e_protect(wire_, id, tx_.next(id), f);
  txq_[(tx_head_ + tx_count_) % kTxQueueCapacity] = f;
  ++tx_count_;
}

bool BoardFirmware::pop_tx(hil::CanFrame& f) noexcept {
  if (tx_count_ == 0) {
    return false;
  }
  f = txq_[tx_head_];
  tx_head_ = (tx_head_ + 1) % kTxQueueCapacity;
  --tx_count_;
  return true;
}

void BoardFirmware::tick(std::int64_t now_ns) noexcept {
  now_ns_ = now_ns;
  rx_.poll_timeouts(now_ns);
  if (now_ns >= next_heartbeat_ns_) {
    send_heartbeat();
    next_heartbeat_ns_ = now_ns + kHeartbeatPeriod_ns;
  }
  if (now_ns >= next_diag_ns_) {
    send_diag();
    next_diag_ns_ = now_ns + kDiagPeriod_ns;
  }
}

void BoardFirmware::send_heartbeat() noexcept {
  hil::BoardHeartbeat h;
  h.state = state();
  h.uptime_ms = static_cast<std::uint32_t>((now_ns_ - boot_ns_) / 1'000'000);
  h.handover_check = handover_check_;
  h.last_command = static_cast<std::uint8_t>(last_command_id_ & 0xFU);
  h.firmware_version = kFirmwareVersion;
  send(h);
}

void BoardFirmware::send_diag() noexcept {
  const hil::E2eCounters t = rx_.total();
  hil::BoardDiag d;
  d.rx_ok = static_cast<std::uint16_t>(t.ok + t.ok_some_lost);
  d.crc_errors = static_cast<std::uint16_t>(t.crc_error);
  d.sequence_errors = static_cast<std::uint16_t>(t.wrong_sequence + t.repeated);
  send(d);
}

void BoardFirmware::on_frame(const hil::CanFrame& wire_frame, std::int64_t now_ns) noexcept {
  now_ns_ = now_ns;
  hil::CanFrame f;
  const hil::E2eResult r = rx_.receive(wire_frame, now_ns, f);
  if (!hil::usable(r)) {
    return;  // counted by the receiver
  }
  const auto id = static_cast<MsgId>(f.id);
  const auto decoded = [&](auto& m) {
    if (hil::decode(f, m) != hil::CodecStatus::kOk) {
      ++c_.decode_errors;
      return false;
    }
    return true;
  };
  switch (id) {
    case MsgId::kCycleSync: {
      hil::CycleSync m;
      if (decoded(m)) {
        on_cycle(m.t_ns);
      }
      break;
    }
    case MsgId::kImuDeltaVelocity: {
      hil::ImuDeltaVelocity m;
      if (decoded(m) && dv_half_.hold(m.tag, m.dv_B_mps)) {
        ++c_.imu_incomplete;  // the previous one's delta-angle never came
      }
      break;
    }
    case MsgId::kImuDeltaAngle: {
      hil::ImuDeltaAngle m;
      if (!decoded(m)) {
        break;
      }
      if (!dv_half_.pair(m.tag)) {
        ++c_.imu_incomplete;  // its delta-velocity was lost
        break;
      }
      const std::int64_t t = hil::time_from_tag(m.tag, rates_.imu_period_ns, ref_ns_);
      if (t <= last_imu_ns_) {
        ++c_.stale_samples;
        break;
      }
      if (pending_.imu_count == guidance::kMaxImuPerCycle) {
        ++c_.overflow;
        break;
      }
      guidance::ImuInput s;
      s.t_ns = t;
      s.interval_ns = rates_.imu_period_ns;
      s.dv_B_mps = Vec3(dv_half_.value[0], dv_half_.value[1], dv_half_.value[2]);
      s.dtheta_B_rad = Vec3(m.dtheta_B_rad[0], m.dtheta_B_rad[1], m.dtheta_B_rad[2]);
      s.status = (m.valid ? kImuValid : kImuDropout) | (m.saturated ? kImuSaturated : 0U) | (m.stuck ? kImuStuck : 0U);
      pending_.imu[pending_.imu_count++] = s;
      last_imu_ns_ = t;
      ++c_.imu_samples;
      break;
    }
    case MsgId::kAltimeter: {
      hil::Altimeter m;
      if (decoded(m)) {
        const std::int64_t t = hil::time_from_tag(m.tag, rates_.altimeter_period_ns, ref_ns_);
        pending_.altimeter = guidance::AltimeterInput{t, m.range_m, m.valid, m.contact};
      }
      break;
    }
    case MsgId::kVelocimeterXY: {
      hil::VelocimeterXY m;
      if (decoded(m)) {
        vxy_half_.hold(m.tag, {m.vx_B_mps, m.vy_B_mps});  // an unpaired one before it is not used
      }
      break;
    }
    case MsgId::kVelocimeterZ: {
      hil::VelocimeterZ m;
      if (!decoded(m)) {
        break;
      }
      if (!vxy_half_.pair(m.tag)) {
        break;  // half a sample: not used
      }
      const std::int64_t t = hil::time_from_tag(m.tag, rates_.velocimeter_period_ns, ref_ns_);
      pending_.velocimeter =
          guidance::VelocimeterInput{t, Vec3(vxy_half_.value[0], vxy_half_.value[1], m.vz_B_mps), m.valid};
      break;
    }
    case MsgId::kRetargetSite: {
      hil::RetargetSite m;
      if (decoded(m)) {
        site_ = m;
        site_pending_ = true;
      }
      break;
    }
    case MsgId::kBenchCommand: {
      hil::BenchCommand m;
      if (decoded(m)) {
        on_command(m);
      }
      break;
    }
    case MsgId::kHandover: {
      hil::HandoverEntry m;
      if (decoded(m)) {
        on_handover_entry(m);
      }
      break;
    }
    default:
      break;  // the board's own outputs, or an id it does not use
  }
}

void BoardFirmware::on_command(const hil::BenchCommand& c) noexcept {
  if (command_seen_ && c.command_id == last_command_id_) {
    return;  // the bridge repeats a command until the heartbeat shows it taken
  }
  command_seen_ = true;
  last_command_id_ = c.command_id;
  take_command(c);
  send_heartbeat();  // at once: the acknowledgement
  next_heartbeat_ns_ = now_ns_ + kHeartbeatPeriod_ns;
}

void BoardFirmware::take_command(const hil::BenchCommand& c) noexcept {
  guidance::OperatorCommand oc;
  oc.t_ns = c.t_exec_ns;
  switch (c.code) {
    case hil::BenchCommandCode::kArm:
      oc.type = OperatorCommandType::kArm;
      break;
    case hil::BenchCommandCode::kDescend:
      oc.type = OperatorCommandType::kDescend;
      break;
    case hil::BenchCommandCode::kAbort:
      oc.type = OperatorCommandType::kAbort;
      break;
    case hil::BenchCommandCode::kRetarget:
      if (!site_pending_ || site_.command_id_nibble != (c.command_id & 0xFU)) {
        ++c_.commands_rejected;  // the site frame of this command never came
        return;
      }
      site_pending_ = false;
      oc.type = OperatorCommandType::kRetarget;
      oc.lat_deg = site_.lat_deg;
      oc.lon_deg = site_.lon_deg;
      break;
    case hil::BenchCommandCode::kReset:
      ++c_.resets;
      reset(now_ns_);
      return;
    case hil::BenchCommandCode::kNone:
    default:
      ++c_.commands_rejected;
      return;
  }
  if (core_.enqueue(oc)) {
    ++c_.commands;
  } else {
    ++c_.commands_rejected;
  }
}

void BoardFirmware::on_handover_entry(const hil::HandoverEntry& e) noexcept {
  const auto i = static_cast<std::uint8_t>(e.index);
  if (i >= hil::kHandoverEntries) {
    return;
  }
  if (ho_done_ && e.sequence == ho_sequence_) {
    return;  // the bridge repeats a state until the heartbeat shows it taken
  }
  if (!ho_assembling_ || e.sequence != ho_sequence_) {
    ho_assembling_ = true;
    ho_done_ = false;
    ho_sequence_ = e.sequence;
    ho_have_ = 0;
  }
  ho_values_[i] = e.value;
  ho_have_ |= (std::uint64_t{1} << i);
  if (e.index != hil::HandoverIndex::kCommit) {
    return;
  }
  constexpr std::uint64_t kAll = (std::uint64_t{1} << hil::kHandoverEntries) - 1;
  if (ho_have_ != kAll) {
    ho_have_ &= ~(std::uint64_t{1} << i);  // a commit before every entry: wait for the repeat
    return;
  }
  guidance::Handover h;
  const auto v = [&](hil::HandoverIndex k) { return ho_values_[static_cast<std::size_t>(k)]; };
  h.t_ns = static_cast<std::int64_t>(std::llround(v(hil::HandoverIndex::kEpoch) * 1e9));
  h.r_I_m = Vec3(v(hil::HandoverIndex::kRx), v(hil::HandoverIndex::kRy), v(hil::HandoverIndex::kRz));
  h.v_I_mps = Vec3(v(hil::HandoverIndex::kVx), v(hil::HandoverIndex::kVy), v(hil::HandoverIndex::kVz));
  h.q_IB = Quat(v(hil::HandoverIndex::kQw), v(hil::HandoverIndex::kQx), v(hil::HandoverIndex::kQy),
                v(hil::HandoverIndex::kQz));
  std::size_t k = static_cast<std::size_t>(hil::HandoverIndex::kCov0);
  for (std::size_t r = 0; r < 6; ++r) {
    for (std::size_t c = r; c < 6; ++c) {
      h.cov_rv[r * 6 + c] = ho_values_[k];
      h.cov_rv[c * 6 + r] = ho_values_[k];
      ++k;
    }
  }
  const std::size_t a = static_cast<std::size_t>(hil::HandoverIndex::kSigmaAtt0);
  h.attitude_sigma_rad = Vec3(ho_values_[a], ho_values_[a + 1], ho_values_[a + 2]);
  const guidance::HandoverCheck check = core_.handover(h);
  handover_check_ = static_cast<std::uint8_t>(check);
  ho_done_ = true;
  if (check == guidance::HandoverCheck::kAccepted) {
    ++c_.handovers_accepted;
  } else {
    ++c_.handovers_rejected;
  }
  send_heartbeat();  // at once: the bridge stops repeating the state
  next_heartbeat_ns_ = now_ns_ + kHeartbeatPeriod_ns;
}

void BoardFirmware::on_cycle(std::int64_t t_ns) noexcept {
  ref_ns_ = t_ns;
  if (t_ns <= last_cycle_ns_) {
    ++c_.stale_samples;  // a CycleSync replayed or out of order: no second cycle for a time
    return;
  }
  last_cycle_ns_ = t_ns;
  // The cycle takes the samples stamped <= t; later ones wait for the next cycle.
  cycle_in_.imu_count = 0;
  std::size_t keep = 0;
  for (std::size_t i = 0; i < pending_.imu_count; ++i) {
    if (pending_.imu[i].t_ns <= t_ns) {
      cycle_in_.imu[cycle_in_.imu_count++] = pending_.imu[i];
    } else {
      pending_.imu[keep++] = pending_.imu[i];
    }
  }
  pending_.imu_count = keep;
  cycle_in_.altimeter.reset();
  cycle_in_.velocimeter.reset();
  if (pending_.altimeter && pending_.altimeter->t_ns <= t_ns) {
    cycle_in_.altimeter = pending_.altimeter;
    pending_.altimeter.reset();
  }
  if (pending_.velocimeter && pending_.velocimeter->t_ns <= t_ns) {
    cycle_in_.velocimeter = pending_.velocimeter;
    pending_.velocimeter.reset();
  }
  if (!core_.initialised()) {
    ++c_.cycles_uninitialised;
  }
  last_ = core_.step(t_ns, cycle_in_);
  ran_cycle_ = ran_cycle_ || core_.initialised();
  ++c_.cycles;

  const std::uint8_t tag = hil::time_tag(t_ns, rates_.guidance_period_ns);
  const guidance::Status& s = last_.status;
  const guidance::Nav& n = last_.nav;
  std::uint64_t& sat = c_.telemetry_saturated;
  // Status and navigation first, the command last: the bridge publishes the cycle on it.
  hil::StatusPhase sp;
  sp.tag = tag;
  sp.phase = phase_code(s.phase);
  sp.armed = s.armed;
  sp.descent_authorised = s.descent_authorised;
  sp.safe_mode = s.safe_mode;
  sp.initialised = n.initialised;
  sp.altitude_m = within(s.altitude_m, -167000.0, 167000.0, sat);
  sp.speed_mps = within(s.speed_mps, 0.0, 3276.0, sat);
  send(sp);
  hil::StatusTrajectory st;
  st.tag = tag;
  st.alpha_deg = within(s.alpha_deg, -327.0, 327.0, sat);
  st.thrust_to_mass_mps2 = within(s.thrust_to_mass_mps2, 0.0, 65.5, sat);
  st.thrust_scale = within(s.thrust_scale, 0.0, 1.9999, sat);
  send(st);
  hil::StatusSite ss;
  ss.tag = tag;
  ss.range_to_site_m = within(s.range_to_site_m, 0.0, 16777000.0, sat);
  ss.crossing_angle_deg = within(s.crossing_angle_deg, -327.0, 327.0, sat);
  send(ss);
  hil::StatusPrediction pr;
  pr.tag = tag;
  pr.time_to_go_s = within(s.time_to_go_s, 0.0, 6553.0, sat);
  pr.predicted_gate_altitude_m = within(s.predicted_gate_altitude_m, -16383.0, 16383.0, sat);
  pr.wait_range_m = within(s.wait_range_m, 0.0, 6553000.0, sat);
  send(pr);
  hil::StatusSiteLatLon sl;
  sl.tag = tag;
  sl.site_lat_deg = within(s.site_lat_deg, -90.0, 90.0, sat);
  sl.site_lon_deg = within(std::remainder(s.site_lon_deg, 360.0), -180.0, 180.0, sat);
  send(sl);
  hil::StatusAiding ai;
  ai.tag = tag;
  ai.altimeter_updates = static_cast<std::uint16_t>(s.altimeter_updates);
  ai.velocimeter_updates = static_cast<std::uint16_t>(s.velocimeter_updates);
  ai.rejected_innovations = static_cast<std::uint16_t>(s.rejected_innovations);
  send(ai);
  hil::StatusRejects rj;
  rj.tag = tag;
  rj.rejected_samples = static_cast<std::uint16_t>(s.rejected_samples);
  rj.imu_gaps = static_cast<std::uint16_t>(s.imu_gaps);
  rj.rejected_commands = static_cast<std::uint16_t>(s.rejected_commands);
  send(rj);
  hil::NavPositionXY pxy;
  pxy.tag = tag;
  pxy.rx_I_m = within(n.r_I_m.x(), -2097000.0, 2097000.0, sat);
  pxy.ry_I_m = within(n.r_I_m.y(), -2097000.0, 2097000.0, sat);
  send(pxy);
  hil::NavPositionZ pz;
  pz.tag = tag;
  pz.rz_I_m = within(n.r_I_m.z(), -2097000.0, 2097000.0, sat);
  pz.mass_kg = within(n.mass_kg, 0.0, 6553.0, sat);
  pz.initialised = n.initialised;
  send(pz);
  hil::NavVelocity nv;
  nv.tag = tag;
  for (int i = 0; i < 3; ++i) {
    nv.v_I_mps[static_cast<std::size_t>(i)] = within(n.v_I_mps[i], -3276.0, 3276.0, sat);
  }
  send(nv);
  hil::NavAttitude na;
  na.tag = tag;
  const double sgn = n.q_IB.w() < 0.0 ? -1.0 : 1.0;  // q and -q: the same rotation, sent with w >= 0
  na.q_xyz = {sgn * n.q_IB.x(), sgn * n.q_IB.y(), sgn * n.q_IB.z()};
  send(na);
  hil::NavSigmaR sr;
  sr.tag = tag;
  hil::NavSigmaV sv;
  sv.tag = tag;
  for (std::size_t i = 0; i < 3; ++i) {
    sr.sigma[i] = within(std::sqrt(std::max(0.0, n.cov_rv[i * 6 + i])), 0.0, 6553.0, sat);
    sv.sigma[i] = within(std::sqrt(std::max(0.0, n.cov_rv[(i + 3) * 6 + i + 3])), 0.0, 65.0, sat);
  }
  send(sr);
  send(sv);
  hil::ThrustDirection td;
  td.tag = tag;
  td.u_thrust_I = {last_.command.u_thrust_I.x(), last_.command.u_thrust_I.y(), last_.command.u_thrust_I.z()};
  send(td);
  hil::ThrustCommand tc;
  tc.tag = tag;
  tc.engine_on = last_.command.engine_on;
  tc.throttle = last_.command.throttle;
  send(tc);
}

}  // namespace lunar::board

// The typed codec of the message set: encode<M>/decode<M> for every message struct of
// messages.hpp, written on the signal tables of signals.hpp, and the time tags.
//
// Each message is one pair of functions below, put(m, w) and get(r, m), naming each signal of its
// table and the field it carries. Physical values go through encode_physical/decode_physical
// (rounded to the nearest LSB, range-checked against the DBC's [min|max]); integer fields (tags,
// codes, flags, counts, and the times, whose raw value is whole microseconds) go through the raw
// path, range-checked the same way. The first failing signal stops the message: nothing is
// written to the frame (encode) or to the struct (decode), and the error names that signal.
#include <cmath>

#include "lunar/hil/e2e.hpp"
#include "lunar/hil/messages.hpp"
#include "lunar/hil/signals.hpp"

namespace lunar::hil {
namespace {

template <class M>
constexpr const MessageSpec& spec_of() {
  return *message_spec(kMessageIdOf<M>);
}

/// t_ns to whole microseconds, rounded to nearest (halves away from zero); no overflow.
constexpr std::int64_t ns_to_us(std::int64_t t_ns) {
  std::int64_t q = t_ns / 1000;
  const std::int64_t r = t_ns % 1000;
  if (r >= 500) {
    ++q;
  } else if (r <= -500) {
    --q;
  }
  return q;
}

/// Builds one frame's payload signal by signal; keeps the first error.
class Writer {
 public:
  explicit Writer(const MessageSpec& m) noexcept : m_(m) {}

  void physical(std::size_t i, double v) noexcept {
    std::uint64_t bits = 0;
    if (ok() && (status_ = encode_physical(m_.signals[i], v, bits, &error_)) == CodecStatus::kOk) {
      put_bits(m_.signals[i], bits, data_.data());
    }
  }
  void raw(std::size_t i, std::int64_t raw) noexcept {
    std::uint64_t bits = 0;
    if (ok() && (status_ = encode_raw(m_.signals[i], raw, bits, &error_)) == CodecStatus::kOk) {
      put_bits(m_.signals[i], bits, data_.data());
    }
  }
  void flag(std::size_t i, bool b) noexcept { raw(i, b ? 1 : 0); }
  bool ok() const noexcept { return status_ == CodecStatus::kOk; }

  CodecStatus finish(std::uint8_t counter, CanFrame& f, CodecError* err) noexcept {
    if (ok() && counter > 14) {
      const SignalSpec& c = m_.signals[kSigCounter];
      error_ = CodecError{c.name, static_cast<double>(counter), c.min, c.max};
      status_ = CodecStatus::kOutOfRange;
    }
    if (!ok()) {
      if (err != nullptr) {
        *err = error_;
      }
      return status_;
    }
    f = CanFrame{};
    f.id = static_cast<std::uint32_t>(m_.id);
    f.len = kFrameBytes;
    for (std::size_t i = 0; i < kFrameBytes; ++i) {
      f.data[i] = data_[i];
    }
    e2e_protect(m_.id, counter, f);
    return CodecStatus::kOk;
  }

 private:
  const MessageSpec& m_;
  std::array<std::uint8_t, kFrameBytes> data_{};
  CodecStatus status_ = CodecStatus::kOk;
  CodecError error_{};
};

/// Reads one frame's signals; keeps the first error (later reads then give 0).
class Reader {
 public:
  Reader(const MessageSpec& m, const CanFrame& f) noexcept : m_(m), f_(f) {
    if ((f.flags & CanFrame::kExtended) != 0 || f.id != static_cast<std::uint32_t>(m.id)) {
      status_ = CodecStatus::kWrongId;
    } else if ((f.flags & CanFrame::kFd) != 0 || f.len != kFrameBytes) {
      status_ = CodecStatus::kWrongLength;
    }
  }

  double physical(std::size_t i) noexcept {
    double v = 0.0;
    if (ok()) {
      status_ = decode_physical(m_.signals[i], get_bits(m_.signals[i], f_.data.data()), v, &error_);
    }
    return ok() ? v : 0.0;
  }
  std::int64_t raw(std::size_t i) noexcept {
    std::int64_t r = 0;
    if (ok()) {
      status_ = decode_raw(m_.signals[i], get_bits(m_.signals[i], f_.data.data()), r, &error_);
    }
    return ok() ? r : 0;
  }
  template <class T>
  T raw_as(std::size_t i) noexcept {
    return static_cast<T>(raw(i));  // in range of T: the signal's [min|max] fits it
  }
  bool flag(std::size_t i) noexcept { return raw(i) != 0; }
  bool ok() const noexcept { return status_ == CodecStatus::kOk; }

  CodecStatus finish(CodecError* err) const noexcept {
    if (!ok() && err != nullptr && (status_ == CodecStatus::kOutOfRange || status_ == CodecStatus::kNotFinite)) {
      *err = error_;
    }
    return status_;
  }

 private:
  const MessageSpec& m_;
  const CanFrame& f_;
  CodecStatus status_ = CodecStatus::kOk;
  CodecError error_{};
};

template <class E>
constexpr std::int64_t code(E e) {
  return static_cast<std::int64_t>(e);
}

// ----- One put/get pair per message ------------------------------------------------------------

void put(const CycleSync& m, Writer& w) {
  w.raw(CycleSyncSig::kTime, ns_to_us(m.t_ns));
}
void get(Reader& r, CycleSync& m) {
  m.t_ns = r.raw(CycleSyncSig::kTime) * 1000;
}

void put(const BenchCommand& m, Writer& w) {
  w.raw(BenchCommandSig::kCode, code(m.code));
  w.raw(BenchCommandSig::kCommandId, m.command_id);
  w.raw(BenchCommandSig::kExecTime, ns_to_us(m.t_exec_ns));
}
void get(Reader& r, BenchCommand& m) {
  m.code = r.raw_as<BenchCommandCode>(BenchCommandSig::kCode);
  m.command_id = r.raw_as<std::uint8_t>(BenchCommandSig::kCommandId);
  m.t_exec_ns = r.raw(BenchCommandSig::kExecTime) * 1000;
}

void put(const RetargetSite& m, Writer& w) {
  w.raw(RetargetSiteSig::kIdNibble, m.command_id_nibble);
  w.physical(RetargetSiteSig::kLat, m.lat_deg);
  w.physical(RetargetSiteSig::kLon, m.lon_deg);
}
void get(Reader& r, RetargetSite& m) {
  m.command_id_nibble = r.raw_as<std::uint8_t>(RetargetSiteSig::kIdNibble);
  m.lat_deg = r.physical(RetargetSiteSig::kLat);
  m.lon_deg = r.physical(RetargetSiteSig::kLon);
}

/// The three components of a vector at signals first, first + 1, first + 2.
void put3(const std::array<double, 3>& v, std::size_t first, Writer& w) {
  for (std::size_t k = 0; k < 3; ++k) {
    w.physical(first + k, v[k]);
  }
}
void get3(Reader& r, std::size_t first, std::array<double, 3>& v) {
  for (std::size_t k = 0; k < 3; ++k) {
    v[k] = r.physical(first + k);
  }
}

void put(const ImuDeltaVelocity& m, Writer& w) {
  w.raw(kSigTag, m.tag);
  put3(m.dv_B_mps, ImuDeltaVelocitySig::kX, w);
}
void get(Reader& r, ImuDeltaVelocity& m) {
  m.tag = r.raw_as<std::uint8_t>(kSigTag);
  get3(r, ImuDeltaVelocitySig::kX, m.dv_B_mps);
}

void put(const ImuDeltaAngle& m, Writer& w) {
  w.raw(kSigTag, m.tag);
  put3(m.dtheta_B_rad, ImuDeltaAngleSig::kX, w);
  w.flag(ImuDeltaAngleSig::kValid, m.valid);
  w.flag(ImuDeltaAngleSig::kSaturated, m.saturated);
  w.flag(ImuDeltaAngleSig::kStuck, m.stuck);
}
void get(Reader& r, ImuDeltaAngle& m) {
  m.tag = r.raw_as<std::uint8_t>(kSigTag);
  get3(r, ImuDeltaAngleSig::kX, m.dtheta_B_rad);
  m.valid = r.flag(ImuDeltaAngleSig::kValid);
  m.saturated = r.flag(ImuDeltaAngleSig::kSaturated);
  m.stuck = r.flag(ImuDeltaAngleSig::kStuck);
}

void put(const Altimeter& m, Writer& w) {
  w.raw(kSigTag, m.tag);
  w.physical(AltimeterSig::kRange, m.range_m);
  w.flag(AltimeterSig::kValid, m.valid);
  w.flag(AltimeterSig::kContact, m.contact);
  w.flag(AltimeterSig::kOutOfRange, m.out_of_range);
}
void get(Reader& r, Altimeter& m) {
  m.tag = r.raw_as<std::uint8_t>(kSigTag);
  m.range_m = r.physical(AltimeterSig::kRange);
  m.valid = r.flag(AltimeterSig::kValid);
  m.contact = r.flag(AltimeterSig::kContact);
  m.out_of_range = r.flag(AltimeterSig::kOutOfRange);
}

void put(const VelocimeterXY& m, Writer& w) {
  w.raw(kSigTag, m.tag);
  w.physical(VelocimeterXYSig::kX, m.vx_B_mps);
  w.physical(VelocimeterXYSig::kY, m.vy_B_mps);
}
void get(Reader& r, VelocimeterXY& m) {
  m.tag = r.raw_as<std::uint8_t>(kSigTag);
  m.vx_B_mps = r.physical(VelocimeterXYSig::kX);
  m.vy_B_mps = r.physical(VelocimeterXYSig::kY);
}

void put(const VelocimeterZ& m, Writer& w) {
  w.raw(kSigTag, m.tag);
  w.physical(VelocimeterZSig::kZ, m.vz_B_mps);
  w.flag(VelocimeterZSig::kValid, m.valid);
  w.raw(VelocimeterZSig::kBeamMask, m.beam_valid_mask);
}
void get(Reader& r, VelocimeterZ& m) {
  m.tag = r.raw_as<std::uint8_t>(kSigTag);
  m.vz_B_mps = r.physical(VelocimeterZSig::kZ);
  m.valid = r.flag(VelocimeterZSig::kValid);
  m.beam_valid_mask = r.raw_as<std::uint8_t>(VelocimeterZSig::kBeamMask);
}

void put(const HandoverEntry& m, Writer& w) {
  w.raw(HandoverSig::kIndex, code(m.index));  // fails beyond kCommit: the entry below is then skipped
  w.raw(HandoverSig::kSequence, m.sequence);
  if (w.ok()) {
    w.physical(HandoverSig::kEntry0 + static_cast<std::size_t>(m.index), m.value);
  }
}
void get(Reader& r, HandoverEntry& m) {
  const std::int64_t index = r.raw(HandoverSig::kIndex);
  m.index = static_cast<HandoverIndex>(index);
  m.sequence = r.raw_as<std::uint8_t>(HandoverSig::kSequence);
  if (r.ok()) {
    m.value = r.physical(HandoverSig::kEntry0 + static_cast<std::size_t>(index));
  }
}

void put(const ThrustCommand& m, Writer& w) {
  w.raw(kSigTag, m.tag);
  w.flag(ThrustCommandSig::kEngineOn, m.engine_on);
  w.physical(ThrustCommandSig::kThrottle, m.throttle);
}
void get(Reader& r, ThrustCommand& m) {
  m.tag = r.raw_as<std::uint8_t>(kSigTag);
  m.engine_on = r.flag(ThrustCommandSig::kEngineOn);
  m.throttle = r.physical(ThrustCommandSig::kThrottle);
}

void put(const ThrustDirection& m, Writer& w) {
  w.raw(kSigTag, m.tag);
  put3(m.u_thrust_I, ThrustDirectionSig::kX, w);
}
void get(Reader& r, ThrustDirection& m) {
  m.tag = r.raw_as<std::uint8_t>(kSigTag);
  get3(r, ThrustDirectionSig::kX, m.u_thrust_I);
}

void put(const BoardHeartbeat& m, Writer& w) {
  w.raw(BoardHeartbeatSig::kState, code(m.state));
  w.raw(BoardHeartbeatSig::kUptime, m.uptime_ms);
  w.raw(BoardHeartbeatSig::kHandoverCheck, m.handover_check);
  w.raw(BoardHeartbeatSig::kLastCommand, m.last_command);
  w.raw(BoardHeartbeatSig::kFirmware, m.firmware_version);
}
void get(Reader& r, BoardHeartbeat& m) {
  m.state = r.raw_as<BoardState>(BoardHeartbeatSig::kState);
  m.uptime_ms = r.raw_as<std::uint32_t>(BoardHeartbeatSig::kUptime);
  m.handover_check = r.raw_as<std::uint8_t>(BoardHeartbeatSig::kHandoverCheck);
  m.last_command = r.raw_as<std::uint8_t>(BoardHeartbeatSig::kLastCommand);
  m.firmware_version = r.raw_as<std::uint8_t>(BoardHeartbeatSig::kFirmware);
}

void put(const BoardDiag& m, Writer& w) {
  w.raw(BoardDiagSig::kRxOk, m.rx_ok);
  w.raw(BoardDiagSig::kCrcErrors, m.crc_errors);
  w.raw(BoardDiagSig::kSequenceErrors, m.sequence_errors);
}
void get(Reader& r, BoardDiag& m) {
  m.rx_ok = r.raw_as<std::uint16_t>(BoardDiagSig::kRxOk);
  m.crc_errors = r.raw_as<std::uint16_t>(BoardDiagSig::kCrcErrors);
  m.sequence_errors = r.raw_as<std::uint16_t>(BoardDiagSig::kSequenceErrors);
}

void put(const StatusPhase& m, Writer& w) {
  w.raw(kSigTag, m.tag);
  w.raw(StatusPhaseSig::kPhase, code(m.phase));
  w.flag(StatusPhaseSig::kArmed, m.armed);
  w.flag(StatusPhaseSig::kAuthorised, m.descent_authorised);
  w.flag(StatusPhaseSig::kSafeMode, m.safe_mode);
  w.flag(StatusPhaseSig::kInitialised, m.initialised);
  w.physical(StatusPhaseSig::kAltitude, m.altitude_m);
  w.physical(StatusPhaseSig::kSpeed, m.speed_mps);
}
void get(Reader& r, StatusPhase& m) {
  m.tag = r.raw_as<std::uint8_t>(kSigTag);
  m.phase = r.raw_as<PhaseCode>(StatusPhaseSig::kPhase);
  m.armed = r.flag(StatusPhaseSig::kArmed);
  m.descent_authorised = r.flag(StatusPhaseSig::kAuthorised);
  m.safe_mode = r.flag(StatusPhaseSig::kSafeMode);
  m.initialised = r.flag(StatusPhaseSig::kInitialised);
  m.altitude_m = r.physical(StatusPhaseSig::kAltitude);
  m.speed_mps = r.physical(StatusPhaseSig::kSpeed);
}

void put(const StatusTrajectory& m, Writer& w) {
  w.raw(kSigTag, m.tag);
  w.physical(StatusTrajectorySig::kAlpha, m.alpha_deg);
  w.physical(StatusTrajectorySig::kThrustToMass, m.thrust_to_mass_mps2);
  w.physical(StatusTrajectorySig::kThrustScale, m.thrust_scale);
}
void get(Reader& r, StatusTrajectory& m) {
  m.tag = r.raw_as<std::uint8_t>(kSigTag);
  m.alpha_deg = r.physical(StatusTrajectorySig::kAlpha);
  m.thrust_to_mass_mps2 = r.physical(StatusTrajectorySig::kThrustToMass);
  m.thrust_scale = r.physical(StatusTrajectorySig::kThrustScale);
}

void put(const StatusSite& m, Writer& w) {
  w.raw(kSigTag, m.tag);
  w.physical(StatusSiteSig::kRange, m.range_to_site_m);
  w.physical(StatusSiteSig::kCrossingAngle, m.crossing_angle_deg);
}
void get(Reader& r, StatusSite& m) {
  m.tag = r.raw_as<std::uint8_t>(kSigTag);
  m.range_to_site_m = r.physical(StatusSiteSig::kRange);
  m.crossing_angle_deg = r.physical(StatusSiteSig::kCrossingAngle);
}

void put(const StatusPrediction& m, Writer& w) {
  w.raw(kSigTag, m.tag);
  w.physical(StatusPredictionSig::kTimeToGo, m.time_to_go_s);
  w.physical(StatusPredictionSig::kGateAltitude, m.predicted_gate_altitude_m);
  w.physical(StatusPredictionSig::kWaitRange, m.wait_range_m);
}
void get(Reader& r, StatusPrediction& m) {
  m.tag = r.raw_as<std::uint8_t>(kSigTag);
  m.time_to_go_s = r.physical(StatusPredictionSig::kTimeToGo);
  m.predicted_gate_altitude_m = r.physical(StatusPredictionSig::kGateAltitude);
  m.wait_range_m = r.physical(StatusPredictionSig::kWaitRange);
}

void put(const StatusSiteLatLon& m, Writer& w) {
  w.raw(kSigTag, m.tag);
  w.physical(StatusSiteLatLonSig::kLat, m.site_lat_deg);
  w.physical(StatusSiteLatLonSig::kLon, m.site_lon_deg);
}
void get(Reader& r, StatusSiteLatLon& m) {
  m.tag = r.raw_as<std::uint8_t>(kSigTag);
  m.site_lat_deg = r.physical(StatusSiteLatLonSig::kLat);
  m.site_lon_deg = r.physical(StatusSiteLatLonSig::kLon);
}

void put(const StatusAiding& m, Writer& w) {
  w.raw(kSigTag, m.tag);
  w.raw(StatusAidingSig::kAltimeter, m.altimeter_updates);
  w.raw(StatusAidingSig::kVelocimeter, m.velocimeter_updates);
  w.raw(StatusAidingSig::kRejected, m.rejected_innovations);
}
void get(Reader& r, StatusAiding& m) {
  m.tag = r.raw_as<std::uint8_t>(kSigTag);
  m.altimeter_updates = r.raw_as<std::uint16_t>(StatusAidingSig::kAltimeter);
  m.velocimeter_updates = r.raw_as<std::uint16_t>(StatusAidingSig::kVelocimeter);
  m.rejected_innovations = r.raw_as<std::uint16_t>(StatusAidingSig::kRejected);
}

void put(const StatusRejects& m, Writer& w) {
  w.raw(kSigTag, m.tag);
  w.raw(StatusRejectsSig::kSamples, m.rejected_samples);
  w.raw(StatusRejectsSig::kImuGaps, m.imu_gaps);
  w.raw(StatusRejectsSig::kCommands, m.rejected_commands);
}
void get(Reader& r, StatusRejects& m) {
  m.tag = r.raw_as<std::uint8_t>(kSigTag);
  m.rejected_samples = r.raw_as<std::uint16_t>(StatusRejectsSig::kSamples);
  m.imu_gaps = r.raw_as<std::uint16_t>(StatusRejectsSig::kImuGaps);
  m.rejected_commands = r.raw_as<std::uint16_t>(StatusRejectsSig::kCommands);
}

void put(const NavPositionXY& m, Writer& w) {
  w.raw(kSigTag, m.tag);
  w.physical(NavPositionXYSig::kX, m.rx_I_m);
  w.physical(NavPositionXYSig::kY, m.ry_I_m);
}
void get(Reader& r, NavPositionXY& m) {
  m.tag = r.raw_as<std::uint8_t>(kSigTag);
  m.rx_I_m = r.physical(NavPositionXYSig::kX);
  m.ry_I_m = r.physical(NavPositionXYSig::kY);
}

void put(const NavPositionZ& m, Writer& w) {
  w.raw(kSigTag, m.tag);
  w.physical(NavPositionZSig::kZ, m.rz_I_m);
  w.physical(NavPositionZSig::kMass, m.mass_kg);
  w.flag(NavPositionZSig::kInitialised, m.initialised);
}
void get(Reader& r, NavPositionZ& m) {
  m.tag = r.raw_as<std::uint8_t>(kSigTag);
  m.rz_I_m = r.physical(NavPositionZSig::kZ);
  m.mass_kg = r.physical(NavPositionZSig::kMass);
  m.initialised = r.flag(NavPositionZSig::kInitialised);
}

void put(const NavVelocity& m, Writer& w) {
  w.raw(kSigTag, m.tag);
  put3(m.v_I_mps, NavVelocitySig::kX, w);
}
void get(Reader& r, NavVelocity& m) {
  m.tag = r.raw_as<std::uint8_t>(kSigTag);
  get3(r, NavVelocitySig::kX, m.v_I_mps);
}

// The caller sends q with w >= 0 (q and -q are the same rotation); only x, y, z cross the bus and
// the receiver rebuilds w = sqrt(1 - x^2 - y^2 - z^2). The codec checks each component against
// [-1, 1] only: the norm is the receiver's check.
void put(const NavAttitude& m, Writer& w) {
  w.raw(kSigTag, m.tag);
  put3(m.q_xyz, NavAttitudeSig::kX, w);
}
void get(Reader& r, NavAttitude& m) {
  m.tag = r.raw_as<std::uint8_t>(kSigTag);
  get3(r, NavAttitudeSig::kX, m.q_xyz);
}

// NavSigmaR and NavSigmaV: one layout, the table (names, scales) chosen by the struct's id.
void put(const NavSigma& m, Writer& w) {
  w.raw(kSigTag, m.tag);
  put3(m.sigma, NavSigmaSig::kX, w);
}
void get(Reader& r, NavSigma& m) {
  m.tag = r.raw_as<std::uint8_t>(kSigTag);
  get3(r, NavSigmaSig::kX, m.sigma);
}

}  // namespace

template <class M>
CodecStatus encode(const M& m, std::uint8_t counter, CanFrame& f, CodecError* err) noexcept {
  Writer w(spec_of<M>());
  put(m, w);
  return w.finish(counter, f, err);
}

template <class M>
CodecStatus decode(const CanFrame& f, M& m, CodecError* err) noexcept {
  Reader r(spec_of<M>(), f);
  M out{};
  if (r.ok()) {
    get(r, out);
  }
  if (r.ok()) {
    m = out;
  }
  return r.finish(err);
}

// NOLINTBEGIN(bugprone-macro-parentheses): M is a type, in template arguments and parameter
// types, where parentheses are not allowed
#define LUNAR_HIL_CODEC_INSTANTIATE(M)                                                     \
  template CodecStatus encode<M>(const M&, std::uint8_t, CanFrame&, CodecError*) noexcept; \
  template CodecStatus decode<M>(const CanFrame&, M&, CodecError*) noexcept;
// NOLINTEND(bugprone-macro-parentheses)

LUNAR_HIL_CODEC_INSTANTIATE(CycleSync)
LUNAR_HIL_CODEC_INSTANTIATE(BenchCommand)
LUNAR_HIL_CODEC_INSTANTIATE(RetargetSite)
LUNAR_HIL_CODEC_INSTANTIATE(ImuDeltaVelocity)
LUNAR_HIL_CODEC_INSTANTIATE(ImuDeltaAngle)
LUNAR_HIL_CODEC_INSTANTIATE(Altimeter)
LUNAR_HIL_CODEC_INSTANTIATE(VelocimeterXY)
LUNAR_HIL_CODEC_INSTANTIATE(VelocimeterZ)
LUNAR_HIL_CODEC_INSTANTIATE(HandoverEntry)
LUNAR_HIL_CODEC_INSTANTIATE(ThrustCommand)
LUNAR_HIL_CODEC_INSTANTIATE(ThrustDirection)
LUNAR_HIL_CODEC_INSTANTIATE(BoardHeartbeat)
LUNAR_HIL_CODEC_INSTANTIATE(BoardDiag)
LUNAR_HIL_CODEC_INSTANTIATE(StatusPhase)
LUNAR_HIL_CODEC_INSTANTIATE(StatusTrajectory)
LUNAR_HIL_CODEC_INSTANTIATE(StatusSite)
LUNAR_HIL_CODEC_INSTANTIATE(StatusPrediction)
LUNAR_HIL_CODEC_INSTANTIATE(StatusSiteLatLon)
LUNAR_HIL_CODEC_INSTANTIATE(StatusAiding)
LUNAR_HIL_CODEC_INSTANTIATE(StatusRejects)
LUNAR_HIL_CODEC_INSTANTIATE(NavPositionXY)
LUNAR_HIL_CODEC_INSTANTIATE(NavPositionZ)
LUNAR_HIL_CODEC_INSTANTIATE(NavVelocity)
LUNAR_HIL_CODEC_INSTANTIATE(NavAttitude)
LUNAR_HIL_CODEC_INSTANTIATE(NavSigmaR)
LUNAR_HIL_CODEC_INSTANTIATE(NavSigmaV)
#undef LUNAR_HIL_CODEC_INSTANTIATE

const char* codec_status_name(CodecStatus s) noexcept {
  switch (s) {
    case CodecStatus::kOk:
      return "ok";
    case CodecStatus::kWrongId:
      return "wrong id";
    case CodecStatus::kWrongLength:
      return "wrong length";
    case CodecStatus::kOutOfRange:
      return "out of range";
    case CodecStatus::kNotFinite:
      return "not finite";
  }
  return "?";
}

// ----- Time tags -----------------------------------------------------------------------------------

namespace {
/// Floor division and its non-negative remainder (period > 0).
constexpr std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  const std::int64_t q = a / b;
  return (a % b != 0 && a < 0) ? q - 1 : q;
}
}  // namespace

std::uint8_t time_tag(std::int64_t t_ns, std::int64_t period_ns) noexcept {
  if (period_ns <= 0) {
    return 0;
  }
  return static_cast<std::uint8_t>(static_cast<std::uint64_t>(floor_div(t_ns, period_ns)) & 0xF);
}

std::int64_t time_from_tag(std::uint8_t tag, std::int64_t period_ns, std::int64_t ref_ns) noexcept {
  if (period_ns <= 0) {
    return ref_ns;
  }
  // k0 = floor(ref / period); the candidates are the multiples k0 + d and k0 + d - 16, d the step
  // from k0's residue up to the tag; the nearer to ref wins, the earlier on a tie (samples precede
  // their reference). Near the ends of int64 a candidate that does not exist is skipped.
  const std::int64_t k0 = floor_div(ref_ns, period_ns);
  const std::int64_t d = (static_cast<std::int64_t>(tag & 0xF) - (k0 & 0xF) + 16) & 0xF;
  const auto multiple = [&](std::int64_t offset, std::int64_t& t) {
    std::int64_t k = 0;
    return !__builtin_add_overflow(k0, offset, &k) && !__builtin_mul_overflow(k, period_ns, &t);
  };
  const auto distance = [ref_ns](std::int64_t t) {
    return t >= ref_ns ? static_cast<std::uint64_t>(t) - static_cast<std::uint64_t>(ref_ns)
                       : static_cast<std::uint64_t>(ref_ns) - static_cast<std::uint64_t>(t);
  };
  std::int64_t later = 0;
  std::int64_t earlier = 0;
  const bool has_later = multiple(d, later);
  const bool has_earlier = multiple(d - 16, earlier);
  if (!has_earlier) {
    return has_later ? later : ref_ns;
  }
  if (!has_later) {
    return earlier;
  }
  return distance(later) < distance(earlier) ? later : earlier;
}

}  // namespace lunar::hil

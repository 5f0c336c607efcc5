#pragma once
/// The message set as signals: one constexpr table per message, in the order and with the names,
/// bit positions, scales and ranges of hil/dbc/lunar_hil.dbc (a test parses the DBC with a
/// third-party parser and compares it with these tables field by field). The typed codec
/// (encode<M>/decode<M> in messages.hpp) is written on top of the raw access declared here;
/// tools (candump decoding, telemetry) may use the tables directly. Pure: no allocation, no
/// exceptions, no I/O. Board-ready.
///
/// Conventions of every table: index 0 is `CRC` (0|8), index 1 `Counter` (8|4), index 2 the tag
/// nibble (12|4, named per message); the payload follows from index 3 in start-bit order.
/// Signals are Intel (little-endian): the start bit is the least significant bit, counted from
/// bit 0 of byte 0. A physical value is raw * scale + offset; float32 signals are the IEEE 754
/// single of the raw bits (scale 1, offset 0).

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "lunar/hil/can_frame.hpp"
#include "lunar/hil/messages.hpp"

namespace lunar::hil {

/// Signal is not multiplexed (SignalSpec::mux).
inline constexpr std::int16_t kNotMuxed = -1;
/// Signal is the message's multiplexer switch (DBC `M`).
inline constexpr std::int16_t kMultiplexor = -2;

/// One signal of the DBC.
struct SignalSpec {
  const char* name;        ///< DBC signal name
  std::uint8_t start_bit;  ///< Intel start bit: the least significant bit's position, 0..63
  std::uint8_t length;     ///< bits, 1..64
  bool is_signed;          ///< two's complement raw value (DBC `-`)
  double scale;            ///< physical value of one raw step (DBC factor)
  double offset;           ///< physical value of raw 0
  double min;              ///< smallest physical value the DBC allows
  double max;              ///< largest physical value the DBC allows
  bool is_float32;         ///< IEEE 754 single (DBC SIG_VALTYPE_ 1)
  std::int16_t mux;        ///< kNotMuxed, kMultiplexor, or the multiplexer value selecting it (DBC m<i>)
  const char* unit;        ///< DBC unit string
  bool spare;              ///< carries nothing: sent 0, ignored on receipt
};

/// One message of the DBC.
struct MessageSpec {
  MsgId id;
  const char* name;                     ///< DBC message name, as message_name()
  const char* transmitter;              ///< DBC node: "Bench" or "Board"
  std::uint16_t cycle_ms;               ///< GenMsgCycleTime [ms]; 0 for event-driven messages
  std::span<const SignalSpec> signals;  ///< in the DBC's order
};

/// Payload length of every frame of the set [bytes] (classic CAN).
inline constexpr std::uint8_t kFrameBytes = 8;
/// Index of the E2E CRC, the rolling counter and the tag nibble in every message's table.
inline constexpr std::size_t kSigCrc = 0;
inline constexpr std::size_t kSigCounter = 1;
inline constexpr std::size_t kSigTag = 2;

/// Builders of table entries (constexpr: the tables are compile-time constants).
namespace spec {
/// 2^n (n >= 0), exactly.
constexpr double pow2(int n) {
  double p = 1.0;
  for (int i = 0; i < n; ++i) {
    p *= 2.0;
  }
  return p;
}
/// Largest raw value of an unsigned field of len bits.
constexpr double umax(int len) {
  return pow2(len) - 1.0;
}
/// Largest raw value of a signed field of len bits (the range is symmetric: the most negative
/// two's complement value is outside it).
constexpr double smax(int len) {
  return pow2(len - 1) - 1.0;
}
/// The largest finite IEEE 754 single.
inline constexpr double kFloat32Max = static_cast<double>(std::numeric_limits<float>::max());

/// The E2E CRC, byte 0.
constexpr SignalSpec crc() {
  return {"CRC", 0, 8, false, 1.0, 0.0, 0.0, 255.0, false, kNotMuxed, "", false};
}
/// The E2E rolling counter, byte 1 bits 0..3 (0..14).
constexpr SignalSpec counter() {
  return {"Counter", 8, 4, false, 1.0, 0.0, 0.0, 14.0, false, kNotMuxed, "", false};
}
/// A time tag nibble (see messages.hpp): 0..15.
constexpr SignalSpec tag(const char* name) {
  return {name, 12, 4, false, 1.0, 0.0, 0.0, 15.0, false, kNotMuxed, "", false};
}
/// An unused tag nibble (sent 0).
constexpr SignalSpec spare_tag(const char* name) {
  return {name, 12, 4, false, 1.0, 0.0, 0.0, 15.0, false, kNotMuxed, "", true};
}
/// An enumerated code 0..max_code.
constexpr SignalSpec code(const char* name, std::uint8_t start, std::uint8_t len, int max_code) {
  return {name, start, len, false, 1.0, 0.0, 0.0, static_cast<double>(max_code), false, kNotMuxed, "", false};
}
/// One bit, 0 or 1.
constexpr SignalSpec flag(const char* name, std::uint8_t bit) {
  return {name, bit, 1, false, 1.0, 0.0, 0.0, 1.0, false, kNotMuxed, "", false};
}
/// Unsigned, over its whole raw range.
constexpr SignalSpec u(const char* name, std::uint8_t start, std::uint8_t len, double scale, const char* unit,
                       std::int16_t mux = kNotMuxed) {
  return {name, start, len, false, scale, 0.0, 0.0, umax(len) * scale, false, mux, unit, false};
}
/// Signed, over its symmetric raw range.
constexpr SignalSpec s(const char* name, std::uint8_t start, std::uint8_t len, double scale, const char* unit,
                       std::int16_t mux = kNotMuxed) {
  return {name, start, len, true, scale, 0.0, -smax(len) * scale, smax(len) * scale, false, mux, unit, false};
}
/// Signed, limited to a physical range narrower than its raw range.
constexpr SignalSpec s_in(const char* name, std::uint8_t start, std::uint8_t len, double scale, double lo, double hi,
                          const char* unit, std::int16_t mux = kNotMuxed) {
  return {name, start, len, true, scale, 0.0, lo, hi, false, mux, unit, false};
}
/// IEEE 754 single, 32 bits at start bit 24, selected by mux; min 0 (a variance, a sigma) or
/// -FLT_MAX.
constexpr SignalSpec f32(const char* name, std::int16_t mux, bool non_negative, const char* unit) {
  return {name, 24, 32, true, 1.0, 0.0, non_negative ? 0.0 : -kFloat32Max, kFloat32Max, true, mux, unit, false};
}
}  // namespace spec

// ----- One table per message (payload indices from 3, in start-bit order) ------------------------
// (The tables keep their table layout.)
// clang-format off

/// Indices of kCycleSyncSignals.
struct CycleSyncSig { enum : std::size_t { kTime = 3, kCount }; };
inline constexpr std::array<SignalSpec, CycleSyncSig::kCount> kCycleSyncSignals{{
    spec::crc(), spec::counter(), spec::spare_tag("SyncSpare"),
    spec::u("SyncTime", 16, 48, kTimeLsb_s, "s"),
}};

/// Indices of kBenchCommandSignals.
struct BenchCommandSig { enum : std::size_t { kCode = kSigTag, kCommandId = 3, kExecTime, kCount }; };
inline constexpr std::array<SignalSpec, BenchCommandSig::kCount> kBenchCommandSignals{{
    spec::crc(), spec::counter(), spec::code("CommandCode", 12, 4, 5),
    spec::u("CommandId", 16, 8, 1.0, ""),
    spec::u("CommandExecTime", 24, 40, kTimeLsb_s, "s"),
}};

/// Indices of kRetargetSiteSignals.
struct RetargetSiteSig { enum : std::size_t { kIdNibble = kSigTag, kLat = 3, kLon, kCount }; };
inline constexpr std::array<SignalSpec, RetargetSiteSig::kCount> kRetargetSiteSignals{{
    spec::crc(), spec::counter(), spec::tag("RetargetIdNibble"),
    spec::s_in("RetargetLat", 16, 24, kSiteLatLsb_deg, -90.0, 90.0, "deg"),
    spec::s_in("RetargetLon", 40, 24, kSiteLonLsb_deg, -180.0, 180.0, "deg"),
}};

/// Indices of kImuDeltaVelocitySignals.
struct ImuDeltaVelocitySig { enum : std::size_t { kX = 3, kY, kZ, kCount }; };
inline constexpr std::array<SignalSpec, ImuDeltaVelocitySig::kCount> kImuDeltaVelocitySignals{{
    spec::crc(), spec::counter(), spec::tag("ImuDvTag"),
    spec::s("ImuDvX", 16, 16, kImuDvLsb_mps, "m/s"),
    spec::s("ImuDvY", 32, 16, kImuDvLsb_mps, "m/s"),
    spec::s("ImuDvZ", 48, 16, kImuDvLsb_mps, "m/s"),
}};

/// Indices of kImuDeltaAngleSignals.
struct ImuDeltaAngleSig { enum : std::size_t { kX = 3, kY, kZ, kValid, kSaturated, kStuck, kCount }; };
inline constexpr std::array<SignalSpec, ImuDeltaAngleSig::kCount> kImuDeltaAngleSignals{{
    spec::crc(), spec::counter(), spec::tag("ImuDthetaTag"),
    spec::s("ImuDthetaX", 16, 15, kImuDthetaLsb_rad, "rad"),
    spec::s("ImuDthetaY", 31, 15, kImuDthetaLsb_rad, "rad"),
    spec::s("ImuDthetaZ", 46, 15, kImuDthetaLsb_rad, "rad"),
    spec::flag("ImuValid", 61),
    spec::flag("ImuSaturated", 62),
    spec::flag("ImuStuck", 63),
}};

/// Indices of kAltimeterSignals.
struct AltimeterSig { enum : std::size_t { kRange = 3, kValid, kContact, kOutOfRange, kCount }; };
inline constexpr std::array<SignalSpec, AltimeterSig::kCount> kAltimeterSignals{{
    spec::crc(), spec::counter(), spec::tag("AltTag"),
    // Offset -100 m: a noisy altimeter reads below zero on the ground (its noise is the sensor's).
    {"AltRange", 16, 24, false, kAltRangeLsb_m, kAltRangeOffset_m, kAltRangeOffset_m,
     spec::umax(24) * kAltRangeLsb_m + kAltRangeOffset_m, false, kNotMuxed, "m", false},
    spec::flag("AltValid", 40),
    spec::flag("AltContact", 41),
    spec::flag("AltOutOfRange", 42),
}};

/// Indices of kVelocimeterXYSignals.
struct VelocimeterXYSig { enum : std::size_t { kX = 3, kY, kCount }; };
inline constexpr std::array<SignalSpec, VelocimeterXYSig::kCount> kVelocimeterXYSignals{{
    spec::crc(), spec::counter(), spec::tag("VelXYTag"),
    spec::s("VelX", 16, 24, kVelLsb_mps, "m/s"),
    spec::s("VelY", 40, 24, kVelLsb_mps, "m/s"),
}};

/// Indices of kVelocimeterZSignals.
struct VelocimeterZSig { enum : std::size_t { kZ = 3, kValid, kBeamMask, kCount }; };
inline constexpr std::array<SignalSpec, VelocimeterZSig::kCount> kVelocimeterZSignals{{
    spec::crc(), spec::counter(), spec::tag("VelZTag"),
    spec::s("VelZ", 16, 24, kVelLsb_mps, "m/s"),
    spec::flag("VelValid", 40),
    spec::u("VelBeamValidMask", 41, 4, 1.0, ""),
}};

/// kHandover: the entry of index i is the signal at kEntry0 + i (multiplexed by HandoverIndex).
/// Indices of kHandoverSignals.
struct HandoverSig { enum : std::size_t { kIndex = 3, kSequence, kEntry0, kCount = kEntry0 + kHandoverEntries }; };
namespace spec {
/// Handover entries: r int32 x 1 mm, v int32 x 1 um/s, q int32 x 2^-30 in [-1, 1].
constexpr SignalSpec hr(const char* name, std::int16_t i) { return s(name, 24, 32, kHandoverRLsb_m, "m", i); }
constexpr SignalSpec hv(const char* name, std::int16_t i) { return s(name, 24, 32, kHandoverVLsb_mps, "m/s", i); }
constexpr SignalSpec hq(const char* name, std::int16_t i) { return s_in(name, 24, 32, kHandoverQLsb, -1.0, 1.0, "", i); }
}  // namespace spec
inline constexpr std::array<SignalSpec, HandoverSig::kCount> kHandoverSignals{{
    spec::crc(), spec::counter(), spec::spare_tag("HandoverSpare"),
    {"HandoverIndex", 16, 8, false, 1.0, 0.0, 0.0, 35.0, false, kMultiplexor, "", false},
    spec::u("HandoverSequence", 56, 8, 1.0, ""),
    spec::hr("HandoverRx", 0), spec::hr("HandoverRy", 1), spec::hr("HandoverRz", 2),
    spec::hv("HandoverVx", 3), spec::hv("HandoverVy", 4), spec::hv("HandoverVz", 5),
    spec::hq("HandoverQw", 6), spec::hq("HandoverQx", 7), spec::hq("HandoverQy", 8), spec::hq("HandoverQz", 9),
    // The upper triangle of the 6 x 6 covariance of [r, v], row by row: variances are >= 0.
    spec::f32("HandoverCov00", 10, true, "m^2"), spec::f32("HandoverCov01", 11, false, "m^2"),
    spec::f32("HandoverCov02", 12, false, "m^2"), spec::f32("HandoverCov03", 13, false, "m^2/s"),
    spec::f32("HandoverCov04", 14, false, "m^2/s"), spec::f32("HandoverCov05", 15, false, "m^2/s"),
    spec::f32("HandoverCov11", 16, true, "m^2"), spec::f32("HandoverCov12", 17, false, "m^2"),
    spec::f32("HandoverCov13", 18, false, "m^2/s"), spec::f32("HandoverCov14", 19, false, "m^2/s"),
    spec::f32("HandoverCov15", 20, false, "m^2/s"),
    spec::f32("HandoverCov22", 21, true, "m^2"), spec::f32("HandoverCov23", 22, false, "m^2/s"),
    spec::f32("HandoverCov24", 23, false, "m^2/s"), spec::f32("HandoverCov25", 24, false, "m^2/s"),
    spec::f32("HandoverCov33", 25, true, "m^2/s^2"), spec::f32("HandoverCov34", 26, false, "m^2/s^2"),
    spec::f32("HandoverCov35", 27, false, "m^2/s^2"),
    spec::f32("HandoverCov44", 28, true, "m^2/s^2"), spec::f32("HandoverCov45", 29, false, "m^2/s^2"),
    spec::f32("HandoverCov55", 30, true, "m^2/s^2"),
    spec::f32("HandoverSigmaAttX", 31, true, "rad"), spec::f32("HandoverSigmaAttY", 32, true, "rad"),
    spec::f32("HandoverSigmaAttZ", 33, true, "rad"),
    spec::s("HandoverEpoch", 24, 32, kHandoverEpochLsb_s, "s", 34),
    {"HandoverCommit", 24, 32, false, 1.0, 0.0, 35.0, 35.0, false, 35, "", false},
}};

/// Indices of kThrustCommandSignals.
struct ThrustCommandSig { enum : std::size_t { kEngineOn = 3, kThrottle, kCount }; };
inline constexpr std::array<SignalSpec, ThrustCommandSig::kCount> kThrustCommandSignals{{
    spec::crc(), spec::counter(), spec::tag("ThrustTag"),
    spec::flag("EngineOn", 16),
    spec::u("Throttle", 24, 16, kThrottleLsb, ""),
}};

/// Indices of kThrustDirectionSignals.
struct ThrustDirectionSig { enum : std::size_t { kX = 3, kY, kZ, kCount }; };
inline constexpr std::array<SignalSpec, ThrustDirectionSig::kCount> kThrustDirectionSignals{{
    spec::crc(), spec::counter(), spec::tag("ThrustDirTag"),
    spec::s_in("ThrustDirX", 16, 16, kDirectionLsb, -1.0, 1.0, ""),
    spec::s_in("ThrustDirY", 32, 16, kDirectionLsb, -1.0, 1.0, ""),
    spec::s_in("ThrustDirZ", 48, 16, kDirectionLsb, -1.0, 1.0, ""),
}};

/// Indices of kBoardHeartbeatSignals.
struct BoardHeartbeatSig {
  enum : std::size_t { kState = kSigTag, kUptime = 3, kHandoverCheck, kLastCommand, kFirmware, kCount };
};
inline constexpr std::array<SignalSpec, BoardHeartbeatSig::kCount> kBoardHeartbeatSignals{{
    spec::crc(), spec::counter(), spec::code("BoardState", 12, 4, 5),
    spec::u("BoardUptime", 16, 32, 1.0, "ms"),
    spec::code("HandoverCheck", 48, 4, 5),
    spec::u("LastCommandNibble", 52, 4, 1.0, ""),
    spec::u("FirmwareVersion", 56, 8, 1.0, ""),
}};

/// Indices of kBoardDiagSignals.
struct BoardDiagSig { enum : std::size_t { kRxOk = 3, kCrcErrors, kSequenceErrors, kCount }; };
inline constexpr std::array<SignalSpec, BoardDiagSig::kCount> kBoardDiagSignals{{
    spec::crc(), spec::counter(), spec::spare_tag("DiagSpare"),
    spec::u("DiagRxOk", 16, 16, 1.0, ""),
    spec::u("DiagCrcErrors", 32, 16, 1.0, ""),
    spec::u("DiagSequenceErrors", 48, 16, 1.0, ""),
}};

/// Indices of kStatusPhaseSignals.
struct StatusPhaseSig {
  enum : std::size_t { kPhase = 3, kArmed, kAuthorised, kSafeMode, kInitialised, kAltitude, kSpeed, kCount };
};
inline constexpr std::array<SignalSpec, StatusPhaseSig::kCount> kStatusPhaseSignals{{
    spec::crc(), spec::counter(), spec::tag("PhaseTag"),
    spec::code("Phase", 16, 4, 6),
    spec::flag("Armed", 20),
    spec::flag("DescentAuthorised", 21),
    spec::flag("SafeMode", 22),
    spec::flag("StatusNavInitialised", 23),
    spec::s("Altitude", 24, 24, 0.02, "m"),
    spec::u("Speed", 48, 16, 0.05, "m/s"),
}};

/// Indices of kStatusTrajectorySignals.
struct StatusTrajectorySig { enum : std::size_t { kAlpha = 3, kThrustToMass, kThrustScale, kCount }; };
inline constexpr std::array<SignalSpec, StatusTrajectorySig::kCount> kStatusTrajectorySignals{{
    spec::crc(), spec::counter(), spec::tag("TrajTag"),
    spec::s("Alpha", 16, 16, 0.01, "deg"),
    spec::u("ThrustToMass", 32, 16, 0.001, "m/s^2"),
    spec::u("ThrustScale", 48, 16, 1.0 / 32768.0, ""),
}};

/// Indices of kStatusSiteSignals.
struct StatusSiteSig { enum : std::size_t { kRange = 3, kCrossingAngle, kCount }; };
inline constexpr std::array<SignalSpec, StatusSiteSig::kCount> kStatusSiteSignals{{
    spec::crc(), spec::counter(), spec::tag("SiteTag"),
    spec::u("RangeToSite", 16, 24, 1.0, "m"),
    spec::s("CrossingAngle", 40, 16, 0.01, "deg"),
}};

/// Indices of kStatusPredictionSignals.
struct StatusPredictionSig { enum : std::size_t { kTimeToGo = 3, kGateAltitude, kWaitRange, kCount }; };
inline constexpr std::array<SignalSpec, StatusPredictionSig::kCount> kStatusPredictionSignals{{
    spec::crc(), spec::counter(), spec::tag("PredTag"),
    spec::u("TimeToGo", 16, 16, 0.1, "s"),
    spec::s("GateAltitude", 32, 16, 0.5, "m"),
    spec::u("WaitRange", 48, 16, 100.0, "m"),
}};

/// Indices of kStatusSiteLatLonSignals.
struct StatusSiteLatLonSig { enum : std::size_t { kLat = 3, kLon, kCount }; };
inline constexpr std::array<SignalSpec, StatusSiteLatLonSig::kCount> kStatusSiteLatLonSignals{{
    spec::crc(), spec::counter(), spec::tag("SiteLatLonTag"),
    spec::s_in("SiteLat", 16, 24, kSiteLatLsb_deg, -90.0, 90.0, "deg"),
    spec::s_in("SiteLon", 40, 24, kSiteLonLsb_deg, -180.0, 180.0, "deg"),
}};

/// Indices of kStatusAidingSignals.
struct StatusAidingSig { enum : std::size_t { kAltimeter = 3, kVelocimeter, kRejected, kCount }; };
inline constexpr std::array<SignalSpec, StatusAidingSig::kCount> kStatusAidingSignals{{
    spec::crc(), spec::counter(), spec::tag("AidingTag"),
    spec::u("AltimeterUpdates", 16, 16, 1.0, ""),
    spec::u("VelocimeterUpdates", 32, 16, 1.0, ""),
    spec::u("RejectedInnovations", 48, 16, 1.0, ""),
}};

/// Indices of kStatusRejectsSignals.
struct StatusRejectsSig { enum : std::size_t { kSamples = 3, kImuGaps, kCommands, kCount }; };
inline constexpr std::array<SignalSpec, StatusRejectsSig::kCount> kStatusRejectsSignals{{
    spec::crc(), spec::counter(), spec::tag("RejectsTag"),
    spec::u("RejectedSamples", 16, 16, 1.0, ""),
    spec::u("ImuGaps", 32, 16, 1.0, ""),
    spec::u("RejectedCommands", 48, 16, 1.0, ""),
}};

/// Indices of kNavPositionXYSignals.
struct NavPositionXYSig { enum : std::size_t { kX = 3, kY, kCount }; };
inline constexpr std::array<SignalSpec, NavPositionXYSig::kCount> kNavPositionXYSignals{{
    spec::crc(), spec::counter(), spec::tag("NavPosXYTag"),
    spec::s("NavRx", 16, 24, 0.25, "m"),
    spec::s("NavRy", 40, 24, 0.25, "m"),
}};

/// Indices of kNavPositionZSignals.
struct NavPositionZSig { enum : std::size_t { kZ = 3, kMass, kInitialised, kCount }; };
inline constexpr std::array<SignalSpec, NavPositionZSig::kCount> kNavPositionZSignals{{
    spec::crc(), spec::counter(), spec::tag("NavPosZTag"),
    spec::s("NavRz", 16, 24, 0.25, "m"),
    spec::u("NavMass", 40, 16, 0.1, "kg"),
    spec::flag("NavInitialised", 56),
}};

/// Indices of kNavVelocitySignals.
struct NavVelocitySig { enum : std::size_t { kX = 3, kY, kZ, kCount }; };
inline constexpr std::array<SignalSpec, NavVelocitySig::kCount> kNavVelocitySignals{{
    spec::crc(), spec::counter(), spec::tag("NavVelTag"),
    spec::s("NavVx", 16, 16, 0.1, "m/s"),
    spec::s("NavVy", 32, 16, 0.1, "m/s"),
    spec::s("NavVz", 48, 16, 0.1, "m/s"),
}};

/// Indices of kNavAttitudeSignals.
struct NavAttitudeSig { enum : std::size_t { kX = 3, kY, kZ, kCount }; };
inline constexpr std::array<SignalSpec, NavAttitudeSig::kCount> kNavAttitudeSignals{{
    spec::crc(), spec::counter(), spec::tag("NavAttTag"),
    spec::s_in("NavQx", 16, 16, kDirectionLsb, -1.0, 1.0, ""),
    spec::s_in("NavQy", 32, 16, kDirectionLsb, -1.0, 1.0, ""),
    spec::s_in("NavQz", 48, 16, kDirectionLsb, -1.0, 1.0, ""),
}};

/// Indices of kNavSigmaRSignals and kNavSigmaVSignals (one layout, their own names and scales).
struct NavSigmaSig { enum : std::size_t { kX = 3, kY, kZ, kCount }; };
inline constexpr std::array<SignalSpec, NavSigmaSig::kCount> kNavSigmaRSignals{{
    spec::crc(), spec::counter(), spec::tag("NavSigmaRTag"),
    spec::u("NavSigmaRx", 16, 16, 0.1, "m"),
    spec::u("NavSigmaRy", 32, 16, 0.1, "m"),
    spec::u("NavSigmaRz", 48, 16, 0.1, "m"),
}};
inline constexpr std::array<SignalSpec, NavSigmaSig::kCount> kNavSigmaVSignals{{
    spec::crc(), spec::counter(), spec::tag("NavSigmaVTag"),
    spec::u("NavSigmaVx", 16, 16, 0.001, "m/s"),
    spec::u("NavSigmaVy", 32, 16, 0.001, "m/s"),
    spec::u("NavSigmaVz", 48, 16, 0.001, "m/s"),
}};

/// Every message, in MsgId declaration order (the order of kAllMessages).
inline constexpr std::array<MessageSpec, kMessageCount> kMessageSpecs{{
    {MsgId::kCycleSync, "CycleSync", "Bench", 20, kCycleSyncSignals},
    {MsgId::kBenchCommand, "BenchCommand", "Bench", 0, kBenchCommandSignals},
    {MsgId::kRetargetSite, "RetargetSite", "Bench", 0, kRetargetSiteSignals},
    {MsgId::kImuDeltaVelocity, "ImuDeltaVelocity", "Bench", 5, kImuDeltaVelocitySignals},
    {MsgId::kImuDeltaAngle, "ImuDeltaAngle", "Bench", 5, kImuDeltaAngleSignals},
    {MsgId::kAltimeter, "Altimeter", "Bench", 50, kAltimeterSignals},
    {MsgId::kVelocimeterXY, "VelocimeterXY", "Bench", 50, kVelocimeterXYSignals},
    {MsgId::kVelocimeterZ, "VelocimeterZ", "Bench", 50, kVelocimeterZSignals},
    {MsgId::kHandover, "Handover", "Bench", 0, kHandoverSignals},
    {MsgId::kThrustCommand, "ThrustCommand", "Board", 20, kThrustCommandSignals},
    {MsgId::kThrustDirection, "ThrustDirection", "Board", 20, kThrustDirectionSignals},
    {MsgId::kBoardHeartbeat, "BoardHeartbeat", "Board", 100, kBoardHeartbeatSignals},
    {MsgId::kBoardDiag, "BoardDiag", "Board", 1000, kBoardDiagSignals},
    {MsgId::kStatusPhase, "StatusPhase", "Board", 20, kStatusPhaseSignals},
    {MsgId::kStatusTrajectory, "StatusTrajectory", "Board", 20, kStatusTrajectorySignals},
    {MsgId::kStatusSite, "StatusSite", "Board", 20, kStatusSiteSignals},
    {MsgId::kStatusPrediction, "StatusPrediction", "Board", 20, kStatusPredictionSignals},
    {MsgId::kStatusSiteLatLon, "StatusSiteLatLon", "Board", 20, kStatusSiteLatLonSignals},
    {MsgId::kStatusAiding, "StatusAiding", "Board", 20, kStatusAidingSignals},
    {MsgId::kStatusRejects, "StatusRejects", "Board", 20, kStatusRejectsSignals},
    {MsgId::kNavPositionXY, "NavPositionXY", "Board", 20, kNavPositionXYSignals},
    {MsgId::kNavPositionZ, "NavPositionZ", "Board", 20, kNavPositionZSignals},
    {MsgId::kNavVelocity, "NavVelocity", "Board", 20, kNavVelocitySignals},
    {MsgId::kNavAttitude, "NavAttitude", "Board", 20, kNavAttitudeSignals},
    {MsgId::kNavSigmaR, "NavSigmaR", "Board", 20, kNavSigmaRSignals},
    {MsgId::kNavSigmaV, "NavSigmaV", "Board", 20, kNavSigmaVSignals},
}};

/// Position of a CAN id in kMessageSpecs (and kAllMessages); -1 when not in the set.
constexpr int message_index(std::uint32_t can_id) noexcept {
  switch (can_id) {
    case 0x010: return 0;
    case 0x030: return 1;
    case 0x031: return 2;
    case 0x040: return 3;
    case 0x041: return 4;
    case 0x050: return 5;
    case 0x051: return 6;
    case 0x052: return 7;
    case 0x060: return 8;
    case 0x020: return 9;
    case 0x021: return 10;
    case 0x100: return 11;
    case 0x101: return 12;
    case 0x110: return 13;
    case 0x111: return 14;
    case 0x112: return 15;
    case 0x113: return 16;
    case 0x114: return 17;
    case 0x115: return 18;
    case 0x116: return 19;
    case 0x120: return 20;
    case 0x121: return 21;
    case 0x122: return 22;
    case 0x123: return 23;
    case 0x124: return 24;
    case 0x125: return 25;
    default: return -1;
  }
}

// clang-format on

/// The table of message id; nullptr when not in the set.
constexpr const MessageSpec* message_spec(MsgId id) noexcept {
  const int i = message_index(static_cast<std::uint32_t>(id));
  return i < 0 ? nullptr : &kMessageSpecs[static_cast<std::size_t>(i)];
}

/// The message id of each message struct: kMessageIdOf<ImuDeltaVelocity> is kImuDeltaVelocity.
template <class M>
struct MessageTraits;
// clang-format off
template <> struct MessageTraits<CycleSync> { static constexpr MsgId kId = MsgId::kCycleSync; };
template <> struct MessageTraits<BenchCommand> { static constexpr MsgId kId = MsgId::kBenchCommand; };
template <> struct MessageTraits<RetargetSite> { static constexpr MsgId kId = MsgId::kRetargetSite; };
template <> struct MessageTraits<ImuDeltaVelocity> { static constexpr MsgId kId = MsgId::kImuDeltaVelocity; };
template <> struct MessageTraits<ImuDeltaAngle> { static constexpr MsgId kId = MsgId::kImuDeltaAngle; };
template <> struct MessageTraits<Altimeter> { static constexpr MsgId kId = MsgId::kAltimeter; };
template <> struct MessageTraits<VelocimeterXY> { static constexpr MsgId kId = MsgId::kVelocimeterXY; };
template <> struct MessageTraits<VelocimeterZ> { static constexpr MsgId kId = MsgId::kVelocimeterZ; };
template <> struct MessageTraits<HandoverEntry> { static constexpr MsgId kId = MsgId::kHandover; };
template <> struct MessageTraits<ThrustCommand> { static constexpr MsgId kId = MsgId::kThrustCommand; };
template <> struct MessageTraits<ThrustDirection> { static constexpr MsgId kId = MsgId::kThrustDirection; };
template <> struct MessageTraits<BoardHeartbeat> { static constexpr MsgId kId = MsgId::kBoardHeartbeat; };
template <> struct MessageTraits<BoardDiag> { static constexpr MsgId kId = MsgId::kBoardDiag; };
template <> struct MessageTraits<StatusPhase> { static constexpr MsgId kId = MsgId::kStatusPhase; };
template <> struct MessageTraits<StatusTrajectory> { static constexpr MsgId kId = MsgId::kStatusTrajectory; };
template <> struct MessageTraits<StatusSite> { static constexpr MsgId kId = MsgId::kStatusSite; };
template <> struct MessageTraits<StatusPrediction> { static constexpr MsgId kId = MsgId::kStatusPrediction; };
template <> struct MessageTraits<StatusSiteLatLon> { static constexpr MsgId kId = MsgId::kStatusSiteLatLon; };
template <> struct MessageTraits<StatusAiding> { static constexpr MsgId kId = MsgId::kStatusAiding; };
template <> struct MessageTraits<StatusRejects> { static constexpr MsgId kId = MsgId::kStatusRejects; };
template <> struct MessageTraits<NavPositionXY> { static constexpr MsgId kId = MsgId::kNavPositionXY; };
template <> struct MessageTraits<NavPositionZ> { static constexpr MsgId kId = MsgId::kNavPositionZ; };
template <> struct MessageTraits<NavVelocity> { static constexpr MsgId kId = MsgId::kNavVelocity; };
template <> struct MessageTraits<NavAttitude> { static constexpr MsgId kId = MsgId::kNavAttitude; };
template <> struct MessageTraits<NavSigmaR> { static constexpr MsgId kId = MsgId::kNavSigmaR; };
template <> struct MessageTraits<NavSigmaV> { static constexpr MsgId kId = MsgId::kNavSigmaV; };
// clang-format on
template <class M>
inline constexpr MsgId kMessageIdOf = MessageTraits<M>::kId;

/// A signal of the CAN FD variant (e2e.hpp, hil/dbc/lunar_hil_fd.dbc), from the classic table's
/// entry `index`: kSigCrc becomes the CRC-16 at bits 0..15; every other signal sits 8 bits later.
/// (Raw access below is on classic payloads: an FD frame's signals are read from classic_frame_of.)
constexpr SignalSpec fd_signal(const SignalSpec& s, std::size_t index) noexcept {
  SignalSpec f = s;
  if (index == kSigCrc) {
    f.length = 16;
    f.max = 65535.0;
  } else {
    f.start_bit = static_cast<std::uint8_t>(s.start_bit + 8);
  }
  return f;
}

/// The signal of a message by DBC name; nullptr when it has none of that name.
const SignalSpec* find_signal(const MessageSpec& m, const char* name) noexcept;

// ----- Raw access (Intel order) ------------------------------------------------------------------

/// The raw bits of s in an 8-byte payload, right-aligned (not sign-extended).
std::uint64_t get_bits(const SignalSpec& s, const std::uint8_t* data) noexcept;
/// Writes the low s.length bits of bits into s's place in an 8-byte payload (other bits kept).
void put_bits(const SignalSpec& s, std::uint64_t bits, std::uint8_t* data) noexcept;
/// The raw value of bits: sign-extended when s is signed.
std::int64_t raw_value(const SignalSpec& s, std::uint64_t bits) noexcept;

/// Smallest and largest raw value of s's [min|max] (integer signals).
std::int64_t raw_min(const SignalSpec& s) noexcept;
std::int64_t raw_max(const SignalSpec& s) noexcept;

/// Encodes a physical value: rounds (v - offset) / scale to the nearest integer (float32: to the
/// nearest single) and checks it against [min|max] in raw steps, so a value up to half a step
/// beyond a bound rounds onto the bound. kNotFinite for NaN or infinity, kOutOfRange beyond a
/// bound (err names the signal and the bound); bits untouched on failure.
CodecStatus encode_physical(const SignalSpec& s, double v, std::uint64_t& bits, CodecError* err) noexcept;
/// Encodes a raw integer value (tags, codes, flags, counts, times in their LSB), checked against
/// the raw range of [min|max].
CodecStatus encode_raw(const SignalSpec& s, std::int64_t raw, std::uint64_t& bits, CodecError* err) noexcept;
/// Decodes raw bits to a physical value, rejecting (kOutOfRange) a raw value outside [min|max]
/// (float32: also NaN and infinity).
CodecStatus decode_physical(const SignalSpec& s, std::uint64_t bits, double& v, CodecError* err) noexcept;
/// Decodes raw bits to the raw integer value, rejecting one outside [min|max].
CodecStatus decode_raw(const SignalSpec& s, std::uint64_t bits, std::int64_t& raw, CodecError* err) noexcept;

}  // namespace lunar::hil

#pragma once
/// The bench's CAN message set in physical units: the contract between lunar-can-bridge and a
/// guidance board (hil/dbc/lunar_hil.dbc is the same set as real CAN tools read it; a test keeps
/// the two equal). Classic CAN, 8-byte frames, 11-bit ids, little-endian (Intel) signals.
///
/// Every frame carries an E2E header in the manner of AUTOSAR E2E profile 11 (DataIDMode BOTH):
///   byte 0      CRC-8 SAE J1850 (poly 0x1D, init 0xFF, xor-out 0xFF) over the two bytes of the
///               message's data id (low byte first) and bytes 1..7 of the frame
///   byte 1 bits 0..3  rolling counter 0..14 (15 is never sent)
///   byte 1 bits 4..7  the message's "tag" nibble (application data, see each message)
/// leaving bytes 2..7 (48 bits, DBC start bits 16..63) for the payload.
///
/// Time tags. Sensor frames and board outputs carry no full time stamp: their tag nibble is
/// (t_ns / period_ns) mod 16 of the sample's own period (IMU, altimeter, velocimeter, guidance
/// cycle), and the receiver rebuilds the time as the multiple of the period with that residue
/// nearest its reference (the newest CycleSync time): unambiguous within +-8 periods.
///
/// Pure: no allocation, no exceptions, no I/O. Built in the board preset too.

#include <array>
#include <cstddef>
#include <cstdint>

#include "lunar/hil/can_frame.hpp"

namespace lunar::hil {

/// CAN identifiers (lower id wins arbitration: time and the thrust command first).
enum class MsgId : std::uint16_t {
  // Bench (bridge) to board.
  kCycleSync = 0x010,         ///< every sample stamped <= t was sent: run the guidance cycle at t
  kBenchCommand = 0x030,      ///< operator command, time-tagged
  kRetargetSite = 0x031,      ///< the new site of a retarget command (sent before the command)
  kImuDeltaVelocity = 0x040,  ///< IMU delta-velocity of one interval
  kImuDeltaAngle = 0x041,     ///< IMU delta-angle and status of the same interval
  kAltimeter = 0x050,
  kVelocimeterXY = 0x051,
  kVelocimeterZ = 0x052,
  kHandover = 0x060,  ///< multiplexed: one entry of the handover state per frame
  // Board to bench (bridge).
  kThrustCommand = 0x020,     ///< engine on, throttle
  kThrustDirection = 0x021,   ///< commanded thrust direction, MCI unit vector
  kBoardHeartbeat = 0x100,    ///< board state, 10 Hz wall clock
  kBoardDiag = 0x101,         ///< board-side E2E counters, 1 Hz wall clock
  kStatusPhase = 0x110,       ///< phase, flags, altitude, speed
  kStatusTrajectory = 0x111,  ///< alpha, thrust-to-mass, thrust scale
  kStatusSite = 0x112,        ///< range to site, crossing angle
  kStatusPrediction = 0x113,  ///< time to go, predicted gate altitude, wait range
  kStatusSiteLatLon = 0x114,  ///< the site guidance flies to
  kStatusAiding = 0x115,      ///< altimeter / velocimeter updates, rejected innovations
  kStatusRejects = 0x116,     ///< rejected samples, IMU gaps, rejected commands
  kNavPositionXY = 0x120,
  kNavPositionZ = 0x121,  ///< r_z, mass, initialised
  kNavVelocity = 0x122,
  kNavAttitude = 0x123,  ///< q_IB x, y, z (w >= 0 rebuilt from the norm)
  kNavSigmaR = 0x124,    ///< 1-sigma of r (sqrt of the covariance diagonal)
  kNavSigmaV = 0x125,    ///< 1-sigma of v
};

/// Number of messages in the set.
inline constexpr std::size_t kMessageCount = 26;
/// Every id of the set, in MsgId order above (for tables and tests).
extern const std::array<MsgId, kMessageCount> kAllMessages;
/// E2E data id of a message (16 bit, 0x1000 + CAN id); 0 when id is not in the set.
std::uint16_t data_id(MsgId id) noexcept;
/// The message's DBC name ("CycleSync", ...); "" when not in the set.
const char* message_name(MsgId id) noexcept;
/// True when id is a CAN id of the set.
bool is_known_id(std::uint32_t can_id) noexcept;

/// Tag nibble of a time on a period: (t_ns / period_ns) mod 16 (period_ns > 0).
std::uint8_t time_tag(std::int64_t t_ns, std::int64_t period_ns) noexcept;
/// The multiple of period_ns with residue tag (mod 16) nearest ref_ns.
std::int64_t time_from_tag(std::uint8_t tag, std::int64_t period_ns, std::int64_t ref_ns) noexcept;

// ----- Quantisation (physical value of one least significant bit) and ranges -----------------
inline constexpr double kTimeLsb_s = 1e-6;         ///< CycleSync, BenchCommand times: 1 us
inline constexpr double kImuDvLsb_mps = 1e-5;      ///< int16: +-0.32767 m/s per interval
inline constexpr double kImuDthetaLsb_rad = 2e-6;  ///< int15: +-0.032766 rad per interval
inline constexpr double kAltRangeLsb_m = 0.002;    ///< uint24, offset -100 m: -100 .. 33454.43 m
inline constexpr double kAltRangeOffset_m = -100.0;
inline constexpr double kVelLsb_mps = 1e-4;           ///< int24: +-838.86 m/s
inline constexpr double kSiteLatLsb_deg = 1.2e-5;     ///< int24: +-100.66 deg (0.36 m on the Moon)
inline constexpr double kSiteLonLsb_deg = 2.4e-5;     ///< int24: +-201.33 deg
inline constexpr double kThrottleLsb = 2e-5;          ///< uint16: 0 .. 1.3107
inline constexpr double kDirectionLsb = 1.0 / 32767;  ///< int16 components: -1 .. 1
// Handover entries: r int32 1 mm; v int32 1 um/s; q int32 2^-30; covariance and sigmas IEEE float32.
inline constexpr double kHandoverRLsb_m = 1e-3;
inline constexpr double kHandoverVLsb_mps = 1e-6;
inline constexpr double kHandoverQLsb = 1.0 / 1073741824.0;
inline constexpr double kHandoverEpochLsb_s = 1e-3;  ///< int32 ms: +-24.8 days

// ----- Messages in physical units ---------------------------------------------------------------
// Unless a message says otherwise, `tag` is the time tag nibble described above.

/// kCycleSync: t_us uint48 (start bit 16). Tag nibble unused (0).
struct CycleSync {
  std::int64_t t_ns = 0;  ///< >= 0, a whole number of microseconds
};

/// Operator command codes of kBenchCommand (the tag nibble).
enum class BenchCommandCode : std::uint8_t {
  kNone = 0,
  kArm = 1,
  kDescend = 2,
  kAbort = 3,
  kRetarget = 4,
  kReset = 5,  ///< back to power-on: navigation dropped until a new handover
};

/// kBenchCommand: tag = code; command_id uint8 (bit 16); t_exec_us uint40 (bit 24).
struct BenchCommand {
  BenchCommandCode code = BenchCommandCode::kNone;
  std::uint8_t command_id = 0;  ///< increases per command; a retarget's site frame carries its low nibble
  std::int64_t t_exec_ns = 0;   ///< execution time (sim) [ns], a whole number of microseconds
};

/// kRetargetSite: tag = command_id & 0xF; lat int24 (bit 16), lon int24 (bit 40).
struct RetargetSite {
  std::uint8_t command_id_nibble = 0;
  double lat_deg = 0.0;
  double lon_deg = 0.0;
};

/// kImuDeltaVelocity: dv x, y, z int16 (bits 16, 32, 48).
struct ImuDeltaVelocity {
  std::uint8_t tag = 0;
  std::array<double, 3> dv_B_mps{};
};

/// kImuDeltaAngle: dtheta x, y, z int15 (bits 16, 31, 46); valid (61), saturated (62), stuck (63).
struct ImuDeltaAngle {
  std::uint8_t tag = 0;
  std::array<double, 3> dtheta_B_rad{};
  bool valid = false;
  bool saturated = false;
  bool stuck = false;
};

/// kAltimeter: range uint24 (bit 16); valid (40), contact (41), out_of_range (42).
struct Altimeter {
  std::uint8_t tag = 0;
  double range_m = 0.0;
  bool valid = false;
  bool contact = false;  ///< touchdown probes closed
  bool out_of_range = false;
};

/// kVelocimeterXY: v_rel x, y int24 (bits 16, 40).
struct VelocimeterXY {
  std::uint8_t tag = 0;
  double vx_B_mps = 0.0;
  double vy_B_mps = 0.0;
};

/// kVelocimeterZ: v_rel z int24 (bit 16); valid (40); beam_valid_mask uint4 (41).
struct VelocimeterZ {
  std::uint8_t tag = 0;
  double vz_B_mps = 0.0;
  bool valid = false;
  std::uint8_t beam_valid_mask = 0;
};

/// Index of a handover entry (the kHandover multiplexer).
enum class HandoverIndex : std::uint8_t {
  kRx = 0,
  kRy,
  kRz,  ///< int32 x 1 mm
  kVx,
  kVy,
  kVz,  ///< int32 x 1 um/s
  kQw,
  kQx,
  kQy,
  kQz,              ///< int32 x 2^-30
  kCov0,            ///< 10..30: float32, the upper triangle of cov_rv row by row (21 values)
  kSigmaAtt0 = 31,  ///< 31..33: float32, attitude 1-sigma about the MCI axes [rad]
  kEpoch = 34,      ///< int32 x 1 ms: header.sim_time_ns of the state
  kCommit = 35,     ///< value = number of entries before it (35): the set is complete
};
inline constexpr std::uint8_t kHandoverEntries = 36;

/// kHandover: tag unused; index uint8 (bit 16); value 32 bits (bit 24, int32 or float32 by
/// index); sequence uint8 (bit 56): the same for every entry of one handover state.
struct HandoverEntry {
  HandoverIndex index = HandoverIndex::kRx;
  std::uint8_t sequence = 0;
  double value = 0.0;  ///< physical value (scaled per index)
};

/// kThrustCommand: tag = guidance cycle tag; engine_on (16); throttle uint16 (bit 24).
struct ThrustCommand {
  std::uint8_t tag = 0;
  bool engine_on = false;
  double throttle = 0.0;
};

/// kThrustDirection: u x, y, z int16 (bits 16, 32, 48).
struct ThrustDirection {
  std::uint8_t tag = 0;
  std::array<double, 3> u_thrust_I{};
};

/// Board state of kBoardHeartbeat (the tag nibble).
enum class BoardState : std::uint8_t {
  kBooting = 0,
  kWaitingHandover = 1,  ///< no navigation yet
  kReady = 2,            ///< handover accepted, no cycle run yet
  kRunning = 3,
  kSafeMode = 4,
  kConfigError = 5,  ///< the firmware's configuration is inconsistent: engine off
};

/// kBoardHeartbeat: tag = state; uptime_ms uint32 (bit 16); handover_check uint4 (bit 48, the
/// guidance core's HandoverCheck of the last handover); last_command uint4 (bit 52, the low
/// nibble of the newest BenchCommand.command_id taken: the bridge repeats a command until it
/// sees it here); firmware_version uint8 (bit 56).
struct BoardHeartbeat {
  BoardState state = BoardState::kBooting;
  std::uint32_t uptime_ms = 0;
  std::uint8_t handover_check = 0;
  std::uint8_t last_command = 0;
  std::uint8_t firmware_version = 0;
};

/// kBoardDiag: what the board's own E2E receiver counted (16-bit, wrapping): ok frames (bit 16),
/// CRC errors (bit 32), wrong sequence + repeated (bit 48). Tag unused.
struct BoardDiag {
  std::uint16_t rx_ok = 0;
  std::uint16_t crc_errors = 0;
  std::uint16_t sequence_errors = 0;
};

/// Guidance phase codes (as msg::GuidancePhase).
enum class PhaseCode : std::uint8_t { kCoast, kIgnitionWait, kBraking, kTerminal, kTouchdown, kAbort, kFault };

/// kStatusPhase: phase uint4 (bit 16); armed (20), authorised (21), safe_mode (22), nav
/// initialised (23); altitude int24 x 0.02 m (bit 24, +-167 km); speed uint16 x 0.05 m/s (bit 48).
struct StatusPhase {
  std::uint8_t tag = 0;
  PhaseCode phase = PhaseCode::kCoast;
  bool armed = false;
  bool descent_authorised = false;
  bool safe_mode = false;
  bool initialised = false;
  double altitude_m = 0.0;
  double speed_mps = 0.0;
};

/// kStatusTrajectory: alpha int16 x 0.01 deg (bit 16); thrust_to_mass uint16 x 0.001 m/s^2
/// (bit 32); thrust_scale uint16 x 2^-15 (bit 48, 0 .. 2).
struct StatusTrajectory {
  std::uint8_t tag = 0;
  double alpha_deg = 0.0;
  double thrust_to_mass_mps2 = 0.0;
  double thrust_scale = 0.0;
};

/// kStatusSite: range_to_site uint24 x 1 m (bit 16); crossing angle int16 x 0.01 deg (bit 40).
struct StatusSite {
  std::uint8_t tag = 0;
  double range_to_site_m = 0.0;
  double crossing_angle_deg = 0.0;
};

/// kStatusPrediction: time_to_go uint16 x 0.1 s (bit 16); gate altitude int16 x 0.5 m (bit 32);
/// wait range uint16 x 100 m (bit 48).
struct StatusPrediction {
  std::uint8_t tag = 0;
  double time_to_go_s = 0.0;
  double predicted_gate_altitude_m = 0.0;
  double wait_range_m = 0.0;
};

/// kStatusSiteLatLon: lat int24 (bit 16), lon int24 (bit 40), as RetargetSite.
struct StatusSiteLatLon {
  std::uint8_t tag = 0;
  double site_lat_deg = 0.0;
  double site_lon_deg = 0.0;
};

/// kStatusAiding: altimeter updates, velocimeter updates, rejected innovations: uint16 each
/// (bits 16, 32, 48), wrapping (the bridge unwraps them).
struct StatusAiding {
  std::uint8_t tag = 0;
  std::uint16_t altimeter_updates = 0;
  std::uint16_t velocimeter_updates = 0;
  std::uint16_t rejected_innovations = 0;
};

/// kStatusRejects: rejected samples, IMU gaps, rejected commands: uint16 each, wrapping.
struct StatusRejects {
  std::uint8_t tag = 0;
  std::uint16_t rejected_samples = 0;
  std::uint16_t imu_gaps = 0;
  std::uint16_t rejected_commands = 0;
};

/// kNavPositionXY: r x, y int24 x 0.25 m (bits 16, 40; +-2097 km).
struct NavPositionXY {
  std::uint8_t tag = 0;
  double rx_I_m = 0.0;
  double ry_I_m = 0.0;
};

/// kNavPositionZ: r z int24 x 0.25 m (bit 16); mass uint16 x 0.1 kg (bit 40); initialised (56).
struct NavPositionZ {
  std::uint8_t tag = 0;
  double rz_I_m = 0.0;
  double mass_kg = 0.0;
  bool initialised = false;
};

/// kNavVelocity: v x, y, z int16 x 0.1 m/s (bits 16, 32, 48; +-3276.7 m/s).
struct NavVelocity {
  std::uint8_t tag = 0;
  std::array<double, 3> v_I_mps{};
};

/// kNavAttitude: q_IB x, y, z int16 x 1/32767 (bits 16, 32, 48), sent with w >= 0 (q and -q are
/// the same rotation); the receiver rebuilds w = sqrt(1 - x^2 - y^2 - z^2).
struct NavAttitude {
  std::uint8_t tag = 0;
  std::array<double, 3> q_xyz{};
};

/// kNavSigmaR / kNavSigmaV: 1-sigma per axis uint16 (bits 16, 32, 48): r x 0.1 m (6553.5 m),
/// v x 0.001 m/s (65.535 m/s).
struct NavSigma {
  std::uint8_t tag = 0;
  std::array<double, 3> sigma{};
};
/// The two messages of NavSigma: encode<NavSigmaR> / encode<NavSigmaV> select the id (NavSigma
/// itself is not a message).
struct NavSigmaR : NavSigma {};
struct NavSigmaV : NavSigma {};

// ----- Encoding and decoding -------------------------------------------------------------------

/// Outcome of an encode or a decode.
enum class CodecStatus : std::uint8_t {
  kOk,
  kWrongId,      ///< decode: the frame is not this message
  kWrongLength,  ///< decode: not 8 bytes (or FD where classic is expected)
  kOutOfRange,   ///< encode: a value outside its signal's range (nothing written); decode: a raw
                 ///< value outside the DBC range of its signal
  kNotFinite,    ///< encode: NaN or infinity
};
const char* codec_status_name(CodecStatus s) noexcept;

/// Details of the last kOutOfRange / kNotFinite: the signal and its bound (for the counters
/// and the log line of the caller).
struct CodecError {
  const char* signal = "";  ///< DBC signal name
  double value = 0.0;
  double min = 0.0;
  double max = 0.0;
};

/// Encodes m into f: id, len 8, payload and tag; the E2E counter and CRC are set from counter
/// (0..14). Values are rounded to the nearest step of their LSB. On failure f is untouched and
/// err (when given) names the signal.
template <class M>
CodecStatus encode(const M& m, std::uint8_t counter, CanFrame& f, CodecError* err = nullptr) noexcept;

/// Decodes the payload and tag of f into m (no E2E check: see E2eReceiver).
template <class M>
CodecStatus decode(const CanFrame& f, M& m, CodecError* err = nullptr) noexcept;

}  // namespace lunar::hil

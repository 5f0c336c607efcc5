#pragma once
/// End-to-end protection of the message set in the manner of AUTOSAR E2E profile 11 (see
/// messages.hpp for the frame layout): the sender's rolling counters, and the receiver's check
/// that classifies every frame and counts each class per message. Pure: no allocation, no
/// exceptions, no clock (times are arguments). Board-ready.
///
/// The CAN FD variant (WireFormat::kFd, hil/dbc/lunar_hil_fd.dbc) carries the same messages, ids
/// and signals in 12-byte FD frames (bit-rate switch on) with a 16-bit CRC where the FD frame has
/// room for it:
///   bytes 0..1  CRC-16/CCITT-FALSE (little-endian) over the message's data id (low byte first)
///               and bytes 2..11
///   byte 2      the rolling counter (bits 0..3) and the tag nibble (bits 4..7), as classic byte 1
///   bytes 3..8  the payload of classic bytes 2..7 (every signal 8 bits later than in the classic
///               set: DBC start bit + 8)
///   bytes 9..11 reserved, sent 0 (covered by the CRC)
/// The 4-bit counter and its sequence rules are those of the classic set.

#include <array>
#include <cstddef>
#include <cstdint>

#include "lunar/hil/can_frame.hpp"
#include "lunar/hil/messages.hpp"

namespace lunar::hil {

/// CRC-8 SAE J1850 (poly 0x1D, init 0xFF, xor-out 0xFF; check value of "123456789": 0x4B).
std::uint8_t crc8_sae_j1850(const std::uint8_t* data, std::size_t n) noexcept;
/// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF; check value 0x29B1), for CAN FD frames.
std::uint16_t crc16_ccitt_false(const std::uint8_t* data, std::size_t n) noexcept;

/// The E2E CRC of a classic frame of message id (over the data id, low byte first, and bytes 1..7).
std::uint8_t e2e_crc(MsgId id, const CanFrame& f) noexcept;
/// Writes counter (0..14) into byte 1 bits 0..3 and the CRC into byte 0.
void e2e_protect(MsgId id, std::uint8_t counter, CanFrame& f) noexcept;

/// How the message set travels on the bus.
enum class WireFormat : std::uint8_t {
  kClassic,  ///< classic CAN, 8-byte frames, CRC-8 (hil/dbc/lunar_hil.dbc)
  kFd,       ///< CAN FD, 12-byte frames with bit-rate switch, CRC-16 (hil/dbc/lunar_hil_fd.dbc)
};
const char* wire_format_name(WireFormat w) noexcept;
/// Payload length of every frame of the FD variant [bytes].
inline constexpr std::uint8_t kFdFrameBytes = 12;
/// Bytes of the FD variant after the classic frame's 7 protected bytes (reserved, sent 0).
inline constexpr std::uint8_t kFdReservedFrom = 9;

/// The E2E CRC of an FD frame of message id (over the data id, low byte first, and bytes 2..11).
std::uint16_t e2e_crc16(MsgId id, const CanFrame& fd) noexcept;
/// The FD frame that carries classic frame c of message id (c as encode<M> wrote it; its CRC-8
/// byte is not carried): counter, tag and payload moved one byte up, CRC-16 in bytes 0..1.
void fd_frame_of(MsgId id, const CanFrame& c, CanFrame& fd) noexcept;
/// The classic frame an FD frame of message id carries (CRC-8 recomputed), for decode<M>.
void classic_frame_of(MsgId id, const CanFrame& fd, CanFrame& c) noexcept;
/// Protects f, a classic frame encode<M> wrote, with counter (0..14); for WireFormat::kFd it
/// then becomes its FD frame.
void e2e_protect(WireFormat w, MsgId id, std::uint8_t counter, CanFrame& f) noexcept;

/// Rolling counters of a sender, one per message (0..14, then 0 again).
class E2eSender {
 public:
  /// The counter to send with the next frame of id (advances it).
  std::uint8_t next(MsgId id) noexcept;

 private:
  std::array<std::uint8_t, kMessageCount> counter_{};
};

/// How the receiver classified a frame.
enum class E2eResult : std::uint8_t {
  kOk,             ///< CRC good, counter = previous + 1 (or the first frame)
  kOkSomeLost,     ///< CRC good, 1 < counter step <= max_delta: frames were lost, data used
  kRepeated,       ///< CRC good, same counter as the previous frame: not used
  kWrongSequence,  ///< CRC good, counter step > max_delta: not used, the sequence restarts
  kCrcError,       ///< CRC bad: not used
  kUnknownId,      ///< not a message of the set: ignored
  kWrongLength,    ///< not the wire format's frame (8-byte classic, or 12-byte FD with BRS): not used
};
const char* e2e_result_name(E2eResult r) noexcept;
/// True when the frame's data may be used (kOk, kOkSomeLost).
constexpr bool usable(E2eResult r) noexcept {
  return r == E2eResult::kOk || r == E2eResult::kOkSomeLost;
}

/// Counts of one message (or of all of them).
struct E2eCounters {
  std::uint64_t ok = 0;
  std::uint64_t ok_some_lost = 0;
  std::uint64_t lost = 0;  ///< frames missing by the counter steps of kOkSomeLost and kWrongSequence
  std::uint64_t repeated = 0;
  std::uint64_t wrong_sequence = 0;
  std::uint64_t crc_error = 0;
  std::uint64_t wrong_length = 0;
  std::uint64_t timeouts = 0;  ///< times the message went silent longer than its timeout
};

/// The receiving side: classifies every frame, counts each class per message, and reports
/// timeouts of the messages that have one.
class E2eReceiver {
 public:
  /// max_delta: the largest counter step still accepted as "some lost" (profile 11's MaxDeltaCounter).
  /// format: the frames it accepts (any other is kWrongLength).
  explicit E2eReceiver(std::uint8_t max_delta = 3, WireFormat format = WireFormat::kClassic) noexcept;
  /// Timeout of a message [ns] (0: none, the default): counted once per silence longer than it.
  void set_timeout(MsgId id, std::int64_t timeout_ns) noexcept;
  /// Classifies f received at t_ns and counts it.
  E2eResult check(const CanFrame& f, std::int64_t t_ns) noexcept;
  /// check(), and when the frame is usable, the classic frame it carries into c (f itself, or
  /// classic_frame_of an FD frame) for decode<M>.
  E2eResult receive(const CanFrame& f, std::int64_t t_ns, CanFrame& c) noexcept;
  WireFormat format() const noexcept { return format_; }
  /// Counts the timeouts due at t_ns; true when any message is in timeout now.
  bool poll_timeouts(std::int64_t t_ns) noexcept;
  /// True when message id is silent longer than its timeout (or never seen) at the last poll.
  bool timed_out(MsgId id) const noexcept;
  const E2eCounters& counters(MsgId id) const noexcept;
  /// Sums over every message; unknown ids are counted in unknown_ids().
  E2eCounters total() const noexcept;
  std::uint64_t unknown_ids() const noexcept { return unknown_ids_; }
  /// Forgets the sequences (after a bus-off restart, or a reset): the next frame of each is kOk.
  void restart_sequences() noexcept;

 private:
  struct Track {
    bool seen = false;
    std::uint8_t last_counter = 0;
    std::int64_t last_ok_ns = 0;
    std::int64_t timeout_ns = 0;
    bool in_timeout = false;
    bool ever_ok = false;  ///< a usable frame has been received (timeouts count from then on)
    E2eCounters c;
  };
  std::uint8_t max_delta_;
  WireFormat format_;
  std::array<Track, kMessageCount> tracks_{};
  std::uint64_t unknown_ids_ = 0;
};

}  // namespace lunar::hil

#pragma once
/// CAN and CAN FD frames as plain data (no allocation, no kernel headers), their length rules and
/// receive filters. Shared by every CanBus implementation (SocketCAN, fake) and by the codec.

#include <array>
#include <cstdint>

namespace lunar::hil {

/// One CAN or CAN FD frame (payload up to 64 bytes). Pure data, no allocation.
struct CanFrame {
  std::uint32_t id = 0;                 ///< 11-bit identifier, or 29-bit with kExtended (no flag bits in here)
  std::uint8_t len = 0;                 ///< payload length [bytes]: 0..8 classic, FD: 0..8,12,16,20,24,32,48,64
  std::uint8_t flags = 0;               ///< kFd | kBrs | kExtended
  std::array<std::uint8_t, 64> data{};  ///< payload; bytes at and after `len` are not sent

  static constexpr std::uint8_t kFd = 1;        ///< CAN FD frame (FDF bit)
  static constexpr std::uint8_t kBrs = 2;       ///< FD bit-rate switch for the data phase (FD only)
  static constexpr std::uint8_t kExtended = 4;  ///< 29-bit identifier (IDE bit)

  static constexpr std::uint32_t kMaxStandardId = 0x7FF;       ///< largest 11-bit identifier
  static constexpr std::uint32_t kMaxExtendedId = 0x1FFFFFFF;  ///< largest 29-bit identifier
  static constexpr std::uint8_t kMaxClassicLen = 8;            ///< classic CAN payload limit [bytes]
  static constexpr std::uint8_t kMaxFdLen = 64;                ///< CAN FD payload limit [bytes]

  /// True for an FD frame.
  [[nodiscard]] constexpr bool fd() const noexcept { return (flags & kFd) != 0; }
  /// True for a 29-bit identifier.
  [[nodiscard]] constexpr bool extended() const noexcept { return (flags & kExtended) != 0; }
};

/// Frames are equal when id, flags, length and the first `len` payload bytes are equal (bytes
/// beyond `len` are not part of the frame).
[[nodiscard]] constexpr bool operator==(const CanFrame& a, const CanFrame& b) noexcept {
  if (a.id != b.id || a.len != b.len || a.flags != b.flags) return false;
  for (std::uint8_t i = 0; i < a.len && i < CanFrame::kMaxFdLen; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

/// True when `len` [bytes] is a length CAN FD can carry (0..8, 12, 16, 20, 24, 32, 48, 64).
[[nodiscard]] constexpr bool is_fd_length(std::uint32_t len) noexcept {
  return len <= 8 || len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 || len == 64;
}

/// Smallest FD length [bytes] >= `len` (the padded length a frame of `len` payload bytes needs);
/// 64 for anything above 48.
[[nodiscard]] constexpr std::uint8_t fd_padded_length(std::uint32_t len) noexcept {
  constexpr std::uint8_t kSteps[] = {8, 12, 16, 20, 24, 32, 48, 64};
  if (len <= 8) return static_cast<std::uint8_t>(len);
  for (const std::uint8_t s : kSteps) {
    if (len <= s) return s;
  }
  return 64;
}

/// Time on the wire of data frame f with an 11-bit id [s], worst-case bit stuffing, with the 3-bit
/// intermission. Classic: 8n + 44 + floor((34 + 8n - 1) / 4) + 3 bits at nominal_bps (Davis et
/// al.). FD (ISO 11898-1:2015): SOF, id, RRS, IDE, FDF, res, BRS (17 bits, 4 stuff bits) and
/// CRC delimiter, ACK, EOF, intermission (13 bits) at nominal_bps; ESI, DLC and the data (5 + 8n
/// bits, floor((5 + 8n) / 4) stuff bits), the stuff count and the CRC (4 + 17 bits for n <= 16,
/// 4 + 21 above, a fixed stuff bit every 4) at data_bps when kBrs is set, else at nominal_bps.
[[nodiscard]] constexpr double frame_wire_time_s(const CanFrame& f, double nominal_bps, double data_bps) noexcept {
  const double n8 = 8.0 * static_cast<double>(f.len);
  if (!f.fd()) {
    const double stuff = static_cast<double>(static_cast<long>((34.0 + n8 - 1.0) / 4.0));
    return (n8 + 44.0 + stuff + 3.0) / nominal_bps;
  }
  const double crc_bits = f.len <= 16 ? 17.0 : 21.0;
  const double fixed_stuff = static_cast<double>(static_cast<long>((4.0 + crc_bits + 3.0) / 4.0));
  const double data_bits =
      5.0 + n8 + static_cast<double>(static_cast<long>((5.0 + n8) / 4.0)) + 4.0 + crc_bits + fixed_stuff;
  const double arbitration_bits = 17.0 + 4.0 + 13.0;
  const double data_rate = (f.flags & CanFrame::kBrs) != 0 ? data_bps : nominal_bps;
  return arbitration_bits / nominal_bps + data_bits / data_rate;
}

/// Why a frame cannot be sent, or kValid.
enum class FrameCheck {
  kValid,
  kIdOutOfRange,      ///< id above 0x7FF (standard) or 0x1FFFFFFF (extended)
  kBadClassicLength,  ///< classic frame with len > 8
  kBadFdLength,       ///< FD frame with len not in {0..8,12,16,20,24,32,48,64}
  kBrsWithoutFd,      ///< kBrs set on a classic frame
  kUnknownFlags,      ///< a flag bit other than kFd | kBrs | kExtended
};

/// Checks a frame against the CAN / CAN FD rules (not against what a given bus supports).
[[nodiscard]] constexpr FrameCheck check_frame(const CanFrame& f) noexcept {
  if ((f.flags & ~(CanFrame::kFd | CanFrame::kBrs | CanFrame::kExtended)) != 0) return FrameCheck::kUnknownFlags;
  if (f.id > (f.extended() ? CanFrame::kMaxExtendedId : CanFrame::kMaxStandardId)) return FrameCheck::kIdOutOfRange;
  if (f.fd()) {
    if (!is_fd_length(f.len)) return FrameCheck::kBadFdLength;
  } else {
    if (f.len > CanFrame::kMaxClassicLen) return FrameCheck::kBadClassicLength;
    if ((f.flags & CanFrame::kBrs) != 0) return FrameCheck::kBrsWithoutFd;
  }
  return FrameCheck::kValid;
}

/// A receive filter, as the kernel applies it: a frame passes when (frame.id & mask) == (id & mask)
/// and its format (11/29-bit) equals `extended`; `invert` passes the frames that do not match.
/// A frame passes a list of filters when it passes any one of them; an empty list passes every
/// frame. (Remote frames are not data frames: a CanBus never delivers them.)
struct CanFilter {
  std::uint32_t id = 0;    ///< identifier to match (11 or 29 bits)
  std::uint32_t mask = 0;  ///< identifier bits that must match (0x7FF: exactly this 11-bit id)
  bool extended = false;   ///< match 29-bit frames (true) or 11-bit frames (false)
  bool invert = false;     ///< pass the frames that do not match

  /// True when `f` passes this filter.
  [[nodiscard]] constexpr bool matches(const CanFrame& f) const noexcept {
    const bool hit = f.extended() == extended && (f.id & mask) == (id & mask);
    return hit != invert;
  }
};

}  // namespace lunar::hil

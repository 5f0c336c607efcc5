// The message set's tables (signals.hpp) checked at compile time, the set's lookups
// (messages.hpp) and the raw Intel-order access every typed encoder and decoder uses.
#include "lunar/hil/signals.hpp"

#include <bit>
#include <cmath>
#include <cstring>

namespace lunar::hil {
namespace {

constexpr std::uint64_t mask(unsigned len) {
  return len >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << len) - 1;
}

// Half away from zero by truncation, constexpr (std::lround is not): what the check's advice
// (lround) gives, for |x| < 2^62.
// NOLINTBEGIN(bugprone-incorrect-roundings): the argument is >= 0 on each branch, where adding 0.5
// and truncating rounds half up
constexpr double round_half_away(double x) {
  return x < 0 ? -static_cast<double>(static_cast<std::int64_t>(-x + 0.5))
               : static_cast<double>(static_cast<std::int64_t>(x + 0.5));
}
// NOLINTEND(bugprone-incorrect-roundings)

/// A bound lies on the raw grid (to a millionth of a step): the DBC and the codec then agree on
/// which raw values are in range.
constexpr bool on_grid(const SignalSpec& s, double v) {
  const double x = (v - s.offset) / s.scale;
  const double d = x - round_half_away(x);
  return d < 1e-6 && d > -1e-6;
}

/// Every table is well formed: E2E header first, each signal inside the 64 bits, no two signals
/// of one layout overlap (the multiplexed entries share their bits only with each other), bounds
/// on the raw grid and representable in the signal's bits, float32 signals 32 bits wide.
constexpr bool valid(const MessageSpec& m) {
  if (m.signals.size() < 3) {
    return false;
  }
  const SignalSpec& crc = m.signals[kSigCrc];
  const SignalSpec& ctr = m.signals[kSigCounter];
  const SignalSpec& tag = m.signals[kSigTag];
  if (crc.start_bit != 0 || crc.length != 8 || ctr.start_bit != 8 || ctr.length != 4 || tag.start_bit != 12 ||
      tag.length != 4) {
    return false;
  }
  std::uint64_t common = 0;
  std::uint64_t muxed = 0;
  int multiplexors = 0;
  for (const SignalSpec& s : m.signals) {
    if (s.length == 0 || s.start_bit + s.length > 64 || !(s.scale > 0.0) || !(s.min <= s.max)) {
      return false;
    }
    const std::uint64_t bits = mask(s.length) << s.start_bit;
    if (s.mux >= 0) {
      if (bits & common) {
        return false;
      }
      muxed |= bits;
    } else {
      if (bits & (common | muxed)) {
        return false;
      }
      common |= bits;
      multiplexors += s.mux == kMultiplexor ? 1 : 0;
    }
    if (s.is_float32) {
      if (s.length != 32 || s.scale != 1.0 || s.offset != 0.0) {
        return false;
      }
      continue;
    }
    if (!on_grid(s, s.min) || !on_grid(s, s.max)) {
      return false;
    }
    const double lo = round_half_away((s.min - s.offset) / s.scale);
    const double hi = round_half_away((s.max - s.offset) / s.scale);
    const double top = s.is_signed ? spec::pow2(s.length - 1) - 1 : spec::pow2(s.length) - 1;
    const double bottom = s.is_signed ? -spec::pow2(s.length - 1) : 0.0;
    if (lo < bottom || hi > top) {
      return false;
    }
  }
  return multiplexors <= 1;
}

constexpr bool all_valid() {
  for (std::size_t i = 0; i < kMessageSpecs.size(); ++i) {
    const MessageSpec& m = kMessageSpecs[i];
    if (!valid(m) || message_index(static_cast<std::uint32_t>(m.id)) != static_cast<int>(i)) {
      return false;
    }
  }
  return true;
}
static_assert(all_valid(), "a message table of signals.hpp is malformed (see valid())");
static_assert(kHandoverSignals[HandoverSig::kEntry0 + static_cast<std::size_t>(HandoverIndex::kCommit)].mux == 35);
static_assert(std::numeric_limits<float>::is_iec559 && std::numeric_limits<double>::is_iec559);

void set_error(CodecError* err, const SignalSpec& s, double value) noexcept {
  if (err != nullptr) {
    *err = CodecError{s.name, value, s.min, s.max};
  }
}

}  // namespace

namespace {
constexpr std::array<MsgId, kMessageCount> all_ids() {
  std::array<MsgId, kMessageCount> ids{};
  for (std::size_t i = 0; i < kMessageCount; ++i) {
    ids[i] = kMessageSpecs[i].id;
  }
  return ids;
}
}  // namespace

// Constant-initialised (no static initialisation order to worry about).
constexpr std::array<MsgId, kMessageCount> kAllMessages = all_ids();

std::uint16_t data_id(MsgId id) noexcept {
  return message_spec(id) == nullptr ? 0 : static_cast<std::uint16_t>(0x1000u + static_cast<unsigned>(id));
}

const char* message_name(MsgId id) noexcept {
  const MessageSpec* m = message_spec(id);
  return m == nullptr ? "" : m->name;
}

bool is_known_id(std::uint32_t can_id) noexcept {
  return message_index(can_id) >= 0;
}

const SignalSpec* find_signal(const MessageSpec& m, const char* name) noexcept {
  for (const SignalSpec& s : m.signals) {
    if (std::strcmp(s.name, name) == 0) {
      return &s;
    }
  }
  return nullptr;
}

std::uint64_t get_bits(const SignalSpec& s, const std::uint8_t* data) noexcept {
  std::uint64_t word = 0;
  for (int i = kFrameBytes - 1; i >= 0; --i) {
    word = (word << 8) | data[i];
  }
  return (word >> s.start_bit) & mask(s.length);
}

void put_bits(const SignalSpec& s, std::uint64_t bits, std::uint8_t* data) noexcept {
  std::uint64_t word = 0;
  for (int i = kFrameBytes - 1; i >= 0; --i) {
    word = (word << 8) | data[i];
  }
  const std::uint64_t m = mask(s.length) << s.start_bit;
  word = (word & ~m) | ((bits << s.start_bit) & m);
  for (std::size_t i = 0; i < kFrameBytes; ++i) {
    data[i] = static_cast<std::uint8_t>(word >> (8 * i));
  }
}

std::int64_t raw_value(const SignalSpec& s, std::uint64_t bits) noexcept {
  bits &= mask(s.length);
  if (s.is_signed && s.length < 64 && (bits >> (s.length - 1)) != 0) {
    bits |= ~mask(s.length);  // sign extension
  }
  return static_cast<std::int64_t>(bits);  // two's complement (C++20)
}

std::int64_t raw_min(const SignalSpec& s) noexcept {
  return static_cast<std::int64_t>(std::round((s.min - s.offset) / s.scale));
}

std::int64_t raw_max(const SignalSpec& s) noexcept {
  return static_cast<std::int64_t>(std::round((s.max - s.offset) / s.scale));
}

CodecStatus encode_physical(const SignalSpec& s, double v, std::uint64_t& bits, CodecError* err) noexcept {
  if (!std::isfinite(v)) {
    set_error(err, s, v);
    return CodecStatus::kNotFinite;
  }
  if (s.is_float32) {
    if (v < s.min || v > s.max) {
      set_error(err, s, v);
      return CodecStatus::kOutOfRange;
    }
    bits = std::bit_cast<std::uint32_t>(static_cast<float>(v));  // nearest single
    return CodecStatus::kOk;
  }
  const double r = std::round((v - s.offset) / s.scale);
  if (!(r >= std::round((s.min - s.offset) / s.scale) && r <= std::round((s.max - s.offset) / s.scale))) {
    set_error(err, s, v);
    return CodecStatus::kOutOfRange;
  }
  bits = static_cast<std::uint64_t>(static_cast<std::int64_t>(r)) & mask(s.length);
  return CodecStatus::kOk;
}

CodecStatus encode_raw(const SignalSpec& s, std::int64_t raw, std::uint64_t& bits, CodecError* err) noexcept {
  if (s.is_float32 || raw < raw_min(s) || raw > raw_max(s)) {
    set_error(err, s, static_cast<double>(raw) * s.scale + s.offset);
    return CodecStatus::kOutOfRange;
  }
  bits = static_cast<std::uint64_t>(raw) & mask(s.length);
  return CodecStatus::kOk;
}

CodecStatus decode_physical(const SignalSpec& s, std::uint64_t bits, double& v, CodecError* err) noexcept {
  if (s.is_float32) {
    const double x = static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(bits)));
    if (!(x >= s.min && x <= s.max)) {  // NaN and infinities fail both
      set_error(err, s, x);
      return CodecStatus::kOutOfRange;
    }
    v = x;
    return CodecStatus::kOk;
  }
  std::int64_t raw = 0;
  const CodecStatus st = decode_raw(s, bits, raw, err);
  if (st == CodecStatus::kOk) {
    v = static_cast<double>(raw) * s.scale + s.offset;
  }
  return st;
}

CodecStatus decode_raw(const SignalSpec& s, std::uint64_t bits, std::int64_t& raw, CodecError* err) noexcept {
  const std::int64_t r = raw_value(s, bits);
  if (s.is_float32 || r < raw_min(s) || r > raw_max(s)) {
    set_error(err, s, static_cast<double>(r) * s.scale + s.offset);
    return CodecStatus::kOutOfRange;
  }
  raw = r;
  return CodecStatus::kOk;
}

}  // namespace lunar::hil

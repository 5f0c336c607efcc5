// E2E protection of the message set (e2e.hpp): Boost.CRC for the CRCs, the sender's counters and
// the receiver's classification in the manner of AUTOSAR E2E profile 11.
#include "lunar/hil/e2e.hpp"

#include <boost/crc.hpp>

#include "lunar/hil/signals.hpp"

namespace lunar::hil {
namespace {

using Crc8SaeJ1850 = boost::crc_optimal<8, 0x1D, 0xFF, 0xFF, false, false>;
using Crc16CcittFalse = boost::crc_optimal<16, 0x1021, 0xFFFF, 0, false, false>;

/// Counter values 0..14: 15 is never sent.
constexpr std::uint8_t kCounterModulo = 15;

int index_of(MsgId id) noexcept {
  return message_index(static_cast<std::uint32_t>(id));
}

/// CRC (a boost::crc_optimal) over the message's data id, low byte first, then bytes from..to-1 of f.
template <class Crc>
auto data_id_crc(MsgId id, const CanFrame& f, std::size_t from, std::size_t to) noexcept {
  const std::uint16_t did = data_id(id);
  const std::uint8_t did_bytes[2] = {static_cast<std::uint8_t>(did & 0xFF), static_cast<std::uint8_t>(did >> 8)};
  Crc crc;
  crc.process_bytes(did_bytes, sizeof did_bytes);
  crc.process_bytes(&f.data[from], to - from);
  return crc.checksum();
}

}  // namespace

std::uint8_t crc8_sae_j1850(const std::uint8_t* data, std::size_t n) noexcept {
  Crc8SaeJ1850 crc;
  crc.process_bytes(data, n);
  return crc.checksum();
}

std::uint16_t crc16_ccitt_false(const std::uint8_t* data, std::size_t n) noexcept {
  Crc16CcittFalse crc;
  crc.process_bytes(data, n);
  return crc.checksum();
}

std::uint8_t e2e_crc(MsgId id, const CanFrame& f) noexcept {
  return data_id_crc<Crc8SaeJ1850>(id, f, 1, kFrameBytes);
}

void e2e_protect(MsgId id, std::uint8_t counter, CanFrame& f) noexcept {
  f.data[1] = static_cast<std::uint8_t>((f.data[1] & 0xF0) | (counter & 0x0F));
  f.data[0] = e2e_crc(id, f);
}

const char* wire_format_name(WireFormat w) noexcept {
  return w == WireFormat::kFd ? "CAN FD" : "classic CAN";
}

std::uint16_t e2e_crc16(MsgId id, const CanFrame& fd) noexcept {
  return data_id_crc<Crc16CcittFalse>(id, fd, 2, kFdFrameBytes);
}

void fd_frame_of(MsgId id, const CanFrame& c, CanFrame& fd) noexcept {
  fd = CanFrame{};
  fd.id = c.id;
  fd.len = kFdFrameBytes;
  fd.flags = CanFrame::kFd | CanFrame::kBrs;
  for (std::size_t i = 1; i < kFrameBytes; ++i) {
    fd.data[i + 1] = c.data[i];
  }
  const std::uint16_t crc = e2e_crc16(id, fd);
  fd.data[0] = static_cast<std::uint8_t>(crc & 0xFF);
  fd.data[1] = static_cast<std::uint8_t>(crc >> 8);
}

void classic_frame_of(MsgId id, const CanFrame& fd, CanFrame& c) noexcept {
  c = CanFrame{};
  c.id = fd.id;
  c.len = kFrameBytes;
  for (std::size_t i = 1; i < kFrameBytes; ++i) {
    c.data[i] = fd.data[i + 1];
  }
  c.data[0] = e2e_crc(id, c);
}

void e2e_protect(WireFormat w, MsgId id, std::uint8_t counter, CanFrame& f) noexcept {
  e2e_protect(id, counter, f);
  if (w == WireFormat::kFd) {
    const CanFrame c = f;
    fd_frame_of(id, c, f);
  }
}

std::uint8_t E2eSender::next(MsgId id) noexcept {
  const int i = index_of(id);
  if (i < 0) {
    return 0;
  }
  std::uint8_t& c = counter_[static_cast<std::size_t>(i)];
  const std::uint8_t now = c;
  c = static_cast<std::uint8_t>((c + 1) % kCounterModulo);
  return now;
}

const char* e2e_result_name(E2eResult r) noexcept {
  switch (r) {
    case E2eResult::kOk:
      return "ok";
    case E2eResult::kOkSomeLost:
      return "ok, some lost";
    case E2eResult::kRepeated:
      return "repeated";
    case E2eResult::kWrongSequence:
      return "wrong sequence";
    case E2eResult::kCrcError:
      return "CRC error";
    case E2eResult::kUnknownId:
      return "unknown id";
    case E2eResult::kWrongLength:
      return "wrong length";
  }
  return "?";
}

E2eReceiver::E2eReceiver(std::uint8_t max_delta, WireFormat format) noexcept : max_delta_(max_delta), format_(format) {}

void E2eReceiver::set_timeout(MsgId id, std::int64_t timeout_ns) noexcept {
  const int i = index_of(id);
  if (i >= 0) {
    tracks_[static_cast<std::size_t>(i)].timeout_ns = timeout_ns > 0 ? timeout_ns : 0;
  }
}

// Classification, in this order: unknown id (or a 29-bit id), wrong length (classic: not 8 bytes,
// or an FD frame; FD: not a 12-byte FD frame with bit-rate switch), CRC (CRC-8 or CRC-16), then the counter step from
// the last frame with a good CRC, modulo 15:
//   first frame (or after restart_sequences) -> kOk;   0 -> kRepeated;   1 -> kOk;
//   2..max_delta -> kOkSomeLost (lost += step - 1);   larger -> kWrongSequence (lost += step - 1).
// Every frame with a good CRC becomes the new reference, so after kWrongSequence the sequence
// restarts from it. A counter of 15 (never sent) is kWrongSequence and forgets the reference.
E2eResult E2eReceiver::check(const CanFrame& f, std::int64_t t_ns) noexcept {
  const int i = (f.flags & CanFrame::kExtended) != 0 ? -1 : message_index(f.id);
  if (i < 0) {
    ++unknown_ids_;
    return E2eResult::kUnknownId;
  }
  Track& tr = tracks_[static_cast<std::size_t>(i)];
  const MsgId id = kMessageSpecs[static_cast<std::size_t>(i)].id;
  // Classic: an 8-byte classic frame. FD: a 12-byte FD frame with the bit-rate switch.
  const bool fd = format_ == WireFormat::kFd;
  const std::uint8_t want_flags = fd ? (CanFrame::kFd | CanFrame::kBrs) : 0;
  if (f.len != (fd ? kFdFrameBytes : kFrameBytes) || (f.flags & (CanFrame::kFd | CanFrame::kBrs)) != want_flags) {
    ++tr.c.wrong_length;
    return E2eResult::kWrongLength;
  }
  const bool crc_ok = fd ? (f.data[0] | (f.data[1] << 8)) == e2e_crc16(id, f) : f.data[0] == e2e_crc(id, f);
  if (!crc_ok) {
    ++tr.c.crc_error;
    return E2eResult::kCrcError;
  }
  const std::uint8_t counter = f.data[fd ? 2 : 1] & 0x0F;
  E2eResult result = E2eResult::kOk;
  if (counter >= kCounterModulo) {
    tr.seen = false;
    ++tr.c.wrong_sequence;
    return E2eResult::kWrongSequence;
  }
  if (tr.seen) {
    const unsigned step = (counter + kCounterModulo - tr.last_counter) % kCounterModulo;
    if (step == 0) {
      result = E2eResult::kRepeated;
    } else if (step == 1) {
      result = E2eResult::kOk;
    } else if (step <= max_delta_) {
      result = E2eResult::kOkSomeLost;
      tr.c.lost += step - 1;
    } else {
      result = E2eResult::kWrongSequence;
      tr.c.lost += step - 1;
    }
  }
  tr.seen = true;
  tr.last_counter = counter;
  switch (result) {
    case E2eResult::kOk:
      ++tr.c.ok;
      break;
    case E2eResult::kOkSomeLost:
      ++tr.c.ok_some_lost;
      break;
    case E2eResult::kRepeated:
      ++tr.c.repeated;
      break;
    default:
      ++tr.c.wrong_sequence;
      break;
  }
  if (usable(result)) {
    tr.last_ok_ns = t_ns;
    tr.ever_ok = true;
    tr.in_timeout = false;
  }
  return result;
}

E2eResult E2eReceiver::receive(const CanFrame& f, std::int64_t t_ns, CanFrame& c) noexcept {
  const E2eResult r = check(f, t_ns);
  if (usable(r)) {
    if (format_ == WireFormat::kFd) {
      classic_frame_of(static_cast<MsgId>(f.id), f, c);
    } else {
      c = f;
    }
  }
  return r;
}

// A message with a timeout is silent when its last usable frame is older than the timeout; each
// silence counts once, when a poll first sees it. A message never received is in timeout from
// the first poll but not counted: there was no data to lose yet.
bool E2eReceiver::poll_timeouts(std::int64_t t_ns) noexcept {
  bool any = false;
  for (Track& tr : tracks_) {
    if (tr.timeout_ns == 0) {
      tr.in_timeout = false;
      continue;
    }
    if (!tr.ever_ok) {
      tr.in_timeout = true;
    } else {
      const bool silent = t_ns - tr.last_ok_ns > tr.timeout_ns;
      if (silent && !tr.in_timeout) {
        ++tr.c.timeouts;
      }
      tr.in_timeout = silent;
    }
    any = any || tr.in_timeout;
  }
  return any;
}

bool E2eReceiver::timed_out(MsgId id) const noexcept {
  const int i = index_of(id);
  return i >= 0 && tracks_[static_cast<std::size_t>(i)].in_timeout;
}

const E2eCounters& E2eReceiver::counters(MsgId id) const noexcept {
  static const E2eCounters kNone{};
  const int i = index_of(id);
  return i < 0 ? kNone : tracks_[static_cast<std::size_t>(i)].c;
}

E2eCounters E2eReceiver::total() const noexcept {
  E2eCounters sum;
  for (const Track& tr : tracks_) {
    sum.ok += tr.c.ok;
    sum.ok_some_lost += tr.c.ok_some_lost;
    sum.lost += tr.c.lost;
    sum.repeated += tr.c.repeated;
    sum.wrong_sequence += tr.c.wrong_sequence;
    sum.crc_error += tr.c.crc_error;
    sum.wrong_length += tr.c.wrong_length;
    sum.timeouts += tr.c.timeouts;
  }
  return sum;
}

void E2eReceiver::restart_sequences() noexcept {
  for (Track& tr : tracks_) {
    tr.seen = false;
  }
}

}  // namespace lunar::hil

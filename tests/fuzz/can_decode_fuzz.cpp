// libFuzzer target: the CAN decoder and the E2E receiver on arbitrary frames.
//
// Input: records of 13 bytes, each one frame: id (2 bytes, little-endian, not masked: ids outside
// 11 bits and outside the set are part of the game), len, flags, 8 data bytes, and the ms since
// the previous frame. The bytes after the last whole record (17 or more) feed the time tags.
//
// Besides the sanitizers (ASan, UBSan: any report is a crash), it checks what must hold:
//  - the receiver classifies every frame and its counters add up to the frames it saw;
//  - a frame decodes only under its own id, 8 bytes, classic, 11-bit;
//  - whatever decodes re-encodes (kOk), and decode(encode(decode(f))) carries every signal of f
//    bit for bit (the E2E header and the spare nibbles aside; a handover frame's own entry only);
//  - time_from_tag(tag, p, ref) has that tag;
//  - the CAN FD variant: a receiver of FD frames classifies the raw frame and the frame carried as
//    its FD frame (fd_frame_of: a good CRC-16 by construction), never refuses the latter for its
//    CRC or length, hands out exactly the classic bytes it carries, and its counts add up too.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "lunar/hil/e2e.hpp"
#include "lunar/hil/messages.hpp"
#include "lunar/hil/signals.hpp"
#include "message_fields.hpp"

namespace {

using namespace lunar::hil;

[[noreturn]] void broken(const char* what, const CanFrame& f) {
  std::fprintf(stderr, "can_decode_fuzz: %s (id 0x%X len %u flags %u)\n", what, static_cast<unsigned>(f.id),
               static_cast<unsigned>(f.len), static_cast<unsigned>(f.flags));
  std::abort();
}

/// The signals frame f of message spec carries (the E2E header and spare nibbles aside).
bool carried(const MessageSpec& spec, const SignalSpec& s, const CanFrame& f) {
  if (&s == &spec.signals[kSigCrc] || &s == &spec.signals[kSigCounter] || s.spare) {
    return false;
  }
  return s.mux < 0 || s.mux == static_cast<int>(f.data[2]);
}

template <class M>
void decode_as(const CanFrame& f, MsgId id) {
  M m{};
  CodecError err;
  const CodecStatus st = decode(f, m, &err);
  const bool own =
      f.id == static_cast<std::uint32_t>(id) && f.len == 8 && (f.flags & (CanFrame::kFd | CanFrame::kExtended)) == 0;
  if (st == CodecStatus::kOk && !own) {
    broken("decoded a frame of another id, length or format", f);
  }
  if (st != CodecStatus::kOk) {
    return;
  }
  const auto counter = static_cast<std::uint8_t>((f.data[1] & 0x0F) > 14 ? 0 : (f.data[1] & 0x0F));
  CanFrame again;
  if (encode(m, counter, again, &err) != CodecStatus::kOk) {
    std::fprintf(stderr, "can_decode_fuzz: %s: %s = %.17g does not re-encode\n", message_name(id), err.signal,
                 err.value);
    broken("a decoded message does not re-encode", f);
  }
  const MessageSpec& spec = *message_spec(id);
  for (const SignalSpec& s : spec.signals) {
    if (carried(spec, s, f) && get_bits(s, f.data.data()) != get_bits(s, again.data.data())) {
      std::fprintf(stderr, "can_decode_fuzz: %s.%s changed from 0x%llX to 0x%llX\n", message_name(id), s.name,
                   static_cast<unsigned long long>(get_bits(s, f.data.data())),
                   static_cast<unsigned long long>(get_bits(s, again.data.data())));
      broken("decode then encode changed a signal", f);
    }
  }
  if (again.data[0] != e2e_crc(id, again)) {
    broken("encode wrote a bad CRC", again);
  }
}

std::int64_t read_i64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) {
    v = (v << 8) | p[i];
  }
  return static_cast<std::int64_t>(v);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr std::size_t kRecord = 13;
  E2eReceiver rx(3);
  E2eReceiver fd_rx(3, WireFormat::kFd);
  for (const MsgId id : kAllMessages) {
    rx.set_timeout(id, 50'000'000);
  }
  std::int64_t t_ns = 0;
  std::uint64_t frames = 0;
  std::uint64_t fd_frames = 0;
  std::size_t off = 0;
  for (; off + kRecord <= size; off += kRecord) {
    CanFrame f;
    f.id = static_cast<std::uint32_t>(data[off] | (data[off + 1] << 8));
    f.len = data[off + 2];
    f.flags = data[off + 3];
    std::memcpy(f.data.data(), data + off + 4, 8);
    t_ns += static_cast<std::int64_t>(data[off + 12]) * 1'000'000;
    const E2eResult r = rx.check(f, t_ns);
    ++frames;
    if (usable(r) && f.data[0] != e2e_crc(static_cast<MsgId>(f.id), f)) {
      broken("a frame with a bad CRC was usable", f);
    }
    rx.poll_timeouts(t_ns);
    lunar::hil::test::for_each_message_type([&f](auto proto, MsgId id) { decode_as<decltype(proto)>(f, id); });
    CanFrame c;
    const E2eResult raw_fd = fd_rx.receive(f, t_ns, c);
    ++fd_frames;
    if (usable(raw_fd) && (!f.fd() || f.len != kFdFrameBytes || c.data[0] != e2e_crc(static_cast<MsgId>(f.id), c))) {
      broken("an FD receiver used a frame that is not a good FD frame", f);
    }
    if (is_known_id(f.id) && (f.flags & CanFrame::kExtended) == 0) {
      const auto id = static_cast<MsgId>(f.id);
      CanFrame wrapped;
      fd_frame_of(id, f, wrapped);
      const E2eResult r2 = fd_rx.receive(wrapped, t_ns, c);
      ++fd_frames;
      if (r2 == E2eResult::kCrcError || r2 == E2eResult::kWrongLength || r2 == E2eResult::kUnknownId) {
        broken("an FD frame of the set built by fd_frame_of was refused", wrapped);
      }
      if (usable(r2)) {
        for (std::size_t i = 1; i < kFrameBytes; ++i) {
          if (c.data[i] != f.data[i]) {
            broken("the FD frame did not carry the classic bytes", wrapped);
          }
        }
      }
    }
  }
  const E2eCounters fc = fd_rx.total();
  if (fc.ok + fc.ok_some_lost + fc.repeated + fc.wrong_sequence + fc.crc_error + fc.wrong_length +
          fd_rx.unknown_ids() !=
      fd_frames) {
    std::fprintf(stderr, "can_decode_fuzz: %llu frames to the FD receiver, not all classified\n",
                 static_cast<unsigned long long>(fd_frames));
    std::abort();
  }
  const E2eCounters c = rx.total();
  const std::uint64_t classified =
      c.ok + c.ok_some_lost + c.repeated + c.wrong_sequence + c.crc_error + c.wrong_length + rx.unknown_ids();
  if (classified != frames) {
    std::fprintf(stderr, "can_decode_fuzz: %llu frames, %llu classified\n", static_cast<unsigned long long>(frames),
                 static_cast<unsigned long long>(classified));
    std::abort();
  }
  if (size - off >= 17) {
    const std::uint8_t tag = data[off] & 0x0F;
    const std::int64_t raw_period = read_i64(data + off + 1);
    const std::int64_t period =
        static_cast<std::int64_t>(static_cast<std::uint64_t>(raw_period) % 1'000'000'000'000) + 1;
    const std::int64_t ref = read_i64(data + off + 9);
    const std::int64_t t = time_from_tag(tag, period, ref);
    if (time_tag(t, period) != tag) {
      std::fprintf(stderr, "can_decode_fuzz: time_from_tag(%u, %lld, %lld) = %lld has tag %u\n", tag,
                   static_cast<long long>(period), static_cast<long long>(ref), static_cast<long long>(t),
                   time_tag(t, period));
      std::abort();
    }
  }
  return 0;
}

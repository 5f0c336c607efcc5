// E2E protection (hil/can e2e.hpp): the sender's counters, every receiver class from a
// constructed frame sequence counted exactly, timeouts once per silence, restart, and every
// single-bit flip of a protected frame seen as a CRC error.
#include <gtest/gtest.h>

#include <random>

#include "lunar/hil/e2e.hpp"
#include "lunar/hil/messages.hpp"
#include "lunar/hil/signals.hpp"
#include "message_fields.hpp"

namespace lunar::hil {
namespace {

/// A protected frame of message id with the given counter (payload from a fixed pattern).
CanFrame frame(MsgId id, std::uint8_t counter, std::uint8_t tag = 3) {
  CanFrame f;
  f.id = static_cast<std::uint32_t>(id);
  f.len = 8;
  f.data[1] = static_cast<std::uint8_t>(tag << 4);
  for (std::size_t i = 2; i < 8; ++i) {
    f.data[i] = static_cast<std::uint8_t>(0x21 * i + counter);
  }
  e2e_protect(id, counter, f);
  return f;
}

TEST(E2eSenderTest, CountersRunZeroToFourteenPerMessage) {
  E2eSender s;
  for (int i = 0; i < 40; ++i) {
    EXPECT_EQ(s.next(MsgId::kImuDeltaVelocity), i % 15);
    if (i % 2 == 0) {
      EXPECT_EQ(s.next(MsgId::kThrustCommand), (i / 2) % 15);
    }
  }
  EXPECT_EQ(s.next(static_cast<MsgId>(0x7FF)), 0);  // not in the set
}

TEST(E2eProtectTest, KeepsTheTagNibbleAndSetsCounterAndCrc) {
  CanFrame f = frame(MsgId::kAltimeter, 9, 0xA);
  EXPECT_EQ(f.data[1], 0xA9);
  EXPECT_EQ(f.data[0], e2e_crc(MsgId::kAltimeter, f));
}

TEST(E2eReceiverTest, EveryClassFromAConstructedSequenceCountedExactly) {
  // GIVEN max_delta 3 WHEN the receiver sees, for one message: 0 1 2 | 2 (repeated) | 4 (one
  // lost) | 5 | 9 (step 4: wrong sequence, 3 lost) | 10 | a bad CRC | 7 bytes | an FD frame |
  // 11 | 13 14 0 1 (some lost, then across the wrap) | a counter of 15 | 6 (first after it)
  // and an unknown id, a 29-bit id THEN each is classified and counted as stated.
  E2eReceiver rx(3);
  const MsgId m = MsgId::kImuDeltaAngle;
  std::int64_t t = 0;
  const auto check = [&](const CanFrame& f) { return rx.check(f, t += 5'000'000); };
  EXPECT_EQ(check(frame(m, 0)), E2eResult::kOk);  // the first frame
  EXPECT_EQ(check(frame(m, 1)), E2eResult::kOk);
  EXPECT_EQ(check(frame(m, 2)), E2eResult::kOk);
  EXPECT_EQ(check(frame(m, 2)), E2eResult::kRepeated);
  EXPECT_EQ(check(frame(m, 4)), E2eResult::kOkSomeLost);
  EXPECT_EQ(check(frame(m, 5)), E2eResult::kOk);
  EXPECT_EQ(check(frame(m, 9)), E2eResult::kWrongSequence);
  EXPECT_EQ(check(frame(m, 10)), E2eResult::kOk);  // the sequence restarted from 9
  CanFrame bad = frame(m, 11);
  bad.data[5] ^= 0x10;
  EXPECT_EQ(check(bad), E2eResult::kCrcError);
  CanFrame short_frame = frame(m, 11);
  short_frame.len = 7;
  EXPECT_EQ(check(short_frame), E2eResult::kWrongLength);
  CanFrame fd = frame(m, 11);
  fd.flags = CanFrame::kFd;
  EXPECT_EQ(check(fd), E2eResult::kWrongLength);
  EXPECT_EQ(check(frame(m, 11)), E2eResult::kOk);  // errors left the reference at 10
  EXPECT_EQ(check(frame(m, 13)), E2eResult::kOkSomeLost);
  EXPECT_EQ(check(frame(m, 14)), E2eResult::kOk);
  EXPECT_EQ(check(frame(m, 0)), E2eResult::kOk);  // 14 -> 0 wraps
  EXPECT_EQ(check(frame(m, 1)), E2eResult::kOk);
  EXPECT_EQ(check(frame(m, 15)), E2eResult::kWrongSequence);  // never sent: the reference is dropped
  EXPECT_EQ(check(frame(m, 6)), E2eResult::kOk);
  CanFrame unknown = frame(m, 7);
  unknown.id = 0x7FF;
  EXPECT_EQ(check(unknown), E2eResult::kUnknownId);
  CanFrame extended = frame(m, 7);
  extended.flags = CanFrame::kExtended;
  EXPECT_EQ(check(extended), E2eResult::kUnknownId);

  const E2eCounters& c = rx.counters(m);
  EXPECT_EQ(c.ok, 10u);
  EXPECT_EQ(c.ok_some_lost, 2u);
  EXPECT_EQ(c.lost, 1u + 3u + 1u);
  EXPECT_EQ(c.repeated, 1u);
  EXPECT_EQ(c.wrong_sequence, 2u);
  EXPECT_EQ(c.crc_error, 1u);
  EXPECT_EQ(c.wrong_length, 2u);
  EXPECT_EQ(c.timeouts, 0u);
  EXPECT_EQ(rx.unknown_ids(), 2u);
  const E2eCounters total = rx.total();
  EXPECT_EQ(total.ok, c.ok);
  EXPECT_EQ(total.crc_error, c.crc_error);
  EXPECT_EQ(rx.counters(MsgId::kAltimeter).ok, 0u);
  EXPECT_EQ(rx.counters(static_cast<MsgId>(0x7FF)).ok, 0u);
}

TEST(E2eReceiverTest, MessagesAreTrackedIndependently) {
  E2eReceiver rx;
  EXPECT_EQ(rx.check(frame(MsgId::kImuDeltaVelocity, 4), 0), E2eResult::kOk);
  EXPECT_EQ(rx.check(frame(MsgId::kImuDeltaAngle, 9), 0), E2eResult::kOk);
  EXPECT_EQ(rx.check(frame(MsgId::kImuDeltaVelocity, 5), 1), E2eResult::kOk);
  EXPECT_EQ(rx.check(frame(MsgId::kImuDeltaAngle, 10), 1), E2eResult::kOk);
  EXPECT_EQ(rx.check(frame(MsgId::kImuDeltaAngle, 10), 2), E2eResult::kRepeated);
  EXPECT_EQ(rx.total().ok, 4u);
  EXPECT_EQ(rx.total().repeated, 1u);
}

TEST(E2eReceiverTest, MaxDeltaSetsTheLimitOfSomeLost) {
  for (std::uint8_t max_delta = 1; max_delta <= 14; ++max_delta) {
    for (std::uint8_t step = 1; step <= 14; ++step) {
      E2eReceiver rx(max_delta);
      rx.check(frame(MsgId::kAltimeter, 0), 0);
      const E2eResult r = rx.check(frame(MsgId::kAltimeter, step), 1);
      const E2eResult want =
          step == 1 ? E2eResult::kOk : (step <= max_delta ? E2eResult::kOkSomeLost : E2eResult::kWrongSequence);
      EXPECT_EQ(r, want) << "max_delta " << int{max_delta} << " step " << int{step};
      EXPECT_EQ(rx.counters(MsgId::kAltimeter).lost, step - 1u);
    }
  }
}

TEST(E2eReceiverTest, TimeoutsCountOncePerSilence) {
  // GIVEN a 20 ms timeout on the IMU and none on the altimeter WHEN the IMU goes silent twice
  // and a repeated frame arrives during a silence THEN two timeouts, each counted once, the
  // repeated frame ending neither; a message never seen is in timeout but not counted.
  E2eReceiver rx;
  const MsgId imu = MsgId::kImuDeltaVelocity;
  const std::int64_t ms = 1'000'000;
  rx.set_timeout(imu, 20 * ms);
  EXPECT_TRUE(rx.poll_timeouts(0));  // never seen
  EXPECT_TRUE(rx.timed_out(imu));
  EXPECT_FALSE(rx.timed_out(MsgId::kAltimeter));  // no timeout set
  EXPECT_EQ(rx.counters(imu).timeouts, 0u);
  rx.check(frame(imu, 0), 1 * ms);
  EXPECT_FALSE(rx.timed_out(imu));
  EXPECT_FALSE(rx.poll_timeouts(10 * ms));
  EXPECT_FALSE(rx.poll_timeouts(21 * ms));  // exactly 20 ms: not longer than the timeout
  EXPECT_TRUE(rx.poll_timeouts(22 * ms));
  EXPECT_EQ(rx.counters(imu).timeouts, 1u);
  EXPECT_TRUE(rx.poll_timeouts(30 * ms));
  EXPECT_EQ(rx.counters(imu).timeouts, 1u);  // the same silence
  rx.check(frame(imu, 0), 31 * ms);          // repeated: not usable, the silence goes on
  EXPECT_TRUE(rx.poll_timeouts(32 * ms));
  EXPECT_EQ(rx.counters(imu).timeouts, 1u);
  EXPECT_EQ(rx.check(frame(imu, 1), 33 * ms), E2eResult::kOk);
  EXPECT_FALSE(rx.timed_out(imu));
  EXPECT_FALSE(rx.poll_timeouts(40 * ms));
  EXPECT_TRUE(rx.poll_timeouts(60 * ms));
  EXPECT_EQ(rx.counters(imu).timeouts, 2u);
  EXPECT_EQ(rx.total().timeouts, 2u);
  rx.set_timeout(imu, 0);  // removed
  EXPECT_FALSE(rx.poll_timeouts(100 * ms));
  EXPECT_FALSE(rx.timed_out(imu));
}

TEST(E2eReceiverTest, RestartSequencesMakesTheNextFrameOfEachOk) {
  E2eReceiver rx;
  rx.check(frame(MsgId::kThrustCommand, 3), 0);
  rx.check(frame(MsgId::kThrustDirection, 3), 0);
  rx.restart_sequences();
  EXPECT_EQ(rx.check(frame(MsgId::kThrustCommand, 3), 1), E2eResult::kOk);     // would be repeated
  EXPECT_EQ(rx.check(frame(MsgId::kThrustDirection, 12), 1), E2eResult::kOk);  // would be wrong sequence
  EXPECT_EQ(rx.counters(MsgId::kThrustCommand).ok, 2u);
  EXPECT_EQ(rx.counters(MsgId::kThrustCommand).repeated, 0u);
}

TEST(E2eReceiverTest, EverySingleBitFlipOfEveryMessageIsACrcError) {
  // GIVEN a protected frame of each message (random valid values) WHEN any one of its 64 data
  // bits is flipped THEN kCrcError, every time; flipping one of the 11 id bits gives either an
  // id outside the set or another message's data id, and so kUnknownId or kCrcError.
  std::mt19937_64 rng(64);
  E2eReceiver rx;
  std::uint64_t flips = 0;
  std::uint64_t id_flips_known = 0;
  test::for_each_message_type([&](auto proto, MsgId id) {
    using M = decltype(proto);
    CanFrame good;
    ASSERT_EQ(encode(test::random_message<M>(rng), 7, good), CodecStatus::kOk);
    E2eReceiver fresh;
    ASSERT_EQ(fresh.check(good, 0), E2eResult::kOk) << message_name(id);
    for (int bit = 0; bit < 64; ++bit) {
      CanFrame f = good;
      f.data[static_cast<std::size_t>(bit / 8)] ^= static_cast<std::uint8_t>(1u << (bit % 8));
      EXPECT_EQ(rx.check(f, 0), E2eResult::kCrcError) << message_name(id) << " bit " << bit;
      ++flips;
    }
    for (int bit = 0; bit < 11; ++bit) {
      CanFrame f = good;
      f.id ^= 1u << bit;
      const E2eResult r = rx.check(f, 0);
      if (is_known_id(f.id)) {
        EXPECT_EQ(r, E2eResult::kCrcError) << message_name(id) << " id bit " << bit;
        ++id_flips_known;
      } else {
        EXPECT_EQ(r, E2eResult::kUnknownId);
      }
    }
  });
  EXPECT_EQ(flips, 64u * kMessageCount);
  EXPECT_EQ(rx.total().crc_error, flips + id_flips_known);
  EXPECT_EQ(rx.total().ok, 0u);
  EXPECT_GT(id_flips_known, 0u);
}

// ----- The CAN FD variant ------------------------------------------------------------------------

TEST(E2eFdTest, TheFdFrameCarriesTheClassicBytesOneByteUpUnderACrc16) {
  // GIVEN a protected classic frame WHEN it is put in the FD layout THEN a 12-byte FD frame with
  // the bit-rate switch, classic bytes 1..7 in bytes 2..8, bytes 9..11 zero, and in bytes 0..1
  // (low byte first) the CRC-16/CCITT-FALSE of the data id (low byte first) and bytes 2..11,
  // computed here byte string by byte string; back to classic it is the same frame again.
  const MsgId id = MsgId::kVelocimeterXY;
  const CanFrame c = frame(id, 6, 0x5);
  CanFrame fd;
  fd_frame_of(id, c, fd);
  EXPECT_EQ(fd.id, c.id);
  EXPECT_EQ(fd.len, kFdFrameBytes);
  EXPECT_EQ(fd.flags, CanFrame::kFd | CanFrame::kBrs);
  EXPECT_EQ(check_frame(fd), FrameCheck::kValid);
  for (std::size_t i = 1; i < 8; ++i) {
    EXPECT_EQ(fd.data[i + 1], c.data[i]) << "byte " << i;
  }
  for (std::size_t i = kFdReservedFrom; i < kFdFrameBytes; ++i) {
    EXPECT_EQ(fd.data[i], 0) << "reserved byte " << i;
  }
  const std::uint16_t did = data_id(id);
  std::uint8_t bytes[12] = {static_cast<std::uint8_t>(did & 0xFF), static_cast<std::uint8_t>(did >> 8)};
  for (std::size_t i = 2; i < 12; ++i) {
    bytes[i] = fd.data[i];
  }
  const std::uint16_t crc = crc16_ccitt_false(bytes, sizeof bytes);
  EXPECT_EQ(fd.data[0], crc & 0xFF);
  EXPECT_EQ(fd.data[1], crc >> 8);
  CanFrame back;
  classic_frame_of(id, fd, back);
  EXPECT_EQ(back, c);
  // e2e_protect with the wire format gives the same frame from the unprotected one.
  CanFrame raw = c;
  raw.data[0] = 0;
  raw.data[1] &= 0xF0;
  e2e_protect(WireFormat::kFd, id, 6, raw);
  EXPECT_EQ(raw, fd);
}

TEST(E2eFdTest, AnFdReceiverClassifiesAsTheClassicOneAndTakesOnlyFdFrames) {
  // GIVEN receivers of each format WHEN each sees the other's frames, or an FD frame of 8 bytes or
  // without the bit-rate switch THEN kWrongLength; the FD
  // receiver counts its sequence as the classic one does (0 1 1 3: ok ok repeated some-lost) and
  // hands out the classic frame the FD frame carries.
  const MsgId m = MsgId::kThrustCommand;
  E2eReceiver fd_rx(3, WireFormat::kFd);
  E2eReceiver classic_rx(3, WireFormat::kClassic);
  EXPECT_EQ(fd_rx.format(), WireFormat::kFd);
  const auto fd_of = [m](std::uint8_t counter) {
    CanFrame f;
    fd_frame_of(m, frame(m, counter), f);
    return f;
  };
  EXPECT_EQ(fd_rx.check(frame(m, 0), 0), E2eResult::kWrongLength);
  EXPECT_EQ(classic_rx.check(fd_of(0), 0), E2eResult::kWrongLength);
  CanFrame short_fd = fd_of(0);
  short_fd.len = 8;
  EXPECT_EQ(fd_rx.check(short_fd, 0), E2eResult::kWrongLength);
  CanFrame no_brs = fd_of(0);  // an FD frame without the bit-rate switch: not the FD variant's
  no_brs.flags = CanFrame::kFd;
  EXPECT_EQ(fd_rx.check(no_brs, 0), E2eResult::kWrongLength);
  CanFrame c;
  EXPECT_EQ(fd_rx.receive(fd_of(0), 1, c), E2eResult::kOk);
  EXPECT_EQ(c, frame(m, 0));
  EXPECT_EQ(fd_rx.receive(fd_of(1), 2, c), E2eResult::kOk);
  EXPECT_EQ(fd_rx.receive(fd_of(1), 3, c), E2eResult::kRepeated);
  EXPECT_EQ(fd_rx.receive(fd_of(3), 4, c), E2eResult::kOkSomeLost);
  const E2eCounters& k = fd_rx.counters(m);
  EXPECT_EQ(k.ok, 2u);
  EXPECT_EQ(k.repeated, 1u);
  EXPECT_EQ(k.ok_some_lost, 1u);
  EXPECT_EQ(k.lost, 1u);
  EXPECT_EQ(k.wrong_length, 3u);
  EXPECT_EQ(classic_rx.counters(m).wrong_length, 1u);
}

TEST(E2eFdTest, EverySingleBitFlipOfEveryFdMessageIsACrcError) {
  // GIVEN the FD frame of each message WHEN any one of its 96 data bits is flipped (the reserved
  // bytes included) THEN kCrcError, every time.
  std::mt19937_64 rng(96);
  E2eReceiver rx(3, WireFormat::kFd);
  std::uint64_t flips = 0;
  test::for_each_message_type([&](auto proto, MsgId id) {
    using M = decltype(proto);
    CanFrame c;
    ASSERT_EQ(encode(test::random_message<M>(rng), 0, c), CodecStatus::kOk);
    e2e_protect(WireFormat::kFd, id, 7, c);
    E2eReceiver fresh(3, WireFormat::kFd);
    ASSERT_EQ(fresh.check(c, 0), E2eResult::kOk) << message_name(id);
    for (int bit = 0; bit < 8 * kFdFrameBytes; ++bit) {
      CanFrame f = c;
      f.data[static_cast<std::size_t>(bit / 8)] ^= static_cast<std::uint8_t>(1u << (bit % 8));
      EXPECT_EQ(rx.check(f, 0), E2eResult::kCrcError) << message_name(id) << " bit " << bit;
      ++flips;
    }
  });
  EXPECT_EQ(flips, 96u * kMessageCount);
  EXPECT_EQ(rx.total().crc_error, flips);
}

TEST(CanFrameWireTimeTest, ClassicAndFdFramesAtTheirBitRates) {
  // GIVEN an 8-byte classic frame and a 12-byte FD frame WHEN timed at 1 Mbit/s (FD data 5 Mbit/s)
  // THEN 135 us (64 + 44 + 24 stuff + 3 bits) and 34 bits at 1 Mbit/s + 153 bits at 5 Mbit/s
  // (5 + 96 + 25 stuff + 4 + 17 + 6 fixed stuff): 64.6 us; without BRS all 187 at 1 Mbit/s.
  CanFrame c;
  c.len = 8;
  EXPECT_DOUBLE_EQ(frame_wire_time_s(c, 1e6, 5e6), 135e-6);
  CanFrame fd;
  fd.len = 12;
  fd.flags = CanFrame::kFd | CanFrame::kBrs;
  EXPECT_NEAR(frame_wire_time_s(fd, 1e6, 5e6), 34e-6 + 153e-6 / 5.0, 1e-12);
  fd.flags = CanFrame::kFd;
  EXPECT_NEAR(frame_wire_time_s(fd, 1e6, 5e6), 187e-6, 1e-12);
  EXPECT_STREQ(wire_format_name(WireFormat::kFd), "CAN FD");
}

TEST(E2eReceiverTest, ResultNames) {
  EXPECT_STREQ(e2e_result_name(E2eResult::kOk), "ok");
  EXPECT_STREQ(e2e_result_name(E2eResult::kCrcError), "CRC error");
  EXPECT_STREQ(e2e_result_name(E2eResult::kWrongSequence), "wrong sequence");
  EXPECT_TRUE(usable(E2eResult::kOkSomeLost));
  EXPECT_FALSE(usable(E2eResult::kRepeated));
}

}  // namespace
}  // namespace lunar::hil

// The board protocol end to end in one process: the bridge's core and the board's firmware with
// every frame encoded, protected and decoded, flying whole scenarios against the plant and the
// sensor cores. What the message set's quantisation does to a landing, and what the E2E checks
// and the guidance do with lost and corrupted frames.
#include "can_loop.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>

#include "lunar/bench/flight.hpp"
#include "lunar/bench/inprocess.hpp"
#include "lunar/common/scenario.hpp"
#include "lunar/hil/messages.hpp"

namespace lunar::hil::test {
namespace {

Scenario scenario(const std::string& name) {
  return load_scenario(std::string(LUNAR_SOURCE_DIR) + "/deploy/scenarios/" + name + ".yaml");
}

void print(const char* what, const Touchdown& t) {
  std::printf("%s: v_down %.4f m/s, v_h %.4f m/s, tilt %.3f deg, miss %.3f m, propellant left %.3f kg, t %.3f s\n",
              what, t.vertical_speed_mps, t.horizontal_speed_mps, t.tilt_deg, t.miss_distance_m, t.propellant_left_kg,
              t.time_s);
}

// The bound the CAN quantisation may move a touchdown by, from the nominal descent (907 s) and the
// STIM300 one: the commands (throttle 2e-5, direction 3e-5 rad) and the IMU increments (1e-5 m/s,
// 2e-6 rad, the rounding remainder carried into the next sample) are far below the sensors'
// own errors, and the closed loop corrects what is left; see hil/dbc/README.md.
constexpr double kSpeedBound_mps = 0.05;
constexpr double kMissBound_m = 5.0;
constexpr double kPropellantBound_kg = 1.0;

void expect_same_landing(const std::string& name, WireFormat wire = WireFormat::kClassic) {
  const Scenario sc = scenario(name);
  const guidance::Config flight = bench::load_flight_for(sc);
  const bench::InprocessResult direct = bench::run_inprocess(sc, flight);
  CanLoop can(flight, true, wire);
  const bench::InprocessResult over_can = bench::run_inprocess(sc, flight, can);
  ASSERT_TRUE(direct.touchdown && over_can.touchdown);
  print((name + " direct").c_str(), *direct.touchdown);
  print((name + " over CAN").c_str(), *over_can.touchdown);
  EXPECT_EQ(over_can.touchdown->reason, EndReason::kContact);
  EXPECT_NEAR(over_can.touchdown->vertical_speed_mps, direct.touchdown->vertical_speed_mps, kSpeedBound_mps);
  EXPECT_NEAR(over_can.touchdown->horizontal_speed_mps, direct.touchdown->horizontal_speed_mps, kSpeedBound_mps);
  EXPECT_NEAR(over_can.touchdown->miss_distance_m, direct.touchdown->miss_distance_m, kMissBound_m);
  EXPECT_NEAR(over_can.touchdown->propellant_left_kg, direct.touchdown->propellant_left_kg, kPropellantBound_kg);
  // A clean link: every frame of both directions good, no cycle held or incomplete.
  const E2eCounters b = can.bridge().receiver().total();
  const E2eCounters f = can.board().receiver().total();
  EXPECT_EQ(b.crc_error + b.wrong_sequence + b.repeated + b.lost, 0u);
  EXPECT_EQ(f.crc_error + f.wrong_sequence + f.repeated + f.lost, 0u);
  EXPECT_EQ(can.bridge().counters().cycles_held, 0u);
  EXPECT_EQ(can.bridge().counters().cycles_incomplete, 0u);
  EXPECT_EQ(can.bridge().counters().encode_errors, 0u);
  EXPECT_EQ(can.missed(), 0u);
  EXPECT_GT(can.board().counters().cycles, 40000u);
  EXPECT_TRUE(can.all_frames_of_the_wire_format()) << wire_format_name(wire);
  EXPECT_GT(b.ok, 0u);
  EXPECT_GT(f.ok, 0u);
}

TEST(CanLoopTest, NominalLandsAsWithoutCanWithinTheQuantisationBound) {
  expect_same_landing("nominal");
}

// The CAN FD variant carries the same signals: the same bound, every frame a 12-byte FD frame.
TEST(CanLoopTest, NominalOverCanFdLandsAsWithoutCanWithinTheQuantisationBound) {
  expect_same_landing("nominal", WireFormat::kFd);
}

TEST(CanLoopTest, Stim300LandsAsWithoutCanWithinTheQuantisationBound) {
  expect_same_landing("nominal-stim300");
}

/// GIVEN the nominal descent WHEN the IMU frames to the board are lost for `loss_ms` from 500 s
/// (braking) THEN the board counts exactly the lost frames and either rides through or goes to
/// safe mode.
struct LossRun {
  bench::InprocessResult r;
  std::uint64_t dropped = 0;
  std::uint64_t lost_counted = 0;
  std::uint64_t imu_gaps = 0;
  bool safe_mode_seen = false;
};

LossRun fly_with_imu_loss(std::int64_t loss_ns) {
  const Scenario sc = scenario("nominal");
  const guidance::Config flight = bench::load_flight_for(sc);
  CanLoop can(flight);
  LossRun out;
  constexpr std::int64_t kFrom_ns = 500'000'000'000;
  can.set_fault([&](CanFrame& f, bool to_board, std::int64_t t_ns) {
    const bool imu = f.id == static_cast<std::uint32_t>(MsgId::kImuDeltaVelocity) ||
                     f.id == static_cast<std::uint32_t>(MsgId::kImuDeltaAngle);
    if (to_board && imu && t_ns >= kFrom_ns && t_ns < kFrom_ns + loss_ns) {
      ++out.dropped;
      return false;
    }
    return true;
  });
  struct Watch : bench::FlightComputer {
    CanLoop& inner;
    LossRun& o;
    Watch(CanLoop& c, LossRun& r) : inner(c), o(r) {}
    void handover(const guidance::Handover& h) override { inner.handover(h); }
    void enqueue(const guidance::OperatorCommand& c) override { inner.enqueue(c); }
    guidance::Outputs step(std::int64_t t, const guidance::Inputs& in) override {
      guidance::Outputs out = inner.step(t, in);
      o.safe_mode_seen = o.safe_mode_seen || out.status.safe_mode;
      o.imu_gaps = out.status.imu_gaps;
      return out;
    }
  } watch(can, out);
  out.r = bench::run_inprocess(sc, flight, watch);
  const E2eCounters dv = can.board().receiver().counters(MsgId::kImuDeltaVelocity);
  const E2eCounters da = can.board().receiver().counters(MsgId::kImuDeltaAngle);
  out.lost_counted = dv.lost + da.lost;
  return out;
}

TEST(CanLoopTest, ShortImuLossIsCountedExactlyAndRiddenThrough) {
  const LossRun l = fly_with_imu_loss(60'000'000);  // 60 ms: 12 samples, 24 frames
  EXPECT_EQ(l.dropped, 24u);
  // The counter steps over 12 frames of each message: more than the receiver's max delta, so the
  // first frame after the gap restarts the sequence and the gap is counted as lost frames.
  EXPECT_EQ(l.lost_counted, 24u);
  EXPECT_FALSE(l.safe_mode_seen);
  EXPECT_GE(l.imu_gaps, 1u);
  ASSERT_TRUE(l.r.touchdown);
  EXPECT_EQ(l.r.touchdown->reason, EndReason::kContact);
  EXPECT_LT(l.r.touchdown->vertical_speed_mps, 1.0);
}

TEST(CanLoopTest, LongImuLossPutsTheBoardInSafeMode) {
  const LossRun l = fly_with_imu_loss(2'000'000'000);  // 2 s: 400 samples
  EXPECT_EQ(l.dropped, 800u);
  EXPECT_TRUE(l.safe_mode_seen);
}

/// The terminal descent of the hil tests (1.5 km to touchdown, 80 s, every rate 25 Hz), with
/// frames held back for the 100 ms of sim time from 30 s (3 guidance cycles) in one direction,
/// then let through in a burst: what a bus-off and its recovery (restart-ms 100) do.
struct HoldRun {
  std::unique_ptr<CanLoop> can;
  bench::InprocessResult r;
  std::uint64_t held = 0;
  std::uint64_t held_outputs = 0;  ///< of the held frames, the board's cycle outputs
  std::uint64_t held_syncs = 0;    ///< of the held frames, CycleSyncs
};
constexpr std::int64_t kHoldFrom_ns = 30'000'000'000;
constexpr std::int64_t kHoldFor_ns = 100'000'000;
constexpr std::uint64_t kHeldCycles = 3;  // 30.00, 30.04, 30.08 s

bool is_cycle_output(std::uint32_t id) {
  return id == static_cast<std::uint32_t>(MsgId::kThrustCommand) ||
         id == static_cast<std::uint32_t>(MsgId::kThrustDirection) || (id >= 0x110 && id <= 0x125);
}

HoldRun fly_terminal_with_hold(bool to_board_held) {
  const Scenario sc = load_scenario(std::string(LUNAR_SOURCE_DIR) + "/tests/hil/scenarios/terminal.yaml");
  const guidance::Config flight = bench::load_flight_for(sc);
  HoldRun out;
  out.can = std::make_unique<CanLoop>(flight);
  CanLoop& can = *out.can;
  can.set_hold([&out, to_board_held](const CanFrame& f, bool to_board, std::int64_t t_ns) {
    const bool hold = to_board == to_board_held && t_ns >= kHoldFrom_ns && t_ns < kHoldFrom_ns + kHoldFor_ns;
    if (hold) {
      ++out.held;
      out.held_outputs += is_cycle_output(f.id) ? 1 : 0;
      out.held_syncs += f.id == static_cast<std::uint32_t>(MsgId::kCycleSync) ? 1 : 0;
    }
    return hold;
  });
  out.r = bench::run_inprocess(sc, flight, can);
  can.set_hold(nullptr);  // it refers to out, which the caller gets moved
  return out;
}

/// The flight ended on the ground, softly.
void expect_soft_landing(const bench::InprocessResult& r) {
  ASSERT_TRUE(r.touchdown);
  EXPECT_EQ(r.touchdown->reason, EndReason::kContact);
  EXPECT_LT(r.touchdown->vertical_speed_mps, 1.0);
}

TEST(CanLoopTest, BoardFramesOlderThanTheirLifetimeAfterARecoveryAreDroppedAndCountedNotReplayed) {
  // GIVEN lockstep with a 100 ms frame lifetime and a 500 ms cycle timeout (the bridge's real-time
  // values) WHEN every board frame of the 3 cycles from 30 s (their 15 outputs, heartbeats,
  // diagnostics) waits in the bridge's socket and is handled in one burst at the next cycle THEN
  // every one older than its lifetime by then (all the outputs, all but the newest heartbeat) is
  // dropped and counted as stale, none is used: those 3 cycles are published as held (the last
  // command kept), the board is counted lost once (1.5 s without a heartbeat), and it lands.
  const HoldRun h = fly_terminal_with_hold(false);
  const CanLoop* can = h.can.get();
  const bridge::BridgeCounters& k = can->bridge().counters();
  std::printf("held %llu board frames (%llu cycle outputs); stale %llu, held cycles %llu, late %llu, board lost %llu\n",
              static_cast<unsigned long long>(h.held), static_cast<unsigned long long>(h.held_outputs),
              static_cast<unsigned long long>(k.stale_dropped), static_cast<unsigned long long>(k.cycles_held),
              static_cast<unsigned long long>(k.late_dropped), static_cast<unsigned long long>(k.board_lost));
  EXPECT_EQ(h.held_outputs, kHeldCycles * 15u);
  EXPECT_GT(h.held, h.held_outputs);
  EXPECT_EQ(k.stale_dropped, can->released_past_lifetime());
  EXPECT_GE(k.stale_dropped, h.held_outputs);
  EXPECT_EQ(k.cycles_held, kHeldCycles);
  EXPECT_EQ(k.late_dropped, 0u);
  EXPECT_EQ(k.board_lost, 1u);
  EXPECT_EQ(can->bridge().receiver().total().crc_error, 0u);
  expect_soft_landing(h.r);
}

TEST(CanLoopTest, ABurstOfOldCyclesToTheBoardAfterARecoveryNeverReachesThePlant) {
  // GIVEN lockstep WHEN every frame to the board of the 3 cycles from 30 s (CycleSyncs and
  // samples) waits in the bridge's transmit queue and reaches the board in one burst at the next
  // cycle THEN the bridge publishes those 3 cycles as held, and the outputs the board computes
  // for the old cycles in the burst are dropped as late, every one: none reaches the plant.
  const HoldRun h = fly_terminal_with_hold(true);
  const CanLoop* can = h.can.get();
  const bridge::BridgeCounters& k = can->bridge().counters();
  std::printf("held %llu frames to the board (%llu CycleSyncs); held cycles %llu, late %llu, stale %llu\n",
              static_cast<unsigned long long>(h.held), static_cast<unsigned long long>(h.held_syncs),
              static_cast<unsigned long long>(k.cycles_held), static_cast<unsigned long long>(k.late_dropped),
              static_cast<unsigned long long>(k.stale_dropped));
  EXPECT_EQ(h.held_syncs, kHeldCycles);
  EXPECT_EQ(k.cycles_held, kHeldCycles);
  EXPECT_EQ(k.late_dropped, kHeldCycles * 15u);
  EXPECT_EQ(k.stale_dropped, 0u);
  expect_soft_landing(h.r);
}

TEST(CanLoopTest, CorruptedFramesAreCountedAsCrcErrorsExactlyAndNeverUsed) {
  const Scenario sc = scenario("nominal");
  const guidance::Config flight = bench::load_flight_for(sc);
  CanLoop can(flight);
  std::uint64_t corrupted_alt = 0;
  std::uint64_t corrupted_cmd = 0;
  can.set_fault([&](CanFrame& f, bool to_board, std::int64_t t_ns) {
    // Every 7th altimeter frame to the board between 800 s and 850 s, and the thrust command of
    // every 50th cycle from the board between 100 s and 200 s: one data bit flipped.
    if (to_board && f.id == static_cast<std::uint32_t>(MsgId::kAltimeter) && t_ns >= 800'000'000'000 &&
        t_ns < 850'000'000'000 && (t_ns / 50'000'000) % 7 == 0) {
      f.data[3] ^= 0x10;
      ++corrupted_alt;
    }
    if (!to_board && f.id == static_cast<std::uint32_t>(MsgId::kThrustCommand) && t_ns >= 100'000'000'000 &&
        t_ns < 200'000'000'000 && (t_ns / 20'000'000) % 50 == 0) {
      f.data[4] ^= 0x01;
      ++corrupted_cmd;
    }
    return true;
  });
  const bench::InprocessResult r = bench::run_inprocess(sc, flight, can);
  ASSERT_TRUE(r.touchdown);
  EXPECT_GT(corrupted_alt, 10u);
  EXPECT_GT(corrupted_cmd, 10u);
  EXPECT_EQ(can.board().receiver().counters(MsgId::kAltimeter).crc_error, corrupted_alt);
  EXPECT_EQ(can.bridge().receiver().counters(MsgId::kThrustCommand).crc_error, corrupted_cmd);
  EXPECT_EQ(can.bridge().receiver().total().crc_error, corrupted_cmd);
  EXPECT_EQ(can.board().receiver().total().crc_error, corrupted_alt);
  // A cycle whose command was corrupted never completes: held after the timeout, never a wrong value.
  EXPECT_EQ(can.bridge().counters().cycles_held, corrupted_cmd);
  EXPECT_EQ(r.touchdown->reason, EndReason::kContact);
  EXPECT_LT(r.touchdown->vertical_speed_mps, 1.0);
}

}  // namespace
}  // namespace lunar::hil::test

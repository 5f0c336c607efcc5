#include "lunar/monitor/monitor_core.hpp"

#include <gtest/gtest.h>

namespace lunar::monitor {
namespace {

TEST(MonitorCoreTest, SequenceGapsAndReorderingAreCountedPerStream) {
  StreamTracker t;
  const std::uint8_t b[2] = {1, 2};
  t.add("lunar/ImuSample", "imu", 1, 0, b, 2);
  t.add("lunar/ImuSample", "imu", 2, 5, b, 2);
  t.add("lunar/ImuSample", "imu", 5, 20, b, 2);    // 3 and 4 missing
  t.add("lunar/ImuSample", "imu", 5, 20, b, 2);    // repeated
  t.add("lunar/ImuSample", "imu", 2, 5, b, 2);     // repeated again, older: each repeat counts
  t.add("lunar/ImuSample", "imu", 6, 25, b, 2);    // the next after the highest: no gap
  t.add("lunar/TruthState", "plant", 3, 0, b, 2);  // 1 and 2 never arrived
  EXPECT_EQ(t.streams().at("lunar/ImuSample/imu").gaps, 2u);
  EXPECT_EQ(t.streams().at("lunar/ImuSample/imu").out_of_order, 2u);
  EXPECT_EQ(t.streams().at("lunar/ImuSample/imu").last_seq, 6u);
  EXPECT_EQ(t.streams().at("lunar/ImuSample/imu").last_sim_time_ns, 25);
  EXPECT_EQ(t.streams().at("lunar/TruthState/plant").gaps, 2u);
  EXPECT_EQ(t.total_gaps(), 4u);
  EXPECT_EQ(t.total_samples(), 7u);
  EXPECT_EQ(t.total_non_finite(), 0u);
}

// GIVEN samples with a NaN or an infinity (NonFiniteCheck said so) WHEN they are added THEN they
// are recorded like any other (counted, in the digest, in sequence) and counted per stream as
// non-finite.
TEST(MonitorCoreTest, NonFiniteSamplesAreRecordedAndCountedPerStream) {
  StreamTracker a;
  StreamTracker b;
  const std::uint8_t x[2] = {1, 2};
  a.add("lunar/ImuSample", "imu", 1, 0, x, 2);
  a.add("lunar/ImuSample", "imu", 2, 5, x, 2, false);
  a.add("lunar/NavState", "guidance", 1, 0, x, 2, false);
  b.add("lunar/ImuSample", "imu", 1, 0, x, 2);
  b.add("lunar/ImuSample", "imu", 2, 5, x, 2);
  b.add("lunar/NavState", "guidance", 1, 0, x, 2);
  EXPECT_EQ(a.streams().at("lunar/ImuSample/imu").non_finite, 1u);
  EXPECT_EQ(a.streams().at("lunar/NavState/guidance").non_finite, 1u);
  EXPECT_EQ(a.total_non_finite(), 2u);
  EXPECT_EQ(a.total_samples(), 3u);
  EXPECT_EQ(a.total_gaps(), 0u);
  EXPECT_EQ(a.combined_digest(), b.combined_digest());  // the same bytes recorded
  EXPECT_EQ(b.total_non_finite(), 0u);
}

// A recorder restarted mid-run (a new segment) finds every writer well into its sequence: what
// came before its first sample is before_first, not a gap; a gap after it still is one.
TEST(MonitorCoreTest, ARecorderThatJoinedMidRunCountsWhatCameBeforeItApartFromGaps) {
  StreamTracker t(true);
  const std::uint8_t b[2] = {1, 2};
  t.add("lunar/TruthState", "plant", 4001, 0, b, 2);
  t.add("lunar/TruthState", "plant", 4002, 5, b, 2);
  t.add("lunar/TruthState", "plant", 4005, 20, b, 2);  // 4003 and 4004 missing
  t.add("lunar/ImuSample", "imu", 1, 0, b, 2);         // a writer that started after it
  const StreamStats& truth = t.streams().at("lunar/TruthState/plant");
  EXPECT_EQ(truth.first_seq, 4001u);
  EXPECT_EQ(truth.before_first, 4000u);
  EXPECT_EQ(truth.gaps, 2u);
  EXPECT_EQ(t.streams().at("lunar/ImuSample/imu").before_first, 0u);
  EXPECT_EQ(t.total_before_first(), 4000u);
  EXPECT_EQ(t.total_gaps(), 2u);
  StreamTracker first;  // the run's first recorder: the same start is a gap
  first.add("lunar/TruthState", "plant", 4001, 0, b, 2);
  EXPECT_EQ(first.total_gaps(), 4000u);
  EXPECT_EQ(first.total_before_first(), 0u);
}

TEST(MonitorCoreTest, DigestDependsOnEveryByteAndOnOrder) {
  const std::uint8_t a[3] = {1, 2, 3};
  const std::uint8_t b[3] = {1, 2, 4};
  StreamTracker x;
  StreamTracker y;
  StreamTracker z;
  x.add("t", "s", 1, 0, a, 3);
  x.add("t", "s", 2, 0, b, 3);
  y.add("t", "s", 1, 0, a, 3);
  y.add("t", "s", 2, 0, b, 3);
  z.add("t", "s", 1, 0, b, 3);
  z.add("t", "s", 2, 0, a, 3);
  EXPECT_EQ(x.combined_digest(), y.combined_digest());
  EXPECT_NE(x.combined_digest(), z.combined_digest());
}

TEST(MonitorCoreTest, LivenessReportsProcessesThatWentQuiet) {
  Liveness l(2'000'000'000);
  l.heard("plant", 0);
  l.heard("imu", 1'500'000'000);
  const auto stale = l.stale(3'000'000'000);
  ASSERT_EQ(stale.size(), 1u);
  EXPECT_EQ(stale[0], "plant");
  EXPECT_FALSE(l.known("guidance"));
}

}  // namespace
}  // namespace lunar::monitor

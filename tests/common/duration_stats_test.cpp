#include "lunar/common/duration_stats.hpp"

#include <gtest/gtest.h>

namespace lunar {
namespace {

TEST(DurationStatsTest, PercentilesAreNearestRankInMicroseconds) {
  DurationStats d;
  EXPECT_EQ(d.percentile_us(50), 0.0);  // empty
  EXPECT_EQ(d.max_us(), 0.0);
  for (int i = 100; i >= 1; --i) {
    d.add(i * 1000LL);  // 1 .. 100 us, in reverse
  }
  EXPECT_EQ(d.size(), 100u);
  EXPECT_DOUBLE_EQ(d.percentile_us(0), 1.0);
  EXPECT_DOUBLE_EQ(d.percentile_us(50), 51.0);  // rank round(0.5 * 99) = 50: the 51st value
  EXPECT_DOUBLE_EQ(d.percentile_us(99), 99.0);
  EXPECT_DOUBLE_EQ(d.percentile_us(100), 100.0);
  EXPECT_DOUBLE_EQ(d.max_us(), 100.0);
}

TEST(DurationStatsTest, BeyondItsCapacityItCountsAndKeepsTheMaximum) {
  DurationStats d(3);
  for (std::int64_t ns : {5000, 1000, 3000, 9000, 2000}) {
    d.add(ns);
  }
  EXPECT_EQ(d.size(), 5u);
  EXPECT_DOUBLE_EQ(d.max_us(), 9.0);            // the 4th sample, not kept, still the maximum
  EXPECT_DOUBLE_EQ(d.percentile_us(100), 5.0);  // percentiles over the 3 kept
  d.clear();
  EXPECT_EQ(d.size(), 0u);
  EXPECT_EQ(d.max_us(), 0.0);
}

TEST(DurationStatsTest, NegativeDurationsAreKept) {
  DurationStats d;
  d.add(-2000);  // a step started before its deadline
  d.add(-1000);
  EXPECT_DOUBLE_EQ(d.max_us(), -1.0);
  EXPECT_DOUBLE_EQ(d.percentile_us(0), -2.0);
}

}  // namespace
}  // namespace lunar

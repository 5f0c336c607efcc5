#include "lunar/common/outcome.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace lunar {
namespace {

TEST(OutcomeTest, CrashEnvelopeDecidesLandedOrCrashed) {
  CrashConfig crash;  // 3 m/s, 2 m/s, 15 deg
  Touchdown td;
  td.vertical_speed_mps = 2.9;
  EXPECT_EQ(judge(td, crash), Verdict::kLanded);
  td.vertical_speed_mps = 3.1;
  EXPECT_EQ(judge(td, crash), Verdict::kCrashed);
  td.vertical_speed_mps = 1.0;
  td.tilt_deg = 20.0;
  EXPECT_EQ(judge(td, crash), Verdict::kCrashed);
  td.reason = EndReason::kTimeLimit;
  EXPECT_EQ(judge(td, crash), Verdict::kNoTouchdown);
  EXPECT_STREQ(verdict_name(Verdict::kNoTouchdown), "no_touchdown");
}

TEST(OutcomeTest, LimitsPassOnlyWithinBoundAndFailWithoutTouchdown) {
  LimitsConfig limits;
  limits.vertical_speed_mps = 1.0;
  limits.miss_distance_m = 10.0;
  Touchdown td;
  td.vertical_speed_mps = 0.9;
  td.miss_distance_m = 12.0;
  const auto r = check_limits(&td, limits);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].name, "vertical_speed_mps");
  EXPECT_TRUE(r[0].pass);
  EXPECT_FALSE(r[1].pass);
  const auto none = check_limits(nullptr, limits);
  ASSERT_EQ(none.size(), 2u);
  EXPECT_FALSE(none[0].pass);
  EXPECT_TRUE(std::isnan(none[0].value));
}

}  // namespace
}  // namespace lunar

// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/onboard/paper_policy.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace tofpilot::onboard {
namespace {

ZoneGroup group(int d, int top, int bottom, int left, int right, float mean_row, float mean_col) {
  ZoneGroup g;
  g.min_distance_mm = static_cast<std::int16_t>(d);
  g.pixel_count = 4;
  g.top_row = static_cast<std::uint8_t>(top);
  g.bottom_row = static_cast<std::uint8_t>(bottom);
  g.left_col = static_cast<std::uint8_t>(left);
  g.right_col = static_cast<std::uint8_t>(right);
  g.mean_row = mean_row;
  g.mean_col = mean_col;
  return g;
}

// A group right in the middle (rows 3-4, cols 3-4), mean column 3.5 (turn left).
ZoneGroup centre(int d) { return group(d, 3, 4, 3, 4, 3.5f, 3.5f); }

FrameFeatures with_target(const ZoneGroup& g) {
  FrameFeatures f;
  f.group_count = 1;
  f.has_target = true;
  f.target = g;
  return f;
}

const PaperPolicy kPolicy{};

TEST(PaperPolicyTest, FearBacksOffAtOrBelowFearDistanceInAnyZone) {
  for (const ZoneGroup& g :
       {centre(150), group(0, 0, 0, 0, 1, 0.0f, 0.5f), group(100, 6, 7, 0, 7, 6.5f, 3.5f)}) {
    const PolicyCommand c = kPolicy.decide_stateless(g);
    EXPECT_EQ(c.branch, Branch::kFear);
    EXPECT_FLOAT_EQ(c.vx, -0.2f);
    EXPECT_EQ(c.turn_raw, 0.0f);
  }
  EXPECT_NE(kPolicy.decide_stateless(centre(151)).branch, Branch::kFear);
}

TEST(PaperPolicyTest, FloorGroupBelowFortyCentimetresClimbs) {
  const PolicyCommand c = kPolicy.decide_stateless(group(399, 6, 7, 0, 7, 6.5f, 3.5f));
  EXPECT_EQ(c.branch, Branch::kGround);
  EXPECT_EQ(c.vx, 0.0f);
  EXPECT_FLOAT_EQ(c.vz, 0.2f);
  // At 400 mm it is no longer "ground" and falls through to the front-object rules
  EXPECT_NE(kPolicy.decide_stateless(group(400, 6, 7, 0, 7, 6.5f, 3.5f)).branch, Branch::kGround);
  // A floor group reaching up into row 5 overlaps the danger zone instead (firmware quirk)
  EXPECT_EQ(kPolicy.decide_stateless(group(655, 5, 7, 0, 7, 6.3f, 3.3f)).branch,
            Branch::kDangerSlow);
}

TEST(PaperPolicyTest, CeilingGroupBelowSixtyCentimetresDescends) {
  const PolicyCommand c = kPolicy.decide_stateless(group(353, 0, 0, 1, 2, 0.0f, 1.5f));
  EXPECT_EQ(c.branch, Branch::kCeiling);
  EXPECT_FLOAT_EQ(c.vz, -0.5f);
  EXPECT_EQ(c.vx, 0.0f);
  EXPECT_NE(kPolicy.decide_stateless(group(600, 0, 2, 0, 7, 1.0f, 3.5f)).branch, Branch::kCeiling);
}

TEST(PaperPolicyTest, DangerZoneBandsHaveTheFirmwareSlopes) {
  // stop band: (150, 400]
  PolicyCommand c = kPolicy.decide_stateless(centre(400));
  EXPECT_EQ(c.branch, Branch::kDangerStop);
  EXPECT_EQ(c.vx, 0.0f);
  EXPECT_EQ(c.turn_raw, 1.0f);
  // slow band: (400, 700], 0.7 per metre
  c = kPolicy.decide_stateless(centre(655));
  EXPECT_EQ(c.branch, Branch::kDangerSlow);
  EXPECT_EQ(c.vx, (255.0f / 1000.0f) * 0.7f);
  EXPECT_EQ(c.turn_raw, 1.0f);
  // medium band: (700, 1400), 0.21 + 1.0 per metre
  c = kPolicy.decide_stateless(centre(1376));
  EXPECT_EQ(c.branch, Branch::kDangerMedium);
  EXPECT_EQ(c.vx, (676.0f / 1000.0f) * 1.0f + (300.0f / 1000.0f) * 0.7f);
  EXPECT_FLOAT_EQ(c.turn_raw, 0.7f);
  // continuous at 700 mm
  EXPECT_NEAR(kPolicy.decide_stateless(centre(700)).vx, kPolicy.decide_stateless(centre(701)).vx,
              2e-3);
}

TEST(PaperPolicyTest, CeilingRuleTakesPrecedenceOverTheCautionZone) {
  // A group wholly in rows 0-2 at 300 mm also touches the caution zone: ceiling wins
  EXPECT_EQ(kPolicy.decide_stateless(group(300, 2, 2, 2, 3, 2.0f, 2.5f)).branch, Branch::kCeiling);
}

TEST(PaperPolicyTest, CautionZoneHasOneSlope) {
  // rows 2-5 / cols 2-5 but not the danger box: a group in rows 2-3 of column 2
  const ZoneGroup g = group(900, 2, 3, 2, 2, 2.5f, 2.0f);
  PolicyCommand c = kPolicy.decide_stateless(g);
  EXPECT_EQ(c.branch, Branch::kCautionMove);
  EXPECT_EQ(c.vx, 500.0f / 1000.0f);
  EXPECT_FLOAT_EQ(c.turn_raw, -0.7f);  // mean column < 3.5: turn right
  c = kPolicy.decide_stateless(group(300, 2, 3, 2, 2, 2.5f, 2.0f));
  EXPECT_EQ(c.branch, Branch::kCautionStop);
  EXPECT_EQ(c.turn_raw, -1.0f);
}

TEST(PaperPolicyTest, OuterAreaKeepsFullSpeedWithSignedZeroTurn) {
  // cols 0-1 only: outside both zones; left half -> the 0 turn is negated to -0
  PolicyCommand c = kPolicy.decide_stateless(group(300, 0, 7, 0, 1, 3.5f, 0.5f));
  EXPECT_EQ(c.branch, Branch::kOuter);
  EXPECT_EQ(c.vx, 1.0f);
  EXPECT_EQ(c.turn_raw, 0.0f);
  EXPECT_TRUE(std::signbit(c.turn_raw));
  c = kPolicy.decide_stateless(group(300, 0, 7, 6, 7, 3.5f, 6.5f));
  EXPECT_FALSE(std::signbit(c.turn_raw));
}

TEST(PaperPolicyTest, FarObjectsAreIgnoredWithPositiveZero) {
  const PolicyCommand c = kPolicy.decide_stateless(group(1400, 3, 4, 0, 2, 3.5f, 1.0f));
  EXPECT_EQ(c.branch, Branch::kFar);
  EXPECT_EQ(c.vx, 1.0f);
  EXPECT_FALSE(std::signbit(c.turn_raw));
}

TEST(PaperPolicyTest, MeanColumnExactlyThreePointFiveTurnsLeft) {
  EXPECT_EQ(kPolicy.decide_stateless(group(300, 3, 4, 3, 4, 3.5f, 3.5f)).turn_raw, 1.0f);
  EXPECT_EQ(kPolicy.decide_stateless(group(300, 3, 4, 3, 4, 3.5f, 3.4999f)).turn_raw, -1.0f);
}

TEST(PaperPolicyTest, NoTargetFliesFullSpeedAndLeavesTheHistoryAlone) {
  PaperPolicy policy;
  const auto before = policy.dead_end_handler().history();
  const PolicyCommand c = policy.decide(FrameFeatures{});
  EXPECT_EQ(c.branch, Branch::kNoTarget);
  EXPECT_EQ(c.vx, 1.0f);
  EXPECT_EQ(c.turn_out, 0.0f);
  EXPECT_EQ(policy.dead_end_handler().history(), before);
}

TEST(PaperPolicyTest, DistancesAreParameters) {
  AvoidanceParams p;
  p.react_distance_mm = 2000;
  p.fear_distance_mm = 50;
  const PaperPolicy policy(p);
  EXPECT_EQ(policy.decide_stateless(centre(100)).branch, Branch::kDangerStop);
  EXPECT_EQ(policy.decide_stateless(centre(1800)).branch, Branch::kDangerMedium);
  EXPECT_EQ(policy.decide_stateless(centre(1800)).vx,
            (1100.0f / 1600.0f) * 1.0f + (300.0f / 1600.0f) * 0.7f);
}

TEST(DeadEndHandlerTest, FiresOnlyWithFourStoredHardTurnsAndAHardCurrentTurn) {
  DeadEndHandler h{AvoidanceParams{}};
  bool fired = false;
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(h.update(-1.0f, &fired), -1.0f) << i;
    EXPECT_FALSE(fired);
  }
  // The initial -1 was overwritten; now 4 stored hard rights (+ one 0): the next hard fires
  EXPECT_EQ(h.update(-1.0f, &fired), -3.0f);
  EXPECT_TRUE(fired);
  // A soft current turn never fires
  EXPECT_FLOAT_EQ(h.update(-0.7f, &fired), -0.7f);
  EXPECT_FALSE(fired);
}

TEST(DeadEndHandlerTest, DirectionFollowsTheMajorityAndATieGoesLeft) {
  DeadEndHandler h{AvoidanceParams{}};
  bool fired = false;
  // history {-1, -1, +1, +1, 0} as in A0 frame 58
  for (const float t : {-1.0f, -1.0f, 1.0f, 1.0f}) (void)h.update(t, &fired);
  EXPECT_EQ(h.update(-1.0f, &fired), 3.0f);  // tie -> left although the raw turn is right
  EXPECT_TRUE(fired);
  // history now {-1, -1, +1, +1, -1}: majority right, raw +1 -> -3
  EXPECT_EQ(h.update(1.0f, &fired), -3.0f);
}

TEST(DeadEndHandlerTest, StoresTheRawTurnNotTheOverride) {
  DeadEndHandler h{AvoidanceParams{}};
  bool fired = false;
  for (int i = 0; i < 5; ++i) (void)h.update(1.0f, &fired);
  ASSERT_TRUE(fired);
  for (const float v : h.history()) EXPECT_EQ(v, 1.0f);
}

TEST(DeadEndHandlerTest, SoftTurnsAndSignedZerosDoNotCount) {
  DeadEndHandler h{AvoidanceParams{}};
  bool fired = false;
  for (const float t : {0.7f, -0.7f, -0.0f, 0.0f, 1.0f}) (void)h.update(t, &fired);
  EXPECT_EQ(h.update(1.0f, &fired), 1.0f);
  EXPECT_FALSE(fired);
}

TEST(DeadEndHandlerTest, ResetRestoresTheBootHistory) {
  DeadEndHandler h{AvoidanceParams{}};
  bool fired = false;
  (void)h.update(1.0f, &fired);
  h.reset();
  const std::array<float, 5> boot{-1.0f, 0.0f, 0.0f, 0.0f, 0.0f};
  EXPECT_EQ(h.history(), boot);
}

TEST(PaperPolicyTest, DecideRunsTheDeadEndHandlerOnSelectedFrames) {
  PaperPolicy policy;
  PolicyCommand c;
  for (int i = 0; i < 5; ++i) c = policy.decide(with_target(centre(300)));
  EXPECT_TRUE(c.dead_end);
  EXPECT_EQ(c.turn_raw, 1.0f);
  EXPECT_EQ(c.turn_out, 3.0f);
}

TEST(BranchTest, EveryBranchHasAName) {
  for (std::uint8_t b = 0; b < kBranchCount; ++b) {
    EXPECT_STRNE(to_string(static_cast<Branch>(b)), "unknown");
  }
}

}  // namespace
}  // namespace tofpilot::onboard

// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/onboard/setpoint_shaper.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace tofpilot::onboard {
namespace {

PolicyCommand cmd(float vx, float vz = 0.0f, float turn = 0.0f) {
  PolicyCommand c;
  c.vx = vx;
  c.vz = vz;
  c.turn_raw = turn;
  c.turn_out = turn;
  return c;
}

TEST(SetpointShaperTest, StartsAtCruiseHeightAndZeroSpeed) {
  const SetpointShaper s;
  EXPECT_EQ(s.height_m(), 0.6f);
  EXPECT_EQ(s.previous_vx_mps(), 0.0f);
}

TEST(SetpointShaperTest, AccelerationIsLimitedToOneFifteenthPerFrame) {
  SetpointShaper s;
  float vx = 0.0f;
  for (int i = 1; i <= 15; ++i) {
    vx = s.shape(cmd(1.0f)).vx_mps;
    EXPECT_NEAR(vx, static_cast<float>(i) / 15.0f, 1e-6f) << i;
  }
  EXPECT_NEAR(vx, 1.0f, 1e-6f);
  EXPECT_EQ(s.shape(cmd(1.0f)).vx_mps, 1.0f);
}

TEST(SetpointShaperTest, DecelerationIsLimitedToTenFifteenthsPerFrame) {
  SetpointShaper s;
  for (int i = 0; i < 30; ++i) (void)s.shape(cmd(1.0f));
  EXPECT_NEAR(s.shape(cmd(-0.2f)).vx_mps, 1.0f - 10.0f / 15.0f, 1e-6f);
  EXPECT_NEAR(s.shape(cmd(-0.2f)).vx_mps, -0.2f, 1e-6f);
}

TEST(SetpointShaperTest, CommandsAboveNinetyNineHundredthsFlyAtMaxVx) {
  AvoidanceParams p;
  p.max_vx_mps = 0.5f;
  p.max_accel_mps2 = 100.0f;
  SetpointShaper s(p);
  EXPECT_EQ(s.shape(cmd(0.995f)).vx_mps, 0.5f);
  // Below the threshold the command is used as m/s directly, even above max_vx (firmware)
  EXPECT_FLOAT_EQ(s.shape(cmd(0.9f)).vx_mps, 0.9f);
}

TEST(SetpointShaperTest, ClimbAndDescendIntegrateOverSeventyFiveMilliseconds) {
  SetpointShaper s;
  EXPECT_FLOAT_EQ(s.shape(cmd(0.0f, 0.2f)).z_m, 0.6075f);
  SetpointShaper t;
  EXPECT_FLOAT_EQ(t.shape(cmd(0.0f, -0.5f)).z_m, 0.58125f);
}

TEST(SetpointShaperTest, HeightRelaxesTowardCruiseUntilWithinTheBand) {
  SetpointShaper s;
  for (int i = 0; i < 20; ++i) (void)s.shape(cmd(0.0f, 0.2f));  // climb to 0.75
  EXPECT_NEAR(s.height_m(), 0.75f, 1e-5f);
  float z = s.height_m();
  int steps = 0;
  while (steps < 100) {
    const float next = s.shape(cmd(0.0f)).z_m;
    if (next == z) break;
    EXPECT_NEAR(z - next, 0.05f / 15.0f, 1e-6f);
    z = next;
    ++steps;
  }
  EXPECT_LE(std::fabs(z - 0.6f), 0.05f);
  EXPECT_GT(std::fabs(z - 0.6f), 0.05f - 0.05f / 15.0f);  // stops at the band edge, not at 0.6
}

TEST(SetpointShaperTest, Float32BandQuirkAfterAGroundClimb) {
  // 20 climbs reach 0.75 m; relaxing in float32 stops at 0.65 because |0.65f - 0.6f| <= 0.05f,
  // where double arithmetic would take one more step to 0.646667 (golden rows of A1, O7, ...).
  SetpointShaper s;
  for (int i = 0; i < 20; ++i) (void)s.shape(cmd(0.0f, 0.2f));
  float z = 0.0f;
  for (int i = 0; i < 60; ++i) z = s.shape(cmd(0.0f)).z_m;
  EXPECT_NEAR(z, 0.65f, 1e-6f);
}

TEST(SetpointShaperTest, HeightIsClampedToTwentyCentimetresAndOnePointTwoMetres) {
  SetpointShaper s;
  for (int i = 0; i < 100; ++i) (void)s.shape(cmd(0.0f, -0.5f));
  EXPECT_EQ(s.height_m(), 0.2f);
  for (int i = 0; i < 300; ++i) (void)s.shape(cmd(0.0f, 0.2f));
  EXPECT_EQ(s.height_m(), 1.2f);
}

TEST(SetpointShaperTest, YawRateIsTurnTimesSixtyAndVyStaysZero) {
  SetpointShaper s;
  const Setpoint sp = s.shape(cmd(0.0f, 0.0f, -3.0f));
  EXPECT_EQ(sp.yaw_rate_dps, -180.0f);
  EXPECT_EQ(sp.vy_mps, 0.0f);
  EXPECT_TRUE(std::signbit(s.shape(cmd(0.0f, 0.0f, -0.0f)).yaw_rate_dps));
}

TEST(SetpointShaperTest, ResetReturnsToTakeOffState) {
  SetpointShaper s;
  (void)s.shape(cmd(1.0f, 0.2f));
  s.reset();
  EXPECT_EQ(s.height_m(), 0.6f);
  EXPECT_EQ(s.previous_vx_mps(), 0.0f);
}

}  // namespace
}  // namespace tofpilot::onboard

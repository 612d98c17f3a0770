// SPDX-License-Identifier: Apache-2.0
// TofpilotPolicy: speed within what it can stop for, turning toward free space, stepping
// away from what it passes close, and turning on the spot one way when boxed in.
#include "tofpilot/onboard/tofpilot_policy.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "memory_frames.hpp"

namespace tofpilot::onboard {
namespace {

using testing::moving;

// A wall across the whole field of view at `mm` (the middle rows: inside the flight band).
DepthFrame wall(std::int16_t mm) { return testing::wall_rows(mm, 2, 5); }

TEST(TofpilotPolicy, InTheOpenItSpeedsUpToWhatItCouldStopForWithinTheLeastVisibleRange) {
  TofpilotParams params;
  params.max_vx_mps = 2.0f;
  TofpilotPolicy policy(params);
  TofpilotDecision d;
  float previous = 0.0f;
  for (int k = 0; k < 60; ++k) {
    policy.decide(DepthFrame::all_invalid(), moving(previous), &d);
    EXPECT_EQ(d.chosen, 0);
    EXPECT_FLOAT_EQ(d.setpoint.yaw_rate_dps, 0.0f);
    EXPECT_LE(d.setpoint.vx_mps, previous + params.accel_mps2 * params.frame_period_s + 1e-6f);
    previous = d.setpoint.vx_mps;
  }
  // v t + v^2 / 2a = 0.45 m - 0.08 m: about 0.95 m/s, whatever vmax allows.
  const float v = d.setpoint.vx_mps;
  const float stop_m = v * params.reaction_s + v * v / (2.0f * params.brake_mps2);
  EXPECT_NEAR(stop_m, params.visible_range_m - params.stop_margin_m, 1e-3f);
  EXPECT_LT(v, params.max_vx_mps);
  EXPECT_FLOAT_EQ(d.setpoint.z_m, params.cruise_height_m);
  // A lower vmax wins.
  params.max_vx_mps = 0.5f;
  TofpilotPolicy slow(params);
  for (int k = 0; k < 60; ++k) slow.decide(DepthFrame::all_invalid(), moving(0.5f), &d);
  EXPECT_FLOAT_EQ(d.setpoint.vx_mps, 0.5f);
}

TEST(TofpilotPolicy, AWallAheadSlowsItAndCloseUpItTurnsAway) {
  TofpilotPolicy policy;
  TofpilotDecision far;
  policy.decide(wall(1500), moving(0.9f), &far);
  TofpilotDecision near;
  TofpilotPolicy policy2;
  policy2.decide(wall(450), moving(0.5f), &near);
  EXPECT_LT(near.speed_limit_mps, far.speed_limit_mps);
  EXPECT_LT(near.free_m[6], 0.5f);
  EXPECT_NE(near.chosen, 0) << "turns toward a side it has not seen blocked";
  EXPECT_NE(near.setpoint.yaw_rate_dps, 0.0f);
  EXPECT_GT(near.chosen * near.setpoint.yaw_rate_dps, 0.0f) << "yaws the way it chose";
}

TEST(TofpilotPolicy, BoxedInItTurnsOnTheSpotOneWayUntilItSeesAWayOut) {
  TofpilotPolicy policy;
  TofpilotDecision d;
  // Turning left on the spot in a small round room (a wall 0.4 m away wherever it looks):
  // after a full turn the memory holds the room all round.
  for (int k = 0; k < 60; ++k) policy.decide(wall(400), moving(0.0f, 90.0f), &d);
  ASSERT_TRUE(d.turning_on_spot);
  const float way = d.setpoint.yaw_rate_dps;
  EXPECT_NE(way, 0.0f);
  EXPECT_LE(d.setpoint.vx_mps, 0.0f);
  for (int k = 0; k < 30; ++k) {
    policy.decide(wall(400), moving(0.0f, way), &d);
    ASSERT_TRUE(d.turning_on_spot) << "frame " << k;
    EXPECT_EQ(d.setpoint.yaw_rate_dps, way) << "never reverses: no oscillation in a corner";
  }
  // Frames without a return are not a way out: the memory still holds the walls.
  for (int k = 0; k < 2; ++k) policy.decide(DepthFrame::all_invalid(), moving(), &d);
  EXPECT_TRUE(d.turning_on_spot);
}

TEST(TofpilotPolicy, APointCloseByPushesItAway) {
  TofpilotPolicy policy;
  TofpilotDecision d;
  // A thin leg seen 0.35 m ahead, 0.1 m to the left (column 1 at 35 cm, middle rows), then
  // flown past: 0.25 m forward.
  DepthFrame leg = DepthFrame::all_invalid();
  for (std::size_t row = 2; row <= 5; ++row) leg.set_zone(row, 1, 350);
  policy.decide(leg, moving(), &d);
  ASSERT_EQ(policy.memory().size(), 1u);
  MotionEstimate forward = moving(3.75f);  // 0.25 m in one frame period
  policy.decide(DepthFrame::all_invalid(), forward, &d);
  EXPECT_LT(d.setpoint.vy_mps, -0.02f) << "moves right, away from the leg on its left";
  EXPECT_GE(d.setpoint.vy_mps, -policy.params().side_speed_mps);
  EXPECT_LE(d.setpoint.vx_mps, 0.0f) << "and does not press on into it";
}

}  // namespace
}  // namespace tofpilot::onboard

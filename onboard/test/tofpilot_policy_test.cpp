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
  // v t + v^2 / 2a = 0.45 m - 0.08 m at the hard brake (a leg showing up at its 0.45 m is
  // the one surprise it is built for): about 1.05 m/s, whatever vmax allows.
  const float v = d.setpoint.vx_mps;
  const float stop_m = v * params.reaction_s + v * v / (2.0f * params.hard_brake_mps2);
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

// Cruising at `v` in the open, then `frame` once: the setpoints of the next frames.
float cruise_then(TofpilotPolicy* policy, float v, const DepthFrame& frame) {
  TofpilotDecision d;
  for (int k = 0; k < 60; ++k) policy->decide(DepthFrame::all_invalid(), moving(v), &d);
  policy->decide(frame, moving(v), &d);
  return d.setpoint.vx_mps;
}

TEST(TofpilotPolicy, ItBrakesAtThePlannedRateUnlessOnlyAHarderBrakeStopsInTime) {
  TofpilotParams params;
  const float step = params.brake_mps2 * params.frame_period_s;
  // A wall 0.6 m ahead: the planned 1.8 m/s2 would ask for a lower speed than one frame of
  // it reaches, but the hard brake still stops in time, so it slows by the planned step and
  // no more (a harder brake pitches fast enough to cost the Flow deck its estimate).
  TofpilotPolicy gentle(params);
  const float cruise = cruise_then(&gentle, 1.0f, DepthFrame::all_invalid());
  ASSERT_NEAR(cruise, 1.0f, 1e-5f);
  TofpilotPolicy gentle2(params);
  const float after_far_wall = cruise_then(&gentle2, 1.0f, wall(600));
  EXPECT_NEAR(after_far_wall, cruise - step, 1e-4f);
  // A wall 0.4 m ahead (a leg seen at its 0.45 m is alike): it brakes harder.
  TofpilotPolicy hard(params);
  const float after_near_wall = cruise_then(&hard, 1.0f, wall(400));
  EXPECT_LT(after_near_wall, cruise - 2.0f * step);
}

TEST(TofpilotPolicy, NearSomethingOnAnySideItSlowsDown) {
  TofpilotParams params;
  TofpilotPolicy policy(params);
  TofpilotDecision d;
  // A leg seen 0.22 m ahead-left, then flown past: beside the drone now, off its path.
  DepthFrame leg = DepthFrame::all_invalid();
  for (std::size_t row = 2; row <= 5; ++row) leg.set_zone(row, 0, 220);
  for (int k = 0; k < 60; ++k) policy.decide(DepthFrame::all_invalid(), moving(1.0f), &d);
  policy.decide(leg, moving(1.0f), &d);
  policy.decide(DepthFrame::all_invalid(), moving(1.0f), &d);
  ASSERT_LT(d.nearest_m, 0.3f);
  EXPECT_LE(d.speed_limit_mps,
            params.near_speed_per_s * (d.nearest_m - params.body_reach_m) + 1e-5f);
}

TEST(TofpilotPolicy, APushNeverBuildsUpIntoReverseSpeed) {
  // Something close ahead for many frames: the push backs off at side_speed_mps at most; it
  // must not add up frame after frame (it once reached -0.85 m/s and flew into a pane
  // behind).
  TofpilotPolicy policy;
  TofpilotDecision d;
  DepthFrame post = DepthFrame::all_invalid();
  for (std::size_t row = 2; row <= 5; ++row) post.set_zone(row, 4, 150);
  for (int k = 0; k < 45; ++k) {
    policy.decide(post, moving(), &d);
    EXPECT_GE(d.setpoint.vx_mps, -policy.params().side_speed_mps - 1e-5f) << "frame " << k;
  }
}

TEST(TofpilotPolicy, ToLandItStopsLooksAroundOnceAndReportsReadyWhereNothingIsNear) {
  TofpilotParams params;
  TofpilotPolicy policy(params);
  TofpilotDecision d;
  for (int k = 0; k < 60; ++k) policy.decide(DepthFrame::all_invalid(), moving(1.0f), &d);
  policy.prepare_landing();
  policy.prepare_landing();  // idempotent
  // Braking: straight on, until the estimate says it stands still; then it turns.
  float v = d.setpoint.vx_mps;
  int frames = 0;
  for (; frames < 100; ++frames) {
    const float previous = v;
    policy.decide(DepthFrame::all_invalid(), moving(v), &d);
    EXPECT_FALSE(policy.landing_ready());
    v = d.setpoint.vx_mps;
    if (d.turning_on_spot) {
      EXPECT_LT(previous, params.land_stopped_mps) << "it looks only once it has stopped";
      break;
    }
    EXPECT_GE(v, previous - params.brake_mps2 * params.frame_period_s - 1e-5f);
  }
  ASSERT_LT(frames, 100);
  // One full turn on the spot, then ready.
  int look_frames = 1;
  while (!policy.landing_ready() && look_frames < 200) {
    policy.decide(DepthFrame::all_invalid(), moving(0.0f, params.max_yaw_rate_dps), &d);
    if (policy.landing_ready()) break;
    EXPECT_TRUE(d.turning_on_spot);
    EXPECT_FLOAT_EQ(d.setpoint.yaw_rate_dps, params.max_yaw_rate_dps);
    ++look_frames;
  }
  EXPECT_NEAR(static_cast<float>(look_frames) * params.frame_period_s * params.max_yaw_rate_dps,
              360.0f, params.frame_period_s * params.max_yaw_rate_dps);
  policy.reset();
  EXPECT_FALSE(policy.landing_ready());
}

TEST(TofpilotPolicy, ItDoesNotLandBesideALegItSawWhileLookingAround) {
  TofpilotParams params;
  TofpilotPolicy policy(params);
  TofpilotDecision d;
  policy.decide(DepthFrame::all_invalid(), moving(), &d);
  policy.prepare_landing();
  policy.decide(DepthFrame::all_invalid(), moving(), &d);  // stopped: starts looking
  // The turn shows a leg 0.25 m away: not here; it flies on slowly and tries again later.
  DepthFrame leg = DepthFrame::all_invalid();
  for (std::size_t row = 2; row <= 5; ++row) leg.set_zone(row, 4, 220);
  policy.decide(leg, moving(0.0f, params.max_yaw_rate_dps), &d);
  for (int k = 0; k < 120; ++k) {
    policy.decide(DepthFrame::all_invalid(), moving(d.setpoint.vx_mps), &d);
    EXPECT_FALSE(policy.landing_ready()) << "frame " << k;
    EXPECT_LE(d.setpoint.vx_mps, params.land_search_mps + 1e-5f);
    if (d.nearest_m >= params.land_clear_m) break;
  }
}

}  // namespace
}  // namespace tofpilot::onboard

// SPDX-License-Identifier: Apache-2.0
// ObstacleMemory: what is stored from a frame (obstacles in the flight band, not the floor),
// how stored points move with the drone and outlast the field of view, and when they go.
#include "tofpilot/onboard/obstacle_memory.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "memory_frames.hpp"

namespace tofpilot::onboard {
namespace {

using testing::moving;

constexpr float kDt = 1.0f / 15.0f;

MotionEstimate hover() { return moving(); }

// Every zone of the middle rows (3 and 4, within 3 deg of the axis) at `mm`; the rest empty.
DepthFrame wall_frame(std::int16_t mm) { return testing::wall_rows(mm, 3, 4); }

// One column (a thin vertical leg) at `mm`, every row.
DepthFrame leg_frame(std::size_t col, std::int16_t mm) {
  DepthFrame f = DepthFrame::all_invalid();
  for (std::size_t row = 0; row < 8; ++row) f.set_zone(row, col, mm);
  return f;
}

TEST(ObstacleMemory, StoresTheNearestHitOfEachColumnAtItsBearing) {
  ObstacleMemory memory;
  memory.observe(wall_frame(1000), hover());
  ASSERT_EQ(memory.size(), 8u);
  for (std::uint8_t i = 0; i < memory.size(); ++i) {
    EXPECT_NEAR(memory.point(i).x_m, 1.03f, 0.01f);  // 1 m from the sensor, 3 cm ahead
    EXPECT_LE(std::abs(memory.point(i).y_m), 0.36f);
  }
  // Column 0 is the drone's left: positive y.
  ObstacleMemory left;
  left.observe(leg_frame(0, 500), hover());
  ASSERT_EQ(left.size(), 1u);
  EXPECT_NEAR(left.point(0).y_m, 0.5f * 0.3578f, 1e-3f);
  // Straight ahead, the wall is 1.03 m away less the body's reach.
  EXPECT_NEAR(memory.free_distance(1.0f, 0.0f, 0.15f, 3.0f), 0.9f, 0.03f);
  EXPECT_FLOAT_EQ(memory.free_distance(-1.0f, 0.0f, 0.15f, 3.0f), 3.0f) << "nothing behind";
}

TEST(ObstacleMemory, TheFloorAndWhatIsAboveTheFlightBandAreNotObstacles) {
  ObstacleMemory memory;
  DepthFrame f = DepthFrame::all_invalid();
  // Row 7 looks 19.7 deg down: from 0.4 m it meets the floor 1.12 m ahead.
  for (std::size_t col = 0; col < 8; ++col) f.set_zone(7, col, 1117);
  // Row 0 sees a table top 0.3 m above the flight height, 0.84 m ahead.
  for (std::size_t col = 0; col < 8; ++col) f.set_zone(0, col, 838);
  memory.observe(f, hover());
  EXPECT_EQ(memory.size(), 0u);
  // Pitched 20 deg nose down (braking hard the other way round), row 3 looks at the floor too.
  MotionEstimate pitched = hover();
  pitched.pitch_deg = 20.0f;
  DepthFrame g = DepthFrame::all_invalid();
  g.set_zone(3, 4, 1000);  // 17.2 deg down: 0.3 m below the sensor at 1 m, outside the band
  memory.observe(g, pitched);
  EXPECT_EQ(memory.size(), 0u);
  memory.observe(g, hover());  // level, the same return is an obstacle
  EXPECT_EQ(memory.size(), 1u);
}

TEST(ObstacleMemory, ALegThatLeavesTheFieldOfViewIsRemembered) {
  ObstacleMemory memory;
  memory.observe(leg_frame(3, 400), hover());  // 0.43 m ahead, just left of the axis
  ASSERT_EQ(memory.size(), 1u);
  // Turning left at 90 deg/s for 1 s: the sensor sees nothing, the leg ends up on the right.
  MotionEstimate turning = hover();
  turning.yaw_rate_dps = 90.0f;
  for (int k = 0; k < 15; ++k) {
    memory.move(turning, kDt);
    memory.observe(DepthFrame::all_invalid(), turning);
  }
  ASSERT_EQ(memory.size(), 1u);
  EXPECT_NEAR(memory.point(0).x_m, 0.02f, 0.02f);
  EXPECT_NEAR(memory.point(0).y_m, -0.43f, 0.02f);
  EXPECT_FLOAT_EQ(memory.free_distance(1.0f, 0.0f, 0.15f, 3.0f), 3.0f) << "ahead is free";
  EXPECT_NEAR(memory.free_distance(0.0f, -1.0f, 0.15f, 3.0f), 0.28f, 0.02f) << "the right is not";
}

TEST(ObstacleMemory, PointsMoveWithTheDroneAndAreForgottenOutOfRangeOrWhenOld) {
  ObstacleMemory memory;
  memory.observe(leg_frame(4, 1000), hover());
  ASSERT_EQ(memory.size(), 1u);
  const float x0 = memory.point(0).x_m;
  MotionEstimate forward = hover();
  forward.vx_mps = 1.5f;
  memory.move(forward, 0.2f);
  EXPECT_NEAR(memory.point(0).x_m, x0 - 0.3f, 1e-5f);
  // Flying away (backwards) past the 2 m range: gone.
  forward.vx_mps = -2.0f;
  memory.move(forward, 1.0f);
  EXPECT_EQ(memory.size(), 0u);
  // Not seen again for more than forget_frames: gone.
  memory.observe(leg_frame(4, 1000), hover());
  for (int k = 0; k < memory.params().forget_frames; ++k) {
    memory.observe(DepthFrame::all_invalid(), hover());
  }
  EXPECT_EQ(memory.size(), 1u);
  memory.observe(DepthFrame::all_invalid(), hover());
  EXPECT_EQ(memory.size(), 0u);
}

TEST(ObstacleMemory, SeeingAPointAgainRefreshesItAndAFullMemoryReplacesTheOldest) {
  ObstacleMemory memory;
  memory.observe(leg_frame(4, 1000), hover());
  memory.observe(leg_frame(4, 1010), hover());
  ASSERT_EQ(memory.size(), 1u);
  EXPECT_EQ(memory.point(0).hits, 2u);
  EXPECT_EQ(memory.point(0).last_seen, memory.frame_count());
  // Walls of 8 points at one more distinct distance than fits: the memory stays full, and
  // the newest are kept.
  constexpr int kWalls = ObstacleMemory::kCapacity / 8 + 1;
  for (int k = 0; k < kWalls; ++k) {
    memory.observe(wall_frame(static_cast<std::int16_t>(200 + 100 * k)), hover());
  }
  EXPECT_EQ(memory.size(), ObstacleMemory::kCapacity);
  for (std::uint8_t i = 0; i < memory.size(); ++i) {
    EXPECT_GE(memory.point(i).last_seen, memory.frame_count() - (kWalls - 2))
        << "an old point was kept";
  }
}

TEST(ObstacleMemory, InvalidZonesAndFourByFourFrames) {
  ObstacleMemory memory;
  DepthFrame f = leg_frame(2, 800);
  for (std::size_t row = 0; row < 8; ++row) f.status[row * 8 + 2] = 255;  // no target
  f.set_zone(4, 5, -20);                                                  // impossible
  memory.observe(f, hover());
  EXPECT_EQ(memory.size(), 0u);
  DepthFrame four = DepthFrame::all_invalid(Resolution::k4x4);
  for (std::size_t row = 0; row < 4; ++row) four.set_zone(row, 0, 600);
  memory.observe(four, hover());
  ASSERT_EQ(memory.size(), 1u);
  EXPECT_NEAR(memory.point(0).y_m, 0.6f * 0.3033f, 1e-3f) << "column 0 of 4: 16.9 deg left";
}

}  // namespace
}  // namespace tofpilot::onboard

// SPDX-License-Identifier: Apache-2.0
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "tofpilot/dds/participant.hpp"

namespace tofpilot::dds {
namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

TEST(ValidationTest, DepthFrameResolutionAndUnusedZones) {
  idl::DepthFrame f{};
  EXPECT_EQ(validate(f), InvalidReason::kBadResolution);  // 0 is neither 4 nor 8
  f.resolution = 8;
  EXPECT_TRUE(validate(f).ok());
  f.resolution = 4;
  f.distance_mm[15] = 1200;  // the last 4x4 zone: fine
  EXPECT_TRUE(validate(f).ok());
  f.status[16] = 5;  // beyond 16 zones
  EXPECT_EQ(validate(f), InvalidReason::kZonesOutOfRange);
  f.status[16] = 0;
  f.sensor = static_cast<idl::Sensor>(2);
  EXPECT_EQ(validate(f), InvalidReason::kBadEnum);
}

TEST(ValidationTest, DroneStateEnumsAndFloats) {
  idl::DroneState s{};
  EXPECT_TRUE(validate(s).ok());
  s.flight_mode = idl::FlightMode::kStopped;  // the last named value
  EXPECT_TRUE(validate(s).ok());
  s.flight_mode = static_cast<idl::FlightMode>(6);
  EXPECT_EQ(validate(s), InvalidReason::kBadEnum);
  s.flight_mode = idl::FlightMode::kCrashed;
  s.battery_state = static_cast<idl::BatteryState>(200);
  EXPECT_EQ(validate(s), InvalidReason::kBadEnum);
  s.battery_state = idl::BatteryState::kLowPower;
  s.velocity_mps[2] = kInf;
  EXPECT_EQ(validate(s), InvalidReason::kNonFinite);
  s.velocity_mps[2] = 0.0f;
  s.yaw_deg = kNan;
  EXPECT_EQ(validate(s), InvalidReason::kNonFinite);
}

TEST(ValidationTest, CommandModeAndSetpoint) {
  idl::Command c{};
  c.mode = idl::CommandMode::kEmergencyStop;
  EXPECT_TRUE(validate(c).ok());
  c.mode = idl::CommandMode::kResetEmergencyStop;  // the last named value
  EXPECT_TRUE(validate(c).ok());
  c.mode = static_cast<idl::CommandMode>(6);
  EXPECT_EQ(validate(c), InvalidReason::kBadEnum);
  c.mode = idl::CommandMode::kVelocity;
  c.z_m = -kInf;
  EXPECT_EQ(validate(c), InvalidReason::kNonFinite);
}

TEST(ValidationTest, DecisionBoxMustBeInsideTheFrame) {
  idl::AvoidanceDecision d{};
  EXPECT_TRUE(validate(d).ok());
  d.target_top_row = 5;
  d.target_bottom_row = 4;
  EXPECT_EQ(validate(d), InvalidReason::kOutOfRange);
  d.target_bottom_row = 8;
  EXPECT_EQ(validate(d), InvalidReason::kOutOfRange);
  d.target_bottom_row = 7;
  d.branch = static_cast<idl::DecisionBranch>(11);
  EXPECT_EQ(validate(d), InvalidReason::kBadEnum);
  d.branch = idl::DecisionBranch::kFar;
  d.sp_yaw_rate_dps = kNan;
  EXPECT_EQ(validate(d), InvalidReason::kNonFinite);
}

TEST(ValidationTest, LinkPercentages) {
  idl::LinkStatus l{};
  EXPECT_TRUE(validate(l).ok());
  l.quality_pct = 101;
  EXPECT_EQ(validate(l), InvalidReason::kOutOfRange);
  l.quality_pct = 100;
  l.loss_pct = 100.5f;
  EXPECT_EQ(validate(l), InvalidReason::kOutOfRange);
  l.loss_pct = 0.0f;
  l.latency_ms = kNan;
  EXPECT_EQ(validate(l), InvalidReason::kNonFinite);
  l.latency_ms = 1.0f;
  l.link_kind = static_cast<idl::LinkKind>(3);
  EXPECT_EQ(validate(l), InvalidReason::kBadEnum);
  l.link_kind = idl::LinkKind::kUdp;
  l.link_state = static_cast<idl::LinkState>(3);
  EXPECT_EQ(validate(l), InvalidReason::kBadEnum);
  l.link_state = idl::LinkState::kUnreachable;
  EXPECT_TRUE(validate(l).ok());
}

TEST(ValidationTest, SimClockRateAndPacing) {
  idl::SimClock c{};
  EXPECT_TRUE(validate(c).ok());
  c.rate = -1.0f;
  EXPECT_EQ(validate(c), InvalidReason::kOutOfRange);
  c.rate = kNan;
  EXPECT_EQ(validate(c), InvalidReason::kNonFinite);
  c.rate = 1.0f;
  c.pacing = static_cast<idl::ClockPacing>(3);
  EXPECT_EQ(validate(c), InvalidReason::kBadEnum);
}

TEST(ValidationTest, VendorNamesParse) {
  EXPECT_EQ(parse_vendor("fastdds"), Vendor::kFastDds);
  EXPECT_EQ(parse_vendor("cyclone"), Vendor::kCyclone);
  EXPECT_EQ(parse_vendor("rti"), std::nullopt);
  EXPECT_EQ(to_string(Vendor::kCyclone), "cyclone");
  for (std::size_t r = 0; r < kInvalidReasonCount; ++r) {
    EXPECT_NE(to_string(static_cast<InvalidReason>(r)), "?");
  }
}

}  // namespace
}  // namespace tofpilot::dds

// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/onboard/supervisor.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace tofpilot::onboard {
namespace {

TEST(SupervisorTest, FliesWithAHealthyBatteryAndNoTimer) {
  Supervisor s;
  for (std::uint32_t t = 0; t < 100000; t += 67) {
    ASSERT_EQ(s.update(t, 4.0f, true, false), SupervisorAction::kFly);
  }
  EXPECT_EQ(s.land_reason(), LandReason::kNone);
}

TEST(SupervisorTest, LandsWhenTheFlightTimerRunsOutFromTheFirstFrame) {
  AvoidanceParams p;
  p.flight_time_limit_ms = 10000;
  Supervisor s(p);
  EXPECT_EQ(s.update(5000, 4.0f, true, false), SupervisorAction::kFly);  // timer starts here
  EXPECT_EQ(s.update(14999, 4.0f, true, false), SupervisorAction::kFly);
  EXPECT_EQ(s.update(15000, 4.0f, true, false), SupervisorAction::kLand);
  EXPECT_EQ(s.land_reason(), LandReason::kFlightTimer);
}

TEST(SupervisorTest, BatteryMustStayLowForFiveSeconds) {
  Supervisor s;
  EXPECT_EQ(s.update(0, 3.1f, true, false), SupervisorAction::kFly);
  EXPECT_EQ(s.update(4999, 3.1f, true, false), SupervisorAction::kFly);
  EXPECT_EQ(s.update(5000, 3.1f, true, false), SupervisorAction::kLand);
  EXPECT_EQ(s.land_reason(), LandReason::kBatteryLow);
}

TEST(SupervisorTest, ARecoveredBatteryRestartsTheLowStretch) {
  Supervisor s;
  (void)s.update(0, 3.1f, true, false);
  (void)s.update(4000, 3.3f, true, false);  // sag ends (e.g. after a hard manoeuvre)
  EXPECT_EQ(s.update(6000, 3.1f, true, false), SupervisorAction::kFly);
  EXPECT_EQ(s.update(10999, 3.1f, true, false), SupervisorAction::kFly);
  EXPECT_EQ(s.update(11000, 3.1f, true, false), SupervisorAction::kLand);
}

TEST(SupervisorTest, NotFlyingOrChargingSendsNothing) {
  Supervisor s;
  EXPECT_EQ(s.update(0, 4.0f, false, false), SupervisorAction::kIdle);
  EXPECT_EQ(s.update(67, 4.0f, true, true), SupervisorAction::kIdle);
}

TEST(SupervisorTest, NanBatteryReadingIsNotLow) {
  Supervisor s;
  EXPECT_EQ(s.update(0, std::nanf(""), true, false), SupervisorAction::kFly);
  EXPECT_EQ(s.update(10000, std::nanf(""), true, false), SupervisorAction::kFly);
}

TEST(SupervisorTest, TimerSurvivesMillisecondWrapAround) {
  AvoidanceParams p;
  p.flight_time_limit_ms = 1000;
  Supervisor s(p);
  EXPECT_EQ(s.update(0xFFFFFF00u, 4.0f, true, false), SupervisorAction::kFly);
  EXPECT_EQ(s.update(0x00000100u, 4.0f, true, false), SupervisorAction::kFly);   // 512 ms later
  EXPECT_EQ(s.update(0x000002E8u, 4.0f, true, false), SupervisorAction::kLand);  // 1000 ms
}

TEST(SupervisorTest, ResetForgetsTimerAndBattery) {
  AvoidanceParams p;
  p.flight_time_limit_ms = 1000;
  Supervisor s(p);
  (void)s.update(0, 3.0f, true, false);
  (void)s.update(2000, 3.0f, true, false);
  s.reset();
  EXPECT_EQ(s.land_reason(), LandReason::kNone);
  EXPECT_EQ(s.update(5000, 4.0f, true, false), SupervisorAction::kFly);
}

}  // namespace
}  // namespace tofpilot::onboard

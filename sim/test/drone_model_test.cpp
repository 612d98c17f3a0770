// SPDX-License-Identifier: Apache-2.0
// DroneModel on its own, stepped at the engine's 300 Hz tick: take-off and landing, velocity,
// yaw-rate and height tracking, attitude, the commander watchdog, the battery, the state
// estimate and determinism.
#include "tofpilot/sim/drone_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "tofpilot/idl/messages.hpp"
#include "tofpilot/sim/world_types.hpp"

namespace tofpilot::sim {
namespace {

using idl::CommandMode;

constexpr double kDt = 1.0 / 300.0;
constexpr double kFloorZ = 0.25;  // not 0, so that heights relative to the floor are checked
constexpr double kCruiseM = 0.6;

idl::Command command(CommandMode mode, double vx = 0.0, double vy = 0.0, double yaw_rate_dps = 0.0,
                     double z_m = kCruiseM) {
  idl::Command c{};
  c.drone_id = 1;
  c.mode = mode;
  c.vx_mps = static_cast<float>(vx);
  c.vy_mps = static_cast<float>(vy);
  c.yaw_rate_dps = static_cast<float>(yaw_rate_dps);
  c.z_m = static_cast<float>(z_m);
  return c;
}

/// Default parameters without the random parts (estimate drift and report noise), for tests
/// that measure the deterministic responses.
DroneParams quiet_params() {
  DroneParams p;
  p.drift_sigma_mps = 0.0;
  p.velocity_noise_mps = 0.0;
  return p;
}

/// One drone and its clock. Commands are applied at the current time, then step() advances
/// by one tick, as the engine does.
class Flight {
 public:
  explicit Flight(const DroneParams& params = quiet_params(), double yaw_deg = 0.0,
                  std::uint64_t seed = 7)
      : model_(params, {0.0, 0.0}, deg_to_rad(yaw_deg), kFloorZ, seed, 0) {}

  DroneModel& model() { return model_; }
  [[nodiscard]] const DroneTruth& truth() const { return model_.truth(); }
  [[nodiscard]] double t() const { return t_; }
  [[nodiscard]] double height() const { return model_.truth().position.z - kFloorZ; }
  [[nodiscard]] double speed() const { return norm(model_.truth().velocity_mps); }
  [[nodiscard]] Vec2 xy() const { return {truth().position.x, truth().position.y}; }

  void send(const idl::Command& c) { model_.apply(c, t_); }
  void step(bool near_wall = false) {
    model_.step(kDt, t_ + kDt, near_wall);
    t_ += kDt;
  }
  /// Steps for `seconds` without commands; `each` (if given) runs after every step.
  template <typename F>
  void run(double seconds, F&& each, bool near_wall = false) {
    const int n = static_cast<int>(std::lround(seconds / kDt));
    for (int i = 0; i < n; ++i) {
      step(near_wall);
      each();
    }
  }
  void run(double seconds, bool near_wall = false) {
    run(
        seconds, [] {}, near_wall);
  }
  /// Streams the velocity setpoint every tick for `seconds`.
  template <typename F>
  void fly(double seconds, double vx, double vy, double yaw_rate_dps, double z_m, F&& each,
           bool near_wall = false) {
    const int n = static_cast<int>(std::lround(seconds / kDt));
    for (int i = 0; i < n; ++i) {
      send(command(CommandMode::kVelocity, vx, vy, yaw_rate_dps, z_m));
      step(near_wall);
      each();
    }
  }
  void fly(double seconds, double vx, double vy = 0.0, double yaw_rate_dps = 0.0,
           double z_m = kCruiseM, bool near_wall = false) {
    fly(
        seconds, vx, vy, yaw_rate_dps, z_m, [] {}, near_wall);
  }
  /// Take-off to the cruise height; returns the time hovering started (-1: never).
  double take_off(double z_m = kCruiseM) {
    send(command(CommandMode::kTakeOff, 0.0, 0.0, 0.0, z_m));
    for (int i = 0; i < 300 * 6; ++i) {
      step();
      if (model_.phase() == DronePhase::kHovering) return t_;
    }
    return -1.0;
  }

 private:
  DroneModel model_;
  double t_ = 0.0;
};

// --- positioning --------------------------------------------------------------------------

TEST(DroneModel, AbsolutePositioningReportsTheTruePositionWhereTheFlowDeckDrifts) {
  DroneParams flow;  // the default drift and estimate errors
  DroneParams absolute = flow;
  absolute.absolute_positioning = true;
  double flow_error = 0.0;
  double absolute_error = 0.0;
  for (const bool abs : {false, true}) {
    Flight f(abs ? absolute : flow);
    f.take_off();
    // Two minutes of flying about: the flow deck's estimate walks away from the truth.
    for (int leg = 0; leg < 24; ++leg) f.fly(5.0, 1.0, 0.0, leg % 2 == 0 ? 30.0 : -30.0);
    idl::DroneState s{};
    f.model().fill_state(&s);
    const double err = std::hypot(static_cast<double>(s.position_m[0]) - f.truth().position.x,
                                  static_cast<double>(s.position_m[1]) - f.truth().position.y);
    (abs ? absolute_error : flow_error) = err;
  }
  EXPECT_LT(absolute_error, 0.05) << "noise sigma is 1 cm";
  EXPECT_GT(flow_error, 4.0 * absolute_error);
}

// --- take-off, hover, landed rules ----------------------------------------------------------

TEST(DroneModel, StartsLandedOnTheFloor) {
  Flight f;
  EXPECT_EQ(f.model().phase(), DronePhase::kLanded);
  EXPECT_FALSE(f.model().airborne());
  EXPECT_DOUBLE_EQ(f.truth().position.z, kFloorZ);
  EXPECT_EQ(f.model().landing_cause(), LandingCause::kNone);
}

TEST(DroneModel, TakesOffAtTheTakeoffSpeedThenHovers) {
  const DroneParams p = quiet_params();
  Flight f(p);
  f.send(command(CommandMode::kTakeOff));
  EXPECT_EQ(f.model().phase(), DronePhase::kTakingOff);
  double h_at_1 = 0.0, h_at_1_6 = 0.0, max_h = 0.0, hover_start = -1.0;
  f.run(4.0, [&] {
    if (std::abs(f.t() - 1.0) < kDt / 2) h_at_1 = f.height();
    if (std::abs(f.t() - 1.6) < kDt / 2) h_at_1_6 = f.height();
    max_h = std::max(max_h, f.height());
    if (hover_start < 0.0 && f.model().phase() == DronePhase::kHovering) hover_start = f.t();
  });
  // Climb rate in the middle of the climb: the firmware's 1 cm per 30 ms.
  const double climb_mps = (h_at_1_6 - h_at_1) / 0.6;
  EXPECT_NEAR(climb_mps, p.takeoff_speed_mps, 0.03);
  // The ramp to 0.6 m takes 0.6 / 0.33 = 1.8 s; the height loop follows with its lag.
  EXPECT_GT(hover_start, 1.8);
  EXPECT_LT(hover_start, 2.6);
  EXPECT_LE(max_h, kCruiseM + 0.005);  // no overshoot above the take-off height
  EXPECT_NEAR(f.height(), kCruiseM, 0.005);
  // Hovering holds the spot (no drift in the quiet model) and stays level.
  f.run(10.0);
  EXPECT_EQ(f.model().phase(), DronePhase::kHovering);
  EXPECT_NEAR(f.height(), kCruiseM, 1e-3);
  EXPECT_LT(norm(f.xy()), 1e-6);
  EXPECT_NEAR(f.truth().pitch_rad, 0.0, 1e-9);
  EXPECT_NEAR(f.truth().roll_rad, 0.0, 1e-9);
}

TEST(DroneModel, TakeoffHeightIsRelativeToTheFloor) {
  Flight f;
  ASSERT_GT(f.take_off(0.9), 0.0);
  EXPECT_NEAR(f.height(), 0.9, 0.03);
  f.run(3.0);
  EXPECT_NEAR(f.truth().position.z, kFloorZ + 0.9, 1e-3);
}

TEST(DroneModel, IgnoresVelocitySetpointsWhileLanded) {
  Flight f;
  f.fly(2.0, 1.0, 0.5, 30.0);
  EXPECT_EQ(f.model().phase(), DronePhase::kLanded);
  EXPECT_DOUBLE_EQ(f.truth().position.x, 0.0);
  EXPECT_DOUBLE_EQ(f.truth().position.y, 0.0);
  EXPECT_DOUBLE_EQ(f.truth().position.z, kFloorZ);
  EXPECT_DOUBLE_EQ(f.truth().yaw_rad, 0.0);
  // A land command on the floor does nothing either.
  f.send(command(CommandMode::kLand));
  EXPECT_EQ(f.model().phase(), DronePhase::kLanded);
  EXPECT_EQ(f.model().landing_cause(), LandingCause::kNone);
}

TEST(DroneModel, AcceptsVelocitySetpointsOnceAirborne) {
  Flight f;
  f.send(command(CommandMode::kTakeOff));
  f.run(0.5);
  ASSERT_EQ(f.model().phase(), DronePhase::kTakingOff);
  // Streamed setpoints outrank the take-off, as in the firmware.
  f.send(command(CommandMode::kVelocity, 0.5, 0.0, 0.0, kCruiseM));
  EXPECT_EQ(f.model().phase(), DronePhase::kFlying);
  f.fly(2.0, 0.5);
  EXPECT_NEAR(f.truth().velocity_mps.x, 0.5, 0.01);
  EXPECT_GT(f.truth().position.x, 0.6);
}

// --- velocity, yaw-rate and height tracking --------------------------------------------------

TEST(DroneModel, TracksBodyVelocityWithTheVelocityAndTiltLag) {
  const DroneParams p = quiet_params();
  Flight f(p);
  ASSERT_GT(f.take_off(), 0.0);
  // A step small enough not to hit the acceleration limit (0.5 / 0.2 s = 2.5 m/s^2).
  constexpr double kStep = 0.5;
  const double t0 = f.t();
  double t63 = -1.0, max_v = 0.0;
  f.fly(3.0, kStep, 0.0, 0.0, kCruiseM, [&] {
    const double v = f.truth().velocity_mps.x;
    if (t63 < 0.0 && v >= 0.632 * kStep) t63 = f.t() - t0;
    max_v = std::max(max_v, v);
  });
  // Time constant near velocity_tau_s plus the attitude loop's lag (~0.1 s).
  EXPECT_GT(t63, p.velocity_tau_s);
  EXPECT_LT(t63, p.velocity_tau_s + 0.15);
  // The cascade is slightly underdamped (zeta ~ 0.7): a few per cent of overshoot at most.
  EXPECT_LT(max_v, kStep * 1.06);
  EXPECT_NEAR(f.truth().velocity_mps.x, kStep, 1e-4);
  EXPECT_NEAR(f.truth().velocity_mps.y, 0.0, 1e-9);
  EXPECT_NEAR(f.height(), kCruiseM, 1e-3);
}

TEST(DroneModel, AccelerationNeverExceedsTheTiltLimit) {
  const DroneParams p = quiet_params();
  Flight f(p);
  ASSERT_GT(f.take_off(), 0.0);
  double max_a = 0.0;
  auto watch = [&] { max_a = std::max(max_a, norm(f.truth().accel_mps2)); };
  f.fly(3.0, 3.0, 0.0, 0.0, kCruiseM, watch);
  EXPECT_NEAR(f.truth().velocity_mps.x, 3.0, 1e-3);
  f.fly(1.5, -1.0, 2.0, 0.0, kCruiseM, watch);  // reverse and sideways at once
  f.fly(2.0, 0.0, 0.0, 0.0, kCruiseM, watch);   // full brake
  // The controller asks for at most the limit; the attitude loop overshoots it briefly.
  EXPECT_LE(max_a, 1.15 * p.max_accel_mps2);
  EXPECT_GT(max_a, 0.95 * p.max_accel_mps2);  // and the limit is actually reached
  // A 3 m/s step needs about 3 / 3.6 s at the limit plus the lags: not there after 0.8 s.
  Flight g(p);
  ASSERT_GT(g.take_off(), 0.0);
  g.fly(0.8, 3.0);
  EXPECT_LT(g.truth().velocity_mps.x, 2.7);
  g.fly(1.2, 3.0);
  EXPECT_NEAR(g.truth().velocity_mps.x, 3.0, 0.05);
}

TEST(DroneModel, YawedDroneMovesAlongItsHeading) {
  Flight f(quiet_params(), 90.0);
  ASSERT_GT(f.take_off(), 0.0);
  f.fly(3.0, 0.5);
  EXPECT_NEAR(f.truth().velocity_mps.x, 0.0, 1e-6);
  EXPECT_NEAR(f.truth().velocity_mps.y, 0.5, 1e-3);
  EXPECT_GT(f.truth().position.y, 1.1);
  EXPECT_NEAR(f.truth().position.x, 0.0, 1e-6);
  // Body y is to the left: at yaw 90 deg that is -x.
  f.fly(3.0, 0.0, 0.5);
  EXPECT_NEAR(f.truth().velocity_mps.x, -0.5, 1e-3);
  EXPECT_NEAR(f.truth().velocity_mps.y, 0.0, 1e-3);
}

TEST(DroneModel, TracksYawRateCounterClockwisePositive) {
  const DroneParams p = quiet_params();
  Flight f(p);
  ASSERT_GT(f.take_off(), 0.0);
  f.fly(1.0, 0.0, 0.0, 45.0);
  EXPECT_NEAR(rad_to_deg(f.truth().yaw_rate_rad_s), 45.0, 0.1);
  const double yaw_after_1s = rad_to_deg(f.truth().yaw_rad);
  // 45 deg/s minus the first-order lag (45 * 0.08 = 3.6 deg).
  EXPECT_NEAR(yaw_after_1s, 45.0 - 45.0 * p.yaw_rate_tau_s, 0.5);
  f.fly(1.0, 0.0, 0.0, 45.0);
  EXPECT_NEAR(rad_to_deg(f.truth().yaw_rad) - yaw_after_1s, 45.0, 0.1);
  // Clockwise, and across +-180 deg: the heading is wrapped.
  const double yaw_before_deg = rad_to_deg(f.truth().yaw_rad);
  bool wrapped = true;
  f.fly(6.0, 0.0, 0.0, -60.0, kCruiseM,
        [&] { wrapped = wrapped && f.truth().yaw_rad >= -kPi && f.truth().yaw_rad <= kPi; });
  EXPECT_TRUE(wrapped);
  EXPECT_NEAR(rad_to_deg(f.truth().yaw_rate_rad_s), -60.0, 0.1);
  // -360 deg in 6 s, less the lag of the rate change from +45 to -60 deg/s; one turn wrapped.
  const double expected_deg = yaw_before_deg - 6.0 * 60.0 + 105.0 * p.yaw_rate_tau_s + 360.0;
  EXPECT_NEAR(rad_to_deg(f.truth().yaw_rad), expected_deg, 0.5);
  // Without a yaw-rate setpoint the rate decays to zero.
  f.fly(1.0, 0.0);
  EXPECT_NEAR(f.truth().yaw_rate_rad_s, 0.0, 1e-4);
}

TEST(DroneModel, TracksTheHeightSetpointWithTheVerticalSpeedLimit) {
  const DroneParams p = quiet_params();
  Flight f(p);
  ASSERT_GT(f.take_off(), 0.0);
  double max_vz = 0.0;
  f.fly(3.0, 0.0, 0.0, 0.0, 1.2, [&] { max_vz = std::max(max_vz, f.truth().vz_mps); });
  EXPECT_NEAR(f.height(), 1.2, 1e-3);
  EXPECT_LE(max_vz, p.max_vz_mps + 1e-12);
  EXPECT_NEAR(max_vz, p.max_vz_mps, 0.01);  // a 0.6 m step saturates the climb rate
  double min_vz = 0.0;
  f.fly(3.0, 0.0, 0.0, 0.0, 0.3, [&] { min_vz = std::min(min_vz, f.truth().vz_mps); });
  EXPECT_NEAR(f.height(), 0.3, 1e-3);
  EXPECT_GE(min_vz, -p.max_vz_mps - 1e-12);
  EXPECT_LT(min_vz, -0.5);
}

TEST(DroneModel, PitchesNoseDownToAccelerateAndUpToBrake) {
  Flight f;
  ASSERT_GT(f.take_off(), 0.0);
  double max_pitch = 0.0, min_pitch = 0.0;
  f.fly(2.0, 2.0, 0.0, 0.0, kCruiseM,
        [&] { max_pitch = std::max(max_pitch, f.truth().pitch_rad); });
  // Accelerating at the 3.6 m/s^2 limit: atan(3.6 / 9.81) = 20.1 deg, the firmware's limit,
  // which the attitude loop overshoots by about a tenth.
  EXPECT_GT(rad_to_deg(max_pitch), 15.0);
  EXPECT_LT(rad_to_deg(max_pitch), 20.1 * 1.15);
  EXPECT_NEAR(f.truth().pitch_rad, 0.0, deg_to_rad(0.5));  // level at constant speed
  f.fly(2.0, 0.0, 0.0, 0.0, kCruiseM,
        [&] { min_pitch = std::min(min_pitch, f.truth().pitch_rad); });
  EXPECT_LT(rad_to_deg(min_pitch), -15.0);
  EXPECT_GT(rad_to_deg(min_pitch), -20.1 * 1.15);
  EXPECT_NEAR(f.truth().roll_rad, 0.0, 1e-9);  // straight flight: no roll
}

TEST(DroneModel, RollsRightSideDownToAccelerateRight) {
  Flight f(quiet_params(), 90.0);  // yawed: roll must come from the body frame
  ASSERT_GT(f.take_off(), 0.0);
  double max_roll = 0.0, min_roll = 0.0, max_abs_pitch = 0.0;
  auto watch = [&] {
    max_roll = std::max(max_roll, f.truth().roll_rad);
    min_roll = std::min(min_roll, f.truth().roll_rad);
    max_abs_pitch = std::max(max_abs_pitch, std::abs(f.truth().pitch_rad));
  };
  f.fly(0.5, 0.0, -0.5, 0.0, kCruiseM, watch);  // body -y is to the right
  EXPECT_GT(rad_to_deg(max_roll), 5.0);
  EXPECT_GT(min_roll, -1e-9);
  EXPECT_LT(max_abs_pitch, 1e-9);
  max_roll = 0.0;
  f.fly(2.0, 0.0, 0.5, 0.0, kCruiseM, watch);  // now to the left: left side down
  EXPECT_LT(rad_to_deg(min_roll), -5.0);
}

// --- commander watchdog ------------------------------------------------------------------------

TEST(DroneModel, WatchdogHoldsAfterHalfASecondAndCutsTheMotorsAfterTwo) {
  const DroneParams p = quiet_params();
  Flight f(p);
  ASSERT_GT(f.take_off(), 0.0);
  f.fly(3.0, 1.0);
  const double t_last = f.t() - kDt;  // the last setpoint was applied one tick ago
  const double x_last = f.truth().position.x;
  // Keeps flying the last setpoint for hold_timeout_s.
  f.run(p.hold_timeout_s - 0.02);
  EXPECT_EQ(f.model().phase(), DronePhase::kFlying);
  EXPECT_NEAR(f.truth().velocity_mps.x, 1.0, 0.01);
  EXPECT_NEAR(f.truth().position.x - x_last, p.hold_timeout_s - 0.02, 0.02);
  // Then levels out (crtp.md section 5: roll/pitch 0, x/y not controlled, height held): it
  // coasts, slowed only by rotor drag, instead of braking to a stop.
  const double coast_s = p.motors_off_timeout_s - p.hold_timeout_s - 0.06;
  f.run(coast_s);
  EXPECT_EQ(f.model().phase(), DronePhase::kFlying);
  EXPECT_TRUE(f.model().airborne());
  const double expected_v = std::exp(-p.level_drag_per_s * coast_s);  // from 1 m/s
  EXPECT_NEAR(f.speed(), expected_v, 0.1);
  EXPECT_GT(f.speed(), 0.5);                    // still moving after 1.4 s: no braking
  EXPECT_NEAR(f.truth().pitch_rad, 0.0, 0.05);  // level (drag, not tilt)
  EXPECT_NEAR(f.height(), kCruiseM, 0.01);
  EXPECT_NEAR(f.truth().yaw_rate_rad_s, 0.0, 1e-9);
  // Past motors_off_timeout_s: motors off, falls to the floor.
  double fall_start = -1.0;
  f.run(1.0, [&] {
    if (fall_start < 0.0 && f.model().phase() == DronePhase::kFalling) fall_start = f.t();
  });
  EXPECT_NEAR(fall_start - t_last, p.motors_off_timeout_s, 2 * kDt);
  EXPECT_EQ(f.model().phase(), DronePhase::kLanded);
  EXPECT_EQ(f.model().landing_cause(), LandingCause::kWatchdog);
  EXPECT_DOUBLE_EQ(f.truth().position.z, kFloorZ);
  EXPECT_FALSE(f.model().airborne());
  EXPECT_NEAR(f.model().fall_height_m(), kCruiseM, 0.02);
  // Locked until a reboot: a take-off is ignored.
  EXPECT_TRUE(f.model().locked());
  f.send(command(CommandMode::kTakeOff));
  f.run(1.0);
  EXPECT_EQ(f.model().phase(), DronePhase::kLanded);
}

TEST(DroneModel, SetpointsBeforeTheHoldTimeoutKeepItFlying) {
  const DroneParams p = quiet_params();
  Flight f(p);
  ASSERT_GT(f.take_off(), 0.0);
  f.fly(2.0, 1.0);
  double min_v = 10.0;
  for (int i = 0; i < 12; ++i) {  // one setpoint every 0.45 s for 5.4 s
    f.send(command(CommandMode::kVelocity, 1.0));
    f.run(0.45, [&] { min_v = std::min(min_v, f.truth().velocity_mps.x); });
  }
  EXPECT_EQ(f.model().phase(), DronePhase::kFlying);
  EXPECT_GT(min_v, 0.99);
  // Past the hold timeout it levels out and coasts: drag slows it.
  Flight g(p);
  ASSERT_GT(g.take_off(), 0.0);
  g.fly(2.0, 1.0);
  g.run(1.0);
  EXPECT_LT(g.truth().velocity_mps.x, 0.95);
  EXPECT_GT(g.truth().velocity_mps.x, 0.7);
}

// --- landing and emergency stop --------------------------------------------------------------

TEST(DroneModel, LandCommandDescendsAtTheLandingSpeed) {
  const DroneParams p = quiet_params();
  Flight f(p);
  ASSERT_GT(f.take_off(), 0.0);
  f.run(1.0);
  f.send(command(CommandMode::kLand));
  EXPECT_EQ(f.model().phase(), DronePhase::kLanding);
  double t_05 = -1.0, t_02 = -1.0, cutoff_height = -1.0, t_landed = -1.0;
  const double t0 = f.t();
  f.run(5.0, [&] {
    if (t_05 < 0.0 && f.height() <= 0.5) t_05 = f.t();
    if (t_02 < 0.0 && f.height() <= 0.2) t_02 = f.t();
    if (cutoff_height < 0.0 && f.model().phase() == DronePhase::kFalling) {
      cutoff_height = f.height();
    }
    if (t_landed < 0.0 && f.model().phase() == DronePhase::kLanded) t_landed = f.t();
  });
  ASSERT_GT(t_02, t_05);
  EXPECT_NEAR(0.3 / (t_02 - t_05), p.landing_speed_mps, 0.02);
  // Motors off just below the cut-off height, then a short drop.
  EXPECT_LT(cutoff_height, p.landing_cutoff_m);
  EXPECT_GT(cutoff_height, p.landing_cutoff_m - 0.01);
  EXPECT_GT(t_landed - t0, (kCruiseM - p.landing_cutoff_m) / p.landing_speed_mps);
  EXPECT_LT(t_landed - t0, 3.2);
  EXPECT_EQ(f.model().phase(), DronePhase::kLanded);
  EXPECT_EQ(f.model().landing_cause(), LandingCause::kLandCommand);
  EXPECT_DOUBLE_EQ(f.truth().position.z, kFloorZ);
  // Landed means landed: velocity setpoints are ignored again, a new take-off works.
  f.fly(1.0, 1.0);
  EXPECT_EQ(f.model().phase(), DronePhase::kLanded);
  EXPECT_GT(f.take_off(), 0.0);
  EXPECT_EQ(f.model().landing_cause(), LandingCause::kNone);
}

TEST(DroneModel, EmergencyStopFallsImmediately) {
  Flight f;
  ASSERT_GT(f.take_off(), 0.0);
  f.fly(2.0, 1.0);
  f.send(command(CommandMode::kEmergencyStop));
  EXPECT_EQ(f.model().phase(), DronePhase::kFalling);
  EXPECT_EQ(f.model().landing_cause(), LandingCause::kEmergencyStop);
  // Free fall from 0.6 m: sqrt(2 * 0.6 / 9.81) = 0.35 s.
  f.run(0.3);
  EXPECT_EQ(f.model().phase(), DronePhase::kFalling);
  EXPECT_GT(f.height(), 0.0);
  EXPECT_LT(f.height(), 0.25);
  f.run(0.1);
  EXPECT_EQ(f.model().phase(), DronePhase::kLanded);
  EXPECT_EQ(f.model().landing_cause(), LandingCause::kEmergencyStop);
  EXPECT_DOUBLE_EQ(f.truth().position.z, kFloorZ);
  EXPECT_DOUBLE_EQ(f.speed(), 0.0);
  // Velocity setpoints during the fall do not restart the motors.
  Flight g;
  ASSERT_GT(g.take_off(), 0.0);
  g.send(command(CommandMode::kEmergencyStop));
  g.fly(0.5, 1.0);
  EXPECT_EQ(g.model().phase(), DronePhase::kLanded);
}

TEST(DroneModel, CrashStopsTheDroneAndItsWreckDropsToTheFloor) {
  Flight f;
  ASSERT_GT(f.take_off(), 0.0);
  f.fly(2.0, 1.0);
  f.model().crash();
  const Vec3 at = f.truth().position;
  f.fly(1.0, 1.0);  // commands after a crash change nothing
  EXPECT_EQ(f.model().phase(), DronePhase::kCrashed);
  EXPECT_FALSE(f.model().airborne());
  EXPECT_DOUBLE_EQ(f.truth().position.x, at.x);
  EXPECT_DOUBLE_EQ(f.truth().position.y, at.y);
  EXPECT_DOUBLE_EQ(f.truth().position.z, kFloorZ);  // fallen, not hanging in the air
  EXPECT_DOUBLE_EQ(f.speed(), 0.0);
}

// --- battery ------------------------------------------------------------------------------

/// Time at which battery_v first reads below the low-voltage point while hovering from full.
double hover_low_voltage_time(const DroneParams& p) {
  Flight f(p);
  f.send(command(CommandMode::kTakeOff));
  double crossed = -1.0;
  for (int i = 0; i < 300 * 460 && crossed < 0.0; ++i) {
    f.step();
    if (f.model().battery_v() < p.low_voltage_v) crossed = f.t();
  }
  return crossed;
}

TEST(DroneModel, HoverReachesTheLowVoltagePointAfterThePapersTime) {
  // The paper: 7'22" (442 s) of hover to the low-battery warning, which needs 5 s below
  // 3.2 V, so 3.2 V at 437 s. The quiet model hovers without moving: exactly the calibration.
  const double quiet = hover_low_voltage_time(quiet_params());
  EXPECT_GT(quiet, 436.0);
  EXPECT_LT(quiet, 438.0);
  // With the default drift the drone wanders at a few cm/s while hovering, which costs a
  // little speed power: measured 432.8 s.
  const double drifting = hover_low_voltage_time(DroneParams{});
  EXPECT_GT(drifting, 430.0);
  EXPECT_LT(drifting, 445.0);
}

TEST(DroneModel, BatteryVoltageFallsSteadilyAndSagsUnderLoad) {
  Flight f;
  const double on_ground_full = f.model().battery_v();
  EXPECT_NEAR(on_ground_full, 4.15, 0.01);  // full, unloaded
  ASSERT_GT(f.take_off(), 0.0);
  EXPECT_NEAR(f.model().battery_v(), 4.05, 0.01);  // loaded: 0.1 V of sag
  double previous = f.model().battery_v();
  bool monotonic = true;
  for (int i = 0; i < 20; ++i) {
    f.run(20.0);
    monotonic = monotonic && f.model().battery_v() <= previous;
    previous = f.model().battery_v();
  }
  EXPECT_TRUE(monotonic);
  EXPECT_LT(previous, 3.5);
  EXPECT_GT(previous, 3.2);
}

TEST(DroneModel, FlyingFasterDrainsFaster) {
  const DroneParams p = quiet_params();
  auto drain = [&](double speed_mps) {
    Flight f(p);
    EXPECT_GT(f.take_off(), 0.0);
    const double before = f.model().state_of_charge();
    f.fly(60.0, speed_mps);
    return before - f.model().state_of_charge();
  };
  const double hover = drain(0.0), slow = drain(1.0), fast = drain(2.0);
  EXPECT_NEAR(hover, 60.0 / p.hover_to_low_voltage_s, 1e-9);
  EXPECT_GT(slow, hover);
  EXPECT_GT(fast, slow);
  // 1 + 0.2 per m/s: 1.4x hover at 2 m/s (a little less: the first second is spent accelerating).
  EXPECT_NEAR(fast / hover, 1.0 + 2.0 * p.speed_power_per_mps, 0.01);
  // Idle on the ground barely drains.
  Flight idle(p);
  idle.run(60.0);
  const double ground = 1.0 - idle.model().state_of_charge();
  EXPECT_NEAR(ground, p.idle_power * hover, 1e-9);
  EXPECT_LT(ground, 0.05 * hover);
}

// --- state estimate -------------------------------------------------------------------------

struct BrakeResult {
  double peak_error_mps = 0.0;      // max |truth - estimate| after the brake command
  double error_after_3s_mps = 0.0;  // |truth - estimate| 3 s after the brake command
  double error_after_5s_mps = 0.0;
  double truth_speed_when_estimate_stopped = 0.0;
};

// The paper does not give the height of its braking run; at 1 m the flow sensor follows a brake
// from 3 m/s (3 rad/s of ground motion plus the pitch rate), so this is the braking lag alone.
constexpr double kBrakeRunHeightM = 1.0;

BrakeResult brake_from(double speed_mps, bool near_wall) {
  Flight f;  // quiet: no drift, so the error is the braking error alone
  EXPECT_GT(f.take_off(kBrakeRunHeightM), 0.0);
  f.fly(3.0, speed_mps, 0.0, 0.0, kBrakeRunHeightM);
  EXPECT_NEAR(norm(f.truth().velocity_mps - f.model().estimated_velocity()), 0.0, 1e-12);
  BrakeResult r;
  const double t0 = f.t();
  bool stopped = false;
  f.fly(
      5.0, 0.0, 0.0, 0.0, kBrakeRunHeightM,
      [&] {
        const double e = norm(f.truth().velocity_mps - f.model().estimated_velocity());
        r.peak_error_mps = std::max(r.peak_error_mps, e);
        if (std::abs(f.t() - t0 - 3.0) < kDt / 2) r.error_after_3s_mps = e;
        if (!stopped && norm(f.model().estimated_velocity()) < 0.03) {
          stopped = true;
          r.truth_speed_when_estimate_stopped = f.speed();
        }
      },
      near_wall);
  r.error_after_5s_mps = norm(f.truth().velocity_mps - f.model().estimated_velocity());
  return r;
}

TEST(DroneModel, HardBrakingLeavesAVelocityEstimateErrorThatDecays) {
  const BrakeResult open = brake_from(3.0, false);
  // Paper: ~0.13 m/s after braking from 3 m/s. Measured here: 0.089 m/s.
  EXPECT_GT(open.peak_error_mps, 0.08);
  EXPECT_LT(open.peak_error_mps, 0.2);
  // The drone believes it stopped while it still drifts on.
  EXPECT_GT(open.truth_speed_when_estimate_stopped, 0.05);
  // Decays within ~4 s.
  EXPECT_LT(open.error_after_5s_mps, 0.03);
  EXPECT_LT(open.error_after_3s_mps, 0.5 * open.peak_error_mps);
  // Next to a wall (optical flow over a blank surface) the error decays slower.
  const BrakeResult wall = brake_from(3.0, true);
  EXPECT_GT(wall.peak_error_mps, 0.08);
  EXPECT_GT(wall.error_after_3s_mps, 2.0 * open.error_after_3s_mps);
  EXPECT_GT(wall.error_after_5s_mps, 0.03);
  // Gentle braking (below the deceleration threshold) leaves no error.
  Flight gentle;
  ASSERT_GT(gentle.take_off(), 0.0);
  gentle.fly(2.0, 0.3);
  gentle.fly(3.0, 0.0);
  EXPECT_EQ(norm(gentle.model().estimate_error()), 0.0);
}

// --- loss of control while braking hard ----------------------------------------------------

struct HardBrake {
  double peak_tilt_deg = 0.0;    // beyond the 20 deg the controller asks for: overshoot
  double peak_flow_rad_s = 0.0;  // apparent ground motion at the flow sensor
  double saturated_s = 0.0;      // time the flow sensor could not follow
  double peak_error_mps = 0.0;   // |truth - estimate|
  double height_loss_m = 0.0;    // below the cruise height
  double travel_after_brake_m = 0.0;
};

HardBrake hard_brake(double speed_mps, double height_m, double charge = 1.0) {
  Flight f;
  EXPECT_GT(f.take_off(height_m), 0.0);
  f.model().set_state_of_charge(charge);
  f.fly(4.0, speed_mps, 0.0, 0.0, height_m);
  HardBrake r;
  const double x0 = f.truth().position.x;
  f.fly(3.0, 0.0, 0.0, 0.0, height_m, [&] {
    r.peak_tilt_deg = std::max(r.peak_tilt_deg, rad_to_deg(norm(f.truth().tilt_rad)));
    r.peak_flow_rad_s = std::max(r.peak_flow_rad_s, f.truth().flow_rad_s);
    r.saturated_s += f.truth().flow_saturated ? kDt : 0.0;
    r.peak_error_mps =
        std::max(r.peak_error_mps, norm(f.truth().velocity_mps - f.model().estimated_velocity()));
    r.height_loss_m = std::max(r.height_loss_m, height_m - f.height());
  });
  r.travel_after_brake_m = f.truth().position.x - x0;
  return r;
}

TEST(DroneModel, AHardBrakeOvershootsTheTiltLimitAndSettles) {
  const DroneParams p = quiet_params();
  const HardBrake b = hard_brake(2.0, 0.6);
  const double limit_deg = rad_to_deg(std::atan(p.max_accel_mps2 / 9.81));
  EXPECT_GT(b.peak_tilt_deg, limit_deg + 1.0) << "the attitude loop overshoots";
  EXPECT_LT(b.peak_tilt_deg, limit_deg * 1.3);
  // A gentle step stays well inside the limit, and everything settles level.
  Flight f(p);
  ASSERT_GT(f.take_off(), 0.0);
  f.fly(3.0, 0.3);
  EXPECT_NEAR(f.truth().velocity_mps.x, 0.3, 1e-3);
  EXPECT_NEAR(norm(f.truth().tilt_rad), 0.0, 1e-4);
  EXPECT_NEAR(norm(f.truth().tilt_rate_rad_s), 0.0, 1e-3);
}

TEST(DroneModel, TheFlowSensorLosesTrackWhenTheGroundRushesPastAndTheDroneOverruns) {
  // Translation over height plus the pitch-up rate: 2.5 m/s braking at 0.4 m is far past the
  // PMW3901's 7.4 rad/s, 1 m/s at 0.6 m is well inside it.
  const HardBrake low_fast = hard_brake(2.5, 0.4);
  const HardBrake high_slow = hard_brake(1.0, 0.6);
  EXPECT_GT(low_fast.peak_flow_rad_s, 7.4);
  EXPECT_GT(low_fast.saturated_s, 0.02);
  EXPECT_LT(high_slow.peak_flow_rad_s, 7.4);
  EXPECT_EQ(high_slow.saturated_s, 0.0);
  // What the sensor missed, the estimate missed: a far larger error than the braking lag
  // alone, and the drone runs on further than the same brake higher up.
  const HardBrake high_fast = hard_brake(2.5, 1.2);
  EXPECT_EQ(high_fast.saturated_s, 0.0);
  EXPECT_GT(low_fast.peak_error_mps, 2.0 * high_fast.peak_error_mps);
  EXPECT_GT(low_fast.travel_after_brake_m, high_fast.travel_after_brake_m + 0.1);
}

TEST(DroneModel, AHardBrakeOnALowBatteryLosesHeight) {
  // Full: 1.7 x the weight, plenty for 20-odd degrees. At 3.2 V only (3.2/4.05)^2 of it,
  // 1.06: tilted past 19 deg, the thrust no longer holds the height.
  const HardBrake full = hard_brake(2.0, 0.6, 1.0);
  const HardBrake empty = hard_brake(2.0, 0.6, 0.0);
  EXPECT_LT(full.height_loss_m, 0.01);
  EXPECT_GT(empty.height_loss_m, 0.02);
  EXPECT_LT(empty.height_loss_m, 0.3);
}

TEST(DroneModel, SteadyFlightEstimateAgreesWithTruthWithinTheDrift) {
  const DroneParams p;  // with drift
  Flight f(p);
  ASSERT_GT(f.take_off(), 0.0);
  f.fly(3.0, 1.0);
  double max_err = 0.0, sum_sq = 0.0;
  int n = 0;
  f.fly(30.0, 1.0, 0.0, 0.0, kCruiseM, [&] {
    const double e = norm(f.truth().velocity_mps - f.model().estimated_velocity());
    max_err = std::max(max_err, e);
    sum_sq += e * e;
    ++n;
  });
  EXPECT_EQ(norm(f.model().estimate_error()), 0.0);  // no hard braking: drift only
  const double rms = std::sqrt(sum_sq / n);
  // Two OU axes of sigma 0.04 m/s: rms of the norm ~0.057 m/s.
  EXPECT_GT(rms, 0.5 * p.drift_sigma_mps);
  EXPECT_LT(rms, 3.0 * p.drift_sigma_mps);
  EXPECT_LT(max_err, 5.0 * p.drift_sigma_mps);
  // The controller tracks the estimate: the estimate is on the setpoint, the truth wanders.
  EXPECT_NEAR(f.model().estimated_velocity().x, 1.0, 0.03);
  EXPECT_NEAR(f.model().estimated_velocity().y, 0.0, 0.03);
}

TEST(DroneModel, FillStateReportsTheEstimateNotTheTruth) {
  DroneParams p = quiet_params();
  p.velocity_noise_mps = 0.01;
  Flight f(p, 90.0);
  idl::DroneState s{};
  f.model().fill_state(&s);
  EXPECT_EQ(s.flight_mode, idl::FlightMode::kLanded);
  EXPECT_EQ(s.battery_state, idl::BatteryState::kOnBattery);
  f.send(command(CommandMode::kTakeOff));
  f.step();
  f.model().fill_state(&s);
  EXPECT_EQ(s.flight_mode, idl::FlightMode::kTakingOff);
  ASSERT_GT(f.take_off(), 0.0);
  f.model().fill_state(&s);
  EXPECT_EQ(s.flight_mode, idl::FlightMode::kFlying);  // hovering reads as flying
  f.fly(3.0, 3.0);
  f.fly(1.0, 0.0);  // hard brake: now the estimate lags the truth
  const Vec2 est_v = f.model().estimated_velocity();
  const Vec2 true_v = f.truth().velocity_mps;
  ASSERT_GT(norm(true_v - est_v), 0.05);
  f.model().fill_state(&s);
  EXPECT_EQ(s.flight_mode, idl::FlightMode::kFlying);
  const Vec2 reported{s.velocity_mps[0], s.velocity_mps[1]};
  EXPECT_LT(norm(reported - est_v), 0.05);  // estimate + 0.01 m/s noise
  EXPECT_GT(norm(reported - true_v), 0.03);
  EXPECT_FLOAT_EQ(s.position_m[0], static_cast<float>(f.model().estimated_position().x));
  EXPECT_FLOAT_EQ(s.position_m[1], static_cast<float>(f.model().estimated_position().y));
  EXPECT_GT(std::abs(f.model().estimated_position().y - f.truth().position.y), 0.01);
  EXPECT_NEAR(s.position_m[2], kCruiseM, 0.01);  // height above the floor
  // Body frame at yaw 90 deg: world +y is body +x.
  EXPECT_NEAR(s.body_velocity_mps[0], s.velocity_mps[1], 1e-5);
  EXPECT_NEAR(s.body_velocity_mps[1], -s.velocity_mps[0], 1e-5);
  EXPECT_NEAR(s.yaw_deg, 90.0, 1e-4);
  EXPECT_FLOAT_EQ(s.battery_v, static_cast<float>(f.model().battery_v()));
  EXPECT_EQ(s.battery_state, idl::BatteryState::kOnBattery);
  // Below 3.2 V under load the report says low power.
  f.model().set_state_of_charge(-0.01);
  f.model().fill_state(&s);
  EXPECT_LT(s.battery_v, 3.2f);
  EXPECT_EQ(s.battery_state, idl::BatteryState::kLowPower);
  f.model().set_state_of_charge(0.02);
  f.model().fill_state(&s);
  EXPECT_EQ(s.battery_state, idl::BatteryState::kOnBattery);
  f.send(command(CommandMode::kLand));
  f.step();
  f.model().fill_state(&s);
  EXPECT_EQ(s.flight_mode, idl::FlightMode::kLanding);
  f.model().crash();
  f.model().fill_state(&s);
  EXPECT_EQ(s.flight_mode, idl::FlightMode::kCrashed);
}

// --- determinism ---------------------------------------------------------------------------

std::vector<DroneTruth> scripted_trajectory(std::uint64_t seed) {
  Flight f(DroneParams{}, 30.0, seed);
  std::vector<DroneTruth> out;
  auto record = [&] { out.push_back(f.truth()); };
  f.send(command(CommandMode::kTakeOff));
  f.run(2.5, record);
  f.fly(3.0, 2.0, 0.3, 20.0, 0.8, record);
  f.fly(2.0, 0.0, 0.0, -40.0, 0.5, record);
  f.run(3.0, record);  // watchdog: hold, then motors off
  idl::DroneState s{};
  f.model().fill_state(&s);
  DroneTruth reported{};  // the report too, with its noise
  reported.position = {s.position_m[0], s.position_m[1], s.position_m[2]};
  reported.velocity_mps = {s.velocity_mps[0], s.velocity_mps[1]};
  out.push_back(reported);
  return out;
}

bool same(const DroneTruth& a, const DroneTruth& b) {
  return a.position.x == b.position.x && a.position.y == b.position.y &&
         a.position.z == b.position.z && a.velocity_mps == b.velocity_mps && a.vz_mps == b.vz_mps &&
         a.yaw_rad == b.yaw_rad && a.yaw_rate_rad_s == b.yaw_rate_rad_s &&
         a.pitch_rad == b.pitch_rad && a.roll_rad == b.roll_rad && a.accel_mps2 == b.accel_mps2;
}

TEST(DroneModel, SameSeedGivesIdenticalTrajectories) {
  const auto a = scripted_trajectory(42), b = scripted_trajectory(42), c = scripted_trajectory(43);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_TRUE(same(a[i], b[i])) << "sample " << i;
    if (!same(a[i], c[i])) ++differing;
  }
  EXPECT_GT(differing, a.size() / 2);  // the drift differs with the seed
}

}  // namespace
}  // namespace tofpilot::sim

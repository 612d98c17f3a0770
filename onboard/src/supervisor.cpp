// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/onboard/supervisor.hpp"

namespace tofpilot::onboard {

const char* to_string(SupervisorAction action) noexcept {
  switch (action) {
    case SupervisorAction::kFly: return "fly";
    case SupervisorAction::kLand: return "land";
    case SupervisorAction::kIdle: return "idle";
  }
  return "unknown";
}

const char* to_string(LandReason reason) noexcept {
  switch (reason) {
    case LandReason::kNone: return "none";
    case LandReason::kBatteryLow: return "battery_low";
    case LandReason::kFlightTimer: return "flight_timer";
  }
  return "unknown";
}

Supervisor::Supervisor(const AvoidanceParams& params) noexcept
    : flight_time_limit_ms_(params.flight_time_limit_ms),
      battery_low_v_(params.battery_low_v),
      battery_low_hold_ms_(params.battery_low_hold_ms) {}

void Supervisor::reset() noexcept {
  timer_started_ = false;
  start_ms_ = 0;
  battery_below_ = false;
  battery_below_since_ms_ = 0;
  land_reason_ = LandReason::kNone;
}

SupervisorAction Supervisor::update(std::uint32_t now_ms, float battery_v, bool flying,
                                    bool charging) noexcept {
  if (!timer_started_) {  // the flight timer starts at the first processed frame
    timer_started_ = true;
    start_ms_ = now_ms;
  }
  // Low only after a continuous stretch below the threshold; a NaN reading is not "below".
  if (battery_v < battery_low_v_) {
    if (!battery_below_) {
      battery_below_ = true;
      battery_below_since_ms_ = now_ms;
    }
  } else {
    battery_below_ = false;
  }
  const bool battery_low =
      battery_below_ && now_ms - battery_below_since_ms_ >= battery_low_hold_ms_;
  const bool time_over = flight_time_limit_ms_ != 0 && now_ms - start_ms_ >= flight_time_limit_ms_;

  if (flying && battery_low) {
    land_reason_ = LandReason::kBatteryLow;
    return SupervisorAction::kLand;
  }
  if (flying && time_over) {
    land_reason_ = LandReason::kFlightTimer;
    return SupervisorAction::kLand;
  }
  if (!flying || charging) return SupervisorAction::kIdle;
  return SupervisorAction::kFly;
}

}  // namespace tofpilot::onboard

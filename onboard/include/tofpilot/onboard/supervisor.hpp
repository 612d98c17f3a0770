// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <cstdint>

#include "tofpilot/onboard/params.hpp"

namespace tofpilot::onboard {

/// What the flight loop does with the current frame.
enum class SupervisorAction : std::uint8_t {
  kFly,   ///< run the policy and send its setpoint
  kLand,  ///< start (or keep) landing: battery low or flight time over
  kIdle,  ///< not flying or charging: send nothing
};

/// Why the supervisor asked to land.
enum class LandReason : std::uint8_t { kNone, kBatteryLow, kFlightTimer };

[[nodiscard]] const char* to_string(SupervisorAction action) noexcept;
[[nodiscard]] const char* to_string(LandReason reason) noexcept;

/// Mission rules of the original app: land when the flight timer (started at the first
/// processed frame) runs out or the battery has been below battery_low_v for
/// battery_low_hold_ms. Unlike the firmware, landing is requested only while flying.
/// Time is injected; never reads a clock.
class Supervisor final {
 public:
  explicit Supervisor(const AvoidanceParams& params = {}) noexcept;
  void reset() noexcept;
  /// Call once per new frame. `now_ms` is monotonic (wrap-around safe).
  [[nodiscard]] SupervisorAction update(std::uint32_t now_ms, float battery_v, bool flying,
                                        bool charging) noexcept;
  [[nodiscard]] LandReason land_reason() const noexcept { return land_reason_; }

 private:
  std::uint32_t flight_time_limit_ms_;
  float battery_low_v_;
  std::uint32_t battery_low_hold_ms_;
  bool timer_started_ = false;
  std::uint32_t start_ms_ = 0;
  bool battery_below_ = false;
  std::uint32_t battery_below_since_ms_ = 0;
  LandReason land_reason_ = LandReason::kNone;
};

}  // namespace tofpilot::onboard

// SPDX-License-Identifier: Apache-2.0
#pragma once

#include "tofpilot/onboard/paper_policy.hpp"
#include "tofpilot/onboard/params.hpp"

namespace tofpilot::onboard {

/// One hover setpoint: body-frame velocity, absolute height, yaw rate. The content of a CRTP
/// hover setpoint (vx, vy, yawrate, zDistance).
struct Setpoint {
  float vx_mps = 0.0f;        ///< body frame, forward positive
  float vy_mps = 0.0f;        ///< body frame, left positive (the paper policy keeps 0)
  float z_m = 0.0f;           ///< absolute height
  float yaw_rate_dps = 0.0f;  ///< counter-clockwise (left) positive
};

/// Turns normalised commands into setpoints: MAX_VX substitution, float32 height integration,
/// relax toward cruise height, height clamp, acceleration limits against the previous
/// setpoint. All in float32 in the firmware's order, timed by the nominal frame period.
class SetpointShaper final {
 public:
  explicit SetpointShaper(const AvoidanceParams& params = {}) noexcept;
  /// Back to the state right after take-off: height = default height, previous vx = 0.
  void reset() noexcept;
  void shape(const PolicyCommand& command, Setpoint* out) noexcept;
  [[nodiscard]] Setpoint shape(const PolicyCommand& command) noexcept {
    Setpoint sp;
    shape(command, &sp);
    return sp;
  }
  [[nodiscard]] float height_m() const noexcept { return height_m_; }
  [[nodiscard]] float previous_vx_mps() const noexcept { return previous_vx_mps_; }

 private:
  float max_vx_mps_;
  float max_vz_mps_;
  float max_yaw_rate_dps_;
  float height_step_s_;
  float default_height_m_;
  float relax_band_m_;
  float relax_step_m_;    // relax speed x frame period
  float accel_step_mps_;  // max_accel x frame period
  float decel_step_mps_;  // max_decel x frame period
  float min_height_m_;
  float max_height_m_;
  float height_m_ = 0.0f;
  float previous_vx_mps_ = 0.0f;
};

}  // namespace tofpilot::onboard

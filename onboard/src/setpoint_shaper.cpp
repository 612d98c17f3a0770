// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/onboard/setpoint_shaper.hpp"

#include <cmath>

namespace tofpilot::onboard {
namespace {
constexpr float kFullSpeedCommand = 0.99f;  // commands above this fly at max_vx
constexpr float kVerticalDeadband = 0.01f;  // |vz| below this counts as "no vertical command"
}  // namespace

SetpointShaper::SetpointShaper(const AvoidanceParams& params) noexcept
    : max_vx_mps_(params.max_vx_mps),
      max_vz_mps_(params.max_vz_mps),
      max_yaw_rate_dps_(params.max_yaw_rate_dps),
      height_step_s_(params.height_step_s),
      default_height_m_(params.default_height_m),
      relax_band_m_(params.relax_band_m),
      relax_step_m_(params.relax_speed_mps * params.frame_period_s),
      accel_step_mps_(params.max_accel_mps2 * params.frame_period_s),
      decel_step_mps_(params.max_decel_mps2 * params.frame_period_s),
      min_height_m_(params.min_height_m),
      max_height_m_(params.max_height_m) {
  reset();
}

void SetpointShaper::reset() noexcept {
  height_m_ = default_height_m_;
  previous_vx_mps_ = 0.0f;
}

void SetpointShaper::shape(const PolicyCommand& command, Setpoint* out) noexcept {
  // Every step in float32 and in the firmware's order: the golden sp_z depends on it.
  float vx = command.vx > kFullSpeedCommand ? max_vx_mps_ : command.vx;
  const float vz = command.vz * max_vz_mps_;
  const float yaw_rate = command.turn_out * max_yaw_rate_dps_;

  float z = height_m_ + vz * height_step_s_;
  if (std::fabs(vz) < kVerticalDeadband && std::fabs(z - default_height_m_) > relax_band_m_) {
    z = z > default_height_m_ ? z - relax_step_m_ : z + relax_step_m_;
  }
  if (z < min_height_m_) {
    z = min_height_m_;
  } else if (z > max_height_m_) {
    z = max_height_m_;
  }
  height_m_ = z;

  const float p = previous_vx_mps_;
  if (vx > p && vx - p > accel_step_mps_) vx = p + accel_step_mps_;
  if (vx < p && p - vx > decel_step_mps_) vx = p - decel_step_mps_;
  previous_vx_mps_ = vx;

  *out = Setpoint{vx, 0.0f, z, yaw_rate};
}

}  // namespace tofpilot::onboard

// SPDX-License-Identifier: Apache-2.0
// Frames and motion for the ObstacleMemory and TofpilotPolicy tests.
#pragma once

#include <cstddef>
#include <cstdint>

#include "tofpilot/onboard/depth_frame.hpp"
#include "tofpilot/onboard/obstacle_memory.hpp"

namespace tofpilot::onboard::testing {

inline constexpr float kFlightHeightM = 0.4f;

/// Level flight at kFlightHeightM with this body speed and yaw rate.
inline MotionEstimate moving(float vx_mps = 0.0f, float yaw_rate_dps = 0.0f) {
  MotionEstimate m;
  m.vx_mps = vx_mps;
  m.yaw_rate_dps = yaw_rate_dps;
  m.height_m = kFlightHeightM;
  return m;
}

/// A wall across the field of view at `mm`, in rows first_row..last_row (the middle rows lie
/// inside the flight band); the other zones report no target.
inline DepthFrame wall_rows(std::int16_t mm, std::size_t first_row, std::size_t last_row) {
  DepthFrame f = DepthFrame::all_invalid();
  for (std::size_t row = first_row; row <= last_row; ++row) {
    for (std::size_t col = 0; col < 8; ++col) f.set_zone(row, col, mm);
  }
  return f;
}

}  // namespace tofpilot::onboard::testing

// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <cstdint>

namespace tofpilot::onboard {

/// Every tunable of the avoidance core. Defaults are the values of the paper's released
/// firmware (parameter group `ToF_FLY_PARAMS` and its constants); see docs/onboard.md.
struct AvoidanceParams {
  // --- feature extraction ---------------------------------------------------------------
  /// A valid zone is occupied when its distance is at most this (inclusive). <= 32767.
  std::uint16_t occupied_max_mm = 2000;
  /// Islands that get features and may be selected, first in raster order (firmware: 6).
  /// Islands beyond the cap are still counted. 1..kMaxGroupCapacity; 16 means "no cap".
  std::uint8_t max_groups = 6;
  /// Smallest island (in native zones) that can be selected as the target.
  std::uint8_t min_group_pixels = 2;

  // --- decision tree (PaperPolicy) ------------------------------------------------------
  std::uint16_t fear_distance_mm = 150;     ///< `Fear_dis`: back off at or below
  std::uint16_t stop_distance_mm = 400;     ///< `Stop_dis`: stop and turn at or below
  std::uint16_t slow_distance_mm = 700;     ///< `SLOW_DIS`: end of the slow band
  std::uint16_t react_distance_mm = 1400;   ///< `React_dis`: react below
  std::uint16_t ground_distance_mm = 400;   ///< climb when a floor group is nearer than this
  std::uint16_t ceiling_distance_mm = 600;  ///< descend when a ceiling group is nearer
  std::uint8_t ground_top_row = 6;          ///< floor group: top row at or below this row
  std::uint8_t ceiling_bottom_row = 2;      ///< ceiling group: bottom row at or above this row

  float fear_vx = -0.2f;        ///< normalised forward command when backing off
  float slow_scale = 0.7f;      ///< slope of the danger-zone slow band
  float medium_scale = 1.0f;    ///< slope of the medium band
  float climb_vz = 0.2f;        ///< normalised vertical command near the floor
  float descend_vz = -0.5f;     ///< normalised vertical command near the ceiling
  float turn_slow = 0.7f;       ///< normalised turn, caution/medium
  float turn_max = 1.0f;        ///< normalised turn, stop/slow ("hard")
  float turn_dead_end = 3.0f;   ///< normalised turn when the dead-end handler fires
  float dead_end_ratio = 0.8f;  ///< share of hard turns in the history that triggers it

  // --- setpoint shaper ------------------------------------------------------------------
  float max_vx_mps = 1.0f;           ///< `MAX_VX`: replaces commands above 0.99
  float max_accel_mps2 = 1.0f;       ///< `MAX_AX`
  float max_decel_mps2 = 10.0f;      ///< `MAX_NEG_AX`
  float max_vz_mps = 0.5f;           ///< `MAX_VZ`: scale of the vertical command
  float max_yaw_rate_dps = 60.0f;    ///< `MAX_YAW_RATE`: scale of the turn command, CCW+
  float default_height_m = 0.6f;     ///< `defaultH`: cruise height after take-off
  float height_step_s = 0.075f;      ///< integration step of the height (firmware: 75 ms)
  float frame_period_s = 1.0f / 15;  ///< nominal frame period used by relax and accel limits
  float relax_band_m = 0.05f;        ///< height relaxes toward cruise while outside this band
  float relax_speed_mps = 0.05f;     ///< `SLOW_VZ`
  float min_height_m = 0.2f;
  float max_height_m = 1.2f;

  // --- supervisor -----------------------------------------------------------------------
  /// Land this long after the first processed frame (`ToFly`); 0 = no flight timer.
  std::uint32_t flight_time_limit_ms = 0;
  float battery_low_v = 3.2f;                ///< `pmIsBatteryLow` threshold
  std::uint32_t battery_low_hold_ms = 5000;  ///< ... held this long
};

}  // namespace tofpilot::onboard

// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <array>
#include <cstdint>

#include "tofpilot/onboard/depth_frame.hpp"

namespace tofpilot::onboard {

/// What the drone's state estimate says about its own motion, in its body frame.
struct MotionEstimate {
  float vx_mps = 0.0f;        ///< forward
  float vy_mps = 0.0f;        ///< left
  float yaw_rate_dps = 0.0f;  ///< counter-clockwise positive
  float height_m = 0.0f;      ///< above the floor (the Flow deck's range)
  float pitch_deg = 0.0f;     ///< nose down positive
};

struct ObstacleMemoryParams {
  float mount_forward_m = 0.03f;  ///< the sensor ahead of the body centre
  /// A hit counts as an obstacle when it lies within this of the flight height: the body is
  /// +-3 cm, the rest is the height hold's error and what the tilt does to the estimate.
  float band_half_height_m = 0.15f;
  float max_range_m = 2.0f;          ///< nothing farther is stored, or kept
  float merge_distance_m = 0.06f;    ///< a hit this close to a stored point refreshes it
  std::uint16_t forget_frames = 60;  ///< 4 s at 15 Hz: then a point is forgotten
};

/// One remembered obstacle point, in the body frame of the last frame (x forward, y left).
struct MemoryPoint {
  float x_m = 0.0f;
  float y_m = 0.0f;
  std::uint16_t last_seen = 0;  ///< frame counter of the last observation
  std::uint8_t hits = 0;        ///< observations, saturating at 255
};

/// What the drone has seen near its flight height, kept when it leaves the field of view.
/// A thin chromed leg or a glass pane returns only within 0.3-0.5 m; once the drone turns,
/// the sensor no longer sees it, but the memory does. Points move with the drone's own motion
/// (the state estimate) and are forgotten after `forget_frames` or beyond `max_range_m`.
/// Nothing the sensor fails to see deletes a point: for glass and metal, "no return" is not
/// "free".
///
/// Fixed memory (kCapacity points), no heap; every call is O(kCapacity).
class ObstacleMemory final {
 public:
  static constexpr std::uint8_t kCapacity = 96;

  explicit ObstacleMemory(const ObstacleMemoryParams& params = {}) noexcept;
  void reset() noexcept;
  /// Moves the stored points by the drone's motion over `dt_s` (rotation about the body
  /// centre, then the translation), and forgets those out of range.
  void move(const MotionEstimate& motion, float dt_s) noexcept;
  /// Stores the nearest obstacle hit of each column of `frame` (8x8 or 4x4), one frame later
  /// than the last call: hits below or above the flight band (floor, table tops, ceiling) are
  /// not obstacles. Forgets points older than `forget_frames`.
  void observe(const DepthFrame& frame, const MotionEstimate& motion) noexcept;

  [[nodiscard]] std::uint8_t size() const noexcept { return count_; }
  [[nodiscard]] const MemoryPoint& point(std::uint8_t i) const noexcept { return points_[i]; }
  [[nodiscard]] std::uint16_t frame_count() const noexcept { return frame_; }
  [[nodiscard]] const ObstacleMemoryParams& params() const noexcept { return params_; }

  /// Distance the body centre can travel along the unit direction (cos_h, sin_h) before a
  /// stored point comes within `half_width_m` of its path; `limit_m` if none does.
  [[nodiscard]] float free_distance(float cos_h, float sin_h, float half_width_m,
                                    float limit_m) const noexcept;

 private:
  void store(float x_m, float y_m) noexcept;
  void forget_old() noexcept;

  ObstacleMemoryParams params_;
  std::array<MemoryPoint, kCapacity> points_{};
  std::uint8_t count_ = 0;
  std::uint16_t frame_ = 0;
};

}  // namespace tofpilot::onboard

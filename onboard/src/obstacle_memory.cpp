// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/onboard/obstacle_memory.hpp"

#include <cmath>

namespace tofpilot::onboard {
namespace {

constexpr float kDegToRad = 0.017453292519943295f;

// tan of each zone centre's angle from the sensor axis, by column (left positive) or by row
// (up positive): (3.5 - i) x 5.625 deg at 8x8, (1.5 - i) x 11.25 deg at 4x4.
constexpr std::array<float, 8> kTan8{0.35780572f,  0.25048696f,  0.14833599f,  0.04912685f,
                                     -0.04912685f, -0.14833599f, -0.25048696f, -0.35780572f};
constexpr std::array<float, 4> kTan4{0.30334668f, 0.09849140f, -0.09849140f, -0.30334668f};

// sin and cos by their series, so the host and the Cortex-M4 give the same bits (no libm);
// |x| <= 0.6 rad (35 deg) keeps the error below 1e-6.
void sin_cos(float x, float* s, float* c) noexcept {
  const float x2 = x * x;
  *s = x * (1.0f - x2 / 6.0f * (1.0f - x2 / 20.0f * (1.0f - x2 / 42.0f)));
  *c = 1.0f - x2 / 2.0f * (1.0f - x2 / 12.0f * (1.0f - x2 / 30.0f * (1.0f - x2 / 56.0f)));
}

float clamp_angle(float x) noexcept { return x > 0.6f ? 0.6f : (x < -0.6f ? -0.6f : x); }

}  // namespace

ObstacleMemory::ObstacleMemory(const ObstacleMemoryParams& params) noexcept : params_(params) {}

void ObstacleMemory::reset() noexcept {
  count_ = 0;
  frame_ = 0;
}

void ObstacleMemory::move(const MotionEstimate& motion, float dt_s) noexcept {
  float s = 0.0f;
  float c = 1.0f;
  sin_cos(clamp_angle(motion.yaw_rate_dps * kDegToRad * dt_s), &s, &c);
  const float dx = motion.vx_mps * dt_s;
  const float dy = motion.vy_mps * dt_s;
  const float range2 = params_.max_range_m * params_.max_range_m;
  std::uint8_t kept = 0;
  for (std::uint8_t i = 0; i < count_; ++i) {
    MemoryPoint p = points_[i];
    // The body moved by (dx, dy) and turned by the yaw: the point moves back and turns the
    // other way.
    const float x = p.x_m - dx;
    const float y = p.y_m - dy;
    p.x_m = c * x + s * y;
    p.y_m = -s * x + c * y;
    if (p.x_m * p.x_m + p.y_m * p.y_m <= range2) points_[kept++] = p;
  }
  count_ = kept;
}

void ObstacleMemory::observe(const DepthFrame& frame, const MotionEstimate& motion) noexcept {
  ++frame_;
  forget_old();
  const bool is_8x8 = frame.resolution == Resolution::k8x8;
  const std::size_t width = frame.width();
  const float* tans = is_8x8 ? kTan8.data() : kTan4.data();
  float sin_p = 0.0f;
  float cos_p = 1.0f;
  sin_cos(clamp_angle(motion.pitch_deg * kDegToRad), &sin_p, &cos_p);
  const float band = params_.band_half_height_m;
  for (std::size_t col = 0; col < width; ++col) {
    float nearest_x = params_.max_range_m;
    float nearest_y = 0.0f;
    bool found = false;
    for (std::size_t row = 0; row < width; ++row) {
      const std::size_t zone = row * width + col;
      if (!zone_valid(frame, zone) || frame.distance_mm[zone] < 0) continue;
      const float d_m = static_cast<float>(frame.distance_mm[zone]) * 0.001f;
      // Sensor frame (d ahead, up by d tan(el)), pitched nose down by pitch.
      const float up_m = d_m * tans[row];
      const float ahead_m = d_m * cos_p + up_m * sin_p;
      const float rise_m = up_m * cos_p - d_m * sin_p;
      if (rise_m > band || rise_m < -band) continue;  // floor, table top, ceiling
      const float x_m = params_.mount_forward_m + ahead_m;
      if (x_m < nearest_x) {
        nearest_x = x_m;
        nearest_y = d_m * tans[col];
        found = true;
      }
    }
    if (found) store(nearest_x, nearest_y);
  }
}

void ObstacleMemory::store(float x_m, float y_m) noexcept {
  const float merge2 = params_.merge_distance_m * params_.merge_distance_m;
  std::uint8_t oldest = 0;
  std::uint16_t oldest_age = 0;
  for (std::uint8_t i = 0; i < count_; ++i) {
    MemoryPoint& p = points_[i];
    const float ex = p.x_m - x_m;
    const float ey = p.y_m - y_m;
    // Not with a point of this frame: neighbouring columns of a near wall are closer than the
    // merge distance, and would collapse into one point.
    if (p.last_seen != frame_ && ex * ex + ey * ey <= merge2) {
      // Still there: refreshed where it is. Moving it to the new hit would drag a remembered
      // wall along with the view as the drone turns, and forget what it passed.
      p.last_seen = frame_;
      if (p.hits < 255) ++p.hits;
      return;
    }
    const auto age = static_cast<std::uint16_t>(frame_ - p.last_seen);
    if (age >= oldest_age) {
      oldest_age = age;
      oldest = i;
    }
  }
  const std::uint8_t slot = count_ < kCapacity ? count_++ : oldest;
  points_[slot] = MemoryPoint{x_m, y_m, frame_, 1};
}

void ObstacleMemory::forget_old() noexcept {
  std::uint8_t kept = 0;
  for (std::uint8_t i = 0; i < count_; ++i) {
    const auto age = static_cast<std::uint16_t>(frame_ - points_[i].last_seen);
    if (age <= params_.forget_frames) points_[kept++] = points_[i];
  }
  count_ = kept;
}

float ObstacleMemory::free_distance(float cos_h, float sin_h, float half_width_m,
                                    float limit_m) const noexcept {
  const float w2 = half_width_m * half_width_m;
  float free_m = limit_m;
  for (std::uint8_t i = 0; i < count_; ++i) {
    const MemoryPoint& p = points_[i];
    const float along = p.x_m * cos_h + p.y_m * sin_h;
    const float lateral = p.y_m * cos_h - p.x_m * sin_h;
    const float lateral2 = lateral * lateral;
    if (lateral2 >= w2) continue;
    if (along <= 0.0f) continue;                     // behind, or beside: moving away from it
    if (along * along + lateral2 < w2) return 0.0f;  // already within reach, and closing in
    const float contact_m = along - std::sqrt(w2 - lateral2);
    if (contact_m < free_m) free_m = contact_m;
  }
  return free_m < 0.0f ? 0.0f : free_m;
}

}  // namespace tofpilot::onboard

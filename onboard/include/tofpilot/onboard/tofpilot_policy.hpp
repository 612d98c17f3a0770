// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <array>
#include <cstdint>

#include "tofpilot/onboard/depth_frame.hpp"
#include "tofpilot/onboard/obstacle_memory.hpp"
#include "tofpilot/onboard/setpoint_shaper.hpp"

namespace tofpilot::onboard {

struct TofpilotParams {
  float max_vx_mps = 1.0f;       ///< vmax
  float cruise_height_m = 0.6f;  ///< the height it holds
  /// Half the corridor the body needs: 6.5 cm to the propeller tips plus a margin for the
  /// estimate's error and the lag of a turn.
  float half_width_m = 0.15f;
  float lookahead_m = 2.0f;  ///< free distance beyond this counts as open
  /// The least visible material's range: a thin chromed leg returns below about 0.45 m.
  /// The speed always lets the drone stop within it (less the margin).
  float visible_range_m = 0.45f;
  float stop_margin_m = 0.08f;  ///< kept between the body's reach and what it stops for
  /// Planned deceleration, below the 3.6 m/s2 the tilt limit allows: harder braking pitches
  /// fast enough to lose the Flow deck.
  float brake_mps2 = 2.5f;
  /// From a frame's integration to the body slowing: the sensor's 50 ms, half a frame, the
  /// attitude loop.
  float reaction_s = 0.2f;
  float accel_mps2 = 1.0f;         ///< speed-up limit (the firmware's MAX_AX)
  float max_yaw_rate_dps = 90.0f;  ///< turning
  float yaw_gain_per_s = 2.5f;     ///< yaw rate per radian toward the chosen heading
  /// A heading is blocked below this free distance; when every heading is, the drone turns
  /// on the spot, always the same way, until it sees a way out (no corner oscillation).
  float blocked_m = 0.5f;
  float open_m = 1.0f;  ///< a heading this free, within 20 deg, ends a turn on the spot
  /// Remembered points closer than this (centre to point) push the drone away from them, at
  /// up to side_speed_mps: out of a corner, away from a leg it passes.
  float side_clear_m = 0.22f;
  float side_speed_mps = 0.25f;
  float frame_period_s = 1.0f / 15.0f;
  ObstacleMemoryParams memory{};
};

/// What the policy saw and chose for one frame (for logs, tests and the bench).
struct TofpilotDecision {
  static constexpr std::uint8_t kHeadings = 13;  ///< -60 .. +60 deg in 10 deg steps
  std::array<float, kHeadings> free_m{};         ///< free distance along each heading
  std::int8_t chosen = 0;                        ///< index - 6: tens of degrees, left positive
  bool turning_on_spot = false;
  float speed_limit_mps = 0.0f;  ///< what the free distance and the visibility allow
  Setpoint setpoint;
};

/// The tofpilot policy: remembers what it has seen (ObstacleMemory), moves that memory with
/// the state estimate, flies toward the freest heading near its own, at a speed that lets it
/// stop within what it can see, steps sideways away from what it passes close, and turns on
/// the spot one way only when boxed in.
///
/// Freestanding: fixed memory (kStaticBytesMax bounds sizeof, checked at compile time), no
/// heap, float32 only, no libm except sqrt (exact on both the host and the Cortex-M4).
class TofpilotPolicy final {
 public:
  static constexpr unsigned kStaticBytesMax = 16 * 1024;  ///< the issue's on-drone budget
  explicit TofpilotPolicy(const TofpilotParams& params = {}) noexcept;
  void reset() noexcept;
  void decide(const DepthFrame& frame, const MotionEstimate& motion,
              TofpilotDecision* out) noexcept;
  [[nodiscard]] const ObstacleMemory& memory() const noexcept { return memory_; }
  [[nodiscard]] const TofpilotParams& params() const noexcept { return params_; }

 private:
  [[nodiscard]] float stoppable_speed(float free_m) const noexcept;
  [[nodiscard]] std::int8_t choose_heading(const TofpilotDecision& d) noexcept;
  void push_away(float* vx_mps, float* vy_mps) const noexcept;

  TofpilotParams params_;
  ObstacleMemory memory_;
  std::int8_t previous_choice_ = 0;
  std::int8_t spot_turn_ = 0;  ///< +1 left, -1 right while turning on the spot, else 0
  float previous_vx_mps_ = 0.0f;
  float visible_speed_mps_ = 0.0f;  ///< stoppable within visible_range_m: fixed by the params
};

}  // namespace tofpilot::onboard

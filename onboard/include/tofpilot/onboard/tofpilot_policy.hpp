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
  float half_width_m = 0.2f;
  float lookahead_m = 2.0f;  ///< free distance beyond this counts as open
  /// The least visible material's range: a thin chromed leg returns below about 0.45 m.
  /// The speed always lets the drone stop within it (less the margin).
  float visible_range_m = 0.45f;
  float stop_margin_m = 0.08f;  ///< kept between the body's reach and what it stops for
  /// Planned deceleration, below the 3.6 m/s2 the tilt limit allows: harder braking pitches
  /// fast enough to lose the Flow deck.
  float brake_mps2 = 1.8f;
  /// When something shows up nearer than the planned braking needs (a leg at its 0.45 m):
  /// the tilt limit's 3.6 m/s2, less a margin.
  float hard_brake_mps2 = 3.4f;
  /// Near anything (any direction): at most this speed per metre of gap beyond body_reach_m.
  /// The estimate drifts by up to 0.1 m/s, and more after a brake; close to a wall there is
  /// no room for either.
  float near_speed_per_s = 3.0f;
  float body_reach_m = 0.1f;
  /// Headings are also scored by the free distance of a wider corridor: it keeps to the
  /// middle of a gap rather than skim a wall.
  float comfort_half_width_m = 0.3f;
  float comfort_weight = 0.5f;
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
  float side_clear_m = 0.3f;
  float side_speed_mps = 0.3f;
  float frame_period_s = 1.0f / 15.0f;
  /// A landing spot is clear when nothing remembered is nearer (centre to point): a lamp's
  /// 15 cm base around its pole, the estimate's drift during the descent.
  float land_clear_m = 0.35f;
  float land_search_mps = 0.3f;   ///< looking for such a spot ...
  float land_search_s = 1.5f;     ///< ... for this long between looks
  float land_stopped_mps = 0.1f;  ///< it looks (and lands) only below this speed
  ObstacleMemoryParams memory{};
};

/// What the policy saw and chose for one frame (for logs, tests and the bench).
struct TofpilotDecision {
  static constexpr std::uint8_t kHeadings = 13;  ///< -60 .. +60 deg in 10 deg steps
  std::array<float, kHeadings> free_m{};         ///< free distance along each heading
  std::array<float, kHeadings> comfort_m{};      ///< the same for the wider corridor
  float nearest_m = 0.0f;                        ///< nearest remembered point (centre to it)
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
  /// Time to land: from the next decide() on, it brakes to a stop, turns once on the spot
  /// to see what is around (a chromed leg shows only within 0.45 m), and reports
  /// landing_ready() if nothing is within land_clear_m; else it flies on slowly and tries
  /// again. Idempotent; reset() ends it.
  void prepare_landing() noexcept;
  [[nodiscard]] bool landing_ready() const noexcept { return landing_ == Landing::kReady; }
  /// The nearest remembered point at the last decide() (centre to point, metres).
  [[nodiscard]] float nearest_m() const noexcept { return nearest_m_; }

 private:
  [[nodiscard]] float stoppable_speed(float free_m, float brake_mps2) const noexcept;
  [[nodiscard]] std::int8_t choose_heading(const TofpilotDecision& d) noexcept;
  void push_away(float free_ahead_m, float* vx_mps, float* vy_mps) const noexcept;

  TofpilotParams params_;
  ObstacleMemory memory_;
  std::int8_t previous_choice_ = 0;
  std::int8_t spot_turn_ = 0;  ///< +1 left, -1 right while turning on the spot, else 0
  float previous_vx_mps_ = 0.0f;
  float visible_speed_mps_ = 0.0f;
  float nearest_m_ = 0.0f;
  enum class Landing : std::uint8_t { kNo, kStopping, kLooking, kSearching, kReady };
  /// The landing steps; true when they decided this frame's setpoint.
  bool landing_step(const MotionEstimate& motion, TofpilotDecision* out) noexcept;
  Landing landing_ = Landing::kNo;
  std::uint8_t landing_frames_ = 0;  ///< frames in the current landing step  ///< stoppable within
                                     ///< visible_range_m: fixed by the params
};

}  // namespace tofpilot::onboard

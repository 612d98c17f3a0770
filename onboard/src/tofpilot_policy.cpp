// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/onboard/tofpilot_policy.hpp"

#include <cmath>

namespace tofpilot::onboard {
namespace {

constexpr std::uint8_t kN = TofpilotDecision::kHeadings;
constexpr std::int8_t kCentre = 6;  // the index of straight ahead
// Headings -60 .. +60 deg, left positive.
constexpr std::array<float, kN> kCos{
    0.50000000f, 0.64278761f, 0.76604444f, 0.86602540f, 0.93969262f, 0.98480775f, 1.00000000f,
    0.98480775f, 0.93969262f, 0.86602540f, 0.76604444f, 0.64278761f, 0.50000000f};
constexpr std::array<float, kN> kSin{
    -0.86602540f, -0.76604444f, -0.64278761f, -0.50000000f, -0.34202014f, -0.17364818f, 0.00000000f,
    0.17364818f,  0.34202014f,  0.50000000f,  0.64278761f,  0.76604444f,  0.86602540f};
constexpr float kStepRad = 0.17453293f;  // 10 deg
constexpr float kRadToDeg = 57.2957795f;
// Headings within 20 deg are in the field of view (22.5 deg half-width); beyond, only the
// memory speaks, and what it has not seen is not known to be free.
constexpr std::int8_t kSeenSteps = 2;
// Score: metres of free distance, less per 10 deg of turn and of change from the last choice
// (the change term keeps a choice unless another is clearly better: no dithering).
constexpr float kTurnCostM = 0.05f;
constexpr float kSwitchCostM = 0.04f;

std::int8_t steps_off(std::uint8_t i) noexcept { return static_cast<std::int8_t>(i - kCentre); }
float magnitude(std::int8_t v) noexcept { return static_cast<float>(v < 0 ? -v : v); }
float clamp(float v, float lo, float hi) noexcept { return v < lo ? lo : (v > hi ? hi : v); }

}  // namespace

static_assert(sizeof(TofpilotPolicy) <= TofpilotPolicy::kStaticBytesMax);

TofpilotPolicy::TofpilotPolicy(const TofpilotParams& params) noexcept
    : params_(params), memory_(params.memory) {
  visible_speed_mps_ = stoppable_speed(params_.visible_range_m, params_.hard_brake_mps2);
}

void TofpilotPolicy::reset() noexcept {
  memory_.reset();
  previous_choice_ = 0;
  spot_turn_ = 0;
  previous_vx_mps_ = 0.0f;
  nearest_m_ = 0.0f;
  landing_ = Landing::kNo;
  landing_frames_ = 0;
}

void TofpilotPolicy::prepare_landing() noexcept {
  if (landing_ != Landing::kNo) return;
  landing_ = Landing::kStopping;
  landing_frames_ = 0;
}

bool TofpilotPolicy::landing_step(const MotionEstimate& motion, TofpilotDecision* out) noexcept {
  const float speed2 = motion.vx_mps * motion.vx_mps + motion.vy_mps * motion.vy_mps;
  const bool stopped = speed2 < params_.land_stopped_mps * params_.land_stopped_mps;
  const bool clear = out->nearest_m >= params_.land_clear_m;
  const auto enter = [this](Landing next) {
    landing_ = next;
    landing_frames_ = 0;
  };
  if (landing_ == Landing::kStopping && stopped)
    enter(clear ? Landing::kLooking : Landing::kSearching);
  if (landing_ == Landing::kSearching &&
      static_cast<float>(landing_frames_) * params_.frame_period_s >= params_.land_search_s) {
    enter(Landing::kStopping);
  }
  if (landing_ == Landing::kLooking && !clear) enter(Landing::kSearching);
  if (landing_ == Landing::kLooking &&
      static_cast<float>(landing_frames_) * params_.frame_period_s * params_.max_yaw_rate_dps >=
          360.0f) {
    enter(Landing::kReady);
  }
  if (landing_frames_ < 255) ++landing_frames_;
  if (landing_ != Landing::kLooking) return false;  // the cruise decides, its speed capped
  push_away(out->free_m[kCentre], &out->setpoint.vx_mps, &out->setpoint.vy_mps);
  out->setpoint.yaw_rate_dps = params_.max_yaw_rate_dps;
  out->turning_on_spot = true;
  previous_vx_mps_ = 0.0f;
  return true;
}

float TofpilotPolicy::stoppable_speed(float free_m, float brake_mps2) const noexcept {
  // v t + v^2 / (2 a) = usable distance, for v.
  const float usable_m = free_m - params_.stop_margin_m;
  if (usable_m <= 0.0f) return 0.0f;
  const float a = brake_mps2;
  const float t = params_.reaction_s;
  return a * (std::sqrt(t * t + 2.0f * usable_m / a) - t);
}

std::int8_t TofpilotPolicy::choose_heading(const TofpilotDecision& d) noexcept {
  std::int8_t best = 0;
  float best_score = -1e9f;
  for (std::uint8_t i = 0; i < kN; ++i) {
    const std::int8_t off = steps_off(i);
    float free_m = d.free_m[i] < params_.lookahead_m ? d.free_m[i] : params_.lookahead_m;
    if (magnitude(off) > kSeenSteps && free_m > params_.open_m) free_m = params_.open_m;
    const float comfort_m = d.comfort_m[i] < free_m ? d.comfort_m[i] : free_m;
    free_m += params_.comfort_weight * comfort_m;
    const auto change = static_cast<std::int8_t>(off - previous_choice_);
    const float score = free_m - kTurnCostM * magnitude(off) - kSwitchCostM * magnitude(change);
    if (score > best_score) {
      best_score = score;
      best = off;
    }
  }
  return best;
}

void TofpilotPolicy::push_away(float free_ahead_m, float* vx_mps, float* vy_mps) const noexcept {
  // Away from every remembered point nearer than side_clear_m, harder the nearer: it steps
  // out of a corner and away from a leg it passes, in whatever direction that is.
  const float clear = params_.side_clear_m;
  float push_x = 0.0f;
  float push_y = 0.0f;
  for (std::uint8_t i = 0; i < memory_.size(); ++i) {
    const MemoryPoint& p = memory_.point(i);
    const float r2 = p.x_m * p.x_m + p.y_m * p.y_m;
    if (r2 >= clear * clear || r2 <= 0.0f) continue;
    const float r = std::sqrt(r2);
    const float strength = (clear - r) / clear * params_.side_speed_mps / r;
    push_x -= p.x_m * strength;
    push_y -= p.y_m * strength;
  }
  const float norm2 = push_x * push_x + push_y * push_y;
  const float max = params_.side_speed_mps;
  if (norm2 > max * max) {
    const float scale = max / std::sqrt(norm2);
    push_x *= scale;
    push_y *= scale;
  }
  // Pushed forward by something behind: no faster than it could stop within what is ahead.
  const float forward_limit = stoppable_speed(free_ahead_m, params_.hard_brake_mps2);
  *vx_mps = push_x < forward_limit ? push_x : forward_limit;
  *vy_mps = push_y;
}

void TofpilotPolicy::decide(const DepthFrame& frame, const MotionEstimate& motion,
                            TofpilotDecision* out) noexcept {
  memory_.move(motion, params_.frame_period_s);
  memory_.observe(frame, motion);
  bool all_blocked = true;
  bool seen_open = false;
  float free_left = 0.0f;
  float free_right = 0.0f;
  for (std::uint8_t i = 0; i < kN; ++i) {
    const float f =
        memory_.free_distance(kCos[i], kSin[i], params_.half_width_m, params_.lookahead_m);
    out->free_m[i] = f;
    out->comfort_m[i] =
        memory_.free_distance(kCos[i], kSin[i], params_.comfort_half_width_m, params_.lookahead_m);
    const std::int8_t off = steps_off(i);
    all_blocked = all_blocked && f < params_.blocked_m;
    seen_open = seen_open || (magnitude(off) <= kSeenSteps && f >= params_.open_m);
    if (off > 0) free_left += f;
    if (off < 0) free_right += f;
  }
  // Boxed in: turn on the spot, one way, until the field of view shows a way out.
  if (spot_turn_ != 0 && seen_open) spot_turn_ = 0;
  if (spot_turn_ == 0 && all_blocked) spot_turn_ = free_left >= free_right ? 1 : -1;

  float nearest2 = params_.memory.max_range_m * params_.memory.max_range_m;
  for (std::uint8_t i = 0; i < memory_.size(); ++i) {
    const MemoryPoint& p = memory_.point(i);
    const float r2 = p.x_m * p.x_m + p.y_m * p.y_m;
    if (r2 < nearest2) nearest2 = r2;
  }
  out->nearest_m = std::sqrt(nearest2);
  nearest_m_ = out->nearest_m;

  Setpoint& sp = out->setpoint;
  sp.z_m = params_.cruise_height_m;
  if (landing_ != Landing::kNo && landing_step(motion, out)) return;
  float push_x = 0.0f;
  push_away(out->free_m[kCentre], &push_x, &sp.vy_mps);
  out->turning_on_spot = spot_turn_ != 0;
  if (spot_turn_ != 0) {
    out->chosen = 0;
    out->speed_limit_mps = 0.0f;
    sp.vx_mps = push_x;
    sp.yaw_rate_dps = static_cast<float>(spot_turn_) * params_.max_yaw_rate_dps;
    previous_vx_mps_ = 0.0f;
    previous_choice_ = 0;
    return;
  }
  const std::int8_t choice = choose_heading(*out);
  previous_choice_ = choice;
  out->chosen = choice;
  const float yaw_dps =
      clamp(params_.yaw_gain_per_s * static_cast<float>(choice) * kStepRad * kRadToDeg,
            -params_.max_yaw_rate_dps, params_.max_yaw_rate_dps);
  const float ahead_m = out->free_m[kCentre];
  float limit = stoppable_speed(ahead_m, params_.brake_mps2);
  if (visible_speed_mps_ < limit) limit = visible_speed_mps_;
  if (params_.max_vx_mps < limit) limit = params_.max_vx_mps;
  if (landing_ == Landing::kStopping || landing_ == Landing::kReady) limit = 0.0f;
  if (landing_ == Landing::kSearching && params_.land_search_mps < limit) {
    limit = params_.land_search_mps;
  }
  const float near_limit = params_.near_speed_per_s * (out->nearest_m - params_.body_reach_m);
  if (near_limit < limit) limit = near_limit > 0.0f ? near_limit : 0.0f;
  // Turning hard, slower: the velocity lags the heading, and the body slides outward.
  limit *= 1.0f - 0.5f * (yaw_dps < 0.0f ? -yaw_dps : yaw_dps) / params_.max_yaw_rate_dps;
  out->speed_limit_mps = limit;
  float vx = limit;
  const float ramp = previous_vx_mps_ + params_.accel_mps2 * params_.frame_period_s;
  if (vx > ramp) vx = ramp;
  // Slow down at the planned rate (a harder brake costs the Flow deck its estimate), unless
  // only a harder one still stops in time.
  const float gentle = previous_vx_mps_ - params_.brake_mps2 * params_.frame_period_s;
  if (vx < gentle) {
    const float hard_limit = stoppable_speed(ahead_m, params_.hard_brake_mps2);
    vx = gentle < hard_limit ? gentle : hard_limit;
  }
  // The ramps follow the cruise speed; the push comes on top (it must not build up).
  previous_vx_mps_ = vx;
  if (push_x < 0.0f) vx += push_x;  // pushed back by something close ahead
  sp.vx_mps = vx;
  sp.yaw_rate_dps = yaw_dps;
}

}  // namespace tofpilot::onboard

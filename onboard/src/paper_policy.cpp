// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/onboard/paper_policy.hpp"

namespace tofpilot::onboard {
namespace {

// Fixed geometry of the firmware (8x8 zone coordinates, inclusive ranges).
//   danger zone  rows 3-5, cols 3-4      caution zone  rows 2-5, cols 2-5
struct ZoneBox {
  std::uint8_t top, bottom, left, right;
};
constexpr ZoneBox kDangerZone{3, 5, 3, 4};
constexpr ZoneBox kCautionZone{2, 5, 2, 5};
constexpr float kMiddleRow = 3.0f;
constexpr float kMiddleCol = 3.5f;
constexpr float kHardTurnEpsilon = 1e-4f;

// Bounding-box overlap: a group that merely touches the zone counts.
constexpr bool overlaps(const ZoneGroup& g, const ZoneBox& z) noexcept {
  return g.right_col >= z.left && g.bottom_row >= z.top && g.left_col <= z.right &&
         g.top_row <= z.bottom;
}

constexpr float to_f32(int v) noexcept { return static_cast<float>(v); }

}  // namespace

const char* to_string(Branch branch) noexcept {
  switch (branch) {
    case Branch::kNoTarget: return "no_target";
    case Branch::kFear: return "fear";
    case Branch::kGround: return "ground";
    case Branch::kCeiling: return "ceiling";
    case Branch::kDangerStop: return "danger_stop";
    case Branch::kDangerSlow: return "danger_slow";
    case Branch::kDangerMedium: return "danger_medium";
    case Branch::kCautionStop: return "caution_stop";
    case Branch::kCautionMove: return "caution_move";
    case Branch::kOuter: return "outer";
    case Branch::kFar: return "far";
  }
  return "unknown";
}

DeadEndHandler::DeadEndHandler(const AvoidanceParams& params) noexcept
    : turn_max_(params.turn_max),
      turn_dead_end_(params.turn_dead_end),
      hard_right_below_(-params.turn_max + kHardTurnEpsilon),
      hard_left_above_(params.turn_max - kHardTurnEpsilon),
      trigger_count_(0) {
  // Smallest count of stored hard turns that reaches ratio x length (firmware: 0.8 x 5 = 4).
  const float needed = params.dead_end_ratio * static_cast<float>(kHistoryLength);
  while (trigger_count_ < kHistoryLength && static_cast<float>(trigger_count_) < needed) {
    ++trigger_count_;
  }
  reset();
}

void DeadEndHandler::reset() noexcept {
  history_ = {-turn_max_, 0.0f, 0.0f, 0.0f, 0.0f};
  hard_ = {-1, 0, 0, 0, 0};
  hard_right_ = 1;
  hard_left_ = 0;
  write_index_ = 0;
}

[[gnu::always_inline]] inline float DeadEndHandler::update_inline(float turn_raw,
                                                                  bool* fired) noexcept {
  // Only +-turn_max counts as hard (within 1e-4); +-0.7, 0 and -0 do not.
  const std::int8_t cls = turn_raw < hard_right_below_  ? std::int8_t{-1}
                          : turn_raw > hard_left_above_ ? std::int8_t{1}
                                                        : std::int8_t{0};
  float out = turn_raw;
  *fired = cls != 0 && hard_right_ + hard_left_ >= trigger_count_;
  if (*fired) out = hard_right_ > hard_left_ ? -turn_dead_end_ : turn_dead_end_;  // tie: left
  // Store the raw turn (never the override) over the oldest slot.
  const std::int8_t old = hard_[write_index_];
  hard_right_ = static_cast<std::uint8_t>(hard_right_ - (old < 0) + (cls < 0));
  hard_left_ = static_cast<std::uint8_t>(hard_left_ - (old > 0) + (cls > 0));
  hard_[write_index_] = cls;
  history_[write_index_] = turn_raw;
  write_index_ =
      static_cast<std::uint8_t>(write_index_ + 1 == kHistoryLength ? 0 : write_index_ + 1);
  return out;
}

float DeadEndHandler::update(float turn_raw, bool* fired) noexcept {
  return update_inline(turn_raw, fired);
}

PaperPolicy::PaperPolicy(const AvoidanceParams& params) noexcept
    : params_(params),
      react_span_mm_(to_f32(params.react_distance_mm - params.stop_distance_mm)),
      dead_end_(params) {}

void PaperPolicy::reset() noexcept { dead_end_.reset(); }

// Inline so decide() below gets its own copy without a call; decide_stateless() wraps it.
[[gnu::always_inline]] inline void PaperPolicy::decide_tree(const ZoneGroup& target,
                                                            PolicyCommand* out) const noexcept {
  const AvoidanceParams& p = params_;
  const int d = target.min_distance_mm;
  PolicyCommand& c = *out;
  c = PolicyCommand{};
  float turn = 0.0f;
  if (d <= p.fear_distance_mm) {
    c.vx = p.fear_vx;
    c.branch = Branch::kFear;
  } else if (target.top_row >= p.ground_top_row && d < p.ground_distance_mm &&
             target.mean_row >= kMiddleRow) {
    c.vz = p.climb_vz;
    c.branch = Branch::kGround;
  } else if (target.bottom_row <= p.ceiling_bottom_row && d < p.ceiling_distance_mm &&
             target.mean_row < kMiddleRow) {
    c.vz = p.descend_vz;
    c.branch = Branch::kCeiling;
  } else if (d < p.react_distance_mm) {
    // Integer differences first, then float32, as the firmware does.
    const float base = to_f32(d - p.stop_distance_mm) / react_span_mm_;
    if (overlaps(target, kDangerZone)) {
      if (d <= p.stop_distance_mm) {
        turn = p.turn_max;
        c.branch = Branch::kDangerStop;
      } else if (d <= p.slow_distance_mm) {
        c.vx = base * p.slow_scale;
        turn = p.turn_max;
        c.branch = Branch::kDangerSlow;
      } else {
        c.vx = (to_f32(d - p.slow_distance_mm) / react_span_mm_) * p.medium_scale +
               (to_f32(p.slow_distance_mm - p.stop_distance_mm) / react_span_mm_) * p.slow_scale;
        turn = p.turn_slow;
        c.branch = Branch::kDangerMedium;
      }
    } else if (overlaps(target, kCautionZone)) {
      if (d <= p.stop_distance_mm) {
        turn = p.turn_max;
        c.branch = Branch::kCautionStop;
      } else {
        c.vx = base * p.medium_scale;
        turn = p.turn_slow;
        c.branch = Branch::kCautionMove;
      }
    } else {
      c.vx = 1.0f;
      c.branch = Branch::kOuter;
    }
    // Object on the left half: turn right (negative). Also flips the outer area's 0 to -0.
    if (target.mean_col < kMiddleCol) turn = turn * -1.0f;
  } else {
    c.vx = 1.0f;
    c.branch = Branch::kFar;
  }
  c.turn_raw = turn;
  c.turn_out = turn;
}

void PaperPolicy::decide_stateless(const ZoneGroup& target, PolicyCommand* out) const noexcept {
  decide_tree(target, out);
}

void PaperPolicy::decide(const FrameFeatures& features, PolicyCommand* out) noexcept {
  if (!features.has_target) {
    *out = PolicyCommand{};
    out->vx = 1.0f;  // nothing to avoid: full speed, history untouched
    return;
  }
  decide_tree(features.target, out);
  out->turn_out = dead_end_.update_inline(out->turn_raw, &out->dead_end);
}

}  // namespace tofpilot::onboard

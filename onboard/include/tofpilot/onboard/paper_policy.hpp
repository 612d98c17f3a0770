// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <array>
#include <cstdint>

#include "tofpilot/onboard/features.hpp"
#include "tofpilot/onboard/params.hpp"

namespace tofpilot::onboard {

/// Which rule of the decision tree produced a command (paper_policy.md section 6.3).
enum class Branch : std::uint8_t {
  kNoTarget,      ///< nothing selected: full speed ahead, history untouched
  kFear,          ///< d <= fear distance: back off
  kGround,        ///< floor group near: climb
  kCeiling,       ///< ceiling group near: descend
  kDangerStop,    ///< danger zone, d <= stop: stop and turn hard
  kDangerSlow,    ///< danger zone, d <= slow: creep and turn hard
  kDangerMedium,  ///< danger zone, d < react: slow down and turn
  kCautionStop,   ///< caution zone, d <= stop: stop and turn hard
  kCautionMove,   ///< caution zone: slow down and turn
  kOuter,         ///< d < react outside both zones: full speed
  kFar,           ///< react <= d: full speed
};
inline constexpr std::uint8_t kBranchCount = 11;

/// Short stable name ("no_target", "fear", ...), for logs, CSV and statistics.
[[nodiscard]] const char* to_string(Branch branch) noexcept;

/// Normalised command of one frame: before the setpoint shaper.
struct PolicyCommand {
  float vx = 0.0f;        ///< forward, 1.0 = full speed (-0.2 = back off)
  float vz = 0.0f;        ///< vertical: +0.2 climb, -0.5 descend, else 0
  float turn_raw = 0.0f;  ///< decision-tree turn, CCW (left) positive, +-0.7 / +-1
  float turn_out = 0.0f;  ///< after the dead-end handler (+-3 when it fires)
  Branch branch = Branch::kNoTarget;
  bool dead_end = false;  ///< the dead-end handler replaced the turn
};

/// The oscillation ("dead end") detector: remembers the last five raw turns of frames that
/// had a target and, while the current and most stored turns are hard (+-1), turns at
/// +-turn_dead_end toward the history's majority (a tie goes left).
class DeadEndHandler final {
 public:
  static constexpr std::uint8_t kHistoryLength = 5;

  explicit DeadEndHandler(const AvoidanceParams& params) noexcept;
  void reset() noexcept;
  /// Returns the turn to fly and stores `turn_raw` in the history.
  [[nodiscard]] float update(float turn_raw, bool* fired) noexcept;
  [[nodiscard]] const std::array<float, kHistoryLength>& history() const noexcept {
    return history_;
  }

 private:
  friend class PaperPolicy;
  float update_inline(float turn_raw, bool* fired) noexcept;  // update(), inlined into decide()

  float turn_max_;
  float turn_dead_end_;
  float hard_right_below_;  // -turn_max + 1e-4: a stored or current turn below is "hard right"
  float hard_left_above_;   // turn_max - 1e-4
  std::uint8_t trigger_count_;
  std::array<float, kHistoryLength> history_{};
  // Hard-turn class of each slot (-1 right, +1 left, 0 other) and the running counts, so an
  // update is O(1) instead of rescanning the floats.
  std::array<std::int8_t, kHistoryLength> hard_{};
  std::uint8_t hard_right_ = 0;
  std::uint8_t hard_left_ = 0;
  std::uint8_t write_index_ = 0;
};

/// The paper's decision tree (fear, ground, ceiling, danger / caution / outer zones, far) with
/// its dead-end handler, exactly as the original firmware evaluates it. Holds only the turn
/// history; never allocates.
class PaperPolicy final {
 public:
  explicit PaperPolicy(const AvoidanceParams& params = {}) noexcept;
  void reset() noexcept;
  void decide(const FrameFeatures& features, PolicyCommand* out) noexcept;
  [[nodiscard]] PolicyCommand decide(const FrameFeatures& features) noexcept {
    PolicyCommand c;
    decide(features, &c);
    return c;
  }
  /// The decision tree alone (no history), for tests and tools.
  void decide_stateless(const ZoneGroup& target, PolicyCommand* out) const noexcept;
  [[nodiscard]] PolicyCommand decide_stateless(const ZoneGroup& target) const noexcept {
    PolicyCommand c;
    decide_stateless(target, &c);
    return c;
  }
  [[nodiscard]] const DeadEndHandler& dead_end_handler() const noexcept { return dead_end_; }

 private:
  void decide_tree(const ZoneGroup& target, PolicyCommand* out) const noexcept;

  AvoidanceParams params_;
  float react_span_mm_;  // f32(react - stop): the divisor of every speed ramp
  DeadEndHandler dead_end_;
};

}  // namespace tofpilot::onboard

// SPDX-License-Identifier: Apache-2.0
#pragma once

#include "tofpilot/onboard/depth_frame.hpp"
#include "tofpilot/onboard/features.hpp"
#include "tofpilot/onboard/paper_policy.hpp"
#include "tofpilot/onboard/params.hpp"
#include "tofpilot/onboard/setpoint_shaper.hpp"

namespace tofpilot::onboard {

/// Everything the core saw and chose for one frame.
struct FrameDecision {
  FrameFeatures features;
  PolicyCommand command;
  Setpoint setpoint;
};

/// The per-frame path: feature extraction -> PaperPolicy -> SetpointShaper. All storage is
/// inside the object; step() is noexcept, allocation-free and O(1) in the worst case.
class AvoidanceCore final {
 public:
  explicit AvoidanceCore(const AvoidanceParams& params = {}) noexcept;
  /// Fresh state, as right after take-off: empty turn history, vx 0, default height.
  void reset() noexcept;
  void step(const DepthFrame& frame, FrameDecision* out) noexcept;
  [[nodiscard]] const AvoidanceParams& params() const noexcept { return params_; }
  [[nodiscard]] const PaperPolicy& policy() const noexcept { return policy_; }
  [[nodiscard]] const SetpointShaper& shaper() const noexcept { return shaper_; }

 private:
  AvoidanceParams params_;
  PaperPolicy policy_;
  SetpointShaper shaper_;
};

}  // namespace tofpilot::onboard

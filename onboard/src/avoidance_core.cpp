// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/onboard/avoidance_core.hpp"

namespace tofpilot::onboard {

AvoidanceCore::AvoidanceCore(const AvoidanceParams& params) noexcept
    : params_(params), policy_(params), shaper_(params) {}

void AvoidanceCore::reset() noexcept {
  policy_.reset();
  shaper_.reset();
}

void AvoidanceCore::step(const DepthFrame& frame, FrameDecision* out) noexcept {
  extract_features(frame, params_, &out->features);
  policy_.decide(out->features, &out->command);
  shaper_.shape(out->command, &out->setpoint);
}

}  // namespace tofpilot::onboard

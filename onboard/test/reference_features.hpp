// SPDX-License-Identifier: Apache-2.0
// A deliberately plain feature extractor written line by line from paper_policy.md sections
// 3-5: per-zone validity, explicit-stack flood fill over arrays, features for every stored
// island, then selection. Test oracle for the optimised core and the benchmarks' baseline.
#pragma once

#include "tofpilot/onboard/features.hpp"

namespace tofpilot::testing {

[[nodiscard]] onboard::FrameFeatures reference_extract_features(
    const onboard::DepthFrame& frame, const onboard::AvoidanceParams& params);

}  // namespace tofpilot::testing

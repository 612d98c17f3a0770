// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: arbitrary bytes as a state_ToF.csv. The parser must either return frames
// or throw TofCsvError (never crash, never another exception); parsed frames then go through
// the core, whose outputs must stay within their documented ranges.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "tofpilot/dataset/tof_csv.hpp"
#include "tofpilot/onboard/avoidance_core.hpp"

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tofpilot::onboard;
  namespace dataset = tofpilot::dataset;
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<dataset::TofRecordFrame> frames;
  try {
    frames = dataset::parse_tof_csv(text, "fuzz.csv");
  } catch (const dataset::TofCsvError&) {
    return 0;  // rejected with a message: fine
  }
  check(!frames.empty());
  AvoidanceCore core;
  FrameDecision d{};
  for (const auto& f : frames) {
    core.step(f.frame, &d);
    check(d.features.group_count <= kMaxGroupCapacity);
    if (d.features.has_target) {
      const ZoneGroup& g = d.features.target;
      check(g.min_distance_mm >= 0 && g.min_distance_mm <= 2000);
      check(g.pixel_count >= 2 && g.top_row <= g.bottom_row && g.bottom_row < 8);
      check(g.left_col <= g.right_col && g.right_col < 8);
    }
    check(std::isfinite(d.setpoint.vx_mps) && std::isfinite(d.setpoint.yaw_rate_dps));
    check(d.setpoint.z_m >= 0.2f && d.setpoint.z_m <= 1.2f);
    check(std::fabs(d.setpoint.yaw_rate_dps) <= 180.0f);
  }
  return 0;
}

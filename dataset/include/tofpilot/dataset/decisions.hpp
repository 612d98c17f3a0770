// SPDX-License-Identifier: Apache-2.0
// The golden files' decision format (paper_policy.md section 13) and a run of the core over a
// record's frames: what `tofpilot decide`, the golden test and the Cortex-M4 bench share.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "tofpilot/dataset/tof_csv.hpp"
#include "tofpilot/onboard/avoidance_core.hpp"

namespace tofpilot::dataset {

/// The golden files' header (paper_policy.md section 13), without the newline.
inline constexpr const char* kDecisionCsvHeader =
    "ts_ms,frame_index,n_groups,sel_min_mm,sel_top,sel_bottom,sel_left,sel_right,"
    "sel_mean_row,sel_mean_col,sel_pixels,cmd_vx,cmd_vz,cmd_turn_raw,cmd_turn_out,sp_vx,sp_z,"
    "sp_yawrate_dps";

/// One CSV row (no newline) in the golden format: floats as %.6g of the float32 value,
/// the eight sel_* fields empty when no target was selected.
[[nodiscard]] std::string format_decision_row(std::int64_t ts_ms, std::size_t frame_index,
                                              const onboard::FrameDecision& decision);

/// Per-record tallies for the summary.
struct DecideSummary {
  std::size_t frames = 0;
  std::size_t targets = 0;
  std::size_t dead_end_overrides = 0;
  std::array<std::size_t, onboard::kBranchCount> branch_frames{};
};

/// Runs a fresh core over `frames` in order (state kept across frames), calling `row` for
/// every frame's decision.
template <typename RowFn>
DecideSummary run_core(const std::vector<TofRecordFrame>& frames,
                       const onboard::AvoidanceParams& params, RowFn&& row) {
  onboard::AvoidanceCore core(params);
  DecideSummary s;
  onboard::FrameDecision d{};
  for (std::size_t i = 0; i < frames.size(); ++i) {
    core.step(frames[i].frame, &d);
    ++s.frames;
    s.targets += d.features.has_target ? 1 : 0;
    s.dead_end_overrides += d.command.dead_end ? 1 : 0;
    ++s.branch_frames[static_cast<std::size_t>(d.command.branch)];
    row(frames[i], i, d);
  }
  return s;
}

}  // namespace tofpilot::dataset

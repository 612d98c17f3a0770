// SPDX-License-Identifier: Apache-2.0
// `tofpilot decide`: run the avoidance core over a recorded state_ToF.csv.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "tof_csv.hpp"

#include "tofpilot/onboard/avoidance_core.hpp"

namespace tofpilot::onboard::cli {

/// The golden files' header (paper_policy.md section 13), without the newline.
inline constexpr const char* kDecisionCsvHeader =
    "ts_ms,frame_index,n_groups,sel_min_mm,sel_top,sel_bottom,sel_left,sel_right,"
    "sel_mean_row,sel_mean_col,sel_pixels,cmd_vx,cmd_vz,cmd_turn_raw,cmd_turn_out,sp_vx,sp_z,"
    "sp_yawrate_dps";

/// One CSV row (no newline) in the golden format: floats as %.6g of the float32 value,
/// the eight sel_* fields empty when no target was selected.
[[nodiscard]] std::string format_decision_row(std::int64_t ts_ms, std::size_t frame_index,
                                              const FrameDecision& decision);

/// Per-record tallies for the summary.
struct DecideSummary {
  std::size_t frames = 0;
  std::size_t targets = 0;
  std::size_t dead_end_overrides = 0;
  std::array<std::size_t, kBranchCount> branch_frames{};
};

/// Runs a fresh core over `frames` in order (state kept across frames), calling `row` for
/// every frame's decision.
template <typename RowFn>
DecideSummary run_core(const std::vector<TofRecordFrame>& frames, const AvoidanceParams& params,
                       RowFn&& row) {
  AvoidanceCore core(params);
  DecideSummary s;
  FrameDecision d{};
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

/// Human-readable summary (several lines).
void print_summary(std::ostream& os, const std::string& source, const DecideSummary& s);

struct DecideOptions {
  std::filesystem::path tof_csv;
  std::filesystem::path out_csv;  ///< empty: CSV to `out`
  std::string policy = "paper";
  bool quiet = false;
};

/// The whole command. Returns the process exit code; errors go to `err` as one line naming
/// file and line. Nothing is written to `out_csv` unless the whole run succeeds.
int run_decide(const DecideOptions& options, std::ostream& out, std::ostream& err);

}  // namespace tofpilot::onboard::cli

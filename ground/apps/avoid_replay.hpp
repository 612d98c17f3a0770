// SPDX-License-Identifier: Apache-2.0
// `tofpilot replay --into-avoid`: the recorded depth frames (with the recorded states and the
// ground's commands) run through an avoidance core in this process, and its decisions compared
// with the recorded ones on tofpilot/decision, frame by frame: a regression tool for policy
// and parameter changes. Golden decisions from import-dataset compare on the golden files'
// columns (paper_policy.md section 13: integers equal, floats within 1e-5, -0 equals 0).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "tofpilot/avoid/avoid_service.hpp"
#include "tofpilot/ground/mcap.hpp"

namespace tofpilot::ground::cli {

struct IntoAvoidOptions {
  avoid::AvoidServiceConfig service;
  std::set<std::uint16_t> drones;  ///< empty: all
  std::size_t max_listed = 20;     ///< differing frames listed in full
};

struct FieldDiff {
  std::string field;
  double recorded = 0;
  double ours = 0;
};

struct FrameDiff {
  std::uint16_t drone_id = 0;
  std::uint32_t frame_seq = 0;
  std::uint64_t stamp_ns = 0;
  std::vector<FieldDiff> fields;  ///< empty: a decision missing on one side
  std::string what;               ///< "differs", "no decision of ours", ...
};

/// A frame where our policy commands forward speed, and more than the recorded decision, while
/// a valid zone is nearer than kNearMm: what a new policy must not do (or must explain).
struct FasterNear {
  std::uint16_t drone_id = 0;
  std::uint32_t frame_seq = 0;
  std::uint64_t stamp_ns = 0;
  std::int32_t nearest_mm = 0;   ///< the frame's nearest valid zone ...
  std::uint8_t nearest_row = 0;  ///< ... its row (0 top) and column (0 the drone's left)
  std::uint8_t nearest_col = 0;
  std::int32_t ours_free_ahead_mm = 0;  ///< tofpilot: the free path ahead it saw (its memory)
  double height_m = 0;                  ///< the last recorded state's height
  double recorded_vx_mps = 0;
  double ours_vx_mps = 0;
};
inline constexpr std::int32_t kNearMm = 500;

struct IntoAvoidReport {
  bool golden = false;       ///< the recorded decisions are the golden files' (fewer fields)
  std::uint64_t frames = 0;  ///< depth frames replayed
  std::uint64_t recorded_decisions = 0;
  std::uint64_t our_decisions = 0;
  std::uint64_t compared = 0;
  std::uint64_t matching = 0;
  std::uint64_t differing = 0;  ///< frames whose decisions differ (or one side is missing)
  std::map<std::string, std::uint64_t> field_counts;  ///< frames differing per field
  std::vector<FrameDiff> listed;                      ///< the first max_listed
  std::uint64_t undecodable = 0;                      ///< payloads skipped (malformed)
  std::uint64_t near_frames = 0;  ///< compared frames with a valid zone nearer than kNearMm
  std::uint64_t faster_near = 0;  ///< of those, frames where ours is faster forward
  std::vector<FasterNear> faster_near_listed;  ///< the first max_listed
};

/// @throws RecordingError when the file has no tofpilot/depth channel.
IntoAvoidReport replay_into_avoid(const mcap::File& file, const IntoAvoidOptions& options);

}  // namespace tofpilot::ground::cli

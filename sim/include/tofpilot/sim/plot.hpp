// SPDX-License-Identifier: Apache-2.0
// The reliability bar chart of a speed sweep in the style of the paper's figure, and the floor
// plan with trajectories (tofpilot/world/floor_plan.hpp). Self-contained SVG 1.1 text.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tofpilot/sim/world_types.hpp"
#include "tofpilot/world/floor_plan.hpp"

namespace tofpilot::sim {

// The floor plan with trajectories is the world component's.
using world::PlotTrack;
using world::render_trajectory_svg;
using world::TrackPoint;
using world::TrajectoryPlotOptions;

/// One row of the paper's reliability table: all flights at one vmax.
struct SweepRow {
  double vmax_mps = 0.0;
  int flights = 0;
  int crash_free = 0;
  int crashes = 0;                  ///< flights - crash_free
  double crash_free_rate = 0.0;     ///< crash_free / flights
  double mean_flight_time_s = 0.0;  ///< over all flights
  double mean_distance_m = 0.0;     ///< over all flights
  /// Total flight time / max(1, crashes): with no crash, a lower bound (the total).
  double mean_time_until_crash_s = 0.0;
  /// Total distance / max(1, crashes): with no crash, a lower bound (the total).
  double mean_distance_until_crash_m = 0.0;
  double mean_flight_time_ok_s = 0.0;     ///< successful flights only (0 if none)
  double mean_distance_ok_m = 0.0;        ///< successful flights only (0 if none)
  std::vector<std::string> crash_causes;  ///< one entry per crashed flight
};

/// Bar charts like the paper's reliability figure: crash-free rate, time and distance until a
/// crash, mean flight time and distance, against vmax; axes, labels and values on the bars.
[[nodiscard]] std::string render_sweep_svg(const std::string& world_name,
                                           const std::vector<SweepRow>& rows);

}  // namespace tofpilot::sim

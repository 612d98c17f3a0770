// SPDX-License-Identifier: Apache-2.0
// SVG figures in the style of the paper's: a floor plan with trajectories, and the reliability
// bar chart of a speed sweep. Self-contained SVG 1.1 text, no external resources.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tofpilot/sim/geometry.hpp"
#include "tofpilot/sim/world.hpp"

namespace tofpilot::sim {

/// One trajectory point (ground truth).
struct TrackPoint {
  double t_s = 0.0;
  Vec2 position{};
  double speed_mps = 0.0;
};

/// One drone's flight on the floor plan.
struct PlotTrack {
  int drone_id = 0;
  std::vector<TrackPoint> points;
  std::optional<Vec2> crash_position;  ///< drawn as a red cross
  std::string crash_cause;             ///< tooltip text of the cross
  std::optional<Vec2> land_position;   ///< drawn as a small circle
};

struct TrajectoryPlotOptions {
  enum class ColourBy { kTime, kSpeed };
  ColourBy colour_by = ColourBy::kSpeed;
  std::string title;      ///< "" = the world's name
  double width_px = 900;  ///< the height follows the world's aspect ratio
};

/// Floor plan (obstacles filled by material, with a legend; people's paths dashed; regions
/// outlined; spawns marked), every track as a polyline coloured by time or speed with a colour
/// bar, crash crosses, a metre scale bar.
[[nodiscard]] std::string render_trajectory_svg(const World& world,
                                                const std::vector<PlotTrack>& tracks,
                                                const TrajectoryPlotOptions& options = {});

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

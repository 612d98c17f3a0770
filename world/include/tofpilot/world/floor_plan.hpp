// SPDX-License-Identifier: Apache-2.0
// A world's floor plan with drone trajectories, as a self-contained SVG 1.1 page in the style
// of the paper's figures (what `tofpilot sim run --plot` and `tofpilot plot` draw).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tofpilot/world/geometry.hpp"
#include "tofpilot/world/world.hpp"

namespace tofpilot::svg {
class Writer;
}

namespace tofpilot::world {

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

/// The same floor plan as an <svg> element nested at (`x_px`, `y_px`) in a page `out` is
/// writing (`tofpilot plot` puts it above its time series). Returns its height in px.
double append_floor_plan_svg(svg::Writer& out, double x_px, double y_px, const World& world,
                             const std::vector<PlotTrack>& tracks,
                             const TrajectoryPlotOptions& options = {});

}  // namespace tofpilot::world

// SPDX-License-Identifier: Apache-2.0
// `tofpilot plot`: one SVG page per recording, in the style of the paper's braking figures: the
// trajectory (on the world's floor plan when the recording names a bundled world), speed,
// nearest obstacle distance and the commanded speed and yaw rate over time, and a strip of ToF
// heat maps for a chosen time span. Times are the drones' own clocks (message stamps), so a
// lockstep simulation plots in simulated time and a dataset record in its own clock.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "recording_cli.hpp"

#include "tofpilot/ground/commands.hpp"
#include "tofpilot/ground/mcap.hpp"
#include "tofpilot/host/exit_codes.hpp"
#include "tofpilot/host/format.hpp"
#include "tofpilot/idl/cdr.hpp"
#include "tofpilot/svg/svg.hpp"
#include "tofpilot/world/floor_plan.hpp"
#include "tofpilot/world/world.hpp"

namespace tofpilot::ground::cli {
namespace {

using host::kExitRuntime;
using host::kExitUsage;
using svg::fixed;
using svg::nice_step;

constexpr double kWidth = 1000;
constexpr double kMargin = 70;
constexpr double kPlotW = kWidth - kMargin - 20;  // the panels' drawing width

constexpr const char* kStyle =
    ".bg{fill:#fff}.fp-frame{fill:none;stroke:#444;stroke-width:1}.fp-grid{stroke:#ddd;"
    "stroke-width:0.6}"
    ".fp-tick,.fp-unit,.fp-legend{font:12px sans-serif;fill:#333}.fp-title{font:bold 14px "
    "sans-serif;fill:#111}"
    ".fp-head{font:bold 18px sans-serif;fill:#111}.fp-sub{font:12px sans-serif;fill:#555}"
    ".fp-l1,.fp-l2,.fp-l3,.fp-l4{fill:none;stroke-width:1.6}.fp-l1{stroke:#1f77b4}.fp-l2{"
    "stroke:#d62728}"
    ".fp-l3{stroke:#2ca02c}.fp-l4{stroke:#9467bd}.fp-l1-text{fill:#1f77b4}.fp-l2-text{fill:#"
    "d62728}"
    ".fp-l3-text{fill:#2ca02c}.fp-l4-text{fill:#9467bd}.fp-event{stroke:#888;stroke-dasharray:"
    "4 3}"
    ".fp-track{fill:none;stroke:#1f77b4;stroke-width:1.8}.fp-start{fill:#2ca02c}.fp-span{fill:"
    "#ffbf00;opacity:0.15}"
    ".fp-zone{stroke:#fff;stroke-width:0.3}"
    ".mid{text-anchor:middle}.end{text-anchor:end}";

struct PlotArgs {
  std::string input;
  std::string output;
  std::string world;
  int drone = -1;
  double heatmap_start_s = -1;
  double heatmap_end_s = -1;
  int heatmap_frames = 12;
};

struct Sample {
  double t = 0;
  double v = 0;
};

struct DroneData {
  std::vector<Sample> speed;
  std::vector<Sample> height;     // z
  std::vector<Sample> climb;      // vz
  std::vector<Sample> nearest_m;  // nearest valid zone per frame (NaN: none valid)
  std::vector<Sample> cmd_vx;
  std::vector<Sample> cmd_yaw;
  std::vector<Sample> decision_vx;  // stand in for commands when none were recorded
  std::vector<Sample> decision_yaw;
  std::vector<std::pair<double, std::string>> events;  // take-off, land, e-stop
  std::vector<world::TrackPoint> track;                // truth if recorded, else the estimate
  std::vector<world::TrackPoint> estimate_track;
  std::vector<std::pair<double, idl::DepthFrame>> frames;
  bool has_truth = false;
};

using Drones = std::map<std::uint16_t, DroneData>;

// A colour ramp for distances: near = dark red, far = pale yellow (0..4 m).
std::string ramp(double metres) {
  const double u = std::clamp(metres / 4.0, 0.0, 1.0);
  const int r = static_cast<int>(120 + 135 * std::sqrt(u));
  const int g = static_cast<int>(20 + 225 * u);
  const int b = static_cast<int>(40 + 140 * u * u);
  char c[16];
  std::snprintf(c, sizeof c, "#%02x%02x%02x", r, g, b);
  return c;
}

// ---- drawing ---------------------------------------------------------------------------------

struct Line {
  const std::vector<Sample>* data;
  std::string css;
  std::string label;
};

/// The value range a panel shows: every finite value, a floor if given, and some padding.
std::pair<double, double> panel_range(const std::vector<Line>& lines,
                                      std::optional<double> y_floor) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const Line& l : lines) {
    for (const Sample& p : *l.data) {
      if (std::isfinite(p.v)) {
        lo = std::min(lo, p.v);
        hi = std::max(hi, p.v);
      }
    }
  }
  if (!std::isfinite(lo)) {
    lo = 0;
    hi = 1;
  }
  if (y_floor) lo = std::min(lo, *y_floor);
  if (hi - lo < 1e-6) hi = lo + 1;
  const double pad = (hi - lo) * 0.08;
  lo -= y_floor && lo >= *y_floor ? 0 : pad;
  hi += pad;
  return {lo, hi};
}

/// One series as polylines, broken where a value is NaN or outside [t0, t1].
template <typename X, typename Y>
void draw_series(svg::Writer& s, const Line& l, double t0, double t1, X x_of, Y y_of) {
  bool open = false;
  const auto close = [&] {
    if (!open) return;
    s.str().pop_back();  // the space after the last point
    s.raw("\"/>\n");
    open = false;
  };
  for (const Sample& p : *l.data) {
    if (!std::isfinite(p.v) || p.t < t0 || p.t > t1) {
      close();
      continue;
    }
    if (!open) s.raw("<polyline").attr("class", l.css).raw(" points=\"");
    open = true;
    s.point(x_of(p.t), y_of(p.v));
  }
  close();
}

// A time-series panel: axes, grid, lines (gaps where a value is NaN), event markers.
void panel(svg::Writer& s, double y0, double h, double t0, double t1, const std::string& title,
           const std::string& unit, const std::vector<Line>& lines,
           const std::vector<std::pair<double, std::string>>& events,
           std::optional<double> y_floor = {}) {
  const auto [lo, hi] = panel_range(lines, y_floor);
  const double x0 = kMargin;
  const double w = kPlotW;
  const auto X = [&](double t) { return x0 + (t - t0) / (t1 - t0) * w; };
  const auto Y = [&](double v) { return y0 + h - (v - lo) / (hi - lo) * h; };
  s.raw("<g class=\"fp-panel\">").text(x0, y0 - 8, title, "fp-title");
  s.rect(x0, y0, w, h, "fp-frame");
  const double ys = nice_step((hi - lo) / 5);
  for (double v = std::ceil(lo / ys) * ys; v <= hi; v += ys) {
    s.line(x0, Y(v), x0 + w, Y(v), "fp-grid");
    s.text(x0 - 6, Y(v) + 4, fixed(v, ys < 1 ? (ys < 0.1 ? 2 : 1) : 0), "fp-tick end");
  }
  const double ts = nice_step((t1 - t0) / 10);
  for (double t = std::ceil(t0 / ts) * ts; t <= t1; t += ts) {
    s.line(X(t), y0, X(t), y0 + h, "fp-grid");
    s.text(X(t), y0 + h + 14, fixed(t, ts < 1 ? 1 : 0), "fp-tick mid");
  }
  s.rotated_text(x0 - 52, y0 + h / 2, -90, unit, "fp-unit mid");
  for (const auto& [t, what] : events) {
    if (t < t0 || t > t1) continue;
    s.raw("<line class=\"fp-event\"").attr("x1", X(t)).attr("x2", X(t)).attr("y1", y0);
    s.attr("y2", y0 + h).title_child(what + " at " + fixed(t, 2) + " s", "line");
  }
  double legend_x = x0 + w - 10;
  for (auto it = lines.rbegin(); it != lines.rend(); ++it) {
    draw_series(s, *it, t0, t1, X, [&](double v) { return Y(std::clamp(v, lo, hi)); });
    s.text(legend_x, y0 + 14, it->label, "fp-legend " + it->css + "-text end");
    legend_x -= 9.0 * static_cast<double>(it->label.size()) + 16;
  }
  s.raw("</g>\n");
}

// The trajectory without a world: an x-y plot with equal axes. Returns the y below it.
double plain_track(svg::Writer& s, double y0, const Drones& drones) {
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  for (const auto& [id, d] : drones) {
    for (const world::TrackPoint& p : d.track) {
      xmin = std::min(xmin, p.position.x);
      xmax = std::max(xmax, p.position.x);
      ymin = std::min(ymin, p.position.y);
      ymax = std::max(ymax, p.position.y);
    }
  }
  if (xmin > xmax) return y0;
  const double span = std::max({xmax - xmin, ymax - ymin, 0.5}) * 1.1;
  const double h = 380;
  const double w = kPlotW;
  const double scale = std::min(w, h) / span;
  const double cx = (xmin + xmax) / 2;
  const double cy = (ymin + ymax) / 2;
  const auto X = [&](double x) { return kMargin + w / 2 + (x - cx) * scale; };
  const auto Y = [&](double y) { return y0 + h / 2 - (y - cy) * scale; };
  s.text(kMargin, y0 - 8,
         "trajectory (x right, y up; no world known: --world draws the floor plan)", "fp-title");
  s.rect(kMargin, y0, w, h, "fp-frame");
  const double step = nice_step(span / 8);
  for (double x = std::ceil((cx - w / 2 / scale) / step) * step; X(x) <= kMargin + w; x += step) {
    s.line(X(x), y0, X(x), y0 + h, "fp-grid");
    s.text(X(x), y0 + h + 14, fixed(x, step < 1 ? 1 : 0), "fp-tick mid");
  }
  for (double y = std::ceil((cy - h / 2 / scale) / step) * step; Y(y) >= y0; y += step) {
    s.line(kMargin, Y(y), kMargin + w, Y(y), "fp-grid");
    s.text(kMargin - 6, Y(y) + 4, fixed(y, step < 1 ? 1 : 0), "fp-tick end");
  }
  for (const auto& [id, d] : drones) {
    s.raw("<polyline class=\"fp-track\" points=\"");
    for (const world::TrackPoint& p : d.track) s.point(X(p.position.x), Y(p.position.y));
    s.raw("\"").title_child("drone " + std::to_string(id), "polyline");
    if (!d.track.empty()) {
      s.circle_open(X(d.track.front().position.x), Y(d.track.front().position.y), 5, "fp-start")
          .title_child("drone " + std::to_string(id) + " start", "circle");
    }
  }
  s.text(kMargin + w / 2, y0 + h + 30, "m", "fp-unit mid");
  return y0 + h + 40;
}

// A strip of `count` ToF frames between `start` and `end`. Returns the y below it.
double heatmaps(svg::Writer& s, double y0, const DroneData& d, double start, double end,
                int count) {
  std::vector<const std::pair<double, idl::DepthFrame>*> in;
  for (const auto& f : d.frames) {
    if (f.first >= start && f.first <= end) in.push_back(&f);
  }
  if (in.empty()) return y0;
  const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(count), in.size());
  const double gap = 8;
  const double side =
      std::min(74.0, (kPlotW - gap * static_cast<double>(n - 1)) / static_cast<double>(n));
  s.text(kMargin, y0 - 8,
         "ToF frames " + fixed(start, 1) + "–" + fixed(end, 1) +
             " s (8x8, row 0 = top, col 0 = left; grey = no valid target; colour: 0 m dark … "
             "4 m pale)",
         "fp-title");
  for (std::size_t i = 0; i < n; ++i) {
    const auto& [t, f] = *in[n == 1 ? 0 : i * (in.size() - 1) / (n - 1)];
    const double x = kMargin + static_cast<double>(i) * (side + gap);
    const int res = f.resolution == 4 ? 4 : 8;
    const double c = side / res;
    for (int r = 0; r < res; ++r) {
      for (int k = 0; k < res; ++k) {
        const auto z = static_cast<std::size_t>(r * res + k);
        const bool valid = f.nb_target[z] == 1 && (f.status[z] == 5 || f.status[z] == 9);
        s.rect_open(x + k * c, y0 + r * c, c, c, "fp-zone")
            .attr("fill", valid ? ramp(f.distance_mm[z] / 1000.0) : std::string("#d0d0d0"))
            .title_child("zone " + std::to_string(z) + ": " +
                             (valid ? std::to_string(f.distance_mm[z]) + " mm" : "no valid target"),
                         "rect");
      }
    }
    s.text(x + side / 2, y0 + side + 14, fixed(t, 2) + " s", "fp-tick mid");
  }
  return y0 + side + 30;
}

// ---- the recording -----------------------------------------------------------------------------

double seconds_of(std::uint64_t ns) { return static_cast<double>(ns) * 1e-9; }

/// A state or truth sample: the track, and for states the time series.
void add_state(const mcap::File& f, const std::string& topic, const idl::DroneState& s,
               Drones* drones, double* t0) {
  if (topic == "tofpilot/truth" && s.drone_id == 0 && f.metadata.count("tofpilot") &&
      f.metadata.at("tofpilot").count("truth")) {
    return;  // the dataset's Vicon "Surface" object
  }
  DroneData& d = (*drones)[s.drone_id];
  const double t = seconds_of(s.stamp_ns);
  if (topic == "tofpilot/state") *t0 = std::min(*t0, t);
  const double speed =
      std::hypot(static_cast<double>(s.velocity_mps[0]), static_cast<double>(s.velocity_mps[1]));
  const world::TrackPoint p{t, {s.position_m[0], s.position_m[1]}, speed};
  if (topic == "tofpilot/truth") {
    d.has_truth = true;
    d.track.push_back(p);
  } else {
    d.speed.push_back({t, speed});
    d.height.push_back({t, s.position_m[2]});
    d.climb.push_back({t, s.velocity_mps[2]});
    d.estimate_track.push_back(p);
  }
}

void add_depth(const idl::DepthFrame& fr, Drones* drones, double* t0) {
  DroneData& d = (*drones)[fr.drone_id];
  const double t = seconds_of(fr.drone_stamp_ns);
  *t0 = std::min(*t0, t);
  double nearest = std::numeric_limits<double>::quiet_NaN();
  const std::size_t zones = fr.resolution == 4 ? 16 : 64;
  for (std::size_t z = 0; z < zones; ++z) {
    if (fr.nb_target[z] == 1 && (fr.status[z] == 5 || fr.status[z] == 9)) {
      const double mm = fr.distance_mm[z];
      if (!(nearest <= mm / 1000.0)) nearest = mm / 1000.0;
    }
  }
  d.nearest_m.push_back({t, nearest});
  d.frames.emplace_back(t, fr);
}

void add_command(const idl::Command& c, Drones* drones) {
  DroneData& d = (*drones)[c.drone_id];
  const double t = seconds_of(c.stamp_ns);
  switch (c.mode) {
    case idl::CommandMode::kVelocity:
      d.cmd_vx.push_back({t, c.vx_mps});
      d.cmd_yaw.push_back({t, c.yaw_rate_dps});
      break;
    case idl::CommandMode::kTakeOff: d.events.emplace_back(t, "take-off"); break;
    case idl::CommandMode::kLand: d.events.emplace_back(t, "land"); break;
    case idl::CommandMode::kEmergencyStop: d.events.emplace_back(t, "emergency stop"); break;
    case idl::CommandMode::kResetEmergencyStop: d.events.emplace_back(t, "e-stop reset"); break;
    case idl::CommandMode::kIdle: break;
  }
}

/// Decodes what the plot uses, per drone, on the drone's clock in s; `*t0` is the first state
/// or frame (infinity if there is none).
Drones decode_drones(const mcap::File& f, double* t0) {
  Drones drones;
  *t0 = std::numeric_limits<double>::infinity();
  for (const mcap::Message* m : f.by_log_time()) {
    const std::string& topic = f.channels.at(m->channel_id).topic;
    if (topic == "tofpilot/state" || topic == "tofpilot/truth") {
      idl::DroneState s;
      if (idl::cdr::decode(m->data, &s).ok()) add_state(f, topic, s, &drones, t0);
    } else if (topic == "tofpilot/depth") {
      idl::DepthFrame fr;
      if (idl::cdr::decode(m->data, &fr).ok()) add_depth(fr, &drones, t0);
    } else if (topic == "tofpilot/command") {
      idl::Command c;
      if (idl::cdr::decode(m->data, &c).ok()) add_command(c, &drones);
    } else if (topic == "tofpilot/decision") {
      idl::AvoidanceDecision dec;
      if (!idl::cdr::decode(m->data, &dec).ok()) continue;
      // Decisions stand in for commands when none were recorded (an imported dataset record).
      DroneData& d = drones[dec.drone_id];
      const double t = seconds_of(dec.stamp_ns);
      d.decision_vx.push_back({t, dec.sp_vx_mps});
      d.decision_yaw.push_back({t, dec.sp_yaw_rate_dps});
    }
  }
  return drones;
}

/// Shifts every time by -t0, picks the track (truth, else the estimate) and the commands
/// (recorded, else the decisions), and drops drones with nothing to draw.
void settle(Drones* drones, double t0) {
  for (auto& [id, d] : *drones) {
    for (auto* series : {&d.speed, &d.height, &d.climb, &d.nearest_m, &d.cmd_vx, &d.cmd_yaw,
                         &d.decision_vx, &d.decision_yaw}) {
      for (Sample& p : *series) p.t -= t0;
    }
    for (auto& e : d.events) e.first -= t0;
    for (auto* track : {&d.track, &d.estimate_track}) {
      for (world::TrackPoint& p : *track) p.t_s -= t0;
    }
    for (auto& fr : d.frames) fr.first -= t0;
    if (!d.has_truth) d.track = d.estimate_track;
    if (d.cmd_vx.empty()) {  // e.g. an imported dataset record: the golden setpoints
      d.cmd_vx = d.decision_vx;
      d.cmd_yaw = d.decision_yaw;
    }
    auto by_time = [](const Sample& x, const Sample& y) { return x.t < y.t; };
    std::stable_sort(d.cmd_vx.begin(), d.cmd_vx.end(), by_time);
    std::stable_sort(d.cmd_yaw.begin(), d.cmd_yaw.end(), by_time);
  }
  std::erase_if(*drones,
                [](const auto& e) { return e.second.track.empty() && e.second.frames.empty(); });
}

/// The world to draw: --world, else the recording's metadata. A --world that cannot be loaded
/// is an error (`*usage_error`); the recording's is only noted.
std::optional<world::World> plot_world(const PlotArgs& a, const mcap::File& f, bool* usage_error) {
  std::string name = a.world;
  if (name.empty() && f.metadata.count("tofpilot") && f.metadata.at("tofpilot").count("world")) {
    name = f.metadata.at("tofpilot").at("world");
  }
  if (name.empty()) return std::nullopt;
  try {
    return world::load_world(name);
  } catch (const std::exception& e) {
    if (!a.world.empty()) {
      std::cerr << "error: --world: " << e.what() << "\n";
      *usage_error = true;
    } else {
      std::cerr << "note: the recording's world '" << name << "' cannot be loaded (" << e.what()
                << "): plotting without the floor plan\n";
    }
    return std::nullopt;
  }
}

/// The heat-map span: given, or 1 s either side of the closest approach in level flight (above
/// 0.25 m, climbing or sinking under 0.25 m/s: not the floor at take-off or landing).
std::pair<double, double> heatmap_span(const PlotArgs& a, const DroneData& d) {
  const auto at = [](const std::vector<Sample>& series, double t, double otherwise) {
    const auto it = std::lower_bound(series.begin(), series.end(), t,
                                     [](const Sample& s, double v) { return s.t < v; });
    return it == series.end() ? (series.empty() ? otherwise : series.back().v) : it->v;
  };
  const auto level = [&](double t) {
    return at(d.height, t, 1.0) > 0.25 && std::abs(at(d.climb, t, 0.0)) < 0.25;
  };
  double start = a.heatmap_start_s;
  double end = a.heatmap_end_s;
  if (start < 0 || end < 0) {
    double best = std::numeric_limits<double>::infinity();
    double when = 0;
    for (const Sample& p : d.nearest_m) {
      if (std::isfinite(p.v) && p.v > 0.15 && p.v < best && level(p.t)) {
        best = p.v;
        when = p.t;
      }
    }
    if (start < 0) start = std::max(0.0, when - 1.0);
    if (end < 0) end = start + 2.0;
  }
  return {start, end};
}

/// What one page shows.
struct Page {
  const Drones* drones = nullptr;
  std::uint16_t focus = 0;
  double t1 = 1;  // the end of the time axis, s
  const world::World* world = nullptr;
  std::pair<double, double> heatmap{0, 0};
};

/// The trajectory, the four panels and the heat-map strip, from y = 60; returns the page height.
double draw_body(svg::Writer& s, const Page& p, const PlotArgs& a) {
  const DroneData& d = p.drones->at(p.focus);
  double y = 60;
  if (p.world != nullptr) {
    std::vector<world::PlotTrack> tracks;
    for (const auto& [id, dd] : *p.drones) {
      tracks.push_back({id, dd.track, std::nullopt, "", std::nullopt});
    }
    world::TrajectoryPlotOptions po;
    po.width_px = kWidth;
    po.title = p.world->name + (d.has_truth ? " (ground truth)" : " (state estimate)");
    y += world::append_floor_plan_svg(s, 0, y, *p.world, tracks, po) + 40;
  } else {
    y = plain_track(s, y + 20, *p.drones) + 30;
  }
  const double ph = 150;
  const double t1 = p.t1;
  panel(s, y, ph, 0, t1, "speed (drone " + std::to_string(p.focus) + ")", "m/s",
        {{&d.speed, "fp-l1", "estimated speed"}}, d.events, 0.0);
  y += ph + 50;
  panel(s, y, ph, 0, t1, "nearest obstacle (closest valid ToF zone)", "m",
        {{&d.nearest_m, "fp-l2", "nearest zone"}}, d.events, 0.0);
  const auto [hm_start, hm_end] = p.heatmap;
  s.rect_open(kMargin + hm_start / t1 * kPlotW, y, (hm_end - hm_start) / t1 * kPlotW, ph, "fp-span")
      .title_child("heat-map span", "rect");
  y += ph + 50;
  panel(s, y, ph, 0, t1, "commanded forward speed", "m/s", {{&d.cmd_vx, "fp-l3", "vx setpoint"}},
        d.events);
  y += ph + 50;
  panel(s, y, ph, 0, t1, "commanded yaw rate (CCW +)", "°/s",
        {{&d.cmd_yaw, "fp-l4", "yaw rate setpoint"}}, d.events);
  y += ph + 60;
  y = heatmaps(s, y, d, hm_start, hm_end, a.heatmap_frames) + 10;
  s.text(kMargin + kPlotW / 2, y,
         "time (s) on the drone's clock; dashed lines: take-off / land / stop", "fp-tick mid");
  return y + 20;
}

/// The whole page: the body is drawn first, since the page's height depends on it.
std::string render_page(const Page& p, const PlotArgs& a) {
  svg::Writer body(1 << 16);
  const double height = draw_body(body, p, a);
  svg::Writer page(body.str().size() + 4096);
  svg::open_document(page, kWidth, std::round(height), a.input, kStyle);
  page.text(kMargin, 28, std::filesystem::path(a.input).filename().string(), "fp-head");
  page.text(kMargin, 46,
            std::to_string(p.drones->size()) + " drone(s); time series of drone " +
                std::to_string(p.focus) + "; " + fixed(p.t1, 1) + " s" +
                (p.world != nullptr ? "; world " + p.world->name : std::string()),
            "fp-sub");
  page.raw(body.str()).raw("</svg>\n");
  return std::move(page.str());
}

/// The focused drone: --drone, else the lowest id. nullopt (and the error said) if absent.
std::optional<std::uint16_t> focus_drone(const PlotArgs& a, const Drones& drones) {
  if (a.drone < 0) return drones.begin()->first;
  if (drones.count(static_cast<std::uint16_t>(a.drone)) == 0) {
    std::string known;
    for (const auto& [id, d] : drones) known += " " + std::to_string(id);
    std::cerr << "error: --drone " << a.drone << ": not in the recording (drones:" << known
              << ")\n";
    return std::nullopt;
  }
  return static_cast<std::uint16_t>(a.drone);
}

int run_plot(const PlotArgs& a) {
  const std::optional<mcap::File> file = read_recording(a.input);
  if (!file) return kExitRuntime;
  const mcap::File& f = *file;
  print_problems(a.input, f.problems);
  double t0 = 0;
  Drones drones = decode_drones(f, &t0);
  if (!std::isfinite(t0)) {
    std::cerr << "error: " << a.input << ": no tofpilot/state or tofpilot/depth messages to plot\n";
    return kExitRuntime;
  }
  settle(&drones, t0);
  if (drones.empty()) {
    std::cerr << "error: " << a.input << ": no drone to plot\n";
    return kExitRuntime;
  }
  const std::optional<std::uint16_t> focus = focus_drone(a, drones);
  if (!focus) return kExitUsage;
  const DroneData& d = drones.at(*focus);
  Page page{&drones, *focus};
  page.t1 = 0;
  for (const auto* series : {&d.speed, &d.nearest_m, &d.cmd_vx}) {
    if (!series->empty()) page.t1 = std::max(page.t1, series->back().t);
  }
  if (!d.track.empty()) page.t1 = std::max(page.t1, d.track.back().t_s);
  if (page.t1 <= 0) page.t1 = 1;
  bool usage_error = false;
  const std::optional<world::World> world = plot_world(a, f, &usage_error);
  if (usage_error) return kExitUsage;
  page.world = world ? &*world : nullptr;
  page.heatmap = heatmap_span(a, d);

  if (!host::write_file(a.output, render_page(page, a), std::cerr)) return kExitRuntime;
  std::cout << "wrote " << a.output << ": " << drones.size() << " drone(s), " << fixed(page.t1, 1)
            << " s" << (world ? ", on world " + world->name : std::string()) << ", heat maps "
            << fixed(page.heatmap.first, 1) << "–" << fixed(page.heatmap.second, 1) << " s\n";
  return f.problems.empty() ? 0 : kExitRuntime;
}

}  // namespace

void add_plot_command(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<PlotArgs>();
  CLI::App* cmd = app.add_subcommand(
      "plot",
      "Draw a recording as one SVG page: the trajectory (on the world's floor plan when the "
      "recording or --world names one; ground truth if recorded, else the state estimate), then "
      "speed, nearest obstacle distance, commanded forward speed and yaw rate over time (the "
      "paper's braking figures), and a strip of ToF heat maps for a time span (default: 1 s "
      "either side of the closest approach). Times are the drone's clock.");
  cmd->add_option("file", a->input, "The MCAP recording")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", a->output, "The SVG file to write")->required();
  cmd->add_option("--world", a->world,
                  "Draw this world's floor plan (a bundled name or a YAML file)");
  cmd->add_option("--drone", a->drone,
                  "The drone whose time series are drawn (default: the lowest id)")
      ->check(CLI::Range(0, 65535));
  cmd->add_option("--heatmap-start", a->heatmap_start_s, "Heat maps from this time, s")
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--heatmap-end", a->heatmap_end_s, "Heat maps until this time, s")
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--heatmap-frames", a->heatmap_frames, "Frames in the heat-map strip")
      ->check(CLI::Range(1, 40))
      ->capture_default_str();
  cmd->callback([a, exit_code] {
    if (a->heatmap_start_s >= 0 && a->heatmap_end_s >= 0 &&
        a->heatmap_end_s <= a->heatmap_start_s) {
      std::cerr << "error: --heatmap-end must be after --heatmap-start\n";
      *exit_code = kExitUsage;
      return;
    }
    *exit_code = run_plot(*a);
  });
}

}  // namespace tofpilot::ground::cli

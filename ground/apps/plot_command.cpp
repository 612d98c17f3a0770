// SPDX-License-Identifier: Apache-2.0
// `tofpilot plot`: one SVG page per recording, in the style of the paper's braking figures: the
// trajectory (on the world's floor plan when the recording names a bundled world), speed,
// nearest obstacle distance and the commanded speed and yaw rate over time, and a strip of ToF
// heat maps for a chosen time span. Times are the drones' own clocks (message stamps), so a
// lockstep simulation plots in simulated time and a dataset record in its own clock.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"

#include "tofpilot/ground/mcap.hpp"
#include "tofpilot/ground/recording.hpp"
#include "tofpilot/idl/cdr.hpp"
#include "tofpilot/sim/plot.hpp"
#include "tofpilot/sim/world.hpp"

namespace tofpilot::ground::cli {
namespace {

constexpr int kExitRuntime = 1;
constexpr int kExitUsage = 2;
constexpr double kWidth = 1000;
constexpr double kMargin = 70;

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
  std::vector<sim::TrackPoint> track;                  // truth if recorded, else the estimate
  std::vector<sim::TrackPoint> estimate_track;
  std::vector<std::pair<double, idl::DepthFrame>> frames;
  bool has_truth = false;
};

std::string num(double v, int decimals = 2) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  std::string s = b;
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);  // no "-0.0"
  return s;
}

std::string esc(const std::string& s) {
  std::string o;
  for (const char c : s) {
    switch (c) {
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '&': o += "&amp;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

double nice_step(double raw) {
  if (!(raw > 0)) return 1;
  const double m = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double k : {1.0, 2.0, 5.0, 10.0}) {
    if (k * m >= raw) return k * m;
  }
  return 10 * m;
}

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

struct Line {
  const std::vector<Sample>* data;
  std::string css;
  std::string label;
};

// A time-series panel: axes, grid, lines (gaps where a value is NaN), event markers.
void panel(std::ostringstream& s, double y0, double h, double t0, double t1,
           const std::string& title, const std::string& unit, const std::vector<Line>& lines,
           const std::vector<std::pair<double, std::string>>& events,
           std::optional<double> y_floor = {}) {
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
  const double x0 = kMargin;
  const double w = kWidth - kMargin - 20;
  const auto X = [&](double t) { return x0 + (t - t0) / (t1 - t0) * w; };
  const auto Y = [&](double v) { return y0 + h - (v - lo) / (hi - lo) * h; };
  s << "<g class=\"fp-panel\"><text class=\"fp-title\" x=\"" << x0 << "\" y=\"" << y0 - 8 << "\">"
    << esc(title) << "</text>\n";
  s << "<rect class=\"fp-frame\" x=\"" << x0 << "\" y=\"" << y0 << "\" width=\"" << w
    << "\" height=\"" << h << "\"/>\n";
  const double ys = nice_step((hi - lo) / 5);
  for (double v = std::ceil(lo / ys) * ys; v <= hi; v += ys) {
    s << "<line class=\"fp-grid\" x1=\"" << x0 << "\" x2=\"" << x0 + w << "\" y1=\"" << num(Y(v))
      << "\" y2=\"" << num(Y(v)) << "\"/><text class=\"fp-tick\" x=\"" << x0 - 6 << "\" y=\""
      << num(Y(v) + 4) << "\" text-anchor=\"end\">" << num(v, ys < 1 ? (ys < 0.1 ? 2 : 1) : 0)
      << "</text>\n";
  }
  const double ts = nice_step((t1 - t0) / 10);
  for (double t = std::ceil(t0 / ts) * ts; t <= t1; t += ts) {
    s << "<line class=\"fp-grid\" x1=\"" << num(X(t)) << "\" x2=\"" << num(X(t)) << "\" y1=\"" << y0
      << "\" y2=\"" << y0 + h << "\"/><text class=\"fp-tick\" x=\"" << num(X(t)) << "\" y=\""
      << y0 + h + 14 << "\" text-anchor=\"middle\">" << num(t, ts < 1 ? 1 : 0) << "</text>\n";
  }
  s << "<text class=\"fp-unit\" x=\"" << x0 - 52 << "\" y=\"" << y0 + h / 2
    << "\" transform=\"rotate(-90 " << x0 - 52 << " " << y0 + h / 2 << ")\" text-anchor=\"middle\">"
    << esc(unit) << "</text>\n";
  for (const auto& [t, what] : events) {
    if (t < t0 || t > t1) continue;
    s << "<line class=\"fp-event\" x1=\"" << num(X(t)) << "\" x2=\"" << num(X(t)) << "\" y1=\""
      << y0 << "\" y2=\"" << y0 + h << "\"><title>" << esc(what) << " at " << num(t)
      << " s</title></line>\n";
  }
  double legend_x = x0 + w - 10;
  for (auto it = lines.rbegin(); it != lines.rend(); ++it) {
    const Line& l = *it;
    std::string pts;
    auto flush = [&] {
      if (!pts.empty()) s << "<polyline class=\"" << l.css << "\" points=\"" << pts << "\"/>\n";
      pts.clear();
    };
    for (const Sample& p : *l.data) {
      if (!std::isfinite(p.v) || p.t < t0 || p.t > t1) {
        flush();
        continue;
      }
      pts += num(X(p.t)) + "," + num(Y(std::clamp(p.v, lo, hi))) + " ";
    }
    flush();
    s << "<text class=\"fp-legend " << l.css << "-text\" x=\"" << legend_x << "\" y=\"" << y0 + 14
      << "\" text-anchor=\"end\">" << esc(l.label) << "</text>\n";
    legend_x -= 9.0 * static_cast<double>(l.label.size()) + 16;
  }
  s << "</g>\n";
}

// The trajectory without a world: an x-y plot with equal axes.
double plain_track(std::ostringstream& s, double y0,
                   const std::map<std::uint16_t, DroneData>& drones) {
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  for (const auto& [id, d] : drones) {
    for (const sim::TrackPoint& p : d.track) {
      xmin = std::min(xmin, p.position.x);
      xmax = std::max(xmax, p.position.x);
      ymin = std::min(ymin, p.position.y);
      ymax = std::max(ymax, p.position.y);
    }
  }
  if (xmin > xmax) return y0;
  const double span = std::max({xmax - xmin, ymax - ymin, 0.5}) * 1.1;
  const double h = 380;
  const double w = kWidth - kMargin - 20;
  const double scale = std::min(w, h) / span;
  const double cx = (xmin + xmax) / 2;
  const double cy = (ymin + ymax) / 2;
  const auto X = [&](double x) { return kMargin + w / 2 + (x - cx) * scale; };
  const auto Y = [&](double y) { return y0 + h / 2 - (y - cy) * scale; };
  s << "<text class=\"fp-title\" x=\"" << kMargin << "\" y=\"" << y0 - 8
    << "\">trajectory (x right, y up; no world known: --world draws the floor plan)</text>\n";
  s << "<rect class=\"fp-frame\" x=\"" << kMargin << "\" y=\"" << y0 << "\" width=\"" << w
    << "\" height=\"" << h << "\"/>\n";
  const double step = nice_step(span / 8);
  for (double x = std::ceil((cx - w / 2 / scale) / step) * step; X(x) <= kMargin + w; x += step) {
    s << "<line class=\"fp-grid\" x1=\"" << num(X(x)) << "\" x2=\"" << num(X(x)) << "\" y1=\"" << y0
      << "\" y2=\"" << y0 + h << "\"/><text class=\"fp-tick\" x=\"" << num(X(x)) << "\" y=\""
      << y0 + h + 14 << "\" text-anchor=\"middle\">" << num(x, step < 1 ? 1 : 0) << "</text>\n";
  }
  for (double y = std::ceil((cy - h / 2 / scale) / step) * step; Y(y) >= y0; y += step) {
    s << "<line class=\"fp-grid\" x1=\"" << kMargin << "\" x2=\"" << kMargin + w << "\" y1=\""
      << num(Y(y)) << "\" y2=\"" << num(Y(y)) << "\"/><text class=\"fp-tick\" x=\"" << kMargin - 6
      << "\" y=\"" << num(Y(y) + 4) << "\" text-anchor=\"end\">" << num(y, step < 1 ? 1 : 0)
      << "</text>\n";
  }
  for (const auto& [id, d] : drones) {
    std::string pts;
    for (const sim::TrackPoint& p : d.track)
      pts += num(X(p.position.x)) + "," + num(Y(p.position.y)) + " ";
    s << "<polyline class=\"fp-track\" points=\"" << pts << "\"><title>drone " << id
      << "</title></polyline>\n";
    if (!d.track.empty()) {
      s << "<circle class=\"fp-start\" cx=\"" << num(X(d.track.front().position.x)) << "\" cy=\""
        << num(Y(d.track.front().position.y)) << "\" r=\"5\"><title>drone " << id
        << " start</title></circle>\n";
    }
  }
  s << "<text class=\"fp-unit\" x=\"" << kMargin + w / 2 << "\" y=\"" << y0 + h + 30
    << "\" text-anchor=\"middle\">m</text>\n";
  return y0 + h + 40;
}

double heatmaps(std::ostringstream& s, double y0, const DroneData& d, double start, double end,
                int count) {
  std::vector<const std::pair<double, idl::DepthFrame>*> chosen;
  std::vector<const std::pair<double, idl::DepthFrame>*> in;
  for (const auto& f : d.frames) {
    if (f.first >= start && f.first <= end) in.push_back(&f);
  }
  if (in.empty()) return y0;
  const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(count), in.size());
  for (std::size_t i = 0; i < n; ++i)
    chosen.push_back(in[n == 1 ? 0 : i * (in.size() - 1) / (n - 1)]);
  const double gap = 8;
  const double side = std::min(
      74.0, (kWidth - kMargin - 20 - gap * static_cast<double>(n - 1)) / static_cast<double>(n));
  s << "<text class=\"fp-title\" x=\"" << kMargin << "\" y=\"" << y0 - 8 << "\">ToF frames "
    << num(start, 1) << "–" << num(end, 1)
    << " s (8x8, row 0 = top, col 0 = left; grey = no valid target; colour: 0 m dark … 4 m "
       "pale)</text>\n";
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    const double x = kMargin + static_cast<double>(i) * (side + gap);
    const idl::DepthFrame& f = chosen[i]->second;
    const int res = f.resolution == 4 ? 4 : 8;
    const double c = side / res;
    for (int r = 0; r < res; ++r) {
      for (int k = 0; k < res; ++k) {
        const auto z = static_cast<std::size_t>(r * res + k);
        const bool valid = f.nb_target[z] == 1 && (f.status[z] == 5 || f.status[z] == 9);
        s << "<rect class=\"fp-zone\" x=\"" << num(x + k * c) << "\" y=\"" << num(y0 + r * c)
          << "\" width=\"" << num(c) << "\" height=\"" << num(c) << "\" fill=\""
          << (valid ? ramp(f.distance_mm[z] / 1000.0) : std::string("#d0d0d0")) << "\"><title>zone "
          << z << ": " << (valid ? std::to_string(f.distance_mm[z]) + " mm" : "no valid target")
          << "</title></rect>\n";
      }
    }
    s << "<text class=\"fp-tick\" x=\"" << num(x + side / 2) << "\" y=\"" << num(y0 + side + 14)
      << "\" text-anchor=\"middle\">" << num(chosen[i]->first, 2) << " s</text>\n";
  }
  return y0 + side + 30;
}

int run_plot(const PlotArgs& a) {
  mcap::File f;
  try {
    f = mcap::File::read(a.input);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitRuntime;
  }
  for (const mcap::Problem& p : f.problems)
    std::cerr << a.input << ": offset " << p.offset << ": " << p.what << "\n";
  // Decode what the plot uses, per drone.
  // Times are first kept on the drone's clock in s, then shifted so that the first state or
  // frame is at 0.
  std::map<std::uint16_t, DroneData> drones;
  double t0 = std::numeric_limits<double>::infinity();
  const auto secs = [](std::uint64_t ns) { return static_cast<double>(ns) * 1e-9; };
  for (const mcap::Message* m : f.by_log_time()) {
    const std::string& topic = f.channels.at(m->channel_id).topic;
    if (topic == "tofpilot/state" || topic == "tofpilot/truth") {
      idl::DroneState s;
      if (idl::cdr::decode(m->data, &s)) continue;
      if (topic == "tofpilot/truth" && s.drone_id == 0 && f.metadata.count("tofpilot") &&
          f.metadata.at("tofpilot").count("truth")) {
        continue;  // the dataset's Vicon "Surface" object
      }
      DroneData& d = drones[s.drone_id];
      const double t = secs(s.stamp_ns);
      if (topic == "tofpilot/state") t0 = std::min(t0, t);
      const double speed = std::hypot(static_cast<double>(s.velocity_mps[0]),
                                      static_cast<double>(s.velocity_mps[1]));
      const sim::TrackPoint p{t, {s.position_m[0], s.position_m[1]}, speed};
      if (topic == "tofpilot/truth") {
        d.has_truth = true;
        d.track.push_back(p);
      } else {
        d.speed.push_back({t, speed});
        d.height.push_back({t, s.position_m[2]});
        d.climb.push_back({t, s.velocity_mps[2]});
        d.estimate_track.push_back(p);
      }
    } else if (topic == "tofpilot/depth") {
      idl::DepthFrame fr;
      if (idl::cdr::decode(m->data, &fr)) continue;
      DroneData& d = drones[fr.drone_id];
      const double t = secs(fr.drone_stamp_ns);
      t0 = std::min(t0, t);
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
    } else if (topic == "tofpilot/command") {
      idl::Command c;
      if (idl::cdr::decode(m->data, &c)) continue;
      DroneData& d = drones[c.drone_id];
      const double t = secs(c.stamp_ns);
      switch (c.mode) {
        case idl::CommandMode::kVelocity:
          d.cmd_vx.push_back({t, c.vx_mps});
          d.cmd_yaw.push_back({t, c.yaw_rate_dps});
          break;
        case idl::CommandMode::kTakeOff: d.events.emplace_back(t, "take-off"); break;
        case idl::CommandMode::kLand: d.events.emplace_back(t, "land"); break;
        case idl::CommandMode::kEmergencyStop: d.events.emplace_back(t, "emergency stop"); break;
        case idl::CommandMode::kIdle: break;
      }
    } else if (topic == "tofpilot/decision") {
      idl::AvoidanceDecision dec;
      if (idl::cdr::decode(m->data, &dec)) continue;
      // Decisions stand in for commands when none were recorded (an imported dataset record).
      DroneData& d = drones[dec.drone_id];
      const double t = secs(dec.stamp_ns);
      d.decision_vx.push_back({t, dec.sp_vx_mps});
      d.decision_yaw.push_back({t, dec.sp_yaw_rate_dps});
    }
  }
  if (!std::isfinite(t0)) {
    std::cerr << "error: " << a.input << ": no tofpilot/state or tofpilot/depth messages to plot\n";
    return kExitRuntime;
  }
  for (auto& [id, d] : drones) {
    for (auto* series : {&d.speed, &d.height, &d.climb, &d.nearest_m, &d.cmd_vx, &d.cmd_yaw,
                         &d.decision_vx, &d.decision_yaw}) {
      for (Sample& p : *series) p.t -= t0;
    }
    for (auto& e : d.events) e.first -= t0;
    for (auto* track : {&d.track, &d.estimate_track}) {
      for (sim::TrackPoint& p : *track) p.t_s -= t0;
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
  std::erase_if(drones,
                [](const auto& e) { return e.second.track.empty() && e.second.frames.empty(); });
  if (drones.empty()) {
    std::cerr << "error: " << a.input << ": no drone to plot\n";
    return kExitRuntime;
  }
  std::uint16_t focus = drones.begin()->first;
  if (a.drone >= 0) {
    if (drones.count(static_cast<std::uint16_t>(a.drone)) == 0) {
      std::string known;
      for (const auto& [id, d] : drones) known += " " + std::to_string(id);
      std::cerr << "error: --drone " << a.drone << ": not in the recording (drones:" << known
                << ")\n";
      return kExitUsage;
    }
    focus = static_cast<std::uint16_t>(a.drone);
  }
  const DroneData& d = drones.at(focus);
  double t1 = 0;
  for (const auto* series : {&d.speed, &d.nearest_m, &d.cmd_vx}) {
    if (!series->empty()) t1 = std::max(t1, series->back().t);
  }
  if (!d.track.empty()) t1 = std::max(t1, d.track.back().t_s);
  if (t1 <= 0) t1 = 1;

  // The world: --world, else the recording's metadata.
  std::string world_name = a.world;
  if (world_name.empty() && f.metadata.count("tofpilot") &&
      f.metadata.at("tofpilot").count("world")) {
    world_name = f.metadata.at("tofpilot").at("world");
  }
  std::optional<sim::World> world;
  if (!world_name.empty()) {
    try {
      world = sim::load_world(world_name);
    } catch (const std::exception& e) {
      if (!a.world.empty()) {
        std::cerr << "error: --world: " << e.what() << "\n";
        return kExitUsage;
      }
      std::cerr << "note: the recording's world '" << world_name << "' cannot be loaded ("
                << e.what() << "): plotting without the floor plan\n";
    }
  }

  // Heat-map span: given, or 1 s either side of the closest approach in level flight (above
  // 0.25 m, climbing or sinking under 0.25 m/s: not the floor at take-off or landing).
  const auto at = [](const std::vector<Sample>& series, double t, double otherwise) {
    const auto it = std::lower_bound(series.begin(), series.end(), t,
                                     [](const Sample& s, double v) { return s.t < v; });
    return it == series.end() ? (series.empty() ? otherwise : series.back().v) : it->v;
  };
  const auto level = [&](double t) {
    return at(d.height, t, 1.0) > 0.25 && std::abs(at(d.climb, t, 0.0)) < 0.25;
  };
  double hm_start = a.heatmap_start_s;
  double hm_end = a.heatmap_end_s;
  if (hm_start < 0 || hm_end < 0) {
    double best = std::numeric_limits<double>::infinity();
    double when = 0;
    for (const Sample& p : d.nearest_m) {
      if (std::isfinite(p.v) && p.v > 0.15 && p.v < best && level(p.t)) {
        best = p.v;
        when = p.t;
      }
    }
    if (hm_start < 0) hm_start = std::max(0.0, when - 1.0);
    if (hm_end < 0) hm_end = hm_start + 2.0;
  }

  std::ostringstream body;
  double y = 60;
  if (world) {
    std::vector<sim::PlotTrack> tracks;
    for (const auto& [id, dd] : drones)
      tracks.push_back({id, dd.track, std::nullopt, "", std::nullopt});
    sim::TrajectoryPlotOptions po;
    po.width_px = kWidth;
    po.title = world->name + (d.has_truth ? " (ground truth)" : " (state estimate)");
    std::string fp = sim::render_trajectory_svg(*world, tracks, po);
    fp.erase(0, fp.find("<svg"));
    fp.replace(0, 4, "<svg x=\"0\" y=\"" + num(y, 0) + "\"");
    const auto hpos = fp.find("height=\"");
    const double fp_h = hpos == std::string::npos ? 500 : std::stod(fp.substr(hpos + 8));
    body << fp << "\n";
    y += fp_h + 40;
  } else {
    y = plain_track(body, y + 20, drones) + 30;
  }
  const double ph = 150;
  panel(body, y, ph, 0, t1, "speed (drone " + std::to_string(focus) + ")", "m/s",
        {{&d.speed, "fp-l1", "estimated speed"}}, d.events, 0.0);
  y += ph + 50;
  panel(body, y, ph, 0, t1, "nearest obstacle (closest valid ToF zone)", "m",
        {{&d.nearest_m, "fp-l2", "nearest zone"}}, d.events, 0.0);
  body << "<rect class=\"fp-span\" x=\"" << num(kMargin + hm_start / t1 * (kWidth - kMargin - 20))
       << "\" y=\"" << y << "\" width=\"" << num((hm_end - hm_start) / t1 * (kWidth - kMargin - 20))
       << "\" height=\"" << ph << "\"><title>heat-map span</title></rect>\n";
  y += ph + 50;
  panel(body, y, ph, 0, t1, "commanded forward speed", "m/s", {{&d.cmd_vx, "fp-l3", "vx setpoint"}},
        d.events);
  y += ph + 50;
  panel(body, y, ph, 0, t1, "commanded yaw rate (CCW +)", "°/s",
        {{&d.cmd_yaw, "fp-l4", "yaw rate setpoint"}}, d.events);
  y += ph + 60;
  y = heatmaps(body, y, d, hm_start, hm_end, a.heatmap_frames) + 10;
  body << "<text class=\"fp-tick\" x=\"" << kMargin + (kWidth - kMargin - 20) / 2 << "\" y=\"" << y
       << "\" text-anchor=\"middle\">time (s) on the drone's clock; dashed lines: take-off / land "
          "/ stop</text>\n";
  y += 20;

  std::ostringstream svg;
  svg << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
         "version=\"1.1\" width=\""
      << kWidth << "\" height=\"" << num(y, 0) << "\" viewBox=\"0 0 " << kWidth << " " << num(y, 0)
      << "\">\n<title>" << esc(a.input) << "</title>\n<style type=\"text/css\">"
      << ".fp-bg{fill:#fff}.fp-frame{fill:none;stroke:#444;stroke-width:1}.fp-grid{stroke:#ddd;"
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
      << "</style>\n<rect class=\"fp-bg\" x=\"0\" y=\"0\" width=\"" << kWidth << "\" height=\""
      << num(y, 0) << "\"/>\n";
  svg << "<text class=\"fp-head\" x=\"" << kMargin << "\" y=\"28\">"
      << esc(std::filesystem::path(a.input).filename().string())
      << "</text>\n<text class=\"fp-sub\" x=\"" << kMargin << "\" y=\"46\">" << drones.size()
      << " drone(s); time series of drone " << focus << "; " << num(t1, 1) << " s"
      << (world ? "; world " + esc(world->name) : std::string()) << "</text>\n";
  svg << body.str() << "</svg>\n";
  std::ofstream out(a.output);
  out << svg.str();
  if (!out) {
    std::cerr << "error: cannot write " << a.output << "\n";
    return kExitRuntime;
  }
  std::cout << "wrote " << a.output << ": " << drones.size() << " drone(s), " << num(t1, 1) << " s"
            << (world ? ", on world " + world->name : std::string()) << ", heat maps "
            << num(hm_start, 1) << "–" << num(hm_end, 1) << " s\n";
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

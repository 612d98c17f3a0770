// SPDX-License-Identifier: Apache-2.0
// The floor plan with trajectories. Plain string building through tofpilot::svg. A 100-drone
// run holds a million track points, so the track path avoids printf and per-point allocations
// and simplifies each polyline to sub-pixel accuracy.
#include "tofpilot/world/floor_plan.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <string_view>
#include <utility>

#include "tofpilot/svg/svg.hpp"

namespace tofpilot::world {
namespace {

using svg::append_number;
using svg::decimals_for;
using svg::fixed;
using svg::nice_step;
using svg::open_document;
using svg::text_width;
using svg::trimmed;
using Svg = svg::Writer;

// ---------------------------------------------------------------------------------------------
// Colours

constexpr int kColourBuckets = 32;

std::string bucket_hex(int bucket) {
  return svg::viridis_hex((static_cast<double>(bucket) + 0.5) / kColourBuckets);
}

/// Bucket of value u (in bucket units, value / max * buckets). A track keeps its current bucket
/// until u leaves it by a quarter bucket: a speed that jitters around a bucket edge would
/// otherwise start a new polyline at every sample.
int bucket_with_hysteresis(double u, int current) {
  constexpr double kHysteresis = 0.25;
  if (current >= 0 && u >= current - kHysteresis && u < current + 1 + kHysteresis) return current;
  return std::clamp(static_cast<int>(std::floor(u)), 0, kColourBuckets - 1);
}

/// CSS class of a material's fill and outline (see kTrajectoryStyle).
std::string_view material_class(Material m) {
  switch (m) {
    case Material::kWhite: return "m-white";
    case Material::kBrown: return "m-brown";
    case Material::kBlack: return "m-black";
    case Material::kMetal: return "m-metal";
    case Material::kGlass: return "m-glass";
  }
  return "m-brown";
}

// ---------------------------------------------------------------------------------------------
// Floor plan

constexpr std::string_view kTrajectoryStyle =
    "text{font-family:Helvetica,Arial,sans-serif;fill:#222}"
    ".bg{fill:#fff}"
    ".t-title{font-size:16px;font-weight:bold}"
    ".t-sub{font-size:11px;fill:#555;text-anchor:end}"
    ".t-tick{font-size:10px;fill:#444}"
    ".t-key{font-size:11px}"
    ".t-region{font-size:10px;font-style:italic;fill:#666}"
    ".t-id{font-size:9px;font-weight:bold;stroke:#fff;stroke-width:2.5px;paint-order:stroke}"
    ".mid{text-anchor:middle}.end{text-anchor:end}"
    ".frame{fill:none;stroke:#444;stroke-width:1}"
    ".grid{stroke:#ececec;stroke-width:0.7}"
    ".tick{stroke:#444;stroke-width:1}"
    ".m-white{fill:#e4e4e4;stroke:#333;stroke-width:0.8}"
    ".m-brown{fill:#d2b48c;stroke:#8b6b3e;stroke-width:0.8}"
    ".m-black{fill:#1c1c1c;stroke:#000;stroke-width:0.8}"
    ".m-metal{fill:#4682b4;stroke:#27496a;stroke-width:0.8}"
    ".m-glass{fill:#bfefff;fill-opacity:0.55;stroke:#4aa3c8;stroke-width:0.8}"
    // Over free space (table tops): faint and dashed so the tracks below stay visible.
    ".high{fill-opacity:0.3;stroke-dasharray:4 2}"
    ".region{fill:none;stroke:#7a7a7a;stroke-width:1;stroke-dasharray:6 3}"
    ".person-path{fill:none;stroke:#c0602a;stroke-width:1;stroke-dasharray:3 3}"
    ".person{fill:#f4a261;fill-opacity:0.85;stroke:#9c4a1a;stroke-width:1}"
    ".spawn{fill:#8c8c8c;stroke:#555;stroke-width:0.6}"
    ".tracks polyline{fill:none;stroke-width:1.5;stroke-linejoin:round;stroke-linecap:round}"
    ".dot{fill:none;stroke-width:3}"
    ".x{stroke:#d62728;stroke-width:2;stroke-linecap:round}"
    ".land,.land-key{fill:#000;stroke:#fff;stroke-width:0.8}"
    ".scale{stroke:#222;stroke-width:2}";

/// Obstacles starting above this height (table tops, shelves) leave the floor below free:
/// drawn faint, over the tracks.
constexpr double kOverheadZMinM = 0.3;

[[nodiscard]] bool overhead(const Obstacle& o) { return o.z_min_m > kOverheadZMinM; }

struct Bounds {
  double min_x = std::numeric_limits<double>::infinity();
  double min_y = std::numeric_limits<double>::infinity();
  double max_x = -std::numeric_limits<double>::infinity();
  double max_y = -std::numeric_limits<double>::infinity();
  void add(Vec2 p, double r = 0.0) {
    min_x = std::min(min_x, p.x - r);
    min_y = std::min(min_y, p.y - r);
    max_x = std::max(max_x, p.x + r);
    max_y = std::max(max_y, p.y + r);
  }
  [[nodiscard]] bool empty() const { return !(min_x <= max_x); }
};

/// Extent of the world and the tracks. World::extent() lives in the loader; this also covers
/// the tracks, people's radii and the markers.
Bounds plot_bounds(const World& world, const std::vector<PlotTrack>& tracks) {
  Bounds b;
  for (const Obstacle& o : world.obstacles) {
    if (o.kind == Obstacle::Kind::kCylinder) {
      b.add(o.center, o.radius_m);
    } else {
      for (const Vec2 v : o.polygon) b.add(v);
    }
  }
  for (const Person& p : world.people) {
    for (const Vec2 w : p.waypoints) b.add(w, p.radius_m);
  }
  for (const Spawn& s : world.spawns) b.add(s.position);
  for (const Region& r : world.regions) {
    for (const Vec2 v : r.polygon) b.add(v);
  }
  for (const PlotTrack& t : tracks) {
    for (const TrackPoint& p : t.points) b.add(p.position);
    if (t.crash_position) b.add(*t.crash_position);
    if (t.land_position) b.add(*t.land_position);
  }
  if (b.empty()) b.add({0.0, 0.0}, 0.5);
  // A margin so nothing sits on the frame, and at least a metre of floor for a lone point.
  const double pad = std::max(0.2, 0.02 * std::max(b.max_x - b.min_x, b.max_y - b.min_y));
  b.min_x -= pad;
  b.min_y -= pad;
  b.max_x += pad;
  b.max_y += pad;
  constexpr double kMinSpan = 1.0;
  for (auto [lo, hi] : {std::pair{&b.min_x, &b.max_x}, std::pair{&b.min_y, &b.max_y}}) {
    if (*hi - *lo < kMinSpan) {
      const double mid = 0.5 * (*lo + *hi);
      *lo = mid - 0.5 * kMinSpan;
      *hi = mid + 0.5 * kMinSpan;
    }
  }
  return b;
}

/// std::hypot guards against overflow that page coordinates cannot reach, at several times the
/// cost; this runs once per track point.
double distance(Vec2 a, Vec2 b) {
  const double dx = a.x - b.x, dy = a.y - b.y;
  return std::sqrt(dx * dx + dy * dy);
}

/// World metres to page pixels: equal aspect, +y up.
struct Transform {
  double left = 0.0;
  double top = 0.0;
  double scale = 1.0;  ///< pixels per metre
  double min_x = 0.0;
  double max_y = 0.0;
  [[nodiscard]] double x(double wx) const { return left + (wx - min_x) * scale; }
  [[nodiscard]] double y(double wy) const { return top + (max_y - wy) * scale; }
};

/// Writes one track as polylines, one per run of a colour bucket. Points closer than
/// kMinStepPx to the last kept one are dropped; of the rest, a point is dropped when the
/// segment that skips it passes within kTolerancePx of it (Zhao-Saalfeld sleeve fitting:
/// linear time, so a million points stay fast).
class TrackWriter {
 public:
  static constexpr double kMinStepPx = 0.5;
  static constexpr double kTolerancePx = 0.3;

  explicit TrackWriter(std::string& out) : out_(out) {}

  void start(double x, double y) {
    anchor_ = {x, y};
    has_candidate_ = false;
    bucket_ = -1;
    pts_.clear();
    n_pts_ = 0;
    segments_ = 0;
  }

  void add(double x, double y, int bucket) {
    const Vec2 p{x, y};
    const Vec2 last = has_candidate_ ? candidate_ : anchor_;
    if (distance(p, last) < kMinStepPx) return;
    if (bucket != bucket_) {
      emit_candidate();
      flush();
      bucket_ = bucket;
      emit(anchor_);
    }
    if (!has_candidate_) {
      open_sleeve(p);
      return;
    }
    const Vec2 d = p - anchor_;
    const double dist = distance(p, anchor_);
    const double angle = wrap(std::atan2(d.y, d.x) - ref_angle_);
    // Inside the sleeve and not turning back: p replaces the candidate.
    if (angle >= lo_ && angle <= hi_ && dist >= far_ - kTolerancePx) {
      candidate_ = p;
      const double half = half_angle(dist);
      lo_ = std::max(lo_, angle - half);
      hi_ = std::min(hi_, angle + half);
      far_ = std::max(far_, dist);
      return;
    }
    emit_candidate();
    open_sleeve(p);
  }

  /// Ends the track; returns whether any segment was drawn.
  bool finish() {
    emit_candidate();
    flush();
    return segments_ > 0;
  }

 private:
  static double wrap(double a) {
    if (a > kPi) return a - 2.0 * kPi;
    if (a <= -kPi) return a + 2.0 * kPi;
    return a;
  }
  static double half_angle(double dist) {
    return dist > kTolerancePx ? std::asin(kTolerancePx / dist) : kPi;
  }
  void open_sleeve(Vec2 p) {
    candidate_ = p;
    has_candidate_ = true;
    const Vec2 d = p - anchor_;
    far_ = distance(p, anchor_);
    ref_angle_ = std::atan2(d.y, d.x);
    hi_ = half_angle(far_);
    lo_ = -hi_;
  }
  void emit_candidate() {
    if (!has_candidate_) return;
    emit(candidate_);
    anchor_ = candidate_;
    has_candidate_ = false;
  }
  void emit(Vec2 p) {
    append_number(pts_, p.x);
    pts_ += ',';
    append_number(pts_, p.y);
    pts_ += ' ';
    ++n_pts_;
  }
  void flush() {
    if (n_pts_ >= 2) {
      pts_.pop_back();  // the trailing space
      out_ += "<polyline class=\"c";
      out_ += std::to_string(bucket_);
      out_ += "\" points=\"";
      out_ += pts_;
      out_ += "\"/>\n";
      segments_ += n_pts_ - 1;
    }
    pts_.clear();
    n_pts_ = 0;
  }

  std::string& out_;
  std::string pts_;
  int n_pts_ = 0;
  int segments_ = 0;
  int bucket_ = -1;
  Vec2 anchor_{};  ///< last point written
  Vec2 candidate_{};
  bool has_candidate_ = false;
  double ref_angle_ = 0.0;  ///< direction anchor -> first candidate; lo_/hi_ are relative to it
  double lo_ = 0.0;
  double hi_ = 0.0;
  double far_ = 0.0;  ///< farthest distance from the anchor in this sleeve
};

/// One entry of the floor plan's key.
struct KeyItem {
  enum class Symbol { kMaterial, kHigh, kPerson, kRegion, kSpawn, kCrash, kLand };
  Symbol symbol;
  Material material = Material::kBrown;
  std::string label;
};

constexpr double kKeyFont = 11.0;
constexpr double kKeySwatch = 14.0;
constexpr double kKeyRowPx = 18.0;

double key_item_width(const KeyItem& item) {
  return kKeySwatch + 5.0 + text_width(item.label, kKeyFont) + 16.0;
}

void draw_key_symbol(Svg& svg, const KeyItem& item, double x, double y_mid) {
  const double top = y_mid - 5.0;
  switch (item.symbol) {
    case KeyItem::Symbol::kMaterial:
      svg.rect(x, top, kKeySwatch, 10.0, material_class(item.material));
      break;
    case KeyItem::Symbol::kHigh: svg.rect(x, top, kKeySwatch, 10.0, "m-white high"); break;
    case KeyItem::Symbol::kPerson:
      svg.line(x, y_mid, x + kKeySwatch, y_mid, "person-path");
      svg.circle_open(x + 0.5 * kKeySwatch, y_mid, 4.0, "person").raw("/>\n");
      break;
    case KeyItem::Symbol::kRegion: svg.rect(x, top, kKeySwatch, 10.0, "region"); break;
    case KeyItem::Symbol::kSpawn:
      svg.raw("<polygon class=\"spawn\" points=\"")
          .point(x + kKeySwatch - 2.0, y_mid)
          .point(x + 3.0, y_mid - 4.5)
          .point(x + 3.0, y_mid + 4.5);
      svg.str().pop_back();
      svg.raw("\"/>\n");
      break;
    case KeyItem::Symbol::kCrash: {
      const double cx = x + 0.5 * kKeySwatch;
      svg.line(cx - 4.0, y_mid - 4.0, cx + 4.0, y_mid + 4.0, "x");
      svg.line(cx - 4.0, y_mid + 4.0, cx + 4.0, y_mid - 4.0, "x");
      break;
    }
    case KeyItem::Symbol::kLand:
      svg.circle_open(x + 0.5 * kKeySwatch, y_mid, 3.0, "land-key").raw("/>\n");
      break;
  }
}

std::vector<KeyItem> key_items(const World& world, const std::vector<PlotTrack>& tracks) {
  std::vector<KeyItem> items;
  std::array<bool, kMaterialCount> used{};
  bool high = false;
  for (const Obstacle& o : world.obstacles) {
    used[static_cast<std::size_t>(o.material)] = true;
    high = high || overhead(o);
  }
  for (std::uint8_t m = 0; m < kMaterialCount; ++m) {
    if (used[m]) {
      const auto material = static_cast<Material>(m);
      items.push_back({KeyItem::Symbol::kMaterial, material, std::string(to_string(material))});
    }
  }
  if (high)
    items.push_back(
        {KeyItem::Symbol::kHigh, Material::kWhite, "above " + trimmed(kOverheadZMinM, 2) + " m"});
  if (!world.people.empty()) items.push_back({KeyItem::Symbol::kPerson, {}, "person"});
  if (!world.regions.empty()) items.push_back({KeyItem::Symbol::kRegion, {}, "region"});
  if (!world.spawns.empty()) items.push_back({KeyItem::Symbol::kSpawn, {}, "spawn"});
  const auto crashes = std::count_if(tracks.begin(), tracks.end(), [](const PlotTrack& t) {
    return t.crash_position.has_value();
  });
  const auto landings = std::count_if(
      tracks.begin(), tracks.end(), [](const PlotTrack& t) { return t.land_position.has_value(); });
  if (crashes > 0) items.push_back({KeyItem::Symbol::kCrash, {}, "crash"});
  if (landings > 0) items.push_back({KeyItem::Symbol::kLand, {}, "landing"});
  return items;
}

/// Splits the key into rows that fit `width`.
std::vector<std::vector<const KeyItem*>> key_rows(const std::vector<KeyItem>& items, double width) {
  std::vector<std::vector<const KeyItem*>> rows;
  double x = 0.0;
  for (const KeyItem& item : items) {
    const double w = key_item_width(item);
    if (rows.empty() || (x + w > width && !rows.back().empty())) {
      rows.emplace_back();
      x = 0.0;
    }
    rows.back().push_back(&item);
    x += w;
  }
  return rows;
}

/// Polygon's vertices as a points attribute body.
void append_points(Svg& svg, const std::vector<Vec2>& vertices, const Transform& tf) {
  for (const Vec2 v : vertices) svg.point(tf.x(v.x), tf.y(v.y));
}

void draw_obstacle(Svg& svg, const Obstacle& o, const Transform& tf) {
  std::string cls = "obst ";
  cls += material_class(o.material);
  if (overhead(o)) cls += " high";
  const std::string tooltip = o.name + " (" + std::string(to_string(o.material)) + ", z " +
                              fixed(o.z_min_m, 2) + " to " + fixed(o.z_max_m, 2) + " m)";
  if (o.kind == Obstacle::Kind::kCylinder) {
    // Thin legs and poles would vanish at floor-plan scale.
    constexpr double kMinRadiusPx = 1.5;
    const double r = std::max(o.radius_m * tf.scale, kMinRadiusPx);
    svg.circle_open(tf.x(o.center.x), tf.y(o.center.y), r, cls).title_child(tooltip, "circle");
    return;
  }
  if (o.polygon.empty()) return;
  svg.raw("<polygon").attr("class", cls).raw(" points=\"");
  append_points(svg, o.polygon, tf);
  svg.str().pop_back();
  svg.raw("\"").title_child(tooltip, "polygon");
}

void draw_axes(Svg& svg, const Bounds& b, const Transform& tf, double plot_w, double plot_h) {
  // Ticks at least ~60 px apart; the same step on both axes (equal aspect).
  const double step = nice_step(60.0 / tf.scale);
  const int decimals = decimals_for(step);
  const double bottom = tf.top + plot_h;
  const double right = tf.left + plot_w;
  svg.raw("<g class=\"axes\">\n");
  for (double v = std::ceil(b.min_x / step - 1e-9) * step; v <= b.max_x + 1e-9 * step; v += step) {
    const double x = tf.x(v);
    svg.line(x, tf.top, x, bottom, "grid");
    svg.line(x, bottom, x, bottom + 5.0, "tick");
    svg.text(x, bottom + 16.0, fixed(v, decimals), "t-tick mid");
  }
  for (double v = std::ceil(b.min_y / step - 1e-9) * step; v <= b.max_y + 1e-9 * step; v += step) {
    const double y = tf.y(v);
    svg.line(tf.left, y, right, y, "grid");
    svg.line(tf.left - 5.0, y, tf.left, y, "tick");
    svg.text(tf.left - 8.0, y + 3.5, fixed(v, decimals), "t-tick end");
  }
  svg.text(right, bottom + 30.0, "x [m]", "t-tick end");
  svg.rotated_text(tf.left - 40.0, tf.top + 0.5 * plot_h, -90.0, "y [m]", "t-tick mid");
  svg.raw("</g>\n");
}

/// A scale bar of 1 m, or of a rounder length when 1 m would be tiny or huge on the page.
void draw_scale_bar(Svg& svg, double x, double y_mid, double scale) {
  double metres = 1.0;
  if (scale < 25.0) metres = nice_step(40.0 / scale);
  if (scale > 300.0) metres = nice_step(100.0 / scale);
  const double len = metres * scale;
  svg.raw("<g class=\"scale-bar\">\n");
  svg.line(x, y_mid, x + len, y_mid, "scale");
  svg.line(x, y_mid - 4.0, x, y_mid + 4.0, "scale");
  svg.line(x + len, y_mid - 4.0, x + len, y_mid + 4.0, "scale");
  svg.text(x + len + 6.0, y_mid + 4.0, trimmed(metres, 3) + " m", "t-key");
  svg.raw("</g>\n");
}

// ---------------------------------------------------------------------------------------------
// The page

constexpr double kMinWidthPx = 320.0;
constexpr double kLeft = 62.0;
constexpr double kRight = 18.0;
constexpr double kTop = 40.0;
constexpr double kAxisBelow = 38.0;  // tick labels and the axis name
constexpr double kBarRowPx = 30.0;   // scale bar and colour bar
constexpr double kBottomPad = 10.0;

/// Everything the drawing steps share: sizes, the world-to-page transform, the key.
struct Layout {
  bool by_time = false;
  Bounds bounds;
  Transform tf;
  double width = 0.0;
  double height = 0.0;
  double plot_w = 0.0;
  double plot_h = 0.0;
  double footer_top = 0.0;
  std::vector<KeyItem> items;
  std::vector<std::vector<const KeyItem*>> rows;  // into items
  std::size_t n_points = 0;
  double max_value = 0.0;  // of the colour scale: time or speed
  std::string title;
};

Layout layout_of(const World& world, const std::vector<PlotTrack>& tracks,
                 const TrajectoryPlotOptions& options) {
  Layout l;
  l.by_time = options.colour_by == TrajectoryPlotOptions::ColourBy::kTime;
  l.bounds = plot_bounds(world, tracks);
  l.width = std::isfinite(options.width_px) ? std::max(options.width_px, kMinWidthPx) : 900.0;
  l.plot_w = l.width - kLeft - kRight;
  l.tf.left = kLeft;
  l.tf.top = kTop;
  l.tf.scale = l.plot_w / (l.bounds.max_x - l.bounds.min_x);
  l.tf.min_x = l.bounds.min_x;
  l.tf.max_y = l.bounds.max_y;
  l.plot_h = (l.bounds.max_y - l.bounds.min_y) * l.tf.scale;
  l.items = key_items(world, tracks);
  l.rows = key_rows(l.items, l.width - kLeft - kRight);
  l.footer_top = kTop + l.plot_h + kAxisBelow;
  l.height = l.footer_top + kBarRowPx + static_cast<double>(l.rows.size()) * kKeyRowPx + kBottomPad;
  for (const PlotTrack& t : tracks) {
    l.n_points += t.points.size();
    for (const TrackPoint& p : t.points) {
      l.max_value = std::max(l.max_value, l.by_time ? p.t_s : p.speed_mps);
    }
  }
  l.title = !options.title.empty() ? options.title
            : !world.name.empty()  ? world.name
                                   : std::string("floor plan");
  return l;
}

/// The style sheet, with one class per colour bucket to keep each track polyline short.
std::string style_sheet() {
  std::string style(kTrajectoryStyle);
  for (int k = 0; k < kColourBuckets; ++k) {
    style += ".c" + std::to_string(k) + "{stroke:" + bucket_hex(k) + "}";
  }
  return style;
}

/// Regions, the obstacles on the floor and the people's paths: what the tracks are drawn over.
void draw_ground_layer(Svg& svg, const World& world, const Transform& tf) {
  svg.raw("<g class=\"regions\">\n");
  for (const Region& r : world.regions) {
    if (r.polygon.empty()) continue;
    svg.raw("<polygon class=\"region\" points=\"");
    append_points(svg, r.polygon, tf);
    svg.str().pop_back();
    svg.raw("\"").title_child(r.name, "polygon");
    Bounds rb;
    for (const Vec2 v : r.polygon) rb.add(v);
    svg.text(tf.x(rb.min_x) + 3.0, tf.y(rb.max_y) + 11.0, r.name, "t-region");
  }
  svg.raw("</g>\n<g class=\"obstacles\">\n");
  for (const Obstacle& o : world.obstacles) {
    if (!overhead(o)) draw_obstacle(svg, o, tf);
  }
  svg.raw("</g>\n<g class=\"people\">\n");
  for (const Person& p : world.people) {
    if (p.waypoints.size() < 2) continue;
    svg.raw("<polyline class=\"person-path\" points=\"");
    append_points(svg, p.waypoints, tf);
    if (p.loop) svg.point(tf.x(p.waypoints[0].x), tf.y(p.waypoints[0].y));
    svg.str().pop_back();
    svg.raw("\"/>\n");
  }
  svg.raw("</g>\n");
}

/// One drone's track as polylines coloured by time or speed (a dot if it never moved).
void draw_track(Svg& svg, TrackWriter& writer, const PlotTrack& t, const Layout& l) {
  const Transform& tf = l.tf;
  const double to_buckets = l.max_value > 0.0 ? kColourBuckets / l.max_value : 0.0;
  const TrackPoint& first = t.points.front();
  // A group per drone: hovering any part of a track names it.
  svg.raw("<g><title>drone ").raw(std::to_string(t.drone_id)).raw("</title>\n");
  writer.start(tf.x(first.position.x), tf.y(first.position.y));
  // The colour follows the mean value over stretches of at least kColourRunPx of path:
  // finer changes cannot be seen under a 1.5 px stroke, and sample noise in the speed would
  // otherwise split the track into a new polyline every few points.
  constexpr double kColourRunPx = 3.0;
  const bool by_time = l.by_time;
  const auto value_of = [by_time](const TrackPoint& p) { return by_time ? p.t_s : p.speed_mps; };
  int bucket = bucket_with_hysteresis(value_of(first) * to_buckets, -1);
  Vec2 prev{tf.x(first.position.x), tf.y(first.position.y)};
  double run_px = 0.0;
  double run_sum = 0.0;
  int run_n = 0;
  for (std::size_t i = 1; i < t.points.size(); ++i) {
    const TrackPoint& p = t.points[i];
    const Vec2 px{tf.x(p.position.x), tf.y(p.position.y)};
    run_px += distance(px, prev);
    prev = px;
    run_sum += value_of(p);
    ++run_n;
    if (run_px >= kColourRunPx) {
      bucket = bucket_with_hysteresis(run_sum / run_n * to_buckets, bucket);
      run_px = 0.0;
      run_sum = 0.0;
      run_n = 0;
    }
    writer.add(px.x, px.y, bucket);
  }
  if (!writer.finish()) {
    // A hover or a single sample: a dot, so the flight still shows.
    svg.circle_open(tf.x(first.position.x), tf.y(first.position.y), 1.0,
                    "dot c" + std::to_string(bucket))
        .raw("/>\n");
  }
  svg.raw("</g>\n");
}

/// Spawn poses as small arrows along their heading.
void draw_spawns(Svg& svg, const World& world, const Transform& tf) {
  svg.raw("<g class=\"spawns\">\n");
  for (std::size_t i = 0; i < world.spawns.size(); ++i) {
    const Spawn& s = world.spawns[i];
    const double yaw = deg_to_rad(s.yaw_deg);
    // Page direction of the heading: the page's y axis points down.
    const Vec2 dir{std::cos(yaw), -std::sin(yaw)};
    const Vec2 side{-dir.y, dir.x};
    const Vec2 c{tf.x(s.position.x), tf.y(s.position.y)};
    const Vec2 tip = c + dir * 7.0;
    const Vec2 left = c - dir * 4.0 + side * 4.5;
    const Vec2 right = c - dir * 4.0 - side * 4.5;
    svg.raw("<polygon class=\"spawn\" points=\"")
        .point(tip.x, tip.y)
        .point(left.x, left.y)
        .point(right.x, right.y);
    svg.str().pop_back();
    svg.raw("\"").title_child(
        "spawn " + std::to_string(i) + " (yaw " + trimmed(s.yaw_deg, 1) + " deg)", "polygon");
  }
  svg.raw("</g>\n");
}

/// Landing circles, crash crosses and (for several tracks) the drone ids; returns the crashes.
int draw_markers(Svg& svg, const std::vector<PlotTrack>& tracks, const Transform& tf) {
  svg.raw("<g class=\"markers\">\n");
  int crashes = 0;
  for (const PlotTrack& t : tracks) {
    if (t.land_position) {
      svg.circle_open(tf.x(t.land_position->x), tf.y(t.land_position->y), 3.0, "land")
          .title_child("drone " + std::to_string(t.drone_id) + " landed", "circle");
    }
    if (t.crash_position) {
      ++crashes;
      constexpr double kHalf = 4.0;  // an 8 px cross
      const double x = tf.x(t.crash_position->x);
      const double y = tf.y(t.crash_position->y);
      std::string tooltip = "drone " + std::to_string(t.drone_id) + " crashed";
      if (!t.crash_cause.empty()) tooltip += ": " + t.crash_cause;
      svg.raw("<g class=\"crash\"><title>").esc(tooltip).raw("</title>\n");
      svg.line(x - kHalf, y - kHalf, x + kHalf, y + kHalf, "x");
      svg.line(x - kHalf, y + kHalf, x + kHalf, y - kHalf, "x");
      svg.raw("</g>\n");
    }
  }
  if (tracks.size() > 1) {
    for (const PlotTrack& t : tracks) {
      if (t.points.empty()) continue;
      const Vec2 p = t.points.front().position;
      svg.text(tf.x(p.x) + 4.0, tf.y(p.y) - 4.0, std::to_string(t.drone_id), "t-id");
    }
  }
  svg.raw("</g>\n");
  return crashes;
}

/// Scale bar and colour bar, then the key.
void draw_footer(Svg& svg, const Layout& l) {
  svg.raw("<g class=\"footer\">\n");
  const double bar_mid = l.footer_top + 0.5 * kBarRowPx - 4.0;
  draw_scale_bar(svg, kLeft, bar_mid, l.tf.scale);
  if (l.n_points > 0) {
    constexpr double kCellPx = 5.0;
    const double bar_w = kCellPx * kColourBuckets;
    const double x0 = l.width - kRight - bar_w;
    svg.raw("<g class=\"colour-bar\">\n");
    for (int k = 0; k < kColourBuckets; ++k) {
      svg.rect_open(x0 + k * kCellPx, bar_mid - 6.0, kCellPx + 0.3, 10.0, "")
          .attr("fill", bucket_hex(k))
          .raw("/>\n");
    }
    svg.rect(x0, bar_mid - 6.0, bar_w, 10.0, "frame");
    svg.text(x0, bar_mid + 15.0, "0", "t-tick mid");
    svg.text(x0 + bar_w, bar_mid + 15.0, fixed(l.max_value, 1), "t-tick mid");
    svg.text(x0 - 8.0, bar_mid + 3.0, l.by_time ? "time [s]" : "speed [m/s]", "t-key end");
    svg.raw("</g>\n");
  }
  double key_y = l.footer_top + kBarRowPx + 0.5 * kKeyRowPx;
  for (const auto& row : l.rows) {
    double x = kLeft;
    for (const KeyItem* item : row) {
      draw_key_symbol(svg, *item, x, key_y);
      svg.text(x + kKeySwatch + 5.0, key_y + 4.0, item->label, "t-key");
      x += key_item_width(*item);
    }
    key_y += kKeyRowPx;
  }
  svg.raw("</g>\n");
}

/// Everything inside the <svg> element after its background.
void draw_content(Svg& svg, const Layout& l, const World& world,
                  const std::vector<PlotTrack>& tracks) {
  const Transform& tf = l.tf;
  draw_axes(svg, l.bounds, tf, l.plot_w, l.plot_h);
  draw_ground_layer(svg, world, tf);
  svg.raw("<g class=\"tracks\">\n");
  TrackWriter writer(svg.str());
  for (const PlotTrack& t : tracks) {
    if (!t.points.empty()) draw_track(svg, writer, t, l);
  }
  svg.raw("</g>\n<g class=\"overhead\">\n");
  for (const Obstacle& o : world.obstacles) {
    if (overhead(o)) draw_obstacle(svg, o, tf);
  }
  svg.raw("</g>\n<g class=\"people\">\n");
  for (const Person& p : world.people) {
    if (p.waypoints.empty()) continue;
    const double r = std::max(p.radius_m * tf.scale, 1.5);
    svg.circle_open(tf.x(p.waypoints[0].x), tf.y(p.waypoints[0].y), r, "person")
        .title_child(p.name, "circle");
  }
  svg.raw("</g>\n");
  draw_spawns(svg, world, tf);
  const int crashes = draw_markers(svg, tracks, tf);
  svg.rect(tf.left, tf.top, l.plot_w, l.plot_h, "frame");

  // Header.
  svg.text(kLeft, 24.0, l.title, "t-title");
  std::string subtitle =
      std::to_string(tracks.size()) + (tracks.size() == 1 ? " track" : " tracks");
  if (!tracks.empty()) {
    subtitle += ", " + std::to_string(crashes) + (crashes == 1 ? " crash" : " crashes");
    subtitle += l.by_time ? ", colour: time" : ", colour: speed";
  }
  svg.text(l.width - kRight, 24.0, subtitle, "t-sub");
  draw_footer(svg, l);
}

}  // namespace

std::string render_trajectory_svg(const World& world, const std::vector<PlotTrack>& tracks,
                                  const TrajectoryPlotOptions& options) {
  const Layout l = layout_of(world, tracks, options);
  Svg svg(16384 + l.n_points * 2);  // simplified tracks take ~1-2 bytes per input point
  open_document(svg, l.width, l.height, l.title, style_sheet());
  draw_content(svg, l, world, tracks);
  svg.raw("</svg>\n");
  return std::move(svg.str());
}

double append_floor_plan_svg(svg::Writer& out, double x_px, double y_px, const World& world,
                             const std::vector<PlotTrack>& tracks,
                             const TrajectoryPlotOptions& options) {
  const Layout l = layout_of(world, tracks, options);
  svg::open_nested(out, x_px, y_px, l.width, l.height, l.title, style_sheet());
  draw_content(out, l, world, tracks);
  out.raw("</svg>\n");
  return l.height;
}

}  // namespace tofpilot::world

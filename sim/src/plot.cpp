// SPDX-License-Identifier: Apache-2.0
// SVG figures: the floor plan with trajectories and the reliability bar charts of a sweep.
// Plain string building. A 100-drone run holds a million track points, so the track path
// avoids printf and per-point allocations and simplifies each polyline to sub-pixel accuracy.
#include "tofpilot/sim/plot.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string_view>
#include <utility>

namespace tofpilot::sim {
namespace {

// ---------------------------------------------------------------------------------------------
// Text

/// Appends `text` with XML's special characters escaped. Control characters other than tab and
/// newline are not allowed in XML 1.0 at all, so they become spaces.
void append_escaped(std::string& out, std::string_view text) {
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') {
          out += ' ';
        } else {
          out += c;
        }
    }
  }
}

/// Appends `v` rounded to a tenth, without a trailing ".0": a tenth of a pixel is below what any
/// viewer shows, and this is the hot path of the track output.
void append_num(std::string& out, double v) {
  long long tenths = std::llround(v * 10.0);
  if (tenths < 0) {
    out += '-';
    tenths = -tenths;
  }
  std::array<char, 24> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), tenths / 10);
  out.append(buf.data(), result.ptr);
  if (const long long frac = tenths % 10; frac != 0) {
    out += '.';
    out += static_cast<char>('0' + frac);
  }
}

/// `v` with `decimals` decimals; never "-0.0".
std::string fixed(double v, int decimals) {
  if (std::fabs(v) < 0.5 * std::pow(10.0, -decimals)) v = 0.0;
  std::array<char, 64> buf{};
  std::snprintf(buf.data(), buf.size(), "%.*f", decimals, v);
  return buf.data();
}

/// `v` with at most `decimals` decimals, trailing zeros dropped ("0.5", "1", "1.25").
std::string trimmed(double v, int decimals) {
  std::string s = fixed(v, decimals);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  return s;
}

/// Rough width of `text` at `font_px` in a sans-serif font, for layout only.
double text_width(std::string_view text, double font_px) {
  return 0.56 * font_px * static_cast<double>(text.size());
}

/// A small builder over the output string.
class Svg {
 public:
  explicit Svg(std::size_t reserve) { s_.reserve(reserve); }
  Svg& raw(std::string_view t) {
    s_ += t;
    return *this;
  }
  Svg& num(double v) {
    append_num(s_, v);
    return *this;
  }
  Svg& esc(std::string_view t) {
    append_escaped(s_, t);
    return *this;
  }
  Svg& attr(std::string_view name, double v) {
    s_ += ' ';
    s_ += name;
    s_ += "=\"";
    append_num(s_, v);
    s_ += '"';
    return *this;
  }
  Svg& attr(std::string_view name, std::string_view v) {
    s_ += ' ';
    s_ += name;
    s_ += "=\"";
    append_escaped(s_, v);
    s_ += '"';
    return *this;
  }
  Svg& point(double x, double y) {
    append_num(s_, x);
    s_ += ',';
    append_num(s_, y);
    s_ += ' ';
    return *this;
  }
  /// <text>; `cls` carries font and anchor (see the style sheets).
  Svg& text(double x, double y, std::string_view content, std::string_view cls) {
    raw("<text").attr("class", cls).attr("x", x).attr("y", y).raw(">").esc(content);
    return raw("</text>\n");
  }
  /// <text> rotated by `deg` (counter-clockwise on the page when negative) about its anchor.
  Svg& rotated_text(double x, double y, double deg, std::string_view content,
                    std::string_view cls) {
    raw("<text").attr("class", cls).attr("x", x).attr("y", y).raw(" transform=\"rotate(");
    num(deg).raw(" ").num(x).raw(" ").num(y).raw(")\">").esc(content);
    return raw("</text>\n");
  }
  Svg& line(double x1, double y1, double x2, double y2, std::string_view cls) {
    raw("<line").attr("class", cls).attr("x1", x1).attr("y1", y1).attr("x2", x2).attr("y2", y2);
    return raw("/>\n");
  }
  /// Opens a <rect ...; the caller closes it with "/>" or adds a <title>.
  Svg& rect_open(double x, double y, double w, double h, std::string_view cls) {
    raw("<rect");
    if (!cls.empty()) attr("class", cls);
    return attr("x", x).attr("y", y).attr("width", w).attr("height", h);
  }
  Svg& rect(double x, double y, double w, double h, std::string_view cls) {
    return rect_open(x, y, w, h, cls).raw("/>\n");
  }
  Svg& circle_open(double cx, double cy, double r, std::string_view cls) {
    return raw("<circle").attr("class", cls).attr("cx", cx).attr("cy", cy).attr("r", r);
  }
  Svg& title_child(std::string_view tooltip, std::string_view closing_tag) {
    raw("><title>").esc(tooltip).raw("</title></").raw(closing_tag);
    return raw(">\n");
  }
  std::string& str() { return s_; }

 private:
  std::string s_;
};

void open_document(Svg& svg, double width, double height, std::string_view title,
                   std::string_view style) {
  svg.raw("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n")
      .raw("<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\"")
      .attr("width", width)
      .attr("height", height)
      .raw(" viewBox=\"0 0 ")
      .num(width)
      .raw(" ")
      .num(height)
      .raw("\">\n<title>")
      .esc(title)
      .raw("</title>\n<style type=\"text/css\">")
      .raw(style)
      .raw("</style>\n");
  // An explicit background: viewers with a dark theme would otherwise show black text on black.
  svg.rect(0, 0, width, height, "bg");
}

/// A "nice" step (1, 2 or 5 times a power of ten) of at least `raw_step`.
double nice_step(double raw_step) {
  if (!(raw_step > 0.0)) return 1.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw_step)));
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * magnitude >= raw_step * (1.0 - 1e-9)) return m * magnitude;
  }
  return 10.0 * magnitude;
}

/// Decimals that show every multiple of `step` exactly (for steps from nice_step).
int decimals_for(double step) {
  int d = 0;
  while (d < 6 && std::fabs(step * std::pow(10.0, d) - std::round(step * std::pow(10.0, d))) >
                      1e-6 * step * std::pow(10.0, d)) {
    ++d;
  }
  return d;
}

// ---------------------------------------------------------------------------------------------
// Colours

constexpr int kColourBuckets = 32;

/// matplotlib's viridis sampled at ninths; linear interpolation between them is within a few
/// levels of the real map, and it stays perceptually ordered in greyscale print.
constexpr std::array<std::array<double, 3>, 9> kViridis{{
    {0.267004, 0.004874, 0.329415},
    {0.278826, 0.175490, 0.483397},
    {0.229739, 0.322361, 0.545706},
    {0.172719, 0.448791, 0.557885},
    {0.127568, 0.566949, 0.550556},
    {0.157851, 0.683765, 0.501686},
    {0.369214, 0.788888, 0.382914},
    {0.678489, 0.863742, 0.189503},
    {0.993248, 0.906157, 0.143936},
}};

/// "#rrggbb" of the colormap at u in [0, 1].
std::string viridis_hex(double u) {
  u = std::clamp(u, 0.0, 1.0) * static_cast<double>(kViridis.size() - 1);
  const auto i = std::min(static_cast<std::size_t>(u), kViridis.size() - 2);
  const double f = u - static_cast<double>(i);
  std::array<char, 8> buf{};
  std::array<int, 3> rgb{};
  for (std::size_t c = 0; c < 3; ++c) {
    const double v = kViridis[i][c] + f * (kViridis[i + 1][c] - kViridis[i][c]);
    rgb[c] = static_cast<int>(std::lround(255.0 * v));
  }
  std::snprintf(buf.data(), buf.size(), "#%02x%02x%02x", rgb[0], rgb[1], rgb[2]);
  return buf.data();
}

std::string bucket_hex(int bucket) {
  return viridis_hex((static_cast<double>(bucket) + 0.5) / kColourBuckets);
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
    append_num(pts_, p.x);
    pts_ += ',';
    append_num(pts_, p.y);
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

}  // namespace

std::string render_trajectory_svg(const World& world, const std::vector<PlotTrack>& tracks,
                                  const TrajectoryPlotOptions& options) {
  constexpr double kMinWidthPx = 320.0;
  constexpr double kLeft = 62.0;
  constexpr double kRight = 18.0;
  constexpr double kTop = 40.0;
  constexpr double kAxisBelow = 38.0;  // tick labels and the axis name
  constexpr double kBarRowPx = 30.0;   // scale bar and colour bar
  constexpr double kBottomPad = 10.0;
  const bool by_time = options.colour_by == TrajectoryPlotOptions::ColourBy::kTime;

  const Bounds b = plot_bounds(world, tracks);
  const double width =
      std::isfinite(options.width_px) ? std::max(options.width_px, kMinWidthPx) : 900.0;
  const double plot_w = width - kLeft - kRight;
  Transform tf;
  tf.left = kLeft;
  tf.top = kTop;
  tf.scale = plot_w / (b.max_x - b.min_x);
  tf.min_x = b.min_x;
  tf.max_y = b.max_y;
  const double plot_h = (b.max_y - b.min_y) * tf.scale;

  const std::vector<KeyItem> items = key_items(world, tracks);
  const auto rows = key_rows(items, width - kLeft - kRight);
  const double footer_top = kTop + plot_h + kAxisBelow;
  const double height =
      footer_top + kBarRowPx + static_cast<double>(rows.size()) * kKeyRowPx + kBottomPad;

  std::size_t n_points = 0;
  double max_value = 0.0;
  for (const PlotTrack& t : tracks) {
    n_points += t.points.size();
    for (const TrackPoint& p : t.points) {
      max_value = std::max(max_value, by_time ? p.t_s : p.speed_mps);
    }
  }
  const std::string title = !options.title.empty() ? options.title
                            : !world.name.empty()  ? world.name
                                                   : std::string("floor plan");

  // The style sheet with one class per colour bucket keeps each track polyline short.
  std::string style(kTrajectoryStyle);
  for (int k = 0; k < kColourBuckets; ++k) {
    style += ".c" + std::to_string(k) + "{stroke:" + bucket_hex(k) + "}";
  }
  Svg svg(16384 + n_points * 2);  // simplified tracks take ~1-2 bytes per input point
  open_document(svg, width, height, title, style);

  draw_axes(svg, b, tf, plot_w, plot_h);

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

  // Tracks.
  svg.raw("<g class=\"tracks\">\n");
  const double to_buckets = max_value > 0.0 ? kColourBuckets / max_value : 0.0;
  TrackWriter writer(svg.str());
  for (const PlotTrack& t : tracks) {
    if (t.points.empty()) continue;
    const TrackPoint& first = t.points.front();
    // A group per drone: hovering any part of a track names it.
    svg.raw("<g><title>drone ").raw(std::to_string(t.drone_id)).raw("</title>\n");
    writer.start(tf.x(first.position.x), tf.y(first.position.y));
    // The colour follows the mean value over stretches of at least kColourRunPx of path:
    // finer changes cannot be seen under a 1.5 px stroke, and sample noise in the speed would
    // otherwise split the track into a new polyline every few points.
    constexpr double kColourRunPx = 3.0;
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
  svg.raw("</g>\n<g class=\"spawns\">\n");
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
  svg.raw("</g>\n<g class=\"markers\">\n");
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
  svg.rect(tf.left, tf.top, plot_w, plot_h, "frame");

  // Header.
  svg.text(kLeft, 24.0, title, "t-title");
  std::string subtitle =
      std::to_string(tracks.size()) + (tracks.size() == 1 ? " track" : " tracks");
  if (!tracks.empty()) {
    subtitle += ", " + std::to_string(crashes) + (crashes == 1 ? " crash" : " crashes");
    subtitle += by_time ? ", colour: time" : ", colour: speed";
  }
  svg.text(width - kRight, 24.0, subtitle, "t-sub");

  // Footer: scale bar and colour bar, then the key.
  svg.raw("<g class=\"footer\">\n");
  const double bar_mid = footer_top + 0.5 * kBarRowPx - 4.0;
  draw_scale_bar(svg, kLeft, bar_mid, tf.scale);
  if (n_points > 0) {
    constexpr double kCellPx = 5.0;
    const double bar_w = kCellPx * kColourBuckets;
    const double x0 = width - kRight - bar_w;
    svg.raw("<g class=\"colour-bar\">\n");
    for (int k = 0; k < kColourBuckets; ++k) {
      svg.rect_open(x0 + k * kCellPx, bar_mid - 6.0, kCellPx + 0.3, 10.0, "")
          .attr("fill", bucket_hex(k))
          .raw("/>\n");
    }
    svg.rect(x0, bar_mid - 6.0, bar_w, 10.0, "frame");
    svg.text(x0, bar_mid + 15.0, "0", "t-tick mid");
    svg.text(x0 + bar_w, bar_mid + 15.0, fixed(max_value, 1), "t-tick mid");
    svg.text(x0 - 8.0, bar_mid + 3.0, by_time ? "time [s]" : "speed [m/s]", "t-key end");
    svg.raw("</g>\n");
  }
  double key_y = footer_top + kBarRowPx + 0.5 * kKeyRowPx;
  for (const auto& row : rows) {
    double x = kLeft;
    for (const KeyItem* item : row) {
      draw_key_symbol(svg, *item, x, key_y);
      svg.text(x + kKeySwatch + 5.0, key_y + 4.0, item->label, "t-key");
      x += key_item_width(*item);
    }
    key_y += kKeyRowPx;
  }
  svg.raw("</g>\n</svg>\n");
  return std::move(svg.str());
}

// ---------------------------------------------------------------------------------------------
// Sweep bar charts

namespace {

constexpr std::string_view kSweepStyle =
    "text{font-family:Helvetica,Arial,sans-serif;fill:#222}"
    ".bg{fill:#fff}"
    ".t-title{font-size:16px;font-weight:bold}"
    ".t-panel{font-size:12px;font-weight:bold}"
    ".t-tick{font-size:10px;fill:#444}"
    ".t-value{font-size:9px;fill:#222}.t-in{fill:#fff}"
    ".t-none{font-size:13px;fill:#888}"
    ".mid{text-anchor:middle}.end{text-anchor:end}"
    ".frame{fill:none;stroke:#444;stroke-width:1}"
    ".grid{stroke:#e4e4e4;stroke-width:0.7}"
    ".tick{stroke:#444;stroke-width:1}"
    ".s-rate{fill:#4c9a5a}.s-time{fill:#3b6ea5}.s-dist{fill:#e08a2e}";

struct Series {
  std::string_view name;  ///< key text (charts with more than one series)
  std::string_view cls;
  std::string_view unit;
  double (*value)(const SweepRow&);
  /// The bar's label; "" draws none.
  std::string (*label)(const SweepRow&, double value);
};

struct PanelSpec {
  std::string_view title;
  std::string_view y_label;
  bool percent = false;
  std::vector<Series> series;
};

int crashes_of(const SweepRow& r) { return std::max(0, r.flights - r.crash_free); }

std::string value_label(double v) { return fixed(v, std::fabs(v) >= 100.0 ? 0 : 1); }

std::string plain_label(const SweepRow&, double v) { return value_label(v); }

std::string rate_label(const SweepRow& r, double v) {
  if (r.flights <= 0) return "n/a";
  return trimmed(v, 1) + "%";
}

/// Without a crash the "until crash" figures are the totals: a lower bound.
std::string until_crash_label(const SweepRow& r, double v) {
  return (crashes_of(r) == 0 && r.flights > 0 ? ">" : "") + value_label(v);
}

std::string ok_label(const SweepRow& r, double v) {
  return r.crash_free <= 0 ? "none" : value_label(v);
}

std::vector<PanelSpec> sweep_panels() {
  return {
      {"Crash-free flights",
       "crash-free [%]",
       true,
       {{"crash-free", "s-rate", "%", [](const SweepRow& r) { return 100.0 * r.crash_free_rate; },
         rate_label}}},
      {"Mean time until crash",
       "time [s]",
       false,
       {{"time", "s-time", "s", [](const SweepRow& r) { return r.mean_time_until_crash_s; },
         until_crash_label}}},
      {"Mean distance until crash",
       "distance [m]",
       false,
       {{"distance", "s-dist", "m", [](const SweepRow& r) { return r.mean_distance_until_crash_m; },
         until_crash_label}}},
      {"Mean flight time",
       "time [s]",
       false,
       {{"time", "s-time", "s", [](const SweepRow& r) { return r.mean_flight_time_s; },
         plain_label}}},
      {"Mean distance",
       "distance [m]",
       false,
       {{"distance", "s-dist", "m", [](const SweepRow& r) { return r.mean_distance_m; },
         plain_label}}},
      {"Successful flights only",
       "time [s], distance [m]",
       false,
       {{"time [s]", "s-time", "s", [](const SweepRow& r) { return r.mean_flight_time_ok_s; },
         ok_label},
        {"distance [m]", "s-dist", "m", [](const SweepRow& r) { return r.mean_distance_ok_m; },
         ok_label}}},
  };
}

std::string vmax_label(double vmax) { return trimmed(vmax, 2) + " m/s"; }

/// Tooltip of a crash-free bar: the count and the causes of the crashes.
std::string crash_summary(const SweepRow& r) {
  std::string s = vmax_label(r.vmax_mps) + ": " + std::to_string(r.crash_free) + "/" +
                  std::to_string(r.flights) + " crash-free";
  std::map<std::string, int> causes;
  for (const std::string& c : r.crash_causes) ++causes[c.empty() ? "unknown" : c];
  std::string sep = "; crashes: ";
  for (const auto& [cause, count] : causes) {
    s += sep + cause + " x" + std::to_string(count);
    sep = ", ";
  }
  return s;
}

constexpr double kPanelW = 310.0;
constexpr double kPanelH = 240.0;
// The plot area inside a panel.
constexpr double kPlotLeft = 50.0;
constexpr double kPlotRight = 12.0;
constexpr double kPlotTop = 30.0;
constexpr double kPlotBottom = 44.0;

void draw_panel(Svg& svg, const PanelSpec& spec, const std::vector<SweepRow>& rows, double ox,
                double oy) {
  const double pw = kPanelW - kPlotLeft - kPlotRight;
  const double ph = kPanelH - kPlotTop - kPlotBottom;
  const double left = kPlotLeft;
  const double top = kPlotTop;
  const double bottom = top + ph;
  svg.raw("<g class=\"panel\" transform=\"translate(").num(ox).raw(" ").num(oy).raw(")\">\n");
  svg.text(0.5 * kPanelW, 16.0, spec.title, "t-panel mid");
  svg.rotated_text(14.0, top + 0.5 * ph, -90.0, spec.y_label, "t-tick mid");

  if (rows.empty()) {
    svg.rect(left, top, pw, ph, "frame");
    svg.text(left + 0.5 * pw, top + 0.5 * ph + 4.0, "no data", "t-none mid");
    svg.raw("</g>\n");
    return;
  }

  // The y axis: 0..100 % for the rate, else rounded up from the largest bar with room for the
  // value labels above it.
  double top_value = 100.0;
  double step = 20.0;
  if (!spec.percent) {
    double max_v = 0.0;
    for (const SweepRow& r : rows) {
      for (const Series& s : spec.series) max_v = std::max(max_v, s.value(r));
    }
    if (!(max_v > 0.0)) max_v = 1.0;
    step = nice_step(max_v / 4.0);
    // Headroom for the value labels, and for the key of a chart with two series.
    const double headroom = spec.series.size() > 1 ? 1.3 : 1.1;
    top_value = step * std::ceil(max_v * headroom / step);
  }
  const int decimals = decimals_for(step);
  const auto to_y = [&](double v) { return bottom - std::clamp(v / top_value, 0.0, 1.0) * ph; };
  for (double v = 0.0; v <= top_value + 1e-9 * step; v += step) {
    const double y = to_y(v);
    if (v > 0.0) svg.line(left, y, left + pw, y, "grid");
    svg.line(left - 4.0, y, left, y, "tick");
    svg.text(left - 7.0, y + 3.5, fixed(v, decimals), "t-tick end");
  }

  const double slot = pw / static_cast<double>(rows.size());
  const auto label_every = static_cast<std::size_t>(std::max(1.0, std::ceil(16.0 / slot)));
  const double group_w = 0.72 * slot;
  const double bar_w = group_w / static_cast<double>(spec.series.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const SweepRow& r = rows[i];
    const double slot_x = left + slot * static_cast<double>(i);
    const double centre = slot_x + 0.5 * slot;
    std::vector<std::string> labels;
    double highest = bottom;
    for (std::size_t k = 0; k < spec.series.size(); ++k) {
      const Series& s = spec.series[k];
      const double v = s.value(r);
      const double x = centre - 0.5 * group_w + bar_w * static_cast<double>(k);
      const double y = to_y(v);
      highest = std::min(highest, y);
      std::string cls = "bar ";
      cls += s.cls;
      const std::string tooltip =
          spec.percent ? crash_summary(r)
                       : vmax_label(r.vmax_mps) + ": " + value_label(v) + " " + std::string(s.unit);
      svg.rect_open(x, y, bar_w, bottom - y, cls).title_child(tooltip, "rect");
      labels.push_back(s.label(r, v));
    }
    // One label over the group when every bar says the same ("none"), else one per bar; a
    // label wider than its room reads upwards instead of running into the next one.
    const bool shared =
        labels.size() > 1 && std::all_of(labels.begin(), labels.end(),
                                         [&](const std::string& l) { return l == labels.front(); });
    const std::size_t n_labels = shared ? 1 : labels.size();
    const double room = shared || labels.size() == 1 ? 0.5 * (slot + group_w) : bar_w - 2.0;
    const double room_w = shared ? group_w : bar_w;
    for (std::size_t k = 0; k < n_labels; ++k) {
      const std::string& label = labels[k];
      // Below a font's height there is no room even upwards: the tooltip keeps the value.
      if (label.empty() || room < 8.0) continue;
      const double x = centre - 0.5 * group_w + room_w * (static_cast<double>(k) + 0.5);
      const double y = shared ? highest : to_y(spec.series[k].value(r));
      const double w = text_width(label, 9.0);
      if (w <= room) {
        svg.text(x, y - 3.0, label, "t-value mid");
      } else if (y - 3.0 - w >= top) {
        svg.rotated_text(x + 3.0, y - 3.0, -90.0, label, "t-value");
      } else {
        svg.rotated_text(x + 3.0, y + 3.0 + w, -90.0, label, "t-value t-in");  // inside the bar
      }
    }
    // Labels are thinned out where even slanted ones would overlap.
    const std::string xl = vmax_label(r.vmax_mps);
    if (text_width(xl, 10.0) <= slot - 2.0) {
      svg.text(centre, bottom + 14.0, xl, "t-tick mid");
    } else if (i % label_every == 0) {
      svg.rotated_text(centre + 3.0, bottom + 8.0, -45.0, xl, "t-tick end");
    }
  }
  svg.text(left + pw, kPanelH - 4.0, "vmax", "t-tick end");
  if (spec.series.size() > 1) {
    double kx = left + 6.0;
    for (const Series& s : spec.series) {
      svg.rect(kx, top + 5.0, 10.0, 8.0, s.cls);
      svg.text(kx + 13.0, top + 12.5, s.name, "t-tick");
      kx += 13.0 + text_width(s.name, 10.0) + 12.0;
    }
  }
  svg.rect(left, top, pw, ph, "frame");
  svg.raw("</g>\n");
}

}  // namespace

std::string render_sweep_svg(const std::string& world_name, const std::vector<SweepRow>& rows) {
  constexpr int kColumns = 3;
  constexpr double kMargin = 12.0;
  constexpr double kHeader = 40.0;
  const std::vector<PanelSpec> panels = sweep_panels();
  const auto panel_rows = static_cast<int>((panels.size() + kColumns - 1) / kColumns);
  const double width = 2.0 * kMargin + kColumns * kPanelW;
  const double height = kHeader + panel_rows * kPanelH + kMargin;

  // Bars against vmax read left to right in increasing speed.
  std::vector<SweepRow> sorted = rows;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const SweepRow& a, const SweepRow& b) { return a.vmax_mps < b.vmax_mps; });
  long long flights = 0;
  for (const SweepRow& r : sorted) flights += r.flights;
  std::string title = world_name.empty() ? std::string() : world_name + ": ";
  title += "reliability against vmax (" + std::to_string(flights) +
           (flights == 1 ? " flight)" : " flights)");

  Svg svg(8192 + rows.size() * 3000);
  open_document(svg, width, height, title, kSweepStyle);
  svg.text(kMargin + kPlotLeft, 26.0, title, "t-title");
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const auto col = static_cast<double>(p % kColumns);
    const auto row = static_cast<double>(p / kColumns);
    draw_panel(svg, panels[p], sorted, kMargin + col * kPanelW, kHeader + row * kPanelH);
  }
  svg.raw("</svg>\n");
  return std::move(svg.str());
}

}  // namespace tofpilot::sim

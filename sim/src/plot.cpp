// SPDX-License-Identifier: Apache-2.0
// The reliability bar charts of a speed sweep, through tofpilot::svg.
#include "tofpilot/sim/plot.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tofpilot/svg/svg.hpp"

namespace tofpilot::sim {

using svg::decimals_for;
using svg::fixed;
using svg::nice_step;
using svg::open_document;
using svg::text_width;
using svg::trimmed;
using Svg = svg::Writer;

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

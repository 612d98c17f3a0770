// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/sim/plot.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "testing/svg_check.hpp"

namespace tofpilot::sim {
namespace {

using testing::attribute_after;
using testing::count;
using testing::maybe_save;
using testing::xml_problem;

// ---------------------------------------------------------------------------------------------
// Sweep

SweepRow sweep_row(double vmax, int flights, int crash_free) {
  SweepRow r;
  r.vmax_mps = vmax;
  r.flights = flights;
  r.crash_free = crash_free;
  r.crash_free_rate = flights > 0 ? static_cast<double>(crash_free) / flights : 0.0;
  r.mean_flight_time_s = 40.0 / (1.0 + vmax);
  r.mean_distance_m = 20.0 * vmax;
  const int crashes = flights - crash_free;
  r.mean_time_until_crash_s = r.mean_flight_time_s * flights / std::max(1, crashes);
  r.mean_distance_until_crash_m = r.mean_distance_m * flights / std::max(1, crashes);
  r.mean_flight_time_ok_s = crash_free > 0 ? 60.0 : 0.0;
  r.mean_distance_ok_m = crash_free > 0 ? 30.0 * vmax : 0.0;
  for (int i = 0; i < crashes; ++i) r.crash_causes.push_back(i % 2 ? "glass" : "wall & <door>");
  return r;
}

/// The text of each <g class="panel"> group.
std::vector<std::string> panels_of(const std::string& svg) {
  std::vector<std::string> panels;
  for (std::size_t at = svg.find("<g class=\"panel\""); at != std::string::npos;
       at = svg.find("<g class=\"panel\"", at + 1)) {
    panels.push_back(svg.substr(at, svg.find("</g>", at) - at));
  }
  return panels;
}

TEST(SweepSvg, OneBarPerRowPerPanel) {
  // Given out of order: drawn in increasing vmax.
  const std::vector<SweepRow> rows{sweep_row(1.0, 20, 15), sweep_row(0.5, 20, 20),
                                   sweep_row(1.5, 20, 0), sweep_row(2.0, 20, 3)};
  const std::string svg = render_sweep_svg("maze & co", rows);
  maybe_save("sweep", svg);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_NE(svg.find("maze &amp; co: reliability against vmax (80 flights)"), std::string::npos);
  const std::vector<std::string> panels = panels_of(svg);
  ASSERT_EQ(panels.size(), 6u);
  for (std::size_t p = 0; p < 5; ++p) EXPECT_EQ(count(panels[p], "class=\"bar "), 4u) << p;
  EXPECT_EQ(count(panels[5], "class=\"bar "), 8u);  // time and distance side by side
  for (const char* label : {">0.5 m/s<", ">1 m/s<", ">1.5 m/s<", ">2 m/s<"}) {
    EXPECT_EQ(count(svg, label), 6u) << label;
  }
  EXPECT_LT(svg.find(">0.5 m/s<"), svg.find(">1 m/s<"));
  // Values on the bars: rates in %, the crash-free row's "until crash" as a lower bound, and
  // no successful flight at 1.5 m/s.
  EXPECT_NE(panels[0].find(">100%<"), std::string::npos);
  EXPECT_NE(panels[0].find(">75%<"), std::string::npos);
  EXPECT_NE(panels[0].find(">0%<"), std::string::npos);
  EXPECT_NE(panels[1].find(">&gt;"), std::string::npos);
  EXPECT_EQ(count(panels[5], ">none<"), 1u);  // one label over both empty bars
  EXPECT_NE(panels[0].find("wall &amp; &lt;door&gt; x"), std::string::npos);
  EXPECT_EQ(svg.find("no data"), std::string::npos);
}

TEST(SweepSvg, BarHeightsFollowTheValues) {
  const std::vector<SweepRow> rows{sweep_row(0.5, 10, 10), sweep_row(1.0, 10, 5)};
  const std::string svg = render_sweep_svg("w", rows);
  const std::string rate = panels_of(svg)[0];
  const std::size_t first = rate.find("class=\"bar ");
  const std::size_t second = rate.find("class=\"bar ", first + 1);
  const double h1 = attribute_after(rate, first, "height");
  const double h2 = attribute_after(rate, second, "height");
  EXPECT_GT(h1, 0.0);
  EXPECT_NEAR(h2, 0.5 * h1, 0.2);
}

TEST(SweepSvg, HandlesNoRowsAndEmptyRows) {
  const std::string none = render_sweep_svg("empty", {});
  EXPECT_EQ(xml_problem(none), "");
  EXPECT_EQ(count(none, "class=\"bar "), 0u);
  EXPECT_EQ(count(none, ">no data<"), 6u);
  EXPECT_NE(none.find("(0 flights)"), std::string::npos);

  SweepRow zero;
  zero.vmax_mps = 0.25;
  const std::string zero_svg = render_sweep_svg("", {zero});
  EXPECT_EQ(xml_problem(zero_svg), "");
  EXPECT_EQ(count(zero_svg, "class=\"bar "), 7u);
  EXPECT_NE(zero_svg.find(">n/a<"), std::string::npos);
  EXPECT_NE(zero_svg.find("<title>reliability against vmax (0 flights)</title>"),
            std::string::npos);

  // Many rows: narrow bars with rotated labels, still well-formed.
  std::vector<SweepRow> many;
  for (int i = 1; i <= 30; ++i) many.push_back(sweep_row(0.1 * i, 50, 50 - i));
  const std::string many_svg = render_sweep_svg("many", many);
  maybe_save("sweep_many", many_svg);
  EXPECT_EQ(xml_problem(many_svg), "");
  EXPECT_EQ(count(panels_of(many_svg)[0], "class=\"bar "), 30u);
}

}  // namespace
}  // namespace tofpilot::sim

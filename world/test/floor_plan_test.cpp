// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/world/floor_plan.hpp"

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

#include "tofpilot/svg/svg.hpp"

namespace tofpilot::world {
namespace {

using testing::attribute_after;
using testing::count;
using testing::maybe_save;
using testing::xml_problem;

/// Centres of the crash crosses, in order.
std::vector<Vec2> crash_centres(std::string_view doc) {
  std::vector<Vec2> centres;
  for (std::size_t at = doc.find("<g class=\"crash\">"); at != std::string_view::npos;
       at = doc.find("<g class=\"crash\">", at + 1)) {
    const std::size_t line = doc.find("<line", at);
    centres.push_back(
        {0.5 * (attribute_after(doc, line, "x1") + attribute_after(doc, line, "x2")),
         0.5 * (attribute_after(doc, line, "y1") + attribute_after(doc, line, "y2"))});
  }
  return centres;
}

Obstacle box(std::string name, Vec2 lo, Vec2 hi, Material m, double z_min = 0.0,
             double z_max = 2.0) {
  Obstacle o;
  o.name = std::move(name);
  o.kind = Obstacle::Kind::kPolygon;
  o.polygon = {lo, {hi.x, lo.y}, hi, {lo.x, hi.y}};
  o.material = m;
  o.z_min_m = z_min;
  o.z_max_m = z_max;
  return o;
}

Obstacle cylinder(std::string name, Vec2 c, double r, Material m) {
  Obstacle o;
  o.name = std::move(name);
  o.kind = Obstacle::Kind::kCylinder;
  o.center = c;
  o.radius_m = r;
  o.material = m;
  o.z_max_m = 1.0;
  return o;
}

/// A 6 m x 4 m room with every kind of thing in it.
World room() {
  World w;
  w.name = "room";
  w.obstacles.push_back(box("wall south", {0, 0}, {6, 0.1}, Material::kWhite));
  w.obstacles.push_back(box("wall north", {0, 3.9}, {6, 4}, Material::kWhite));
  w.obstacles.push_back(box("cabinet", {4, 1}, {4.5, 2}, Material::kMetal));
  w.obstacles.push_back(box("pane", {2, 3}, {3, 3.05}, Material::kGlass));
  w.obstacles.push_back(box("table top", {1, 1}, {2, 2}, Material::kBrown, 0.72, 0.75));
  w.obstacles.push_back(cylinder("leg", {1.05, 1.05}, 0.02, Material::kBlack));
  w.obstacles.push_back(cylinder("bin", {5, 3}, 0.2, Material::kBlack));
  Person p;
  p.name = "walker";
  p.waypoints = {{0.5, 3}, {5.5, 3}};
  p.loop = true;
  w.people.push_back(p);
  w.spawns.push_back({{0.5, 0.5}, 0.0, 0});
  w.spawns.push_back({{0.5, 1.5}, 90.0, 0});
  w.regions.push_back({"exit", {{5.5, 0.2}, {5.9, 0.2}, {5.9, 0.8}, {5.5, 0.8}}, 0});
  return w;
}

/// A straight flight from `a` to `b` in `n` points at 100 Hz, speed ramping up.
PlotTrack straight(int id, Vec2 a, Vec2 b, int n) {
  PlotTrack t;
  t.drone_id = id;
  for (int i = 0; i < n; ++i) {
    const double f = static_cast<double>(i) / static_cast<double>(n - 1);
    t.points.push_back({0.01 * i, a + (b - a) * f, f});
  }
  return t;
}

// ---------------------------------------------------------------------------------------------
// Floor plan

TEST(TrajectorySvg, RoomIsWellFormedWithEveryElement) {
  World w = room();
  std::vector<PlotTrack> tracks{straight(0, {0.5, 0.5}, {3.5, 0.5}, 300),
                                straight(1, {0.5, 1.5}, {0.5, 3.5}, 200)};
  tracks[0].crash_position = Vec2{3.5, 0.5};
  tracks[0].crash_cause = "wall <south> & \"friends\"";
  tracks[1].land_position = Vec2{0.5, 3.5};
  const std::string svg = render_trajectory_svg(w, tracks);
  maybe_save("room", svg);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  // Five boxes as polygons, two cylinders as circles, one crash cross of two lines.
  EXPECT_EQ(count(svg, "<polygon class=\"obst "), 5u);
  EXPECT_EQ(count(svg, "<circle class=\"obst "), 2u);
  EXPECT_EQ(count(svg, "<g class=\"crash\">"), 1u);
  EXPECT_EQ(count(svg, "<line class=\"x\""), 2u + 2u);  // the cross and its key entry
  EXPECT_EQ(count(svg, "<circle class=\"land\""), 1u);
  EXPECT_EQ(count(svg, "<polygon class=\"spawn\""), 2u + 1u);  // and the key's
  EXPECT_EQ(count(svg, "<polygon class=\"region\""), 1u);
  EXPECT_EQ(count(svg, "<polyline class=\"person-path\""), 1u);
  EXPECT_EQ(count(svg, "<circle class=\"person\""), 1u + 1u);  // and the key's
  // The table top is over free space: drawn faint.
  EXPECT_EQ(count(svg, "<polygon class=\"obst m-brown high\""), 1u);
  // Materials in the key; the cause escaped in the tooltip.
  for (const char* m : {">white<", ">brown<", ">black<", ">metal<", ">glass<"}) {
    EXPECT_NE(svg.find(m), std::string::npos) << m;
  }
  EXPECT_NE(svg.find("drone 0 crashed: wall &lt;south&gt; &amp; &quot;friends&quot;"),
            std::string::npos);
  // Two tracks: their starts are labelled with the drone ids; a 1 m scale bar; axis ticks.
  EXPECT_EQ(count(svg, "<text class=\"t-id\""), 2u);
  EXPECT_NE(svg.find(">1 m</text>"), std::string::npos);
  EXPECT_NE(svg.find(">x [m]</text>"), std::string::npos);
  EXPECT_NE(svg.find(">speed [m/s]</text>"), std::string::npos);
  EXPECT_NE(svg.find("<title>room</title>"), std::string::npos);
}

TEST(TrajectorySvg, ThinCylindersStayVisible) {
  World w;
  w.obstacles.push_back(cylinder("leg", {0, 0}, 0.001, Material::kMetal));
  w.obstacles.push_back(box("far", {49, 49}, {50, 50}, Material::kWhite));
  const std::string svg = render_trajectory_svg(w, {});
  EXPECT_EQ(xml_problem(svg), "");
  const std::size_t at = svg.find("<circle class=\"obst ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_GE(attribute_after(svg, at, "r"), 1.5);
}

TEST(TrajectorySvg, TextIsEscaped) {
  World w = room();
  w.name = "a<b&c";
  w.obstacles[0].name = "it's \"quoted\"";
  w.regions[0].name = "x>y";
  w.people[0].name = "<script>";
  const std::string svg = render_trajectory_svg(w, {});
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_NE(svg.find("a&lt;b&amp;c"), std::string::npos);
  EXPECT_EQ(svg.find("a<b&c"), std::string::npos);
  EXPECT_NE(svg.find("it&apos;s &quot;quoted&quot;"), std::string::npos);
  EXPECT_NE(svg.find(">x&gt;y</text>"), std::string::npos);
  EXPECT_EQ(svg.find("<script>"), std::string::npos);

  TrajectoryPlotOptions options;
  options.title = "T & \x01 Q";
  const std::string titled = render_trajectory_svg(w, {}, options);
  EXPECT_EQ(xml_problem(titled), "");
  EXPECT_NE(titled.find("<title>T &amp;   Q</title>"), std::string::npos);
}

TEST(TrajectorySvg, YAxisPointsUpAndAspectIsEqual) {
  World w;
  w.spawns.push_back({{0, 0}, 0.0, 0});
  std::vector<PlotTrack> tracks(3);
  tracks[0].crash_position = Vec2{1, 1};
  tracks[1].crash_position = Vec2{1, 3};
  tracks[2].crash_position = Vec2{3, 1};
  const std::string svg = render_trajectory_svg(w, tracks);
  EXPECT_EQ(xml_problem(svg), "");
  const std::vector<Vec2> c = crash_centres(svg);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_LT(c[1].y, c[0].y);  // larger world y: higher on the page
  EXPECT_NEAR(c[1].x, c[0].x, 0.11);
  EXPECT_GT(c[2].x, c[0].x);
  EXPECT_NEAR(c[2].y, c[0].y, 0.11);
  // Equal aspect: 2 m in x and 2 m in y are the same number of pixels.
  EXPECT_NEAR(c[2].x - c[0].x, c[0].y - c[1].y, 0.2);
}

TEST(TrajectorySvg, WidthIsHonouredAndHeightFollowsTheAspect) {
  World wide;
  wide.obstacles.push_back(box("long", {0, 0}, {20, 2}, Material::kBrown));
  World tall;
  tall.obstacles.push_back(box("long", {0, 0}, {2, 20}, Material::kBrown));
  TrajectoryPlotOptions options;
  options.width_px = 600;
  const std::string a = render_trajectory_svg(wide, {}, options);
  const std::string b = render_trajectory_svg(tall, {}, options);
  EXPECT_EQ(attribute_after(a, a.find("<svg"), "width"), 600.0);
  EXPECT_EQ(attribute_after(b, b.find("<svg"), "width"), 600.0);
  EXPECT_GT(attribute_after(b, b.find("<svg"), "height"),
            4.0 * attribute_after(a, a.find("<svg"), "height"));
}

TEST(TrajectorySvg, ColourByTimeDiffersFromSpeed) {
  // Constant speed, rising time: one colour by speed, many by time.
  PlotTrack t;
  for (int i = 0; i < 1000; ++i) t.points.push_back({0.01 * i, {0.004 * i, 0.001 * i}, 0.4});
  t.points.back().speed_mps = 0.8;  // so the speed range is not all one bucket's top
  TrajectoryPlotOptions by_speed;
  by_speed.colour_by = TrajectoryPlotOptions::ColourBy::kSpeed;
  TrajectoryPlotOptions by_time;
  by_time.colour_by = TrajectoryPlotOptions::ColourBy::kTime;
  const std::string s = render_trajectory_svg(World{}, {t}, by_speed);
  const std::string ti = render_trajectory_svg(World{}, {t}, by_time);
  EXPECT_EQ(xml_problem(s), "");
  EXPECT_EQ(xml_problem(ti), "");
  EXPECT_NE(s, ti);
  EXPECT_NE(s.find(">speed [m/s]</text>"), std::string::npos);
  EXPECT_NE(ti.find(">time [s]</text>"), std::string::npos);
  EXPECT_NE(ti.find(">10.0</text>"), std::string::npos);  // max time label (9.99 s)
  const auto colours = [](const std::string& svg) {
    std::set<std::string> classes;
    for (std::size_t at = svg.find("<polyline class=\"c"); at != std::string::npos;
         at = svg.find("<polyline class=\"c", at + 1)) {
      classes.insert(svg.substr(at + 17, svg.find('"', at + 17) - (at + 17)));
    }
    return classes;
  };
  EXPECT_LE(colours(s).size(), 2u);
  EXPECT_GE(colours(ti).size(), 30u);
  // A single polyline by speed: the straight line collapses to its end points.
  EXPECT_LE(count(s, "<polyline class=\"c"), 2u);
}

/// Every segment of every track polyline, in page pixels.
std::vector<std::pair<Vec2, Vec2>> track_segments(const std::string& svg) {
  std::vector<std::pair<Vec2, Vec2>> segments;
  const std::string key = "<polyline class=\"c";
  for (std::size_t at = svg.find(key); at != std::string::npos; at = svg.find(key, at + 1)) {
    const std::size_t begin = svg.find("points=\"", at) + 8;
    const std::string points = svg.substr(begin, svg.find('"', begin) - begin);
    std::vector<Vec2> vertices;
    const char* s = points.c_str();
    char* end = nullptr;
    while (true) {
      const double x = std::strtod(s, &end);
      if (end == s || *end != ',') break;
      const double y = std::strtod(end + 1, &end);
      vertices.push_back({x, y});
      s = end;
    }
    for (std::size_t i = 1; i < vertices.size(); ++i) {
      segments.emplace_back(vertices[i - 1], vertices[i]);
    }
  }
  return segments;
}

TEST(TrajectorySvg, SimplifiedTracksStayWithinAPixel) {
  // A noisy circle, then an out-and-back spike whose tip must survive and a turn, at 100 Hz.
  PlotTrack t;
  double time = 0.0;
  std::mt19937 rng(7);
  const auto jitter = [&rng] { return 0.0005 * (static_cast<double>(rng()) / 4294967296.0 - 0.5); };
  for (int i = 0; i <= 3000; ++i) {
    const double a = 2.0 * kPi * i / 3000.0;
    t.points.push_back(
        {time, Vec2{2.0 + std::cos(a) + jitter(), 2.0 + std::sin(a) + jitter()}, 0.2});
    time += 0.01;
  }
  for (int i = 1; i <= 400; ++i) {
    const double x = 3.5 - 0.5 * std::fabs(1.0 - i / 200.0);  // 3.0 -> 3.5 -> 3.0
    t.points.push_back({time, Vec2{x, 2.0}, 0.2});
    time += 0.01;
  }
  for (int i = 1; i <= 100; ++i) {
    t.points.push_back({time, Vec2{3.0, 2.0 - 0.01 * i}, 0.2});
    time += 0.01;
  }
  // Three crash markers give the page transform.
  std::vector<PlotTrack> tracks{t, {}, {}, {}};
  tracks[1].crash_position = Vec2{0, 0};
  tracks[2].crash_position = Vec2{4, 0};
  tracks[3].crash_position = Vec2{0, 4};
  for (const auto colour :
       {TrajectoryPlotOptions::ColourBy::kSpeed, TrajectoryPlotOptions::ColourBy::kTime}) {
    TrajectoryPlotOptions options;
    options.colour_by = colour;
    const std::string svg = render_trajectory_svg(World{}, tracks, options);
    const std::vector<Vec2> c = crash_centres(svg);
    ASSERT_EQ(c.size(), 3u);
    const double sx = (c[1].x - c[0].x) / 4.0;
    const double sy = (c[2].y - c[0].y) / 4.0;  // negative: y up
    const auto segments = track_segments(svg);
    ASSERT_FALSE(segments.empty());
    EXPECT_LT(segments.size(), t.points.size() / 10);
    double worst = 0.0;
    for (const TrackPoint& p : t.points) {
      const Vec2 px{c[0].x + sx * p.position.x, c[0].y + sy * p.position.y};
      double best = std::numeric_limits<double>::infinity();
      for (const auto& [a, b] : segments) best = std::min(best, distance_to_segment(px, a, b));
      worst = std::max(worst, best);
    }
    // 0.5 px decimation + 0.3 px sleeve + rounding to 0.1 px; and the spike's tip is kept.
    EXPECT_LT(worst, 0.75);
  }
}

TEST(TrajectorySvg, HandlesEmptyInputs) {
  // Nothing at all.
  const std::string nothing = render_trajectory_svg(World{}, {});
  EXPECT_EQ(xml_problem(nothing), "");
  EXPECT_EQ(nothing.find("colour-bar"), std::string::npos);
  // Only spawns.
  World spawns_only;
  spawns_only.name = "spawns";
  spawns_only.spawns.push_back({{1, 1}, 45.0, 0});
  const std::string spawns = render_trajectory_svg(spawns_only, {});
  EXPECT_EQ(xml_problem(spawns), "");
  EXPECT_EQ(count(spawns, "<polygon class=\"spawn\""), 2u);  // the spawn and the key's
  // A single point, and a track without points.
  PlotTrack one;
  one.points.push_back({0.0, {1, 1}, 0.0});
  PlotTrack none;
  none.drone_id = 7;
  none.crash_position = Vec2{2, 2};
  const std::string single = render_trajectory_svg(spawns_only, {one, none});
  maybe_save("single", single);
  EXPECT_EQ(xml_problem(single), "");
  EXPECT_EQ(count(single, "<circle class=\"dot "), 1u);
  EXPECT_EQ(count(single, "<g class=\"crash\">"), 1u);
  EXPECT_NE(single.find("<title>drone 7 crashed</title>"), std::string::npos);
  // A degenerate polygon and a person without waypoints do not break the output.
  World odd;
  Obstacle empty_polygon;
  odd.obstacles.push_back(empty_polygon);
  odd.people.push_back(Person{});
  odd.regions.push_back(Region{});
  EXPECT_EQ(xml_problem(render_trajectory_svg(odd, {})), "");
  // A tiny width is clamped to something drawable.
  TrajectoryPlotOptions narrow;
  narrow.width_px = 10;
  EXPECT_EQ(xml_problem(render_trajectory_svg(room(), {one}, narrow)), "");
}

/// 100 drones x 10,000 points (100 s at 100 Hz) wandering a 20 m x 12 m hall with smoothly
/// turning headings, varying speed and sensor-like position noise.
std::vector<PlotTrack> swarm() {
  std::mt19937 rng(1234);  // raw mt19937 output is fixed by the standard
  const auto uniform = [&rng] { return static_cast<double>(rng()) / 4294967296.0; };
  std::vector<PlotTrack> tracks(100);
  for (int d = 0; d < 100; ++d) {
    PlotTrack& t = tracks[static_cast<std::size_t>(d)];
    t.drone_id = d;
    Vec2 p{1.0 + 18.0 * uniform(), 1.0 + 10.0 * uniform()};
    double heading = 2.0 * kPi * uniform();
    double turn_rate = 0.0;
    t.points.reserve(10000);
    for (int i = 0; i < 10000; ++i) {
      const double time = 0.01 * i;
      const double speed = 0.8 + 0.4 * std::sin(0.3 * time + d) + 0.05 * (uniform() - 0.5);
      turn_rate = std::clamp(turn_rate + 0.2 * (uniform() - 0.5), -1.5, 1.5);
      heading += turn_rate * 0.01;
      p = p + Vec2{std::cos(heading), std::sin(heading)} * (speed * 0.01);
      if (p.x < 0.5 || p.x > 19.5) heading = kPi - heading;
      if (p.y < 0.5 || p.y > 11.5) heading = -heading;
      const Vec2 noise{0.002 * (uniform() - 0.5), 0.002 * (uniform() - 0.5)};
      t.points.push_back({time, p + noise, speed});
    }
    if (d % 3 == 0) {
      t.crash_position = t.points.back().position;
      t.crash_cause = "wall";
    } else {
      t.land_position = t.points.back().position;
    }
  }
  return tracks;
}

TEST(TrajectorySvg, LargeInputIsFastAndSmall) {
  World w;
  w.name = "hall";
  w.obstacles.push_back(box("north", {0, 11.9}, {20, 12}, Material::kWhite));
  w.obstacles.push_back(box("south", {0, 0}, {20, 0.1}, Material::kWhite));
  const std::vector<PlotTrack> tracks = swarm();
  for (const auto colour :
       {TrajectoryPlotOptions::ColourBy::kSpeed, TrajectoryPlotOptions::ColourBy::kTime}) {
    TrajectoryPlotOptions options;
    options.colour_by = colour;
    const auto start = std::chrono::steady_clock::now();
    const std::string svg = render_trajectory_svg(w, tracks, options);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const bool by_time = colour == TrajectoryPlotOptions::ColourBy::kTime;
    std::printf("100 x 10000 points, colour by %s: %zu bytes, %zu polylines, %.3f s\n",
                by_time ? "time" : "speed", svg.size(), count(svg, "<polyline"), seconds);
    maybe_save(by_time ? "swarm_time" : "swarm_speed", svg);
    EXPECT_EQ(xml_problem(svg), "");
    EXPECT_EQ(count(svg, "<g class=\"crash\">"), 34u);
    EXPECT_EQ(count(svg, "<text class=\"t-id\""), 100u);
    EXPECT_LT(svg.size(), 2'500'000u);  // measured: 1.4 MB by speed, 0.55 MB by time
    // Generous for sanitizer builds; a release build takes a small fraction of this.
    EXPECT_LT(seconds, 5.0);
  }
}

}  // namespace
}  // namespace tofpilot::world

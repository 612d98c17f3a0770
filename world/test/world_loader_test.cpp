// SPDX-License-Identifier: Apache-2.0
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "tofpilot/world/geometry.hpp"
#include "tofpilot/world/world.hpp"

namespace tofpilot::world {
namespace {

constexpr const char* kFile = "test.yaml";

// Joins lines with '\n' so that lines[i] is line i + 1 of the document.
std::string yaml(std::initializer_list<std::string_view> lines) {
  std::string out;
  for (const std::string_view l : lines) {
    out += l;
    out += '\n';
  }
  return out;
}

// Passes when parse_world refuses `text` at `line`, naming `field`, with `problem` in what().
testing::AssertionResult refused(const std::string& text, int line, const std::string& field,
                                 const std::string& problem) {
  try {
    (void)parse_world(text, kFile);
  } catch (const WorldError& e) {
    const std::string what = e.what();
    const std::string prefix =
        std::string(kFile) + ":" + std::to_string(line) + ": " + field + ": ";
    if (e.file() != kFile || e.line() != line || e.field() != field || what.rfind(prefix, 0) != 0 ||
        what.find(problem) == std::string::npos) {
      return testing::AssertionFailure() << "expected \"" << prefix << "...' containing \""
                                         << problem << "\", got \"" << what << "\"";
    }
    return testing::AssertionSuccess();
  }
  return testing::AssertionFailure() << "the world was accepted";
}

// Minimal obstacle-free world around one spawn, for the positive tests.
World parse_ok(const std::string& text) {
  try {
    return parse_world(text, kFile);
  } catch (const WorldError& e) {
    ADD_FAILURE() << e.what();
    return World{};
  }
}

const Obstacle* find_obstacle(const World& w, std::string_view name) {
  for (const Obstacle& o : w.obstacles) {
    if (o.name == name) return &o;
  }
  return nullptr;
}

void expect_vertices(const std::vector<Vec2>& got, const std::vector<Vec2>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(got[i].x, want[i].x, 1e-9) << "vertex " << i;
    EXPECT_NEAR(got[i].y, want[i].y, 1e-9) << "vertex " << i;
  }
}

// Horizontal distance between two footprints (0 when they touch or overlap).
double footprint_distance(const Obstacle& a, const Obstacle& b) {
  if (a.kind == Obstacle::Kind::kCylinder || b.kind == Obstacle::Kind::kCylinder) {
    const Obstacle& c = a.kind == Obstacle::Kind::kCylinder ? a : b;
    const Obstacle& o = a.kind == Obstacle::Kind::kCylinder ? b : a;
    if (o.kind == Obstacle::Kind::kCylinder) {
      return std::max(0.0, norm(c.center - o.center) - c.radius_m - o.radius_m);
    }
    if (point_in_polygon(c.center, o.polygon)) return 0.0;
    return std::max(0.0, distance_to_polygon_boundary(c.center, o.polygon) - c.radius_m);
  }
  double best = 1e300;
  for (const Vec2 p : a.polygon) {
    if (point_in_polygon(p, b.polygon)) return 0.0;
    best = std::min(best, distance_to_polygon_boundary(p, b.polygon));
  }
  for (const Vec2 p : b.polygon) {
    if (point_in_polygon(p, a.polygon)) return 0.0;
    best = std::min(best, distance_to_polygon_boundary(p, a.polygon));
  }
  return best;
}

// Clearance of a point from an obstacle footprint (negative inside).
double clearance(Vec2 p, const Obstacle& o) {
  if (o.kind == Obstacle::Kind::kCylinder) return norm(p - o.center) - o.radius_m;
  const double d = distance_to_polygon_boundary(p, o.polygon);
  return point_in_polygon(p, o.polygon) ? -d : d;
}

// Smallest clearance of any spawn from the obstacles a drone could hit at take-off.
double min_spawn_clearance(const World& w) {
  double best = 1e300;
  for (const Spawn& s : w.spawns) {
    for (const Obstacle& o : w.obstacles) {
      if (o.z_min_m >= w.floor_z_m + w.run.cruise_height_m + 0.1) continue;
      best = std::min(best, clearance(s.position, o));
    }
  }
  return best;
}

// --- materials, errors, helpers ---

TEST(WorldLoader, MaterialNamesRoundTrip) {
  for (std::uint8_t i = 0; i < kMaterialCount; ++i) {
    const auto m = static_cast<Material>(i);
    EXPECT_EQ(parse_material(to_string(m)), m);
  }
  EXPECT_EQ(to_string(Material::kGlass), "glass");
  EXPECT_EQ(parse_material("wood"), std::nullopt);
  EXPECT_EQ(parse_material("Brown"), std::nullopt);
}

TEST(WorldLoader, ErrorMessageFormat) {
  const WorldError e("a/b.yaml", 12, "obstacles[3].z", "z_min must be below z_max");
  EXPECT_STREQ(e.what(), "a/b.yaml:12: obstacles[3].z: z_min must be below z_max");
  EXPECT_EQ(e.file(), "a/b.yaml");
  EXPECT_EQ(e.line(), 12);
  EXPECT_EQ(e.field(), "obstacles[3].z");
}

// --- the format ---

TEST(WorldLoader, MinimalWorldGetsDefaults) {
  const World w = parse_ok(yaml({
      "format: tofpilot-world/1",
      "name: tiny",
      "spawns:",
      "  - position: [1.5, -2]",
  }));
  EXPECT_EQ(w.name, "tiny");
  EXPECT_EQ(w.source, kFile);
  EXPECT_EQ(w.description, "");
  EXPECT_EQ(w.floor_z_m, 0.0);
  EXPECT_FALSE(w.ceiling_z_m.has_value());
  EXPECT_EQ(w.floor_material, Material::kBrown);
  EXPECT_EQ(w.ceiling_material, Material::kWhite);
  EXPECT_TRUE(w.obstacles.empty());
  EXPECT_TRUE(w.people.empty());
  EXPECT_TRUE(w.regions.empty());
  ASSERT_EQ(w.spawns.size(), 1u);
  EXPECT_EQ(w.spawns[0].position, (Vec2{1.5, -2.0}));
  EXPECT_EQ(w.spawns[0].yaw_deg, 0.0);
  EXPECT_EQ(w.spawns[0].source_line, 4);
  const RunDefaults defaults;
  EXPECT_EQ(w.run.vmax_mps, defaults.vmax_mps);
  EXPECT_EQ(w.run.steering, defaults.steering);
  EXPECT_EQ(w.run.cruise_height_m, defaults.cruise_height_m);
  EXPECT_EQ(w.run.duration_s, defaults.duration_s);
  EXPECT_EQ(w.run.spawn_jitter_m, 0.0);
  EXPECT_EQ(w.run.spawn_yaw_jitter_deg, 0.0);
  EXPECT_FALSE(w.run.absolute_positioning);
}

TEST(WorldLoader, PositioningIsFlowOrAbsolute) {
  const std::string head = "format: tofpilot-world/1\nname: p\nrun:\n  positioning: ";
  const std::string tail = "\nspawns:\n  - position: [0, 0]\n";
  EXPECT_TRUE(parse_ok(head + "absolute" + tail).run.absolute_positioning);
  EXPECT_FALSE(parse_ok(head + "flow" + tail).run.absolute_positioning);
  EXPECT_TRUE(refused(head + "gps" + tail, 4, "run.positioning", "must be flow or absolute"));
}

TEST(WorldLoader, TopLevelAndRunKeysAreRead) {
  const World w = parse_ok(yaml({
      "format: tofpilot-world/1",
      "name: full",
      "description: \"a room\"",
      "floor_z_m: 0.1",
      "ceiling_z_m: 2.5",
      "floor_material: white",
      "ceiling_material: black",
      "run: {vmax_mps: 1.5, steering: false, cruise_height_m: 0.7, duration_s: 30,",
      "      spawn_jitter_m: 0.2, spawn_yaw_jitter_deg: 45}",
      "spawns:",
      "  - {position: [0, 0], yaw_deg: -90}",
  }));
  EXPECT_EQ(w.description, "a room");
  EXPECT_DOUBLE_EQ(w.floor_z_m, 0.1);
  ASSERT_TRUE(w.ceiling_z_m.has_value());
  EXPECT_DOUBLE_EQ(*w.ceiling_z_m, 2.5);
  EXPECT_EQ(w.floor_material, Material::kWhite);
  EXPECT_EQ(w.ceiling_material, Material::kBlack);
  EXPECT_DOUBLE_EQ(w.run.vmax_mps, 1.5);
  EXPECT_FALSE(w.run.steering);
  EXPECT_DOUBLE_EQ(w.run.cruise_height_m, 0.7);
  EXPECT_DOUBLE_EQ(w.run.duration_s, 30.0);
  EXPECT_DOUBLE_EQ(w.run.spawn_jitter_m, 0.2);
  EXPECT_DOUBLE_EQ(w.run.spawn_yaw_jitter_deg, 45.0);
  EXPECT_DOUBLE_EQ(w.spawns[0].yaw_deg, -90.0);
}

TEST(WorldLoader, BoxBecomesCounterClockwiseRectangle) {
  const World w = parse_ok(yaml({
      "format: tofpilot-world/1",
      "name: t",
      "obstacles:",
      "  - box: {center: [1, 2], size: [2, 1]}",
      "    z: [0, 1]",
      "    material: brown",
      "  - name: turned",
      "    box: {center: [1, 2], size: [2, 1], yaw_deg: 90}",
      "    z: [0.2, 0.9]",
      "    material: metal",
      "spawns:",
      "  - position: [5, 5]",
  }));
  ASSERT_EQ(w.obstacles.size(), 2u);
  const Obstacle& a = w.obstacles[0];
  EXPECT_EQ(a.name, "box#0");
  EXPECT_EQ(a.kind, Obstacle::Kind::kPolygon);
  EXPECT_EQ(a.source_line, 4);
  EXPECT_EQ(a.material, Material::kBrown);
  expect_vertices(a.polygon, {{0, 1.5}, {2, 1.5}, {2, 2.5}, {0, 2.5}});
  EXPECT_NEAR(signed_area(a.polygon), 2.0, 1e-12);
  const Obstacle& b = w.obstacles[1];
  EXPECT_EQ(b.name, "turned");
  EXPECT_EQ(b.source_line, 7);
  EXPECT_EQ(b.material, Material::kMetal);
  EXPECT_DOUBLE_EQ(b.z_min_m, 0.2);
  EXPECT_DOUBLE_EQ(b.z_max_m, 0.9);
  // Yaw 90: the 2 m side now runs along y.
  expect_vertices(b.polygon, {{1.5, 1}, {1.5, 3}, {0.5, 3}, {0.5, 1}});
  EXPECT_NEAR(signed_area(b.polygon), 2.0, 1e-12);
}

TEST(WorldLoader, WallIsBoxAlongItsSegment) {
  const World w = parse_ok(yaml({
      "format: tofpilot-world/1",
      "name: t",
      "obstacles:",
      "  - wall: {from: [0, 0], to: [0, 2], thickness: 0.2}",
      "    z: [0, 2.6]",
      "    material: white",
      "  - wall: {from: [3, 3], to: [1, 3], thickness: 0.1}",
      "    z: [0, 1]",
      "    material: white",
      "spawns:",
      "  - position: [5, 5]",
  }));
  ASSERT_EQ(w.obstacles.size(), 2u);
  EXPECT_EQ(w.obstacles[0].name, "wall#0");
  expect_vertices(w.obstacles[0].polygon, {{0.1, 0}, {0.1, 2}, {-0.1, 2}, {-0.1, 0}});
  EXPECT_NEAR(signed_area(w.obstacles[0].polygon), 0.4, 1e-12);
  // Drawn right to left: still counter-clockwise, ends flush with the segment.
  const Aabb box = bounds_of(w.obstacles[1].polygon);
  EXPECT_NEAR(box.min.x, 1.0, 1e-9);
  EXPECT_NEAR(box.max.x, 3.0, 1e-9);
  EXPECT_NEAR(box.min.y, 2.95, 1e-9);
  EXPECT_NEAR(box.max.y, 3.05, 1e-9);
  EXPECT_GT(signed_area(w.obstacles[1].polygon), 0.0);
}

TEST(WorldLoader, PolygonIsStoredOpenAndCounterClockwise) {
  const World w = parse_ok(yaml({
      "format: tofpilot-world/1",
      "name: t",
      "obstacles:",
      "  - polygon: [[0, 0], [0, 1], [1, 1], [1, 0], [0, 0]]",  // clockwise
      "    z: [0, 0.8]",
      "    material: glass",
      "  - polygon: [[2, 0], [3, 0], [2, 1], [2, 0]]",
      "    z: [0, 0.8]",
      "    material: glass",
      "spawns:",
      "  - position: [5, 5]",
      "regions:",
      "  - name: exit",
      "    polygon:",
      "      - [4, 4]",
      "      - [4, 6]",
      "      - [6, 6]",
      "      - [6, 4]",
      "      - [4, 4]",
  }));
  ASSERT_EQ(w.obstacles.size(), 2u);
  EXPECT_EQ(w.obstacles[0].name, "polygon#0");
  EXPECT_EQ(w.obstacles[0].material, Material::kGlass);
  expect_vertices(w.obstacles[0].polygon, {{1, 0}, {1, 1}, {0, 1}, {0, 0}});
  EXPECT_GT(signed_area(w.obstacles[0].polygon), 0.0);
  expect_vertices(w.obstacles[1].polygon, {{2, 0}, {3, 0}, {2, 1}});
  ASSERT_EQ(w.regions.size(), 1u);
  EXPECT_EQ(w.regions[0].name, "exit");
  EXPECT_EQ(w.regions[0].source_line, 13);
  EXPECT_EQ(w.regions[0].polygon.size(), 4u);
  EXPECT_GT(signed_area(w.regions[0].polygon), 0.0);
  EXPECT_EQ(w.find_region("exit"), &w.regions[0]);
  EXPECT_EQ(w.find_region("entry"), nullptr);
}

TEST(WorldLoader, CylinderAndPeople) {
  const World w = parse_ok(yaml({
      "format: tofpilot-world/1",
      "name: t",
      "obstacles:",
      "  - name: leg",
      "    cylinder: {center: [2, 1], radius: 0.012}",
      "    z: [0, 0.45]",
      "    material: metal",
      "people:",
      "  - name: walker",
      "    radius_m: 0.25",
      "    height_m: 1.8",
      "    speed_mps: 1.2",
      "    material: black",
      "    waypoints: [[1, 1], [5, 1], [5, 3]]",
      "    loop: true",
      "    start_delay_s: 4",
      "  - waypoints: [[0, 3], [1, 3]]",
      "    trigger_distance_m: 1.5",
      "spawns:",
      "  - position: [0, 0]",
  }));
  ASSERT_EQ(w.obstacles.size(), 1u);
  const Obstacle& leg = w.obstacles[0];
  EXPECT_EQ(leg.kind, Obstacle::Kind::kCylinder);
  EXPECT_EQ(leg.center, (Vec2{2, 1}));
  EXPECT_DOUBLE_EQ(leg.radius_m, 0.012);
  EXPECT_TRUE(leg.polygon.empty());
  ASSERT_EQ(w.people.size(), 2u);
  const Person& p = w.people[0];
  EXPECT_EQ(p.name, "walker");
  EXPECT_DOUBLE_EQ(p.radius_m, 0.25);
  EXPECT_DOUBLE_EQ(p.height_m, 1.8);
  EXPECT_DOUBLE_EQ(p.speed_mps, 1.2);
  EXPECT_EQ(p.material, Material::kBlack);
  ASSERT_EQ(p.waypoints.size(), 3u);
  EXPECT_EQ(p.waypoints[2], (Vec2{5, 3}));
  EXPECT_TRUE(p.loop);
  EXPECT_DOUBLE_EQ(p.start_delay_s, 4.0);
  EXPECT_FALSE(p.trigger_distance_m.has_value());
  EXPECT_EQ(p.source_line, 9);
  const Person& q = w.people[1];
  EXPECT_EQ(q.name, "person#1");
  const Person defaults;
  EXPECT_EQ(q.radius_m, defaults.radius_m);
  EXPECT_EQ(q.height_m, defaults.height_m);
  EXPECT_EQ(q.speed_mps, defaults.speed_mps);
  EXPECT_EQ(q.material, Material::kBrown);
  EXPECT_FALSE(q.loop);
  ASSERT_TRUE(q.trigger_distance_m.has_value());
  EXPECT_DOUBLE_EQ(*q.trigger_distance_m, 1.5);
}

TEST(WorldLoader, PassersByDwellAndYield) {
  const World w = parse_ok(yaml({
      "format: tofpilot-world/1",
      "name: t",
      "people:",
      "  - waypoints: [[-1, 1], [5, 1]]",
      "    loop: true",
      "    dwell_s: 90",
      "    yield_distance_m: 0",
      "  - waypoints: [[0, 3], [1, 3]]",
      "spawns:",
      "  - position: [0, 0]",
  }));
  ASSERT_EQ(w.people.size(), 2u);
  EXPECT_DOUBLE_EQ(w.people[0].dwell_s, 90.0);
  EXPECT_DOUBLE_EQ(w.people[0].yield_distance_m, 0.0);
  EXPECT_DOUBLE_EQ(w.people[1].dwell_s, 0.0);
  EXPECT_DOUBLE_EQ(w.people[1].yield_distance_m, 1.0);  // people wait for drones by default
}

TEST(WorldRefusal, NegativeDwellAndYield) {
  const auto world_with = [](std::string_view key_value) {
    return yaml({
        "format: tofpilot-world/1",
        "name: t",
        "people:",
        "  - waypoints: [[-1, 1], [5, 1]]",
        key_value,
        "spawns:",
        "  - position: [0, 0]",
    });
  };
  EXPECT_TRUE(
      refused(world_with("    dwell_s: -1"), 5, "people[0].dwell_s", "must not be negative"));
  EXPECT_TRUE(refused(world_with("    yield_distance_m: -0.5"), 5, "people[0].yield_distance_m",
                      "must not be negative"));
}

TEST(WorldRefusal, SettingsThatWouldHaveNoEffect) {
  const auto person_with = [](std::string_view a, std::string_view b) {
    return yaml({
        "format: tofpilot-world/1",
        "name: t",
        "people:",
        "  - waypoints: [[-1, 1], [5, 1]]",
        a,
        b,
        "spawns:",
        "  - position: [0, 0]",
    });
  };
  EXPECT_TRUE(refused(person_with("    dwell_s: 30", "    speed_mps: 1"), 5, "people[0].dwell_s",
                      "add loop: true"));
  EXPECT_TRUE(refused(person_with("    trigger_distance_m: 1.5", "    start_delay_s: 2"), 6,
                      "people[0].start_delay_s", "starts on the trigger"));
  EXPECT_TRUE(refused(person_with("    trigger_distance_m: 1.5", "    yield_distance_m: 1"), 6,
                      "people[0].yield_distance_m", "never waits"));
}

TEST(WorldRefusal, RunSpeedAndHeightOutsideTheCommandLineLimits) {
  const auto run_with = [](std::string_view key_value) {
    return yaml({
        "format: tofpilot-world/1",
        "name: t",
        "run:",
        key_value,
        "spawns:",
        "  - position: [0, 0]",
    });
  };
  EXPECT_TRUE(refused(run_with("  vmax_mps: 7"), 4, "run.vmax_mps", "must be in [0.05, 5]"));
  EXPECT_TRUE(
      refused(run_with("  cruise_height_m: 3"), 4, "run.cruise_height_m", "must be in [0.2, 1.2]"));
}

TEST(WorldRefusal, SpawnClearanceIncludesTheSpawnJitter) {
  // 0.2 m from a box is enough without jitter but not with 0.1 m of it on both axes.
  const auto world_with = [](std::string_view jitter) {
    return yaml({
        "format: tofpilot-world/1",
        "name: t",
        "run:",
        jitter,
        "obstacles:",
        "  - box: {center: [1.2, 0], size: [1, 1]}",
        "    z: [0, 1]",
        "    material: brown",
        "spawns:",
        "  - position: [0.5, 0]",
    });
  };
  EXPECT_EQ(parse_ok(world_with("  spawn_jitter_m: 0")).spawns.size(), 1u);
  EXPECT_TRUE(refused(world_with("  spawn_jitter_m: 0.1"), 10, "spawns[0].position",
                      "plus run.spawn_jitter_m"));
}

TEST(WorldRefusal, NotARegularFile) {
  try {
    (void)load_world_file("/dev/null");
    ADD_FAILURE() << "accepted /dev/null";
  } catch (const WorldError& e) {
    EXPECT_EQ(e.field(), "file");
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
}

TEST(WorldRefusal, HugeCoordinate) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - box: {center: [1e9, 1], size: [1, 1]}",
                          "    z: [0, 1]",
                          "    material: brown",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      4, "obstacles[0].box.center[0]", "must be within +-100000"));
}

// Regression (issue 14): polygon checking is quadratic and had no vertex limit (200,000
// vertices were still loading after 30 s), and 100,000 obstacles took 770 MB. Every bound is
// checked before the quadratic work, and names where it was crossed.
std::string circle_polygon(int vertices, double cx, double cy, double r) {
  std::string s = "[";
  for (int k = 0; k <= vertices; ++k) {
    const double a = 2.0 * 3.141592653589793 * (k % vertices) / vertices;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s[%.6f, %.6f]", k ? ", " : "", cx + r * std::cos(a),
                  cy + r * std::sin(a));
    s += buf;
  }
  return s + "]";
}

TEST(WorldRefusal, APolygonOfTooManyVerticesIsRefusedBeforeItIsChecked) {
  EXPECT_NO_THROW((void)parse_world(
      yaml({"format: tofpilot-world/1", "name: t",
            "obstacles:", "  - polygon: " + circle_polygon(2000, 5, 5, 3), "    z: [0, 1]",
            "    material: brown", "spawns:", "  - position: [0, 0]"}),
      kFile));
  EXPECT_TRUE(refused(yaml({"format: tofpilot-world/1", "name: t", "obstacles:",
                            "  - polygon: " + circle_polygon(2001, 5, 5, 3), "    z: [0, 1]",
                            "    material: brown", "spawns:", "  - position: [0, 0]"}),
                      4, "obstacles[0].polygon", "has 2001 vertices; a polygon has at most 2000"));
  // 20,000 vertices in one polygon: refused before the quadratic check (200,000 took more
  // than 30 s before; this many about 1 s).
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(refused(yaml({"format: tofpilot-world/1", "name: t", "obstacles:",
                            "  - polygon: " + circle_polygon(20000, 5, 5, 300), "    z: [0, 1]",
                            "    material: brown", "spawns:", "  - position: [0, 0]"}),
                      4, "obstacles[0].polygon", "a polygon has at most 2000"));
  RecordProperty("refusal_ms_20k_vertices",
                 std::to_string(std::chrono::duration<double, std::milli>(
                                    std::chrono::steady_clock::now() - start)
                                    .count()));
}

TEST(WorldRefusal, TooManyVerticesInAllAndTooManyObstacles) {
  std::vector<std::string> lines = {"format: tofpilot-world/1", "name: t", "obstacles:"};
  for (int i = 0; i < 51; ++i) {  // 51 x 2,000 = 102,000 > 100,000
    lines.push_back("  - polygon: " +
                    circle_polygon(2000, 10.0 + 7.0 * (i % 10), 10.0 + 7.0 * (i / 10), 3));
    lines.push_back("    z: [0, 1]");
    lines.push_back("    material: brown");
  }
  lines.push_back("spawns:");
  lines.push_back("  - position: [0, 0]");
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  EXPECT_TRUE(
      refused(text, 4 + 3 * 50, "obstacles[50].polygon", "more than 100000 vertices in all"));
  std::string many = "format: tofpilot-world/1\nname: t\nobstacles:\n";
  for (int i = 0; i < 10001; ++i) {
    many += "  - {box: {center: [" + std::to_string(5 + (i % 100) * 0.3) + ", " +
            std::to_string(5 + (i / 100) * 0.3) +
            "], size: [0.1, 0.1]}, z: [0, 1], material: brown}\n";
  }
  many += "spawns:\n  - position: [0, 0]\n";
  EXPECT_TRUE(refused(many, 4, "obstacles", "more than 10000 obstacles"));
}

TEST(WorldLoader, GridExpandsRowMajorXFastest) {
  const World w = parse_ok(yaml({
      "format: tofpilot-world/1",
      "name: t",
      "spawns:",
      "  - position: [-1, -1]",
      "    yaw_deg: 45",
      "  - grid: {origin: [1, 1], count: [3, 2], spacing_m: [1.0, 0.5]}",
      "    yaw_deg: 90",
  }));
  ASSERT_EQ(w.spawns.size(), 7u);
  EXPECT_EQ(w.spawns[0].position, (Vec2{-1, -1}));
  EXPECT_DOUBLE_EQ(w.spawns[0].yaw_deg, 45.0);
  const std::vector<Vec2> want{{1, 1}, {2, 1}, {3, 1}, {1, 1.5}, {2, 1.5}, {3, 1.5}};
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(w.spawns[i + 1].position.x, want[i].x, 1e-12) << i;
    EXPECT_NEAR(w.spawns[i + 1].position.y, want[i].y, 1e-12) << i;
    EXPECT_DOUBLE_EQ(w.spawns[i + 1].yaw_deg, 90.0);
    EXPECT_EQ(w.spawns[i + 1].source_line, 6);
  }
}

TEST(WorldLoader, SpawnUnderHighTableTopIsAllowed) {
  // The top starts at 0.72 m, above cruise height 0.6 + 0.1; its leg is 0.3 m away.
  const World w = parse_ok(yaml({
      "format: tofpilot-world/1",
      "name: t",
      "obstacles:",
      "  - {box: {center: [0, 0], size: [1.6, 0.8]}, z: [0.72, 0.75], material: brown}",
      "  - {cylinder: {center: [0.3, 0], radius: 0.02}, z: [0, 0.72], material: metal}",
      "spawns:",
      "  - position: [0, 0]",
  }));
  EXPECT_EQ(w.spawns.size(), 1u);
}

TEST(WorldLoader, SpawnJustOutsideClearanceIsAllowed) {
  const World w = parse_ok(yaml({
      "format: tofpilot-world/1",
      "name: t",
      "obstacles:",
      "  - {box: {center: [1, 0], size: [1, 1]}, z: [0, 1], material: brown}",
      "spawns:",
      "  - position: [0.39, 0]",  // 0.11 m from the face at x = 0.5
      "  - position: [0.39, 0.25]",
  }));
  EXPECT_EQ(w.spawns.size(), 2u);
}

TEST(WorldLoader, ExtentCoversEverything) {
  const World w = parse_ok(yaml({
      "format: tofpilot-world/1",
      "name: t",
      "obstacles:",
      "  - {cylinder: {center: [5, 0], radius: 0.5}, z: [0, 1], material: brown}",
      "people:",
      "  - {waypoints: [[0, -3], [0, -2]], radius_m: 0.2}",
      "spawns:",
      "  - position: [-2, 0]",
      "regions:",
      "  - {name: r, polygon: [[0, 1], [1, 1], [1, 4], [0, 1]]}",
  }));
  const Aabb e = w.extent();
  EXPECT_DOUBLE_EQ(e.min.x, -2.0);
  EXPECT_DOUBLE_EQ(e.max.x, 5.5);
  EXPECT_DOUBLE_EQ(e.min.y, -3.2);
  EXPECT_DOUBLE_EQ(e.max.y, 4.0);
  const Aabb empty = World{}.extent();
  EXPECT_EQ(empty.min, (Vec2{}));
  EXPECT_EQ(empty.max, (Vec2{}));
}

// --- refusals: one per rule, each at its line and field ---

TEST(WorldRefusal, YamlSyntaxError) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "spawns:",
                          "  - position: [0, 0",
                          "other: 1",
                      }),
                      5, "yaml", "end of sequence flow not found"));
}

TEST(WorldRefusal, EmptyDocument) { EXPECT_TRUE(refused("", 1, "format", "expected a map")); }

TEST(WorldRefusal, MissingFormat) {
  EXPECT_TRUE(refused(yaml({
                          "# a comment",
                          "name: t",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      2, "format", "required field is missing"));
}

TEST(WorldRefusal, WrongFormat) {
  EXPECT_TRUE(refused(yaml({
                          "name: t",
                          "format: tofpilot-world/2",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      2, "format", "must be tofpilot-world/1"));
}

TEST(WorldRefusal, MissingName) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      1, "name", "required field is missing"));
}

TEST(WorldRefusal, MissingSpawns) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                      }),
                      1, "spawns", "required field is missing"));
}

TEST(WorldRefusal, EmptySpawns) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "spawns: []",
                      }),
                      3, "spawns", "needs at least one spawn"));
}

TEST(WorldRefusal, MissingObstacleField) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - name: ok",
                          "    box: {center: [1, 1], size: [1, 1]}",
                          "    z: [0, 1]",
                          "    material: brown",
                          "  - name: no-z",
                          "    box: {center: [3, 1], size: [1, 1]}",
                          "    material: brown",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      8, "obstacles[1].z", "required field is missing"));
}

TEST(WorldRefusal, StringWhereNumberExpected) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - box: {center: [1, 1], size: [1, 1]}",
                          "    z: [0, high]",
                          "    material: brown",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      5, "obstacles[0].z[1]", "expected a number, got 'high'"));
}

TEST(WorldRefusal, QuotedNumberIsAString) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "floor_z_m: \"0.5\"",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      3, "floor_z_m", "expected a number, got the quoted string"));
}

TEST(WorldRefusal, ListWhereNumberExpected) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "run:",
                          "  vmax_mps: [1, 2]",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      4, "run.vmax_mps", "expected a number, got a list"));
}

TEST(WorldRefusal, NotABoolean) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "run:",
                          "  duration_s: 10",
                          "  steering: maybe",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      5, "run.steering", "expected true or false"));
}

TEST(WorldRefusal, PointNeedsTwoNumbers) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "spawns:",
                          "  - position: [0, 0, 1]",
                      }),
                      4, "spawns[0].position", "expected [x, y], got a list of 3"));
}

TEST(WorldRefusal, UnknownTopLevelKey) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacle:",
                          "  - {box: {center: [1, 1], size: [1, 1]}, z: [0, 1], material: brown}",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      3, "obstacle", "unknown key (allowed: format, name, description"));
}

TEST(WorldRefusal, UnknownObstacleKey) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - box: {center: [1, 1], size: [1, 1]}",
                          "    z: [0, 1]",
                          "    matrial: brown",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      6, "obstacles[0].matrial",
                      "unknown key (allowed: name, box, polygon, cylinder, wall, z, material)"));
}

TEST(WorldRefusal, UnknownNestedKey) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - box: {center: [1, 1], size: [1, 1], yaw: 30}",
                          "    z: [0, 1]",
                          "    material: brown",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      4, "obstacles[0].box.yaw", "allowed: center, size, yaw_deg"));
}

TEST(WorldRefusal, UnknownPersonSpawnAndRunKeys) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "people:",
                          "  - waypoints: [[1, 1], [2, 1]]",
                          "    speed: 2",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      5, "people[0].speed", "unknown key"));
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "spawns:",
                          "  - position: [0, 0]",
                          "    yaw: 90",
                      }),
                      5, "spawns[0].yaw", "allowed: position, grid, yaw_deg"));
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "run: {vmax: 2}",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      3, "run.vmax", "unknown key"));
}

TEST(WorldRefusal, DuplicateKey) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "floor_z_m: 0",
                          "spawns:",
                          "  - position: [0, 0]",
                          "floor_z_m: 0.2",
                      }),
                      6, "floor_z_m", "duplicate key (first given at line 3)"));
}

TEST(WorldRefusal, UnknownMaterial) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - box: {center: [1, 1], size: [1, 1]}",
                          "    z: [0, 1]",
                          "    material: wood",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      6, "obstacles[0].material",
                      "unknown material 'wood' (valid: white, brown, black, metal, glass)"));
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "floor_material: carpet",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      3, "floor_material", "unknown material 'carpet'"));
}

TEST(WorldRefusal, ObstacleWithoutShape) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - name: nothing",
                          "    z: [0, 1]",
                          "    material: brown",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      4, "obstacles[0]", "has no shape; give exactly one shape key"));
}

TEST(WorldRefusal, ObstacleWithTwoShapes) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - box: {center: [1, 1], size: [1, 1]}",
                          "    z: [0, 1]",
                          "    cylinder: {center: [1, 1], radius: 0.2}",
                          "    material: brown",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      6, "obstacles[0]", "has both 'box' and 'cylinder'"));
}

TEST(WorldRefusal, OpenPolygon) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - name: a",
                          "    polygon: [[1, 1], [2, 1], [2, 2], [1, 2]]",
                          "    z: [0, 1]",
                          "    material: brown",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      5, "obstacles[0].polygon", "polygon is not closed"));
}

TEST(WorldRefusal, OpenRegionPolygon) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "spawns:",
                          "  - position: [0, 0]",
                          "regions:",
                          "  - name: exit",
                          "    polygon: [[1, 1], [2, 1], [2, 2]]",
                      }),
                      7, "regions[0].polygon", "polygon is not closed"));
}

TEST(WorldRefusal, TooFewDistinctVertices) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - polygon: [[1, 1], [2, 1], [1, 1]]",
                          "    z: [0, 1]",
                          "    material: brown",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      4, "obstacles[0].polygon", "needs at least 3 distinct vertices, got 2"));
}

TEST(WorldRefusal, RepeatedVertex) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - z: [0, 1]",
                          "    material: brown",
                          "    polygon:",
                          "      - [1, 1]",
                          "      - [2, 1]",
                          "      - [2, 1]",
                          "      - [2, 2]",
                          "      - [1, 1]",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      9, "obstacles[0].polygon[2]", "repeats the previous vertex"));
}

TEST(WorldRefusal, SelfIntersectingPolygon) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - z: [0, 1]",
                          "    material: brown",
                          "    polygon: [[1, 1], [2, 2], [2, 1], [1, 2], [1, 1]]",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      6, "obstacles[0].polygon", "polygon intersects itself"));
}

TEST(WorldRefusal, ZeroAreaPolygon) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "spawns:",
                          "  - position: [0, 0]",
                          "regions:",
                          "  - name: line",
                          "    polygon: [[1, 1], [2, 1], [3, 1], [1, 1]]",
                      }),
                      7, "regions[0].polygon", "zero area"));
}

TEST(WorldRefusal, NonPositiveBoxSize) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - z: [0, 1]",
                          "    material: brown",
                          "    box: {center: [1, 1], size: [0, 1]}",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      6, "obstacles[0].box.size", "both sides must be positive"));
}

TEST(WorldRefusal, NonPositiveCylinderRadius) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - z: [0, 1]",
                          "    material: metal",
                          "    cylinder: {center: [1, 1], radius: -0.01}",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      6, "obstacles[0].cylinder.radius", "must be positive, got -0.01"));
}

TEST(WorldRefusal, NonPositiveWallThickness) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - z: [0, 1]",
                          "    material: white",
                          "    wall:",
                          "      from: [1, 1]",
                          "      to: [3, 1]",
                          "      thickness: 0",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      9, "obstacles[0].wall.thickness", "must be positive, got 0"));
}

TEST(WorldRefusal, ZeroLengthWall) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - z: [0, 1]",
                          "    material: white",
                          "    wall: {from: [1, 1], to: [1, 1], thickness: 0.1}",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      6, "obstacles[0].wall", "from and to are the same point"));
}

TEST(WorldRefusal, NonPositivePersonSpeedAndSize) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "people:",
                          "  - waypoints: [[1, 1], [2, 1]]",
                          "    speed_mps: 0",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      5, "people[0].speed_mps", "must be positive, got 0"));
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "people:",
                          "  - waypoints: [[1, 1], [2, 1]]",
                          "    radius_m: -0.2",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      5, "people[0].radius_m", "must be positive"));
}

TEST(WorldRefusal, NonPositiveRunValues) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "run:",
                          "  duration_s: 0",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      4, "run.duration_s", "must be positive"));
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "run:",
                          "  spawn_jitter_m: -0.1",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      4, "run.spawn_jitter_m", "must not be negative"));
}

TEST(WorldRefusal, ZMinNotBelowZMax) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - box: {center: [1, 1], size: [1, 1]}",
                          "    material: brown",
                          "    z: [1.3, 1.3]",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      6, "obstacles[0].z", "z_min (1.3) must be below z_max (1.3)"));
}

TEST(WorldRefusal, CeilingNotAboveFloor) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "floor_z_m: 0.5",
                          "ceiling_z_m: 0.5",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      4, "ceiling_z_m", "must be above floor_z_m (0.5)"));
}

TEST(WorldRefusal, CruiseHeightReachesCeiling) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "ceiling_z_m: 1.0",
                          "run:",
                          "  cruise_height_m: 1.0",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      5, "run.cruise_height_m", "reaches the ceiling"));
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "ceiling_z_m: 0.5",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      3, "ceiling_z_m", "reaches the ceiling"));
}

TEST(WorldRefusal, NonFiniteNumber) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "spawns:",
                          "  - position: [.inf, 0]",
                      }),
                      4, "spawns[0].position[0]", "must be a finite number"));
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - box: {center: [1, 1], size: [1, 1], yaw_deg: .nan}",
                          "    z: [0, 1]",
                          "    material: brown",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      4, "obstacles[0].box.yaw_deg", "must be a finite number"));
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "run:",
                          "  duration_s: 1e999",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      4, "run.duration_s", "must be a finite number, got '1e999'"));
}

TEST(WorldRefusal, SpawnInsideObstacle) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - name: crate",
                          "    box: {center: [1, 1], size: [1, 1]}",
                          "    z: [0, 0.6]",
                          "    material: brown",
                          "spawns:",
                          "  - position: [-2, 0]",
                          "  - position: [1.2, 1.1]",
                      }),
                      10, "spawns[1].position",
                      "is inside obstacle 'crate' (obstacles[0], line 4)"));
}

TEST(WorldRefusal, SpawnTooCloseToObstacle) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - {name: leg, cylinder: {center: [1, 0], radius: 0.02}, z: [0, 0.7],"
                          " material: metal}",
                          "spawns:",
                          "  - position: [0.9, 0]",
                      }),
                      6, "spawns[0].position", "is 0.08 m from obstacle 'leg'"));
}

TEST(WorldRefusal, GridSpawnInsideObstacleNamesTheCell) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - {name: pillar, cylinder: {center: [2, 1], radius: 0.3}, z: [0, 5],"
                          " material: brown}",
                          "spawns:",
                          "  - grid: {origin: [0, 0], count: [3, 3], spacing_m: [1, 1]}",
                      }),
                      6, "spawns[0].grid", "spawn 5 cell (2, 1) at (2, 1) is inside"));
}

TEST(WorldRefusal, SpawnsTooClose) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "spawns:",
                          "  - position: [0, 0]",
                          "  - position: [3, 0]",
                          "  - position: [0.2, 0.1]",
                      }),
                      6, "spawns[2].position", "m from spawn 0 (spawns[0].position, line 4)"));
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "spawns:",
                          "  - grid: {origin: [0, 0], count: [2, 1], spacing_m: [0.2, 1]}",
                      }),
                      4, "spawns[0].grid", "spawns need 0.25 m between them"));
}

TEST(WorldRefusal, SpawnNeedsPositionOrGrid) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "spawns:",
                          "  - yaw_deg: 90",
                      }),
                      4, "spawns[0]", "needs 'position' or 'grid'"));
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "spawns:",
                          "  - grid: {origin: [0, 0], count: [2, 0.5], spacing_m: [1, 1]}",
                      }),
                      4, "spawns[0].grid.count[1]", "expected an integer"));
}

TEST(WorldRefusal, TooFewWaypoints) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "people:",
                          "  - name: stander",
                          "    waypoints: [[1, 1]]",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      5, "people[0].waypoints", "needs at least 2 waypoints, got 1"));
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "people:",
                          "  - name: nobody",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      4, "people[0].waypoints", "required field is missing"));
}

TEST(WorldRefusal, TriggeredPersonCannotLoop) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "people:",
                          "  - waypoints: [[1, 1], [2, 1]]",
                          "    loop: true",
                          "    trigger_distance_m: 1.5",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      5, "people[0].loop", "a triggered person walks once"));
}

TEST(WorldRefusal, DuplicateObstacleName) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles:",
                          "  - {name: board, box: {center: [1, 1], size: [1, 1]}, z: [0, 1],"
                          " material: brown}",
                          "  - {box: {center: [3, 1], size: [1, 1]}, z: [0, 1], material: brown}",
                          "  - name: board",
                          "    box: {center: [5, 1], size: [1, 1]}",
                          "    z: [0, 1]",
                          "    material: brown",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      6, "obstacles[2].name",
                      "duplicate name 'board' (also obstacles[0] at line 4)"));
}

TEST(WorldRefusal, DuplicateRegionName) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "spawns:",
                          "  - position: [0, 0]",
                          "regions:",
                          "  - {name: exit, polygon: [[1, 1], [2, 1], [2, 2], [1, 1]]}",
                          "  - {name: exit, polygon: [[3, 1], [4, 1], [4, 2], [3, 1]]}",
                      }),
                      7, "regions[1].name", "duplicate name 'exit' (also regions[0] at line 6)"));
}

TEST(WorldRefusal, RegionNeedsName) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "spawns:",
                          "  - position: [0, 0]",
                          "regions:",
                          "  - polygon: [[1, 1], [2, 1], [2, 2], [1, 1]]",
                      }),
                      6, "regions[0].name", "required field is missing"));
}

TEST(WorldRefusal, ListExpected) {
  EXPECT_TRUE(refused(yaml({
                          "format: tofpilot-world/1",
                          "name: t",
                          "obstacles: {box: {center: [1, 1], size: [1, 1]}}",
                          "spawns:",
                          "  - position: [0, 0]",
                      }),
                      3, "obstacles", "expected a list, got a map"));
}

// --- files and bundled worlds ---

class TempDir {
 public:
  TempDir() : path_(std::filesystem::path(testing::TempDir()) / "tofpilot_world_loader_test") {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] std::string write(const std::string& name, const std::string& text) const {
    const std::filesystem::path p = path_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  [[nodiscard]] std::string path() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

// Sets TOFPILOT_SIM_WORLDS_DIR for one scope.
class ScopedWorldsDir {
 public:
  explicit ScopedWorldsDir(const std::string& dir) {
    if (const char* old = std::getenv(kVar)) old_ = old;
    setenv(kVar, dir.c_str(), 1);
  }
  ~ScopedWorldsDir() {
    if (old_) {
      setenv(kVar, old_->c_str(), 1);
    } else {
      unsetenv(kVar);
    }
  }
  ScopedWorldsDir(const ScopedWorldsDir&) = delete;
  ScopedWorldsDir& operator=(const ScopedWorldsDir&) = delete;

 private:
  static constexpr const char* kVar = "TOFPILOT_SIM_WORLDS_DIR";
  std::optional<std::string> old_;
};

TEST(WorldFiles, ErrorsNameTheFilePath) {
  const TempDir dir;
  const std::string path = dir.write("bad.yaml", yaml({
                                                     "format: tofpilot-world/1",
                                                     "name: bad",
                                                     "spawns:",
                                                     "  - position: [0, zero]",
                                                 }));
  try {
    (void)load_world_file(path);
    FAIL() << "accepted";
  } catch (const WorldError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), 4);
    EXPECT_EQ(e.field(), "spawns[0].position[1]");
    EXPECT_EQ(std::string(e.what()).rfind(path + ":4: spawns[0].position[1]: ", 0), 0u);
  }
}

TEST(WorldFiles, MissingFileIsAWorldError) {
  const std::string path = "/nonexistent/tofpilot/world.yaml";
  try {
    (void)load_world_file(path);
    FAIL() << "accepted";
  } catch (const WorldError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
  }
}

TEST(WorldFiles, LoadWorldTakesAPath) {
  const TempDir dir;
  const std::string path = dir.write("mine.yaml", yaml({
                                                      "format: tofpilot-world/1",
                                                      "name: mine",
                                                      "spawns:",
                                                      "  - position: [0, 0]",
                                                  }));
  const World w = load_world(path);
  EXPECT_EQ(w.name, "mine");
  EXPECT_EQ(w.source, path);
}

TEST(WorldFiles, EnvironmentOverridesBundledDir) {
  const TempDir dir;
  (void)dir.write(
      "b.yaml", yaml({"format: tofpilot-world/1", "name: bee", "spawns:", "  - position: [0, 0]"}));
  (void)dir.write(
      "a.yaml", yaml({"format: tofpilot-world/1", "name: ay", "spawns:", "  - position: [0, 0]"}));
  (void)dir.write("notes.txt", "not a world\n");
  const ScopedWorldsDir scoped(dir.path());
  EXPECT_EQ(bundled_worlds_dir(), dir.path());
  EXPECT_EQ(bundled_world_names(), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(load_world("b").name, "bee");
  try {
    (void)load_world("c");
    FAIL() << "accepted";
  } catch (const WorldError& e) {
    EXPECT_EQ(e.file(), "c");
    EXPECT_NE(std::string(e.what()).find("(bundled: a, b)"), std::string::npos) << e.what();
  }
}

TEST(BundledWorlds, AllArePresentAndLoad) {
  const std::vector<std::string> names = bundled_world_names();
  EXPECT_EQ(names, (std::vector<std::string>{"hall", "maze", "office", "person", "pipe-55",
                                             "pipe-65", "pipe-75", "wall"}));
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    World w;
    ASSERT_NO_THROW(w = load_world(name));
    EXPECT_EQ(w.name, name);
    EXPECT_FALSE(w.description.empty());
    EXPECT_EQ(w.source, bundled_worlds_dir() + "/" + name + ".yaml");
    EXPECT_FALSE(w.spawns.empty());
    // Stricter than the loader: every take-off is at least 0.3 m clear.
    EXPECT_GE(min_spawn_clearance(w), 0.3);
  }
}

// The complete example in docs/world-format.md loads and has the counts the page states.
TEST(WorldDocs, CompleteExampleLoads) {
  const std::filesystem::path doc =
      std::filesystem::path(bundled_worlds_dir()) / ".." / ".." / "docs" / "world-format.md";
  std::ifstream in(doc);
  if (!in) GTEST_SKIP() << "no " << doc;
  std::string line, text;
  bool in_section = false, in_block = false;
  while (std::getline(in, line)) {
    if (line.rfind("## A complete example", 0) == 0) in_section = true;
    if (!in_section) continue;
    if (!in_block && line == "```yaml") {
      in_block = true;
    } else if (in_block && line == "```") {
      break;
    } else if (in_block) {
      text += line + "\n";
    }
  }
  ASSERT_FALSE(text.empty());
  const World w = parse_ok(text);
  EXPECT_EQ(w.name, "example");
  EXPECT_EQ(w.obstacles.size(), 9u);
  EXPECT_EQ(w.people.size(), 2u);
  ASSERT_EQ(w.spawns.size(), 5u);
  EXPECT_EQ(w.spawns[0].position, (Vec2{0.5, 3.0}));
  EXPECT_EQ(w.spawns[2].position, (Vec2{1.5, 2.0}));
  EXPECT_EQ(w.spawns[3].position, (Vec2{1.0, 2.5}));
  EXPECT_EQ(w.regions.size(), 1u);
}

TEST(BundledWorlds, UnknownNameListsTheBundledOnes) {
  try {
    (void)load_world("mase");
    FAIL() << "accepted";
  } catch (const WorldError& e) {
    EXPECT_NE(std::string(e.what()).find("hall, maze, office, person, pipe-55, pipe-65, pipe-75, "
                                         "wall"),
              std::string::npos)
        << e.what();
  }
}

TEST(BundledWorlds, Wall) {
  const World w = load_world("wall");
  ASSERT_EQ(w.obstacles.size(), 1u);
  const Obstacle& board = w.obstacles[0];
  EXPECT_EQ(board.name, "board");
  EXPECT_EQ(board.material, Material::kBrown);
  const Aabb b = bounds_of(board.polygon);
  EXPECT_NEAR(b.min.x, 3.5, 1e-9);  // near face 3.5 m ahead of the spawn
  EXPECT_NEAR(b.max.y - b.min.y, 1.2, 1e-9);
  EXPECT_NEAR(b.min.y + b.max.y, 0.0, 1e-9);
  EXPECT_LE(b.max.x - b.min.x, 0.1);
  EXPECT_DOUBLE_EQ(board.z_min_m, 0.0);
  EXPECT_DOUBLE_EQ(board.z_max_m, 1.3);
  ASSERT_EQ(w.spawns.size(), 1u);
  EXPECT_EQ(w.spawns[0].position, (Vec2{0, 0}));
  EXPECT_EQ(w.spawns[0].yaw_deg, 0.0);
  EXPECT_FALSE(w.ceiling_z_m.has_value());
  EXPECT_FALSE(w.run.steering);
  EXPECT_DOUBLE_EQ(w.run.duration_s, 20.0);
  EXPECT_DOUBLE_EQ(w.run.vmax_mps, 1.0);
  EXPECT_DOUBLE_EQ(w.run.cruise_height_m, 0.6);
}

class PipeWorld : public testing::TestWithParam<int> {};

TEST_P(PipeWorld, InnerWidthLengthAndExit) {
  const int width_cm = GetParam();
  const World w = load_world("pipe-" + std::to_string(width_cm));
  ASSERT_EQ(w.obstacles.size(), 3u);  // two side walls and the roof
  const Aabb left = bounds_of(w.obstacles[0].polygon);
  const Aabb right = bounds_of(w.obstacles[1].polygon);
  EXPECT_NEAR(left.min.y - right.max.y, width_cm / 100.0, 1e-9);
  EXPECT_NEAR(left.min.y + right.max.y, 0.0, 1e-9);  // centred on the flight line
  for (const Obstacle& o : w.obstacles) {
    const Aabb b = bounds_of(o.polygon);
    EXPECT_NEAR(b.min.x, 1.0, 1e-9);
    EXPECT_NEAR(b.max.x - b.min.x, 4.0, 1e-9);
    EXPECT_EQ(o.material, Material::kBrown);
  }
  EXPECT_DOUBLE_EQ(w.obstacles[0].z_max_m - w.obstacles[0].z_min_m, 1.2);
  EXPECT_DOUBLE_EQ(w.obstacles[1].z_max_m - w.obstacles[1].z_min_m, 1.2);
  // The roof lies on the walls and covers the pipe from wall to wall.
  const Obstacle& roof = w.obstacles[2];
  EXPECT_DOUBLE_EQ(roof.z_min_m, 1.2);
  const Aabb top = bounds_of(roof.polygon);
  EXPECT_LE(top.min.y, right.min.y + 1e-9);
  EXPECT_GE(top.max.y, left.max.y - 1e-9);
  ASSERT_EQ(w.spawns.size(), 1u);
  EXPECT_EQ(w.spawns[0].position, (Vec2{0, 0}));  // 1 m before the entrance
  EXPECT_EQ(w.spawns[0].yaw_deg, 0.0);
  const Region* exit = w.find_region("exit");
  ASSERT_NE(exit, nullptr);
  const Aabb e = bounds_of(exit->polygon);
  EXPECT_NEAR(e.min.x, 5.2, 1e-9);
  EXPECT_NEAR(e.max.x - e.min.x, 1.0, 1e-9);
  EXPECT_NEAR(e.max.y - e.min.y, 2.0, 1e-9);
  // `inside` spans the pipe's inner width exactly: reaching it means the drone entered.
  const Region* inside = w.find_region("inside");
  ASSERT_NE(inside, nullptr);
  const Aabb in = bounds_of(inside->polygon);
  EXPECT_NEAR(in.max.y - in.min.y, GetParam() / 100.0, 1e-9);
  EXPECT_GT(in.min.x, 1.0);
  EXPECT_LT(in.max.x, 5.0);
  EXPECT_DOUBLE_EQ(w.run.duration_s, 40.0);
  EXPECT_DOUBLE_EQ(w.run.vmax_mps, 1.0);
  EXPECT_GT(w.run.spawn_yaw_jitter_deg, 0.0);  // hand-placed take-off
}

INSTANTIATE_TEST_SUITE_P(Widths, PipeWorld, testing::Values(55, 65, 75));

TEST(BundledWorlds, Person) {
  const World w = load_world("person");
  EXPECT_TRUE(w.obstacles.empty());
  ASSERT_EQ(w.people.size(), 1u);
  const Person& p = w.people[0];
  EXPECT_DOUBLE_EQ(p.radius_m, 0.22);
  EXPECT_DOUBLE_EQ(p.height_m, 1.75);
  EXPECT_DOUBLE_EQ(p.speed_mps, 2.0);
  EXPECT_EQ(p.material, Material::kBrown);
  ASSERT_EQ(p.waypoints.size(), 2u);
  // Waits outside the 45 deg field of view until the drone is close, then jumps in.
  EXPECT_EQ(p.waypoints[0], (Vec2{6.0, 0.9}));
  EXPECT_EQ(p.waypoints[1], (Vec2{6.0, 0.0}));
  ASSERT_TRUE(p.trigger_distance_m.has_value());
  EXPECT_DOUBLE_EQ(*p.trigger_distance_m, 1.8);
  EXPECT_FALSE(p.loop);
  ASSERT_EQ(w.spawns.size(), 1u);
  EXPECT_EQ(w.spawns[0].position, (Vec2{0, 0}));
  EXPECT_FALSE(w.run.steering);  // braking only, as in the static braking test
  EXPECT_DOUBLE_EQ(w.run.duration_s, 20.0);
  EXPECT_GE(w.extent().max.x, 12.0);
}

TEST(BundledWorlds, Maze) {
  const World w = load_world("maze");
  std::vector<const Obstacle*> cardboard;
  int walls = 0;
  for (const Obstacle& o : w.obstacles) {
    if (o.material == Material::kBrown) {
      cardboard.push_back(&o);
      EXPECT_GE(o.z_max_m - o.z_min_m, 0.6 - 1e-9) << o.name;
      EXPECT_LE(o.z_max_m - o.z_min_m, 0.8 + 1e-9) << o.name;
    } else {
      EXPECT_EQ(o.material, Material::kWhite) << o.name;
      EXPECT_DOUBLE_EQ(o.z_max_m, 2.0) << o.name;
      ++walls;
    }
  }
  EXPECT_EQ(walls, 4);
  EXPECT_GE(cardboard.size(), 6u);
  EXPECT_LE(cardboard.size(), 10u);
  // Passages: any two cardboard obstacles, and each and the room's inner faces, either touch
  // or leave at least 1 m.
  const Region* room = w.find_region("room");
  ASSERT_NE(room, nullptr);
  const Aabb r = bounds_of(room->polygon);
  EXPECT_NEAR(r.max.x - r.min.x, 6.0, 1e-9);
  EXPECT_NEAR(r.max.y - r.min.y, 5.0, 1e-9);
  for (std::size_t i = 0; i < cardboard.size(); ++i) {
    for (std::size_t j = i + 1; j < cardboard.size(); ++j) {
      const double d = footprint_distance(*cardboard[i], *cardboard[j]);
      EXPECT_TRUE(d < 1e-9 || d >= 1.0) << cardboard[i]->name << " - " << cardboard[j]->name;
    }
    const Aabb b = bounds_of(cardboard[i]->polygon);
    for (const double gap :
         {b.min.x - r.min.x, r.max.x - b.max.x, b.min.y - r.min.y, r.max.y - b.max.y}) {
      EXPECT_TRUE(gap < 1e-9 || gap >= 1.0) << cardboard[i]->name << " gap " << gap;
    }
  }
  EXPECT_GE(w.spawns.size(), 4u);
  for (const Spawn& s : w.spawns) EXPECT_TRUE(point_in_polygon(s.position, room->polygon));
  EXPECT_DOUBLE_EQ(w.run.vmax_mps, 1.0);
  EXPECT_DOUBLE_EQ(w.run.cruise_height_m, 0.5);
  EXPECT_DOUBLE_EQ(w.run.duration_s, 480.0);
  EXPECT_DOUBLE_EQ(w.run.spawn_jitter_m, 0.1);
  EXPECT_DOUBLE_EQ(w.run.spawn_yaw_jitter_deg, 180.0);
}

TEST(BundledWorlds, Office) {
  const World w = load_world("office");
  ASSERT_TRUE(w.ceiling_z_m.has_value());
  EXPECT_DOUBLE_EQ(*w.ceiling_z_m, 2.6);
  int tables = 0, table_legs = 0, seats = 0, backs = 0, glass = 0;
  bool rack_pole = false;
  std::vector<const Obstacle*> tops;
  for (const Obstacle& o : w.obstacles) {
    if (o.z_min_m == 0.72 && o.z_max_m == 0.75 && o.material == Material::kBrown) {
      ++tables;
      tops.push_back(&o);
    }
    if (o.kind == Obstacle::Kind::kCylinder && o.material == Material::kMetal &&
        o.radius_m == 0.02 && o.z_max_m == 0.72) {
      ++table_legs;
    }
    if (o.z_min_m == 0.42 && o.z_max_m == 0.48) ++seats;
    if (o.z_min_m == 0.48 && o.z_max_m == 0.9) ++backs;
    if (o.material == Material::kGlass) ++glass;
    if (o.material == Material::kMetal && o.z_max_m >= 1.7) rack_pole = true;
  }
  EXPECT_EQ(tables, 7);
  EXPECT_EQ(table_legs, 28);
  EXPECT_GE(seats, 12);
  EXPECT_EQ(backs, seats);
  EXPECT_GE(glass, 1);
  EXPECT_TRUE(rack_pole);
  EXPECT_NE(find_obstacle(w, "projector-cabinet"), nullptr);
  const Region* room = w.find_region("room");
  ASSERT_NE(room, nullptr);
  const Aabb r = bounds_of(room->polygon);
  EXPECT_NEAR(r.max.x - r.min.x, 11.0, 1e-9);
  EXPECT_NEAR(r.max.y - r.min.y, 6.0, 1e-9);
  // Table blocks are 1.4 m apart along x.
  for (std::size_t i = 0; i < tops.size(); ++i) {
    for (std::size_t j = i + 1; j < tops.size(); ++j) {
      const double d = footprint_distance(*tops[i], *tops[j]);
      EXPECT_TRUE(d < 1e-9 || d >= 1.0) << tops[i]->name << " - " << tops[j]->name;
    }
  }
  // People pass through now and then (loops with a pause outside the room); inside the room
  // their paths are clear of everything below their height (they come in through the doors).
  ASSERT_GE(w.people.size(), 1u);
  ASSERT_LE(w.people.size(), 2u);
  for (const Person& p : w.people) {
    EXPECT_TRUE(p.loop) << p.name;
    EXPECT_GT(p.start_delay_s, 0.0) << p.name;
    EXPECT_GT(p.dwell_s, 60.0) << p.name;
    EXPECT_FALSE(point_in_polygon(p.waypoints[0], room->polygon)) << p.name << " waits outside";
    std::vector<Vec2> path = p.waypoints;
    path.push_back(p.waypoints.front());  // the loop walks back to the start
    for (std::size_t k = 0; k + 1 < path.size(); ++k) {
      const Vec2 a = path[k], b = path[k + 1];
      for (int step = 0; step <= 100; ++step) {
        const Vec2 at = a + (b - a) * (step / 100.0);
        const bool well_inside = at.x > r.min.x + p.radius_m && at.x < r.max.x - p.radius_m &&
                                 at.y > r.min.y + p.radius_m && at.y < r.max.y - p.radius_m;
        if (!well_inside) continue;
        for (const Obstacle& o : w.obstacles) {
          if (o.z_min_m >= p.height_m) continue;
          EXPECT_GT(clearance(at, o), p.radius_m) << p.name << " hits " << o.name;
        }
      }
    }
  }
  EXPECT_GE(w.spawns.size(), 6u);
  for (const Spawn& s : w.spawns) EXPECT_TRUE(point_in_polygon(s.position, room->polygon));
  EXPECT_DOUBLE_EQ(w.run.vmax_mps, 1.0);
  EXPECT_DOUBLE_EQ(w.run.cruise_height_m, 0.4);  // the paper's
  EXPECT_DOUBLE_EQ(w.run.duration_s, 480.0);
  EXPECT_DOUBLE_EQ(w.run.spawn_jitter_m, 0.15);
  EXPECT_DOUBLE_EQ(w.run.spawn_yaw_jitter_deg, 180.0);
}

TEST(BundledWorlds, Hall) {
  const World w = load_world("hall");
  EXPECT_GE(w.spawns.size(), 100u);
  ASSERT_TRUE(w.ceiling_z_m.has_value());
  EXPECT_DOUBLE_EQ(*w.ceiling_z_m, 5.0);
  int walls = 0, others = 0;
  for (const Obstacle& o : w.obstacles) {
    if (o.material == Material::kWhite) {
      ++walls;
      EXPECT_DOUBLE_EQ(o.z_max_m, 4.0);
    } else {
      ++others;
      EXPECT_EQ(o.material, Material::kBrown);
    }
  }
  EXPECT_EQ(walls, 4);
  EXPECT_GE(others, 30);
  EXPECT_LE(others, 50);
  const Aabb e = w.extent();
  EXPECT_GE(e.max.x - e.min.x, 40.0);
  EXPECT_GE(e.max.y - e.min.y, 40.0);
  EXPECT_GE(min_spawn_clearance(w), 0.8);
  EXPECT_DOUBLE_EQ(w.run.duration_s, 120.0);
  EXPECT_DOUBLE_EQ(w.run.vmax_mps, 1.0);
}

}  // namespace
}  // namespace tofpilot::world

// SPDX-License-Identifier: Apache-2.0
// Reads the YAML world format (docs/world-format.md) into a World. Anything ambiguous is refused
// with "<file>:<line>: <field>: <problem>", so a typo never silently changes an experiment.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <limits>
#include <map>
#include <numeric>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "tofpilot/host/format.hpp"
#include "tofpilot/world/room_generator.hpp"
#include "tofpilot/world/world.hpp"

#ifndef TOFPILOT_SIM_WORLDS_DIR
#define TOFPILOT_SIM_WORLDS_DIR "world/worlds"
#endif

namespace tofpilot::world {

std::string_view to_string(Material m) noexcept {
  switch (m) {
    case Material::kWhite: return "white";
    case Material::kBrown: return "brown";
    case Material::kBlack: return "black";
    case Material::kMetal: return "metal";
    case Material::kGlass: return "glass";
  }
  return "unknown";
}

std::optional<Material> parse_material(std::string_view name) noexcept {
  for (std::uint8_t i = 0; i < kMaterialCount; ++i) {
    const auto m = static_cast<Material>(i);
    if (to_string(m) == name) return m;
  }
  return std::nullopt;
}

const Region* World::find_region(std::string_view region_name) const noexcept {
  for (const Region& r : regions) {
    if (r.name == region_name) return &r;
  }
  return nullptr;
}

Aabb World::extent() const noexcept {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Aabb box{{kInf, kInf}, {-kInf, -kInf}};
  const auto add = [&box](Vec2 p, double pad) {
    box.min.x = std::min(box.min.x, p.x - pad);
    box.min.y = std::min(box.min.y, p.y - pad);
    box.max.x = std::max(box.max.x, p.x + pad);
    box.max.y = std::max(box.max.y, p.y + pad);
  };
  for (const Obstacle& o : obstacles) {
    if (o.kind == Obstacle::Kind::kCylinder) {
      add(o.center, o.radius_m);
    } else {
      for (const Vec2 p : o.polygon) add(p, 0.0);
    }
  }
  for (const Spawn& s : spawns) add(s.position, 0.0);
  for (const Region& r : regions) {
    for (const Vec2 p : r.polygon) add(p, 0.0);
  }
  // Padded by the radius so a person at the end of a path is not clipped in plots.
  for (const Person& p : people) {
    for (const Vec2 w : p.waypoints) add(w, p.radius_m);
  }
  if (box.min.x > box.max.x) return Aabb{};
  return box;
}

WorldError::WorldError(std::string file, int line, std::string field, const std::string& problem)
    : Error(file + ":" + std::to_string(line) + ": " + field + ": " + problem),
      file_(std::move(file)),
      line_(line),
      field_(std::move(field)) {}

namespace {

using Keys = std::span<const std::string_view>;

constexpr std::string_view kFormatId = "tofpilot-world/1";
// A spawn whose centre is this close to (or inside) a footprint would take off in a collision.
constexpr double kSpawnClearanceM = 0.10;
// Obstacles starting this far above cruise height are overflown at take-off (table tops).
constexpr double kSpawnHeadroomM = 0.1;
// Two drones closer than this would touch at take-off (Crazyflie: 92 mm motor to motor).
constexpr double kMinSpawnSpacingM = 0.25;
// Bounds on what a world may hold, so that loading one is bounded in time and memory
// (docs/world-format.md#limits, measured there): the spawn checks are pairwise and against
// every vertex, a polygon's self-intersection check is quadratic in its vertices, and the YAML
// parser takes about 100 bytes of memory per byte of file.
constexpr std::size_t kMaxSpawns = 1000;  // as many drones as `--drones` allows
constexpr std::size_t kMaxObstacles = 10000;
constexpr std::size_t kMaxPeople = 1000;
constexpr std::size_t kMaxPolygonVertices = 2000;
constexpr std::size_t kMaxWorldVertices = 100000;   // every obstacle and region outline together
constexpr std::uintmax_t kMaxFileBytes = 2u << 20;  // 2 MiB
constexpr double kMinAreaM2 = 1e-9;

constexpr std::string_view kTopKeys[] = {
    "format",           "name", "description", "floor_z_m", "ceiling_z_m", "floor_material",
    "ceiling_material", "run",  "obstacles",   "people",    "spawns",      "regions"};
constexpr std::string_view kRunKeys[] = {"vmax_mps",   "steering",       "cruise_height_m",
                                         "duration_s", "spawn_jitter_m", "spawn_yaw_jitter_deg",
                                         "positioning"};
constexpr std::string_view kShapeKeys[] = {"box", "polygon", "cylinder", "wall"};
constexpr double kMaxMagnitude = 100000.0;  // any number in a world file (m, s, deg, ...)
constexpr std::string_view kObstacleKeys[] = {"name", "box", "polygon", "cylinder",
                                              "wall", "z",   "material"};
constexpr std::string_view kBoxKeys[] = {"center", "size", "yaw_deg"};
constexpr std::string_view kCylinderKeys[] = {"center", "radius"};
constexpr std::string_view kWallKeys[] = {"from", "to", "thickness"};
constexpr std::string_view kPersonKeys[] = {
    "name", "radius_m",      "height_m",           "speed_mps", "material",        "waypoints",
    "loop", "start_delay_s", "trigger_distance_m", "dwell_s",   "yield_distance_m"};
constexpr std::string_view kSpawnKeys[] = {"position", "grid", "yaw_deg"};
constexpr std::string_view kGridKeys[] = {"origin", "count", "spacing_m"};
constexpr std::string_view kRegionKeys[] = {"name", "polygon"};

bool is_shape_key(std::string_view key) {
  return std::find(std::begin(kShapeKeys), std::end(kShapeKeys), key) != std::end(kShapeKeys);
}

std::string join(Keys names) {
  std::string out;
  for (const std::string_view n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

std::string num(double v) { return host::shortest(v); }

// Distances in messages, to the millimetre.
std::string mm(double v) { return num(std::round(v * 1000.0) / 1000.0); }

std::string point(Vec2 p) { return "(" + num(p.x) + ", " + num(p.y) + ")"; }

std::string material_names() {
  std::string out;
  for (std::uint8_t i = 0; i < kMaterialCount; ++i) {
    if (i > 0) out += ", ";
    out += to_string(static_cast<Material>(i));
  }
  return out;
}

// "a list", "the string 'abc'": what a value turned out to be, for type errors.
std::string describe(const YAML::Node& n) {
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  if (n.IsScalar()) {
    return n.Tag() == "!" ? "the quoted string \"" + n.Scalar() + "\"" : "'" + n.Scalar() + "'";
  }
  return "nothing";
}

// A YAML value with the field path and 1-based line that name it in errors.
struct Field {
  YAML::Node node;
  std::string path;
  int line = 0;
};

struct MapEntry {
  std::string key;
  int key_line = 0;
  Field field;
};

struct Map {
  Field self;
  std::vector<MapEntry> entries;

  [[nodiscard]] const MapEntry* find(std::string_view key) const {
    for (const MapEntry& e : entries) {
      if (e.key == key) return &e;
    }
    return nullptr;
  }
  [[nodiscard]] std::optional<Field> get(std::string_view key) const {
    const MapEntry* e = find(key);
    if (e == nullptr) return std::nullopt;
    return e->field;
  }
};

std::string child_path(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : parent + "." + std::string(key);
}

std::string item_path(const std::string& parent, std::size_t i) {
  return parent + "[" + std::to_string(i) + "]";
}

int line_of(const YAML::Node& n, int fallback) {
  const YAML::Mark m = n.Mark();
  return m.is_null() ? fallback : m.line + 1;
}

// Where each spawn came from, for messages about it.
struct SpawnOrigin {
  std::string field;
  std::string label;  // "" for a single position, "cell (i, j) " for a grid
};

class Parser {
 public:
  explicit Parser(std::string source) : source_(std::move(source)) {}

  World parse(std::string_view text) {
    YAML::Node root;
    try {
      root = YAML::Load(std::string(text));
    } catch (const YAML::Exception& e) {
      fail(e.mark.is_null() ? 1 : e.mark.line + 1, "yaml", e.msg);
    }
    if (!root.IsMap()) {
      fail(line_of(root, 1), "format",
           "expected a map starting with 'format: " + std::string(kFormatId) + "', got " +
               describe(root));
    }
    const Map top = map_of(Field{root, "", line_of(root, 1)});
    // The format comes first, so a file that is not a world is named as such.
    const Field format = require(top, "format");
    if (string_of(format) != kFormatId) {
      fail(format, "must be " + std::string(kFormatId) + ", got " + describe(format.node));
    }
    check_keys(top, kTopKeys);

    World w;
    w.source = source_;
    w.name = string_of(require(top, "name"));
    if (auto f = top.get("description")) w.description = string_of(*f, /*allow_empty=*/true);
    if (auto f = top.get("floor_z_m")) w.floor_z_m = number(*f);
    std::optional<Field> ceiling = top.get("ceiling_z_m");
    if (ceiling) {
      w.ceiling_z_m = number(*ceiling);
      if (*w.ceiling_z_m <= w.floor_z_m) {
        fail(*ceiling,
             "must be above floor_z_m (" + num(w.floor_z_m) + "), got " + num(*w.ceiling_z_m));
      }
    }
    if (auto f = top.get("floor_material")) w.floor_material = material(*f);
    if (auto f = top.get("ceiling_material")) w.ceiling_material = material(*f);
    std::optional<Field> cruise;
    if (auto f = top.get("run")) cruise = parse_run(*f, w);
    check_cruise_height(w, cruise, ceiling);
    if (auto f = top.get("obstacles")) parse_obstacles(*f, w);
    if (auto f = top.get("people")) parse_people(*f, w);
    const Field spawns = require(top, "spawns");
    parse_spawns(spawns, w);
    if (auto f = top.get("regions")) parse_regions(*f, w);
    check_spawns(w);
    return w;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& field, const std::string& problem) const {
    throw WorldError(source_, line, field, problem);
  }
  [[noreturn]] void fail(const Field& f, const std::string& problem) const {
    fail(f.line, f.path, problem);
  }

  // --- structure ---

  Map map_of(const Field& f) const {
    if (!f.node.IsMap()) fail(f, "expected a map, got " + describe(f.node));
    Map m{f, {}};
    for (auto it = f.node.begin(); it != f.node.end(); ++it) {
      const int key_line = line_of(it->first, f.line);
      if (!it->first.IsScalar()) fail(key_line, f.path, "keys must be plain names");
      const std::string key = it->first.Scalar();
      const std::string path = child_path(f.path, key);
      if (const MapEntry* first = m.find(key)) {
        fail(key_line, path,
             "duplicate key (first given at line " + std::to_string(first->key_line) + ")");
      }
      // A null value's mark points at the next token, so name the key's line.
      const int value_line = it->second.IsNull() ? key_line : line_of(it->second, key_line);
      m.entries.push_back({key, key_line, Field{it->second, path, value_line}});
    }
    return m;
  }

  void check_keys(const Map& m, Keys allowed) const {
    for (const MapEntry& e : m.entries) {
      if (std::find(allowed.begin(), allowed.end(), e.key) == allowed.end()) {
        fail(e.key_line, e.field.path, "unknown key (allowed: " + join(allowed) + ")");
      }
    }
  }

  Map map_of(const Field& f, Keys allowed) const {
    Map m = map_of(f);
    check_keys(m, allowed);
    return m;
  }

  Field require(const Map& m, std::string_view key) const {
    if (auto f = m.get(key)) return *f;
    fail(m.self.line, child_path(m.self.path, key), "required field is missing");
  }

  // Null (a key with nothing after it) reads as an empty list for optional lists.
  std::vector<Field> list_of(const Field& f) const {
    if (f.node.IsNull()) return {};
    if (!f.node.IsSequence()) fail(f, "expected a list, got " + describe(f.node));
    std::vector<Field> items;
    items.reserve(f.node.size());
    for (std::size_t i = 0; i < f.node.size(); ++i) {
      const YAML::Node n = f.node[i];
      items.push_back(Field{n, item_path(f.path, i), n.IsNull() ? f.line : line_of(n, f.line)});
    }
    return items;
  }

  // --- scalars ---

  void require_plain_scalar(const Field& f, std::string_view expected) const {
    if (!f.node.IsScalar() || f.node.Tag() == "!") {
      fail(f, "expected " + std::string(expected) + ", got " + describe(f.node));
    }
  }

  double number(const Field& f) const {
    require_plain_scalar(f, "a number");
    double v = 0.0;
    if (!YAML::convert<double>::decode(f.node, v)) {
      // yaml-cpp refuses "1e999" and "inf"; say why rather than "not a number".
      const std::string& s = f.node.Scalar();
      char* end = nullptr;
      const double parsed = std::strtod(s.c_str(), &end);
      if (!s.empty() && end == s.c_str() + s.size() && !std::isfinite(parsed)) {
        fail(f, "must be a finite number, got " + describe(f.node));
      }
      fail(f, "expected a number, got " + describe(f.node));
    }
    if (!std::isfinite(v)) fail(f, "must be a finite number, got " + describe(f.node));
    // Worlds are rooms and halls: a bound keeps every derived size (grids, plots) sane.
    if (std::abs(v) > kMaxMagnitude) {
      fail(f, "must be within +-" + num(kMaxMagnitude) + ", got " + describe(f.node));
    }
    return v;
  }

  double positive(const Field& f) const {
    const double v = number(f);
    if (v <= 0.0) fail(f, "must be positive, got " + num(v));
    return v;
  }

  double in_range(const Field& f, double lo, double hi) const {
    const double v = number(f);
    if (v < lo || v > hi) fail(f, "must be in [" + num(lo) + ", " + num(hi) + "], got " + num(v));
    return v;
  }

  double non_negative(const Field& f) const {
    const double v = number(f);
    if (v < 0.0) fail(f, "must not be negative, got " + num(v));
    return v;
  }

  bool boolean(const Field& f) const {
    require_plain_scalar(f, "true or false");
    bool v = false;
    if (!YAML::convert<bool>::decode(f.node, v)) {
      fail(f, "expected true or false, got " + describe(f.node));
    }
    return v;
  }

  int integer(const Field& f) const {
    require_plain_scalar(f, "an integer");
    int v = 0;
    if (!YAML::convert<int>::decode(f.node, v)) {
      fail(f, "expected an integer, got " + describe(f.node));
    }
    return v;
  }

  std::string string_of(const Field& f, bool allow_empty = false) const {
    if (!f.node.IsScalar()) fail(f, "expected a string, got " + describe(f.node));
    std::string s = f.node.Scalar();
    if (s.empty() && !allow_empty) fail(f, "must not be empty");
    return s;
  }

  Material material(const Field& f) const {
    const std::string s = string_of(f);
    if (auto m = parse_material(s)) return *m;
    fail(f, "unknown material '" + s + "' (valid: " + material_names() + ")");
  }

  // [a, b] as two numbers.
  std::pair<double, double> pair_of(const Field& f, std::string_view what) const {
    if (!f.node.IsSequence() || f.node.size() != 2) {
      const std::string got =
          f.node.IsSequence() ? "a list of " + std::to_string(f.node.size()) : describe(f.node);
      fail(f, "expected " + std::string(what) + ", got " + got);
    }
    const std::vector<Field> items = list_of(f);
    return {number(items[0]), number(items[1])};
  }

  Vec2 vec2(const Field& f) const {
    const auto [x, y] = pair_of(f, "[x, y]");
    return {x, y};
  }

  // --- geometry ---

  // A closed list of vertices, stored open and counter-clockwise.
  std::vector<Vec2> polygon(const Field& f) const {
    const std::vector<Field> items = list_of(f);
    if (!f.node.IsSequence()) fail(f, "expected a list of [x, y] vertices, got nothing");
    if (items.size() > kMaxPolygonVertices + 1) {
      fail(f, "has " + std::to_string(items.size() - 1) + " vertices; a polygon has at most " +
                  std::to_string(kMaxPolygonVertices));
    }
    vertices_ += items.empty() ? 0 : items.size() - 1;  // the closing vertex repeats the first
    if (vertices_ > kMaxWorldVertices) {
      fail(f, "the world's polygons have more than " + std::to_string(kMaxWorldVertices) +
                  " vertices in all");
    }
    std::vector<Vec2> pts;
    pts.reserve(items.size());
    for (const Field& item : items) pts.push_back(vec2(item));
    if (pts.size() < 2 || pts.front() != pts.back()) {
      fail(f, "polygon is not closed: the last vertex must repeat the first" +
                  (pts.empty() ? std::string() : " " + point(pts.front())));
    }
    pts.pop_back();
    for (std::size_t i = 1; i < pts.size(); ++i) {
      if (pts[i] == pts[i - 1]) fail(items[i], "repeats the previous vertex " + point(pts[i]));
    }
    if (pts.size() >= 2 && pts.back() == pts.front()) {
      fail(items[pts.size() - 1], "closes the polygon early; give the closing vertex once");
    }
    std::vector<Vec2> distinct;
    for (const Vec2 p : pts) {
      if (std::find(distinct.begin(), distinct.end(), p) == distinct.end()) distinct.push_back(p);
    }
    if (distinct.size() < 3) {
      fail(f, "needs at least 3 distinct vertices, got " + std::to_string(distinct.size()));
    }
    if (polygon_self_intersects(pts)) fail(f, "polygon intersects itself");
    const double area = signed_area(pts);
    if (std::abs(area) < kMinAreaM2) fail(f, "polygon has zero area (collinear vertices)");
    if (area < 0.0) std::reverse(pts.begin(), pts.end());
    return pts;
  }

  static std::vector<Vec2> box_corners(Vec2 center, Vec2 size, double yaw_rad) {
    const Vec2 h{0.5 * size.x, 0.5 * size.y};
    const Vec2 local[4] = {{-h.x, -h.y}, {h.x, -h.y}, {h.x, h.y}, {-h.x, h.y}};
    std::vector<Vec2> out;
    out.reserve(4);
    for (const Vec2 l : local) out.push_back(center + rotate(l, yaw_rad));
    return out;
  }

  std::vector<Vec2> box(const Field& f) const {
    const Map m = map_of(f, kBoxKeys);
    const Vec2 center = vec2(require(m, "center"));
    const Field size_field = require(m, "size");
    const Vec2 size = vec2(size_field);
    if (size.x <= 0.0 || size.y <= 0.0) {
      fail(size_field, "both sides must be positive, got " + point(size));
    }
    double yaw_deg = 0.0;
    if (auto y = m.get("yaw_deg")) yaw_deg = number(*y);
    return box_corners(center, size, deg_to_rad(yaw_deg));
  }

  std::vector<Vec2> wall(const Field& f) const {
    const Map m = map_of(f, kWallKeys);
    const Vec2 from = vec2(require(m, "from"));
    const Vec2 to = vec2(require(m, "to"));
    const double thickness = positive(require(m, "thickness"));
    const Vec2 along = to - from;
    if (norm(along) <= 0.0) fail(f, "from and to are the same point " + point(from));
    // The box spans exactly from..to; its ends are not extended by the thickness.
    return box_corners((from + to) * 0.5, {norm(along), thickness}, std::atan2(along.y, along.x));
  }

  // --- sections ---

  // Returns the cruise_height_m field when given.
  std::optional<Field> parse_run(const Field& f, World& w) const {
    const Map m = map_of(f, kRunKeys);
    RunDefaults& r = w.run;
    // The same limits as `tofpilot sim run --vmax / --cruise-height` (the core clamps its
    // height to 0.2-1.2 m).
    if (auto v = m.get("vmax_mps")) r.vmax_mps = in_range(*v, 0.05, 5.0);
    if (auto v = m.get("steering")) r.steering = boolean(*v);
    std::optional<Field> cruise = m.get("cruise_height_m");
    if (cruise) r.cruise_height_m = in_range(*cruise, 0.2, 1.2);
    if (auto v = m.get("duration_s")) r.duration_s = positive(*v);
    if (auto v = m.get("spawn_jitter_m")) r.spawn_jitter_m = non_negative(*v);
    if (auto v = m.get("spawn_yaw_jitter_deg")) r.spawn_yaw_jitter_deg = non_negative(*v);
    if (auto v = m.get("positioning")) {
      const std::string s = string_of(*v);
      if (s != "flow" && s != "absolute") {
        fail(*v, "must be flow or absolute, got '" + s + "'");
      }
      r.absolute_positioning = s == "absolute";
    }
    return cruise;
  }

  void check_cruise_height(const World& w, const std::optional<Field>& cruise,
                           const std::optional<Field>& ceiling) const {
    if (!w.ceiling_z_m) return;
    const double z = w.floor_z_m + w.run.cruise_height_m;
    if (z < *w.ceiling_z_m) return;
    const std::string problem = "cruise height " + num(w.run.cruise_height_m) +
                                " m above the floor reaches the ceiling at " + num(*w.ceiling_z_m) +
                                " m";
    if (cruise) fail(*cruise, problem);
    fail(*ceiling, problem + " (with the default run.cruise_height_m)");
  }

  void parse_obstacles(const Field& f, World& w) const {
    const std::vector<Field> items = list_of(f);
    if (items.size() > kMaxObstacles) {
      fail(f, "more than " + std::to_string(kMaxObstacles) + " obstacles in the world");
    }
    std::map<std::string, std::pair<std::string, int>> names;
    for (std::size_t i = 0; i < items.size(); ++i) {
      const Field& item = items[i];
      const Map m = map_of(item, kObstacleKeys);
      Obstacle o;
      o.source_line = item.line;
      const MapEntry* shape = nullptr;
      for (const MapEntry& e : m.entries) {
        if (!is_shape_key(e.key)) continue;
        if (shape != nullptr) {
          fail(e.key_line, item.path,
               "has both '" + shape->key + "' and '" + e.key + "'; give exactly one shape key (" +
                   join(kShapeKeys) + ")");
        }
        shape = &e;
      }
      if (shape == nullptr) {
        fail(item, "has no shape; give exactly one shape key (" + join(kShapeKeys) + ")");
      }
      if (shape->key == "box") {
        o.polygon = box(shape->field);
      } else if (shape->key == "wall") {
        o.polygon = wall(shape->field);
      } else if (shape->key == "polygon") {
        o.polygon = polygon(shape->field);
      } else {
        const Map c = map_of(shape->field, kCylinderKeys);
        o.kind = Obstacle::Kind::kCylinder;
        o.center = vec2(require(c, "center"));
        o.radius_m = positive(require(c, "radius"));
      }
      const Field z = require(m, "z");
      std::tie(o.z_min_m, o.z_max_m) = pair_of(z, "[z_min, z_max]");
      if (o.z_min_m >= o.z_max_m) {
        fail(z, "z_min (" + num(o.z_min_m) + ") must be below z_max (" + num(o.z_max_m) + ")");
      }
      o.material = material(require(m, "material"));
      const std::optional<Field> name = m.get("name");
      o.name = name ? string_of(*name) : shape->key + "#" + std::to_string(i);
      check_unique(names, o.name, name ? name->line : item.line, item.path);
      w.obstacles.push_back(std::move(o));
    }
  }

  // `names` maps each name to the entry (field, line) that first used it.
  void check_unique(std::map<std::string, std::pair<std::string, int>>& names,
                    const std::string& name, int line, const std::string& entry_path) const {
    const auto [it, inserted] = names.try_emplace(name, entry_path, line);
    if (!inserted) {
      fail(line, child_path(entry_path, "name"),
           "duplicate name '" + name + "' (also " + it->second.first + " at line " +
               std::to_string(it->second.second) + ")");
    }
  }

  void parse_people(const Field& f, World& w) const {
    const std::vector<Field> items = list_of(f);
    if (items.size() > kMaxPeople) {
      fail(f, "more than " + std::to_string(kMaxPeople) + " people in the world");
    }
    std::map<std::string, std::pair<std::string, int>> names;
    for (std::size_t i = 0; i < items.size(); ++i) {
      const Field& item = items[i];
      const Map m = map_of(item, kPersonKeys);
      Person p;
      p.source_line = item.line;
      const std::optional<Field> name = m.get("name");
      p.name = name ? string_of(*name) : "person#" + std::to_string(i);
      check_unique(names, p.name, name ? name->line : item.line, item.path);
      if (auto v = m.get("radius_m")) p.radius_m = positive(*v);
      if (auto v = m.get("height_m")) p.height_m = positive(*v);
      if (auto v = m.get("speed_mps")) p.speed_mps = positive(*v);
      if (auto v = m.get("material")) p.material = material(*v);
      const Field waypoints = require(m, "waypoints");
      const std::vector<Field> wps = list_of(waypoints);
      if (!waypoints.node.IsSequence() || wps.size() < 2) {
        fail(waypoints, "needs at least 2 waypoints, got " + std::to_string(wps.size()));
      }
      for (std::size_t k = 0; k < wps.size(); ++k) {
        p.waypoints.push_back(vec2(wps[k]));
        if (k > 0 && p.waypoints[k] == p.waypoints[k - 1]) {
          fail(wps[k], "repeats the previous waypoint " + point(p.waypoints[k]));
        }
      }
      std::optional<Field> loop = m.get("loop");
      if (loop) p.loop = boolean(*loop);
      if (p.loop && p.waypoints.back() == p.waypoints.front()) {
        fail(wps.back(), "repeats waypoints[0]; a loop walks back to it by itself");
      }
      const std::optional<Field> start_delay = m.get("start_delay_s");
      const std::optional<Field> dwell = m.get("dwell_s");
      const std::optional<Field> yield = m.get("yield_distance_m");
      if (start_delay) p.start_delay_s = non_negative(*start_delay);
      if (dwell) p.dwell_s = non_negative(*dwell);
      if (yield) p.yield_distance_m = non_negative(*yield);
      if (dwell && !p.loop) fail(*dwell, "only a loop pauses between rounds; add loop: true");
      if (auto v = m.get("trigger_distance_m")) {
        p.trigger_distance_m = positive(*v);
        if (p.loop) fail(*loop, "a triggered person walks once; drop loop or trigger_distance_m");
        // A triggered person starts on the trigger and steps in regardless of drones.
        if (start_delay)
          fail(*start_delay, "a triggered person starts on the trigger, not a delay");
        if (yield) fail(*yield, "a triggered person steps in front of the drone; it never waits");
      }
      w.people.push_back(std::move(p));
    }
  }

  void parse_spawns(const Field& f, World& w) {
    const std::vector<Field> items = list_of(f);
    if (items.empty()) fail(f, "needs at least one spawn (drone i takes off at spawns[i])");
    for (const Field& item : items) {
      const Map m = map_of(item, kSpawnKeys);
      double yaw_deg = 0.0;
      if (auto v = m.get("yaw_deg")) yaw_deg = number(*v);
      const std::optional<Field> position = m.get("position");
      const std::optional<Field> grid = m.get("grid");
      if (position && grid) {
        fail(grid->line, item.path, "has both 'position' and 'grid'; give exactly one");
      }
      if (position) {
        add_spawn(w, item, {vec2(*position), yaw_deg, item.line}, {position->path, ""});
        continue;
      }
      if (!grid) fail(item, "needs 'position' or 'grid'");
      const Map g = map_of(*grid, kGridKeys);
      const Vec2 origin = vec2(require(g, "origin"));
      const Field count_field = require(g, "count");
      const auto [nx, ny] = count_pair(count_field);
      const Field spacing_field = require(g, "spacing_m");
      const Vec2 spacing = vec2(spacing_field);
      if (spacing.x <= 0.0 || spacing.y <= 0.0) {
        fail(spacing_field, "both spacings must be positive, got " + point(spacing));
      }
      if (w.spawns.size() + static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny) >
          kMaxSpawns) {
        fail(count_field, "more than " + std::to_string(kMaxSpawns) + " spawns in the world");
      }
      // Row-major, x fastest: drone index = j * count.x + i within the grid.
      for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
          const Vec2 p = origin + Vec2{i * spacing.x, j * spacing.y};
          add_spawn(w, item, {p, yaw_deg, item.line},
                    {grid->path, "cell (" + std::to_string(i) + ", " + std::to_string(j) + ") "});
        }
      }
    }
  }

  std::pair<int, int> count_pair(const Field& f) const {
    if (!f.node.IsSequence() || f.node.size() != 2) {
      fail(f, "expected [count_x, count_y], got " + describe(f.node));
    }
    const std::vector<Field> items = list_of(f);
    const int nx = integer(items[0]);
    const int ny = integer(items[1]);
    if (nx < 1) fail(items[0], "must be at least 1, got " + std::to_string(nx));
    if (ny < 1) fail(items[1], "must be at least 1, got " + std::to_string(ny));
    return {nx, ny};
  }

  void add_spawn(World& w, const Field& item, Spawn s, SpawnOrigin origin) {
    if (w.spawns.size() >= kMaxSpawns) {
      fail(item, "more than " + std::to_string(kMaxSpawns) + " spawns in the world");
    }
    w.spawns.push_back(s);
    spawn_origins_.push_back(std::move(origin));
  }

  void parse_regions(const Field& f, World& w) const {
    const std::vector<Field> items = list_of(f);
    std::map<std::string, std::pair<std::string, int>> names;
    for (const Field& item : items) {
      const Map m = map_of(item, kRegionKeys);
      Region r;
      r.source_line = item.line;
      const Field name = require(m, "name");
      r.name = string_of(name);
      check_unique(names, r.name, name.line, item.path);
      r.polygon = polygon(require(m, "polygon"));
      w.regions.push_back(std::move(r));
    }
  }

  // --- whole-world checks ---

  void check_spawns(const World& w) const {
    const double obstacle_below = w.floor_z_m + w.run.cruise_height_m + kSpawnHeadroomM;
    // The run's spawn jitter moves each spawn up to this far (both axes at once).
    const double clearance_m = kSpawnClearanceM + w.run.spawn_jitter_m * std::sqrt(2.0);
    for (std::size_t s = 0; s < w.spawns.size(); ++s) {
      const Vec2 p = w.spawns[s].position;
      for (std::size_t k = 0; k < w.obstacles.size(); ++k) {
        const Obstacle& o = w.obstacles[k];
        if (o.z_min_m >= obstacle_below) continue;
        bool inside = false;
        double distance = 0.0;
        if (o.kind == Obstacle::Kind::kCylinder) {
          distance = norm(p - o.center) - o.radius_m;
          inside = distance < 0.0;
        } else {
          inside = point_in_polygon(p, o.polygon);
          distance = distance_to_polygon_boundary(p, o.polygon);
        }
        if (!inside && distance >= clearance_m) continue;
        const std::string where = inside ? "is inside" : "is " + mm(distance) + " m from";
        const std::string jitter = w.run.spawn_jitter_m > 0.0
                                       ? " (" + num(kSpawnClearanceM) +
                                             " m plus run.spawn_jitter_m " +
                                             num(w.run.spawn_jitter_m) + " m on both axes)"
                                       : "";
        spawn_fail(w, s,
                   where + " obstacle '" + o.name + "' (obstacles[" + std::to_string(k) +
                       "], line " + std::to_string(o.source_line) + "); spawns need " +
                       mm(clearance_m) + " m clearance" + jitter + " from obstacles below " +
                       num(obstacle_below) + " m");
      }
    }
    // Sweep in x so large grids stay cheap.
    std::vector<std::size_t> order(w.spawns.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&w](std::size_t a, std::size_t b) {
      return w.spawns[a].position.x < w.spawns[b].position.x;
    });
    for (std::size_t a = 0; a < order.size(); ++a) {
      for (std::size_t b = a + 1; b < order.size(); ++b) {
        const Vec2 pa = w.spawns[order[a]].position, pb = w.spawns[order[b]].position;
        if (pb.x - pa.x >= kMinSpawnSpacingM) break;
        const double d = norm(pb - pa);
        if (d >= kMinSpawnSpacingM) continue;
        const std::size_t first = std::min(order[a], order[b]);
        const std::size_t later = std::max(order[a], order[b]);
        spawn_fail(w, later,
                   "is " + mm(d) + " m from spawn " + std::to_string(first) + " (" +
                       spawn_origins_[first].field + ", line " +
                       std::to_string(w.spawns[first].source_line) + "); spawns need " +
                       num(kMinSpawnSpacingM) + " m between them");
      }
    }
  }

  [[noreturn]] void spawn_fail(const World& w, std::size_t s, const std::string& problem) const {
    const SpawnOrigin& origin = spawn_origins_[s];
    fail(w.spawns[s].source_line, origin.field,
         "spawn " + std::to_string(s) + " " + origin.label + "at " + point(w.spawns[s].position) +
             " " + problem);
  }

  std::string source_;
  std::vector<SpawnOrigin> spawn_origins_;  // parallel to World::spawns
  mutable std::size_t vertices_ = 0;        // in every polygon so far (kMaxWorldVertices)
};

}  // namespace

World parse_world(std::string_view yaml_text, const std::string& source_name) {
  return Parser(source_name).parse(yaml_text);
}

World load_world_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw WorldError(path, 0, "file", "is a directory, not a world file");
  }
  // Only regular files: a FIFO or /dev/zero would block or never end.
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec)) {
    throw WorldError(path, 0, "file", "is not a regular file");
  }
  if (const auto size = std::filesystem::file_size(path, ec); !ec && size > kMaxFileBytes) {
    throw WorldError(path, 0, "file",
                     "is " + std::to_string(size) + " bytes; world files are at most " +
                         std::to_string(kMaxFileBytes) + " bytes");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw WorldError(path, 0, "file", std::string("cannot open: ") + std::strerror(errno));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw WorldError(path, 0, "file", "read error");
  return parse_world(text.str(), path);
}

World load_world(const std::string& name_or_path) {
  if (name_or_path.rfind("room:", 0) == 0) {
    if (const auto seed = parse_room_name(name_or_path)) return generate_room(*seed);
    throw WorldError(name_or_path, 0, "world",
                     "a generated room is named room:<seed>, the seed a decimal number");
  }
  const auto ends_with = [&name_or_path](std::string_view suffix) {
    return name_or_path.size() >= suffix.size() &&
           std::string_view(name_or_path).substr(name_or_path.size() - suffix.size()) == suffix;
  };
  const bool looks_like_path =
      name_or_path.find('/') != std::string::npos || ends_with(".yaml") || ends_with(".yml");
  if (!looks_like_path) {
    const std::vector<std::string> names = bundled_world_names();
    if (std::find(names.begin(), names.end(), name_or_path) != names.end()) {
      return load_world_file(bundled_worlds_dir() + "/" + name_or_path + ".yaml");
    }
    std::error_code ec;
    if (!std::filesystem::exists(name_or_path, ec)) {
      std::string list;
      for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
      throw WorldError(name_or_path, 0, "world",
                       "no bundled world of that name and no such file (bundled: " +
                           (list.empty() ? "none found in " + bundled_worlds_dir() : list) + ")");
    }
  }
  return load_world_file(name_or_path);
}

std::vector<std::string> bundled_world_names() {
  std::vector<std::string> names;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(bundled_worlds_dir(), ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::filesystem::path& p = it->path();
    if (p.extension() == ".yaml" && it->is_regular_file(ec)) names.push_back(p.stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string bundled_worlds_dir() {
  const char* env = std::getenv("TOFPILOT_SIM_WORLDS_DIR");
  if (env != nullptr && *env != '\0') return env;
  return TOFPILOT_SIM_WORLDS_DIR;
}

}  // namespace tofpilot::world

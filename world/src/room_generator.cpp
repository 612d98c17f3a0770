// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/world/room_generator.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace tofpilot::world {
namespace {

constexpr double kCeilingM = 2.6;
constexpr double kWallM = 0.1;
constexpr double kItemGapM = 0.8;   // between furniture: wide enough to fly between
constexpr double kSpawnGapM = 0.8;  // from a spawn to anything
constexpr int kSpawns = 12;
constexpr int kPlacementTries = 40;

/// splitmix64: the same numbers on every platform (std distributions are not).
class Draw {
 public:
  explicit Draw(std::uint64_t seed) noexcept : state_(seed) {}
  std::uint64_t next() noexcept {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) noexcept {
    return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53;
  }
  int integer(int lo, int hi) noexcept {  // inclusive
    return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  bool chance(double p) noexcept { return uniform(0.0, 1.0) < p; }

 private:
  std::uint64_t state_;
};

std::array<bool, kRoomFeatureCount> features_of(std::uint64_t seed) noexcept {
  Draw draw(seed ^ 0x5EEDF00Dull);
  std::array<bool, kRoomFeatureCount> has{};
  int count = 0;
  for (bool& h : has) {
    h = draw.chance(0.55);
    count += h ? 1 : 0;
  }
  // At least two: add the missing ones from a drawn start, round the list.
  for (int i = draw.integer(0, kRoomFeatureCount - 1); count < 2; i = (i + 1) % kRoomFeatureCount) {
    if (!has[static_cast<std::size_t>(i)]) {
      has[static_cast<std::size_t>(i)] = true;
      ++count;
    }
  }
  return has;
}

std::vector<Vec2> box_polygon(Vec2 min, Vec2 max) {
  return {{min.x, min.y}, {max.x, min.y}, {max.x, max.y}, {min.x, max.y}};
}

double gap_between(const Aabb& a, const Aabb& b) noexcept {
  const double dx = std::max({0.0, a.min.x - b.max.x, b.min.x - a.max.x});
  const double dy = std::max({0.0, a.min.y - b.max.y, b.min.y - a.max.y});
  return std::sqrt(dx * dx + dy * dy);
}

class RoomBuilder {
 public:
  explicit RoomBuilder(std::uint64_t seed) : seed_(seed), draw_(seed) {}

  World build() {
    width_m_ = draw_.uniform(7.0, 12.0);
    depth_m_ = draw_.uniform(5.0, 8.0);
    const auto has = features_of(seed_);
    walls();
    if (has[static_cast<std::size_t>(RoomFeature::kCorridor)]) corridor();
    poles(2);                   // every room: some chromed metal ...
    bins(draw_.integer(1, 3));  // ... and black, placed first so they always fit
    if (has[static_cast<std::size_t>(RoomFeature::kAisles)]) aisles();
    if (has[static_cast<std::size_t>(RoomFeature::kClutter)]) clutter();
    if (has[static_cast<std::size_t>(RoomFeature::kPoles)]) poles(draw_.integer(3, 8));
    spawns();
    describe(has);
    return std::move(w_);
  }

 private:
  void add(std::string name, std::vector<Vec2> polygon, double z0, double z1, Material m) {
    Obstacle o;
    o.name = std::move(name);
    o.polygon = std::move(polygon);
    o.z_min_m = z0;
    o.z_max_m = z1;
    o.material = m;
    w_.obstacles.push_back(std::move(o));
  }
  void add_cylinder(std::string name, Vec2 c, double r, double z0, double z1, Material m) {
    Obstacle o;
    o.name = std::move(name);
    o.kind = Obstacle::Kind::kCylinder;
    o.center = c;
    o.radius_m = r;
    o.z_min_m = z0;
    o.z_max_m = z1;
    o.material = m;
    w_.obstacles.push_back(std::move(o));
  }
  std::string next_name(const char* kind) { return std::string(kind) + "-" + std::to_string(++n_); }

  /// Reserves `box` if it lies inside the room with `gap` to the walls and to everything
  /// placed before.
  bool reserve(const Aabb& box, double gap) {
    if (box.min.x < gap || box.min.y < gap || box.max.x > width_m_ - gap ||
        box.max.y > depth_m_ - gap) {
      return false;
    }
    for (const Aabb& t : taken_) {
      if (gap_between(box, t) < gap) return false;
    }
    if (corridor_ && gap_between(box, *corridor_) < gap) return false;
    taken_.push_back(box);
    return true;
  }
  /// A free spot for a footprint of `size`, or nullopt after kPlacementTries.
  std::optional<Vec2> find_spot(Vec2 size, double gap) {
    for (int i = 0; i < kPlacementTries; ++i) {
      const Vec2 c{draw_.uniform(0.0, width_m_), draw_.uniform(0.0, depth_m_)};
      const Aabb box{c - size * 0.5, c + size * 0.5};
      if (reserve(box, gap)) return c;
    }
    return std::nullopt;
  }

  void walls() {
    const double w = width_m_, d = depth_m_, t = kWallM;
    add("wall-south", box_polygon({-t, -t}, {w + t, 0.0}), 0.0, kCeilingM, Material::kWhite);
    add("wall-north", box_polygon({-t, d}, {w + t, d + t}), 0.0, kCeilingM, Material::kWhite);
    add("wall-west", box_polygon({-t, 0.0}, {0.0, d}), 0.0, kCeilingM, Material::kWhite);
    add("wall-east", box_polygon({w, 0.0}, {w + t, d}), 0.0, kCeilingM, Material::kWhite);
    // A glass stretch (a window to the floor, a glass door) and a black one (a screen, a
    // dark cabinet) in front of the walls.
    const double glass_m = draw_.uniform(1.0, 2.5);
    const double gx = draw_.uniform(0.5, w - glass_m - 0.5);
    add("glass-wall", box_polygon({gx, d - 0.02}, {gx + glass_m, d}), 0.0, 2.1, Material::kGlass);
    const double black_m = draw_.uniform(0.8, 2.0);
    const double by = draw_.uniform(0.5, d - black_m - 0.5);
    add("black-panel", box_polygon({w - 0.05, by}, {w, by + black_m}), 0.0, 1.5, Material::kBlack);
  }

  void corridor() {
    // An inner wall along the south side, with one or two doorways into the corridor.
    const double corridor_m = draw_.uniform(1.0, 1.4);
    const double y0 = corridor_m, y1 = corridor_m + kWallM;
    const int doors = draw_.integer(1, 2);
    double x = 0.0;
    for (int i = 0; i < doors; ++i) {
      const double door_m = draw_.uniform(0.8, 1.2);
      const double span = (width_m_ - x) / (doors - i + 1);
      const double door_x = x + draw_.uniform(0.4, 0.9) * span;
      add(next_name("inner-wall"), box_polygon({x, y0}, {door_x, y1}), 0.0, kCeilingM,
          Material::kWhite);
      taken_.push_back({{x, y0}, {door_x, y1}});
      x = door_x + door_m;
    }
    add(next_name("inner-wall"), box_polygon({x, y0}, {width_m_, y1}), 0.0, kCeilingM,
        Material::kWhite);
    taken_.push_back({{x, y0}, {width_m_, y1}});
    // Nothing else goes into the corridor.
    corridor_ = Aabb{{0.0, 0.0}, {width_m_, y0}};
  }

  void aisles() {
    const int shelves = draw_.integer(2, 4);
    const double length_m = draw_.uniform(2.0, 4.0);
    const double aisle_m = draw_.uniform(0.9, 1.5);
    const double depth_m = 0.4;
    const Material m = draw_.chance(0.5) ? Material::kBrown : Material::kBlack;
    const double block_w = shelves * depth_m + (shelves - 1) * aisle_m;
    for (int tries = 0; tries < kPlacementTries; ++tries) {
      const Vec2 origin{draw_.uniform(0.0, width_m_ - block_w), draw_.uniform(0.0, depth_m_)};
      const Aabb block{origin, origin + Vec2{block_w, length_m}};
      if (!reserve(block, kItemGapM)) continue;
      for (int i = 0; i < shelves; ++i) {
        const double x = origin.x + i * (depth_m + aisle_m);
        add(next_name("shelf"), box_polygon({x, origin.y}, {x + depth_m, origin.y + length_m}), 0.0,
            1.8, m);
      }
      return;
    }
  }

  void clutter() {
    for (int i = draw_.integer(1, 3); i > 0; --i) table();
    for (int i = draw_.integer(2, 6); i > 0; --i) chair();
    for (int i = draw_.integer(1, 3); i > 0; --i) {
      const Vec2 size{draw_.uniform(0.3, 0.8), draw_.uniform(0.3, 0.8)};
      const auto c = find_spot(size, kItemGapM);
      if (!c) continue;
      add(next_name("box"), box_polygon(*c - size * 0.5, *c + size * 0.5), 0.0,
          draw_.uniform(0.4, 1.0), draw_.chance(0.5) ? Material::kBrown : Material::kWhite);
    }
    if (draw_.chance(0.7)) {
      const double length_m = draw_.uniform(1.0, 2.0);
      const bool along_x = draw_.chance(0.5);
      const Vec2 size = along_x ? Vec2{length_m, 0.02} : Vec2{0.02, length_m};
      if (const auto c = find_spot(size, kItemGapM)) {
        add(next_name("glass-panel"), box_polygon(*c - size * 0.5, *c + size * 0.5), 0.0, 1.8,
            Material::kGlass);
      }
    }
  }
  void table() {
    const Vec2 size{draw_.uniform(1.2, 1.8), draw_.uniform(0.6, 0.9)};
    const auto c = find_spot(size, kItemGapM);
    if (!c) return;
    const std::string name = next_name("table");
    add(name, box_polygon(*c - size * 0.5, *c + size * 0.5), 0.72, 0.75, Material::kBrown);
    legs(name, *c, size - Vec2{0.1, 0.1}, 0.02, 0.72);
  }
  void chair() {
    const Vec2 size{0.45, 0.45};
    const auto c = find_spot(size, kItemGapM);
    if (!c) return;
    const std::string name = next_name("chair");
    add(name, box_polygon(*c - size * 0.5, *c + size * 0.5), 0.43, 0.47, Material::kBrown);
    legs(name, *c, size - Vec2{0.04, 0.04}, 0.012, 0.43);
  }
  void legs(const std::string& name, Vec2 c, Vec2 span, double r, double top_m) {
    const std::array<Vec2, 4> corners{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}};
    int k = 0;
    for (const Vec2 s : corners) {
      const Vec2 p{c.x + s.x * span.x * 0.5, c.y + s.y * span.y * 0.5};
      add_cylinder(name + "-leg-" + std::to_string(++k), p, r, 0.0, top_m, Material::kMetal);
    }
  }

  void poles(int count) {
    for (int i = 0; i < count; ++i) {
      const auto c = find_spot({0.4, 0.4}, kItemGapM);
      if (!c) continue;
      if (draw_.chance(0.5)) {
        add_cylinder(next_name("pole"), *c, draw_.uniform(0.01, 0.03), 0.0, kCeilingM,
                     Material::kMetal);
        continue;
      }
      const std::string name = next_name("lamp");
      add_cylinder(name + "-pole", *c, 0.012, 0.0, 1.6, Material::kMetal);
      add_cylinder(name + "-base", *c, 0.15, 0.0, 0.03, Material::kBlack);
      add_cylinder(name + "-shade", *c, 0.2, 1.6, 1.85, Material::kWhite);
    }
  }
  void bins(int count) {
    for (int i = 0; i < count; ++i) {
      const double r = draw_.uniform(0.12, 0.25);
      const auto c = find_spot({2 * r, 2 * r}, kItemGapM);
      if (!c) continue;
      add_cylinder(next_name("bin"), *c, r, 0.0, draw_.uniform(0.3, 0.6), Material::kBlack);
    }
  }

  void spawns() {
    for (int tries = 0; static_cast<int>(w_.spawns.size()) < kSpawns && tries < 2000; ++tries) {
      const Vec2 p{draw_.uniform(kSpawnGapM, width_m_ - kSpawnGapM),
                   draw_.uniform(kSpawnGapM, depth_m_ - kSpawnGapM)};
      const Aabb point{p, p};
      bool clear = true;
      for (std::size_t i = 0; clear && i < taken_.size(); ++i) {
        clear = gap_between(point, taken_[i]) >= kSpawnGapM;
      }
      for (const Obstacle& o : w_.obstacles) {
        if (o.kind == Obstacle::Kind::kPolygon && clear) {
          clear = distance_to_polygon_boundary(p, o.polygon) >= kSpawnGapM &&
                  !point_in_polygon(p, o.polygon);
        }
      }
      if (clear) w_.spawns.push_back({p, draw_.uniform(-180.0, 180.0), 0});
    }
  }
  void describe(const std::array<bool, kRoomFeatureCount>& has) {
    static constexpr std::array<const char*, kRoomFeatureCount> kNames{"aisles", "poles",
                                                                       "corridor", "clutter"};
    std::string list;
    for (std::size_t i = 0; i < has.size(); ++i) {
      if (has[i]) list += (list.empty() ? "" : ", ") + std::string(kNames[i]);
    }
    char size[48];
    std::snprintf(size, sizeof size, "%.1f m x %.1f m", width_m_, depth_m_);
    w_.name = "room:" + std::to_string(seed_);
    w_.description = "Generated room " + std::to_string(seed_) + ": " + size + ", " + list +
                     "; a glass and a black stretch of wall, chromed poles, black bins.";
    w_.floor_z_m = 0.0;
    w_.ceiling_z_m = kCeilingM;
    w_.floor_material = Material::kBrown;
    w_.ceiling_material = Material::kWhite;
    w_.run.vmax_mps = 1.0;
    w_.run.steering = true;
    constexpr std::array<double, 3> kHeightsM{0.4, 0.5, 0.6};
    w_.run.cruise_height_m = kHeightsM[static_cast<std::size_t>(draw_.integer(0, 2))];
    w_.run.duration_s = 480.0;
    w_.run.spawn_jitter_m = 0.15;
    w_.run.spawn_yaw_jitter_deg = 180.0;
  }

  std::uint64_t seed_;
  Draw draw_;
  World w_;
  double width_m_ = 0.0;
  double depth_m_ = 0.0;
  std::vector<Aabb> taken_;       // footprints placed so far
  std::optional<Aabb> corridor_;  // kept free of furniture (take-off is fine there)
  int n_ = 0;
};

}  // namespace

World generate_room(std::uint64_t seed) { return RoomBuilder(seed).build(); }

bool room_has(std::uint64_t seed, RoomFeature feature) noexcept {
  return features_of(seed)[static_cast<std::size_t>(feature)];
}

std::optional<std::uint64_t> parse_room_name(std::string_view name) noexcept {
  constexpr std::string_view kPrefix = "room:";
  if (name.substr(0, kPrefix.size()) != kPrefix) return std::nullopt;
  const std::string_view digits = name.substr(kPrefix.size());
  if (digits.empty() || digits.front() < '0' || digits.front() > '9') return std::nullopt;
  std::uint64_t seed = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), seed);
  if (ec != std::errc{} || end != digits.data() + digits.size()) return std::nullopt;
  return seed;
}

}  // namespace tofpilot::world

// SPDX-License-Identifier: Apache-2.0
// Generated rooms: the same room for a seed, the materials the policies struggle with in
// every room, spawns clear of everything, the features they drew, and room:<seed> names.
#include "tofpilot/world/room_generator.hpp"

#include <algorithm>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "tofpilot/world/geometry.hpp"
#include "tofpilot/world/world.hpp"

namespace tofpilot::world {
namespace {

constexpr std::uint64_t kSeeds = 60;

bool same_obstacles(const World& a, const World& b) {
  if (a.obstacles.size() != b.obstacles.size()) return false;
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    const Obstacle& x = a.obstacles[i];
    const Obstacle& y = b.obstacles[i];
    if (x.name != y.name || x.polygon != y.polygon || x.center != y.center ||
        x.radius_m != y.radius_m || x.z_min_m != y.z_min_m || x.z_max_m != y.z_max_m ||
        x.material != y.material) {
      return false;
    }
  }
  return true;
}

double clearance(Vec2 p, const Obstacle& o) {
  if (o.kind == Obstacle::Kind::kCylinder) return norm(p - o.center) - o.radius_m;
  if (point_in_polygon(p, o.polygon)) return -1.0;
  return distance_to_polygon_boundary(p, o.polygon);
}

bool has_named(const World& w, const std::string& prefix) {
  return std::any_of(w.obstacles.begin(), w.obstacles.end(),
                     [&](const Obstacle& o) { return o.name.rfind(prefix, 0) == 0; });
}

TEST(RoomGenerator, ASeedAlwaysGivesTheSameRoomAndSeedsDiffer) {
  const World a = generate_room(17);
  const World b = generate_room(17);
  EXPECT_TRUE(same_obstacles(a, b));
  ASSERT_EQ(a.spawns.size(), b.spawns.size());
  for (std::size_t i = 0; i < a.spawns.size(); ++i) {
    EXPECT_EQ(a.spawns[i].position, b.spawns[i].position);
    EXPECT_EQ(a.spawns[i].yaw_deg, b.spawns[i].yaw_deg);
  }
  std::set<std::size_t> sizes;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    EXPECT_FALSE(same_obstacles(generate_room(seed), generate_room(seed + 1))) << seed;
    sizes.insert(generate_room(seed).obstacles.size());
  }
  EXPECT_GT(sizes.size(), 3u);
  EXPECT_EQ(a.name, "room:17");
  EXPECT_FALSE(a.description.empty());
}

TEST(RoomGenerator, EveryRoomHasGlassBlackAndMetalAtFlightHeight) {
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const World w = generate_room(seed);
    const double z = w.run.cruise_height_m;
    EXPECT_GE(z, 0.4);
    EXPECT_LE(z, 0.6);
    std::set<Material> at_height;
    for (const Obstacle& o : w.obstacles) {
      if (o.z_min_m <= z && o.z_max_m >= z) at_height.insert(o.material);
    }
    for (const Material m :
         {Material::kGlass, Material::kBlack, Material::kMetal, Material::kWhite}) {
      EXPECT_TRUE(at_height.count(m)) << "room " << seed << " lacks " << to_string(m);
    }
  }
}

TEST(RoomGenerator, SpawnsAreClearOfEverythingAndInsideTheRoom) {
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const World w = generate_room(seed);
    ASSERT_EQ(w.spawns.size(), 12u) << "room " << seed;
    const Aabb room = w.extent();
    for (const Spawn& s : w.spawns) {
      EXPECT_TRUE(room.contains(s.position));
      for (const Obstacle& o : w.obstacles) {
        EXPECT_GE(clearance(s.position, o), 0.8 - 1e-9) << "room " << seed << ": " << o.name;
      }
    }
  }
}

TEST(RoomGenerator, TheFeaturesItDrewAreThereAndEachShowsUpInSomeRooms) {
  int counts[kRoomFeatureCount] = {};
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const World w = generate_room(seed);
    int drawn = 0;
    for (std::uint8_t f = 0; f < kRoomFeatureCount; ++f) {
      if (room_has(seed, static_cast<RoomFeature>(f))) {
        ++counts[f];
        ++drawn;
      }
    }
    EXPECT_GE(drawn, 2) << "room " << seed;
    // Aisles and clutter are placed where they fit: in a crowded small room one may find no
    // spot, so only the corridor (always placed) is required to be there when drawn.
    EXPECT_EQ(room_has(seed, RoomFeature::kCorridor), has_named(w, "inner-wall")) << seed;
    if (!room_has(seed, RoomFeature::kAisles)) {
      EXPECT_FALSE(has_named(w, "shelf")) << seed;
    }
    if (!room_has(seed, RoomFeature::kClutter)) {
      EXPECT_FALSE(has_named(w, "table")) << seed;
    }
  }
  for (int c : counts) {
    EXPECT_GT(c, static_cast<int>(kSeeds) / 4);
    EXPECT_LT(c, static_cast<int>(kSeeds));
  }
}

TEST(RoomGenerator, RoomNamesParseAndLoadWorldTakesThem) {
  EXPECT_EQ(parse_room_name("room:17"), std::optional<std::uint64_t>(17));
  EXPECT_EQ(parse_room_name("room:0"), std::optional<std::uint64_t>(0));
  for (const char* bad : {"room:", "room:x", "room:-1", "room:+1", "room:1x", "rooms:1", "room",
                          "room:99999999999999999999999"}) {
    EXPECT_FALSE(parse_room_name(bad).has_value()) << bad;
  }
  EXPECT_EQ(load_world("room:5").name, "room:5");
  EXPECT_TRUE(same_obstacles(load_world("room:5"), generate_room(5)));
  try {
    (void)load_world("room:five");
    FAIL() << "room:five loaded";
  } catch (const WorldError& e) {
    EXPECT_EQ(e.field(), "world");
    EXPECT_EQ(e.file(), "room:five");
  }
}

}  // namespace
}  // namespace tofpilot::world

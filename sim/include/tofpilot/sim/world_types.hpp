// SPDX-License-Identifier: Apache-2.0
// The simulator flies the world format's worlds (tofpilot::world) and uses its plane geometry
// throughout; these declarations let the simulator's code name them as its own.
#pragma once

#include "tofpilot/world/geometry.hpp"
#include "tofpilot/world/world.hpp"

namespace tofpilot::sim {

using world::Aabb;
using world::bounds_of;
using world::bundled_world_names;
using world::bundled_worlds_dir;
using world::cross;
using world::deg_to_rad;
using world::distance_to_polygon_boundary;
using world::distance_to_segment;
using world::dot;
using world::kMaterialCount;
using world::kPi;
using world::load_world;
using world::load_world_file;
using world::Material;
using world::norm;
using world::Obstacle;
using world::parse_material;
using world::parse_world;
using world::Person;
using world::point_in_polygon;
using world::polygon_self_intersects;
using world::rad_to_deg;
using world::Region;
using world::rotate;
using world::RunDefaults;
using world::segments_intersect;
using world::signed_area;
using world::Spawn;
using world::Vec2;
using world::World;
using world::WorldError;

}  // namespace tofpilot::sim

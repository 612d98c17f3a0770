// SPDX-License-Identifier: Apache-2.0
// Obstacles and bodies built in code, for the simulator's unit tests.
#pragma once

#include <utility>
#include <vector>

#include "tofpilot/sim/scene.hpp"
#include "tofpilot/sim/world_types.hpp"

namespace tofpilot::sim::testing {

inline Obstacle make_polygon(std::vector<Vec2> vertices, double z_min, double z_max,
                             Material material = Material::kWhite) {
  Obstacle o;
  o.kind = Obstacle::Kind::kPolygon;
  o.polygon = std::move(vertices);
  o.z_min_m = z_min;
  o.z_max_m = z_max;
  o.material = material;
  return o;
}

inline Obstacle make_box(double x0, double y0, double x1, double y1, double z_min, double z_max,
                         Material material = Material::kWhite) {
  return make_polygon({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, z_min, z_max, material);
}

inline Obstacle make_rotated_box(Vec2 center, double half_x, double half_y, double yaw,
                                 double z_min, double z_max, Material material = Material::kWhite) {
  std::vector<Vec2> v;
  for (const Vec2 corner : {Vec2{-half_x, -half_y}, Vec2{half_x, -half_y}, Vec2{half_x, half_y},
                            Vec2{-half_x, half_y}}) {
    v.push_back(center + rotate(corner, yaw));
  }
  return make_polygon(std::move(v), z_min, z_max, material);
}

inline Obstacle make_cylinder(Vec2 center, double radius, double z_min, double z_max,
                              Material material = Material::kBrown) {
  Obstacle o;
  o.kind = Obstacle::Kind::kCylinder;
  o.center = center;
  o.radius_m = radius;
  o.z_min_m = z_min;
  o.z_max_m = z_max;
  o.material = material;
  return o;
}

inline Body make_body(Vec2 center, double radius, double z_min, double z_max, TargetKind kind,
                      int id, Material material = Material::kBrown) {
  Body b;
  b.center = center;
  b.radius_m = radius;
  b.z_min_m = z_min;
  b.z_max_m = z_max;
  b.kind = kind;
  b.id = id;
  b.material = material;
  return b;
}

}  // namespace tofpilot::sim::testing

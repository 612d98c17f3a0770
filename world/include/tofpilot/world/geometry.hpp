// SPDX-License-Identifier: Apache-2.0
// Plane geometry of the simulator. World frame: x, y horizontal in metres, z up; yaw
// counter-clockwise from +x.
#pragma once

#include <cmath>
#include <span>
#include <vector>

namespace tofpilot::world {

inline constexpr double kPi = 3.14159265358979323846;
[[nodiscard]] constexpr double deg_to_rad(double deg) noexcept { return deg * kPi / 180.0; }
[[nodiscard]] constexpr double rad_to_deg(double rad) noexcept { return rad * 180.0 / kPi; }

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
  friend constexpr Vec2 operator+(Vec2 a, Vec2 b) noexcept { return {a.x + b.x, a.y + b.y}; }
  friend constexpr Vec2 operator-(Vec2 a, Vec2 b) noexcept { return {a.x - b.x, a.y - b.y}; }
  friend constexpr Vec2 operator*(Vec2 a, double s) noexcept { return {a.x * s, a.y * s}; }
  friend constexpr Vec2 operator*(double s, Vec2 a) noexcept { return {a.x * s, a.y * s}; }
  friend constexpr bool operator==(Vec2 a, Vec2 b) noexcept = default;
};

[[nodiscard]] constexpr double dot(Vec2 a, Vec2 b) noexcept { return a.x * b.x + a.y * b.y; }
[[nodiscard]] constexpr double cross(Vec2 a, Vec2 b) noexcept { return a.x * b.y - a.y * b.x; }
[[nodiscard]] inline double norm(Vec2 a) noexcept { return std::sqrt(a.x * a.x + a.y * a.y); }
[[nodiscard]] inline Vec2 rotate(Vec2 a, double yaw_rad) noexcept {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  return {c * a.x - s * a.y, s * a.x + c * a.y};
}

/// Axis-aligned box in the plane.
struct Aabb {
  Vec2 min{};
  Vec2 max{};
  [[nodiscard]] bool contains(Vec2 p) const noexcept {
    return p.x >= min.x && p.x <= max.x && p.y >= min.y && p.y <= max.y;
  }
};

/// Signed area (counter-clockwise positive) of a polygon given without the closing vertex.
[[nodiscard]] double signed_area(std::span<const Vec2> polygon) noexcept;
/// Point in polygon (even-odd rule); points on an edge may go either way.
[[nodiscard]] bool point_in_polygon(Vec2 p, std::span<const Vec2> polygon) noexcept;
/// Distance from `p` to the closed segment a-b.
[[nodiscard]] double distance_to_segment(Vec2 p, Vec2 a, Vec2 b) noexcept;
/// Distance from `p` to the polygon's boundary (0 on an edge); see point_in_polygon for inside.
[[nodiscard]] double distance_to_polygon_boundary(Vec2 p, std::span<const Vec2> polygon) noexcept;
/// True when the closed segments a-b and c-d intersect (touching counts).
[[nodiscard]] bool segments_intersect(Vec2 a, Vec2 b, Vec2 c, Vec2 d) noexcept;
/// True when two non-adjacent edges of the polygon intersect.
[[nodiscard]] bool polygon_self_intersects(std::span<const Vec2> polygon) noexcept;
[[nodiscard]] Aabb bounds_of(std::span<const Vec2> points) noexcept;

}  // namespace tofpilot::world

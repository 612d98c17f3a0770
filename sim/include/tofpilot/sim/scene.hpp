// SPDX-License-Identifier: Apache-2.0
// The world compiled for queries: 3-D ray casts (the ToF emulation) and body clearance (crash
// detection), with a uniform grid over the static obstacles so a query touches only nearby
// geometry.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "tofpilot/sim/world_types.hpp"

namespace tofpilot::sim {

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

/// What a ray or a body touched.
enum class TargetKind : std::uint8_t { kNone, kFloor, kCeiling, kObstacle, kPerson, kDrone };

/// A moving vertical cylinder: a person or a drone, refreshed by the engine every tick.
struct Body {
  Vec2 center{};
  double radius_m = 0.0;
  double z_min_m = 0.0;
  double z_max_m = 0.0;
  Material material = Material::kBrown;
  TargetKind kind = TargetKind::kPerson;
  int id = 0;  ///< person index or drone index
};

struct RayHit {
  TargetKind kind = TargetKind::kNone;
  int id = -1;           ///< obstacle, person or drone index; -1 for floor and ceiling
  double range_m = 0.0;  ///< along the (unit) ray
  Material material = Material::kBrown;
  /// |cos| of the angle between the ray and the surface normal (1 = normal incidence).
  double cos_incidence = 1.0;
};

/// Nearest static obstacle to a body, for crash detection and clearance metrics.
struct Clearance {
  double distance_m = 0.0;  ///< gap between the body's circle and the obstacle (<= 0: touching)
  int obstacle = -1;        ///< -1: nothing within the search radius
};

class Scene {
 public:
  /// `cell_m`: grid cell size of the static index.
  explicit Scene(const World& world, double cell_m = 0.5);

  [[nodiscard]] const World& world() const noexcept { return *world_; }

  /// Nearest surface along origin + t * dir (dir a unit vector), 0 < t <= max_range_m: floor,
  /// ceiling, static obstacles, then the given bodies. `skip` ignores one static obstacle
  /// (to continue a ray through glass). kind == kNone when nothing is hit.
  [[nodiscard]] RayHit cast(const Vec3& origin, const Vec3& dir, double max_range_m,
                            std::span<const Body> bodies, int skip_obstacle = -1) const noexcept;

  /// Gap between a body (circle of radius_m at `center`, spanning z_min..z_max) and the
  /// nearest static obstacle within `search_m` of it.
  [[nodiscard]] Clearance clearance(Vec2 center, double radius_m, double z_min_m, double z_max_m,
                                    double search_m) const noexcept;

  /// Appends the indices of the static obstacles whose footprint box comes within `range_m`
  /// of `center`, each once.
  void gather(Vec2 center, double range_m, std::vector<std::uint32_t>* out) const;
  /// Exact ray test of one static obstacle; updates *best when it is hit nearer than both
  /// best->range_m and max_t.
  void intersect_obstacle(int index, const Vec3& o, const Vec3& d, double max_t,
                          RayHit* best) const noexcept;
  /// Floor and ceiling only.
  [[nodiscard]] RayHit cast_planes(const Vec3& o, const Vec3& d, double max_range_m) const noexcept;

  /// Number of grid cells and stored cell->obstacle references (for tests and the bench).
  [[nodiscard]] std::size_t cell_count() const noexcept { return cells_.size(); }
  [[nodiscard]] std::size_t reference_count() const noexcept { return refs_.size(); }

 private:
  struct CellRange {
    std::uint32_t begin = 0;
    std::uint32_t end = 0;
  };
  // The steps of the constructor: the grid's cell size for the world's extent `all`, the
  // obstacles referenced per cell, the distance from each cell to the nearest occupied one.
  void choose_cell_size(const Aabb& all);
  void build_index();
  void build_empty_runs();
  // A fresh stamp for "each obstacle once" queries.
  std::uint32_t next_query() const noexcept;
  // Calls visit(obstacle index) once for every obstacle referenced by the cells within reach_m
  // (per axis) of center.
  template <typename Visit>
  void for_each_near(Vec2 center, double reach_m, Visit&& visit) const;

  const World* world_;
  double cell_m_;
  Vec2 origin_{};
  int nx_ = 0;
  int ny_ = 0;
  std::vector<CellRange> cells_;
  std::vector<std::uint32_t> refs_;
  std::vector<std::uint8_t> empty_run_;       // per cell: Chebyshev distance to an occupied cell
  std::vector<Aabb> boxes_;                   // per obstacle footprint
  std::vector<std::uint8_t> convex_;          // per obstacle: a convex polygon (Cyrus-Beck test)
  mutable std::vector<std::uint32_t> stamp_;  // per obstacle: last query that tested it
  mutable std::uint32_t query_ = 0;
};

/// Ray test of one moving body (vertical cylinder); updates *best like intersect_obstacle.
void intersect_body(const Body& body, const Vec3& o, const Vec3& d, double max_t,
                    RayHit* best) noexcept;

/// What one sensor can see from one pose: the static obstacles and bodies in range, binned by
/// bearing from the sensor, so each of a frame's hundreds of rays tests only the few things in
/// its direction. Built once per frame; cast() gives the same hits as Scene::cast.
class SceneView {
 public:
  static constexpr int kBins = 32;
  /// `half_angle_rad`: bearings covered either side of `heading_rad`; rays outside it fall
  /// back to Scene::cast.
  void build(const Scene& scene, Vec2 origin, double heading_rad, double half_angle_rad,
             double range_m, std::span<const Body> bodies);
  [[nodiscard]] RayHit cast(const Vec3& o, const Vec3& d, double max_range_m,
                            int skip_obstacle = -1) const noexcept;
  [[nodiscard]] std::size_t candidate_count() const noexcept { return candidates_.size(); }

 private:
  struct Candidate {
    int index;  // obstacle index, or body index when is_body
    bool is_body;
  };
  const Scene* scene_ = nullptr;
  std::span<const Body> bodies_;
  Vec2 origin_{};
  Vec2 heading_{};
  double half_angle_rad_ = 0.0;
  double half_tan_ = 1.0;
  double bin_width_ = 1.0;
  std::vector<std::uint32_t> gathered_;
  std::vector<Candidate> candidates_;
  std::vector<std::uint32_t> bin_items_;  // candidate ids, bin after bin
  std::array<std::uint32_t, kBins + 1> bin_begin_{};
};

}  // namespace tofpilot::sim

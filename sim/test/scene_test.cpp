// SPDX-License-Identifier: Apache-2.0
// Scene: 3-D ray casts (against hand-computed values and against a brute-force reference that
// does not use the grid), SceneView (the per-frame bearing bins), clearance and gather.
#include "tofpilot/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "test_worlds.hpp"

#include "tofpilot/sim/rng.hpp"
#include "tofpilot/sim/world_types.hpp"

namespace tofpilot::sim {
namespace {

using testing::make_body;
using testing::make_box;
using testing::make_cylinder;
using testing::make_polygon;
using testing::make_rotated_box;

constexpr double kEps = 1e-9;
constexpr double kMinRange = 1e-6;  // Scene's smallest accepted hit distance
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------
// World building

Vec3 unit(double x, double y, double z) {
  const double n = std::sqrt(x * x + y * y + z * z);
  return {x / n, y / n, z / n};
}

// Direction at azimuth `az` (from +x, counter-clockwise) and elevation `el`, radians.
Vec3 direction(double az, double el) {
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

// A world without floor (far below) or ceiling, so only what a test adds can be hit.
World open_world() {
  World w;
  w.floor_z_m = -1000.0;
  return w;
}

// ---------------------------------------------------------------------------------------------
// Brute-force reference: every obstacle and body, no grid, no Cyrus-Beck. A solid is
// (footprint) x [z_min, z_max]; the ray's parameter line is cut at every footprint-boundary
// crossing and slab plane, each piece is classified by its midpoint, and the first occupied
// piece's start is the hit. A solid the ray starts in (first occupied piece starting below
// kMinRange) is not seen, as in Scene.

struct RefHit {
  TargetKind kind = TargetKind::kNone;
  int id = -1;
  double t = kInf;
  double cos_incidence = 1.0;
  Material material = Material::kBrown;
};

struct Breakpoint {
  double t;
  double cos_incidence;  // of the surface crossed there
};

bool inside_polygon_ref(Vec2 p, const std::vector<Vec2>& poly) {
  // Winding number (independent of geometry.cpp's even-odd test).
  int winding = 0;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % n];
    const double side = cross(b - a, p - a);
    if (a.y <= p.y) {
      if (b.y > p.y && side > 0) ++winding;
    } else if (b.y <= p.y && side < 0) {
      --winding;
    }
  }
  return winding != 0;
}

// First entry into a vertical prism; `footprint_breaks` are the footprint-boundary crossings
// (t >= 0), `inside` classifies a plane point.
template <typename Inside>
std::optional<Breakpoint> first_entry(const Vec3& o, const Vec3& d, double z_min, double z_max,
                                      std::vector<Breakpoint> breaks, Inside inside) {
  if (d.z != 0.0) {
    for (const double z : {z_min, z_max}) {
      const double t = (z - o.z) / d.z;
      if (t > 0.0) breaks.push_back({t, std::abs(d.z)});
    }
  }
  breaks.push_back({0.0, 1.0});
  std::sort(breaks.begin(), breaks.end(),
            [](const Breakpoint& l, const Breakpoint& r) { return l.t < r.t; });
  for (std::size_t i = 0; i < breaks.size(); ++i) {
    const double t0 = breaks[i].t;
    const double t1 = i + 1 < breaks.size() ? breaks[i + 1].t : t0 + 1.0;
    if (t1 - t0 <= 0.0) continue;
    const double tm = 0.5 * (t0 + t1);
    const Vec3 p{o.x + d.x * tm, o.y + d.y * tm, o.z + d.z * tm};
    if (p.z >= z_min && p.z <= z_max && inside(Vec2{p.x, p.y})) return breaks[i];
  }
  return std::nullopt;
}

std::optional<Breakpoint> ref_polygon(const std::vector<Vec2>& poly, double z_min, double z_max,
                                      const Vec3& o, const Vec3& d) {
  const Vec2 o2{o.x, o.y}, d2{d.x, d.y};
  std::vector<Breakpoint> breaks;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
    const Vec2 e = b - a;
    const double den = cross(d2, e);
    if (den == 0.0) continue;
    const double t = cross(a - o2, e) / den;
    const double s = cross(a - o2, d2) / den;
    if (t >= 0.0 && s >= 0.0 && s <= 1.0) breaks.push_back({t, std::abs(cross(d2, e)) / norm(e)});
  }
  return first_entry(o, d, z_min, z_max, std::move(breaks),
                     [&](Vec2 p) { return inside_polygon_ref(p, poly); });
}

std::optional<Breakpoint> ref_cylinder(Vec2 c, double r, double z_min, double z_max, const Vec3& o,
                                       const Vec3& d) {
  const Vec2 o2{o.x, o.y}, d2{d.x, d.y};
  std::vector<Breakpoint> breaks;
  const double a = dot(d2, d2);
  if (a > 0.0) {
    const Vec2 f = o2 - c;
    const double b = 2.0 * dot(f, d2), cc = dot(f, f) - r * r;
    const double disc = b * b - 4.0 * a * cc;
    if (disc >= 0.0) {
      for (const double t : {(-b - std::sqrt(disc)) / (2 * a), (-b + std::sqrt(disc)) / (2 * a)}) {
        if (t < 0.0) continue;
        const Vec2 n = (o2 + d2 * t - c) * (1.0 / r);
        breaks.push_back({t, std::abs(dot(n, d2))});
      }
    }
  }
  return first_entry(o, d, z_min, z_max, std::move(breaks),
                     [&](Vec2 p) { return norm(p - c) <= r; });
}

struct Reference {
  std::vector<RefHit> candidates;  // every surface hit within range, any order
  [[nodiscard]] double nearest() const {
    double t = kInf;
    for (const RefHit& h : candidates) t = std::min(t, h.t);
    return t;
  }
};

Reference reference_cast(const World& w, const Vec3& o, const Vec3& d, double max_range,
                         const std::vector<Body>& bodies, int skip) {
  Reference ref;
  auto consider = [&](TargetKind kind, int id, const std::optional<Breakpoint>& bp, Material m) {
    if (bp && bp->t >= kMinRange && bp->t <= max_range) {
      ref.candidates.push_back({kind, id, bp->t, bp->cos_incidence, m});
    }
  };
  if (d.z < -1e-12) {
    const double t = (w.floor_z_m - o.z) / d.z;
    if (t > kMinRange && t <= max_range) {
      ref.candidates.push_back({TargetKind::kFloor, -1, t, std::abs(d.z), w.floor_material});
    }
  } else if (d.z > 1e-12 && w.ceiling_z_m) {
    const double t = (*w.ceiling_z_m - o.z) / d.z;
    if (t > kMinRange && t <= max_range) {
      ref.candidates.push_back({TargetKind::kCeiling, -1, t, std::abs(d.z), w.ceiling_material});
    }
  }
  for (std::size_t i = 0; i < w.obstacles.size(); ++i) {
    if (static_cast<int>(i) == skip) continue;
    const Obstacle& ob = w.obstacles[i];
    consider(TargetKind::kObstacle, static_cast<int>(i),
             ob.kind == Obstacle::Kind::kCylinder
                 ? ref_cylinder(ob.center, ob.radius_m, ob.z_min_m, ob.z_max_m, o, d)
                 : ref_polygon(ob.polygon, ob.z_min_m, ob.z_max_m, o, d),
             ob.material);
  }
  for (const Body& b : bodies) {
    consider(b.kind, b.id, ref_cylinder(b.center, b.radius_m, b.z_min_m, b.z_max_m, o, d),
             b.material);
  }
  return ref;
}

// Checks `hit` against the reference: the nearest surface (any of those tied within kEps).
::testing::AssertionResult matches_reference(const RayHit& hit, const Reference& ref) {
  const double t = ref.nearest();
  if (t == kInf) {
    if (hit.kind == TargetKind::kNone && hit.range_m == 0.0) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << "expected no hit, got kind " << static_cast<int>(hit.kind) << " id " << hit.id
           << " at " << hit.range_m;
  }
  std::string expected;
  for (const RefHit& c : ref.candidates) {
    if (c.t > t + kEps) continue;
    expected += " kind " + std::to_string(static_cast<int>(c.kind)) + " id " +
                std::to_string(c.id) + " at " + std::to_string(c.t) + ";";
    if (c.kind == hit.kind && c.id == hit.id && std::abs(hit.range_m - c.t) <= kEps &&
        std::abs(hit.cos_incidence - c.cos_incidence) <= 1e-6 && hit.material == c.material) {
      return ::testing::AssertionSuccess();
    }
  }
  return ::testing::AssertionFailure()
         << "got kind " << static_cast<int>(hit.kind) << " id " << hit.id << " at " << hit.range_m
         << " cos " << hit.cos_incidence << ", expected one of" << expected;
}

// For failure messages.
std::string describe(const World& w, int id) {
  if (id < 0 || id >= static_cast<int>(w.obstacles.size())) return "";
  const Obstacle& ob = w.obstacles[static_cast<std::size_t>(id)];
  std::string s = " obstacle " + std::to_string(id) + " z " + std::to_string(ob.z_min_m) + ".." +
                  std::to_string(ob.z_max_m);
  if (ob.kind == Obstacle::Kind::kCylinder) {
    s += " cylinder (" + std::to_string(ob.center.x) + ", " + std::to_string(ob.center.y) + ") r " +
         std::to_string(ob.radius_m);
  } else {
    s += " polygon";
    for (const Vec2 p : ob.polygon)
      s += " (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ")";
  }
  return s;
}

::testing::AssertionResult same_hit(const RayHit& a, const RayHit& b) {
  if (a.kind == b.kind && a.id == b.id && a.range_m == b.range_m && a.material == b.material &&
      a.cos_incidence == b.cos_incidence) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "kind " << static_cast<int>(a.kind) << "/" << static_cast<int>(b.kind) << " id " << a.id
         << "/" << b.id << " range " << a.range_m << "/" << b.range_m << " cos " << a.cos_incidence
         << "/" << b.cos_incidence;
}

// ---------------------------------------------------------------------------------------------
// Random worlds

// Star-shaped about `c` (angular gaps below 180 degrees keep it simple), counter-clockwise;
// with `convex`, all vertices on one circle.
std::vector<Vec2> random_star_polygon(Rng* rng, Vec2 c, double r_max, bool convex) {
  const int n = 4 + static_cast<int>(rng->uniform() * 9.0);
  std::vector<Vec2> v;
  const double phase = rng->uniform(0.0, 2.0 * kPi);
  for (int i = 0; i < n; ++i) {
    const double a = phase + 2.0 * kPi * (i + 0.5 * rng->uniform()) / n;
    const double r = convex ? r_max : rng->uniform(0.2, 1.0) * r_max;
    v.push_back(c + Vec2{r * std::cos(a), r * std::sin(a)});
  }
  return v;
}

// A rectilinear U (concave, with edges along the axes), counter-clockwise.
std::vector<Vec2> random_u_polygon(Rng* rng, Vec2 c, double size) {
  const double w = size * rng->uniform(0.5, 1.0), h = size * rng->uniform(0.5, 1.0);
  const double arm = w * rng->uniform(0.15, 0.4), base = h * rng->uniform(0.15, 0.5);
  std::vector<Vec2> v{{0, 0},          {w, 0},      {w, h},   {w - arm, h},
                      {w - arm, base}, {arm, base}, {arm, h}, {0, h}};
  const double yaw = rng->chance(0.5) ? 0.0 : rng->uniform(0.0, 2.0 * kPi);
  for (Vec2& p : v) p = c + rotate(p - Vec2{w / 2, h / 2}, yaw);
  return v;
}

struct RandomWorld {
  World world;
  std::vector<Body> bodies;
  double extent = 10.0;
  double cell = 0.5;
};

RandomWorld random_world(Rng* rng) {
  RandomWorld rw;
  const double extents[] = {3.0, 10.0, 40.0};
  const double cells[] = {0.1, 0.25, 0.5, 1.0, 3.0};
  rw.extent = extents[static_cast<int>(rng->uniform() * 3.0)];
  rw.cell = cells[static_cast<int>(rng->uniform() * 5.0)];
  World& w = rw.world;
  w.floor_z_m = rng->chance(0.3) ? -1000.0 : rng->uniform(-0.5, 0.2);
  if (rng->chance(0.5)) w.ceiling_z_m = rng->uniform(2.0, 4.0);
  w.floor_material = Material::kBrown;
  w.ceiling_material = Material::kWhite;
  const int n = 1 + static_cast<int>(rng->uniform() * 20.0);
  const double l = rw.extent;
  for (int i = 0; i < n; ++i) {
    const Vec2 c{rng->uniform(-l / 2, l / 2), rng->uniform(-l / 2, l / 2)};
    const double size = rng->uniform(0.02, l / 4);
    const double z_min = rng->uniform(-0.5, 2.0);
    const double z_max = z_min + rng->uniform(0.02, 3.0);
    const auto material = static_cast<Material>(static_cast<int>(rng->uniform() * 5.0));
    const double kind = rng->uniform();
    if (kind < 0.2) {
      w.obstacles.push_back(make_box(c.x, c.y, c.x + size * rng->uniform(0.05, 1.0),
                                     c.y + size * rng->uniform(0.05, 1.0), z_min, z_max, material));
    } else if (kind < 0.35) {  // thin rotated wall
      w.obstacles.push_back(make_rotated_box(c, size, rng->uniform(0.01, 0.1),
                                             rng->uniform(0, 2 * kPi), z_min, z_max, material));
    } else if (kind < 0.5) {
      w.obstacles.push_back(
          make_polygon(random_star_polygon(rng, c, size / 2, true), z_min, z_max, material));
    } else if (kind < 0.65) {
      w.obstacles.push_back(
          make_polygon(random_star_polygon(rng, c, size / 2, false), z_min, z_max, material));
    } else if (kind < 0.8) {
      w.obstacles.push_back(make_polygon(random_u_polygon(rng, c, size), z_min, z_max, material));
    } else {
      w.obstacles.push_back(make_cylinder(c, size / 4, z_min, z_max, material));
    }
  }
  const int bodies = static_cast<int>(rng->uniform() * 4.0);
  for (int i = 0; i < bodies; ++i) {
    const Vec2 c{rng->uniform(-l / 2, l / 2), rng->uniform(-l / 2, l / 2)};
    const double z_min = rng->uniform(-0.5, 1.5);
    rw.bodies.push_back(make_body(c, rng->uniform(0.05, 0.4), z_min,
                                  z_min + rng->uniform(0.05, 2.0),
                                  rng->chance(0.5) ? TargetKind::kPerson : TargetKind::kDrone, i));
  }
  return rw;
}

Vec3 random_direction(Rng* rng, const RandomWorld& rw, const Vec3& o) {
  const double u = rng->uniform();
  if (u < 0.05) return {0.0, 0.0, rng->chance(0.5) ? 1.0 : -1.0};  // vertical
  if (u < 0.10) {                                                  // along an axis
    const double s = rng->chance(0.5) ? 1.0 : -1.0;
    return rng->chance(0.5) ? Vec3{s, 0.0, 0.0} : Vec3{0.0, s, 0.0};
  }
  if (u < 0.20) return direction(rng->uniform(0, 2 * kPi), 0.0);  // horizontal
  if (u < 0.70 && !rw.world.obstacles.empty()) {                  // toward a point of some obstacle
    const auto i =
        static_cast<std::size_t>(rng->uniform() * static_cast<double>(rw.world.obstacles.size()));
    const Obstacle& ob = rw.world.obstacles[i];
    Vec2 target = ob.center;
    if (ob.kind == Obstacle::Kind::kPolygon) {
      const Vec2 a = ob.polygon[static_cast<std::size_t>(rng->uniform() *
                                                         static_cast<double>(ob.polygon.size()))];
      // Near a vertex (exact vertices would make touching-a-corner ties).
      const Aabb b = bounds_of(ob.polygon);
      target = a + ((b.min + b.max) * 0.5 - a) * rng->uniform(-0.05, 0.3) +
               Vec2{rng->uniform(-1e-3, 1e-3), rng->uniform(-1e-3, 1e-3)};
    }
    const double z = rng->uniform(ob.z_min_m - 0.5, ob.z_max_m + 0.5);
    return unit(target.x - o.x, target.y - o.y, z - o.z);
  }
  return direction(rng->uniform(0, 2 * kPi), std::asin(rng->uniform(-1.0, 1.0)));
}

Vec3 random_origin(Rng* rng, const RandomWorld& rw) {
  const double l = rw.extent;
  const double reach = rng->chance(0.25) ? 2.0 * l : 0.6 * l;  // some start far outside the grid
  return {rng->uniform(-reach, reach), rng->uniform(-reach, reach), rng->uniform(-0.6, 4.0)};
}

// ---------------------------------------------------------------------------------------------
// Scene::cast, hand-computed cases

TEST(SceneCast, BoxFaceOn) {
  World w = open_world();
  w.obstacles.push_back(make_box(2.0, -1.0, 3.0, 1.0, 0.0, 2.0, Material::kBlack));
  const Scene scene(w);
  const RayHit hit = scene.cast({0.0, 0.0, 1.0}, {1.0, 0.0, 0.0}, 10.0, {});
  EXPECT_EQ(hit.kind, TargetKind::kObstacle);
  EXPECT_EQ(hit.id, 0);
  EXPECT_NEAR(hit.range_m, 2.0, kEps);
  EXPECT_NEAR(hit.cos_incidence, 1.0, kEps);
  EXPECT_EQ(hit.material, Material::kBlack);
  // From the other side, the far face.
  const RayHit back = scene.cast({5.0, 0.5, 1.0}, {-1.0, 0.0, 0.0}, 10.0, {});
  EXPECT_EQ(back.kind, TargetKind::kObstacle);
  EXPECT_NEAR(back.range_m, 2.0, kEps);
  // Beside the box: nothing.
  const RayHit beside = scene.cast({0.0, 1.01, 1.0}, {1.0, 0.0, 0.0}, 10.0, {});
  EXPECT_EQ(beside.kind, TargetKind::kNone);
  EXPECT_EQ(beside.id, -1);
  EXPECT_EQ(beside.range_m, 0.0);
}

TEST(SceneCast, BoxAtAnAngle) {
  World w = open_world();
  w.obstacles.push_back(make_box(2.0, -5.0, 3.0, 5.0, 0.0, 3.0));
  const Scene scene(w);
  for (const double az_deg : {10.0, 30.0, -55.0}) {
    for (const double el_deg : {0.0, 20.0, -15.0}) {
      const double az = deg_to_rad(az_deg), el = deg_to_rad(el_deg);
      const Vec3 d = direction(az, el);
      const RayHit hit = scene.cast({0.0, 0.0, 1.0}, d, 10.0, {});
      ASSERT_EQ(hit.kind, TargetKind::kObstacle) << az_deg << " " << el_deg;
      EXPECT_NEAR(hit.range_m, 2.0 / d.x, kEps) << az_deg << " " << el_deg;
      // The face's normal is -x: cos = |d.x| = cos(el) cos(az).
      EXPECT_NEAR(hit.cos_incidence, std::cos(el) * std::cos(az), kEps);
    }
  }
  // A box rotated by 30 degrees, met head-on along its face normal and at 30 degrees off it.
  World r = open_world();
  r.obstacles.push_back(make_rotated_box({4.0, 0.0}, 0.5, 0.5, deg_to_rad(30.0), 0.0, 2.0));
  const Scene rotated(r);
  const Vec2 normal = rotate({-1.0, 0.0}, deg_to_rad(30.0));  // outward normal of the -x face
  const Vec2 face_centre = Vec2{4.0, 0.0} + normal * 0.5;
  const Vec2 from = face_centre + normal * 2.0;
  const RayHit head_on = rotated.cast({from.x, from.y, 1.0}, {-normal.x, -normal.y, 0.0}, 10, {});
  EXPECT_NEAR(head_on.range_m, 2.0, kEps);
  EXPECT_NEAR(head_on.cos_incidence, 1.0, kEps);
  const Vec2 oblique = rotate(Vec2{-normal.x, -normal.y}, deg_to_rad(30.0));
  const Vec2 start = face_centre - oblique * 1.5;
  const RayHit off = rotated.cast({start.x, start.y, 1.0}, {oblique.x, oblique.y, 0.0}, 10, {});
  EXPECT_NEAR(off.range_m, 1.5, kEps);
  EXPECT_NEAR(off.cos_incidence, std::cos(deg_to_rad(30.0)), kEps);
}

TEST(SceneCast, Cylinder) {
  World w = open_world();
  w.obstacles.push_back(make_cylinder({3.0, 0.0}, 0.5, 0.0, 2.0, Material::kMetal));
  const Scene scene(w);
  const RayHit centre = scene.cast({0.0, 0.0, 1.0}, {1.0, 0.0, 0.0}, 10.0, {});
  EXPECT_EQ(centre.kind, TargetKind::kObstacle);
  EXPECT_EQ(centre.material, Material::kMetal);
  EXPECT_NEAR(centre.range_m, 2.5, kEps);  // distance - radius
  EXPECT_NEAR(centre.cos_incidence, 1.0, kEps);
  // Offset by 0.3: enters at x = 3 - 0.4, normal (-0.8, 0.6).
  const RayHit offset = scene.cast({0.0, 0.3, 1.0}, {1.0, 0.0, 0.0}, 10.0, {});
  EXPECT_NEAR(offset.range_m, 2.6, kEps);
  EXPECT_NEAR(offset.cos_incidence, 0.8, kEps);
  // From another bearing, the range is still distance - radius.
  const Vec3 d = unit(-1.0, 2.0, 0.0);
  const RayHit diagonal = scene.cast({3.0 + 3.0, 0.0 - 6.0, 0.5}, d, 10.0, {});
  EXPECT_NEAR(diagonal.range_m, std::hypot(3.0, 6.0) - 0.5, kEps);
  // Nearly tangent: just inside hits at a grazing angle, just outside misses.
  const RayHit grazing = scene.cast({0.0, 0.4999, 1.0}, {1.0, 0.0, 0.0}, 10.0, {});
  EXPECT_EQ(grazing.kind, TargetKind::kObstacle);
  EXPECT_NEAR(grazing.range_m, 3.0 - std::sqrt(0.25 - 0.4999 * 0.4999), kEps);
  EXPECT_LT(grazing.cos_incidence, 0.03);
  EXPECT_EQ(scene.cast({0.0, 0.5001, 1.0}, {1.0, 0.0, 0.0}, 10.0, {}).kind, TargetKind::kNone);
  // Above the top and below the bottom: nothing; from above, the top face.
  EXPECT_EQ(scene.cast({0.0, 0.0, 2.1}, {1.0, 0.0, 0.0}, 10.0, {}).kind, TargetKind::kNone);
  EXPECT_EQ(scene.cast({0.0, 0.0, -0.1}, {1.0, 0.0, 0.0}, 10.0, {}).kind, TargetKind::kNone);
  const Vec3 down = unit(3.0, 0.0, -1.0);  // reaches z = 2 at x = 3
  const RayHit top = scene.cast({0.0, 0.0, 3.0}, down, 10.0, {});
  EXPECT_NEAR(top.range_m, std::hypot(3.0, 1.0), kEps);
  EXPECT_NEAR(top.cos_incidence, std::abs(down.z), kEps);
}

// U-shaped footprint: arms x in [0,1] and [2,3] for y in [1,3], joined by a base y in [0,1].
World u_world() {
  World w = open_world();
  w.obstacles.push_back(
      make_polygon({{0, 0}, {3, 0}, {3, 3}, {2, 3}, {2, 1}, {1, 1}, {1, 3}, {0, 3}}, 0.0, 2.0,
                   Material::kWhite));
  return w;
}

TEST(SceneCast, ConcavePolygonFirstEntry) {
  const World w = u_world();
  const Scene scene(w, 0.4);
  // Along y = 2 from the left: enters the left arm, leaves it, re-enters the right arm.
  const RayHit from_left = scene.cast({-1.0, 2.0, 1.0}, {1.0, 0.0, 0.0}, 10.0, {});
  EXPECT_EQ(from_left.kind, TargetKind::kObstacle);
  EXPECT_NEAR(from_left.range_m, 1.0, kEps);
  // From the notch, each way: the inner faces of the arms.
  EXPECT_NEAR(scene.cast({1.5, 2.0, 1.0}, {1.0, 0.0, 0.0}, 10.0, {}).range_m, 0.5, kEps);
  EXPECT_NEAR(scene.cast({1.3, 2.0, 1.0}, {-1.0, 0.0, 0.0}, 10.0, {}).range_m, 0.3, kEps);
  // Down into the notch from above the U: the base's inner face at y = 1.
  const RayHit into_notch = scene.cast({1.5, 5.0, 1.0}, {0.0, -1.0, 0.0}, 10.0, {});
  EXPECT_NEAR(into_notch.range_m, 4.0, kEps);
  // Diagonally through the notch's opening, exiting at the right arm's inner face (x = 2).
  const Vec3 d = unit(1.0, -1.0, 0.0);
  const RayHit diagonal = scene.cast({1.2, 3.5, 1.0}, d, 10.0, {});
  EXPECT_NEAR(diagonal.range_m, 0.8 * std::sqrt(2.0), kEps);
  EXPECT_NEAR(diagonal.cos_incidence, std::sqrt(0.5), kEps);
  // Steeply down onto the left arm's top edge (y = 3) at x = 0.5.
  const Vec3 steep = unit(1.0, -2.0, 0.0);
  const RayHit top_edge = scene.cast({0.0, 4.0, 1.0}, steep, 10.0, {});
  EXPECT_NEAR(top_edge.range_m, std::hypot(0.5, 1.0), kEps);
  EXPECT_NEAR(top_edge.cos_incidence, 2.0 / std::sqrt(5.0), kEps);
}

TEST(SceneCast, HeightRangesOverALowBoxAndUnderATable) {
  World w = open_world();
  w.obstacles.push_back(make_box(2.0, -1.0, 3.0, 1.0, 0.0, 0.5));   // 0: low box
  w.obstacles.push_back(make_box(4.0, -1.0, 6.0, 1.0, 0.7, 0.75));  // 1: table top
  w.obstacles.push_back(make_box(8.0, -5.0, 8.2, 5.0, 0.0, 3.0));   // 2: wall
  const Scene scene(w);
  // At 0.6 m: over the box, under the table top, into the wall.
  const RayHit level = scene.cast({0.0, 0.0, 0.6}, {1.0, 0.0, 0.0}, 20.0, {});
  EXPECT_EQ(level.id, 2);
  EXPECT_NEAR(level.range_m, 8.0, kEps);
  // At the box's top height (closed interval) and at the table top's: those are hit.
  EXPECT_EQ(scene.cast({0.0, 0.0, 0.5}, {1.0, 0.0, 0.0}, 20.0, {}).id, 0);
  EXPECT_EQ(scene.cast({3.5, 0.0, 0.72}, {1.0, 0.0, 0.0}, 20.0, {}).id, 1);
  // Rising from 0.6 m to meet the table's underside (z = 0.7) at x = 4.5: horizontal face.
  const Vec3 up = unit(4.5, 0.0, 0.1);
  const RayHit under = scene.cast({0.0, 0.0, 0.6}, up, 20.0, {});
  EXPECT_EQ(under.id, 1);
  EXPECT_NEAR(under.range_m, std::hypot(4.5, 0.1), kEps);
  EXPECT_NEAR(under.cos_incidence, std::abs(up.z), kEps);
  // Descending onto the low box's top at x = 2.5.
  const Vec3 down = unit(2.5, 0.0, -0.5);
  const RayHit onto = scene.cast({0.0, 0.0, 1.0}, down, 20.0, {});
  EXPECT_EQ(onto.id, 0);
  EXPECT_NEAR(onto.range_m, std::hypot(2.5, 0.5), kEps);
  EXPECT_NEAR(onto.cos_incidence, std::abs(down.z), kEps);
  // Rising so it passes the table's side edge (x = 4) below z = 0.7 but enters through the
  // underside: z(4) = 0.6 + 4 * 0.02 = 0.68.
  const Vec3 shallow = unit(1.0, 0.0, 0.02);
  const RayHit side = scene.cast({0.0, 0.0, 0.6}, shallow, 20.0, {});
  EXPECT_EQ(side.id, 1);
  EXPECT_NEAR(side.range_m, 5.0 * std::hypot(1.0, 0.02), 1e-9);
  EXPECT_NEAR(side.cos_incidence, std::abs(shallow.z), kEps);
  // Rising so it meets the table's side face (z(4) in [0.7, 0.75]): vertical face.
  const Vec3 steeper = unit(1.0, 0.0, 0.03);
  const RayHit face = scene.cast({0.0, 0.0, 0.6}, steeper, 20.0, {});
  EXPECT_EQ(face.id, 1);
  EXPECT_NEAR(face.range_m, 4.0 * std::hypot(1.0, 0.03), kEps);
  EXPECT_NEAR(face.cos_incidence, steeper.x, kEps);
}

TEST(SceneCast, FloorAndCeiling) {
  World w;
  w.floor_z_m = 0.0;
  w.floor_material = Material::kBrown;
  w.ceiling_z_m = 2.5;
  w.ceiling_material = Material::kWhite;
  const Scene scene(w);  // no obstacles at all
  const Vec3 down = direction(0.3, deg_to_rad(-30.0));
  const RayHit floor = scene.cast({0.0, 0.0, 1.0}, down, 10.0, {});
  EXPECT_EQ(floor.kind, TargetKind::kFloor);
  EXPECT_EQ(floor.id, -1);
  EXPECT_EQ(floor.material, Material::kBrown);
  EXPECT_NEAR(floor.range_m, 2.0, kEps);
  EXPECT_NEAR(floor.cos_incidence, 0.5, kEps);
  const RayHit ceiling = scene.cast({0.0, 0.0, 1.0}, direction(-2.0, deg_to_rad(30.0)), 10.0, {});
  EXPECT_EQ(ceiling.kind, TargetKind::kCeiling);
  EXPECT_EQ(ceiling.material, Material::kWhite);
  EXPECT_NEAR(ceiling.range_m, 3.0, kEps);
  EXPECT_NEAR(ceiling.cos_incidence, 0.5, kEps);
  EXPECT_EQ(scene.cast({0.0, 0.0, 1.0}, {1.0, 0.0, 0.0}, 1e6, {}).kind, TargetKind::kNone);
  // Open sky.
  World sky;
  const Scene open(sky);
  EXPECT_EQ(open.cast({0.0, 0.0, 1.0}, {0.0, 0.0, 1.0}, 1e6, {}).kind, TargetKind::kNone);
  EXPECT_EQ(open.cast({0.0, 0.0, 1.0}, {0.0, 0.0, -1.0}, 1e6, {}).kind, TargetKind::kFloor);
  // cast_planes alone, and planes farther than an obstacle lose.
  EXPECT_EQ(scene.cast_planes({0.0, 0.0, 1.0}, down, 10.0).kind, TargetKind::kFloor);
  w.obstacles.push_back(make_box(1.0, -1.0, 1.5, 1.0, 0.0, 2.0));
  const Scene with_box(w);
  const RayHit box_first =
      with_box.cast({0.0, 0.0, 1.0}, direction(0.0, deg_to_rad(-30.0)), 10, {});
  EXPECT_EQ(box_first.kind, TargetKind::kObstacle);
  EXPECT_NEAR(box_first.range_m, 1.0 / std::cos(deg_to_rad(30.0)), kEps);
}

TEST(SceneCast, MaxRangeCutOff) {
  World w;
  w.floor_z_m = 0.0;
  w.obstacles.push_back(make_box(2.0, -1.0, 3.0, 1.0, 0.0, 2.0));
  const Scene scene(w);
  const Vec3 o{0.0, 0.0, 1.0};
  EXPECT_EQ(scene.cast(o, {1.0, 0.0, 0.0}, 1.999, {}).kind, TargetKind::kNone);
  EXPECT_EQ(scene.cast(o, {1.0, 0.0, 0.0}, 1.999, {}).range_m, 0.0);
  EXPECT_EQ(scene.cast(o, {1.0, 0.0, 0.0}, 2.0, {}).kind, TargetKind::kObstacle);  // t <= max
  const Vec3 down = direction(kPi, deg_to_rad(-30.0));                             // floor at 2
  EXPECT_EQ(scene.cast(o, down, 1.999, {}).kind, TargetKind::kNone);
  EXPECT_EQ(scene.cast(o, down, 2.001, {}).kind, TargetKind::kFloor);
  const std::vector<Body> person{make_body({-3.0, 0.0}, 0.2, 0.0, 1.8, TargetKind::kPerson, 4)};
  EXPECT_EQ(scene.cast(o, {-1.0, 0.0, 0.0}, 2.7, person).kind, TargetKind::kNone);
  EXPECT_EQ(scene.cast(o, {-1.0, 0.0, 0.0}, 2.81, person).kind, TargetKind::kPerson);
}

TEST(SceneCast, SkipObstacle) {
  World w = open_world();
  w.obstacles.push_back(make_box(2.0, -1.0, 2.01, 1.0, 0.0, 2.0, Material::kGlass));  // 0
  w.obstacles.push_back(make_box(4.0, -1.0, 5.0, 1.0, 0.0, 2.0));                     // 1
  const Scene scene(w);
  const Vec3 o{0.0, 0.0, 1.0}, d{1.0, 0.0, 0.0};
  EXPECT_EQ(scene.cast(o, d, 10.0, {}).id, 0);
  EXPECT_EQ(scene.cast(o, d, 10.0, {}, 0).id, 1);
  EXPECT_NEAR(scene.cast(o, d, 10.0, {}, 0).range_m, 4.0, kEps);
  EXPECT_EQ(scene.cast(o, d, 10.0, {}, 1).id, 0);
  EXPECT_EQ(scene.cast(o, d, 10.0, {}, 7).id, 0);
  // Skipping the only obstacle on the line: nothing.
  EXPECT_EQ(scene.cast({3.0, 0.0, 1.0}, d, 10.0, {}, 1).kind, TargetKind::kNone);
}

TEST(SceneCast, OriginInsideAFootprint) {
  World w = open_world();
  w.obstacles.push_back(make_box(-1.0, -1.0, 1.0, 1.0, 0.5, 1.5));   // 0: around the origin
  w.obstacles.push_back(make_box(3.0, -5.0, 3.5, 5.0, 0.0, 3.0));    // 1: wall ahead
  w.obstacles.push_back(make_cylinder({-3.0, 0.0}, 1.0, 0.0, 3.0));  // 2: behind
  const Scene scene(w);
  // Inside the box at its height: the box is not seen (the ray leaves it), the wall is.
  const RayHit out = scene.cast({0.0, 0.0, 1.0}, {1.0, 0.0, 0.0}, 10.0, {});
  EXPECT_EQ(out.id, 1);
  EXPECT_NEAR(out.range_m, 3.0, kEps);
  // Inside the footprint but below the box: its underside, straight up and at an angle.
  const RayHit up = scene.cast({0.2, 0.3, 0.2}, {0.0, 0.0, 1.0}, 10.0, {});
  EXPECT_EQ(up.id, 0);
  EXPECT_NEAR(up.range_m, 0.3, kEps);
  EXPECT_NEAR(up.cos_incidence, 1.0, kEps);
  const Vec3 slant = unit(1.0, 0.0, 1.0);
  const RayHit slanted = scene.cast({0.0, 0.0, 0.2}, slant, 10.0, {});
  EXPECT_EQ(slanted.id, 0);
  EXPECT_NEAR(slanted.range_m, 0.3 * std::sqrt(2.0), kEps);
  // Inside the cylinder: it is not seen, the box beyond it is (through its -x face).
  const RayHit from_cyl = scene.cast({-3.0, 0.0, 1.0}, {1.0, 0.0, 0.0}, 10.0, {});
  EXPECT_EQ(from_cyl.id, 0);
  EXPECT_NEAR(from_cyl.range_m, 2.0, kEps);
  // A concave footprint the ray starts in is not seen at all, even where the ray re-enters it
  // (consistent with the convex case: a solid the ray starts in is ignored).
  const World u = u_world();
  const Scene u_scene(u);
  EXPECT_EQ(u_scene.cast({0.5, 2.0, 1.0}, {1.0, 0.0, 0.0}, 10.0, {}).kind, TargetKind::kNone);
}

TEST(SceneCast, BodiesNearerAndFartherThanObstacles) {
  World w = open_world();
  w.obstacles.push_back(make_box(5.0, -10.0, 5.5, 10.0, 0.0, 3.0));
  const Scene scene(w);
  const std::vector<Body> bodies{
      make_body({3.0, 0.0}, 0.2, 0.0, 1.8, TargetKind::kPerson, 2, Material::kBlack),
      make_body({7.0, 0.0}, 0.3, 0.0, 1.8, TargetKind::kPerson, 5),
      make_body({2.0, 2.0}, 0.05, 0.95, 1.0, TargetKind::kDrone, 1, Material::kWhite)};
  const Vec3 o{0.0, 0.0, 1.0};
  const RayHit person = scene.cast(o, {1.0, 0.0, 0.0}, 10.0, bodies);
  EXPECT_EQ(person.kind, TargetKind::kPerson);
  EXPECT_EQ(person.id, 2);
  EXPECT_EQ(person.material, Material::kBlack);
  EXPECT_NEAR(person.range_m, 2.8, kEps);
  EXPECT_NEAR(person.cos_incidence, 1.0, kEps);
  // Over the person's head: the wall (the person behind the wall is hidden).
  const RayHit over = scene.cast({0.0, 0.0, 2.0}, {1.0, 0.0, 0.0}, 10.0, bodies);
  EXPECT_EQ(over.kind, TargetKind::kObstacle);
  EXPECT_NEAR(over.range_m, 5.0, kEps);
  // The drone, thin in z: seen at its height only.
  const Vec3 d = unit(1.0, 1.0, 0.0);
  const RayHit drone = scene.cast({0.0, 0.0, 0.97}, d, 10.0, bodies);
  EXPECT_EQ(drone.kind, TargetKind::kDrone);
  EXPECT_EQ(drone.id, 1);
  EXPECT_NEAR(drone.range_m, 2.0 * std::sqrt(2.0) - 0.05, kEps);
  EXPECT_EQ(scene.cast({0.0, 0.0, 1.1}, d, 10.0, bodies).kind, TargetKind::kObstacle);
  // A body's top from above.
  const Vec3 down = unit(2.0, 2.0, -0.2);
  const RayHit top = scene.cast({0.0, 0.0, 1.2}, down, 10.0, bodies);
  EXPECT_EQ(top.kind, TargetKind::kDrone);
  EXPECT_NEAR(top.cos_incidence, std::abs(down.z), kEps);
  // A body nearer than the floor.
  World floor_world;
  const Scene floor_scene(floor_world);
  const RayHit near_floor =
      floor_scene.cast({0.0, 0.0, 1.0}, unit(1.0, 0.0, -0.2), 10.0, {bodies.data(), 1});
  EXPECT_EQ(near_floor.kind, TargetKind::kPerson);
}

TEST(SceneCast, RaysFromOutsideTheGrid) {
  World w = open_world();
  w.obstacles.push_back(make_box(0.0, 0.0, 1.0, 1.0, 0.0, 2.0));    // 0
  w.obstacles.push_back(make_box(9.0, 9.0, 10.0, 10.0, 0.0, 2.0));  // 1
  w.obstacles.push_back(make_cylinder({5.0, 5.0}, 0.3, 0.0, 2.0));  // 2
  const Scene scene(w, 0.25);
  // From the left, along y = 5: the cylinder.
  const RayHit cyl = scene.cast({-20.0, 5.0, 1.0}, {1.0, 0.0, 0.0}, 100.0, {});
  EXPECT_EQ(cyl.id, 2);
  EXPECT_NEAR(cyl.range_m, 24.7, kEps);
  // From far away along y = x + 0.5, both ways (entering through a side face each time).
  const Vec3 diag = unit(1.0, 1.0, 0.0);
  const RayHit first = scene.cast({-50.0, -49.5, 1.0}, diag, 200.0, {});
  EXPECT_EQ(first.id, 0);
  EXPECT_NEAR(first.range_m, 50.0 * std::sqrt(2.0), kEps);
  const RayHit last = scene.cast({60.0, 60.5, 1.0}, {-diag.x, -diag.y, 0.0}, 200.0, {});
  EXPECT_EQ(last.id, 1);
  EXPECT_NEAR(last.range_m, 50.5 * std::sqrt(2.0), kEps);
  // Entering through the grid's top edge, going down.
  EXPECT_EQ(scene.cast({0.5, 30.0, 1.0}, {0.0, -1.0, 0.0}, 100.0, {}).id, 0);
  // Outside, pointing away; outside, passing beside the grid; too short to reach it.
  EXPECT_EQ(scene.cast({-5.0, 5.0, 1.0}, {-1.0, 0.0, 0.0}, 100.0, {}).kind, TargetKind::kNone);
  EXPECT_EQ(scene.cast({-5.0, 12.0, 1.0}, {1.0, 0.0, 0.0}, 100.0, {}).kind, TargetKind::kNone);
  EXPECT_EQ(scene.cast({-5.0, 5.0, 1.0}, {1.0, 0.0, 0.0}, 9.0, {}).kind, TargetKind::kNone);
  // A body outside the grid is still found.
  const std::vector<Body> body{make_body({-10.0, 20.0}, 0.5, 0.0, 2.0, TargetKind::kPerson, 0)};
  const RayHit person = scene.cast({-10.0, 30.0, 1.0}, {0.0, -1.0, 0.0}, 100.0, body);
  EXPECT_EQ(person.kind, TargetKind::kPerson);
  EXPECT_NEAR(person.range_m, 9.5, kEps);
}

TEST(SceneCast, VerticalRays) {
  World w;
  w.floor_z_m = 0.0;
  w.ceiling_z_m = 3.0;
  w.obstacles.push_back(make_box(0.0, 0.0, 2.0, 1.0, 0.7, 0.75));   // 0: table top
  w.obstacles.push_back(make_box(3.0, 0.0, 4.0, 1.0, 0.0, 0.4));    // 1: low box
  w.obstacles.push_back(make_cylinder({6.0, 0.5}, 0.3, 1.0, 2.0));  // 2: hanging cylinder
  const Scene scene(w, 0.5);
  const Vec3 up{0.0, 0.0, 1.0}, down{0.0, 0.0, -1.0};
  const RayHit under = scene.cast({1.0, 0.5, 0.3}, up, 10.0, {});
  EXPECT_EQ(under.id, 0);
  EXPECT_NEAR(under.range_m, 0.4, kEps);
  EXPECT_NEAR(under.cos_incidence, 1.0, kEps);
  const RayHit onto = scene.cast({3.5, 0.5, 2.0}, down, 10.0, {});
  EXPECT_EQ(onto.id, 1);
  EXPECT_NEAR(onto.range_m, 1.6, kEps);
  const RayHit cyl = scene.cast({6.1, 0.6, 0.2}, up, 10.0, {});
  EXPECT_EQ(cyl.id, 2);
  EXPECT_NEAR(cyl.range_m, 0.8, kEps);
  // Beside everything (inside and outside the grid): floor and ceiling.
  EXPECT_EQ(scene.cast({2.5, 0.5, 1.0}, up, 10.0, {}).kind, TargetKind::kCeiling);
  EXPECT_EQ(scene.cast({2.5, 0.5, 1.0}, down, 10.0, {}).kind, TargetKind::kFloor);
  EXPECT_NEAR(scene.cast({-7.0, 9.0, 1.0}, down, 10.0, {}).range_m, 1.0, kEps);
  // Almost vertical (a few nanometres per metre sideways) behaves the same.
  const Vec3 nearly = unit(3e-9, -2e-9, 1.0);
  EXPECT_EQ(scene.cast({1.0, 0.5, 0.3}, nearly, 10.0, {}).id, 0);
  // Under a body: its underside.
  const std::vector<Body> drone{make_body({8.0, 0.5}, 0.1, 1.5, 1.6, TargetKind::kDrone, 3)};
  const RayHit below_drone = scene.cast({8.02, 0.5, 1.0}, up, 10.0, drone);
  EXPECT_EQ(below_drone.kind, TargetKind::kDrone);
  EXPECT_NEAR(below_drone.range_m, 0.5, kEps);
  EXPECT_NEAR(below_drone.cos_incidence, 1.0, kEps);
}

// ---------------------------------------------------------------------------------------------
// Scene::cast against the brute-force reference

TEST(SceneCastProperty, MatchesBruteForceOnRandomWorlds) {
  Rng rng(20240611);
  int hits = 0, obstacle_hits = 0, rays = 0;
  for (int world_index = 0; world_index < 300; ++world_index) {
    const RandomWorld rw = random_world(&rng);
    const Scene scene(rw.world, rw.cell);
    for (int k = 0; k < 80; ++k) {
      const Vec3 o = random_origin(&rng, rw);
      const Vec3 d = random_direction(&rng, rw, o);
      const double max_range = rng.chance(0.1) ? 1e4 : rng.uniform(0.05, 2.0 * rw.extent);
      const int skip = rng.chance(0.2) ? static_cast<int>(rng.uniform() * 20.0) : -1;
      const RayHit hit = scene.cast(o, d, max_range, rw.bodies, skip);
      const Reference ref = reference_cast(rw.world, o, d, max_range, rw.bodies, skip);
      ASSERT_TRUE(matches_reference(hit, ref))
          << "world " << world_index << " ray " << k << " o (" << o.x << ", " << o.y << ", " << o.z
          << ") d (" << d.x << ", " << d.y << ", " << d.z << ") max " << max_range << " skip "
          << skip << " cell " << rw.cell << describe(rw.world, hit.id);
      ++rays;
      if (hit.kind != TargetKind::kNone) ++hits;
      if (hit.kind == TargetKind::kObstacle) ++obstacle_hits;
    }
  }
  // The sample must exercise hits and misses alike.
  EXPECT_GT(obstacle_hits, rays / 5);
  EXPECT_LT(hits, rays * 9 / 10);
}

// Long thin rays across a large, sparse world: mostly empty cells, so the walk jumps.
TEST(SceneCastProperty, SparseWorldsWithLongJumps) {
  Rng rng(77);
  for (int world_index = 0; world_index < 60; ++world_index) {
    World w = open_world();
    const int n = 2 + static_cast<int>(rng.uniform() * 6.0);
    for (int i = 0; i < n; ++i) {
      const Vec2 c{rng.uniform(-100, 100), rng.uniform(-100, 100)};
      if (rng.chance(0.5)) {
        w.obstacles.push_back(make_cylinder(c, rng.uniform(0.05, 1.0), 0.0, 2.0));
      } else {
        w.obstacles.push_back(make_rotated_box(c, rng.uniform(0.05, 2.0), rng.uniform(0.05, 2.0),
                                               rng.uniform(0, kPi), 0.0, 2.0));
      }
    }
    const Scene scene(w, rng.chance(0.5) ? 0.25 : 0.5);
    for (int k = 0; k < 200; ++k) {
      const Vec3 o{rng.uniform(-150, 150), rng.uniform(-150, 150), 1.0};
      const Obstacle& target =
          w.obstacles[static_cast<std::size_t>(rng.uniform() * static_cast<double>(n))];
      const Vec2 aim =
          (target.kind == Obstacle::Kind::kCylinder ? target.center : target.polygon[0]) +
          Vec2{rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5)};
      const Vec3 d = unit(aim.x - o.x, aim.y - o.y, rng.uniform(-0.002, 0.002));
      const RayHit hit = scene.cast(o, d, 1000.0, {});
      ASSERT_TRUE(matches_reference(hit, reference_cast(w, o, d, 1000.0, {}, -1)))
          << "world " << world_index << " ray " << k;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// SceneView

World view_world() {
  World w;
  w.floor_z_m = 0.0;
  w.ceiling_z_m = 2.6;
  w.obstacles.push_back(make_box(3.0, -4.0, 3.3, 4.0, 0.0, 2.6));                      // 0
  w.obstacles.push_back(make_box(1.5, 0.5, 1.51, 1.5, 0.0, 2.6, Material::kGlass));    // 1
  w.obstacles.push_back(make_cylinder({1.0, -0.6}, 0.1, 0.0, 1.2, Material::kMetal));  // 2
  w.obstacles.push_back(make_box(-3.0, -1.0, -2.0, 1.0, 0.0, 1.0));                    // 3
  w.obstacles.push_back(make_polygon({{2, 2}, {2.8, 2}, {2.8, 2.8}, {2.4, 2.4}, {2, 2.8}}, 0.3,
                                     0.9));  // 4
  return w;
}

TEST(SceneView, SameHitsAsSceneCastFromItsOrigin) {
  const World w = view_world();
  const Scene scene(w, 0.5);
  const std::vector<Body> bodies{
      make_body({2.0, 0.0}, 0.2, 0.0, 1.75, TargetKind::kPerson, 0),
      make_body({1.2, 1.0}, 0.05, 0.9, 1.0, TargetKind::kDrone, 1),
      make_body({-1.0, 0.0}, 0.2, 0.0, 1.75, TargetKind::kPerson, 1)};  // behind
  const Vec3 o{0.0, 0.0, 0.95};
  SceneView view;
  view.build(scene, {o.x, o.y}, 0.0, deg_to_rad(45.0), 6.0, bodies);
  EXPECT_GT(view.candidate_count(), 0u);
  int seen_body = 0, fallback = 0;
  for (double az = -80.0; az <= 80.0; az += 0.7) {  // beyond 45 deg: the fallback path
    for (double el = -40.0; el <= 40.0; el += 2.5) {
      const Vec3 d = direction(deg_to_rad(az), deg_to_rad(el));
      const RayHit a = view.cast(o, d, 5.0);
      const RayHit b = scene.cast(o, d, 5.0, bodies);
      ASSERT_TRUE(same_hit(a, b)) << az << " " << el;
      if (a.kind == TargetKind::kPerson || a.kind == TargetKind::kDrone) ++seen_body;
      if (std::abs(az) > 45.0 && a.kind != TargetKind::kNone) ++fallback;
      // Continue along the same line (as through glass), skipping what was hit.
      if (a.kind == TargetKind::kObstacle) {
        const double t0 = a.range_m + 1e-4;
        const Vec3 o2{o.x + d.x * t0, o.y + d.y * t0, o.z + d.z * t0};
        ASSERT_TRUE(
            same_hit(view.cast(o2, d, 5.0 - t0, a.id), scene.cast(o2, d, 5.0 - t0, bodies, a.id)))
            << az << " " << el;
      }
    }
  }
  EXPECT_GT(seen_body, 10);
  EXPECT_GT(fallback, 10);
  // Straight up and down (no bearing): the fallback.
  EXPECT_TRUE(same_hit(view.cast(o, {0.0, 0.0, 1.0}, 5.0), scene.cast(o, {0, 0, 1}, 5.0, bodies)));
  // From a different origin (not on a line through the view's): the fallback, same answer.
  const Vec3 elsewhere{-2.5, 3.0, 0.5};
  const Vec3 d = unit(0.0, -1.0, 0.0);
  EXPECT_EQ(view.cast(elsewhere, d, 5.0).id, 3);
  EXPECT_TRUE(same_hit(view.cast(elsewhere, d, 5.0), scene.cast(elsewhere, d, 5.0, bodies)));
  // ... also when its direction is inside the view's half angle: from (0, 2.4) along +x, the
  // notched polygon (at 45 deg from the view's origin, so not in the bins for bearing 0).
  const Vec3 beside{0.0, 2.4, 0.5};
  EXPECT_EQ(view.cast(beside, {1.0, 0.0, 0.0}, 5.0).id, 4);
  EXPECT_NEAR(view.cast(beside, {1.0, 0.0, 0.0}, 5.0).range_m, 2.0, kEps);
}

TEST(SceneView, HeadingAndEmptyWorld) {
  World w;  // floor only
  w.floor_z_m = 0.0;
  const Scene scene(w);
  const std::vector<Body> bodies{make_body({0.0, 3.0}, 0.3, 0.0, 2.0, TargetKind::kPerson, 7)};
  SceneView view;
  view.build(scene, {0.0, 0.0}, kPi / 2, deg_to_rad(30.0), 5.0, bodies);  // facing +y
  EXPECT_EQ(view.candidate_count(), 1u);
  const RayHit hit = view.cast({0.0, 0.0, 1.0}, {0.0, 1.0, 0.0}, 5.0);
  EXPECT_EQ(hit.kind, TargetKind::kPerson);
  EXPECT_EQ(hit.id, 7);
  EXPECT_NEAR(hit.range_m, 2.7, kEps);
  EXPECT_EQ(view.cast({0.0, 0.0, 1.0}, unit(0.1, 1.0, -0.5), 5.0).kind, TargetKind::kFloor);
  EXPECT_EQ(view.cast({0.0, 0.0, 1.0}, {1.0, 0.0, 0.0}, 5.0).kind, TargetKind::kNone);
}

TEST(SceneViewProperty, MatchesSceneCastOnRandomWorlds) {
  Rng rng(99);
  int compared = 0, continued = 0, hits = 0;
  for (int world_index = 0; world_index < 300; ++world_index) {
    const RandomWorld rw = random_world(&rng);
    const Scene scene(rw.world, rw.cell);
    for (int v = 0; v < 3; ++v) {
      const double l = rw.extent;
      const Vec2 origin{rng.uniform(-0.7 * l, 0.7 * l), rng.uniform(-0.7 * l, 0.7 * l)};
      const double heading = rng.uniform(-kPi, kPi);
      const double half = deg_to_rad(rng.uniform(5.0, 80.0));
      const double range = rng.uniform(0.5, 1.5 * l);
      SceneView view;
      view.build(scene, origin, heading, half, range, rw.bodies);
      for (int k = 0; k < 40; ++k) {
        const Vec3 o{origin.x, origin.y, rng.uniform(-0.6, 4.0)};
        double bearing = heading + rng.uniform(-1.3, 1.3) * half;
        double sin_el = rng.uniform(-0.9, 0.9);
        if (rng.chance(0.5)) {  // toward some obstacle (inside the view or not)
          const Obstacle& ob = rw.world.obstacles[static_cast<std::size_t>(
              rng.uniform() * static_cast<double>(rw.world.obstacles.size()))];
          const Vec2 c = ob.kind == Obstacle::Kind::kCylinder ? ob.center : ob.polygon[0];
          bearing = std::atan2(c.y - origin.y, c.x - origin.x) + rng.uniform(-0.05, 0.05);
          sin_el = rng.uniform(-0.3, 0.3);
        }
        Vec3 d = direction(bearing, std::asin(sin_el));
        if (rng.chance(0.05)) d = {0.0, 0.0, rng.chance(0.5) ? 1.0 : -1.0};
        const double max_range = rng.uniform(0.01, 1.0) * range;
        const int skip = rng.chance(0.1) ? static_cast<int>(rng.uniform() * 20.0) : -1;
        const RayHit a = view.cast(o, d, max_range, skip);
        const RayHit b = scene.cast(o, d, max_range, rw.bodies, skip);
        ASSERT_TRUE(same_hit(a, b)) << "world " << world_index << " view " << v << " ray " << k;
        ASSERT_TRUE(
            matches_reference(a, reference_cast(rw.world, o, d, max_range, rw.bodies, skip)))
            << "world " << world_index << " o (" << o.x << ", " << o.y << ", " << o.z << ") d ("
            << d.x << ", " << d.y << ", " << d.z << ") max " << max_range << " skip " << skip;
        ++compared;
        if (a.kind != TargetKind::kNone) ++hits;
        // The same direction from another origin (off the view's lines): the fallback.
        const Vec3 other{o.x + rng.uniform(-1.0, 1.0), o.y + rng.uniform(-1.0, 1.0), o.z};
        ASSERT_TRUE(same_hit(view.cast(other, d, max_range, skip),
                             scene.cast(other, d, max_range, rw.bodies, skip)))
            << "world " << world_index << " view " << v << " ray " << k << " (other origin)";
        // Up to three continuation rays through what was hit (as the emulator does for glass).
        RayHit last = a;
        double t = 0.0;
        for (int pass = 0; pass < 3 && last.kind == TargetKind::kObstacle; ++pass) {
          t += last.range_m + 1e-4;
          if (t >= max_range) break;
          const Vec3 o2{o.x + d.x * t, o.y + d.y * t, o.z + d.z * t};
          const RayHit c = view.cast(o2, d, max_range - t, last.id);
          ASSERT_TRUE(same_hit(c, scene.cast(o2, d, max_range - t, rw.bodies, last.id)))
              << "world " << world_index << " view " << v << " ray " << k << " pass " << pass;
          ++continued;
          last = c;
        }
      }
    }
  }
  EXPECT_GT(hits, compared / 5);
  EXPECT_GT(continued, compared / 20);
}

// ---------------------------------------------------------------------------------------------
// clearance and gather

TEST(SceneClearance, GapsToBoxAndCylinder) {
  World w = open_world();
  w.obstacles.push_back(make_box(2.0, -1.0, 3.0, 1.0, 0.0, 2.0));   // 0
  w.obstacles.push_back(make_cylinder({0.0, 3.0}, 0.5, 0.5, 1.0));  // 1
  const Scene scene(w);
  Clearance c = scene.clearance({0.0, 0.0}, 0.1, 0.4, 0.6, 5.0);
  EXPECT_EQ(c.obstacle, 0);
  EXPECT_NEAR(c.distance_m, 1.9, kEps);
  c = scene.clearance({0.0, 1.8}, 0.1, 0.4, 0.6, 5.0);
  EXPECT_EQ(c.obstacle, 1);
  EXPECT_NEAR(c.distance_m, 1.2 - 0.5 - 0.1, kEps);
  // Diagonal to the box's corner.
  c = scene.clearance({4.0, 2.0}, 0.05, 0.4, 0.6, 5.0);
  EXPECT_EQ(c.obstacle, 0);
  EXPECT_NEAR(c.distance_m, std::sqrt(2.0) - 0.05, kEps);
  // Overlapping and inside: negative.
  c = scene.clearance({1.95, 0.0}, 0.1, 0.4, 0.6, 5.0);
  EXPECT_NEAR(c.distance_m, -0.05, kEps);
  c = scene.clearance({2.5, 0.2}, 0.1, 0.4, 0.6, 5.0);
  EXPECT_EQ(c.obstacle, 0);
  EXPECT_NEAR(c.distance_m, -0.1 - 0.5, kEps);
  c = scene.clearance({0.0, 3.1}, 0.1, 0.4, 0.6, 5.0);
  EXPECT_EQ(c.obstacle, 1);
  EXPECT_NEAR(c.distance_m, 0.1 - 0.5 - 0.1, kEps);
}

TEST(SceneClearance, HeightRangeAndSearchRadius) {
  World w = open_world();
  w.obstacles.push_back(make_box(2.0, -1.0, 3.0, 1.0, 0.0, 2.0));   // 0
  w.obstacles.push_back(make_cylinder({0.0, 3.0}, 0.5, 0.5, 1.0));  // 1
  const Scene scene(w);
  // Above the cylinder (z 1.1..1.2): only the box counts.
  Clearance c = scene.clearance({0.0, 1.8}, 0.1, 1.1, 1.2, 5.0);
  EXPECT_EQ(c.obstacle, 0);
  EXPECT_NEAR(c.distance_m, std::hypot(2.0, 0.8) - 0.1, kEps);
  // Touching the top (z ranges meeting) counts.
  EXPECT_EQ(scene.clearance({0.0, 1.8}, 0.1, 1.0, 1.2, 5.0).obstacle, 1);
  // Above everything.
  c = scene.clearance({0.0, 1.8}, 0.1, 2.1, 2.2, 5.0);
  EXPECT_EQ(c.obstacle, -1);
  EXPECT_EQ(c.distance_m, 5.0);
  // Search radius: the box's gap 1.9 is outside 1.5, inside 2.0.
  c = scene.clearance({0.0, 0.0}, 0.1, 0.0, 0.1, 1.5);
  EXPECT_EQ(c.obstacle, -1);
  EXPECT_EQ(c.distance_m, 1.5);
  EXPECT_EQ(scene.clearance({0.0, 0.0}, 0.1, 0.0, 0.1, 2.0).obstacle, 0);
  // Far outside the grid, and an empty world.
  EXPECT_EQ(scene.clearance({100.0, 100.0}, 0.1, 0.0, 2.0, 5.0).obstacle, -1);
  World empty;
  const Scene none(empty);
  c = none.clearance({0.0, 0.0}, 0.1, 0.0, 2.0, 3.0);
  EXPECT_EQ(c.obstacle, -1);
  EXPECT_EQ(c.distance_m, 3.0);
}

TEST(SceneClearanceProperty, MatchesBruteForce) {
  Rng rng(5);
  int found = 0;
  for (int world_index = 0; world_index < 200; ++world_index) {
    const RandomWorld rw = random_world(&rng);
    const Scene scene(rw.world, rw.cell);
    for (int k = 0; k < 30; ++k) {
      const double l = rw.extent;
      const Vec2 p{rng.uniform(-0.8 * l, 0.8 * l), rng.uniform(-0.8 * l, 0.8 * l)};
      const double r = rng.uniform(0.0, 0.3), z0 = rng.uniform(-0.5, 3.0);
      const double z1 = z0 + rng.uniform(0.0, 0.5), search = rng.uniform(0.1, l / 2);
      double best = search;
      std::set<int> best_ids;
      for (std::size_t i = 0; i < rw.world.obstacles.size(); ++i) {
        const Obstacle& ob = rw.world.obstacles[i];
        if (ob.z_max_m < z0 || ob.z_min_m > z1) continue;
        double gap;
        if (ob.kind == Obstacle::Kind::kCylinder) {
          gap = norm(p - ob.center) - ob.radius_m - r;
        } else {
          const double boundary = distance_to_polygon_boundary(p, ob.polygon);
          gap = inside_polygon_ref(p, ob.polygon) ? -boundary - r : boundary - r;
        }
        if (gap < best - kEps) best_ids.clear();
        if (gap < best + kEps) best_ids.insert(static_cast<int>(i));
        best = std::min(best, gap);
      }
      const Clearance c = scene.clearance(p, r, z0, z1, search);
      ASSERT_NEAR(c.distance_m, best, kEps) << "world " << world_index << " query " << k;
      if (best < search) {
        ASSERT_TRUE(best_ids.count(c.obstacle) == 1) << "world " << world_index << " query " << k;
        ++found;
      } else {
        ASSERT_EQ(c.obstacle, -1);
      }
    }
  }
  EXPECT_GT(found, 1000);
}

TEST(SceneGather, EachObstacleInRangeOnce) {
  World w = open_world();
  w.obstacles.push_back(make_box(-10.0, 0.0, 10.0, 0.1, 0.0, 2.0));   // 0: spans many cells
  w.obstacles.push_back(make_cylinder({0.0, 3.0}, 0.5, 0.0, 2.0));    // 1
  w.obstacles.push_back(make_box(20.0, 20.0, 21.0, 21.0, 0.0, 2.0));  // 2: far
  const Scene scene(w, 0.25);
  EXPECT_GT(scene.reference_count(), 80u);  // the long wall is in every cell it covers
  std::vector<std::uint32_t> out{99};       // gather appends
  scene.gather({0.0, 1.0}, 3.0, &out);
  std::sort(out.begin(), out.end());
  EXPECT_EQ(out, (std::vector<std::uint32_t>{0, 1, 99}));
  out.clear();
  scene.gather({0.0, 1.0}, 1.0, &out);
  EXPECT_EQ(out, (std::vector<std::uint32_t>{0}));
  out.clear();
  scene.gather({100.0, 100.0}, 1.0, &out);
  EXPECT_TRUE(out.empty());
  scene.gather({0.0, 0.0}, 100.0, &out);
  EXPECT_EQ(out.size(), 3u);
}

TEST(SceneGatherProperty, MatchesBruteForce) {
  Rng rng(11);
  for (int world_index = 0; world_index < 200; ++world_index) {
    const RandomWorld rw = random_world(&rng);
    const Scene scene(rw.world, rw.cell);
    for (int k = 0; k < 20; ++k) {
      const double l = rw.extent;
      const Vec2 p{rng.uniform(-l, l), rng.uniform(-l, l)};
      const double range = rng.uniform(0.0, l);
      std::vector<std::uint32_t> got;
      scene.gather(p, range, &got);
      std::vector<std::uint32_t> sorted = got;
      std::sort(sorted.begin(), sorted.end());
      ASSERT_TRUE(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end())
          << "duplicate in world " << world_index;
      std::vector<std::uint32_t> expected;
      for (std::size_t i = 0; i < rw.world.obstacles.size(); ++i) {
        const Obstacle& ob = rw.world.obstacles[i];
        const Aabb b = ob.kind == Obstacle::Kind::kCylinder
                           ? Aabb{{ob.center.x - ob.radius_m, ob.center.y - ob.radius_m},
                                  {ob.center.x + ob.radius_m, ob.center.y + ob.radius_m}}
                           : bounds_of(ob.polygon);
        const double dx = std::max({b.min.x - p.x, 0.0, p.x - b.max.x});
        const double dy = std::max({b.min.y - p.y, 0.0, p.y - b.max.y});
        if (std::hypot(dx, dy) <= range) expected.push_back(static_cast<std::uint32_t>(i));
      }
      ASSERT_EQ(sorted, expected) << "world " << world_index << " query " << k;
    }
  }
}

TEST(Scene, IndexStaysBoundedWhenManyLargeFootprintsOverlap) {
  // 300 boxes of 1 km each would need 1.2e9 references at 0.5 m cells: the grid coarsens.
  World w;
  for (int i = 0; i < 300; ++i) {
    w.obstacles.push_back(make_box(-500.0 + i * 0.01, -500.0, 500.0, 500.0, 0.0, 1.0));
  }
  const Scene scene(w);
  EXPECT_LE(scene.reference_count(), 16'000'000u);
  EXPECT_LE(scene.cell_count(), 4'000'000u);
  // Still answers: a ray from outside toward the boxes hits the first face.
  const RayHit hit = scene.cast({-510.0, 0.0, 0.5}, {1.0, 0.0, 0.0}, 20.0, {});
  EXPECT_EQ(hit.kind, TargetKind::kObstacle);
  EXPECT_NEAR(hit.range_m, 10.0, 1e-9);
}

}  // namespace
}  // namespace tofpilot::sim

// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace tofpilot::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMinRangeM = 1e-6;

Aabb footprint_box(const Obstacle& o) noexcept {
  if (o.kind == Obstacle::Kind::kCylinder) {
    return {{o.center.x - o.radius_m, o.center.y - o.radius_m},
            {o.center.x + o.radius_m, o.center.y + o.radius_m}};
  }
  return bounds_of(o.polygon);
}

/// Intersects a parameter interval of the ray with the slab z_min..z_max. Returns the first
/// t in both, or kInf; *top_face is set when the slab face (not the side) is what the ray hits.
double enter_slab(double a, double b, double oz, double dz, double z_min, double z_max,
                  bool* horizontal_face) noexcept {
  double lo = a, hi = b;
  *horizontal_face = false;
  if (std::abs(dz) < 1e-12) {
    if (oz < z_min || oz > z_max) return kInf;
  } else {
    double tz0 = (z_min - oz) / dz, tz1 = (z_max - oz) / dz;
    if (tz0 > tz1) std::swap(tz0, tz1);
    if (tz0 > lo) {
      lo = tz0;
      *horizontal_face = true;
    }
    hi = std::min(hi, tz1);
  }
  return lo <= hi ? lo : kInf;
}

struct Crossing {
  double t;
  int edge;
};

}  // namespace

Scene::Scene(const World& world, double cell_m) : world_(&world), cell_m_(cell_m) {
  const std::size_t n = world.obstacles.size();
  boxes_.reserve(n);
  Aabb all{{kInf, kInf}, {-kInf, -kInf}};
  for (const Obstacle& o : world.obstacles) {
    const Aabb b = footprint_box(o);
    boxes_.push_back(b);
    all.min.x = std::min(all.min.x, b.min.x);
    all.min.y = std::min(all.min.y, b.min.y);
    all.max.x = std::max(all.max.x, b.max.x);
    all.max.y = std::max(all.max.y, b.max.y);
  }
  stamp_.assign(n, 0);
  convex_.reserve(n);
  for (const Obstacle& o : world.obstacles) {
    bool convex = o.kind == Obstacle::Kind::kPolygon && o.polygon.size() >= 3;
    for (std::size_t i = 0, nv = o.polygon.size(); convex && i < nv; ++i) {
      const Vec2 e0 = o.polygon[(i + 1) % nv] - o.polygon[i];
      const Vec2 e1 = o.polygon[(i + 2) % nv] - o.polygon[(i + 1) % nv];
      convex = cross(e0, e1) >= 0.0;  // counter-clockwise: every turn is to the left
    }
    convex_.push_back(convex ? 1 : 0);
  }
  if (n == 0) return;
  origin_ = all.min;
  choose_cell_size(all);
  build_index();
  build_empty_runs();
}

void Scene::choose_cell_size(const Aabb& all) {
  // Keep the index to a few million cells and references whatever the world holds: coarser
  // cells until both fit (large footprints are referenced from every cell they cover).
  constexpr double kMaxCells = 4.0e6;
  constexpr double kMaxRefs = 16.0e6;
  const double area_cells =
      ((all.max.x - all.min.x) / cell_m_ + 1.0) * ((all.max.y - all.min.y) / cell_m_ + 1.0);
  if (area_cells > kMaxCells) cell_m_ *= std::sqrt(area_cells / kMaxCells);
  for (;;) {
    double refs = 0.0;
    for (const Aabb& b : boxes_) {
      refs += (std::floor((b.max.x - all.min.x) / cell_m_) -
               std::floor((b.min.x - all.min.x) / cell_m_) + 1.0) *
              (std::floor((b.max.y - all.min.y) / cell_m_) -
               std::floor((b.min.y - all.min.y) / cell_m_) + 1.0);
    }
    if (refs <= kMaxRefs) break;
    cell_m_ *= 2.0;
  }
  nx_ = std::max(1, static_cast<int>(std::ceil((all.max.x - all.min.x) / cell_m_ + 1e-9)));
  ny_ = std::max(1, static_cast<int>(std::ceil((all.max.y - all.min.y) / cell_m_ + 1e-9)));
}

void Scene::build_index() {
  // Two passes (count, fill) so the index is two flat arrays.
  std::vector<std::uint32_t> counts(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_));
  auto span_of = [&](const Aabb& b, int* x0, int* y0, int* x1, int* y1) {
    *x0 = std::clamp(static_cast<int>(std::floor((b.min.x - origin_.x) / cell_m_)), 0, nx_ - 1);
    *y0 = std::clamp(static_cast<int>(std::floor((b.min.y - origin_.y) / cell_m_)), 0, ny_ - 1);
    *x1 = std::clamp(static_cast<int>(std::floor((b.max.x - origin_.x) / cell_m_)), 0, nx_ - 1);
    *y1 = std::clamp(static_cast<int>(std::floor((b.max.y - origin_.y) / cell_m_)), 0, ny_ - 1);
  };
  for (const Aabb& b : boxes_) {
    int x0, y0, x1, y1;
    span_of(b, &x0, &y0, &x1, &y1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) ++counts[static_cast<std::size_t>(y * nx_ + x)];
  }
  cells_.resize(counts.size());
  std::uint32_t offset = 0;  // < kMaxRefs: fits
  for (std::size_t i = 0; i < counts.size(); ++i) {
    cells_[i] = {offset, offset};
    offset += counts[i];
  }
  refs_.resize(offset);
  for (std::uint32_t i = 0; i < boxes_.size(); ++i) {
    int x0, y0, x1, y1;
    span_of(boxes_[i], &x0, &y0, &x1, &y1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) refs_[cells_[static_cast<std::size_t>(y * nx_ + x)].end++] = i;
  }
}

void Scene::build_empty_runs() {
  // Chebyshev distance (in cells) from each cell to the nearest occupied one, so rays cross
  // open space in jumps: two chamfer passes, exact for the 8-neighbourhood metric.
  constexpr std::uint8_t kFar = 255;
  empty_run_.assign(cells_.size(), kFar);
  auto at = [&](int x, int y) -> std::uint8_t& {
    return empty_run_[static_cast<std::size_t>(y * nx_ + x)];
  };
  for (int y = 0; y < ny_; ++y)
    for (int x = 0; x < nx_; ++x)
      if (cells_[static_cast<std::size_t>(y * nx_ + x)].begin !=
          cells_[static_cast<std::size_t>(y * nx_ + x)].end) {
        at(x, y) = 0;
      }
  auto relax = [&](int x, int y, int nx, int ny) {
    if (nx < 0 || ny < 0 || nx >= nx_ || ny >= ny_) return;
    const int via = at(nx, ny) + 1;
    if (via < at(x, y)) at(x, y) = static_cast<std::uint8_t>(via);
  };
  for (int y = 0; y < ny_; ++y)
    for (int x = 0; x < nx_; ++x) {
      relax(x, y, x - 1, y);
      relax(x, y, x - 1, y - 1);
      relax(x, y, x, y - 1);
      relax(x, y, x + 1, y - 1);
    }
  for (int y = ny_ - 1; y >= 0; --y)
    for (int x = nx_ - 1; x >= 0; --x) {
      relax(x, y, x + 1, y);
      relax(x, y, x + 1, y + 1);
      relax(x, y, x, y + 1);
      relax(x, y, x - 1, y + 1);
    }
}

void Scene::intersect_obstacle(int index, const Vec3& o, const Vec3& d, double max_t,
                               RayHit* best) const noexcept {
  const Obstacle& ob = world_->obstacles[static_cast<std::size_t>(index)];
  const Vec2 o2{o.x, o.y}, d2{d.x, d.y};
  const double limit = std::min(max_t, best->range_m);
  double hit_t = kInf;
  double cos_inc = 1.0;
  bool horizontal = false;
  if (ob.kind == Obstacle::Kind::kCylinder) {
    const Vec2 f = o2 - ob.center;
    const double a = dot(d2, d2);
    const double c = dot(f, f) - ob.radius_m * ob.radius_m;
    double t0, t1;
    if (a < 1e-15) {
      if (c > 0.0) return;
      t0 = 0.0;
      t1 = kInf;
    } else {
      const double b = 2.0 * dot(f, d2);
      const double disc = b * b - 4.0 * a * c;
      if (disc < 0.0) return;
      const double sq = std::sqrt(disc);
      t0 = (-b - sq) / (2.0 * a);
      t1 = (-b + sq) / (2.0 * a);
      if (t1 < 0.0) return;
      t0 = std::max(t0, 0.0);
    }
    hit_t = enter_slab(t0, t1, o.z, d.z, ob.z_min_m, ob.z_max_m, &horizontal);
    if (hit_t > limit || hit_t < kMinRangeM) return;
    if (horizontal) {
      cos_inc = std::abs(d.z);
    } else {
      const Vec2 p = o2 + d2 * hit_t;
      const Vec2 n = (p - ob.center) * (1.0 / ob.radius_m);
      cos_inc = std::abs(dot(n, d2));
    }
  } else if (convex_[static_cast<std::size_t>(index)]) {
    // Convex (boxes, walls): clip the ray against each edge's half-plane (Cyrus-Beck).
    const auto& poly = ob.polygon;
    const std::size_t nv = poly.size();
    double t_in = 0.0, t_out = kInf;
    int in_edge = -1;
    for (std::size_t i = 0; i < nv; ++i) {
      const Vec2 a = poly[i];
      const Vec2 e = poly[(i + 1) % nv] - a;
      const Vec2 outward{e.y, -e.x};  // counter-clockwise polygon
      const double num = dot(a - o2, outward);
      const double den = dot(d2, outward);
      if (std::abs(den) < 1e-15) {
        if (num < 0.0) return;  // parallel and outside this edge
        continue;
      }
      const double t = num / den;
      if (den < 0.0) {
        if (t > t_in) {
          t_in = t;
          in_edge = static_cast<int>(i);
        }
      } else if (t < t_out) {
        t_out = t;
      }
      if (t_in > t_out) return;
    }
    hit_t = enter_slab(t_in, t_out, o.z, d.z, ob.z_min_m, ob.z_max_m, &horizontal);
    if (hit_t > limit || hit_t < kMinRangeM) return;
    if (horizontal) {
      cos_inc = std::abs(d.z);
    } else if (in_edge >= 0) {
      const Vec2 e = poly[static_cast<std::size_t>((in_edge + 1) % static_cast<int>(nv))] -
                     poly[static_cast<std::size_t>(in_edge)];
      cos_inc = std::abs(cross(d2, e)) / norm(e);
    }
  } else {
    // General simple polygon: the ray's plane projection is inside on alternating intervals
    // between edge crossings.
    thread_local std::vector<Crossing> crossings;
    crossings.clear();
    const auto& poly = ob.polygon;
    const std::size_t nv = poly.size();
    for (std::size_t i = 0; i < nv; ++i) {
      const Vec2 a = poly[i];
      const Vec2 e = poly[(i + 1) % nv] - a;
      const double denom = cross(d2, e);
      if (std::abs(denom) < 1e-15) continue;
      const Vec2 w = a - o2;
      const double t = cross(w, e) / denom;
      const double s = cross(w, d2) / denom;
      if (s >= 0.0 && s < 1.0 && t >= 0.0) crossings.push_back({t, static_cast<int>(i)});
    }
    std::sort(crossings.begin(), crossings.end(),
              [](const Crossing& l, const Crossing& r) { return l.t < r.t; });
    bool inside = point_in_polygon(o2, poly);
    double start = 0.0;
    int start_edge = -1;
    for (std::size_t k = 0; k <= crossings.size() && hit_t == kInf; ++k) {
      const double end = k < crossings.size() ? crossings[k].t : kInf;
      if (inside) {
        const double t = enter_slab(start, end, o.z, d.z, ob.z_min_m, ob.z_max_m, &horizontal);
        if (t != kInf) {
          hit_t = t;
          if (horizontal) {
            cos_inc = std::abs(d.z);
          } else if (start_edge >= 0) {
            const Vec2 e = poly[static_cast<std::size_t>((start_edge + 1) % static_cast<int>(nv))] -
                           poly[static_cast<std::size_t>(start_edge)];
            cos_inc = std::abs(cross(d2, e)) / norm(e);
          }
        }
      }
      if (k < crossings.size()) {
        inside = !inside;
        start = crossings[k].t;
        start_edge = crossings[k].edge;
      }
    }
    if (hit_t > limit || hit_t < kMinRangeM) return;
  }
  best->kind = TargetKind::kObstacle;
  best->id = index;
  best->range_m = hit_t;
  best->material = ob.material;
  best->cos_incidence = cos_inc;
}

RayHit Scene::cast(const Vec3& o, const Vec3& d, double max_range_m, std::span<const Body> bodies,
                   int skip_obstacle) const noexcept {
  RayHit best = cast_planes(o, d, max_range_m);
  if (best.kind == TargetKind::kNone) best.range_m = kInf;

  if (!cells_.empty()) {
    next_query();
    const double max_t = std::min(max_range_m, best.range_m);
    // Clip the ray to the grid box, then walk the cells it crosses (Amanatides-Woo).
    const Vec2 gmin = origin_;
    const Vec2 gmax{origin_.x + nx_ * cell_m_, origin_.y + ny_ * cell_m_};
    double t_enter = 0.0, t_exit = max_t;
    const double dir[2] = {d.x, d.y}, org[2] = {o.x, o.y};
    const double lo[2] = {gmin.x, gmin.y}, hi[2] = {gmax.x, gmax.y};
    bool misses = false;
    for (int axis = 0; axis < 2 && !misses; ++axis) {
      if (std::abs(dir[axis]) < 1e-15) {
        if (org[axis] < lo[axis] || org[axis] >= hi[axis]) misses = true;
      } else {
        double a = (lo[axis] - org[axis]) / dir[axis], b = (hi[axis] - org[axis]) / dir[axis];
        if (a > b) std::swap(a, b);
        t_enter = std::max(t_enter, a);
        t_exit = std::min(t_exit, b);
      }
    }
    if (!misses && t_enter <= t_exit) {
      const int step_x = d.x > 0 ? 1 : -1, step_y = d.y > 0 ? 1 : -1;
      const double inv_x = std::abs(d.x) > 1e-15 ? 1.0 / std::abs(d.x) : kInf;
      const double inv_y = std::abs(d.y) > 1e-15 ? 1.0 / std::abs(d.y) : kInf;
      const double t_delta_x = cell_m_ * inv_x, t_delta_y = cell_m_ * inv_y;
      const double inv_len2 = 1.0 / std::max(std::sqrt(d.x * d.x + d.y * d.y), 1e-12);
      int cx = 0, cy = 0;
      double t_max_x = kInf, t_max_y = kInf;
      // (Re)starts the cell walk at ray parameter t.
      auto start_at = [&](double t) {
        const Vec2 p{o.x + d.x * t, o.y + d.y * t};
        cx = std::clamp(static_cast<int>(std::floor((p.x - gmin.x) / cell_m_)), 0, nx_ - 1);
        cy = std::clamp(static_cast<int>(std::floor((p.y - gmin.y) / cell_m_)), 0, ny_ - 1);
        const double next_x = gmin.x + (cx + (step_x > 0 ? 1 : 0)) * cell_m_;
        const double next_y = gmin.y + (cy + (step_y > 0 ? 1 : 0)) * cell_m_;
        t_max_x = inv_x == kInf ? kInf : std::abs(next_x - o.x) * inv_x;
        t_max_y = inv_y == kInf ? kInf : std::abs(next_y - o.y) * inv_y;
      };
      start_at(t_enter);
      double t_cell = t_enter;  // where the ray entered the current cell
      RayHit obstacle_hit;
      obstacle_hit.range_m = max_t;
      for (;;) {
        const auto cell_index = static_cast<std::size_t>(cy * nx_ + cx);
        const CellRange& cell = cells_[cell_index];
        if (cell.begin == cell.end && empty_run_[cell_index] >= 3) {
          // Every cell within empty_run - 1 cells of this one is empty: jump that far (any
          // point within that distance of the entry point lies in such a cell).
          t_cell += (empty_run_[cell_index] - 1) * cell_m_ * inv_len2;
          if (t_cell > t_exit) break;
          start_at(t_cell);
          continue;
        }
        for (std::uint32_t r = cell.begin; r < cell.end; ++r) {
          const std::uint32_t idx = refs_[r];
          if (stamp_[idx] == query_ || static_cast<int>(idx) == skip_obstacle) continue;
          stamp_[idx] = query_;
          intersect_obstacle(static_cast<int>(idx), o, d, max_t, &obstacle_hit);
        }
        const double cell_exit = std::min(t_max_x, t_max_y);
        if (obstacle_hit.kind != TargetKind::kNone && obstacle_hit.range_m <= cell_exit) break;
        if (cell_exit > t_exit) break;
        t_cell = cell_exit;
        if (t_max_x < t_max_y) {
          cx += step_x;
          t_max_x += t_delta_x;
        } else {
          cy += step_y;
          t_max_y += t_delta_y;
        }
        if (cx < 0 || cy < 0 || cx >= nx_ || cy >= ny_) break;
      }
      if (obstacle_hit.kind != TargetKind::kNone && obstacle_hit.range_m < best.range_m) {
        best = obstacle_hit;
      }
    }
  }

  // Bodies: a handful per sensor after the caller's culling; tested directly.
  for (const Body& b : bodies) intersect_body(b, o, d, max_range_m, &best);
  if (best.kind == TargetKind::kNone) best.range_m = 0.0;
  return best;
}

std::uint32_t Scene::next_query() const noexcept {
  if (++query_ == 0) {  // wrapped: old stamps could alias
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    query_ = 1;
  }
  return query_;
}

template <typename Visit>
void Scene::for_each_near(Vec2 center, double reach_m, Visit&& visit) const {
  if (cells_.empty()) return;
  const double x_lo = center.x - reach_m, x_hi = center.x + reach_m;
  const double y_lo = center.y - reach_m, y_hi = center.y + reach_m;
  if (x_hi < origin_.x || y_hi < origin_.y || x_lo > origin_.x + nx_ * cell_m_ ||
      y_lo > origin_.y + ny_ * cell_m_) {
    return;
  }
  auto cell = [&](double v, double o, int n) {
    return std::clamp(static_cast<int>(std::floor((v - o) / cell_m_)), 0, n - 1);
  };
  const int x0 = cell(x_lo, origin_.x, nx_), x1 = cell(x_hi, origin_.x, nx_);
  const int y0 = cell(y_lo, origin_.y, ny_), y1 = cell(y_hi, origin_.y, ny_);
  const std::uint32_t query = next_query();
  for (int cy = y0; cy <= y1; ++cy) {
    for (int cx = x0; cx <= x1; ++cx) {
      const CellRange& range = cells_[static_cast<std::size_t>(cy * nx_ + cx)];
      for (std::uint32_t r = range.begin; r < range.end; ++r) {
        const std::uint32_t idx = refs_[r];
        if (stamp_[idx] == query) continue;  // each obstacle once
        stamp_[idx] = query;
        visit(idx);
      }
    }
  }
}

Clearance Scene::clearance(Vec2 center, double radius_m, double z_min_m, double z_max_m,
                           double search_m) const noexcept {
  Clearance out;
  out.distance_m = search_m;
  for_each_near(center, radius_m + search_m, [&](std::uint32_t idx) {
    const Obstacle& ob = world_->obstacles[idx];
    if (ob.z_max_m < z_min_m || ob.z_min_m > z_max_m) return;
    double gap;
    if (ob.kind == Obstacle::Kind::kCylinder) {
      gap = norm(center - ob.center) - ob.radius_m - radius_m;
    } else if (point_in_polygon(center, ob.polygon)) {
      gap = -radius_m - distance_to_polygon_boundary(center, ob.polygon);
    } else {
      gap = distance_to_polygon_boundary(center, ob.polygon) - radius_m;
    }
    if (gap < out.distance_m) {
      out.distance_m = gap;
      out.obstacle = static_cast<int>(idx);
    }
  });
  return out;
}

RayHit Scene::cast_planes(const Vec3& o, const Vec3& d, double max_range_m) const noexcept {
  RayHit best;
  const World& w = *world_;
  if (d.z < -1e-12) {
    const double t = (w.floor_z_m - o.z) / d.z;
    if (t > kMinRangeM && t <= max_range_m) {
      best = {TargetKind::kFloor, -1, t, w.floor_material, std::abs(d.z)};
    }
  } else if (d.z > 1e-12 && w.ceiling_z_m) {
    const double t = (*w.ceiling_z_m - o.z) / d.z;
    if (t > kMinRangeM && t <= max_range_m) {
      best = {TargetKind::kCeiling, -1, t, w.ceiling_material, std::abs(d.z)};
    }
  }
  return best;
}

void intersect_body(const Body& b, const Vec3& o, const Vec3& d, double max_t,
                    RayHit* best) noexcept {
  const Vec2 o2{o.x, o.y}, d2{d.x, d.y};
  const Vec2 f = o2 - b.center;
  const double a = dot(d2, d2);
  const double c = dot(f, f) - b.radius_m * b.radius_m;
  double t0 = 0.0, t1 = kInf;
  if (a < 1e-15) {
    if (c > 0.0) return;  // vertical ray beside the body; under or over it: the end faces
  } else {
    const double bb = 2.0 * dot(f, d2);
    const double disc = bb * bb - 4.0 * a * c;
    if (disc < 0.0) return;
    const double sq = std::sqrt(disc);
    t1 = (-bb + sq) / (2.0 * a);
    if (t1 < 0.0) return;
    t0 = std::max((-bb - sq) / (2.0 * a), 0.0);
  }
  bool horizontal = false;
  const double t = enter_slab(t0, t1, o.z, d.z, b.z_min_m, b.z_max_m, &horizontal);
  const double limit = best->kind == TargetKind::kNone ? max_t : std::min(max_t, best->range_m);
  if (t == kInf || t > limit || t < kMinRangeM) return;
  double cos_inc = std::abs(d.z);
  if (!horizontal) {
    const Vec2 n = (o2 + d2 * t - b.center) * (1.0 / b.radius_m);
    cos_inc = std::abs(dot(n, d2));
  }
  *best = {b.kind, b.id, t, b.material, cos_inc};
}

void Scene::gather(Vec2 center, double range_m, std::vector<std::uint32_t>* out) const {
  for_each_near(center, range_m, [&](std::uint32_t idx) {
    const Aabb& b = boxes_[idx];
    const double dx = std::max({b.min.x - center.x, 0.0, center.x - b.max.x});
    const double dy = std::max({b.min.y - center.y, 0.0, center.y - b.max.y});
    if (dx * dx + dy * dy <= range_m * range_m) out->push_back(idx);
  });
}

namespace {
// Bearing of `v` from `heading` (both plane vectors), in (-pi, pi].
double bearing(Vec2 heading, Vec2 v) noexcept {
  return std::atan2(cross(heading, v), dot(heading, v));
}
}  // namespace
// Bins are uniform in tan(bearing), so a ray finds its bin with one division.

void SceneView::build(const Scene& scene, Vec2 origin, double heading_rad, double half_angle_rad,
                      double range_m, std::span<const Body> bodies) {
  scene_ = &scene;
  bodies_ = bodies;
  origin_ = origin;
  heading_ = {std::cos(heading_rad), std::sin(heading_rad)};
  half_angle_rad_ = half_angle_rad;
  half_tan_ = std::tan(half_angle_rad);
  bin_width_ = 2.0 * half_tan_ / kBins;
  gathered_.clear();
  scene.gather(origin, range_m, &gathered_);
  candidates_.clear();
  // Bearing interval of each candidate's bounding circle, as bins.
  std::array<std::uint32_t, kBins> counts{};
  thread_local std::vector<std::pair<int, int>> spans;
  spans.clear();
  auto add = [&](int index, bool is_body, Vec2 c, double radius) {
    const Vec2 rel = c - origin;
    const double dist = norm(rel);
    if (dist - radius > range_m) return;
    int b0 = 0, b1 = kBins - 1;
    if (dist > radius) {
      const double mid = bearing(heading_, rel);
      const double half = std::asin(std::min(1.0, radius / dist));
      const double lo = mid - half, hi = mid + half;
      if (hi < -half_angle_rad_ || lo > half_angle_rad_) return;
      const double tan_lo = std::tan(std::max(lo, -half_angle_rad_));
      const double tan_hi = std::tan(std::min(hi, half_angle_rad_));
      b0 =
          std::clamp(static_cast<int>(std::floor((tan_lo + half_tan_) / bin_width_)), 0, kBins - 1);
      b1 =
          std::clamp(static_cast<int>(std::floor((tan_hi + half_tan_) / bin_width_)), 0, kBins - 1);
    }
    candidates_.push_back({index, is_body});
    spans.emplace_back(b0, b1);
    for (int b = b0; b <= b1; ++b) ++counts[static_cast<std::size_t>(b)];
  };
  const World& w = scene.world();
  for (const std::uint32_t idx : gathered_) {
    const Obstacle& ob = w.obstacles[idx];
    if (ob.kind == Obstacle::Kind::kCylinder) {
      add(static_cast<int>(idx), false, ob.center, ob.radius_m);
    } else {
      const Aabb b = bounds_of(ob.polygon);
      const Vec2 c{(b.min.x + b.max.x) / 2, (b.min.y + b.max.y) / 2};
      add(static_cast<int>(idx), false, c, norm(b.max - c));
    }
  }
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    add(static_cast<int>(i), true, bodies[i].center, bodies[i].radius_m);
  }
  bin_begin_[0] = 0;
  for (int b = 0; b < kBins; ++b)
    bin_begin_[static_cast<std::size_t>(b) + 1] =
        bin_begin_[static_cast<std::size_t>(b)] + counts[static_cast<std::size_t>(b)];
  bin_items_.resize(bin_begin_[kBins]);
  std::array<std::uint32_t, kBins> fill{};
  for (std::size_t k = 0; k < candidates_.size(); ++k) {
    for (int b = spans[k].first; b <= spans[k].second; ++b) {
      const auto bi = static_cast<std::size_t>(b);
      bin_items_[bin_begin_[bi] + fill[bi]++] = static_cast<std::uint32_t>(k);
    }
  }
}

RayHit SceneView::cast(const Vec3& o, const Vec3& d, double max_range_m,
                       int skip_obstacle) const noexcept {
  const Vec2 d2{d.x, d.y};
  const double along = dot(heading_, d2);
  const double tan_az = along > 1e-9 ? cross(heading_, d2) / along : 0.0;
  const Vec2 o2{o.x, o.y};
  // The bins hold what rays from the view's origin can hit; a ray further along the same line
  // (continued through glass) hits a subset. Anything else takes the full path.
  const Vec2 off = o2 - origin_;
  const bool on_line = std::abs(cross(off, d2)) <= 1e-9 * (1.0 + norm(off)) && dot(off, d2) >= 0.0;
  if (along <= 1e-9 || std::abs(tan_az) >= half_tan_ || !on_line) {
    return scene_->cast(o, d, max_range_m, bodies_, skip_obstacle);
  }
  RayHit best = scene_->cast_planes(o, d, max_range_m);
  if (best.kind == TargetKind::kNone) best.range_m = std::numeric_limits<double>::infinity();
  const int bin = std::clamp(static_cast<int>((tan_az + half_tan_) / bin_width_), 0, kBins - 1);
  for (std::uint32_t k = bin_begin_[static_cast<std::size_t>(bin)];
       k < bin_begin_[static_cast<std::size_t>(bin) + 1]; ++k) {
    const Candidate& c = candidates_[bin_items_[k]];
    if (c.is_body) {
      intersect_body(bodies_[static_cast<std::size_t>(c.index)], o, d, max_range_m, &best);
    } else if (c.index != skip_obstacle) {
      scene_->intersect_obstacle(c.index, o, d, max_range_m, &best);
    }
  }
  if (best.kind == TargetKind::kNone) best.range_m = 0.0;
  return best;
}

}  // namespace tofpilot::sim

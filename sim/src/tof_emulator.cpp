// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/sim/tof_emulator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "tofpilot/sim/config_error.hpp"

namespace tofpilot::sim {
namespace {

// Relative return strength of a surface that fills a zone (white wall = 1). Brown is close to
// white because the paper finds > 50 % validity at 2.6 m on both walls, white slightly higher.
double reflectivity(Material m) noexcept {
  switch (m) {
    case Material::kWhite: return 1.0;
    case Material::kBrown: return 0.92;
    case Material::kBlack: return 0.35;
    case Material::kMetal: return 1.0;  // only when it returns at all (near-normal or close)
    case Material::kGlass: return 0.6;
  }
  return 1.0;
}

// Validity against the white-wall-equivalent distance: ~0.99 at 2 m, ~0.6 at 2.6 m, ~0.1 at
// 3 m (vl53l5cx.md section 4: > 95 % below 2 m, > 50 % at 2.6 m, falling toward 3 m).
double validity_probability(double equivalent_m) noexcept {
  constexpr double kCentreM = 2.7, kScaleM = 0.15, kCloseCeiling = 0.99;
  return kCloseCeiling / (1.0 + std::exp((equivalent_m - kCentreM) / kScaleM));
}

// The floor, fitted on the dataset (439,609 floor zones of 17,527 frames, heights 0.15-0.8 m):
// its returns fade with distance, e^(-d / 1 m), long before a wall's (half at 0.7 m, a
// fifth at 1.5 m, none past 2 m), and below about 14 deg of grazing (a zone's depth spread
// over 0.43 of its distance) in proportion. Floors differ (d0 from 0.3 to 1.7 m per record);
// 1 m is the dataset's, brown, scaled by the square root of reflectivity for others.
double floor_validity(double distance_m, double spread_ratio, Material material,
                      double brown_fade_m) noexcept {
  constexpr double kGrazingSpread = 0.43;
  const double fade_m =
      brown_fade_m * std::sqrt(reflectivity(material) / reflectivity(Material::kBrown));
  const double grazing = std::min(1.0, kGrazingSpread / std::max(spread_ratio, 1e-6));
  return std::exp(-distance_m / fade_m) * grazing;
}

constexpr double kMetalNormalCos = 0.978;  // cos 12 deg: polished metal returns only near normal
// ... or at short range: "below about 0.5 m" (vl53l5cx.md section 5); 0.45 m calibrated on
// the paper's office figure together with the flow deck's limit (docs/simulator.md).
constexpr double kMetalCloseM = 0.45;
constexpr double kGlassNormalCos = 0.906;  // cos 25 deg: the front surface reflects ~4-8 %
constexpr double kGlassCloseM = 0.3;       // ... and close up (smudges, frame reflections)
constexpr int kMaxGlassPanes = 4;          // panes one ray is followed through
constexpr double kSecondaryWindowM = 0.6;  // status 9: a second target just behind
constexpr int kMaxTargetsPerZone = 64;
constexpr double kViewHalfAngleRad = 0.785398;  // 45 deg: the 22.5 deg half FoV plus tilt

struct TargetAcc {
  TargetKind kind;
  int id;
  Material material;
  int count;
  double sum_m;
  double min_m;
  double max_m;
};

}  // namespace

void TofConfig::validate() const {
  auto fail = [](const std::string& field, const std::string& why) {
    throw ConfigError("tof." + field + ": " + why);
  };
  if (zones_per_side != 4 && zones_per_side != 8) fail("zones_per_side", "must be 4 or 8");
  const double max_rate = zones_per_side == 8 ? 15.0 : 60.0;
  if (!(rate_hz >= 1.0 && rate_hz <= max_rate)) {
    fail("rate_hz", "must be 1.." + std::to_string(static_cast<int>(max_rate)) + " Hz at " +
                        std::to_string(zones_per_side) + "x" + std::to_string(zones_per_side));
  }
  if (!(fov_deg > 0.0 && fov_deg < 90.0)) fail("fov_deg", "must be in (0, 90)");
  if (!(subray_spacing_deg > 0.0)) fail("subray_spacing_deg", "must be > 0");
  if (!(min_covered_fraction > 0.0 && min_covered_fraction <= 1.0)) {
    fail("min_covered_fraction", "must be in (0, 1]");
  }
  if (!(latency_s >= 0.0 && latency_s < 1.0 / rate_hz + 1e-9)) {
    fail("latency_s", "must be in [0, one frame period]");
  }
  if (!(max_range_m > 0.0)) fail("max_range_m", "must be > 0");
  if (!(floor_fade_m > 0.0) || !std::isfinite(floor_fade_m)) fail("floor_fade_m", "must be > 0");
  if (!(floor_row_correlation >= 0.0 && floor_row_correlation <= 1.0)) {
    fail("floor_row_correlation", "must be in [0, 1]");
  }
}

TofEmulator::TofEmulator(const TofConfig& config, std::uint64_t seed)
    : config_(config), rng_(Rng::stream(seed, 0x70F)) {
  config_.validate();
  const int n = config_.zones_per_side;
  const double zone_deg = config_.fov_deg / n;
  sub_per_side_ =
      std::clamp(static_cast<int>(std::lround(zone_deg / config_.subray_spacing_deg)), 1, 8);
  rays_.reserve(static_cast<std::size_t>(n * n * sub_per_side_ * sub_per_side_));
  for (int row = 0; row < n; ++row) {
    for (int col = 0; col < n; ++col) {
      for (int i = 0; i < sub_per_side_; ++i) {
        for (int j = 0; j < sub_per_side_; ++j) {
          // Row 0 is the top (elevation up), col 0 the left (azimuth left = positive).
          const double el = deg_to_rad((n / 2.0 - row - (i + 0.5) / sub_per_side_) * zone_deg);
          const double az = deg_to_rad((n / 2.0 - col - (j + 0.5) / sub_per_side_) * zone_deg);
          const Vec3 d{std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
          rays_.push_back({d, d.x});
          max_cos_off_axis_ = std::min(max_cos_off_axis_, d.x);
        }
      }
    }
  }
  // A fixed per-zone offset of a few centimetres, larger in the corners, with a left-right
  // gradient (the paper's characterisation at 1 m: 19-42 mm mean error).
  Rng bias_rng = Rng::stream(seed, 0xB1A5);
  for (int row = 0; row < n; ++row) {
    for (int col = 0; col < n; ++col) {
      const bool corner = (row == 0 || row == n - 1) && (col == 0 || col == n - 1);
      const double half = (n - 1) / 2.0;
      const double gradient = 0.004 * (col - half) / half;
      const auto zi = static_cast<std::size_t>(row * n + col);
      // 20-42 mm: 26 mm, +-4 mm left to right, +10 mm in the corners, +-2 mm per zone.
      zone_bias_m_[zi] =
          0.026 + gradient + (corner ? 0.010 : 0.0) + bias_rng.uniform(-0.002, 0.002);
      // Noise highest in the corners (paper: 3.4-7.3 mm per pixel at 1 m): x0.65 at the
      // centre to x1.25 in the corners of the base sigma.
      const double r2 =
          ((row - half) * (row - half) + (col - half) * (col - half)) / (2 * half * half);
      zone_sigma_scale_[zi] = 0.65 + 0.6 * r2;
    }
  }
  previous_nb_.fill(1);
}

int TofEmulator::reported_index(int row, int col) const noexcept {
  const int n = config_.zones_per_side;
  if (config_.transpose) std::swap(row, col);
  if (config_.flip_x) col = n - 1 - col;
  if (config_.flip_y) row = n - 1 - row;
  return row * n + col;
}

void TofEmulator::measure(const Scene& scene, const BodyPose& pose, std::span<const Body> bodies,
                          idl::DepthFrame* out) {
  const int n = config_.zones_per_side;
  const int per_zone = sub_per_side_ * sub_per_side_;
  out->resolution = static_cast<std::uint8_t>(n);
  out->distance_mm.fill(0);
  out->nb_target.fill(0);
  out->status.fill(0);

  // Sensor-to-world rotation: R = Rz(yaw) Ry(pitch) Rx(roll) Rz(mount).
  const double cy = std::cos(pose.yaw_rad), sy = std::sin(pose.yaw_rad);
  const double cp = std::cos(pose.pitch_rad), sp = std::sin(pose.pitch_rad);
  const double cr = std::cos(pose.roll_rad), sr = std::sin(pose.roll_rad);
  const double cm = std::cos(deg_to_rad(config_.mount_yaw_deg));
  const double sm = std::sin(deg_to_rad(config_.mount_yaw_deg));
  const double r00 = cy * cp, r01 = cy * sp * sr - sy * cr, r02 = cy * sp * cr + sy * sr;
  const double r10 = sy * cp, r11 = sy * sp * sr + cy * cr, r12 = sy * sp * cr - cy * sr;
  const double r20 = -sp, r21 = cp * sr, r22 = cp * cr;
  auto to_world = [&](const Vec3& s) {
    const Vec3 b{cm * s.x - sm * s.y, sm * s.x + cm * s.y, s.z};
    return Vec3{r00 * b.x + r01 * b.y + r02 * b.z, r10 * b.x + r11 * b.y + r12 * b.z,
                r20 * b.x + r21 * b.y + r22 * b.z};
  };
  const Vec3 axis = to_world({1.0, 0.0, 0.0});
  const Vec3 origin{pose.position.x + axis.x * config_.mount_forward_m,
                    pose.position.y + axis.y * config_.mount_forward_m,
                    pose.position.z + axis.z * config_.mount_forward_m};

  // Everything this frame's rays can reach, binned by bearing (the view covers the field of
  // view plus any tilt; rays outside it fall back to the full scene query).
  const double ray_reach_m = config_.max_range_m / max_cos_off_axis_;
  view_.build(scene, {origin.x, origin.y}, std::atan2(axis.y, axis.x), kViewHalfAngleRad,
              ray_reach_m, bodies);
  std::array<TargetAcc, kMaxTargetsPerZone> targets{};
  // Floor returns come back together across a row, or not at all (the dataset): one shared
  // normal per row and frame, mixed with each zone's own (a Gaussian copula keeps the rate).
  const double row_share = config_.floor_row_correlation;
  std::array<double, 8> row_normal{};
  if (config_.realistic) {
    for (int r = 0; r < n; ++r) row_normal[static_cast<std::size_t>(r)] = rng_.normal();
  }
  for (int zone = 0; zone < n * n; ++zone) {
    int target_count = 0;
    for (int k = 0; k < per_zone; ++k) {
      const SubRay& ray = rays_[static_cast<std::size_t>(zone * per_zone + k)];
      const Vec3 dir = to_world(ray.dir_sensor);
      const double max_range = config_.max_range_m / ray.cos_axis;
      RayHit hit = view_.cast(origin, dir, max_range);
      // Glass passes the light unless it is met nearly head-on: continue behind it.
      auto transparent = [&](const RayHit& h) {
        return h.kind == TargetKind::kObstacle && h.material == Material::kGlass &&
               h.cos_incidence < kGlassNormalCos && h.range_m * ray.cos_axis > kGlassCloseM;
      };
      for (int pass = 0; pass < kMaxGlassPanes && transparent(hit); ++pass) {
        const double t0 = hit.range_m + 1e-4;
        const Vec3 o2{origin.x + dir.x * t0, origin.y + dir.y * t0, origin.z + dir.z * t0};
        RayHit behind = view_.cast(o2, dir, max_range - t0, hit.id);
        if (behind.kind != TargetKind::kNone) behind.range_m += t0;
        hit = behind;
      }
      // Past the last pane followed, still clear glass: no return, rather than a visible pane.
      if (hit.kind == TargetKind::kNone || transparent(hit)) continue;
      const double perpendicular = hit.range_m * ray.cos_axis;
      // Polished metal mirrors the light away unless met nearly head-on or close.
      if (hit.material == Material::kMetal && hit.kind == TargetKind::kObstacle &&
          hit.cos_incidence < kMetalNormalCos && perpendicular > kMetalCloseM) {
        continue;
      }
      int slot = 0;
      while (slot < target_count && !(targets[static_cast<std::size_t>(slot)].kind == hit.kind &&
                                      targets[static_cast<std::size_t>(slot)].id == hit.id)) {
        ++slot;
      }
      TargetAcc& acc = targets[static_cast<std::size_t>(slot)];
      if (slot == target_count) {
        acc = {hit.kind, hit.id, hit.material, 0, 0.0, perpendicular, perpendicular};
        ++target_count;
      }
      ++acc.count;
      acc.sum_m += perpendicular;
      acc.min_m = std::min(acc.min_m, perpendicular);
      acc.max_m = std::max(acc.max_m, perpendicular);
    }

    // The closest target that covers enough of the zone ("closest" target order).
    int chosen = -1;
    double chosen_m = 0.0;
    for (int t = 0; t < target_count; ++t) {
      const TargetAcc& acc = targets[static_cast<std::size_t>(t)];
      if (static_cast<double>(acc.count) < config_.min_covered_fraction * per_zone - 1e-9) continue;
      const double mean = acc.sum_m / acc.count;
      if (chosen < 0 || mean < chosen_m) {
        chosen = t;
        chosen_m = mean;
      }
    }
    const int row = zone / n, col = zone % n;
    const int out_index = reported_index(row, col);
    const auto oi = static_cast<std::size_t>(out_index);
    ZoneTruth& truth = truth_[static_cast<std::size_t>(zone)];
    truth = {};

    auto junk_distance = [&]() -> std::int16_t {
      // Stale/junk slot content: never a clean 0 or maximum (dataset: 0-4862 mm, median 775,
      // 10 % below 22 mm).
      double mm =
          rng_.chance(0.12) ? rng_.uniform(3.0, 40.0) : 800.0 * std::exp(0.8 * rng_.normal());
      mm = std::clamp(mm, 1.0, 4860.0);
      return static_cast<std::int16_t>(std::lround(mm));
    };

    if (chosen < 0) {
      out->nb_target[oi] = 0;
      out->status[oi] = 255;
      out->distance_mm[oi] = config_.realistic ? junk_distance() : std::int16_t{0};
      previous_nb_[oi] = 0;
      continue;
    }
    const TargetAcc& acc = targets[static_cast<std::size_t>(chosen)];
    const double coverage = static_cast<double>(acc.count) / per_zone;
    truth = {acc.kind, acc.id, chosen_m, coverage, acc.material};

    if (!config_.realistic) {
      out->nb_target[oi] = 1;
      out->status[oi] = 5;
      out->distance_mm[oi] = static_cast<std::int16_t>(std::lround(chosen_m * 1000.0));
      previous_nb_[oi] = 1;
      continue;
    }

    // Returned signal ~ reflectivity x coverage / d^2 (a diffuse surface that fills the zone
    // returns about the same at any incidence), expressed as the distance at which a white
    // wall filling the zone would return as much.
    const double equivalent_m = chosen_m / std::sqrt(reflectivity(acc.material) * coverage);
    // A surface seen at a grazing angle (a wall alongside) spreads the return over a range of
    // distances: the sigma and consistency checks fail more often. The floor has its own
    // model, fitted on the dataset (floor_validity).
    const double spread_m = acc.max_m - acc.min_m;
    const double spread_ratio = spread_m / std::max(chosen_m, 0.05);
    bool valid = false;
    if (acc.kind == TargetKind::kFloor) {
      // A Gaussian copula: the row's shared draw mixed with the zone's own keeps each zone's
      // rate and correlates the row.
      const double p_floor =
          floor_validity(chosen_m, spread_ratio, acc.material, config_.floor_fade_m);
      const double latent = std::sqrt(row_share) * row_normal[static_cast<std::size_t>(zone / n)] +
                            std::sqrt(1.0 - row_share) * rng_.normal();
      valid = 0.5 * std::erfc(-latent / std::sqrt(2.0)) < p_floor;
    } else {
      valid = rng_.chance(validity_probability(equivalent_m) *
                          std::exp(-(spread_ratio * spread_ratio) / (0.45 * 0.45)));
    }
    const auto zs = static_cast<std::size_t>(zone);
    const double sigma_m = (0.0015 + 0.004 * chosen_m) * zone_sigma_scale_[zs] + 0.25 * spread_m;
    // The offset grows slowly with distance (a near-linear range-dependent bias).
    double bias_m = zone_bias_m_[zs] * (0.7 + 0.3 * chosen_m);
    if (acc.material == Material::kBrown) bias_m -= 0.008;  // paper: brown's error is smaller
    const double measured_m = chosen_m + bias_m + sigma_m * rng_.normal();
    const auto measured_mm =
        static_cast<std::int16_t>(std::clamp(std::lround(measured_m * 1000.0), 0L, 32767L));

    if (valid) {
      std::uint8_t status = 5;
      // A second target just behind that also covers the zone: "valid with large pulse" (9).
      for (int t = 0; t < target_count; ++t) {
        const TargetAcc& other = targets[static_cast<std::size_t>(t)];
        if (t == chosen) continue;
        const double other_m = other.sum_m / other.count;
        if (other.count * 1.0 >= config_.min_covered_fraction * per_zone && other_m > chosen_m &&
            other_m - chosen_m < kSecondaryWindowM && rng_.chance(0.5)) {
          status = 9;
        }
      }
      // First range after a frame with no target: "valid, no target at previous range" (10).
      if (previous_nb_[oi] == 0 && rng_.chance(0.3)) status = 10;
      out->nb_target[oi] = 1;
      out->status[oi] = status;
      out->distance_mm[oi] = measured_mm;
      previous_nb_[oi] = 1;
    } else if (rng_.chance(0.7)) {
      out->nb_target[oi] = 0;
      out->status[oi] = 255;
      out->distance_mm[oi] = junk_distance();
      previous_nb_[oi] = 0;
    } else {
      // A weak target the sensor reports but flags: target phase (2), consistency (4), sigma
      // (3), or no target at the previous range (10).
      const double u = rng_.uniform();
      out->nb_target[oi] = 1;
      // Dataset mix among the flagged zones: 10 (2.3 %), 2 and 4 (1.2 % each), 3 (0.04 %).
      out->status[oi] = u < 0.24 ? 2 : u < 0.48 ? 4 : u < 0.49 ? 3 : 10;
      out->distance_mm[oi] = measured_mm;
      previous_nb_[oi] = 1;
    }
  }
}

}  // namespace tofpilot::sim

// SPDX-License-Identifier: Apache-2.0
// VL53L5CX emulation: sub-rays per zone cast into the scene, the closest target that covers
// enough of the zone, perpendicular distance, bias, noise, validity and status codes as in
// ../shared/docs/vl53l5cx.md (summarised in docs/simulator.md).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "tofpilot/idl/messages.hpp"
#include "tofpilot/sim/config_error.hpp"
#include "tofpilot/sim/rng.hpp"
#include "tofpilot/sim/scene.hpp"

namespace tofpilot::sim {

struct TofConfig {
  int zones_per_side = 8;             ///< 8 (8x8) or 4 (4x4)
  double fov_deg = 45.0;              ///< square field of view
  double subray_spacing_deg = 1.875;  ///< 3x3 sub-rays per 5.625 deg zone
  double min_covered_fraction = 0.3;  ///< a target must cover this share of a zone
  double rate_hz = 15.0;              ///< 1..15 at 8x8, 1..60 at 4x4
  /// From the geometry sampled (mid-integration) to the frame reaching the controller.
  double latency_s = 0.05;
  double max_range_m = 4.0;       ///< nothing is reported beyond (perpendicular)
  double mount_forward_m = 0.03;  ///< sensor ahead of the body centre
  double mount_yaw_deg = 0.0;     ///< 0 front sensor, 180 back sensor
  /// Mapping from the physical zone grid to the reported order; default = the paper's
  /// convention (row 0 top, col 0 the drone's left).
  bool flip_x = false;
  bool flip_y = false;
  bool transpose = false;
  /// false: ideal sensor (exact perpendicular distance, status 5 wherever a target is hit).
  bool realistic = true;
  /// Floor returns, fitted on the dataset: a zone on a brown floor at d metres is valid with
  /// probability e^(-d / floor_fade_m) (records range from 0.3 to 1.7 m), ...
  double floor_fade_m = 1.0;
  /// ... and the zones of one row come back together or not at all: the share of each
  /// zone's draw that is common to its row (0 independent, 1 the whole row alike).
  double floor_row_correlation = 0.8;

  /// Throws ConfigError naming the field for an impossible configuration.
  void validate() const;
};

/// Pose of the drone body (ground truth): the sensor is derived from it.
struct BodyPose {
  Vec3 position{};
  double yaw_rad = 0.0;
  double pitch_rad = 0.0;  ///< nose down positive (FLU, right-handed about +y)
  double roll_rad = 0.0;   ///< right side down positive
};

/// One measured zone, before the reported-order mapping (for tests and tools).
struct ZoneTruth {
  TargetKind kind = TargetKind::kNone;
  int id = -1;
  double perpendicular_m = 0.0;
  double covered_fraction = 0.0;
  Material material = Material::kBrown;
};

class TofEmulator {
 public:
  TofEmulator(const TofConfig& config, std::uint64_t seed);

  /// Measures one frame from `pose`, filling distance_mm / nb_target / status / resolution of
  /// `out` (ids, seq and stamps are the caller's). `bodies`: people and other drones near the
  /// sensor. Deterministic for a given seed and call sequence.
  void measure(const Scene& scene, const BodyPose& pose, std::span<const Body> bodies,
               idl::DepthFrame* out);

  /// The geometric result of the last measure(), per physical zone (row-major, row 0 top).
  [[nodiscard]] std::span<const ZoneTruth> last_truth() const noexcept {
    return {truth_.data(),
            static_cast<std::size_t>(config_.zones_per_side * config_.zones_per_side)};
  }
  [[nodiscard]] const TofConfig& config() const noexcept { return config_; }
  [[nodiscard]] int subrays_per_zone() const noexcept { return sub_per_side_ * sub_per_side_; }
  /// Reported index of physical zone (row, col) after flip/transpose.
  [[nodiscard]] int reported_index(int row, int col) const noexcept;

 private:
  struct SubRay {
    Vec3 dir_sensor;  // unit, sensor frame (x forward, y left, z up)
    double cos_axis;  // cos of the angle to the sensor axis (perpendicular = range * this)
  };
  TofConfig config_;
  Rng rng_;
  int sub_per_side_ = 3;
  std::vector<SubRay> rays_;       // zone-major: zone * subrays_per_zone + k
  double max_cos_off_axis_ = 1.0;  // smallest cos(angle to the axis) of any sub-ray
  SceneView view_;
  std::array<double, 64> zone_bias_m_{};
  std::array<double, 64> zone_sigma_scale_{};
  std::array<std::uint8_t, 64> previous_nb_{};
  std::array<ZoneTruth, 64> truth_{};
};

}  // namespace tofpilot::sim

// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <array>
#include <cstdint>

#include "tofpilot/onboard/depth_frame.hpp"
#include "tofpilot/onboard/params.hpp"

namespace tofpilot::onboard {

/// 8x8 zone bit set: bit i = zone i (row = i / 8, col = i % 8). `lo` holds rows 0-3,
/// `hi` rows 4-7, so a 32-bit core handles it as two registers.
struct ZoneMask {
  std::uint32_t lo = 0;
  std::uint32_t hi = 0;

  [[nodiscard]] constexpr bool empty() const noexcept { return (lo | hi) == 0; }
  [[nodiscard]] constexpr bool test(unsigned zone) const noexcept {
    return ((zone < 32 ? lo >> zone : hi >> (zone - 32)) & 1u) != 0;
  }
  constexpr void set(unsigned zone) noexcept {
    if (zone < 32) {
      lo |= 1u << zone;
    } else {
      hi |= 1u << (zone - 32);
    }
  }
  [[nodiscard]] constexpr std::uint64_t bits() const noexcept {
    return (static_cast<std::uint64_t>(hi) << 32) | lo;
  }
  friend constexpr bool operator==(const ZoneMask&, const ZoneMask&) = default;
};

/// Features of one 8-connected island of occupied zones, in 8x8 zone coordinates
/// (a 4x4 zone covers a 2x2 block of 8x8 zones).
struct ZoneGroup {
  std::int16_t min_distance_mm = 0;
  std::uint8_t pixel_count = 0;  ///< native zones (4x4 zones for 4x4 frames)
  std::uint8_t top_row = 0;
  std::uint8_t bottom_row = 0;
  std::uint8_t left_col = 0;
  std::uint8_t right_col = 0;
  float mean_row = 0.0f;  ///< f32(sum of rows) / f32(zones), as the firmware computes it
  float mean_col = 0.0f;
};

/// Most islands an 8x8 frame can hold (8-connected: one zone in every other row and col).
inline constexpr std::uint8_t kMaxGroupCapacity = 16;

/// Islands of a frame in raster order of their first zone.
struct GroupSet {
  std::uint8_t total = 0;   ///< all islands, uncapped (the firmware's `n_groups`)
  std::uint8_t stored = 0;  ///< islands kept in `masks` (min(total, cap))
  std::array<ZoneMask, kMaxGroupCapacity> masks{};
};

/// What feature extraction tells the policy about one frame.
struct FrameFeatures {
  std::uint8_t group_count = 0;   ///< all islands incl. 1-zone ones, uncapped
  bool has_target = false;        ///< a stored island with >= min_group_pixels was found
  std::uint8_t target_index = 0;  ///< its raster-order index
  ZoneGroup target{};             ///< valid when has_target
};

/// Stage 1: validity (nb_target == 1, status 5 or 9, distance >= 0) and occupancy
/// (distance <= occupied_max_mm) of every zone, in 8x8 coordinates. Never allocates.
[[nodiscard]] ZoneMask occupancy_mask(const DepthFrame& frame,
                                      std::uint16_t occupied_max_mm) noexcept;

/// Stage 2: 8-connected islands of `occupied`, numbered by their first zone in raster order;
/// the first `cap` (1..kMaxGroupCapacity) are stored, all are counted.
void label_groups(ZoneMask occupied, std::uint8_t cap, GroupSet* out) noexcept;

/// Stage 3: features of one island. `frame` must be 8x8 (the extractor expands 4x4 frames).
[[nodiscard]] ZoneGroup describe_group(ZoneMask group, const DepthFrame& frame) noexcept;

/// Smallest valid distance in `group` (INT16_MAX for an empty group).
[[nodiscard]] std::int16_t group_min_distance_mm(ZoneMask group, const DepthFrame& frame) noexcept;

/// Expands a 4x4 frame to 8x8, each zone filling a 2x2 block; 8x8 frames are copied.
[[nodiscard]] DepthFrame to_8x8(const DepthFrame& frame) noexcept;

/// Stages 1-4 in one pass: occupancy, islands, selection of the nearest island with at least
/// `min_group_pixels` zones among the stored ones (first in raster order on ties), and the
/// features of that island only. Never allocates, never fails.
void extract_features(const DepthFrame& frame, const AvoidanceParams& params,
                      FrameFeatures* out) noexcept;

/// Value-returning form of the above.
[[nodiscard]] inline FrameFeatures extract_features(const DepthFrame& frame,
                                                    const AvoidanceParams& params) noexcept {
  FrameFeatures out;
  extract_features(frame, params, &out);
  return out;
}

}  // namespace tofpilot::onboard

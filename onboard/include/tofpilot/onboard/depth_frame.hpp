// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace tofpilot::onboard {

/// Zone grid of a VL53L5CX frame: 4x4 or 8x8 zones.
enum class Resolution : std::uint8_t { k4x4 = 4, k8x8 = 8 };

inline constexpr std::size_t kMaxZones = 64;

/// One multi-zone ToF frame, laid out as the sensor driver delivers it.
///
/// Zone index = row * width + col. Row 0 is the top of the view (ceiling side), col 0 the
/// drone's left, looking forward. For 4x4 frames only the first 16 entries are used.
/// The arrays are 8-byte aligned so the core can read them a word at a time.
struct alignas(8) DepthFrame {
  std::array<std::int16_t, kMaxZones> distance_mm{};
  std::array<std::uint8_t, kMaxZones> nb_target{};  ///< targets detected in the zone (0 or 1)
  std::array<std::uint8_t, kMaxZones> status{};     ///< VL53L5CX target_status (5, 9 = valid)
  Resolution resolution{Resolution::k8x8};

  /// Status the sensor reports for "no target" (nb_target == 0).
  static constexpr std::uint8_t kStatusNoTarget = 255;
  static constexpr std::uint8_t kStatusValid = 5;

  [[nodiscard]] constexpr std::size_t width() const noexcept {
    return static_cast<std::size_t>(resolution);
  }
  [[nodiscard]] constexpr std::size_t zone_count() const noexcept { return width() * width(); }

  /// A frame in which every zone reports "no target" (never occupied).
  [[nodiscard]] static constexpr DepthFrame all_invalid(
      Resolution res = Resolution::k8x8) noexcept {
    DepthFrame f{};
    f.resolution = res;
    for (auto& s : f.status) s = kStatusNoTarget;
    return f;
  }

  /// Sets one zone; `row`, `col` < width().
  constexpr void set_zone(std::size_t row, std::size_t col, std::int16_t distance,
                          std::uint8_t zone_status = kStatusValid,
                          std::uint8_t targets = 1) noexcept {
    const std::size_t i = row * width() + col;
    distance_mm[i] = distance;
    status[i] = zone_status;
    nb_target[i] = targets;
  }
};

/// True when the sensor's measurement of zone `i` is trustworthy: one target and status 5 or 9.
[[nodiscard]] constexpr bool zone_valid(const DepthFrame& f, std::size_t i) noexcept {
  return f.nb_target[i] == 1 && (f.status[i] == 5 || f.status[i] == 9);
}

}  // namespace tofpilot::onboard

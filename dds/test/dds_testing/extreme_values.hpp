// SPDX-License-Identifier: Apache-2.0
// Deterministic field values at the limits of their types, for tests that check every field
// survives a trip (the interop matrix, the MCAP third-party readers).
#pragma once

#include <limits>
#include <random>
#include <type_traits>

namespace tofpilot::dds::testing {

/// Booleans at random; floats from {0, -0, max, lowest, min, denorm_min, 1/3, -1e-7};
/// integers min, max or random.
template <typename T>
T extreme(std::mt19937& rng) {
  if constexpr (std::is_same_v<T, bool>) {
    return rng() % 2 == 0;
  } else if constexpr (std::is_floating_point_v<T>) {
    static const T values[] = {T(0),
                               -T(0),
                               std::numeric_limits<T>::max(),
                               std::numeric_limits<T>::lowest(),
                               std::numeric_limits<T>::min(),
                               std::numeric_limits<T>::denorm_min(),
                               T(1) / T(3),
                               T(-1e-7)};
    return values[rng() % 8];
  } else {
    switch (rng() % 4) {
      case 0: return std::numeric_limits<T>::min();
      case 1: return std::numeric_limits<T>::max();
      default: return static_cast<T>(rng());
    }
  }
}

}  // namespace tofpilot::dds::testing

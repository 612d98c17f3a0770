// SPDX-License-Identifier: Apache-2.0
#include "reference_features.hpp"

#include <array>
#include <cstdint>

namespace tofpilot::testing {

using onboard::DepthFrame;
using onboard::FrameFeatures;
using onboard::ZoneGroup;

onboard::FrameFeatures reference_extract_features(const DepthFrame& frame,
                                                  const onboard::AvoidanceParams& params) {
  const int w = static_cast<int>(frame.width());
  const int n = w * w;
  // 8x8-equivalent coordinates: a 4x4 zone (r, c) covers rows 2r..2r+1, cols 2c..2c+1.
  const int scale = 8 / w;
  std::array<bool, 64> occupied{};
  for (int i = 0; i < n; ++i) {
    const bool valid = frame.nb_target[static_cast<std::size_t>(i)] == 1 &&
                       (frame.status[static_cast<std::size_t>(i)] == 5 ||
                        frame.status[static_cast<std::size_t>(i)] == 9);
    const int d = frame.distance_mm[static_cast<std::size_t>(i)];
    const int limit = params.occupied_max_mm > 32767 ? 32767 : params.occupied_max_mm;
    occupied[static_cast<std::size_t>(i)] = valid && d >= 0 && d <= limit;
  }
  int cap = params.max_groups;
  if (cap < 1) cap = 1;
  if (cap > onboard::kMaxGroupCapacity) cap = onboard::kMaxGroupCapacity;

  struct Island {
    int min_mm = 1 << 30;
    int zones = 0;
    int top = 99, bottom = -1, left = 99, right = -1;
    long sum_rows8 = 0, sum_cols8 = 0;  // over 8x8-equivalent zones
  };
  std::array<Island, onboard::kMaxGroupCapacity> islands{};
  std::array<bool, 64> visited{};
  int count = 0;
  for (int start = 0; start < n; ++start) {
    if (!occupied[static_cast<std::size_t>(start)] || visited[static_cast<std::size_t>(start)]) {
      continue;
    }
    Island isl;
    std::array<int, 64> stack{};
    int top = 0;
    stack[static_cast<std::size_t>(top++)] = start;
    visited[static_cast<std::size_t>(start)] = true;
    while (top > 0) {
      const int z = stack[static_cast<std::size_t>(--top)];
      const int r = z / w;
      const int c = z % w;
      isl.zones += 1;
      const int d = frame.distance_mm[static_cast<std::size_t>(z)];
      if (d < isl.min_mm) isl.min_mm = d;
      if (r * scale < isl.top) isl.top = r * scale;
      if (r * scale + scale - 1 > isl.bottom) isl.bottom = r * scale + scale - 1;
      if (c * scale < isl.left) isl.left = c * scale;
      if (c * scale + scale - 1 > isl.right) isl.right = c * scale + scale - 1;
      for (int dr = 0; dr < scale; ++dr) {
        for (int dc = 0; dc < scale; ++dc) {
          isl.sum_rows8 += r * scale + dr;
          isl.sum_cols8 += c * scale + dc;
        }
      }
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = r + dr;
          const int cc = c + dc;
          if ((dr == 0 && dc == 0) || rr < 0 || rr >= w || cc < 0 || cc >= w) continue;
          const auto q = static_cast<std::size_t>(rr * w + cc);
          if (occupied[q] && !visited[q]) {
            visited[q] = true;
            stack[static_cast<std::size_t>(top++)] = static_cast<int>(q);
          }
        }
      }
    }
    if (count < cap) islands[static_cast<std::size_t>(count)] = isl;
    ++count;
  }

  FrameFeatures out{};
  out.group_count = static_cast<std::uint8_t>(count);
  int best = -1;
  for (int k = 0; k < count && k < cap; ++k) {
    const Island& isl = islands[static_cast<std::size_t>(k)];
    if (isl.zones < params.min_group_pixels) continue;
    if (best < 0 || isl.min_mm < islands[static_cast<std::size_t>(best)].min_mm) best = k;
  }
  if (best >= 0) {
    const Island& isl = islands[static_cast<std::size_t>(best)];
    const int zones8 = isl.zones * scale * scale;
    out.has_target = true;
    out.target_index = static_cast<std::uint8_t>(best);
    ZoneGroup& g = out.target;
    g.min_distance_mm = static_cast<std::int16_t>(isl.min_mm);
    g.pixel_count = static_cast<std::uint8_t>(isl.zones);
    g.top_row = static_cast<std::uint8_t>(isl.top);
    g.bottom_row = static_cast<std::uint8_t>(isl.bottom);
    g.left_col = static_cast<std::uint8_t>(isl.left);
    g.right_col = static_cast<std::uint8_t>(isl.right);
    g.mean_row = static_cast<float>(isl.sum_rows8) / static_cast<float>(zones8);
    g.mean_col = static_cast<float>(isl.sum_cols8) / static_cast<float>(zones8);
  }
  return out;
}

}  // namespace tofpilot::testing

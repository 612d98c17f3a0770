// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/onboard/features.hpp"

#include <random>

#include <gtest/gtest.h>

#include "reference_features.hpp"

namespace tofpilot::onboard {
namespace {

DepthFrame frame_from(const char* rows[8], std::int16_t distance_mm = 1000) {
  // '#' = valid zone at distance_mm, digits = valid zone at digit * 100 mm, '.' = no target.
  DepthFrame f = DepthFrame::all_invalid();
  for (std::size_t r = 0; r < 8; ++r) {
    for (std::size_t c = 0; c < 8; ++c) {
      const char ch = rows[r][c];
      if (ch == '#') f.set_zone(r, c, distance_mm);
      if (ch >= '0' && ch <= '9') f.set_zone(r, c, static_cast<std::int16_t>((ch - '0') * 100));
    }
  }
  return f;
}

TEST(OccupancyTest, OnlyOneTargetWithStatusFiveOrNineWithinRangeIsOccupied) {
  // GIVEN one zone per validity case
  DepthFrame f = DepthFrame::all_invalid();
  f.set_zone(0, 0, 500, 5, 1);   // valid
  f.set_zone(0, 1, 500, 9, 1);   // valid, large pulse
  f.set_zone(0, 2, 500, 6, 1);   // status 6 is not valid
  f.set_zone(0, 3, 500, 10, 1);  // nor 10
  f.set_zone(0, 4, 500, 5, 0);   // no target
  f.set_zone(0, 5, 500, 5, 2);   // two targets
  f.set_zone(0, 6, 2000, 5, 1);  // boundary, inclusive
  f.set_zone(0, 7, 2001, 5, 1);  // just beyond
  f.set_zone(1, 0, 0, 5, 1);     // 0 mm exists in the data and is occupied
  f.set_zone(1, 1, -1, 5, 1);    // negative: physically impossible, treated as invalid
  f.set_zone(1, 2, 13, 1, 1);    // status 1 and 13 differ from 5/9 in exactly the bits
  f.set_zone(1, 3, 13, 13, 1);   //   the word-parallel test looks at
  f.set_zone(1, 4, -32768, 5, 1);
  f.set_zone(1, 5, 32767, 5, 1);
  // WHEN the occupancy mask is computed
  const ZoneMask m = occupancy_mask(f, 2000);
  // THEN exactly the valid, in-range zones are set
  EXPECT_EQ(m.bits(), (1ull << 0) | (1ull << 1) | (1ull << 6) | (1ull << 8));
}

TEST(OccupancyTest, EveryStatusAndTargetCountAgreesWithZoneValid) {
  for (unsigned s = 0; s < 256; ++s) {
    for (unsigned nb = 0; nb < 4; ++nb) {
      DepthFrame f = DepthFrame::all_invalid();
      for (std::size_t z = 0; z < 64; ++z) {
        // Neighbouring lanes get other values so cross-lane leaks would show.
        f.distance_mm[z] = static_cast<std::int16_t>(z % 3 == 0 ? 100 : 1999 + z % 4);
        f.status[z] = static_cast<std::uint8_t>(z % 2 == 0 ? s : 255 - s);
        f.nb_target[z] = static_cast<std::uint8_t>(z % 2 == 0 ? nb : 1);
      }
      const ZoneMask m = occupancy_mask(f, 2000);
      for (unsigned z = 0; z < 64; ++z) {
        const bool expected = zone_valid(f, z) && f.distance_mm[z] <= 2000;
        ASSERT_EQ(m.test(z), expected) << "status " << s << " nb " << nb << " zone " << z;
      }
    }
  }
}

TEST(OccupancyTest, LimitIsConfigurable) {
  DepthFrame f = DepthFrame::all_invalid();
  f.set_zone(2, 2, 1000);
  f.set_zone(2, 3, 1001);
  EXPECT_EQ(occupancy_mask(f, 1000).bits(), 1ull << 18);
  EXPECT_EQ(occupancy_mask(f, 0).bits(), 0u);
  EXPECT_EQ(occupancy_mask(f, 65535).bits(), (1ull << 18) | (1ull << 19));
}

TEST(LabelGroupsTest, DiagonalChainIsOneIsland) {
  const char* rows[8] = {"#.......", ".#......", "..#.....", "...#....",
                         "....#...", ".....#..", "......#.", ".......#"};
  GroupSet g;
  label_groups(occupancy_mask(frame_from(rows), 2000), 6, &g);
  EXPECT_EQ(g.total, 1);
  EXPECT_EQ(g.masks[0].bits(), 0x8040201008040201ull);
}

TEST(LabelGroupsTest, AntiDiagonalAndRowWrapAreHandled) {
  // GIVEN zones at the right edge of one row and the left edge of the next: not neighbours
  const char* rows[8] = {".......#", "#.......", "......#.", ".....#..",
                         "........", "........", "........", "........"};
  GroupSet g;
  label_groups(occupancy_mask(frame_from(rows), 2000), 6, &g);
  // THEN (0,7) and (1,0) are separate islands; (2,6) and (3,5) touch diagonally
  EXPECT_EQ(g.total, 3);
  EXPECT_EQ(g.masks[0].bits(), 1ull << 7);
  EXPECT_EQ(g.masks[1].bits(), 1ull << 8);
  EXPECT_EQ(g.masks[2].bits(), (1ull << 22) | (1ull << 29));
}

TEST(LabelGroupsTest, IslandsCrossingTheHalfBoundaryStayWhole) {
  const char* rows[8] = {"........", "........", "........", "...#....",
                         "....#...", "...#....", "........", "........"};
  GroupSet g;
  label_groups(occupancy_mask(frame_from(rows), 2000), 6, &g);
  EXPECT_EQ(g.total, 1);
  EXPECT_EQ(g.masks[0].bits(), (1ull << 27) | (1ull << 36) | (1ull << 43));
}

TEST(LabelGroupsTest, SpiralNeedsManyRoundsAndIsStillOneIsland) {
  const char* rows[8] = {"########", ".......#", "######.#", "#....#.#",
                         "#.##.#.#", "#.#..#.#", "#.####.#", "#......#"};
  GroupSet g;
  label_groups(occupancy_mask(frame_from(rows), 2000), 6, &g);
  // THEN the outer frame (row 0 + col 7) and the inner spiral arm (21 zones, a long path from
  // its first zone) are two islands
  ASSERT_EQ(g.total, 2);
  EXPECT_EQ(__builtin_popcountll(g.masks[0].bits()), 15);
  EXPECT_EQ(__builtin_popcountll(g.masks[1].bits()), 21);
}

TEST(LabelGroupsTest, SeventhIslandIsCountedButNotStored) {
  // GIVEN 8 isolated 2-zone islands, the nearest being the 7th in raster order
  DepthFrame f = DepthFrame::all_invalid();
  for (std::size_t k = 0; k < 8; ++k) {
    const std::size_t r = (k / 4) * 4;
    const std::size_t c = (k % 4) * 2;
    const auto d = static_cast<std::int16_t>(k == 6 ? 300 : 900);
    f.set_zone(r, c, d);
    f.set_zone(r + 1, c, d);
  }
  // WHEN extracted with the firmware cap of 6
  const FrameFeatures capped = extract_features(f, AvoidanceParams{});
  // THEN all 8 are counted, but the 7th cannot be selected: the first 900 mm one is
  EXPECT_EQ(capped.group_count, 8);
  ASSERT_TRUE(capped.has_target);
  EXPECT_EQ(capped.target_index, 0);
  EXPECT_EQ(capped.target.min_distance_mm, 900);
  // AND with the cap lifted the 7th is chosen
  AvoidanceParams uncapped;
  uncapped.max_groups = kMaxGroupCapacity;
  const FrameFeatures all = extract_features(f, uncapped);
  EXPECT_EQ(all.target_index, 6);
  EXPECT_EQ(all.target.min_distance_mm, 300);
}

TEST(LabelGroupsTest, CheckerboardHasSixteenIslands) {
  DepthFrame f = DepthFrame::all_invalid();
  for (std::size_t r = 0; r < 8; r += 2) {
    for (std::size_t c = 0; c < 8; c += 2) f.set_zone(r, c, 500);
  }
  GroupSet g;
  label_groups(occupancy_mask(f, 2000), kMaxGroupCapacity, &g);
  EXPECT_EQ(g.total, 16);
  EXPECT_EQ(g.stored, 16);
  const FrameFeatures feat = extract_features(f, AvoidanceParams{});
  EXPECT_EQ(feat.group_count, 16);
  EXPECT_FALSE(feat.has_target);  // all single zones
}

TEST(ExtractFeaturesTest, AllInvalidFrameHasNoGroups) {
  const FrameFeatures feat = extract_features(DepthFrame::all_invalid(), AvoidanceParams{});
  EXPECT_EQ(feat.group_count, 0);
  EXPECT_FALSE(feat.has_target);
}

TEST(ExtractFeaturesTest, SinglePixelIslandsAreCountedButNeverSelected) {
  DepthFrame f = DepthFrame::all_invalid();
  f.set_zone(1, 1, 200);
  f.set_zone(5, 6, 300);
  const FrameFeatures feat = extract_features(f, AvoidanceParams{});
  EXPECT_EQ(feat.group_count, 2);
  EXPECT_FALSE(feat.has_target);
}

TEST(ExtractFeaturesTest, NearestIslandWinsAndTiesGoToTheFirstInRasterOrder) {
  const char* rows[8] = {"55....55", "........", "........", "........",
                         "........", "........", "77......", "7......."};
  const FrameFeatures feat = extract_features(frame_from(rows), AvoidanceParams{});
  EXPECT_EQ(feat.group_count, 3);
  ASSERT_TRUE(feat.has_target);
  EXPECT_EQ(feat.target_index, 0);
  EXPECT_EQ(feat.target.left_col, 0);
  EXPECT_EQ(feat.target.min_distance_mm, 500);
}

TEST(ExtractFeaturesTest, FeaturesOfTheSelectedIsland) {
  const char* rows[8] = {"........", "........", "..9#....", "..##....",
                         "..#4#...", "........", "........", "........"};
  const FrameFeatures feat = extract_features(frame_from(rows, 800), AvoidanceParams{});
  ASSERT_TRUE(feat.has_target);
  const ZoneGroup& g = feat.target;
  EXPECT_EQ(g.min_distance_mm, 400);
  EXPECT_EQ(g.pixel_count, 7);
  EXPECT_EQ(g.top_row, 2);
  EXPECT_EQ(g.bottom_row, 4);
  EXPECT_EQ(g.left_col, 2);
  EXPECT_EQ(g.right_col, 4);
  EXPECT_EQ(g.mean_row, static_cast<float>(2 + 2 + 3 + 3 + 4 + 4 + 4) / 7.0f);
  EXPECT_EQ(g.mean_col, static_cast<float>(2 + 3 + 2 + 3 + 2 + 3 + 4) / 7.0f);
}

TEST(ExtractFeaturesTest, FourByFourFrameUsesEightByEightCoordinates) {
  // GIVEN a 4x4 frame with a 2-zone island at native (1,1)-(1,2)
  DepthFrame f = DepthFrame::all_invalid(Resolution::k4x4);
  f.set_zone(1, 1, 600);
  f.set_zone(1, 2, 650);
  f.set_zone(3, 0, 100);  // a single native zone: counted, never selected
  const FrameFeatures feat = extract_features(f, AvoidanceParams{});
  EXPECT_EQ(feat.group_count, 2);
  ASSERT_TRUE(feat.has_target);
  const ZoneGroup& g = feat.target;
  EXPECT_EQ(g.pixel_count, 2);  // native zones
  EXPECT_EQ(g.top_row, 2);
  EXPECT_EQ(g.bottom_row, 3);
  EXPECT_EQ(g.left_col, 2);
  EXPECT_EQ(g.right_col, 5);
  EXPECT_FLOAT_EQ(g.mean_row, 2.5f);
  EXPECT_FLOAT_EQ(g.mean_col, 3.5f);
  EXPECT_EQ(g.min_distance_mm, 600);
}

TEST(ExtractFeaturesTest, ToEightByEightReplicatesEachZoneIntoABlock) {
  DepthFrame f = DepthFrame::all_invalid(Resolution::k4x4);
  f.set_zone(3, 2, 1234, 9, 1);
  const DepthFrame big = to_8x8(f);
  EXPECT_EQ(big.resolution, Resolution::k8x8);
  for (std::size_t r = 0; r < 8; ++r) {
    for (std::size_t c = 0; c < 8; ++c) {
      const bool inside = r >= 6 && c >= 4 && c <= 5;
      EXPECT_EQ(big.distance_mm[r * 8 + c] == 1234, inside) << r << "," << c;
      EXPECT_EQ(big.status[r * 8 + c] == 9, inside);
    }
  }
}

TEST(ExtractFeaturesTest, MinGroupPixelsIsConfigurable) {
  DepthFrame f = DepthFrame::all_invalid();
  f.set_zone(3, 3, 500);
  AvoidanceParams p;
  p.min_group_pixels = 1;
  EXPECT_TRUE(extract_features(f, p).has_target);
  p.min_group_pixels = 3;
  f.set_zone(3, 4, 500);
  EXPECT_FALSE(extract_features(f, p).has_target);
}

// Randomised equivalence with the plain reference on frames built to hit edge cases:
// clustered occupancy, every status, nb 0..2, distances around the limits, both resolutions.
TEST(ExtractFeaturesTest, MatchesTheReferenceOnHundredThousandRandomFrames) {
  std::mt19937 rng(20261213);
  std::uniform_int_distribution<int> pct(0, 99);
  std::uniform_int_distribution<int> any_mm(-32768, 32767);
  std::uniform_int_distribution<int> near_mm(0, 2100);
  std::uniform_int_distribution<int> byte(0, 255);
  std::size_t with_target = 0;
  for (int iter = 0; iter < 100000; ++iter) {
    DepthFrame f = DepthFrame::all_invalid(pct(rng) < 10 ? Resolution::k4x4 : Resolution::k8x8);
    const int density = pct(rng);
    for (std::size_t z = 0; z < f.zone_count(); ++z) {
      if (pct(rng) < density) {
        f.set_zone(z / f.width(), z % f.width(), static_cast<std::int16_t>(near_mm(rng)),
                   static_cast<std::uint8_t>(pct(rng) < 80 ? (pct(rng) < 50 ? 5 : 9) : byte(rng)),
                   static_cast<std::uint8_t>(pct(rng) < 95 ? 1 : pct(rng) % 3));
      } else if (pct(rng) < 20) {
        f.distance_mm[z] = static_cast<std::int16_t>(any_mm(rng));  // junk under "no target"
      }
      if (pct(rng) < 2) f.distance_mm[z] = static_cast<std::int16_t>(any_mm(rng));
    }
    AvoidanceParams p;
    if (pct(rng) < 30) {
      p.occupied_max_mm = static_cast<std::uint16_t>(near_mm(rng));
      p.max_groups = static_cast<std::uint8_t>(1 + pct(rng) % 16);
      p.min_group_pixels = static_cast<std::uint8_t>(1 + pct(rng) % 4);
    }
    const FrameFeatures a = extract_features(f, p);
    const FrameFeatures b = testing::reference_extract_features(f, p);
    ASSERT_EQ(a.group_count, b.group_count) << "iteration " << iter;
    ASSERT_EQ(a.has_target, b.has_target) << "iteration " << iter;
    if (!a.has_target) continue;
    ++with_target;
    ASSERT_EQ(a.target_index, b.target_index) << "iteration " << iter;
    ASSERT_EQ(a.target.min_distance_mm, b.target.min_distance_mm) << "iteration " << iter;
    ASSERT_EQ(a.target.pixel_count, b.target.pixel_count) << "iteration " << iter;
    ASSERT_EQ(a.target.top_row, b.target.top_row) << "iteration " << iter;
    ASSERT_EQ(a.target.bottom_row, b.target.bottom_row) << "iteration " << iter;
    ASSERT_EQ(a.target.left_col, b.target.left_col) << "iteration " << iter;
    ASSERT_EQ(a.target.right_col, b.target.right_col) << "iteration " << iter;
    ASSERT_EQ(a.target.mean_row, b.target.mean_row) << "iteration " << iter;
    ASSERT_EQ(a.target.mean_col, b.target.mean_col) << "iteration " << iter;
  }
  EXPECT_GT(with_target, 50000u);  // the generator really exercises selection
}

}  // namespace
}  // namespace tofpilot::onboard

// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/world/geometry.hpp"

#include <vector>

#include <gtest/gtest.h>

namespace tofpilot::world {
namespace {

const std::vector<Vec2> kSquare{{0, 0}, {1, 0}, {1, 1}, {0, 1}};

TEST(Geometry, AreaIsSignedByOrientation) {
  EXPECT_DOUBLE_EQ(signed_area(kSquare), 1.0);
  const std::vector<Vec2> clockwise{{0, 0}, {0, 1}, {1, 1}, {1, 0}};
  EXPECT_DOUBLE_EQ(signed_area(clockwise), -1.0);
}

TEST(Geometry, PointInPolygon) {
  EXPECT_TRUE(point_in_polygon({0.5, 0.5}, kSquare));
  EXPECT_FALSE(point_in_polygon({1.5, 0.5}, kSquare));
  EXPECT_FALSE(point_in_polygon({0.5, -0.01}, kSquare));
}

TEST(Geometry, DistanceToBoundary) {
  EXPECT_DOUBLE_EQ(distance_to_polygon_boundary({0.5, 0.25}, kSquare), 0.25);
  EXPECT_DOUBLE_EQ(distance_to_polygon_boundary({2.0, 0.5}, kSquare), 1.0);
  EXPECT_DOUBLE_EQ(distance_to_segment({2, 2}, {0, 0}, {1, 0}), std::hypot(1.0, 2.0));
}

TEST(Geometry, SelfIntersectionIsFound) {
  EXPECT_FALSE(polygon_self_intersects(kSquare));
  const std::vector<Vec2> bow_tie{{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  EXPECT_TRUE(polygon_self_intersects(bow_tie));
}

TEST(Geometry, RotateIsCounterClockwise) {
  const Vec2 r = rotate({1, 0}, kPi / 2);
  EXPECT_NEAR(r.x, 0.0, 1e-12);
  EXPECT_NEAR(r.y, 1.0, 1e-12);
}

}  // namespace
}  // namespace tofpilot::world

// Polyline geometry used by centerlines, pose matching and lookahead.

#include <navee/nav/geometry.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

using navee::nav::Point2;

TEST(NavGeometry, LengthAndPointAt) {
  const std::vector<Point2> l{{0, 0}, {3, 0}, {3, 4}};
  EXPECT_DOUBLE_EQ(navee::nav::polyline_length(l), 7.0);
  const Point2 p = navee::nav::point_at(l, 5.0);
  EXPECT_NEAR(p.x, 3.0, 1e-12);
  EXPECT_NEAR(p.y, 2.0, 1e-12);
  EXPECT_NEAR(navee::nav::heading_at(l, 1.0), 0.0, 1e-12);
  EXPECT_NEAR(navee::nav::heading_at(l, 6.0), std::numbers::pi / 2, 1e-12);
  const Point2 past = navee::nav::point_at(l, 100.0);
  EXPECT_DOUBLE_EQ(past.y, 4.0);
}

TEST(NavGeometry, ResampleIsEvenByArcLength) {
  const std::vector<Point2> l{{0, 0}, {1, 0}, {10, 0}};
  const auto r = navee::nav::resample(l, 11);
  ASSERT_EQ(r.size(), 11u);
  for (size_t i = 0; i < r.size(); ++i) EXPECT_NEAR(r[i].x, static_cast<double>(i), 1e-12);
}

TEST(NavGeometry, CenterlineOfParallelBoundsIsTheMiddle) {
  // Bounds with different point counts: the centerline is resampled, not paired point by point.
  const std::vector<Point2> left{{0, 2}, {10, 2}};
  const std::vector<Point2> right{{0, 0}, {2, 0}, {7, 0}, {10, 0}};
  const auto c = navee::nav::centerline(left, right);
  ASSERT_GE(c.size(), 2u);
  for (const Point2& p : c) EXPECT_NEAR(p.y, 1.0, 1e-12);
  EXPECT_NEAR(c.front().x, 0.0, 1e-12);
  EXPECT_NEAR(c.back().x, 10.0, 1e-12);
  EXPECT_NEAR(navee::nav::polyline_length(c), 10.0, 1e-9);
}

TEST(NavGeometry, ProjectGivesArcLengthAndSide) {
  const std::vector<Point2> l{{0, 0}, {10, 0}, {10, 10}};
  const auto left = navee::nav::project(l, {4, 1});
  EXPECT_NEAR(left.arc_length, 4.0, 1e-12);
  EXPECT_NEAR(left.signed_offset, 1.0, 1e-12);
  const auto right = navee::nav::project(l, {11, 5});
  EXPECT_NEAR(right.arc_length, 15.0, 1e-12);
  EXPECT_NEAR(right.signed_offset, -1.0, 1e-12);
  EXPECT_EQ(right.segment, 1u);
}

TEST(NavGeometry, InsidePolygonAndCrossings) {
  const std::vector<Point2> square{{0, 0}, {4, 0}, {4, 4}, {0, 4}};
  EXPECT_TRUE(navee::nav::inside_polygon(square, {2, 2}));
  EXPECT_FALSE(navee::nav::inside_polygon(square, {5, 2}));
  const std::vector<Point2> path{{-1, 1}, {5, 1}};
  const auto s = navee::nav::crossings(path, std::vector<Point2>{{0, 0}, {0, 4}, {4, 4}, {4, 0}});
  ASSERT_EQ(s.size(), 2u);
  EXPECT_NEAR(s[0], 1.0, 1e-12);
  EXPECT_NEAR(s[1], 5.0, 1e-12);
}

TEST(NavGeometry, NormalizeAngle) {
  EXPECT_NEAR(navee::nav::normalize_angle(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(navee::nav::normalize_angle(-std::numbers::pi / 2 - 2 * std::numbers::pi), -std::numbers::pi / 2, 1e-12);
}

TEST(NavGeometry, DegenerateInputsDoNotCrash) {
  const std::vector<Point2> empty;
  const std::vector<Point2> one{{1, 1}};
  EXPECT_EQ(navee::nav::polyline_length(empty), 0.0);
  EXPECT_TRUE(navee::nav::resample(empty, 5).empty());
  EXPECT_EQ(navee::nav::resample(one, 3).size(), 3u);
  EXPECT_TRUE(navee::nav::centerline(empty, one).empty());
  EXPECT_EQ(navee::nav::project(one, {2, 1}).distance, 1.0);
  EXPECT_FALSE(navee::nav::inside_polygon(empty, {0, 0}));
}

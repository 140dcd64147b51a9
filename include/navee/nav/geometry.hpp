#pragma once
// Planar geometry on map-metre polylines, shared by the loader (centerlines), routing (pose matching)
// and lookahead. Polylines are spans of Point2 so callers keep their own storage.

#include <navee/nav/map.hpp>

#include <cstddef>
#include <span>
#include <vector>

namespace navee::nav {

double distance(Point2 a, Point2 b);
double polyline_length(std::span<const Point2> line);

// `count` >= 2 points spaced evenly by arc length along `line` (first and last included).
std::vector<Point2> resample(std::span<const Point2> line, size_t count);

// Point at arc length s along the line (clamped to [0, length]).
Point2 point_at(std::span<const Point2> line, double s);

// Heading (radians, atan2(dy, dx)) of the segment at arc length s.
double heading_at(std::span<const Point2> line, double s);

// Lanelet2's centerline: both bounds resampled to a common number of points and averaged pairwise.
// Bounds must already be in driving order.
std::vector<Point2> centerline(std::span<const Point2> left, std::span<const Point2> right);

// Orthogonal projection of a point onto a polyline.
struct LineProjection {
  double arc_length = 0.0;  // along the line to the foot point
  double distance = 0.0;    // unsigned distance from the point to the foot
  double signed_offset = 0.0;  // > 0 when the point lies left of the line
  Point2 foot;
  double heading = 0.0;     // of the segment holding the foot
  size_t segment = 0;       // index of its first point
};
LineProjection project(std::span<const Point2> line, Point2 p);

// Even-odd rule; the polygon is implicitly closed.
bool inside_polygon(std::span<const Point2> polygon, Point2 p);

// The lanelet's polygon: left bound forward then right bound backward.
std::vector<Point2> lanelet_polygon(const Lanelet& lanelet);

// Arc lengths along `a` where it crosses polyline `b` (sorted). Used for "where the route crosses X".
std::vector<double> crossings(std::span<const Point2> a, std::span<const Point2> b);

// Wraps an angle to (-pi, pi].
double normalize_angle(double radians);

}  // namespace navee::nav

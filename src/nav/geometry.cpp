// Planar polyline geometry in map metres.

#include <navee/nav/geometry.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace navee::nav {

double distance(Point2 a, Point2 b) { return std::hypot(b.x - a.x, b.y - a.y); }

double polyline_length(std::span<const Point2> line) {
  double length = 0.0;
  for (size_t i = 1; i < line.size(); ++i) length += distance(line[i - 1], line[i]);
  return length;
}

Point2 point_at(std::span<const Point2> line, double s) {
  if (line.empty()) return {};
  if (s <= 0.0 || line.size() == 1) return line.front();
  double walked = 0.0;
  for (size_t i = 1; i < line.size(); ++i) {
    const double seg = distance(line[i - 1], line[i]);
    if (walked + seg >= s && seg > 0.0) {
      const double t = (s - walked) / seg;
      return {line[i - 1].x + t * (line[i].x - line[i - 1].x), line[i - 1].y + t * (line[i].y - line[i - 1].y)};
    }
    walked += seg;
  }
  return line.back();
}

double heading_at(std::span<const Point2> line, double s) {
  if (line.size() < 2) return 0.0;
  double walked = 0.0;
  size_t best = 0;
  // The last non-degenerate segment that starts at or before s.
  for (size_t i = 1; i < line.size(); ++i) {
    const double seg = distance(line[i - 1], line[i]);
    if (seg > 0.0) {
      best = i - 1;
      if (walked + seg >= s) break;
    }
    walked += seg;
  }
  const Point2 a = line[best];
  const Point2 b = line[std::min(best + 1, line.size() - 1)];
  return std::atan2(b.y - a.y, b.x - a.x);
}

std::vector<Point2> resample(std::span<const Point2> line, size_t count) {
  count = std::max<size_t>(count, 2);
  std::vector<Point2> out;
  if (line.empty()) return out;
  out.reserve(count);
  const double length = polyline_length(line);
  // One forward walk instead of point_at per sample: O(points + count).
  size_t seg = 1;
  double seg_start = 0.0;
  for (size_t k = 0; k < count; ++k) {
    const double s = length * static_cast<double>(k) / static_cast<double>(count - 1);
    while (seg < line.size()) {
      const double len = distance(line[seg - 1], line[seg]);
      if (seg_start + len >= s || seg + 1 == line.size()) break;
      seg_start += len;
      ++seg;
    }
    if (seg >= line.size()) {
      out.push_back(line.back());
      continue;
    }
    const double len = distance(line[seg - 1], line[seg]);
    const double t = len > 0.0 ? std::clamp((s - seg_start) / len, 0.0, 1.0) : 0.0;
    out.push_back({line[seg - 1].x + t * (line[seg].x - line[seg - 1].x),
                   line[seg - 1].y + t * (line[seg].y - line[seg - 1].y)});
  }
  out.back() = line.back();
  return out;
}

std::vector<Point2> centerline(std::span<const Point2> left, std::span<const Point2> right) {
  if (left.empty() || right.empty()) return {};
  // Resolution of about a metre (at least as many points as the denser bound) keeps curves faithful
  // without bloating long straight lanelets.
  constexpr double kResolution = 1.0;
  constexpr size_t kMaxPoints = 4096;
  const double longest = std::max(polyline_length(left), polyline_length(right));
  // Clamp in floating point first: absurd coordinates in a hostile map must not overflow the cast.
  const double by_length = std::isfinite(longest) ? std::min(std::ceil(longest / kResolution) + 1.0,
                                                             static_cast<double>(kMaxPoints))
                                                  : 2.0;
  size_t count = std::max({left.size(), right.size(), static_cast<size_t>(by_length)});
  count = std::min(count, kMaxPoints);
  const auto l = resample(left, count);
  const auto r = resample(right, count);
  std::vector<Point2> center(count);
  for (size_t i = 0; i < count; ++i) center[i] = {(l[i].x + r[i].x) * 0.5, (l[i].y + r[i].y) * 0.5};
  return center;
}

LineProjection project(std::span<const Point2> line, Point2 p) {
  LineProjection best;
  if (line.empty()) return best;
  if (line.size() == 1) {
    best.foot = line.front();
    best.distance = distance(p, line.front());
    return best;
  }
  best.distance = std::numeric_limits<double>::infinity();
  double walked = 0.0;
  for (size_t i = 1; i < line.size(); ++i) {
    const Point2 a = line[i - 1];
    const Point2 b = line[i];
    const double dx = b.x - a.x;
    const double dy = b.y - a.y;
    const double len2 = dx * dx + dy * dy;
    const double seg = std::sqrt(len2);
    const double t = len2 > 0.0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
    const Point2 foot{a.x + t * dx, a.y + t * dy};
    const double d = distance(p, foot);
    if (d < best.distance) {
      best.distance = d;
      best.foot = foot;
      best.arc_length = walked + t * seg;
      best.segment = i - 1;
      best.heading = std::atan2(dy, dx);
      const double cross = dx * (p.y - a.y) - dy * (p.x - a.x);
      best.signed_offset = cross >= 0.0 ? d : -d;
    }
    walked += seg;
  }
  return best;
}

bool inside_polygon(std::span<const Point2> polygon, Point2 p) {
  bool inside = false;
  const size_t n = polygon.size();
  for (size_t i = 0, j = n == 0 ? 0 : n - 1; i < n; j = i++) {
    const Point2 a = polygon[i];
    const Point2 b = polygon[j];
    if ((a.y > p.y) != (b.y > p.y)) {
      const double x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
      if (p.x < x) inside = !inside;
    }
  }
  return inside;
}

std::vector<Point2> lanelet_polygon(const Lanelet& lanelet) {
  std::vector<Point2> polygon(lanelet.left_points.begin(), lanelet.left_points.end());
  polygon.insert(polygon.end(), lanelet.right_points.rbegin(), lanelet.right_points.rend());
  return polygon;
}

std::vector<double> crossings(std::span<const Point2> a, std::span<const Point2> b) {
  std::vector<double> result;
  double walked = 0.0;
  for (size_t i = 1; i < a.size(); ++i) {
    const Point2 p = a[i - 1];
    const Point2 r{a[i].x - p.x, a[i].y - p.y};
    const double seg = std::hypot(r.x, r.y);
    for (size_t j = 1; j < b.size(); ++j) {
      const Point2 q = b[j - 1];
      const Point2 s{b[j].x - q.x, b[j].y - q.y};
      const double denom = r.x * s.y - r.y * s.x;
      if (std::abs(denom) < 1e-12) continue;  // parallel: no single crossing point
      const double t = ((q.x - p.x) * s.y - (q.y - p.y) * s.x) / denom;
      const double u = ((q.x - p.x) * r.y - (q.y - p.y) * r.x) / denom;
      if (t >= 0.0 && t <= 1.0 && u >= 0.0 && u <= 1.0) result.push_back(walked + t * seg);
    }
    walked += seg;
  }
  std::sort(result.begin(), result.end());
  return result;
}

double normalize_angle(double radians) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double a = std::fmod(radians, kTwoPi);
  if (a <= -std::numbers::pi) a += kTwoPi;
  if (a > std::numbers::pi) a -= kTwoPi;
  return a;
}

}  // namespace navee::nav

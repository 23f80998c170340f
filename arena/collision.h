// Swept collision checks. Positions are sampled once per step, so a UAV that crosses another
// between samples would be missed by a point check: instead the minimum distance of the
// relative linear motion over the step is compared with the sum of radii (docs/model.md,
// "Collisions").
#pragma once

#include <algorithm>

#include "arena/geometry.h"
#include "arena/scenario_config.h"

namespace uavarena {

// Minimum distance between two points moving linearly from a0 to a1 and b0 to b1 over the
// same interval.
inline double min_distance_during_step(const Vec2& a0, const Vec2& a1, const Vec2& b0,
                                       const Vec2& b1) {
  Vec2 p = a0 - b0;                // relative position at the start
  Vec2 v = (a1 - a0) - (b1 - b0);  // relative displacement over the step
  double vv = v.squaredNorm();
  double t = vv > 0 ? std::clamp(-p.dot(v) / vv, 0.0, 1.0) : 0.0;
  return (p + t * v).norm();
}

// Squared distance between segments [p0, p1] and [q0, q1] (0 when they intersect).
inline double segment_distance_sq(const Vec2& p0, const Vec2& p1, const Vec2& q0, const Vec2& q1) {
  double d1 = cross(p1 - p0, q0 - p0), d2 = cross(p1 - p0, q1 - p0);
  double d3 = cross(q1 - q0, p0 - q0), d4 = cross(q1 - q0, p1 - q0);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return 0.0;
  return std::min({distance_sq_point_segment(q0, q1, p0), distance_sq_point_segment(q0, q1, p1),
                   distance_sq_point_segment(p0, p1, q0), distance_sq_point_segment(p0, p1, q1)});
}

inline bool point_in_convex_polygon(const Polygon& poly, const Vec2& p) {
  size_t n = poly.vertices.size();
  for (size_t i = 0; i < n; ++i)
    if (cross(poly.vertices[(i + 1) % n] - poly.vertices[i], p - poly.vertices[i]) < 0)
      return false;
  return true;
}

// True when a disc of `radius` moving from p0 to p1 touches the polygon at any time.
inline bool swept_hits_polygon(const Polygon& poly, const Vec2& p0, const Vec2& p1, double radius) {
  if (point_in_convex_polygon(poly, p0) || point_in_convex_polygon(poly, p1)) return true;
  size_t n = poly.vertices.size();
  for (size_t i = 0; i < n; ++i) {
    // A proper crossing gives exactly 0, which must count for a point-sized body too.
    const double d = segment_distance_sq(p0, p1, poly.vertices[i], poly.vertices[(i + 1) % n]);
    if (d < radius * radius || d == 0.0) return true;
  }
  return false;
}

// True when a disc of `radius` moving from p0 to p1 touches the circle at any time.
inline bool swept_hits_circle(const Circle& c, const Vec2& p0, const Vec2& p1, double radius) {
  return distance_sq_point_segment(p0, p1, c.center) < square(c.radius_m + radius);
}

}  // namespace uavarena

// The small geometry of ORCA (orca.cpp, orca_neighbors.cpp) computed exactly as RVO2 computes
// it, so that results agree to the last bit, and the constants both files use. Internal to
// arena/orca*.cpp.
#pragma once

#include <cmath>
#include <cstddef>

#include "arena/geometry.h"

namespace uavarena::orca_detail {

// RVO2's RVO_EPSILON: tolerance of the parallel-line and tree-split tests.
constexpr double kEpsilon = 1e-5;

// Above this many agents, kAuto searches neighbours with the grid.
constexpr std::size_t kBruteForceMaxAgents = 40;

// Grid cell edge as a fraction of the largest neighbor_dist.
constexpr double kCellPerNeighborDist = 0.5;

// Leaf size of the agent k-d tree (RVO2's MAX_LEAF_SIZE).
constexpr int kMaxLeafSize = 10;

// v / s as RVO2 computes it (times the reciprocal), so that results agree to the last bit.
inline Vec2 divide(const Vec2& v, double s) {
  const double inv = 1.0 / s;
  return Vec2(v.x() * inv, v.y() * inv);
}

inline Vec2 normalize(const Vec2& v) {
  return divide(v, std::sqrt(v.squaredNorm()));
}

// Positive when c is on the left of the directed line from a to b.
inline double left_of(const Vec2& a, const Vec2& b, const Vec2& c) {
  return cross(a - c, b - a);
}

// Squared distance from c to the segment [a, b], computed as RVO2 does: the end points are
// taken exactly, so two edges sharing a vertex tie exactly when that vertex is nearest.
inline double dist_sq_point_segment(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double r = (c - a).dot(b - a) / (b - a).squaredNorm();
  if (r < 0.0) return (c - a).squaredNorm();
  if (r > 1.0) return (c - b).squaredNorm();
  return (c - (a + r * (b - a))).squaredNorm();
}

// Left leg direction of the velocity obstacle of a disc of radius r at relative position p,
// where dist_sq = |p|^2 and leg = sqrt(dist_sq - r^2).
inline Vec2 left_leg(const Vec2& p, double r, double leg, double dist_sq) {
  return divide(Vec2(p.x() * leg - p.y() * r, p.x() * r + p.y() * leg), dist_sq);
}

// Right leg direction, pointing away from the apex like the left one.
inline Vec2 right_leg(const Vec2& p, double r, double leg, double dist_sq) {
  return divide(Vec2(p.x() * leg + p.y() * r, -p.x() * r + p.y() * leg), dist_sq);
}

}  // namespace uavarena::orca_detail

// 2-D geometry shared by the whole arena. Positions and velocities are Eigen 2-vectors in
// metres and metres per second, in double precision (ORCA conformance needs it).
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace uavarena {

using Vec2 = Eigen::Vector2d;

// z-component of the 3-D cross product of (a, 0) and (b, 0); RVO2 calls it det.
inline double cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

inline double square(double x) {
  return x * x;
}

// Rotates v by +angle (radians, counterclockwise).
inline Vec2 rotate(const Vec2& v, double angle) {
  double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

// Squared distance from point p to the segment [a, b].
inline double distance_sq_point_segment(const Vec2& a, const Vec2& b, const Vec2& p) {
  Vec2 ab = b - a;
  double len_sq = ab.squaredNorm();
  double t = len_sq > 0 ? (p - a).dot(ab) / len_sq : 0.0;
  t = t < 0 ? 0 : (t > 1 ? 1 : t);
  return (p - (a + t * ab)).squaredNorm();
}

}  // namespace uavarena

// The router (players/route.h): straight lines in free space, hand-computed detours round a
// square and bounds round a circle, a way out from inside a grown obstacle, the fallback for
// targets it cannot reach, lengths_from equal to path(), and polylines that are optimal
// (symmetric, triangle inequality) and never cross a grown obstacle.
#include "players/route.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <vector>

namespace uavarena {
namespace {

constexpr double kPi = 3.14159265358979323846;

Polygon box(double cx, double cy, double half) {
  return {{{cx - half, cy - half},
           {cx + half, cy - half},
           {cx + half, cy + half},
           {cx - half, cy + half}}};
}

Polygon rectangle(double x0, double y0, double x1, double y1) {
  return {{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}};
}

double polyline_length(const std::vector<Vec2>& points) {
  double length = 0.0;
  for (size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  return length;
}

// Shortest path round a disc of radius r centred between two points 2 h apart.
double around_disc(double h, double r) {
  return 2 * std::sqrt(h * h - r * r) + r * (kPi - 2 * std::acos(r / h));
}

// Random scene: two rotated rectangles and a circle in [-100, 100]^2, given to `router` with
// 5 m of clearance.
struct Scene {
  std::vector<Polygon> polygons;
  std::vector<Circle> circles;
};

Scene random_scene(Router* router, std::mt19937* rng) {
  std::uniform_real_distribution<double> pos(-80, 80), size(5, 30), angle(0, kPi);
  Scene s;
  for (int i = 0; i < 2; ++i) {
    const Vec2 c(pos(*rng), pos(*rng));
    const double a = size(*rng), b = size(*rng), t = angle(*rng);
    Polygon p;
    for (const Vec2& corner : {Vec2(-a, -b), Vec2(a, -b), Vec2(a, b), Vec2(-a, b)})
      p.vertices.push_back(c + rotate(corner, t));
    s.polygons.push_back(p);
  }
  s.circles.push_back({Vec2(pos(*rng), pos(*rng)), size(*rng)});
  router->set_obstacles(s.polygons, s.circles, 5.0);
  return s;
}

Vec2 random_free_point(const Router& router, std::mt19937* rng) {
  std::uniform_real_distribution<double> pos(-120, 120);
  for (;;) {
    const Vec2 p(pos(*rng), pos(*rng));
    if (!router.inside_obstacle(p)) return p;
  }
}

// Every point of the polyline, sampled each 0.1 m, is outside the grown obstacles.
void expect_clear(const Router& router, const std::vector<Vec2>& points) {
  for (size_t i = 1; i < points.size(); ++i) {
    const Vec2 a = points[i - 1], b = points[i];
    const int samples = 1 + static_cast<int>((b - a).norm() / 0.1);
    for (int s = 0; s <= samples; ++s) {
      const Vec2 p = a + (b - a) * (static_cast<double>(s) / samples);
      ASSERT_FALSE(router.inside_obstacle(p))
          << "segment " << i << " at (" << p.x() << ", " << p.y() << ")";
    }
  }
}

TEST(Route, FreeSpaceIsTheStraightLine) {
  Router router;
  router.set_obstacles({box(0, 50, 10)}, {}, 5.0);  // off to the side
  const Vec2 from(-40, 0), to(40, 3);
  const Router::Path p = router.path(from, to);
  EXPECT_TRUE(p.direct);
  EXPECT_TRUE(p.reachable);
  EXPECT_DOUBLE_EQ(p.length, (to - from).norm());
  EXPECT_EQ(p.first_waypoint, to);

  Router empty;  // no set_obstacles at all
  EXPECT_DOUBLE_EQ(empty.path(from, to).length, (to - from).norm());
}

TEST(Route, SquareWallGoesRoundTwoCorners) {
  Router router;
  router.set_obstacles({box(0, 0, 10)}, {}, 5.0);  // grown: [-15, 15]^2, square corners
  const Vec2 from(-40, 2), to(40, 2);
  std::vector<Vec2> points;
  const Router::Path p = router.polyline(from, to, &points);
  // Over the top (2 m above the centre line), via (-15, 15) and (15, 15).
  const double expected = 2 * std::hypot(25.0, 13.0) + 30.0;
  EXPECT_NEAR(p.length, expected, 1e-6);
  EXPECT_FALSE(p.direct);
  EXPECT_TRUE(p.reachable);
  EXPECT_NEAR((p.first_waypoint - Vec2(-15, 15)).norm(), 0.0, 1e-9);
  ASSERT_EQ(points.size(), 4u);
  EXPECT_NEAR((points[2] - Vec2(15, 15)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(polyline_length(points), p.length, 1e-9);
  expect_clear(router, points);
  // And the mirror image goes under it.
  EXPECT_NEAR((router.path({-40, -2}, {40, -2}).first_waypoint - Vec2(-15, -15)).norm(), 0.0, 1e-9);
}

TEST(Route, CircleDetourLiesBetweenItsInscribedAndCircumscribedDiscs) {
  Router router;
  const double r = 15.0;  // radius 10 grown by 5
  router.set_obstacles({}, {{Vec2(0, 0), 10.0}}, 5.0);
  const Router::Path p = router.path({-50, 0}, {50, 0});
  EXPECT_GT(p.length, 100.0);
  EXPECT_LT(p.length, 100.0 + kPi * r);
  // The 12-gon contains the grown disc and lies in the disc through its corners.
  EXPECT_GE(p.length, around_disc(50, r) - 1e-9);
  EXPECT_LE(p.length, around_disc(50, r / std::cos(kPi / 12)) + 1e-9);
  EXPECT_FALSE(p.direct);
  // Heads for a corner of the 12-gon on the near side.
  EXPECT_NEAR(p.first_waypoint.norm(), r / std::cos(kPi / 12), 1e-9);
  EXPECT_LT(p.first_waypoint.x(), 0.0);
}

TEST(Route, GrownObstaclesContainTheMargin) {
  // A sharp triangle (corners of about 11 degrees need extra vertices, not a long mitre).
  Router router;
  const Polygon sliver{{{0, 0}, {100, 10}, {0, 20}}};
  const double margin = 5.0;
  router.set_obstacles({sliver}, {{Vec2(200, 0), 8.0}}, margin);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-20, 230);
  int inside = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec2 p(u(rng), u(rng) * 0.3 - 30);
    bool near = (p - Vec2(200, 0)).norm() < 8.0 + margin * 0.999;
    for (int e = 0; e < 3; ++e)
      near = near || distance_sq_point_segment(sliver.vertices[e], sliver.vertices[(e + 1) % 3],
                                               p) < square(margin * 0.999);
    if (near) {
      ++inside;
      EXPECT_TRUE(router.inside_obstacle(p)) << p.x() << ", " << p.y();
    }
  }
  EXPECT_GT(inside, 1000);
  // The sharp corner is cut: no grown vertex is farther than m / cos(45 degrees) from it.
  const std::vector<std::vector<Vec2>> grown = router.grown_obstacles();
  ASSERT_EQ(grown.size(), 2u);
  for (const Vec2& v : grown[0])
    EXPECT_LT(
        std::min({(v - Vec2(0, 0)).norm(), (v - Vec2(100, 10)).norm(), (v - Vec2(0, 20)).norm()}),
        margin * std::sqrt(2.0) + 1e-9);
}

TEST(Route, StartInsideGrownObstacleHeadsOutByTheNearSide) {
  Router router;
  router.set_obstacles({box(0, 0, 10)}, {}, 5.0);
  const Vec2 from(-12, 0), to(40, 2);  // 3 m into the grown square, on its left
  ASSERT_TRUE(router.inside_obstacle(from));
  std::vector<Vec2> points;
  const Router::Path p = router.polyline(from, to, &points);
  EXPECT_TRUE(p.reachable);
  EXPECT_TRUE(std::isfinite(p.length));
  // Out by the left side to (-15, 15), not across the building to (15, 15).
  EXPECT_NEAR((p.first_waypoint - Vec2(-15, 15)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(p.length, std::hypot(3.0, 15.0) + 30.0 + std::hypot(25.0, 13.0), 1e-6);
  expect_clear(router, std::vector<Vec2>(points.begin() + 1, points.end()));
  for (double t = 0; t <= 1; t += 0.01) {  // the first leg stays out of the real square
    const Vec2 q = points[0] + t * (points[1] - points[0]);
    EXPECT_FALSE(std::fabs(q.x()) < 10 && std::fabs(q.y()) < 10);
  }
  // A target on the near side is straight ahead.
  const Router::Path out = router.path(from, {-40, 0});
  EXPECT_TRUE(out.direct);
  EXPECT_TRUE(out.reachable);
  // From the very centre every way out is as deep: still an answer.
  EXPECT_TRUE(router.path({0, 0}, to).reachable);
}

TEST(Route, UnreachableTargetFallsBackToTheStraightLine) {
  Router router;
  // Four overlapping walls close a box round the origin; a square stands apart.
  router.set_obstacles(
      {rectangle(-30, 20, 30, 25), rectangle(-30, -25, 30, -20), rectangle(-25, -30, -20, 30),
       rectangle(20, -30, 25, 30), box(100, 100, 10)},
      {}, 2.0);
  const Vec2 from(100, 0);
  for (const Vec2& to : {Vec2(0, 0), Vec2(100, 95)}) {  // shut in; inside the square
    const Router::Path p = router.path(from, to);
    EXPECT_FALSE(p.reachable);
    EXPECT_TRUE(p.direct);
    EXPECT_DOUBLE_EQ(p.length, (to - from).norm());
    EXPECT_EQ(p.first_waypoint, to);
  }
  EXPECT_TRUE(router.path(from, {0, 60}).reachable);  // outside the box is fine
}

// Calls check(scene, its index, router, rng) on `count` random scenes drawn from `seed`, with
// the router set to each.
void on_random_scenes(unsigned seed, int count,
                      const std::function<void(const Scene&, int, Router&, std::mt19937&)>& check) {
  std::mt19937 rng(seed);
  Router router;
  for (int i = 0; i < count; ++i) {
    const Scene s = random_scene(&router, &rng);
    check(s, i, router, rng);
  }
}

TEST(Route, LengthsFromAgreesWithPath) {
  int detours = 0;
  on_random_scenes(7, 4, [&](const Scene& s, int scene, Router& router, std::mt19937& rng) {
    const Vec2 from = random_free_point(router, &rng);
    std::vector<Vec2> targets;
    for (int i = 0; i < 50; ++i) targets.push_back(random_free_point(router, &rng));
    targets.push_back(s.circles[0].center);  // unreachable
    std::vector<Router::Path> paths;
    router.lengths_from(from, targets, &paths);
    ASSERT_EQ(paths.size(), targets.size());
    for (size_t i = 0; i < targets.size(); ++i) {
      const Router::Path p = router.path(from, targets[i]);
      EXPECT_NEAR(paths[i].length, p.length, 1e-9) << scene << " " << i;
      EXPECT_EQ(paths[i].direct, p.direct);
      EXPECT_EQ(paths[i].reachable, p.reachable);
      EXPECT_NEAR((paths[i].first_waypoint - p.first_waypoint).norm(), 0.0, 1e-9);
      detours += !p.direct;
    }
    EXPECT_FALSE(paths.back().reachable);
  });
  EXPECT_GT(detours, 20);  // the comparison covers the graph search, not only straight lines
}

TEST(Route, PathsAreClearSymmetricAndObeyTheTriangleInequality) {
  int detours = 0;
  on_random_scenes(11, 20, [&](const Scene&, int, Router& router, std::mt19937& rng) {
    for (int q = 0; q < 10; ++q) {
      const Vec2 a = random_free_point(router, &rng), b = random_free_point(router, &rng),
                 c = random_free_point(router, &rng);
      std::vector<Vec2> points;
      const Router::Path ab = router.polyline(a, b, &points);
      ASSERT_TRUE(ab.reachable);
      EXPECT_GE(ab.length, (b - a).norm() - 1e-9);
      EXPECT_NEAR(polyline_length(points), ab.length, 1e-9);
      EXPECT_EQ(points[1], ab.first_waypoint);
      expect_clear(router, points);
      EXPECT_NEAR(router.path(b, a).length, ab.length, 1e-9);
      EXPECT_LE(router.path(a, c).length, ab.length + router.path(b, c).length + 1e-9);
      detours += !ab.direct;
    }
  });
  EXPECT_GT(detours, 20);
}

}  // namespace
}  // namespace uavarena

// Swept collision checks (arena/collision.h) and their use by World::step: positions are
// sampled once per step, so everything here is built so that the sampled positions are clear
// of each other and only the motion between the samples touches.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "arena/collision.h"
#include "arena/world.h"
#include "tests/support/worlds.h"

namespace uavarena {
namespace {

TEST(MinDistanceDuringStep, CrossingBetweenSamplesIsCaught) {
  // A flies (0,0) -> (20,0), B flies (10,-10) -> (10,10): both are at (10,0) at t = 0.5,
  // while the sampled distances are 14.1 m at the start and at the end.
  Vec2 a0(0, 0), a1(20, 0), b0(10, -10), b1(10, 10);
  EXPECT_NEAR((a0 - b0).norm(), std::sqrt(200.0), 1e-12);
  EXPECT_NEAR((a1 - b1).norm(), std::sqrt(200.0), 1e-12);
  EXPECT_NEAR(min_distance_during_step(a0, a1, b0, b1), 0.0, 1e-12);
  EXPECT_LT(min_distance_during_step(a0, a1, b0, b1), 10.0);  // two 5 m UAVs collide
}

TEST(MinDistanceDuringStep, NearMissIsNotACollision) {
  // B is 30 m behind in y: the relative motion passes (10,10) at the end of the step.
  Vec2 a0(0, 0), a1(20, 0), b0(10, -30), b1(10, -10);
  double d = min_distance_during_step(a0, a1, b0, b1);
  EXPECT_NEAR(d, std::sqrt(200.0), 1e-12);
  EXPECT_GT(d, 10.0);
  // Parallel flight at 10.5 m separation never comes closer than 10.5 m.
  EXPECT_NEAR(min_distance_during_step({0, 0}, {20, 0}, {0, 10.5}, {20, 10.5}), 10.5, 1e-12);
}

TEST(MinDistanceDuringStep, EndpointsAndDegenerateMotion) {
  // Closest approach after the step is clamped to the end of the step.
  EXPECT_NEAR(min_distance_during_step({0, 0}, {10, 0}, {100, 0}, {100, 0}), 90.0, 1e-12);
  // Closest approach before the step is clamped to its start.
  EXPECT_NEAR(min_distance_during_step({0, 0}, {-10, 0}, {50, 0}, {50, 0}), 50.0, 1e-12);
  // Same displacement: constant distance.
  EXPECT_NEAR(min_distance_during_step({0, 0}, {7, 3}, {3, 4}, {10, 7}), 5.0, 1e-12);
  // Both at rest.
  EXPECT_NEAR(min_distance_during_step({1, 1}, {1, 1}, {4, 5}, {4, 5}), 5.0, 1e-12);
  // Symmetric in the two UAVs.
  Vec2 a0(3, 1), a1(-7, 12), b0(-2, 5), b1(9, -4);
  EXPECT_NEAR(min_distance_during_step(a0, a1, b0, b1), min_distance_during_step(b0, b1, a0, a1),
              1e-12);
}

TEST(MinDistanceDuringStep, MatchesDenseSampling) {
  Rng rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    Vec2 a0(rng.uniform(-50, 50), rng.uniform(-50, 50)),
        a1(rng.uniform(-50, 50), rng.uniform(-50, 50));
    Vec2 b0(rng.uniform(-50, 50), rng.uniform(-50, 50)),
        b1(rng.uniform(-50, 50), rng.uniform(-50, 50));
    double best = 1e300;
    for (int k = 0; k <= 2000; ++k) {
      double t = k / 2000.0;
      best = std::min(best, ((a0 + t * (a1 - a0)) - (b0 + t * (b1 - b0))).norm());
    }
    double d = min_distance_during_step(a0, a1, b0, b1);
    EXPECT_LE(d, best + 1e-9);
    EXPECT_NEAR(d, best, 0.1);
  }
}

Polygon thin_wall() {
  // A wall 1 m thick from y = -50 to y = 50 at x in [100, 101], counterclockwise.
  return Polygon{{{100, -50}, {101, -50}, {101, 50}, {100, 50}}};
}

TEST(SweptHitsPolygon, FastPassThroughThinWall) {
  Polygon wall = thin_wall();
  // Both samples are far outside the wall (and 20 m from it), the path crosses it.
  Vec2 p0(80, 0), p1(121, 0);
  EXPECT_FALSE(point_in_convex_polygon(wall, p0));
  EXPECT_FALSE(point_in_convex_polygon(wall, p1));
  EXPECT_TRUE(swept_hits_polygon(wall, p0, p1, 5.0));
  // A small UAV crossing diagonally hits it.
  EXPECT_TRUE(swept_hits_polygon(wall, {60, -30}, {140, 30}, 0.01));
}

// A proper crossing makes segment_distance_sq return exactly 0, which `0 < radius * radius`
// missed for radius 0: a point-sized body passed through a polygon whose interior neither
// sample is in. (Validation keeps every radius positive, so no world was affected.)
TEST(SweptHitsPolygon, PointSizedCrossingHits) {
  EXPECT_TRUE(swept_hits_polygon(thin_wall(), {60, -30}, {140, 30}, 0.0));
}

TEST(SweptHitsPolygon, NearMissesAndGrazes) {
  Polygon wall = thin_wall();
  // Passing 6 m above the end of the wall with a 5 m radius: clear.
  EXPECT_FALSE(swept_hits_polygon(wall, {80, 56}, {121, 56}, 5.0));
  // 4 m above it: the disc touches.
  EXPECT_TRUE(swept_hits_polygon(wall, {80, 54}, {121, 54}, 5.0));
  // Flying along the wall 6 m away: clear; 4 m away: hit.
  EXPECT_FALSE(swept_hits_polygon(wall, {107, -40}, {107, 40}, 5.0));
  EXPECT_TRUE(swept_hits_polygon(wall, {105, -40}, {105, 40}, 5.0));
  // Stopping short of it: clear.
  EXPECT_FALSE(swept_hits_polygon(wall, {60, 0}, {94, 0}, 5.0));
  EXPECT_TRUE(swept_hits_polygon(wall, {60, 0}, {96, 0}, 5.0));
}

TEST(SweptHitsPolygon, InsideCounts) {
  Polygon box{{{0, 0}, {100, 0}, {100, 100}, {0, 100}}};
  EXPECT_TRUE(swept_hits_polygon(box, {50, 50}, {60, 60}, 1.0));   // wholly inside
  EXPECT_TRUE(swept_hits_polygon(box, {-20, 50}, {50, 50}, 1.0));  // ends inside
  EXPECT_TRUE(swept_hits_polygon(box, {50, 50}, {150, 50}, 1.0));  // starts inside
  EXPECT_FALSE(swept_hits_polygon(box, {-20, -20}, {-20, 120}, 5.0));
}

TEST(SweptHitsCircle, FastPassAndNearMiss) {
  Circle zone{{100, 0}, 3.0};  // a small zone, 6 m across
  // 50 m per step straight through: both samples 25 m away from the centre.
  EXPECT_TRUE(swept_hits_circle(zone, {75, 0}, {125, 0}, 0.5));
  // Passing at 8.4 m from the centre with radius 5: 8.4 > 3 + 5, clear.
  EXPECT_FALSE(swept_hits_circle(zone, {75, 8.4}, {125, 8.4}, 5.0));
  // At 7.6 m: 7.6 < 8, hit.
  EXPECT_TRUE(swept_hits_circle(zone, {75, 7.6}, {125, 7.6}, 5.0));
  // Heading away from it.
  EXPECT_FALSE(swept_hits_circle(zone, {90, 0}, {40, 0}, 1.0));
  // At rest inside.
  EXPECT_TRUE(swept_hits_circle(zone, {100, 1}, {100, 1}, 0.0));
}

// A collector and one T2 UAV placed so that they cross between two samples (as in
// CrossingBetweenSamplesIsCaught, shifted to the middle of the area).
ScenarioConfig one_traffic_config() {
  ScenarioConfig c;
  c.traffic_count = 1;
  c.iot_count = 5;
  EXPECT_FALSE(validate(c).has_value());
  return c;
}

// Rotary-wing action toward the destination at the top speed.
int fastest_toward_goal(const VelocitySet& set, int heading_count) {
  int a = set.size() - heading_count;
  EXPECT_NEAR(set.angle(a), 0.0, 1e-12);
  return a;
}

// One step of the collector flying east at full speed from (400, 500), with the T2 UAV
// starting at (410, traffic_y) flying north at 20 m/s.
World one_crossing_step(double traffic_y) {
  ScenarioConfig c = one_traffic_config();
  World world(c);
  world.reset(1);
  world.set_collector_for_test(0, {400, 500}, {0, 0}, {900, 500});
  world.set_traffic_for_test(0, {410, traffic_y}, {410, 1000}, 20.0);
  int32_t action = fastest_toward_goal(world.collector_actions(), c.collector.heading_count);
  world.step(&action, 0);
  return world;
}

TEST(WorldCollision, CollectorFlyingThroughTrafficBetweenSamplesCollides) {
  // Collector: (400,500) -> (420,500) at 20 m/s; T2: (410,490) -> (410,510) at 20 m/s.
  const World world = one_crossing_step(490);
  EXPECT_NEAR((world.collectors()[0].position - Vec2(420, 500)).norm(), 0.0, 1e-6);
  EXPECT_NEAR((world.traffic().position(0) - Vec2(410, 510)).norm(), 0.0, 1e-6);
  // Sampled distance at the end is 14.1 m > 10 m, yet it collided.
  EXPECT_GT((world.collectors()[0].position - world.traffic().position(0)).norm(), 10.0);
  EXPECT_EQ(world.collectors()[0].status, UavStatus::kCollided);
  EXPECT_TRUE(world.collector_step(0).terminated);
  EXPECT_TRUE(world.episode_over());
  EXPECT_TRUE(world.metrics().collision);
  EXPECT_FALSE(world.metrics().success);
}

TEST(WorldCollision, NearMissWithTrafficDoesNotCollide) {
  // T2 starts 20 m further back: the closest approach is 14.1 m at the end of the step.
  const World world = one_crossing_step(470);
  EXPECT_EQ(world.collectors()[0].status, UavStatus::kFlying);
  EXPECT_FALSE(world.episode_over());
  EXPECT_LT(world.collector_terms(0)[kTermProximity], 0.0);  // 4.1 m gap: inside safety
}

// Collector 0 flies +x from (500, 500); the other UAV (collector 1 in the swarm scenario, the
// jammer in the jammer scenario) flies +y from (510, 490): both pass (510, 500) at t = 0.5.
// No traffic. The world before the step.
World crossing_pair(const std::string& preset) {
  ScenarioConfig c = *scenario_preset(preset);
  c.traffic_count = 0;
  World world = test_support::reset_world(c, preset == "swarm" ? 2 : 3);
  world.set_collector_for_test(0, {500, 500}, {0, 0}, {900, 500});
  if (preset == "swarm")
    world.set_collector_for_test(1, {510, 490}, {0, 0}, {510, 900});
  else
    world.set_jammer_for_test({510, 490}, {0, 0}, {510, 900});
  return world;
}

TEST(WorldCollision, CollectorsCrossingEachOtherBothCollide) {
  World world = crossing_pair("swarm");
  const int32_t a =
      fastest_toward_goal(world.collector_actions(), world.config().collector.heading_count);
  const int32_t actions[2] = {a, a};
  world.step(actions, 0);
  EXPECT_EQ(world.collectors()[0].status, UavStatus::kCollided);
  EXPECT_EQ(world.collectors()[1].status, UavStatus::kCollided);
}

TEST(WorldCollision, CollectorAndJammerCrossingBothCollide) {
  World world = crossing_pair("jammer");
  const int32_t a =
      fastest_toward_goal(world.collector_actions(), world.config().collector.heading_count);
  const int32_t j =
      fastest_toward_goal(world.jammer_actions(), world.config().jammer.heading_count);
  world.step(&a, j);
  EXPECT_EQ(world.collectors()[0].status, UavStatus::kCollided);
  EXPECT_EQ(world.jammer().status, UavStatus::kCollided);
  EXPECT_TRUE(world.metrics().jammer_collided);
}

TEST(WorldCollision, FastPassThroughThinBuildingIsAnObstacleHit) {
  ScenarioConfig c;
  c.traffic_count = 0;
  c.obstacles_polygons = "510 400 511 400 511 600 510 600";  // a 1 m thick wall
  ASSERT_FALSE(validate(c).has_value());
  World world(c);
  world.reset(4);
  // 20 m per step from 9 m before the wall to 10 m behind it (radius 5: both samples clear).
  world.set_collector_for_test(0, {501, 500}, {0, 0}, {900, 500});
  int32_t a = fastest_toward_goal(world.collector_actions(), c.collector.heading_count);
  world.step(&a, 0);
  EXPECT_NEAR(world.collectors()[0].position.x(), 521.0, 1e-6);
  EXPECT_EQ(world.collectors()[0].status, UavStatus::kHitObstacle);
  EXPECT_TRUE(world.metrics().obstacle);
}

}  // namespace
}  // namespace uavarena

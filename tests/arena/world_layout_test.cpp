// Random buildings (obstacles.random_buildings, drawn per episode in World::reset) and the
// collector state's "buildings" block (obs.max_buildings).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "arena/collision.h"
#include "arena/observation.h"
#include "arena/world.h"

namespace uavarena {
namespace {

ScenarioConfig with_buildings(int n) {
  ScenarioConfig c = *scenario_preset("single");
  c.random_buildings = n;
  c.obs_max_buildings = 8;
  EXPECT_FALSE(validate(c));
  return c;
}

double to_square(const Vec2& p, double lo, double side) {
  const double dx = std::max({lo - p.x(), 0.0, p.x() - lo - side});
  const double dy = std::max({lo - p.y(), 0.0, p.y() - lo - side});
  return std::hypot(dx, dy);
}

// Each episode draws its own layout: inside the area, clear of the devices, the departure and
// landing squares and one another by the spacing; the same seed draws the same layout.
TEST(RandomBuildings, EachEpisodeDrawsAClearLayoutOfItsOwn) {
  const ScenarioConfig c = with_buildings(6);
  World world(c), again(c);
  int total = 0;
  std::vector<Vec2> first_corners;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    world.reset(seed);
    const std::vector<Polygon>& b = world.polygons();
    ASSERT_LE(b.size(), 6u);
    total += static_cast<int>(b.size());
    for (const Polygon& p : b) {
      ASSERT_EQ(p.vertices.size(), 4u);
      for (const Vec2& v : p.vertices) {
        EXPECT_GE(v.minCoeff(), 0.0);
        EXPECT_LE(v.maxCoeff(), c.size_m);
        EXPECT_GT(to_square(v, 0.0, c.departure_size_m), c.building_spacing_m - 1e-9);
        EXPECT_GT(to_square(v, c.size_m - c.landing_size_m, c.landing_size_m),
                  c.building_spacing_m - 1e-9);
      }
      const double side = (p.vertices[1] - p.vertices[0]).norm();
      EXPECT_GE(side, c.building_min_m - 1e-9);
      EXPECT_LE(side, c.building_max_m + 1e-9);
      EXPECT_GT(cross(p.vertices[1] - p.vertices[0], p.vertices[2] - p.vertices[1]), 0)
          << "counterclockwise";
      for (const Device& d : world.devices())
        EXPECT_FALSE(swept_hits_polygon(p, d.position, d.position, c.building_spacing_m - 1e-6));
      for (const Polygon& q : b) {
        if (&q == &p) continue;
        for (const Vec2& v : q.vertices) EXPECT_FALSE(point_in_convex_polygon(p, v));
      }
    }
    // Traffic starts outside every building.
    for (int t = 0; t < world.traffic().count(); ++t)
      for (const Polygon& p : b)
        EXPECT_FALSE(point_in_convex_polygon(p, world.traffic().position(t))) << "seed " << seed;
    again.reset(seed);
    ASSERT_EQ(again.polygons().size(), b.size());
    for (size_t k = 0; k < b.size(); ++k) EXPECT_EQ(again.polygons()[k].vertices, b[k].vertices);
    if (seed == 1) first_corners = b.at(0).vertices;
  }
  EXPECT_GT(total, 40 * 5);  // crowding leaves few out
  world.reset(2);
  EXPECT_NE(world.polygons().at(0).vertices, first_corners) << "layouts differ between seeds";
}

// The fixed polygons stay first and unchanged; the random ones follow them.
TEST(RandomBuildings, FixedPolygonsStayFirst) {
  ScenarioConfig c = with_buildings(3);
  c.obstacles_polygons = "450 450 550 450 550 550 450 550";
  ASSERT_FALSE(validate(c));
  World world(c);
  for (uint64_t seed : {5u, 6u}) {
    world.reset(seed);
    ASSERT_GE(world.polygons().size(), 2u);
    EXPECT_EQ(world.polygons()[0].vertices[0], Vec2(450, 450));
  }
}

// A collector flying into a random building ends as hitting an obstacle.
TEST(RandomBuildings, FlyingIntoOneIsAnObstacleHit) {
  const ScenarioConfig c = with_buildings(6);
  World world(c);
  world.reset(11);
  ASSERT_FALSE(world.polygons().empty());
  const Polygon& p = world.polygons()[0];
  const Vec2 centre = 0.25 * (p.vertices[0] + p.vertices[1] + p.vertices[2] + p.vertices[3]);
  // Just outside the first edge's midpoint, flying inward at full speed.
  const Vec2 mid = 0.5 * (p.vertices[0] + p.vertices[1]);
  const Vec2 inward = (centre - mid).normalized();
  world.set_collector_for_test(0, mid - 6.0 * inward, 20.0 * inward, centre);
  int32_t action = 0;  // the velocity set's action 0 is hover: find the one toward the centre
  double best = -2;
  const VelocitySet& set = world.collector_actions();
  for (int32_t a = 0; a < set.size(); ++a) {
    const Vec2 v = set.next_velocity(a, 20.0 * inward, world.collectors()[0].frame_angle(),
                                     world.collectors()[0].heading);
    const double score = v.normalized().dot(inward) + 1e-3 * v.norm();
    if (v.norm() > 1 && score > best) best = score, action = a;
  }
  world.step(&action, 0);
  EXPECT_EQ(world.collectors()[0].status, UavStatus::kHitObstacle);
}

// The block lists the nearest buildings whole: reading it back in the world frame gives the
// polygons' vertices, nearest first.
TEST(RandomBuildings, TheBuildingsBlockHoldsTheNearestWhole) {
  const ScenarioConfig c = with_buildings(6);
  World world(c);
  world.reset(3);
  const ObservationLayout layout(Role::kCollector, collector_spec(c));
  const ObservationBlock& block = layout.block("buildings");
  ASSERT_EQ(block.count, 8);
  ASSERT_EQ(block.width, ObservationLayout::kBuildingWidth);
  std::vector<float> obs(layout.size());
  world.write_collector_observation(0, layout, obs.data());
  const UavState& u = world.collectors()[0];
  const double a = u.frame_angle();
  double last = -1;
  int listed = 0;
  for (int k = 0; k < block.count; ++k) {
    const float* s = obs.data() + block.offset + k * block.width;
    if (s[0] == 0) continue;
    ++listed;
    EXPECT_EQ(s[1], 0.0f);  // no circles in this config
    std::vector<Vec2> back;
    for (int j = 0; j < 4; ++j)
      back.push_back(u.position + rotate(Vec2(s[2 + 2 * j], s[3 + 2 * j]) * c.size_m, a));
    bool found = false;
    for (const Polygon& p : world.polygons()) {
      bool same = true;
      for (int j = 0; j < 4; ++j) same = same && (p.vertices[j] - back[j]).norm() < 1e-3;
      if (same) {
        found = true;
        double d = 1e18;
        for (int j = 0; j < 4; ++j)
          d = std::min(
              d, distance_sq_point_segment(p.vertices[j], p.vertices[(j + 1) % 4], u.position));
        EXPECT_GE(d, last);
        last = d;
      }
    }
    EXPECT_TRUE(found) << "slot " << k;
  }
  EXPECT_EQ(listed, static_cast<int>(world.polygons().size()));
  // Without the key the layout has no such block (older layouts are unchanged).
  EXPECT_THROW(ObservationLayout(Role::kCollector, collector_spec(*scenario_preset("single")))
                   .block("buildings"),
               std::out_of_range);
}

TEST(RandomBuildings, BadKeysAreRefusedNamingThem) {
  ScenarioConfig c = with_buildings(6);
  c.building_min_m = 120;
  ASSERT_TRUE(validate(c));
  EXPECT_NE(validate(c)->find("obstacles.building_min_m"), std::string::npos);
  c = with_buildings(6);
  c.obstacles_polygons = "100 100 200 100 250 150 200 200 100 200";  // 5 vertices
  ASSERT_TRUE(validate(c));
  EXPECT_NE(validate(c)->find("obs.max_buildings"), std::string::npos);
  c.obs_max_buildings = 0;
  EXPECT_FALSE(validate(c));
}

}  // namespace
}  // namespace uavarena

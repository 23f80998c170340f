// Legal-action flags (obs.action_mask): the "legal_actions" block of the collector state. The
// geometry flags must agree exactly with what World::step then does with each action; the
// traffic flags with the gap the move would leave to a sensed UAV that keeps its velocity.
#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "arena/collision.h"
#include "arena/world.h"
#include "tests/support/worlds.h"

namespace uavarena {
namespace {

std::vector<float> legal_flags(const World& w, int i, const ObservationLayout& l) {
  std::vector<float> obs(l.size(), -7.0f);
  w.write_collector_observation(i, l, obs.data());
  const ObservationBlock& b = l.block("legal_actions");
  return {obs.begin() + b.offset, obs.begin() + b.offset + b.count};
}

ScenarioConfig masked(const std::string& mask) {
  ScenarioConfig c = *scenario_preset("single");
  c.obs_action_mask = mask;
  return c;
}

TEST(LegalActions, LayoutHasOneFlagPerActionOnlyWhenAsked) {
  ScenarioConfig plain = *scenario_preset("single");
  ObservationLayout without(Role::kCollector, collector_spec(plain));
  EXPECT_THROW(without.block("legal_actions"), std::out_of_range);
  ObservationLayout with(Role::kCollector, collector_spec(masked("geometry")));
  const ObservationBlock& b = with.block("legal_actions");
  EXPECT_EQ(b.count, VelocitySet(plain.collector, plain.step_s).size());
  EXPECT_EQ(b.offset, without.size());
  EXPECT_EQ(with.size(), without.size() + b.count);
  EXPECT_EQ(with.legal_actions_offset(), b.offset);
  EXPECT_EQ(without.legal_actions_offset(), -1);
  // The collector's key does not give the jammer flags; the jammer has a key of its own.
  EXPECT_THROW(
      ObservationLayout(Role::kJammer, jammer_spec(masked("traffic"))).block("legal_actions"),
      std::out_of_range);
  ScenarioConfig j = *scenario_preset("jammer");
  j.obs_jammer_action_mask = "geometry";
  EXPECT_EQ(ObservationLayout(Role::kJammer, jammer_spec(j)).block("legal_actions").count,
            VelocitySet(j.jammer, j.step_s).size());
}

std::vector<float> jammer_flags(const World& w) {
  ObservationLayout l(Role::kJammer, jammer_spec(w.config()));
  std::vector<float> obs(l.size(), -7.0f);
  w.write_jammer_observation(l, obs.data());
  const ObservationBlock& b = l.block("legal_actions");
  return {obs.begin() + b.offset, obs.begin() + b.offset + b.count};
}

TEST(LegalActions, JammerFlagsKeepItInTheAreaAndClearOfTrafficAndCollectors) {
  ScenarioConfig c = *scenario_preset("jammer");
  ASSERT_EQ(c.obs_jammer_action_mask, "traffic");
  c.traffic_count = 1;
  World w(c);
  w.reset(3);
  w.set_collector_for_test(0, {100, 100}, {0, 0}, {950, 950});
  w.set_traffic_for_test(0, {100, 900}, {100, 0}, 10);
  // At the east edge: exactly the moves that leave the area are illegal.
  w.set_jammer_for_test({995, 500}, {0, 0}, w.jammer().goal);
  std::vector<float> flags = jammer_flags(w);
  int illegal = 0;
  for (int a = 0; a < static_cast<int>(flags.size()); ++a) {
    World copy = w;
    const int32_t hover = 0;
    copy.step(&hover, a);
    EXPECT_EQ(flags[a], copy.jammer().status == UavStatus::kOutOfBounds ? 0.0f : 1.0f)
        << "action " << a;
    illegal += flags[a] == 0.0f;
  }
  EXPECT_GT(illegal, 0);
  // Next to a T2 UAV flying at it, and next to the collector: the moves into them are illegal.
  for (bool collector : {false, true}) {
    SCOPED_TRACE(collector ? "collector" : "traffic");
    w.set_jammer_for_test({500, 500}, {0, 0}, w.jammer().goal);
    if (collector) {
      w.set_collector_for_test(0, {525, 500}, {0, 0}, {950, 950});
      w.set_traffic_for_test(0, {100, 900}, {100, 0}, 10);
    } else {
      w.set_collector_for_test(0, {100, 100}, {0, 0}, {950, 950});
      w.set_traffic_for_test(0, {525, 500}, {0, 500}, 10);
    }
    flags = jammer_flags(w);
    const Vec2 other = collector ? w.collectors()[0].position : w.traffic().position(0);
    const Vec2 other_velocity = collector ? Vec2::Zero() : w.traffic().velocity(0);
    const double needed = c.jammer.radius_m + 5.0 + c.obs_action_mask_clearance_m;
    illegal = 0;
    for (int a = 0; a < static_cast<int>(flags.size()); ++a) {
      World copy = w;
      const int32_t hover = 0;
      copy.step(&hover, a);
      const double gap = min_distance_during_step({500, 500}, copy.jammer().position, other,
                                                  other + other_velocity * c.step_s);
      EXPECT_EQ(flags[a], gap < needed ? 0.0f : 1.0f) << "action " << a << ", gap " << gap;
      illegal += flags[a] == 0.0f;
    }
    EXPECT_GT(illegal, 0);
  }
}

// With a horizon, a move is legal when it stays clear of the sensed UAVs for the whole
// horizon (each holding its velocity), if some move does: a T2 UAV 60 m away flying straight
// at the hovering jammer leaves every move legal for one step, but hovering, and fleeing
// along its line, are caught within 3 s.
TEST(LegalActions, JammerFlagsWithAHorizonKeepClearForTheWholeHorizon) {
  for (double horizon : {0.0, 3.0}) {
    SCOPED_TRACE(horizon);
    ScenarioConfig c = *scenario_preset("jammer");
    c.traffic_count = 1;
    c.obs_jammer_action_mask_horizon_s = horizon;
    World w = test_support::reset_world(c, 3);
    w.set_collector_for_test(0, {100, 100}, {0, 0}, {950, 950});
    w.set_traffic_for_test(0, {560, 500}, {0, 500}, 20);
    w.set_jammer_for_test({500, 500}, {0, 0}, w.jammer().goal);
    const std::vector<float> flags = jammer_flags(w);
    const Vec2 t0 = w.traffic().position(0), tv = w.traffic().velocity(0);
    const double needed = c.jammer.radius_m + c.traffic_radius_m + c.obs_action_mask_clearance_m;
    const double ahead = std::max(horizon, c.step_s);
    int legal = 0;
    for (int a = 0; a < static_cast<int>(flags.size()); ++a) {
      World copy = w;
      const int32_t hover = 0;
      copy.step(&hover, a);
      const Vec2 to = copy.jammer().position, from(500, 500);
      const double gap = min_distance_during_step(from, from + (to - from) * (ahead / c.step_s), t0,
                                                  t0 + tv * ahead);
      EXPECT_EQ(flags[a], gap < needed ? 0.0f : 1.0f) << "action " << a << ", gap " << gap;
      legal += flags[a] == 1.0f;
    }
    EXPECT_GT(legal, 0);
    EXPECT_EQ(flags[0], horizon == 0 ? 1.0f : 0.0f);  // hovering: caught only over 3 s
  }
}

TEST(LegalActions, ConfigRejectsAnUnknownMaskAndANegativeClearance) {
  ScenarioConfig c = masked("sideways");
  auto error = validate(c);
  ASSERT_TRUE(error.has_value());
  EXPECT_NE(error->find("obs.action_mask"), std::string::npos) << *error;
  c = masked("traffic");
  c.obs_action_mask_clearance_m = -1;
  error = validate(c);
  ASSERT_TRUE(error.has_value());
  EXPECT_NE(error->find("obs.action_mask_clearance_m"), std::string::npos) << *error;
}

// Near the west edge, beside a building and a no-fly zone: every action is stepped in a copy
// of the world, and its flag must say whether that step ends the mission at an obstacle.
void expect_geometry_flags_match_the_step(ScenarioConfig c) {
  c.traffic_count = 0;
  c.obstacles_polygons = "40 470 80 470 80 490 40 490";  // 30 m south-east of the collector
  c.nofly_circles = "20 530 12";                         // 19 m north (edge to centre)
  ASSERT_FALSE(validate(c).has_value());
  World w(c);
  w.reset(5);
  w.set_collector_for_test(0, {12, 500}, {-6, 3}, {900, 900});
  ObservationLayout l(Role::kCollector, collector_spec(c));
  const std::vector<float> flags = legal_flags(w, 0, l);
  int illegal = 0;
  for (int a = 0; a < static_cast<int>(flags.size()); ++a) {
    World copy = w;
    const int32_t action = a;
    copy.step(&action, 0);
    const UavStatus s = copy.collectors()[0].status;
    const bool ends_at_obstacle = s == UavStatus::kOutOfBounds || s == UavStatus::kHitObstacle;
    EXPECT_EQ(flags[a], ends_at_obstacle ? 0.0f : 1.0f) << "action " << a;
    illegal += ends_at_obstacle;
  }
  EXPECT_GT(illegal, 0);
  EXPECT_LT(illegal, static_cast<int>(flags.size()));
}

TEST(LegalActions, GeometryFlagsMatchTheStepRotary) {
  expect_geometry_flags_match_the_step(masked("geometry"));
}

TEST(LegalActions, GeometryFlagsMatchTheStepRotaryWithAccelerationLimit) {
  ScenarioConfig c = masked("geometry");
  c.collector.max_accel_mps2 = 8;
  expect_geometry_flags_match_the_step(c);
}

TEST(LegalActions, GeometryFlagsMatchTheStepFixedWing) {
  ScenarioConfig c = masked("traffic");  // no traffic here: traffic flags = geometry flags
  c.collector.airframe = "fixed";
  expect_geometry_flags_match_the_step(c);
}

TEST(LegalActions, TrafficFlagsForbidMovesThatComeTooCloseToASensedUav) {
  ScenarioConfig c = masked("traffic");
  c.traffic_count = 2;
  World w(c);
  w.reset(2);
  w.set_collector_for_test(0, {500, 500}, {0, 0}, {900, 500});
  w.set_traffic_for_test(0, {540, 500}, {0, 500}, 15);  // 40 m east, flying west at 15 m/s
  w.set_traffic_for_test(1, {500, 850}, {500, 0}, 20);  // 350 m north: not sensed
  ObservationLayout l(Role::kCollector, collector_spec(c));
  const std::vector<float> flags = legal_flags(w, 0, l);
  const double needed = c.collector.radius_m + c.traffic_radius_m + c.obs_action_mask_clearance_m;
  int illegal = 0;
  for (int a = 0; a < static_cast<int>(flags.size()); ++a) {
    World copy = w;
    const int32_t action = a;
    copy.step(&action, 0);
    // The lone T2 UAV keeps its velocity, so the step's real gap is the predicted one.
    const double gap = min_distance_during_step({500, 500}, copy.collectors()[0].position,
                                                {540, 500}, copy.traffic().position(0));
    EXPECT_EQ(flags[a], gap < needed ? 0.0f : 1.0f) << "action " << a << ", gap " << gap;
    illegal += gap < needed;
  }
  EXPECT_GT(illegal, 0);
  EXPECT_EQ(flags[0], 1.0f);  // hovering leaves 25 m
  // The geometry mask ignores the traffic.
  ScenarioConfig g = c;
  g.obs_action_mask = "geometry";
  for (float f : legal_flags(w, 0, ObservationLayout(Role::kCollector, collector_spec(g))))
    EXPECT_EQ(f, 1.0f);
}

TEST(LegalActions, APeerTooCloseForEveryMoveStillLeavesTheTrafficFlags) {
  ScenarioConfig c = *scenario_preset("swarm");
  c.obs_action_mask = "traffic";
  c.traffic_count = 1;
  ASSERT_FALSE(validate(c).has_value());
  World w(c);
  w.reset(6);
  // The peer 8 m away: every move starts closer to it than 2 radii + clearance (15 m).
  w.set_collector_for_test(0, {500, 500}, {0, 0}, {900, 500});
  w.set_collector_for_test(1, {500, 508}, {0, 0}, {900, 900});
  w.set_traffic_for_test(0, {540, 500}, {0, 500}, 15);
  const std::vector<float> flags =
      legal_flags(w, 0, ObservationLayout(Role::kCollector, collector_spec(c)));
  const double needed = c.collector.radius_m + c.traffic_radius_m + c.obs_action_mask_clearance_m;
  int legal = 0;
  for (int a = 0; a < static_cast<int>(flags.size()); ++a) {
    World copy = w;
    const int32_t actions[2] = {a, 0};
    copy.step(actions, 0);
    const double gap = min_distance_during_step({500, 500}, copy.collectors()[0].position,
                                                {540, 500}, copy.traffic().position(0));
    EXPECT_EQ(flags[a], gap < needed ? 0.0f : 1.0f) << "action " << a << ", gap " << gap;
    legal += flags[a] == 1.0f;
  }
  EXPECT_GT(legal, 0);
  EXPECT_LT(legal, static_cast<int>(flags.size()));
}

TEST(LegalActions, WhenNoMoveClearsTheTrafficTheGeometryFlagsAreGiven) {
  ScenarioConfig c = masked("traffic");
  c.traffic_count = 1;
  c.obs_action_mask_clearance_m = 1000;  // no move can be 1 km clear of a UAV 60 m away
  World w(c);
  w.reset(4);
  w.set_collector_for_test(0, {8, 500}, {0, 0}, {900, 500});
  w.set_traffic_for_test(0, {60, 560}, {1000, 560}, 10);
  const std::vector<float> flags =
      legal_flags(w, 0, ObservationLayout(Role::kCollector, collector_spec(c)));
  ScenarioConfig g = c;
  g.obs_action_mask = "geometry";
  const std::vector<float> geometry =
      legal_flags(w, 0, ObservationLayout(Role::kCollector, collector_spec(g)));
  EXPECT_EQ(flags, geometry);
  int legal = 0;
  for (float f : flags) legal += f == 1.0f;
  EXPECT_GT(legal, 0);
  EXPECT_LT(legal, static_cast<int>(flags.size()));  // westward moves leave the area
}

}  // namespace
}  // namespace uavarena

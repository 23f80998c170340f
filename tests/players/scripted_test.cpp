// Scripted policies: greedy (and chase) with legal-action flags pick only flagged actions, the
// nearest of them to the velocity they want; evade plans around the jammer; guard waits
// at the centre of the data left.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "arena/vec_world.h"
#include "players/policy_factory.h"
#include "players/rollout.h"
#include "players/scripted.h"

namespace uavarena {
namespace {

TEST(NearestAction, WithFlagsPicksTheNearestLegalAction) {
  ScenarioConfig c = *scenario_preset("single");
  const VelocitySet set(c.collector, c.step_s);
  const Vec2 desired(c.collector.max_speed_mps, 0.0);  // full speed along +x
  const int unrestricted = nearest_action(set, desired, 0.0);
  std::vector<float> legal(set.size(), 1.0f);
  EXPECT_EQ(nearest_action(set, desired, 0.0, legal.data()), unrestricted);

  // Forbid the best action: the answer is the nearest of the others, found by brute force.
  legal[unrestricted] = 0.0f;
  int expected = -1;
  double best = 1e18;
  for (int a = 0; a < set.size(); ++a) {
    if (a == unrestricted) continue;
    const double d = (set.commanded_velocity(a, 0.0, 0.0) - desired).squaredNorm();
    if (d < best) best = d, expected = a;
  }
  EXPECT_EQ(nearest_action(set, desired, 0.0, legal.data()), expected);

  // A single legal action is chosen whatever is desired.
  std::fill(legal.begin(), legal.end(), 0.0f);
  legal[3] = 1.0f;
  EXPECT_EQ(nearest_action(set, desired, 0.0, legal.data()), 3);
  EXPECT_EQ(nearest_action(set, -desired, 0.0, legal.data()), 3);
}

// Four greedy collectors in the swarm scenario with T2 traffic and traffic flags: every action
// greedy takes is flagged legal in the observation it acted on, and the flags did matter
// (without them greedy would have taken a forbidden action in some of those states).
TEST(GreedyCollector, WithTrafficFlagsTakesOnlyLegalActions) {
  ScenarioConfig c = *scenario_preset("swarm");
  c.collector_count = 4;
  c.obs_action_mask = "traffic";
  ASSERT_FALSE(validate(c).has_value());
  VecWorld env(c, 8, 1, collector_spec(c), jammer_spec(c));
  const ObservationLayout& layout = env.collector_layout();
  const int legal_at = layout.legal_actions_offset();
  ASSERT_GE(legal_at, 0);
  GreedyCollector greedy(c, layout);

  ScenarioConfig plain = c;
  plain.obs_action_mask = "none";
  GreedyCollector unflagged(plain, ObservationLayout(Role::kCollector, collector_spec(plain)));

  const int rows = env.num_worlds() * env.collectors_per_world(), dim = layout.size();
  std::vector<int32_t> actions(rows), unflagged_actions(rows);
  env.reset(11);
  long long acted = 0, restricted = 0, would_break_a_flag = 0;
  for (int step = 0; step < 400; ++step) {
    const float* obs = env.collector_rows().obs.data();
    greedy.act(obs, rows, dim, actions.data());
    // The unflagged greedy reads the same rows: its layout is a prefix of the flagged one.
    unflagged.act(obs, rows, dim, unflagged_actions.data());
    for (int r = 0; r < rows; ++r) {
      if (!env.collector_rows().live[r]) continue;
      const float* flags = obs + static_cast<size_t>(r) * dim + legal_at;
      ++acted;
      bool all_legal = true;
      for (int a = 0; a < layout.block("legal_actions").count; ++a) all_legal &= flags[a] > 0.5f;
      restricted += !all_legal;
      EXPECT_GT(flags[actions[r]], 0.5f) << "step " << step << " row " << r;
      would_break_a_flag += flags[unflagged_actions[r]] < 0.5f;
    }
    env.step(actions.data(), nullptr);
  }
  EXPECT_GT(acted, 1000);
  EXPECT_GT(restricted, 0);
  EXPECT_GT(would_break_a_flag, 0);
}

// Chase in the game's jammer scenario (flags on by default) among T2 traffic: every action it
// takes is flagged legal, and the flags did restrict it in some states.
// With the buildings block greedy routes around a wall across the diagonal that it cannot
// fly through; with the flags alone it stops at the wall and times out.
TEST(GreedyCollector, WithTheBuildingsBlockRoutesAroundAWall) {
  ScenarioConfig c = *scenario_preset("single");
  c.obstacles_polygons = "40 560 560 40 588 68 68 588";  // a wall across y = x
  c.iot_count = 5;
  c.obs_action_mask = "traffic";
  auto success_rate = [](const ScenarioConfig& config) {
    VecWorld env(config, 8, 1, collector_spec(config), jammer_spec(config));
    auto greedy =
        make_scripted_policy("greedy", Role::kCollector, config,
                             ObservationLayout(Role::kCollector, collector_spec(config)), 1);
    Rollout rollout(env, Side::single(greedy.get()), Side{});
    rollout.reset(5, 24);
    int successes = 0, obstacles = 0;
    for (const FinishedEpisode& e : rollout.run_to_end()) {
      successes += e.metrics.success;
      obstacles += e.metrics.obstacle;
    }
    EXPECT_EQ(obstacles, 0);
    return successes / 24.0;
  };
  ASSERT_FALSE(validate(c));
  const double flags_only = success_rate(c);
  c.obs_max_buildings = 4;
  ASSERT_FALSE(validate(c));
  const double routed = success_rate(c);
  EXPECT_GE(routed, 0.95);
  EXPECT_LT(flags_only, routed - 0.3);  // 0.5 when written
}

TEST(ChaseJammer, WithTrafficFlagsTakesOnlyLegalActions) {
  ScenarioConfig c = *scenario_preset("jammer");
  ASSERT_EQ(c.obs_jammer_action_mask, "traffic");
  c.traffic_count = 30;
  VecWorld env(c, 8, 1, collector_spec(c), jammer_spec(c));
  const ObservationLayout& jl = env.jammer_layout();
  const int legal_at = jl.legal_actions_offset();
  ASSERT_GE(legal_at, 0);
  ChaseJammer chase(c, jl);
  GreedyCollector greedy(c, env.collector_layout());
  const int rows = env.num_worlds(), dim = jl.size(), cdim = env.collector_layout().size();
  std::vector<int32_t> jam(rows), col(rows);
  env.reset(5);
  long long acted = 0, restricted = 0;
  for (int step = 0; step < 300; ++step) {
    chase.act(env.jammer_rows().obs.data(), rows, dim, jam.data());
    greedy.act(env.collector_rows().obs.data(), rows, cdim, col.data());
    for (int r = 0; r < rows; ++r) {
      if (!env.jammer_rows().live[r]) continue;
      const float* flags = env.jammer_rows().obs.data() + static_cast<size_t>(r) * dim + legal_at;
      ++acted;
      bool all = true;
      for (int a = 0; a < jl.block("legal_actions").count; ++a) all &= flags[a] > 0.5f;
      restricted += !all;
      EXPECT_GT(flags[jam[r]], 0.5f) << "step " << step << " row " << r;
    }
    env.step(col.data(), jam.data());
  }
  EXPECT_GT(acted, 1000);
  EXPECT_GT(restricted, 0);
}

// A world with one collector at (500, 500) hovering, two devices with data (A near it and near
// the jammer, B farther away on the other side) and the rest finished far off.
World two_device_world(const Vec2& jammer) {
  ScenarioConfig c = *scenario_preset("jammer");
  c.traffic_count = 0;
  World w(c);
  w.reset(3);
  w.set_collector_for_test(0, {500, 500}, {0, 0}, {950, 950});
  w.set_jammer_for_test(jammer, {0, 0}, w.jammer().goal);
  for (size_t k = 0; k < w.devices().size(); ++k) {
    const int i = static_cast<int>(k);
    w.set_device_position_for_test(i, k == 0   ? Vec2(580, 500)
                                      : k == 1 ? Vec2(300, 500)
                                               : Vec2(60, 940));
    if (k > 1) w.set_device_remaining_for_test(i, 0);
  }
  const int32_t hover = 0;
  w.step(&hover, 0);  // the collector's jammer trace now holds the jammer
  return w;
}

// The x the collector reaches in one step with the action `policy` picks.
double next_x(const World& w, Policy& policy, const ObservationLayout& l) {
  std::vector<float> obs(l.size());
  w.write_collector_observation(0, l, obs.data());
  int32_t action = -1;
  policy.act(obs.data(), 1, l.size(), &action);
  World copy = w;
  copy.step(&action, 0);
  return copy.collectors()[0].position.x();
}

TEST(GreedyCollector, EvadeLeavesTheDeviceTheJammerCanReachForOneItCannot) {
  const World w = two_device_world({760, 500});  // 180 m from A, 460 m from B
  const ScenarioConfig& c = w.config();
  ObservationLayout l(Role::kCollector, collector_spec(c));
  GreedyCollector greedy(c, l);
  GreedyCollector evade(c, l, /*evade=*/true);
  // By hand: the device overhead arrives at -89.47 dBm (FSPL 78.46 dB at 100 m and 2 GHz, LoS
  // excess 1 dB), so SINR >= 5 dB needs noise (-107 dBm) + jammer <= -94.47 dBm, a jammer of
  // -94.72 dBm: -10 dBm over free space at 205.35 m.
  EXPECT_NEAR(evade.cutoff_radius_m(), 205.35, 0.05);
  EXPECT_GT(next_x(w, greedy, l), 500.0);  // the nearest device, A
  EXPECT_LT(next_x(w, evade, l), 500.0);   // B, away from the jammer
  // With the jammer far from both, evade goes to the nearest, as greedy does.
  const World far = two_device_world({950, 60});
  EXPECT_GT(next_x(far, evade, l), 500.0);
  // Without the jammer trace in its state it is greedy.
  ScenarioConfig blind = c;
  blind.obs_jammer_history = 0;
  ObservationLayout bl(Role::kCollector, collector_spec(blind));
  GreedyCollector evade_blind(blind, bl, /*evade=*/true);
  EXPECT_GT(next_x(w, evade_blind, bl), 500.0);
}

// The collector far off at (50, 50), the jammer at (700, 700), and data left on three devices
// only: (300, 300), (760, 700) and (400, 200).
void place_collector_jammer_and_three_devices(World& w) {
  w.set_collector_for_test(0, {50, 50}, {0, 0}, {950, 950});
  w.set_jammer_for_test({700, 700}, {0, 0}, w.jammer().goal);
  for (size_t k = 0; k < w.devices().size(); ++k)
    w.set_device_position_for_test(static_cast<int>(k), k == 0   ? Vec2(300, 300)
                                                        : k == 1 ? Vec2(760, 700)
                                                        : k == 2 ? Vec2(400, 200)
                                                                 : Vec2(940, 60));
  for (size_t k = 3; k < w.devices().size(); ++k)
    w.set_device_remaining_for_test(static_cast<int>(k), 0);
}

// The jammer scenario without traffic, seed 3, placed as above, and the jammer's state.
class ThreeDevices : public ::testing::Test {
 protected:
  static ScenarioConfig config() {
    ScenarioConfig c = *scenario_preset("jammer");
    c.traffic_count = 0;
    return c;
  }
  ThreeDevices() {
    w.reset(3);
    place_collector_jammer_and_three_devices(w);
    w.write_jammer_observation(l, obs.data());
  }
  const ScenarioConfig c = config();
  World w{c};
  ObservationLayout l{Role::kJammer, jammer_spec(c)};
  std::vector<float> obs = std::vector<float>(l.size());
};

TEST_F(ThreeDevices, GuardJammerWaitsAtTheCentreOfTheDataLeft) {
  // The collector far off and unseen, no device being served: device 1 is the jammer's nearest,
  // the centre of the three with data lies to the south-west.
  auto next_position = [&](Policy& p) {
    int32_t action = -1;
    p.act(obs.data(), 1, l.size(), &action);
    World copy = w;
    const int32_t hover = 0;
    copy.step(&hover, action);
    return copy.jammer().position;
  };
  ChaseJammer chase(c, l), guard(c, l, ChaseJammer::Waiting::kGuard),
      intercept(c, l, ChaseJammer::Waiting::kIntercept);
  // Before the collector is ever sensed, intercept waits where guard does.
  EXPECT_EQ(next_position(intercept), next_position(guard));
  EXPECT_EQ(chase.name(), "chase");
  EXPECT_EQ(guard.name(), "guard");
  EXPECT_GT(next_position(chase).x(), 700.0);  // chase: its own nearest device, 1
  const Vec2 g = next_position(guard);         // guard: toward (487, 400)
  EXPECT_LT(g.x(), 700.0);
  EXPECT_LT(g.y(), 700.0);
}

TEST_F(ThreeDevices, InterceptJammerWaitsByTheDeviceNearestTheCollectorsRecord) {
  // The record says: the collector was sensed a second ago at (420, 190), next to device 2.
  const int r = l.block("collector_record").offset;
  const Vec2 d = w.jammer().goal - w.jammer().position;
  const double a = std::atan2(d.y(), d.x()), half = 0.5 * c.size_m;
  const Vec2 rel = Vec2(420, 190) - w.jammer().position;
  obs[r] = 1.0f;
  obs[r + 1] = static_cast<float>((std::cos(a) * rel.x() + std::sin(a) * rel.y()) / half);
  obs[r + 2] = static_cast<float>((-std::sin(a) * rel.x() + std::cos(a) * rel.y()) / half);
  obs[r + 3] = obs[r + 4] = 0.0f;
  obs[r + 5] = static_cast<float>(1.0 / c.deadline_s);
  auto step_of = [&](Policy& p, const std::vector<float>& o) {
    int32_t action = -1;
    p.act(o.data(), 1, l.size(), &action);
    World copy = w;
    const int32_t hover = 0;
    copy.step(&hover, action);
    return Vec2(copy.jammer().position - w.jammer().position);
  };
  ChaseJammer chase(c, l), guard(c, l, ChaseJammer::Waiting::kGuard),
      intercept(c, l, ChaseJammer::Waiting::kIntercept);
  EXPECT_EQ(intercept.name(), "intercept");
  const Vec2 i = step_of(intercept, obs), g = step_of(guard, obs), n = step_of(chase, obs);
  EXPECT_GT(n.x(), 0.0);           // chase: its own nearest device, 1 (east)
  EXPECT_LT(i.y(), i.x() - 2.0);   // intercept: device 2, south-south-west (239 degrees)
  EXPECT_NEAR(g.x(), g.y(), 1.0);  // guard: the centre (487, 400), south-west (235 degrees)
  // A record older than 15 s says little: intercept waits where guard does.
  std::vector<float> old = obs;
  old[r + 5] = static_cast<float>(20.0 / c.deadline_s);
  EXPECT_EQ(step_of(intercept, old), step_of(guard, old));
  // Without the record in its state, intercept is guard.
  ScenarioConfig blind = c;
  blind.obs_jammer_record = false;
  ObservationLayout bl(Role::kJammer, jammer_spec(blind));
  ChaseJammer blind_intercept(blind, bl, ChaseJammer::Waiting::kIntercept),
      blind_guard(blind, bl, ChaseJammer::Waiting::kGuard);
  std::vector<float> blind_obs(bl.size());
  w.write_jammer_observation(bl, blind_obs.data());
  int32_t x = -1, y = -2;
  blind_intercept.act(blind_obs.data(), 1, bl.size(), &x);
  blind_guard.act(blind_obs.data(), 1, bl.size(), &y);
  EXPECT_EQ(x, y);
}

}  // namespace
}  // namespace uavarena

namespace uavarena {
namespace {

// The registry is the one list of scripted names: each entry builds a policy for exactly the
// roles it claims, is_scripted_name and scripted_names read it, and no name is listed twice.
TEST(ScriptedRegistry, EveryEntryPlaysExactlyItsRoles) {
  const ScenarioConfig c = *scenario_preset("jammer");
  const ObservationLayout collector(Role::kCollector, collector_spec(c));
  const ObservationLayout jammer(Role::kJammer, jammer_spec(c));
  std::vector<std::string> names;
  for (const ScriptedPolicyEntry& e : scripted_policies()) {
    SCOPED_TRACE(e.name);
    names.push_back(e.name);
    EXPECT_TRUE(is_scripted_name(e.name));
    EXPECT_EQ(make_scripted_policy(e.name, Role::kCollector, c, collector, 1) != nullptr,
              e.collector);
    EXPECT_EQ(make_scripted_policy(e.name, Role::kJammer, c, jammer, 1) != nullptr, e.jammer);
    EXPECT_NE(std::string(e.summary), "");
  }
  std::vector<std::string> sorted = names;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::unique(sorted.begin(), sorted.end()), sorted.end());
  EXPECT_EQ(scripted_names(Role::kCollector), "greedy, evade, planner, random, hover");
  EXPECT_EQ(scripted_names(Role::kJammer), "chase, guard, intercept, random, hover");
  EXPECT_FALSE(is_scripted_name("models/collector_single.pt"));
  EXPECT_EQ(make_scripted_policy("chase", Role::kCollector, c, collector, 1), nullptr);
}

}  // namespace
}  // namespace uavarena

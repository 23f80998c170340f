// Scripted collectors and legal-action flags: greedy with obs.action_mask flags picks only
// flagged actions, the nearest of them to the velocity it wants.
#include <gtest/gtest.h>

#include <vector>

#include "arena/vec_world.h"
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
    const float* obs = env.collector_obs();
    greedy.act(obs, rows, dim, actions.data());
    // The unflagged greedy reads the same rows: its layout is a prefix of the flagged one.
    unflagged.act(obs, rows, dim, unflagged_actions.data());
    for (int r = 0; r < rows; ++r) {
      if (!env.collector_live()[r]) continue;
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

}  // namespace
}  // namespace uavarena

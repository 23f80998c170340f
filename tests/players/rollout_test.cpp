#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "arena/rng.h"
#include "arena/vec_world.h"
#include "players/rollout.h"
#include "players/scripted.h"

namespace uavarena {
namespace {

// The per-episode draw matches the meta-strategy: chi-square over 20,000 episode seeds.
TEST(Rollout, MemberDrawsMatchTheMixtureWeights) {
  const std::vector<double> weights = {0.5, 0.3, 0.15, 0.05};
  const int n = 20000;
  std::vector<int> counts(weights.size(), 0);
  for (int e = 0; e < n; ++e) ++counts[draw_member(weights, derive_seed(7, e))];
  double chi2 = 0;
  for (size_t i = 0; i < weights.size(); ++i) {
    double expected = n * weights[i];
    chi2 += (counts[i] - expected) * (counts[i] - expected) / expected;
  }
  EXPECT_LT(chi2, 16.27);  // 3 degrees of freedom, p = 0.001
  EXPECT_EQ(draw_member(weights, 123), draw_member(weights, 123));  // a seed fixes the draw
}

// A policy that counts the rows it is asked to act for.
class CountingHover : public Policy {
 public:
  std::string name() const override { return "counting"; }
  void act(const float*, int count, int, int32_t* actions) override {
    rows += count;
    for (int i = 0; i < count; ++i) actions[i] = 0;
  }
  long long rows = 0;
};

// Through a real rollout: which member plays each episode follows the weights, and does not
// depend on the number of worlds.
TEST(Rollout, EpisodesAreDealtToMembersByEpisodeSeed) {
  ScenarioConfig c = *scenario_preset("single");
  c.traffic_count = 0;
  c.iot_count = 1;
  c.deadline_s = 5;  // hovering collectors time out after 5 steps
  auto members_of = [&](int worlds) {
    CountingHover a, b;
    VecWorld env(c, worlds, 1, collector_spec(c), jammer_spec(c));
    Rollout rollout(env, Side{{&a, &b}, {0.25, 0.75}}, Side{});
    rollout.reset(99, 400);
    rollout.run_to_end();
    return std::make_pair(a.rows, b.rows);
  };
  auto [a4, b4] = members_of(4);
  auto [a7, b7] = members_of(7);
  EXPECT_EQ(a4, a7);
  EXPECT_EQ(b4, b7);
  EXPECT_EQ(a4 + b4, 400 * 5);  // 400 episodes of 5 steps
  double share = static_cast<double>(a4) / (a4 + b4);
  EXPECT_NEAR(share, 0.25, 0.07);  // 400 Bernoulli(0.25) draws: sd 0.022
}

}  // namespace
}  // namespace uavarena

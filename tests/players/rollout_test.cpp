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

// A jammer mixture with "none": the episodes that draw it run without a jammer (each equals
// the single scenario's episode with its seed), the others with it, in the drawn share; which
// episodes lose the jammer does not depend on the number of worlds.
TEST(Rollout, NoneMemberEpisodesHaveNoJammer) {
  ScenarioConfig c = *scenario_preset("jammer");
  c.traffic_count = 2;
  c.iot_count = 3;
  c.deadline_s = 60;
  ScenarioConfig single = c;
  single.jammer_enabled = false;
  auto episodes_of = [&](const ScenarioConfig& config, int worlds, bool with_none,
                         long long* jammer_rows) {
    VecWorld env(config, worlds, 1, collector_spec(c), jammer_spec(c));
    const ObservationLayout layout(Role::kCollector, collector_spec(c));
    auto greedy = make_scripted_policy("greedy", Role::kCollector, config, layout, 1);
    CountingHover jammer;
    Side jammers = with_none ? Side{{&jammer, nullptr}, {0.6, 0.4}} : Side{{&jammer}, {1.0}};
    Rollout rollout(env, Side::single(greedy.get()), jammers);
    rollout.reset(21, 200);
    auto out = rollout.run_to_end();
    if (jammer_rows) *jammer_rows = jammer.rows;
    return out;
  };
  long long rows3 = 0, rows5 = 0, rows_all = 0;
  const auto mixed = episodes_of(c, 3, true, &rows3);
  const auto mixed5 = episodes_of(c, 5, true, &rows5);
  const auto plain = episodes_of(single, 4, false, nullptr);
  const auto always = episodes_of(c, 4, false, &rows_all);
  ASSERT_EQ(mixed.size(), 200u);
  ASSERT_EQ(plain.size(), 200u);
  EXPECT_EQ(rows3, rows5);  // the same episodes lost the jammer
  EXPECT_GT(rows3, 0);
  EXPECT_LT(rows3, rows_all);
  int absent = 0;
  for (size_t e = 0; e < mixed.size(); ++e) {
    const EpisodeMetrics &m = mixed[e].metrics, &p = plain[e].metrics, &a = always[e].metrics;
    ASSERT_EQ(mixed[e].seed, plain[e].seed);
    EXPECT_EQ(m.bits_collected, mixed5[e].metrics.bits_collected);
    // Without the jammer the episode is the single scenario's; with it, the jammer's.
    const bool like_single = m.bits_collected == p.bits_collected && m.steps == p.steps &&
                             m.return_collector == p.return_collector;
    const bool like_jammer = m.bits_collected == a.bits_collected && m.steps == a.steps &&
                             m.return_collector == a.return_collector;
    EXPECT_TRUE(like_single || like_jammer) << "episode " << e;
    absent += like_single && !like_jammer;
  }
  // 200 draws of 0.4 (sd 0.035); episodes the jammer leaves untouched count as neither.
  EXPECT_GT(absent, 0.25 * 200);
  EXPECT_LT(absent, 0.5 * 200);
}

}  // namespace
}  // namespace uavarena

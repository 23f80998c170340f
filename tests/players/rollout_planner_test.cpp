// The rollout planner (players/rollout_planner.h): a candidate's value is the mean of its
// rollouts run one by one; on the same futures, with its own opponent model, its choice is never
// worse than its base's move; a minimum gain keeps the base's move on small leads; it decides
// from the world whatever layout its caller observes in; a seed fixes every decision; its
// futures are not the real one; it plays through a Rollout for either role; bad settings are
// refused naming the key.
#include "players/rollout_planner.h"

#include <gtest/gtest.h>

#include <set>

#include "players/evaluate.h"
#include "players/mixture.h"
#include "players/policy_factory.h"
#include "players/rollout.h"
#include "tests/support/tiny_configs.h"

namespace uavarena {
namespace {

ScenarioConfig planner_scenario() {
  ScenarioConfig c = test::tiny_jammer_scenario();
  test::set_keys(scenario_keys(), c, "obs.action_mask=traffic");
  return c;
}

RolloutPlannerConfig small_config(const std::string& base, const std::string& opponents) {
  RolloutPlannerConfig p;
  p.base = base;
  p.opponents = opponents;
  p.samples = 3;
  p.every = 4;
  p.candidates = 4;
  p.horizon_s = 20;
  return p;
}

// A world of the scenario some steps into an episode of evade against chase.
World world_after(const ScenarioConfig& c, int steps, uint64_t seed = 5) {
  World w(c);
  w.reset(seed);
  ObservationLayout cl(Role::kCollector, collector_spec(c)), jl(Role::kJammer, jammer_spec(c));
  auto evade = load_policy("evade", Role::kCollector, c, 1);
  auto chase = load_policy("chase", Role::kJammer, c, 1);
  std::vector<float> co(cl.size()), jo(jl.size());
  for (int s = 0; s < steps && !w.episode_over(); ++s) {
    int32_t a = 0, j = 0;
    w.write_collector_observation(0, cl, co.data());
    evade->act(co.data(), 1, cl.size(), &a);
    w.write_jammer_observation(jl, jo.data());
    chase->act(jo.data(), 1, jl.size(), &j);
    w.step(&a, j);
  }
  return w;
}

std::vector<float> observation(const World& w, Role role) {
  ObservationLayout layout(
      role, role == Role::kCollector ? collector_spec(w.config()) : jammer_spec(w.config()));
  std::vector<float> obs(layout.size());
  if (role == Role::kCollector)
    w.write_collector_observation(0, layout, obs.data());
  else
    w.write_jammer_observation(layout, obs.data());
  return obs;
}

TEST(RolloutPlanner, ACandidatesValueIsTheMeanOfItsRolloutsRunOneByOne) {
  for (Role role : {Role::kCollector, Role::kJammer}) {
    const ScenarioConfig c = planner_scenario();
    RolloutPlanner planner(role,
                           role == Role::kCollector ? small_config("evade", "chase,intercept")
                                                    : small_config("intercept", "greedy,evade"),
                           c, 7);
    const World w = world_after(c, 8);
    const WorldRow row{&w, role == Role::kCollector ? 0 : -1, 99};
    const PlannerDecision d = planner.decide(row);
    ASSERT_GE(d.candidates.size(), 3u) << "rest, the base and some headings";
    EXPECT_EQ(d.candidates[0], planner.base_action(row));
    for (size_t k = 0; k < d.candidates.size(); ++k) {
      double sum = 0;
      for (int s = 0; s < planner.config().samples; ++s)
        sum += planner.rollout_value(row, d.candidates[k], s);
      EXPECT_EQ(d.values[k], sum / planner.config().samples) << "candidate " << k;
    }
  }
}

TEST(RolloutPlanner, OnItsOwnFuturesItsChoiceIsNeverWorseThanItsBase) {
  const ScenarioConfig c = planner_scenario();
  RolloutPlanner planner(Role::kCollector, small_config("evade", "chase,guard,intercept"), c, 3);
  int improved = 0;
  for (int steps : {0, 4, 12, 20, 28}) {
    const World w = world_after(c, steps, 17);
    if (w.episode_over()) continue;
    const PlannerDecision d = planner.decide({&w, 0, 4});
    const auto chosen = std::find(d.candidates.begin(), d.candidates.end(), d.choice);
    ASSERT_NE(chosen, d.candidates.end());
    const double value = d.values[chosen - d.candidates.begin()];
    EXPECT_GE(value, d.values[0]) << "step " << steps;  // d.values[0]: the base's own move
    for (double v : d.values) EXPECT_LE(v, value);      // the best candidate
    improved += d.choice != d.candidates[0];
  }
  SUCCEED() << improved << " decisions differ from the base";
}

// min_gain: a candidate replaces the base's move only if it leads the base's by more than
// min_gain; the values themselves do not change.
TEST(RolloutPlanner, AMinimumGainKeepsTheBaseUnlessACandidateLeadsByMore) {
  const ScenarioConfig c = planner_scenario();
  int departures = 0;
  for (int steps = 0; steps <= 60 && departures < 3; steps += 4) {
    const World w = world_after(c, steps, 17);
    if (w.episode_over()) continue;
    const WorldRow row{&w, 0, 4};
    RolloutPlannerConfig p = small_config("greedy", "chase,guard,intercept");
    p.horizon_s = 0;  // to the end: cut at 20 s, the tiny world's candidates tie
    const PlannerDecision free = RolloutPlanner(Role::kCollector, p, c, 3).decide(row);
    if (!free.departs()) continue;
    ++departures;
    const auto chosen = std::find(free.candidates.begin(), free.candidates.end(), free.choice);
    const double lead = free.values[chosen - free.candidates.begin()] - free.values[0];
    ASSERT_GT(lead, 0.0);
    p.min_gain = lead / 2;
    const PlannerDecision below = RolloutPlanner(Role::kCollector, p, c, 3).decide(row);
    EXPECT_EQ(below.choice, free.choice) << "a lead above min_gain was refused";
    EXPECT_EQ(below.values, free.values);
    p.min_gain = lead;
    const PlannerDecision at = RolloutPlanner(Role::kCollector, p, c, 3).decide(row);
    EXPECT_EQ(at.choice, free.candidates[0]) << "a lead of exactly min_gain replaced the base";
    EXPECT_FALSE(at.departs());
  }
  EXPECT_GT(departures, 0) << "no decision departed from the base: the test checked nothing";
  RolloutPlannerSettings s;
  s.jammer.min_gain = 1.5;
  ASSERT_TRUE(validate(s));
  EXPECT_NE(validate(s)->find("jammer_rollout.min_gain"), std::string::npos);
}

// The planner reads each row's world, not the caller's observation: a learner it labels for
// may observe in another layout (here junk of another width), and the decisions are those made
// on the base's own observation. Reading the caller's rows instead would shift every offset
// evade and the candidates' legal flags read whenever the learner's layout is not evade's.
TEST(RolloutPlanner, DecidesFromTheWorldWhateverLayoutTheCallerObservesIn) {
  const ScenarioConfig c = planner_scenario();
  RolloutPlannerConfig p = small_config("evade", "chase,intercept");
  p.every = 1;
  RolloutPlanner own(Role::kCollector, p, c, 5), other(Role::kCollector, p, c, 5);
  auto evade = load_policy("evade", Role::kCollector, c, 1);
  int evade_misled = 0;
  for (int steps = 0; steps <= 40; steps += 8) {
    const World w = world_after(c, steps, 21);
    if (w.episode_over()) continue;
    const WorldRow row{&w, 0, 9};
    const std::vector<float> obs = observation(w, Role::kCollector);
    std::vector<float> junk(obs.size() + 12);
    for (size_t i = 0; i < junk.size(); ++i) junk[i] = static_cast<float>((i * 7919) % 13) / 6.0f;
    int32_t a_own = -1, a_other = -1, a_evade = -1, a_misled = -1;
    own.act_in_worlds(obs.data(), 1, static_cast<int>(obs.size()), &row, &a_own);
    other.act_in_worlds(junk.data(), 1, static_cast<int>(junk.size()), &row, &a_other);
    EXPECT_EQ(a_other, a_own) << "step " << steps;
    EXPECT_EQ(other.last_decisions()[0].candidates, own.last_decisions()[0].candidates);
    EXPECT_EQ(other.last_decisions()[0].values, own.last_decisions()[0].values);
    evade->act(obs.data(), 1, static_cast<int>(obs.size()), &a_evade);
    evade->act(junk.data(), 1, static_cast<int>(obs.size()), &a_misled);
    evade_misled += a_evade != a_misled;
  }
  EXPECT_GT(evade_misled, 0) << "evade moved the same on junk: the test could not fail";
}

TEST(RolloutPlanner, ASeedFixesEveryDecisionAndFuturesDifferFromTheRealOne) {
  const ScenarioConfig c = planner_scenario();
  RolloutPlanner a(Role::kCollector, small_config("evade", "chase,intercept"), c, 11);
  RolloutPlanner b(Role::kCollector, small_config("evade", "chase,intercept"), c, 11);
  const World w = world_after(c, 8);
  const PlannerDecision da = a.decide({&w, 0, 3});
  const PlannerDecision db = b.decide({&w, 0, 3});
  EXPECT_EQ(da.candidates, db.candidates);
  EXPECT_EQ(da.values, db.values);
  EXPECT_EQ(da.choice, db.choice);
  // Reseeding draws other traffic routes: some future of many differs from the episode's own.
  World real = w, reseeded = w;
  reseeded.reseed_future(12345);
  std::set<bool> same;
  const int32_t hover = 0;
  for (int s = 0; s < 200 && !real.episode_over() && !reseeded.episode_over(); ++s) {
    real.step(&hover, 0);
    reseeded.step(&hover, 0);
    for (int t = 0; t < real.traffic().count(); ++t)
      same.insert(real.traffic().goal(t) == reseeded.traffic().goal(t));
  }
  EXPECT_TRUE(same.count(false)) << "the reseeded copy kept the episode's own routes";
}

TEST(RolloutPlanner, PlaysThroughARolloutForBothRolesTheSameWithOneOrTwoThreads) {
  const ScenarioConfig c = planner_scenario();
  for (Role role : {Role::kCollector, Role::kJammer}) {
    std::vector<double> scores[2];
    for (int threads : {1, 2}) {
      RolloutPlannerConfig p = role == Role::kCollector ? small_config("evade", "chase")
                                                        : small_config("intercept", "evade");
      p.threads = threads;
      RolloutPlanner planner(role, p, c, 5);
      auto other = load_policy(role == Role::kCollector ? "chase" : "greedy",
                               role == Role::kCollector ? Role::kJammer : Role::kCollector, c, 1);
      const Side mine = Side::single(&planner), theirs = Side::single(other.get());
      EvalOptions options;
      options.episodes = 4;
      options.worlds = 4;
      options.seed = 21;
      for (const FinishedEpisode& e : evaluate(c, role == Role::kCollector ? mine : theirs,
                                               role == Role::kCollector ? theirs : mine, options))
        scores[threads - 1].push_back(e.metrics.mission_score());
      EXPECT_GT(planner.decisions(), 0);
      EXPECT_GT(planner.rollout_steps(), 0);
    }
    EXPECT_EQ(scores[0], scores[1]) << role_name(role);
  }
}

TEST(RolloutPlanner, RefusesBadSettingsNamingThem) {
  const ScenarioConfig c = planner_scenario();
  auto refused = [&](Role role, RolloutPlannerConfig p, const std::string& named) {
    try {
      RolloutPlanner planner(role, p, c, 1);
      ADD_FAILURE() << "accepted: " << named;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(named), std::string::npos) << e.what();
    }
  };
  refused(Role::kCollector, small_config("chase", "chase"), "chase");  // a base of the wrong role
  refused(Role::kCollector, small_config("evade", "evade"), "evade");  // opponents of my role
  refused(Role::kCollector, small_config("rollout", "chase"), "collector_rollout.base");
  refused(Role::kCollector, small_config("evade", "chase,none"), "collector_rollout.opponents");
  refused(Role::kJammer, small_config("intercept", "chase:-1"), "jammer_rollout.opponents");
  RolloutPlannerSettings s;
  s.collector.samples = 0;
  ASSERT_TRUE(validate(s));
  EXPECT_NE(validate(s)->find("collector_rollout.samples"), std::string::npos);
  EXPECT_THROW(RolloutPlanner(Role::kCollector, small_config("evade", "chase"), c, 1)
                   .act(nullptr, 0, 0, nullptr),
               std::logic_error);
}

}  // namespace
}  // namespace uavarena

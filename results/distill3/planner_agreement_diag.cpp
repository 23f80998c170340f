// A one-off diagnostic of issue 38's round 3 (results/distill3/README.md), kept as the record
// of what was run, not built by CMake. To run it: copy it into tests/players/, rebuild
// players_tests, and run `build/players_tests --gtest_filter=Diag.*` (about 5 minutes).
// At every 20th step of 4 episodes of evade against chase (jammer scenario, episode seeds
// 900-903) it asks three planners for a decision on the same state:
// - two planners with 6 samples and seeds 11 and 22;
// - one with 24 samples and seed 33.
// All three have round 3's teacher settings: model chase, guard, intercept and jammer_v9;
// min_gain 0.05. It prints whether each departs from evade's move, and which move each plays.
#include <gtest/gtest.h>

#include <cstdio>

#include "arena/scenario_config.h"
#include "players/policy_factory.h"
#include "players/rollout_planner.h"

namespace uavarena {
TEST(Diag, PlannerAgreement) {
  ScenarioConfig c = *scenario_preset("jammer");
  RolloutPlannerConfig p{"evade", "chase,guard,intercept,models/jammer_v9.pt", 6, 5, 8, 0.0};
  p.min_gain = 0.05;
  RolloutPlannerConfig big = p;
  big.samples = 24;
  auto evade = load_policy("evade", Role::kCollector, c, 1);
  auto chase = load_policy("chase", Role::kJammer, c, 1);
  ObservationLayout cl(Role::kCollector, collector_spec(c)), jl(Role::kJammer, jammer_spec(c));
  std::vector<float> co(cl.size()), jo(jl.size());
  int states = 0, both = 0, agree = 0, one = 0, bigdep = 0, big_agree1 = 0, dep1 = 0;
  for (uint64_t ep = 0; ep < 4; ++ep) {
    World w(c);
    w.reset(900 + ep);
    for (int s = 0; !w.episode_over(); ++s) {
      if (s % 20 == 0) {
        const WorldRow row{&w, 0, 900 + ep};
        PlannerDecision a = RolloutPlanner(Role::kCollector, p, c, 11).decide(row);
        PlannerDecision b = RolloutPlanner(Role::kCollector, p, c, 22).decide(row);
        PlannerDecision g = RolloutPlanner(Role::kCollector, big, c, 33).decide(row);
        ++states;
        dep1 += a.departs();
        bigdep += g.departs();
        if (a.departs() && b.departs()) {
          ++both;
          agree += a.choice == b.choice;
        }
        if (a.departs() != b.departs()) ++one;
        if (a.departs()) big_agree1 += g.choice == a.choice;
        std::printf("S %d dep %d %d %d choice %d %d %d\n", s, a.departs(), b.departs(), g.departs(),
                    a.choice, b.choice, g.choice);
      }
      int32_t act = 0, j = 0;
      w.write_collector_observation(0, cl, co.data());
      evade->act(co.data(), 1, cl.size(), &act);
      w.write_jammer_observation(jl, jo.data());
      chase->act(jo.data(), 1, jl.size(), &j);
      w.step(&act, j);
    }
  }
  std::printf(
      "states %d dep(6) %d dep(24) %d both-depart %d agree %d one-departs %d; a departs and "
      "24-sample planner plays the same %d\n",
      states, dep1, bigdep, both, agree, one, big_agree1);
}
}  // namespace uavarena

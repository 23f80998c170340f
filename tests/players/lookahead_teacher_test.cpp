// The lookahead teacher (players/lookahead_teacher.h): between improvement steps it gives no
// label; on an improvement step its label's rollout ends with a mission score at least as high
// as the base's own move (checked by replaying both from a copy of the world), and the same
// world gives the same label.
#include "players/lookahead_teacher.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "players/scripted.h"

namespace uavarena {
namespace {

// Plays `first` for the collector, then `base` to the end, the jammer playing `jammer`.
double score_after(World w, int32_t first, Policy& base, const ObservationLayout& cl,
                   Policy& jammer, const ObservationLayout& jl) {
  std::vector<float> co(cl.size()), jo(jl.size());
  bool first_step = true;
  while (!w.episode_over()) {
    int32_t ca = first, ja = 0;
    if (!first_step) {
      w.write_collector_observation(0, cl, co.data());
      base.act(co.data(), 1, cl.size(), &ca);
    }
    w.write_jammer_observation(jl, jo.data());
    jammer.act(jo.data(), 1, jl.size(), &ja);
    w.step(&ca, ja);
    first_step = false;
  }
  return w.metrics().mission_score();
}

// An episode of evade against chase in the jammer scenario (8 devices), stepped by run().
struct EvadeAgainstChase {
  explicit EvadeAgainstChase(int traffic = -1) : c(make_config(traffic)) { w.reset(11); }
  static ScenarioConfig make_config(int traffic) {
    ScenarioConfig s = *scenario_preset("jammer");
    s.iot_count = 8;
    if (traffic >= 0) s.traffic_count = traffic;
    return s;
  }
  // Calls at_step(world, evade's move) before each step, for at most max_steps steps.
  void run(int max_steps, const std::function<void(const World&, int32_t)>& at_step) {
    std::vector<float> co(cl.size()), jo(jl.size());
    while (!w.episode_over() && w.step_count() < max_steps) {
      w.write_collector_observation(0, cl, co.data());
      int32_t base_action = 0, ja = 0;
      evade.act(co.data(), 1, cl.size(), &base_action);
      at_step(w, base_action);
      w.write_jammer_observation(jl, jo.data());
      chase.act(jo.data(), 1, jl.size(), &ja);
      w.step(&base_action, ja);
    }
  }
  // The mission score after playing `first`, then evade to the end.
  double score_after(const World& from, int32_t first) {
    return uavarena::score_after(from, first, evade, cl, chase, jl);
  }

  ScenarioConfig c;
  ObservationLayout cl{Role::kCollector, collector_spec(c)};
  ObservationLayout jl{Role::kJammer, jammer_spec(c)};
  GreedyCollector evade{c, cl, /*evade=*/true};
  ChaseJammer chase{c, jl};
  World w{c};
};

TEST(LookaheadTeacher, ImprovesOnItsBaseOnlyOnImprovementStepsAndNeverDoesWorse) {
  EvadeAgainstChase g;
  LookaheadTeacher teacher(g.evade, g.cl, /*every=*/25);
  int improvement_steps = 0;
  g.run(120, [&](const World& w, int32_t base_action) {
    const int32_t label = teacher.label(w, &g.chase, g.jl);
    if (w.step_count() % 25 != 0) {
      EXPECT_EQ(label, -1) << "step " << w.step_count();  // no label between improvements
      return;
    }
    ++improvement_steps;
    EXPECT_GE(g.score_after(w, label), g.score_after(w, base_action)) << "step " << w.step_count();
    LookaheadTeacher again(g.evade, g.cl, 25);
    EXPECT_EQ(again.label(w, &g.chase, g.jl), label);
  });
  EXPECT_EQ(teacher.improvement_steps(), improvement_steps);
  EXPECT_GE(improvement_steps, 4);
}

// With a minimum gain, a label differs from the base's move only where its rollout scores
// more than that gain above the base's; with gain 1 (more than any score difference) it is
// always the base's move.
TEST(LookaheadTeacher, AMinimumGainKeepsTheBasesMoveUnlessTheGainExceedsIt) {
  EvadeAgainstChase g;
  const double min_gain = 0.05;
  LookaheadTeacher any(g.evade, g.cl, 10), some(g.evade, g.cl, 10, min_gain),
      none(g.evade, g.cl, 10, 1.0);
  int differing = 0;
  g.run(200, [&](const World& w, int32_t base_action) {
    const int32_t a = any.label(w, &g.chase, g.jl), b = some.label(w, &g.chase, g.jl),
                  n = none.label(w, &g.chase, g.jl);
    if (a < 0) return;
    EXPECT_EQ(n, base_action) << "step " << w.step_count();
    const double gain = g.score_after(w, a) - g.score_after(w, base_action);
    EXPECT_EQ(b, gain > min_gain ? a : base_action) << "step " << w.step_count();
    differing += a != base_action;
  });
  EXPECT_GE(differing, 1);  // the case has improvements to keep or drop
  EXPECT_EQ(none.improved_labels(), 0);
}

// The collector's closest approach to the traffic over the first `steps` steps after playing
// `first` (then `base`), the jammer playing `jammer`.
double closest_after(World w, int32_t first, int steps, Policy& base, const ObservationLayout& cl,
                     Policy& jammer, const ObservationLayout& jl) {
  std::vector<float> co(cl.size()), jo(jl.size());
  double closest = 1e300;
  for (int s = 0; s < steps && !w.episode_over(); ++s) {
    int32_t ca = first, ja = 0;
    if (s > 0) {
      w.write_collector_observation(0, cl, co.data());
      base.act(co.data(), 1, cl.size(), &ca);
    }
    w.write_jammer_observation(jl, jo.data());
    jammer.act(jo.data(), 1, jl.size(), &ja);
    w.step(&ca, ja);
    for (int t = 0; t < w.traffic().count(); ++t)
      closest = std::min(closest, (w.traffic().position(t) - w.collectors()[0].position).norm());
  }
  return closest;
}

// With a safety distance, a label other than the base's move keeps the collector at least
// min(safety, the base's own closest approach) from the traffic over the first 10 s.
TEST(LookaheadTeacher, ASafetyDistanceRefusesCandidatesThatFlyCloserToTheTraffic) {
  EvadeAgainstChase g(/*traffic=*/20);  // a crowded sky, so that there are approaches to refuse
  const double safety = 150;
  LookaheadTeacher any(g.evade, g.cl, 10), safe(g.evade, g.cl, 10, 0, safety);
  const int horizon = static_cast<int>(std::ceil(LookaheadTeacher::kSafetyHorizonS / g.c.step_s));
  int refused = 0;
  g.run(200, [&](const World& w, int32_t base_action) {
    const int32_t a = any.label(w, &g.chase, g.jl), b = safe.label(w, &g.chase, g.jl);
    if (b >= 0 && b != base_action) {
      auto closest = [&](int32_t first) {
        return closest_after(w, first, horizon, g.evade, g.cl, g.chase, g.jl);
      };
      EXPECT_GE(closest(b), std::min(safety, closest(base_action))) << "step " << w.step_count();
    }
    if (a >= 0 && a != b) ++refused;
  });
  EXPECT_GE(refused, 1);  // the crowded sky has unsafe improvements to refuse
}

}  // namespace
}  // namespace uavarena

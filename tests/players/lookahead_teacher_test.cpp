// The lookahead teacher (players/lookahead_teacher.h): between improvement steps it gives no
// label; on an improvement step its label's rollout ends with a mission score at least as high
// as the base's own move (checked by replaying both from a copy of the world), and the same
// world gives the same label.
#include "players/lookahead_teacher.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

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

TEST(LookaheadTeacher, ImprovesOnItsBaseOnlyOnImprovementStepsAndNeverDoesWorse) {
  ScenarioConfig c = *scenario_preset("jammer");
  c.iot_count = 8;
  const ObservationLayout cl(Role::kCollector, collector_spec(c));
  const ObservationLayout jl(Role::kJammer, jammer_spec(c));
  GreedyCollector evade(c, cl, /*evade=*/true);
  ChaseJammer chase(c, jl);
  LookaheadTeacher teacher(evade, cl, /*every=*/25);
  World w(c);
  w.reset(11);
  std::vector<float> co(cl.size()), jo(jl.size());
  int improvement_steps = 0;
  while (!w.episode_over() && w.step_count() < 120) {
    w.write_collector_observation(0, cl, co.data());
    int32_t base_action = 0;
    evade.act(co.data(), 1, cl.size(), &base_action);
    const int32_t label = teacher.label(w, &chase, jl);
    if (w.step_count() % 25 != 0) {
      EXPECT_EQ(label, -1) << "step " << w.step_count();  // no label between improvements
    } else {
      ++improvement_steps;
      EXPECT_GE(score_after(w, label, evade, cl, chase, jl),
                score_after(w, base_action, evade, cl, chase, jl))
          << "step " << w.step_count();
      LookaheadTeacher again(evade, cl, 25);
      EXPECT_EQ(again.label(w, &chase, jl), label);
    }
    int32_t ja = 0;
    w.write_jammer_observation(jl, jo.data());
    chase.act(jo.data(), 1, jl.size(), &ja);
    w.step(&base_action, ja);
  }
  EXPECT_EQ(teacher.improvement_steps(), improvement_steps);
  EXPECT_GE(improvement_steps, 4);
}

// With a minimum gain, a label differs from the base's move only where its rollout scores
// more than that gain above the base's; with gain 1 (more than any score difference) it is
// always the base's move.
TEST(LookaheadTeacher, AMinimumGainKeepsTheBasesMoveUnlessTheGainExceedsIt) {
  ScenarioConfig c = *scenario_preset("jammer");
  c.iot_count = 8;
  const ObservationLayout cl(Role::kCollector, collector_spec(c));
  const ObservationLayout jl(Role::kJammer, jammer_spec(c));
  GreedyCollector evade(c, cl, /*evade=*/true);
  ChaseJammer chase(c, jl);
  const double min_gain = 0.05;
  LookaheadTeacher any(evade, cl, 10), some(evade, cl, 10, min_gain), none(evade, cl, 10, 1.0);
  World w(c);
  w.reset(11);
  std::vector<float> co(cl.size()), jo(jl.size());
  int differing = 0;
  while (!w.episode_over() && w.step_count() < 200) {
    w.write_collector_observation(0, cl, co.data());
    int32_t base_action = 0;
    evade.act(co.data(), 1, cl.size(), &base_action);
    const int32_t a = any.label(w, &chase, jl), b = some.label(w, &chase, jl),
                  n = none.label(w, &chase, jl);
    if (a >= 0) {
      EXPECT_EQ(n, base_action) << "step " << w.step_count();
      const double gain = score_after(w, a, evade, cl, chase, jl) -
                          score_after(w, base_action, evade, cl, chase, jl);
      EXPECT_EQ(b, gain > min_gain ? a : base_action) << "step " << w.step_count();
      differing += a != base_action;
    }
    int32_t ja = 0;
    w.write_jammer_observation(jl, jo.data());
    chase.act(jo.data(), 1, jl.size(), &ja);
    w.step(&base_action, ja);
  }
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
  ScenarioConfig c = *scenario_preset("jammer");
  c.iot_count = 8;
  c.traffic_count = 20;  // a crowded sky, so that the test has close approaches to refuse
  const ObservationLayout cl(Role::kCollector, collector_spec(c));
  const ObservationLayout jl(Role::kJammer, jammer_spec(c));
  GreedyCollector evade(c, cl, /*evade=*/true);
  ChaseJammer chase(c, jl);
  const double safety = 150;
  LookaheadTeacher any(evade, cl, 10), safe(evade, cl, 10, 0, safety);
  const int horizon = static_cast<int>(std::ceil(LookaheadTeacher::kSafetyHorizonS / c.step_s));
  World w(c);
  w.reset(11);
  std::vector<float> co(cl.size()), jo(jl.size());
  int refused = 0, checked = 0;
  while (!w.episode_over() && w.step_count() < 200) {
    w.write_collector_observation(0, cl, co.data());
    int32_t base_action = 0;
    evade.act(co.data(), 1, cl.size(), &base_action);
    const int32_t a = any.label(w, &chase, jl), b = safe.label(w, &chase, jl);
    if (b >= 0 && b != base_action) {
      ++checked;
      EXPECT_GE(closest_after(w, b, horizon, evade, cl, chase, jl),
                std::min(safety, closest_after(w, base_action, horizon, evade, cl, chase, jl)))
          << "step " << w.step_count();
    }
    if (a >= 0 && a != b) ++refused;
    int32_t ja = 0;
    w.write_jammer_observation(jl, jo.data());
    chase.act(jo.data(), 1, jl.size(), &ja);
    w.step(&base_action, ja);
  }
  EXPECT_GE(refused, 1);  // the crowded sky has unsafe improvements to refuse
}

}  // namespace
}  // namespace uavarena

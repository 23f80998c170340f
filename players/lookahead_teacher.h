// A privileged teacher: a base policy improved by one step of policy iteration with exact
// rollouts. On an improvement step it copies the world once per candidate move, plays that
// move, then lets the base policy fly the collector and the episode's true opponent fly the
// jammer to the end of the episode, and labels the state with the move whose rollout ends
// with the highest mission score (ties keep the base's action). Every world, policy and
// opponent in the arena is deterministic given its state, so the rollouts are exact: the
// label is a strict improvement on the base wherever it differs. The labels teach one policy,
// the base improved at every state (argmax over the candidates of the base's exact value).
//
// It is privileged (it reads the simulator and the opponent's policy), so it is a teacher
// only: a learner imitates its labels, stored with each replay row (train.lookahead_every,
// D3QNLearner::use_stored_labels), and acts on its own observation. Single collector only.
#pragma once

#include <cstdint>
#include <vector>

#include "arena/observation.h"
#include "arena/world.h"
#include "players/policy.h"

namespace uavarena {

class LookaheadTeacher {
 public:
  // base reads base_layout (a collector layout of the world it will label); improvement
  // steps are those whose step count is a multiple of `every` (>= 1). A candidate replaces
  // the base's move only when its rollout scores more than min_gain above the base's.
  // With safety_m > 0, a candidate other than the base's move must also keep the collector at
  // least min(safety_m, the base's own closest approach) from every T2 UAV over the first
  // kSafetyHorizonS of its rollout: the moves that win by flying close to the traffic (to
  // lure a chasing jammer into it) win only when flown exactly, and a learner that copies them
  // approximately collides.
  LookaheadTeacher(Policy& base, ObservationLayout base_layout, int every, double min_gain = 0,
                   double safety_m = 0);
  static constexpr double kSafetyHorizonS = 10.0;

  // The label of collector 0 in `world` (flying, single collector) on an improvement step,
  // -1 on the others: a learner must not be told the base's move on those, or it would be
  // taught two policies at once. opponent: the jammer's policy in this episode, reading
  // opponent_layout (null when there is no jammer).
  int32_t label(const World& world, Policy* opponent, const ObservationLayout& opponent_layout);

  long long improvement_steps() const { return improvement_steps_; }
  long long improved_labels() const {
    return improved_labels_;
  }  // labels that differ from the base's

 private:
  // Plays every copy to the end of its episode; writes each copy's mission score.
  void finish(Policy* opponent, const ObservationLayout& opponent_layout);

  Policy& base_;
  ObservationLayout base_layout_;
  int every_;
  double min_gain_, safety_m_;
  std::vector<World> copies_;
  std::vector<int32_t> candidates_;
  std::vector<double> scores_, closest_m_;  // per copy: mission score, closest approach
  std::vector<float> collector_obs_, jammer_obs_;
  std::vector<int32_t> collector_actions_, jammer_actions_;
  std::vector<int> live_;
  long long improvement_steps_ = 0, improved_labels_ = 0;
};

}  // namespace uavarena

#include "players/lookahead_teacher.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace uavarena {

LookaheadTeacher::LookaheadTeacher(Policy& base, ObservationLayout base_layout, int every,
                                   double min_gain, double safety_m)
    : base_(base),
      base_layout_(std::move(base_layout)),
      every_(every),
      min_gain_(min_gain),
      safety_m_(safety_m) {
  if (every < 1) throw std::invalid_argument("LookaheadTeacher: every must be >= 1");
  if (base_layout_.role() != Role::kCollector)
    throw std::invalid_argument("LookaheadTeacher: the base must be a collector");
}

void LookaheadTeacher::finish(Policy* opponent, const ObservationLayout& opponent_layout) {
  const int n = static_cast<int>(copies_.size());
  const int dc = base_layout_.size(), dj = opponent_layout.size();
  collector_obs_.resize(static_cast<size_t>(n) * dc);
  jammer_obs_.resize(static_cast<size_t>(n) * dj);
  collector_actions_.resize(n);
  jammer_actions_.assign(n, 0);
  closest_m_.assign(n, std::numeric_limits<double>::infinity());
  auto track_closest = [&](int i) {
    const World& w = copies_[i];
    if (w.collectors().empty()) return;
    const Vec2& c = w.collectors()[0].position;
    for (int t = 0; t < w.traffic().count(); ++t)
      closest_m_[i] = std::min(closest_m_[i], (w.traffic().position(t) - c).norm());
  };
  const int horizon_steps =
      safety_m_ > 0 && n > 0
          ? static_cast<int>(std::ceil(kSafetyHorizonS / copies_[0].config().step_s))
          : 0;
  for (int i = 0; i < n; ++i)
    if (horizon_steps > 0) track_closest(i);  // after the candidate's own step
  for (int step = 1;; ++step) {
    live_.clear();
    for (int i = 0; i < n; ++i)
      if (!copies_[i].episode_over()) live_.push_back(i);
    if (live_.empty()) break;
    const int m = static_cast<int>(live_.size());
    for (int r = 0; r < m; ++r)
      copies_[live_[r]].write_collector_observation(0, base_layout_, &collector_obs_[r * dc]);
    base_.act(collector_obs_.data(), m, dc, collector_actions_.data());
    if (opponent != nullptr) {
      for (int r = 0; r < m; ++r)
        copies_[live_[r]].write_jammer_observation(opponent_layout, &jammer_obs_[r * dj]);
      opponent->act(jammer_obs_.data(), m, dj, jammer_actions_.data());
    }
    for (int r = 0; r < m; ++r) {
      copies_[live_[r]].step(&collector_actions_[r], jammer_actions_[r]);
      if (step < horizon_steps) track_closest(live_[r]);
    }
  }
  scores_.resize(n);
  for (int i = 0; i < n; ++i) scores_[i] = copies_[i].metrics().mission_score();
}

int32_t LookaheadTeacher::label(const World& world, Policy* opponent,
                                const ObservationLayout& opponent_layout) {
  if (world.collector_count() != 1)
    throw std::invalid_argument("LookaheadTeacher: one collector only");
  if (world.step_count() % every_ != 0 || world.episode_over()) return -1;
  const int dc = base_layout_.size();
  collector_obs_.resize(dc);
  world.write_collector_observation(0, base_layout_, collector_obs_.data());
  int32_t base_action = 0;
  base_.act(collector_obs_.data(), 1, dc, &base_action);

  // Candidates: the base's move, and each legal move at rest or at full speed.
  const VelocitySet& set = world.collector_actions();
  const int legal = base_layout_.legal_actions_offset();
  double top = 0;
  for (int a = 0; a < set.size(); ++a) top = std::max(top, set.speed(a));
  candidates_.assign(1, base_action);
  for (int a = 0; a < set.size(); ++a) {
    if (a == base_action || (set.speed(a) > 0 && set.speed(a) < top - 1e-9)) continue;
    if (legal >= 0 && collector_obs_[legal + a] < 0.5f) continue;
    candidates_.push_back(a);
  }
  // The jammer's move this step is the same whatever the collector does (they act together).
  int32_t jammer_action = 0;
  if (opponent != nullptr && world.jammer_active()) {
    jammer_obs_.resize(opponent_layout.size());
    world.write_jammer_observation(opponent_layout, jammer_obs_.data());
    opponent->act(jammer_obs_.data(), 1, opponent_layout.size(), &jammer_action);
  }
  copies_.assign(candidates_.size(), world);
  for (size_t i = 0; i < candidates_.size(); ++i) copies_[i].step(&candidates_[i], jammer_action);
  finish(opponent, opponent_layout);
  ++improvement_steps_;
  size_t best = 0;
  for (size_t i = 1; i < candidates_.size(); ++i) {
    if (safety_m_ > 0 && closest_m_[i] < std::min(safety_m_, closest_m_[0])) continue;
    if (scores_[i] > scores_[best] + 1e-12) best = i;
  }
  if (scores_[best] <= scores_[0] + min_gain_) best = 0;
  if (best != 0) ++improved_labels_;
  return candidates_[best];
}

}  // namespace uavarena

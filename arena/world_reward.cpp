// World's rewards: each controlled agent's reward terms after a step (docs/model.md,
// "Rewards"); the reward is their sum.
#include <algorithm>
#include <cmath>
#include <limits>

#include "arena/world.h"

namespace uavarena {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

double World::shaping_potential(int i) const {
  const UavState& u = collectors_[i];
  double best = kInf;
  for (const Device& d : devices_)
    if (d.group == i && d.active()) best = std::min(best, (d.position - u.position).norm());
  if (best == kInf) best = (u.goal - u.position).norm();
  return -best / scenario_->config.size_m;
}

double World::nearest_uav_gap(int i) const {
  const UavState& u = collectors_[i];
  const double r = scenario_->config.collector.radius_m;
  double gap = kInf;
  for (int t = 0; t < traffic_.count(); ++t)
    gap = std::min(gap, (traffic_.position(t) - u.position).norm() - r - traffic_.radius());
  if (jammer_active())
    gap = std::min(gap,
                   (jammer_.position - u.position).norm() - r - scenario_->config.jammer.radius_m);
  for (int j = 0; j < collector_count(); ++j)
    if (j != i && collectors_[j].flying())
      gap = std::min(gap, (collectors_[j].position - u.position).norm() - 2 * r);
  return gap;
}

void World::compute_collector_rewards() {
  const ScenarioConfig& c = scenario_->config;
  const CollectorRewardConfig& w = c.reward;
  for (int i = 0; i < collector_count(); ++i) {
    AgentStep& st = collector_steps_[i];
    auto& terms = collector_terms_[i];
    terms.fill(0.0);
    st = AgentStep();
    st.acted = was_flying_[i];
    if (!st.acted) continue;
    const UavState& u = collectors_[i];
    if (group_bits_available_[i] > 0)
      terms[kTermData] = w.data * step_bits_[i] / group_bits_available_[i];
    if (u.status != UavStatus::kCollided && !is_obstacle_status(u.status)) {
      double gap = nearest_uav_gap(i);
      if (gap < w.safety_distance_m)
        terms[kTermProximity] =
            -w.proximity * (w.safety_distance_m - std::max(gap, 0.0)) / w.safety_distance_m;
    }
    if (u.status == UavStatus::kCollided) terms[kTermCollision] = -w.collision;
    if (is_obstacle_status(u.status)) terms[kTermObstacle] = -w.obstacle;
    if (u.flying() || u.status == UavStatus::kTimedOut) {
      double time_left = c.deadline_s - time_s_;
      double time_home = (u.goal - u.position).norm() / c.collector.max_speed_mps;
      if (time_left < w.deadline_margin * time_home) terms[kTermDeadline] = -w.deadline;
    }
    // Payoff alignment: a flight that ends without arrival takes its data reward back.
    if (w.data_on_success && !u.flying() && u.status != UavStatus::kArrived &&
        group_bits_available_[i] > 0)
      terms[kTermData] -= w.data * bits_collected(i) / group_bits_available_[i];
    if (u.status == UavStatus::kTimedOut) terms[kTermMissedDeadline] = -w.missed_deadline;
    if (u.status == UavStatus::kArrived) terms[kTermArrival] = w.arrival;
    terms[kTermStep] = -w.step;
    if (has_jammer() && jammer_step_.acted) {
      double d = (jammer_.position - u.position).norm();
      if (d < w.jammer_range_m)
        terms[kTermJammerDistance] = -w.jammer_distance * (w.jammer_range_m - d) / w.jammer_range_m;
    }
    double peer = kInf;
    for (int j = 0; j < collector_count(); ++j)
      if (j != i && was_flying_[j])
        peer = std::min(peer, (collectors_[j].position - u.position).norm());
    if (peer < w.peer_range_m)
      terms[kTermPeerDistance] = -w.peer_distance * (w.peer_range_m - peer) / w.peer_range_m;
    if (w.shaping != 0) {
      double after = u.flying() ? shaping_potential(i) : 0.0;
      terms[kTermShaping] = w.shaping * (w.shaping_gamma * after - potential_before_[i]);
    }
    for (double t : terms) st.reward += t;
    st.terminated = !u.flying();
    metrics_.return_collector += i == 0 ? st.reward : 0.0;
  }
}

void World::compute_jammer_reward() {
  const ScenarioConfig& c = scenario_->config;
  const JammerRewardConfig& w = c.jammer_reward;
  bool acted = jammer_step_.acted;
  jammer_terms_.fill(0.0);
  jammer_step_ = AgentStep();
  jammer_step_.acted = acted;
  if (!acted) return;
  const UavState& target = collectors_[0];
  if (scenario_->jammer_game_reward) {
    // Minus the mission score, paid as it accrues (docs/model.md, "Rewards"); per step the
    // share of all bits collected, then the correction when the mission ends or the jammer
    // stops flying first.
    const double total = metrics_.bits_available;
    double step_bits = 0;
    for (double b : step_bits_) step_bits += b;
    double score = total > 0 ? -w.score * step_bits / total : 0.0;
    bool mission_over = true, success = true;
    for (const UavState& u : collectors_) {
      mission_over = mission_over && !u.flying();
      success = success && u.status == UavStatus::kArrived;
    }
    if (total > 0 && mission_over && !success) score += w.score * bits_collected(-1) / total;
    if (total > 0 && !mission_over && !jammer_.flying())
      score -= w.score * (total - bits_collected(-1)) / total;  // it concedes the rest
    jammer_terms_[kJamTermScore] = score;
    if (jammer_.status == UavStatus::kCollided) jammer_terms_[kJamTermCollision] = -w.collision;
    if (is_obstacle_status(jammer_.status)) jammer_terms_[kJamTermObstacle] = -w.obstacle;
  } else if (was_flying_[0]) {
    // SINR loss it causes: only counts when the collector has a decodable device to lose.
    double snr_db = collector_snr_no_jam_db_[0];
    if (snr_db >= c.sinr_threshold_db && !is_obstacle_status(jammer_.status)) {
      double interference_mw =
          scenario_->channel.jammer_rx_mw((jammer_.position - target.position).norm());
      double loss_db = 10.0 * std::log10(1.0 + interference_mw / scenario_->channel.noise_mw);
      jammer_terms_[kJamTermSinr] = w.sinr * std::min(loss_db / 20.0, 1.0);
    }
    jammer_terms_[kJamTermDistance] =
        -w.distance * (jammer_.position - target.position).norm() / c.size_m;
  }
  if (!scenario_->jammer_game_reward) {
    if (jammer_.status == UavStatus::kCollided) jammer_terms_[kJamTermCollision] = -w.collision;
    if (is_obstacle_status(jammer_.status)) jammer_terms_[kJamTermObstacle] = -w.obstacle;
    if (jammer_.status == UavStatus::kTimedOut)
      jammer_terms_[kJamTermMissedDeadline] = -w.missed_deadline;
    if (jammer_.status == UavStatus::kArrived) jammer_terms_[kJamTermArrival] = w.arrival;
    jammer_terms_[kJamTermStep] = -w.step;
  }
  for (double t : jammer_terms_) jammer_step_.reward += t;
  jammer_step_.terminated = !jammer_.flying();
  metrics_.return_jammer += jammer_step_.reward;
}

}  // namespace uavarena

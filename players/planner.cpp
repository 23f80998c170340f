#include "players/planner.h"

#include <algorithm>
#include <limits>

#include "arena/channel.h"
#include "players/scripted.h"
#include "players/steering.h"

namespace uavarena {

PlannerCollector::PlannerCollector(const ScenarioConfig& config, const ObservationLayout& layout)
    : ScriptedPolicy(config, layout, config.collector) {
  ChannelModel ch(config_);
  hover_rate_bps_ = ch.rate_bps(dbm_to_mw(ch.device_rx_dbm(0.0)) / ch.noise_mw);
}

double PlannerCollector::flight_s(const Vec2& a, const Vec2& b) const {
  return kDetourFactor * (b - a).norm() / config_.collector.max_speed_mps;
}

double PlannerCollector::tour_s(const std::vector<Stop>& tour, const Vec2& goal) const {
  double t = 0;
  Vec2 at = Vec2::Zero();
  for (const Stop& s : tour) {
    t += flight_s(at, s.position) + s.upload_s;
    at = s.position;
  }
  return t + flight_s(at, goal);
}

std::vector<int> PlannerCollector::plan(const float* obs) const {
  const ScenarioConfig& c = config_;
  const double half = 0.5 * c.size_m;
  const double mean_bits = 0.5 * (c.iot_min_data_bits + c.iot_max_data_bits);
  const ObservationBlock& self = layout_.block("self");
  const ObservationBlock& devices = layout_.block("devices");
  const Vec2 goal(obs[self.offset] * c.size_m, 0.0);
  const double budget_s =
      obs[layout_.block("time").offset] * c.deadline_s - kReserveSteps * c.step_s;
  std::vector<Stop> open;
  for (int k = 0; k < devices.count; ++k) {
    const float* s = obs + devices.offset + k * devices.width;
    if (s[0] < 0.5f) break;     // slots are sorted, empties last
    if (s[3] < 0.5f) continue;  // no data left
    open.push_back(
        {k, read2(s + 1) * half, kUploadShare * s[6] * mean_bits / hover_rate_bps_, s[6]});
  }
  std::vector<Stop> tour;
  for (int round = 0; round < 4; ++round) {
    // Cheapest insertion: the device and place with the most data per second added.
    bool inserted = false;
    for (;;) {
      const double now_s = tour_s(tour, goal);
      double best_ratio = 0;
      size_t best_stop = 0, best_place = 0;
      for (size_t k = 0; k < open.size(); ++k)
        for (size_t at = 0; at <= tour.size(); ++at) {
          const Vec2 from = at == 0 ? Vec2::Zero() : tour[at - 1].position;
          const Vec2 to = at == tour.size() ? goal : tour[at].position;
          const double added = flight_s(from, open[k].position) + open[k].upload_s +
                               flight_s(open[k].position, to) - flight_s(from, to);
          if (now_s + added > budget_s) continue;
          const double ratio = open[k].value / std::max(added, 1e-6);
          if (ratio > best_ratio) best_ratio = ratio, best_stop = k, best_place = at;
        }
      if (best_ratio <= 0) break;
      tour.insert(tour.begin() + static_cast<long>(best_place), open[best_stop]);
      open.erase(open.begin() + static_cast<long>(best_stop));
      inserted = true;
    }
    // 2-opt: reverse a stretch of the tour while that shortens it.
    bool shorter = true;
    while (shorter) {
      shorter = false;
      for (size_t i = 0; i + 1 < tour.size(); ++i)
        for (size_t j = i + 1; j < tour.size(); ++j) {
          const double before = tour_s(tour, goal);
          std::reverse(tour.begin() + static_cast<long>(i),
                       tour.begin() + static_cast<long>(j) + 1);
          if (tour_s(tour, goal) < before - 1e-9) {
            shorter = true;
          } else {
            std::reverse(tour.begin() + static_cast<long>(i),
                         tour.begin() + static_cast<long>(j) + 1);
          }
        }
    }
    if (!inserted) break;  // 2-opt freed no time for another device
  }
  std::vector<int> slots;
  for (const Stop& s : tour) slots.push_back(s.slot);
  return slots;
}

void PlannerCollector::act(const float* observations, int count, int obs_dim, int32_t* actions) {
  const ScenarioConfig& c = config_;
  const double half = 0.5 * c.size_m, vmax = c.collector.max_speed_mps;
  const ObservationBlock& self = layout_.block("self");
  const ObservationBlock& devices = layout_.block("devices");
  for (int i = 0; i < count; ++i) {
    const float* obs = observations + static_cast<size_t>(i) * obs_dim;
    const double heading = std::atan2(obs[self.offset + 6], obs[self.offset + 5]);
    Vec2 target(obs[self.offset] * c.size_m, 0.0);  // home
    const std::vector<int> tour = plan(obs);
    bool hold = false;
    if (!tour.empty()) {
      target = read2(obs + devices.offset + tour.front() * devices.width + 1) * half;
      hold = target.norm() < 0.5 * vmax * c.step_s;  // above it: hover while it uploads
    }
    Vec2 desired = hold ? Vec2::Zero() : seek(target, vmax, c.step_s);
    desired = repel(obs, layout_, c, c.collector.sensing_radius_m, vmax, desired);
    const float* legal = legal_actions_offset_ >= 0 ? obs + legal_actions_offset_ : nullptr;
    actions[i] = nearest_action(set_, desired, heading, legal);
  }
}

}  // namespace uavarena

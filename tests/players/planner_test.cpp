// The planner collector (players/planner.h): its tour fits the time left by its own time
// model, holds every device when time is ample and drops some when the deadline binds, is no
// longer than visiting the same devices nearest first; and in whole episodes without traffic
// it collects more than greedy where greedy runs out of time (40 devices), landing as often.
#include "players/planner.h"

#include <gtest/gtest.h>

#include <vector>

#include "arena/vec_world.h"
#include "players/rollout.h"
#include "players/scripted.h"
#include "players/steering.h"

namespace uavarena {
namespace {

struct PlannedCase {
  std::vector<Vec2> stops;  // agent frame, the tour's devices in order
  Vec2 goal;
  double time_left_s;
  int devices_with_data;
};

PlannedCase plan_at_start(const ScenarioConfig& c, uint64_t seed) {
  const ObservationLayout layout(Role::kCollector, collector_spec(c));
  World w(c);
  w.reset(seed);
  std::vector<float> obs(layout.size());
  w.write_collector_observation(0, layout, obs.data());
  const PlannerCollector planner(c, layout);
  const ObservationBlock& devices = layout.block("devices");
  PlannedCase out;
  for (int k : planner.plan(obs.data()))
    out.stops.push_back(read2(obs.data() + devices.offset + k * devices.width + 1) * 0.5 *
                        c.size_m);
  out.goal = Vec2(obs[layout.block("self").offset] * c.size_m, 0.0);
  out.time_left_s = obs[layout.block("time").offset] * c.deadline_s;
  out.devices_with_data = 0;
  for (int k = 0; k < devices.count; ++k)
    out.devices_with_data += obs[devices.offset + k * devices.width] > 0.5f &&
                             obs[devices.offset + k * devices.width + 3] > 0.5f;
  return out;
}

double path_m(const std::vector<Vec2>& stops, const Vec2& goal) {
  double d = 0;
  Vec2 at = Vec2::Zero();
  for (const Vec2& s : stops) d += (s - at).norm(), at = s;
  return d + (goal - at).norm();
}

TEST(PlannerCollector, TourFitsTheTimeLeftHoldsAllWhenItCanAndIsNoLongerThanNearestFirst) {
  ScenarioConfig c = *scenario_preset("single");
  c.traffic_count = 0;
  for (int n : {10, 40}) {
    for (double deadline : {600.0, 150.0}) {
      SCOPED_TRACE(::testing::Message() << n << " devices, deadline " << deadline);
      c.iot_count = n;
      c.deadline_s = deadline;
      const PlannedCase p = plan_at_start(c, 5);
      // By its own model (straight lines at top speed; uploads charged a share of the hover
      // time) the tour ends at the goal within the time left, less the landing reserve.
      const double flight_s =
          PlannerCollector::kDetourFactor * path_m(p.stops, p.goal) / c.collector.max_speed_mps;
      EXPECT_LE(flight_s, p.time_left_s - PlannerCollector::kReserveSteps * c.step_s);
      if (deadline == 600.0 && n == 10) {
        EXPECT_EQ(static_cast<int>(p.stops.size()), n);  // ample time: every device
      }
      if (deadline == 150.0 && n == 40) {
        EXPECT_LT(static_cast<int>(p.stops.size()), n);  // the deadline binds
      }
      // Nearest first over the same devices is no shorter (2-opt and insertion).
      std::vector<Vec2> left = p.stops, nearest;
      Vec2 at = Vec2::Zero();
      while (!left.empty()) {
        size_t best = 0;
        for (size_t k = 1; k < left.size(); ++k)
          if ((left[k] - at).norm() < (left[best] - at).norm()) best = k;
        at = left[best];
        nearest.push_back(at);
        left.erase(left.begin() + static_cast<long>(best));
      }
      EXPECT_LE(path_m(p.stops, p.goal), path_m(nearest, p.goal) + 1e-6);
    }
  }
}

// Mean DR and SR of `name` over `episodes` episodes.
std::pair<double, double> play(const ScenarioConfig& c, const std::string& name, int episodes) {
  const ObservationLayout layout(Role::kCollector, collector_spec(c));
  std::unique_ptr<Policy> p = make_scripted_policy(name, Role::kCollector, c, layout, 1);
  VecWorld env(c, 8, 1, collector_spec(c), jammer_spec(c));
  Rollout rollout(env, Side::single(p.get()), Side{});
  rollout.reset(77, episodes);
  double dr = 0, sr = 0;
  int n = 0;
  while (!env.all_idle()) {
    rollout.step();
    for (const FinishedEpisode& f : env.finished()) {
      dr += f.metrics.data_rate();
      sr += f.metrics.success;
      ++n;
    }
  }
  return {dr / n, sr / n};
}

TEST(PlannerCollector, CollectsMoreThanGreedyWhenTheDeadlineBinds) {
  ScenarioConfig c = *scenario_preset("single");
  c.traffic_count = 0;
  c.iot_count = 40;
  const auto [greedy_dr, greedy_sr] = play(c, "greedy", 24);
  const auto [planner_dr, planner_sr] = play(c, "planner", 24);
  EXPECT_GT(planner_dr, greedy_dr + 0.02) << "greedy " << greedy_dr << ", planner " << planner_dr;
  EXPECT_GE(planner_sr, greedy_sr);
}

}  // namespace
}  // namespace uavarena

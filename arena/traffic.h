// T2 traffic: noncooperative UAVs that fly routes between random points of the area's
// boundary (a new route on arrival) and avoid each other and the obstacles with ORCA. They
// do not see collectors or the jammer, as in the paper.
#pragma once

#include <vector>

#include "arena/orca.h"
#include "arena/rng.h"
#include "arena/scenario_config.h"

namespace uavarena {

class Traffic {
 public:
  // Builds the ORCA simulator (agents and obstacles) for `config`; no episode yet.
  void build(const ScenarioConfig& config, const std::vector<Polygon>& polygons,
             const std::vector<Circle>& circles);

  // Replaces the obstacles (an episode's random buildings); rebuilds ORCA's obstacle tree.
  void set_obstacles(const std::vector<Polygon>& polygons, const std::vector<Circle>& circles);

  // New episode: each UAV gets a route and starts at a random point of it, at least
  // `clearance` from every point in `keep_clear` and clear of the obstacles.
  void reset(Rng& rng, const std::vector<Vec2>& keep_clear, double clearance);

  // New routes on arrival come from `seed` from now on (World::reseed_future).
  void reseed_routes(uint64_t seed) { route_rng_.reseed(seed); }

  // One step: preferred velocities toward the goals, ORCA, move, new routes on arrival.
  void step(double dt);

  int count() const { return static_cast<int>(goals_.size()); }
  const Vec2& position(int i) const { return sim_.agent(i).position; }
  const Vec2& previous_position(int i) const { return previous_[i]; }
  const Vec2& velocity(int i) const { return sim_.agent(i).velocity; }
  const Vec2& goal(int i) const { return goals_[i]; }
  double radius() const { return radius_; }

  // Test hook (World::transform_for_test).
  void transform(double angle, const Vec2& translation);
  // Test hook (World::set_traffic_for_test): UAV i at `position`, flying toward `goal` at
  // `speed` (preferred and maximum speed).
  void set_for_test(int i, const Vec2& position, const Vec2& goal, double speed);

 private:
  Vec2 random_boundary_point(Rng& rng, int avoid_side, int* side) const;

  bool inside_obstacle(const Vec2& p) const;

  OrcaSimulator sim_;
  std::vector<Polygon> polygons_;
  std::vector<Circle> circles_;
  std::vector<Vec2> goals_;
  std::vector<int> goal_sides_;
  std::vector<double> pref_speeds_;
  std::vector<Vec2> previous_;
  Rng route_rng_;  // new routes during the episode come from the traffic stream
  double size_m_ = 0;
  double radius_ = 0;
  double arrival_m_ = 0;
  double min_speed_ = 0, max_speed_ = 0;
};

}  // namespace uavarena

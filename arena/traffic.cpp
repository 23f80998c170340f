#include "arena/traffic.h"

#include <cmath>

#include "arena/collision.h"

namespace uavarena {

void Traffic::build(const ScenarioConfig& c, const std::vector<Polygon>& polygons,
                    const std::vector<Circle>& circles) {
  sim_ = OrcaSimulator();
  set_obstacles(polygons, circles);
  OrcaAgent agent;
  agent.radius = c.traffic_radius_m;
  agent.max_speed = c.traffic_max_speed_mps;
  agent.neighbor_dist = c.traffic_neighbor_dist_m;
  agent.max_neighbors = c.traffic_max_neighbors;
  agent.time_horizon = c.traffic_time_horizon_s;
  agent.time_horizon_obst = c.traffic_time_horizon_obst_s;
  for (int i = 0; i < c.traffic_count; ++i) sim_.add_agent(agent);
  sim_.prepare();
  goals_.assign(c.traffic_count, Vec2::Zero());
  goal_sides_.assign(c.traffic_count, 0);
  pref_speeds_.assign(c.traffic_count, c.traffic_min_speed_mps);
  previous_.assign(c.traffic_count, Vec2::Zero());
  size_m_ = c.size_m;
  radius_ = c.traffic_radius_m;
  arrival_m_ = c.arrival_radius_m;
  min_speed_ = c.traffic_min_speed_mps;
  max_speed_ = c.traffic_max_speed_mps;
}

void Traffic::set_obstacles(const std::vector<Polygon>& polygons,
                            const std::vector<Circle>& circles) {
  polygons_ = polygons;
  circles_ = circles;
  sim_.clear_obstacles();
  for (const Polygon& p : polygons) sim_.add_obstacle(p.vertices);
  // No-fly circles are given to ORCA as circumscribed 16-gons (ORCA only knows polygons).
  for (const Circle& circle : circles) {
    std::vector<Vec2> ring;
    const int n = 16;
    double r = circle.radius_m / std::cos(M_PI / n);
    for (int k = 0; k < n; ++k)
      ring.push_back(circle.center +
                     r * Vec2(std::cos(2 * M_PI * k / n), std::sin(2 * M_PI * k / n)));
    sim_.add_obstacle(ring);
  }
  sim_.prepare();
}

bool Traffic::inside_obstacle(const Vec2& p) const {
  for (const Polygon& poly : polygons_)
    if (swept_hits_polygon(poly, p, p, radius_)) return true;
  for (const Circle& z : circles_)
    if (swept_hits_circle(z, p, p, radius_)) return true;
  return false;
}

Vec2 Traffic::random_boundary_point(Rng& rng, int avoid_side, int* side) const {
  int s = static_cast<int>(rng.index(3));
  if (avoid_side >= 0 && s >= avoid_side) ++s;  // one of the three other sides
  if (avoid_side < 0) s = static_cast<int>(rng.index(4));
  *side = s;
  double t = rng.uniform(0.0, size_m_);
  switch (s) {
    case 0:
      return {t, 0.0};
    case 1:
      return {size_m_, t};
    case 2:
      return {t, size_m_};
    default:
      return {0.0, t};
  }
}

void Traffic::reset(Rng& rng, const std::vector<Vec2>& keep_clear, double clearance) {
  route_rng_.reseed(rng.next());
  for (int i = 0; i < count(); ++i) {
    Vec2 start;
    for (int attempt = 0;; ++attempt) {
      int start_side = 0;
      Vec2 from = random_boundary_point(rng, -1, &start_side);
      goals_[i] = random_boundary_point(rng, start_side, &goal_sides_[i]);
      start = from + rng.uniform() * (goals_[i] - from);
      bool clear = true;
      for (const Vec2& p : keep_clear) clear = clear && (start - p).norm() >= clearance;
      for (int j = 0; j < i; ++j) clear = clear && (start - position(j)).norm() >= 2.5 * radius_;
      clear = clear && !inside_obstacle(start);
      if (clear || attempt > 100) break;
    }
    pref_speeds_[i] = rng.uniform(min_speed_, max_speed_);
    OrcaAgent agent = sim_.agent(i);
    agent.position = start;
    agent.velocity = Vec2::Zero();
    agent.pref_velocity = Vec2::Zero();
    agent.max_speed = pref_speeds_[i];
    sim_.set_agent(i, agent);
    previous_[i] = start;
  }
}

void Traffic::step(double dt) {
  for (int i = 0; i < count(); ++i) {
    previous_[i] = position(i);
    Vec2 d = (goals_[i] - position(i)) / dt;
    double norm = d.norm();
    if (norm > pref_speeds_[i]) d *= pref_speeds_[i] / norm;
    sim_.set_pref_velocity(i, d);
  }
  sim_.step(dt);
  for (int i = 0; i < count(); ++i) {
    if ((position(i) - goals_[i]).norm() <= arrival_m_) {
      int side = 0;
      goals_[i] = random_boundary_point(route_rng_, goal_sides_[i], &side);
      goal_sides_[i] = side;
    }
  }
}

void Traffic::transform(double angle, const Vec2& translation) {
  for (int i = 0; i < count(); ++i) {
    sim_.set_position(i, rotate(position(i), angle) + translation);
    sim_.set_velocity(i, rotate(velocity(i), angle));
    previous_[i] = rotate(previous_[i], angle) + translation;
    goals_[i] = rotate(goals_[i], angle) + translation;
  }
}

void Traffic::set_for_test(int i, const Vec2& position, const Vec2& goal, double speed) {
  OrcaAgent agent = sim_.agent(i);
  Vec2 d = goal - position;
  agent.position = position;
  agent.velocity = d.norm() > 0 ? Vec2(d * (speed / d.norm())) : Vec2(Vec2::Zero());
  agent.pref_velocity = Vec2::Zero();
  agent.max_speed = speed;
  sim_.set_agent(i, agent);
  pref_speeds_[i] = speed;
  previous_[i] = position;
  goals_[i] = goal;
}

}  // namespace uavarena

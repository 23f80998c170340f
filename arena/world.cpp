#include "arena/world.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "arena/collision.h"
#include "arena/kmeans.h"

namespace uavarena {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

#define UAVARENA_TERM_NAME(id, name) name,
const char* collector_term_name(int term) {
  static const char* names[kCollectorTermCount] = {UAVARENA_COLLECTOR_TERMS(UAVARENA_TERM_NAME)};
  return names[term];
}

const char* jammer_term_name(int term) {
  static const char* names[kJammerTermCount] = {UAVARENA_JAMMER_TERMS(UAVARENA_TERM_NAME)};
  return names[term];
}
#undef UAVARENA_TERM_NAME

World::World(const ScenarioConfig& config) : World(compile_scenario(config)) {}

World::World(std::shared_ptr<const Scenario> scenario) : scenario_(std::move(scenario)) {
  const ScenarioConfig& c = scenario_->config;
  polygons_ = scenario_->polygons;
  traffic_.build(c, polygons_, scenario_->circles);
  const int k = c.collector_count;
  collectors_.assign(k, UavState());
  collector_previous_.assign(k, Vec2::Zero());
  devices_.assign(c.iot_count, Device());
  group_bits_available_.assign(k, 0.0);
  step_bits_.assign(k, 0.0);
  collector_sinr_db_.assign(k, -kInf);
  collector_snr_no_jam_db_.assign(k, -kInf);
  link_device_.assign(k, -1);
  link_sinr_db_.assign(k, -kInf);
  collector_steps_.assign(k, AgentStep());
  collector_terms_.assign(k, {});
  was_flying_.assign(k, 0);
  potential_before_.assign(k, 0.0);
  jammer_history_.assign(kMaxHistory, Vec2::Zero());
  jammer_history_valid_.assign(kMaxHistory, 0);
  collector_history_.assign(kMaxHistory, CollectorTrace{Vec2::Zero(), Vec2::Zero(), false, false});
  scratch_.reserve(static_cast<size_t>(c.traffic_count + k + 1 + c.iot_count) +
                   scenario_->polygons.size() + c.random_buildings + scenario_->circles.size());
  keep_clear_.reserve(static_cast<size_t>(k) + 1);
}

void World::reseed_future(uint64_t seed) {
  fading_rng_.reseed(derive_seed(seed, static_cast<uint64_t>(RngStream::kFading)));
  traffic_.reseed_routes(derive_seed(seed, static_cast<uint64_t>(RngStream::kTraffic)));
}

void World::reset(uint64_t seed, bool jammer_present) {
  const ScenarioConfig& c = scenario_->config;
  jammer_present_ = jammer_present;
  Rng layout(derive_seed(seed, static_cast<uint64_t>(RngStream::kLayout)));
  Rng traffic_rng(derive_seed(seed, static_cast<uint64_t>(RngStream::kTraffic)));
  Rng jammer_rng(derive_seed(seed, static_cast<uint64_t>(RngStream::kJammer)));
  fading_rng_.reseed(derive_seed(seed, static_cast<uint64_t>(RngStream::kFading)));
  polygons_.resize(scenario_->polygons.size());  // the last episode's random buildings go
  place_layout(layout);
  if (c.random_buildings > 0) {
    Rng buildings(derive_seed(seed, static_cast<uint64_t>(RngStream::kBuildings)));
    place_buildings(buildings);
    traffic_.set_obstacles(polygons_, scenario_->circles);
  }

  // Swarm groups: K-means over device positions; cluster g goes to the free collector whose
  // start is nearest its centre.
  if (collector_count() > 1 && !devices_.empty()) {
    std::vector<Vec2> points;
    for (const Device& d : devices_) points.push_back(d.position);
    KMeansResult km = kmeans(points, collector_count(), layout);
    std::vector<int> owner(km.centers.size(), 0);
    std::vector<uint8_t> taken(collector_count(), 0);
    for (size_t g = 0; g < km.centers.size(); ++g) {
      int best = -1;
      for (int i = 0; i < collector_count(); ++i)
        if (!taken[i] && (best < 0 || (collectors_[i].position - km.centers[g]).norm() <
                                          (collectors_[best].position - km.centers[g]).norm()))
          best = i;
      owner[g] = best;
      taken[best] = 1;
    }
    for (size_t d = 0; d < devices_.size(); ++d) devices_[d].group = owner[km.assignment[d]];
  }
  std::fill(group_bits_available_.begin(), group_bits_available_.end(), 0.0);
  for (const Device& d : devices_) group_bits_available_[d.group] += d.initial_bits;

  std::vector<Vec2>& keep_clear = keep_clear_;
  keep_clear.clear();
  for (const UavState& u : collectors_) keep_clear.push_back(u.position);
  jammer_ = UavState();
  if (has_jammer()) {
    for (int attempt = 0; attempt < 1000; ++attempt) {
      jammer_.position = uniform_in_square(jammer_rng, 0.0, c.size_m);
      if (jammer_.position.norm() >= c.jammer_start_min_distance_m &&
          !hits_obstacle(jammer_.position, jammer_.position, c.jammer.radius_m))
        break;
    }
    jammer_.goal = uniform_in_square(jammer_rng, 0.0, c.size_m);
    // Without a destination the goal only fixes the frame: the landing square's centre.
    if (!c.jammer_has_destination())
      jammer_.goal = Vec2::Constant(c.size_m - 0.5 * c.landing_size_m);
    jammer_.heading = jammer_.frame_angle();
    keep_clear.push_back(jammer_.position);
  } else {
    jammer_.status = UavStatus::kArrived;  // absent: never flies
  }
  traffic_.reset(traffic_rng, keep_clear, c.traffic_start_clearance_m);

  for (int i = 0; i < collector_count(); ++i) {
    collector_steps_[i] = AgentStep();
    collector_terms_[i].fill(0.0);
    collector_sinr_db_[i] = collector_snr_no_jam_db_[i] = link_sinr_db_[i] = -kInf;
    link_device_[i] = -1;
    step_bits_[i] = 0;
  }
  jammer_step_ = AgentStep();
  jammer_terms_.fill(0.0);
  std::fill(jammer_history_valid_.begin(), jammer_history_valid_.end(), 0);
  for (CollectorTrace& t : collector_history_) t.valid = false;
  history_head_ = 0;
  // Before the jammer first senses the collector, the record holds what everyone knows:
  // collectors take off from the departure square at time 0.
  record_ = CollectorRecord();
  record_.position = Vec2::Constant(0.5 * c.departure_size_m);
  metrics_ = EpisodeMetrics();
  for (const Device& d : devices_) metrics_.bits_available += d.initial_bits;
  time_s_ = 0;
  step_count_ = 0;
  episode_over_ = collector_count() == 0;
  update_device_rx();
  record_history();
}

// Rectangles of random size and orientation, each kept `spacing` clear of what it must not
// block (bounding circles against other obstacles, exact distance to devices and squares). A
// building that finds no place in 200 draws is left out, so a crowded config gets fewer.
void World::move_uav(UavState& uav, const VelocitySet& set, int32_t action, Vec2& previous) {
  const ScenarioConfig& c = scenario_->config;
  previous = uav.position;
  if (action < 0 || action >= set.size()) action = 0;  // out-of-range actions hover / hold
  uav.velocity = set.next_velocity(action, uav.velocity, uav.frame_angle(), uav.heading);
  if (uav.velocity.squaredNorm() > 1e-12)
    uav.heading = std::atan2(uav.velocity.y(), uav.velocity.x());
  uav.position += uav.velocity * c.step_s;
  uav.path_length_m += (uav.position - previous).norm();
}

bool World::hits_obstacle(const Vec2& from, const Vec2& to, double radius) const {
  for (const Polygon& p : polygons_)
    if (swept_hits_polygon(p, from, to, radius)) return true;
  for (const Circle& z : scenario_->circles)
    if (swept_hits_circle(z, from, to, radius)) return true;
  return false;
}

bool World::out_of_bounds(const Vec2& p) const {
  double s = scenario_->config.size_m;
  return p.x() < 0 || p.y() < 0 || p.x() > s || p.y() > s;
}

void World::update_device_rx() {
  const ChannelModel& ch = scenario_->channel;
  for (Device& d : devices_) {
    const UavState& u = collectors_[d.group];
    d.rx_dbm = ch.device_rx_dbm_fast((u.position - d.position).norm());
  }
}

void World::collect_data() {
  const ScenarioConfig& c = scenario_->config;
  const ChannelModel& ch = scenario_->channel;
  update_device_rx();
  for (Device& d : devices_) d.associated = false;
  for (int i = 0; i < collector_count(); ++i) {
    step_bits_[i] = 0;
    collector_sinr_db_[i] = collector_snr_no_jam_db_[i] = link_sinr_db_[i] = -kInf;
    link_device_[i] = -1;
    const UavState& u = collectors_[i];
    bool can_receive = was_flying_[i] && (u.flying() || u.status == UavStatus::kArrived ||
                                          u.status == UavStatus::kTimedOut);
    if (!can_receive) continue;
    // TDMA: serve the active device of the group with the strongest signal. Interference
    // (the jammer) is common to all devices of one collector, so that is also the best SINR.
    int best = -1;
    double best_mw = 0;
    for (size_t k = 0; k < devices_.size(); ++k) {
      const Device& d = devices_[k];
      if (d.group != i || !d.active()) continue;
      double mw = dbm_to_mw(d.rx_dbm);
      if (c.rayleigh_fading) mw *= fading_rng_.exponential();
      if (mw > best_mw) {
        best_mw = mw;
        best = static_cast<int>(k);
      }
    }
    if (best < 0) continue;
    double interference_mw = 0;
    if (has_jammer() && jammer_step_.acted && !is_obstacle_status(jammer_.status))
      interference_mw = ch.jammer_rx_mw((jammer_.position - u.position).norm());
    double sinr = best_mw / (ch.noise_mw + interference_mw);
    collector_snr_no_jam_db_[i] = mw_to_dbm(best_mw / ch.noise_mw);
    link_device_[i] = best;
    link_sinr_db_[i] = mw_to_dbm(sinr);
    double rate = ch.rate_bps(sinr);
    if (rate <= 0) continue;
    Device& d = devices_[best];
    double bits = std::min(d.remaining_bits, rate * c.step_s);
    d.remaining_bits -= bits;
    if (d.remaining_bits < 1e-6) d.remaining_bits = 0;
    d.associated = true;
    step_bits_[i] = bits;
    collector_sinr_db_[i] = mw_to_dbm(sinr);
    metrics_.sinr_db_sum += collector_sinr_db_[i];
    ++metrics_.associated_steps;
  }
}

void World::record_history() {
  history_head_ = (history_head_ + 1) % kMaxHistory;
  jammer_history_[history_head_] = jammer_.position;
  jammer_history_valid_[history_head_] = jammer_active();
  const UavState& u = collectors_[0];
  bool sensed = jammer_active() && u.flying() &&
                (u.position - jammer_.position).norm() <= scenario_->config.jammer.sensing_radius_m;
  record_.serving = false;  // TDMA: at most one device of group 0 is served
  for (size_t k = 0; k < devices_.size(); ++k)
    if (devices_[k].group == 0 && devices_[k].associated) {
      record_.served_device = static_cast<int>(k);
      record_.serving = true;
    }
  collector_history_[history_head_] =
      CollectorTrace{u.position, u.velocity, record_.serving, sensed};
  if (sensed) {
    record_.seen = true;
    record_.position = u.position;
    record_.velocity = u.velocity;
    record_.time_s = time_s_;
  }
}

double World::bits_collected(int group) const {
  double bits = 0;
  for (const Device& d : devices_)
    if (group < 0 || d.group == group) bits += d.initial_bits - d.remaining_bits;
  return bits;
}

void World::step(const int32_t* collector_actions, int32_t jammer_action) {
  if (episode_over_) return;
  const ScenarioConfig& c = scenario_->config;
  for (int i = 0; i < collector_count(); ++i) {
    was_flying_[i] = collectors_[i].flying();
    if (was_flying_[i] && c.reward.shaping != 0) potential_before_[i] = shaping_potential(i);
    if (was_flying_[i])
      move_uav(collectors_[i], scenario_->collector_velocities, collector_actions[i],
               collector_previous_[i]);
  }
  jammer_step_.acted = jammer_active();
  if (jammer_step_.acted)
    move_uav(jammer_, scenario_->jammer_velocities, jammer_action, jammer_previous_);
  traffic_.step(c.step_s);
  time_s_ += c.step_s;
  ++step_count_;

  // Swept collisions, all against the motion of this step.
  const double rc = c.collector.radius_m, rj = c.jammer.radius_m, rt = traffic_.radius();
  auto set_status = [](UavState& u, UavStatus s) {
    if (u.flying()) u.status = s;
  };
  for (int i = 0; i < collector_count(); ++i) {
    if (!was_flying_[i]) continue;
    UavState& u = collectors_[i];
    const Vec2& p0 = collector_previous_[i];
    for (int t = 0; t < traffic_.count(); ++t)
      if (min_distance_during_step(p0, u.position, traffic_.previous_position(t),
                                   traffic_.position(t)) < rc + rt)
        set_status(u, UavStatus::kCollided);
    for (int j = i + 1; j < collector_count(); ++j)
      if (was_flying_[j] && min_distance_during_step(p0, u.position, collector_previous_[j],
                                                     collectors_[j].position) < 2 * rc) {
        set_status(u, UavStatus::kCollided);
        set_status(collectors_[j], UavStatus::kCollided);
      }
    if (jammer_step_.acted &&
        min_distance_during_step(p0, u.position, jammer_previous_, jammer_.position) < rc + rj) {
      set_status(u, UavStatus::kCollided);
      set_status(jammer_, UavStatus::kCollided);
    }
    if (hits_obstacle(p0, u.position, rc)) set_status(u, UavStatus::kHitObstacle);
    if (out_of_bounds(u.position)) set_status(u, UavStatus::kOutOfBounds);
    if (distance_sq_point_segment(p0, u.position, u.goal) <= square(c.arrival_radius_m))
      set_status(u, UavStatus::kArrived);
  }
  if (jammer_step_.acted) {
    for (int t = 0; t < traffic_.count(); ++t)
      if (min_distance_during_step(jammer_previous_, jammer_.position,
                                   traffic_.previous_position(t), traffic_.position(t)) < rj + rt)
        set_status(jammer_, UavStatus::kCollided);
    if (hits_obstacle(jammer_previous_, jammer_.position, rj))
      set_status(jammer_, UavStatus::kHitObstacle);
    if (out_of_bounds(jammer_.position)) set_status(jammer_, UavStatus::kOutOfBounds);
    if (scenario_->jammer_has_destination &&
        distance_sq_point_segment(jammer_previous_, jammer_.position, jammer_.goal) <=
            square(c.arrival_radius_m))
      set_status(jammer_, UavStatus::kArrived);
  }

  // Deadlines. Time is part of the observation, so reaching the deadline is a true terminal
  // state of the time-augmented MDP (docs/model.md, "Episode end").
  const double eps = 1e-9;
  for (int i = 0; i < collector_count(); ++i)
    if (time_s_ >= c.deadline_s - eps) set_status(collectors_[i], UavStatus::kTimedOut);
  if (jammer_step_.acted && time_s_ >= c.jammer_flight_time_s - eps)
    set_status(jammer_, UavStatus::kTimedOut);

  collect_data();
  compute_collector_rewards();
  compute_jammer_reward();
  record_history();
  metrics_.steps = step_count_;

  bool all_done = true;
  for (const UavState& u : collectors_) all_done = all_done && !u.flying();
  if (!all_done) return;
  episode_over_ = true;
  // The jammer flying on is cut short, unless it plays the game: then nothing is left to win.
  if (jammer_.flying() && has_jammer()) {
    if (scenario_->jammer_game_reward)
      jammer_step_.terminated = jammer_step_.acted;
    else
      jammer_step_.truncated = jammer_step_.acted;
  }
  metrics_.success = true;
  metrics_.path_length_m = 0;
  for (const UavState& u : collectors_) {
    metrics_.success = metrics_.success && u.status == UavStatus::kArrived;
    metrics_.collision = metrics_.collision || u.status == UavStatus::kCollided;
    metrics_.obstacle = metrics_.obstacle || is_obstacle_status(u.status);
    metrics_.timed_out = metrics_.timed_out || u.status == UavStatus::kTimedOut;
    metrics_.path_length_m += u.path_length_m / collector_count();
  }
  metrics_.bits_collected = 0;
  for (const Device& d : devices_) metrics_.bits_collected += d.initial_bits - d.remaining_bits;
  metrics_.jammer_collided = jammer_.status == UavStatus::kCollided;
  metrics_.jammer_arrived = has_jammer() && jammer_.status == UavStatus::kArrived;
}

void World::transform_for_test(double angle, const Vec2& translation) {
  auto move = [&](UavState& u) {
    u.position = rotate(u.position, angle) + translation;
    u.goal = rotate(u.goal, angle) + translation;
    u.velocity = rotate(u.velocity, angle);
    u.heading += angle;
  };
  for (UavState& u : collectors_) move(u);
  move(jammer_);
  for (Device& d : devices_) d.position = rotate(d.position, angle) + translation;
  for (Vec2& p : jammer_history_) p = rotate(p, angle) + translation;
  for (CollectorTrace& t : collector_history_) {
    t.position = rotate(t.position, angle) + translation;
    t.velocity = rotate(t.velocity, angle);
  }
  record_.position = rotate(record_.position, angle) + translation;
  record_.velocity = rotate(record_.velocity, angle);
  traffic_.transform(angle, translation);
}

void World::set_collector_for_test(int i, const Vec2& position, const Vec2& velocity,
                                   const Vec2& goal) {
  UavState& u = collectors_[i];
  u.position = position;
  u.velocity = velocity;
  u.goal = goal;
  u.status = UavStatus::kFlying;
  u.heading =
      velocity.squaredNorm() > 1e-12 ? std::atan2(velocity.y(), velocity.x()) : u.frame_angle();
  collector_previous_[i] = position;
  update_device_rx();
}

void World::set_jammer_for_test(const Vec2& position, const Vec2& velocity, const Vec2& goal) {
  if (!has_jammer()) return;
  jammer_.position = position;
  jammer_.velocity = velocity;
  jammer_.goal = goal;
  jammer_.status = UavStatus::kFlying;
  jammer_.heading = velocity.squaredNorm() > 1e-12 ? std::atan2(velocity.y(), velocity.x())
                                                   : jammer_.frame_angle();
  jammer_previous_ = position;
}

void World::set_traffic_for_test(int t, const Vec2& position, const Vec2& goal, double speed) {
  traffic_.set_for_test(t, position, goal, speed);
}

void World::set_device_position_for_test(int k, const Vec2& position) {
  devices_[k].position = position;
  update_device_rx();
}

void World::set_device_remaining_for_test(int k, double bits) {
  devices_[k].remaining_bits = bits;
}

}  // namespace uavarena

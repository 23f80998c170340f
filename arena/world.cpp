#include "arena/world.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "arena/collision.h"
#include "arena/kmeans.h"

namespace uavarena {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Normalisation constants of the observation (docs/model.md, "Observation").
constexpr double kSpeedScale = 20.0;   // m/s
constexpr double kRadiusScale = 10.0;  // m

Vec2 uniform_in_square(Rng& rng, double lo, double size) {
  return {lo + rng.uniform() * size, lo + rng.uniform() * size};
}

// The agent frame's x-axis: toward the destination.
double frame_angle_of(const UavState& u) {
  Vec2 d = u.goal - u.position;
  return d.squaredNorm() > 1e-18 ? std::atan2(d.y(), d.x()) : 0.0;
}

// Writes v rotated into the frame whose x-axis has direction (c, s), divided by scale.
inline void put_frame(float* out, const Vec2& v, double c, double s, double scale) {
  out[0] = static_cast<float>((c * v.x() + s * v.y()) / scale);
  out[1] = static_cast<float>((-s * v.x() + c * v.y()) / scale);
}

bool is_obstacle_status(UavStatus s) {
  return s == UavStatus::kHitObstacle || s == UavStatus::kOutOfBounds;
}

// Closest point of a convex polygon to p (p itself when inside).
Vec2 closest_point_on_polygon(const Polygon& poly, const Vec2& p) {
  if (point_in_convex_polygon(poly, p)) return p;
  Vec2 best = poly.vertices[0];
  double best_d = kInf;
  size_t n = poly.vertices.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec2& a = poly.vertices[i];
    Vec2 ab = poly.vertices[(i + 1) % n] - a;
    double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    Vec2 q = a + t * ab;
    double d = (q - p).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = q;
    }
  }
  return best;
}

}  // namespace

const char* collector_term_name(int term) {
  static const char* names[kCollectorTermCount] = {
      "data",    "proximity", "collision",       "obstacle",      "deadline", "missed_deadline",
      "arrival", "step",      "jammer_distance", "peer_distance", "shaping"};
  return names[term];
}

const char* jammer_term_name(int term) {
  static const char* names[kJammerTermCount] = {
      "sinr", "distance", "collision", "obstacle", "missed_deadline", "arrival", "step", "score"};
  return names[term];
}

World::Shared::Shared(const ScenarioConfig& c)
    : config(c),
      collector_velocities(c.collector, c.step_s),
      jammer_velocities(c.jammer, c.step_s),
      channel(config),
      polygons(parse_polygons(c.obstacles_polygons)),
      circles(parse_circles(c.nofly_circles)),
      jammer_game_reward(c.jammer_game_reward()),
      jammer_has_destination(c.jammer_has_destination()) {}

World::World(const ScenarioConfig& config) : shared_(std::make_shared<const Shared>(config)) {
  const ScenarioConfig& c = shared_->config;
  traffic_.build(c, shared_->polygons, shared_->circles);
  const int k = c.collector_count;
  collectors_.assign(k, UavState());
  collector_previous_.assign(k, Vec2::Zero());
  devices_.assign(c.iot_count, Device());
  group_bits_available_.assign(k, 0.0);
  step_bits_.assign(k, 0.0);
  collector_sinr_db_.assign(k, -kInf);
  collector_snr_no_jam_db_.assign(k, -kInf);
  collector_steps_.assign(k, AgentStep());
  collector_terms_.assign(k, {});
  was_flying_.assign(k, 0);
  potential_before_.assign(k, 0.0);
  jammer_history_.assign(kMaxHistory, Vec2::Zero());
  jammer_history_valid_.assign(kMaxHistory, 0);
  collector_history_.assign(kMaxHistory, CollectorTrace{Vec2::Zero(), Vec2::Zero(), false, false});
  scratch_.reserve(static_cast<size_t>(c.traffic_count + k + 1 + c.iot_count) +
                   shared_->polygons.size() + shared_->circles.size());
  keep_clear_.reserve(static_cast<size_t>(k) + 1);
}

void World::place_layout(Rng& rng) {
  const ScenarioConfig& c = shared_->config;
  const double margin = c.collector.radius_m;
  // Collectors: distinct starts in the departure square, goals in the landing square.
  for (int i = 0; i < collector_count(); ++i) {
    UavState& u = collectors_[i];
    u = UavState();
    for (int attempt = 0; attempt < 1000; ++attempt) {
      u.position = uniform_in_square(rng, margin, c.departure_size_m - 2 * margin);
      bool clear = true;
      for (int j = 0; j < i; ++j)
        clear = clear && (u.position - collectors_[j].position).norm() > 4 * c.collector.radius_m;
      if (clear) break;
    }
    u.goal =
        uniform_in_square(rng, c.size_m - c.landing_size_m + margin, c.landing_size_m - 2 * margin);
    u.heading = frame_angle_of(u);
  }
  // Devices: uniform in the area, outside obstacles and no-fly zones.
  for (Device& d : devices_) {
    for (int attempt = 0; attempt < 1000; ++attempt) {
      d.position = uniform_in_square(rng, c.iot_edge_margin_m, c.size_m - 2 * c.iot_edge_margin_m);
      bool free = true;
      for (const Polygon& p : shared_->polygons)
        free = free && !point_in_convex_polygon(p, d.position);
      for (const Circle& z : shared_->circles)
        free = free && (d.position - z.center).norm() > z.radius_m;
      if (free) break;
    }
    d.initial_bits = d.remaining_bits = rng.uniform(c.iot_min_data_bits, c.iot_max_data_bits);
    d.group = 0;
    d.associated = false;
  }
}

void World::reset(uint64_t seed) {
  const ScenarioConfig& c = shared_->config;
  Rng layout(derive_seed(seed, static_cast<uint64_t>(RngStream::kLayout)));
  Rng traffic_rng(derive_seed(seed, static_cast<uint64_t>(RngStream::kTraffic)));
  Rng jammer_rng(derive_seed(seed, static_cast<uint64_t>(RngStream::kJammer)));
  fading_rng_.reseed(derive_seed(seed, static_cast<uint64_t>(RngStream::kFading)));
  place_layout(layout);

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
      if (jammer_.position.norm() >= c.jammer_start_min_distance_m) break;
    }
    jammer_.goal = uniform_in_square(jammer_rng, 0.0, c.size_m);
    // Without a destination the goal only fixes the frame: the landing square's centre.
    if (!c.jammer_has_destination())
      jammer_.goal = Vec2::Constant(c.size_m - 0.5 * c.landing_size_m);
    jammer_.heading = frame_angle_of(jammer_);
    keep_clear.push_back(jammer_.position);
  } else {
    jammer_.status = UavStatus::kArrived;  // absent: never flies
  }
  traffic_.reset(traffic_rng, keep_clear, c.traffic_start_clearance_m);

  for (int i = 0; i < collector_count(); ++i) {
    collector_steps_[i] = AgentStep();
    collector_terms_[i].fill(0.0);
    collector_sinr_db_[i] = collector_snr_no_jam_db_[i] = -kInf;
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

void World::move_uav(UavState& uav, const VelocitySet& set, int32_t action, Vec2& previous) {
  const ScenarioConfig& c = shared_->config;
  previous = uav.position;
  if (action < 0 || action >= set.size()) action = 0;  // out-of-range actions hover / hold
  uav.velocity = set.next_velocity(action, uav.velocity, frame_angle_of(uav), uav.heading);
  if (uav.velocity.squaredNorm() > 1e-12)
    uav.heading = std::atan2(uav.velocity.y(), uav.velocity.x());
  uav.position += uav.velocity * c.step_s;
  uav.path_length_m += (uav.position - previous).norm();
}

bool World::hits_obstacle(const Vec2& from, const Vec2& to, double radius) const {
  for (const Polygon& p : shared_->polygons)
    if (swept_hits_polygon(p, from, to, radius)) return true;
  for (const Circle& z : shared_->circles)
    if (swept_hits_circle(z, from, to, radius)) return true;
  return false;
}

bool World::out_of_bounds(const Vec2& p) const {
  double s = shared_->config.size_m;
  return p.x() < 0 || p.y() < 0 || p.x() > s || p.y() > s;
}

void World::update_device_rx() {
  const ChannelModel& ch = shared_->channel;
  for (Device& d : devices_) {
    const UavState& u = collectors_[d.group];
    d.rx_dbm = ch.device_rx_dbm_fast((u.position - d.position).norm());
  }
}

void World::collect_data() {
  const ScenarioConfig& c = shared_->config;
  const ChannelModel& ch = shared_->channel;
  update_device_rx();
  for (Device& d : devices_) d.associated = false;
  for (int i = 0; i < collector_count(); ++i) {
    step_bits_[i] = 0;
    collector_sinr_db_[i] = collector_snr_no_jam_db_[i] = -kInf;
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

double World::shaping_potential(int i) const {
  const UavState& u = collectors_[i];
  double best = kInf;
  for (const Device& d : devices_)
    if (d.group == i && d.active()) best = std::min(best, (d.position - u.position).norm());
  if (best == kInf) best = (u.goal - u.position).norm();
  return -best / shared_->config.size_m;
}

double World::nearest_uav_gap(int i) const {
  const UavState& u = collectors_[i];
  const double r = shared_->config.collector.radius_m;
  double gap = kInf;
  for (int t = 0; t < traffic_.count(); ++t)
    gap = std::min(gap, (traffic_.position(t) - u.position).norm() - r - traffic_.radius());
  if (jammer_active())
    gap =
        std::min(gap, (jammer_.position - u.position).norm() - r - shared_->config.jammer.radius_m);
  for (int j = 0; j < collector_count(); ++j)
    if (j != i && collectors_[j].flying())
      gap = std::min(gap, (collectors_[j].position - u.position).norm() - 2 * r);
  return gap;
}

void World::compute_collector_rewards() {
  const ScenarioConfig& c = shared_->config;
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
  const ScenarioConfig& c = shared_->config;
  const JammerRewardConfig& w = c.jammer_reward;
  bool acted = jammer_step_.acted;
  jammer_terms_.fill(0.0);
  jammer_step_ = AgentStep();
  jammer_step_.acted = acted;
  if (!acted) return;
  const UavState& target = collectors_[0];
  if (shared_->jammer_game_reward) {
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
          shared_->channel.jammer_rx_mw((jammer_.position - target.position).norm());
      double loss_db = 10.0 * std::log10(1.0 + interference_mw / shared_->channel.noise_mw);
      jammer_terms_[kJamTermSinr] = w.sinr * std::min(loss_db / 20.0, 1.0);
    }
    jammer_terms_[kJamTermDistance] =
        -w.distance * (jammer_.position - target.position).norm() / c.size_m;
  }
  if (!shared_->jammer_game_reward) {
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

void World::record_history() {
  history_head_ = (history_head_ + 1) % kMaxHistory;
  jammer_history_[history_head_] = jammer_.position;
  jammer_history_valid_[history_head_] = jammer_active();
  const UavState& u = collectors_[0];
  bool sensed = jammer_active() && u.flying() &&
                (u.position - jammer_.position).norm() <= shared_->config.jammer.sensing_radius_m;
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
  const ScenarioConfig& c = shared_->config;
  for (int i = 0; i < collector_count(); ++i) {
    was_flying_[i] = collectors_[i].flying();
    if (was_flying_[i] && c.reward.shaping != 0) potential_before_[i] = shaping_potential(i);
    if (was_flying_[i])
      move_uav(collectors_[i], shared_->collector_velocities, collector_actions[i],
               collector_previous_[i]);
  }
  jammer_step_.acted = jammer_active();
  if (jammer_step_.acted)
    move_uav(jammer_, shared_->jammer_velocities, jammer_action, jammer_previous_);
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
    if (shared_->jammer_has_destination &&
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
    if (shared_->jammer_game_reward)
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

// The "self" record: distance to the destination, velocity in the agent frame, radius, max
// speed, heading relative to the frame, speed.
void World::write_self(const UavState& u, const KinematicsConfig& k, double frame_angle,
                       float* p) const {
  const double ca = std::cos(frame_angle), sa = std::sin(frame_angle);
  p[0] = static_cast<float>((u.goal - u.position).norm() / shared_->config.size_m);
  put_frame(p + 1, u.velocity, ca, sa, kSpeedScale);
  p[3] = static_cast<float>(k.radius_m / kRadiusScale);
  p[4] = static_cast<float>(k.max_speed_mps / kSpeedScale);
  p[5] = static_cast<float>(std::cos(u.heading - frame_angle));
  p[6] = static_cast<float>(std::sin(u.heading - frame_angle));
  p[7] = static_cast<float>(u.velocity.norm() / kSpeedScale);
}

// The nearest point of each of the nearest obstacles and no-fly zones (and, with `boundary`,
// of the area boundary) within `range`, nearest first, in the frame (ca, sa), as records of
// kObstacleWidth floats.
void World::write_obstacles(const Vec2& position, double ca, double sa, double range, int slots,
                            bool boundary, float* p) const {
  scratch_.clear();
  const int np = static_cast<int>(shared_->polygons.size());
  const int zones = np + static_cast<int>(shared_->circles.size());
  const double L = shared_->config.size_m;
  auto nearest_point = [&](int id) -> Vec2 {
    if (id < np) return closest_point_on_polygon(shared_->polygons[id], position);
    if (id == zones) {  // the area boundary: project onto the nearest of the four sides
      const double x = std::clamp(position.x(), 0.0, L), y = std::clamp(position.y(), 0.0, L);
      const double to_side[4] = {x, L - x, y, L - y};
      const int side = static_cast<int>(std::min_element(to_side, to_side + 4) - to_side);
      return side == 0 ? Vec2(0, y) : side == 1 ? Vec2(L, y) : side == 2 ? Vec2(x, 0) : Vec2(x, L);
    }
    const Circle& z = shared_->circles[id - np];
    Vec2 dir = position - z.center;
    double n = dir.norm();
    return n > 0 ? Vec2(z.center + dir * (z.radius_m / n)) : z.center;
  };
  const int total = zones + (boundary ? 1 : 0);
  for (int id = 0; id < total; ++id) {
    double d = id < np || id == zones
                   ? (nearest_point(id) - position).norm()
                   : std::max(0.0, (shared_->circles[id - np].center - position).norm() -
                                       shared_->circles[id - np].radius_m);
    if (d <= range) scratch_.emplace_back(d, id);
  }
  std::sort(scratch_.begin(), scratch_.end());
  for (int k = 0; k < slots && k < static_cast<int>(scratch_.size()); ++k) {
    float* s = p + k * ObservationLayout::kObstacleWidth;
    s[0] = 1.0f;
    put_frame(s + 1, nearest_point(scratch_[k].second) - position, ca, sa, range);
  }
}

void World::sort_device_slots(const ObservationSpec& spec) const {
  if (!spec.active_devices_first) {
    std::sort(scratch_.begin(), scratch_.end());
    return;
  }
  std::sort(scratch_.begin(), scratch_.end(), [this](const auto& a, const auto& b) {
    bool active_a = devices_[a.second].active(), active_b = devices_[b.second].active();
    if (active_a != active_b) return active_a;
    return a < b;
  });
}

void World::write_collector_observation(int i, const ObservationLayout& layout, float* out) const {
  const ScenarioConfig& c = shared_->config;
  const ObservationSpec& spec = layout.spec();
  std::fill(out, out + layout.size(), 0.0f);
  const UavState& u = collectors_[i];
  const double a = frame_angle_of(u), ca = std::cos(a), sa = std::sin(a);
  const double L = c.size_m, half = 0.5 * c.size_m, R = c.collector.sensing_radius_m;
  float* p = out;
  write_self(u, c.collector, a, p);
  p += ObservationLayout::kSelfWidth;

  // sensed UAVs: index t < traffic count is T2, then the jammer, then other collectors.
  scratch_.clear();
  const int nt = traffic_.count();
  for (int t = 0; t < nt; ++t) {
    double d = (traffic_.position(t) - u.position).norm();
    if (d <= R) scratch_.emplace_back(d, t);
  }
  if (jammer_active()) {
    double d = (jammer_.position - u.position).norm();
    if (d <= R) scratch_.emplace_back(d, nt);
  }
  for (int j = 0; j < collector_count(); ++j) {
    if (j == i || !collectors_[j].flying()) continue;
    double d = (collectors_[j].position - u.position).norm();
    if (d <= R) scratch_.emplace_back(d, nt + 1 + j);
  }
  std::sort(scratch_.begin(), scratch_.end());
  for (int k = 0; k < spec.max_uavs && k < static_cast<int>(scratch_.size()); ++k) {
    int id = scratch_[k].second;
    Vec2 pos, vel;
    double radius;
    if (id < nt) {
      pos = traffic_.position(id), vel = traffic_.velocity(id), radius = traffic_.radius();
    } else if (id == nt) {
      pos = jammer_.position, vel = jammer_.velocity, radius = c.jammer.radius_m;
    } else {
      const UavState& o = collectors_[id - nt - 1];
      pos = o.position, vel = o.velocity, radius = c.collector.radius_m;
    }
    float* s = p + k * ObservationLayout::kUavWidth;
    s[0] = 1.0f;
    put_frame(s + 1, pos - u.position, ca, sa, R);
    put_frame(s + 3, vel, ca, sa, kSpeedScale);
    s[5] = static_cast<float>(radius / kRadiusScale);
    s[6] = static_cast<float>((scratch_[k].first - radius - c.collector.radius_m) / R);
  }
  p += spec.max_uavs * ObservationLayout::kUavWidth;

  // devices of its group, nearest first
  scratch_.clear();
  double group_left = 0;
  for (size_t k = 0; k < devices_.size(); ++k) {
    if (devices_[k].group != i) continue;
    group_left += devices_[k].remaining_bits;
    scratch_.emplace_back((devices_[k].position - u.position).squaredNorm(), static_cast<int>(k));
  }
  sort_device_slots(spec);
  const double margin_base = shared_->channel.noise_dbm + c.sinr_threshold_db;
  for (int k = 0; k < spec.max_devices && k < static_cast<int>(scratch_.size()); ++k) {
    const Device& d = devices_[scratch_[k].second];
    float* s = p + k * ObservationLayout::kDeviceWidth;
    s[0] = 1.0f;
    put_frame(s + 1, d.position - u.position, ca, sa, half);
    s[3] = d.active() ? 1.0f : 0.0f;
    s[4] = d.associated ? 1.0f : 0.0f;
    s[5] = static_cast<float>(std::clamp((d.rx_dbm - margin_base) / 20.0, -1.0, 1.0));
    s[6] = static_cast<float>(d.remaining_bits / d.initial_bits);
  }
  p += spec.max_devices * ObservationLayout::kDeviceWidth;

  write_obstacles(u.position, ca, sa, R, spec.max_obstacles, spec.boundary_in_obstacles, p);
  p += spec.max_obstacles * ObservationLayout::kObstacleWidth;

  // time
  double time_left = c.deadline_s - time_s_;
  p[0] = static_cast<float>(time_left / c.deadline_s);
  p[1] = static_cast<float>((time_left - (u.goal - u.position).norm() / c.collector.max_speed_mps) /
                            c.deadline_s);
  p[2] = static_cast<float>(group_bits_available_[i] > 0 ? group_left / group_bits_available_[i]
                                                         : 0.0);
  p += ObservationLayout::kTimeWidth;

  // jammer trace: newest first
  for (int k = 0; k < spec.jammer_history && k < kMaxHistory; ++k) {
    int slot = (history_head_ - k + kMaxHistory) % kMaxHistory;
    if (!has_jammer() || !jammer_history_valid_[slot]) continue;
    float* s = p + k * ObservationLayout::kJammerTraceWidth;
    s[0] = 1.0f;
    put_frame(s + 1, jammer_history_[slot] - u.position, ca, sa, half);
  }
  p += spec.jammer_history * ObservationLayout::kJammerTraceWidth;

  // peers: other flying collectors within sensing (communication) range, nearest first
  if (spec.max_peers > 0) {
    scratch_.clear();
    for (int j = 0; j < collector_count(); ++j) {
      if (j == i || !collectors_[j].flying()) continue;
      double d = (collectors_[j].position - u.position).norm();
      if (d <= R) scratch_.emplace_back(d, j);
    }
    std::sort(scratch_.begin(), scratch_.end());
    for (int k = 0; k < spec.max_peers && k < static_cast<int>(scratch_.size()); ++k) {
      int j = scratch_[k].second;
      const UavState& o = collectors_[j];
      double left = 0;
      for (const Device& d : devices_)
        if (d.group == j) left += d.remaining_bits;
      float* s = p + k * ObservationLayout::kPeerWidth;
      s[0] = 1.0f;
      put_frame(s + 1, o.position - u.position, ca, sa, R);
      put_frame(s + 3, o.velocity, ca, sa, kSpeedScale);
      s[5] = static_cast<float>(c.collector.radius_m / kRadiusScale);
      put_frame(s + 6, o.goal - u.position, ca, sa, L);
      s[8] = static_cast<float>(group_bits_available_[j] > 0 ? left / group_bits_available_[j] : 0);
    }
  }
  p += spec.max_peers * ObservationLayout::kPeerWidth;

  if (spec.action_mask != ActionMask::kNone) write_legal_actions(i, spec, p);
}

// Each action's move is predicted exactly as move_uav makes it and graded (0 leaves the area
// or hits an obstacle, 1 stays inside, 2 also clears the T2 UAVs and the jammer, 3 also clears
// the peer collectors); the flags are then 1 for the actions of the highest grade some action
// reaches. So a collector hemmed in by its peers still avoids the traffic, one boxed in by
// traffic still gets the moves that keep it in the area, and one that cannot avoid leaving (a
// fixed-wing UAV already committed) gets every action. Finished agents get all 1s. For the
// jammer (i = -1) the collectors count as traffic: it jams them, it does not ram them.
void World::write_legal_actions(int i, const ObservationSpec& spec, float* p) const {
  const ScenarioConfig& c = shared_->config;
  const bool is_jammer = i < 0;
  const VelocitySet& set = is_jammer ? shared_->jammer_velocities : shared_->collector_velocities;
  const KinematicsConfig& kin = is_jammer ? c.jammer : c.collector;
  const int n = spec.mask_actions;
  const UavState& u = is_jammer ? jammer_ : collectors_[i];
  std::fill(p, p + n, 1.0f);
  if (!u.flying() || n != set.size()) return;
  const bool traffic = spec.action_mask == ActionMask::kTraffic;
  const double rc = kin.radius_m, R = kin.sensing_radius_m;

  // The UAVs within sensing range, gathered once (T2 UAV t as t, collector j as T + j, the
  // jammer as -1); each is assumed to keep its velocity over the step.
  const int T = traffic_.count();
  scratch_.clear();
  auto sense = [&](const Vec2& q, int id) {
    if ((q - u.position).squaredNorm() <= R * R) scratch_.emplace_back(0.0, id);
  };
  if (traffic) {
    for (int t = 0; t < T; ++t) sense(traffic_.position(t), t);
    for (int j = 0; j < collector_count(); ++j)
      if (j != i && collectors_[j].flying()) sense(collectors_[j].position, T + j);
    if (!is_jammer && jammer_active()) sense(jammer_.position, -1);
  }
  struct Sensed {
    Vec2 position, velocity;
    double min_gap;  // the two radii plus the clearance
  };
  auto sensed = [&](int id) -> Sensed {
    const double gap = rc + spec.mask_clearance_m;
    if (id < 0) return {jammer_.position, jammer_.velocity, gap + c.jammer.radius_m};
    if (id >= T)
      return {collectors_[id - T].position, collectors_[id - T].velocity,
              gap + c.collector.radius_m};
    return {traffic_.position(id), traffic_.velocity(id), gap + traffic_.radius()};
  };

  // Fast path, exact: when nothing is within one step's reach, every action is legal.
  const double reach = kin.max_speed_mps * c.step_s + rc, L = c.size_m;
  bool far = u.position.x() >= reach && u.position.y() >= reach && u.position.x() <= L - reach &&
             u.position.y() <= L - reach;
  for (size_t k = 0; far && k < shared_->polygons.size(); ++k)
    far = (closest_point_on_polygon(shared_->polygons[k], u.position) - u.position).norm() > reach;
  for (size_t k = 0; far && k < shared_->circles.size(); ++k)
    far = (shared_->circles[k].center - u.position).norm() > reach + shared_->circles[k].radius_m;
  // The traffic check looks `horizon` seconds ahead (one step unless the spec says longer).
  const double horizon = std::max(c.step_s, spec.mask_horizon_s);
  const double reach_ahead = kin.max_speed_mps * horizon + rc;
  for (size_t k = 0; far && k < scratch_.size(); ++k) {
    const Sensed o = sensed(scratch_[k].second);
    far = (o.position - u.position).norm() > reach_ahead + o.velocity.norm() * horizon + o.min_gap;
  }
  if (far) return;

  // Level of a move that passed the geometry test: 3 clear of every sensed UAV, 2 clear of
  // the T2 UAVs and the jammer but not of a peer collector, 1 not clear of those either.
  // With a longer horizon (the jammer's, which has no peers), 3 = clear for the whole
  // horizon holding the move's velocity, 2 = clear for the step only.
  const bool look_ahead = horizon > c.step_s;
  auto traffic_level = [&](const Vec2& to) {
    int level = 3;
    for (const auto& entry : scratch_) {
      const Sensed o = sensed(entry.second);
      if (min_distance_during_step(u.position, to, o.position, o.position + o.velocity * c.step_s) <
          o.min_gap) {
        const bool peer = !is_jammer && entry.second >= T;
        if (!peer) return 1;
        level = 2;
      } else if (look_ahead && level == 3) {
        const double k = horizon / c.step_s;
        if (min_distance_during_step(u.position, u.position + (to - u.position) * k, o.position,
                                     o.position + o.velocity * horizon) < o.min_gap)
          level = 2;
      }
    }
    return level;
  };
  const double frame = frame_angle_of(u);
  int best = 0;  // the highest level some action reaches (0: none stays in the area)
  for (int a = 0; a < n; ++a) {
    const Vec2 to = u.position + set.next_velocity(a, u.velocity, frame, u.heading) * c.step_s;
    int level = 0;
    if (!out_of_bounds(to) && !hits_obstacle(u.position, to, rc))
      level = traffic ? traffic_level(to) : 1;
    p[a] = static_cast<float>(level);
    best = std::max(best, level);
  }
  for (int a = 0; a < n; ++a) p[a] = best == 0 || p[a] >= best ? 1.0f : 0.0f;
}

void World::write_jammer_observation(const ObservationLayout& layout, float* out) const {
  const ScenarioConfig& c = shared_->config;
  const ObservationSpec& spec = layout.spec();
  std::fill(out, out + layout.size(), 0.0f);
  if (!has_jammer()) return;
  const UavState& u = jammer_;
  const double a = frame_angle_of(u), ca = std::cos(a), sa = std::sin(a);
  const double half = 0.5 * c.size_m, R = c.jammer.sensing_radius_m;
  float* p = out;
  write_self(u, c.jammer, a, p);
  p += ObservationLayout::kSelfWidth;

  scratch_.clear();
  for (int t = 0; t < traffic_.count(); ++t) {
    double d = (traffic_.position(t) - u.position).norm();
    if (d <= R) scratch_.emplace_back(d, t);
  }
  std::sort(scratch_.begin(), scratch_.end());
  for (int k = 0; k < spec.max_uavs && k < static_cast<int>(scratch_.size()); ++k) {
    int t = scratch_[k].second;
    float* s = p + k * ObservationLayout::kUavWidth;
    s[0] = 1.0f;
    put_frame(s + 1, traffic_.position(t) - u.position, ca, sa, R);
    put_frame(s + 3, traffic_.velocity(t), ca, sa, kSpeedScale);
    s[5] = static_cast<float>(traffic_.radius() / kRadiusScale);
    s[6] = static_cast<float>((scratch_[k].first - traffic_.radius() - c.jammer.radius_m) / R);
  }
  p += spec.max_uavs * ObservationLayout::kUavWidth;

  // the collector's observable vector over the last tau steps, newest first; only when sensed
  for (int k = 0; k < spec.jammer_history && k < kMaxHistory; ++k) {
    const CollectorTrace& tr = collector_history_[(history_head_ - k + kMaxHistory) % kMaxHistory];
    if (!tr.valid) continue;
    float* s = p + k * ObservationLayout::kCollectorTraceWidth;
    s[0] = 1.0f;
    put_frame(s + 1, tr.position - u.position, ca, sa, half);
    put_frame(s + 3, tr.velocity, ca, sa, kSpeedScale);
    s[5] = tr.associated ? 1.0f : 0.0f;
  }
  p += spec.jammer_history * ObservationLayout::kCollectorTraceWidth;

  scratch_.clear();
  double left = 0;
  for (size_t k = 0; k < devices_.size(); ++k) {
    left += devices_[k].remaining_bits;
    scratch_.emplace_back((devices_[k].position - u.position).squaredNorm(), static_cast<int>(k));
  }
  sort_device_slots(spec);
  for (int k = 0; k < spec.max_devices && k < static_cast<int>(scratch_.size()); ++k) {
    const Device& d = devices_[scratch_[k].second];
    float* s = p + k * ObservationLayout::kJammerDeviceWidth;
    s[0] = 1.0f;
    put_frame(s + 1, d.position - u.position, ca, sa, half);
    s[3] = d.active() ? 1.0f : 0.0f;
    s[4] = d.associated ? 1.0f : 0.0f;
  }
  p += spec.max_devices * ObservationLayout::kJammerDeviceWidth;

  // Obstacles and no-fly zones, as for the collector (entering either costs the jammer too).
  write_obstacles(u.position, ca, sa, R, spec.max_obstacles, spec.boundary_in_obstacles, p);
  p += spec.max_obstacles * ObservationLayout::kObstacleWidth;

  double time_left = c.jammer_flight_time_s - time_s_;
  p[0] = static_cast<float>(time_left / c.jammer_flight_time_s);
  p[1] = static_cast<float>((time_left - (u.goal - u.position).norm() / c.jammer.max_speed_mps) /
                            c.jammer_flight_time_s);
  p[2] = static_cast<float>(metrics_.bits_available > 0 ? left / metrics_.bits_available : 0.0);
  p += ObservationLayout::kTimeWidth;

  if (spec.collector_record) {
    p[0] = record_.seen ? 1.0f : 0.0f;
    put_frame(p + 1, record_.position - u.position, ca, sa, half);
    put_frame(p + 3, record_.velocity, ca, sa, kSpeedScale);
    p[5] = static_cast<float>(std::min(1.0, (time_s_ - record_.time_s) / c.deadline_s));
    if (record_.served_device >= 0) {
      p[6] = 1.0f;
      put_frame(p + 7, devices_[record_.served_device].position - u.position, ca, sa, half);
      p[9] = record_.serving ? 1.0f : 0.0f;
    }
    p += ObservationLayout::kCollectorRecordWidth;
  }
  if (spec.action_mask != ActionMask::kNone) write_legal_actions(-1, spec, p);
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
      velocity.squaredNorm() > 1e-12 ? std::atan2(velocity.y(), velocity.x()) : frame_angle_of(u);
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
                                                   : frame_angle_of(jammer_);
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

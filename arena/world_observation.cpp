// The observation writers of World (world.h): every block of both roles' layouts
// (arena/observation.h), in the agent frame, normalised as docs/model.md, "Observation", says,
// and the legal-action flags.
#include <algorithm>
#include <cmath>
#include <limits>

#include "arena/collision.h"
#include "arena/world.h"

namespace uavarena {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Normalisation constants of the observation (docs/model.md, "Observation").
constexpr double kSpeedScale = 20.0;   // m/s
constexpr double kRadiusScale = 10.0;  // m

// Writes v rotated into the frame whose x-axis has direction (c, s), divided by scale.
inline void put_frame(float* out, const Vec2& v, double c, double s, double scale) {
  out[0] = static_cast<float>((c * v.x() + s * v.y()) / scale);
  out[1] = static_cast<float>((-s * v.x() + c * v.y()) / scale);
}

// The fields a device slot has in both roles' states: mask, position in the agent frame,
// active, associated.
void put_device(float* s, const Device& d, const Vec2& from, double c, double sn, double scale) {
  s[0] = 1.0f;
  put_frame(s + 1, d.position - from, c, sn, scale);
  s[3] = d.active() ? 1.0f : 0.0f;
  s[4] = d.associated ? 1.0f : 0.0f;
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

// The "self" record: distance to the destination, velocity in the agent frame, radius, max
// speed, heading relative to the frame, speed.
void World::write_self(const UavState& u, const KinematicsConfig& k, double frame_angle,
                       float* p) const {
  const double ca = std::cos(frame_angle), sa = std::sin(frame_angle);
  p[0] = static_cast<float>((u.goal - u.position).norm() / scenario_->config.size_m);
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
  const int np = static_cast<int>(polygons_.size());
  const int zones = np + static_cast<int>(scenario_->circles.size());
  const double L = scenario_->config.size_m;
  auto nearest_point = [&](int id) -> Vec2 {
    if (id < np) return closest_point_on_polygon(polygons_[id], position);
    if (id == zones) {  // the area boundary: project onto the nearest of the four sides
      const double x = std::clamp(position.x(), 0.0, L), y = std::clamp(position.y(), 0.0, L);
      const double to_side[4] = {x, L - x, y, L - y};
      const int side = static_cast<int>(std::min_element(to_side, to_side + 4) - to_side);
      return side == 0 ? Vec2(0, y) : side == 1 ? Vec2(L, y) : side == 2 ? Vec2(x, 0) : Vec2(x, L);
    }
    const Circle& z = scenario_->circles[id - np];
    Vec2 dir = position - z.center;
    double n = dir.norm();
    return n > 0 ? Vec2(z.center + dir * (z.radius_m / n)) : z.center;
  };
  const int total = zones + (boundary ? 1 : 0);
  for (int id = 0; id < total; ++id) {
    double d = id < np || id == zones
                   ? (nearest_point(id) - position).norm()
                   : std::max(0.0, (scenario_->circles[id - np].center - position).norm() -
                                       scenario_->circles[id - np].radius_m);
    if (d <= range) scratch_.emplace_back(d, id);
  }
  std::sort(scratch_.begin(), scratch_.end());
  for (int k = 0; k < slots && k < static_cast<int>(scratch_.size()); ++k) {
    float* s = p + k * ObservationLayout::kObstacleWidth;
    s[0] = 1.0f;
    put_frame(s + 1, nearest_point(scratch_[k].second) - position, ca, sa, range);
  }
}

// The `slots` nearest buildings and no-fly zones (surface distance, any range: a map), nearest
// first, in the frame (ca, sa), positions divided by the area's side: a polygon as its (at
// most 4) vertices, a circle as its centre (x1, y1) and radius.
void World::write_buildings(const Vec2& position, double ca, double sa, int slots, float* p) const {
  scratch_.clear();
  const int np = static_cast<int>(polygons_.size());
  const int total = np + static_cast<int>(scenario_->circles.size());
  for (int id = 0; id < total; ++id) {
    const double d = id < np
                         ? (closest_point_on_polygon(polygons_[id], position) - position).norm()
                         : std::max(0.0, (scenario_->circles[id - np].center - position).norm() -
                                             scenario_->circles[id - np].radius_m);
    scratch_.emplace_back(d, id);
  }
  std::sort(scratch_.begin(), scratch_.end());
  const double L = scenario_->config.size_m;
  for (int k = 0; k < slots && k < static_cast<int>(scratch_.size()); ++k) {
    float* s = p + k * ObservationLayout::kBuildingWidth;
    const int id = scratch_[k].second;
    s[0] = 1.0f;
    if (id < np) {
      const std::vector<Vec2>& v = polygons_[id].vertices;
      for (size_t j = 0; j < v.size() && j < 4; ++j)
        put_frame(s + 2 + 2 * j, v[j] - position, ca, sa, L);
    } else {
      const Circle& z = scenario_->circles[id - np];
      s[1] = 1.0f;
      put_frame(s + 2, z.center - position, ca, sa, L);
      s[10] = static_cast<float>(z.radius_m / L);
    }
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
  const ScenarioConfig& c = scenario_->config;
  const ObservationSpec& spec = layout.spec();
  std::fill(out, out + layout.size(), 0.0f);
  const UavState& u = collectors_[i];
  const double a = u.frame_angle(), ca = std::cos(a), sa = std::sin(a);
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
  const double margin_base = scenario_->channel.noise_dbm + c.sinr_threshold_db;
  for (int k = 0; k < spec.max_devices && k < static_cast<int>(scratch_.size()); ++k) {
    const Device& d = devices_[scratch_[k].second];
    float* s = p + k * ObservationLayout::kDeviceWidth;
    put_device(s, d, u.position, ca, sa, half);
    s[5] = static_cast<float>(std::clamp((d.rx_dbm - margin_base) / 20.0, -1.0, 1.0));
    s[6] = static_cast<float>(d.remaining_bits / d.initial_bits);
  }
  p += spec.max_devices * ObservationLayout::kDeviceWidth;

  write_obstacles(u.position, ca, sa, R, spec.max_obstacles, spec.boundary_in_obstacles, p);
  p += spec.max_obstacles * ObservationLayout::kObstacleWidth;
  if (spec.max_buildings > 0) {
    write_buildings(u.position, ca, sa, spec.max_buildings, p);
    p += spec.max_buildings * ObservationLayout::kBuildingWidth;
  }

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
  const ScenarioConfig& c = scenario_->config;
  const bool is_jammer = i < 0;
  const VelocitySet& set =
      is_jammer ? scenario_->jammer_velocities : scenario_->collector_velocities;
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
  for (size_t k = 0; far && k < polygons_.size(); ++k)
    far = (closest_point_on_polygon(polygons_[k], u.position) - u.position).norm() > reach;
  for (size_t k = 0; far && k < scenario_->circles.size(); ++k)
    far =
        (scenario_->circles[k].center - u.position).norm() > reach + scenario_->circles[k].radius_m;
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
  const double frame = u.frame_angle();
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
  const ScenarioConfig& c = scenario_->config;
  const ObservationSpec& spec = layout.spec();
  std::fill(out, out + layout.size(), 0.0f);
  if (!has_jammer()) return;
  const UavState& u = jammer_;
  const double a = u.frame_angle(), ca = std::cos(a), sa = std::sin(a);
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
    put_device(p + k * ObservationLayout::kJammerDeviceWidth, devices_[scratch_[k].second],
               u.position, ca, sa, half);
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

}  // namespace uavarena

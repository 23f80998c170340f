#include "players/scripted.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "arena/channel.h"
#include "players/planner.h"
#include "players/steering.h"

namespace uavarena {
namespace {

// Whether a collector can visit the device at `dev` and still land in time (agent frame,
// metres), with a margin for the upload and for detours around traffic.
bool can_afford(const Vec2& dev, const Vec2& goal, double time_left, double vmax, double step_s) {
  double detour_s = (dev.norm() + (goal - dev).norm()) / vmax;
  return time_left >= 1.15 * detour_s + 10.0 * step_s;
}

}  // namespace

int nearest_action(const VelocitySet& set, const Vec2& desired, double heading_in_frame,
                   const float* legal) {
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (int a = 0; a < set.size(); ++a) {
    if (legal && legal[a] < 0.5f) continue;
    Vec2 v = set.commanded_velocity(a, 0.0, heading_in_frame);
    double d = (v - desired).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = a;
    }
  }
  return best;
}

GreedyCollector::GreedyCollector(const ScenarioConfig& config, const ObservationLayout& layout,
                                 bool evade)
    : ScriptedPolicy(config, layout, config.collector), evade_(evade) {
  for (const ObservationBlock& b : layout.blocks()) {
    if (evade && b.name == "jammer_trace" && b.count > 0) trace_offset_ = b.offset;
    if (b.name == "buildings" && b.count > 0) {
      buildings_offset_ = b.offset;
      building_slots_ = b.count;
    }
  }
  // The channel over a device at hover, and the jammer distance that cuts it (bisection: the
  // jammer's power falls with distance, so the rate is 0 inside the radius and > 0 outside).
  ChannelModel ch(config_);
  const double signal_mw = dbm_to_mw(ch.device_rx_dbm(0.0));
  hover_rate_bps_ = ch.rate_bps(signal_mw / ch.noise_mw);
  double lo = 1.0, hi = 100.0 * config.size_m;
  for (int k = 0; k < 100; ++k) {
    double mid = 0.5 * (lo + hi);
    (ch.rate_bps(signal_mw / (ch.noise_mw + ch.jammer_rx_mw(mid))) > 0 ? hi : lo) = mid;
  }
  cutoff_m_ = hi;
}

void GreedyCollector::act(const float* observations, int count, int obs_dim, int32_t* actions) {
  const ScenarioConfig& c = config_;
  const double L = c.size_m, half = 0.5 * c.size_m, vmax = c.collector.max_speed_mps;
  const double vj = c.jammer.max_speed_mps;
  const double mean_bits = 0.5 * (c.iot_min_data_bits + c.iot_max_data_bits);
  const double danger = cutoff_m_ + 30.0;  // a margin for the jammer's approach within a step
  const ObservationBlock& self = layout_.block("self");
  const ObservationBlock& devices = layout_.block("devices");
  const ObservationBlock& time = layout_.block("time");
  for (int i = 0; i < count; ++i) {
    const float* obs = observations + static_cast<size_t>(i) * obs_dim;
    Vec2 goal(obs[self.offset] * L, 0.0);  // agent frame: the goal lies on the x-axis
    double heading = std::atan2(obs[self.offset + 6], obs[self.offset + 5]);
    double time_left = obs[time.offset] * c.deadline_s;
    const float* trace = trace_offset_ >= 0 ? obs + trace_offset_ : nullptr;
    const bool jammer_known = trace && trace[0] > 0.5f;
    const Vec2 jammer = jammer_known ? Vec2(read2(trace + 1) * half) : Vec2::Zero();
    // Among buildings: path lengths to every device slot and home (the last target).
    const bool routed = buildings_offset_ >= 0;
    if (routed) route_from_origin(obs, goal, devices, half);
    Vec2 target = goal;
    int target_slot = -1;  // -1: home
    bool hold = false;
    double best_cost = std::numeric_limits<double>::infinity();
    for (int k = 0; k < devices.count; ++k) {
      const float* s = obs + devices.offset + k * devices.width;
      if (s[0] < 0.5f) break;
      if (s[3] < 0.5f) continue;  // no data left
      Vec2 dev = read2(s + 1) * half;
      if (routed) {
        // The nearest by path, which need not be the nearest slot; home from it by path too.
        const double to_dev = paths_[k].length;
        if (to_dev / vmax >= best_cost && !jammer_known) continue;
        const double detour_s = (to_dev + router_.path(dev, goal).length) / vmax;
        if (time_left < 1.15 * detour_s + 10.0 * c.step_s) continue;
      } else if (!can_afford(dev, goal, time_left, vmax, c.step_s)) {
        continue;
      }
      double fly_s = (routed ? paths_[k].length : dev.norm()) / vmax;
      double done_s = fly_s + s[6] * mean_bits / hover_rate_bps_;
      double cost = fly_s;
      if (jammer_known) {
        // The upload time lost if the jammer heads for the device now.
        double jammer_s = std::max(0.0, (jammer - dev).norm() - danger) / vj;
        // Weighted well above flight time: a detour is cheap at 20 m/s against 12 m/s
        // (weights 1-30 tried on validation seed 2000, docs/decisions.md).
        cost += 30.0 * std::max(0.0, done_s - jammer_s);
      }
      if (cost < best_cost) {
        best_cost = cost;
        target = dev;
        target_slot = k;
        hold = dev.norm() < 0.5 * vmax * c.step_s;  // above it: hover while it uploads
      }
      // Greedy: the nearest device it can afford (slots: nearest first; by path: all of them).
      if (!jammer_known && !routed) break;
    }
    Vec2 desired = hold ? Vec2::Zero() : seek(target, vmax, c.step_s);
    if (routed && !hold) {
      // Round a corner at full speed; only the last leg slows down to arrive.
      const Router::Path& p = target_slot >= 0 ? paths_[target_slot] : paths_.back();
      if (!p.direct && p.first_waypoint.norm() > 1e-6)
        desired = p.first_waypoint.normalized() * vmax;
    }
    if (jammer_known && jammer.norm() < danger && jammer.norm() > 1e-9)
      desired -= jammer.normalized() * vmax * (danger - jammer.norm()) / danger;
    desired = repel(obs, layout_, c, c.collector.sensing_radius_m, vmax, desired);
    const float* legal = legal_actions_offset_ >= 0 ? obs + legal_actions_offset_ : nullptr;
    actions[i] = nearest_action(set_, desired, heading, legal);
  }
}

void GreedyCollector::route_from_origin(const float* obs, const Vec2& goal,
                                        const ObservationBlock& devices, double half) {
  const double L = config_.size_m;
  // The polygons are reused row to row (their vertex capacity kept) while the count holds.
  size_t polygons = 0;
  circles_.clear();
  for (int k = 0; k < building_slots_; ++k) {
    const float* s = obs + buildings_offset_ + k * ObservationLayout::kBuildingWidth;
    if (s[0] < 0.5f) break;
    if (s[1] > 0.5f) {
      circles_.push_back(Circle{read2(s + 2) * L, s[10] * L});
      continue;
    }
    if (polygons_.size() <= polygons) polygons_.resize(polygons + 1);
    std::vector<Vec2>& vertices = polygons_[polygons++].vertices;
    vertices.clear();
    for (int j = 0; j < 4; ++j) {
      const Vec2 v = read2(s + 2 + 2 * j) * L;
      // Triangles (and fewer) leave the last slots at the origin, i.e. where the UAV is.
      if (j < 3 || v.squaredNorm() > 0) vertices.push_back(v);
    }
  }
  polygons_.resize(polygons);
  router_.set_obstacles(polygons_, circles_, config_.collector.radius_m + kRouteGap);
  targets_.clear();
  for (int k = 0; k < devices.count; ++k) {
    const float* s = obs + devices.offset + k * devices.width;
    targets_.push_back(s[0] > 0.5f ? Vec2(read2(s + 1) * half) : Vec2::Zero());
  }
  targets_.push_back(goal);
  router_.lengths_from(Vec2::Zero(), targets_, &paths_);
}

ChaseJammer::ChaseJammer(const ScenarioConfig& config, const ObservationLayout& layout,
                         Waiting waiting)
    : ScriptedPolicy(config, layout, config.jammer), waiting_(waiting) {
  for (const ObservationBlock& b : layout.blocks())
    if (b.name == "collector_record") record_offset_ = b.offset;
}

std::string ChaseJammer::name() const {
  switch (waiting_) {
    case Waiting::kGuard:
      return "guard";
    case Waiting::kIntercept:
      return "intercept";
    default:
      return "chase";
  }
}

void ChaseJammer::act(const float* observations, int count, int obs_dim, int32_t* actions) {
  const ScenarioConfig& c = config_;
  const double L = c.size_m, half = 0.5 * c.size_m, vmax = c.jammer.max_speed_mps;
  const ObservationBlock& self = layout_.block("self");
  const ObservationBlock& trace = layout_.block("collector_trace");
  const ObservationBlock& time = layout_.block("time");
  // Stand-off distance: close enough to dominate the link, far enough not to collide.
  const double standoff = c.collector.radius_m + c.jammer.radius_m + 25.0;
  for (int i = 0; i < count; ++i) {
    const float* obs = observations + static_cast<size_t>(i) * obs_dim;
    Vec2 goal(obs[self.offset] * L, 0.0);
    double heading = std::atan2(obs[self.offset + 6], obs[self.offset + 5]);
    double time_left = obs[time.offset] * c.jammer_flight_time_s;
    Vec2 target = goal;
    bool going_home =
        c.jammer_has_destination() && time_left < 1.2 * goal.norm() / vmax + 5.0 * c.step_s;
    if (!going_home) {
      // Not sensed: the device being served betrays where the collector is; failing that,
      // wait near the nearest device that still has data.
      const ObservationBlock& devices = layout_.block("devices");
      int fallback = -1;
      for (int k = 0; k < devices.count; ++k) {
        const float* s = obs + devices.offset + k * devices.width;
        if (s[0] < 0.5f) break;
        if (s[4] > 0.5f) {
          fallback = k;
          break;
        }
        if (fallback < 0 && s[3] > 0.5f) fallback = k;
      }
      if (fallback >= 0) target = read2(obs + devices.offset + fallback * devices.width + 1) * half;
      const bool serving =
          fallback >= 0 && obs[devices.offset + fallback * devices.width + 4] > 0.5f;
      // A record older than this says little about where the collector is now: guard instead.
      constexpr double kFreshRecordS = 15.0;
      const bool fresh = record_offset_ >= 0 && obs[record_offset_] > 0.5f &&
                         obs[record_offset_ + 5] * c.deadline_s < kFreshRecordS;
      if (waiting_ == Waiting::kIntercept && !serving && fresh) {
        // Intercept: where the collector is now by its record, then the device with data
        // left nearest to that point (what a collector flying to the nearest device picks).
        const float* r = obs + record_offset_;
        const double age_s = std::min<double>(r[5] * c.deadline_s, 10.0);
        const Vec2 collector = read2(r + 1) * half + read2(r + 3) * kSpeedScale * age_s;
        double best = std::numeric_limits<double>::infinity();
        for (int k = 0; k < devices.count; ++k) {
          const float* s = obs + devices.offset + k * devices.width;
          if (s[0] < 0.5f) break;
          if (s[3] < 0.5f) continue;
          const Vec2 device = read2(s + 1) * half;
          const double d = (device - collector).norm();
          if (d < best) best = d, target = device;
        }
      } else if (waiting_ != Waiting::kNearest && !serving) {
        // Guard: the centre of the devices with data left, the point that threatens most of
        // what the collector has still to collect.
        Vec2 sum = Vec2::Zero();
        int active = 0;
        for (int k = 0; k < devices.count; ++k) {
          const float* s = obs + devices.offset + k * devices.width;
          if (s[0] < 0.5f) break;
          if (s[3] > 0.5f) sum += read2(s + 1) * half, ++active;
        }
        if (active > 0) target = sum / active;
      }
      for (int k = 0; k < trace.count; ++k) {
        const float* s = obs + trace.offset + k * trace.width;
        if (s[0] < 0.5f) continue;
        Vec2 collector = read2(s + 1) * half;
        Vec2 vel = read2(s + 3) * kSpeedScale;
        Vec2 predicted = collector + vel * c.step_s * (k + 1);
        double d = predicted.norm();
        target = d > 1e-9 ? Vec2(predicted - predicted / d * standoff) : Vec2::Zero();
        break;
      }
    }
    Vec2 desired = seek(target, vmax, c.step_s);
    desired = repel(obs, layout_, c, c.jammer.sensing_radius_m, vmax, desired);
    const float* legal = legal_actions_offset_ >= 0 ? obs + legal_actions_offset_ : nullptr;
    actions[i] = nearest_action(set_, desired, heading, legal);
  }
}

const std::vector<ScriptedPolicyEntry>& scripted_policies() {
  using Layout = ObservationLayout;
  static const std::vector<ScriptedPolicyEntry> entries = {
      {"greedy", true, false, "nearest feasible device next, then home (legal-action flags if any)",
       [](Role, const ScenarioConfig& c, const Layout& l, uint64_t) -> std::unique_ptr<Policy> {
         return std::make_unique<GreedyCollector>(c, l, /*evade=*/false);
       }},
      {"evade", true, false, "greedy that plans around the sensed jammer and outruns it",
       [](Role, const ScenarioConfig& c, const Layout& l, uint64_t) -> std::unique_ptr<Policy> {
         return std::make_unique<GreedyCollector>(c, l, /*evade=*/true);
       }},
      {"planner", true, false, "deadline-aware orienteering tour (players/planner.h)",
       [](Role, const ScenarioConfig& c, const Layout& l, uint64_t) -> std::unique_ptr<Policy> {
         return std::make_unique<PlannerCollector>(c, l);
       }},
      {"chase", false, true,
       "flies to the collector (last sensed), else to the device being served",
       [](Role, const ScenarioConfig& c, const Layout& l, uint64_t) -> std::unique_ptr<Policy> {
         return std::make_unique<ChaseJammer>(c, l);
       }},
      {"guard", false, true, "chase, waiting at the centre of the devices with data left",
       [](Role, const ScenarioConfig& c, const Layout& l, uint64_t) -> std::unique_ptr<Policy> {
         return std::make_unique<ChaseJammer>(c, l, ChaseJammer::Waiting::kGuard);
       }},
      {"intercept", false, true, "guard, waiting by the device the collector will serve next",
       [](Role, const ScenarioConfig& c, const Layout& l, uint64_t) -> std::unique_ptr<Policy> {
         return std::make_unique<ChaseJammer>(c, l, ChaseJammer::Waiting::kIntercept);
       }},
      {"random", true, true, "uniform random actions",
       [](Role r, const ScenarioConfig& c, const Layout&,
          uint64_t seed) -> std::unique_ptr<Policy> {
         const KinematicsConfig& k = r == Role::kCollector ? c.collector : c.jammer;
         return std::make_unique<RandomPolicy>(VelocitySet(k, c.step_s).size(), seed);
       }},
      {"hover", true, true, "action 0 (hover; the slowest straight flight for fixed-wing)",
       [](Role, const ScenarioConfig&, const Layout&, uint64_t) -> std::unique_ptr<Policy> {
         return std::make_unique<HoverPolicy>();
       }},
  };
  return entries;
}

std::string scripted_names(Role role) {
  std::string out;
  for (const ScriptedPolicyEntry& e : scripted_policies())
    if (role == Role::kCollector ? e.collector : e.jammer)
      out += (out.empty() ? "" : ", ") + std::string(e.name);
  return out;
}

bool is_scripted_name(const std::string& name) {
  for (const ScriptedPolicyEntry& e : scripted_policies())
    if (name == e.name) return true;
  return false;
}

std::unique_ptr<Policy> make_scripted_policy(const std::string& name, Role role,
                                             const ScenarioConfig& config,
                                             const ObservationLayout& layout, uint64_t seed) {
  for (const ScriptedPolicyEntry& e : scripted_policies())
    if (name == e.name && (role == Role::kCollector ? e.collector : e.jammer))
      return e.make(role, config, layout, seed);
  return nullptr;
}

}  // namespace uavarena

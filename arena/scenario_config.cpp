#include "arena/scenario_config.h"

#include <cmath>
#include <sstream>

namespace uavarena {
namespace {

KeyRegistry<ScenarioConfig> make_keys() {
  KeyRegistry<ScenarioConfig> r;
  UAVARENA_CONFIG_KEY(r, "scenario.name", name, "", "the preset: " + scenario_preset_names());
  UAVARENA_CONFIG_KEY(r, "world.size_m", size_m, "m", "side of the square area");
  UAVARENA_CONFIG_KEY(r, "world.altitude_m", altitude_m, "m", "flight altitude of every UAV");
  UAVARENA_CONFIG_KEY(r, "world.step_s", step_s, "s", "duration of one step");
  UAVARENA_CONFIG_KEY(r, "world.deadline_s", deadline_s, "s",
                      "mission deadline (episode truncation)");
  UAVARENA_CONFIG_KEY(r, "world.departure_size_m", departure_size_m, "m",
                      "side of the departure square at the (0,0) corner");
  UAVARENA_CONFIG_KEY(r, "world.landing_size_m", landing_size_m, "m",
                      "side of the landing square at the (size,size) corner");
  UAVARENA_CONFIG_KEY(r, "world.arrival_radius_m", arrival_radius_m, "m",
                      "arrived when this close to the destination");

  UAVARENA_CONFIG_KEY(r, "collector.count", collector_count, "", "number of collectors (swarm: K)");
#define UAVARENA_KINEMATICS_KEYS(prefix, member)                                                 \
  UAVARENA_CONFIG_KEY(r, prefix ".airframe", member.airframe, "", "rotary (holonomic) | fixed"); \
  UAVARENA_CONFIG_KEY(r, prefix ".radius_m", member.radius_m, "m", "body radius");               \
  UAVARENA_CONFIG_KEY(r, prefix ".max_speed_mps", member.max_speed_mps, "m/s", "maximum speed"); \
  UAVARENA_CONFIG_KEY(r, prefix ".min_speed_mps", member.min_speed_mps, "m/s",                   \
                      "minimum speed (fixed-wing only)");                                        \
  UAVARENA_CONFIG_KEY(r, prefix ".speed_count", member.speed_count, "",                          \
                      "speeds in the velocity set");                                             \
  UAVARENA_CONFIG_KEY(r, prefix ".heading_count", member.heading_count, "",                      \
                      "headings in the velocity set");                                           \
  UAVARENA_CONFIG_KEY(r, prefix ".max_turn_rate_dps", member.max_turn_rate_dps, "deg/s",         \
                      "fixed-wing turn-rate limit");                                             \
  UAVARENA_CONFIG_KEY(r, prefix ".max_accel_mps2", member.max_accel_mps2, "m/s^2",               \
                      "acceleration limit, 0 = none");                                           \
  UAVARENA_CONFIG_KEY(r, prefix ".sensing_radius_m", member.sensing_radius_m, "m",               \
                      "UAVs closer than this are sensed")
  UAVARENA_KINEMATICS_KEYS("collector", collector);

  UAVARENA_CONFIG_KEY(r, "traffic.count", traffic_count, "", "number of T2 UAVs");
  UAVARENA_CONFIG_KEY(r, "traffic.radius_m", traffic_radius_m, "m", "T2 body radius");
  UAVARENA_CONFIG_KEY(r, "traffic.min_speed_mps", traffic_min_speed_mps, "m/s",
                      "lowest T2 preferred speed");
  UAVARENA_CONFIG_KEY(r, "traffic.max_speed_mps", traffic_max_speed_mps, "m/s",
                      "highest T2 preferred speed");
  UAVARENA_CONFIG_KEY(r, "traffic.neighbor_dist_m", traffic_neighbor_dist_m, "m",
                      "ORCA neighbour distance");
  UAVARENA_CONFIG_KEY(r, "traffic.max_neighbors", traffic_max_neighbors, "", "ORCA max neighbours");
  UAVARENA_CONFIG_KEY(r, "traffic.time_horizon_s", traffic_time_horizon_s, "s",
                      "ORCA time horizon");
  UAVARENA_CONFIG_KEY(r, "traffic.time_horizon_obst_s", traffic_time_horizon_obst_s, "s",
                      "ORCA obstacle time horizon");
  UAVARENA_CONFIG_KEY(r, "traffic.start_clearance_m", traffic_start_clearance_m, "m",
                      "T2 UAVs start at least this far from every collector");

  UAVARENA_CONFIG_KEY(r, "iot.count", iot_count, "", "number of IoT devices");
  UAVARENA_CONFIG_KEY(r, "iot.min_data_bits", iot_min_data_bits, "bit", "least data per device");
  UAVARENA_CONFIG_KEY(r, "iot.max_data_bits", iot_max_data_bits, "bit", "most data per device");
  UAVARENA_CONFIG_KEY(r, "iot.tx_power_dbm", iot_tx_power_dbm, "dBm", "device transmit power");
  UAVARENA_CONFIG_KEY(r, "iot.edge_margin_m", iot_edge_margin_m, "m",
                      "devices lie at least this far inside the area");

  UAVARENA_CONFIG_KEY(r, "channel.carrier_hz", carrier_hz, "Hz", "carrier frequency");
  UAVARENA_CONFIG_KEY(r, "channel.bandwidth_hz", bandwidth_hz, "Hz", "bandwidth B");
  UAVARENA_CONFIG_KEY(r, "channel.noise_psd_dbm_per_hz", noise_psd_dbm_per_hz, "dBm/Hz",
                      "thermal noise density");
  UAVARENA_CONFIG_KEY(r, "channel.noise_figure_db", noise_figure_db, "dB", "receiver noise figure");
  UAVARENA_CONFIG_KEY(r, "channel.sinr_threshold_db", sinr_threshold_db, "dB",
                      "below this SINR the rate is 0");
  UAVARENA_CONFIG_KEY(r, "channel.los_a", los_a, "", "LoS sigmoid parameter a (urban 9.61)");
  UAVARENA_CONFIG_KEY(r, "channel.los_b", los_b, "", "LoS sigmoid parameter b (urban 0.16)");
  UAVARENA_CONFIG_KEY(r, "channel.los_excess_db", los_excess_db, "dB", "excess loss in LoS");
  UAVARENA_CONFIG_KEY(r, "channel.nlos_excess_db", nlos_excess_db, "dB", "excess loss in NLoS");
  UAVARENA_CONFIG_KEY(r, "channel.rayleigh_fading", rayleigh_fading, "",
                      "multiply received power by an exponential(1) gain per link and step");

  UAVARENA_CONFIG_KEY(r, "jammer.enabled", jammer_enabled, "",
                      "a mobile jammer attacks the links (the jammer preset sets it)");
  UAVARENA_KINEMATICS_KEYS("jammer", jammer);
#undef UAVARENA_KINEMATICS_KEYS
  UAVARENA_CONFIG_KEY(r, "jammer.tx_power_dbm", jammer_tx_power_dbm, "dBm",
                      "jammer transmit power");
  UAVARENA_CONFIG_KEY(r, "jammer.flight_time_s", jammer_flight_time_s, "s",
                      "jammer's flight-time budget (its deadline)");
  UAVARENA_CONFIG_KEY(r, "jammer.start_min_distance_m", jammer_start_min_distance_m, "m",
                      "jammer starts at least this far from the departure corner");
  UAVARENA_CONFIG_KEY(r, "jammer.destination", jammer_destination, "",
                      "random (drawn per episode; arrival ends its flight) | none (flies until "
                      "flight_time_s)");

  UAVARENA_CONFIG_KEY(r, "obstacles.polygons", obstacles_polygons, "m",
                      "buildings: 'x1 y1 x2 y2 ...; ...' convex, counterclockwise");
  UAVARENA_CONFIG_KEY(r, "obstacles.nofly_circles", nofly_circles, "m",
                      "no-fly zones: 'cx cy r; ...'");
  UAVARENA_CONFIG_KEY(r, "obstacles.random_buildings", random_buildings, "",
                      "rectangular buildings drawn anew each episode, beside the fixed ones");
  UAVARENA_CONFIG_KEY(r, "obstacles.building_min_m", building_min_m, "m",
                      "random buildings: shortest side");
  UAVARENA_CONFIG_KEY(r, "obstacles.building_max_m", building_max_m, "m",
                      "random buildings: longest side");
  UAVARENA_CONFIG_KEY(r, "obstacles.building_spacing_m", building_spacing_m, "m",
                      "random buildings: least gap to each other, the fixed obstacles, the "
                      "devices and the departure and landing squares");

  UAVARENA_CONFIG_KEY(r, "obs.max_uavs", obs_max_uavs, "", "K nearest sensed UAVs in a state");
  UAVARENA_CONFIG_KEY(r, "obs.max_devices", obs_max_devices, "",
                      "device slots in a collector state");
  UAVARENA_CONFIG_KEY(r, "obs.jammer_history", obs_jammer_history, "",
                      "tau: jammer's last tau positions in the collector state (0 = naive)");
  UAVARENA_CONFIG_KEY(r, "obs.max_peers", obs_max_peers, "",
                      "nearby collectors' full vectors in a collector state (swarm)");
  UAVARENA_CONFIG_KEY(r, "obs.max_buildings", obs_max_buildings, "",
                      "the nearest buildings and no-fly zones, whole, in a collector state "
                      "(polygons of at most 4 vertices)");
  UAVARENA_CONFIG_KEY(r, "obs.jammer_history_of_collector", jammer_obs_history, "",
                      "tau: collector's last tau observable vectors in the jammer state");
  UAVARENA_CONFIG_KEY(
      r, "obs.device_order", obs_device_order, "",
      "device slots: active_first (devices with data left, nearest first) | nearest");
  UAVARENA_CONFIG_KEY(r, "obs.boundary", obs_boundary, "",
                      "the area boundary's nearest point competes for the obstacle slots");
  UAVARENA_CONFIG_KEY(r, "obs.action_mask", obs_action_mask, "",
                      "legal-action flags in the collector state: none | geometry | traffic");
  UAVARENA_CONFIG_KEY(r, "obs.action_mask_clearance_m", obs_action_mask_clearance_m, "m",
                      "traffic mask: a move is illegal if it comes this close to a sensed UAV");
  UAVARENA_CONFIG_KEY(r, "obs.action_mask_horizon_s", obs_action_mask_horizon_s, "s",
                      "collector traffic flags: a move must stay clear of the sensed UAVs this "
                      "long, each holding its velocity (0: one step)");
  UAVARENA_CONFIG_KEY(r, "obs.jammer_action_mask", obs_jammer_action_mask, "",
                      "legal-action flags in the jammer state: none | geometry | traffic (jammer "
                      "scenario)");
  UAVARENA_CONFIG_KEY(
      r, "obs.jammer_action_mask_horizon_s", obs_jammer_action_mask_horizon_s, "s",
      "jammer traffic flags: a move must stay clear of the sensed UAVs this long, each "
      "holding its velocity (0: one step)");
  UAVARENA_CONFIG_KEY(
      r, "obs.jammer_record", obs_jammer_record, "",
      "jammer state: last sensed collector position, its age, and the served device");

  UAVARENA_CONFIG_KEY(r, "reward.data", reward.data, "",
                      "x fraction of its group's bits collected this step");
  UAVARENA_CONFIG_KEY(r, "reward.proximity", reward.proximity, "",
                      "x (safety - d)/safety per step, nearest UAV inside the safety distance");
  UAVARENA_CONFIG_KEY(r, "reward.safety_distance_m", reward.safety_distance_m, "m",
                      "safety distance (surface to surface)");
  UAVARENA_CONFIG_KEY(r, "reward.collision", reward.collision, "", "penalty on a UAV collision");
  UAVARENA_CONFIG_KEY(r, "reward.obstacle", reward.obstacle, "",
                      "penalty on entering an obstacle or no-fly zone or leaving the area");
  UAVARENA_CONFIG_KEY(r, "reward.deadline", reward.deadline, "", "penalty per infeasible step");
  UAVARENA_CONFIG_KEY(r, "reward.deadline_margin", reward.deadline_margin, "",
                      "infeasible when time left < margin x time to fly home at max speed");
  UAVARENA_CONFIG_KEY(r, "reward.missed_deadline", reward.missed_deadline, "",
                      "penalty when the deadline passes before arrival");
  UAVARENA_CONFIG_KEY(r, "reward.arrival", reward.arrival, "", "bonus on arrival");
  UAVARENA_CONFIG_KEY(r, "reward.step", reward.step, "", "penalty per step");
  UAVARENA_CONFIG_KEY(r, "reward.jammer_distance", reward.jammer_distance, "",
                      "x (range - d)/range per step, inside the jammer range");
  UAVARENA_CONFIG_KEY(r, "reward.jammer_range_m", reward.jammer_range_m, "m",
                      "jammer distance range");
  UAVARENA_CONFIG_KEY(r, "reward.data_on_success", reward.data_on_success, "",
                      "take a collector's data reward back when its flight ends without arrival");
  UAVARENA_CONFIG_KEY(r, "reward.peer_distance", reward.peer_distance, "",
                      "x (range - d)/range per step, nearest other collector");
  UAVARENA_CONFIG_KEY(r, "reward.peer_range_m", reward.peer_range_m, "m", "peer distance range");
  UAVARENA_CONFIG_KEY(
      r, "reward.shaping", reward.shaping, "",
      "x (gamma Phi(s') - Phi(s)), Phi = -distance to nearest active device (or goal)/size");
  UAVARENA_CONFIG_KEY(r, "reward.shaping_gamma", reward.shaping_gamma, "",
                      "gamma of the shaping term; set it to d3qn.gamma for policy invariance");

  UAVARENA_CONFIG_KEY(r, "jammer_reward.mode", jammer_reward.mode, "",
                      "paper (SINR-loss proxy) | game (minus the collectors' mission score)");
  UAVARENA_CONFIG_KEY(r, "jammer_reward.score", jammer_reward.score, "",
                      "game mode: x minus the mission score, paid as data is collected");
  UAVARENA_CONFIG_KEY(r, "jammer_reward.sinr", jammer_reward.sinr, "",
                      "paper mode: x SINR loss caused at the collector (dB)/20, capped at 1");
  UAVARENA_CONFIG_KEY(r, "jammer_reward.distance", jammer_reward.distance, "",
                      "paper mode: x -(distance to collector)/world size per step");
  UAVARENA_CONFIG_KEY(r, "jammer_reward.collision", jammer_reward.collision, "",
                      "penalty on collision");
  UAVARENA_CONFIG_KEY(r, "jammer_reward.obstacle", jammer_reward.obstacle, "",
                      "penalty on obstacle / no-fly zone / leaving the area");
  UAVARENA_CONFIG_KEY(r, "jammer_reward.missed_deadline", jammer_reward.missed_deadline, "",
                      "paper mode: penalty when its flight time runs out before arrival");
  UAVARENA_CONFIG_KEY(r, "jammer_reward.arrival", jammer_reward.arrival, "",
                      "paper mode: bonus on arrival");
  UAVARENA_CONFIG_KEY(r, "jammer_reward.step", jammer_reward.step, "",
                      "paper mode: penalty per step");
  return r;
}

std::vector<double> parse_numbers(const std::string& group, std::string* error) {
  std::istringstream in(group);
  std::vector<double> out;
  std::string token;
  while (in >> token) {
    char* end = nullptr;
    double v = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size() || !std::isfinite(v)) {
      if (error) *error = "'" + token + "' is not a finite number";
      return {};
    }
    out.push_back(v);
  }
  return out;
}

template <typename Fn>
void for_each_group(const std::string& text, Fn fn) {
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(';', start);
    if (end == std::string::npos) end = text.size();
    std::string group = text.substr(start, end - start);
    if (group.find_first_not_of(" \t") != std::string::npos) fn(group);
    start = end + 1;
  }
}

}  // namespace

const KeyRegistry<ScenarioConfig>& scenario_keys() {
  static const KeyRegistry<ScenarioConfig> keys = make_keys();
  return keys;
}

const std::vector<ScenarioPreset>& scenario_presets() {
  static const std::vector<ScenarioPreset> presets = {
      {"single", "one collector among T2 traffic (the paper's single scenario)",
       [](ScenarioConfig&) {}},
      {"swarm", "K collectors, devices in K-means groups (the paper's swarm scenario)",
       [](ScenarioConfig& c) {
         c.collector_count = 2;
         c.obs_max_peers = 3;
       }},
      // The game the league scores (docs/decisions.md, "The jammer plays the game"): both
      // players' flags, the jammer's record of the collector, its payoff-aligned reward, no
      // destination of its own.
      {"jammer", "one collector against a mobile jammer: the game the league scores",
       [](ScenarioConfig& c) {
         c.jammer_enabled = true;
         c.obs_jammer_history = 4;
         c.obs_action_mask = "traffic";
         c.obs_jammer_action_mask = "traffic";
         c.obs_jammer_record = true;
         c.jammer_reward.mode = "game";
         c.jammer_destination = "none";
       }},
  };
  return presets;
}

std::string scenario_preset_names() {
  std::string out;
  for (const ScenarioPreset& p : scenario_presets())
    out += (out.empty() ? "" : ", ") + std::string(p.name);
  return out;
}

std::optional<ScenarioConfig> scenario_preset(const std::string& name) {
  for (const ScenarioPreset& p : scenario_presets()) {
    if (name != p.name) continue;
    ScenarioConfig c;
    c.name = name;
    p.apply(c);
    return c;
  }
  return std::nullopt;
}

std::vector<Polygon> parse_polygons(const std::string& text, std::string* error) {
  std::vector<Polygon> out;
  std::string err;
  for_each_group(text, [&](const std::string& group) {
    if (!err.empty()) return;
    std::vector<double> v = parse_numbers(group, &err);
    if (!err.empty()) return;
    if (v.size() < 6 || v.size() % 2 != 0) {
      err = "a polygon needs at least 3 vertices as x y pairs";
      return;
    }
    Polygon p;
    for (size_t i = 0; i < v.size(); i += 2) p.vertices.emplace_back(v[i], v[i + 1]);
    double area2 = 0;
    size_t n = p.vertices.size();
    for (size_t i = 0; i < n; ++i) area2 += cross(p.vertices[i], p.vertices[(i + 1) % n]);
    if (area2 <= 0) {
      err = "polygon vertices must be counterclockwise";
      return;
    }
    // Convex: every vertex on the left of (or on) every edge. Checking only consecutive
    // turns would accept self-intersecting polygons such as a pentagram, whose turns all go
    // left; the collision and observation code assume a convex polygon.
    for (size_t i = 0; i < n; ++i) {
      const Vec2& a = p.vertices[i];
      const Vec2& b = p.vertices[(i + 1) % n];
      if (a == b) {
        err = "polygon has a repeated vertex (zero-length edge)";
        return;
      }
      for (size_t j = 0; j < n; ++j) {
        if (cross(b - a, p.vertices[j] - a) < 0) {
          err = "polygon must be convex";
          return;
        }
      }
    }
    out.push_back(std::move(p));
  });
  if (error) *error = err;
  return err.empty() ? out : std::vector<Polygon>{};
}

std::vector<Circle> parse_circles(const std::string& text, std::string* error) {
  std::vector<Circle> out;
  std::string err;
  for_each_group(text, [&](const std::string& group) {
    if (!err.empty()) return;
    std::vector<double> v = parse_numbers(group, &err);
    if (!err.empty()) return;
    if (v.size() != 3) {
      err = "a circle is 'cx cy r'";
      return;
    }
    if (v[2] <= 0) {
      err = "circle radius must be positive";
      return;
    }
    out.push_back({Vec2(v[0], v[1]), v[2]});
  });
  if (error) *error = err;
  return err.empty() ? out : std::vector<Circle>{};
}

namespace {

std::optional<std::string> check(bool ok, const std::string& key, const std::string& what) {
  if (ok) return std::nullopt;
  return config_key_error(key, what);
}

std::optional<std::string> validate_kinematics(const KinematicsConfig& k, const std::string& who) {
  std::optional<std::string> e;
  if ((e = check(k.airframe == "rotary" || k.airframe == "fixed", who + ".airframe",
                 "must be rotary or fixed")))
    return e;
  if ((e = check(k.radius_m > 0, who + ".radius_m", "must be positive"))) return e;
  if ((e = check(k.max_speed_mps > 0, who + ".max_speed_mps", "must be positive"))) return e;
  if ((e = check(k.speed_count >= 1 && k.speed_count <= 64, who + ".speed_count",
                 "must be in 1..64")))
    return e;
  if ((e = check(k.heading_count >= 1 && k.heading_count <= 360, who + ".heading_count",
                 "must be in 1..360")))
    return e;
  if ((e = check(k.max_accel_mps2 >= 0, who + ".max_accel_mps2", "must be >= 0 (0 = none)")))
    return e;
  if ((e = check(k.sensing_radius_m > 0, who + ".sensing_radius_m", "must be positive"))) return e;
  if (k.airframe == "fixed") {
    if ((e = check(k.min_speed_mps > 0 && k.min_speed_mps <= k.max_speed_mps,
                   who + ".min_speed_mps", "fixed-wing needs 0 < min speed <= max speed")))
      return e;
    if ((e = check(k.max_turn_rate_dps > 0 && k.max_turn_rate_dps <= 180,
                   who + ".max_turn_rate_dps", "must be in (0, 180]")))
      return e;
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> validate(const ScenarioConfig& c) {
  std::optional<std::string> e;
  // Every value must parse back through its key. The parser rejects NaN and infinities, but
  // they can reach a config without it (code, the reward-weight tuner), and most checks below
  // (x > 0, x <= limit) let an infinity through and several fields have no check at all.
  ScenarioConfig scratch = c;
  for (const auto& key : scenario_keys().keys()) {
    std::string text = key.get(c);
    if (auto err = key.set(scratch, text))
      return "config key '" + key.name + "': " + *err + " (got '" + text + "')";
  }
  if ((e = check(scenario_preset(c.name).has_value(), "scenario.name",
                 "unknown scenario '" + c.name + "' (" + scenario_preset_names() + ")")))
    return e;
  // The upper bound keeps the spatial grids of traffic and devices to a sane size (1e12 m
  // ended in a failed allocation).
  if ((e = check(c.size_m > 0 && c.size_m <= 100000, "world.size_m", "must be in (0, 100000]")))
    return e;
  if ((e = check(c.altitude_m > 0, "world.altitude_m", "must be positive"))) return e;
  if ((e = check(c.step_s > 0, "world.step_s", "must be positive"))) return e;
  if ((e = check(c.deadline_s >= c.step_s, "world.deadline_s", "must be at least one step")))
    return e;
  if ((e = check(c.deadline_s / c.step_s <= 1e6, "world.deadline_s", "more than 1e6 steps")))
    return e;
  if ((e = check(c.departure_size_m > 0 && c.departure_size_m <= c.size_m, "world.departure_size_m",
                 "departure area must lie inside the world")))
    return e;
  if ((e = check(c.landing_size_m > 0 && c.landing_size_m <= c.size_m, "world.landing_size_m",
                 "landing area must lie inside the world")))
    return e;
  if ((e = check(c.arrival_radius_m > 0, "world.arrival_radius_m", "must be positive"))) return e;
  if ((e = check(c.collector_count >= 1 && c.collector_count <= 16, "collector.count",
                 "must be in 1..16")))
    return e;
  if ((e = check(c.name == "swarm" || c.collector_count == 1, "collector.count",
                 "scenario '" + c.name + "' has exactly one collector (use scenario.name=swarm)")))
    return e;
  if ((e = check(!c.jammer_enabled || c.collector_count == 1, "jammer.enabled",
                 "the jammer plays against one collector (collector.count is " +
                     std::to_string(c.collector_count) + ")")))
    return e;
  if ((e = validate_kinematics(c.collector, "collector"))) return e;
  // Collectors start and land at least one radius inside their squares.
  if ((e = check(c.departure_size_m >= 2 * c.collector.radius_m, "world.departure_size_m",
                 "departure area must be at least one collector across (2 x collector.radius_m)")))
    return e;
  if ((e = check(c.landing_size_m >= 2 * c.collector.radius_m, "world.landing_size_m",
                 "landing area must be at least one collector across (2 x collector.radius_m)")))
    return e;
  if ((e = check(c.traffic_count >= 0 && c.traffic_count <= 10000, "traffic.count",
                 "must be in 0..10000")))
    return e;
  if ((e = check(c.traffic_radius_m > 0, "traffic.radius_m", "must be positive"))) return e;
  if ((e = check(c.traffic_min_speed_mps > 0, "traffic.min_speed_mps", "must be positive")))
    return e;
  if ((e = check(c.traffic_max_speed_mps >= c.traffic_min_speed_mps, "traffic.max_speed_mps",
                 "must be >= traffic.min_speed_mps")))
    return e;
  if ((e = check(c.traffic_neighbor_dist_m > 0, "traffic.neighbor_dist_m", "must be positive")))
    return e;
  if ((e = check(c.traffic_max_neighbors >= 0, "traffic.max_neighbors", "must be >= 0"))) return e;
  if ((e = check(c.traffic_time_horizon_s > 0, "traffic.time_horizon_s", "must be positive")))
    return e;
  if ((e = check(c.traffic_time_horizon_obst_s > 0, "traffic.time_horizon_obst_s",
                 "must be positive")))
    return e;
  if ((e = check(c.traffic_start_clearance_m >= 0, "traffic.start_clearance_m", "must be >= 0")))
    return e;
  if ((e = check(c.iot_count >= 0 && c.iot_count <= c.obs_max_devices, "iot.count",
                 "must be in 0..obs.max_devices (" + std::to_string(c.obs_max_devices) + ")")))
    return e;
  if ((e = check(c.iot_min_data_bits > 0, "iot.min_data_bits", "must be positive"))) return e;
  if ((e = check(c.iot_max_data_bits >= c.iot_min_data_bits, "iot.max_data_bits",
                 "must be >= iot.min_data_bits")))
    return e;
  if ((e = check(c.iot_edge_margin_m >= 0 && 2 * c.iot_edge_margin_m < c.size_m,
                 "iot.edge_margin_m", "must be in [0, world.size_m / 2)")))
    return e;
  if ((e = check(c.carrier_hz > 0, "channel.carrier_hz", "must be positive"))) return e;
  if ((e = check(c.bandwidth_hz > 0, "channel.bandwidth_hz", "must be positive"))) return e;
  if ((e = check(c.los_a > 0, "channel.los_a", "must be positive"))) return e;
  if ((e = check(c.los_b > 0, "channel.los_b", "must be positive"))) return e;
  if ((e = validate_kinematics(c.jammer, "jammer"))) return e;
  if ((e = check(c.jammer_flight_time_s > 0, "jammer.flight_time_s", "must be positive"))) return e;
  if ((e = check(
           c.jammer_start_min_distance_m >= 0 && c.jammer_start_min_distance_m < c.size_m * 1.4,
           "jammer.start_min_distance_m", "must be in [0, world diagonal)")))
    return e;
  if ((e = check(c.obs_max_uavs >= 0 && c.obs_max_uavs <= 64, "obs.max_uavs", "must be in 0..64")))
    return e;
  if ((e = check(c.obs_max_devices >= 1 && c.obs_max_devices <= 256, "obs.max_devices",
                 "must be in 1..256")))
    return e;
  if ((e = check(c.obs_jammer_history >= 0 && c.obs_jammer_history <= 64, "obs.jammer_history",
                 "must be in 0..64")))
    return e;
  if ((e = check(c.obs_max_peers >= 0 && c.obs_max_peers <= 15, "obs.max_peers",
                 "must be in 0..15")))
    return e;
  if ((e = check(c.jammer_obs_history >= 1 && c.jammer_obs_history <= 64,
                 "obs.jammer_history_of_collector", "must be in 1..64")))
    return e;
  if ((e = check(c.obs_device_order == "active_first" || c.obs_device_order == "nearest",
                 "obs.device_order", "must be active_first or nearest")))
    return e;
  if ((e = check(c.obs_action_mask == "none" || c.obs_action_mask == "geometry" ||
                     c.obs_action_mask == "traffic",
                 "obs.action_mask", "must be none, geometry or traffic")))
    return e;
  if ((e = check(c.obs_jammer_action_mask == "none" || c.obs_jammer_action_mask == "geometry" ||
                     c.obs_jammer_action_mask == "traffic",
                 "obs.jammer_action_mask", "must be none, geometry or traffic")))
    return e;
  if ((e = check(c.jammer_destination == "random" || c.jammer_destination == "none",
                 "jammer.destination", "must be random or none")))
    return e;
  if ((e = check(c.jammer_reward.mode == "paper" || c.jammer_reward.mode == "game",
                 "jammer_reward.mode",
                 "unknown mode '" + c.jammer_reward.mode + "' (paper or game)")))
    return e;
  if ((e = check(c.obs_action_mask_clearance_m >= 0, "obs.action_mask_clearance_m",
                 "must be >= 0")))
    return e;
  if ((e = check(c.obs_action_mask_horizon_s >= 0 && c.obs_action_mask_horizon_s <= 60,
                 "obs.action_mask_horizon_s", "must be in 0..60")))
    return e;
  if ((e = check(
           c.obs_jammer_action_mask_horizon_s >= 0 && c.obs_jammer_action_mask_horizon_s <= 60,
           "obs.jammer_action_mask_horizon_s", "must be in 0..60")))
    return e;
  if ((e = check(c.reward.safety_distance_m > 0, "reward.safety_distance_m", "must be positive")))
    return e;
  if ((e = check(c.reward.deadline_margin > 0, "reward.deadline_margin", "must be positive")))
    return e;
  if ((e = check(c.reward.jammer_range_m > 0, "reward.jammer_range_m", "must be positive")))
    return e;
  if ((e = check(c.reward.peer_range_m > 0, "reward.peer_range_m", "must be positive"))) return e;
  if ((e = check(c.reward.shaping_gamma > 0 && c.reward.shaping_gamma <= 1, "reward.shaping_gamma",
                 "must be in (0, 1]")))
    return e;
  std::string err;
  std::vector<Polygon> polygons = parse_polygons(c.obstacles_polygons, &err);
  if ((e = check(err.empty(), "obstacles.polygons", err))) return e;
  std::vector<Circle> circles = parse_circles(c.nofly_circles, &err);
  if ((e = check(err.empty(), "obstacles.nofly_circles", err))) return e;
  if ((e = check(c.random_buildings >= 0 && c.random_buildings <= 64, "obstacles.random_buildings",
                 "must be in 0..64")))
    return e;
  if ((e = check(c.building_min_m > 0 && c.building_min_m <= c.building_max_m,
                 "obstacles.building_min_m", "must be positive and at most building_max_m")))
    return e;
  if ((e = check(c.building_max_m < 0.5 * c.size_m, "obstacles.building_max_m",
                 "must be less than half of world.size_m")))
    return e;
  if ((e = check(c.building_spacing_m >= 0, "obstacles.building_spacing_m", "must be >= 0")))
    return e;
  if ((e = check(c.obs_max_buildings >= 0 && c.obs_max_buildings <= 64, "obs.max_buildings",
                 "must be in 0..64")))
    return e;
  for (const Polygon& p : polygons)
    if ((e = check(c.obs_max_buildings == 0 || p.vertices.size() <= 4, "obs.max_buildings",
                   "the buildings block holds polygons of at most 4 vertices; "
                   "obstacles.polygons has one of " +
                       std::to_string(p.vertices.size()))))
      return e;
  return std::nullopt;
}

}  // namespace uavarena

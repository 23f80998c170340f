// The immutable description of a scenario: every parameter of the world, with SI units in
// the names where they could be ambiguous. A World is built from a validated config and never
// changes it (as MuJoCo's mjModel is apart from mjData). Every field is a config key
// ("section.key"), listed with unit and meaning by scenario_keys() and in docs/model.md.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "arena/geometry.h"
#include "core/config_keys.h"

namespace uavarena {

enum class Airframe { kRotaryWing, kFixedWing };

// Limits and velocity-set shape of one kind of UAV (collector or jammer).
struct KinematicsConfig {
  std::string airframe = "rotary";  // "rotary" (holonomic) or "fixed" (unicycle)
  double radius_m = 5.0;
  double max_speed_mps = 20.0;
  double min_speed_mps = 8.0;       // fixed-wing only: it cannot hover
  int speed_count = 5;              // S speeds (exponentially spaced for rotary-wing)
  int heading_count = 16;           // H headings
  double max_turn_rate_dps = 45.0;  // fixed-wing: headings span +-rate*step around the current
  double max_accel_mps2 = 0.0;      // 0 = no acceleration limit
  double sensing_radius_m = 200.0;

  Airframe airframe_kind() const {
    return airframe == "fixed" ? Airframe::kFixedWing : Airframe::kRotaryWing;
  }
};

// Circle obstacle or no-fly zone.
struct Circle {
  Vec2 center;
  double radius_m;
};

// Convex polygon, vertices counterclockwise.
struct Polygon {
  std::vector<Vec2> vertices;
};

// Weights of the collector's reward terms. 0 removes a term.
struct CollectorRewardConfig {
  double data = 10.0;      // x fraction of its group's bits collected this step
  double proximity = 0.5;  // x (safety - d) / safety per step, inside the safety distance
  double safety_distance_m = 30.0;
  double collision = 10.0;        // once, on a collision with a UAV
  double obstacle = 10.0;         // once, on entering an obstacle / no-fly zone / leaving area
  double deadline = 0.05;         // per step while the deadline is infeasible (see model.md)
  double deadline_margin = 1.2;   // infeasible when time left < margin * time to fly home
  double missed_deadline = 10.0;  // once, when the deadline passes before arrival
  double arrival = 10.0;          // once, on arrival
  double step = 0.01;             // per step
  double jammer_distance = 0.2;   // x (range - d) / range per step, inside the jammer range
  double jammer_range_m = 250.0;
  // Payoff alignment: when a collector's flight ends without arrival, its data terms of the
  // episode are taken back, so they sum to data x arrived x (its group's DR); with one
  // collector that is data x the mission score (docs/model.md, "Rewards").
  bool data_on_success = false;
  double peer_distance = 0.5;  // x (range - d) / range per step, nearest other collector
  double peer_range_m = 60.0;
  // Potential-based shaping (Ng et al. 1999): + shaping x (gamma Phi(s') - Phi(s)) with
  // Phi = -(distance to the nearest device of its group with data left, or to the goal when
  // none is left) / world size, and Phi = 0 after the agent's last step. It leaves the
  // optimal policy unchanged when shaping_gamma equals the learner's discount.
  double shaping = 0.0;
  double shaping_gamma = 0.99;
};

// Weights of the jammer's reward terms. Two modes (docs/model.md, "Rewards"):
//  - paper: the seed paper's proxy (SINR loss it causes, distance to the collector, its own
//    destination and flight time);
//  - game: the game the league scores. Per step -score x the share of all bits collected that
//    step; when the collectors' mission ends, +score x DR if it failed, so the sum is -score x
//    (success x DR); if the jammer stops flying first it concedes the rest (-score x the share
//    still uncollected). Only the safety terms (collision, obstacle) are paid beside it.
struct JammerRewardConfig {
  std::string mode = "paper";  // paper | game
  double score = 10.0;         // game mode: x minus the collectors' mission score
  double sinr = 1.0;           // x SINR loss it causes at the collector (dB) / 20, capped at 1
  double distance = 0.2;       // x -(d to collector) / world size, per step
  double collision = 10.0;
  double obstacle = 10.0;
  double missed_deadline = 5.0;
  double arrival = 2.0;
  double step = 0.0;
};

struct ScenarioConfig {
  // The preset the config started from (single | swarm | jammer): a label for reports and
  // the base that keys are applied to, never a feature switch.
  std::string name = "single";

  // world
  double size_m = 1000.0;
  double altitude_m = 100.0;
  double step_s = 1.0;
  double deadline_s = 300.0;        // recalibrated from 400 s: docs/decisions.md
  double departure_size_m = 100.0;  // square at the (0, 0) corner
  double landing_size_m = 100.0;    // square at the (size, size) corner
  double arrival_radius_m = 10.0;

  // collectors
  int collector_count = 1;
  KinematicsConfig collector;

  // T2 traffic (ORCA among themselves, blind to collectors and jammer)
  int traffic_count = 10;
  double traffic_radius_m = 5.0;
  double traffic_min_speed_mps = 10.0;
  double traffic_max_speed_mps = 20.0;
  double traffic_neighbor_dist_m = 200.0;
  int traffic_max_neighbors = 10;
  double traffic_time_horizon_s = 10.0;
  double traffic_time_horizon_obst_s = 10.0;
  double traffic_start_clearance_m = 60.0;  // T2 never start this close to a collector

  // IoT devices
  int iot_count = 20;
  double iot_min_data_bits = 20e6;
  double iot_max_data_bits = 40e6;
  double iot_tx_power_dbm = -10.0;
  double iot_edge_margin_m = 50.0;  // devices lie at least this far inside the area

  // channel
  double carrier_hz = 2e9;
  double bandwidth_hz = 1e6;
  double noise_psd_dbm_per_hz = -174.0;
  double noise_figure_db = 7.0;
  double sinr_threshold_db = 5.0;
  double los_a = 9.61;
  double los_b = 0.16;
  double los_excess_db = 1.0;
  double nlos_excess_db = 20.0;
  bool rayleigh_fading = false;

  // jammer: present when jammer_enabled (the jammer preset sets it). Slower than the
  // collector by default, so that evasion is possible at all (docs/decisions.md, "Jammer
  // speed").
  bool jammer_enabled = false;
  KinematicsConfig jammer = [] {
    KinematicsConfig k;
    k.max_speed_mps = 12.0;
    return k;
  }();
  double jammer_tx_power_dbm = -10.0;
  double jammer_flight_time_s = 300.0;         // = the deadline
  double jammer_start_min_distance_m = 300.0;  // from the collector's departure corner
  // random: a destination drawn per episode, which ends its flight on arrival (the paper's
  // jammer); none: it flies until its flight time ends, and its frame's reference point is
  // the centre of the collectors' landing square.
  std::string jammer_destination = "random";

  // obstacles and no-fly zones (fixed; from configs such as configs/urban.ini)
  std::string obstacles_polygons;  // "x1 y1 x2 y2 ...; x1 y1 ..." convex, counterclockwise
  std::string nofly_circles;       // "cx cy r; cx cy r"
  // Rectangular buildings drawn anew each episode (beside the fixed polygons), each with
  // sides in [min, max] and a random orientation, at least `spacing` from one another, the
  // fixed obstacles, the devices and the departure and landing squares.
  int random_buildings = 0;
  double building_min_m = 40.0;
  double building_max_m = 100.0;
  double building_spacing_m = 30.0;

  // observation layout
  int obs_max_uavs = 6;        // K nearest sensed UAVs
  int obs_max_devices = 40;    // device slots (fixed so one policy serves 10..40 devices)
  int obs_jammer_history = 0;  // tau: jammer's last tau positions in the collector state
  int obs_max_peers = 0;       // nearby collectors' full vectors (swarm)
  int obs_max_buildings = 0;   // the nearest buildings and no-fly zones, whole (a map)
  int jammer_obs_history = 4;  // tau of the jammer's own state (collector history)
  std::string obs_device_order = "active_first";  // device slots: active_first | nearest
  bool obs_boundary = true;  // the area boundary's nearest point may fill an obstacle slot
  // Legal-action flags appended to the collector state: none | geometry (moves that stay in
  // the area and out of obstacles) | traffic (geometry, and clear of sensed UAVs flying on).
  std::string obs_action_mask = "none";
  double obs_action_mask_clearance_m = 5.0;  // traffic mask: extra gap beyond the two radii
  // Traffic flags of the collector: how long a move must stay clear (0: one step). A
  // fixed-wing airframe, which cannot stop, needs a few seconds (docs/decisions.md).
  double obs_action_mask_horizon_s = 0.0;
  // The same flags for the jammer (traffic: clear of the T2 UAVs and of the collectors).
  std::string obs_jammer_action_mask = "none";
  // Traffic flags of the jammer: a move must stay clear of the sensed UAVs for this long
  // (0: one step; see ObservationSpec::mask_horizon_s).
  double obs_jammer_action_mask_horizon_s = 0.0;
  // The jammer state's "collector_record" block: where and when the collector was last
  // sensed, and the device it serves or served last (docs/model.md, "Observation").
  bool obs_jammer_record = false;

  CollectorRewardConfig reward;
  JammerRewardConfig jammer_reward;

  bool has_jammer() const { return jammer_enabled; }
  bool jammer_has_destination() const { return jammer_destination == "random"; }
  bool jammer_game_reward() const { return jammer_reward.mode == "game"; }
};

// All scenario keys, with units and one-line docs.
const KeyRegistry<ScenarioConfig>& scenario_keys();

// The named scenarios (scenario.name), one entry each: the defaults with the keys that differ
// set by `apply`. The one list of them (key docs, errors).
struct ScenarioPreset {
  const char* name;
  const char* summary;
  void (*apply)(ScenarioConfig&);
};
const std::vector<ScenarioPreset>& scenario_presets();
// "single, swarm, jammer".
std::string scenario_preset_names();
// Returns the defaults of a named scenario (scenario_presets()) or nothing.
std::optional<ScenarioConfig> scenario_preset(const std::string& name);

// Checks every constraint; returns a message naming the first offending key, or nothing.
std::optional<std::string> validate(const ScenarioConfig& config);

// Parsed obstacle geometry (from the two string keys). Valid only after validate() passed.
std::vector<Polygon> parse_polygons(const std::string& text, std::string* error = nullptr);
std::vector<Circle> parse_circles(const std::string& text, std::string* error = nullptr);

}  // namespace uavarena

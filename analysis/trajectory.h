// One episode's trajectories (collectors, jammer, T2 traffic) and the devices, recorded
// through the rollouts, and drawn with gnuplot as the paper's Fig. 3: departure (blue) and
// landing (green) areas, devices as triangles coloured by group, collector paths, the jammer
// in red, T2 paths dashed. Beside the paths, every step's state (data left, links, reward
// terms), which trajectory_json writes and the replay page (analysis/replay.h) shows.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "arena/vec_world.h"
#include "players/rollout.h"

namespace uavarena {

// The link a collector tried during a step: the device it served (or would have served), the
// SINR and the SNR (without the jammer). Jammed: SINR below the threshold, SNR not.
struct TrajectoryLink {
  int device = -1;  // -1: none (no device left, or the collector no longer receives)
  double sinr_db = 0;
  double snr_db = 0;
};

// The state after one step (frame 0: after the reset), from the world that played it.
struct TrajectoryFrame {
  double time_s = 0;
  std::vector<UavStatus> collector_status;
  bool jammer_flying = false;
  std::vector<double> remaining_bits;  // per device
  std::vector<TrajectoryLink> links;   // per collector
  // The step's reward terms and rewards (all 0 in frame 0); CollectorTerm / JammerTerm order.
  std::vector<std::array<double, kCollectorTermCount>> collector_terms;
  std::vector<double> collector_rewards;
  std::array<double, kJammerTermCount> jammer_terms{};
  double jammer_reward = 0;
  double bits_collected = 0;  // so far, all devices
};

// Frames are indexed alike: collectors[i][k], jammer[k], traffic[u][k] and frames[k] are
// the state after step k, the last one the episode's final state.
struct Trajectory {
  ScenarioConfig config;
  std::string collector_label, jammer_label;  // the players as given (for titles)
  uint64_t seed = 0;
  int64_t episode = 0;
  std::vector<std::vector<Vec2>> collectors;  // [collector][step]
  std::vector<Vec2> jammer;                   // empty in an episode without a jammer
  std::vector<std::vector<Vec2>> traffic;     // [uav][step]
  std::vector<Device> devices;                // at the start
  std::vector<Polygon> polygons;              // the episode's buildings (random ones included)
  std::vector<Circle> circles;                // no-fly zones
  std::vector<TrajectoryFrame> frames;
  EpisodeMetrics metrics;
};

// Records episode `episode` of the evaluation seeded by `seed` (the same episode eval plays).
Trajectory record_trajectory(const ScenarioConfig& config, const Side& collector,
                             const Side& jammer, uint64_t seed, int64_t episode);

// The episode as one JSON object, what `trajectory --json` writes and the replay page embeds:
//   format "uavarena-episode/1"; collector, jammer (labels), seed, episode;
//   scenario {name, size_m, departure_size_m, landing_size_m, step_s, deadline_s,
//             sinr_threshold_db, jammer_range_m, collector_radius_m, traffic_radius_m,
//             traffic_max_speed_mps, has_jammer};
//   devices [{x, y, group, bits}]; buildings [[[x, y], ...]]; nofly [[x, y, r]];
//   collector_terms, jammer_terms (term names);
//   frames [{t, collectors [[x, y]], status [name], jammer [x, y] | null, jammer_flying,
//            traffic [[x, y]], remaining [bits], links [{device, sinr_db, snr_db} | null],
//            collector_terms [[...]], collector_rewards [...], jammer_terms [...],
//            jammer_reward, collected}];
//   outcome {success, collision, obstacle, timed_out, data_rate, mission_score, bits_collected,
//            bits_available, path_length_m, steps, return_collector, return_jammer}.
// Positions are rounded to 1 cm, bits to 1 bit, SINR to 0.01 dB, terms to 1e-6; the outcome is
// exact (eval's figures).
std::string trajectory_json(const Trajectory& t);

// A status's name in the JSON: flying, arrived, collided, obstacle, out_of_bounds, timed_out.
const char* status_name(UavStatus s);

// Writes PREFIX.dat files, PREFIX.gp and renders PREFIX.png with gnuplot. Returns the PNG
// path; throws FileError if gnuplot fails.
std::string plot_trajectory(const Trajectory& t, const std::string& prefix,
                            const std::string& title);

}  // namespace uavarena

// One episode's trajectories (collectors, jammer, T2 traffic) and the devices, recorded
// through the rollouts, and drawn with gnuplot as the paper's Fig. 3: departure (blue) and
// landing (green) areas, devices as triangles coloured by group, collector paths, the jammer
// in red, T2 paths dashed.
#pragma once

#include <string>
#include <vector>

#include "arena/vec_world.h"
#include "players/rollout.h"

namespace uavarena {

struct Trajectory {
  ScenarioConfig config;
  std::vector<std::vector<Vec2>> collectors;  // [collector][step]
  std::vector<Vec2> jammer;
  std::vector<std::vector<Vec2>> traffic;  // [uav][step]
  std::vector<Device> devices;             // at the start
  std::vector<Polygon> polygons;           // the episode's buildings (random ones included)
  std::vector<Circle> circles;             // no-fly zones
  EpisodeMetrics metrics;
};

// Records episode `episode` of the evaluation seeded by `seed` (the same episode eval plays).
Trajectory record_trajectory(const ScenarioConfig& config, const Side& collector,
                             const Side& jammer, uint64_t seed, int64_t episode);

// Writes PREFIX.dat files, PREFIX.gp and renders PREFIX.png with gnuplot. Returns the PNG
// path; throws FileError if gnuplot fails.
std::string plot_trajectory(const Trajectory& t, const std::string& prefix,
                            const std::string& title);

}  // namespace uavarena

// The compiled scenario: the immutable part of a world, built once from a ScenarioConfig and
// shared by every World that plays it (MuJoCo's mjModel beside mjData: World holds only the
// state that changes). Worlds of one VecWorld that have the same config share one Scenario.
#pragma once

#include <memory>
#include <vector>

#include "arena/channel.h"
#include "arena/kinematics.h"
#include "arena/scenario_config.h"

namespace uavarena {

struct Scenario {
  // `config` must have passed validate().
  explicit Scenario(const ScenarioConfig& config);

  const ScenarioConfig config;
  const VelocitySet collector_velocities;
  const VelocitySet jammer_velocities;
  const ChannelModel channel;
  const std::vector<Polygon> polygons;  // the fixed buildings (obstacles.polygons)
  const std::vector<Circle> circles;    // the no-fly zones
  // The config's string switches, read once: the step asks them every step.
  const bool jammer_game_reward;
  const bool jammer_has_destination;
};

// A shared Scenario of `config`.
std::shared_ptr<const Scenario> compile_scenario(const ScenarioConfig& config);

}  // namespace uavarena

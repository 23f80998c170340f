#include "arena/scenario.h"

namespace uavarena {

Scenario::Scenario(const ScenarioConfig& c)
    : config(c),
      collector_velocities(c.collector, c.step_s),
      jammer_velocities(c.jammer, c.step_s),
      channel(config),
      polygons(parse_polygons(c.obstacles_polygons)),
      circles(parse_circles(c.nofly_circles)),
      jammer_game_reward(c.jammer_game_reward()),
      jammer_has_destination(c.jammer_has_destination()) {}

std::shared_ptr<const Scenario> compile_scenario(const ScenarioConfig& config) {
  return std::make_shared<const Scenario>(config);
}

}  // namespace uavarena

#include "players/policy_factory.h"

#include "arena/kinematics.h"
#include "players/atomic_file.h"
#include "players/d3qn.h"
#include "players/scripted.h"

namespace uavarena {
namespace {

nlohmann::json spec_json(const ObservationSpec& s) {
  return {{"max_uavs", s.max_uavs},
          {"max_devices", s.max_devices},
          {"max_obstacles", s.max_obstacles},
          {"jammer_history", s.jammer_history},
          {"max_peers", s.max_peers},
          {"device_order", s.active_devices_first ? "active_first" : "nearest"},
          {"boundary_in_obstacles", s.boundary_in_obstacles},
          {"action_mask", action_mask_name(s.action_mask)},
          {"mask_actions", s.mask_actions},
          {"mask_clearance_m", s.mask_clearance_m},
          {"mask_horizon_s", s.mask_horizon_s},
          {"collector_record", s.collector_record}};
}

}  // namespace

nlohmann::json checkpoint_sidecar(Role role, const ObservationSpec& spec,
                                  const ScenarioConfig& scenario) {
  ObservationLayout layout(role, spec);
  const KinematicsConfig& k = role == Role::kCollector ? scenario.collector : scenario.jammer;
  VelocitySet set(k, scenario.step_s);
  nlohmann::json blocks = nlohmann::json::array();
  for (const ObservationBlock& b : layout.blocks())
    blocks.push_back(
        {{"name", b.name}, {"offset", b.offset}, {"count", b.count}, {"fields", b.fields}});
  return {{"uavarena_version", 1},
          {"role", role_name(role)},
          {"observation_spec", spec_json(spec)},
          {"observation_size", layout.size()},
          {"observation_blocks", blocks},
          {"action_set",
           {{"airframe", k.airframe},
            {"size", set.size()},
            {"max_speed_mps", k.max_speed_mps},
            {"speed_count", k.speed_count},
            {"heading_count", k.heading_count}}},
          {"scenario_ini", scenario_keys().to_ini(scenario)}};
}

std::unique_ptr<Policy> load_policy(const std::string& name, Role role,
                                    const ScenarioConfig& scenario, uint64_t seed) {
  if (is_scripted_name(name)) {
    ObservationLayout layout(
        role, role == Role::kCollector ? collector_spec(scenario) : jammer_spec(scenario));
    auto p = make_scripted_policy(name, role, scenario, layout, seed);
    if (!p)
      throw FileError("policy '" + name + "' cannot play the " + role_name(role) +
                      " (collectors: greedy, evade, random, hover; jammers: chase, guard, "
                      "intercept, random, hover)");
    return p;
  }
  auto net = std::make_unique<D3QNPolicy>(name);
  check_sidecar_plays(net->sidecar(), net->obs_dim(), net->num_actions(), role, scenario, name);
  return net;  // D3QNPolicy reports the sidecar's observation_spec to rollouts
}

}  // namespace uavarena

#include "players/policy_factory.h"

#include "arena/kinematics.h"
#include "players/atomic_file.h"
#include "players/d3qn.h"
#include "players/scripted.h"

namespace uavarena {
namespace {

const char* role_name(Role r) {
  return r == Role::kCollector ? "collector" : "jammer";
}

nlohmann::json spec_json(const ObservationSpec& s) {
  return {{"max_uavs", s.max_uavs},
          {"max_devices", s.max_devices},
          {"max_obstacles", s.max_obstacles},
          {"jammer_history", s.jammer_history},
          {"max_peers", s.max_peers},
          {"device_order", s.active_devices_first ? "active_first" : "nearest"},
          {"boundary_in_obstacles", s.boundary_in_obstacles}};
}

}  // namespace

bool device_order_from_sidecar(const nlohmann::json& observation_spec, const std::string& path) {
  // Sidecars written before obs.device_order existed lack the field: nearest-first.
  std::string order = observation_spec.value("device_order", std::string("nearest"));
  if (order != "active_first" && order != "nearest")
    throw FileError(path + ": observation_spec.device_order is '" + order +
                    "' (expected active_first or nearest)");
  return order == "active_first";
}

bool is_scripted_name(const std::string& name) {
  return name == "greedy" || name == "chase" || name == "random" || name == "hover";
}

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

ObservationSpec spec_from_sidecar(const nlohmann::json& sidecar, const std::string& path) {
  try {
    const nlohmann::json& j = sidecar.at("observation_spec");
    ObservationSpec s;
    s.max_uavs = j.at("max_uavs").get<int>();
    s.max_devices = j.at("max_devices").get<int>();
    s.max_obstacles = j.at("max_obstacles").get<int>();
    s.jammer_history = j.at("jammer_history").get<int>();
    s.max_peers = j.at("max_peers").get<int>();
    s.active_devices_first = device_order_from_sidecar(j, path);
    // Sidecars written before the boundary was observed lack the field.
    s.boundary_in_obstacles = j.value("boundary_in_obstacles", false);
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw FileError(path + ": sidecar has no valid observation_spec (" + e.what() + ")");
  }
}

std::unique_ptr<Policy> load_policy(const std::string& name, Role role,
                                    const ScenarioConfig& scenario, uint64_t seed) {
  if (is_scripted_name(name)) {
    ObservationLayout layout(
        role, role == Role::kCollector ? collector_spec(scenario) : jammer_spec(scenario));
    auto p = make_scripted_policy(name, role, scenario, layout, seed);
    if (!p)
      throw FileError("policy '" + name + "' cannot play the " + role_name(role) +
                      " (collectors: greedy, random, hover; jammers: chase, random, hover)");
    return p;
  }
  const KinematicsConfig& k = role == Role::kCollector ? scenario.collector : scenario.jammer;
  auto net = std::make_unique<D3QNPolicy>(name);
  const nlohmann::json& sidecar = net->sidecar();
  std::string ckpt_role = sidecar.value("role", "");
  if (ckpt_role != role_name(role))
    throw FileError(name + ": checkpoint plays the " + (ckpt_role.empty() ? "?" : ckpt_role) +
                    ", not the " + role_name(role));
  ObservationSpec spec = spec_from_sidecar(sidecar, name);
  if (ObservationLayout(role, spec).size() != net->obs_dim())
    throw FileError(name + ": observation layout in the sidecar does not match the network input");
  int actions = VelocitySet(k, scenario.step_s).size();
  if (net->num_actions() != actions)
    throw FileError(name + ": checkpoint has " + std::to_string(net->num_actions()) +
                    " actions but this scenario's " + role_name(role) + " velocity set has " +
                    std::to_string(actions));
  if (role == Role::kCollector && spec.max_devices < scenario.iot_count)
    throw FileError(
        name + ": checkpoint observes " + std::to_string(spec.max_devices) +
        " devices but the scenario has iot.count = " + std::to_string(scenario.iot_count));
  return net;  // D3QNPolicy reports the sidecar's observation_spec to rollouts
}

}  // namespace uavarena

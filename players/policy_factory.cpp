#include "players/policy_factory.h"

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "arena/kinematics.h"
#include "core/atomic_file.h"
#include "core/ini.h"
#include "core/text.h"
#include "players/d3qn.h"
#include "players/rollout_planner.h"
#include "players/scripted.h"

namespace uavarena {
namespace {

nlohmann::json spec_json(const ObservationSpec& s) {
  nlohmann::json j = {{"max_uavs", s.max_uavs},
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
  // Written only when used, so that the sidecars of layouts without it stay as they were.
  if (s.max_buildings > 0) j["max_buildings"] = s.max_buildings;
  return j;
}

// A bare word that names no file is a misspelt scripted name more likely than a run directory:
// say so, with the nearest name, rather than "chsae/policy.json: cannot open".
void refuse_misspelt_name(const std::string& name) {
  if (name.find_first_of("/.") != std::string::npos || std::filesystem::exists(name)) return;
  std::vector<std::string> names{kRolloutPlannerName};
  for (const ScriptedPolicyEntry& e : scripted_policies()) names.push_back(e.name);
  throw FileError("policy '" + name + "': neither a scripted policy" + did_you_mean(name, names) +
                  " nor a checkpoint (no run directory '" + name + "'); collectors: " +
                  scripted_names(Role::kCollector) + "; jammers: " + scripted_names(Role::kJammer));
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

std::vector<std::string> fixed_key_names(Role role) {
  const std::string airframe = role == Role::kCollector ? "collector." : "jammer.";
  std::vector<std::string> fixed = {"world.step_s",
                                    airframe + "airframe",
                                    airframe + "max_speed_mps",
                                    airframe + "min_speed_mps",
                                    airframe + "speed_count",
                                    airframe + "heading_count",
                                    airframe + "max_turn_rate_dps",
                                    "obs.max_uavs",
                                    "obs.max_devices",
                                    "obs.device_order",
                                    "obs.boundary",
                                    "obs.action_mask_clearance_m"};
  if (role == Role::kCollector) {
    for (const char* k : {"obs.jammer_history", "obs.max_peers", "obs.action_mask",
                          "obs.action_mask_horizon_s", "obs.max_buildings"})
      fixed.push_back(k);
  } else {
    for (const char* k : {"obs.jammer_history_of_collector", "obs.jammer_action_mask",
                          "obs.jammer_action_mask_horizon_s", "obs.jammer_record"})
      fixed.push_back(k);
  }
  return fixed;
}

std::vector<std::pair<std::string, std::string>> sidecar_fixed_keys(
    const nlohmann::json& sidecar, Role role, const std::string& sidecar_path) {
  if (!sidecar.is_object() || !sidecar.contains("scenario_ini") ||
      !sidecar["scenario_ini"].is_string())
    return {};
  const std::vector<std::string> fixed = fixed_key_names(role);
  std::vector<std::pair<std::string, std::string>> out;
  for (const IniEntry& e :
       parse_ini(sidecar["scenario_ini"].get<std::string>(), sidecar_path + " (scenario_ini)"))
    if (std::find(fixed.begin(), fixed.end(), e.key) != fixed.end())
      out.emplace_back(e.key, e.value);
  // Keys added after the sidecar was written: its observation_spec still says what the policy
  // reads (a missing field there is the older layout: no buildings block, one-step flags).
  const nlohmann::json spec = sidecar.value("observation_spec", nlohmann::json::object());
  auto has_key = [&](const std::string& key) {
    for (const auto& [k, v] : out)
      if (k == key) return true;
    return false;
  };
  auto number = [&](const char* field) {
    const auto it = spec.find(field);
    return it != spec.end() && it->is_number() ? it->get<double>() : 0.0;
  };
  const std::string horizon_key =
      role == Role::kCollector ? "obs.action_mask_horizon_s" : "obs.jammer_action_mask_horizon_s";
  const auto mask = spec.is_object() ? spec.find("action_mask") : spec.end();
  const bool flags = mask != spec.end() && mask->is_string() && mask->get<std::string>() != "none";
  if (flags && !has_key(horizon_key))
    out.emplace_back(horizon_key, round_trip_text(number("mask_horizon_s")));
  if (role == Role::kCollector && spec.is_object() && !has_key("obs.max_buildings"))
    out.emplace_back("obs.max_buildings", round_trip_text(number("max_buildings")));
  // Values as the registry formats them, so that they compare with a scenario's.
  for (auto& [key, value] : out) {
    ScenarioConfig as_trained;
    if (!scenario_keys().set(as_trained, key, value))
      value = scenario_keys().find(key)->get(as_trained);
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> checkpoint_fixed_keys(
    const std::string& checkpoint, Role role) {
  if (is_scripted_name(checkpoint) || checkpoint == kRolloutPlannerName) return {};
  refuse_misspelt_name(checkpoint);
  const std::string sidecar_path = checkpoint_files(checkpoint).sidecar;
  nlohmann::json sidecar;
  try {
    sidecar = nlohmann::json::parse(read_file(sidecar_path));
  } catch (const nlohmann::json::exception& e) {
    throw FileError(sidecar_path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  return sidecar_fixed_keys(sidecar, role, sidecar_path);
}

bool is_layout_key(const std::string& key) {
  return key.rfind("obs.", 0) == 0;
}

std::unique_ptr<Policy> load_policy(const std::string& name, Role role,
                                    const ScenarioConfig& scenario, uint64_t seed) {
  if (name == kRolloutPlannerName)
    return std::make_unique<RolloutPlanner>(role, rollout_planner_settings().of(role), scenario,
                                            seed);
  if (is_scripted_name(name)) {
    ObservationLayout layout(
        role, role == Role::kCollector ? collector_spec(scenario) : jammer_spec(scenario));
    auto p = make_scripted_policy(name, role, scenario, layout, seed);
    if (!p)
      throw FileError("policy '" + name + "' cannot play the " + role_name(role) +
                      " (collectors: " + scripted_names(Role::kCollector) +
                      "; jammers: " + scripted_names(Role::kJammer) + ")");
    return p;
  }
  refuse_misspelt_name(name);
  auto net = std::make_unique<D3QNPolicy>(name);
  check_sidecar_plays(net->sidecar(), net->obs_dim(), net->num_actions(), role, scenario, name);
  // The layout keys need no check: the world writes this policy's rows in the sidecar's
  // observation_spec. Its moves, though, are indices into the scenario's velocity set, and an
  // action set of the same size at other speeds or another step would fly them silently wrong.
  for (const auto& [key, trained] :
       sidecar_fixed_keys(net->sidecar(), role, checkpoint_files(name).sidecar)) {
    if (is_layout_key(key)) continue;
    const std::string here = scenario_keys().find(key)->get(scenario);
    if (here != trained)
      throw FileError(name + ": trained with " + key + " = " + trained +
                      " and fixes it (its action set); this scenario has " + key + " = " + here +
                      ". Set " + key + "=" + trained + ", or use a policy trained with that value");
  }
  return net;  // D3QNPolicy reports the sidecar's observation_spec to rollouts
}

}  // namespace uavarena

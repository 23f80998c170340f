// Policies named on the command line: a scripted name (players/scripted.h lists them), the
// rollout planner (`rollout`) or a checkpoint path. A checkpoint is checked against the role
// and scenario it is asked to play (role, action set, and that its observation layout can be
// built there); a mismatch is a FileError naming the file and the problem.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "arena/scenario_config.h"
#include "players/checkpoint_format.h"  // spec_from_sidecar
#include "players/policy.h"
#include "players/scripted.h"  // is_scripted_name

namespace uavarena {

// The sidecar fields uavarena adds to every checkpoint.
nlohmann::json checkpoint_sidecar(Role role, const ObservationSpec& spec,
                                  const ScenarioConfig& scenario);

// The scenario keys a checkpoint of `role` fixes, with the values it was trained with (from its
// sidecar's scenario_ini): the keys of its observation layout and of its action set (airframe,
// speeds, headings, turn rate, step). A policy reads its own layout, so another value of such
// a key would be ignored for it, and another action set would fly its moves at other
// velocities. A layout key an older sidecar's scenario_ini lacks (obs.max_buildings, the
// flags' horizon) takes the value its observation_spec implies; other missing keys are left
// out; a sidecar without scenario_ini (or a scripted name) gives none.
std::vector<std::pair<std::string, std::string>> checkpoint_fixed_keys(
    const std::string& checkpoint, Role role);

// The scenario keys a checkpoint of `role` may fix (checkpoint_fixed_keys gives those its
// sidecar records): its action set's, then its observation layout's (the `obs.` keys).
std::vector<std::string> fixed_key_names(Role role);
bool is_layout_key(const std::string& key);

// checkpoint_fixed_keys of a sidecar already read (`sidecar_path` names it in messages).
std::vector<std::pair<std::string, std::string>> sidecar_fixed_keys(
    const nlohmann::json& sidecar, Role role, const std::string& sidecar_path);

// The rollout planner's name as a policy (players/rollout_planner.h): `--collector rollout`.
inline constexpr const char* kRolloutPlannerName = "rollout";

// Loads a scripted policy, the rollout planner or a checkpoint for `role` in `scenario`. A
// checkpoint whose action set (a fixed key that is not a layout key) differs from the scenario's is
// a FileError naming the key and both values; its layout keys are its own (the world writes its
// rows in them).
std::unique_ptr<Policy> load_policy(const std::string& name_or_path, Role role,
                                    const ScenarioConfig& scenario, uint64_t seed);

}  // namespace uavarena

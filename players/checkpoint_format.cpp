#include "players/checkpoint_format.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "arena/kinematics.h"
#include "core/atomic_file.h"

namespace uavarena {

void D3QNConfig::validate() const {
  auto fail = [](const std::string& field, const std::string& rule, double value) {
    std::ostringstream msg;
    msg << "D3QNConfig." << field << " must be " << rule << ", got " << value;
    throw std::invalid_argument(msg.str());
  };
  for (int64_t h : hidden_sizes)
    if (h <= 0) fail("hidden_sizes", "positive", static_cast<double>(h));
  if (!(learning_rate >= 0)) fail("learning_rate", ">= 0", learning_rate);
  if (!(adam_epsilon > 0)) fail("adam_epsilon", "> 0", adam_epsilon);
  if (!(gamma >= 0 && gamma <= 1)) fail("gamma", "in [0, 1]", gamma);
  if (batch_size <= 0) fail("batch_size", "> 0", static_cast<double>(batch_size));
  if (update_shards < 1 || update_shards > batch_size)
    fail("update_shards", "in [1, batch_size]", static_cast<double>(update_shards));
  if (!(huber_delta > 0)) fail("huber_delta", "> 0", huber_delta);
  if (std::isnan(grad_norm_clip)) fail("grad_norm_clip", "a number", grad_norm_clip);
  if (replay_capacity < batch_size)
    fail("replay_capacity", ">= batch_size", static_cast<double>(replay_capacity));
  if (learning_starts < 0) fail("learning_starts", ">= 0", static_cast<double>(learning_starts));
  if (train_every <= 0) fail("train_every", "> 0", static_cast<double>(train_every));
  if (target_update_interval <= 0)
    fail("target_update_interval", "> 0", static_cast<double>(target_update_interval));
  if (!(target_tau > 0 && target_tau <= 1)) fail("target_tau", "in (0, 1]", target_tau);
  if (n_step < 1) fail("n_step", ">= 1", n_step);
  if (!(per_alpha >= 0)) fail("per_alpha", ">= 0", per_alpha);
  if (!(per_beta_start >= 0 && per_beta_start <= 1))
    fail("per_beta_start", "in [0, 1]", per_beta_start);
  if (per_beta_anneal_steps < 0)
    fail("per_beta_anneal_steps", ">= 0", static_cast<double>(per_beta_anneal_steps));
  if (!(per_epsilon > 0)) fail("per_epsilon", "> 0", per_epsilon);
  if (!(epsilon_start >= 0 && epsilon_start <= 1))
    fail("epsilon_start", "in [0, 1]", epsilon_start);
  if (!(epsilon_end >= 0 && epsilon_end <= 1)) fail("epsilon_end", "in [0, 1]", epsilon_end);
  if (!(epsilon_decay_fraction >= 0))
    fail("epsilon_decay_fraction", ">= 0", epsilon_decay_fraction);
  if (epsilon_decay_steps < 0)
    fail("epsilon_decay_steps", ">= 0", static_cast<double>(epsilon_decay_steps));
  if (total_env_steps < 0) fail("total_env_steps", ">= 0", static_cast<double>(total_env_steps));
  if (!(expert_weight >= 0)) fail("expert_weight", ">= 0", expert_weight);
  if (!(expert_margin >= 0)) fail("expert_margin", ">= 0", expert_margin);
  if (expert_decay_steps < 0)
    fail("expert_decay_steps", ">= 0", static_cast<double>(expert_decay_steps));
  if (!(td_weight >= 0 && td_weight <= 1)) fail("td_weight", "in [0, 1]", td_weight);
  if (!(conservative_weight >= 0 && conservative_weight <= 100))
    fail("conservative_weight", "in [0, 100]", conservative_weight);
  if (td_weight == 0 && !(expert_weight > 0))
    fail("td_weight", "> 0 unless expert_weight > 0 (nothing would be learned)", td_weight);
}

nlohmann::json D3QNConfig::to_json() const {
  return {{"hidden_sizes", hidden_sizes},
          {"learning_rate", learning_rate},
          {"adam_epsilon", adam_epsilon},
          {"gamma", gamma},
          {"batch_size", batch_size},
          {"huber_delta", huber_delta},
          {"grad_norm_clip", grad_norm_clip},
          {"replay_capacity", replay_capacity},
          {"learning_starts", learning_starts},
          {"train_every", train_every},
          {"target_update_interval", target_update_interval},
          {"target_tau", target_tau},
          {"n_step", n_step},
          {"prioritized", prioritized},
          {"per_alpha", per_alpha},
          {"per_beta_start", per_beta_start},
          {"per_beta_anneal_steps", per_beta_anneal_steps},
          {"per_epsilon", per_epsilon},
          {"epsilon_start", epsilon_start},
          {"epsilon_end", epsilon_end},
          {"epsilon_decay_fraction", epsilon_decay_fraction},
          {"epsilon_decay_steps", epsilon_decay_steps},
          {"total_env_steps", total_env_steps},
          {"expert_weight", expert_weight},
          {"expert_margin", expert_margin},
          {"expert_decay_steps", expert_decay_steps},
          {"td_weight", td_weight},
          {"conservative_weight", conservative_weight},
          {"seed", seed}};
}

uint64_t fnv1a64(const std::string& bytes) {
  uint64_t hash = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    hash ^= c;
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

std::string hex64(uint64_t value) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(value));
  return text;
}

CheckpointFiles checkpoint_files(const std::string& path) {
  auto ends_with = [&](const std::string& suffix) {
    return path.size() > suffix.size() &&
           path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (ends_with(".pt")) return {path, path.substr(0, path.size() - 3) + ".json"};
  if (ends_with(".json")) return {path.substr(0, path.size() - 5) + ".pt", path};
  std::string dir = path;
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  return {dir + "/policy.pt", dir + "/policy.json"};
}

SidecarInfo parse_checkpoint_sidecar(const std::string& text, const std::string& sc_path,
                                     int64_t expected_obs_dim, int64_t expected_num_actions) {
  SidecarInfo info;
  nlohmann::json& sc = info.json;
  try {
    sc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw FileError(sc_path + ": not a D3QN checkpoint sidecar (invalid JSON: " + e.what() + ")");
  }
  if (!sc.is_object() || !sc.contains("format") || sc["format"] != kCheckpointFormat) {
    throw FileError(sc_path + ": not a D3QN checkpoint sidecar (no \"format\": \"" +
                    kCheckpointFormat + "\")");
  }
  auto int_field = [&](const char* key) -> int64_t {
    if (!sc.contains(key) || !sc[key].is_number_integer())
      throw FileError(sc_path + ": missing or non-integer field \"" + key + "\"");
    if (sc[key].is_number_unsigned() && sc[key].get<uint64_t>() > static_cast<uint64_t>(INT64_MAX))
      throw FileError(sc_path + ": field \"" + key + "\" is out of range");
    return sc[key].get<int64_t>();
  };
  const int64_t version = int_field("format_version");
  if (version != kCheckpointVersion) {
    throw FileError(sc_path + ": format_version " + std::to_string(version) +
                    " is not supported (this build reads " + std::to_string(kCheckpointVersion) +
                    ")");
  }
  info.obs_dim = int_field("obs_dim");
  info.num_actions = int_field("num_actions");
  if (info.obs_dim <= 0 || info.num_actions <= 0)
    throw FileError(sc_path + ": obs_dim and num_actions must be positive");
  if (info.obs_dim > kMaxObsDim || info.num_actions > kMaxActions)
    throw FileError(sc_path + ": obs_dim " + std::to_string(info.obs_dim) + " or num_actions " +
                    std::to_string(info.num_actions) + " is implausibly large");
  if (expected_obs_dim >= 0 && info.obs_dim != expected_obs_dim) {
    throw FileError(sc_path + ": obs_dim " + std::to_string(info.obs_dim) +
                    " does not match the expected " + std::to_string(expected_obs_dim));
  }
  if (expected_num_actions >= 0 && info.num_actions != expected_num_actions) {
    throw FileError(sc_path + ": num_actions " + std::to_string(info.num_actions) +
                    " does not match the expected " + std::to_string(expected_num_actions));
  }
  const nlohmann::json* hidden = sc.contains("hidden_sizes") ? &sc["hidden_sizes"] : nullptr;
  if (!hidden || !hidden->is_array())
    throw FileError(sc_path + ": missing or invalid field \"hidden_sizes\"");
  if (hidden->size() > kMaxHiddenLayers)
    throw FileError(sc_path + ": hidden_sizes has " + std::to_string(hidden->size()) +
                    " layers (at most " + std::to_string(kMaxHiddenLayers) + ")");
  for (const nlohmann::json& h : *hidden) {
    if (!h.is_number_integer())
      throw FileError(sc_path + ": missing or invalid field \"hidden_sizes\"");
    if (h.is_number_unsigned() ? h.get<uint64_t>() > static_cast<uint64_t>(kMaxHiddenWidth)
                               : (h.get<int64_t>() <= 0 || h.get<int64_t>() > kMaxHiddenWidth))
      throw FileError(sc_path + ": hidden_sizes must be in 1.." + std::to_string(kMaxHiddenWidth));
    if (h.get<int64_t>() <= 0) throw FileError(sc_path + ": hidden_sizes must be positive");
    info.hidden_sizes.push_back(h.get<int64_t>());
  }
  if (sc.contains("legal_actions_offset")) {
    const nlohmann::json& f = sc["legal_actions_offset"];
    if (!f.is_number_integer() || f.get<int64_t>() < -1 ||
        (f.get<int64_t>() >= 0 && f.get<int64_t>() + info.num_actions > info.obs_dim))
      throw FileError(sc_path + ": legal_actions_offset must be -1 or leave room for the " +
                      std::to_string(info.num_actions) + " flags in the " +
                      std::to_string(info.obs_dim) + " inputs");
    info.legal_actions_offset = f.get<int64_t>();
  }
  // Parameters: every layer's weights and biases, then the value and advantage heads. With the
  // bounds above no product overflows 64 bits (2^20 * 2^16 * 64 layers < 2^43).
  int64_t in = info.obs_dim;
  for (int64_t w : info.hidden_sizes) {
    info.parameter_count += in * w + w;
    in = w;
  }
  info.parameter_count += (in + 1) + (in * info.num_actions + info.num_actions);
  info.weights_bytes = int_field("weights_bytes");
  if (info.weights_bytes < 4 * info.parameter_count)
    throw FileError(sc_path + ": weights_bytes " + std::to_string(info.weights_bytes) +
                    " cannot hold the " + std::to_string(info.parameter_count) +
                    " float parameters its architecture has");
  if (!sc.contains("weights_fnv1a64") || !sc["weights_fnv1a64"].is_string())
    throw FileError(sc_path + ": missing field \"weights_fnv1a64\"");
  info.weights_fnv1a64 = sc["weights_fnv1a64"].get<std::string>();
  if (info.weights_fnv1a64.size() != 16 ||
      info.weights_fnv1a64.find_first_not_of("0123456789abcdef") != std::string::npos)
    throw FileError(sc_path + ": field \"weights_fnv1a64\" is not 16 lowercase hex digits");
  return info;
}

ObservationSpec spec_from_sidecar(const nlohmann::json& sidecar, const std::string& path,
                                  bool require_all) {
  const auto it = sidecar.is_object() ? sidecar.find("observation_spec") : sidecar.end();
  if (!sidecar.is_object() || it == sidecar.end() || !it->is_object())
    throw FileError(path + ": sidecar has no valid observation_spec (not an object)");
  ObservationSpec s;
  auto field = [&](const char* key, int& out) {
    auto f = it->find(key);
    if (f == it->end()) {
      if (require_all)
        throw FileError(path + ": sidecar has no valid observation_spec (no '" + key + "')");
      return;
    }
    if (!f->is_number_integer() || f->get<int64_t>() < 0 || f->get<int64_t>() > kMaxSpecCount ||
        (f->is_number_unsigned() && f->get<uint64_t>() > static_cast<uint64_t>(kMaxSpecCount)))
      throw FileError(path + ": sidecar has no valid observation_spec ('" + key +
                      "' must be an integer in 0.." + std::to_string(kMaxSpecCount) + ")");
    out = static_cast<int>(f->get<int64_t>());
  };
  field("max_uavs", s.max_uavs);
  field("max_devices", s.max_devices);
  field("max_obstacles", s.max_obstacles);
  field("jammer_history", s.jammer_history);
  field("max_peers", s.max_peers);
  // Newer than the format: the buildings block (absent: none).
  if (it->contains("max_buildings")) field("max_buildings", s.max_buildings);
  // Two fields newer than the format: sidecars without them were trained with all devices
  // nearest first and without the area boundary in the obstacle slots.
  const auto order = it->find("device_order");
  s.active_devices_first = false;
  if (order != it->end()) {
    if (!order->is_string() || (*order != "active_first" && *order != "nearest"))
      throw FileError(path + ": sidecar has no valid observation_spec ('device_order' must be " +
                      "\"active_first\" or \"nearest\")");
    s.active_devices_first = *order == "active_first";
  }
  const auto boundary = it->find("boundary_in_obstacles");
  s.boundary_in_obstacles = false;
  if (boundary != it->end()) {
    if (!boundary->is_boolean())
      throw FileError(path + ": sidecar has no valid observation_spec ('boundary_in_obstacles' " +
                      "must be true or false)");
    s.boundary_in_obstacles = boundary->get<bool>();
  }
  // Newer still: legal-action flags (absent: none).
  const auto mask = it->find("action_mask");
  if (mask != it->end()) {
    try {
      s.action_mask = parse_action_mask(mask->is_string() ? mask->get<std::string>() : "?");
    } catch (const std::invalid_argument&) {
      throw FileError(path + ": sidecar has no valid observation_spec ('action_mask' must be " +
                      "\"none\", \"geometry\" or \"traffic\")");
    }
    if (s.action_mask != ActionMask::kNone) {
      field("mask_actions", s.mask_actions);
      const auto clearance = it->find("mask_clearance_m");
      if (clearance == it->end() || !clearance->is_number() || !(clearance->get<double>() >= 0))
        throw FileError(path + ": sidecar has no valid observation_spec ('mask_clearance_m' " +
                        "must be a number >= 0)");
      s.mask_clearance_m = clearance->get<double>();
      // Newer still: the flags' horizon (absent: one step).
      const auto horizon = it->find("mask_horizon_s");
      if (horizon != it->end()) {
        if (!horizon->is_number() || !(horizon->get<double>() >= 0))
          throw FileError(path + ": sidecar has no valid observation_spec ('mask_horizon_s' " +
                          "must be a number >= 0)");
        s.mask_horizon_s = horizon->get<double>();
      }
    }
  }
  // Newer still: the jammer's collector record (absent: none).
  const auto record = it->find("collector_record");
  if (record != it->end()) {
    if (!record->is_boolean())
      throw FileError(path + ": sidecar has no valid observation_spec ('collector_record' " +
                      "must be true or false)");
    s.collector_record = record->get<bool>();
  }
  return s;
}

void check_sidecar_plays(const nlohmann::json& sidecar, int64_t obs_dim, int64_t num_actions,
                         Role role, const ScenarioConfig& scenario, const std::string& name) {
  const char* role_text = role_name(role);
  std::string ckpt_role;
  if (sidecar.is_object() && sidecar.contains("role") && sidecar["role"].is_string())
    ckpt_role = sidecar["role"].get<std::string>();
  if (ckpt_role != role_text)
    throw FileError(name + ": checkpoint plays the " + (ckpt_role.empty() ? "?" : ckpt_role) +
                    ", not the " + role_text);
  ObservationSpec spec = spec_from_sidecar(sidecar, name);
  ObservationLayout layout(role, spec);
  if (layout.size() != obs_dim)
    throw FileError(name + ": observation layout in the sidecar does not match the network input");
  const auto offset_field = sidecar.find("legal_actions_offset");
  const int64_t legal_offset = offset_field != sidecar.end() && offset_field->is_number_integer()
                                   ? offset_field->get<int64_t>()
                                   : -1;
  if (legal_offset != layout.legal_actions_offset() ||
      (legal_offset >= 0 && spec.mask_actions != num_actions))
    throw FileError(name + ": the network's legal_actions_offset does not match the legal-action " +
                    "flags of its observation layout");
  const KinematicsConfig& k = role == Role::kCollector ? scenario.collector : scenario.jammer;
  int actions = VelocitySet(k, scenario.step_s).size();
  if (num_actions != actions)
    throw FileError(name + ": checkpoint has " + std::to_string(num_actions) +
                    " actions but this scenario's " + role_text + " velocity set has " +
                    std::to_string(actions));
  if (role == Role::kCollector && spec.max_devices < scenario.iot_count)
    throw FileError(
        name + ": checkpoint observes " + std::to_string(spec.max_devices) +
        " devices but the scenario has iot.count = " + std::to_string(scenario.iot_count));
}

void copy_checkpoint(const std::string& from, const std::string& to_weights) {
  const CheckpointFiles src = checkpoint_files(from), dst = checkpoint_files(to_weights);
  const std::string weights = read_file(src.weights);
  nlohmann::json sidecar;
  try {
    sidecar = nlohmann::json::parse(read_file(src.sidecar));
  } catch (const nlohmann::json::exception& e) {
    throw FileError(src.sidecar + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  sidecar["weights_file"] = std::filesystem::path(dst.weights).filename().string();
  write_file_atomic(dst.weights, weights);
  write_file_atomic(dst.sidecar, sidecar.dump(2) + "\n");
}

}  // namespace uavarena

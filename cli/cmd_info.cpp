// uavarena info MODEL: what a checkpoint is and where it came from (docs/model.md,
// "Checkpoint provenance"), after checking that its weights are the ones its sidecar records.
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli/commands.h"
#include "cli/options.h"
#include "core/file_error.h"
#include "core/ini.h"
#include "core/sha256.h"
#include "players/d3qn.h"
#include "players/scripted.h"

namespace uavarena::cli {
namespace {

const char* kInfoUsage =
    "MODEL [--json]\n\n"
    "MODEL is a checkpoint: NAME.pt, NAME.json or a run directory (DIR/policy.pt). Prints its\n"
    "role, its weights' checksums (after checking them against the sidecar), its network and\n"
    "observation layout, the scenario it was trained in, and its provenance: the command, source\n"
    "commit, training seed, warm start, teacher and opponents recorded when it was saved, and the\n"
    "validation seed and choice rule recorded when it was committed (scripts/commit_model.sh).\n"
    "A missing, corrupt or mismatched checkpoint is an error naming the file (exit 2).";

std::string joined(const nlohmann::json& list, const char* separator) {
  std::string out;
  for (const nlohmann::json& v : list)
    out += (out.empty() ? "" : separator) + (v.is_string() ? v.get<std::string>() : v.dump());
  return out;
}

// A provenance value on one line: strings as they are, a policy record as "path (sha256 X)".
std::string value_text(const nlohmann::json& v) {
  if (v.is_null() || (v.is_array() && v.empty())) return "none";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_object() && v.contains("path") && v.contains("sha256")) {
    std::string text = v["path"].get<std::string>() + " (sha256 " +
                       v["sha256"].get<std::string>().substr(0, 16) + "...)";
    if (v.contains("weight")) text += " x " + v["weight"].dump();
    return text;
  }
  if (v.is_object() && v.size() <= 2 && v.contains("scripted"))
    return v["scripted"].get<std::string>() + " (scripted)" +
           (v.contains("weight") ? " x " + v["weight"].dump() : "");
  if (v.is_array() && !v.empty() && v[0].is_object()) {
    std::string out;
    for (const nlohmann::json& e : v) out += (out.empty() ? "" : ", ") + value_text(e);
    return out;
  }
  return v.dump();
}

// The checkpoint as text, from the JSON info prints (`out`) and the sidecar.
std::string info_text(const std::string& model, const CheckpointFiles& files,
                      const nlohmann::json& sc, const nlohmann::json& out,
                      const std::string& link_target, const std::string& resolved) {
  const std::string sha = out["weights"]["sha256"].get<std::string>();
  const nlohmann::json& blocks = out["layout"]["blocks"];
  const std::string scenario_name = out["scenario"]["name"].get<std::string>();
  const std::string iot_count = out["scenario"]["iot.count"].get<std::string>();
  const nlohmann::json& provenance = out["provenance"];
  std::ostringstream t;
  t << model << "\n";
  if (!link_target.empty()) t << "  short name of:  " << link_target << " (" << resolved << ")\n";
  t << "  role:           " << out["role"].get<std::string>() << "\n"
    << "  weights:        " << files.weights << ", " << sc["weights_bytes"].dump()
    << " bytes, sha256 " << sha << "\n"
    << "                  FNV-1a 64 " << sc["weights_fnv1a64"].get<std::string>()
    << ", as the sidecar records\n"
    << "  network:        " << sc["obs_dim"].dump() << " inputs -> "
    << (sc["hidden_sizes"].empty() ? "(no hidden layer)" : joined(sc["hidden_sizes"], "x"))
    << " -> " << sc["num_actions"].dump() << " actions (dueling heads)";
  if (sc.value("legal_actions_offset", -1) >= 0)
    t << ", legal-action flags at input " << sc["legal_actions_offset"].dump();
  t << "\n  layout:         ";
  std::string layout;
  for (const nlohmann::json& b : blocks)
    layout += (layout.empty() ? "" : ", ") + b["name"].get<std::string>() + " " +
              b["count"].dump() + "x" + b["fields"].dump();
  t << layout << "\n";
  const nlohmann::json spec = sc.value("observation_spec", nlohmann::json::object());
  if (spec.is_object()) {
    std::string text;
    for (const auto& [k, v] : spec.items())
      text +=
          (text.empty() ? "" : " ") + k + "=" + (v.is_string() ? v.get<std::string>() : v.dump());
    t << "  observation:    " << text << "\n";
  }
  const nlohmann::json actions = sc.value("action_set", nlohmann::json::object());
  if (actions.is_object() && !actions.empty())
    t << "  action set:     " << actions.value("airframe", "?") << ", " << actions.value("size", 0)
      << " moves (" << actions.value("speed_count", 0) << " speeds x "
      << actions.value("heading_count", 0) << " headings, up to "
      << actions.value("max_speed_mps", 0.0) << " m/s)\n";
  t << "  scenario:       " << scenario_name << ", " << iot_count << " devices (its scenario_ini)\n"
    << "  trained:        " << sc.value("env_steps", 0LL) << " learner steps, "
    << sc.value("updates", 0LL) << " updates\n";
  if (!provenance.is_object()) {
    t << "  provenance:     none recorded (saved before sidecars carried one)\n";
  } else {
    t << "  provenance:\n";
    for (const auto& [k, v] : provenance.items()) {
      if (v.is_object() && !v.contains("path") && !v.contains("scripted")) {
        t << "    " << k << ":\n";
        for (const auto& [k2, v2] : v.items())
          t << "      " << k2 << ": " << value_text(v2) << "\n";
      } else {
        t << "    " << k << ": " << value_text(v) << "\n";
      }
    }
  }
  return t.str();
}

}  // namespace

int cmd_info(int argc, char** argv) {
  po::options_description desc("info options");
  desc.add_options()("model", po::value<std::string>(), "the checkpoint (positional)")(
      "json", "print one JSON object");
  po::positional_options_description positional;
  positional.add("model", 1);
  po::variables_map vm;
  if (!parse_command_line(argc, argv, "info", kInfoUsage, desc, vm, &positional)) return 0;
  if (!vm.count("model")) throw UsageError("missing MODEL (a checkpoint; see --help)");
  const std::string model = vm["model"].as<std::string>();
  if (is_scripted_name(model))
    throw UsageError("'" + model + "' is a scripted policy; info reads checkpoints (NAME.pt)");
  const CheckpointFiles files = checkpoint_files(model);
  for (const std::string& f : {files.sidecar, files.weights})
    if (!std::filesystem::is_regular_file(f))
      throw FileError(f + ": no such file (MODEL must be a checkpoint: NAME.pt and NAME.json)");
  // Validates the sidecar and checks the weights' size and FNV-1a checksum against it.
  const D3QNCheckpoint ckpt = load_d3qn_checkpoint(model);
  const nlohmann::json& sc = ckpt.sidecar;
  const std::string sha = sha256_file(files.weights);
  std::error_code ec;
  const std::string resolved = std::filesystem::canonical(files.weights, ec).string();
  const std::string link_target = std::filesystem::is_symlink(files.weights, ec)
                                      ? std::filesystem::read_symlink(files.weights, ec).string()
                                      : std::string();
  std::string scenario_name = "default", iot_count = "?";
  if (sc.contains("scenario_ini") && sc["scenario_ini"].is_string())
    for (const IniEntry& e : parse_ini(sc["scenario_ini"].get<std::string>(), files.sidecar)) {
      if (e.key == "scenario.name") scenario_name = e.value;
      if (e.key == "iot.count") iot_count = e.value;
    }
  nlohmann::json blocks = nlohmann::json::array();
  for (const nlohmann::json& b : sc.value("observation_blocks", nlohmann::json::array()))
    blocks.push_back({{"name", b.value("name", "")},
                      {"offset", b.value("offset", 0)},
                      {"count", b.value("count", 0)},
                      {"fields", b.value("fields", nlohmann::json::array()).size()}});
  const nlohmann::json provenance = sc.value("provenance", nlohmann::json());
  nlohmann::json out = {
      {"model", model},
      {"weights",
       {{"path", files.weights},
        {"symlink_to", link_target.empty() ? nlohmann::json() : nlohmann::json(link_target)},
        {"bytes", sc["weights_bytes"]},
        {"sha256", sha},
        {"weights_fnv1a64", sc["weights_fnv1a64"]},
        {"matches_sidecar", true}}},
      {"sidecar", files.sidecar},
      {"role", sc.value("role", "?")},
      {"network",
       {{"inputs", sc["obs_dim"]},
        {"hidden_sizes", sc["hidden_sizes"]},
        {"actions", sc["num_actions"]},
        {"legal_actions_offset", sc.value("legal_actions_offset", -1)}}},
      {"layout",
       {{"blocks", blocks}, {"observation_spec", sc.value("observation_spec", nlohmann::json())}}},
      {"action_set", sc.value("action_set", nlohmann::json())},
      {"scenario", {{"name", scenario_name}, {"iot.count", iot_count}}},
      {"env_steps", sc.value("env_steps", nlohmann::json())},
      {"updates", sc.value("updates", nlohmann::json())},
      {"provenance", provenance}};
  if (vm.count("json")) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::cout << info_text(model, files, sc, out, link_target, resolved);
  return 0;
}

}  // namespace uavarena::cli

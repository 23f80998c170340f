#include "players/provenance.h"

#include <filesystem>

#include "core/invocation.h"
#include "core/sha256.h"
#include "players/checkpoint_format.h"
#include "players/scripted.h"

namespace uavarena {

nlohmann::json policy_record(const std::string& policy, const std::string& base) {
  // A loaded checkpoint's Policy::name() is "d3qn:PATH" (players/d3qn_policy.cpp).
  const std::string name = policy.rfind("d3qn:", 0) == 0 ? policy.substr(5) : policy;
  if (is_scripted_name(name)) return {{"scripted", name}};
  const std::string weights = checkpoint_files(name).weights;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(weights, ec)) return {{"name", name}};
  const std::string prefix = base.empty() || base.back() == '/' ? base : base + "/";
  const bool inside = !base.empty() && name.size() > prefix.size() && name.rfind(prefix, 0) == 0;
  nlohmann::json r = {{"path", inside ? name.substr(prefix.size()) : name},
                      {"sha256", sha256_file(weights)}};
  // A short name (models/jammer.pt) is a symlink to the version it means today.
  if (std::filesystem::is_symlink(weights, ec))
    r["symlink_to"] = std::filesystem::read_symlink(weights, ec).string();
  return r;
}

nlohmann::json side_records(const Side& side, const char* role, const std::string& base) {
  nlohmann::json out = nlohmann::json::array();
  for (size_t i = 0; i < side.members.size(); ++i) {
    nlohmann::json r = side.members[i] ? policy_record(side.members[i]->name(), base)
                                       : nlohmann::json{{"scripted", "none"}};
    if (role) r["role"] = role;
    r["weight"] = i < side.weights.size() ? side.weights[i] : 1.0;
    out.push_back(r);
  }
  return out;
}

nlohmann::json training_provenance(const TrainConfig& config, uint64_t seed, const Side& opponents,
                                   const std::string& teacher, const std::string& base,
                                   const std::string& base_label) {
  nlohmann::json p = {
      {"command_line", command_line()},
      {"source_commit", source_commit()},
      {"training_seed", seed},
      {"warm_start", config.init.empty() ? nlohmann::json() : policy_record(config.init, base)},
      {"teacher", teacher.empty() ? nlohmann::json() : policy_record(teacher, base)},
      {"opponents", side_records(opponents, nullptr, base)}};
  if (!base.empty()) p["paths_relative_to"] = base_label;
  return p;
}

}  // namespace uavarena

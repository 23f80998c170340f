#include "league/best_response.h"

#include <filesystem>

#include "arena/kinematics.h"
#include "arena/observation.h"
#include "core/atomic_file.h"
#include "players/checkpoint_format.h"

namespace uavarena {

namespace fs = std::filesystem;
using json = nlohmann::json;

TrainedResponse train_response(const ResponseJob& job, bool resume,
                               const std::function<void(const TrainProgress&)>& progress) {
  if (auto err = validate(job.train)) throw std::invalid_argument(*err);
  TrainedResponse out;
  out.resumed = resume && fs::exists(job.dir + "/resume.bin");
  // A training killed before its first checkpoint left only logs: start it again afresh.
  if (!fs::exists(job.dir + "/resume.bin")) fs::remove_all(job.dir);
  Trainer trainer(job.scenario, job.train, job.opponents, job.dir, job.seed, job.evaluator);
  if (!job.provenance_base.empty())
    trainer.set_provenance_base(job.provenance_base, job.provenance_base_label);
  trainer.run(out.resumed, progress);
  out.checkpoint = job.dir + "/policy.pt";
  const std::string summary = job.dir + "/summary.json";
  try {
    out.summary = json::parse(read_file(summary));
  } catch (const json::exception& e) {
    throw FileError(summary + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  return out;
}

namespace {

json read_sidecar(const std::string& checkpoint) {
  const std::string sidecar_path = checkpoint_files(checkpoint).sidecar;
  try {
    return json::parse(read_file(sidecar_path));
  } catch (const json::exception& e) {
    throw FileError(sidecar_path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
}

// The role, action set and layout test shared by teachers and warm starts.
bool reads_this_world(const json& sidecar, const std::string& checkpoint, Role role,
                      const ScenarioConfig& scenario) {
  const KinematicsConfig& k = role == Role::kCollector ? scenario.collector : scenario.jammer;
  const long long actions = VelocitySet(k, scenario.step_s).size();
  if (!sidecar.is_object() || sidecar.value("role", std::string()) != role_name(role) ||
      sidecar.value("num_actions", -1LL) != actions)
    return false;
  const ObservationLayout here(
      role, role == Role::kCollector ? collector_spec(scenario) : jammer_spec(scenario));
  try {
    const ObservationLayout from(role,
                                 spec_from_sidecar(sidecar, checkpoint_files(checkpoint).sidecar));
    return !map_layout(from, here).has_value();
  } catch (const FileError&) {
    return false;
  }
}

}  // namespace

bool teacher_fits(const std::string& checkpoint, Role role, const ScenarioConfig& scenario) {
  return reads_this_world(read_sidecar(checkpoint), checkpoint, role, scenario);
}

bool warm_start_fits(const std::string& checkpoint, Role role, const ScenarioConfig& scenario,
                     const TrainConfig& train) {
  const json sidecar = read_sidecar(checkpoint);
  return reads_this_world(sidecar, checkpoint, role, scenario) &&
         sidecar.contains("hidden_sizes") &&
         sidecar["hidden_sizes"] == json(parse_int_list(train.hidden));
}

int strongest(const std::vector<double>& values, const std::vector<bool>& eligible) {
  int best = -1;
  for (int i = 0; i < static_cast<int>(values.size()); ++i) {
    if (!eligible.empty() && !eligible[i]) continue;
    if (best < 0 || values[i] >= values[best] - 1e-12) best = i;
  }
  return best;
}

Side with_none_share(const Side& target, double none_share) {
  if (!(none_share > 0)) return target;
  double total = 0;
  for (double w : target.weights) total += w;
  Side out;
  for (size_t k = 0; k < target.members.size(); ++k) {
    out.members.push_back(target.members[k]);
    out.weights.push_back(target.weights[k] / total * (1 - none_share));
  }
  out.members.push_back(nullptr);
  out.weights.push_back(none_share);
  return out;
}

}  // namespace uavarena

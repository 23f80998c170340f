#include "cli/policies.h"

#include <map>
#include <stdexcept>

#include "analysis/metrics.h"
#include "cli/options.h"
#include "players/policy_factory.h"

namespace uavarena::cli {

Mixture mixture_option(const std::string& option, const std::string& text) {
  try {
    return parse_mixture(text);
  } catch (const std::invalid_argument& e) {
    throw UsageError(option.empty() ? e.what() : "option '" + option + "': " + e.what());
  }
}

namespace {

std::map<std::string, std::string>& asked_keys() {  // key -> the value asked for
  static std::map<std::string, std::string> keys;
  return keys;
}

}  // namespace

void record_asked_keys(const po::variables_map& vm, const ScenarioConfig& preset) {
  asked_keys().clear();
  for (const auto& key : scenario_keys().keys()) {
    if (!vm.count(key.name)) continue;
    ScenarioConfig given = preset;
    if (scenario_keys().set(given, key.name, vm[key.name].as<std::string>())) continue;
    if (key.get(given) != key.get(preset)) asked_keys()[key.name] = key.get(given);
  }
}

void refuse_asked_conflicts(const std::string& policy, Role role, const std::string& asker) {
  for (const auto& [key, trained] : checkpoint_fixed_keys(policy, role)) {
    const auto asked = asked_keys().find(key);
    if (asked == asked_keys().end() || trained == asked->second) continue;
    throw UsageError("config key '" + key + "': " + policy + " was trained with " + key + " = " +
                     trained + " and fixes it (its " +
                     (is_layout_key(key) ? "observation layout" : "action set") + "); " + asker +
                     " asks for " + asked->second +
                     ". Leave the key out, or use a policy trained with that value");
  }
}

LoadedMixture load_players(const Mixture& mixture, Role role, const ScenarioConfig& scenario,
                           const std::function<uint64_t(size_t)>& member_seed) {
  for (const MixtureEntry& member : mixture.entries)
    if (!member.absent()) refuse_asked_conflicts(member.policy, role);
  try {
    return load_mixture(mixture, role, scenario, member_seed);
  } catch (const std::invalid_argument& e) {  // a "none" member of a collector mixture
    throw UsageError(e.what());
  }
}

LoadedMixture load_policy_option(const std::string& text, Role role, const ScenarioConfig& scenario,
                                 uint64_t seed) {
  return load_players(mixture_option("", text), role, scenario,
                      [seed](size_t k) { return seed + 1000 * (k + 1); });
}

nlohmann::json held_out_evaluation(const ScenarioConfig& config, Role role, Policy& greedy,
                                   const Side& opponents, const EvalOptions& eval) {
  const bool jammer = role == Role::kJammer;
  const Side mine = Side::single(&greedy);
  const auto episodes =
      evaluate(config, jammer ? opponents : mine, jammer ? mine : opponents, eval);
  const MetricSummary s = summarize(metrics_of(episodes), eval.seed);
  nlohmann::json j = nlohmann::json::parse(to_json(s));
  if (jammer) {  // the jammer's view of the mission score, interval included
    j["score"] = 1.0 - s.score;
    j["score_ci"] = nlohmann::json::array({1.0 - s.score_ci.hi, 1.0 - s.score_ci.lo});
  }
  return j;
}

}  // namespace uavarena::cli

// Policy options (--collector, --jammer, ...): a mixture in the text form of
// players/mixture.h, loaded for one role. "none" (jammer) means no jammer.
#pragma once

#include <functional>
#include <string>

#include "arena/scenario_config.h"
#include "cli/options.h"
#include "players/evaluate.h"
#include "players/mixture.h"

namespace uavarena::cli {

// The mixture `text` of `role`, every member loaded (entry k with seed + 1000 * (k + 1)).
// Throws UsageError / FileError naming the bad entry.
LoadedMixture load_policy_option(const std::string& text, Role role, const ScenarioConfig& scenario,
                                 uint64_t seed);

// Parses `text` as the option `option`; throws UsageError naming it.
Mixture mixture_option(const std::string& option, const std::string& text);

// The scenario keys this command was asked to change: given (flag or --config) with another
// value than the preset's. scenario_from() records them; a command that builds its scenario
// itself calls this.
void record_asked_keys(const po::variables_map& vm, const ScenarioConfig& preset);

// Refuses (UsageError naming the key, the checkpoint and both values) a checkpoint that fixes
// a key the last scenario_from() was asked to change to another value; `asker` names who asked
// in the message ("this command", "the environment's config").
void refuse_asked_conflicts(const std::string& policy, Role role,
                            const std::string& asker = "this command");

// Every member of `mixture` loaded (as load_mixture), after refusing a checkpoint that fixes a
// key this command was asked to change to another value (UsageError naming the key, the
// checkpoint and both values; players/policy_factory.h, checkpoint_fixed_keys).
LoadedMixture load_players(const Mixture& mixture, Role role, const ScenarioConfig& scenario,
                           const std::function<uint64_t(size_t)>& member_seed);

// The held-out evaluation a training reports (eval.csv, summary.json's final_eval): the greedy
// policy of `role` against `opponents`, `eval`'s episodes, as MetricSummary JSON. For a jammer
// "score" and "score_ci" are its own view (1 - the collector's mission score).
nlohmann::json held_out_evaluation(const ScenarioConfig& config, Role role, Policy& greedy,
                                   const Side& opponents, const EvalOptions& eval);

}  // namespace uavarena::cli

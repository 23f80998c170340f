#include "cli/episode_choice.h"

#include "cli/policies.h"
#include "players/rollout_planner.h"

namespace uavarena::cli {

void add_episode_choice_options(po::options_description& desc, const char* collector_help) {
  desc.add_options()("collector", po::value<std::string>(), collector_help)(
      "jammer", po::value<std::string>(), "jammer policy or none (jammer scenario: default chase)")(
      "episode", po::value<std::string>(), "episode number of the evaluation (default 0)");
  add_key_group(desc, "scenario config keys", scenario_keys());
  add_key_group(desc, "rollout planner keys (--collector rollout, --jammer rollout)",
                rollout_planner_keys());
}

EpisodeChoice episode_choice_from(const po::variables_map& vm,
                                  const std::string& default_collector) {
  EpisodeChoice c;
  if (vm.count("collector"))
    c.collector_text = vm["collector"].as<std::string>();
  else if (default_collector.empty())
    throw UsageError("missing --collector POLICY");
  else
    c.collector_text = default_collector;
  c.config = scenario_from(vm, vm.count("jammer") ? vm["jammer"].as<std::string>() : "");
  c.jammer_text = vm.count("jammer") ? vm["jammer"].as<std::string>()
                                     : (c.config.has_jammer() ? "chase" : "none");
  // As eval: no jammer means the scenario without one (the same episodes, seed by seed).
  if (c.jammer_text == "none") c.config.jammer_enabled = false;
  c.seed = seed_from(vm);
  c.episode = int_option(vm, "episode", 0, 0);
  // The players' seeds are eval's, which matters for the scripted "random".
  c.collector = load_policy_option(c.collector_text, Role::kCollector, c.config, c.seed);
  if (c.collector.side.members.empty()) throw UsageError("--collector cannot be none");
  c.jammer = load_policy_option(c.jammer_text, Role::kJammer, c.config, c.seed + 7);
  return c;
}

Trajectory record_episode(const EpisodeChoice& choice) {
  Trajectory t = record_trajectory(choice.config, choice.collector.side, choice.jammer.side,
                                   choice.seed, choice.episode);
  t.collector_label = choice.collector_text;
  t.jammer_label = choice.jammer_text;
  return t;
}

}  // namespace uavarena::cli

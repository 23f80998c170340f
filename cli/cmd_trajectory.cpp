#include <cstdio>
#include <filesystem>
#include <iostream>

#include "analysis/trajectory.h"
#include "cli/commands.h"
#include "cli/options.h"
#include "cli/policies.h"
#include "core/atomic_file.h"
#include "players/rollout_planner.h"

namespace uavarena::cli {

int cmd_trajectory(int argc, char** argv) {
  po::options_description desc("trajectory options");
  desc.add_options()("collector", po::value<std::string>()->default_value("greedy", ""),
                     "collector policy (checkpoint or scripted name; default greedy)")(
      "jammer", po::value<std::string>(), "jammer policy or none (jammer scenario: default chase)")(
      "episode", po::value<std::string>(), "episode number of the evaluation (default 0)")(
      "title", po::value<std::string>(), "figure title")(
      "out", po::value<std::string>(),
      "output prefix: PREFIX.png, PREFIX.gp, PREFIX_*.dat (required)");
  add_key_group(desc, "scenario config keys", scenario_keys());
  add_key_group(desc, "rollout planner keys (--collector rollout, --jammer rollout)",
                rollout_planner_keys());
  po::variables_map vm;
  if (!parse_command_line(argc, argv, "trajectory", "--out PREFIX [options]", desc, vm)) return 0;
  if (!vm.count("out")) throw UsageError("missing --out PREFIX");
  const std::string out = vm["out"].as<std::string>();
  if (std::filesystem::is_directory(out))
    throw UsageError("--out '" + out + "' is a directory; give a file prefix (DIR/name)");
  ScenarioConfig config =
      scenario_from(vm, vm.count("jammer") ? vm["jammer"].as<std::string>() : "");
  std::string jammer_text = vm.count("jammer") ? vm["jammer"].as<std::string>()
                                               : (config.has_jammer() ? "chase" : "none");
  if (jammer_text == "none" && config.has_jammer()) config.name = "single";
  uint64_t seed = seed_from(vm);
  const std::string collector_text = vm["collector"].as<std::string>();
  LoadedMixture collector = load_policy_option(collector_text, Role::kCollector, config, seed);
  LoadedMixture jammer = load_policy_option(jammer_text, Role::kJammer, config, seed + 7);
  int64_t episode = int_option(vm, "episode", 0, 0);
  // Every input is valid: create the prefix's directory (a file in its way is an error).
  const std::string parent = std::filesystem::path(out).parent_path().string();
  if (!parent.empty()) ensure_writable_dir(parent);
  Trajectory t = record_trajectory(config, collector.side, jammer.side, seed, episode);
  std::string title = vm.count("title") ? vm["title"].as<std::string>()
                                        : "collector " + collector_text + ", jammer " + jammer_text;
  const EpisodeMetrics& m = t.metrics;
  const char* outcome = m.success     ? "success"
                        : m.collision ? "collision with a UAV"
                        : m.obstacle  ? "obstacle or out of the area"
                        : m.timed_out ? "missed the deadline"
                                      : "ended";
  std::printf(
      "episode %lld of evaluation seed %llu: %s after %d steps, data %.3f of the devices', "
      "mission score %.3f, path %.0f m\n",
      static_cast<long long>(episode), static_cast<unsigned long long>(seed), outcome, m.steps,
      m.data_rate(), m.mission_score(), m.path_length_m);
  std::cout << "wrote " << plot_trajectory(t, out, title) << "\n";
  return 0;
}

}  // namespace uavarena::cli

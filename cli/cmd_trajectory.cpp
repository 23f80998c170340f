#include <cstdio>
#include <filesystem>
#include <iostream>

#include "analysis/trajectory.h"
#include "cli/commands.h"
#include "cli/episode_choice.h"
#include "cli/options.h"
#include "core/atomic_file.h"

namespace uavarena::cli {

int cmd_trajectory(int argc, char** argv) {
  po::options_description desc("trajectory options");
  desc.add_options()("title", po::value<std::string>(), "figure title")(
      "out", po::value<std::string>(), "output prefix: PREFIX.png, PREFIX.gp, PREFIX_*.dat")(
      "json", po::value<std::string>(),
      "write the episode's data (every step; analysis/trajectory.h) to this JSON file");
  add_episode_choice_options(desc,
                             "collector policy (checkpoint or scripted name; default greedy)");
  po::variables_map vm;
  if (!parse_command_line(argc, argv, "trajectory", "(--out PREFIX | --json FILE) [options]", desc,
                          vm))
    return 0;
  if (!vm.count("out") && !vm.count("json"))
    throw UsageError("missing --out PREFIX (or --json FILE)");
  const std::string out = vm.count("out") ? vm["out"].as<std::string>() : "";
  const std::string json = vm.count("json") ? vm["json"].as<std::string>() : "";
  if (!out.empty() && std::filesystem::is_directory(out))
    throw UsageError("--out '" + out + "' is a directory; give a file prefix (DIR/name)");
  if (!json.empty() && std::filesystem::is_directory(json))
    throw UsageError("--json '" + json + "' is a directory; give a file name");
  EpisodeChoice choice = episode_choice_from(vm, "greedy");
  // Every input is valid: create the outputs' directories (a file in their way is an error).
  for (const std::string& path : {out, json}) {
    const std::string parent = std::filesystem::path(path).parent_path().string();
    if (!path.empty() && !parent.empty()) ensure_writable_dir(parent);
  }
  Trajectory t = record_episode(choice);
  const EpisodeMetrics& m = t.metrics;
  const char* outcome = m.success     ? "success"
                        : m.collision ? "collision with a UAV"
                        : m.obstacle  ? "obstacle or out of the area"
                        : m.timed_out ? "missed the deadline"
                                      : "ended";
  std::printf(
      "episode %lld of evaluation seed %llu: %s after %d steps, data %.3f of the devices', "
      "mission score %.3f, path %.0f m\n",
      static_cast<long long>(choice.episode), static_cast<unsigned long long>(choice.seed), outcome,
      m.steps, m.data_rate(), m.mission_score(), m.path_length_m);
  std::fflush(stdout);
  if (!json.empty()) {
    write_file_atomic(json, trajectory_json(t) + "\n");
    std::cout << "wrote " << json << "\n";
  }
  if (!out.empty()) {
    std::string title =
        vm.count("title") ? vm["title"].as<std::string>()
                          : "collector " + choice.collector_text + ", jammer " + choice.jammer_text;
    std::cout << "wrote " << plot_trajectory(t, out, title) << "\n";
  }
  return 0;
}

}  // namespace uavarena::cli

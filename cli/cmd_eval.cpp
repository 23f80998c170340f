#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "analysis/metrics.h"
#include "cli/commands.h"
#include "cli/options.h"
#include "cli/policies.h"
#include "cli/progress.h"
#include "core/atomic_file.h"
#include "parallel/comm.h"
#include "players/evaluate.h"
#include "players/provenance.h"
#include "players/stop_signal.h"

namespace uavarena::cli {

int cmd_eval(int argc, char** argv) {
  po::options_description desc("eval options");
  desc.add_options()("collector", po::value<std::string>(),
                     "collector policy or mixture (checkpoint path or scripted name; required)")(
      "jammer", po::value<std::string>(),
      "jammer policy or mixture, or none (default: chase in the jammer scenario, else none)")(
      "episodes-csv", po::value<std::string>(), "write per-episode results to this CSV")(
      "json", "print one JSON object");
  add_episode_options(desc, "episodes (default 1000)");
  add_print_config_option(desc);
  po::variables_map vm;
  if (!parse_command_line(argc, argv, "eval", "--collector POLICY [--jammer POLICY|none]", desc,
                          vm))
    return 0;
  if (!vm.count("collector")) throw UsageError("missing --collector POLICY");
  ScenarioConfig config =
      scenario_from(vm, vm.count("jammer") ? vm["jammer"].as<std::string>() : "");
  std::string jammer_text = vm.count("jammer") ? vm["jammer"].as<std::string>()
                                               : (config.has_jammer() ? "chase" : "none");
  if (print_config_if_asked(
          vm, format_ini(with_seed(seed_from(vm), {scenario_keys().entries(config)}))))
    return 0;
  if (jammer_text == "none") config.jammer_enabled = false;
  EvalOptions options = eval_options_from(vm, 1000);
  if (vm.count("episodes-csv")) ensure_writable_parent(vm["episodes-csv"].as<std::string>());
  const std::string collector_text = vm["collector"].as<std::string>();
  LoadedMixture collector =
      load_policy_option(collector_text, Role::kCollector, config, options.seed);
  if (collector.side.members.empty()) throw UsageError("--collector cannot be none");
  LoadedMixture jammer = load_policy_option(jammer_text, Role::kJammer, config, options.seed + 7);
  Progress progress;
  options.progress = [&](int64_t done, int64_t total) {
    progress.update("eval: " + std::to_string(done) + "/" + std::to_string(total) + " episodes, " +
                    Progress::duration(progress.elapsed_s()));
    test_signal_point(done);
  };
  // With one process, SIGINT or SIGTERM ends the evaluation with what it has: the result over
  // the episodes 0..k-1 that all finished (complete_prefix), marked as partial. Under MPI the
  // signal keeps its default action (the ranks would wait for each other).
  std::optional<StopSignalScope> stop_scope;
  if (parallel::world().size() == 1) {
    stop_scope.emplace();
    options.stop = [] { return stop_signal() != 0; };
  }
  // Under MPI every rank plays its slice of the episodes; the root gets them all.
  std::vector<FinishedEpisode> episodes =
      evaluate_shared(config, collector.side, jammer.side, options);
  progress.done();
  if (!parallel::world().is_root()) return 0;
  const int stopped_by = stop_scope ? stop_signal() : 0;
  if (stopped_by) {
    episodes = complete_prefix(std::move(episodes), 0);
    std::cerr << "eval: stopped by " << signal_name(stopped_by) << "; the result below is over "
              << "episodes 0.." << static_cast<int64_t>(episodes.size()) - 1 << ", the first "
              << episodes.size() << " of " << options.episodes
              << " (later ones that had finished are left out: short episodes end first)\n";
    if (episodes.empty())
      throw Interrupted(stopped_by, "stopped by " + signal_name(stopped_by) +
                                        " before episode 0 finished: no result");
  }
  if (vm.count("episodes-csv") && !stopped_by) {
    std::ostringstream csv;
    csv << "episode,seed," << episode_csv_columns() << "\n";
    for (const FinishedEpisode& e : episodes)
      csv << e.episode << "," << e.seed << "," << episode_csv_values(e.metrics) << "\n";
    write_file_atomic(vm["episodes-csv"].as<std::string>(), csv.str());
  }
  MetricSummary summary = summarize(metrics_of(episodes), options.seed);
  if (vm.count("json")) {
    nlohmann::json j = nlohmann::json::parse(to_json(summary));
    j["provenance"] = provenance("eval", config, options.seed, options.episodes,
                                 {{"collector", collector_text}, {"jammer", jammer_text}});
    if (stopped_by) j["interrupted"] = signal_name(stopped_by);
    // Which files the policies were: each member's path and the sha256 of its weights.
    j["provenance"]["policies"] = side_records(collector.side, "collector");
    for (const nlohmann::json& r : side_records(jammer.side, "jammer"))
      j["provenance"]["policies"].push_back(r);
    std::cout << j.dump(2) << "\n";
  } else {
    // Mixtures as drawn from: the weights normalised to sum 1.
    std::cout << "collector " << mixture_option("collector", collector_text).normalised_text()
              << ", jammer " << mixture_option("jammer", jammer_text).normalised_text() << ", "
              << config.iot_count << " devices, seed " << options.seed << "\n"
              << to_text(summary, jammer_text != "none");
  }
  if (stopped_by)
    throw Interrupted(stopped_by, "stopped by " + signal_name(stopped_by) + " after " +
                                      std::to_string(episodes.size()) + " of " +
                                      std::to_string(options.episodes) +
                                      " episodes: the result above is partial");
  return 0;
}

}  // namespace uavarena::cli

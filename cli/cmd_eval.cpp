#include <fstream>
#include <iostream>
#include <sstream>

#include "analysis/evaluate.h"
#include "analysis/metrics.h"
#include "cli/commands.h"
#include "cli/options.h"
#include "cli/policies.h"
#include "cli/progress.h"
#include "core/atomic_file.h"
#include "parallel/comm.h"
#include "players/provenance.h"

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
  };
  // Under MPI every rank plays its slice of the episodes; the root gets them all.
  std::vector<FinishedEpisode> episodes =
      evaluate_shared(config, collector.side, jammer.side, options);
  progress.done();
  if (!parallel::world().is_root()) return 0;
  if (vm.count("episodes-csv")) {
    std::ostringstream csv;
    csv << "episode,seed,success,collision,obstacle,timed_out,bits_collected,bits_available,"
           "path_length_m,steps,mean_sinr_db\n";
    for (const FinishedEpisode& e : episodes) {
      const EpisodeMetrics& m = e.metrics;
      csv << e.episode << "," << e.seed << "," << m.success << "," << m.collision << ","
          << m.obstacle << "," << m.timed_out << "," << m.bits_collected << "," << m.bits_available
          << "," << m.path_length_m << "," << m.steps << ","
          << (m.associated_steps ? m.sinr_db_sum / m.associated_steps : 0.0) << "\n";
    }
    write_file_atomic(vm["episodes-csv"].as<std::string>(), csv.str());
  }
  MetricSummary summary = summarize(metrics_of(episodes), options.seed);
  if (vm.count("json")) {
    nlohmann::json j = nlohmann::json::parse(to_json(summary));
    j["provenance"] = provenance("eval", config, options.seed, options.episodes,
                                 {{"collector", collector_text}, {"jammer", jammer_text}});
    // Which files the policies were: each member's path and the sha256 of its weights.
    j["provenance"]["policies"] = side_records(collector.side, "collector");
    for (const nlohmann::json& r : side_records(jammer.side, "jammer"))
      j["provenance"]["policies"].push_back(r);
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "collector " << collector_text << ", jammer " << jammer_text << ", "
              << config.iot_count << " devices\n"
              << to_text(summary);
  }
  return 0;
}

}  // namespace uavarena::cli

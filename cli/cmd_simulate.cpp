#include <iostream>
#include <memory>

#include "analysis/metrics.h"
#include "cli/commands.h"
#include "cli/options.h"
#include "cli/progress.h"
#include "players/evaluate.h"
#include "players/scripted.h"

namespace uavarena::cli {

int cmd_simulate(int argc, char** argv) {
  po::options_description desc("simulate options");
  const std::string collector_help =
      "scripted collector: " + scripted_names(Role::kCollector) + " (default greedy)";
  const std::string jammer_help = "scripted jammer: " + scripted_names(Role::kJammer) +
                                  ", or none (given: the jammer scenario; default chase there)";
  desc.add_options()("collector", po::value<std::string>()->default_value("greedy", ""),
                     collector_help.c_str())(
      "jammer", po::value<std::string>()->default_value("chase", ""), jammer_help.c_str())(
      "json", "print one JSON object instead of text");
  add_episode_options(desc, "episodes to run (default 1000)");
  add_print_config_option(desc);
  po::variables_map vm;
  if (!parse_command_line(argc, argv, "simulate", "[options]", desc, vm)) return 0;
  // --jammer given means the jammer scenario; its default (chase) plays only there.
  ScenarioConfig config =
      scenario_from(vm, vm["jammer"].defaulted() ? "" : vm["jammer"].as<std::string>());
  std::string jammer_name = vm["jammer"].as<std::string>();
  if (print_config_if_asked(
          vm, format_ini(with_seed(seed_from(vm), {scenario_keys().entries(config)}))))
    return 0;
  if (jammer_name == "none") config.jammer_enabled = false;

  EvalOptions options = eval_options_from(vm, 1000);
  ObservationLayout collector_layout(Role::kCollector, collector_spec(config));
  ObservationLayout jammer_layout(Role::kJammer, jammer_spec(config));
  std::string collector_name = vm["collector"].as<std::string>();
  std::unique_ptr<Policy> collector = make_scripted_policy(collector_name, Role::kCollector, config,
                                                           collector_layout, options.seed);
  if (!collector)
    throw UsageError("option 'collector': '" + collector_name + "' is not a scripted collector (" +
                     scripted_names(Role::kCollector) + ")");
  std::unique_ptr<Policy> jammer;
  if (jammer_name != "none") {
    jammer =
        make_scripted_policy(jammer_name, Role::kJammer, config, jammer_layout, options.seed + 1);
    if (!jammer)
      throw UsageError("option 'jammer': '" + jammer_name + "' is not a scripted jammer (" +
                       scripted_names(Role::kJammer) + ", none)");
  }
  Progress progress;
  options.progress = [&](int64_t done, int64_t total) {
    progress.update("simulate: " + std::to_string(done) + "/" + std::to_string(total) +
                    " episodes, " + Progress::duration(progress.elapsed_s()));
  };
  std::vector<FinishedEpisode> episodes = evaluate_shared(
      config, Side::single(collector.get()), jammer ? Side::single(jammer.get()) : Side{}, options);
  progress.done();
  MetricSummary summary = summarize(metrics_of(episodes), options.seed);
  if (vm.count("json")) {
    nlohmann::json j = nlohmann::json::parse(to_json(summary));
    j["provenance"] =
        provenance("simulate", config, options.seed, options.episodes,
                   {{"collector", collector_name}, {"jammer", jammer ? jammer_name : "none"}});
    std::cout << j.dump(2) << "\n";
  } else
    std::cout << "scenario " << config.name << ", " << config.iot_count << " devices, "
              << config.traffic_count << " T2 UAVs, collector " << collector_name
              << (config.has_jammer() ? ", jammer " + jammer_name : "") << "\n"
              << to_text(summary);
  return 0;
}

}  // namespace uavarena::cli

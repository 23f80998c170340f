// uavarena impact: the SR/DR impact table of jamming, collectors x jammers, every cell on the
// same episodes (common random numbers), with the league's Nash mixtures as an extra row and
// column when --league is given. One command for the table of docs/results.md.
#include <cmath>
#include <iostream>
#include <sstream>

#include "analysis/exploit.h"
#include "analysis/metrics.h"
#include "cli/commands.h"
#include "cli/options.h"
#include "cli/policies.h"
#include "cli/progress.h"
#include "core/text.h"
#include "league/league.h"
#include "players/evaluate.h"

namespace uavarena::cli {
namespace {

std::string cell(double v, const Interval& ci) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f [%.3f, %.3f]", v, ci.lo, ci.hi);
  return buf;
}

using PlayerList = std::vector<std::pair<std::string, Mixture>>;  // (label, mixture)

// Every cell's metrics and the provenance, as one JSON object.
void print_impact_json(const PlayerList& collectors, const PlayerList& jammers,
                       const std::vector<std::vector<FinishedEpisode>>& cells,
                       const ScenarioConfig& config, const EvalOptions& options) {
  const size_t C = jammers.size();
  nlohmann::json rows = nlohmann::json::array(), labels = {{"collectors", {}}, {"jammers", {}}};
  for (const auto& c : collectors) labels["collectors"].push_back(c.first);
  for (const auto& j : jammers) labels["jammers"].push_back(j.first);
  for (size_t k = 0; k < cells.size(); ++k) {
    nlohmann::json cell = {{"collector", collectors[k / C].first},
                           {"jammer", jammers[k % C].first}};
    cell.update(nlohmann::json::parse(to_json(summarize(metrics_of(cells[k]), options.seed))));
    rows.push_back(cell);
  }
  const nlohmann::json j = {
      {"cells", rows},
      {"provenance", provenance("impact", config, options.seed, options.episodes, labels)}};
  std::cout << j.dump(2) << "\n";
}

// One row per cell, as CSV or a Markdown table (the header was printed before the episodes).
void print_impact_rows(const PlayerList& collectors, const PlayerList& jammers,
                       const std::vector<std::vector<FinishedEpisode>>& cells, bool csv,
                       uint64_t seed) {
  const size_t C = jammers.size();
  for (size_t k = 0; k < cells.size(); ++k) {
    const std::string& clabel = collectors[k / C].first;
    const std::string& jlabel = jammers[k % C].first;
    MetricSummary s = summarize(metrics_of(cells[k]), seed);
    if (csv) {
      std::printf(
          "%s,%s,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.1f,%.6f,%.6f,%.6f,%."
          "3f\n",
          csv_field(clabel).c_str(), csv_field(jlabel).c_str(), s.episodes, s.sr, s.sr_ci.lo,
          s.sr_ci.hi, s.dr, s.dr_ci.lo, s.dr_ci.hi, s.cr, s.cr_ci.lo, s.cr_ci.hi, s.apl, s.score,
          s.score_ci.lo, s.score_ci.hi, s.mean_sinr_db);
    } else {
      // DR and APL are over successful missions, the SINR over associated steps: n/a without.
      const bool any = s.successes > 0;
      char apl[32], sinr[32];
      std::snprintf(apl, sizeof apl, "%.0f", s.apl);
      std::snprintf(sinr, sizeof sinr, "%.2f", s.mean_sinr_db);
      std::printf("| %s | %s | %s | %s | %s | %s | %s | %s |\n", clabel.c_str(), jlabel.c_str(),
                  cell(s.sr, s.sr_ci).c_str(), any ? cell(s.dr, s.dr_ci).c_str() : "n/a",
                  cell(s.cr, s.cr_ci).c_str(), any ? apl : "n/a", cell(s.score, s.score_ci).c_str(),
                  std::isnan(s.mean_sinr_db) ? "n/a" : sinr);
    }
    std::fflush(stdout);
  }
}

}  // namespace

int cmd_impact(int argc, char** argv) {
  po::options_description desc("impact options");
  desc.add_options()("collectors", po::value<std::string>()->default_value("greedy", ""),
                     "collectors, separated by ',' (each a policy or an A:w+B:w mixture; default "
                     "greedy)")("jammers",
                                po::value<std::string>()->default_value("none,chase", ""),
                                "jammers, separated by ',' (policy, A:w+B:w mixture, or none; "
                                "default none,chase)")(
      "league", po::value<std::string>(), "add the league's final Nash mixtures (row and column)")(
      "csv", "print CSV instead of a Markdown table")(
      "json", "print one JSON object (every cell's metrics, provenance)");
  add_episode_options(desc, "episodes per cell (default 1000)");
  po::variables_map vm;
  if (!parse_command_line(argc, argv, "impact", "--collectors A,B --jammers none,chase,J", desc,
                          vm))
    return 0;
  ScenarioConfig config = scenario_from(vm, "jammers");  // the table is about jamming
  if (!config.has_jammer()) throw UsageError("impact needs scenario.name=jammer");
  PlayerList collectors, jammers;
  for (auto [list, option] : {std::pair{&collectors, "collectors"}, {&jammers, "jammers"}}) {
    try {
      *list = parse_player_list(vm[option].as<std::string>());
    } catch (const std::invalid_argument& e) {
      throw UsageError("option '" + std::string(option) + "': " + e.what());
    }
  }
  for (const auto& [label, mixture] : collectors)
    if (mixture.empty()) throw UsageError("option 'collectors': 'none' is not a collector");
  if (vm.count("league")) {
    const std::string dir = vm["league"].as<std::string>();
    LeagueState state = load_league(dir);
    collectors.push_back(
        {"league Nash collector", league_mixture(state, dir, Role::kCollector, "nash")});
    jammers.push_back({"league Nash jammer", league_mixture(state, dir, Role::kJammer, "nash")});
  }
  if (collectors.empty() || jammers.empty())
    throw UsageError("need at least one collector and one jammer");
  EvalOptions options = eval_options_from(vm, 1000);
  ScenarioConfig no_jammer = config;
  no_jammer.jammer_enabled = false;
  const bool csv = vm.count("csv") > 0;
  if (!vm.count("json"))
    std::cout
        << (csv ? "collector,jammer,episodes,sr,sr_lo,sr_hi,dr,dr_lo,dr_hi,cr,cr_lo,cr_hi,apl,"
                  "score,score_lo,score_hi,mean_sinr_db\n"
                : "| collector | jammer | SR | DR | CR | APL (m) | score | mean SINR (dB) |\n"
                  "|---|---|---|---|---|---|---|---|\n");
  Progress progress;
  const size_t C = jammers.size();
  // Plays episodes [first, end) of cell (collector i, jammer j) = i * C + j.
  auto play = [&](int64_t cell, int64_t first, int64_t end) {
    const auto& [clabel, cmix] = collectors[static_cast<size_t>(cell) / C];
    const auto& [jlabel, jmix] = jammers[static_cast<size_t>(cell) % C];
    const ScenarioConfig& scenario = jmix.empty() ? no_jammer : config;
    auto seeds = [](uint64_t seed) { return [seed](size_t k) { return seed + 1000 * (k + 1); }; };
    LoadedMixture c = load_players(cmix, Role::kCollector, scenario, seeds(options.seed));
    LoadedMixture j = load_players(jmix, Role::kJammer, scenario, seeds(options.seed + 7));
    EvalOptions slice = options;
    slice.first_episode = first;
    slice.end_episode = end;
    slice.progress = [&](int64_t done, int64_t total) {
      progress.update("impact: " + clabel + " vs " + jlabel + ": " + std::to_string(done) + "/" +
                      std::to_string(total));
    };
    return evaluate(scenario, c.side, j.side, slice);
  };
  // Under MPI every rank plays its slice of every cell; the root gets all the episodes.
  const std::vector<std::vector<FinishedEpisode>> cells =
      evaluate_cells_shared(static_cast<int64_t>(collectors.size() * C), options.episodes, play);
  progress.done();
  if (vm.count("json")) {
    print_impact_json(collectors, jammers, cells, config, options);
    return 0;
  }
  print_impact_rows(collectors, jammers, cells, csv, options.seed);
  return 0;
}

}  // namespace uavarena::cli

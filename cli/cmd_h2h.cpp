#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli/commands.h"
#include "cli/options.h"
#include "cli/policies.h"
#include "cli/progress.h"
#include "core/atomic_file.h"
#include "core/seed_streams.h"
#include "core/stats.h"
#include "league/league.h"
#include "parallel/comm.h"
#include "players/d3qn.h"
#include "players/evaluate.h"
#include "players/mixture.h"
#include "players/policy_factory.h"
#include "players/scripted.h"

namespace uavarena::cli {
namespace {

const std::string kH2hUsage =
    "--collectors A,B,... --jammers X,Y,... [--episodes E] [--seed S] [--out FILE.csv]\n\n"
    "Head-to-head payoff matrix: every collector against every jammer, E episodes per cell,\n"
    "the same episode seeds in every cell (common random numbers). Each entry is a\n"
    "checkpoint path or a scripted name (collectors: " +
    scripted_names(Role::kCollector) + ";\njammers: " + scripted_names(Role::kJammer) +
    ", or none = no\njammer). The scenario defaults to the jammer scenario.\n\n"
    "Output: a table, one row per collector and one column per jammer, each cell the mean\n"
    "payoff and its 95% interval (eval's: Wilson for --metric sr, percentile bootstrap for the\n"
    "score). With --csv (and always in FILE.csv with --out), CSV with one header row:\n"
    "  collector,<jammer 1>,...,<jammer n>,se:<jammer 1>,...,se:<jammer n>\n"
    "then one row per collector: its name, the n means of the payoff (mission score =\n"
    "success x DR, or success with --metric sr) against each jammer, then the n standard\n"
    "errors of those means (sample standard deviation / sqrt(E)). Names containing commas or\n"
    "quotes are quoted. This is also the format of a league's payoff.csv.";

// A list option's players (players/mixture.h: ',' between players, '+' inside a mixture).
std::vector<std::pair<std::string, Mixture>> player_list(const std::string& text,
                                                         const std::string& option) {
  try {
    return parse_player_list(text);
  } catch (const std::invalid_argument& e) {
    throw UsageError("option '" + option + "': " + e.what());
  }
}

// The matrix as an aligned text table: "mean [lo, hi]" per cell.
std::string payoff_table(const std::vector<std::string>& collectors,
                         const std::vector<std::string>& jammers,
                         const std::vector<std::vector<double>>& mean,
                         const std::vector<std::vector<Interval>>& ci, const std::string& metric,
                         const EvalOptions& options) {
  auto cell = [&](size_t i, size_t j) {
    char text[64];
    std::snprintf(text, sizeof text, "%.3f [%.3f, %.3f]", mean[i][j], ci[i][j].lo, ci[i][j].hi);
    return std::string(text);
  };
  std::vector<size_t> width(jammers.size() + 1, std::string("collector").size());
  for (const std::string& c : collectors) width[0] = std::max(width[0], c.size());
  for (size_t j = 0; j < jammers.size(); ++j) {
    width[j + 1] = std::max(jammers[j].size(), cell(0, j).size());
    for (size_t i = 0; i < collectors.size(); ++i)
      width[j + 1] = std::max(width[j + 1], cell(i, j).size());
  }
  auto pad = [](const std::string& s, size_t w) { return s + std::string(w - s.size(), ' '); };
  std::ostringstream out;
  out << (metric == "sr" ? "SR" : "mission score (DR of a successful mission, else 0)")
      << " of each collector (row) against each jammer (column), " << options.episodes
      << " episodes per cell, seed " << options.seed << ", 95% intervals\n\n"
      << pad("collector", width[0]);
  for (size_t j = 0; j < jammers.size(); ++j) out << "  " << pad(jammers[j], width[j + 1]);
  out << "\n";
  for (size_t i = 0; i < collectors.size(); ++i) {
    out << pad(collectors[i], width[0]);
    for (size_t j = 0; j < jammers.size(); ++j) out << "  " << pad(cell(i, j), width[j + 1]);
    out << "\n";
  }
  return out.str();
}

// h2h's own options, besides the config keys and the episode options.
po::options_description h2h_options() {
  po::options_description desc("h2h options");
  desc.add_options()("collectors", po::value<std::string>(),
                     "comma-separated collectors (checkpoints or scripted names; required)")(
      "jammers", po::value<std::string>(),
      "comma-separated jammers (checkpoints, scripted names, none, or a mixture A:w+B:w; "
      "required)")("metric", po::value<std::string>(),
                   "score (success x DR, default) | sr (success)")(
      "out", po::value<std::string>(), "also write the CSV to this file")(
      "csv", "print the CSV (payoff.csv's format) instead of the table")(
      "json", "print one JSON object (means, standard errors, 95% intervals, provenance)");
  add_episode_options(desc, "episodes per cell (default 1000)");
  return desc;
}

// --out names a file whose directory exists and can be written (checked on the root, whose
// host alone writes it).
void check_out_file(const po::variables_map& vm, bool root) {
  if (vm.count("out") && std::filesystem::is_directory(vm["out"].as<std::string>()))
    throw UsageError("option 'out': '" + vm["out"].as<std::string>() +
                     "' is a directory; give a file (DIR/payoff.csv)");
  if (vm.count("out") && root) {
    std::filesystem::path parent = std::filesystem::path(vm["out"].as<std::string>()).parent_path();
    if (!parent.empty() && !std::filesystem::is_directory(parent))
      throw UsageError("option 'out': directory '" + parent.string() + "' does not exist");
    ensure_writable_parent(vm["out"].as<std::string>());
  }
}

// Each cell's mean, standard error and 95% interval (eval's: Wilson for a rate, the
// percentile bootstrap of the mean for the score), in a matrix of R rows and C columns.
struct CellFigures {
  std::vector<std::vector<double>> mean, se;
  std::vector<std::vector<Interval>> ci;
};

CellFigures cell_figures(const std::vector<std::vector<FinishedEpisode>>& cells, size_t R, size_t C,
                         const std::string& metric, uint64_t seed) {
  CellFigures f;
  f.mean.assign(R, std::vector<double>(C));
  f.se = f.mean;
  f.ci.assign(R, std::vector<Interval>(C));
  for (size_t cell = 0; cell < cells.size(); ++cell) {
    const size_t i = cell / C, j = cell % C;
    std::vector<double> v;
    for (const FinishedEpisode& e : cells[cell]) v.push_back(cell_value(e.metrics, metric));
    f.mean[i][j] = sample_mean(v);
    f.se[i][j] = standard_error(v);
    int64_t successes = 0;
    for (double x : v) successes += x > 0.5;
    f.ci[i][j] = metric == "sr" ? wilson_interval(successes, static_cast<int64_t>(v.size()))
                                : bootstrap_mean_interval(v, seed);
  }
  return f;
}

}  // namespace

int cmd_h2h(int argc, char** argv) {
  po::options_description desc = h2h_options();
  po::variables_map vm;
  if (!parse_command_line(argc, argv, "h2h", kH2hUsage, desc, vm)) return 0;
  if (!vm.count("collectors")) throw UsageError("missing --collectors A,B,...");
  if (!vm.count("jammers")) throw UsageError("missing --jammers X,Y,...");
  const auto collector_list = player_list(vm["collectors"].as<std::string>(), "collectors");
  const auto jammer_list = player_list(vm["jammers"].as<std::string>(), "jammers");
  std::vector<std::string> collectors, jammers;  // the labels of the rows and columns
  for (const auto& [label, mixture] : collector_list) {
    if (mixture.empty()) throw UsageError("option 'collectors': 'none' is not a collector");
    collectors.push_back(label);
  }
  for (const auto& entry : jammer_list) jammers.push_back(entry.first);
  const std::string metric = vm.count("metric") ? vm["metric"].as<std::string>() : "score";
  if (metric != "score" && metric != "sr")
    throw UsageError("option 'metric': must be score or sr (got '" + metric + "')");

  const ScenarioConfig config = with_scenario_keys(vm, preset_from(vm, "jammer"));
  ScenarioConfig no_jammer = config;
  no_jammer.jammer_enabled = false;  // the scenario without its jammer (as `eval --jammer none`)
  for (const std::string& j : jammers)
    if (j != "none" && !config.has_jammer())
      throw UsageError("--jammers " + j + " needs scenario.name=jammer");

  const bool root = parallel::world().is_root();
  check_out_file(vm, root);
  EvalOptions options = eval_options_from(vm, 1000);
  auto policy_seed = [&](Role role, size_t index) {
    return derive_seed(options.seed,
                       seed_stream::kHeadToHeadPlayers + 2 * index + (role == Role::kJammer));
  };
  // Fresh policies per cell (a scripted random policy then plays every cell alike); the
  // members' seeds follow the row or column and the member's place in its mixture.
  auto load_player = [&](Role role, size_t index) {
    const Mixture& m = (role == Role::kCollector ? collector_list : jammer_list)[index].second;
    return load_players(m, role, config,
                        [&](size_t k) { return policy_seed(role, index) + 7919 * k; });
  };
  // Loads every policy once up front, so a bad entry fails before any evaluation.
  for (size_t i = 0; i < collectors.size(); ++i) load_player(Role::kCollector, i);
  for (size_t j = 0; j < jammers.size(); ++j) load_player(Role::kJammer, j);

  const size_t R = collectors.size(), C = jammers.size();
  Progress progress;
  // Plays episodes [first, end) of cell (i, j) = i * C + j.
  auto play = [&](int64_t cell, int64_t first, int64_t end) {
    const size_t i = static_cast<size_t>(cell) / C, j = static_cast<size_t>(cell) % C;
    const bool none = jammer_list[j].second.empty();
    const ScenarioConfig& cell_config = none ? no_jammer : config;
    const LoadedMixture c =
        load_players(collector_list[i].second, Role::kCollector, cell_config,
                     [&](size_t k) { return policy_seed(Role::kCollector, i) + 7919 * k; });
    const LoadedMixture jp = load_player(Role::kJammer, j);
    EvalOptions slice = options;
    slice.first_episode = first;
    slice.end_episode = end;
    slice.progress = [&](int64_t done, int64_t total) {
      progress.update("h2h cell " + std::to_string(cell + 1) + "/" + std::to_string(R * C) + " (" +
                          collectors[i] + " vs " + jammers[j] + "): " + std::to_string(done) + "/" +
                          std::to_string(total) + " episodes, " +
                          Progress::duration(progress.elapsed_s()),
                      done == total);
    };
    return evaluate(cell_config, c.side, jp.side, slice);
  };
  // Under MPI every rank plays its slice of every cell; the root gets all the episodes.
  const std::vector<std::vector<FinishedEpisode>> cells =
      evaluate_cells_shared(static_cast<int64_t>(R * C), options.episodes, play);
  const CellFigures f = cell_figures(cells, R, C, metric, options.seed);
  progress.done();
  if (!root) return 0;
  const std::string csv = payoff_csv(collectors, jammers, f.mean, f.se);
  if (vm.count("out")) write_file_atomic(vm["out"].as<std::string>(), csv);
  std::vector<std::vector<nlohmann::json>> ci_json(R, std::vector<nlohmann::json>(C));
  for (size_t i = 0; i < R; ++i)
    for (size_t j = 0; j < C; ++j) ci_json[i][j] = {f.ci[i][j].lo, f.ci[i][j].hi};
  if (vm.count("json")) {
    const nlohmann::json j = {
        {"metric", metric},
        {"collectors", collectors},
        {"jammers", jammers},
        {"mean", f.mean},
        {"se", f.se},
        {"ci", ci_json},
        {"provenance", provenance("h2h", config, options.seed, options.episodes,
                                  {{"collectors", collectors}, {"jammers", jammers}})}};
    std::cout << j.dump(2) << "\n";
  } else if (vm.count("csv")) {
    std::cout << csv;
  } else {
    std::cout << payoff_table(collectors, jammers, f.mean, f.ci, metric, options);
  }
  return 0;
}

}  // namespace uavarena::cli

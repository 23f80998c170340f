// uavarena robustness: each compared player's worst case and mean over a held-out set of
// opponents (fixed ones and fresh best responses trained after the fact), every cell on the
// same episodes (analysis/robustness.h).
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "analysis/exploit.h"
#include "analysis/robustness.h"
#include "arena/rng.h"
#include "cli/commands.h"
#include "cli/options.h"
#include "cli/policies.h"
#include "cli/progress.h"
#include "core/atomic_file.h"
#include "core/seed_streams.h"
#include "league/league.h"
#include "parallel/comm.h"
#include "players/provenance.h"

namespace uavarena::cli {
namespace {

const char* kRobustnessUsage =
    "[--collectors A,B,...] [--jammers X,Y,...] [--league DIR] --out DIR [options]\n\n"
    "Each compared player (--collectors, --jammers; --league adds that league's final Nash\n"
    "collector and jammer) plays a held-out set of the other role: the fixed opponents\n"
    "(--held-out-jammers / --held-out-collectors, and every trained member of each\n"
    "--held-out-league) and fresh best responses (BRs), --br-seeds per compared player,\n"
    "trained after the fact through the best-response oracle with the role's recipe, each\n"
    "snapshotted after every budget of --br-budget. Every BR is in the held-out set of every\n"
    "compared player of its target's role. Every cell plays the same --episodes episodes.\n"
    "Prints each player's worst case (a collector's lowest mission score; a jammer's highest\n"
    "score a collector reaches against it) and mean with 95% intervals, and the score of each\n"
    "player against its own BRs at each budget (has the BR levelled off?). Under mpirun the\n"
    "BR trainings are spread over the ranks and every cell's episodes are shared.\n\n"
    "DIR receives settings.json, br/<job>/ (the BRs), cells.csv and result.json\n"
    "(analysis/robustness.h); --resume keeps the BRs already trained.";

std::vector<RobustnessPlayer> player_list(const po::variables_map& vm, const char* option) {
  std::vector<RobustnessPlayer> out;
  if (!vm.count(option)) return out;
  try {
    for (auto& [label, mixture] : parse_player_list(vm[option].as<std::string>())) {
      if (mixture.empty()) throw std::invalid_argument("'none' is not a player here");
      out.push_back({label, mixture});
    }
  } catch (const std::invalid_argument& e) {
    throw UsageError("option '" + std::string(option) + "': " + e.what());
  }
  return out;
}

std::string figure_text(const nlohmann::json& f) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%.3f [%.3f, %.3f]", f.at("score").get<double>(),
                f.at("score_ci")[0].get<double>(), f.at("score_ci")[1].get<double>());
  return buf;
}

void print_result(const nlohmann::json& r) {
  for (const char* role : {"collector", "jammer"}) {
    bool any = false;
    for (const auto& p : r.at("players")) any |= p.at("role") == role;
    if (!any) continue;
    std::printf("\ncompared %ss (mission score over %lld common episodes per cell; %s)\n", role,
                r.at("episodes").get<long long>(),
                std::string(role) == "collector" ? "worst = the lowest" : "worst = the highest");
    std::printf(
        "| player | worst case | against | worst fixed | worst BR | mean over held-out |\n"
        "|---|---|---|---|---|---|\n");
    for (const auto& p : r.at("players")) {
      if (p.at("role") != role) continue;
      const auto& k = p.at("worst_by_kind");
      std::printf("| %s | %s | %s | %s | %s | %s (%d opponents) |\n",
                  p.at("label").get<std::string>().c_str(), figure_text(p.at("worst")).c_str(),
                  p.at("worst").at("opponent").get<std::string>().c_str(),
                  k.contains("fixed") ? figure_text(k.at("fixed")).c_str() : "-",
                  k.contains("best_response") ? figure_text(k.at("best_response")).c_str() : "-",
                  figure_text(p.at("mean")).c_str(), p.at("mean").at("opponents").get<int>());
    }
    std::printf("\nagainst its own BRs, by budget (seed: score [95%% interval]):\n");
    for (const auto& p : r.at("players")) {
      if (p.at("role") != role) continue;
      std::printf("  %s:", p.at("label").get<std::string>().c_str());
      for (const auto& c : p.at("curve"))
        std::printf("  s%d@%lld %s", c.at("seed").get<int>(), c.at("budget_steps").get<long long>(),
                    figure_text(c).c_str());
      std::printf("\n");
    }
  }
}

// robustness's own options, besides the config keys.
po::options_description robustness_options() {
  po::options_description desc("robustness options");
  desc.add_options()("collectors", po::value<std::string>(),
                     "compared collectors, separated by ',' (a policy or an A:w+B:w mixture)")(
      "jammers", po::value<std::string>(), "compared jammers, separated by ','")(
      "league", po::value<std::string>(),
      "add this league's final Nash collector and Nash jammer to the compared players")(
      "league-role", po::value<std::string>()->default_value("both", ""),
      "with --league: add its Nash collector, its Nash jammer, or both (default)")(
      "league-generations", po::value<std::string>(),
      "with --league: the Nash collector and jammer of each of these generations instead "
      "(comma-separated; labels 'league Nash collector gN'), for report --robustness")(
      "held-out-collectors", po::value<std::string>()->default_value("greedy,evade", ""),
      "fixed held-out collectors (default greedy,evade)")(
      "held-out-jammers", po::value<std::string>()->default_value("chase,guard,intercept", ""),
      "fixed held-out jammers (default chase,guard,intercept; random draws differ with the number "
      "of ranks)")(
      "held-out-league", po::value<std::vector<std::string>>()->composing(),
      "a league directory whose trained members (generation >= 1) join the held-out sets "
      "(repeatable)")("br-budget",
                      po::value<std::string>()->default_value("50000,150000,400000", ""),
                      "learner steps of each BR; a list snapshots one training after each (default "
                      "50000,150000,400000)")(
      "br-seeds", po::value<std::string>()->default_value("2", ""),
      "BRs trained against each compared player, with different seeds (default 2)")(
      "br-teacher-collector", po::value<std::string>()->default_value("evade", ""),
      "a collector BR imitates this policy, or none (default evade)")(
      "br-teacher-jammer", po::value<std::string>()->default_value("intercept", ""),
      "a jammer BR imitates this policy, or none (default intercept)")(
      "br-init-collector", po::value<std::string>(),
      "a collector BR starts from this checkpoint's weights (default: from scratch)")(
      "br-init-jammer", po::value<std::string>(),
      "a jammer BR starts from this checkpoint's weights (default: from scratch)")(
      "episodes", po::value<std::string>(), "episodes per cell (default 1000)")(
      "eval-seed", po::value<std::string>(), "seed of the evaluation episodes (default: derived)")(
      "worlds", po::value<std::string>(), "worlds stepped together while evaluating (default 16)")(
      "out", po::value<std::string>(), "output directory (required)")(
      "resume", "keep the BRs already trained in --out")("json", "print result.json");
  add_training_key_groups(desc, "training config keys (the BRs)");
  return desc;
}

// --league (its Nash players join the compared ones, per generation with
// --league-generations) and --held-out-league (its trained members join the held-out sets).
void add_league_players(const po::variables_map& vm, RobustnessSettings& s) {
  try {
    if (vm.count("league")) {
      const std::string dir = vm["league"].as<std::string>();
      const LeagueState state = load_league(dir);
      const std::string which = vm["league-role"].as<std::string>();
      if (which != "both" && which != "collector" && which != "jammer")
        throw UsageError("option 'league-role': must be collector, jammer or both (got '" + which +
                         "')");
      const bool collector = which != "jammer", jammer = which != "collector";
      if (!vm.count("league-generations")) {
        if (collector)
          s.collectors.push_back(
              {"league Nash collector", league_mixture(state, dir, Role::kCollector, "nash")});
        if (jammer)
          s.jammers.push_back(
              {"league Nash jammer", league_mixture(state, dir, Role::kJammer, "nash")});
      } else {
        const std::string text = vm["league-generations"].as<std::string>();
        const std::vector<int64_t> generations = parse_int_list(text);
        if (generations.empty())
          throw UsageError(
              "option 'league-generations': expected generations, comma-separated "
              "(got '" +
              text + "')");
        for (int64_t g : generations) {
          const std::string n = std::to_string(g);
          if (collector)
            s.collectors.push_back(
                {"league Nash collector g" + n,
                 league_mixture(state, dir, Role::kCollector, "nash", static_cast<int>(g))});
          if (jammer)
            s.jammers.push_back(
                {"league Nash jammer g" + n,
                 league_mixture(state, dir, Role::kJammer, "nash", static_cast<int>(g))});
        }
      }
    } else if (vm.count("league-generations")) {
      throw UsageError("option 'league-generations' needs --league DIR");
    }
    if (vm.count("held-out-league"))
      for (const std::string& dir : vm["held-out-league"].as<std::vector<std::string>>()) {
        const LeagueState state = load_league(dir);
        const std::string name = std::filesystem::path(dir).lexically_normal().filename().string();
        for (Role role : {Role::kCollector, Role::kJammer})
          for (const PoolMember& m : state.pool(role)) {
            if (m.generation == 0) continue;  // the initial members are named policies
            // Only opponents of a compared player (nothing else to load or play).
            if ((role == Role::kCollector ? s.jammers : s.collectors).empty()) continue;
            Mixture mix;
            mix.entries.push_back({dir + "/" + m.checkpoint, 1.0, m.id});
            (role == Role::kCollector ? s.held_out_collectors : s.held_out_jammers)
                .push_back({name + ":" + m.id, mix});
          }
      }
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("option 'league': ") + e.what());
  }
}

// The BRs: --br-budget, --br-seeds, their teachers, recipes and warm starts.
void set_best_responses(const po::variables_map& vm, RobustnessSettings& s) {
  const std::string text = vm["br-budget"].as<std::string>();
  const std::vector<int64_t> budgets = parse_int_list(text);
  if (budgets.empty())
    throw UsageError("option 'br-budget': expected learner steps, comma-separated (got '" + text +
                     "')");
  s.budgets.assign(budgets.begin(), budgets.end());
  s.br_seeds = static_cast<int>(int_option(vm, "br-seeds", 2, 0));
  s.collector_response.teacher = vm["br-teacher-collector"].as<std::string>();
  s.jammer_response.teacher = vm["br-teacher-jammer"].as<std::string>();
  // The BRs' recipes (league/best_response.h), but a key given here wins.
  for (ResponseTraining* r : {&s.collector_response, &s.jammer_response}) {
    IniPairs kept;
    for (const auto& entry : r->recipe)
      if (!vm.count(entry.first)) kept.push_back(entry);
    r->recipe = kept;
    r->none_share = 0;  // a BR plays only its target
  }
  if (vm.count("br-init-collector"))
    s.collector_br_init = vm["br-init-collector"].as<std::string>();
  if (vm.count("br-init-jammer")) s.jammer_br_init = vm["br-init-jammer"].as<std::string>();
  for (const auto& [teacher, role] : {std::pair{s.collector_response.teacher, Role::kCollector},
                                      std::pair{s.jammer_response.teacher, Role::kJammer}})
    if (teacher != "none") load_policy_option(teacher, role, s.scenario, s.seed);
}

// The progress line of the BRs' trainings and of the cells, and the log lines between them.
RobustnessHooks progress_hooks(Progress& progress) {
  RobustnessHooks hooks;
  hooks.on_log = [&progress](const std::string& line) {
    progress.done();
    std::fprintf(stderr, "robustness: %s\n", line.c_str());
  };
  hooks.on_train_progress = [&progress](const std::string& job, const TrainProgress& p) {
    char line[256];
    std::snprintf(line, sizeof line, "robustness: train %s: %lld/%lld steps, %.0f steps/s, ETA %s",
                  job.c_str(), p.steps, p.total_steps, p.steps_per_s,
                  Progress::duration(p.eta_s).c_str());
    progress.update(line);
  };
  hooks.on_eval_progress = [&progress](int64_t cell, int64_t cells) {
    progress.update("robustness: evaluating cell " + std::to_string(cell + 1) + "/" +
                    std::to_string(cells));
  };
  return hooks;
}

// Which files the compared and fixed held-out players were (the BRs are under --out/br).
nlohmann::json player_records(const RobustnessSettings& s) {
  nlohmann::json policies = nlohmann::json::array();
  for_each_player(s, [&](const RobustnessPlayer& p, Role role) {
    const LoadedMixture loaded =
        load_players(p.mixture, role, s.scenario, [](size_t) { return 1; });
    for (const nlohmann::json& r : side_records(loaded.side, role_name(role)))
      policies.push_back(r);
  });
  return policies;
}

}  // namespace

int cmd_robustness(int argc, char** argv) {
  po::options_description desc = robustness_options();
  po::variables_map vm;
  if (!parse_command_line(argc, argv, "robustness", kRobustnessUsage, desc, vm)) return 0;
  if (!vm.count("out")) throw UsageError("missing --out DIR");
  const std::string out = vm["out"].as<std::string>();
  for (const char* key : {"train.role", "train.total_steps"})
    if (vm.count(key))
      throw UsageError(std::string("config key '") + key +
                       "' is set by robustness (the BR's role; --br-budget)");

  RobustnessSettings s;
  s.scenario = with_scenario_keys(vm, preset_from(vm, "jammer"));
  if (!s.scenario.has_jammer())
    throw UsageError("config key 'scenario.name': robustness needs a scenario with a jammer");
  apply_keys(vm, train_keys(), s.train);
  s.seed = seed_from(vm);
  s.collectors = player_list(vm, "collectors");
  s.jammers = player_list(vm, "jammers");
  s.held_out_collectors = player_list(vm, "held-out-collectors");
  s.held_out_jammers = player_list(vm, "held-out-jammers");
  add_league_players(vm, s);
  set_best_responses(vm, s);
  const EvalOptions eval = eval_options_from(vm, 1000);
  s.episodes = eval.episodes;
  s.eval_worlds = eval.worlds;
  s.eval_seed = vm.count("eval-seed") ? static_cast<uint64_t>(int_option(vm, "eval-seed", 0, 1))
                                      : derive_seed(s.seed, seed_stream::kRobustnessEval);
  // Each compared and held-out player loads here, so that bad input fails before --out exists.
  for_each_player(s, [&](const RobustnessPlayer& p, Role role) {
    load_players(p.mixture, role, s.scenario, [](size_t) { return 1; });
  });

  Progress progress;
  const RobustnessHooks hooks = progress_hooks(progress);
  nlohmann::json result;
  try {
    result = run_robustness(s, out, vm.count("resume") > 0, hooks);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  progress.done();
  if (!parallel::world().is_root()) return 0;
  result["provenance"] = provenance("robustness", s.scenario, s.eval_seed, s.episodes, {});
  result["provenance"]["policies"] = player_records(s);
  write_file_atomic(out + "/result.json", result.dump(2) + "\n");
  if (vm.count("json")) {
    std::cout << result.dump(2) << "\n";
    return 0;
  }
  print_result(result);
  std::printf("\nwrote %s/result.json, cells.csv, br/\n", out.c_str());
  return 0;
}

}  // namespace uavarena::cli

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <set>

#include "cli/commands.h"
#include "cli/options.h"
#include "cli/policies.h"
#include "cli/progress.h"
#include "core/atomic_file.h"
#include "league/league.h"
#include "parallel/comm.h"

namespace uavarena::cli {
namespace {

const char* kLeagueUsage =
    "--config FILE.ini --out DIR [--resume] [--section.key=value ...]\n\n"
    "Alternates collector and jammer D3QN training against pools of past opponents (see\n"
    "league/league.h). Generation 0 is league.initial_collector vs league.initial_jammer\n"
    "(one or more members each, comma-separated); each generation g >= 1 trains a new\n"
    "collector against the jammer meta-strategy and a new jammer against the collector\n"
    "meta-strategy (both from the payoff matrix after generation g-1), then evaluates only\n"
    "the new row and column, league.eval_episodes episodes per cell with the same seeds in\n"
    "every cell.\n\n"
    "The scenario is the jammer scenario (scenario.name defaults to jammer here).\n"
    "train.* and d3qn.* keys set the hyperparameters shared by every training; what differs\n"
    "by role is in league.collector_* and league.jammer_* (budget, exploration, teacher and\n"
    "imitation, warm start, none_share): each new member imitates the pool's strongest member\n"
    "of its role against its opponents unless league.<role>_teacher says otherwise.\n\n"
    "Each role has a recipe: its own values of any train.*, d3qn.*, reward.*, jammer_reward.*\n"
    "or obs.* key, for its trainings only, as league.collector.KEY and league.jammer.KEY (in\n"
    "an INI file: a [league.collector] section holding d3qn.gamma = 0.999, ...). A recipe\n"
    "starts from the role's best measured recipe (league/best_response.h); a key set in the\n"
    "shared [train], [d3qn] or scenario sections overrides that default, and a recipe key\n"
    "overrides both. The manifest records each role's recipe and --resume refuses a change.\n\n"
    "league.exploiters = N adds N exploiters per generation and role, each trained only\n"
    "against the other role's league.exploiter_target (its newest main member, or its Nash\n"
    "support). The trainings of a generation run in parallel over MPI ranks.\n\n"
    "DIR receives manifest.json (the whole state), payoff.csv (means, then standard errors\n"
    "in columns se:<jammer>), meta/gen_NNN.json, policies/<id>.pt (+ .json) and league.log.\n"
    "--resume continues a killed league from DIR/manifest.json (config from the manifest;\n"
    "league.generations may be raised to extend a finished league).";

std::string weight_text(const std::vector<double>& w, const std::vector<PoolMember>& pool) {
  std::string out;
  for (size_t i = 0; i < w.size() && i < pool.size(); ++i) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%s:%.3f", out.empty() ? "" : " ", pool[i].id.c_str(), w[i]);
    out += buf;
  }
  return out;
}

// The hidden options league.collector.KEY and league.jammer.KEY: every train, d3qn, reward,
// jammer_reward and obs key a recipe may set (kLeagueUsage describes them).
po::options_description recipe_key_options() {
  po::options_description out("role recipe keys");
  auto add = [&](const std::string& key) {
    for (Role role : {Role::kCollector, Role::kJammer})
      out.add_options()((recipe_prefix(role) + key).c_str(), po::value<std::string>(), "");
  };
  for (const auto& key : train_keys().keys())
    if (std::find(keys_set_per_response().begin(), keys_set_per_response().end(), key.name) ==
        keys_set_per_response().end())
      add(key.name);
  for (const auto& key : scenario_keys().keys())
    for (const char* p : {"reward.", "jammer_reward.", "obs."})
      if (key.name.rfind(p, 0) == 0) add(key.name);
  return out;
}

// The roles' recipes: a new league starts from each role's best measured recipe without the
// keys the shared sections set (those apply to both roles); the recipe keys given go on top.
void apply_recipe_keys(const po::variables_map& vm, LeagueConfig& league, bool new_league) {
  for (Role role : {Role::kCollector, Role::kJammer}) {
    ResponseTraining& t = role == Role::kCollector ? league.collector : league.jammer;
    if (new_league) {
      IniPairs kept;
      for (const auto& entry : t.recipe)
        if (!vm.count(entry.first)) kept.push_back(entry);
      t.recipe = kept;
    }
    const std::string prefix = recipe_prefix(role);
    for (const auto& [name, value] : vm) {
      if (name.rfind(prefix, 0) != 0 || value.defaulted()) continue;
      const std::string key = name.substr(prefix.size()), text = value.as<std::string>();
      if (auto err = recipe_entry_error(prefix, key, text)) throw UsageError(*err);
      set_recipe_entry(league, role, key, text);
    }
  }
}

// The progress line of the trainings and cells, the log lines between them, and each
// member's held-out evaluation against its training opponents.
LeagueHooks league_hooks(Progress& progress, const LeagueSettings& settings) {
  const int G = settings.league.generations;
  LeagueHooks hooks;
  hooks.on_log = [&progress](const std::string& line) {
    progress.done();
    std::fprintf(stderr, "league: %s\n", line.c_str());
    std::fflush(stderr);
  };
  hooks.on_train_progress = [&progress, G](const std::string& id, const TrainProgress& p) {
    char line[320];
    const int generation = std::atoi(id.c_str() + 1);  // "c3" and "c3b": 3
    // Under MPI the other ranks' trainings run alongside and log when done.
    const std::string elsewhere =
        parallel::world().size() > 1
            ? " (on rank 0; " + std::to_string(parallel::world().size() - 1) + " more rank(s))"
            : "";
    std::snprintf(line, sizeof line,
                  "league gen %d/%d: train %s%s: %lld/%lld steps, %.0f steps/s, %s SR %.3f DR "
                  "%.3f (last 100), eps %.3f, ETA %s",
                  generation, G, id.c_str(), elsewhere.c_str(), p.steps, p.total_steps,
                  p.steps_per_s, id.front() == 'j' ? "collector's" : "its", p.recent_sr,
                  p.recent_dr, p.epsilon, Progress::duration(p.eta_s).c_str());
    progress.update(line);
  };
  hooks.held_out_evaluator = [episodes = settings.league.eval_episodes](
                                 Role role, const ScenarioConfig& scenario,
                                 const Mixture& opponents, uint64_t eval_seed) -> TrainEvaluator {
    return [scenario, role, opponents, eval_seed, episodes](Policy& greedy) {
      const Role other = role == Role::kCollector ? Role::kJammer : Role::kCollector;
      // Fresh opponents: scripted members keep state, and the training's must not move.
      const LoadedMixture against = load_mixture(
          opponents, other, scenario, [eval_seed](size_t k) { return eval_seed + 1000 * (k + 1); });
      EvalOptions eval;
      eval.episodes = episodes;
      eval.seed = eval_seed;
      eval.worlds = 16;
      return held_out_evaluation(scenario, role, greedy, against.side, eval);
    };
  };
  hooks.on_eval_progress = [&progress](int row, int col, int64_t done, int64_t total) {
    char line[200];
    std::snprintf(line, sizeof line,
                  "league: eval cell (collector %d, jammer %d of the pools): %lld/%lld episodes",
                  row, col, static_cast<long long>(done), static_cast<long long>(total));
    progress.update(line, done == total);
  };

  return hooks;
}

// The pools, the payoff matrix and the final meta-strategies as tables.
void print_league(const LeagueState& state, const LeagueSettings& settings,
                  const std::string& out) {
  const int G = settings.league.generations;
  const bool have_meta = !state.generations.empty();
  const GenerationRecord* last = have_meta ? &state.generations.back() : nullptr;
  std::printf("%-10s %-5s %10s %-7s %10s %5s %8s  %s\n", "pool", "id", "generation", "parent",
              "budget", "warm", "weight", "policy");
  for (Role role : {Role::kCollector, Role::kJammer}) {
    const std::vector<PoolMember>& pool =
        role == Role::kCollector ? state.collectors : state.jammers;
    for (size_t i = 0; i < pool.size(); ++i) {
      const PoolMember& m = pool[i];
      double w = last ? (role == Role::kCollector ? last->collectors : last->jammers)[i] : 0.0;
      std::string policy = m.scripted.empty() ? m.checkpoint : "scripted " + m.scripted;
      std::printf("%-10s %-5s %10d %-7s %10lld %5s %8.4f  %s\n", role_name(role), m.id.c_str(),
                  m.generation, m.parent.empty() ? "-" : m.parent.c_str(), m.budget_steps,
                  m.warm_started ? "yes" : "no", w, policy.c_str());
    }
  }
  if (last) {
    std::printf(
        "\npayoff (mean %s over %lld episodes per cell; rows collectors, columns jammers):\n",
        settings.league.payoff.c_str(), settings.league.eval_episodes);
    std::printf("%6s", "");
    for (const PoolMember& j : state.jammers) std::printf(" %8s", j.id.c_str());
    std::printf("\n");
    for (size_t i = 0; i < state.collectors.size(); ++i) {
      std::printf("%6s", state.collectors[i].id.c_str());
      for (const PayoffCell& c : state.payoff[i]) std::printf(" %8.4f", c.mean);
      std::printf("\n");
    }
    std::printf("\nfinal meta-strategies (%s, generation %d):\n  collectors %s\n  jammers    %s\n",
                last->meta_solver.c_str(), last->generation,
                weight_text(last->collectors, state.collectors).c_str(),
                weight_text(last->jammers, state.jammers).c_str());
    std::printf(
        "Nash value %.4f (Nash: collectors %s; jammers %s), NashConv of the meta-strategies "
        "%.4f\n",
        last->nash.value, weight_text(last->nash.row, state.collectors).c_str(),
        weight_text(last->nash.col, state.jammers).c_str(), last->nash_conv);
  }
  if (!state.complete())
    std::printf("league stopped at generation %d of %d (league.generations)\n",
                state.progress->generation, G);
  std::printf("wrote %s/manifest.json, payoff.csv, meta/, policies/, league.log\n", out.c_str());
}

}  // namespace

int cmd_league(int argc, char** argv) {
  po::options_description desc("league options");
  add_run_dir_options(desc, "league directory (required)",
                      "continue the league in --out from its manifest.json");
  add_key_group(desc, "league config keys", league_keys());
  add_training_key_groups(desc, "training config keys (every training of the league)");
  po::options_description recipe_options = recipe_key_options();
  po::variables_map vm;
  if (!parse_command_line(argc, argv, "league", kLeagueUsage, desc, vm, nullptr, &recipe_options))
    return 0;
  const std::string out = run_dir_from(vm);
  const bool resume = vm.count("resume") > 0;
  // The training keys the league sets per role (from league.collector_* and league.jammer_*).
  const std::set<std::string> kSetPerRole(keys_set_per_response().begin(),
                                          keys_set_per_response().end());
  for (const std::string& key : kSetPerRole)
    if (vm.count(key))
      throw UsageError("config key '" + key +
                       "' is set by the league for each role; use the league.collector_* and "
                       "league.jammer_* keys (budget, epsilon_start, teacher, demo_steps, "
                       "demo_noise, expert_weight, expert_margin, expert_decay, warm_start)");

  LeagueSettings settings;
  if (resume) {
    // The manifest's config, with the keys given here on top (run_league checks that only
    // keys that may change on resume do).
    // Under MPI only the root's host holds DIR: the root reads it, the others get its config.
    const parallel::Comm& comm = parallel::world();
    std::string ini;
    if (comm.is_root()) ini = to_ini(load_league(out).settings);
    comm.broadcast(ini);
    settings = settings_from_ini(ini, out + "/manifest.json (config_ini)");
    apply_keys(vm, scenario_keys(), settings.scenario);
    if (vm.count("seed")) settings.seed = seed_from(vm);
  } else {
    settings.scenario = preset_from(vm, "jammer");  // validate() below: it needs a jammer
    apply_keys(vm, scenario_keys(), settings.scenario);
    settings.seed = seed_from(vm);
  }
  apply_keys(vm, train_keys(), settings.train);
  apply_keys(vm, league_keys(), settings.league);
  apply_recipe_keys(vm, settings.league, /*new_league=*/!resume);
  if (auto err = validate(settings)) throw UsageError(*err);
  if (vm.count("print-config")) {  // the manifest's form, without the keys set per role
    IniPairs printed;
    for (auto& entry : ini_entries(settings))
      if (!kSetPerRole.count(entry.first)) printed.push_back(std::move(entry));
    print_config_if_asked(vm, format_ini(printed));
    return 0;
  }

  Progress progress;
  const LeagueHooks hooks = league_hooks(progress, settings);
  LeagueState state = run_league(settings, out, resume, hooks);
  progress.done();
  if (!parallel::world().is_root()) return 0;

  print_league(state, settings, out);
  return 0;
}

}  // namespace uavarena::cli

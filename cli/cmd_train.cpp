#include <filesystem>
#include <iostream>

#include "analysis/metrics.h"
#include "cli/commands.h"
#include "cli/options.h"
#include "cli/policies.h"
#include "cli/progress.h"
#include "core/seed_streams.h"
#include "players/evaluate.h"
#include "players/trainer.h"

namespace uavarena::cli {

namespace {

// Where the time went and the final held-out evaluation (the figures summary.json keeps, so
// that a run ends on what it reached).
void print_training_summary(const Trainer& trainer, bool jammer_role) {
  const TrainTimes& t = trainer.times();
  double total = std::max(t.total_s, 1e-9);
  std::printf(
      "time: arena %.1fs (%.1f%%), acting %.1fs (%.1f%%), replay %.1fs (%.1f%%), "
      "gradient updates %.1fs (%.1f%%), evaluation %.1fs, checkpoints %.1fs, total %.1fs\n",
      t.arena_s, 100 * t.arena_s / total, t.acting_s, 100 * t.acting_s / total, t.replay_s,
      100 * t.replay_s / total, t.update_s, 100 * t.update_s / total, t.eval_s, t.checkpoint_s,
      t.total_s);
  if (const nlohmann::json& e = trainer.last_eval(); e.is_object()) {
    auto figure = [&](const char* key) {
      if (!e.contains(key) || !e[key].is_number()) return std::string("n/a");
      char text[96];
      std::snprintf(text, sizeof text, "%.3f [%.3f, %.3f]", e[key].get<double>(),
                    e[key + std::string("_ci")][0].get<double>(),
                    e[key + std::string("_ci")][1].get<double>());
      return std::string(text);
    };
    std::printf("final evaluation (%d held-out episodes, 95%% intervals): SR %s, DR %s, %s %s\n",
                e.value("episodes", 0), figure("sr").c_str(), figure("dr").c_str(),
                jammer_role ? "jammer's score (1 - mission score)" : "mission score",
                figure("score").c_str());
  }
}

}  // namespace

int cmd_train(int argc, char** argv) {
  po::options_description desc("train options");
  add_run_dir_options(
      desc, "output directory (required)",
      "continue the run in --out from its last checkpoint, with the configuration saved in "
      "--out/config.ini (only train.total_steps and train.threads may change)");
  desc.add_options()("role", po::value<std::string>(), "collector | jammer (same as train.role)")(
      "collector", po::value<std::string>(),
      "collector policy or mixture the jammer trains against (jammer role)")(
      "jammer", po::value<std::string>(),
      "jammer policy or mixture the collector trains against (jammer scenario; default chase)");
  add_training_key_groups(desc, "training config keys");
  po::variables_map vm;
  if (!parse_command_line(argc, argv, "train", "--out DIR [options]", desc, vm)) return 0;
  const std::string out = run_dir_from(vm);
  bool restart_before_first_checkpoint = false;
  bool resume = vm.count("resume") > 0;
  if (resume && !std::filesystem::exists(out + "/resume.bin")) {
    // A run stopped before its first checkpoint has nothing to resume: --resume starts it
    // again in the same directory (as league and tune do), after its configuration is read.
    if (!std::filesystem::exists(out + "/train.csv"))
      throw UsageError("--resume: '" + out + "' holds no training run to resume (no resume.bin)");
    restart_before_first_checkpoint = true;
  }
  // A resumed run reads its configuration from the run directory: the keys not given here
  // take the run's values (keys given here must match them; see Trainer::run).
  if (resume && std::filesystem::exists(out + "/config.ini"))
    store_config_file(out + "/config.ini", desc, vm);
  TrainConfig train;
  apply_keys(vm, train_keys(), train);
  if (vm.count("role")) train.role = vm["role"].as<std::string>();
  // A jammer (trained, or given to train against) means the jammer scenario.
  ScenarioConfig config = scenario_from(vm, train.role == "jammer" ? "the trained jammer"
                                            : vm.count("jammer")   ? vm["jammer"].as<std::string>()
                                                                   : "");
  if (train.role == "jammer")
    apply_jammer_imitation_defaults(train, [&](const std::string& key) { return vm.count(key); });
  if (auto err = validate(train)) throw UsageError(train_keys().with_values(*err, train));
  const uint64_t seed = seed_from(vm);
  const bool jammer_role = train.role == "jammer";
  if (jammer_role && !config.has_jammer())
    throw UsageError("train.role=jammer needs scenario.name=jammer");
  if (train.lookahead_every > 0 && config.collector_count != 1)
    throw UsageError(
        "config key 'train.lookahead_every': the lookahead teacher needs one "
        "collector per world (collector.count = " +
        std::to_string(config.collector_count) + ")");
  if (print_config_if_asked(vm, run_config_ini(config, train, seed))) return 0;

  LoadedMixture opponents;
  if (jammer_role) {
    if (!vm.count("collector")) throw UsageError("train.role=jammer needs --collector POLICY");
    opponents =
        load_policy_option(vm["collector"].as<std::string>(), Role::kCollector, config, seed);
  } else if (config.has_jammer()) {
    std::string j = vm.count("jammer") ? vm["jammer"].as<std::string>() : "chase";
    opponents = load_policy_option(j, Role::kJammer, config, seed);
  }

  // Held-out evaluation episodes: a seed stream training never uses.
  EvalOptions eval;
  eval.episodes = train.eval_episodes;
  eval.seed = derive_seed(seed, seed_stream::kHeldOutEval);
  eval.worlds = 16;
  TrainEvaluator evaluator = [&](Policy& greedy) {
    return held_out_evaluation(config, jammer_role ? Role::kJammer : Role::kCollector, greedy,
                               opponents.side, eval);
  };

  Trainer trainer(config, train, opponents.side, out, seed, evaluator);
  if (restart_before_first_checkpoint) {
    // Every input is valid: drop what the stopped run wrote and start it again.
    std::cerr << "train: " << out << " never reached a checkpoint; starting the run again\n";
    for (const char* name : {"train.csv", "eval.csv", "config.ini", "policy.pt", "policy.json"})
      std::filesystem::remove(out + "/" + name);
    std::filesystem::remove_all(out + "/resume.replay");
    resume = false;
  }
  Progress progress;
  trainer.run(resume, [&](const TrainProgress& p) {
    char line[256];
    // SR and DR are always the collector's (a jammer's progress shows its opponent's).
    std::snprintf(line, sizeof line,
                  "train %s: %lld/%lld steps, %lld episodes, %.0f steps/s, %s SR %.3f DR %.3f "
                  "(last 100), eps %.3f, loss %.4f, ETA %s",
                  train.role.c_str(), p.steps, p.total_steps, p.episodes, p.steps_per_s,
                  jammer_role ? "collector's" : "its", p.recent_sr, p.recent_dr, p.epsilon,
                  p.last_loss, Progress::duration(p.eta_s).c_str());
    progress.update(line);
  });
  progress.done();
  print_training_summary(trainer, jammer_role);
  std::printf("wrote %s/policy.pt, train.csv, eval.csv, summary.json\n", out.c_str());
  return 0;
}

}  // namespace uavarena::cli

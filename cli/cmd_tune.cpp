// uavarena tune: NLopt over reward weights, for either role. Each evaluation trains a fresh
// policy of train.role with the candidate weights for a fixed budget (against the fixed
// opponent mixture tune.opponents, imitating tune.teacher when one is given), once per
// training seed, and scores the greedy policy on the same validation episodes (common random
// numbers); the objective is the mean over training seeds of the role's game value: the
// collector's mission score (or SR, DR), or for a jammer 1 minus the collector's. Every
// evaluation is logged (evals.csv) and --resume reuses them.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include "analysis/metrics.h"
#include "analysis/tuner.h"
#include "cli/commands.h"
#include "cli/options.h"
#include "cli/policies.h"
#include "cli/progress.h"
#include "core/atomic_file.h"
#include "core/seed_streams.h"
#include "core/text.h"
#include "league/best_response.h"
#include "parallel/comm.h"
#include "parallel/scratch.h"
#include "players/evaluate.h"
#include "players/mixture.h"
#include "players/policy_factory.h"
#include "players/trainer.h"

namespace uavarena::cli {
namespace {

struct TuneSettings {
  TuneConfig tuner;
  std::string params;  // "reward.data:1:40:10, reward.collision:1:30:10" (name:lo:hi:initial)
  std::string objective = "score";  // score | sr | dr (of the collector; a jammer gets 1 - it)
  std::string opponents = "auto";   // the other role's mixture; auto: chase or greedy, or none
  std::string teacher = "none";     // imitated by every training (ResponseTraining defaults)
  int train_seeds = 2;
  long long budget_steps = 50000;
  int eval_episodes = 100;
  long long eval_seed = 900001;
};

const KeyRegistry<TuneSettings>& tune_keys() {
  static const KeyRegistry<TuneSettings> keys = [] {
    KeyRegistry<TuneSettings> r;
    UAVARENA_CONFIG_KEY(r, "tune.algorithm", tuner.algorithm, "",
                        "LN_SBPLX | LN_COBYLA | LN_BOBYQA | GN_CRS2_LM | GN_ESCH");
    UAVARENA_CONFIG_KEY(r, "tune.local_algorithm", tuner.local_algorithm, "",
                        "local polish after a global one (empty: none)");
    UAVARENA_CONFIG_KEY(r, "tune.local_fraction", tuner.local_fraction, "",
                        "share of max_evals given to the polish");
    UAVARENA_CONFIG_KEY(r, "tune.max_evals", tuner.max_evals, "",
                        "evaluation budget (0 = unlimited)");
    UAVARENA_CONFIG_KEY(r, "tune.max_seconds", tuner.max_seconds, "",
                        "wall-time budget in seconds (0 = unlimited)");
    UAVARENA_CONFIG_KEY(r, "tune.params", params, "",
                        "weights to tune: 'key:lower:upper:initial, ...'");
    UAVARENA_CONFIG_KEY(
        r, "tune.objective", objective, "",
        "score (success x DR) | sr | dr, of the collector; a jammer maximises 1 minus it");
    UAVARENA_CONFIG_KEY(
        r, "tune.opponents", opponents, "",
        "fixed mixture of the other role ('A,B:0.5'); auto: chase against a collector, "
        "greedy against a jammer, none without a jammer");
    UAVARENA_CONFIG_KEY(
        r, "tune.teacher", teacher, "",
        "policy every training imitates (demonstrations and the large-margin loss, the "
        "best-response defaults), so that short budgets say something; none: plain RL");
    UAVARENA_CONFIG_KEY(r, "tune.train_seeds", train_seeds, "",
                        "trainings per evaluation (averaged)");
    UAVARENA_CONFIG_KEY(r, "tune.budget_steps", budget_steps, "", "learner steps per training");
    UAVARENA_CONFIG_KEY(r, "tune.eval_episodes", eval_episodes, "",
                        "validation episodes per training");
    UAVARENA_CONFIG_KEY(r, "tune.eval_seed", eval_seed, "", "seed of the validation episodes");
    return r;
  }();
  return keys;
}

std::vector<TuneParameter> parse_params(const std::string& text) {
  std::vector<TuneParameter> out;
  for (const std::string& item : split_list(text)) {
    if (item.empty()) continue;
    std::vector<std::string> f;
    std::stringstream parts(item);
    std::string part;
    while (std::getline(parts, part, ':')) f.push_back(part);
    if (f.size() != 4)
      throw UsageError("config key 'tune.params': '" + item + "' is not key:lower:upper:initial");
    if (!scenario_keys().find(f[0]))
      throw UsageError("config key 'tune.params': '" + f[0] + "' is not a scenario config key");
    TuneParameter p;
    p.name = f[0];
    try {
      p.lower = std::stod(f[1]), p.upper = std::stod(f[2]), p.initial = std::stod(f[3]);
    } catch (const std::exception&) {
      throw UsageError("config key 'tune.params': '" + item + "' has a bound that is not a number");
    }
    if (!(p.lower <= p.initial && p.initial <= p.upper))
      throw UsageError("config key 'tune.params': '" + item + "' needs lower <= initial <= upper");
    out.push_back(p);
  }
  if (out.empty()) throw UsageError("config key 'tune.params': no weights to tune");
  return out;
}

// Doubles between ranks as their bit patterns: exact, NaN included.
uint64_t double_bits(double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return bits;
}
double bits_double(uint64_t bits) {
  double v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

}  // namespace

// The first key whose value differs between two INI texts, skipping `may_change`; nothing
// when they agree.
static std::optional<std::string> first_changed_key(const std::string& a, const std::string& b,
                                                    const std::set<std::string>& may_change) {
  auto values = [&](const std::string& text) {
    std::map<std::string, std::string> out;
    for (const IniEntry& e : parse_ini(text, "tune.ini"))
      if (!may_change.count(e.key)) out[e.key] = canonical_config_value(e.value);
    return out;
  };
  const auto x = values(a), y = values(b);
  for (const auto& [key, value] : y)
    if (!x.count(key) || x.at(key) != value) return key;
  for (const auto& [key, value] : x)
    if (!y.count(key)) return key;
  return std::nullopt;
}

// One search's evaluations: each point's trainings (seed s on rank s % P), their scores
// gathered on the root, and the other ranks following the root's points.
struct TuneSearch {
  TuneSearch(const TuneSettings& settings, const ScenarioConfig& base, const TrainConfig& train,
             const Mixture& opponents, Role role, std::string out)
      : settings(settings),
        base(base),
        train(train),
        opponents(opponents),
        role(role),
        other(role == Role::kJammer ? Role::kCollector : Role::kJammer),
        out(std::move(out)) {}

  const TuneSettings& settings;
  const ScenarioConfig& base;
  const TrainConfig& train;
  const Mixture& opponents;
  Role role, other;
  std::string out;
  const parallel::Comm& comm = parallel::world();
  std::optional<parallel::ScratchDir> scratch;  // another rank trains in its own directory
  Progress progress;

  // The score of training seed s at the point `config` (evaluation `id`); the root keeps the
  // policy (not the replay), for held-out checks of any point.
  double train_seed(const ScenarioConfig& config, int id, int s) {
    std::string dir = (scratch ? scratch->path() : out) + "/eval_" + std::to_string(id) + "_seed" +
                      std::to_string(s);
    std::filesystem::remove_all(dir);  // a training of an evaluation that never finished
    EvalOptions eval;
    eval.episodes = settings.eval_episodes;
    eval.seed = static_cast<uint64_t>(settings.eval_seed);
    double score = 0;
    // Fresh opponents for the evaluation and for the training (scripted ones keep state).
    auto member_seed = [&](size_t k) {
      return derive_seed(settings.tuner.seed, seed_stream::kTuneOpponents + k);
    };
    TrainEvaluator evaluator = [&](Policy& greedy) {
      LoadedMixture against = load_mixture(opponents, other, config, member_seed);
      const Side mine = Side::single(&greedy);
      MetricSummary m =
          summarize(metrics_of(evaluate(config, role == Role::kCollector ? mine : against.side,
                                        role == Role::kJammer ? mine : against.side, eval)));
      const double collector = settings.objective == "sr"   ? m.sr
                               : settings.objective == "dr" ? m.dr
                                                            : m.score;
      score = role == Role::kJammer ? 1.0 - collector : collector;
      return nlohmann::json::parse(to_json(m));
    };
    LoadedMixture training_opponents = load_mixture(opponents, other, config, member_seed);
    ResponseJob job;
    job.scenario = config;
    job.train = train;
    job.opponents = training_opponents.side;
    job.dir = dir;
    job.seed = derive_seed(settings.tuner.seed, seed_stream::kTuneTraining + s);
    job.evaluator = evaluator;
    train_response(job, /*resume=*/false, [&](const TrainProgress& p) {
      progress.update("tune: evaluation " + std::to_string(id) + ", training seed " +
                      std::to_string(s + 1) + "/" + std::to_string(settings.train_seeds) + ": " +
                      std::to_string(p.steps) + "/" + std::to_string(p.total_steps) + " steps");
    });
    if (comm.is_root()) {
      const std::string kept =
          out + "/policies/eval_" + std::to_string(id) + "_seed" + std::to_string(s);
      std::filesystem::create_directories(out + "/policies");
      write_file_atomic(kept + ".json", read_file(dir + "/policy.json"));
      write_file_atomic(kept + ".pt", read_file(dir + "/policy.pt"));
    }
    std::filesystem::remove_all(dir);  // keep the tuning directory small
    return score;
  }

  // This rank's trainings of point x as "s score" lines, or what a training threw.
  std::string train_share(const std::vector<double>& x, int id) {
    ScenarioConfig config = base;
    for (size_t k = 0; k < x.size(); ++k)
      if (auto err =
              scenario_keys().set(config, settings.tuner.params[k].name, round_trip_text(x[k])))
        throw std::runtime_error(*err);
    if (auto err = validate(config)) throw std::runtime_error(*err);
    std::ostringstream scores;
    for (int s = comm.rank(); s < settings.train_seeds; s += comm.size())
      scores << s << " " << double_bits(train_seed(config, id, s)) << "\n";
    return scores.str();
  }

  // Every rank computes its share; the root gathers the scores (in seed order) or the first
  // failure (which then ends the search as a failed objective, as in one process).
  std::vector<double> gather_scores(const std::vector<double>& x, int id) {
    std::string mine;
    try {
      parallel::test_exit_point("tune-eval");
      mine = "ok\n" + train_share(x, id);
    } catch (const std::exception& e) {
      if (comm.size() == 1) throw;
      mine = std::string("failed\n") + "rank " + std::to_string(comm.rank()) + ": " + e.what();
    }
    std::vector<double> scores(settings.train_seeds, std::nan(""));
    for (const std::string& part : comm.gather(mine)) {
      std::istringstream in(part);
      std::string status;
      std::getline(in, status);
      if (status != "ok") throw std::runtime_error(part.substr(part.find('\n') + 1));
      int s = 0;
      uint64_t bits = 0;
      while (in >> s >> bits) scores.at(s) = bits_double(bits);
    }
    return scores;
  }

  // Under MPI the root runs NLopt; the other ranks follow its evaluations (a broadcast of the
  // point, or of "stop" when the search is over).
  void follow_the_root() {
    while (true) {
      std::string command;
      comm.broadcast(command);
      if (command == "stop") return;
      std::istringstream in(command);
      int id = 0;
      in >> id;
      std::vector<double> x(settings.tuner.params.size());
      for (double& v : x) {
        uint64_t bits = 0;
        in >> bits;
        v = bits_double(bits);
      }
      gather_scores(x, id);
    }
  }

  // The root's objective: the point to the followers, then the mean score over the seeds.
  ObjectiveResult objective(const std::vector<double>& x, int id) {
    if (comm.size() > 1) {
      std::ostringstream command;
      command << id;
      for (double v : x) command << " " << double_bits(v);
      std::string text = command.str();
      comm.broadcast(text);
    }
    std::vector<double> scores = gather_scores(x, id);
    double mean = sample_mean(scores), se = standard_error(scores);
    ObjectiveResult r;
    r.score = mean;
    r.ci = {mean - kZ95 * se, mean + kZ95 * se};
    return r;
  }
};

bool is_tune_key(const std::string& key) {
  return tune_keys().find(key) != nullptr;
}

int cmd_tune(int argc, char** argv) {
  po::options_description desc("tune options");
  add_run_dir_options(desc, "output directory (required)",
                      "reuse the finished evaluations logged in --out");
  add_training_key_groups(desc, "training config keys");
  add_key_group(desc, "tuning config keys", tune_keys());
  po::variables_map vm;
  if (!parse_command_line(argc, argv, "tune", "--config FILE --out DIR [--resume]", desc, vm))
    return 0;
  const std::string out = run_dir_from(vm);
  // A resumed search reads its configuration from the run directory (as train and league do):
  // the keys not given here take the saved values; keys given must match them (below).
  const bool resume = vm.count("resume") > 0;
  const std::string saved_ini = out + "/config.ini";
  const bool has_saved = resume && std::filesystem::exists(saved_ini);
  if (has_saved) store_config_file(saved_ini, desc, vm);
  TrainConfig train;
  apply_keys(vm, train_keys(), train);
  ScenarioConfig base = scenario_from(vm, train.role == "jammer" ? "the trained jammer" : "");
  TuneSettings settings;
  apply_keys(vm, tune_keys(), settings);
  if (train.role != "collector" && train.role != "jammer")
    throw UsageError("config key 'train.role': must be collector or jammer");
  const Role role = train.role == "jammer" ? Role::kJammer : Role::kCollector;
  if (role == Role::kJammer && !base.has_jammer())
    throw UsageError("train.role=jammer needs scenario.name=jammer");
  const Role other = role == Role::kJammer ? Role::kCollector : Role::kJammer;
  if (settings.opponents == "auto")
    settings.opponents = !base.has_jammer() ? "none" : role == Role::kJammer ? "greedy" : "chase";
  const Mixture opponents = mixture_option("tune.opponents", settings.opponents);
  if (role == Role::kJammer && opponents.empty())
    throw UsageError("config key 'tune.opponents': a jammer needs collectors to play against");
  if (!base.has_jammer() && !opponents.empty())
    throw UsageError("config key 'tune.opponents': scenario '" + base.name +
                     "' has no jammer; use none");
  // Load once here so that a bad opponent or teacher fails before anything is written.
  load_players(opponents, other, base, [](size_t) { return 1; });
  if (settings.teacher != "none") {
    ResponseTraining r = default_response_training(role);
    r.steps = settings.budget_steps;
    r.teacher = settings.teacher;
    if (auto err = validate(r, "tune.")) throw UsageError(*err);
    load_policy(settings.teacher, role, base, 1);
    train = response_train_config(train, role, r, settings.teacher, train.init);
  }
  settings.tuner.params = parse_params(settings.params);
  settings.tuner.seed = seed_from(vm);
  // Resolved (the opponents named, a teacher's imitation in the training keys); read back by
  // --config it resolves to itself.
  const std::string given_ini = format_ini(with_seed(
      settings.tuner.seed,
      {scenario_keys().entries(base), train_keys().entries(train), tune_keys().entries(settings)}));
  if (settings.train_seeds < 1) throw UsageError("config key 'tune.train_seeds': must be >= 1");
  if (settings.budget_steps < 1) throw UsageError("config key 'tune.budget_steps': must be >= 1");
  if (settings.eval_episodes < 1) throw UsageError("config key 'tune.eval_episodes': must be >= 1");
  if (settings.objective != "score" && settings.objective != "sr" && settings.objective != "dr")
    throw UsageError("config key 'tune.objective': must be score, sr or dr");
  if (print_config_if_asked(vm, given_ini)) return 0;
  if (has_saved)
    if (auto key = first_changed_key(read_file(saved_ini), given_ini,
                                     {"tune.max_evals", "tune.max_seconds", "train.threads"}))
      throw UsageError("--resume: config key '" + *key + "' differs from " + saved_ini +
                       " (the search it resumes); only tune.max_evals, tune.max_seconds and "
                       "train.threads may change");
  train.total_steps = settings.budget_steps;
  train.checkpoint_every = settings.budget_steps;
  train.eval_every = settings.budget_steps;
  if (auto err = validate(train)) throw UsageError(train_keys().with_values(*err, train));
  try {
    validate_tune_config(settings.tuner);
  } catch (const std::exception& e) {
    throw UsageError(e.what());
  }
  const parallel::Comm& comm = parallel::world();
  if (comm.is_root()) {  // only the root's host holds --out
    ensure_writable_dir(out);
    write_file_atomic(saved_ini, given_ini);  // what --resume and --config read back
  }
  TuneSearch search(settings, base, train, opponents, role, out);
  if (!comm.is_root()) {
    search.scratch.emplace("tune");
    search.follow_the_root();
    return 0;
  }
  Objective objective = [&](const std::vector<double>& x, int id) {
    return search.objective(x, id);
  };
  struct StopFollowers {
    std::function<void()> stop;
    ~StopFollowers() { stop(); }
  } stop_followers{[&] {
    std::string stop = "stop";
    if (comm.size() > 1) comm.broadcast(stop);
  }};
  TuneResult result =
      run_tuner(settings.tuner, objective, out, resume,
                [&](const EvalRecord& latest, const EvalRecord& best) {
                  search.progress.update("tune: evaluation " + std::to_string(latest.id) +
                                             " score " + std::to_string(latest.score) + ", best " +
                                             std::to_string(best.score) + " (evaluation " +
                                             std::to_string(best.id) + ")",
                                         true);
                });
  search.progress.done();
  std::cout << "stopped: " << result.stop_reason << "\n";
  if (result.found) {
    std::cout << "best score " << result.best.score << " [" << result.best.ci.lo << ", "
              << result.best.ci.hi << "] at evaluation " << result.best.id << ":";
    for (size_t k = 0; k < result.best.x.size(); ++k)
      std::cout << " " << settings.tuner.params[k].name << "=" << result.best.x[k];
    std::cout << "\nwrote " << out << "/evals.csv and " << out << "/best.ini\n";
  }
  return result.found ? 0 : 1;
}

}  // namespace uavarena::cli

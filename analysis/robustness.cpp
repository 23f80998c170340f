#include "analysis/robustness.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "arena/rng.h"
#include "core/atomic_file.h"
#include "core/seed_streams.h"
#include "core/text.h"
#include "league/best_response.h"
#include "parallel/comm.h"
#include "parallel/scratch.h"
#include "players/checkpoint_format.h"
#include "players/evaluate.h"
#include "players/policy_factory.h"

namespace uavarena {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// BR k's training seed for seed s is derive_seed(derive_seed(seed, kBrTrain + k), s); the
// players of a cell are loaded with seeds from kCellPlayers (scripted members' own
// randomness), the same in every cell.
constexpr uint64_t kBrTrain = seed_stream::kRobustnessTraining,
                   kCellPlayers = seed_stream::kRobustnessPlayers;

struct BrJob {
  std::string name;  // "jammer-vs-collector2-seed1"
  Role role;         // the BR's role
  size_t target;     // index into the compared players of the other role
  int seed;          // 1..br_seeds
  uint64_t train_seed;
};

std::string snapshot_rel(const BrJob& job, long long budget) {
  return "br/" + job.name + "/policy_" + std::to_string(budget) + ".pt";
}

json mixture_json(const Mixture& m) {
  return m.normalised_text();
}

json players_json(const std::vector<RobustnessPlayer>& players) {
  json out = json::array();
  for (const RobustnessPlayer& p : players)
    out.push_back({{"label", p.label}, {"policy", mixture_json(p.mixture)}});
  return out;
}

json response_json(const ResponseTraining& r, const std::string& init) {
  json recipe = json::object();
  for (const auto& [k, v] : r.recipe) recipe[k] = v;
  return {{"teacher", r.teacher},
          {"demo_steps", r.demo_steps},
          {"demo_noise", r.demo_noise},
          {"expert_weight", r.expert_weight},
          {"expert_margin", r.expert_margin},
          {"expert_decay", r.expert_decay},
          {"epsilon_start", r.epsilon_start},
          {"recipe", recipe},
          {"init", init}};
}

// What the run is a function of: a resume must give the same.
json settings_json(const RobustnessSettings& s) {
  json scenario = json::object(), train = json::object();
  for (const auto& [k, v] : scenario_keys().entries(s.scenario)) scenario[k] = v;
  for (const auto& [k, v] : train_keys().entries(s.train)) train[k] = v;
  return {{"format", "uavarena-robustness-settings"},
          {"scenario", scenario},
          {"train", train},
          {"collectors", players_json(s.collectors)},
          {"jammers", players_json(s.jammers)},
          {"held_out_collectors", players_json(s.held_out_collectors)},
          {"held_out_jammers", players_json(s.held_out_jammers)},
          {"budgets", s.budgets},
          {"br_seeds", s.br_seeds},
          {"collector_response", response_json(s.collector_response, s.collector_br_init)},
          {"jammer_response", response_json(s.jammer_response, s.jammer_br_init)},
          {"episodes", s.episodes},
          {"eval_seed", s.eval_seed},
          {"seed", s.seed}};
}

void validate_settings(const RobustnessSettings& s) {
  if (!s.scenario.has_jammer())
    throw std::invalid_argument("robustness needs a scenario with a jammer (scenario.name=jammer)");
  if (s.collectors.empty() && s.jammers.empty())
    throw std::invalid_argument("robustness needs compared collectors or jammers");
  if (s.budgets.empty()) throw std::invalid_argument("option 'br-budget': needs a budget");
  for (size_t k = 0; k < s.budgets.size(); ++k)
    if (s.budgets[k] < 1 || (k > 0 && s.budgets[k] <= s.budgets[k - 1]))
      throw std::invalid_argument("option 'br-budget': budgets must be positive and ascending");
  if (s.br_seeds < 0 || s.br_seeds > 16)
    throw std::invalid_argument("option 'br-seeds': must be in 0..16");
  if (s.episodes < 1) throw std::invalid_argument("option 'episodes': must be positive");
  for (const auto* r : {&s.collector_response, &s.jammer_response})
    if (r->teacher == "auto")
      throw std::invalid_argument("a robustness BR's teacher must be named (or none), not auto");
  if (auto err = validate(s.collector_response, "robustness collector BR "))
    throw std::invalid_argument(*err);
  if (auto err = validate(s.jammer_response, "robustness jammer BR "))
    throw std::invalid_argument(*err);
  if (!s.collectors.empty() && s.held_out_jammers.empty() && s.br_seeds == 0)
    throw std::invalid_argument("the compared collectors have no held-out jammers");
  if (!s.jammers.empty() && s.held_out_collectors.empty() && s.br_seeds == 0)
    throw std::invalid_argument("the compared jammers have no held-out collectors");
}

// Trains one BR through every budget in `base`/br/<name>/, snapshot after each.
void train_job(const RobustnessSettings& s, const BrJob& job, const std::string& base, bool resume,
               const RobustnessHooks& hooks) {
  const bool collector = job.role == Role::kCollector;
  ResponseTraining rt = collector ? s.collector_response : s.jammer_response;
  rt.steps = s.budgets.back();
  ScenarioConfig scenario = s.scenario;
  TrainConfig shared = s.train;
  apply_recipe(rt.recipe, shared, scenario);
  const std::string teacher = rt.teacher == "none" ? "" : rt.teacher;
  TrainConfig train = response_train_config(shared, job.role, rt, teacher,
                                            collector ? s.collector_br_init : s.jammer_br_init);
  // Schedules in absolute steps, so that each budget's snapshot is a point of the longest
  // training; no periodic evaluation (the cells are it).
  if (train.d3qn.epsilon_decay_steps <= 0)
    train.d3qn.epsilon_decay_steps = std::max<long long>(
        1, static_cast<long long>(train.d3qn.epsilon_decay_fraction * s.budgets.back()));
  train.eval_every = train.checkpoint_every * (s.budgets.back() / train.checkpoint_every + 1);
  if (auto err = validate(train)) throw std::invalid_argument(*err);
  const Role target_role = collector ? Role::kJammer : Role::kCollector;
  const Mixture& target = (collector ? s.jammers : s.collectors).at(job.target).mixture;
  const LoadedMixture opponents = load_mixture(target, target_role, s.scenario, [&](size_t k) {
    return derive_seed(job.train_seed,
                       seed_stream::kRobustnessOpponents + static_cast<uint64_t>(k));
  });
  for (size_t b = 0; b < s.budgets.size(); ++b) {
    const std::string snap = base + "/" + snapshot_rel(job, s.budgets[b]);
    if (fs::exists(snap) && fs::exists(checkpoint_files(snap).sidecar)) continue;
    ResponseJob rj;
    rj.scenario = scenario;
    rj.train = train;
    rj.train.total_steps = s.budgets[b];
    rj.opponents = opponents.side;
    rj.dir = base + "/br/" + job.name;
    rj.seed = job.train_seed;
    const TrainedResponse r = train_response(rj, b > 0 || resume, [&](const TrainProgress& p) {
      if (hooks.on_train_progress) hooks.on_train_progress(job.name, p);
    });
    copy_checkpoint(r.checkpoint, snap);
  }
}

// The files of a job's snapshots, packed (relative path, bytes)...
void pack_job(std::string& blob, const RobustnessSettings& s, const BrJob& job,
              const std::string& base) {
  for (long long budget : s.budgets) {
    const CheckpointFiles f = checkpoint_files(snapshot_rel(job, budget));
    for (const std::string& rel : {f.weights, f.sidecar}) {
      parallel::pack(blob, rel);
      parallel::pack(blob, read_file(base + "/" + rel));
    }
  }
}

void unpack_files(const std::string& blob, const std::string& base) {
  size_t at = 0;
  while (at < blob.size()) {
    const std::string rel = parallel::unpack(blob, at);
    fs::create_directories(fs::path(base + "/" + rel).parent_path());
    write_file_atomic(base + "/" + rel, parallel::unpack(blob, at));
  }
}

struct Cell {
  size_t player;                     // index into the compared players of `role`
  Role role;                         // the compared player's role
  std::string opponent_label, kind;  // kind: fixed | best_response | curve
  Mixture opponent;
  int curve_seed = 0;
  long long curve_budget = 0;
};

json figure_json(const RobustnessFigure& f) {
  json j = {{"score", f.score}, {"score_ci", {f.score_ci.lo, f.score_ci.hi}}};
  if (!f.opponent.empty()) j["opponent"] = f.opponent, j["kind"] = f.kind;
  return j;
}

}  // namespace

RobustnessFigure worst_case(const std::vector<OpponentCell>& cells, Role player_role,
                            const std::string& kind) {
  std::optional<RobustnessFigure> worst;
  for (const OpponentCell& c : cells) {
    if (!kind.empty() && c.kind != kind) continue;
    if (c.scores.empty()) throw std::invalid_argument("robustness: a cell without episodes");
    const double score = sample_mean(c.scores);
    // A collector's worst opponent holds it lowest; a jammer's is the collector that scores
    // most against it. Ties go to the first.
    const bool worse =
        !worst || (player_role == Role::kCollector ? score < worst->score : score > worst->score);
    if (worse) worst = RobustnessFigure{c.opponent, c.kind, score, c.score_ci};
  }
  if (!worst)
    throw std::invalid_argument("robustness: no cells" + (kind.empty() ? "" : " of kind " + kind));
  return *worst;
}

RobustnessFigure mean_over_opponents(const std::vector<OpponentCell>& cells, uint64_t seed) {
  if (cells.empty()) throw std::invalid_argument("robustness: no cells");
  const size_t n = cells.front().scores.size();
  std::vector<double> per_episode(n, 0.0);
  for (const OpponentCell& c : cells) {
    if (c.scores.size() != n || n == 0)
      throw std::invalid_argument("robustness: cells of different lengths");
    for (size_t e = 0; e < n; ++e)
      per_episode[e] += c.scores[e] / static_cast<double>(cells.size());
  }
  RobustnessFigure f;
  f.score = sample_mean(per_episode);
  f.score_ci = bootstrap_mean_interval(per_episode, seed);
  return f;
}

namespace {

// Every player loads before anything is written, so a bad one fails first.
void load_every_player(const RobustnessSettings& s) {
  for_each_player(s, [&](const RobustnessPlayer& p, Role role) {
    load_mixture(p.mixture, role, s.scenario, [](size_t) { return 1; });
  });
  for (const auto& [init, role] : {std::pair{&s.collector_br_init, Role::kCollector},
                                   std::pair{&s.jammer_br_init, Role::kJammer}})
    if (!init->empty()) load_policy(*init, role, s.scenario, 1);
}

// The root's check of the output directory (empty when it may be used), after which it holds
// br/ and settings.json: a new run needs an empty directory, a resumed one the same settings.
std::string prepare_out_dir(const std::string& out_dir, bool resume, const json& wanted) {
  std::string failure;
  const std::string settings_path = out_dir + "/settings.json";
  if (!resume && fs::exists(out_dir) && !fs::is_empty(out_dir))
    failure = out_dir + ": holds files; use --resume to continue, or another --out";
  else if (resume && fs::exists(settings_path)) {
    json have;
    try {
      have = json::parse(read_file(settings_path));
    } catch (const json::exception&) {
      failure = settings_path + ": not valid JSON";
    }
    if (failure.empty() && have != wanted) {
      std::string key = "?";
      for (auto it = wanted.begin(); it != wanted.end(); ++it)
        if (!have.contains(it.key()) || have[it.key()] != it.value()) {
          key = it.key();
          break;
        }
      failure = settings_path + ": the run was made with other settings (first difference: " + key +
                "); use another --out";
    }
  }
  if (failure.empty()) {
    fs::create_directories(out_dir + "/br");
    write_file_atomic(settings_path, wanted.dump(2) + "\n");
  }
  return failure;
}

// The fresh BRs: br_seeds per compared player, against it, in a fixed order.
std::vector<BrJob> br_jobs(const RobustnessSettings& s) {
  std::vector<BrJob> jobs;
  for (Role target_role : {Role::kCollector, Role::kJammer}) {
    const auto& targets = target_role == Role::kCollector ? s.collectors : s.jammers;
    const Role br = target_role == Role::kCollector ? Role::kJammer : Role::kCollector;
    for (size_t t = 0; t < targets.size(); ++t)
      for (int seed = 1; seed <= s.br_seeds; ++seed) {
        const uint64_t k = jobs.size();
        jobs.push_back(
            {std::string(role_name(br)) + "-vs-" + role_name(target_role) + std::to_string(t + 1) +
                 "-seed" + std::to_string(seed),
             br, t, seed,
             derive_seed(derive_seed(s.seed, kBrTrain + k), static_cast<uint64_t>(seed))});
      }
  }
  return jobs;
}

// 1. Trains the BRs, job k on rank k % P (jobs a resumed run holds whole are not trained
// again); the root keeps every file, and every rank gets every snapshot for the evaluation.
// Returns the directory this rank reads them from.
std::string train_brs(const RobustnessSettings& s, const std::vector<BrJob>& jobs,
                      const std::string& out_dir, bool resume, const RobustnessHooks& hooks,
                      std::optional<parallel::ScratchDir>& scratch) {
  const parallel::Comm& comm = parallel::world();
  const bool root = comm.is_root();
  // Which jobs the root already holds whole (a resumed run): nobody trains them again.
  std::string done;
  if (root)
    for (const BrJob& job : jobs) {
      bool whole = true;
      for (long long b : s.budgets)
        whole = whole && fs::exists(checkpoint_files(out_dir + "/" + snapshot_rel(job, b)).sidecar);
      done += whole ? '1' : '0';
    }
  comm.broadcast(done);
  if (!root) scratch.emplace("robustness");
  const std::string base = root ? out_dir : scratch->path();
  const int P = comm.size();
  for (size_t k = 0; k < jobs.size(); ++k) {
    if (static_cast<int>(k) % P != comm.rank() || done[k] == '1') continue;
    if (root && hooks.on_log)
      hooks.on_log("training " + jobs[k].name + " (" + std::to_string(s.budgets.back()) +
                   " steps)");
    train_job(s, jobs[k], base, resume && root, hooks);
    if (!root) {
      std::string blob;
      pack_job(blob, s, jobs[k], base);
      comm.send(blob, 0, static_cast<int>(k));
    }
  }
  if (root)
    for (size_t k = 0; k < jobs.size(); ++k)
      if (static_cast<int>(k) % P != 0 && done[k] != '1')
        unpack_files(comm.receive(static_cast<int>(k) % P, static_cast<int>(k)), out_dir);
  // Every rank gets every snapshot, for the evaluation.
  if (P > 1) {
    std::string blob;
    if (root)
      for (const BrJob& job : jobs) pack_job(blob, s, job, out_dir);
    comm.broadcast(blob);
    if (!root) unpack_files(blob, base);
  }

  return base;
}

// 2. The cells: each compared player against its held-out set (fixed opponents, then every BR
// of its role's opponents at the last budget), then against its own BRs at the earlier budgets
// (the curve).
std::vector<Cell> robustness_cells(const RobustnessSettings& s, const std::vector<BrJob>& jobs,
                                   const std::string& base) {
  auto br_player = [&](const BrJob& job, long long budget) {
    Mixture m;
    m.entries.push_back({base + "/" + snapshot_rel(job, budget), 1.0, job.name});
    return m;
  };
  std::vector<Cell> cells;
  for (Role role : {Role::kCollector, Role::kJammer}) {
    const auto& players = role == Role::kCollector ? s.collectors : s.jammers;
    const auto& fixed = role == Role::kCollector ? s.held_out_jammers : s.held_out_collectors;
    const Role br_role = role == Role::kCollector ? Role::kJammer : Role::kCollector;
    for (size_t i = 0; i < players.size(); ++i) {
      for (const RobustnessPlayer& o : fixed)
        cells.push_back({i, role, o.label, "fixed", o.mixture});
      for (const BrJob& job : jobs)
        if (job.role == br_role)
          cells.push_back({i, role, job.name, "best_response", br_player(job, s.budgets.back())});
      for (const BrJob& job : jobs)
        if (job.role == br_role && job.target == i)
          for (size_t b = 0; b + 1 < s.budgets.size(); ++b)
            cells.push_back({i, role, job.name + "@" + std::to_string(s.budgets[b]), "curve",
                             br_player(job, s.budgets[b]), job.seed, s.budgets[b]});
    }
  }
  return cells;
}

// Every cell's episodes, shared by the ranks (on the root; nothing elsewhere).
std::vector<std::vector<FinishedEpisode>> play_cells(const RobustnessSettings& s,
                                                     const std::vector<Cell>& cells,
                                                     const RobustnessHooks& hooks) {
  const bool root = parallel::world().is_root();
  EvalOptions options;
  options.episodes = s.episodes;
  options.seed = s.eval_seed;
  options.worlds = s.eval_worlds;
  auto play = [&](int64_t k, int64_t first, int64_t end) {
    const Cell& c = cells[static_cast<size_t>(k)];
    const bool collector = c.role == Role::kCollector;
    const Mixture& own = (collector ? s.collectors : s.jammers)[c.player].mixture;
    auto seeds = [](uint64_t stream) {
      return [stream](size_t m) { return derive_seed(stream, static_cast<uint64_t>(m)); };
    };
    LoadedMixture col = load_mixture(collector ? own : c.opponent, Role::kCollector, s.scenario,
                                     seeds(kCellPlayers));
    LoadedMixture jam = load_mixture(collector ? c.opponent : own, Role::kJammer, s.scenario,
                                     seeds(kCellPlayers + 1));
    EvalOptions slice = options;
    slice.first_episode = first;
    slice.end_episode = end;
    if (hooks.on_eval_progress && root)
      hooks.on_eval_progress(k, static_cast<int64_t>(cells.size()));
    return evaluate(s.scenario, col.side, jam.side, slice);
  };
  if (root && hooks.on_log)
    hooks.on_log("evaluating " + std::to_string(cells.size()) + " cells of " +
                 std::to_string(s.episodes) + " episodes");
  return evaluate_cells_shared(static_cast<int64_t>(cells.size()), s.episodes, play);
}

// 3. The figures, and the files cells.csv and result.json (on the root).
// Each compared player's worst case (over all its opponents, and per kind) and mean.
json players_json(const RobustnessSettings& s,
                  const std::vector<std::vector<OpponentCell>> (&by_player)[2],
                  const std::vector<json> (&player_curves)[2]) {
  json players = json::array();
  for (Role role : {Role::kCollector, Role::kJammer}) {
    const int r = role == Role::kCollector ? 0 : 1;
    const auto& list = role == Role::kCollector ? s.collectors : s.jammers;
    for (size_t i = 0; i < list.size(); ++i) {
      const std::vector<OpponentCell>& mine = by_player[r][i];
      json by_kind = json::object();
      for (const char* kind : {"fixed", "best_response"}) {
        bool any = false;
        for (const OpponentCell& c : mine) any |= c.kind == kind;
        if (any) by_kind[kind] = figure_json(worst_case(mine, role, kind));
      }
      json mean = figure_json(mean_over_opponents(mine, s.eval_seed));
      mean["opponents"] = mine.size();
      players.push_back({{"label", list[i].label},
                         {"role", role_name(role)},
                         {"policy", mixture_json(list[i].mixture)},
                         {"worst", figure_json(worst_case(mine, role))},
                         {"worst_by_kind", by_kind},
                         {"mean", mean},
                         {"curve", player_curves[r][i]}});
    }
  }
  return players;
}

// What each BR was: its job, target, seeds, teacher, warm start and what it optimises.
json best_responses_json(const RobustnessSettings& s, const std::vector<BrJob>& jobs) {
  json brs = json::array();
  for (const BrJob& job : jobs) {
    const bool collector = job.role == Role::kCollector;
    const ResponseTraining& rt = collector ? s.collector_response : s.jammer_response;
    brs.push_back(
        {{"job", job.name},
         {"role", role_name(job.role)},
         {"against", (collector ? s.jammers : s.collectors)[job.target].label},
         {"seed", job.seed},
         {"train_seed", job.train_seed},
         {"budgets", s.budgets},
         {"teacher", rt.teacher},
         {"init", collector ? s.collector_br_init : s.jammer_br_init},
         {"dir", "br/" + job.name},
         {"optimises", collector ? "its shaped reward ([reward] with the collector recipe)"
                                 : "the scenario's jammer reward (jammer_reward.mode = " +
                                       s.scenario.jammer_reward.mode + ")"}});
  }
  return brs;
}

json write_robustness_result(const RobustnessSettings& s, const std::vector<BrJob>& jobs,
                             const std::vector<Cell>& cells,
                             const std::vector<std::vector<FinishedEpisode>>& played,
                             const std::string& out_dir) {
  std::ostringstream csv;
  csv << "collector,jammer,kind,episodes,sr,sr_lo,sr_hi,score,score_lo,score_hi\n";
  json cells_json = json::array();
  std::vector<std::vector<OpponentCell>> by_player[2];
  by_player[0].resize(s.collectors.size());
  by_player[1].resize(s.jammers.size());
  std::vector<json> player_curves[2];
  player_curves[0].assign(s.collectors.size(), json::array());
  player_curves[1].assign(s.jammers.size(), json::array());
  for (size_t k = 0; k < cells.size(); ++k) {
    const Cell& c = cells[k];
    const bool collector = c.role == Role::kCollector;
    const std::vector<EpisodeMetrics> metrics = metrics_of(played[k]);
    const MetricSummary summary = summarize(metrics, s.eval_seed);
    const std::string own = (collector ? s.collectors : s.jammers)[c.player].label;
    const std::string& col = collector ? own : c.opponent_label;
    const std::string& jam = collector ? c.opponent_label : own;
    char line[256];
    std::snprintf(line, sizeof line, ",%s,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", c.kind.c_str(),
                  summary.episodes, summary.sr, summary.sr_ci.lo, summary.sr_ci.hi, summary.score,
                  summary.score_ci.lo, summary.score_ci.hi);
    csv << csv_field(col) << "," << csv_field(jam) << line;
    cells_json.push_back({{"player", own},
                          {"player_role", role_name(c.role)},
                          {"collector", col},
                          {"jammer", jam},
                          {"kind", c.kind},
                          {"summary", json::parse(to_json(summary))}});
    OpponentCell oc{c.opponent_label, c.kind, {}, summary.score_ci};
    for (const EpisodeMetrics& m : metrics) oc.scores.push_back(m.mission_score());
    if (c.kind == "curve") {
      player_curves[collector ? 0 : 1][c.player].push_back(
          {{"seed", c.curve_seed},
           {"budget_steps", c.curve_budget},
           {"score", summary.score},
           {"score_ci", {summary.score_ci.lo, summary.score_ci.hi}}});
      continue;
    }
    if (c.kind == "best_response") {
      // The last point of the curve of the player it was trained against.
      for (const BrJob& job : jobs)
        if (job.name == c.opponent_label && job.target == c.player && job.role != c.role)
          player_curves[collector ? 0 : 1][c.player].push_back(
              {{"seed", job.seed},
               {"budget_steps", s.budgets.back()},
               {"score", summary.score},
               {"score_ci", {summary.score_ci.lo, summary.score_ci.hi}}});
    }
    by_player[collector ? 0 : 1][c.player].push_back(std::move(oc));
  }
  for (auto& per_role : player_curves)
    for (json& curve : per_role)
      std::sort(curve.begin(), curve.end(), [](const json& a, const json& b) {
        return std::pair{a.at("seed").get<int>(), a.at("budget_steps").get<long long>()} <
               std::pair{b.at("seed").get<int>(), b.at("budget_steps").get<long long>()};
      });
  const json players = players_json(s, by_player, player_curves);
  const json brs = best_responses_json(s, jobs);
  const json result = {{"format", "uavarena-robustness"},
                       {"version", 1},
                       {"episodes", s.episodes},
                       {"eval_seed", s.eval_seed},
                       {"budgets", s.budgets},
                       {"br_seeds", s.br_seeds},
                       {"payoff", "the collectors' mission score (success x DR)"},
                       {"players", players},
                       {"best_responses", brs},
                       {"cells", cells_json}};
  write_file_atomic(out_dir + "/cells.csv", csv.str());
  write_file_atomic(out_dir + "/result.json", result.dump(2) + "\n");
  return result;
}

}  // namespace

void for_each_player(const RobustnessSettings& s,
                     const std::function<void(const RobustnessPlayer&, Role)>& f) {
  for (const auto* list : {&s.collectors, &s.held_out_collectors})
    for (const RobustnessPlayer& p : *list) f(p, Role::kCollector);
  for (const auto* list : {&s.jammers, &s.held_out_jammers})
    for (const RobustnessPlayer& p : *list) f(p, Role::kJammer);
}

json run_robustness(const RobustnessSettings& s, const std::string& out_dir, bool resume,
                    const RobustnessHooks& hooks) {
  validate_settings(s);
  const parallel::Comm& comm = parallel::world();
  const bool root = comm.is_root();
  load_every_player(s);
  std::string failure = root ? prepare_out_dir(out_dir, resume, settings_json(s)) : "";
  comm.broadcast(failure);
  if (!failure.empty()) throw FileError(failure);
  const std::vector<BrJob> jobs = br_jobs(s);
  std::optional<parallel::ScratchDir> scratch;
  const std::string base = train_brs(s, jobs, out_dir, resume, hooks, scratch);
  const std::vector<Cell> cells = robustness_cells(s, jobs, base);
  const std::vector<std::vector<FinishedEpisode>> played = play_cells(s, cells, hooks);
  if (!root) return json();
  return write_robustness_result(s, jobs, cells, played, out_dir);
}

}  // namespace uavarena

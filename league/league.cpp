#include "league/league.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "arena/rng.h"
#include "arena/vec_world.h"
#include "core/atomic_file.h"
#include "core/seed_streams.h"
#include "core/stats.h"
#include "core/text.h"
#include "league/best_response.h"
#include "parallel/comm.h"
#include "parallel/scratch.h"
#include "players/checkpoint_format.h"
#include "players/evaluate.h"
#include "players/policy_factory.h"
#include "players/rollout.h"

namespace uavarena {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string now_utc() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string join_ids(const std::vector<std::string>& ids) {
  std::string out;
  for (const std::string& id : ids) out += (out.empty() ? "" : ",") + id;
  return out;
}

// ---- running ---------------------------------------------------------------------------------

// Every rank of parallel::world() runs a Runner (SPMD, docs/scaling.md). The root's works in
// the league directory and alone writes files, logs and reports phases; another rank's works
// in a scratch directory that mirrors the root's manifest.json and checkpoints (sync()), so
// every rank loads pool members and makes each decision from the same state.
class Runner {
 public:
  Runner(LeagueState& state, std::string dir, const LeagueHooks& hooks)
      : s_(state), dir_(std::move(dir)), hooks_(hooks), comm_(parallel::world()) {}

  // The generations, each in league.h's steps, until league.generations are committed.
  void run();
  void save() {
    if (root()) write_file_atomic(manifest_path(dir_), to_json(s_).dump(1) + "\n");
  }
  void log(const std::string& line) {
    if (!root()) {  // a training on another rank: its lines go to the root with the member
      worker_log_.push_back(line);
      return;
    }
    append_line_durable(dir_ + "/league.log", now_utc() + " " + line);
    if (hooks_.on_log) hooks_.on_log(line);
  }
  void phase(const LeagueEvent& e) {
    if (root() && hooks_.on_phase) hooks_.on_phase(e);
  }
  void write_derived_files();

 private:
  using Clock = std::chrono::steady_clock;
  const ScenarioConfig& scenario() const { return s_.settings.scenario; }
  std::unique_ptr<Policy> load(const PoolMember& m) const {
    return load_policy(member_policy(dir_, m), m.role, scenario(),
                       member_seed(s_.settings.seed, m));
  }
  bool root() const { return comm_.is_root(); }
  const PoolMember& member(Role role, int index) const;
  // Pool and ready new members together (the indices of the payoff matrix being filled).
  int members_known(Role role) const {
    return static_cast<int>(s_.pool(role).size() +
                            (s_.progress ? s_.progress->members(role).size() : 0));
  }
  PoolMember initial_member(Role role, int k, const std::string& source);
  // Trains member `slot` of a role in generation g: 0 the main best response, 1.. the
  // exploiters (league.exploiters).
  PoolMember train_member(Role role, int generation, int slot);
  // The other role's weights that member `slot` of generation g trains against: the main
  // member's, the previous generation's meta-strategy; an exploiter's, the newest main member
  // or the Nash support (league.exploiter_target).
  std::vector<double> target_weights(Role role, int g, int slot) const;
  // The strongest known members of the role against the target, by the payoff matrix
  // (`value`): the teacher (any member that reads this world, league.<role>_teacher = auto),
  // and the parent (the strongest checkpoint whose weights fit, league.<role>_warm_start =
  // parent). Each records itself in m and says how in `note`.
  std::string choose_teacher(Role role, const std::vector<double>& value,
                             const ScenarioConfig& role_scenario, PoolMember& m,
                             std::string& note) const;
  std::string choose_parent(Role role, const std::vector<double>& value,
                            const ScenarioConfig& role_scenario, const TrainConfig& base,
                            PoolMember& m, std::string& note) const;
  // Trains the missing members of generation g, the k-th missing one on rank k % P, at the
  // same time; the root stores each as it is ready (its own first, then those it receives).
  void train_missing(int g);
  void member_ready(int g, Role role, const PoolMember& m);
  // The state and every checkpoint not yet sent, from the root to the other ranks.
  void sync();
  // The progress of the next generation (a new or finished league), and no resume file of a
  // committed member left behind.
  void begin();
  // Generation 0's initial members, or generation g's trainings; then their resume files go.
  void add_members(int g);
  // The cells of generation g's new members not evaluated yet, each saved when done.
  void evaluate_cells(int g);
  CellResult evaluate_cell(int row, int col);
  void commit(int generation);
  // The payoff, for `role`, of each of its pool members against the other role's strategy
  // `opponent_weights` (the collector's mission score, the jammer's negative).
  std::vector<double> payoff_against(Role role, const std::vector<double>& opponent_weights) const;
  void remove_resume_file(const PoolMember& m) {
    std::error_code ignored;
    fs::remove(dir_ + "/policies/" + m.id + ".run/resume.bin", ignored);
    fs::remove_all(dir_ + "/policies/" + m.id + ".run/resume.replay", ignored);  // its rows
  }

  LeagueState& s_;
  std::string dir_;
  const LeagueHooks& hooks_;
  const parallel::Comm& comm_;
  std::set<std::string> sent_;           // root: checkpoint files the other ranks have
  std::vector<std::string> worker_log_;  // other ranks: log lines of their trainings
};

const PoolMember& Runner::member(Role role, int index) const {
  const std::vector<PoolMember>& pool = s_.pool(role);
  if (index < static_cast<int>(pool.size())) return pool[index];
  return s_.progress->members(role).at(index - pool.size());
}

std::vector<double> Runner::payoff_against(Role role, const std::vector<double>& w) const {
  const bool collector = role == Role::kCollector;
  const std::vector<PoolMember>& pool = s_.pool(role);
  std::vector<double> out(pool.size(), 0.0);
  for (size_t i = 0; i < pool.size(); ++i)
    for (size_t k = 0; k < w.size(); ++k)
      out[i] += w[k] * (collector ? s_.payoff[i][k].mean : -s_.payoff[k][i].mean);
  return out;
}

PoolMember Runner::initial_member(Role role, int k, const std::string& source) {
  PoolMember m;
  m.id = member_id(role, 0, k);
  m.role = role;
  m.generation = 0;
  m.source = source;
  if (is_scripted_name(m.source)) {
    m.scripted = m.source;
    load(m);  // checks that it can play the role
  } else {
    load_policy(m.source, role, scenario(), member_seed(s_.settings.seed, m));  // validates it
    m.checkpoint = "policies/" + m.id + ".pt";
    copy_checkpoint(m.source, dir_ + "/" + m.checkpoint);
  }
  log("gen 0: " + m.id + " = " + (m.scripted.empty() ? "checkpoint " : "scripted ") + m.source);
  return m;
}

std::vector<double> Runner::target_weights(Role role, int g, int slot) const {
  const GenerationRecord& meta = s_.generations.at(g - 1);
  const bool collector = role == Role::kCollector;
  const std::vector<PoolMember>& other_pool = s_.pool(collector ? Role::kJammer : Role::kCollector);
  // The target: the main member's is the other pool's meta-strategy; an exploiter's is the
  // other role's newest main member, or its Nash support at the Nash weights.
  std::vector<double> target_w = collector ? meta.jammers : meta.collectors;
  if (slot > 0) {
    // The newest main member; in generation 1 none is newer than another, so the exploiter
    // takes generation 0's Nash support, as with league.exploiter_target = nash.
    int newest = -1;
    for (int i = static_cast<int>(other_pool.size()); i-- > 0 && newest < 0;)
      if (!other_pool[i].exploiter() && other_pool[i].generation > 0) newest = i;
    if (s_.settings.league.exploiter_target == "nash" || newest < 0) {
      target_w = collector ? meta.nash.col : meta.nash.row;
    } else {
      target_w.assign(other_pool.size(), 0.0);
      target_w[newest] = 1.0;
    }
  }

  return target_w;
}

std::string Runner::choose_teacher(Role role, const std::vector<double>& value,
                                   const ScenarioConfig& role_scenario, PoolMember& m,
                                   std::string& note) const {
  const ResponseTraining& rt = s_.settings.league.training(role);
  const std::vector<PoolMember>& pool = s_.pool(role);
  std::string teacher;
  note = "no teacher";
  if (rt.teacher == "auto") {
    std::vector<bool> can_teach(pool.size(), true);
    for (size_t i = 0; i < pool.size(); ++i)
      if (pool[i].scripted.empty())
        can_teach[i] = teacher_fits(dir_ + "/" + pool[i].checkpoint, role, role_scenario);
    const int best = strongest(value, can_teach);
    if (best >= 0) {
      const PoolMember& t = pool[best];
      teacher = member_policy(dir_, t);
      m.teacher = t.id;
      note =
          "imitating " + t.id + " (payoff " + fixed_text(value[best], 3) + " against the target)";
    }
  } else if (rt.teacher != "none") {
    teacher = rt.teacher;
    m.teacher = rt.teacher;
    note = "imitating " + rt.teacher;
  }
  return teacher;
}

std::string Runner::choose_parent(Role role, const std::vector<double>& value,
                                  const ScenarioConfig& role_scenario, const TrainConfig& base,
                                  PoolMember& m, std::string& note) const {
  const ResponseTraining& rt = s_.settings.league.training(role);
  const std::vector<PoolMember>& pool = s_.pool(role);
  std::string init;
  note = "from scratch";
  if (rt.warm_start == "parent") {
    std::vector<bool> fits(pool.size(), false);
    for (size_t i = 0; i < pool.size(); ++i)
      fits[i] = !pool[i].checkpoint.empty() &&
                warm_start_fits(dir_ + "/" + pool[i].checkpoint, role, role_scenario, base);
    const int best = strongest(value, fits);
    if (best >= 0) {
      m.parent = pool[best].id;
      m.warm_started = true;
      init = dir_ + "/" + pool[best].checkpoint;
      note = "warm start from " + m.parent + " (payoff " + fixed_text(value[best], 3) +
             " against the target)";
    } else {
      note = "from scratch (no checkpoint of this architecture to start from)";
    }
  }

  return init;
}

PoolMember Runner::train_member(Role role, int g, int slot) {
  const LeagueSettings& S = s_.settings;
  const bool collector = role == Role::kCollector;
  const Role other = collector ? Role::kJammer : Role::kCollector;
  const ResponseTraining& rt = S.league.training(role);

  PoolMember m;
  m.id = member_id(role, g, slot);
  m.role = role;
  m.generation = g;
  m.budget_steps = rt.steps;

  // The target: the main member's is the other pool's meta-strategy; an exploiter's is the
  // other role's newest main member, or its Nash support at the Nash weights.
  const std::vector<double> target_w = target_weights(role, g, slot);

  // Opponents: the target's members with positive weight, and a share of episodes without
  // one (league.<role>_none_share).
  std::vector<std::unique_ptr<Policy>> owned;
  Side opponents;
  Mixture opponent_mixture;  // the same, as names (for the held-out evaluation's fresh copies)
  std::string against;
  const double played = 1.0 - rt.none_share;
  for (size_t i = 0; i < target_w.size(); ++i) {
    if (!(target_w[i] > 0)) continue;
    const PoolMember& o = member(other, static_cast<int>(i));
    owned.push_back(load(o));
    opponents.members.push_back(owned.back().get());
    opponents.weights.push_back(target_w[i]);
    opponent_mixture.entries.push_back({member_policy(dir_, o), target_w[i] * played, o.id});
    against += (against.empty() ? "" : " ") + o.id + ":" + fixed_text(target_w[i] * played, 3);
    if (slot > 0) m.exploits.push_back(o.id);
  }
  if (rt.none_share > 0) {
    opponent_mixture.entries.push_back({"none", rt.none_share, "none"});
    against += " none:" + fixed_text(rt.none_share, 3);
  }

  // The role's recipe over the shared keys: its training scenario (reward and observation
  // keys) and hyperparameters.
  ScenarioConfig role_scenario = scenario();
  TrainConfig shared = S.train;
  apply_recipe(rt.recipe, shared, role_scenario);

  // The strongest known members of the role against the target, by the payoff matrix:
  // the teacher (any member, league.<role>_teacher = auto) and the parent (the strongest
  // checkpoint whose weights fit, league.<role>_warm_start = parent). Ties go to the newest.
  const std::vector<double> value = payoff_against(role, target_w);
  std::string teacher_note, warm_note;
  const std::string teacher = choose_teacher(role, value, role_scenario, m, teacher_note);
  const TrainConfig base = response_train_config(shared, role, rt, teacher, "");
  const std::string init = choose_parent(role, value, role_scenario, base, m, warm_note);
  ResponseJob job;
  job.scenario = role_scenario;
  job.train = response_train_config(shared, role, rt, teacher, init);
  // One evaluation, at the end (a multiple of checkpoint_every beyond the budget): the
  // payoff cells are the league's own evaluation, this one is for the member's report.
  job.train.eval_every =
      job.train.checkpoint_every * (job.train.total_steps / job.train.checkpoint_every + 1);
  // The main members' seeds are those of a league without exploiters; an exploiter's derive
  // from its main member's.
  const uint64_t stream = 2 * g + (collector ? 0 : 1);
  auto member_stream = [&](uint64_t base) {
    const uint64_t seed = derive_seed(S.seed, base + stream);
    return slot == 0 ? seed : derive_seed(seed, static_cast<uint64_t>(slot));
  };
  if (hooks_.held_out_evaluator)
    job.evaluator = hooks_.held_out_evaluator(role, role_scenario, opponent_mixture,
                                              member_stream(seed_stream::kHeldOutEval));
  job.opponents = with_none_share(opponents, rt.none_share);
  job.dir = dir_ + "/policies/" + m.id + ".run";
  job.provenance_base = dir_;  // the league directory, or a rank's scratch copy of it
  job.provenance_base_label = "the league directory";
  job.seed = member_stream(seed_stream::kLeagueTraining);
  const bool resuming = fs::exists(job.dir + "/resume.bin");
  log("gen " + std::to_string(g) + ": training " + m.id +
      (slot > 0 ? " (exploiter of " + join_ids(m.exploits) + ")" : "") + " for " +
      std::to_string(m.budget_steps) + " steps, " + warm_note + ", " + teacher_note + ", against " +
      against + (resuming ? " (resuming " + m.id + ".run)" : ""));
  auto start = Clock::now();
  const TrainedResponse trained = train_response(job, /*resume=*/true, [&](const TrainProgress& p) {
    if (hooks_.on_train_progress) hooks_.on_train_progress(m.id, p);
  });
  m.checkpoint = "policies/" + m.id + ".pt";
  copy_checkpoint(trained.checkpoint, dir_ + "/" + m.checkpoint);
  log("gen " + std::to_string(g) + ": trained " + m.id + " in " +
      fixed_text(std::chrono::duration<double>(Clock::now() - start).count(), 1) + " s");
  return m;
}

CellResult Runner::evaluate_cell(int row, int col) {
  const LeagueSettings& S = s_.settings;
  std::unique_ptr<Policy> c = load(member(Role::kCollector, row)),
                          j = load(member(Role::kJammer, col));
  // Every rank plays its slice of the cell (the same numbering and seeds as one process); the
  // root gets every episode, in episode order.
  EvalOptions eval;
  eval.episodes = S.league.eval_episodes;
  eval.seed = effective_eval_seed(S);
  eval.worlds = S.league.eval_worlds;
  eval.threads = S.league.eval_threads;
  eval.exit_point = "league-cell";
  if (root() && hooks_.on_eval_progress)
    eval.progress = [&](int64_t done, int64_t total) {
      hooks_.on_eval_progress(row, col, done, total);
    };
  const std::vector<FinishedEpisode> all =
      evaluate_shared(scenario(), Side::single(c.get()), Side::single(j.get()), eval);
  if (!root()) return CellResult{row, col, 0.0, 0.0};
  if (static_cast<int64_t>(all.size()) != eval.episodes)
    throw std::logic_error("league: evaluation finished " + std::to_string(all.size()) + " of " +
                           std::to_string(eval.episodes) + " episodes");
  std::vector<double> value;  // in episode order: independent of worlds, threads and ranks
  for (const FinishedEpisode& e : all) value.push_back(cell_value(e.metrics, S.league.payoff));
  return CellResult{row, col, sample_mean(value), standard_error(value)};
}

GenerationRecord make_record(const LeagueState& s, int generation) {
  std::vector<std::vector<double>> a = s.mean_matrix();
  GenerationRecord r;
  r.generation = generation;
  r.meta_solver = s.settings.league.meta_solver;
  MetaStrategies meta =
      compute_meta_strategies(parse_meta_solver(r.meta_solver), a, s.settings.league.pfsp_p);
  r.collectors = meta.collectors;
  r.jammers = meta.jammers;
  r.nash = solve_zero_sum_nash(a);
  r.nash_conv = nash_conv(a, r.collectors, r.jammers);
  return r;
}

void Runner::write_derived_files() {
  std::vector<std::string> rows, cols;
  for (const PoolMember& m : s_.collectors) rows.push_back(m.id);
  for (const PoolMember& m : s_.jammers) cols.push_back(m.id);
  std::vector<std::vector<double>> se(rows.size(), std::vector<double>(cols.size()));
  for (size_t i = 0; i < rows.size(); ++i)
    for (size_t j = 0; j < cols.size(); ++j) se[i][j] = s_.payoff[i][j].se;
  write_file_atomic(dir_ + "/payoff.csv", payoff_csv(rows, cols, s_.mean_matrix(), se));
  for (const GenerationRecord& r : s_.generations) {
    char name[32];
    std::snprintf(name, sizeof name, "/meta/gen_%03d.json", r.generation);
    write_file_atomic(dir_ + name, to_json(r, s_).dump(2) + "\n");
  }
}

void Runner::commit(int g) {
  LeagueProgress& p = *s_.progress;
  std::map<std::pair<int, int>, CellResult> cells;
  for (const CellResult& c : p.cells) cells[{c.row, c.col}] = c;
  const size_t old_rows = s_.collectors.size(), old_cols = s_.jammers.size();
  for (const PoolMember& m : p.collectors) s_.collectors.push_back(m);
  for (const PoolMember& m : p.jammers) s_.jammers.push_back(m);
  const size_t rows = s_.collectors.size(), cols = s_.jammers.size();
  for (auto& row : s_.payoff) row.resize(cols);
  s_.payoff.resize(rows, std::vector<PayoffCell>(cols));
  for (size_t i = 0; i < rows; ++i)
    for (size_t j = 0; j < cols; ++j) {
      if (i < old_rows && j < old_cols) continue;
      const CellResult& c = cells.at({static_cast<int>(i), static_cast<int>(j)});
      s_.payoff[i][j] = PayoffCell{c.mean, c.se, g};
    }
  s_.generations.push_back(make_record(s_, g));
  fs::create_directories(dir_ + "/meta");
  write_derived_files();
  s_.progress.reset();
  if (g < s_.settings.league.generations) s_.progress = LeagueProgress{g + 1, {}, {}, {}};
  save();
  const GenerationRecord& r = s_.generations.back();
  std::string weights;
  for (size_t i = 0; i < rows; ++i)
    weights += " " + s_.collectors[i].id + ":" + fixed_text(r.collectors[i], 3);
  for (size_t j = 0; j < cols; ++j)
    weights += " " + s_.jammers[j].id + ":" + fixed_text(r.jammers[j], 3);
  log("gen " + std::to_string(g) + ": done; " + r.meta_solver + " meta-strategies" + weights +
      "; Nash value " + fixed_text(r.nash.value, 4) + ", NashConv " + fixed_text(r.nash_conv, 4));
  LeagueEvent e;
  e.kind = LeagueEvent::Kind::kGenerationDone;
  e.generation = g;
  phase(e);
}

void Runner::member_ready(int g, Role role, const PoolMember& m) {
  // In the order of their ids ("c3" before "c3b"), whichever rank finished first: the pool's
  // order, and so the payoff matrix, is that of a run on one process.
  std::vector<PoolMember>& ready = s_.progress->members(role);
  ready.insert(std::upper_bound(ready.begin(), ready.end(), m,
                                [](const PoolMember& a, const PoolMember& b) {
                                  return a.id.size() != b.id.size() ? a.id.size() < b.id.size()
                                                                    : a.id < b.id;
                                }),
               m);
  save();
  LeagueEvent e;
  e.kind = LeagueEvent::Kind::kMemberReady;
  e.generation = g;
  e.member = m.id;
  phase(e);
}

void Runner::train_missing(int g) {
  // The members not yet ready: the main ones first, then the exploiters, so that with two
  // ranks the two main trainings run side by side.
  struct Slot {
    Role role;
    int slot;
  };
  std::vector<Slot> missing;
  for (int slot = 0; slot <= s_.settings.league.exploiters; ++slot)
    for (Role role : {Role::kCollector, Role::kJammer}) {
      bool ready = false;
      for (const PoolMember& m : s_.progress->members(role))
        ready |= m.id == member_id(role, g, slot);
      if (!ready) missing.push_back({role, slot});
    }
  const int P = comm_.size();
  for (size_t k = 0; k < missing.size(); ++k) {
    if (static_cast<int>(k) % P != comm_.rank()) continue;
    parallel::test_exit_point("league-train");
    worker_log_.clear();
    PoolMember m = train_member(missing[k].role, g, missing[k].slot);
    if (root()) {
      member_ready(g, missing[k].role, m);
      continue;
    }
    // To the root: the member, its log lines and its training directory (without resume.bin,
    // which the root would remove anyway).
    std::string blob;
    parallel::pack(blob, member_to_json(m).dump());
    parallel::pack(blob, std::to_string(worker_log_.size()));
    for (const std::string& line : worker_log_) parallel::pack(blob, line);
    const std::string run_dir = dir_ + "/policies/" + m.id + ".run";
    for (const auto& entry : fs::directory_iterator(run_dir)) {
      const std::string name = entry.path().filename().string();
      if (!entry.is_regular_file() || name == "resume.bin") continue;
      parallel::pack(blob, name);
      parallel::pack(blob, read_file(entry.path().string()));
    }
    comm_.send(blob, 0, static_cast<int>(k));
  }
  if (!root()) return;
  for (size_t k = 0; k < missing.size(); ++k) {
    const int owner = static_cast<int>(k) % P;
    if (owner == 0) continue;
    const std::string blob = comm_.receive(owner, static_cast<int>(k));
    size_t at = 0;
    const std::string where = "league: the training on rank " + std::to_string(owner);
    const json mj = json::parse(parallel::unpack(blob, at));
    const std::string id = mj.at("id").get<std::string>();
    const std::string run_dir = dir_ + "/policies/" + id + ".run";
    const size_t lines = std::stoul(parallel::unpack(blob, at));
    for (size_t i = 0; i < lines; ++i)
      log(parallel::unpack(blob, at) + (i == 0 ? " (on rank " + std::to_string(owner) + ")" : ""));
    fs::remove_all(run_dir);
    fs::create_directories(run_dir);
    while (at < blob.size()) {
      const std::string name = parallel::unpack(blob, at);
      write_file_atomic(run_dir + "/" + name, parallel::unpack(blob, at));
    }
    copy_checkpoint(run_dir + "/policy.pt", dir_ + "/" + mj.at("checkpoint").get<std::string>());
    const PoolMember m = parse_member(mj, missing[k].role, where, dir_);
    member_ready(g, missing[k].role, m);
  }
}

void Runner::sync() {
  if (comm_.size() == 1) return;
  std::string blob;
  if (root()) {
    parallel::pack(blob, to_json(s_).dump(1) + "\n");
    std::vector<const PoolMember*> members;
    for (const PoolMember& m : s_.collectors) members.push_back(&m);
    for (const PoolMember& m : s_.jammers) members.push_back(&m);
    if (s_.progress)
      for (Role role : {Role::kCollector, Role::kJammer})
        for (const PoolMember& m : s_.progress->members(role)) members.push_back(&m);
    for (const PoolMember* m : members) {
      if (m->checkpoint.empty()) continue;
      const CheckpointFiles f = checkpoint_files(m->checkpoint);
      for (const std::string& rel : {f.weights, f.sidecar}) {
        if (!sent_.insert(rel).second) continue;
        parallel::pack(blob, rel);
        parallel::pack(blob, read_file(dir_ + "/" + rel));
      }
    }
  }
  comm_.broadcast(blob);
  if (root()) return;
  size_t at = 0;
  const std::string manifest = parallel::unpack(blob, at);
  while (at < blob.size()) {
    const std::string rel = parallel::unpack(blob, at);
    fs::create_directories(fs::path(dir_ + "/" + rel).parent_path());
    write_file_atomic(dir_ + "/" + rel, parallel::unpack(blob, at));
  }
  write_file_atomic(manifest_path(dir_), manifest);
  s_ = load_league(dir_);
}

void Runner::run() {
  begin();
  while (true) {
    sync();
    if (!(s_.progress && s_.progress->generation <= s_.settings.league.generations)) break;
    const int g = s_.progress->generation;
    add_members(g);         // 1-2. generation 0's initial members, or the trainings of generation g
    sync();                 // the new members, for the evaluation
    evaluate_cells(g);      // 3. the new row and column of the payoff matrix
    if (root()) commit(g);  // 4. the members join the pools; the meta-strategies of g
  }
  if (root()) write_derived_files();
}

void Runner::begin() {
  const int G = s_.settings.league.generations;
  if (root()) {
    if (!s_.progress && static_cast<int>(s_.generations.size()) <= G) {
      s_.progress = LeagueProgress{static_cast<int>(s_.generations.size()), {}, {}, {}};
      save();
    }
    for (const PoolMember& m : s_.collectors) remove_resume_file(m);
    for (const PoolMember& m : s_.jammers) remove_resume_file(m);
    if (!s_.progress)
      log("the league is finished: generations 0-" + std::to_string(G) +
          " are committed, nothing to do (a larger league.generations adds more)");
  }
}

void Runner::add_members(int g) {
  if (g == 0) {
    if (root())
      for (Role role : {Role::kCollector, Role::kJammer}) {
        const std::vector<std::string> names = initial_members(s_.settings.league, role);
        for (size_t k = s_.progress->members(role).size(); k < names.size(); ++k)
          member_ready(g, role, initial_member(role, static_cast<int>(k), names[k]));
      }
  } else {
    train_missing(g);
  }
  if (root())
    for (Role role : {Role::kCollector, Role::kJammer})
      for (const PoolMember& m : s_.progress->members(role)) remove_resume_file(m);
}

void Runner::evaluate_cells(int g) {
  // The new rows (against every jammer), then the new columns (against the older
  // collectors); each cell's episodes are shared between the ranks.
  const int old_rows = static_cast<int>(s_.collectors.size()),
            old_cols = static_cast<int>(s_.jammers.size());
  const int rows = members_known(Role::kCollector), cols = members_known(Role::kJammer);
  std::vector<std::pair<int, int>> todo;
  for (int i = old_rows; i < rows; ++i)
    for (int j = 0; j < cols; ++j) todo.emplace_back(i, j);
  for (int i = 0; i < old_rows; ++i)
    for (int j = old_cols; j < cols; ++j) todo.emplace_back(i, j);
  for (auto [row, col] : todo) {
    bool done = false;
    for (const CellResult& c : s_.progress->cells) done |= c.row == row && c.col == col;
    if (done) continue;
    auto start = Clock::now();
    CellResult c = evaluate_cell(row, col);
    if (!root()) continue;
    s_.progress->cells.push_back(c);
    save();
    log("gen " + std::to_string(g) + ": " + member(Role::kCollector, row).id + " vs " +
        member(Role::kJammer, col).id + ": " + fixed_text(c.mean, 4) + " +- " +
        fixed_text(c.se, 4) + " (" + std::to_string(s_.settings.league.eval_episodes) +
        " episodes, " + fixed_text(std::chrono::duration<double>(Clock::now() - start).count(), 1) +
        " s)");
    LeagueEvent e;
    e.kind = LeagueEvent::Kind::kCellDone;
    e.generation = g;
    e.row = row;
    e.col = col;
    e.mean = c.mean;
    e.se = c.se;
    phase(e);
  }
}

}  // namespace

std::string payoff_csv(const std::vector<std::string>& rows, const std::vector<std::string>& cols,
                       const std::vector<std::vector<double>>& mean,
                       const std::vector<std::vector<double>>& se) {
  std::ostringstream o;
  o << "collector";
  for (const std::string& c : cols) o << "," << csv_field(c);
  for (const std::string& c : cols) o << "," << csv_field("se:" + c);
  o << "\n";
  for (size_t i = 0; i < rows.size(); ++i) {
    o << csv_field(rows[i]);
    for (size_t j = 0; j < cols.size(); ++j) o << "," << fixed_text(mean[i][j], 6);
    for (size_t j = 0; j < cols.size(); ++j) o << "," << fixed_text(se[i][j], 6);
    o << "\n";
  }
  return o.str();
}

LeagueState run_league(const LeagueSettings& settings, const std::string& dir, bool resume,
                       const LeagueHooks& hooks) {
  if (auto err = validate(settings)) throw std::invalid_argument(*err);
  LeagueState state;
  if (!parallel::world().is_root()) {
    // Another rank: its Runner works in a scratch mirror that sync() fills from the root
    // (which checks the directory and the settings; a failure there ends the job).
    parallel::ScratchDir scratch("league");
    Runner runner(state, scratch.path(), hooks);
    runner.run();
    return state;
  }
  if (resume) {
    state = load_league(dir);
    ensure_writable_dir(dir);
    LeagueSettings merged = state.settings;
    merged.league.generations = settings.league.generations;
    merged.train.threads = settings.train.threads;
    merged.league.eval_threads = settings.league.eval_threads;
    const IniPairs have_entries = ini_entries(merged), want_entries = ini_entries(settings);
    const std::map<std::string, std::string> have(have_entries.begin(), have_entries.end()),
        want(want_entries.begin(), want_entries.end());
    auto value = [](const std::map<std::string, std::string>& m, const std::string& key) {
      auto at = m.find(key);
      return at == m.end() ? std::string("(not set)") : "'" + at->second + "'";
    };
    std::set<std::string> keys;
    for (const auto& [key, v] : have) keys.insert(key);
    for (const auto& [key, v] : want) keys.insert(key);
    for (const std::string& key : keys) {
      if (value(have, key) == value(want, key)) continue;
      throw FileError(manifest_path(dir) + ": the league was made with " + key + " = " +
                      value(have, key) + " but " + value(want, key) +
                      " was given (only league.generations, train.threads and "
                      "league.eval_threads may change on resume)");
    }
    state.settings = merged;
  } else {
    if (fs::exists(manifest_path(dir)))
      throw FileError(dir +
                      ": already holds a league (manifest.json); use --resume or another --out");
    // Generation 0 must load before anything is written: a bad member found after the
    // manifest would leave a league that neither starts again nor resumes.
    for (Role role : {Role::kCollector, Role::kJammer})
      for (const std::string& name : initial_members(settings.league, role)) {
        try {
          load_policy(name, role, settings.scenario, 1);
        } catch (const std::invalid_argument& e) {
          throw FileError(std::string("config key 'league.initial_") + role_name(role) +
                          "': " + e.what());
        } catch (const FileError& e) {
          throw FileError(std::string("config key 'league.initial_") + role_name(role) +
                          "': " + e.what());
        }
      }
    ensure_writable_dir(dir);
    if (fs::exists(dir + "/policies") && !fs::is_empty(dir + "/policies"))
      throw FileError(dir +
                      "/policies: holds files but there is no manifest.json; use an empty --out");
    state.settings = settings;
    state.progress = LeagueProgress{};
  }
  fs::create_directories(dir + "/policies");
  Runner runner(state, dir, hooks);
  runner.save();  // the (possibly new) config and progress, before any work
  runner.log(resume ? "resuming league in " + dir : "new league in " + dir);
  runner.run();
  return state;
}

}  // namespace uavarena

#include "players/rollout_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "arena/rng.h"
#include "core/seed_streams.h"
#include "players/policy_factory.h"
#include "players/rollout.h"

namespace uavarena {

const KeyRegistry<RolloutPlannerSettings>& rollout_planner_keys() {
  static const KeyRegistry<RolloutPlannerSettings> registry = [] {
    KeyRegistry<RolloutPlannerSettings> r;
#define UAVARENA_PLANNER_KEYS(section, member)                                                  \
  UAVARENA_CONFIG_KEY(r, section ".base", member.base, "",                                      \
                      "policy of the planner's role that flies on after each candidate move");  \
  UAVARENA_CONFIG_KEY(r, section ".opponents", member.opponents, "",                            \
                      "mixture of the other role: the planner's model of its opponent");        \
  UAVARENA_CONFIG_KEY(r, section ".samples", member.samples, "",                                \
                      "rollouts per candidate (sampled futures and opponents, shared by all)"); \
  UAVARENA_CONFIG_KEY(r, section ".every", member.every, "steps",                               \
                      "a decision every this many steps, the base's move in between");          \
  UAVARENA_CONFIG_KEY(r, section ".candidates", member.candidates, "",                          \
                      "headings at full speed scored, besides rest and the base's move");       \
  UAVARENA_CONFIG_KEY(r, section ".horizon_s", member.horizon_s, "s",                           \
                      "rollouts cut after this long, scored by data so far (0: to the end)");   \
  UAVARENA_CONFIG_KEY(r, section ".threads", member.threads, "",                                \
                      "threads over the worlds' decisions");                                    \
  UAVARENA_CONFIG_KEY(r, section ".min_gain", member.min_gain, "",                              \
                      "a candidate replaces the base's move only if it scores more than this "  \
                      "above it (0..1); 0: any strict lead")
    UAVARENA_PLANNER_KEYS("collector_rollout", collector);
    UAVARENA_PLANNER_KEYS("jammer_rollout", jammer);
#undef UAVARENA_PLANNER_KEYS
    return r;
  }();
  return registry;
}

std::optional<std::string> validate(const RolloutPlannerSettings& s) {
  for (const auto& [section, c] :
       {std::pair<const char*, const RolloutPlannerConfig*>{"collector_rollout", &s.collector},
        {"jammer_rollout", &s.jammer}}) {
    auto bad = [&](const char* key, const char* what) {
      return config_key_error(std::string(section) + "." + key, what);
    };
    if (c->base.empty()) return bad("base", "must name a policy");
    if (c->base == "rollout") return bad("base", "must be another policy than rollout itself");
    if (c->opponents.empty()) return bad("opponents", "must name a mixture");
    if (c->samples < 1 || c->samples > 1024) return bad("samples", "must be in 1..1024");
    if (c->every < 1 || c->every > 100000) return bad("every", "must be in 1..100000");
    if (c->candidates < 0 || c->candidates > 360) return bad("candidates", "must be in 0..360");
    if (!(c->horizon_s >= 0 && c->horizon_s <= 1e6)) return bad("horizon_s", "must be in 0..1e6");
    if (c->threads < 1 || c->threads > 256) return bad("threads", "must be in 1..256");
    if (!(c->min_gain >= 0 && c->min_gain <= 1)) return bad("min_gain", "must be in [0, 1]");
  }
  return std::nullopt;
}

namespace {
RolloutPlannerSettings& settings_state() {
  static RolloutPlannerSettings s;
  return s;
}
constexpr uint64_t kOpponentDrawStream = seed_stream::kPlannerOpponentDraw;
}  // namespace

const RolloutPlannerSettings& rollout_planner_settings() {
  return settings_state();
}
void set_rollout_planner_settings(const RolloutPlannerSettings& s) {
  settings_state() = s;
}

struct RolloutPlanner::Worker {
  Worker(std::unique_ptr<Policy> b, ObservationLayout layout)
      : base(std::move(b)), base_layout(std::move(layout)) {}
  std::unique_ptr<Policy> base;
  ObservationLayout base_layout;
  LoadedMixture opponents;
  std::vector<ObservationLayout> opponent_layouts;
  std::vector<World> copies;
  std::vector<double> values;
  std::vector<float> base_obs, own_obs, other_obs;
  std::vector<int32_t> own_actions, other_actions, step_actions;
  std::vector<int> live;
  long long steps = 0;
};

RolloutPlanner::RolloutPlanner(Role role, const RolloutPlannerConfig& config,
                               const ScenarioConfig& scenario, uint64_t seed)
    : role_(role), config_(config), scenario_(scenario), seed_(seed) {
  const char* section = role == Role::kCollector ? "collector_rollout" : "jammer_rollout";
  if (config.base == "rollout")
    throw std::invalid_argument(std::string("config key '") + section +
                                ".base': must be another policy than rollout itself");
  if (!scenario.has_jammer())
    throw std::invalid_argument(std::string("policy 'rollout': plans against the other role, so "
                                            "it needs the jammer scenario (") +
                                section + ")");
  if (role == Role::kCollector && scenario.collector_count != 1)
    throw std::invalid_argument(
        "policy 'rollout': plans for a single collector (collector.count "
        "= 1)");
  try {
    opponents_ = parse_mixture(config.opponents);
    opponent_weights_ = opponents_.normalised_weights(std::string(section) + ".opponents");
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("config key '") + section + ".opponents': " + e.what());
  }
  for (const MixtureEntry& e : opponents_.entries)
    if (e.absent())
      throw std::invalid_argument(std::string("config key '") + section +
                                  ".opponents': 'none' cannot be modelled in a world that has "
                                  "the other player");
  const Role other = role == Role::kCollector ? Role::kJammer : Role::kCollector;
  for (int t = 0; t < config.threads; ++t) {
    // The same seeds on every thread: the models are copies of one another.
    std::unique_ptr<Policy> base =
        load_policy(config.base, role, scenario, derive_seed(seed, seed_stream::kPlannerBase));
    ObservationLayout base_layout(
        role, base->observation_spec().value_or(role == Role::kCollector ? collector_spec(scenario)
                                                                         : jammer_spec(scenario)));
    auto w = std::make_unique<Worker>(std::move(base), std::move(base_layout));
    w->opponents = load_mixture(opponents_, other, scenario, [seed](size_t k) {
      return derive_seed(seed, seed_stream::kPlannerOpponents + k);
    });
    for (Policy* p : w->opponents.side.members)
      w->opponent_layouts.emplace_back(
          other, p->observation_spec().value_or(other == Role::kCollector ? collector_spec(scenario)
                                                                          : jammer_spec(scenario)));
    workers_.push_back(std::move(w));
  }
  if (config.threads > 1) pool_ = std::make_unique<ThreadPool>(config.threads);
}

RolloutPlanner::~RolloutPlanner() = default;

long long RolloutPlanner::rollout_steps() const {
  long long steps = 0;
  for (const auto& w : workers_) steps += w->steps;
  return steps;
}

std::string RolloutPlanner::name() const {
  return "rollout(base " + config_.base + ", opponents " + opponents_.normalised_text() + ", " +
         std::to_string(config_.samples) + " samples)";
}

std::optional<ObservationSpec> RolloutPlanner::observation_spec() const {
  return workers_[0]->base->observation_spec();
}

void RolloutPlanner::act(const float*, int, int, int32_t*) {
  throw std::logic_error(
      "policy 'rollout' plans in copies of the world and can play only where the worlds are "
      "stepped by a rollout (eval, h2h, impact, trajectory, league cells, exploit)");
}

const float* RolloutPlanner::base_observation(Worker& w, const WorldRow& row) const {
  w.base_obs.resize(w.base_layout.size());
  if (role_ == Role::kCollector)
    row.world->write_collector_observation(row.agent, w.base_layout, w.base_obs.data());
  else
    row.world->write_jammer_observation(w.base_layout, w.base_obs.data());
  return w.base_obs.data();
}

int32_t RolloutPlanner::base_move(Worker& w, const float* base_obs) {
  int32_t a = 0;
  w.base->act(base_obs, 1, w.base_layout.size(), &a);
  return a;
}

int32_t RolloutPlanner::base_action(const WorldRow& row, int thread) {
  Worker& w = *workers_[thread];
  return base_move(w, base_observation(w, row));
}

uint64_t RolloutPlanner::sample_seed(const WorldRow& row, int sample) const {
  const uint64_t decision =
      derive_seed(derive_seed(seed_, row.episode_seed),
                  static_cast<uint64_t>(row.world->step_count()) * 64 + (row.agent + 1));
  return derive_seed(decision, static_cast<uint64_t>(sample));
}

std::vector<int32_t> RolloutPlanner::candidate_moves(const float* base_obs, const World& world,
                                                     int32_t base_move) const {
  const VelocitySet& set =
      role_ == Role::kCollector ? world.collector_actions() : world.jammer_actions();
  const int legal = workers_[0]->base_layout.legal_actions_offset();
  auto allowed = [&](int a) { return legal < 0 || base_obs[legal + a] > 0.5f; };
  double top = 0, slowest = std::numeric_limits<double>::infinity();
  int rest = -1;
  for (int a = 0; a < set.size(); ++a) {
    top = std::max(top, set.speed(a));
    if (set.speed(a) < slowest) slowest = set.speed(a), rest = a;
  }
  std::vector<int> fastest;  // in action order, which runs over the headings
  for (int a = 0; a < set.size(); ++a)
    if (set.speed(a) >= top - 1e-9) fastest.push_back(a);
  std::vector<int32_t> out{base_move};
  auto add = [&](int a) {
    if (a >= 0 && allowed(a) && std::find(out.begin(), out.end(), a) == out.end()) out.push_back(a);
  };
  add(rest);
  const int n = static_cast<int>(fastest.size());
  const int wanted = std::min(config_.candidates, n);
  for (int k = 0; k < wanted; ++k) add(fastest[static_cast<size_t>(k) * n / wanted]);
  return out;
}

double RolloutPlanner::value_of(const World& world) const {
  // A finished rollout: its mission score. A cut one: the data collected so far (the mission
  // score it would have landing now); nothing fails without ending the episode.
  const EpisodeMetrics& m = world.metrics();
  const double collector = world.episode_over() ? m.mission_score() : m.data_rate();
  return role_ == Role::kCollector ? collector : 1.0 - collector;
}

void RolloutPlanner::play_out(Worker& w, int member, std::vector<World>& copies,
                              std::vector<double>& values) {
  const int n = static_cast<int>(copies.size());
  const int horizon_steps =
      config_.horizon_s > 0
          ? std::max(1, static_cast<int>(std::ceil(config_.horizon_s / scenario_.step_s - 1e-9)))
          : std::numeric_limits<int>::max();
  Policy& other = *w.opponents.side.members[member];
  const ObservationLayout& other_layout = w.opponent_layouts[member];
  const int own_dim = w.base_layout.size(), other_dim = other_layout.size();
  const bool collector = role_ == Role::kCollector;
  const int K = copies.empty() ? 0 : copies[0].collector_count();
  for (int step = 1; step < horizon_steps; ++step) {  // the candidate's move was step 0
    w.live.clear();
    for (int i = 0; i < n; ++i)
      if (!copies[i].episode_over()) w.live.push_back(i);
    if (w.live.empty()) break;
    const int m = static_cast<int>(w.live.size());
    // The planner's side: collector 0, or the jammer. The other side: the jammer, or every
    // collector of the copy.
    const int own_rows = m, other_rows = collector ? m : m * K;
    w.own_obs.resize(static_cast<size_t>(own_rows) * own_dim);
    w.other_obs.resize(static_cast<size_t>(other_rows) * other_dim);
    w.own_actions.assign(own_rows, 0);
    w.other_actions.assign(other_rows, 0);
    for (int r = 0; r < m; ++r) {
      const World& c = copies[w.live[r]];
      if (collector) {
        c.write_collector_observation(0, w.base_layout, &w.own_obs[r * own_dim]);
        if (c.jammer_active())
          c.write_jammer_observation(other_layout, &w.other_obs[r * other_dim]);
      } else {
        c.write_jammer_observation(w.base_layout, &w.own_obs[r * own_dim]);
        for (int k = 0; k < K; ++k)
          c.write_collector_observation(k, other_layout,
                                        &w.other_obs[static_cast<size_t>(r * K + k) * other_dim]);
      }
    }
    w.base->act(w.own_obs.data(), own_rows, own_dim, w.own_actions.data());
    other.act(w.other_obs.data(), other_rows, other_dim, w.other_actions.data());
    for (int r = 0; r < m; ++r) {
      World& c = copies[w.live[r]];
      if (collector)
        c.step(&w.own_actions[r], w.other_actions[r]);
      else
        c.step(&w.other_actions[static_cast<size_t>(r) * K], w.own_actions[r]);
    }
    w.steps += m;
  }
  values.resize(n);
  for (int i = 0; i < n; ++i) values[i] = value_of(copies[i]);
}

int RolloutPlanner::start_future(Worker& w, const World& world, uint64_t future,
                                 const std::vector<int32_t>& moves, std::vector<World>& copies) {
  const int member = opponents_.entries.size() <= 1
                         ? 0
                         : draw_member(opponent_weights_, derive_seed(future, kOpponentDrawStream));
  Policy& other = *w.opponents.side.members[member];
  const ObservationLayout& layout = w.opponent_layouts[member];
  const int K = world.collector_count(), dim = layout.size();
  // The other side's first move, made on the world as it is: the same for every candidate.
  w.other_obs.resize(static_cast<size_t>(std::max(K, 1)) * dim);
  w.step_actions.assign(std::max(K, 1), 0);
  if (role_ == Role::kCollector) {
    if (world.jammer_active()) {
      world.write_jammer_observation(layout, w.other_obs.data());
      other.act(w.other_obs.data(), 1, dim, w.step_actions.data());
    }
  } else {
    for (int k = 0; k < K; ++k)
      world.write_collector_observation(k, layout, &w.other_obs[static_cast<size_t>(k) * dim]);
    other.act(w.other_obs.data(), K, dim, w.step_actions.data());
  }
  copies.assign(moves.size(), world);
  for (size_t c = 0; c < moves.size(); ++c) {
    copies[c].reseed_future(future);
    if (role_ == Role::kCollector)
      copies[c].step(&moves[c], w.step_actions[0]);
    else
      copies[c].step(w.step_actions.data(), moves[c]);
  }
  return member;
}

double RolloutPlanner::rollout_value(const WorldRow& row, int32_t action, int sample, int thread) {
  Worker& w = *workers_[thread];
  std::vector<World> copies;
  const int member = start_future(w, *row.world, sample_seed(row, sample), {action}, copies);
  std::vector<double> values;
  play_out(w, member, copies, values);
  return values[0];
}

PlannerDecision RolloutPlanner::decide(const WorldRow& row, int thread) {
  Worker& w = *workers_[thread];
  PlannerDecision d;
  const float* obs = base_observation(w, row);
  d.candidates = candidate_moves(obs, *row.world, base_move(w, obs));
  const int C = static_cast<int>(d.candidates.size());
  d.values.assign(C, 0.0);
  for (int sample = 0; sample < config_.samples; ++sample) {
    const int member =
        start_future(w, *row.world, sample_seed(row, sample), d.candidates, w.copies);
    play_out(w, member, w.copies, w.values);
    for (int c = 0; c < C; ++c) d.values[c] += w.values[c];
  }
  for (double& v : d.values) v /= config_.samples;  // the mean over the futures
  int best = 0;                                     // ties keep the base's move
  for (int c = 1; c < C; ++c)
    if (d.values[c] > d.values[best] + 1e-12) best = c;
  if (best != 0 && d.values[best] - d.values[0] <= config_.min_gain) best = 0;
  d.choice = d.candidates[best];
  return d;
}

void RolloutPlanner::act_in_worlds(const float*, int count, int, const WorldRow* rows,
                                   int32_t* actions) {
  row_decisions_.resize(count);
  auto run = [&](int thread) {
    for (int r = thread; r < count; r += config_.threads) {
      const World& world = *rows[r].world;
      if (world.step_count() % config_.every != 0) {
        actions[r] = base_action(rows[r], thread);
        row_decisions_[r].candidates.clear();
        continue;
      }
      row_decisions_[r] = decide(rows[r], thread);
      actions[r] = row_decisions_[r].choice;
    }
  };
  if (pool_) {
    auto chunk = [&](int begin, int end) {
      for (int t = begin; t < end; ++t) run(t);
    };
    pool_->parallel_for(config_.threads, chunk);
  } else {
    run(0);
  }
  for (int r = 0; r < count; ++r) decisions_ += !row_decisions_[r].candidates.empty();
}

}  // namespace uavarena

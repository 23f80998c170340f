// The league's config keys (league.*), their validation, and the INI text of a league's
// settings (manifest.h: league_keys, validate, to_ini, settings_from_ini).
#include <set>
#include <sstream>

#include "arena/rng.h"
#include "core/atomic_file.h"
#include "core/seed_streams.h"
#include "league/manifest.h"
#include "players/train_config.h"

namespace uavarena {
namespace {

KeyRegistry<LeagueConfig> make_league_keys() {
  KeyRegistry<LeagueConfig> r;
  UAVARENA_CONFIG_KEY(r, "league.generations", generations, "",
                      "generations after generation 0 (each adds a collector and a jammer)");
  UAVARENA_CONFIG_KEY(r, "league.meta_solver", meta_solver, "",
                      "uniform | nash | pfsp_hard | pfsp_var | latest");
  UAVARENA_CONFIG_KEY(r, "league.pfsp_p", pfsp_p, "", "exponent p of pfsp_hard, (1 - x)^p");
  UAVARENA_CONFIG_KEY(r, "league.payoff", payoff, "",
                      "payoff of a cell: score (success x DR) | sr (success)");
  UAVARENA_CONFIG_KEY(r, "league.eval_episodes", eval_episodes, "", "episodes E per payoff cell");
  UAVARENA_CONFIG_KEY(r, "league.eval_seed", eval_seed, "",
                      "seed of the evaluation episodes, the same in every cell; 0: from seed");
  UAVARENA_CONFIG_KEY(r, "league.eval_worlds", eval_worlds, "", "worlds stepped together (eval)");
  UAVARENA_CONFIG_KEY(r, "league.eval_threads", eval_threads, "", "threads over worlds (eval)");
#define UAVARENA_LEAGUE_ROLE_KEYS(reg, role)                                                    \
  UAVARENA_CONFIG_KEY(reg, "league." #role "_steps", role.steps, "",                            \
                      "training budget of each new " #role " (learner steps)");                 \
  UAVARENA_CONFIG_KEY(reg, "league." #role "_epsilon_start", role.epsilon_start, "",            \
                      "exploration at the start of each new " #role "'s training");             \
  UAVARENA_CONFIG_KEY(reg, "league." #role "_teacher", role.teacher, "",                        \
                      "demonstrations and imitation toward: auto (the pool's strongest " #role  \
                      " against the opponents' meta-strategy) | none | scripted name | "        \
                      "checkpoint");                                                            \
  UAVARENA_CONFIG_KEY(reg, "league." #role "_demo_steps", role.demo_steps, "",                  \
                      "learner steps of the teacher's demonstrations (at most a quarter)");     \
  UAVARENA_CONFIG_KEY(reg, "league." #role "_demo_noise", role.demo_noise, "",                  \
                      "share of random actions in the demonstrations");                         \
  UAVARENA_CONFIG_KEY(reg, "league." #role "_expert_weight", role.expert_weight, "",            \
                      "weight of the large-margin imitation loss toward the teacher; 0 = off"); \
  UAVARENA_CONFIG_KEY(reg, "league." #role "_expert_margin", role.expert_margin, "",            \
                      "margin of the imitation loss");                                          \
  UAVARENA_CONFIG_KEY(reg, "league." #role "_expert_decay", role.expert_decay, "",              \
                      "share of the budget over which the imitation weight falls to 0");        \
  UAVARENA_CONFIG_KEY(reg, "league." #role "_warm_start", role.warm_start, "",                  \
                      "parent (the pool's strongest " #role                                     \
                      " checkpoint that fits, by the payoff matrix) | scratch");                \
  UAVARENA_CONFIG_KEY(reg, "league." #role "_none_share", role.none_share, "",                  \
                      "share of each new " #role "'s training episodes without an opponent")
  UAVARENA_LEAGUE_ROLE_KEYS(r, collector);
  UAVARENA_LEAGUE_ROLE_KEYS(r, jammer);
#undef UAVARENA_LEAGUE_ROLE_KEYS
  UAVARENA_CONFIG_KEY(r, "league.initial_collector", initial_collector, "",
                      "generation-0 collectors: scripted names or checkpoints, comma-separated");
  UAVARENA_CONFIG_KEY(r, "league.initial_jammer", initial_jammer, "",
                      "generation-0 jammers: scripted names or checkpoints, comma-separated");
  UAVARENA_CONFIG_KEY(r, "league.exploiters", exploiters, "",
                      "exploiters per generation and role, each trained only against the other "
                      "role's league.exploiter_target");
  UAVARENA_CONFIG_KEY(r, "league.exploiter_target", exploiter_target, "",
                      "newest (the other role's newest main member) | nash (its Nash support, "
                      "at the Nash weights)");
  return r;
}

}  // namespace

const KeyRegistry<LeagueConfig>& league_keys() {
  static const KeyRegistry<LeagueConfig> keys = make_league_keys();
  return keys;
}

std::optional<std::string> validate(const LeagueConfig& c) {
  if (c.generations < 0 || c.generations > 10000)
    return config_key_error("league.generations", "must be in 0..10000");
  try {
    parse_meta_solver(c.meta_solver);
  } catch (const std::invalid_argument& e) {
    return config_key_error("league.meta_solver", e.what());
  }
  if (!(c.pfsp_p > 0)) return config_key_error("league.pfsp_p", "must be positive");
  if (c.payoff != "score" && c.payoff != "sr")
    return config_key_error("league.payoff", "must be score or sr");
  if (c.eval_episodes < 1 || c.eval_episodes > 100000000)
    return config_key_error("league.eval_episodes", "must be positive");
  if (c.eval_worlds < 1 || c.eval_worlds > 4096)
    return config_key_error("league.eval_worlds", "must be in 1..4096");
  if (c.eval_threads < 1 || c.eval_threads > 256)
    return config_key_error("league.eval_threads", "must be in 1..256");
  if (auto err = validate(c.collector, "league.collector_")) return err;
  if (auto err = validate(c.jammer, "league.jammer_")) return err;
  if (c.jammer.none_share != 0)
    return config_key_error("league.jammer_none_share",
                            "must be 0 (a jammer's episodes always have collectors)");
  if (c.exploiters < 0 || c.exploiters > 8)
    return config_key_error("league.exploiters", "must be in 0..8");
  if (c.exploiter_target != "newest" && c.exploiter_target != "nash")
    return config_key_error("league.exploiter_target", "must be newest or nash");
  for (Role role : {Role::kCollector, Role::kJammer}) {
    const std::string key = std::string("league.initial_") + role_name(role);
    const std::vector<std::string> names = initial_members(c, role);
    if (names.empty())
      return config_key_error(key, "must name a policy (scripted name or checkpoint)");
    if (names.size() > 26) return config_key_error(key, "at most 26 members");
    std::set<std::string> seen;
    for (const std::string& n : names) {
      if (n.empty() || n == "none")
        return config_key_error(
            key, "must name policies (scripted names or checkpoints, comma-separated)");
      if (!seen.insert(n).second) return config_key_error(key, "names '" + n + "' twice");
    }
  }
  return std::nullopt;
}

std::optional<std::string> validate(const LeagueSettings& s) {
  if (auto err = validate(s.scenario)) return err;
  if (!s.scenario.has_jammer())
    return std::string(
               "config key 'scenario.name': a league needs a scenario with a jammer (got '") +
           s.scenario.name + "' without jammer.enabled)";
  if (auto err = validate(s.league)) return err;
  for (const char* role : {"collector", "jammer"}) {
    const Role r = std::string(role) == "collector" ? Role::kCollector : Role::kJammer;
    TrainConfig t = response_train_config(s.train, r, s.league.training(r), "", "");
    t.eval_every = t.checkpoint_every;
    if (auto err = validate(t)) return err;
  }
  return std::nullopt;
}

uint64_t effective_eval_seed(const LeagueSettings& s) {
  return s.league.eval_seed != 0 ? s.league.eval_seed
                                 : derive_seed(s.seed, seed_stream::kHeldOutEval);
}

std::string recipe_prefix(Role role) {
  return std::string("league.") + role_name(role) + ".";
}

IniPairs ini_entries(const LeagueSettings& s) {
  IniPairs recipes;
  for (Role role : {Role::kCollector, Role::kJammer})
    for (const auto& [key, value] : s.league.training(role).recipe)
      recipes.emplace_back(recipe_prefix(role) + key, value);
  return with_seed(s.seed, {scenario_keys().entries(s.scenario), train_keys().entries(s.train),
                            league_keys().entries(s.league), recipes});
}

void set_recipe_entry(LeagueConfig& league, Role role, const std::string& key,
                      const std::string& value) {
  IniPairs& recipe = (role == Role::kCollector ? league.collector : league.jammer).recipe;
  auto at =
      std::lower_bound(recipe.begin(), recipe.end(), key,
                       [](const auto& entry, const std::string& k) { return entry.first < k; });
  if (at != recipe.end() && at->first == key)
    at->second = value;
  else
    recipe.insert(at, {key, value});
}

std::string to_ini(const LeagueSettings& s) {
  return format_ini(ini_entries(s));
}

LeagueSettings settings_from_ini(const std::string& text, const std::string& source) {
  const std::vector<IniEntry> entries = parse_ini(text, source);
  LeagueSettings s;
  std::string name = "single";
  for (const IniEntry& e : entries)
    if (e.key == "scenario.name") name = e.value;
  std::optional<ScenarioConfig> preset = scenario_preset(name);
  if (!preset)
    throw FileError(source + ": config key 'scenario.name': unknown scenario '" + name + "'");
  s.scenario = *preset;
  // A manifest holds every recipe entry and both none shares; one without
  // league.collector_none_share predates them, and its trainings had neither.
  for (Role role : {Role::kCollector, Role::kJammer}) {
    ResponseTraining& t = role == Role::kCollector ? s.league.collector : s.league.jammer;
    t.recipe.clear();
    t.none_share = 0;
  }
  for (const IniEntry& e : entries) {
    const std::string& k = e.key;
    const std::string& v = e.value;
    std::optional<std::string> err;
    if (k == "seed") {
      char* end = nullptr;
      errno = 0;
      unsigned long long seed = std::strtoull(v.c_str(), &end, 10);
      if (v.empty() || v[0] == '-' || *end != '\0' || errno == ERANGE)
        err = "config key 'seed': not an unsigned 64-bit integer (got '" + v + "')";
      s.seed = seed;
    } else if (scenario_keys().find(k)) {
      err = scenario_keys().set(s.scenario, k, v);
    } else if (train_keys().find(k)) {
      err = train_keys().set(s.train, k, v);
    } else if (league_keys().find(k)) {
      err = league_keys().set(s.league, k, v);
    } else if (k.rfind(recipe_prefix(Role::kCollector), 0) == 0 ||
               k.rfind(recipe_prefix(Role::kJammer), 0) == 0) {
      const Role role =
          k.rfind(recipe_prefix(Role::kCollector), 0) == 0 ? Role::kCollector : Role::kJammer;
      const std::string key = k.substr(recipe_prefix(role).size());
      err = recipe_entry_error(recipe_prefix(role), key, v);
      if (!err) set_recipe_entry(s.league, role, key, v);
    } else if (k == "league.warm_start") {
      // Version-1 manifests: one warm-start rule for both roles.
      err = league_keys().set(s.league, "league.collector_warm_start", v);
      if (!err) err = league_keys().set(s.league, "league.jammer_warm_start", v);
    } else {
      err = "unknown config key '" + k + "'";
    }
    if (err) throw FileError(source + ": " + *err);
  }
  return s;
}

}  // namespace uavarena

// The league's configuration (league.* keys) and its state as stored in manifest.json (the
// schema is in league/league.h): settings, pools, payoff matrix, generations, progress.
// Free of LibTorch, so that the manifest validation can be fuzzed on its own
// (fuzz/fuzz_manifest.cpp).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "arena/observation.h"
#include "arena/scenario_config.h"
#include "core/config_keys.h"
#include "league/meta_solver.h"
#include "players/train_config.h"

namespace uavarena {

struct LeagueConfig {
  int generations = 6;               // generations after generation 0
  std::string meta_solver = "nash";  // uniform | nash | pfsp_hard | pfsp_var | latest
  double pfsp_p = 2.0;               // exponent of pfsp_hard
  std::string payoff = "score";      // score (success x DR) | sr (success)
  long long eval_episodes = 100;     // E episodes per payoff cell
  unsigned long eval_seed = 0;       // seed of the evaluation episodes; 0: from seed
  int eval_worlds = 16;              // worlds stepped together while evaluating
  int eval_threads = 1;              // threads over worlds while evaluating
  // Each generation's new members: role-specific training (league.collector_* and
  // league.jammer_* keys; players/train_config.h).
  ResponseTraining collector = default_response_training(Role::kCollector);
  ResponseTraining jammer = default_response_training(Role::kJammer);
  // Generation 0: one or more members per role, comma-separated scripted names or
  // checkpoints (for example "models/collector_single.pt,evade").
  std::string initial_collector = "greedy";
  std::string initial_jammer = "chase";
  // Exploiters (after AlphaStar's league): per generation and role, this many more members,
  // each trained only against the other role's `exploiter_target`: "newest" (its newest main
  // member; in generation 1, generation 0's Nash support) or "nash" (its Nash support at the
  // previous generation, at the Nash weights).
  // They enter the pool as the main members do.
  int exploiters = 0;
  std::string exploiter_target = "newest";

  const ResponseTraining& training(Role role) const {
    return role == Role::kCollector ? collector : jammer;
  }
};

// The generation-0 members of a role: league.initial_collector / initial_jammer split at ','.
std::vector<std::string> initial_members(const LeagueConfig& config, Role role);

const KeyRegistry<LeagueConfig>& league_keys();

// Checks the config; returns a message naming the key, or nothing.
std::optional<std::string> validate(const LeagueConfig& config);

// Everything a league is a function of.
struct LeagueSettings {
  ScenarioConfig scenario;  // the jammer scenario (scenario.name = jammer)
  TrainConfig train;        // hyperparameters of every training; role and total_steps are
                            // set by the league (league.collector_steps / jammer_steps)
  LeagueConfig league;
  uint64_t seed = 1;
};

// Checks all three configs and that the scenario is the jammer scenario.
std::optional<std::string> validate(const LeagueSettings& settings);

// The evaluation seed actually used (league.eval_seed, or one derived from the seed).
uint64_t effective_eval_seed(const LeagueSettings& settings);

// Every key with its value ("seed", then the scenario, training and league keys, then the
// roles' recipes as league.collector.<key> and league.jammer.<key>).
IniPairs ini_entries(const LeagueSettings& settings);

// "league.collector." / "league.jammer.": the prefix of a role's recipe keys.
std::string recipe_prefix(Role role);
// Sets `key` (a train, d3qn, reward, jammer_reward or obs key) in the role's recipe.
void set_recipe_entry(LeagueConfig& league, Role role, const std::string& key,
                      const std::string& value);
// The same as an INI file (a valid --config file for `uavarena league`).
std::string to_ini(const LeagueSettings& settings);

// Parses what to_ini wrote. Throws FileError naming `source` and the bad line or key.
LeagueSettings settings_from_ini(const std::string& text, const std::string& source);

struct PoolMember {
  std::string id;  // "c0", "j3", ...
  Role role = Role::kCollector;
  int generation = 0;
  std::string parent;  // the same-role member it descends from (warm start); empty: none
  bool warm_started = false;
  long long budget_steps = 0;  // training steps (0 for initial members)
  std::string checkpoint;      // relative to the league dir; empty for scripted members
  std::string scripted;        // scripted policy name; empty for checkpoints
  std::string source;          // initial members: the name or path the config gave
  std::string teacher;         // trained members: the member id (or policy) it imitated
  // An exploiter (league.exploiters): the ids of the other role's members it trained
  // against; empty for a main member.
  std::vector<std::string> exploits;
  bool exploiter() const { return !exploits.empty(); }
};

// The policy a pool member plays: its scripted name, or its checkpoint under the league
// directory `dir` (as stored when `dir` is empty).
std::string member_policy(const std::string& dir, const PoolMember& member);
// The seed the league loads a member with (it matters only for a scripted "random"):
// seed_stream::kLeagueMember + 2 g + role, derived from the league's seed.
uint64_t member_seed(uint64_t league_seed, const PoolMember& member);

struct PayoffCell {
  double mean = 0, se = 0;
  int generation = 0;  // generation in which the cell was evaluated
};

struct CellResult {
  int row = 0, col = 0;
  double mean = 0, se = 0;
};

// Meta-strategies after a generation (the opponents of the next one).
struct GenerationRecord {
  int generation = 0;
  std::string meta_solver;
  std::vector<double> collectors, jammers;  // meta-strategy weights over the pools
  NashSolution nash;                        // of the payoff matrix (value: the Nash value)
  double nash_conv = 0;                     // of (collectors, jammers) in the matrix game
};

struct LeagueProgress {
  int generation = 0;
  // The generation's new members that are ready: generation 0 has the initial members,
  // every later generation one per role.
  std::vector<PoolMember> collectors, jammers;
  std::vector<CellResult> cells;  // cells with a new member that are done

  std::vector<PoolMember>& members(Role role) {
    return role == Role::kCollector ? collectors : jammers;
  }
  const std::vector<PoolMember>& members(Role role) const {
    return role == Role::kCollector ? collectors : jammers;
  }
};

struct LeagueState {
  LeagueSettings settings;
  std::vector<PoolMember> collectors, jammers;
  std::vector<std::vector<PayoffCell>> payoff;  // [collector][jammer]
  std::vector<GenerationRecord> generations;    // one per completed generation
  std::optional<LeagueProgress> progress;       // the generation in flight

  std::vector<std::vector<double>> mean_matrix() const;
  bool complete() const { return !progress.has_value(); }
  const std::vector<PoolMember>& pool(Role role) const {
    return role == Role::kCollector ? collectors : jammers;
  }
};

nlohmann::json to_json(const LeagueState& state);
nlohmann::json to_json(const GenerationRecord& record, const LeagueState& state);

// One pool member as the manifest stores it, and back: `parse_member` validates it as the
// manifest reader does (messages start with `where`; its checkpoint must exist under `dir`).
nlohmann::json member_to_json(const PoolMember& member);
PoolMember parse_member(const nlohmann::json& j, Role role, const std::string& where,
                        const std::string& dir);

// Validates the text of a manifest.json: JSON syntax, required fields and types, version,
// pools (ids, roles, generations), matrix sizes against the pools, config keys, and that the
// checkpoint files of members exist (`file_exists`, given paths under `dir`). `path` names
// the file in messages. Throws FileError whose message names the file and the problem, and
// nothing else.
LeagueState parse_manifest(const std::string& text, const std::string& path, const std::string& dir,
                           const std::function<bool(const std::string&)>& file_exists);

// Reads and validates `dir`/manifest.json: JSON syntax, required fields and types, version,
// pools (ids, roles, generations), matrix sizes against the pools, checkpoint files present,
// config keys. Throws FileError whose message names manifest.json and the problem.
LeagueState load_league(const std::string& dir);

// dir + "/manifest.json"; "c3" / "j3" for the members of generation 3; the k-th initial
// member of a role is "c0", "c0b", "c0c", ... (k < 26).
std::string manifest_path(const std::string& dir);
std::string member_id(Role role, int generation, int k = 0);

}  // namespace uavarena

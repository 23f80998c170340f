// The league: population training of collectors and jammers against pools of their past
// opponents (PSRO with a choice of meta-solver).
//
// Each role has a pool of frozen snapshots. Generation 0 holds the initial members
// (league.initial_collector, default the scripted greedy collector or a naive checkpoint;
// league.initial_jammer, default the scripted chasing jammer). Generation g >= 1:
//   1. meta-strategies of both pools from the empirical payoff matrix after generation g-1
//      (rows collectors, columns jammers, entry = mean mission score over E episodes);
//   2. a new collector trains against the jammer meta-strategy (a mixture sampled per
//      episode) and a new jammer against the collector meta-strategy -- both from the same
//      matrix, so the two trainings are independent of each other;
//      warm start from the parent (the same-role member with the highest meta-strategy
//      weight among the checkpoints of the learner's architecture; ties to the newest) or
//      from scratch (league.warm_start = scratch, or no such member yet);
//   3. only the new row and the new column are evaluated: E episodes per cell with the same
//      evaluation seed in every cell (common random numbers); mean and standard error kept;
//   4. the new members join the pools and the manifest is rewritten atomically.
//
// The league directory:
//   manifest.json       the whole state (schema below); rewritten atomically after every phase
//   payoff.csv          the payoff matrix with standard errors (format of `uavarena h2h`)
//   meta/gen_NNN.json   the meta-strategies (and Nash equilibrium) after generation NNN
//   policies/<id>.pt    frozen snapshots (+ .json sidecar); trainings run in policies/<id>.run/
//   league.log          one line per phase, with wall-clock times
//
// manifest.json (version 1):
//   {"format": "uavarena-league", "version": 1,
//    "config_ini": "seed = ...\n[scenario]\n...",   every key: scenario, train, d3qn, league
//    "seed": S,
//    "pools": {"collector": [MEMBER...], "jammer": [MEMBER...]},
//    "payoff": {"metric": "score", "episodes": E, "eval_seed": S2,
//               "rows": [ids], "cols": [ids], "mean": [[..]], "se": [[..]],
//               "generation": [[..]]},           generation in which each cell was evaluated
//    "generations": [GEN...],                       one per completed generation 0..g
//    "progress": null | {"generation": g, "collector": MEMBER|null, "jammer": MEMBER|null,
//                        "cells": [{"row", "col", "mean", "se"}...]}}
//   MEMBER = {"id": "c3", "role": "collector", "generation": 3, "parent": "c1"|null,
//             "warm_started": bool, "budget_steps": N, "checkpoint": "policies/c3.pt"|null,
//             "scripted": "greedy"|null, "source": "..."|null}
//   GEN = {"generation": g, "meta_solver": "nash", "collectors": [w...], "jammers": [w...],
//          "collector_ids": [..], "jammer_ids": [..], "nash_value": v,
//          "nash": {"collectors": [..], "jammers": [..]}, "nash_conv": x}
//   `progress` is the generation in flight: which new members are ready and which of its
//   cells are done. It is null when the league has reached league.generations.
//
// Resume: run_league(..., resume = true) continues from the manifest. A training cut midway
// resumes its Trainer from policies/<id>.run/resume.bin; finished cells are not evaluated
// again; the final manifest equals that of an uninterrupted run (bit for bit), because every
// training and evaluation is a deterministic function of the config and seed. (A scripted
// "random" member is the exception: its generator restarts with a resumed training.)
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "arena/config_keys.h"
#include "arena/scenario_config.h"
#include "league/meta_solver.h"
#include "players/trainer.h"

namespace uavarena {

struct LeagueConfig {
  int generations = 6;                       // generations after generation 0
  std::string meta_solver = "nash";          // uniform | nash | pfsp_hard | pfsp_var | latest
  double pfsp_p = 2.0;                       // exponent of pfsp_hard
  std::string payoff = "score";              // score (success x DR) | sr (success)
  long long eval_episodes = 100;             // E episodes per payoff cell
  unsigned long eval_seed = 0;               // seed of the evaluation episodes; 0: from seed
  int eval_worlds = 16;                      // worlds stepped together while evaluating
  int eval_threads = 1;                      // threads over worlds while evaluating
  long long collector_steps = 200000;        // training budget of each new collector
  long long jammer_steps = 200000;           // training budget of each new jammer
  std::string warm_start = "parent";         // parent | scratch
  std::string initial_collector = "greedy";  // generation 0: scripted name or checkpoint
  std::string initial_jammer = "chase";      // generation 0: scripted name or checkpoint
};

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

// Every key as an INI file (a valid --config file for `uavarena league`).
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
};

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
  std::optional<PoolMember> collector, jammer;  // new members that are ready
  std::vector<CellResult> cells;                // cells of the new row / column that are done
};

struct LeagueState {
  LeagueSettings settings;
  std::vector<PoolMember> collectors, jammers;
  std::vector<std::vector<PayoffCell>> payoff;  // [collector][jammer]
  std::vector<GenerationRecord> generations;    // one per completed generation
  std::optional<LeagueProgress> progress;       // the generation in flight

  std::vector<std::vector<double>> mean_matrix() const;
  bool complete() const { return !progress.has_value(); }
};

nlohmann::json to_json(const LeagueState& state);
nlohmann::json to_json(const GenerationRecord& record, const LeagueState& state);

// Reads and validates `dir`/manifest.json: JSON syntax, required fields and types, version,
// pools (ids, roles, generations), matrix sizes against the pools, checkpoint files present,
// config keys. Throws FileError whose message names manifest.json and the problem.
LeagueState load_league(const std::string& dir);

// The state's payoff matrix as CSV: "collector,<jammer ids...>,se:<jammer ids...>", one row
// per collector with the means, then the standard errors.
std::string payoff_csv(const std::vector<std::string>& rows, const std::vector<std::string>& cols,
                       const std::vector<std::vector<double>>& mean,
                       const std::vector<std::vector<double>>& se);

// What happened, reported after each phase once it is durable in manifest.json.
struct LeagueEvent {
  enum class Kind { kMemberReady, kCellDone, kGenerationDone };
  Kind kind = Kind::kMemberReady;
  int generation = 0;
  std::string member;      // kMemberReady
  int row = -1, col = -1;  // kCellDone
  double mean = 0, se = 0;
};

struct LeagueHooks {
  // After every phase (a member ready, a cell evaluated, a generation committed). May
  // throw: tests use that to simulate a kill between phases.
  std::function<void(const LeagueEvent&)> on_phase;
  // Training progress of member `id` (from the Trainer). May throw (a kill mid-training).
  std::function<void(const std::string& id, const TrainProgress&)> on_train_progress;
  // Evaluation progress of cell (row, col): episodes done of total.
  std::function<void(int row, int col, int64_t done, int64_t total)> on_eval_progress;
  // Every line written to league.log.
  std::function<void(const std::string& line)> on_log;
};

// Runs a league in `dir` up to settings.league.generations, and returns the final state.
// Without `resume`: `dir` must not hold a manifest.json (nor a non-empty policies/).
// With `resume`: continues from dir/manifest.json; `settings` must equal the manifest's
// except league.generations (which may grow or shrink), train.threads and
// league.eval_threads. Throws FileError (bad files or settings), std::invalid_argument
// (invalid settings), or whatever the hooks throw.
LeagueState run_league(const LeagueSettings& settings, const std::string& dir, bool resume,
                       const LeagueHooks& hooks = {});

}  // namespace uavarena

// Held-out robustness: each compared player's worst case and mean over opponents that none of
// the compared players trained against or was chosen on.
//
// The compared players of a role face one held-out set of the other role:
//   * the fixed opponents given (scripted policies, members of another league run);
//   * fresh best responses (BRs), trained after the fact through the best-response oracle
//     (league/best_response.h: the role's recipe) against each compared player, `br_seeds`
//     seeds each. Every BR is held out for every compared player of the role: the BRs
//     against A are opponents B never saw either.
// Every cell plays the same E episodes (one evaluation seed: common random numbers). A BR is
// snapshotted after each budget of `budgets` (one training continued); the held-out set holds
// the last snapshot, and the curve of each compared player against its own BRs at every
// budget shows whether the BRs have levelled off.
//
// What each side optimises: a collector BR its shaped reward ([reward] with its role's
// recipe); a jammer BR the scenario's jammer reward (the jammer scenario: the game, minus the
// collectors' mission score). The payoff reported is the collectors' mission score
// (success x DR): a compared collector's worst case is its lowest score over the held-out
// jammers, a compared jammer's is the highest score a held-out collector reaches against it.
//
// Files in the output directory:
//   settings.json       what the run is a function of (a resume must give the same)
//   br/<job>/           a BR's training directory (players/trainer.h) and policy_<budget>.pt
//   cells.csv           one line per cell: collector, jammer, kind, sr, score and intervals
//   result.json         the result (below), written last
// result.json (format "uavarena-robustness", version 1):
//   {"format", "version", "episodes", "eval_seed", "budgets", "br_seeds",
//    "players": [{"label", "role", "policy", "worst": {"opponent", "kind", "score",
//                 "score_ci"}, "mean": {"score", "score_ci", "opponents"},
//                 "worst_by_kind": {"fixed": {...}, "best_response": {...}},
//                 "curve": [{"seed", "budget_steps", "score", "score_ci"}...]}...],
//    "best_responses": [{"job", "role", "against", "seed", "train_seed", "budgets",
//                        "teacher", "init", "dir"}...],
//    "cells": [{"player", "player_role", "collector", "jammer", "kind", "summary"}...],
//    "provenance"}   player: the compared player whose cell it is; kind: fixed |
//                    best_response | curve (its own BR at an earlier budget)
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/metrics.h"
#include "arena/scenario_config.h"
#include "core/stats.h"
#include "players/mixture.h"
#include "players/train_config.h"
#include "players/trainer.h"

namespace uavarena {

struct RobustnessPlayer {
  std::string label;  // as printed ("evade", "league Nash collector", ...)
  Mixture mixture;    // one policy or a mixture
};

struct RobustnessSettings {
  ScenarioConfig scenario;  // must have a jammer
  TrainConfig train;        // the BRs' shared hyperparameters ([train], [d3qn])
  std::vector<RobustnessPlayer> collectors, jammers;  // compared (either may be empty)
  // The fixed held-out opponents of the compared jammers (collectors) and of the compared
  // collectors (jammers).
  std::vector<RobustnessPlayer> held_out_collectors, held_out_jammers;
  std::vector<long long> budgets = {50000, 150000, 400000};  // ascending
  int br_seeds = 2;
  // Each BR role's training: the oracle's defaults (its recipe) with a teacher and a warm
  // start (empty: from scratch). A BR has no episodes without its target (none_share 0).
  ResponseTraining collector_response = default_response_training(Role::kCollector);
  ResponseTraining jammer_response = default_response_training(Role::kJammer);
  std::string collector_br_init, jammer_br_init;
  int64_t episodes = 1000;
  uint64_t eval_seed = 1;
  int eval_worlds = 16;
  uint64_t seed = 1;  // the BRs' training seeds derive from it
};

// Calls f(player, role) for every compared and fixed held-out player: the collectors and the
// held-out collectors, then the jammers and the held-out jammers.
void for_each_player(const RobustnessSettings& s,
                     const std::function<void(const RobustnessPlayer&, Role)>& f);

struct RobustnessHooks {
  std::function<void(const std::string& job, const TrainProgress&)> on_train_progress;
  std::function<void(const std::string& line)> on_log;
  std::function<void(int64_t cell, int64_t cells)> on_eval_progress;
};

// One cell of a compared player: the opponent, its kind ("fixed" or "best_response") and the
// collectors' per-episode mission scores over the common episodes.
struct OpponentCell {
  std::string opponent, kind;
  std::vector<double> scores;
  Interval score_ci;  // the cell's interval (summarize's)
};

struct RobustnessFigure {
  std::string opponent, kind;  // the opponent of the worst case (empty for a mean)
  double score = 0;
  Interval score_ci;
};

// A compared player's worst case over `cells` (the lowest mean score for a collector, the
// highest for a jammer: the strongest opponent), and its mean over them: per episode the mean
// over opponents, then the mean and a bootstrap interval over the episodes (common episodes,
// so the opponents' scores of one episode are paired). `kind` non-empty: only those cells.
// Throws std::invalid_argument for no cells or cells of different lengths.
RobustnessFigure worst_case(const std::vector<OpponentCell>& cells, Role player_role,
                            const std::string& kind = "");
RobustnessFigure mean_over_opponents(const std::vector<OpponentCell>& cells, uint64_t seed);

// Trains the BRs (spread over the ranks of parallel::world()), evaluates every cell (shared by
// the ranks), writes the files above and returns result.json (on the root; other ranks: null).
// `resume` keeps the BR snapshots already made. Throws std::invalid_argument (bad settings),
// FileError, or what the hooks throw.
nlohmann::json run_robustness(const RobustnessSettings& settings, const std::string& out_dir,
                              bool resume, const RobustnessHooks& hooks = {});

}  // namespace uavarena

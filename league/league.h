// The league: population training of collectors and jammers against pools of their past
// opponents (PSRO with a choice of meta-solver).
//
// Each role has a pool of frozen snapshots. Generation 0 holds the initial members, one or
// more per role (league.initial_collector, default the scripted greedy collector, for example
// "models/collector_single.pt,evade"; league.initial_jammer, default the scripted chasing
// jammer; ids c0, c0b, c0c, ...), and every pair of them is evaluated. Generation g >= 1:
//   1. meta-strategies of both pools from the empirical payoff matrix after generation g-1
//      (rows collectors, columns jammers, entry = mean mission score over E episodes);
//   2. a new collector trains against the jammer meta-strategy (a mixture sampled per
//      episode, with league.collector_none_share of episodes without a jammer) and a new
//      jammer against the collector meta-strategy -- both from the same matrix, so the two
//      trainings are independent of each other -- through the best-response oracle
//      (league/best_response.h) with the role's settings (league.collector_* /
//      league.jammer_*) and recipe (league.collector.KEY / league.jammer.KEY: its own train,
//      d3qn, reward and obs keys); league.exploiters more per role ("c3b", ...) train only
//      against the other role's newest main member or Nash support; each imitates the teacher, the
//      pool's strongest member of its role against those opponents by the matrix
//      (league.<role>_teacher = auto), and starts from the parent, the strongest of the role's
//      checkpoints whose weights fit (same widths and action set, this layout or a narrower one
//      that maps: D3QNLearner::load_mapped); ties go to the newest; no such checkpoint (or
//      league.<role>_warm_start = scratch): from scratch;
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
// manifest.json (version 2; version 1, with one generation-0 member per role and progress
// fields "collector" / "jammer", is still read):
//   {"format": "uavarena-league", "version": 2,
//    "config_ini": "seed = ...\n[scenario]\n...",   every key: scenario, train, d3qn, league
//    "seed": S,
//    "pools": {"collector": [MEMBER...], "jammer": [MEMBER...]},
//    "payoff": {"metric": "score", "episodes": E, "eval_seed": S2,
//               "rows": [ids], "cols": [ids], "mean": [[..]], "se": [[..]],
//               "generation": [[..]]},           generation in which each cell was evaluated
//    "generations": [GEN...],                       one per completed generation 0..g
//    "progress": null | {"generation": g, "collectors": [MEMBER...], "jammers": [MEMBER...],
//                        "cells": [{"row", "col", "mean", "se"}...]}}
//   MEMBER = {"id": "c3", "role": "collector", "generation": 3, "parent": "c1"|null,
//             "warm_started": bool, "budget_steps": N, "checkpoint": "policies/c3.pt"|null,
//             "scripted": "greedy"|null, "source": "..."|null, "teacher": "c0b"|null,
//             "exploits": ["j2"] (exploiters only)}
//   GEN = {"generation": g, "meta_solver": "nash", "collectors": [w...], "jammers": [w...],
//          "collector_ids": [..], "jammer_ids": [..], "nash_value": v,
//          "nash": {"collectors": [..], "jammers": [..]}, "nash_conv": x}
//   `progress` is the generation in flight: which of its new members are ready (generation 0:
//   the initial members; later ones: one per role) and which of its cells are done. It is null when
//   the league has reached league.generations.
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

#include "arena/scenario_config.h"
#include "core/config_keys.h"
#include "league/manifest.h"
#include "league/meta_solver.h"
#include "players/mixture.h"
#include "players/trainer.h"

namespace uavarena {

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
  // A held-out evaluation of each trained member against the opponents it trained against
  // (its summary.json's final_eval, which report --run shows), on `eval_seed`, a stream
  // neither the trainings nor the payoff cells use, in the member's training scenario (the
  // league's with the role's recipe: its observation layout). Returns the Trainer's
  // evaluator; empty: none (the payoff cells are the league's own evaluation). It runs once,
  // at the end of the member's training, with fresh opponents, so it leaves the training and
  // payoffs as they are.
  std::function<TrainEvaluator(Role role, const ScenarioConfig& scenario, const Mixture& opponents,
                               uint64_t eval_seed)>
      held_out_evaluator;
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

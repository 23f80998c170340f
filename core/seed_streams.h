// The named seed streams: derive_seed(seed, STREAM) gives each use of a run's seed its own
// independent numbers (arena/rng.h). One place for them, so that two uses never share a
// stream by accident and a reader can find which numbers a figure was drawn from.
#pragma once

#include <cstdint>

namespace uavarena::seed_stream {

// A held-out evaluation: a training's eval.csv (cli/cmd_train.cpp), the league's payoff cells
// (league.eval_seed = 0) and each member's final evaluation (+ 2 g + role), exploit's cells.
constexpr uint64_t kHeldOutEval = 0xE7A1;
// League members: the seed a member is loaded with (+ 2 g + role; matters only for a scripted
// "random"), and the seed of a member's training (+ 2 g + role; an exploiter derives its own
// from its main member's with its slot).
constexpr uint64_t kLeagueMember = 0x5000;
constexpr uint64_t kLeagueTraining = 0x7000;
// A training (players/trainer.cpp): the learner's initial weights, its exploration, the seed
// its teacher is loaded with.
constexpr uint64_t kLearnerInit = 1;
constexpr uint64_t kExploration = 77;
constexpr uint64_t kTeacher = 78;
// A rollout's draw, per episode, of each side's mixture member (players/rollout.cpp).
constexpr uint64_t kCollectorDraw = 101;
constexpr uint64_t kJammerDraw = 102;
// The rollout planner (players/rollout_planner.cpp): its base, its opponent model's members
// (+ k), and each sample's draw of one of them.
constexpr uint64_t kPlannerBase = 1;
constexpr uint64_t kPlannerOpponents = 100;
constexpr uint64_t kPlannerOpponentDraw = 11;
// exploit: the best response's training, its snapshots' load seed, the bootstrap of the
// differences; the target's, the reference's and the known candidates' members (+ k).
// (kExploitTarget equals kHeadToHeadPlayers, but each derives from its own command's seed.)
constexpr uint64_t kExploitTraining = 0xB0;
constexpr uint64_t kExploitTarget = 0x4000;
constexpr uint64_t kExploitReference = 0x4100;
constexpr uint64_t kExploitKnown = 0x4300;
constexpr uint64_t kExploitSnapshot = 0x4200;
constexpr uint64_t kExploitBootstrap = 0xB007;
// h2h: the members of row/column `index` (+ 2 index + role).
constexpr uint64_t kHeadToHeadPlayers = 0x4000;
// robustness: BR k's training (+ k, then its seed), the players of a cell, the evaluation seed
// when --eval-seed is not given.
constexpr uint64_t kRobustnessTraining = 0xB200;
constexpr uint64_t kRobustnessPlayers = 0xB300;
constexpr uint64_t kRobustnessEval = 0xB0B0;
// robustness: the members of a BR's opponents (+ k), from the BR's training seed.
constexpr uint64_t kRobustnessOpponents = 0x100;
// tune: the opponents' members (+ k), and training seed s (+ s), from the search's seed.
constexpr uint64_t kTuneOpponents = 7000;
constexpr uint64_t kTuneTraining = 1000;

}  // namespace uavarena::seed_stream

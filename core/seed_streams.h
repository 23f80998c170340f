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
// exploit: the best response's training, its snapshots' load seed, the bootstrap of the
// differences; the mixtures' members get kExploit* + k (analysis/exploit.cpp).
constexpr uint64_t kExploitTraining = 0xB0;
constexpr uint64_t kExploitSnapshot = 0x4200;
constexpr uint64_t kExploitBootstrap = 0xB007;
// h2h: the members of row/column `index` (+ 2 index + role).
constexpr uint64_t kHeadToHeadPlayers = 0x4000;
// robustness: BR k's training (+ k, then its seed), the players of a cell, the evaluation seed
// when --eval-seed is not given.
constexpr uint64_t kRobustnessTraining = 0xB200;
constexpr uint64_t kRobustnessPlayers = 0xB300;
constexpr uint64_t kRobustnessEval = 0xB0B0;

}  // namespace uavarena::seed_stream

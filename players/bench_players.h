// Throughput of the learner for `uavarena bench`: acting latency at batch 1 and 64, one
// gradient update at batch 64, and which BLAS LibTorch is running on. Medians of repeats.
#pragma once

#include <nlohmann/json.hpp>

namespace uavarena {

// obs_dim and num_actions default to the single scenario's collector.
nlohmann::json bench_players(int repeats, bool quick, int obs_dim = 390, int num_actions = 81);

// End-to-end learner steps/s of the default single-collector training (TrainConfig's
// defaults, `steps` learner steps, a checkpoint half-way and at the end, no evaluation) on
// `threads` threads with as many update shards (players/d3qn.h: the worlds and each update's
// batch shards both run on them). Median of `repeats` runs, each a fresh training in a
// temporary directory, and the median share of each phase of the wall time.
nlohmann::json bench_training(int threads, int repeats, long long steps);

// The rollout planner's cost (players/rollout_planner.h) with the collector's
// [collector_rollout] settings, one decision at a time on one core: decisions/s, and the
// rollouts' env steps/s (world steps with the base and opponent models acting), to set against
// the arena's own step rate.
nlohmann::json bench_rollout_planner(int repeats, bool quick);

}  // namespace uavarena

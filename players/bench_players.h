// Throughput of the learner for `uavarena bench`: acting latency at batch 1 and 64, one
// gradient update at batch 64, and which BLAS LibTorch is running on. Medians of repeats.
#pragma once

#include <nlohmann/json.hpp>

namespace uavarena {

// obs_dim and num_actions default to the single scenario's collector.
nlohmann::json bench_players(int repeats, bool quick, int obs_dim = 390, int num_actions = 81);

}  // namespace uavarena

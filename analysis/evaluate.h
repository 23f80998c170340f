// Evaluation of a pairing: E episodes (numbered 0..E-1, seeds derived from one evaluation
// seed, so every pairing evaluated with the same seed meets the same episodes: common random
// numbers) of a collector side against a jammer side, through players' rollouts.
#pragma once

#include <functional>
#include <vector>

#include "arena/vec_world.h"
#include "players/rollout.h"

namespace uavarena {

struct EvalOptions {
  int64_t episodes = 100;
  uint64_t seed = 1;
  int worlds = 16;
  int threads = 1;
  // Called after each step that finished episodes, with the running count.
  std::function<void(int64_t done, int64_t total)> progress;
};

// Runs the episodes and returns them in episode order. The layouts the environment writes
// are the config's; members that name their own layout get it (see Rollout).
std::vector<FinishedEpisode> evaluate(const ScenarioConfig& config, const Side& collector,
                                      const Side& jammer, const EvalOptions& options);

std::vector<EpisodeMetrics> metrics_of(const std::vector<FinishedEpisode>& episodes);

}  // namespace uavarena

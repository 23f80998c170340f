// Evaluation metrics over episodes with 95% intervals (docs/model.md, "Metrics"):
//  SR  = successes / episodes                         (Wilson interval)
//  CR  = episodes with a UAV collision / episodes     (Wilson interval)
//  DR  = mean over successful episodes of bits collected / bits available (bootstrap)
//  APL = mean path length over successful episodes, metres (bootstrap)
//  mission score = mean over all episodes of success x collected / available (bootstrap)
//  mean SINR while associated (dB), over all associated collector-steps.
#pragma once

#include <string>
#include <vector>

#include "arena/world.h"
#include "core/stats.h"

namespace uavarena {

struct MetricSummary {
  int episodes = 0;
  int successes = 0;
  double sr = 0, dr = 0, cr = 0, apl = 0, score = 0;
  Interval sr_ci, dr_ci, cr_ci, apl_ci, score_ci;
  double obstacle_rate = 0, timeout_rate = 0;
  // Episodes in which the jammer collided with a UAV (0 without a jammer): a crashed jammer
  // jams nothing more, so this is where much of a collector's score against it comes from.
  double jammer_collision_rate = 0;
  Interval jammer_collision_ci;
  double mean_sinr_db = 0;  // NaN when never associated
  double mean_return = 0;   // collector 0's summed reward
};

// `bootstrap_seed` fixes the DR / APL / score intervals.
MetricSummary summarize(const std::vector<EpisodeMetrics>& episodes, uint64_t bootstrap_seed = 1);

// {"episodes": .., "sr": .., "sr_ci": [lo, hi], ...} on one line.
std::string to_json(const MetricSummary& s);

// A short human-readable block: each figure with its 95% interval and what it measures; the
// jammer's collision rate only `with_jammer`.
std::string to_text(const MetricSummary& s, bool with_jammer = true);

}  // namespace uavarena

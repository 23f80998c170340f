// The one episode that `trajectory` and `replay` show: --collector, --jammer, --episode,
// --seed and the scenario keys, resolved as `eval` resolves them, so that the episode is
// the one eval plays with the same seed, players and keys (episode 0 of `eval --episodes N`).
#pragma once

#include <cstdint>
#include <string>

#include "analysis/trajectory.h"
#include "cli/options.h"
#include "players/mixture.h"

namespace uavarena::cli {

struct EpisodeChoice {
  ScenarioConfig config;
  std::string collector_text, jammer_text;
  uint64_t seed = 1;
  int64_t episode = 0;
  LoadedMixture collector, jammer;
};

// Adds --collector (`collector_help`), --jammer, --episode and the scenario config keys.
void add_episode_choice_options(po::options_description& desc, const char* collector_help);

// Resolves and loads the players (throws UsageError / FileError naming a bad one). Without
// --collector: `default_collector`, or a UsageError when it is empty.
EpisodeChoice episode_choice_from(const po::variables_map& vm,
                                  const std::string& default_collector);

// Plays the chosen episode, its trajectory labelled with the players as given.
Trajectory record_episode(const EpisodeChoice& choice);

}  // namespace uavarena::cli

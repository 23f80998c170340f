// Policy options (--collector, --jammer, ...): a mixture in the text form of
// players/mixture.h, loaded for one role. "none" (jammer) means no jammer.
#pragma once

#include <string>

#include "arena/scenario_config.h"
#include "players/mixture.h"

namespace uavarena::cli {

// The mixture `text` of `role`, every member loaded (entry k with seed + 1000 * (k + 1)).
// Throws UsageError / FileError naming the bad entry.
LoadedMixture load_policy_option(const std::string& text, Role role, const ScenarioConfig& scenario,
                                 uint64_t seed);

// Parses `text` as the option `option`; throws UsageError naming it.
Mixture mixture_option(const std::string& option, const std::string& text);

}  // namespace uavarena::cli

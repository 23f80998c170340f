// Policy arguments: "NAME", or a mixture "A,B,C" (uniform) or "A:0.2,B:0.8" (weights), where
// each entry is a scripted name or a checkpoint path. "none" (jammer) means no jammer.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "arena/scenario_config.h"
#include "players/rollout.h"

namespace uavarena::cli {

struct PolicySide {
  std::vector<std::unique_ptr<Policy>> owned;
  Side side;
  std::string description;
};

// Throws UsageError / FileError naming the bad entry.
PolicySide parse_policy_side(const std::string& text, Role role, const ScenarioConfig& scenario,
                             uint64_t seed);

}  // namespace uavarena::cli

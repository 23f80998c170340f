// A mixture of policies for one role: the one way to name opponents, targets and league
// strategies ("A", "A,B" uniform, "A:0.2,B:0.8" weighted; each entry a scripted name or a
// checkpoint path; "none" = nobody). The spec (Mixture) is plain data; loading it gives the
// policies and the rollout's non-owning view of them (players/rollout.h `Side`).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "arena/scenario_config.h"
#include "players/rollout.h"

namespace uavarena {

struct MixtureEntry {
  std::string policy;  // scripted name or checkpoint path
  double weight = 1.0;
  std::string id;  // league member id, when the entry came from a league
};

struct Mixture {
  std::vector<MixtureEntry> entries;  // empty: nobody acts ("none")

  bool empty() const { return entries.empty(); }
  // "A:0.25,B:0.75" with the weights as given (one entry: its policy alone), or "none".
  std::string text() const;
  // The weights normalised to sum 1. Throws std::invalid_argument (message starts with
  // `what`) for an empty mixture, an empty name, "none" as a member, or weights that are
  // negative, not finite or sum to zero.
  std::vector<double> normalised_weights(const std::string& what) const;
};

// Parses the text form. Throws std::invalid_argument naming the bad entry.
Mixture parse_mixture(const std::string& text);

// Fresh policies of a mixture (so stateful scripted members restart in every use), and the
// rollout's view of them.
struct LoadedMixture {
  std::vector<std::unique_ptr<Policy>> owned;
  Side side;
};

// Loads every entry for `role` in `scenario`; entry k gets the seed member_seed(k). Throws
// FileError / std::invalid_argument (players/policy_factory.h) naming the entry.
LoadedMixture load_mixture(const Mixture& mixture, Role role, const ScenarioConfig& scenario,
                           const std::function<uint64_t(size_t)>& member_seed);

}  // namespace uavarena

// A mixture of policies for one role: the one way to name opponents, targets and league
// strategies ("A", "A,B" uniform, "A:0.2,B:0.8" weighted; each entry a scripted name or a
// checkpoint path; "none" = nobody). A jammer mixture may also have "none" as a weighted
// member ("chase:0.4,none:0.2"): the episodes that draw it have no jammer at all (World::reset
// with jammer_present = false), which trains a collector for both. One list syntax everywhere: ','
// between entries, ':' for a weight. Where an option takes one player (--jammer), its entries are
// the mixture's members; where it takes a list of players (h2h, impact), each entry is a player,
// and a mixture among them joins its members with '+' ("chase:0.5+guard:0.5", accepted by
// one-player options too). The spec (Mixture) is plain data; loading it gives the
// policies and the rollout's non-owning view of them (players/rollout.h `Side`).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "arena/scenario_config.h"
#include "players/rollout.h"

namespace uavarena {

struct MixtureEntry {
  std::string policy;  // scripted name, checkpoint path, or "none" (no jammer that episode)
  double weight = 1.0;
  std::string id;  // league member id, when the entry came from a league

  bool absent() const { return policy == "none"; }
};

struct Mixture {
  std::vector<MixtureEntry> entries;  // empty: nobody acts ("none")

  bool empty() const { return entries.empty(); }
  // "A:0.25,B:0.75" with the weights as given (one entry: its policy alone), or "none".
  std::string text() const;
  // text() with the weights normalised to sum 1, to 4 significant digits ("chase:1,guard:2"
  // -> "chase:0.3333,guard:0.6667"): what an episode draws from.
  std::string normalised_text() const;
  // The weights normalised to sum 1. Throws std::invalid_argument (message starts with
  // `what`) for an empty mixture, an empty name, or weights that are negative, not finite or
  // sum to zero.
  std::vector<double> normalised_weights(const std::string& what) const;
};

// Parses the text form (members separated by ',' or '+'). Throws std::invalid_argument naming
// the bad entry.
Mixture parse_mixture(const std::string& text);

// Parses a list of players (h2h, impact): entries separated by ','; an entry is a policy,
// "none", or a '+'-joined mixture. Returns (the entry's text, its mixture) per entry. Throws
// std::invalid_argument for an empty list or entry, a weight outside a mixture, or ';' (the
// old separator of impact, refused so that an old command fails instead of meaning another).
std::vector<std::pair<std::string, Mixture>> parse_player_list(const std::string& text);

// Fresh policies of a mixture (so stateful scripted members restart in every use), and the
// rollout's view of them.
struct LoadedMixture {
  std::vector<std::unique_ptr<Policy>> owned;
  Side side;
};

// Loads every entry for `role` in `scenario`; entry k gets the seed member_seed(k). A "none"
// member becomes a null member of the side (no jammer in the episodes that draw it). Throws
// FileError / std::invalid_argument (players/policy_factory.h) naming the entry, and for a
// "none" member of a collector mixture (an episode needs its collectors).
LoadedMixture load_mixture(const Mixture& mixture, Role role, const ScenarioConfig& scenario,
                           const std::function<uint64_t(size_t)>& member_seed);

}  // namespace uavarena

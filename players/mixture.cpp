#include "players/mixture.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "players/policy_factory.h"

namespace uavarena {

std::string Mixture::text() const {
  if (entries.empty()) return "none";
  if (entries.size() == 1) return entries[0].policy;
  std::string out;
  for (const MixtureEntry& e : entries) {
    char w[32];
    std::snprintf(w, sizeof w, "%.6g", e.weight);
    out += (out.empty() ? "" : ",") + e.policy + ":" + w;
  }
  return out;
}

std::string Mixture::normalised_text() const {
  if (entries.size() < 2) return text();
  Mixture normalised = *this;
  const std::vector<double> w = normalised_weights("mixture");
  for (size_t k = 0; k < w.size(); ++k) {
    char rounded[32];
    std::snprintf(rounded, sizeof rounded, "%.4g", w[k]);
    normalised.entries[k].weight = std::strtod(rounded, nullptr);
  }
  return normalised.text();
}

std::vector<double> Mixture::normalised_weights(const std::string& what) const {
  if (entries.empty()) throw std::invalid_argument(what + ": the mixture has no members");
  double sum = 0;
  for (const MixtureEntry& e : entries) {
    if (e.policy.empty()) throw std::invalid_argument(what + ": a member has no policy name");
    if (!std::isfinite(e.weight) || e.weight < 0)
      throw std::invalid_argument(what + ": weight of '" + e.policy + "' must be finite and >= 0");
    sum += e.weight;
  }
  if (!(sum > 0)) throw std::invalid_argument(what + ": the weights sum to zero");
  std::vector<double> w;
  for (const MixtureEntry& e : entries) w.push_back(e.weight / sum);
  return w;
}

Mixture parse_mixture(const std::string& text) {
  Mixture out;
  if (text == "none") return out;
  std::string members = text;
  std::replace(members.begin(), members.end(), '+', ',');
  // getline drops a trailing empty entry ("chase,"); it is as empty as one in the middle.
  if (!members.empty() && members.back() == ',')
    throw std::invalid_argument("policy list '" + text + "' has an empty entry");
  std::stringstream in(members);
  std::string item;
  while (std::getline(in, item, ',')) {
    MixtureEntry e;
    const size_t colon = item.rfind(':');
    if (colon != std::string::npos) {
      const std::string w = item.substr(colon + 1);
      char* end = nullptr;
      e.weight = std::strtod(w.c_str(), &end);
      if (w.empty() || *end != '\0' || !(e.weight >= 0) || !std::isfinite(e.weight))
        throw std::invalid_argument("policy mixture entry '" + item +
                                    "': weight must be a number >= 0");
      item = item.substr(0, colon);
    }
    if (item.empty()) throw std::invalid_argument("policy list '" + text + "' has an empty entry");
    e.policy = item;
    out.entries.push_back(std::move(e));
  }
  if (out.entries.empty()) throw std::invalid_argument("policy list is empty");
  return out;
}

std::vector<std::pair<std::string, Mixture>> parse_player_list(const std::string& text) {
  if (text.find(';') != std::string::npos)
    throw std::invalid_argument("player list '" + text +
                                "': separate players with ',' (';' is not a separator; a "
                                "mixture joins its members with '+', as in chase:0.5+guard:0.5)");
  if (!text.empty() && text.back() == ',')  // getline would drop the trailing empty entry
    throw std::invalid_argument("player list '" + text + "' has an empty entry");
  std::vector<std::pair<std::string, Mixture>> out;
  std::stringstream in(text);
  std::string entry;
  while (std::getline(in, entry, ',')) {
    if (entry.empty()) throw std::invalid_argument("player list '" + text + "' has an empty entry");
    if (entry.find('+') == std::string::npos && entry.find(':') != std::string::npos)
      throw std::invalid_argument("player list '" + text + "': entry '" + entry +
                                  "' has a weight but is not a mixture (join a mixture's "
                                  "members with '+', as in chase:0.5+guard:0.5)");
    out.emplace_back(entry, parse_mixture(entry));
  }
  if (out.empty()) throw std::invalid_argument("player list is empty");
  return out;
}

LoadedMixture load_mixture(const Mixture& mixture, Role role, const ScenarioConfig& scenario,
                           const std::function<uint64_t(size_t)>& member_seed) {
  LoadedMixture out;
  for (size_t k = 0; k < mixture.entries.size(); ++k) {
    const MixtureEntry& e = mixture.entries[k];
    if (e.absent()) {
      if (role == Role::kCollector)
        throw std::invalid_argument("policy mixture '" + mixture.text() +
                                    "': 'none' can be a member of a jammer mixture only (an "
                                    "episode without a jammer); a collector mixture needs "
                                    "collectors");
      out.side.members.push_back(nullptr);
    } else {
      out.owned.push_back(load_policy(e.policy, role, scenario, member_seed(k)));
      out.side.members.push_back(out.owned.back().get());
    }
    out.side.weights.push_back(e.weight);
  }
  return out;
}

}  // namespace uavarena

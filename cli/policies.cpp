#include "cli/policies.h"

#include <sstream>

#include "cli/options.h"
#include "players/policy_factory.h"

namespace uavarena::cli {

PolicySide parse_policy_side(const std::string& text, Role role, const ScenarioConfig& scenario,
                             uint64_t seed) {
  PolicySide out;
  out.description = text;
  if (text == "none") return out;
  std::stringstream in(text);
  std::string item;
  uint64_t k = 0;
  while (std::getline(in, item, ',')) {
    double weight = 1.0;
    size_t colon = item.rfind(':');
    if (colon != std::string::npos) {
      std::string w = item.substr(colon + 1);
      char* end = nullptr;
      weight = std::strtod(w.c_str(), &end);
      if (w.empty() || *end != '\0' || !(weight >= 0))
        throw UsageError("policy mixture entry '" + item + "': weight must be a number >= 0");
      item = item.substr(0, colon);
    }
    if (item.empty()) throw UsageError("policy list '" + text + "' has an empty entry");
    out.owned.push_back(load_policy(item, role, scenario, seed + 1000 * ++k));
    out.side.members.push_back(out.owned.back().get());
    out.side.weights.push_back(weight);
  }
  return out;
}

}  // namespace uavarena::cli

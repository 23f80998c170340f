#include "cli/policies.h"

#include <stdexcept>

#include "cli/options.h"

namespace uavarena::cli {

Mixture mixture_option(const std::string& option, const std::string& text) {
  try {
    return parse_mixture(text);
  } catch (const std::invalid_argument& e) {
    throw UsageError(option.empty() ? e.what() : "option '" + option + "': " + e.what());
  }
}

LoadedMixture load_policy_option(const std::string& text, Role role, const ScenarioConfig& scenario,
                                 uint64_t seed) {
  return load_mixture(mixture_option("", text), role, scenario,
                      [seed](size_t k) { return seed + 1000 * (k + 1); });
}

}  // namespace uavarena::cli

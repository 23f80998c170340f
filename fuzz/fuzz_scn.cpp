// libFuzzer target: the ORCA conformance-case parser (.scn, tests/data/orca/FORMAT.md).
// parse_orca_scenario must never throw or crash on any text; a scenario it accepts must
// also step (a few steps of small scenarios, so the fuzzer stays fast).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "arena/orca_scenario.h"

using namespace uavarena;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 64 * 1024) return 0;
  OrcaScenarioParse parse =
      parse_orca_scenario(std::string_view(reinterpret_cast<const char*>(data), size));
  if (!parse.ok()) {
    if (parse.error.empty()) __builtin_trap();  // a failure must say why
    return 0;
  }
  OrcaScenario s = *parse.scenario;
  size_t vertices = 0;
  for (const auto& o : s.obstacles) vertices += o.size();
  if (s.agents.size() > 16 || vertices > 64) return 0;
  s.steps = std::min(s.steps, 5);
  run_orca_scenario(s, [](int, const OrcaSimulator&) {});
  return 0;
}

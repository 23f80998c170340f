// libFuzzer target: checkpoint sidecar validation (players/checkpoint_format.h), the
// LibTorch-free part of loading a checkpoint: parse_checkpoint_sidecar, then, for a sidecar
// it accepts, the checks that it can play a role in a scenario (observation_spec, layout
// size, action set). Bad sidecars must come back as FileError, nothing else.
#include <cstddef>
#include <cstdint>
#include <string>

#include "arena/scenario_config.h"
#include "core/atomic_file.h"
#include "players/checkpoint_format.h"

using namespace uavarena;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 64 * 1024) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  static const ScenarioConfig single = *scenario_preset("single");
  static const ScenarioConfig jammer = *scenario_preset("jammer");
  try {
    SidecarInfo info = parse_checkpoint_sidecar(text, "fuzz.json");
    for (const ScenarioConfig* scenario : {&single, &jammer})
      for (Role role : {Role::kCollector, Role::kJammer}) {
        try {
          check_sidecar_plays(info.json, info.obs_dim, info.num_actions, role, *scenario,
                              "fuzz.json");
        } catch (const FileError&) {
        }
      }
    (void)spec_from_sidecar(info.json, "fuzz.json", false);
  } catch (const FileError&) {
  }
  return 0;
}

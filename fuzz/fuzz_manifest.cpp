// libFuzzer target: league manifest validation (league/manifest.h): parse_manifest on any
// text, with every checkpoint file reported present (so the fuzzer reaches the checks after
// the file test). A manifest it accepts must serialise back (to_json) and parse again to the
// same JSON. Bad manifests must come back as FileError, nothing else.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/atomic_file.h"
#include "league/manifest.h"

using namespace uavarena;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 256 * 1024) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto present = [](const std::string&) { return true; };
  LeagueState state;
  try {
    state = parse_manifest(text, "manifest.json", "league", present);
  } catch (const FileError&) {
    return 0;
  }
  const nlohmann::json once = to_json(state);
  LeagueState again = parse_manifest(once.dump(1), "manifest.json", "league", present);
  if (to_json(again) != once) __builtin_trap();  // the round trip must be exact
  return 0;
}

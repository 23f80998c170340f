// libFuzzer target: the two INI readers. (1) The CLI's path: Boost.Program_options reads the
// text as a --config file declaring every scenario and training key, the values go through
// the key registries' strict parsers, then validate(ScenarioConfig) and validate(TrainConfig).
// (2) The league's own INI reader (settings_from_ini, used for manifest.json's config_ini) and
// validate(LeagueSettings). Bad input must come back as an error message or a FileError /
// program_options error, never as a crash, sanitizer report or another exception.
#include <boost/program_options.hpp>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "arena/scenario_config.h"
#include "core/atomic_file.h"
#include "league/manifest.h"
#include "players/train_config.h"

namespace po = boost::program_options;
using namespace uavarena;

namespace {

template <typename Config>
void declare(po::options_description& desc, const KeyRegistry<Config>& keys) {
  for (const auto& k : keys.keys()) desc.add_options()(k.name.c_str(), po::value<std::string>());
}

template <typename Config>
bool apply(const po::variables_map& vm, const KeyRegistry<Config>& keys, Config& c) {
  for (const auto& k : keys.keys())
    if (vm.count(k.name) && keys.set(c, k.name, vm[k.name].template as<std::string>()))
      return false;
  return true;
}

void cli_path(const std::string& text) {
  static const po::options_description desc = [] {
    po::options_description d;
    declare(d, scenario_keys());
    declare(d, train_keys());
    return d;
  }();
  po::variables_map vm;
  try {
    std::istringstream in(text);
    po::store(po::parse_config_file(in, desc, false), vm);
  } catch (const po::error&) {
    return;  // the CLI reports these as "FILE: message", exit code 2
  }
  std::string name =
      vm.count("scenario.name") ? vm["scenario.name"].as<std::string>() : std::string("single");
  std::optional<ScenarioConfig> scenario = scenario_preset(name);
  if (!scenario) return;
  TrainConfig train;
  if (!apply(vm, scenario_keys(), *scenario) || !apply(vm, train_keys(), train)) return;
  if (!validate(*scenario)) {
    // A valid scenario must build the observation layouts and write itself back out.
    (void)scenario_keys().to_ini(*scenario);
  }
  (void)validate(train);
}

void league_path(const std::string& text) {
  try {
    LeagueSettings s = settings_from_ini(text, "fuzz.ini");
    if (!validate(s)) (void)to_ini(s);
  } catch (const FileError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 64 * 1024) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  cli_path(text);
  league_path(text);
  return 0;
}

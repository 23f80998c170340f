// Command-line and INI parsing shared by every subcommand: `--config FILE.ini` and
// `--section.key=value` flags for every config key (flags win over the file), `--help`,
// and errors that name the key or file (UsageError -> exit code 2).
#pragma once

#include <boost/program_options.hpp>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "arena/scenario_config.h"
#include "core/config_keys.h"
#include "players/evaluate.h"

namespace uavarena::cli {

namespace po = boost::program_options;

// Bad input from the user: printed as "uavarena CMD: error: MESSAGE", exit code 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Adds one string option per key of `registry` (so every key can be given as a flag); the
// help text shows each key's default (its value in `defaults`).
template <typename Config>
void add_key_options(po::options_description& desc, const KeyRegistry<Config>& registry,
                     const Config& defaults = Config{}) {
  for (const auto& key : registry.keys()) {
    std::string doc = key.doc + (key.unit.empty() ? "" : " [" + key.unit + "]") + " (default " +
                      key.get(defaults) + ")";
    desc.add_options()(key.name.c_str(), po::value<std::string>(), doc.c_str());
  }
}

// The scenario whose values --help shows as the scenario keys' defaults, and its preset's
// name: the preset the command line names (--scenario.name, or jammer where a jammer is given
// or the command plays the jammer scenario by default), else single. main() sets it from argv
// before a command builds its options.
const ScenarioConfig& help_scenario();
const std::string& help_scenario_name();
void set_help_scenario(const std::string& preset_name);

// A titled group of --help ("scenario config keys") with one flag per key of `registry`. The
// scenario keys show help_scenario()'s values, and the title says which preset that is.
template <typename Config>
void add_key_group(po::options_description& desc, const char* title,
                   const KeyRegistry<Config>& registry) {
  if constexpr (std::is_same_v<Config, ScenarioConfig>) {
    const std::string heading = std::string(title) +
                                " (defaults of scenario.name=" + help_scenario_name() +
                                "; '--scenario.name=NAME --help' shows another preset's)";
    po::options_description group(heading);
    add_key_options(group, registry, help_scenario());
    desc.add(group);
  } else {
    po::options_description group(title);
    add_key_options(group, registry);
    desc.add(group);
  }
}

// What every command that trains takes: the scenario config keys and, titled
// `training_title`, the training config keys.
void add_training_key_groups(po::options_description& desc, const char* training_title);

// What every command that runs episodes takes: --episodes (described by `episodes_help`),
// --worlds and --threads (eval_options_from reads them) and the scenario config keys.
void add_episode_options(po::options_description& desc, const char* episodes_help);

// --out DIR and --resume, for the commands that write a run directory they can resume
// (train, league, tune), and --print-config.
void add_run_dir_options(po::options_description& desc, const char* out_help,
                         const char* resume_help);
// The --out directory. Missing, it is a usage error unless --print-config is given ("" then).
std::string run_dir_from(const po::variables_map& vm);

// The --print-config flag: prints the resolved configuration as an INI file that --config
// accepts, and exits without running. Commands that resolve a configuration add it.
void add_print_config_option(po::options_description& desc);
// If --print-config was given: prints `ini` and returns true (the command then returns 0).
bool print_config_if_asked(const po::variables_map& vm, const std::string& ini);

// Sets every key of `registry` present in `vm`; throws UsageError naming a bad one.
template <typename Config>
void apply_keys(const po::variables_map& vm, const KeyRegistry<Config>& registry, Config& config) {
  for (const auto& key : registry.keys()) {
    if (!vm.count(key.name)) continue;
    if (auto err = registry.set(config, key.name, vm[key.name].template as<std::string>()))
      throw UsageError(*err);
  }
}

// Parses argv (after the subcommand) and the --config file into vm. `desc` must already hold
// the command's own options and key options. Returns false if --help was printed.
// `hidden` options are taken like the others but --help leaves them out (it describes them in
// the usage text).
bool parse_command_line(int argc, char** argv, const std::string& command, const std::string& usage,
                        po::options_description& desc, po::variables_map& vm,
                        po::positional_options_description* positional = nullptr,
                        const po::options_description* hidden = nullptr);

// Stores the keys of an INI file into vm where vm has none yet (so flags and files stored
// earlier win). Keys that another command takes are skipped; unknown keys throw UsageError
// naming the file and the key.
void store_config_file(const std::string& path, const po::options_description& desc,
                       po::variables_map& vm);

// What a JSON result was computed from, for its "provenance" object: the command, the
// binary, the scenario (name, devices, and a checksum of its whole configuration), the seed
// and the episodes, plus `extra` (the players). Nothing that leaves results unchanged
// (threads, worlds, MPI ranks) is in it, so equal results print equal JSON.
nlohmann::json provenance(const std::string& command);  // the command and the binary alone
nlohmann::json provenance(const std::string& command, const ScenarioConfig& scenario, uint64_t seed,
                          int64_t episodes, const nlohmann::json& extra);

// Whether `key` is a config key of some command (scenario, train, league, tune) or `seed`.
bool is_config_key_of_any_command(const std::string& key);

// The preset scenario.name names (`default_name` when vm has none). Throws UsageError naming
// the key for an unknown one.
ScenarioConfig preset_from(const po::variables_map& vm, const std::string& default_name);

// `base` with every scenario key of vm applied, validated; the keys asked for are recorded
// against `base` (load_players refuses a policy whose sidecar fixes another value).
ScenarioConfig with_scenario_keys(const po::variables_map& vm, const ScenarioConfig& base);

// The scenario of a command: preset_from, then with_scenario_keys. A command that was given a
// jammer (`jammer`: its text, other than empty or "none") needs a scenario with one: the
// default scenario.name becomes jammer, and one without a jammer is an error.
ScenarioConfig scenario_from(const po::variables_map& vm, const std::string& jammer = "");

// `seed` as an unsigned 64-bit integer (default 1).
uint64_t seed_from(const po::variables_map& vm);

// Integer option that must be >= min_value; throws UsageError naming it.
int64_t int_option(const po::variables_map& vm, const std::string& name, int64_t default_value,
                   int64_t min_value, int64_t max_value = INT64_MAX);

// --episodes, --worlds (1..4096), --threads (1..256) and --seed, shared by every command that
// evaluates: throws UsageError naming a bad one.
EvalOptions eval_options_from(const po::variables_map& vm, int64_t default_episodes);

}  // namespace uavarena::cli

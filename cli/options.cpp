#include "cli/options.h"

#include <cerrno>
#include <filesystem>
#include <iostream>

#include "cli/commands.h"
#include "cli/policies.h"
#include "core/atomic_file.h"
#include "core/ini.h"
#include "core/text.h"
#include "league/manifest.h"
#include "players/checkpoint_format.h"
#include "players/rollout_planner.h"
#include "players/train_config.h"
#include "source_commit.h"  // generated in the build directory (CMakeLists.txt)

namespace uavarena::cli {

nlohmann::json provenance(const std::string& command) {
  return {{"command", command},
          {"binary", std::string("uavarena, source commit ") + UAVARENA_SOURCE_COMMIT}};
}

nlohmann::json provenance(const std::string& command, const ScenarioConfig& scenario, uint64_t seed,
                          int64_t episodes, const nlohmann::json& extra) {
  nlohmann::json p = provenance(command);
  p.update({{"scenario", scenario.name},
            {"iot.count", scenario.iot_count},
            {"scenario_config_fnv1a64", hex64(fnv1a64(scenario_keys().to_ini(scenario)))},
            {"seed", seed},
            {"episodes", episodes}});
  for (const auto& [key, value] : extra.items()) p[key] = value;
  return p;
}

void add_episode_options(po::options_description& desc, const char* episodes_help) {
  desc.add_options()("episodes", po::value<std::string>(), episodes_help)(
      "worlds", po::value<std::string>(), "worlds stepped together (default 16)")(
      "threads", po::value<std::string>(), "threads over worlds (default 1)");
  add_key_group(desc, "scenario config keys", scenario_keys());
  add_key_group(desc, "rollout planner keys (--collector rollout, --jammer rollout)",
                rollout_planner_keys());
}

void add_print_config_option(po::options_description& desc) {
  desc.add_options()("print-config",
                     "print the resolved configuration as an INI file (for --config) and exit");
}

void add_training_key_groups(po::options_description& desc, const char* training_title) {
  add_key_group(desc, "scenario config keys", scenario_keys());
  add_key_group(desc, "rollout planner keys (--collector rollout, --jammer rollout)",
                rollout_planner_keys());
  add_key_group(desc, training_title, train_keys());
}

void add_run_dir_options(po::options_description& desc, const char* out_help,
                         const char* resume_help) {
  desc.add_options()("out", po::value<std::string>(), out_help)("resume", resume_help);
  add_print_config_option(desc);
}

std::string run_dir_from(const po::variables_map& vm) {
  if (vm.count("out")) return vm["out"].as<std::string>();
  if (vm.count("print-config")) return "";
  throw UsageError("missing --out DIR");
}

bool print_config_if_asked(const po::variables_map& vm, const std::string& ini) {
  if (!vm.count("print-config")) return false;
  std::cout << ini;
  return true;
}

namespace {

// The long names `desc` takes (for a suggestion when one is misspelt).
std::vector<std::string> option_names(const po::options_description& desc) {
  std::vector<std::string> names;
  for (const auto& option : desc.options()) names.push_back(option->long_name());
  return names;
}

// Whether `value` is a valid value of `key` in the registry that holds it: "" if so or if no
// registry holds it, else the registry's message (which names the key).
std::string key_value_error(const std::string& key, const std::string& value) {
  if (scenario_keys().find(key)) {
    ScenarioConfig scratch;
    return scenario_keys().set(scratch, key, value).value_or("");
  }
  if (train_keys().find(key)) {
    TrainConfig scratch;
    return train_keys().set(scratch, key, value).value_or("");
  }
  if (rollout_planner_keys().find(key)) {
    RolloutPlannerSettings scratch;
    return rollout_planner_keys().set(scratch, key, value).value_or("");
  }
  return "";
}

}  // namespace

namespace {
struct HelpScenario {
  std::string name = "single";
  ScenarioConfig config = *scenario_preset("single");
};
HelpScenario& help_scenario_state() {
  static HelpScenario state;
  return state;
}
}  // namespace

const ScenarioConfig& help_scenario() {
  return help_scenario_state().config;
}
const std::string& help_scenario_name() {
  return help_scenario_state().name;
}
void set_help_scenario(const std::string& preset_name) {
  if (std::optional<ScenarioConfig> preset = scenario_preset(preset_name))
    help_scenario_state() = {preset_name, *preset};
}

bool is_config_key_of_any_command(const std::string& key) {
  for (Role role : {Role::kCollector, Role::kJammer})
    if (key.rfind(recipe_prefix(role), 0) == 0)
      return train_keys().find(key.substr(recipe_prefix(role).size())) ||
             scenario_keys().find(key.substr(recipe_prefix(role).size()));
  return key == "seed" || scenario_keys().find(key) || train_keys().find(key) ||
         league_keys().find(key) || is_tune_key(key) || rollout_planner_keys().find(key);
}

void store_config_file(const std::string& path, const po::options_description& desc,
                       po::variables_map& vm) {
  std::vector<IniEntry> entries;
  try {  // read_file and parse_ini name the file (and the line) in their messages
    entries = parse_ini(read_file(path), path);
  } catch (const FileError& e) {
    throw UsageError(e.what());
  }
  po::parsed_options parsed(&desc);
  for (const IniEntry& e : entries) {
    // A key of another command is left to it (a run's config.ini holds the training keys,
    // which eval does not take); a key no command knows is a mistake.
    if (!desc.find_nothrow(e.key, /*approx=*/false)) {
      if (is_config_key_of_any_command(e.key)) continue;
      throw UsageError(path + ": line " + std::to_string(e.line) + ": unknown config key '" +
                       e.key + "'" + did_you_mean(e.key, option_names(desc)));
    }
    // A bad value is named with its file and line here, where they are still known.
    if (const std::string err = key_value_error(e.key, e.value); !err.empty())
      throw UsageError(path + ": line " + std::to_string(e.line) + ": " + err);
    po::option option(e.key, {e.value});
    option.original_tokens = {e.key, e.value};
    parsed.options.push_back(option);
  }
  try {
    po::store(parsed, vm);
  } catch (const po::error& e) {
    throw UsageError(path + ": " + e.what());
  }
}

bool parse_command_line(int argc, char** argv, const std::string& command, const std::string& usage,
                        po::options_description& desc, po::variables_map& vm,
                        po::positional_options_description* positional,
                        const po::options_description* hidden) {
  desc.add_options()("help,h", "show this help")(
      "config", po::value<std::vector<std::string>>()->composing(),
      "INI file of config keys ([section] key = value); several are applied in order (a later "
      "file overrides an earlier one, the command line overrides them all)")(
      "seed", po::value<std::string>(), "seed of the run (unsigned 64-bit), default 1");
  po::options_description all;  // what is taken: desc and the hidden options
  all.add(desc);
  if (hidden) all.add(*hidden);
  try {
    po::command_line_parser parser(argc, argv);
    parser.options(all);
    if (positional) parser.positional(*positional);
    po::parsed_options parsed = parser.run();
    // Without a positional argument, a bare word is a mistake (`simulate episodes 10` would
    // otherwise run the default episodes and exit 0).
    if (!positional) {
      const std::vector<std::string> extra =
          po::collect_unrecognized(parsed.options, po::include_positional);
      if (!extra.empty())
        throw UsageError("unexpected argument '" + extra.front() +
                         "' (options start with --; see " + "uavarena " + command + " --help)");
    }
    po::store(parsed, vm);
    if (vm.count("help")) {
      std::cout << "usage: uavarena " << command << " " << usage << "\n\n" << desc << "\n";
      return false;
    }
    // The first value stored wins (Boost), so the files go in from the last to the first.
    const std::vector<std::string> files = vm.count("config")
                                               ? vm["config"].as<std::vector<std::string>>()
                                               : std::vector<std::string>{};
    for (auto file = files.rbegin(); file != files.rend(); ++file) {
      const std::string& path = *file;
      if (!std::filesystem::is_regular_file(path))
        throw UsageError("config file '" + path + "' does not exist or is not a file");
      store_config_file(path, all, vm);
    }
    po::notify(vm);
  } catch (const po::unknown_option& e) {
    std::string name = e.get_option_name();
    if (name.rfind("--", 0) == 0) name = name.substr(2);
    const std::string hint = did_you_mean(name, option_names(all));
    throw UsageError("unknown option or config key '" + e.get_option_name() + "'" +
                     (hint.empty() ? " (see --help)" : hint));
  } catch (const po::error& e) {
    throw UsageError(e.what());
  }
  return true;
}

ScenarioConfig preset_from(const po::variables_map& vm, const std::string& default_name) {
  const std::string name =
      vm.count("scenario.name") ? vm["scenario.name"].as<std::string>() : default_name;
  std::optional<ScenarioConfig> preset = scenario_preset(name);
  if (!preset)
    throw UsageError("config key 'scenario.name': unknown scenario '" + name + "' (" +
                     scenario_preset_names() + ")");
  return *preset;
}

ScenarioConfig with_scenario_keys(const po::variables_map& vm, const ScenarioConfig& base) {
  ScenarioConfig config = base;
  apply_keys(vm, scenario_keys(), config);
  if (auto err = validate(config)) throw UsageError(scenario_keys().with_values(*err, config));
  record_asked_keys(vm, base);
  // The settings of `rollout` players, for the policies this command loads.
  RolloutPlannerSettings planner;
  apply_keys(vm, rollout_planner_keys(), planner);
  if (auto err = validate(planner)) throw UsageError(*err);
  set_rollout_planner_settings(planner);
  return config;
}

ScenarioConfig scenario_from(const po::variables_map& vm, const std::string& jammer) {
  const bool wants_jammer = !jammer.empty() && jammer != "none";
  const ScenarioConfig preset = preset_from(vm, wants_jammer ? "jammer" : "single");
  const ScenarioConfig config = with_scenario_keys(vm, preset);
  if (wants_jammer && !config.has_jammer())
    throw UsageError("a jammer ('" + jammer + "') needs a scenario with one: config key " +
                     "'scenario.name' is '" + config.name +
                     "' and jammer.enabled is false (leave scenario.name out, use jammer, or set "
                     "jammer.enabled=true)");
  // Keys that only mean something with a jammer are refused when asked for without one (a
  // saved config.ini lists them at the preset's value, which asks for nothing).
  for (const char* key :
       {"obs.jammer_action_mask", "obs.jammer_action_mask_horizon_s", "obs.jammer_record"})
    if (vm.count(key) && !config.has_jammer() &&
        scenario_keys().find(key)->get(config) != scenario_keys().find(key)->get(preset))
      throw UsageError(std::string("config key '") + key + "': scenario '" + config.name +
                       "' has no jammer (use scenario.name=jammer)");
  return config;
}

uint64_t seed_from(const po::variables_map& vm) {
  if (!vm.count("seed")) return 1;
  const std::string text = vm["seed"].as<std::string>();
  char* end = nullptr;
  errno = 0;
  unsigned long long v = std::strtoull(text.c_str(), &end, 10);
  if (text.empty() || text[0] == '-' || end != text.c_str() + text.size() || errno == ERANGE)
    throw UsageError("option 'seed': not an unsigned 64-bit integer (got '" + text + "')");
  return v;
}

int64_t int_option(const po::variables_map& vm, const std::string& name, int64_t default_value,
                   int64_t min_value, int64_t max_value) {
  if (!vm.count(name)) return default_value;
  const std::string text = vm[name].as<std::string>();
  char* end = nullptr;
  errno = 0;
  long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size())
    throw UsageError("option '" + name + "': not an integer (got '" + text + "')");
  if (errno == ERANGE) throw UsageError("option '" + name + "': out of range (got " + text + ")");
  if (v < min_value)
    throw UsageError("option '" + name + "': must be >= " + std::to_string(min_value) + " (got " +
                     text + ")");
  if (v > max_value)
    throw UsageError("option '" + name + "': must be <= " + std::to_string(max_value) + " (got " +
                     text + ")");
  return v;
}

EvalOptions eval_options_from(const po::variables_map& vm, int64_t default_episodes) {
  EvalOptions options;
  options.episodes = int_option(vm, "episodes", default_episodes, 1);
  options.worlds = static_cast<int>(int_option(vm, "worlds", 16, 1, 4096));
  options.threads = static_cast<int>(int_option(vm, "threads", 1, 1, 256));
  options.seed = seed_from(vm);
  return options;
}

}  // namespace uavarena::cli

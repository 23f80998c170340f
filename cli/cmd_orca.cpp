#include <iostream>

#include "arena/orca_scenario.h"
#include "cli/commands.h"
#include "cli/options.h"

namespace uavarena::cli {

int cmd_orca(int argc, char** argv) {
  po::options_description desc("orca options");
  desc.add_options()("scenario-file", po::value<std::string>(), "the .scn case to step");
  po::positional_options_description positional;
  positional.add("scenario-file", 1);
  po::variables_map vm;
  if (!parse_command_line(argc, argv, "orca", "FILE.scn", desc, vm, &positional)) return 0;
  if (!vm.count("scenario-file")) throw UsageError("missing FILE.scn (see --help)");
  OrcaScenarioParse parsed = load_orca_scenario(vm["scenario-file"].as<std::string>());
  if (!parsed.ok()) throw UsageError(parsed.error);
  write_orca_csv(*parsed.scenario, std::cout);
  return 0;
}

}  // namespace uavarena::cli

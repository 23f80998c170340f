// uavarena: arena for game-theoretic adversarial training of UAV path-planning policies.
#include <cstring>
#include <iostream>
#include <string>

#include "cli/commands.h"
#include "cli/options.h"
#include "players/atomic_file.h"

namespace {

struct Command {
  const char* name;
  int (*run)(int, char**);
  const char* summary;
};

const Command kCommands[] = {
    {"orca", uavarena::cli::cmd_orca, "step an ORCA conformance case (.scn) and print its CSV"},
    {"simulate", uavarena::cli::cmd_simulate, "run episodes with scripted policies; metrics"},
    {"train", uavarena::cli::cmd_train, "train a D3QN policy for a role and scenario"},
    {"eval", uavarena::cli::cmd_eval, "evaluate a collector against a jammer (or none)"},
    {"h2h", uavarena::cli::cmd_h2h, "head-to-head payoff matrix of collectors x jammers (CSV)"},
    {"league", uavarena::cli::cmd_league, "run or resume a league (alternating training vs pools)"},
    {"exploit", uavarena::cli::cmd_exploit, "exploitability of a policy, mixture or league (JSON)"},
    {"trajectory", uavarena::cli::cmd_trajectory, "draw one episode's trajectories (gnuplot PNG)"},
    {"tune", uavarena::cli::cmd_tune, "NLopt search over reward weights (train, validate, repeat)"},
    {"report", uavarena::cli::cmd_report, "Markdown report + gnuplot figures of a league or run"},
    {"impact", uavarena::cli::cmd_impact, "SR/DR impact table of jamming: collectors x jammers"},
    {"bench", uavarena::cli::cmd_bench, "built-in throughput figures (JSON)"},
};

void print_usage(std::ostream& out) {
  out << "usage: uavarena COMMAND [--config FILE.ini] [--section.key=value ...] [options]\n\n"
         "commands:\n";
  for (const Command& c : kCommands)
    out << "  " << c.name << std::string(12 - std::strlen(c.name), ' ') << c.summary << "\n";
  out << "\n'uavarena COMMAND --help' lists a command's options and every config key.\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h" ||
      std::string(argv[1]) == "help") {
    print_usage(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? 2 : 0;
  }
  const std::string name = argv[1];
  for (const Command& c : kCommands) {
    if (name != c.name) continue;
    try {
      return c.run(argc - 1, argv + 1);
    } catch (const uavarena::cli::UsageError& e) {
      std::cerr << "uavarena " << name << ": error: " << e.what() << "\n";
      return 2;
    } catch (const uavarena::FileError& e) {
      std::cerr << "uavarena " << name << ": error: " << e.what() << "\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "uavarena " << name << ": failed: " << e.what() << "\n";
      return 1;
    }
  }
  std::cerr << "uavarena: unknown command '" << name << "'\n\n";
  print_usage(std::cerr);
  return 2;
}

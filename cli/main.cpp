// uavarena: arena for game-theoretic adversarial training of UAV path-planning policies.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cli/commands.h"
#include "cli/options.h"
#include "core/atomic_file.h"
#include "core/invocation.h"
#include "parallel/comm.h"
#include "players/compute_threads.h"
#include "players/stop_signal.h"

namespace {

struct Command {
  const char* name;
  int (*run)(int, char**);
  const char* summary;
  // Shares its work between MPI ranks; under mpirun the other commands run on the root alone.
  bool shared = false;
};

const Command kCommands[] = {
    {"orca", uavarena::cli::cmd_orca, "step an ORCA conformance case (.scn) and print its CSV"},
    {"simulate", uavarena::cli::cmd_simulate, "run episodes with scripted policies; metrics", true},
    {"train", uavarena::cli::cmd_train, "train a D3QN policy for a role and scenario"},
    {"eval", uavarena::cli::cmd_eval, "evaluate a collector against a jammer (or none)", true},
    {"h2h", uavarena::cli::cmd_h2h, "head-to-head payoff matrix of collectors x jammers (CSV)",
     true},
    {"league", uavarena::cli::cmd_league, "run or resume a league (alternating training vs pools)",
     true},
    {"exploit", uavarena::cli::cmd_exploit, "exploitability of a policy, mixture or league (JSON)",
     true},
    {"trajectory", uavarena::cli::cmd_trajectory, "draw one episode's trajectories (gnuplot PNG)"},
    {"replay", uavarena::cli::cmd_replay, "one episode as a self-contained HTML replay page"},
    {"tune", uavarena::cli::cmd_tune, "NLopt search over reward weights (train, validate, repeat)",
     true},
    {"report", uavarena::cli::cmd_report, "Markdown report + gnuplot figures of a league or run"},
    {"impact", uavarena::cli::cmd_impact, "SR/DR impact table of jamming: collectors x jammers",
     true},
    {"robustness", uavarena::cli::cmd_robustness,
     "worst case and mean over held-out opponents and fresh best responses", true},
    {"bench", uavarena::cli::cmd_bench, "built-in throughput figures (JSON)"},
    {"info", uavarena::cli::cmd_info, "a checkpoint's role, layout, checksums and provenance"},
};

void print_usage(std::ostream& out) {
  out << "usage: uavarena COMMAND [--config FILE.ini] [--section.key=value ...] [options]\n\n"
         "commands:\n";
  for (const Command& c : kCommands)
    out << "  " << c.name << std::string(12 - std::strlen(c.name), ' ') << c.summary << "\n";
  out << "\n'uavarena COMMAND --help' lists a command's options and every config key.\n"
         "Under 'mpirun -n P' the commands eval, h2h, league, exploit, tune, impact and\n"
         "robustness share their work between P processes with the same results\n"
         "(docs/scaling.md); 'uavarena --version' says whether this binary was built with MPI.\n";
}

int run(int argc, char** argv);

// A failure on a rank other than the root under MPI: printed only if the root has not ended
// the job first (a usage error, the same on every rank, is then printed once, by the root).
std::string g_deferred_error;

void report(const std::string& line) {
  const uavarena::parallel::Comm& comm = uavarena::parallel::world();
  if (comm.size() > 1 && !comm.is_root())
    g_deferred_error = line;
  else
    std::cerr << line << "\n";
}

}  // namespace

// With MPI, every rank runs the same command on the same argv (docs/scaling.md). The root
// prints; the other ranks' stdout goes to /dev/null (their errors still reach stderr). With
// more than one rank, a command that fails on any rank ends the whole job (abort), since the
// others may be waiting for it in a collective call.
int main(int argc, char** argv) {
  uavarena::parallel::Session session(argc, argv);
  const uavarena::parallel::Comm& comm = uavarena::parallel::world();
  if (!comm.is_root() && !std::freopen("/dev/null", "w", stdout))
    comm.abort("cannot redirect stdout to /dev/null");
  // One compute thread (LibTorch's and the BLAS's; the arena's pool is --threads, default 1),
  // as every learner already has: for these small networks a second intra-op thread made
  // evaluation slower, not faster (docs/results.md, "Scale-out (MPI)"), and under MPI P ranks
  // on P cores must not run P x cores threads.
  uavarena::use_one_compute_thread();
  const int code = run(argc, argv);
  // The root's message is printed; another rank's waits a moment for the root's abort, which
  // ends this process too when the root failed the same way.
  if (code != 0 && comm.size() > 1) {
    if (!comm.is_root()) {
      std::this_thread::sleep_for(std::chrono::seconds(2));
      comm.abort(g_deferred_error, code);
    }
    comm.abort("", code);
  }
  std::fflush(stdout);
  return code;
}

namespace {

// The preset whose defaults `COMMAND --help` shows: the one --scenario.name names, else the
// jammer scenario where a jammer is given (or the command plays it by default), else single.
void set_help_scenario_from(const std::string& command, int argc, char** argv) {
  std::string preset = command == "league" || command == "exploit" ? "jammer" : "single";
  std::string named;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    const std::string next = i + 1 < argc ? argv[i + 1] : "";
    auto value_of = [&](const std::string& flag) -> std::optional<std::string> {
      if (a.rfind(flag + "=", 0) == 0) return a.substr(flag.size() + 1);
      if (a == flag) return next;
      return std::nullopt;
    };
    if (auto v = value_of("--scenario.name")) named = *v;
    for (const char* flag : {"--jammer", "--jammers"})
      if (auto v = value_of(flag); v && *v != "none") preset = "jammer";
    if (auto v = value_of("--role"); v && *v == "jammer") preset = "jammer";
  }
  uavarena::cli::set_help_scenario(named.empty() ? preset : named);
}

int run(int argc, char** argv) {
  const uavarena::parallel::Comm& comm = uavarena::parallel::world();
  uavarena::record_command_line(argc, argv);  // for the checkpoints' provenance
  // `uavarena help COMMAND` is `uavarena COMMAND --help`.
  std::vector<char*> help_args;
  static char help_flag[] = "--help";
  if (argc >= 3 && std::string(argv[1]) == "help") {
    help_args = {argv[0], argv[2], help_flag, nullptr};
    argc = 3;
    argv = help_args.data();
  }
  if (argc >= 2 && std::string(argv[1]) == "--version") {
    std::cout << "uavarena (MPI: "
              << (uavarena::parallel::built_with_mpi()
                      ? "yes, " + std::to_string(comm.size()) + " rank(s)"
                      : std::string("no, one process"))
              << ")\n";
    return 0;
  }
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h" ||
      std::string(argv[1]) == "help") {
    if (comm.is_root()) print_usage(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? 2 : 0;
  }
  const std::string name = argv[1];
  set_help_scenario_from(name, argc, argv);
  for (const Command& c : kCommands) {
    if (name != c.name) continue;
    if (!c.shared && !comm.is_root()) return 0;
    try {
      return c.run(argc - 1, argv + 1);
    } catch (const uavarena::cli::UsageError& e) {
      report("uavarena " + name + ": error: " + e.what());
      return 2;
    } catch (const uavarena::FileError& e) {
      report("uavarena " + name + ": error: " + e.what());
      return 2;
    } catch (const uavarena::Interrupted& e) {  // a training stopped by SIGTERM or SIGINT
      report("uavarena " + name + ": " + e.what());
      return 128 + e.signal();
    } catch (const std::exception& e) {
      report("uavarena " + name + ": failed: " + e.what());
      return 1;
    }
  }
  if (comm.is_root()) {
    std::cerr << "uavarena: unknown command '" << name << "'\n\n";
    print_usage(std::cerr);
  }
  return 2;
}

}  // namespace

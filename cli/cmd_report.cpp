#include <filesystem>
#include <iostream>

#include "analysis/report.h"
#include "cli/commands.h"
#include "cli/options.h"
#include "core/atomic_file.h"

namespace uavarena::cli {
namespace {

const char* kReportUsage =
    "(--league DIR | --run DIR) --out OUTDIR [--episode N] [--moving-average N]\n\n"
    "Writes OUTDIR/report.md (Markdown) with figures drawn by gnuplot (PNG, pngcairo), each\n"
    "with its data (NAME.dat) and script (NAME.gp). See analysis/report.h.\n\n"
    "--league DIR: a league directory (uavarena league --out DIR): pools table, payoff matrix\n"
    "  with standard errors and its heatmap, Nash value and NashConv per generation, final\n"
    "  meta-strategy weights, the members' training curves (where policies/<id>.run/ still\n"
    "  exists), and one evaluation episode of the Nash-heaviest collector against the\n"
    "  Nash-heaviest jammer (--episode, default 0) in the league's scenario, drawn and as\n"
    "  replay.html (a self-contained replay page; see uavarena replay --help). With\n"
    "  --robustness FILE, each generation's exploitability by fresh best responses.\n"
    "--run DIR: a training run directory (uavarena train --out DIR): summary.json (final\n"
    "  evaluation, time breakdown), SR/DR/CR against wall time and steps (eval.csv), episode\n"
    "  return as a moving average (train.csv), and replay.html: one episode of the run's\n"
    "  policy.pt (against --opponent POLICY; default chase with a jammer, else none).\n\n"
    "A missing or corrupt input file, or a missing gnuplot, is an error naming it (exit 2).";

}  // namespace

int cmd_report(int argc, char** argv) {
  po::options_description desc("report options");
  desc.add_options()("league", po::value<std::string>(), "league directory to report on")(
      "run", po::value<std::string>(), "training run directory to report on")(
      "out", po::value<std::string>(), "output directory (required; created if needed)")(
      "episode", po::value<std::string>(), "evaluation episode drawn and replayed (default 0)")(
      "moving-average", po::value<std::string>(),
      "episodes in the training curves' moving average (default 100)")(
      "robustness", po::value<std::string>(),
      "league: a robustness result.json (uavarena robustness --league DIR --league-generations "
      "...) whose fresh best responses give each generation's exploitability")(
      "opponent", po::value<std::string>(),
      "run: the replay's opponent of the run's policy (default: chase with a jammer, else "
      "none; greedy for a jammer's run)");
  po::variables_map vm;
  if (!parse_command_line(argc, argv, "report", kReportUsage, desc, vm)) return 0;
  if (vm.count("league") == vm.count("run"))
    throw UsageError("give exactly one of --league DIR and --run DIR");
  if (!vm.count("out")) throw UsageError("missing --out OUTDIR");
  ReportOptions options;
  options.trajectory_episode = int_option(vm, "episode", 0, 0);
  options.moving_average = static_cast<int>(int_option(vm, "moving-average", 100, 1));
  if (vm.count("opponent")) {
    if (!vm.count("run"))
      throw UsageError("--opponent is for --run (a league's players are its own)");
    options.run_opponent = vm["opponent"].as<std::string>();
  }
  if (vm.count("robustness")) {
    if (!vm.count("league")) throw UsageError("--robustness is for --league");
    options.robustness = vm["robustness"].as<std::string>();
  }
  const std::string out = vm["out"].as<std::string>();
  ensure_writable_dir(out);
  ReportFiles files = vm.count("league")
                          ? write_league_report(vm["league"].as<std::string>(), out, options)
                          : write_run_report(vm["run"].as<std::string>(), out, options);
  for (const std::string& s : files.skipped) std::cout << "skipped " << s << "\n";
  std::cout << "wrote " << files.markdown << " and " << files.files.size() - 1 << " other files in "
            << out << "\n";
  return 0;
}

}  // namespace uavarena::cli

// Reports: a Markdown page with figures drawn by gnuplot, for a league directory or for one
// training run directory. Every file goes through write_file_atomic (gnuplot renders into a
// temporary file that is then copied over the target atomically), so a killed report never
// leaves a half-written figure. Each figure comes with its data (NAME.dat, small text files)
// and its script (NAME.gp): `cd OUTDIR && gnuplot NAME.gp` redraws NAME.png.
//
// League report (write_league_report), OUTDIR/:
//   report.md               status, settings, and the sections below
//   payoff_heatmap.png      payoff matrix, collectors x jammers, mean in every cell
//   meta_game.png           Nash value and NashConv of the meta-strategies per generation
//   meta_weights.png        meta-strategy weights of the final generation (bars)
//   training_collectors.png / training_jammers.png
//                           episode return (moving average) of each trained member, from
//                           policies/<id>.run/train.csv; members whose run dir is gone are
//                           listed as skipped
//   trajectory.png          one evaluation episode of the Nash-heaviest collector against the
//                           Nash-heaviest jammer (as `uavarena trajectory` draws it)
//   replay.html             the same episode as a replay page (analysis/replay.h)
//   *.dat, *.gp             data and script of each figure
//
// Run report (write_run_report), OUTDIR/:
//   report.md               summary.json (final evaluation, time breakdown), eval table
//   eval_vs_wall.png        SR / DR / CR of the held-out evaluations against wall time
//   eval_vs_steps.png       the same against learner steps
//   return.png              episode return, moving average over 100 episodes (train.csv)
//   replay.html             one episode of the run's policy.pt (ReportOptions::run_opponent)
//   *.dat, *.gp
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace uavarena {

struct ReportOptions {
  int64_t trajectory_episode = 0;  // episode number of the league's evaluation seed
  int moving_average = 100;        // episodes in the training curves' moving average
  int max_curve_points = 600;      // per curve in the .dat files (the curves are thinned)
  // Run report: the replay's opponent of the run's policy (a policy or mixture; empty: chase
  // in a scenario with a jammer, else none; greedy for a jammer's run).
  std::string run_opponent;
  // League report: a `uavarena robustness --league DIR --league-generations ...` result.json;
  // its fresh best responses against each generation's Nash strategies give the section
  // "Exploitability by fresh best responses". Empty: no such section.
  std::string robustness;
};

struct ReportFiles {
  std::string markdown;              // OUTDIR/report.md
  std::vector<std::string> files;    // every file written (report.md, .png, .dat, .gp)
  std::vector<std::string> skipped;  // what was left out and why (e.g. a deleted run dir)
};

// Throws FileError when gnuplot (with the pngcairo terminal) cannot be run.
void check_gnuplot();

// Reads the league in `league_dir` (load_league: a missing or corrupt manifest is a FileError
// naming it) and writes its report into `out_dir` (created if needed). Throws FileError for a
// corrupt file of the league (naming it), an unwritable out_dir, or a gnuplot failure.
ReportFiles write_league_report(const std::string& league_dir, const std::string& out_dir,
                                const ReportOptions& options = {});

// Reads a training run directory (train.csv required; eval.csv, summary.json and config.ini
// when present) and writes its report into `out_dir`. Throws FileError naming a missing or
// corrupt file, or for gnuplot failures.
ReportFiles write_run_report(const std::string& run_dir, const std::string& out_dir,
                             const ReportOptions& options = {});

}  // namespace uavarena

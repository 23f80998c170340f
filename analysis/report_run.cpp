// The report of one training run (report.h: write_run_report).
#include "analysis/report.h"
#include "analysis/report_writer.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "analysis/exploit.h"
#include "analysis/replay.h"
#include "analysis/trajectory.h"
#include "arena/rng.h"
#include "core/atomic_file.h"
#include "core/ini.h"
#include "league/league.h"
#include "players/mixture.h"
#include "players/policy_factory.h"

namespace uavarena {

using namespace report_detail;

namespace {

// The "Replay" section: one episode of the run's policy.pt against `options.run_opponent` (by
// default what train plays against when given none: chase in a scenario with a jammer, no
// jammer otherwise; a jammer's run, whose collector is not recorded, meets greedy), in the
// run's scenario with its seed, as `uavarena replay --config RUN/config.ini` plays it.
void replay_section(const std::string& run_dir, const std::string& config_ini,
                    const std::string& config_path, const ReportOptions& options, ReportWriter& w,
                    std::ostringstream& md) {
  md << "## Replay\n\n";
  const std::string policy = (fs::path(run_dir) / "policy.pt").string();
  if (!fs::exists(policy) || config_ini.empty()) {
    md << "No " << (config_ini.empty() ? "`config.ini`" : "`policy.pt` yet")
       << ": no episode to replay.\n\n";
    w.skip(std::string("replay.html: no ") + (config_ini.empty() ? "config.ini" : "policy.pt"));
    return;
  }
  LeagueSettings run;  // its scenario and seed
  try {
    run = settings_from_ini(config_ini, config_path);
  } catch (const FileError& e) {  // a run of an older binary, say: the rest is still reported
    md << "`config.ini` does not give a scenario this binary can play (" << e.what()
       << "): no episode to replay.\n\n";
    w.skip(std::string("replay.html: ") + e.what());
    return;
  }
  ScenarioConfig scenario = run.scenario;
  const bool jammer_role = run.train.role == "jammer";
  const std::string opponent = !options.run_opponent.empty() ? options.run_opponent
                               : jammer_role                 ? "greedy"
                               : scenario.has_jammer()       ? "chase"
                                                             : "none";
  const std::string collector = jammer_role ? opponent : policy;
  const std::string jammer = jammer_role ? policy : opponent;
  if (jammer == "none") scenario.jammer_enabled = false;  // as eval
  if (jammer != "none" && !scenario.has_jammer())
    throw FileError(config_path + ": the run's scenario has no jammer to play '" + jammer + "'");
  // The players' seeds are those the CLI gives them (cli/policies.h).
  auto seeds = [&](uint64_t base) { return [base](size_t k) { return base + 1000 * (k + 1); }; };
  LoadedMixture c, j;
  try {
    c = load_mixture(parse_mixture(collector), Role::kCollector, scenario, seeds(run.seed));
    j = load_mixture(parse_mixture(jammer), Role::kJammer, scenario, seeds(run.seed + 7));
  } catch (const std::invalid_argument& e) {
    throw FileError(std::string("report --run --opponent: ") + e.what());
  }
  Trajectory t = record_trajectory(scenario, c.side, j.side, run.seed, options.trajectory_episode);
  t.collector_label = jammer_role ? opponent : "policy.pt";
  t.jammer_label = jammer_role ? "policy.pt" : opponent;
  w.write("replay.html", replay_page(t, "run " + run_dir + ": " + replay_title(t)));
  const EpisodeMetrics& e = t.metrics;
  md << "Episode " << t.episode << " of the evaluation with the run's seed " << run.seed
     << ": the run's `policy.pt` (" << (jammer_role ? "jammer" : "collector") << ") against "
     << opponent << " in its scenario, as `uavarena replay --config " << run_dir
     << "/config.ini --collector " << collector << " --jammer " << jammer
     << "` plays it: " << (e.success ? "success" : "failure") << ", DR "
     << fixed_text(e.data_rate(), 3) << ", " << e.steps
     << " steps. Step by step: [replay.html](replay.html) (open it in a "
     << "browser; `replay.html#t=SECONDS` or `#end` opens it at that moment).\n\n";
}

// A training run's logs, as the report reads them: train.csv (required), eval.csv,
// summary.json and config.ini when present, and the run's role.
struct RunLogs {
  NumericCsv train, eval;
  bool have_eval = false, have_summary = false;
  json summary;
  std::string config_ini;
  std::map<std::string, std::string> config;  // section.key -> value (for the heading)
  std::string role;
};

RunLogs read_run_logs(const std::string& run_dir) {
  RunLogs logs;
  if (!fs::is_directory(run_dir))
    throw FileError(run_dir + ": not a directory (expected a training run directory)");
  const std::string train_path = (fs::path(run_dir) / "train.csv").string();
  const std::string eval_path = (fs::path(run_dir) / "eval.csv").string();
  const std::string summary_path = (fs::path(run_dir) / "summary.json").string();
  const std::string config_path = (fs::path(run_dir) / "config.ini").string();
  if (!fs::exists(train_path))
    throw FileError(train_path + ": missing (is " + run_dir + " a training run directory?)");
  logs.train = read_numeric_csv(train_path, {"steps", "return", "success", "dr"});
  logs.have_eval = fs::exists(eval_path);
  if (logs.have_eval)
    logs.eval = read_numeric_csv(eval_path, {"steps", "wall_s", "sr", "dr", "cr"});
  logs.have_summary = fs::exists(summary_path);
  if (logs.have_summary) {
    json& summary = logs.summary;
    summary = read_json_file(summary_path);
    if (!summary.is_object()) throw FileError(summary_path + ": not a JSON object");
    for (const char* key : {"steps", "episodes", "wall_s"})
      if (!summary.contains(key) || !summary[key].is_number())
        throw FileError(summary_path + ": field '" + std::string(key) +
                        "' missing or not a number");
    if (!summary.contains("time_breakdown_s") || !summary["time_breakdown_s"].is_object())
      throw FileError(summary_path + ": field 'time_breakdown_s' missing or not an object");
    if (summary.contains("final_eval") && !summary["final_eval"].is_null() &&
        !summary["final_eval"].is_object())
      throw FileError(summary_path + ": field 'final_eval' is neither an object nor null");
  }
  if (fs::exists(config_path)) {
    logs.config_ini = read_file(config_path);
    for (const IniEntry& e : parse_ini(logs.config_ini, config_path)) logs.config[e.key] = e.value;
  }
  logs.role = logs.have_summary && logs.summary.contains("role") && logs.summary["role"].is_string()
                  ? logs.summary["role"].get<std::string>()
                  : (logs.config.count("train.role") ? logs.config.at("train.role") : "?");
  return logs;
}

// The title and the table of what the run is and how far it got.
void heading_section(const RunLogs& logs, const std::string& run_dir, std::ostringstream& md) {
  md << "# Training run report\n\n"
     << "Run `" << run_dir << "`, written by `uavarena report --run`.\n\n"
     << "| | |\n|---|---|\n"
     << "| role | " << logs.role << " |\n"
     << "| scenario | "
     << (logs.config.count("scenario.name") ? logs.config.at("scenario.name") : "?")
     << (logs.config.count("iot.count") ? ", " + logs.config.at("iot.count") + " IoT devices" : "")
     << (logs.config.count("traffic.count") ? ", " + logs.config.at("traffic.count") + " T2 UAVs"
                                            : "")
     << " |\n";
  if (logs.have_summary) {
    md << "| status | finished (`summary.json`) |\n"
       << "| learner steps | " << fixed_text(logs.summary["steps"].get<double>(), 0) << " |\n"
       << "| episodes | " << fixed_text(logs.summary["episodes"].get<double>(), 0) << " |\n";
    if (logs.summary.contains("updates") && logs.summary["updates"].is_number())
      md << "| gradient updates | " << fixed_text(logs.summary["updates"].get<double>(), 0)
         << " |\n";
    md << "| wall time | " << fixed_text(logs.summary["wall_s"].get<double>(), 1) << " s ("
       << fixed_text(logs.summary["wall_s"].get<double>() / 60, 1) << " min) |\n\n";
  } else {
    md << "| status | unfinished: no `summary.json` (still training, or killed: `uavarena train "
          "--resume` continues it) |\n"
       << "| learner steps | "
       << fixed_text(
              logs.train.rows.empty() ? 0 : logs.train.rows.back()[logs.train.column("steps")], 0)
       << " (last finished episode) |\n"
       << "| episodes | " << logs.train.rows.size() << " |\n\n";
  }
}

// summary.json's final evaluation, each figure with its interval.
void final_evaluation_section(const RunLogs& logs, std::ostringstream& md) {
  md << "## Final evaluation\n\n";
  if (logs.have_summary && logs.summary.contains("final_eval") &&
      logs.summary["final_eval"].is_object()) {
    const json& e = logs.summary["final_eval"];
    md << "Held-out episodes of the greedy policy after training";
    if (e.contains("episodes") && e["episodes"].is_number())
      md << " (" << fixed_text(e["episodes"].get<double>(), 0) << " episodes)";
    md << ", from `summary.json`; 95% intervals (Wilson for rates, bootstrap for DR, APL and the "
          "score).";
    if (logs.role == "jammer")
      md << " For a jammer, `score` is its own view: 1 − the collector's mission score.";
    md << "\n\n| metric | value | 95% interval |\n|---|---:|---|\n";
    const std::vector<std::pair<std::string, std::string>> named = {
        {"sr", "SR (success rate)"},
        {"dr", "DR (data collection rate, successful missions)"},
        {"cr", "CR (collision rate)"},
        {"apl", "APL (average path length, m)"},
        {"score", logs.role == "jammer" ? "score (jammer's view: 1 − mission score)"
                                        : "mission score (success x DR)"},
        {"obstacle_rate", "obstacle / out-of-area rate"},
        {"timeout_rate", "timeout rate"},
        {"mean_sinr_db", "mean SINR while associated (dB)"},
        {"jammer_collision_rate", "jammer collision rate"},
        {"mean_return", "mean episode return"}};
    std::vector<std::string> shown;
    auto row = [&](const std::string& key, const std::string& label) {
      if (e.contains(key) && e[key].is_null()) {  // undefined (DR, APL without a success)
        md << "| " << label << " | n/a | |\n";
        shown.push_back(key);
        shown.push_back(key + "_ci");
        return;
      }
      if (!e.contains(key) || !e[key].is_number()) return;
      md << "| " << label << " | " << fixed_text(e[key].get<double>(), key == "apl" ? 1 : 3)
         << " | ";
      const std::string ci = key + "_ci";
      if (e.contains(ci) && e[ci].is_array() && e[ci].size() == 2 && e[ci][0].is_number() &&
          e[ci][1].is_number()) {
        const double v = e[key].get<double>();
        double lo = e[ci][0].get<double>(), hi = e[ci][1].get<double>();
        // A jammer's summary.json may hold the collector's score interval next to its own
        // flipped score; show the interval of the value in the row.
        const bool flipped = logs.role == "jammer" && key == "score" && !(lo <= v && v <= hi) &&
                             1 - hi <= v && v <= 1 - lo;
        if (flipped) std::tie(lo, hi) = std::make_pair(1 - hi, 1 - lo);
        md << fixed_text(lo, key == "apl" ? 1 : 3) << " – " << fixed_text(hi, key == "apl" ? 1 : 3)
           << (flipped ? " (1 − the stored `score_ci`)" : "");
      }
      md << " |\n";
      shown.push_back(key);
      shown.push_back(ci);
    };
    for (const auto& [key, label] : named) row(key, label);
    for (const auto& [key, value] : e.items())
      if (value.is_number() && key != "episodes" &&
          std::find(shown.begin(), shown.end(), key) == shown.end()) {
        std::string label = key;  // a key without a label of its own, in words
        std::replace(label.begin(), label.end(), '_', ' ');
        row(key, label);
      }
    md << "\n";
  } else {
    md << (logs.have_summary
               ? "`summary.json` holds no final evaluation (`final_eval` is null).\n\n"
               : "No `summary.json` yet.\n\n");
  }
}

// Where this session's wall time went.
void time_breakdown_section(const RunLogs& logs, std::ostringstream& md) {
  md << "## Time breakdown\n\n";
  if (logs.have_summary) {
    const json& t = logs.summary["time_breakdown_s"];
    double total = t.contains("this_session_total") && t["this_session_total"].is_number()
                       ? t["this_session_total"].get<double>()
                       : logs.summary["wall_s"].get<double>();
    md << "Wall time of this session (a resumed run reports its last session), from "
          "`summary.json`.\n\n| phase | time (s) | share |\n|---|---:|---:|\n";
    double sum = 0;
    for (const auto& [key, value] : t.items()) {
      if (key == "this_session_total" || !value.is_number()) continue;
      const double v = value.get<double>();
      sum += v;
      std::string label = key;
      std::replace(label.begin(), label.end(), '_', ' ');
      md << "| " << label << " | " << fixed_text(v, 1) << " | "
         << (total > 0 ? fixed_text(100 * v / total, 1) + " %" : "—") << " |\n";
    }
    if (total - sum > 0.05)
      md << "| other (loop, logging) | " << fixed_text(total - sum, 1) << " | "
         << fixed_text(100 * (total - sum) / total, 1) << " % |\n";
    md << "| **total** | **" << fixed_text(total, 1) << "** | 100 % |\n\n";
  } else {
    md << "No `summary.json` yet.\n\n";
  }
}

// eval.csv's periodic evaluations: a table and two figures.
void evaluations_section(const RunLogs& logs, ReportWriter& w, std::ostringstream& md) {
  md << "## Held-out evaluations during training\n\n";
  if (logs.have_eval && !logs.eval.rows.empty()) {
    const int steps = logs.eval.column("steps"), wall = logs.eval.column("wall_s"),
              sr = logs.eval.column("sr"), dr = logs.eval.column("dr"), cr = logs.eval.column("cr");
    auto optional_column = [&](const char* name) {
      return std::find(logs.eval.header.begin(), logs.eval.header.end(), name) !=
                     logs.eval.header.end()
                 ? logs.eval.column(name)
                 : -1;
    };
    const int apl = optional_column("apl"), score = optional_column("score");
    // The 95% intervals of SR and the score (runs started before they were logged lack them).
    const int sr_lo = optional_column("sr_lo"), sr_hi = optional_column("sr_hi"),
              score_lo = optional_column("score_lo"), score_hi = optional_column("score_hi");
    auto at = [](const std::vector<double>& r, int c) {
      return c >= 0 ? r[c] : std::numeric_limits<double>::quiet_NaN();
    };
    // Wall time in seconds for a short run (minutes would all read 0), else in minutes.
    const double last_wall = logs.eval.rows.back()[wall];
    const bool in_minutes = last_wall >= 120;
    const double wall_unit = in_minutes ? 60 : 1;
    std::ostringstream dat;
    dat << "# steps wall_" << (in_minutes ? "min" : "s")
        << " sr dr cr score sr_lo sr_hi score_lo score_hi\n";
    md << "From `eval.csv`: the greedy policy on held-out seeds every `train.eval_every` steps; "
       << "SR and the score with 95% intervals (Wilson, bootstrap) where the run logged them.\n\n"
       << "| steps | wall time (" << (in_minutes ? "min" : "s") << ") | SR | DR | CR |"
       << (apl >= 0 ? " APL (m) |" : "") << (score >= 0 ? " score |" : "") << "\n"
       << "|---:|---:|---:|---:|---:|" << (apl >= 0 ? "---:|" : "") << (score >= 0 ? "---:|" : "")
       << "\n";
    for (const auto& r : logs.eval.rows) {
      dat << num(r[steps]) << " " << num(r[wall] / wall_unit) << " " << num(r[sr]) << " "
          << num(r[dr]) << " " << num(r[cr]) << " " << num(at(r, score)) << " " << num(at(r, sr_lo))
          << " " << num(at(r, sr_hi)) << " " << num(at(r, score_lo)) << " " << num(at(r, score_hi))
          << "\n";
      md << "| " << fixed_text(r[steps], 0) << " | " << fixed_text(r[wall] / wall_unit, 1) << " | "
         << fixed_text(r[sr], 3) << " | " << fixed_text(r[dr], 3) << " | " << fixed_text(r[cr], 3)
         << " |" << (apl >= 0 ? " " + fixed_text(r[apl], 0) + " |" : "")
         << (score >= 0 ? " " + fixed_text(r[score], 3) + " |" : "") << "\n";
    }
    md << "\n";
    if (logs.eval.rows.size() == 1)
      md << "Only one evaluation, at the end: a lower `train.eval_every` (a multiple of "
            "`train.checkpoint_every`) draws a curve.\n\n";
    w.write("eval.dat", dat.str());
    const bool intervals = sr_lo >= 0 && score_lo >= 0;
    for (int by_steps = 0; by_steps < 2; ++by_steps) {
      const std::string stem = by_steps ? "eval_vs_steps" : "eval_vs_wall";
      const std::string x = by_steps ? "1" : "2";
      std::ostringstream gp;
      gp << "set title 'Held-out evaluation of the " << logs.role << " during training'\n"
         << "set xlabel '"
         << (by_steps     ? "learner steps"
             : in_minutes ? "wall time (min)"
                          : "wall time (s)")
         << "'\n"
         << "set ylabel 'rate or score'\nset yrange [0:1.05]\nset grid\n"
         << "set format x '%g'\n"
         << "set key outside below center horizontal\n"  // under the x label, not on it
         << "plot 'eval.dat' using " << x << ":3 with linespoints lw 2 pt 7 lc rgb '#3182bd' "
         << "title 'SR (success)', \\\n";
      if (intervals)
        gp << "     '' using " << x << ":3:7:8 with yerrorbars lc rgb '#3182bd' notitle, \\\n"
           << "     '' using " << x << ":6 with linespoints lw 2 pt 13 lc rgb '#756bb1' "
           << "title 'mission score', \\\n"
           << "     '' using " << x << ":6:9:10 with yerrorbars lc rgb '#756bb1' notitle, \\\n";
      gp << "     '' using " << x << ":4 with linespoints lw 2 pt 5 lc rgb '#31a354' "
         << "title 'DR (data, successful missions)', \\\n"
         << "     '' using " << x << ":5 with linespoints lw 2 pt 9 lc rgb '#de2d26' "
         << "title 'CR (collision)'\n";
      w.figure(stem, 860, 520, gp.str());
    }
    md << "![SR, DR, CR against wall time](eval_vs_wall.png)\n\n"
       << "![SR, DR, CR against learner steps](eval_vs_steps.png)\n\n";
  } else {
    md << (logs.have_eval ? "`eval.csv` holds no evaluation (none was due: `train.eval_every`).\n\n"
                          : "No `eval.csv`.\n\n");
    w.skip("eval_vs_wall.png, eval_vs_steps.png: no evaluation in eval.csv");
  }
}

// train.csv's episodes: the moving average of the return, SR and DR.
void return_section(const RunLogs& logs, const ReportOptions& options, ReportWriter& w,
                    std::ostringstream& md) {
  md << "## Episode return\n\n";
  if (!logs.train.rows.empty()) {
    const int window = options.moving_average;
    std::vector<double> steps = logs.train.values("steps"), ret = logs.train.values("return"),
                        success = logs.train.values("success"), dr = logs.train.values("dr");
    auto ma_ret = moving_average(ret, window, options.max_curve_points);
    auto ma_sr = moving_average(success, window, options.max_curve_points);
    auto ma_dr = moving_average(dr, window, options.max_curve_points);
    // x is the window's mean learner step too: the worlds start together, so episodes end in
    // waves, and the step of each window's last episode would draw the waves as stairs.
    auto ma_steps = moving_average(steps, window, options.max_curve_points);
    const double run_steps =
        logs.have_summary && logs.summary.contains("steps") && logs.summary["steps"].is_number()
            ? logs.summary["steps"].get<double>()
            : 0.0;
    const double last_step = std::max(run_steps, steps.empty() ? 0.0 : steps.back());
    std::ostringstream dat;
    dat << "# steps return_ma success_ma dr_ma (moving averages over " << window
        << " episodes; steps: the window's mean)\n";
    for (size_t k = 0; k < ma_ret.size(); ++k)
      dat << num(ma_steps[k].second) << " " << num(ma_ret[k].second) << " " << num(ma_sr[k].second)
          << " " << num(ma_dr[k].second) << "\n";
    w.write("return.dat", dat.str());
    std::ostringstream gp;
    gp << "set title 'Training episodes of the " << logs.role << ": return, moving average of "
       << window << " episodes'\n"
       << "set xlabel 'learner steps'\nset ylabel 'episode return (shaped reward)'\nset grid\n"
       << "set format x '%.0f'\n"
       // The curve's x is each window's mean step, so it ends short of the run's last step;
       // the axis still spans the whole run.
       << "set xrange [0:" << num(last_step) << "]\n"
       << "plot 'return.dat' using 1:2 with lines lw 2 lc rgb '#3182bd' notitle\n";
    w.figure("return", 860, 500, gp.str());
    md << logs.train.rows.size()
       << " training episodes in `train.csv` (exploring behaviour policy, "
       << "shaped reward). Last " << std::min<size_t>(window, logs.train.rows.size())
       << " episodes: return " << fixed_text(ma_ret.back().second, 2) << ", success rate "
       << fixed_text(ma_sr.back().second, 3) << ", DR " << fixed_text(ma_dr.back().second, 3)
       << ".\n\n"
       << "![episode return](return.png)\n\n";
  } else {
    md << "`train.csv` holds no finished episode yet.\n\n";
    w.skip("return.png: no episode in train.csv");
  }
}

}  // namespace

ReportFiles write_run_report(const std::string& run_dir, const std::string& out_dir,
                             const ReportOptions& options) {
  const RunLogs logs = read_run_logs(run_dir);
  check_gnuplot();
  ReportWriter w(out_dir);
  std::ostringstream md;
  heading_section(logs, run_dir, md);
  final_evaluation_section(logs, md);
  time_breakdown_section(logs, md);
  evaluations_section(logs, w, md);
  return_section(logs, options, w, md);
  const std::string config_path = (fs::path(run_dir) / "config.ini").string();
  replay_section(run_dir, logs.config_ini, config_path, options, w, md);

  if (!logs.config_ini.empty())
    md << "## Configuration\n\n<details><summary>config.ini of the run</summary>\n\n```ini\n"
       << logs.config_ini << (logs.config_ini.back() == '\n' ? "" : "\n")
       << "```\n\n</details>\n\n";
  md << "Each figure's data is in NAME.dat and its gnuplot script in NAME.gp (`gnuplot NAME.gp` "
        "in this directory redraws NAME.png).\n";
  return w.finish(md.str());
}

}  // namespace uavarena

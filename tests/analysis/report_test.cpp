// Reports end to end: a tiny league is run once, its report (and that of a member's training
// run, and of a synthetic run with evaluations) must hold every promised file, non-empty, and
// mention every pool member; missing or corrupt inputs and a missing gnuplot are FileErrors
// naming the culprit, with nothing written.
#include "analysis/report.h"
#include "analysis/report_writer.h"
#include "tests/support/tiny_configs.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "core/atomic_file.h"
#include "league/league.h"
#include "tests/support/temp_dir.h"

namespace uavarena {
namespace {

namespace fs = std::filesystem;

using test_support::fresh_process_path;

// As tests/league/league_test.cpp: a small world, 2 generations of 1000-step trainings.
LeagueSettings tiny_settings() {
  return test::tiny_league("nash", "500", 11);
}

void expect_non_empty(const std::string& path) {
  ASSERT_TRUE(fs::is_regular_file(path)) << path;
  EXPECT_GT(fs::file_size(path), 0u) << path;
  if (fs::path(path).extension() == ".png") {
    std::string png = read_file(path);
    EXPECT_EQ(png.substr(1, 3), "PNG") << path;
  }
}

void expect_no_temporaries(const std::string& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

void expect_file_error(const std::function<void()>& f, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "no FileError (expected one mentioning '" << fragment << "')";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

class ReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    league_dir_ = fresh_process_path("league");
    state_ = std::make_unique<LeagueState>(run_league(tiny_settings(), league_dir_, false));
  }
  static void TearDownTestSuite() { state_.reset(); }
  static std::string copy_league(const std::string& name) {
    return test_support::fresh_copy(league_dir_, name);
  }
  static std::string league_dir_;
  static std::unique_ptr<LeagueState> state_;
};
std::string ReportTest::league_dir_;
std::unique_ptr<LeagueState> ReportTest::state_;

TEST_F(ReportTest, LeagueReportHasEveryFigureAndMember) {
  const std::string out = fresh_process_path("league_report");
  ReportFiles files = write_league_report(league_dir_, out);
  EXPECT_EQ(files.markdown, (fs::path(out) / "report.md").string());
  EXPECT_TRUE(files.skipped.empty()) << files.skipped.front();
  for (const char* stem : {"payoff_heatmap", "meta_game", "meta_weights", "training_collectors",
                           "training_jammers", "trajectory"})
    for (const char* ext : {".png", ".gp"}) expect_non_empty(out + "/" + stem + ext);
  for (const char* dat :
       {"payoff_heatmap", "meta_game", "meta_weights", "training_collectors", "training_jammers",
        "trajectory_devices", "trajectory_collectors", "trajectory_jammer", "trajectory_traffic"})
    expect_non_empty(out + "/" + dat + ".dat");
  expect_non_empty(out + "/report.md");
  expect_non_empty(out + "/replay.html");  // the trajectory's episode, step by step
  for (const std::string& f : files.files) expect_non_empty(f);
  expect_no_temporaries(out);

  const std::string md = read_file(out + "/report.md");
  ASSERT_EQ(state_->collectors.size(), 3u);
  for (const auto* pool : {&state_->collectors, &state_->jammers})
    for (const PoolMember& m : *pool)
      EXPECT_NE(md.find("| " + m.id + " |"), std::string::npos) << m.id;
  for (const char* fragment : {"## Pools", "## Payoff matrix", "± ", "](payoff_heatmap.png)",
                               "](meta_game.png)", "](meta_weights.png)", "](training_jammers.png)",
                               "](trajectory.png)", "](replay.html)", "**Status:** complete"})
    EXPECT_NE(md.find(fragment), std::string::npos) << fragment;
  // The heatmap says what its colours are; the scripts name their data relative to OUTDIR.
  const std::string heatmap = read_file(out + "/payoff_heatmap.gp");
  EXPECT_NE(heatmap.find("mission score (success x DR)"), std::string::npos);
  EXPECT_EQ(read_file(out + "/trajectory.gp").find(out), std::string::npos);

  // Run again into the same directory: the files are replaced.
  ReportFiles again = write_league_report(league_dir_, out);
  EXPECT_EQ(again.files.size(), files.files.size());
}

TEST_F(ReportTest, DeletedRunDirIsSkipped) {
  const std::string dir = copy_league("league_no_run");
  fs::remove_all(dir + "/policies/j1.run");
  const std::string out = fresh_process_path("league_no_run_report");
  ReportFiles files = write_league_report(dir, out);
  ASSERT_EQ(files.skipped.size(), 1u);
  EXPECT_NE(files.skipped[0].find("j1"), std::string::npos) << files.skipped[0];
  expect_non_empty(out + "/training_jammers.png");  // j2's curve is still there
  EXPECT_NE(read_file(out + "/report.md").find("without a training log"), std::string::npos);
}

// With a robustness result, each generation's exploitability by the fresh best responses is
// tabled and drawn, with the verdict on whether it falls; a file of another format is refused.
TEST_F(ReportTest, FreshBestResponsesGiveEachGenerationsExploitability) {
  const LeagueState s = load_league(league_dir_);
  ASSERT_GE(s.generations.size(), 2u);
  auto player = [](const std::string& label, double score, double lo, double hi) {
    return nlohmann::json{
        {"label", label},
        {"worst_by_kind", {{"best_response", {{"score", score}, {"score_ci", {lo, hi}}}}}}};
  };
  const double v0 = s.generations[0].nash.value, v1 = s.generations[1].nash.value;
  // Generation 0's collector loses 0.3 to its BR, generation 1's 0.01: it falls.
  const nlohmann::json r = {{"format", "uavarena-robustness"},
                            {"budgets", {100}},
                            {"br_seeds", 1},
                            {"episodes", 10},
                            {"eval_seed", 5},
                            {"players",
                             {player("league Nash collector g0", v0 - 0.3, v0 - 0.32, v0 - 0.28),
                              player("league Nash jammer g0", v0 + 0.05, v0 + 0.0, v0 + 0.1),
                              player("league Nash collector g1", v1 - 0.01, v1 - 0.03, v1 + 0.01),
                              player("league Nash jammer g1", v1 + 0.06, v1 + 0.01, v1 + 0.11)}}};
  const std::string path = fresh_process_path("robustness.json");
  write_file_atomic(path, r.dump());
  ReportOptions options;
  options.robustness = path;
  const std::string out = fresh_process_path("league_fresh_br_report");
  write_league_report(league_dir_, out, options);
  const std::string md = read_file(out + "/report.md");
  EXPECT_NE(md.find("## Exploitability by fresh best responses"), std::string::npos);
  EXPECT_NE(md.find("| 0 | " + fixed_text(v0, 4) + " | 0.300 [0.280, 0.320]"), std::string::npos)
      << md;
  EXPECT_NE(md.find("the collector's exploitability falls"), std::string::npos) << md;
  EXPECT_NE(md.find("the jammer's does not fall"), std::string::npos) << md;
  expect_non_empty(out + "/fresh_br.png");
  write_file_atomic(path, "{\"format\": \"uavarena-exploit\"}");
  expect_file_error([&] { write_league_report(league_dir_, out, options); }, "robustness");
}

TEST_F(ReportTest, CorruptOrMissingLeagueIsFileError) {
  const std::string dir = copy_league("league_corrupt");
  std::string manifest = read_file(dir + "/manifest.json");
  write_file_atomic(dir + "/manifest.json", manifest.substr(0, manifest.size() / 2));
  const std::string out = fresh_process_path("league_corrupt_report");
  expect_file_error([&] { write_league_report(dir, out); }, "manifest.json");
  EXPECT_FALSE(fs::exists(out));
  expect_file_error([&] { write_league_report(fresh_process_path("no_league"), out); },
                    "manifest.json");
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(ReportTest, RunReportOfALeagueMember) {
  const std::string out = fresh_process_path("run_report");
  ReportFiles files = write_run_report(league_dir_ + "/policies/c1.run", out);
  for (const char* f : {"report.md", "return.png", "return.gp", "return.dat", "replay.html"})
    expect_non_empty(out + "/" + f);
  for (const std::string& f : files.files) expect_non_empty(f);
  const std::string md = read_file(out + "/report.md");
  for (const char* fragment :
       {"## Time breakdown", "gradient updates", "](return.png)", "](replay.html)"})
    EXPECT_NE(md.find(fragment), std::string::npos) << fragment;
}

TEST_F(ReportTest, RunReportWithEvaluations) {
  // A synthetic run dir: the figures of eval.csv and a final evaluation with intervals.
  const std::string run = fresh_process_path("synthetic_run");
  fs::create_directories(run);
  std::string train = "episode,steps,return,success,dr,collision,length,epsilon,loss\n";
  for (int e = 0; e < 350; ++e)
    train += std::to_string(e) + "," + std::to_string(40 * (e + 1)) + "," +
             std::to_string(-5 + e * 0.05) + "," + (e % 3 ? "1" : "0") + ",0.5,0,40,0.1,0.01\n";
  train += "350,14040,1.2";  // a partial last line (killed mid-write) is dropped
  write_file_atomic(run + "/train.csv", train);
  write_file_atomic(run + "/eval.csv",
                    "steps,wall_s,sr,dr,cr,apl,score\n5000,12.5,0.2,0.3,0.5,900,0.06\n"
                    "10000,25,0.5,0.4,0.3,850,0.2\n14000,36,0.6,0.45,0.2,800,0.27\n");
  write_file_atomic(run + "/summary.json", R"({"episodes": 350, "role": "collector",
    "steps": 14000, "updates": 3000, "wall_s": 36.5,
    "final_eval": {"sr": 0.6, "sr_ci": [0.5, 0.7], "dr": 0.45, "dr_ci": [0.4, 0.5],
                   "cr": 0.2, "cr_ci": [0.1, 0.3], "apl": 800, "apl_ci": [780, 820],
                   "score": 0.27, "score_ci": [0.2, 0.33], "episodes": 100},
    "time_breakdown_s": {"acting": 3, "arena": 2, "checkpoints": 1, "evaluation": 4,
                         "gradient_updates": 25, "replay": 0.5, "this_session_total": 36.5}})");
  write_file_atomic(run + "/config.ini",
                    "[scenario]\nname = single\n\n[train]\nrole = collector\n");
  const std::string out = fresh_process_path("synthetic_run_report");
  ReportFiles files = write_run_report(run, out);
  // No policy.pt in the synthetic run: nothing to replay.
  ASSERT_EQ(files.skipped.size(), 1u);
  EXPECT_EQ(files.skipped[0], "replay.html: no policy.pt");
  for (const char* stem : {"eval_vs_wall", "eval_vs_steps", "return"})
    for (const char* ext : {".png", ".gp"}) expect_non_empty(out + "/" + stem + ext);
  expect_non_empty(out + "/eval.dat");
  expect_non_empty(out + "/return.dat");
  expect_no_temporaries(out);
  const std::string md = read_file(out + "/report.md");
  for (const char* fragment :
       {"0.500 – 0.700", "| gradient updates | 25.0 | 68.5 % |", "](eval_vs_wall.png)",
        "](eval_vs_steps.png)", "350 training episodes"})
    EXPECT_NE(md.find(fragment), std::string::npos) << fragment;

  // Corrupt or missing inputs name the file; nothing is written.
  const std::string bad_out = fresh_process_path("bad_run_report");
  write_file_atomic(run + "/summary.json", "{\"episodes\": 3");
  expect_file_error([&] { write_run_report(run, bad_out); }, "summary.json");
  write_file_atomic(run + "/eval.csv", "steps,wall_s,sr,dr,cr,apl,score\n5000,x,0.2,0.3,0.5,9,0\n");
  fs::remove(run + "/summary.json");
  expect_file_error([&] { write_run_report(run, bad_out); }, "eval.csv: line 2");
  fs::remove(run + "/train.csv");
  expect_file_error([&] { write_run_report(run, bad_out); }, "train.csv");
  expect_file_error([&] { write_run_report(run + "/nothing", bad_out); }, "nothing");
  EXPECT_FALSE(fs::exists(bad_out));
}

// eval.csv with its interval columns and an undefined DR (an empty field): the figures draw
// SR and the score with their intervals, a run under two minutes in seconds, the return curve
// over the whole run; one evaluation says how to get a curve; every row has a label.
TEST_F(ReportTest, RunReportDrawsIntervalsAndSaysWhatIsMissing) {
  const std::string run = fresh_process_path("interval_run");
  fs::create_directories(run);
  std::string train = "episode,steps,return,success,dr,collision,length,epsilon,loss\n";
  for (int e = 0; e < 120; ++e)
    train += std::to_string(e) + "," + std::to_string(150 * (e + 1)) + ",1,0,0.5,0,40,0.1,0.01\n";
  write_file_atomic(run + "/train.csv", train);
  write_file_atomic(run + "/eval.csv",
                    "steps,wall_s,sr,dr,cr,apl,score,sr_lo,sr_hi,score_lo,score_hi\n"
                    "20000,48,0,,0.1,,0,0,0.04,0,0\n");
  write_file_atomic(run + "/summary.json", R"({"episodes": 120, "role": "collector",
    "steps": 20000, "updates": 3000, "wall_s": 50,
    "final_eval": {"sr": 0, "sr_ci": [0, 0.04], "dr": null, "dr_ci": null, "cr": 0.1,
                   "cr_ci": [0.05, 0.2], "score": 0, "score_ci": [0, 0],
                   "jammer_collision_rate": 0.02, "episodes": 100},
    "time_breakdown_s": {"acting": 3, "this_session_total": 50}})");
  const std::string out = fresh_process_path("interval_run_report");
  write_run_report(run, out);
  const std::string wall = read_file(out + "/eval_vs_wall.gp");
  EXPECT_NE(wall.find("wall time (s)"), std::string::npos) << wall;
  EXPECT_NE(wall.find("yerrorbars"), std::string::npos) << wall;
  EXPECT_NE(wall.find("mission score"), std::string::npos) << wall;
  EXPECT_EQ(wall.find("set format x '%.0f'"), std::string::npos) << "ticks that all read 0";
  EXPECT_NE(read_file(out + "/eval.dat").find("20000 48 0 NaN 0.1 0 0 0.04 0 0"), std::string::npos)
      << read_file(out + "/eval.dat");
  EXPECT_NE(read_file(out + "/return.gp").find("set xrange [0:20000]"), std::string::npos)
      << "the return curve's axis ends short of the run";
  const std::string md = read_file(out + "/report.md");
  for (const char* fragment : {"Only one evaluation", "| jammer collision rate |",
                               "| DR (data collection rate, successful missions) | n/a |"})
    EXPECT_NE(md.find(fragment), std::string::npos) << fragment << "\n" << md;
  EXPECT_EQ(md.find("jammer_collision_rate"), std::string::npos) << "a raw key as a label";
}

TEST_F(ReportTest, MissingGnuplotIsFileError) {
  const char* path = std::getenv("PATH");
  const std::string saved = path ? path : "";
  const std::string empty = fresh_process_path("empty_path");
  fs::create_directories(empty);
  ::setenv("PATH", empty.c_str(), 1);
  const std::string out = fresh_process_path("no_gnuplot_report");
  try {
    write_league_report(league_dir_, out);
    ADD_FAILURE() << "no FileError without gnuplot";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("gnuplot: not found"), std::string::npos) << e.what();
  }
  ::setenv("PATH", saved.c_str(), 1);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace uavarena

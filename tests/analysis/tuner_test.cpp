#include "analysis/tuner.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/atomic_file.h"
#include "core/ini.h"
#include "tests/support/temp_dir.h"

namespace uavarena {
namespace {

namespace fs = std::filesystem;

using test_support::fresh_process_dir;

std::vector<std::string> read_lines(const std::string& path) {
  std::vector<std::string> lines;
  std::istringstream in(read_file(path));
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The optimum lies inside the box [-2, 3] x [-1, 4] x [0, 10].
const std::vector<double> kTarget = {0.7, 2.5, 6.0};

TuneConfig base_config(const std::string& algorithm, int max_evals) {
  TuneConfig c;
  c.algorithm = algorithm;
  c.max_evals = max_evals;
  c.seed = 17;
  c.params = {{"reward.data_weight", -2.0, 3.0, 0.0},
              {"reward.collision_weight", -1.0, 4.0, 0.0},
              {"train.lr_scale", 0.0, 10.0, 1.0}};
  return c;
}

// Negative squared distance to `target` (scaled per axis by the box size) plus small noise
// that depends only on the evaluation id, so every run sees the same values. Counts calls and
// records any point outside the bounds.
struct Synthetic {
  std::vector<double> target = kTarget;
  TuneConfig config;
  int calls = 0;
  int out_of_bounds = 0;
  double noise = 1e-4;

  ObjectiveResult operator()(const std::vector<double>& x, int eval_id) {
    ++calls;
    double d2 = 0.0;
    for (size_t k = 0; k < x.size(); ++k) {
      const TuneParameter& p = config.params[k];
      if (x[k] < p.lower || x[k] > p.upper) ++out_of_bounds;
      const double d = (x[k] - target[k]) / (p.upper - p.lower);
      d2 += d * d;
    }
    std::mt19937_64 rng(1000 + static_cast<uint64_t>(eval_id));
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53 - 0.5;
    const double score = -d2 + noise * u;
    return {score, {score - 0.01, score + 0.01}};
  }

  Objective objective() {
    return [this](const std::vector<double>& x, int id) { return (*this)(x, id); };
  }
};

double scaled_distance(const TuneConfig& c, const std::vector<double>& x,
                       const std::vector<double>& target) {
  double d2 = 0.0;
  for (size_t k = 0; k < x.size(); ++k) {
    const double d = (x[k] - target[k]) / (c.params[k].upper - c.params[k].lower);
    d2 += d * d;
  }
  return std::sqrt(d2);
}

struct AlgorithmCase {
  std::string algorithm;
  std::string local_algorithm;
  int max_evals;
  double tolerance;  // on the distance to the optimum, in units of the box size
};

class TunerAlgorithmTest : public ::testing::TestWithParam<AlgorithmCase> {};

TEST_P(TunerAlgorithmTest, FindsTheOptimumWithinBounds) {
  const AlgorithmCase& tc = GetParam();
  TuneConfig config = base_config(tc.algorithm, tc.max_evals);
  config.local_algorithm = tc.local_algorithm;
  Synthetic f;
  f.config = config;
  const std::string dir = fresh_process_dir(tc.algorithm + tc.local_algorithm);
  int progress_calls = 0;
  TuneResult r = run_tuner(config, f.objective(), dir, false,
                           [&](const EvalRecord& latest, const EvalRecord& best) {
                             ++progress_calls;
                             EXPECT_FALSE(latest.replayed);
                             EXPECT_GE(best.score, latest.score);
                           });
  ASSERT_TRUE(r.found);
  EXPECT_FALSE(r.stopped_by_objective);
  EXPECT_EQ(f.out_of_bounds, 0);
  EXPECT_EQ(f.calls, r.objective_calls);
  EXPECT_EQ(r.replayed, 0);
  EXPECT_EQ(static_cast<int>(r.evaluations.size()), f.calls);
  EXPECT_EQ(progress_calls, f.calls);
  EXPECT_LE(f.calls, tc.max_evals);
  EXPECT_LT(scaled_distance(config, r.best.x, kTarget), tc.tolerance)
      << "best " << r.best.x[0] << ", " << r.best.x[1] << ", " << r.best.x[2] << " after "
      << f.calls << " evaluations, stop: " << r.stop_reason;
  EXPECT_FALSE(r.stop_reason.empty());
  for (const EvalRecord& e : r.evaluations)
    for (size_t k = 0; k < e.x.size(); ++k) {
      EXPECT_GE(e.x[k], config.params[k].lower);
      EXPECT_LE(e.x[k], config.params[k].upper);
    }
  // One log line per evaluation after the header.
  const std::vector<std::string> lines = read_lines(dir + "/evals.csv");
  ASSERT_EQ(lines.size(), r.evaluations.size() + 1);
  EXPECT_EQ(
      lines[0],
      "id,reward.data_weight,reward.collision_weight,train.lr_scale,score,ci_lo,ci_hi,wall_s");
  EXPECT_TRUE(fs::exists(dir + "/best.ini"));
}

INSTANTIATE_TEST_SUITE_P(Algorithms, TunerAlgorithmTest,
                         ::testing::Values(AlgorithmCase{"LN_SBPLX", "", 400, 0.02},
                                           AlgorithmCase{"LN_COBYLA", "", 400, 0.02},
                                           AlgorithmCase{"LN_BOBYQA", "", 400, 0.02},
                                           AlgorithmCase{"GN_CRS2_LM", "", 1000, 0.02},
                                           AlgorithmCase{"GN_ESCH", "", 2000, 0.05},
                                           AlgorithmCase{"GN_ESCH", "LN_BOBYQA", 1000, 0.02}),
                         [](const ::testing::TestParamInfo<AlgorithmCase>& info) {
                           return info.param.algorithm +
                                  (info.param.local_algorithm.empty() ? "" : "_then_") +
                                  info.param.local_algorithm;
                         });

// An optimum outside the box: the search presses against the bounds, where BOBYQA and COBYLA
// may step slightly outside; the objective must only ever see clipped points.
TEST(Tuner, PointsAreClippedToBounds) {
  for (const std::string algorithm : {"LN_BOBYQA", "LN_COBYLA", "LN_SBPLX"}) {
    TuneConfig config = base_config(algorithm, 300);
    Synthetic f;
    f.config = config;
    f.target = {5.0, -3.0, 6.0};
    TuneResult r = run_tuner(config, f.objective(), fresh_process_dir(algorithm), false);
    EXPECT_EQ(f.out_of_bounds, 0) << algorithm;
    ASSERT_TRUE(r.found);
    EXPECT_NEAR(r.best.x[0], 3.0, 0.02) << algorithm;
    EXPECT_NEAR(r.best.x[1], -1.0, 0.02) << algorithm;
  }
}

std::string log_text(const std::string& dir) {
  return read_file(dir + "/evals.csv");
}

// Drops the wall_s column, which differs between runs.
std::vector<std::string> log_without_times(const std::string& dir) {
  std::vector<std::string> out;
  for (const std::string& line : read_lines(dir + "/evals.csv"))
    out.push_back(line.substr(0, line.rfind(',')));
  return out;
}

void expect_same_sequence(const TuneResult& a, const TuneResult& b) {
  ASSERT_EQ(a.evaluations.size(), b.evaluations.size());
  for (size_t i = 0; i < a.evaluations.size(); ++i) {
    EXPECT_EQ(a.evaluations[i].x, b.evaluations[i].x) << "evaluation " << i;
    EXPECT_EQ(a.evaluations[i].score, b.evaluations[i].score) << "evaluation " << i;
  }
  EXPECT_EQ(a.best.id, b.best.id);
  EXPECT_EQ(a.best.x, b.best.x);
}

class TunerResumeTest : public ::testing::TestWithParam<std::string> {};

TEST_P(TunerResumeTest, ResumeReplaysWithoutReevaluating) {
  const std::string algorithm = GetParam();
  TuneConfig full = base_config(algorithm, 60);
  full.xtol_rel = 0.0;  // run the whole budget
  if (algorithm == "GN_CRS2_LM") full.local_algorithm = "LN_SBPLX";
  TuneConfig half = full;
  half.max_evals = 30;
  if (!full.local_algorithm.empty()) half.local_algorithm.clear();  // global phase only

  // Reference: one uninterrupted run.
  Synthetic f_ref;
  f_ref.config = full;
  const std::string ref_dir = fresh_process_dir("ref");
  TuneResult ref = run_tuner(full, f_ref.objective(), ref_dir, false);
  ASSERT_EQ(ref.objective_calls, 60);

  // A run killed after 20 evaluations, in the middle of writing the 21st line.
  const std::string killed_dir = fresh_process_dir("killed");
  {
    std::vector<std::string> lines = read_lines(ref_dir + "/evals.csv");
    std::string text;
    for (size_t i = 0; i <= 20; ++i) text += lines[i] + "\n";
    text += lines[21].substr(0, lines[21].size() / 2);  // partial record, no newline
    write_file_atomic(killed_dir + "/evals.csv", text);
  }
  Synthetic f_resume;
  f_resume.config = full;
  int replayed_progress = 0;
  TuneResult resumed = run_tuner(full, f_resume.objective(), killed_dir, true,
                                 [&](const EvalRecord& latest, const EvalRecord&) {
                                   replayed_progress += latest.replayed ? 1 : 0;
                                 });
  EXPECT_EQ(f_resume.calls, 40);
  EXPECT_EQ(resumed.objective_calls, 40);
  EXPECT_EQ(resumed.replayed, 20);
  EXPECT_EQ(replayed_progress, 20);
  expect_same_sequence(ref, resumed);
  EXPECT_EQ(log_without_times(killed_dir), log_without_times(ref_dir));

  // Resuming a finished search evaluates nothing.
  Synthetic f_again;
  f_again.config = full;
  TuneResult again = run_tuner(full, f_again.objective(), killed_dir, true);
  EXPECT_EQ(f_again.calls, 0);
  EXPECT_EQ(again.replayed, 60);
  expect_same_sequence(ref, again);
  EXPECT_EQ(read_lines(killed_dir + "/evals.csv").size(), 61u);

  if (full.local_algorithm.empty()) {
    // Extending the evaluation budget of a finished search continues it.
    Synthetic f_small;
    f_small.config = half;
    const std::string grow_dir = fresh_process_dir("grow");
    run_tuner(half, f_small.objective(), grow_dir, false);
    EXPECT_EQ(f_small.calls, 30);
    Synthetic f_more;
    f_more.config = full;
    TuneResult grown = run_tuner(full, f_more.objective(), grow_dir, true);
    EXPECT_EQ(f_more.calls, 30);
    expect_same_sequence(ref, grown);
  }
}

INSTANTIATE_TEST_SUITE_P(Algorithms, TunerResumeTest,
                         ::testing::Values("LN_SBPLX", "LN_BOBYQA", "GN_CRS2_LM", "GN_ESCH"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

TEST(Tuner, ResumeWithAnotherConfigurationIsAnError) {
  TuneConfig config = base_config("GN_CRS2_LM", 40);
  Synthetic f;
  f.config = config;
  const std::string dir = fresh_process_dir("mismatch");
  run_tuner(config, f.objective(), dir, false);
  const std::string before = log_text(dir);
  TuneConfig other = config;
  other.seed = 18;
  Synthetic g;
  g.config = other;
  try {
    run_tuner(other, g.objective(), dir, true);
    FAIL() << "expected FileError";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("another configuration"), std::string::npos) << e.what();
  }
  EXPECT_EQ(g.calls, 0);
  EXPECT_EQ(log_text(dir), before);  // nothing appended
  // Different parameters: the header does not match.
  TuneConfig renamed = config;
  renamed.params[0].name = "reward.other_weight";
  EXPECT_THROW(run_tuner(renamed, g.objective(), dir, true), FileError);
  // Without resume an existing log is never overwritten.
  EXPECT_THROW(run_tuner(config, g.objective(), dir, false), FileError);
  EXPECT_EQ(log_text(dir), before);
  EXPECT_EQ(g.calls, 0);
}

TEST(Tuner, ResumeWithoutALogStartsFresh) {
  TuneConfig config = base_config("LN_SBPLX", 10);
  Synthetic f;
  f.config = config;
  const std::string dir = fresh_process_dir("fresh") + "/nested/out";
  TuneResult r = run_tuner(config, f.objective(), dir, true);
  EXPECT_EQ(f.calls, 10);
  EXPECT_EQ(r.replayed, 0);
  EXPECT_EQ(read_lines(dir + "/evals.csv").size(), 11u);
}

TEST(Tuner, NanObjectiveStopsCleanlyWithWhatWasFound) {
  TuneConfig config = base_config("LN_SBPLX", 100);
  Synthetic f;
  f.config = config;
  int calls = 0;
  Objective nan_at_7 = [&](const std::vector<double>& x, int id) {
    ++calls;
    if (id == 7) return ObjectiveResult{std::nan(""), {0, 0}};
    return f(x, id);
  };
  const std::string dir = fresh_process_dir("nan");
  TuneResult r = run_tuner(config, nan_at_7, dir, false);
  EXPECT_EQ(calls, 8);
  ASSERT_TRUE(r.found);
  EXPECT_TRUE(r.stopped_by_objective);
  EXPECT_EQ(r.evaluations.size(), 7u);
  EXPECT_NE(r.stop_reason.find("objective returned NaN at evaluation 7"), std::string::npos)
      << r.stop_reason;
  double best = -INFINITY;
  for (const EvalRecord& e : r.evaluations) best = std::max(best, e.score);
  EXPECT_EQ(r.best.score, best);
  EXPECT_EQ(read_lines(dir + "/evals.csv").size(), 8u);  // header + 7; the NaN is not logged
  EXPECT_TRUE(fs::exists(dir + "/best.ini"));

  // A resume retries the failed evaluation and goes on.
  Synthetic g;
  g.config = config;
  TuneResult resumed = run_tuner(config, g.objective(), dir, true);
  EXPECT_EQ(resumed.replayed, 7);
  EXPECT_GT(g.calls, 0);
  EXPECT_FALSE(resumed.stopped_by_objective);
}

TEST(Tuner, ThrowingObjectiveStopsCleanly) {
  TuneConfig config = base_config("GN_CRS2_LM", 100);
  Synthetic f;
  f.config = config;
  Objective boom_at_3 = [&](const std::vector<double>& x, int id) {
    if (id == 3) throw std::runtime_error("training diverged");
    return f(x, id);
  };
  const std::string dir = fresh_process_dir("throw");
  TuneResult r = run_tuner(config, boom_at_3, dir, false);
  ASSERT_TRUE(r.found);
  EXPECT_TRUE(r.stopped_by_objective);
  EXPECT_EQ(r.evaluations.size(), 3u);
  EXPECT_EQ(r.stop_reason, "objective failed at evaluation 3: training diverged");
  EXPECT_EQ(read_lines(dir + "/evals.csv").size(), 4u);

  // Failing on the very first evaluation: nothing found, no best.ini.
  Objective nan_always = [](const std::vector<double>&, int) { return ObjectiveResult{}; };
  const std::string dir0 = fresh_process_dir("nan0");
  TuneResult r0 = run_tuner(config, nan_always, dir0, false);
  EXPECT_FALSE(r0.found);
  EXPECT_TRUE(r0.evaluations.empty());
  EXPECT_FALSE(fs::exists(dir0 + "/best.ini"));
  EXPECT_EQ(read_lines(dir0 + "/evals.csv").size(), 1u);
}

TEST(Tuner, ProgressCallbackErrorsPropagate) {
  TuneConfig config = base_config("LN_SBPLX", 20);
  Synthetic f;
  f.config = config;
  EXPECT_THROW(run_tuner(config, f.objective(), fresh_process_dir("cb"), false,
                         [](const EvalRecord& latest, const EvalRecord&) {
                           if (latest.id == 2) throw std::logic_error("progress sink closed");
                         }),
               std::logic_error);
  EXPECT_EQ(f.calls, 3);
}

TEST(Tuner, WallTimeBudget) {
  TuneConfig config = base_config("LN_SBPLX", 0);
  config.max_seconds = 0.25;
  config.xtol_rel = 0.0;
  Synthetic f;
  f.config = config;
  Objective slow = [&](const std::vector<double>& x, int id) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    return f(x, id);
  };
  const std::string dir = fresh_process_dir("time");
  TuneResult r = run_tuner(config, slow, dir, false);
  EXPECT_EQ(r.stop_reason, "max_seconds reached");
  EXPECT_FALSE(r.stopped_by_objective);
  EXPECT_GE(f.calls, 2);
  EXPECT_LE(f.calls, 11);  // each evaluation takes at least 25 ms
  // The budget spans resumes: the replayed evaluations' logged wall time counts, so a resume
  // with the same budget only has the time the first run spent outside the objective left.
  double logged_s = 0.0;
  for (const EvalRecord& e : r.evaluations) logged_s += e.wall_s;
  EXPECT_GE(logged_s, 0.025 * f.calls);
  const int before = f.calls;
  TuneResult again = run_tuner(config, slow, dir, true);
  EXPECT_EQ(again.replayed, before);
  EXPECT_LE(f.calls - before, static_cast<int>((config.max_seconds - logged_s) / 0.025) + 1);
  EXPECT_EQ(again.stop_reason, "max_seconds reached");
  // A larger budget continues the search.
  config.max_seconds = 0.5;
  const int before_more = f.calls;
  TuneResult more = run_tuner(config, slow, dir, true);
  EXPECT_GT(f.calls, before_more);
  EXPECT_EQ(more.replayed, before_more);
}

// The file as the config reader sees it: key -> value, each key once.
std::map<std::string, std::string> ini_values(const std::string& text) {
  std::map<std::string, std::string> out;
  for (const IniEntry& e : parse_ini(text, "best.ini")) {
    EXPECT_EQ(out.count(e.key), 0u) << "duplicate " << e.key;
    out[e.key] = e.value;
  }
  return out;
}

TEST(Tuner, BestIniFormat) {
  const std::vector<TuneParameter> params = {{"reward.data_weight", 0, 2, 1},
                                             {"train.lr", 0, 1, 0.5},
                                             {"reward.collision_weight", -5, 0, -1},
                                             {"seed_offset", 0, 10, 0},
                                             {"jammer.reward.sinr_weight", 0, 1, 0}};
  const std::string ini = format_best_ini(params, {1.25, 0.001, -3.0, 7.0, 0.1}, {"score 0.8"});
  EXPECT_EQ(ini,
            "# score 0.8\n"
            "seed_offset = 7\n"
            "\n[reward]\n"
            "data_weight = 1.25\n"
            "collision_weight = -3\n"
            "\n[train]\n"
            "lr = 0.001\n"
            "\n[jammer]\n"
            "reward.sinr_weight = 0.1\n");
  EXPECT_THROW(format_best_ini(params, {1.0}), std::invalid_argument);

  // run_tuner's best.ini holds the best point exactly.
  TuneConfig config = base_config("LN_BOBYQA", 50);
  Synthetic f;
  f.config = config;
  const std::string dir = fresh_process_dir("ini");
  TuneResult r = run_tuner(config, f.objective(), dir, false);
  ASSERT_TRUE(r.found);
  const std::string text = read_file(dir + "/best.ini");
  const std::string first_line =
      "# uavarena tune: best of " + std::to_string(r.evaluations.size()) + " evaluations";
  EXPECT_EQ(text.rfind(first_line, 0), 0u) << text;
  std::map<std::string, std::string> values = ini_values(text);
  ASSERT_EQ(values.size(), 3u);
  for (size_t k = 0; k < config.params.size(); ++k) {
    ASSERT_EQ(values.count(config.params[k].name), 1u) << config.params[k].name;
    EXPECT_EQ(std::stod(values[config.params[k].name]), r.best.x[k]);
  }
  EXPECT_NE(text.find("[reward]\ndata_weight = "), std::string::npos);
}

TEST(Tuner, EvalsCsvRoundTripsExactly) {
  TuneConfig config = base_config("GN_CRS2_LM", 25);
  Synthetic f;
  f.config = config;
  const std::string dir = fresh_process_dir("csv");
  TuneResult r = run_tuner(config, f.objective(), dir, false);
  const std::vector<std::string> lines = read_lines(dir + "/evals.csv");
  ASSERT_EQ(lines.size(), 26u);
  for (size_t i = 0; i < r.evaluations.size(); ++i) {
    std::istringstream row(lines[i + 1]);
    std::vector<std::string> fields;
    for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
    ASSERT_EQ(fields.size(), 8u);
    EXPECT_EQ(std::stoi(fields[0]), static_cast<int>(i));
    for (size_t k = 0; k < 3; ++k) EXPECT_EQ(std::stod(fields[1 + k]), r.evaluations[i].x[k]);
    EXPECT_EQ(std::stod(fields[4]), r.evaluations[i].score);
    EXPECT_EQ(std::stod(fields[5]), r.evaluations[i].ci.lo);
    EXPECT_EQ(std::stod(fields[6]), r.evaluations[i].ci.hi);
    EXPECT_GE(std::stod(fields[7]), 0.0);
  }
}

TEST(Tuner, ConfigValidation) {
  Synthetic f;
  auto expect_invalid = [&](const TuneConfig& c, const std::string& fragment) {
    try {
      validate_tune_config(c);
      FAIL() << "expected std::invalid_argument containing '" << fragment << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  TuneConfig ok = base_config("LN_SBPLX", 10);
  EXPECT_NO_THROW(validate_tune_config(ok));
  TuneConfig c = ok;
  c.algorithm = "LN_PRAXIS";
  expect_invalid(c, "unknown algorithm 'LN_PRAXIS'");
  c = ok;
  c.local_algorithm = "LN_BOBYQA";
  expect_invalid(c, "polishes a global algorithm");
  c = ok;
  c.algorithm = "GN_ESCH";
  c.local_algorithm = "GN_CRS2_LM";
  expect_invalid(c, "unknown local_algorithm");
  c = ok;
  c.max_evals = 0;
  expect_invalid(c, "set a budget");
  c = ok;
  c.params[1].initial = 99;
  expect_invalid(c, "reward.collision_weight': initial value 99 is outside");
  c = ok;
  c.params[0].upper = c.params[0].lower;
  expect_invalid(c, "lower < upper");
  c = ok;
  c.params[2].name = "reward.data_weight";
  expect_invalid(c, "listed twice");
  c = ok;
  c.params[0].name = "reward,weight";
  expect_invalid(c, "not a config key");
  c = ok;
  c.params.clear();
  expect_invalid(c, "no parameters");
  EXPECT_EQ(tune_algorithm_names(), (std::vector<std::string>{"LN_SBPLX", "LN_COBYLA", "LN_BOBYQA",
                                                              "GN_CRS2_LM", "GN_ESCH"}));
  // run_tuner validates before touching the output directory.
  const std::string dir = fresh_process_dir("invalid") + "/never";
  c = ok;
  c.algorithm = "nope";
  EXPECT_THROW(run_tuner(c, f.objective(), dir, false), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
}  // namespace uavarena

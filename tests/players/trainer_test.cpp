// Trainer: a resumed run equals the uninterrupted one (extended budget, and a kill inside a
// segment), D3QN learns a tiny task clearly better than random, and a checkpoint's sidecar
// names the observation layout that load_policy checks against the scenario and role.
#include "players/trainer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "analysis/metrics.h"
#include "core/atomic_file.h"
#include "players/d3qn.h"
#include "players/evaluate.h"
#include "players/policy_factory.h"
#include "players/rollout_planner.h"
#include "players/scripted.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tiny_configs.h"

namespace uavarena {
namespace {

namespace fs = std::filesystem;

using test_support::TempDir;

ScenarioConfig tiny_scenario() {
  ScenarioConfig s = *scenario_preset("single");
  s.traffic_count = 2;
  s.iot_count = 3;
  EXPECT_FALSE(validate(s).has_value());
  return s;
}

TrainConfig tiny_train(long long total_steps) {
  TrainConfig t;
  t.hidden = "32";
  t.worlds = 4;
  t.total_steps = total_steps;
  t.checkpoint_every = 500;
  t.eval_every = 1000;
  t.eval_episodes = 1;
  t.d3qn.learning_starts = 200;
  t.d3qn.batch_size = 16;
  t.d3qn.replay_capacity = 5000;
  t.d3qn.target_update_interval = 50;
  // The default schedule is a fraction of train.total_steps, so a 2000-step run and a
  // 4000-step run would explore differently from step 0. A schedule in steps does not.
  t.d3qn.epsilon_decay_steps = 1000;
  EXPECT_FALSE(validate(t).has_value());
  return t;
}

// Does not run episodes: returns fixed numbers, so the test measures the training loop only
// (evaluate_now's call path and eval.csv are still exercised).
TrainEvaluator trivial_evaluator(int* calls) {
  return [calls](Policy&) {
    ++*calls;
    return nlohmann::json{{"sr", 0.5}, {"dr", 0.25}, {"cr", 0.0}, {"apl", 100.0}, {"score", 0.125}};
  };
}

void train(const ScenarioConfig& scenario, const TrainConfig& config, const std::string& dir,
           bool resume, TrainEvaluator evaluator = nullptr,
           const std::function<void(const TrainProgress&)>& progress = nullptr) {
  Trainer trainer(scenario, config, Side{}, dir, 7, std::move(evaluator));
  trainer.run(resume, progress);
}

// eval.csv without its wall-time column (the only column that may differ between runs).
std::string eval_csv_without_wall_time(const std::string& path) {
  std::string text = read_file(path), out;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t nl = text.find('\n', pos);
    std::string line = text.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos);
    size_t a = line.find(','), b = line.find(',', a + 1);
    out += line.substr(0, a) + line.substr(b) + "\n";
    if (nl == std::string::npos) break;
    pos = nl + 1;
  }
  return out;
}

// "" when equal, else the first line where the two texts differ.
std::string first_difference(const std::string& a, const std::string& b) {
  if (a == b) return "";
  std::istringstream ia(a), ib(b);
  std::string la, lb;
  for (int line = 1;; ++line) {
    bool more_a = static_cast<bool>(std::getline(ia, la)),
         more_b = static_cast<bool>(std::getline(ib, lb));
    if (!more_a && !more_b) return "same lines, different bytes";
    if (!more_a || !more_b || la != lb)
      return "line " + std::to_string(line) + ": '" + (more_a ? la : "<end>") + "' vs '" +
             (more_b ? lb : "<end>") + "'";
  }
}

void expect_same_run(const std::string& a, const std::string& b) {
  EXPECT_EQ(first_difference(read_file(a + "/train.csv"), read_file(b + "/train.csv")), "")
      << "train.csv differs";
  EXPECT_TRUE(read_file(a + "/policy.pt") == read_file(b + "/policy.pt"))
      << "final weights (policy.pt) differ";
  EXPECT_EQ(first_difference(read_file(a + "/policy.json"), read_file(b + "/policy.json")), "")
      << "sidecar differs";
  EXPECT_EQ(first_difference(eval_csv_without_wall_time(a + "/eval.csv"),
                             eval_csv_without_wall_time(b + "/eval.csv")),
            "")
      << "eval.csv differs";
}

size_t line_count(const std::string& path) {
  std::string text = read_file(path);
  return static_cast<size_t>(std::count(text.begin(), text.end(), '\n'));
}

TEST(TrainConfig, JammerTrainingImitatesGuardUnlessTheUserSaysOtherwise) {
  TrainConfig c;
  c.total_steps = 1000000;
  apply_jammer_imitation_defaults(c, [](const std::string&) { return false; });
  EXPECT_EQ(c.demo_policy, "guard");
  EXPECT_EQ(c.demo_steps, 50000);
  EXPECT_EQ(c.d3qn.expert_weight, 1.0);
  // The jammer's best recipe (models/jammer.pt): the weight falls over twice the budget, so
  // imitation never stops.
  EXPECT_EQ(c.d3qn.expert_decay_steps, 2000000);
  EXPECT_FALSE(validate(c).has_value());
  // Keys the user set are kept, even when they switch imitation off.
  TrainConfig mine;
  mine.d3qn.expert_weight = 0;
  mine.demo_policy = "chase";
  apply_jammer_imitation_defaults(mine, [](const std::string& key) {
    return key == "d3qn.expert_weight" || key == "train.demo_policy";
  });
  EXPECT_EQ(mine.d3qn.expert_weight, 0.0);
  EXPECT_EQ(mine.demo_policy, "chase");
  EXPECT_EQ(mine.demo_steps, std::min<long long>(50000, mine.total_steps / 4));
}

TEST(Trainer, ResumedRunWithALargerBudgetEqualsTheUninterruptedRun) {
  TempDir tmp;
  const ScenarioConfig scenario = tiny_scenario();
  int calls_split = 0, calls_whole = 0;
  const std::string split = tmp.sub("split"), whole = tmp.sub("whole");

  train(scenario, tiny_train(2000), split, false, trivial_evaluator(&calls_split));
  const std::string weights_at_2000 = read_file(split + "/policy.pt");
  const size_t episodes_at_2000 = line_count(split + "/train.csv") - 1;
  ASSERT_GT(episodes_at_2000, 0u);
  long long first_step_reported = -1;
  train(scenario, tiny_train(4000), split, true, trivial_evaluator(&calls_split),
        [&](const TrainProgress& p) {
          if (first_step_reported < 0) first_step_reported = p.steps;
        });
  train(scenario, tiny_train(4000), whole, false, trivial_evaluator(&calls_whole));

  // The second session continued from step 2000 (it did not start over) and trained on.
  EXPECT_GT(first_step_reported, 2000);
  EXPECT_LT(first_step_reported, 2100);
  EXPECT_GT(line_count(split + "/train.csv") - 1, episodes_at_2000);
  EXPECT_FALSE(read_file(split + "/policy.pt") == weights_at_2000);
  expect_same_run(split, whole);
  EXPECT_EQ(calls_split, 4);  // at 1000 and 2000 (end of the first run), then 3000 and 4000
  EXPECT_EQ(calls_whole, 4);
}

// Imitation of greedy (weight 1), its labels asked when sampled or stored when collected.
TrainConfig imitating_greedy(long long steps, const std::string& labels = "sampled") {
  TrainConfig t = tiny_train(steps);
  t.demo_policy = "greedy";
  t.d3qn.expert_weight = 1.0;
  t.expert_labels = labels;
  EXPECT_FALSE(validate(t).has_value());
  return t;
}

// validate() refuses `t` with a message naming `key`.
void expect_refused(const TrainConfig& t, const std::string& key) {
  auto error = validate(t);
  ASSERT_TRUE(error.has_value()) << key;
  EXPECT_NE(error->find(key), std::string::npos) << *error;
}

// With the imitation loss toward greedy, a resumed run still equals the uninterrupted one (the
// trainer gives the resumed learner its expert again, or the labels stored with the rows:
// train.expert_labels = collected), and the loss changes the training.
TEST(Trainer, ResumeWithTheImitationLossEqualsTheUninterruptedRun) {
  TempDir tmp;
  const ScenarioConfig scenario = tiny_scenario();
  const std::string plain = tmp.sub("plain");
  train(scenario, tiny_train(2000), plain, false);
  for (const std::string labels : {"sampled", "collected"}) {
    SCOPED_TRACE(labels);
    const std::string split = tmp.sub("split_" + labels), whole = tmp.sub("whole_" + labels);
    train(scenario, imitating_greedy(1000, labels), split, false);
    train(scenario, imitating_greedy(2000, labels), split, true);
    train(scenario, imitating_greedy(2000, labels), whole, false);
    expect_same_run(split, whole);
    // An unlabelled replay would leave TD alone, as in the plain run.
    EXPECT_FALSE(read_file(plain + "/policy.pt") == read_file(whole + "/policy.pt"));
    const nlohmann::json summary = nlohmann::json::parse(read_file(whole + "/summary.json"));
    const double labelling = summary.at("time_breakdown_s").at("expert_labels").get<double>();
    if (labels == "collected")
      EXPECT_GT(labelling, 0.0);
    else
      EXPECT_EQ(labelling, 0.0);
  }
  TrainConfig no_expert = tiny_train(2000);
  no_expert.d3qn.expert_weight = 1.0;
  expect_refused(no_expert, "d3qn.expert_weight");
  TrainConfig unknown = imitating_greedy(1000);
  unknown.expert_labels = "never";
  expect_refused(unknown, "train.expert_labels");
  TrainConfig with_lookahead = imitating_greedy(1000, "collected");
  with_lookahead.lookahead_every = 40;
  expect_refused(with_lookahead, "train.expert_labels");
}

// The lookahead teacher's labels are stored with the rows, so a resumed run still equals the
// uninterrupted one; the teacher's time is reported; it is refused for a jammer and without an
// expert to improve.
TEST(Trainer, ResumeWithTheLookaheadTeacherEqualsTheUninterruptedRun) {
  TempDir tmp;
  const ScenarioConfig scenario = tiny_scenario();
  auto teaching = [](long long steps) {
    TrainConfig t = imitating_greedy(steps);
    t.lookahead_every = 40;
    EXPECT_FALSE(validate(t).has_value());
    return t;
  };
  for (const char* base : {"teacher", "learner"}) {
    SCOPED_TRACE(base);
    auto with_base = [&](long long steps) {
      TrainConfig t = teaching(steps);
      t.lookahead_base = base;
      t.lookahead_fill = std::string(base) == "learner" ? "learner" : "none";
      EXPECT_FALSE(validate(t).has_value());
      return t;
    };
    const std::string split = tmp.sub(std::string("split_") + base);
    const std::string whole = tmp.sub(std::string("whole_") + base);
    train(scenario, with_base(1000), split, false);
    train(scenario, with_base(2000), split, true);
    train(scenario, with_base(2000), whole, false);
    expect_same_run(split, whole);
    const nlohmann::json summary = nlohmann::json::parse(read_file(whole + "/summary.json"));
    EXPECT_GT(summary.at("time_breakdown_s").at("lookahead_teacher").get<double>(), 0.0);
  }
  TrainConfig unknown_base = teaching(1000);
  unknown_base.lookahead_base = "oracle";
  expect_refused(unknown_base, "train.lookahead_base");
  TrainConfig unknown_fill = teaching(1000);
  unknown_fill.lookahead_fill = "teacher";
  expect_refused(unknown_fill, "train.lookahead_fill");
  TrainConfig jammer = teaching(1000);
  jammer.role = "jammer";
  expect_refused(jammer, "train.lookahead_every");
  TrainConfig no_expert = teaching(1000);
  no_expert.d3qn.expert_weight = 0;
  expect_refused(no_expert, "train.lookahead_every");
}

// --resume continues the run that was started: another seed, scenario or training key is
// refused naming the first difference, before anything in the directory changes; a larger
// budget and another thread count are allowed.
// Episodes of train.csv that ended early without success or collision: at an obstacle or out
// of the area (the only other way an episode ends before the deadline).
int obstacle_endings(const std::string& train_csv, int deadline_steps) {
  std::istringstream in(train_csv);
  std::string line;
  std::getline(in, line);  // episode,steps,return,success,dr,collision,length,epsilon,loss
  int count = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::istringstream fields(line);
    for (std::string x; std::getline(fields, x, ',');) f.push_back(x);
    if (f.size() >= 7 && f[3] == "0" && f[5] == "0" && std::stoi(f[6]) < deadline_steps) ++count;
  }
  return count;
}

TEST(Trainer, WithGeometryFlagsTheCollectorNeverLeavesTheArea) {
  TempDir temp;
  ScenarioConfig plain = tiny_scenario();
  ScenarioConfig flagged = plain;
  flagged.obs_action_mask = "geometry";
  ASSERT_FALSE(validate(flagged).has_value());
  // Mostly exploring from the departure corner: random moves leave the area often.
  train(plain, tiny_train(2000), temp.sub("plain"), false);
  train(flagged, tiny_train(2000), temp.sub("flagged"), false);
  const int deadline_steps = static_cast<int>(plain.deadline_s / plain.step_s);
  EXPECT_GT(obstacle_endings(read_file(temp.sub("plain") + "/train.csv"), deadline_steps), 0);
  EXPECT_EQ(obstacle_endings(read_file(temp.sub("flagged") + "/train.csv"), deadline_steps), 0);
  // The checkpoint records where its flags are, and plays only where the layout has them.
  const nlohmann::json sidecar =
      nlohmann::json::parse(read_file(temp.sub("flagged") + "/policy.json"));
  const ObservationLayout layout(Role::kCollector, collector_spec(flagged));
  EXPECT_EQ(sidecar["legal_actions_offset"], layout.block("legal_actions").offset);
  EXPECT_EQ(sidecar["observation_spec"]["action_mask"], "geometry");
  D3QNPolicy policy(temp.sub("flagged") + "/policy.pt");
  ASSERT_TRUE(policy.observation_spec().has_value());
  EXPECT_EQ(policy.observation_spec()->action_mask, ActionMask::kGeometry);
  EXPECT_EQ(ObservationLayout(Role::kCollector, *policy.observation_spec()).size(), layout.size());
}

TEST(Trainer, ResumeWithOtherSettingsIsRefused) {
  TempDir tmp;
  const ScenarioConfig scenario = tiny_scenario();
  const std::string dir = tmp.sub("run");
  train(scenario, tiny_train(1000), dir, false);
  const std::string csv = read_file(dir + "/train.csv"), weights = read_file(dir + "/policy.pt");

  auto refused = [&](const std::function<void()>& resume, const std::string& names) {
    try {
      resume();
      ADD_FAILURE() << "resumed with " << names;
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
    }
    EXPECT_EQ(read_file(dir + "/train.csv"), csv);
    EXPECT_EQ(read_file(dir + "/policy.pt"), weights);
  };
  refused(
      [&] {
        Trainer other(scenario, tiny_train(2000), Side{}, dir, 8, nullptr);
        other.run(true, nullptr);
      },
      "seed = 7");
  ScenarioConfig more_devices = scenario;
  more_devices.iot_count += 1;
  refused([&] { train(more_devices, tiny_train(2000), dir, true); }, "iot.count");
  TrainConfig other_lr = tiny_train(2000);
  other_lr.d3qn.learning_rate *= 2;
  refused([&] { train(scenario, other_lr, dir, true); }, "learning_rate");

  const size_t lines_before = line_count(dir + "/train.csv");
  TrainConfig larger = tiny_train(2000);
  larger.threads = 2;
  EXPECT_NO_THROW(train(scenario, larger, dir, true));
  EXPECT_GT(line_count(dir + "/train.csv"), lines_before);
}

TEST(Trainer, ResumeConfigMismatchNamesTheFirstDifference) {
  const std::string a =
      "[iot]\ncount = 20\n\n[train]\ntotal_steps = 100\nthreads = 1\nworlds = 4\n\nseed = 3\n";
  EXPECT_FALSE(resume_config_mismatch(a, a));
  const std::string budget =
      "[iot]\ncount = 20\n\n[train]\ntotal_steps = 900\nthreads = 2\nworlds = 4\n\nseed = 3\n";
  EXPECT_FALSE(resume_config_mismatch(a, budget));
  const std::string worlds =
      "[iot]\ncount = 20\n\n[train]\ntotal_steps = 100\nthreads = 1\nworlds = 8\n\nseed = 3\n";
  EXPECT_EQ(resume_config_mismatch(a, worlds).value_or(""),
            "started with 'train.worlds = 4', resumed with 'train.worlds = 8'");
  // total_steps outside [train] is not the training budget.
  const std::string other =
      "[iot]\ntotal_steps = 1\ncount = 20\n\n[train]\ntotal_steps = 100\nthreads = 1\nworlds = "
      "4\n\nseed = 3\n";
  EXPECT_TRUE(resume_config_mismatch(a, other).has_value());
  EXPECT_TRUE(resume_config_mismatch(a, a + "extra = 1\n").has_value());
  // A run whose config.ini has numbers in the older 17-digit form is the same run.
  EXPECT_FALSE(resume_config_mismatch("[d3qn]\nepsilon_end = 0.050000000000000003\n\nseed = 3\n",
                                      "[d3qn]\nepsilon_end = 0.05\n\nseed = 3\n"));
  EXPECT_TRUE(resume_config_mismatch("[d3qn]\nepsilon_end = 0.050000000000000003\n\nseed = 3\n",
                                     "[d3qn]\nepsilon_end = 0.06\n\nseed = 3\n"));
  // A run started before a key existed: the key at its default is no difference; at another
  // value it is, and a key the started run had may not disappear either.
  const std::string newer =
      "[iot]\ncount = 20\n\n[train]\ntotal_steps = 100\nthreads = 1\nworlds = 4\n\n[d3qn]\n"
      "expert_weight = 0\n\nseed = 3\n";
  const std::string defaults = "[d3qn]\nexpert_weight = 0\n";
  EXPECT_FALSE(resume_config_mismatch(a, newer, defaults));
  EXPECT_TRUE(resume_config_mismatch(a, newer).has_value());
  std::string changed = newer;
  changed.replace(changed.find("expert_weight = 0"), 17, "expert_weight = 1");
  EXPECT_EQ(resume_config_mismatch(a, changed, defaults).value_or(""),
            "started with '(nothing)', resumed with 'd3qn.expert_weight = 1'");
  EXPECT_TRUE(resume_config_mismatch(newer, a, defaults).has_value());
  // The seed is compared wherever it is: config.ini puts it first now, after
  // the sections before.
  const std::string seed_first =
      "seed = 3\n\n[iot]\ncount = 20\n\n[train]\ntotal_steps = 100\nthreads = 1\nworlds = 4\n";
  EXPECT_FALSE(resume_config_mismatch(a, seed_first));
  std::string other_seed = seed_first;
  other_seed.replace(0, 8, "seed = 4");
  EXPECT_EQ(resume_config_mismatch(a, other_seed).value_or(""),
            "started with 'seed = 3', resumed with 'seed = 4'");
}

// A "kill" (an exception out of the progress callback) in the middle of a segment, with
// records written after the last checkpoint, as a kill between the two writes leaves them.
TEST(Trainer, RunKilledInsideASegmentResumesToTheUninterruptedResult) {
  TempDir tmp;
  const ScenarioConfig scenario = tiny_scenario();
  const std::string killed = tmp.sub("killed"), whole = tmp.sub("whole");
  struct Kill {};
  EXPECT_THROW(train(scenario, tiny_train(3000), killed, false, nullptr,
                     [](const TrainProgress& p) {
                       if (p.steps >= 1700) throw Kill{};
                     }),
               Kill);
  ASSERT_TRUE(fs::exists(killed + "/resume.bin"));
  append_line_durable(killed + "/train.csv", "999,1600,0,0,0,0,0,0,0");  // a stray record
  write_file_atomic(killed + "/eval.csv", read_file(killed + "/eval.csv") + "1600,1,0,0,0,0");

  // Without --resume the directory is refused and left alone.
  const std::string train_csv = read_file(killed + "/train.csv");
  EXPECT_THROW(train(scenario, tiny_train(3000), killed, false), FileError);
  EXPECT_EQ(read_file(killed + "/train.csv"), train_csv);

  train(scenario, tiny_train(3000), killed, true);
  train(scenario, tiny_train(3000), whole, false);
  expect_same_run(killed, whole);
}

// Determinism: two fresh runs of the same seed with one thread give identical checkpoint
// bytes, train.csv and eval.csv (without its wall-time column), with real evaluations.
TEST(Trainer, TwoRunsOfTheSameSeedWithOneThreadAreIdentical) {
  TempDir tmp;
  const ScenarioConfig scenario = tiny_scenario();
  TrainConfig config = tiny_train(1500);
  config.threads = 1;
  config.eval_episodes = 3;
  auto evaluator = [&](Policy& greedy) {
    EvalOptions eval;
    eval.episodes = 3;
    eval.seed = 99;
    MetricSummary m =
        summarize(metrics_of(evaluate(scenario, Side::single(&greedy), Side{}, eval)));
    return nlohmann::json{
        {"sr", m.sr}, {"dr", m.dr}, {"cr", m.cr}, {"apl", m.apl}, {"score", m.score}};
  };
  train(scenario, config, tmp.sub("a"), false, evaluator);
  train(scenario, config, tmp.sub("b"), false, evaluator);
  expect_same_run(tmp.sub("a"), tmp.sub("b"));
  EXPECT_EQ(read_file(tmp.sub("a") + "/config.ini"), read_file(tmp.sub("b") + "/config.ini"));
  // And a different seed does give a different run (the comparison can fail).
  Trainer other(scenario, config, Side{}, tmp.sub("c"), 8, evaluator);
  other.run(false, nullptr);
  EXPECT_FALSE(read_file(tmp.sub("a") + "/policy.pt") == read_file(tmp.sub("c") + "/policy.pt"));
}

// Divergence: an absurd learning rate makes the loss non-finite a few updates after updates
// start (step 300, after the first checkpoint at 250). Training stops with a message that
// says so, and the checkpoint on disk is the last good one: written at step 250, finite,
// loadable, and its resume file still matches the logs.
TEST(Trainer, NonFiniteLossStopsTrainingAndKeepsTheLastGoodCheckpoint) {
  TempDir tmp;
  const ScenarioConfig scenario = tiny_scenario();
  TrainConfig config = tiny_train(2000);
  test::set_keys(train_keys(), config,
                 "train.checkpoint_every=250 train.eval_every=250 d3qn.learning_starts=300 "
                 "d3qn.learning_rate=1e30");
  ASSERT_FALSE(validate(config).has_value());
  const std::string dir = tmp.sub("run");
  std::string message;
  try {
    train(scenario, config, dir, false);
    ADD_FAILURE() << "training with learning rate 1e30 did not stop";
  } catch (const FileError& e) {
    ADD_FAILURE() << "unexpected FileError: " << e.what();
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("non-finite"), std::string::npos) << message;
  EXPECT_NE(message.find("last good checkpoint"), std::string::npos) << message;

  nlohmann::json sidecar = nlohmann::json::parse(read_file(dir + "/policy.json"));
  EXPECT_EQ(sidecar.at("env_steps").get<long long>(), 252) << "not the step-250 checkpoint";
  EXPECT_EQ(sidecar.at("updates").get<long long>(), 0);
  std::unique_ptr<Policy> policy = load_policy(dir, Role::kCollector, scenario, 1);
  auto* net = dynamic_cast<D3QNPolicy*>(policy.get());
  ASSERT_NE(net, nullptr);
  std::vector<float> obs(net->obs_dim(), 0.5f), q(net->num_actions());
  net->q_values(obs.data(), 1, q.data());
  for (float v : q) EXPECT_TRUE(std::isfinite(v));
  // The resume file loads, and train.csv holds exactly the records it counts (the
  // episodes of the failed segment were never written).
  Trainer again(scenario, config, Side{}, dir, 7, nullptr);
  nlohmann::json state = again.learner().load_resume(dir + "/resume.bin");
  EXPECT_EQ(again.learner().env_steps(), 252);
  EXPECT_EQ(static_cast<long long>(line_count(dir + "/train.csv")) - 1,
            state.at("train_csv_lines").get<long long>());
}

// The tiny task: one device, no traffic, 300 m x 300 m, 120 s; greedy scores 1.0 here and
// random 0 (it leaves the area). Measured on the 2-core machine under load: 30000 steps take
// 8-12 s, and with training seeds 1..8 this test's score was 0.82..1.0 (SR the same). The
// training time is printed, not bounded: a bound fails on a busy machine, and the training's
// speed is measured by `uavarena bench` (end-to-end learner steps/s, players/bench_players.h).
TEST(Trainer, D3QNBeatsRandomOnATinyTask) {
  TempDir tmp;
  ScenarioConfig scenario = *scenario_preset("single");
  test::set_keys(scenario_keys(), scenario,
                 "iot.count=1 traffic.count=0 world.size_m=300 world.deadline_s=120 "
                 "world.departure_size_m=50 world.landing_size_m=50");
  ASSERT_FALSE(validate(scenario).has_value()) << *validate(scenario);

  // One segment (checkpoint_every = total_steps): no checkpoint cost mid-run.
  TrainConfig config;
  test::set_keys(train_keys(), config,
                 "train.total_steps=30000 train.checkpoint_every=30000 train.eval_every=30000 "
                 "train.worlds=16 train.hidden=64,64 d3qn.learning_starts=1000 "
                 "d3qn.replay_capacity=30000 d3qn.n_step=3 d3qn.target_update_interval=250");
  ASSERT_FALSE(validate(config).has_value()) << *validate(config);

  auto start = std::chrono::steady_clock::now();
  Trainer trainer(scenario, config, Side{}, tmp.path, 1, nullptr);
  trainer.run(false, nullptr);
  double train_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  EvalOptions eval;
  eval.episodes = 50;
  eval.seed = 4242;  // held out: training uses derive_seed(1, segment)
  std::unique_ptr<Policy> learned = load_policy(tmp.path, Role::kCollector, scenario, 3);
  ObservationLayout layout(Role::kCollector, collector_spec(scenario));
  std::unique_ptr<Policy> random =
      make_scripted_policy("random", Role::kCollector, scenario, layout, 3);
  MetricSummary mine =
      summarize(metrics_of(evaluate(scenario, Side::single(learned.get()), Side{}, eval)));
  MetricSummary baseline =
      summarize(metrics_of(evaluate(scenario, Side::single(random.get()), Side{}, eval)));
  std::cout << "D3QN score " << mine.score << " SR " << mine.sr << " [" << mine.score_ci.lo << ", "
            << mine.score_ci.hi << "], random " << baseline.score << ", trained in " << train_s
            << " s\n";
  ASSERT_EQ(mine.episodes, 50);
  ASSERT_EQ(baseline.episodes, 50);
  EXPECT_GE(mine.sr, 0.5) << "D3QN succeeded in " << mine.successes << "/50 episodes";
  EXPECT_GT(mine.score, baseline.score + 0.4)
      << "D3QN score " << mine.score << " vs random " << baseline.score;
  // Intervals apart, not just means.
  EXPECT_GT(mine.score_ci.lo, baseline.score_ci.hi);
}

TEST(Trainer, SidecarNamesTheLayoutAndLoadPolicyChecksIt) {
  TempDir tmp;
  ScenarioConfig scenario = tiny_scenario();
  scenario.obs_max_devices = 5;
  ASSERT_FALSE(validate(scenario).has_value());
  TrainConfig config = tiny_train(200);
  config.checkpoint_every = 200;
  config.eval_every = 200;
  config.d3qn.learning_starts = 50;
  train(scenario, config, tmp.path, false);

  // The sidecar names the layout: the spec, the blocks, the size the network reads.
  nlohmann::json sidecar = nlohmann::json::parse(read_file(tmp.path + "/policy.json"));
  EXPECT_EQ(sidecar.at("role"), "collector");
  const ObservationLayout layout(Role::kCollector, collector_spec(scenario));
  EXPECT_EQ(sidecar.at("observation_size").get<int>(), layout.size());
  EXPECT_EQ(sidecar.at("obs_dim").get<int>(), layout.size());
  EXPECT_EQ(sidecar.at("observation_spec").at("max_devices").get<int>(), 5);
  EXPECT_TRUE(spec_from_sidecar(sidecar, "x") == collector_spec(scenario));
  // The device order is recorded; a sidecar without it (made before obs.device_order
  // existed) reads as nearest-first, and an unknown order is refused.
  EXPECT_EQ(sidecar.at("observation_spec").at("device_order"), "active_first");
  nlohmann::json old_sidecar = sidecar;
  old_sidecar["observation_spec"].erase("device_order");
  old_sidecar["observation_spec"].erase("boundary_in_obstacles");
  EXPECT_FALSE(spec_from_sidecar(old_sidecar, "x").active_devices_first);
  EXPECT_FALSE(spec_from_sidecar(old_sidecar, "x").boundary_in_obstacles);
  EXPECT_TRUE(sidecar.at("observation_spec").at("boundary_in_obstacles").get<bool>());
  old_sidecar["observation_spec"]["device_order"] = "farthest";
  EXPECT_THROW(spec_from_sidecar(old_sidecar, "x"), FileError);
  // The flags' horizon: recorded, absent in older sidecars (one step), never negative.
  ScenarioConfig lookahead = *scenario_preset("jammer");
  lookahead.obs_jammer_action_mask_horizon_s = 3;
  nlohmann::json jam_sidecar = checkpoint_sidecar(Role::kJammer, jammer_spec(lookahead), lookahead);
  EXPECT_EQ(jam_sidecar.at("observation_spec").at("mask_horizon_s").get<double>(), 3.0);
  EXPECT_TRUE(spec_from_sidecar(jam_sidecar, "x") == jammer_spec(lookahead));
  jam_sidecar["observation_spec"].erase("mask_horizon_s");
  EXPECT_EQ(spec_from_sidecar(jam_sidecar, "x").mask_horizon_s, 0.0);
  jam_sidecar["observation_spec"]["mask_horizon_s"] = -2;
  EXPECT_THROW(spec_from_sidecar(jam_sidecar, "x"), FileError);
  bool found_devices = false;
  for (const auto& block : sidecar.at("observation_blocks"))
    if (block.at("name") == "devices") {
      found_devices = true;
      EXPECT_EQ(block.at("count").get<int>(), 5);
    }
  EXPECT_TRUE(found_devices) << sidecar.at("observation_blocks").dump();

  // Elsewhere (40 device slots) it still loads with its own layout while the devices fit...
  ScenarioConfig other = tiny_scenario();
  other.iot_count = 5;
  ASSERT_EQ(other.obs_max_devices, 40);
  std::unique_ptr<Policy> ok = load_policy(tmp.path, Role::kCollector, other, 1);
  ASSERT_TRUE(ok->observation_spec().has_value());
  EXPECT_EQ(ok->observation_spec()->max_devices, 5);
  EvalOptions eval;
  eval.episodes = 2;
  EXPECT_EQ(evaluate(other, Side::single(ok.get()), Side{}, eval).size(), 2u);

  // ... but not with more devices than it observes, nor as the other role.
  auto expect_file_error = [&](const ScenarioConfig& where, Role role, const std::string& problem) {
    try {
      load_policy(tmp.path, role, where, 1);
      ADD_FAILURE() << "load_policy accepted the checkpoint (expected: " << problem << ")";
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(tmp.path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
    }
  };
  other.iot_count = 6;
  ASSERT_FALSE(validate(other).has_value());
  expect_file_error(other, Role::kCollector, "iot.count");
  expect_file_error(tiny_scenario(), Role::kJammer, "jammer");
  ScenarioConfig jam = *scenario_preset("jammer");
  expect_file_error(jam, Role::kJammer, "jammer");
  // Path given as the weights file: named the same way.
  try {
    load_policy(tmp.path + "/policy.pt", Role::kJammer, jam, 1);
    ADD_FAILURE() << "accepted as a jammer";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find(tmp.path + "/policy.pt"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace uavarena

namespace uavarena {
namespace {

// The rollout planner as a DAgger teacher (train.demo_policy=rollout, labels taken when the
// rows are collected): a resumed distillation equals the uninterrupted one, the labels cost
// time, and a setting that would ask it for labels without its worlds is refused naming
// train.demo_policy.
TEST(Trainer, ResumeWithTheRolloutPlannerAsTeacherEqualsTheUninterruptedRun) {
  TempDir tmp;
  const ScenarioConfig scenario = test::tiny_jammer_scenario();
  RolloutPlannerSettings planner;
  planner.collector = {"greedy", "chase", 2, 10, 2, 10, 1};
  set_rollout_planner_settings(planner);
  auto distilling = [](long long steps, const std::string& labels) {
    TrainConfig t = imitating_greedy(steps, labels);
    t.demo_policy = "rollout";
    t.d3qn.td_weight = 0;
    return t;
  };
  const std::string split = tmp.sub("split"), whole = tmp.sub("whole");
  train(scenario, distilling(1000, "collected"), split, false);
  train(scenario, distilling(2000, "collected"), split, true);
  train(scenario, distilling(2000, "collected"), whole, false);
  expect_same_run(split, whole);
  const nlohmann::json summary = nlohmann::json::parse(read_file(whole + "/summary.json"));
  EXPECT_GT(summary.at("time_breakdown_s").at("expert_labels").get<double>(), 0.0);
  try {
    train(scenario, distilling(1000, "sampled"), tmp.sub("sampled"), false);
    ADD_FAILURE() << "a planner teacher without its worlds was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("train.demo_policy"), std::string::npos) << e.what();
  }
  set_rollout_planner_settings(RolloutPlannerSettings{});
}

// train.planner_labels = departures labels only the decisions where the planner plays another
// move than its base's. With a planner that never departs (min_gain 1) and the imitation loss
// alone (no TD), no row has a label: the imitation weight cannot matter, and two runs that
// differ in it alone end with the same weights. Labelling every decision (the base's move
// included) makes the weight matter.
TEST(Trainer, PlannerLabelsAtDeparturesOnlyLeaveTheRestUnlabelled) {
  TempDir tmp;
  const ScenarioConfig scenario = test::tiny_jammer_scenario();
  RolloutPlannerSettings planner;
  planner.collector = {"greedy", "chase", 2, 10, 2, 10, 1, /*min_gain=*/1.0};
  set_rollout_planner_settings(planner);
  auto distilling = [](const std::string& which, double expert_weight) {
    TrainConfig t = imitating_greedy(1000, "collected");
    t.demo_policy = "rollout";
    t.planner_labels = which;
    t.d3qn.expert_weight = expert_weight;
    t.d3qn.td_weight = 0;
    return t;
  };
  auto weights = [&](const std::string& which, double expert_weight) {
    const std::string dir = tmp.sub(which + std::to_string(expert_weight));
    train(scenario, distilling(which, expert_weight), dir, false);
    return read_file(dir + "/policy.pt");
  };
  EXPECT_TRUE(weights("departures", 1.0) == weights("departures", 2.0))
      << "a decision where the planner kept its base's move was labelled";
  EXPECT_FALSE(weights("decisions", 1.0) == weights("decisions", 2.0))
      << "labelling every decision: the imitation weight made no difference";
  TrainConfig bad = distilling("sometimes", 1.0);
  expect_refused(bad, "train.planner_labels");
  set_rollout_planner_settings(RolloutPlannerSettings{});
}

}  // namespace
}  // namespace uavarena

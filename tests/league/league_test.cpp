// The league end to end on a tiny world: only new cells are evaluated, a league killed at
// any phase (or mid-training) and resumed ends with the same manifest, bit for bit, as an
// uninterrupted one, and a corrupt or edited manifest is refused with a message naming it.
#include "league/league.h"
#include "tests/support/tiny_configs.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>

#include "core/atomic_file.h"
#include "tests/support/temp_dir.h"

namespace uavarena {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

struct Killed {};  // not a std::exception: nothing in the league may swallow it

LeagueSettings tiny_settings() {
  return test::tiny_league("uniform", "400", 7);
}

using test_support::fresh_process_path;

std::string cell_key(const LeagueEvent& e) {
  return std::to_string(e.row) + "," + std::to_string(e.col);
}

// The uninterrupted league, run once for the whole file.
class LeagueTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    baseline_dir_ = fresh_process_path("baseline");
    LeagueHooks hooks;
    hooks.on_phase = [](const LeagueEvent& e) {
      ++phases_;
      if (e.kind == LeagueEvent::Kind::kCellDone)
        cells_by_generation_[e.generation].push_back(cell_key(e));
    };
    state_ =
        std::make_unique<LeagueState>(run_league(tiny_settings(), baseline_dir_, false, hooks));
    manifest_ = read_file(baseline_dir_ + "/manifest.json");
  }
  static void TearDownTestSuite() { state_.reset(); }

  // Copies the finished baseline league (to corrupt it).
  static std::string copy_baseline(const std::string& name) {
    return test_support::fresh_copy(baseline_dir_, name);
  }

  static std::string baseline_dir_;
  static std::string manifest_;
  static std::unique_ptr<LeagueState> state_;
  static int phases_;
  static std::map<int, std::vector<std::string>> cells_by_generation_;
};
std::string LeagueTest::baseline_dir_;
std::string LeagueTest::manifest_;
std::unique_ptr<LeagueState> LeagueTest::state_;
int LeagueTest::phases_ = 0;
std::map<int, std::vector<std::string>> LeagueTest::cells_by_generation_;

TEST_F(LeagueTest, RunsEndToEndAndEvaluatesOnlyNewCells) {
  const LeagueState& s = *state_;
  ASSERT_TRUE(s.complete());
  ASSERT_EQ(s.collectors.size(), 3u);
  ASSERT_EQ(s.jammers.size(), 3u);
  EXPECT_EQ(s.collectors[0].scripted, "greedy");
  EXPECT_EQ(s.jammers[0].scripted, "chase");
  for (int g = 1; g <= 2; ++g) {
    EXPECT_EQ(s.collectors[g].checkpoint, "policies/c" + std::to_string(g) + ".pt");
    EXPECT_EQ(s.collectors[g].budget_steps, 1000);
    EXPECT_TRUE(fs::exists(baseline_dir_ + "/policies/j" + std::to_string(g) + ".json"));
  }
  // The parent is the strongest checkpoint of the role that fits: generation 1 has none (the
  // scripted members cannot start a network), generation 2 has one, the member of
  // generation 1.
  EXPECT_EQ(s.collectors[1].parent, "");
  EXPECT_FALSE(s.collectors[1].warm_started);
  EXPECT_EQ(s.collectors[2].parent, "c1");
  EXPECT_TRUE(s.collectors[2].warm_started);
  EXPECT_EQ(s.jammers[2].parent, "j1");
  EXPECT_TRUE(s.jammers[2].warm_started);
  // The teacher (league.<role>_teacher = auto) is the strongest member against the
  // opponents' meta-strategy by the payoff matrix: generation 1 has only the scripted one.
  EXPECT_EQ(s.collectors[1].teacher, "c0");
  EXPECT_EQ(s.jammers[1].teacher, "j0");
  {
    const std::vector<std::vector<double>> a = s.mean_matrix();
    const std::vector<double>& jw = s.generations[1].jammers;  // uniform over j0, j1
    auto vs = [&](int i) { return jw[0] * a[i][0] + jw[1] * a[i][1]; };
    EXPECT_EQ(s.collectors[2].teacher, vs(1) >= vs(0) - 1e-12 ? "c1" : "c0");
  }
  // Generation g evaluates exactly its new row and column: 2g + 1 cells, in this order.
  std::map<int, std::vector<std::string>> want = {
      {0, {"0,0"}}, {1, {"1,0", "1,1", "0,1"}}, {2, {"2,0", "2,1", "2,2", "0,2", "1,2"}}};
  EXPECT_EQ(cells_by_generation_, want);
  EXPECT_EQ(phases_, 4 + 6 + 8);  // members, cells, commit per generation
  for (size_t i = 0; i < 3; ++i)
    for (size_t j = 0; j < 3; ++j) {
      EXPECT_EQ(s.payoff[i][j].generation, static_cast<int>(std::max(i, j)));
      EXPECT_GE(s.payoff[i][j].mean, 0.0);
      EXPECT_LE(s.payoff[i][j].mean, 1.0);
      EXPECT_GE(s.payoff[i][j].se, 0.0);
    }
  ASSERT_EQ(s.generations.size(), 3u);
  for (const GenerationRecord& r : s.generations) {
    EXPECT_EQ(r.collectors.size(), static_cast<size_t>(r.generation + 1));
    EXPECT_EQ(r.jammers.size(), static_cast<size_t>(r.generation + 1));
  }
  const GenerationRecord& last = s.generations.back();
  EXPECT_NEAR(nash_conv(s.mean_matrix(), last.nash.row, last.nash.col), 0.0, 1e-9);
  EXPECT_NEAR(last.nash_conv, nash_conv(s.mean_matrix(), last.collectors, last.jammers), 1e-12);
  for (const char* f : {"/payoff.csv", "/meta/gen_000.json", "/meta/gen_002.json", "/league.log"})
    EXPECT_TRUE(fs::exists(baseline_dir_ + f)) << f;
  std::string csv = read_file(baseline_dir_ + "/payoff.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "collector,j0,j1,j2,se:j0,se:j1,se:j2");
  // No resume files are kept once a member is frozen.
  EXPECT_FALSE(fs::exists(baseline_dir_ + "/policies/c1.run/resume.bin"));
  // The manifest reads back to the same state.
  EXPECT_EQ(to_json(load_league(baseline_dir_)).dump(1) + "\n", manifest_);
}

TEST_F(LeagueTest, SettingsRoundTripThroughIni) {
  LeagueSettings s = tiny_settings();
  EXPECT_EQ(to_ini(settings_from_ini(to_ini(s), "test")), to_ini(s));
  EXPECT_THROW(settings_from_ini("[league]\nno_such_key = 1\n", "test"), FileError);
}

// Kills the league after the phases listed (counted from the start of each process), resumes
// each time, and compares the final manifest with the uninterrupted run's.
TEST_F(LeagueTest, KillAndResumeAtPhasesGivesTheSameManifest) {
  const std::string dir = fresh_process_path("kill_phases");
  std::multiset<std::string> cells;                // every cell evaluation over all processes
  const std::vector<int> kills = {1, 3, 4, 2, 5};  // phase 1, 4, 8, 10, 15 of 18 overall
  bool resume = false;
  for (size_t attempt = 0; attempt <= kills.size(); ++attempt) {
    int phases = 0;
    LeagueHooks hooks;
    hooks.on_phase = [&](const LeagueEvent& e) {
      if (e.kind == LeagueEvent::Kind::kCellDone) cells.insert(cell_key(e));
      if (attempt < kills.size() && ++phases == kills[attempt]) throw Killed{};
    };
    if (attempt < kills.size()) {
      EXPECT_THROW(run_league(tiny_settings(), dir, resume, hooks), Killed) << attempt;
    } else {
      run_league(tiny_settings(), dir, resume, hooks);
    }
    resume = true;
  }
  EXPECT_EQ(read_file(dir + "/manifest.json"), manifest_);
  EXPECT_EQ(cells.size(), 9u);  // each of the 3 x 3 cells once: none evaluated twice
  EXPECT_EQ(std::set<std::string>(cells.begin(), cells.end()).size(), 9u);
}

// Kills mid-training: after a Trainer checkpoint (resumes the Trainer) and before the first
// one (restarts the training).
TEST_F(LeagueTest, KillMidTrainingResumesTheTrainer) {
  const std::string dir = fresh_process_path("kill_training");
  struct Kill {
    std::string member;
    long long at_step;
  };
  const std::vector<Kill> kills = {{"c1", 700}, {"j2", 100}, {"j2", 900}};
  bool resume = false;
  for (size_t attempt = 0; attempt <= kills.size(); ++attempt) {
    LeagueHooks hooks;
    hooks.on_train_progress = [&](const std::string& id, const TrainProgress& p) {
      if (attempt < kills.size() && id == kills[attempt].member &&
          p.steps >= kills[attempt].at_step)
        throw Killed{};
    };
    if (attempt < kills.size()) {
      EXPECT_THROW(run_league(tiny_settings(), dir, resume, hooks), Killed) << attempt;
      if (kills[attempt].at_step > 400) {
        EXPECT_TRUE(fs::exists(dir + "/policies/" + kills[attempt].member + ".run/resume.bin"));
      }
    } else {
      run_league(tiny_settings(), dir, resume, hooks);
    }
    resume = true;
  }
  EXPECT_EQ(read_file(dir + "/manifest.json"), manifest_);
}

TEST_F(LeagueTest, RefusesToOverwriteAndChecksSettingsOnResume) {
  const std::string dir = copy_baseline("refuse");
  try {
    run_league(tiny_settings(), dir, false);
    FAIL() << "overwrote a league";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("manifest.json"), std::string::npos) << e.what();
  }
  LeagueSettings changed = tiny_settings();
  changed.league.eval_episodes = 7;
  try {
    run_league(changed, dir, true);
    FAIL() << "resumed with other settings";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("league.eval_episodes"), std::string::npos) << e.what();
  }
  // A finished league resumed with the same settings does nothing and changes nothing.
  int phases = 0;
  LeagueHooks hooks;
  hooks.on_phase = [&](const LeagueEvent&) { ++phases; };
  run_league(tiny_settings(), dir, true, hooks);
  EXPECT_EQ(phases, 0);
  EXPECT_EQ(read_file(dir + "/manifest.json"), manifest_);
}

TEST_F(LeagueTest, InitialCollectorFromACheckpointIsCopiedIntoTheLeague) {
  const std::string dir = fresh_process_path("initial_checkpoint");
  LeagueSettings s = tiny_settings();
  s.league.generations = 0;
  s.league.initial_collector = baseline_dir_ + "/policies/c2.pt";
  LeagueState state = run_league(s, dir, false);
  ASSERT_EQ(state.collectors.size(), 1u);
  EXPECT_EQ(state.collectors[0].checkpoint, "policies/c0.pt");
  EXPECT_EQ(state.collectors[0].source, s.league.initial_collector);
  EXPECT_EQ(read_file(dir + "/policies/c0.pt"), read_file(baseline_dir_ + "/policies/c2.pt"));
  // The same checkpoint scores the same against the same jammer: common random numbers.
  EXPECT_EQ(state.payoff[0][0].mean, state_->payoff[2][0].mean);
  // Extending the finished league by a generation on resume.
  s.league.generations = 1;
  state = run_league(s, dir, true);
  EXPECT_TRUE(state.complete());
  EXPECT_EQ(state.collectors.size(), 2u);
  EXPECT_TRUE(state.collectors[1].warm_started);  // from c0, a checkpoint
  EXPECT_EQ(load_league(dir).payoff.size(), 2u);
}

TEST_F(LeagueTest, ACollectorOfANarrowerLayoutIsWarmStartedAcrossLayouts) {
  const std::string dir = fresh_process_path("narrower_parent");
  LeagueSettings s = tiny_settings();
  s.league.generations = 1;
  s.league.initial_collector = baseline_dir_ + "/policies/c2.pt";
  // The league's collectors see two more jammer positions than c2 was trained with.
  s.scenario.obs_jammer_history = tiny_settings().scenario.obs_jammer_history + 2;
  LeagueState state = run_league(s, dir, false);
  ASSERT_EQ(state.collectors.size(), 2u);
  EXPECT_TRUE(state.collectors[1].warm_started);  // mapped from c0 (D3QNLearner::load_mapped)
  EXPECT_EQ(state.collectors[1].parent, "c0");
  // ... and taught by it, reading the learner's observations projected onto its layout.
  EXPECT_EQ(state.collectors[1].teacher, "c0");
  // A wider parent cannot be mapped onto a narrower layout: that start is from scratch.
  const std::string narrow = fresh_process_path("wider_parent");
  LeagueSettings n = tiny_settings();
  n.league.generations = 1;
  n.league.initial_collector = dir + "/policies/c1.pt";
  LeagueState from_wide = run_league(n, narrow, false);
  EXPECT_FALSE(from_wide.collectors[1].warm_started);
  EXPECT_EQ(from_wide.collectors[1].teacher, "");  // nor can it teach
}

// Several generation-0 members per role (scripted baselines beside a checkpoint): ids c0, c0b,
// ..., every pair of them evaluated in generation 0, then one new row and column per
// generation; a kill during generation 0 resumes to the same manifest.
TEST_F(LeagueTest, GenerationZeroHoldsSeveralMembersPerRole) {
  LeagueSettings s = tiny_settings();
  s.league.generations = 1;
  s.league.initial_collector = "greedy," + baseline_dir_ + "/policies/c2.pt";
  s.league.initial_jammer = "chase,guard,hover";
  std::vector<std::string> cells;
  LeagueHooks hooks;
  hooks.on_phase = [&](const LeagueEvent& e) {
    if (e.kind == LeagueEvent::Kind::kCellDone) cells.push_back(cell_key(e));
  };
  const std::string dir = fresh_process_path("several_initial");
  LeagueState state = run_league(s, dir, false, hooks);
  ASSERT_EQ(state.collectors.size(), 3u);
  ASSERT_EQ(state.jammers.size(), 4u);
  EXPECT_EQ(state.collectors[1].id, "c0b");
  EXPECT_EQ(state.collectors[1].checkpoint, "policies/c0b.pt");
  EXPECT_EQ(state.jammers[2].id, "j0c");
  EXPECT_EQ(state.jammers[2].scripted, "hover");
  EXPECT_EQ(state.collectors[2].id, "c1");
  EXPECT_EQ(state.jammers[3].id, "j1");
  const std::vector<std::string> want = {"0,0", "0,1", "0,2", "1,0", "1,1", "1,2",   // gen 0
                                         "2,0", "2,1", "2,2", "2,3", "0,3", "1,3"};  // gen 1
  EXPECT_EQ(cells, want);
  // The collector's parent is the only checkpoint, c0b; hovering is the jammers' weakest.
  EXPECT_EQ(state.collectors[2].parent, "c0b");
  EXPECT_TRUE(state.collectors[2].warm_started);
  ASSERT_EQ(state.generations.size(), 2u);
  EXPECT_EQ(state.generations[0].collectors.size(), 2u);
  EXPECT_EQ(state.generations[0].jammers.size(), 3u);
  EXPECT_EQ(state.generations[1].jammers.size(), 4u);
  for (size_t i = 0; i < 3; ++i)
    for (size_t j = 0; j < 4; ++j)
      EXPECT_EQ(state.payoff[i][j].generation, i == 2 || j == 3 ? 1 : 0);
  const std::string manifest = read_file(dir + "/manifest.json");
  EXPECT_EQ(to_json(load_league(dir)).dump(1) + "\n", manifest);
  // Killed after the second member of generation 0 and after its third cell.
  const std::string killed = fresh_process_path("several_initial_killed");
  bool resume = false;
  for (int kill : {2, 7, 0}) {
    int phases = 0;
    LeagueHooks k;
    k.on_phase = [&](const LeagueEvent&) {
      if (kill > 0 && ++phases == kill) throw Killed{};
    };
    if (kill > 0) {
      EXPECT_THROW(run_league(s, killed, resume, k), Killed);
    } else {
      run_league(s, killed, resume, k);
    }
    resume = true;
  }
  EXPECT_EQ(read_file(killed + "/manifest.json"), manifest);
}

TEST_F(LeagueTest, RoleSettingsReachEachTraining) {
  LeagueSettings s = tiny_settings();
  s.league.generations = 1;
  s.league.collector.teacher = "none";
  s.league.jammer.teacher = "guard";
  s.league.jammer.epsilon_start = 0.7;
  s.league.jammer.warm_start = "scratch";
  const std::string dir = fresh_process_path("role_settings");
  LeagueState state = run_league(s, dir, false);
  EXPECT_EQ(state.collectors[1].teacher, "");
  EXPECT_EQ(state.jammers[1].teacher, "guard");
  // Each training's config.ini holds its role's settings.
  const std::string c = read_file(dir + "/policies/c1.run/config.ini"),
                    j = read_file(dir + "/policies/j1.run/config.ini");
  EXPECT_NE(c.find("demo_policy = \n"), std::string::npos) << c;
  EXPECT_NE(c.find("expert_weight = 0\n"), std::string::npos) << c;
  EXPECT_NE(c.find("epsilon_start = 0.1\n"), std::string::npos) << c;
  EXPECT_NE(j.find("demo_policy = guard\n"), std::string::npos) << j;
  EXPECT_NE(j.find("epsilon_start = 0.7\n"), std::string::npos) << j;
  EXPECT_NE(j.find("expert_weight = 1\n"), std::string::npos) << j;
  // A bad role key names itself.
  LeagueSettings bad = tiny_settings();
  bad.league.jammer.warm_start = "sideways";
  auto err = validate(bad);
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("league.jammer_warm_start"), std::string::npos) << *err;
  bad = tiny_settings();
  bad.league.initial_jammer = "chase,chase";
  err = validate(bad);
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("league.initial_jammer"), std::string::npos) << *err;
}

// Each role's recipe reaches its own trainings only; exploiters train against the other
// role's newest main member and join the pool; the manifest records the recipes and a resume
// with another recipe is refused, naming the key.
TEST_F(LeagueTest, RecipesAndExploitersReachTheirTrainings) {
  LeagueSettings s = tiny_settings();
  s.league.generations = 1;
  s.league.exploiters = 1;
  s.league.collector.recipe = {{"d3qn.gamma", "0.9"}, {"reward.collision", "7"}};
  s.league.collector.none_share = 0.25;
  s.league.jammer.recipe = {{"obs.jammer_action_mask_horizon_s", "3"}};
  const std::string dir = fresh_process_path("recipes");
  LeagueState state = run_league(s, dir, false);
  ASSERT_EQ(state.collectors.size(), 3u);
  ASSERT_EQ(state.jammers.size(), 3u);
  EXPECT_EQ(state.collectors[1].id, "c1");
  EXPECT_FALSE(state.collectors[1].exploiter());
  EXPECT_EQ(state.collectors[2].id, "c1b");
  // In generation 1 no main member is newer than another: the exploiters take generation
  // 0's Nash support (one member per role in this league).
  EXPECT_EQ(state.collectors[2].exploits, std::vector<std::string>{"j0"});
  EXPECT_EQ(state.jammers[2].id, "j1b");
  EXPECT_EQ(state.jammers[2].exploits, std::vector<std::string>{"c0"});
  ASSERT_EQ(state.payoff.size(), 3u);
  for (const auto& row : state.payoff) EXPECT_EQ(row.size(), 3u);
  for (const char* id : {"c1", "c1b"}) {
    const std::string c = read_file(dir + "/policies/" + id + ".run/config.ini");
    EXPECT_NE(c.find("gamma = 0.9\n"), std::string::npos) << c;
    EXPECT_NE(c.find("collision = 7\n"), std::string::npos) << c;
    EXPECT_NE(c.find("jammer_action_mask_horizon_s = 0\n"), std::string::npos) << c;
  }
  for (const char* id : {"j1", "j1b"}) {
    const std::string j = read_file(dir + "/policies/" + id + ".run/config.ini");
    EXPECT_EQ(j.find("gamma = 0.9\n"), std::string::npos) << j;
    EXPECT_EQ(j.find("collision = 7\n"), std::string::npos) << j;
    EXPECT_NE(j.find("jammer_action_mask_horizon_s = 3\n"), std::string::npos) << j;
  }
  // The exploiter's log line names its target; the main collector's opponents hold the
  // none share.
  const std::string log = read_file(dir + "/league.log");
  EXPECT_NE(log.find("training c1b (exploiter of j0)"), std::string::npos) << log;
  EXPECT_NE(log.find("none:0.250"), std::string::npos) << log;
  // The manifest holds the recipes, and reads back to the same settings.
  const LeagueState loaded = load_league(dir);
  EXPECT_EQ(loaded.settings.league.collector.recipe, s.league.collector.recipe);
  EXPECT_EQ(loaded.settings.league.jammer.recipe, s.league.jammer.recipe);
  EXPECT_DOUBLE_EQ(loaded.settings.league.collector.none_share, 0.25);
  EXPECT_EQ(loaded.collectors[2].exploits, state.collectors[2].exploits);
  EXPECT_EQ(to_ini(loaded.settings), to_ini(s));
  // Resuming with another recipe is refused and names the key.
  LeagueSettings changed = s;
  changed.league.collector.recipe[0].second = "0.95";
  try {
    run_league(changed, dir, true);
    ADD_FAILURE() << "a changed recipe was accepted on resume";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("league.collector.d3qn.gamma"), std::string::npos)
        << e.what();
  }
  // A recipe may not set what each response sets itself, nor a world key.
  LeagueSettings bad = tiny_settings();
  bad.league.collector.recipe = {{"train.total_steps", "5"}};
  auto err = validate(bad);
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("league.collector.train.total_steps"), std::string::npos) << *err;
  bad.league.collector.recipe = {{"scenario.size_m", "5"}};
  err = validate(bad);
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("league.collector.scenario.size_m"), std::string::npos) << *err;
  bad = tiny_settings();
  bad.league.jammer.none_share = 0.1;
  err = validate(bad);
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("league.jammer_none_share"), std::string::npos) << *err;
}

// A version-1 manifest (one generation-0 member per role, progress "collector"/"jammer",
// league.warm_start) still reads, for report, exploit and impact.
TEST(LeagueManifest, ReadsVersionOne) {
  const std::string path = std::string(UAVARENA_TEST_DATA) + "/fuzz/manifest/complete.json";
  LeagueState s =
      parse_manifest(read_file(path), path, "/nowhere", [](const std::string&) { return true; });
  EXPECT_TRUE(s.complete());
  ASSERT_EQ(s.collectors.size(), 3u);
  EXPECT_EQ(s.collectors[0].id, "c0");
  EXPECT_EQ(s.settings.league.collector.warm_start, "parent");
  // Its trainings had no recipes and no episodes without a jammer.
  EXPECT_TRUE(s.settings.league.collector.recipe.empty());
  EXPECT_TRUE(s.settings.league.jammer.recipe.empty());
  EXPECT_EQ(s.settings.league.collector.none_share, 0.0);
  const std::string in_progress =
      std::string(UAVARENA_TEST_DATA) + "/fuzz/manifest/in_progress.json";
  LeagueState p = parse_manifest(read_file(in_progress), in_progress, "/nowhere",
                                 [](const std::string&) { return true; });
  ASSERT_TRUE(p.progress);
  EXPECT_EQ(p.progress->collectors.size(), 1u);
  EXPECT_EQ(p.progress->jammers.size(), 1u);
  // And a version-2 one with several generation-0 members (configs/league-full.ini's).
  const std::string v2 =
      std::string(UAVARENA_TEST_DATA) + "/fuzz/manifest/complete_v2_initial.json";
  LeagueState w =
      parse_manifest(read_file(v2), v2, "/nowhere", [](const std::string&) { return true; });
  ASSERT_EQ(w.collectors.size(), 2u);
  ASSERT_EQ(w.jammers.size(), 3u);
  EXPECT_EQ(w.collectors[1].scripted, "evade");
  EXPECT_EQ(w.jammers[2].id, "j0c");
  EXPECT_EQ(w.payoff[1].size(), 3u);
}

// Each corruption of a copy of the finished league must give a FileError naming
// manifest.json and containing `expect`.
void expect_refused(const std::string& dir, const std::string& expect) {
  try {
    load_league(dir);
    ADD_FAILURE() << "accepted a manifest that should fail with '" << expect << "'";
  } catch (const FileError& e) {
    std::string what = e.what();
    EXPECT_NE(what.find("manifest.json"), std::string::npos) << what;
    EXPECT_NE(what.find(expect), std::string::npos) << what;
  }
  // The CLI path (run_league with resume) refuses it the same way.
  EXPECT_THROW(run_league(tiny_settings(), dir, true), FileError);
}

TEST_F(LeagueTest, CorruptOrEditedManifestsAreRefused) {
  auto edit = [&](const std::string& name, const std::function<void(json&)>& change) {
    std::string dir = copy_baseline(name);
    json j = json::parse(manifest_);
    change(j);
    write_file_atomic(dir + "/manifest.json", j.dump(1));
    return dir;
  };
  {
    std::string dir = copy_baseline("truncated");
    write_file_atomic(dir + "/manifest.json", manifest_.substr(0, manifest_.size() / 2));
    expect_refused(dir, "not valid JSON");
  }
  {
    // Found by fuzz_manifest: a number beyond the range of a double made the JSON parser
    // throw out_of_range, which escaped as exit code 1 without naming the file
    // (tests/data/fuzz/manifest/crash-number-overflow.json).
    std::string dir = copy_baseline("number_overflow");
    std::string text = manifest_;
    ASSERT_NE(text.find("\"version\": 2"), std::string::npos);
    text.replace(text.find("\"version\": 2"), 12, "\"version\": 1e400");
    write_file_atomic(dir + "/manifest.json", text);
    expect_refused(dir, "not valid JSON");
  }
  expect_refused(edit("matrix_rows", [](json& j) { j["payoff"]["mean"].erase(2); }),
                 "has 2 rows but the pool has 3 collectors");
  expect_refused(edit("matrix_cols", [](json& j) { j["payoff"]["se"][1].erase(0); }),
                 "row 1 has 2 columns");
  expect_refused(edit("missing_field", [](json& j) { j.erase("pools"); }), "missing field 'pools'");
  expect_refused(
      edit("negative_generation", [](json& j) { j["pools"]["jammer"][1]["generation"] = -1; }),
      "negative generation");
  expect_refused(edit("pool_sizes", [](json& j) { j["pools"]["jammer"].erase(2); }),
                 "3 generations of collectors but 2 of jammers");
  expect_refused(edit("version", [](json& j) { j["version"] = 99; }), "version 99");
  expect_refused(edit("bad_config", [](json& j) { j["config_ini"] = "[league]\nfoo = 1\n"; }),
                 "unknown config key 'league.foo'");
  {
    std::string dir = copy_baseline("missing_checkpoint");
    fs::remove(dir + "/policies/c1.pt");
    expect_refused(dir, "c1's checkpoint file");
  }
}

}  // namespace
}  // namespace uavarena

// The best-response oracle (league/best_response.h): role-specific training configs, the
// strongest-candidate rule, warm-start compatibility and the restart of a training that never
// reached a checkpoint.
#include "league/best_response.h"
#include "tests/support/tiny_configs.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <filesystem>

#include "core/atomic_file.h"
#include "players/policy_factory.h"
#include "tests/support/temp_dir.h"

namespace uavarena {
namespace {

namespace fs = std::filesystem;

TEST(Strongest, PicksTheLargestEligibleValueAndBreaksTiesToTheNewest) {
  EXPECT_EQ(strongest({0.2, 0.5, 0.1}), 1);
  EXPECT_EQ(strongest({0.5, 0.5, 0.1}), 1);  // a tie: the later (newer) one
  EXPECT_EQ(strongest({0.2, 0.5, 0.1}, {true, false, true}), 0);
  EXPECT_EQ(strongest({0.2, 0.5}, {false, false}), -1);
  EXPECT_EQ(strongest({}), -1);
}

TEST(ResponseTrainConfig, AppliesTheRoleSettings) {
  TrainConfig base;
  ResponseTraining r = default_response_training(Role::kJammer);
  EXPECT_DOUBLE_EQ(r.epsilon_start, 0.3);
  EXPECT_DOUBLE_EQ(default_response_training(Role::kCollector).epsilon_start, 0.1);
  r.steps = 100000;
  TrainConfig t = response_train_config(base, Role::kJammer, r, "guard", "p.pt");
  EXPECT_EQ(t.role, "jammer");
  EXPECT_EQ(t.total_steps, 100000);
  EXPECT_EQ(t.init, "p.pt");
  EXPECT_EQ(t.demo_policy, "guard");
  EXPECT_EQ(t.demo_steps, 25000);  // at most a quarter of the budget
  EXPECT_DOUBLE_EQ(t.d3qn.expert_weight, 1.0);
  EXPECT_EQ(t.d3qn.expert_decay_steps, 200000);  // twice the budget: it never stops
  EXPECT_DOUBLE_EQ(t.d3qn.epsilon_start, 0.3);
  // No teacher: no demonstrations and no imitation loss.
  TrainConfig none = response_train_config(base, Role::kCollector, r, "", "");
  EXPECT_EQ(none.demo_policy, "");
  EXPECT_EQ(none.demo_steps, 0);
  EXPECT_DOUBLE_EQ(none.d3qn.expert_weight, 0.0);
  EXPECT_FALSE(validate(none));
  r.expert_decay = 1500;
  auto err = validate(r, "league.jammer_");
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("league.jammer_expert_decay"), std::string::npos) << *err;
}

class OracleTest : public ::testing::Test {
 protected:
  static std::string dir(const std::string& name) {
    std::string d = test_support::process_temp_path("oracle_test_" + name);
    fs::remove_all(d);
    return d;
  }
  ResponseJob job(const std::string& d, Role role, Policy* opponent) {
    ResponseJob j;
    j.scenario = test::tiny_jammer_scenario();
    ResponseTraining r = default_response_training(role);
    r.steps = 400;
    j.train = response_train_config(test::tiny_train("200"), role, r,
                                    role == Role::kCollector ? "greedy" : "chase", "");
    j.train.eval_every = j.train.checkpoint_every;
    j.opponents = Side::single(opponent);
    j.dir = d;
    j.seed = 5;
    return j;
  }
};

TEST_F(OracleTest, TrainsAResponseThatFitsItsRoleOnly) {
  const ScenarioConfig scenario = test::tiny_jammer_scenario();
  auto chase = load_policy("chase", Role::kJammer, scenario, 1);
  const std::string d = dir("collector");
  const TrainedResponse r = train_response(job(d, Role::kCollector, chase.get()), false);
  EXPECT_EQ(r.checkpoint, d + "/policy.pt");
  EXPECT_FALSE(r.resumed);
  EXPECT_EQ(r.summary.value("steps", 0LL), 400);
  const TrainConfig train = job(d, Role::kCollector, chase.get()).train;
  EXPECT_TRUE(warm_start_fits(r.checkpoint, Role::kCollector, scenario, train));
  EXPECT_FALSE(warm_start_fits(r.checkpoint, Role::kJammer, scenario, train));
  TrainConfig wider = train;
  wider.hidden = "32";
  EXPECT_FALSE(warm_start_fits(r.checkpoint, Role::kCollector, scenario, wider));
  // A wider observation (more jammer history) takes the narrower checkpoint, mapped.
  ScenarioConfig more = scenario;
  more.obs_jammer_history += 2;
  EXPECT_TRUE(warm_start_fits(r.checkpoint, Role::kCollector, more, train));
  ScenarioConfig less = scenario;
  less.obs_jammer_history -= 2;
  EXPECT_FALSE(warm_start_fits(r.checkpoint, Role::kCollector, less, train));
}

TEST_F(OracleTest, RestartsATrainingWithoutACheckpointAndResumesOneWithIt) {
  const ScenarioConfig scenario = test::tiny_jammer_scenario();
  auto greedy = load_policy("greedy", Role::kCollector, scenario, 1);
  const std::string d = dir("restart");
  // What a training killed before its first checkpoint leaves: logs only.
  fs::create_directories(d);
  write_file_atomic(d + "/train.csv", "steps\n");
  const TrainedResponse first = train_response(job(d, Role::kJammer, greedy.get()), true);
  EXPECT_FALSE(first.resumed);
  const std::string weights = read_file(first.checkpoint);
  // A finished training with its checkpoint, given a larger budget: continued, not redone.
  ResponseJob more = job(d, Role::kJammer, greedy.get());
  more.train.total_steps = 600;
  const TrainedResponse second = train_response(more, true);
  EXPECT_TRUE(second.resumed);
  EXPECT_EQ(second.summary.value("steps", 0LL), 600);
  // Without resume, a directory that holds a training is refused.
  EXPECT_THROW(train_response(more, false), FileError);
}

// A share of episodes without an opponent: a null member at that weight, the others scaled
// so that all sum to 1; no share leaves the side as it is.
TEST(BestResponse, NoneShareAddsANullMemberAndScalesTheOthers) {
  Side target;
  target.members = {reinterpret_cast<Policy*>(0x10), reinterpret_cast<Policy*>(0x20)};
  target.weights = {1.0, 3.0};
  const Side s = with_none_share(target, 0.2);
  ASSERT_EQ(s.members.size(), 3u);
  EXPECT_EQ(s.members[2], nullptr);
  EXPECT_DOUBLE_EQ(s.weights[0], 0.2);
  EXPECT_DOUBLE_EQ(s.weights[1], 0.6);
  EXPECT_DOUBLE_EQ(s.weights[2], 0.2);
  EXPECT_EQ(with_none_share(target, 0.0).members.size(), 2u);
  // The defaults are the best measured recipes: the collector's has the conservative term
  // and gamma 0.999 and a fifth of its episodes without a jammer; the jammer's 3 s flags.
  const ResponseTraining c = default_response_training(Role::kCollector);
  EXPECT_DOUBLE_EQ(c.none_share, 0.2);
  EXPECT_NE(std::find(c.recipe.begin(), c.recipe.end(),
                      std::pair<std::string, std::string>{"d3qn.conservative_weight", "0.1"}),
            c.recipe.end());
  const ResponseTraining j = default_response_training(Role::kJammer);
  EXPECT_NE(std::find(j.recipe.begin(), j.recipe.end(),
                      std::pair<std::string, std::string>{"obs.jammer_action_mask_horizon_s", "3"}),
            j.recipe.end());
  EXPECT_FALSE(validate(c, "league.collector_"));
  EXPECT_FALSE(validate(j, "league.jammer_"));
}

}  // namespace
}  // namespace uavarena

// D3QN learner: hand-computed checks of each piece, checkpoints and their failure modes,
// bit-exact resume, and a learning check on a tiny chain MDP.
#include "players/d3qn.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <torch/torch.h>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "arena/thread_pool.h"
#include "core/atomic_file.h"
#include "players/policy_factory.h"
#include "tests/support/d3qn_fixtures.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tiny_configs.h"

namespace uavarena {
namespace {

namespace fs = std::filesystem;

using test_support::TempDir;

using namespace d3qn_fixtures;

void set_hand_networks(D3QNLearner& learner) {
  set_linear(learner.online()->value_head(), {0}, {0});
  set_linear(learner.online()->advantage_head(), {1, 2}, {0, 0});
  set_linear(learner.target()->value_head(), {0}, {10});
  set_linear(learner.target()->advantage_head(), {3, -1}, {0, 0});
}

D3QNConfig hand_config() {
  D3QNConfig c;
  c.hidden_sizes = {};
  c.gamma = 0.9;
  c.batch_size = 1;
  c.replay_capacity = 1;
  c.learning_starts = 0;
  c.learning_rate = 0.0;  // update() computes the loss but leaves the weights alone
  c.target_update_interval = 1000000;
  return c;
}

TEST(D3QN, DoubleQTargetUsesOnlineArgmaxAndTargetValue) {
  D3QNLearner learner(1, 2, hand_config());
  set_hand_networks(learner);
  // At s' = 1: online Q = [-0.5, 0.5] picks action 1; target Q = [12, 8]. Double-Q evaluates
  // action 1 with the target net (8), not the target's own max (12).
  torch::Tensor y =
      learner.td_targets(torch::tensor({1.0f, 1.0f}), torch::tensor({1.0f, 1.0f}).reshape({2, 1}),
                         torch::tensor({0.9f, 0.0f}));
  EXPECT_NEAR(y[0].item<float>(), 1.0f + 0.9f * 8.0f, 1e-5);
  EXPECT_NEAR(y[1].item<float>(), 1.0f, 1e-6);  // bootstrap 0: reward only
  // At s' = -1: online prefers action 0, target Q = [8, 12] -> 8 again.
  y = learner.td_targets(torch::tensor({0.0f}), torch::tensor({-1.0f}).reshape({1, 1}),
                         torch::tensor({1.0f}));
  EXPECT_NEAR(y[0].item<float>(), 8.0f, 1e-5);
}

// Observation [x, legal_0, legal_1] with the flags at offset 1; the hand networks of
// set_hand_networks on x alone (zero weights on the flags).
TEST(D3QN, LegalActionFlagsRestrictArgmaxExplorationAndTheDoubleQChoice) {
  D3QNLearner learner(3, 2, hand_config(), /*legal_actions_offset=*/1);
  set_linear(learner.online()->value_head(), {0, 0, 0}, {0});
  set_linear(learner.online()->advantage_head(), {1, 0, 0, 2, 0, 0}, {0, 0});
  set_linear(learner.target()->value_head(), {0, 0, 0}, {10});
  set_linear(learner.target()->advantage_head(), {3, 0, 0, -1, 0, 0}, {0, 0});
  // x = 1: online Q = [-0.5, 0.5], so action 1 unless it is illegal.
  const std::vector<float> both{1, 1, 1}, only0{1, 1, 0}, only1{1, 0, 1};
  int32_t a = -1;
  learner.act_greedy(both.data(), 1, &a);
  EXPECT_EQ(a, 1);
  learner.act_greedy(only0.data(), 1, &a);
  EXPECT_EQ(a, 0);
  float q[2];
  learner.q_values(only0.data(), 1, q);
  EXPECT_FLOAT_EQ(q[0], -0.5f);
  EXPECT_EQ(q[1], QNetworkImpl::kIllegalQ);
  // Exploration draws among the legal actions only.
  std::vector<float> rows;
  for (int i = 0; i < 200; ++i) rows.insert(rows.end(), only0.begin(), only0.end());
  std::vector<int32_t> acted(200, -1);
  std::mt19937_64 rng(3);
  learner.act(rows.data(), 200, acted.data(), 1.0, rng);
  for (int32_t x : acted) EXPECT_EQ(x, 0);
  // Double-Q at s' = [1, 1, 0]: the online argmax among legal actions is 0 (not 1), evaluated
  // by the target (Q = [12, 8]) -> 12; without flags it would be 8.
  torch::Tensor y = learner.td_targets(torch::tensor({1.0f}), torch::tensor(only0).reshape({1, 3}),
                                       torch::tensor({0.5f}));
  EXPECT_NEAR(y[0].item<float>(), 1.0f + 0.5f * 12.0f, 1e-5);
  // The loss takes the unmasked Q of the action taken, even one the flags forbade (a
  // demonstrator's): terminal r = 1 at s = [1, 1, 0], action 1 -> q = 0.5, td = -0.5.
  learner.add(0, only0.data(), 1, 1.0f, only1.data(), true, true);
  EXPECT_NEAR(learner.update(), 0.5 * 0.25, 1e-6);
}

// The imitation loss by hand. Observation [x, legal_0, legal_1, legal_2], flags at offset 1,
// no hidden layer; online V = 0, A = [x, 2x, 3x] -> Q = [-x, 0, x]. At x = 1 the expert takes
// action 0 (Q = -1); a terminal transition with r = -1 on action 0 has TD error 0, so the
// loss is the imitation term alone: w * (max_a (Q + 0.8 [a != 0]) - Q_0).
TEST(D3QN, ImitationLossIsTheLargeMarginLossOverLegalActions) {
  D3QNConfig c = hand_config();
  c.expert_weight = 2.0;
  c.expert_margin = 0.8;
  D3QNLearner learner(4, 3, c, /*legal_actions_offset=*/1);
  set_linear(learner.online()->value_head(), {0, 0, 0, 0}, {0});
  set_linear(learner.online()->advantage_head(), {1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0}, {0, 0, 0});
  int expert_calls = 0;
  const std::vector<float> all{1, 1, 1, 1}, no2{1, 1, 1, 0};
  learner.add(0, all.data(), 0, -1.0f, all.data(), true, true);
  // No expert yet: the weight is 0 and the loss is the TD loss (0).
  EXPECT_EQ(learner.expert_weight(), 0.0);
  EXPECT_NEAR(learner.update(), 0.0, 1e-6);
  learner.set_expert([&](const float*, int count, int32_t* actions) {
    ++expert_calls;
    for (int i = 0; i < count; ++i) actions[i] = 0;
  });
  EXPECT_EQ(learner.expert_weight(), 2.0);
  // All legal: max(-1, 0 + 0.8, 1 + 0.8) - (-1) = 2.8.
  EXPECT_NEAR(learner.update(), 2.0 * 2.8, 1e-5);
  EXPECT_EQ(expert_calls, 1);
  // Action 2 illegal: max(-1, 0.8) - (-1) = 1.8.
  D3QNLearner masked(4, 3, c, 1);
  set_linear(masked.online()->value_head(), {0, 0, 0, 0}, {0});
  set_linear(masked.online()->advantage_head(), {1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0}, {0, 0, 0});
  masked.set_expert([](const float*, int count, int32_t* actions) {
    for (int i = 0; i < count; ++i) actions[i] = 0;
  });
  masked.add(0, no2.data(), 0, -1.0f, no2.data(), true, true);
  EXPECT_NEAR(masked.update(), 2.0 * 1.8, 1e-5);
  // An expert that agrees with the argmax by more than the margin costs nothing.
  masked.set_expert([](const float*, int count, int32_t* actions) {
    for (int i = 0; i < count; ++i) actions[i] = 1;
  });
  // Q_1 = 0 beats Q_0 + 0.8 = -0.2; TD of the stored action 0 is still 0.
  EXPECT_NEAR(masked.update(), 0.0, 1e-6);
}

// Stored labels (use_stored_labels) give the same large-margin loss as an expert with that
// action; a row without a label (-1) adds nothing, and the expert is never called.
TEST(D3QN, StoredLabelsGiveTheImitationLossOnlyOnLabelledRows) {
  D3QNConfig c = hand_config();
  c.expert_weight = 2.0;
  c.expert_margin = 0.8;
  const std::vector<float> all{1, 1, 1, 1};
  for (int32_t label : {0, -1}) {
    SCOPED_TRACE(label);
    D3QNLearner learner(4, 3, c, /*legal_actions_offset=*/1);
    learner.use_stored_labels();
    set_linear(learner.online()->value_head(), {0, 0, 0, 0}, {0});
    set_linear(learner.online()->advantage_head(), {1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0}, {0, 0, 0});
    learner.set_expert([](const float*, int, int32_t*) { FAIL() << "expert called"; });
    EXPECT_EQ(learner.expert_weight(), 2.0);
    learner.add(0, all.data(), 0, -1.0f, all.data(), true, true, label);
    EXPECT_NEAR(learner.update(), label == 0 ? 2.0 * 2.8 : 0.0, 1e-5);
  }
}

// d3qn.td_weight scales the TD loss: at 0 the update is the imitation loss alone (the same
// row as above with reward 0: Q = -1 against a target of 0 gives the TD loss 0.5, and the
// imitation loss is 2.8 with weight 2).
TEST(D3QN, TdWeightScalesTheTdLossAndZeroLeavesImitationOnly) {
  const std::vector<float> all{1, 1, 1, 1};
  for (double td_weight : {1.0, 0.5, 0.0}) {
    SCOPED_TRACE(td_weight);
    D3QNConfig c = hand_config();
    c.expert_weight = 2.0;
    c.expert_margin = 0.8;
    c.td_weight = td_weight;
    D3QNLearner learner(4, 3, c, /*legal_actions_offset=*/1);
    learner.use_stored_labels();
    set_linear(learner.online()->value_head(), {0, 0, 0, 0}, {0});
    set_linear(learner.online()->advantage_head(), {1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0}, {0, 0, 0});
    learner.add(0, all.data(), 0, 0.0f, all.data(), true, true, 0);
    EXPECT_NEAR(learner.update(), td_weight * 0.5 + 2.0 * 2.8, 1e-5);
  }
  D3QNConfig c = hand_config();
  c.td_weight = 0;  // and no imitation: nothing to learn
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c.td_weight = 1.5;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

// The conservative term is logsumexp over the legal actions of Q minus Q of the replayed action:
// with Q = (-1, 0, 1) and action 0 replayed, log(e^-1 + 1 + e) + 1 with every action legal, and
// log(e^-1 + e) + 1 with action 1 illegal; the TD part is Huber(-1, 0) = 0.5.
TEST(D3QN, ConservativeTermIsLogSumExpOverLegalActionsMinusTheReplayedQ) {
  const double w = 0.5;
  for (bool middle_legal : {true, false}) {
    SCOPED_TRACE(middle_legal);
    D3QNConfig c = hand_config();
    c.conservative_weight = w;
    D3QNLearner learner(4, 3, c, /*legal_actions_offset=*/1);
    set_linear(learner.online()->value_head(), {0, 0, 0, 0}, {0});
    set_linear(learner.online()->advantage_head(), {1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0}, {0, 0, 0});
    const std::vector<float> obs{1, 1, middle_legal ? 1.0f : 0.0f, 1};
    learner.add(0, obs.data(), 0, 0.0f, obs.data(), true, true);
    const double lse = middle_legal ? std::log(std::exp(-1.0) + 1.0 + std::exp(1.0))
                                    : std::log(std::exp(-1.0) + std::exp(1.0));
    EXPECT_NEAR(learner.update(), 0.5 + w * (lse + 1.0), 1e-5);
  }
  D3QNConfig c = hand_config();
  c.conservative_weight = -1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

TEST(D3QN, ImitationWeightDecaysLinearlyToZero) {
  D3QNConfig c = small_config();
  c.expert_weight = 2.0;
  c.expert_decay_steps = 10;
  D3QNLearner learner(4, 3, c);
  learner.set_expert([](const float*, int count, int32_t* actions) {
    for (int i = 0; i < count; ++i) actions[i] = 0;
  });
  EXPECT_DOUBLE_EQ(learner.expert_weight(), 2.0);
  fill_random(learner, 4, 1);
  EXPECT_DOUBLE_EQ(learner.expert_weight(), 2.0 * 0.6);
  fill_random(learner, 6, 2);
  EXPECT_DOUBLE_EQ(learner.expert_weight(), 0.0);
  fill_random(learner, 5, 3);
  EXPECT_DOUBLE_EQ(learner.expert_weight(), 0.0);
  c.expert_margin = -1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

// Random transitions whose rewards say nothing about which action is better: with the
// imitation loss the greedy policy learns the expert's rule (action 0 when x0 > 0, else 2) on
// fresh states; without it, it does not.
TEST(D3QN, ImitationTeachesTheExpertsRule) {
  auto agreement = [](double weight) {
    D3QNConfig c = small_config();
    c.expert_weight = weight;
    c.learning_starts = 64;
    c.batch_size = 32;
    D3QNLearner learner(4, 3, c);
    auto rule = [](const float* obs, int count, int32_t* actions) {
      for (int i = 0; i < count; ++i) actions[i] = obs[i * 4] > 0 ? 0 : 2;
    };
    if (weight > 0) learner.set_expert(rule);
    fill_random(learner, 256, 5);
    for (int u = 0; u < 600; ++u) learner.update();
    std::mt19937_64 rng(9);
    std::normal_distribution<float> normal;
    std::vector<float> obs(4 * 200);
    for (float& x : obs) x = normal(rng);
    std::vector<int32_t> greedy(200), expert(200);
    learner.act_greedy(obs.data(), 200, greedy.data());
    rule(obs.data(), 200, expert.data());
    int same = 0;
    for (int i = 0; i < 200; ++i) same += greedy[i] == expert[i];
    return same / 200.0;
  };
  EXPECT_GT(agreement(1.0), 0.9);
  EXPECT_LT(agreement(0.0), 0.7);
}

TEST(D3QN, TerminatedDoesNotBootstrapTruncatedDoes) {
  const float s = 2.0f, s_next = 1.0f;
  // q(s=2, a=0) = -1 (online); r = 1. Huber delta 1: loss = |td| - 0.5 for |td| > 1.
  {
    D3QNLearner learner(1, 2, hand_config());
    set_hand_networks(learner);
    learner.add(0, &s, 0, 1.0f, &s_next, /*terminated=*/true, /*episode_ended=*/true);
    ASSERT_EQ(learner.replay().size(), 1);
    EXPECT_TRUE(learner.replay().row(0).terminated);
    // y = r = 1, td = -2.
    EXPECT_NEAR(learner.update(), 2.0 - 0.5, 1e-5);
  }
  {
    D3QNLearner learner(1, 2, hand_config());
    set_hand_networks(learner);
    learner.add(0, &s, 0, 1.0f, &s_next, /*terminated=*/false, /*episode_ended=*/true);
    ASSERT_EQ(learner.replay().size(), 1);
    EXPECT_FALSE(learner.replay().row(0).terminated);
    EXPECT_FLOAT_EQ(learner.replay().row(0).discount, 0.9f);
    // Deadline: y = 1 + 0.9 * 8 = 8.2, td = -9.2.
    EXPECT_NEAR(learner.update(), 9.2 - 0.5, 1e-5);
  }
  {
    // Small TD error: the quadratic branch, 0.5 td^2. r = -0.5 terminal: td = -1 - (-0.5).
    D3QNLearner learner(1, 2, hand_config());
    set_hand_networks(learner);
    learner.add(0, &s, 0, -0.5f, &s_next, true, true);
    EXPECT_NEAR(learner.update(), 0.5 * 0.25, 1e-6);
  }
}

// ---------------------------------------------------------------- schedules

TEST(D3QN, TargetSyncHardEveryNUpdates) {
  D3QNConfig c = small_config();
  c.target_update_interval = 3;
  c.target_tau = 1.0;
  D3QNLearner learner(4, 3, c);
  EXPECT_TRUE(same_parameters(learner.online(), learner.target()));
  fill_random(learner, 64, 1);
  auto initial_target = snapshot(learner.target());
  for (int u = 1; u <= 2; ++u) {
    learner.update();
    EXPECT_FALSE(same_parameters(learner.online(), learner.target())) << u;
    auto now = learner.target()->parameters();
    for (size_t i = 0; i < now.size(); ++i) EXPECT_TRUE(torch::equal(now[i], initial_target[i]));
  }
  learner.update();
  EXPECT_TRUE(same_parameters(learner.online(), learner.target()));
}

TEST(D3QN, TargetSyncPolyak) {
  D3QNConfig c = small_config();
  c.target_update_interval = 1;
  c.target_tau = 0.25;
  D3QNLearner learner(4, 3, c);
  fill_random(learner, 64, 2);
  for (int u = 0; u < 3; ++u) {
    auto before = snapshot(learner.target());
    learner.update();
    auto online = learner.online()->parameters();
    auto target = learner.target()->parameters();
    for (size_t i = 0; i < target.size(); ++i) {
      torch::Tensor expected = 0.75 * before[i] + 0.25 * online[i].detach();
      EXPECT_TRUE(torch::allclose(target[i], expected, 1e-6, 1e-7)) << u << " " << i;
    }
    EXPECT_FALSE(same_parameters(learner.online(), learner.target()));
  }
}

TEST(D3QN, EpsilonScheduleIsLinearThenConstant) {
  D3QNConfig c = small_config();
  c.epsilon_start = 1.0;
  c.epsilon_end = 0.05;
  c.total_env_steps = 1000;
  c.epsilon_decay_fraction = 0.1;  // 100 steps
  {
    D3QNLearner learner(2, 2, c);
    EXPECT_DOUBLE_EQ(learner.epsilon_at(0), 1.0);
    EXPECT_DOUBLE_EQ(learner.epsilon_at(50), 0.525);
    EXPECT_DOUBLE_EQ(learner.epsilon_at(100), 0.05);
    EXPECT_DOUBLE_EQ(learner.epsilon_at(999), 0.05);
    EXPECT_DOUBLE_EQ(learner.epsilon(), 1.0);
  }
  c.epsilon_decay_steps = 200;  // takes precedence over the fraction
  {
    D3QNLearner learner(2, 2, c);
    EXPECT_DOUBLE_EQ(learner.epsilon_at(100), 0.525);
    EXPECT_DOUBLE_EQ(learner.epsilon_at(200), 0.05);
  }
  c.epsilon_decay_steps = 0;
  c.epsilon_decay_fraction = 0;
  {
    D3QNLearner learner(2, 2, c);
    EXPECT_DOUBLE_EQ(learner.epsilon_at(0), 0.05);
  }
}

TEST(D3QN, UpdatesDueFollowLearningStartsAndTrainEvery) {
  D3QNConfig c = small_config();
  c.learning_starts = 10;
  c.train_every = 4;
  c.batch_size = 2;
  D3QNLearner learner(2, 2, c);
  fill_random(learner, 9, 3);
  EXPECT_EQ(learner.updates_due(), 0);
  fill_random(learner, 1, 4);
  EXPECT_EQ(learner.updates_due(), 1);
  learner.update();
  EXPECT_EQ(learner.updates_due(), 0);
  fill_random(learner, 3, 5);
  EXPECT_EQ(learner.updates_due(), 0);
  fill_random(learner, 1, 6);
  EXPECT_EQ(learner.updates(), 1);
  EXPECT_EQ(learner.updates_due(), 1);
  EXPECT_EQ(learner.env_steps(), 14);
}

TEST(D3QN, EpsilonGreedyActing) {
  D3QNLearner learner(3, 5, small_config());
  std::vector<float> obs(64 * 3);
  std::mt19937_64 data(9);
  std::normal_distribution<float> normal;
  for (auto& x : obs) x = normal(data);
  std::vector<int32_t> greedy(64), acted(64);
  learner.act_greedy(obs.data(), 64, greedy.data());
  std::mt19937_64 rng(1);
  learner.act(obs.data(), 64, acted.data(), 0.0, rng);
  EXPECT_EQ(acted, greedy);
  learner.act(obs.data(), 64, acted.data(), 1.0, rng);
  int differ = 0;
  for (int i = 0; i < 64; ++i) {
    EXPECT_GE(acted[i], 0);
    EXPECT_LT(acted[i], 5);
    differ += acted[i] != greedy[i];
  }
  EXPECT_GT(differ, 20);
  // Greedy matches argmax of q_values.
  std::vector<float> q(64 * 5);
  learner.q_values(obs.data(), 64, q.data());
  for (int i = 0; i < 64; ++i) {
    int best = static_cast<int>(std::max_element(&q[i * 5], &q[i * 5 + 5]) - &q[i * 5]);
    EXPECT_EQ(greedy[i], best);
  }
}

TEST(D3QN, NonFiniteNetworkThrows) {
  D3QNLearner learner(4, 3, small_config());
  fill_random(learner, 32, 7);
  learner.update();
  {
    torch::NoGradGuard no_grad;
    learner.online()->trunk(0)->weight[0][0] = std::numeric_limits<float>::quiet_NaN();
  }
  EXPECT_THROW(learner.update(), std::runtime_error);
  std::vector<float> obs(4, 1.0f);
  int32_t action;
  EXPECT_THROW(learner.act_greedy(obs.data(), 1, &action), std::runtime_error);
  EXPECT_EQ(learner.updates(), 1);
}

TEST(D3QN, ConfigValidationNamesTheField) {
  D3QNConfig c;
  c.gamma = 1.5;
  try {
    c.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gamma"), std::string::npos);
  }
}

// A 1-D chain: positions 0..7, start at 0, actions left/right (0 stays at the wall at 0).
// Reaching 7 gives +1 and terminates; every step costs 0.01; the deadline truncates at 16.
struct Chain {
  static constexpr int kLength = 8, kDeadline = 16, kObsDim = kLength + 1;
  int pos = 0, t = 0;
  void observe(float* o) const {
    for (int i = 0; i < kLength; ++i) o[i] = i == pos ? 1.0f : 0.0f;
    o[kLength] = 1.0f - static_cast<float>(t) / kDeadline;
  }
  float step(int32_t action, bool& terminated, bool& truncated) {
    pos = std::max(0, pos + (action == 1 ? 1 : -1));
    ++t;
    terminated = pos == kLength - 1;
    truncated = !terminated && t >= kDeadline;
    return (terminated ? 1.0f : 0.0f) - 0.01f;
  }
};

struct ChainLoop {
  std::vector<Chain> worlds;
  std::mt19937_64 rng;
  explicit ChainLoop(int m, uint64_t seed) : worlds(m), rng(seed) {}

  nlohmann::json state() const {
    nlohmann::json w = nlohmann::json::array();
    for (const Chain& c : worlds) w.push_back({c.pos, c.t});
    std::ostringstream r;
    r << rng;
    return {{"worlds", w}, {"rng", r.str()}};
  }
  void restore(const nlohmann::json& s) {
    worlds.assign(s["worlds"].size(), Chain{});
    for (size_t i = 0; i < worlds.size(); ++i) {
      worlds[i].pos = s["worlds"][i][0];
      worlds[i].t = s["worlds"][i][1];
    }
    std::istringstream r(s["rng"].get<std::string>());
    r >> rng;
  }

  // Steps all worlds `steps` times with the learner, adding transitions and training.
  void run(D3QNLearner& learner, int steps) {
    const int m = static_cast<int>(worlds.size());
    std::vector<float> obs(m * Chain::kObsDim), next(m * Chain::kObsDim), rewards(m);
    std::vector<int32_t> actions(m);
    std::vector<uint8_t> terminated(m), ended(m);
    for (int s = 0; s < steps; ++s) {
      for (int i = 0; i < m; ++i) worlds[i].observe(&obs[i * Chain::kObsDim]);
      learner.act(obs.data(), m, actions.data(), learner.epsilon(), rng);
      for (int i = 0; i < m; ++i) {
        bool term, trunc;
        rewards[i] = worlds[i].step(actions[i], term, trunc);
        worlds[i].observe(&next[i * Chain::kObsDim]);  // the final observation, pre-reset
        terminated[i] = term;
        ended[i] = term || trunc;
        if (ended[i]) worlds[i] = Chain{};  // auto-reset
      }
      learner.add_batch(m, obs.data(), actions.data(), rewards.data(), next.data(),
                        terminated.data(), ended.data());
      while (learner.updates_due() > 0) learner.update();
    }
  }
};

D3QNConfig chain_config() {
  TrainConfig t;
  test::set_keys(train_keys(), t,
                 "d3qn.learning_rate=1e-3 d3qn.gamma=0.95 d3qn.batch_size=32 "
                 "d3qn.replay_capacity=4000 d3qn.learning_starts=200 d3qn.train_every=2 "
                 "d3qn.target_update_interval=100 d3qn.epsilon_decay_fraction=0.5");
  D3QNConfig c = t.d3qn;
  c.hidden_sizes = {32, 32};
  c.total_env_steps = 6000;
  c.seed = 3;
  return c;
}

std::string replay_bytes(ReplayBuffer& r) {
  std::string out;
  r.serialize(out);
  return out;
}

void expect_resume_is_bit_exact(D3QNConfig config, int k) {
  TempDir temp;
  const std::string& dir = temp.path;
  D3QNLearner straight(Chain::kObsDim, 2, config);
  ChainLoop loop_a(4, 17);
  loop_a.run(straight, 2 * k);

  D3QNLearner first(Chain::kObsDim, 2, config);
  ChainLoop loop_b(4, 17);
  loop_b.run(first, k);
  ASSERT_GT(first.updates(), 50);
  const std::string path = dir + "/resume.bin";
  first.save_resume(path, loop_b.state());

  D3QNLearner resumed(Chain::kObsDim, 2, config);
  ChainLoop loop_c(1, 0);
  loop_c.restore(resumed.load_resume(path));
  EXPECT_EQ(resumed.updates(), first.updates());
  loop_c.run(resumed, k);

  EXPECT_EQ(resumed.env_steps(), straight.env_steps());
  EXPECT_EQ(resumed.updates(), straight.updates());
  EXPECT_TRUE(same_parameters(resumed.online(), straight.online()));
  EXPECT_TRUE(same_parameters(resumed.target(), straight.target()));
  EXPECT_EQ(replay_bytes(resumed.replay()), replay_bytes(straight.replay()));
  EXPECT_EQ(loop_c.state(), loop_a.state());
}

TEST(D3QN, ResumeIsBitExactUniformOneStepPolyak) {
  D3QNConfig c = chain_config();
  c.target_tau = 0.05;
  c.target_update_interval = 1;
  expect_resume_is_bit_exact(c, 150);
}

TEST(D3QN, ResumeIsBitExactPrioritizedNStepHard) {
  D3QNConfig c = chain_config();
  c.prioritized = true;
  c.n_step = 3;
  c.target_update_interval = 20;
  expect_resume_is_bit_exact(c, 150);
}

// Update shards: the same result on any thread count, and the batch gradient up to float
// rounding (the shards' means, weighted by their share, sum to the batch mean).
std::vector<torch::Tensor> after_updates(int64_t shards, int threads, bool prioritized,
                                         bool imitate, int updates, double* loss = nullptr) {
  D3QNConfig c = small_config();
  c.update_shards = shards;
  c.prioritized = prioritized;
  c.expert_weight = imitate ? 1.0 : 0.0;
  D3QNLearner learner(5, 4, c);
  if (imitate)
    learner.set_expert([](const float*, int count, int32_t* actions) {
      for (int i = 0; i < count; ++i) actions[i] = i % 4;
    });
  ThreadPool pool(threads);
  learner.set_thread_pool(&pool);
  fill_random(learner, 64, 5);
  for (int u = 0; u < updates; ++u) {
    const double l = learner.update();
    if (loss) *loss = l;
  }
  return snapshot(learner.online());
}

TEST(D3QN, UpdateShardsGiveTheSameResultOnAnyThreadCount) {
  for (bool prioritized : {false, true}) {
    for (bool imitate : {false, true}) {
      auto one_thread = after_updates(2, 1, prioritized, imitate, 30);
      auto two_threads = after_updates(2, 2, prioritized, imitate, 30);
      for (size_t i = 0; i < one_thread.size(); ++i)
        EXPECT_TRUE(torch::equal(one_thread[i], two_threads[i])) << "parameter " << i;
      auto four_shards = after_updates(4, 1, prioritized, imitate, 30);
      auto four_on_two = after_updates(4, 2, prioritized, imitate, 30);
      for (size_t i = 0; i < four_shards.size(); ++i)
        EXPECT_TRUE(torch::equal(four_shards[i], four_on_two[i])) << "parameter " << i;
    }
  }
}

TEST(D3QN, ShardedUpdateIsTheBatchUpdateUpToRounding) {
  for (bool imitate : {false, true}) {
    double loss_whole = 0, loss_halves = 0, loss_eighths = 0;
    auto whole = after_updates(1, 1, false, imitate, 1, &loss_whole);
    auto halves = after_updates(2, 2, false, imitate, 1, &loss_halves);
    auto eighths = after_updates(8, 2, false, imitate, 1, &loss_eighths);
    EXPECT_GT(loss_whole, 0.01);
    EXPECT_NEAR(loss_halves, loss_whole, 1e-6 * loss_whole);
    EXPECT_NEAR(loss_eighths, loss_whole, 1e-6 * loss_whole);
    for (size_t i = 0; i < whole.size(); ++i) {
      EXPECT_TRUE(torch::allclose(whole[i], halves[i], 0, 1e-6)) << "parameter " << i;
      EXPECT_TRUE(torch::allclose(whole[i], eighths[i], 0, 1e-6)) << "parameter " << i;
    }
  }
  D3QNConfig c = small_config();
  c.update_shards = 9;  // more shards than rows
  EXPECT_THROW(D3QNLearner(5, 4, c), std::invalid_argument);
}

double greedy_return(D3QNLearner& learner) {
  Chain chain;
  float obs[Chain::kObsDim];
  double ret = 0;
  for (;;) {
    chain.observe(obs);
    int32_t action;
    learner.act_greedy(obs, 1, &action);
    bool term, trunc;
    ret += chain.step(action, term, trunc);
    if (term || trunc) return ret;
  }
}

// The time it takes is printed, not bounded (a bound fails on a busy machine); the learner's
// speed is measured by bench/players_d3qn.cpp (acting and one gradient update).
TEST(D3QN, BeatsRandomOnTheChain) {
  const auto start = std::chrono::steady_clock::now();
  // Random policy's mean return.
  std::mt19937_64 rng(5);
  double random_total = 0;
  const int episodes = 2000;
  for (int e = 0; e < episodes; ++e) {
    Chain chain;
    bool term = false, trunc = false;
    while (!term && !trunc)
      random_total += chain.step(static_cast<int32_t>(rng() % 2), term, trunc);
  }
  const double random_mean = random_total / episodes;

  D3QNConfig c = chain_config();
  c.n_step = 3;
  D3QNLearner learner(Chain::kObsDim, 2, c);
  ChainLoop loop(4, 1);
  loop.run(learner, static_cast<int>(c.total_env_steps / 4));
  const double learned = greedy_return(learner);
  const double optimal = 1.0 - 0.01 * (Chain::kLength - 1);
  EXPECT_NEAR(learned, optimal, 1e-5) << "random mean " << random_mean;
  EXPECT_LT(random_mean, 0.3);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "chain: learned " << learned << ", random " << random_mean << ", "
            << learner.updates() << " updates in " << seconds << " s\n";
}

}  // namespace
}  // namespace uavarena

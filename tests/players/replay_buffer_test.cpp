// players/replay_buffer.h: n-step returns by hand, the ring's wrap-around, prioritized sampling.
#include "players/replay_buffer.h"

#include <gtest/gtest.h>
#include "players/d3qn.h"

#include <torch/torch.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "tests/support/d3qn_fixtures.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tiny_configs.h"

namespace uavarena {
namespace {

namespace fs = std::filesystem;

using namespace d3qn_fixtures;
using test_support::TempDir;

TEST(D3QN, NStepReturnsByHand) {
  ReplayBuffer buffer(16, 1, /*n_step=*/3, /*gamma=*/0.5, false, 0.6, 1e-6);
  auto add = [&](int stream, float obs, float reward, float next, bool term, bool ended) {
    buffer.add(stream, &obs, static_cast<int32_t>(obs), reward, &next, term, ended);
  };
  add(0, 0, 1, 1, false, false);
  add(1, 10, 10, 11, false, false);
  add(0, 1, 2, 2, false, false);
  EXPECT_EQ(buffer.size(), 0);      // nothing complete yet
  add(1, 11, 20, 12, false, true);  // stream 1 truncated: flush, bootstrapping
  EXPECT_EQ(buffer.size(), 2);
  add(0, 2, 3, 3, false, false);  // stream 0 has 3 steps: emit its first
  EXPECT_EQ(buffer.size(), 3);
  add(0, 3, 4, 4, true, true);  // stream 0 terminates: emit and flush
  ASSERT_EQ(buffer.size(), 6);
  struct Expected {
    float obs, ret, next;
    bool terminated;
    float discount;
  };
  const Expected expected[] = {
      {10, 10 + 0.5f * 20, 12, false, 0.25f},           // truncated stream, 2 steps
      {11, 20, 12, false, 0.5f},                        // truncated stream, 1 step
      {0, 1 + 0.5f * 2 + 0.25f * 3, 3, false, 0.125f},  // full 3-step return
      {1, 2 + 0.5f * 3 + 0.25f * 4, 4, true, 0.125f},   // reaches the terminal step
      {2, 3 + 0.5f * 4, 4, true, 0.25f},                // flushed
      {3, 4, 4, true, 0.5f},                            // flushed
  };
  for (int i = 0; i < 6; ++i) {
    ReplayBuffer::Row row = buffer.row(i);
    EXPECT_EQ(row.obs[0], expected[i].obs) << i;
    EXPECT_EQ(row.action, static_cast<int32_t>(expected[i].obs)) << i;
    EXPECT_FLOAT_EQ(row.reward, expected[i].ret) << i;
    EXPECT_EQ(row.next_obs[0], expected[i].next) << i;
    EXPECT_EQ(row.terminated, expected[i].terminated) << i;
    EXPECT_FLOAT_EQ(row.discount, expected[i].discount) << i;
  }
  // The learner's bootstrap factor: 0 when terminated, gamma^k otherwise.
  int64_t slots[2] = {0, 3};
  float obs[2], rewards[2], next[2], bootstrap[2];
  int64_t actions[2];
  buffer.gather(slots, 2, obs, actions, rewards, next, bootstrap);
  EXPECT_FLOAT_EQ(bootstrap[0], 0.25f);
  EXPECT_FLOAT_EQ(bootstrap[1], 0.0f);
  // After auto-reset the stream starts empty: a new episode's first step emits nothing.
  add(0, 100, 1, 101, false, false);
  EXPECT_EQ(buffer.size(), 6);
}

TEST(D3QN, OneStepReplayWrapsAround) {
  ReplayBuffer buffer(3, 1, 1, 0.99, false, 0.6, 1e-6);
  for (int t = 0; t < 5; ++t) {
    float obs = static_cast<float>(t), next = obs + 1;
    buffer.add(0, &obs, 0, 1.0f, &next, false, false);
  }
  EXPECT_EQ(buffer.size(), 3);
  EXPECT_EQ(buffer.total_added(), 5);
  EXPECT_EQ(buffer.row(0).obs[0], 3.0f);  // slots 0, 1 overwritten by steps 3, 4
  EXPECT_EQ(buffer.row(1).obs[0], 4.0f);
  EXPECT_EQ(buffer.row(2).obs[0], 2.0f);
  EXPECT_FLOAT_EQ(buffer.row(2).discount, 0.99f);
}

TEST(D3QN, PrioritizedSamplingIsProportionalWithImportanceWeights) {
  ReplayBuffer buffer(4, 1, 1, 0.99, /*prioritized=*/true, /*alpha=*/1.0, /*eps=*/1e-6);
  for (int t = 0; t < 4; ++t) {
    float obs = static_cast<float>(t);
    buffer.add(0, &obs, 0, 0.0f, &obs, false, false);
    EXPECT_DOUBLE_EQ(buffer.priority(t), 1.0);  // new rows get the max priority
  }
  int64_t slots[4] = {0, 1, 2, 3};
  float td[4] = {1, 2, 3, 4};
  buffer.update_priorities(slots, td, 4);
  std::mt19937_64 rng(3);
  std::vector<int> counts(4, 0);
  int64_t batch_slots[10];
  float weights[10];
  for (int round = 0; round < 2000; ++round) {
    buffer.sample_prioritized(10, /*beta=*/1.0, rng, batch_slots, weights);
    for (int b = 0; b < 10; ++b) {
      ++counts[batch_slots[b]];
      // beta = 1: w_i = p_min / p_i.
      EXPECT_NEAR(weights[b], (1 + 1e-6) / (td[batch_slots[b]] + 1e-6), 1e-5);
    }
  }
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(counts[i] / 20000.0, td[i] / 10.0, 0.01) << i;
}

}  // namespace
}  // namespace uavarena

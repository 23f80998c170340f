// players/q_network.h: the dueling aggregation by hand, and a seed fixing the initial weights.
#include "players/q_network.h"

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

TEST(D3QN, DuelingAggregationMatchesHandComputation) {
  QNetwork net(2, 3, std::vector<int64_t>{2});
  set_linear(net->trunk(0), {1, 0, 0, -1}, {0, 0.5f});                // h = relu([x0, 0.5 - x1])
  set_linear(net->value_head(), {1, 2}, {0.5f});                      // V = h0 + 2 h1 + 0.5
  set_linear(net->advantage_head(), {1, 0, 0, 1, 1, 1}, {0, 0, -1});  // A = [h0, h1, h0+h1-1]
  torch::Tensor x = torch::tensor({2.0f, 0.25f, -1.0f, 1.0f}).reshape({2, 2});
  torch::Tensor q = net->forward(x);
  // Row 0: h = [2, 0.25], V = 3, A = [2, 0.25, 1.25], mean 7/6.
  // Row 1: h = [0, 0] (both clipped), V = 0.5, A = [0, 0, -1], mean -1/3.
  const float expected[2][3] = {{3 + 2 - 7.0f / 6, 3 + 0.25f - 7.0f / 6, 3 + 1.25f - 7.0f / 6},
                                {0.5f + 1.0f / 3, 0.5f + 1.0f / 3, 0.5f - 1 + 1.0f / 3}};
  for (int r = 0; r < 2; ++r)
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(q[r][a].item<float>(), expected[r][a], 1e-6) << r << a;
  auto [v, adv] = net->streams(x);
  EXPECT_NEAR(v[0][0].item<float>(), 3.0f, 1e-6);
  EXPECT_NEAR(adv[1][2].item<float>(), -1.0f, 1e-6);
  // The advantages of each row have mean zero after aggregation: mean_a Q = V.
  EXPECT_NEAR(q.mean(1)[0].item<float>(), 3.0f, 1e-6);
}

TEST(D3QN, InitialisationIsDeterministicPerSeed) {
  const std::vector<int64_t> hidden{4};
  QNetwork a(5, 3, hidden), b(5, 3, hidden), c(5, 3, hidden);
  init_q_network(a, 7);
  init_q_network(b, 7);
  init_q_network(c, 8);
  EXPECT_TRUE(same_parameters(a, b));
  EXPECT_FALSE(same_parameters(a, c));
  // Default Linear bound 1/sqrt(fan_in).
  EXPECT_LE(a->trunk(0)->weight.abs().max().item<float>(), 1.0f / std::sqrt(5.0f));
}

// Online: V = 0, A = [x, 2x] -> Q = [-x/2, x/2]. Target: V = 10, A = [3x, -x] -> Q = 10 + [2x,
// -2x].

}  // namespace
}  // namespace uavarena

// Small helpers of the D3QN tests (d3qn_test, q_network_test, replay_buffer_test,
// d3qn_checkpoint_test): set a layer by hand, compare and copy parameters, a small learner
// config, random transitions.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <random>
#include <vector>

#include "players/d3qn.h"

namespace uavarena::d3qn_fixtures {

inline void set_linear(torch::nn::Linear& layer, std::vector<float> weight,
                       std::vector<float> bias) {
  torch::NoGradGuard no_grad;
  ASSERT_EQ(layer->weight.numel(), static_cast<int64_t>(weight.size()));
  ASSERT_EQ(layer->bias.numel(), static_cast<int64_t>(bias.size()));
  std::copy(weight.begin(), weight.end(), layer->weight.data_ptr<float>());
  std::copy(bias.begin(), bias.end(), layer->bias.data_ptr<float>());
}

inline bool same_parameters(QNetwork& a, QNetwork& b) {
  auto pa = a->parameters(), pb = b->parameters();
  if (pa.size() != pb.size()) return false;
  for (size_t i = 0; i < pa.size(); ++i)
    if (!torch::equal(pa[i], pb[i])) return false;
  return true;
}

inline std::vector<torch::Tensor> snapshot(QNetwork& net) {
  std::vector<torch::Tensor> out;
  for (auto& p : net->parameters()) out.push_back(p.detach().clone());
  return out;
}

inline D3QNConfig small_config() {
  D3QNConfig c;
  c.hidden_sizes = {16, 16};
  c.batch_size = 8;
  c.replay_capacity = 256;
  c.learning_starts = 16;
  c.train_every = 1;
  c.learning_rate = 1e-3;
  c.total_env_steps = 1000;
  return c;
}

inline void fill_random(D3QNLearner& learner, int transitions, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal;
  std::uniform_int_distribution<int32_t> action(0, static_cast<int32_t>(learner.num_actions()) - 1);
  std::vector<float> obs(learner.obs_dim()), next(learner.obs_dim());
  for (int t = 0; t < transitions; ++t) {
    for (auto& x : obs) x = normal(rng);
    for (auto& x : next) x = normal(rng);
    learner.add(t % 3, obs.data(), action(rng), normal(rng), next.data(), t % 7 == 6, t % 5 == 4);
  }
}

}  // namespace uavarena::d3qn_fixtures

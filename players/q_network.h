// The dueling Q-network of D3QN (players/d3qn.h) and what is done to one as a whole: its
// deterministic initialisation, copies between networks, its bytes, batched forward passes
// over caller rows and their argmax.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

namespace uavarena {

// Dueling Q-network: obs [B, obs_dim] -> Q [B, num_actions].
//
// With a legal-actions offset L >= 0, the input's floats [L, L + num_actions) are the
// arena's legal-action flags (ObservationSpec::action_mask) and forward() gives every
// illegal action kIllegalQ, so argmax (acting, the double-Q target's choice) only picks
// legal ones; the flags are also ordinary inputs of the trunk. unmasked() is the plain
// dueling output, which the loss uses for the action taken.
class QNetworkImpl : public torch::nn::Module {
 public:
  static constexpr float kIllegalQ = -1e9f;  // finite: 0 x Q stays 0 in a terminal target

  QNetworkImpl(int64_t obs_dim, int64_t num_actions, std::vector<int64_t> hidden_sizes,
               int64_t legal_actions_offset = -1);
  torch::Tensor forward(const torch::Tensor& obs);
  torch::Tensor unmasked(const torch::Tensor& obs);
  // The two streams before aggregation: V [B, 1] and A [B, num_actions].
  std::pair<torch::Tensor, torch::Tensor> streams(const torch::Tensor& obs);

  int64_t obs_dim() const { return obs_dim_; }
  int64_t num_actions() const { return num_actions_; }
  int64_t legal_actions_offset() const { return legal_offset_; }
  const std::vector<int64_t>& hidden_sizes() const { return hidden_sizes_; }
  // Trunk layer i (input side first), the value head (out 1), the advantage head.
  torch::nn::Linear& trunk(size_t i) { return trunk_.at(i); }
  torch::nn::Linear& value_head() { return value_; }
  torch::nn::Linear& advantage_head() { return advantage_; }

 private:
  int64_t obs_dim_, num_actions_, legal_offset_;
  std::vector<int64_t> hidden_sizes_;
  std::vector<torch::nn::Linear> trunk_;
  torch::nn::Linear value_{nullptr}, advantage_{nullptr};
};
TORCH_MODULE(QNetwork);

// Initialises every parameter deterministically from `seed` (PyTorch's default Linear init:
// U(-1/sqrt(fan_in), 1/sqrt(fan_in)) for weights and biases) without touching torch's global
// generator, so two learners built with the same seed are identical in any order or thread.
void init_q_network(QNetwork& net, uint64_t seed);

// Copies all parameters of `from` into `to` (same architecture). tau = 1 copies exactly;
// otherwise to <- tau*from + (1-tau)*to.
void sync_q_network(QNetwork& to, QNetwork& from, double tau);

// The network's layers in order: trunk 0.., value head, advantage head.
std::vector<torch::nn::Linear*> layers_of(QNetwork& net);
// A network as bytes (torch archive), and bytes back into a fresh network of that
// architecture; throws std::runtime_error naming the first layer of another shape.
std::string module_bytes(QNetwork& net);
QNetwork network_from_bytes(const std::string& bytes, int64_t obs_dim, int64_t num_actions,
                            const std::vector<int64_t>& hidden, int64_t legal_offset);
// Forward pass over `count` caller rows without copying them: Q [count, num_actions].
torch::Tensor forward_rows(QNetwork& net, const float* obs, int64_t count);
// Row-wise argmax (ties: lowest index) of q [count, A] into actions, only for rows whose
// action is < 0 when only_unset; throws std::runtime_error naming `who` on a non-finite value.
void argmax_rows(const float* q, int64_t count, int64_t num_actions, int32_t* actions,
                 bool only_unset, const char* who);
// "[256, 256]": sizes for messages.
std::string shape_text(const std::vector<int64_t>& sizes);

}  // namespace uavarena

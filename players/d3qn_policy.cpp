#include <c10/core/InferenceMode.h>

#include <cstring>
#include <stdexcept>

#include "players/compute_threads.h"
#include "players/d3qn.h"

namespace uavarena {

D3QNPolicy::D3QNPolicy(const std::string& path, int64_t expected_obs_dim,
                       int64_t expected_num_actions)
    : name_("d3qn:" + path) {
  keep_freed_memory();
  D3QNCheckpoint ckpt = load_d3qn_checkpoint(path, expected_obs_dim, expected_num_actions);
  network_ = ckpt.network;
  sidecar_ = std::move(ckpt.sidecar);
  if (sidecar_.contains("observation_spec"))
    spec_ = spec_from_sidecar(sidecar_, checkpoint_files(path).sidecar, false);
}

D3QNPolicy::D3QNPolicy(QNetwork& network, std::string name) : name_(std::move(name)) {
  network_ = QNetwork(network->obs_dim(), network->num_actions(), network->hidden_sizes(),
                      network->legal_actions_offset());
  sync_q_network(network_, network, 1.0);
  for (auto& p : network_->parameters()) p.requires_grad_(false);
  network_->eval();
}

void D3QNPolicy::act(const float* observations, int count, int obs_dim, int32_t* actions) {
  if (obs_dim != network_->obs_dim()) {
    throw std::invalid_argument(name_ + ": observation has " + std::to_string(obs_dim) +
                                " floats, the network expects " +
                                std::to_string(network_->obs_dim()));
  }
  if (count <= 0) return;
  c10::InferenceMode guard;
  torch::Tensor q = forward_rows(network_, observations, count);
  argmax_rows(q.data_ptr<float>(), count, network_->num_actions(), actions, false, name_.c_str());
}

void D3QNPolicy::q_values(const float* observations, int count, float* q) {
  if (count <= 0) return;
  c10::InferenceMode guard;
  torch::Tensor out = forward_rows(network_, observations, count);
  std::memcpy(q, out.data_ptr<float>(), sizeof(float) * count * network_->num_actions());
}

}  // namespace uavarena

#include "players/q_network.h"

#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include <torch/serialize.h>

namespace uavarena {
namespace {

std::string first_line(const std::string& text) {
  return text.substr(0, text.find('\n'));
}

}  // namespace

std::string shape_text(const std::vector<int64_t>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}

std::vector<torch::nn::Linear*> layers_of(QNetwork& net) {
  std::vector<torch::nn::Linear*> layers;
  for (size_t i = 0; i < net->hidden_sizes().size(); ++i) layers.push_back(&net->trunk(i));
  layers.push_back(&net->value_head());
  layers.push_back(&net->advantage_head());
  return layers;
}

namespace {

// Throws std::runtime_error unless every parameter has the shape the architecture implies
// (torch's archive loader replaces tensors wholesale, whatever their shape).
void check_shapes(QNetwork& net) {
  int64_t in = net->obs_dim();
  std::vector<std::pair<int64_t, int64_t>> expected;
  for (int64_t h : net->hidden_sizes()) {
    expected.emplace_back(h, in);
    in = h;
  }
  expected.emplace_back(1, in);
  expected.emplace_back(net->num_actions(), in);
  std::vector<torch::nn::Linear*> layers = layers_of(net);
  for (size_t i = 0; i < layers.size(); ++i) {
    const auto& w = (*layers[i])->weight;
    const auto& b = (*layers[i])->bias;
    auto [out_features, in_features] = expected[i];
    if (w.dim() != 2 || w.size(0) != out_features || w.size(1) != in_features || b.dim() != 1 ||
        b.size(0) != out_features || w.scalar_type() != torch::kFloat32 ||
        b.scalar_type() != torch::kFloat32) {
      throw std::runtime_error("layer " + std::to_string(i) + " has shape " +
                               shape_text(w.sizes().vec()) + ", expected [" +
                               std::to_string(out_features) + ", " + std::to_string(in_features) +
                               "] (float32)");
    }
  }
}

}  // namespace

// Serialises a module to bytes (torch archive), and back into a fresh network.
std::string module_bytes(QNetwork& net) {
  std::ostringstream out;
  torch::save(net, out);
  return out.str();
}
QNetwork network_from_bytes(const std::string& bytes, int64_t obs_dim, int64_t num_actions,
                            const std::vector<int64_t>& hidden, int64_t legal_offset) {
  QNetwork net(obs_dim, num_actions, hidden, legal_offset);
  std::istringstream in(bytes);
  try {
    torch::load(net, in);
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot load network weights: " + first_line(e.what()));
  }
  check_shapes(net);
  return net;
}

// Forward pass over caller rows without copying them.
torch::Tensor forward_rows(QNetwork& net, const float* obs, int64_t count) {
  torch::Tensor x = torch::from_blob(const_cast<float*>(obs), {count, net->obs_dim()},
                                     torch::TensorOptions().dtype(torch::kFloat32));
  return net->forward(x).contiguous();
}

// Row-wise argmax (ties: lowest index) of q [count, A], for rows whose action is < 0 when
// only_unset; throws on a non-finite value.
void argmax_rows(const float* q, int64_t count, int64_t num_actions, int32_t* actions,
                 bool only_unset, const char* who) {
  for (int64_t i = 0; i < count; ++i) {
    if (only_unset && actions[i] >= 0) continue;
    const float* row = q + i * num_actions;
    int32_t best = 0;
    for (int64_t a = 0; a < num_actions; ++a) {
      if (!std::isfinite(row[a])) {
        throw std::runtime_error(std::string(who) + ": non-finite Q-value " +
                                 std::to_string(row[a]) + " (row " + std::to_string(i) +
                                 ", action " + std::to_string(a) + "): the network has diverged");
      }
      if (row[a] > row[best]) best = static_cast<int32_t>(a);
    }
    actions[i] = best;
  }
}

QNetworkImpl::QNetworkImpl(int64_t obs_dim, int64_t num_actions, std::vector<int64_t> hidden_sizes,
                           int64_t legal_actions_offset)
    : obs_dim_(obs_dim),
      num_actions_(num_actions),
      legal_offset_(legal_actions_offset),
      hidden_sizes_(std::move(hidden_sizes)) {
  if (obs_dim <= 0 || num_actions <= 0)
    throw std::invalid_argument("QNetwork: obs_dim and num_actions must be positive");
  if (legal_offset_ < -1 || (legal_offset_ >= 0 && legal_offset_ + num_actions > obs_dim))
    throw std::invalid_argument("QNetwork: legal-action flags [" + std::to_string(legal_offset_) +
                                ", +" + std::to_string(num_actions) +
                                ") do not fit in the observation");
  int64_t in = obs_dim;
  for (size_t i = 0; i < hidden_sizes_.size(); ++i) {
    trunk_.push_back(
        register_module("trunk" + std::to_string(i), torch::nn::Linear(in, hidden_sizes_[i])));
    in = hidden_sizes_[i];
  }
  value_ = register_module("value", torch::nn::Linear(in, 1));
  advantage_ = register_module("advantage", torch::nn::Linear(in, num_actions));
}

std::pair<torch::Tensor, torch::Tensor> QNetworkImpl::streams(const torch::Tensor& obs) {
  torch::Tensor h = obs;
  for (auto& layer : trunk_) h = torch::relu(layer->forward(h));
  return {value_->forward(h), advantage_->forward(h)};
}

torch::Tensor QNetworkImpl::unmasked(const torch::Tensor& obs) {
  auto [v, a] = streams(obs);
  return v + (a - a.mean(1, /*keepdim=*/true));
}

torch::Tensor QNetworkImpl::forward(const torch::Tensor& obs) {
  torch::Tensor q = unmasked(obs);
  if (legal_offset_ < 0) return q;
  torch::Tensor legal = obs.narrow(1, legal_offset_, num_actions_) > 0.5f;
  return q.masked_fill(legal.logical_not(), kIllegalQ);
}

void init_q_network(QNetwork& net, uint64_t seed) {
  std::mt19937_64 rng(seed);
  torch::NoGradGuard no_grad;
  for (torch::nn::Linear* layer : layers_of(net)) {
    const float bound = 1.0f / std::sqrt(static_cast<float>((*layer)->weight.size(1)));
    std::uniform_real_distribution<float> uniform(-bound, bound);
    for (torch::Tensor* t : {&(*layer)->weight, &(*layer)->bias}) {
      float* data = t->data_ptr<float>();
      for (int64_t i = 0; i < t->numel(); ++i) data[i] = uniform(rng);
    }
  }
}

void sync_q_network(QNetwork& to, QNetwork& from, double tau) {
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> dst = to->parameters(), src = from->parameters();
  if (dst.size() != src.size()) throw std::invalid_argument("sync_q_network: architectures differ");
  for (size_t i = 0; i < dst.size(); ++i) {
    if (tau >= 1.0) {
      dst[i].copy_(src[i]);
    } else {
      dst[i].mul_(1.0 - tau).add_(src[i], tau);
    }
  }
}

}  // namespace uavarena

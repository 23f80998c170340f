#include "players/d3qn.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <ATen/ATen.h>
#include <c10/core/InferenceMode.h>
#include <torch/nn/utils/clip_grad.h>
#include <torch/optim/adam.h>
#include <torch/serialize.h>

#include "arena/thread_pool.h"
#include "players/atomic_file.h"
#include "players/binary_io.h"
#include "players/blas_info.h"
#include "players/compute_threads.h"
#include "players/replay_files.h"

namespace uavarena {
namespace {

using binary::get;
using binary::get_section;
using binary::put;
using binary::put_section;

constexpr char kResumeMagic[8] = {'U', 'A', 'V', 'D', '3', 'Q', 'N', 'R'};
// Version 2 keeps the replay's rows in segment files beside the resume file
// (players/replay_files.h); version 1 held them inline and is still read.
constexpr uint32_t kResumeVersion = 2;
constexpr size_t kResumeHeaderBytes = 8 + 4 + 8 + 8;

std::string first_line(const std::string& text) {
  return text.substr(0, text.find('\n'));
}

std::string join(const std::vector<int64_t>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}

// ---- networks ----

std::vector<torch::nn::Linear*> layers_of(QNetwork& net) {
  std::vector<torch::nn::Linear*> layers;
  for (size_t i = 0; i < net->hidden_sizes().size(); ++i) layers.push_back(&net->trunk(i));
  layers.push_back(&net->value_head());
  layers.push_back(&net->advantage_head());
  return layers;
}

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
      throw std::runtime_error(
          "layer " + std::to_string(i) + " has shape " + join(w.sizes().vec()) + ", expected [" +
          std::to_string(out_features) + ", " + std::to_string(in_features) + "] (float32)");
    }
  }
}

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

nlohmann::json rng_json(const std::mt19937_64& rng) {
  std::ostringstream out;
  out << rng;
  return out.str();
}

}  // namespace

// ---------------------------------------------------------------- config

// ---------------------------------------------------------------- network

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

// ---------------------------------------------------------------- learner

D3QNLearner::D3QNLearner(int64_t obs_dim, int64_t num_actions, D3QNConfig config,
                         int64_t legal_actions_offset)
    : obs_dim_(obs_dim),
      num_actions_(num_actions),
      legal_offset_(legal_actions_offset),
      config_(std::move(config)) {
  config_.validate();
  if (obs_dim <= 0 || num_actions <= 0 || num_actions > std::numeric_limits<int32_t>::max())
    throw std::invalid_argument("D3QNLearner: obs_dim and num_actions must be positive");
  // One intra-op thread per learner (process-wide setting; see the header).
  use_one_compute_thread();
  keep_freed_memory();

  online_ = QNetwork(obs_dim, num_actions, config_.hidden_sizes, legal_offset_);
  init_q_network(online_, config_.seed);
  target_ = QNetwork(obs_dim, num_actions, config_.hidden_sizes, legal_offset_);
  sync_q_network(target_, online_, 1.0);
  for (auto& p : target_->parameters()) p.requires_grad_(false);
  target_->eval();
  optimizer_ = std::make_unique<torch::optim::Adam>(
      online_->parameters(),
      torch::optim::AdamOptions(config_.learning_rate).eps(config_.adam_epsilon));
  replay_ = std::make_unique<ReplayBuffer>(config_.replay_capacity, obs_dim, config_.n_step,
                                           config_.gamma, config_.prioritized, config_.per_alpha,
                                           config_.per_epsilon);
  rng_.seed(config_.seed * 0x9E3779B97F4A7C15ULL + 0x5851F42D4C957F2DULL);

  const int64_t b = config_.batch_size;
  batch_obs_ = torch::zeros({b, obs_dim});
  batch_next_obs_ = torch::zeros({b, obs_dim});
  batch_actions_ = torch::zeros({b}, torch::kInt64);
  batch_rewards_ = torch::zeros({b});
  batch_bootstrap_ = torch::zeros({b});
  batch_weights_ = torch::ones({b});
  batch_slots_.assign(b, 0);
  batch_abs_td_.assign(b, 0.0f);
  expert_actions_.assign(b, 0);
  batch_expert_actions_ = torch::zeros({b}, torch::kInt64);
  for (int64_t k = 1; k < config_.update_shards; ++k)
    shard_networks_.push_back(QNetwork(obs_dim, num_actions, config_.hidden_sizes, legal_offset_));
  shard_results_.resize(config_.update_shards);
}

void D3QNLearner::set_expert(Expert expert) {
  expert_ = std::move(expert);
}

void D3QNLearner::use_stored_labels() {
  if (replay_->total_added() > 0)
    throw std::logic_error("D3QNLearner::use_stored_labels: the replay already holds rows");
  replay_ = std::make_unique<ReplayBuffer>(config_.replay_capacity, obs_dim_, config_.n_step,
                                           config_.gamma, config_.prioritized, config_.per_alpha,
                                           config_.per_epsilon, /*labelled=*/true);
}

double D3QNLearner::expert_weight() const {
  const double w = config_.expert_weight;
  if (w <= 0 || (!expert_ && !replay_->labelled())) return 0.0;
  if (config_.expert_decay_steps <= 0) return w;
  return w * std::max(0.0, 1.0 - static_cast<double>(env_steps_) / config_.expert_decay_steps);
}

D3QNLearner::~D3QNLearner() = default;

void D3QNLearner::act(const float* obs, int count, int32_t* actions, double epsilon,
                      std::mt19937_64& rng) {
  if (count <= 0) return;
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  std::uniform_int_distribution<int32_t> any_action(0, static_cast<int32_t>(num_actions_ - 1));
  bool any_greedy = false;
  for (int i = 0; i < count; ++i) {
    if (coin(rng) < epsilon) {
      actions[i] =
          legal_offset_ < 0 ? any_action(rng) : random_legal_action(obs + i * obs_dim_, rng);
    } else {
      actions[i] = -1;
      any_greedy = true;
    }
  }
  if (!any_greedy) return;
  c10::InferenceMode guard;
  torch::Tensor q = forward_rows(online_, obs, count);
  argmax_rows(q.data_ptr<float>(), count, num_actions_, actions, true, "D3QNLearner::act");
}

int32_t D3QNLearner::random_legal_action(const float* row, std::mt19937_64& rng) const {
  const float* legal = row + legal_offset_;
  int32_t count = 0;
  for (int64_t a = 0; a < num_actions_; ++a) count += legal[a] > 0.5f;
  if (count == 0) return std::uniform_int_distribution<int32_t>(0, num_actions_ - 1)(rng);
  int32_t k = std::uniform_int_distribution<int32_t>(0, count - 1)(rng);
  for (int32_t a = 0;; ++a)
    if (legal[a] > 0.5f && k-- == 0) return a;
}

void D3QNLearner::act_greedy(const float* obs, int count, int32_t* actions) {
  if (count <= 0) return;
  c10::InferenceMode guard;
  torch::Tensor q = forward_rows(online_, obs, count);
  argmax_rows(q.data_ptr<float>(), count, num_actions_, actions, false, "D3QNLearner::act_greedy");
}

void D3QNLearner::q_values(const float* obs, int count, float* q) {
  if (count <= 0) return;
  c10::InferenceMode guard;
  torch::Tensor out = forward_rows(online_, obs, count);
  std::memcpy(q, out.data_ptr<float>(), sizeof(float) * count * num_actions_);
}

void D3QNLearner::add(int env_index, const float* obs, int32_t action, float reward,
                      const float* next_obs, bool terminated, bool episode_ended, int32_t label) {
  if (replay_->labelled() && (label < -1 || label >= num_actions_))
    throw std::invalid_argument("D3QNLearner::add: label " + std::to_string(label) + " of stream " +
                                std::to_string(env_index) + " is not -1 (none) or in [0, " +
                                std::to_string(num_actions_) + ")");
  if (action < 0 || action >= num_actions_) {
    throw std::invalid_argument("D3QNLearner::add: action " + std::to_string(action) +
                                " of stream " + std::to_string(env_index) + " is not in [0, " +
                                std::to_string(num_actions_) + ")");
  }
  if (!std::isfinite(reward)) {
    throw std::runtime_error("D3QNLearner::add: non-finite reward from stream " +
                             std::to_string(env_index));
  }
  replay_->add(env_index, obs, action, reward, next_obs, terminated, episode_ended, label);
  ++env_steps_;
}

void D3QNLearner::add_batch(int count, const float* obs, const int32_t* actions,
                            const float* rewards, const float* next_obs, const uint8_t* terminated,
                            const uint8_t* episode_ended) {
  for (int i = 0; i < count; ++i) {
    add(i, obs + static_cast<int64_t>(i) * obs_dim_, actions[i], rewards[i],
        next_obs + static_cast<int64_t>(i) * obs_dim_, terminated[i] != 0, episode_ended[i] != 0);
  }
}

int64_t D3QNLearner::updates_due() const {
  const int64_t start = std::max(config_.learning_starts, config_.batch_size);
  if (env_steps_ < start || replay_->size() < config_.batch_size) return 0;
  const int64_t scheduled = (env_steps_ - start) / config_.train_every + 1;
  return std::max<int64_t>(0, scheduled - updates_);
}

double D3QNLearner::epsilon_at(int64_t env_step) const {
  const double decay = config_.epsilon_decay_steps > 0
                           ? static_cast<double>(config_.epsilon_decay_steps)
                           : config_.epsilon_decay_fraction * config_.total_env_steps;
  if (decay <= 0) return config_.epsilon_end;
  const double frac = std::max(0.0, static_cast<double>(env_step) / decay);
  if (frac >= 1.0) return config_.epsilon_end;
  return config_.epsilon_start + frac * (config_.epsilon_end - config_.epsilon_start);
}

double D3QNLearner::per_beta() const {
  const int64_t anneal =
      config_.per_beta_anneal_steps > 0 ? config_.per_beta_anneal_steps : config_.total_env_steps;
  if (anneal <= 0) return 1.0;
  const double frac = static_cast<double>(env_steps_) / anneal;
  if (frac >= 1.0) return 1.0;
  return config_.per_beta_start + frac * (1.0 - config_.per_beta_start);
}

torch::Tensor D3QNLearner::td_targets(const torch::Tensor& rewards, const torch::Tensor& next_obs,
                                      const torch::Tensor& bootstrap) {
  return td_targets(online_, rewards, next_obs, bootstrap);
}

torch::Tensor D3QNLearner::td_targets(QNetwork& chooser, const torch::Tensor& rewards,
                                      const torch::Tensor& next_obs,
                                      const torch::Tensor& bootstrap) {
  torch::NoGradGuard no_grad;
  torch::Tensor best = chooser->forward(next_obs).argmax(1, /*keepdim=*/true);
  torch::Tensor q_next = target_->forward(next_obs).gather(1, best).squeeze(1);
  return rewards + bootstrap * q_next;
}

void D3QNLearner::sync_target() {
  sync_q_network(target_, online_, config_.target_tau);
}

void D3QNLearner::label_batch_with_expert() {
  const int64_t b = config_.batch_size;
  if (replay_->labelled()) {
    int64_t* a = batch_expert_actions_.data_ptr<int64_t>();
    replay_->gather_labels(batch_slots_.data(), b, a);
    labelled_rows_ = 0;
    for (int64_t i = 0; i < b; ++i) labelled_rows_ += a[i] >= 0;
    return;
  }
  expert_(batch_obs_.data_ptr<float>(), static_cast<int>(b), expert_actions_.data());
  int64_t* a = batch_expert_actions_.data_ptr<int64_t>();
  for (int64_t i = 0; i < b; ++i) {
    if (expert_actions_[i] < 0 || expert_actions_[i] >= num_actions_)
      throw std::logic_error("D3QNLearner: the expert returned action " +
                             std::to_string(expert_actions_[i]));
    a[i] = expert_actions_[i];
  }
}

// DQfD's large-margin loss on the rows: the expert's action must beat every other legal
// action by the margin. Illegal actions are left out of the max (the expert takes legal ones;
// if it does not, its action still counts).
torch::Tensor D3QNLearner::imitation_loss(const torch::Tensor& q_all, int64_t begin, int64_t rows) {
  torch::Tensor labels = batch_expert_actions_.narrow(0, begin, rows);
  // Stored labels: rows without one (-1) stay out, and the loss is the mean over the batch's
  // labelled rows (scaled so that the shards' share-weighted sum is that mean).
  const bool stored = replay_->labelled();
  torch::Tensor expert = (stored ? labels.clamp_min(0) : labels).unsqueeze(1);
  torch::Tensor margins = torch::full_like(q_all, config_.expert_margin).scatter_(1, expert, 0.0);
  torch::Tensor candidates = q_all + margins;
  if (legal_offset_ >= 0) {
    torch::Tensor legal =
        batch_obs_.narrow(0, begin, rows).narrow(1, legal_offset_, num_actions_) > 0.5f;
    legal.scatter_(1, expert, true);
    candidates = candidates.masked_fill(legal.logical_not(), -1e9);
  }
  torch::Tensor per_row = std::get<0>(candidates.max(1)) - q_all.gather(1, expert).squeeze(1);
  if (!stored) return per_row.mean();
  if (labelled_rows_ == 0) return torch::zeros({}, q_all.options());
  const double scale = static_cast<double>(config_.batch_size) /
                       (static_cast<double>(rows) * static_cast<double>(labelled_rows_));
  return (per_row * (labels >= 0).to(per_row.scalar_type())).sum() * scale;
}

D3QNLearner::ShardResult D3QNLearner::update_shard(QNetwork& net, int64_t begin, int64_t rows,
                                                   double expert_weight) {
  auto part = [&](const torch::Tensor& t) { return t.narrow(0, begin, rows); };
  torch::Tensor y =
      td_targets(net, part(batch_rewards_), part(batch_next_obs_), part(batch_bootstrap_));
  // Unmasked: a demonstrator may have taken an action the flags call illegal.
  torch::Tensor q_all = net->unmasked(part(batch_obs_));
  torch::Tensor q = q_all.gather(1, part(batch_actions_).unsqueeze(1)).squeeze(1);
  torch::Tensor elementwise = at::huber_loss(q, y, at::Reduction::None, config_.huber_delta);
  torch::Tensor loss =
      config_.prioritized ? (elementwise * part(batch_weights_)).mean() : elementwise.mean();
  if (config_.td_weight != 1.0) loss = loss * config_.td_weight;
  if (expert_weight > 0) loss = loss + expert_weight * imitation_loss(q_all, begin, rows);
  // Shard means weighted by their share of the batch sum to the batch mean (exactly, for one
  // shard: the scale is 1).
  const int64_t b = config_.batch_size;
  if (rows != b) loss = loss * (static_cast<double>(rows) / static_cast<double>(b));
  ShardResult result;
  result.loss = loss.item<double>();
  if (!std::isfinite(result.loss)) {
    result.q_finite = torch::isfinite(q_all).all().item<bool>();
    result.targets_finite = torch::isfinite(y).all().item<bool>();
    return result;
  }
  loss.backward();
  if (config_.prioritized) {
    torch::Tensor abs_td = (q.detach() - y).abs().contiguous();
    std::memcpy(batch_abs_td_.data() + begin, abs_td.data_ptr<float>(), sizeof(float) * rows);
  }
  return result;
}

double D3QNLearner::update() {
  const int64_t b = config_.batch_size;
  if (replay_->size() < b) {
    throw std::logic_error("D3QNLearner::update: replay holds " + std::to_string(replay_->size()) +
                           " transitions, fewer than batch_size " + std::to_string(b));
  }
  if (config_.prioritized) {
    replay_->sample_prioritized(b, per_beta(), rng_, batch_slots_.data(),
                                batch_weights_.data_ptr<float>());
  } else {
    replay_->sample_uniform(b, rng_, batch_slots_.data());
  }
  replay_->gather(batch_slots_.data(), b, batch_obs_.data_ptr<float>(),
                  batch_actions_.data_ptr<int64_t>(), batch_rewards_.data_ptr<float>(),
                  batch_next_obs_.data_ptr<float>(), batch_bootstrap_.data_ptr<float>());
  const double expert_weight = this->expert_weight();
  if (expert_weight > 0) label_batch_with_expert();  // on this thread: policies act serially

  // Shard k takes rows [k b / S, (k+1) b / S) on its own network: online_ for shard 0, for
  // the others a network whose parameters share online_'s storage (re-pointed every update,
  // as loading a checkpoint replaces online_'s tensors) but have their own gradients.
  const int64_t shards = config_.update_shards;
  optimizer_->zero_grad();
  for (QNetwork& shard : shard_networks_) {
    auto to = shard->parameters(), from = online_->parameters();
    for (size_t i = 0; i < to.size(); ++i) {
      to[i].set_data(from[i]);
      if (to[i].grad().defined()) to[i].mutable_grad().zero_();
    }
  }
  auto run_shards = [&](int first, int last) {
    for (int k = first; k < last; ++k) {
      const int64_t begin = k * b / shards, end = (k + 1) * b / shards;
      QNetwork& net = k == 0 ? online_ : shard_networks_[k - 1];
      try {
        shard_results_[k] = update_shard(net, begin, end - begin, expert_weight);
      } catch (...) {
        shard_results_[k].error = std::current_exception();  // rethrown on this thread
      }
    }
  };
  if (pool_ != nullptr && shards > 1) {
    pool_->parallel_for(static_cast<int>(shards), run_shards);
  } else {
    run_shards(0, static_cast<int>(shards));
  }
  for (const ShardResult& r : shard_results_)
    if (r.error) std::rethrow_exception(r.error);

  double loss_value = 0;
  bool q_ok = true, y_ok = true;
  for (const ShardResult& r : shard_results_) {
    loss_value += r.loss;
    q_ok = q_ok && r.q_finite;
    y_ok = y_ok && r.targets_finite;
  }
  if (!std::isfinite(loss_value)) {
    optimizer_->zero_grad();
    throw std::runtime_error("D3QNLearner::update " + std::to_string(updates_ + 1) +
                             ": non-finite loss " + std::to_string(loss_value) + " (online Q " +
                             (q_ok ? "finite" : "NON-FINITE") + ", TD targets " +
                             (y_ok ? "finite" : "NON-FINITE") +
                             "); weights left unchanged, resume from the last good checkpoint");
  }
  if (!shard_networks_.empty()) {
    torch::NoGradGuard no_grad;
    auto to = online_->parameters();
    for (QNetwork& copy : shard_networks_) {  // in shard order: a fixed float sum
      auto from = copy->parameters();
      for (size_t i = 0; i < to.size(); ++i) to[i].mutable_grad().add_(from[i].grad());
    }
  }
  if (config_.grad_norm_clip > 0) {
    const double norm =
        torch::nn::utils::clip_grad_norm_(online_->parameters(), config_.grad_norm_clip);
    if (!std::isfinite(norm)) {
      optimizer_->zero_grad();
      throw std::runtime_error("D3QNLearner::update " + std::to_string(updates_ + 1) +
                               ": non-finite gradient norm; weights left unchanged");
    }
  }
  optimizer_->step();

  if (config_.prioritized) replay_->update_priorities(batch_slots_.data(), batch_abs_td_.data(), b);
  ++updates_;
  if (updates_ % config_.target_update_interval == 0) sync_target();
  return loss_value;
}

bool D3QNLearner::weights_finite() {
  c10::InferenceMode guard;
  for (const torch::Tensor& p : online_->parameters())
    if (!torch::isfinite(p).all().item<bool>()) return false;
  return true;
}

// ---------------------------------------------------------------- checkpoints

void D3QNLearner::save(const std::string& path, const nlohmann::json& sidecar) {
  if (!sidecar.is_object())
    throw std::invalid_argument("D3QNLearner::save: sidecar must be an object");
  CheckpointFiles files = checkpoint_files(path);
  std::filesystem::path parent = std::filesystem::path(files.weights).parent_path();
  if (!parent.empty()) {
    std::error_code ignored;
    std::filesystem::create_directories(parent, ignored);  // write_file_atomic reports failures
  }
  std::string weights = module_bytes(online_);
  nlohmann::json out = sidecar;
  out["format"] = kCheckpointFormat;
  out["format_version"] = kCheckpointVersion;
  out["obs_dim"] = obs_dim_;
  out["num_actions"] = num_actions_;
  out["hidden_sizes"] = config_.hidden_sizes;
  out["legal_actions_offset"] = legal_offset_;
  out["env_steps"] = env_steps_;
  out["updates"] = updates_;
  out["d3qn_config"] = config_.to_json();
  out["weights_file"] = std::filesystem::path(files.weights).filename().string();
  out["weights_bytes"] = weights.size();
  out["weights_fnv1a64"] = hex64(fnv1a64(weights));
  write_file_atomic(files.weights, weights);
  write_file_atomic(files.sidecar, out.dump(2) + "\n");
}

D3QNCheckpoint load_d3qn_checkpoint(const std::string& path, int64_t expected_obs_dim,
                                    int64_t expected_num_actions) {
  CheckpointFiles files = checkpoint_files(path);
  const std::string& sc_path = files.sidecar;
  SidecarInfo info =
      parse_checkpoint_sidecar(read_file(sc_path), sc_path, expected_obs_dim, expected_num_actions);
  const int64_t obs_dim = info.obs_dim, num_actions = info.num_actions;
  const std::vector<int64_t>& hidden = info.hidden_sizes;
  const int64_t expected_bytes = info.weights_bytes;
  const std::string& expected_hash = info.weights_fnv1a64;
  nlohmann::json& sc = info.json;

  const std::string bytes = read_file(files.weights);
  if (static_cast<int64_t>(bytes.size()) != expected_bytes) {
    throw FileError(files.weights + ": is " + std::to_string(bytes.size()) + " bytes but " +
                    sc_path + " records " + std::to_string(expected_bytes) +
                    " (truncated or replaced)");
  }
  const std::string hash = hex64(fnv1a64(bytes));
  if (hash != expected_hash) {
    throw FileError(files.weights + ": checksum mismatch (FNV-1a 64 is " + hash + ", " + sc_path +
                    " records " + expected_hash +
                    "): corrupt, or not the weights this sidecar describes");
  }
  D3QNCheckpoint ckpt;
  try {
    ckpt.network =
        network_from_bytes(bytes, obs_dim, num_actions, hidden, info.legal_actions_offset);
  } catch (const std::exception& e) {
    throw FileError(files.weights + ": " + e.what());
  }
  ckpt.network->eval();
  ckpt.sidecar = std::move(sc);
  return ckpt;
}

nlohmann::json D3QNLearner::load(const std::string& path) {
  D3QNCheckpoint ckpt = load_d3qn_checkpoint(path, obs_dim_, num_actions_);
  if (ckpt.network->hidden_sizes() != config_.hidden_sizes) {
    throw FileError(checkpoint_files(path).sidecar + ": hidden_sizes " +
                    join(ckpt.network->hidden_sizes()) + " do not match the learner's " +
                    join(config_.hidden_sizes));
  }
  if (ckpt.network->legal_actions_offset() != legal_offset_) {
    throw FileError(checkpoint_files(path).sidecar + ": legal_actions_offset " +
                    std::to_string(ckpt.network->legal_actions_offset()) +
                    " does not match the learner's " + std::to_string(legal_offset_) +
                    " (trained with another obs.action_mask)");
  }
  sync_q_network(online_, ckpt.network, 1.0);
  sync_q_network(target_, ckpt.network, 1.0);
  return ckpt.sidecar;
}

nlohmann::json D3QNLearner::load_mapped(const std::string& path, const ObservationLayout& layout) {
  const std::string sc_path = checkpoint_files(path).sidecar;
  D3QNCheckpoint ckpt = load_d3qn_checkpoint(path, -1, num_actions_);
  const std::string role = ckpt.sidecar.value("role", std::string());
  if (role != role_name(layout.role()))
    throw FileError(sc_path + ": a warm start for the " + role_name(layout.role()) +
                    " needs a checkpoint of that role (this one plays the " +
                    (role.empty() ? "?" : role) + ")");
  if (ckpt.network->hidden_sizes() != config_.hidden_sizes)
    throw FileError(sc_path + ": hidden_sizes " + join(ckpt.network->hidden_sizes()) +
                    " do not match the learner's " + join(config_.hidden_sizes));
  const ObservationLayout parent(layout.role(), spec_from_sidecar(ckpt.sidecar, sc_path));
  if (parent.size() != ckpt.network->obs_dim())
    throw FileError(sc_path +
                    ": observation layout in the sidecar does not match the network input");
  std::vector<int> column;  // input of the parent -> input here
  if (auto why = map_layout(parent, layout, &column))
    throw FileError(sc_path +
                    ": cannot map the parent's observation layout onto this one: " + *why);
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> dst = online_->parameters(), src = ckpt.network->parameters();
  if (dst.size() != src.size()) throw FileError(sc_path + ": architectures differ");
  for (size_t i = 0; i < dst.size(); ++i) {
    if (i == 0) {  // the first layer's weight [hidden, inputs]
      dst[i].zero_();
      for (int64_t from = 0; from < parent.size(); ++from)
        dst[i].select(1, column[from]).copy_(src[i].select(1, from));
    } else {
      dst[i].copy_(src[i]);
    }
  }
  sync_q_network(target_, online_, 1.0);
  return ckpt.sidecar;
}

void D3QNLearner::save_resume(const std::string& path, const nlohmann::json& caller_state) {
  nlohmann::json header = {{"format", "uavarena-d3qn-resume"},
                           {"obs_dim", obs_dim_},
                           {"num_actions", num_actions_},
                           {"hidden_sizes", config_.hidden_sizes},
                           {"legal_actions_offset", legal_offset_},
                           {"replay_capacity", config_.replay_capacity},
                           {"n_step", config_.n_step},
                           {"prioritized", config_.prioritized},
                           {"batch_size", config_.batch_size},
                           {"env_steps", env_steps_},
                           {"updates", updates_},
                           {"rng", rng_json(rng_)},
                           {"d3qn_config", config_.to_json()},
                           {"caller_state", caller_state}};
  std::string payload;
  put_section(payload, header.dump());
  put_section(payload, module_bytes(online_));
  put_section(payload, module_bytes(target_));
  {
    std::ostringstream out;
    torch::save(*optimizer_, out);
    put_section(payload, out.str());
  }
  std::string replay_state;
  replay_->serialize_state(replay_state);
  put_section(payload, replay_state);
  put_section(payload, replay_files_.write(*replay_, path));  // the new rows, before the root

  std::string file(kResumeMagic, sizeof kResumeMagic);
  put<uint32_t>(file, kResumeVersion);
  put<uint64_t>(file, payload.size());
  put<uint64_t>(file, fnv1a64(payload));
  file += payload;
  write_file_atomic(path, file);
  replay_files_.prune();
}

nlohmann::json D3QNLearner::load_resume(const std::string& path) {
  const std::string bytes = read_file(path);
  if (bytes.size() < kResumeHeaderBytes || std::memcmp(bytes.data(), kResumeMagic, 8) != 0)
    throw FileError(path + ": not a D3QN resume file (bad magic)");
  const char* p = bytes.data() + 8;
  const char* end = bytes.data() + bytes.size();
  const uint32_t version = get<uint32_t>(p, end);
  if (version != kResumeVersion && version != 1) {
    throw FileError(path + ": resume format version " + std::to_string(version) +
                    " is not supported (this build reads " + std::to_string(kResumeVersion) + ")");
  }
  const uint64_t payload_size = get<uint64_t>(p, end);
  const uint64_t payload_hash = get<uint64_t>(p, end);
  if (payload_size != bytes.size() - kResumeHeaderBytes) {
    throw FileError(path + ": truncated or padded (header says " + std::to_string(payload_size) +
                    " payload bytes, file has " +
                    std::to_string(bytes.size() - kResumeHeaderBytes) + ")");
  }
  const std::string payload = bytes.substr(kResumeHeaderBytes);
  if (fnv1a64(payload) != payload_hash) throw FileError(path + ": checksum mismatch (corrupt)");

  try {
    p = payload.data();
    end = payload.data() + payload.size();
    nlohmann::json header = nlohmann::json::parse(get_section(p, end));
    auto check = [&](const char* key, const nlohmann::json& mine) {
      if (!header.contains(key) || header[key] != mine) {
        throw std::runtime_error(std::string(key) + " is " +
                                 (header.contains(key) ? header[key].dump() : "missing") +
                                 " in the file but " + mine.dump() + " in this learner");
      }
    };
    check("format", "uavarena-d3qn-resume");
    check("obs_dim", obs_dim_);
    check("num_actions", num_actions_);
    check("hidden_sizes", config_.hidden_sizes);
    // Resume files older than the legal-action flags have none.
    if (!header.contains("legal_actions_offset")) header["legal_actions_offset"] = -1;
    check("legal_actions_offset", legal_offset_);
    check("replay_capacity", config_.replay_capacity);
    check("n_step", config_.n_step);
    check("prioritized", config_.prioritized);
    check("batch_size", config_.batch_size);

    QNetwork online = network_from_bytes(get_section(p, end), obs_dim_, num_actions_,
                                         config_.hidden_sizes, legal_offset_);
    QNetwork target = network_from_bytes(get_section(p, end), obs_dim_, num_actions_,
                                         config_.hidden_sizes, legal_offset_);
    for (auto& param : target->parameters()) param.requires_grad_(false);
    target->eval();
    auto optimizer = std::make_unique<torch::optim::Adam>(
        online->parameters(),
        torch::optim::AdamOptions(config_.learning_rate).eps(config_.adam_epsilon));
    {
      std::istringstream in(get_section(p, end));
      try {
        torch::load(*optimizer, in);
      } catch (const std::exception& e) {
        throw std::runtime_error("cannot load optimizer state: " + first_line(e.what()));
      }
    }
    auto replay = std::make_unique<ReplayBuffer>(
        config_.replay_capacity, obs_dim_, config_.n_step, config_.gamma, config_.prioritized,
        config_.per_alpha, config_.per_epsilon, replay_->labelled());
    ReplayFiles replay_files;
    {
      const std::string section = get_section(p, end);
      const char* rp = section.data();
      if (version == 1) {
        replay->deserialize(rp, section.data() + section.size());
      } else {
        replay->deserialize_state(rp, section.data() + section.size());
      }
      if (rp != section.data() + section.size())
        throw std::runtime_error("trailing bytes after replay state");
      if (version >= 2) replay_files.read(get_section(p, end), path, *replay);
    }
    std::mt19937_64 rng;
    {
      std::istringstream in(header.at("rng").get<std::string>());
      in >> rng;
      if (!in) throw std::runtime_error("invalid rng state");
    }
    const int64_t env_steps = header.at("env_steps").get<int64_t>();
    const int64_t updates = header.at("updates").get<int64_t>();
    nlohmann::json caller_state = header.value("caller_state", nlohmann::json::object());

    // Commit.
    online_ = online;
    target_ = target;
    optimizer_ = std::move(optimizer);
    replay_ = std::move(replay);
    replay_files_ = std::move(replay_files);
    rng_ = rng;
    env_steps_ = env_steps;
    updates_ = updates;
    return caller_state;
  } catch (const FileError&) {
    throw;
  } catch (const std::exception& e) {
    throw FileError(path + ": invalid resume file: " + e.what());
  }
}

// ---------------------------------------------------------------- policy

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

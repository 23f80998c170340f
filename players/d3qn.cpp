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
#include "core/atomic_file.h"
#include "players/binary_io.h"
#include "players/blas_info.h"
#include "players/compute_threads.h"
#include "players/replay_files.h"

namespace uavarena {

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

// The conservative term on the rows (D3QNConfig::conservative_weight): logsumexp of Q over
// the legal actions (the replayed one always counts: a demonstrator may have taken an action
// the flags call illegal) minus Q of the replayed action, averaged.
torch::Tensor D3QNLearner::conservative_loss(const torch::Tensor& q_all, const torch::Tensor& q,
                                             int64_t begin, int64_t rows) {
  torch::Tensor logits = q_all;
  if (legal_offset_ >= 0) {
    torch::Tensor legal =
        batch_obs_.narrow(0, begin, rows).narrow(1, legal_offset_, num_actions_) > 0.5f;
    legal.scatter_(1, batch_actions_.narrow(0, begin, rows).unsqueeze(1), true);
    logits = logits.masked_fill(legal.logical_not(), -1e9);
  }
  return (torch::logsumexp(logits, 1) - q).mean();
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
  if (config_.conservative_weight > 0)
    loss = loss + config_.conservative_weight * conservative_loss(q_all, q, begin, rows);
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

}  // namespace uavarena

// D3QN: dueling double deep Q-network, the learner both roles (collector, jammer) train with.
//
// Pieces, each usable on its own:
//   D3QNConfig    every hyperparameter, with defaults in the spirit of CleanRL / SB3 / Dopamine.
//   QNetwork      (players/q_network.h) ReLU MLP trunk, value head V(s), advantage head A(s,a),
//                 Q(s,a) = V(s) + A(s,a) - mean_a' A(s,a').
//   ReplayBuffer  fixed-capacity, allocated once; n-step returns assembled per stream;
//                 optional proportional prioritised replay over a sum-tree.
//   D3QNLearner   batched epsilon-greedy acting, one gradient step per update() (double-Q
//                 target, Huber loss, Adam, gradient-norm clipping), hard or Polyak target sync,
//                 checkpoints (weights + JSON sidecar) and bit-exact resume files.
//   D3QNPolicy    a loaded checkpoint as a greedy Policy for rollouts, leagues and analysis.
//
// Episode ends (see docs/model.md): a *terminated* transition (collision, arrival, and the
// deadline, because time left is in the observation) has no future, its target is the
// reward alone; a *truncated* one (cut from outside the agent's MDP: a training segment
// boundary, the jammer when the collector's episode ends) still bootstraps.
//
// Threads: constructing a D3QNLearner calls torch::set_num_threads(1) and limits OpenBLAS to
// one thread (both are process-wide settings). Each learner then computes on the thread that
// calls it, so M learners or M rollout threads use M cores and never oversubscribe the
// machine; this is also what makes update() bit-reproducible. One learner can use more cores
// through update shards (D3QNConfig::update_shards) run on a thread pool (set_thread_pool):
// each shard of the batch has its own forward and backward pass, and the gradients are summed
// in shard order, so the result depends on the shard count and never on the thread count.
// (Multi-threaded OpenBLAS was 3x slower on these small matrices and not reproducible.)
//
// Not thread-safe: one learner is driven by one thread at a time. D3QNPolicy::act may be
// called from several threads at once (it only reads the network).
#pragma once

#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>
#include <nlohmann/json.hpp>

#include "players/checkpoint_format.h"
#include "players/policy.h"
#include "players/q_network.h"
#include "players/replay_buffer.h"
#include "players/replay_files.h"

namespace torch::optim {
class Adam;
}

namespace uavarena {

class ThreadPool;

class D3QNLearner {
 public:
  // Builds online and target networks (identical, initialised from config.seed), Adam, and
  // the replay buffer (allocated here, once). Sets torch and OpenBLAS to one thread.
  // legal_actions_offset >= 0: observations carry legal-action flags there (see QNetwork);
  // acting, exploration and the double-Q argmax are then restricted to legal actions.
  D3QNLearner(int64_t obs_dim, int64_t num_actions, D3QNConfig config,
              int64_t legal_actions_offset = -1);
  ~D3QNLearner();
  D3QNLearner(const D3QNLearner&) = delete;
  D3QNLearner& operator=(const D3QNLearner&) = delete;

  // Epsilon-greedy actions for `count` rows of obs_dim floats: one forward pass for the
  // batch (skipped when every row explores). Each row draws u ~ U[0,1) from rng, and a
  // uniform (legal) action when u < epsilon. Throws std::runtime_error on non-finite Q-values.
  void act(const float* obs, int count, int32_t* actions, double epsilon, std::mt19937_64& rng);
  // argmax_a Q(obs, a) per row (ties: lowest index).
  void act_greedy(const float* obs, int count, int32_t* actions);
  // Q-values [count, num_actions] of the online network.
  void q_values(const float* obs, int count, float* q);

  // One transition of stream `env_index` (see ReplayBuffer::add). Counts one env step.
  // label: the teacher's action for obs (-1: none), kept with the row when the replay stores
  // labels.
  void add(int env_index, const float* obs, int32_t action, float reward, const float* next_obs,
           bool terminated, bool episode_ended, int32_t label = -1);
  // M transitions, row i from stream i: obs/next_obs [count, obs_dim], the rest [count].
  void add_batch(int count, const float* obs, const int32_t* actions, const float* rewards,
                 const float* next_obs, const uint8_t* terminated, const uint8_t* episode_ended);

  // Gradient updates the schedule calls for now: 0 before learning_starts (and before the
  // buffer holds a batch), then one per train_every env steps. Drive training with
  //   while (learner.updates_due() > 0) learner.update();
  int64_t updates_due() const;
  // The expert of the imitation loss (D3QNConfig::expert_weight): writes its action for
  // `count` observation rows. Called on every sampled batch while the weight is positive.
  using Expert = std::function<void(const float* obs, int count, int32_t* actions)>;
  void set_expert(Expert expert);
  // Instead of an expert queried on the batch, the imitation loss takes the label stored with
  // each row (add's `label`), for a teacher that needs more than the observation (a
  // privileged one: players/lookahead_teacher.h). Call before the first add and before
  // load_resume. A row added with label -1 has none: the imitation loss is the mean over the
  // batch's labelled rows.
  void use_stored_labels();
  // Weight of the imitation loss at the current env step (0 when off or decayed).
  double expert_weight() const;

  // Runs the update's batch shards (D3QNConfig::update_shards) on `pool`'s threads; nullptr
  // (the default) runs them on the calling thread. Not owned; the results are the same.
  void set_thread_pool(ThreadPool* pool) { pool_ = pool; }

  // One gradient step on a sampled batch; returns the (importance-weighted) Huber loss, plus
  // the weighted imitation loss when there is an expert.
  // Throws std::runtime_error, leaving the weights untouched, if the loss, Q-values or
  // gradient norm are non-finite (keep the last good checkpoint). Requires a batch in replay.
  double update();
  // True when every parameter of the online network is finite (checked before a checkpoint
  // is written, so a diverged learner never overwrites the last good one).
  bool weights_finite();

  // The TD targets y = r + bootstrap * Q_target(s', argmax_a Q_online(s', a)), shapes [B].
  torch::Tensor td_targets(const torch::Tensor& rewards, const torch::Tensor& next_obs,
                           const torch::Tensor& bootstrap);
  // Copies online into target (tau = 1) or blends (config tau); called by update() on schedule.
  void sync_target();

  // Linear epsilon schedule at an env step; epsilon() at the current env step.
  double epsilon_at(int64_t env_step) const;
  double epsilon() const { return epsilon_at(env_steps_); }
  // PER importance exponent at the current env step.
  double per_beta() const;

  int64_t env_steps() const { return env_steps_; }
  int64_t updates() const { return updates_; }
  int64_t obs_dim() const { return obs_dim_; }
  int64_t num_actions() const { return num_actions_; }
  int64_t legal_actions_offset() const { return legal_offset_; }
  const D3QNConfig& config() const { return config_; }
  QNetwork& online() { return online_; }
  QNetwork& target() { return target_; }
  ReplayBuffer& replay() { return *replay_; }

  // Checkpoint for acting: weights (torch archive of the online network) and a JSON sidecar.
  // `path` names the weights file ("run/collector.pt" -> sidecar "run/collector.json") or a
  // directory ("run" -> run/policy.pt, run/policy.json); see checkpoint_files(). The sidecar
  // holds the caller's fields (observation layout, action set, scenario ...) plus, overriding
  // any of the same name: format, format_version, obs_dim, num_actions, hidden_sizes,
  // env_steps, updates, d3qn_config, weights_file, weights_bytes, weights_fnv1a64.
  // Both files are written atomically, weights first. Throws FileError.
  void save(const std::string& path, const nlohmann::json& sidecar = nlohmann::json::object());
  // Loads checkpoint weights into the online and target networks (a warm start); counters,
  // optimizer and replay are unchanged. Validates as load_d3qn_checkpoint, and that the
  // architecture matches this learner. Returns the sidecar. Throws FileError.
  nlohmann::json load(const std::string& path);
  // A warm start across layouts: loads a checkpoint whose observation layout (from its
  // sidecar) may be narrower than `layout`, this learner's. Every block of the parent's layout
  // must be in `layout` with the same fields and at least as many records; its first-layer
  // columns are copied there and every other input's weights are 0, so the network computes
  // what the parent did on the inputs it had. Deeper layers are copied as they are. A parent
  // of the same layout loads as load() does. Throws FileError naming the file and the block
  // that cannot be mapped, or the mismatch of role, actions or hidden sizes.
  nlohmann::json load_mapped(const std::string& path, const ObservationLayout& layout);

  // Resume file for --resume: both networks, Adam state, counters, the sampling rng, the
  // replay's state (pending n-step steps and priorities included) and the index of its rows,
  // and `caller_state` (e.g. the training loop's own rng and world seeds). The rows go to
  // segment files in "<stem>.replay/" beside it, only those added since the last save
  // (players/replay_files.h). Loading it into a learner built with the same config continues
  // bit-exactly. Written atomically, checksummed; the segments are checksummed too.
  void save_resume(const std::string& path,
                   const nlohmann::json& caller_state = nlohmann::json::object());
  // Restores a resume file; returns the caller_state. Throws FileError naming the file when
  // it is missing, truncated, corrupt, or from a learner of another shape or replay layout;
  // the learner is unchanged then.
  nlohmann::json load_resume(const std::string& path);

 private:
  // The expert's actions on the sampled batch, into batch_expert_actions_.
  void label_batch_with_expert();
  // The large-margin imitation loss of batch rows [begin, begin + rows), given their Q-values.
  torch::Tensor imitation_loss(const torch::Tensor& q_all, int64_t begin, int64_t rows);
  // The conservative term of rows [begin, begin + rows), given all their Q-values and those
  // of their replayed actions.
  torch::Tensor conservative_loss(const torch::Tensor& q_all, const torch::Tensor& q, int64_t begin,
                                  int64_t rows);
  // td_targets with `chooser` (online_ or an update shard's copy of it) taking the argmax.
  torch::Tensor td_targets(QNetwork& chooser, const torch::Tensor& rewards,
                           const torch::Tensor& next_obs, const torch::Tensor& bootstrap);
  // One shard of update(): loss of batch rows [begin, begin + rows) scaled by rows / batch,
  // and, when it is finite, its backward pass into `net`'s gradients.
  struct ShardResult {
    double loss = 0;
    bool q_finite = true, targets_finite = true;
    std::exception_ptr error;  // thrown on a pool thread, rethrown by update()
  };
  ShardResult update_shard(QNetwork& net, int64_t begin, int64_t rows, double expert_weight);
  // Uniform among the legal actions of an observation row (any action if none is legal).
  int32_t random_legal_action(const float* row, std::mt19937_64& rng) const;

  int64_t obs_dim_, num_actions_, legal_offset_;
  D3QNConfig config_;
  QNetwork online_{nullptr}, target_{nullptr};
  // Copies of online_ for update shards 1.. (shard 0 is online_), refreshed every update.
  std::vector<QNetwork> shard_networks_;
  std::vector<ShardResult> shard_results_;
  ThreadPool* pool_ = nullptr;
  std::unique_ptr<torch::optim::Adam> optimizer_;
  std::unique_ptr<ReplayBuffer> replay_;
  ReplayFiles replay_files_;  // the segment files of the last resume file written or read
  std::mt19937_64 rng_;
  int64_t env_steps_ = 0, updates_ = 0;
  // Preallocated batch staging, gathered into from replay every update.
  torch::Tensor batch_obs_, batch_next_obs_, batch_actions_, batch_rewards_, batch_bootstrap_,
      batch_weights_;
  std::vector<int64_t> batch_slots_;
  std::vector<float> batch_abs_td_;
  Expert expert_;
  std::vector<int32_t> expert_actions_;
  torch::Tensor batch_expert_actions_;
  int64_t labelled_rows_ = 0;  // stored labels: rows of the batch that have one
};

// A validated checkpoint: the network (eval mode) and its sidecar.
struct D3QNCheckpoint {
  QNetwork network{nullptr};
  nlohmann::json sidecar;
};
// Reads and validates a checkpoint: both files exist, the sidecar is a uavarena D3QN sidecar
// of a known format_version with obs_dim / num_actions / hidden_sizes, the weights file has
// the size and FNV-1a checksum the sidecar records, and it loads into that architecture.
// expected_obs_dim / expected_num_actions, when >= 0, must match. Throws FileError whose
// message names the offending file and the problem.
D3QNCheckpoint load_d3qn_checkpoint(const std::string& path, int64_t expected_obs_dim = -1,
                                    int64_t expected_num_actions = -1);

// A checkpoint as a greedy Policy (argmax Q, ties to the lowest index). Name "d3qn:<path>".
class D3QNPolicy : public Policy {
 public:
  // Loads and validates `path` (see load_d3qn_checkpoint); throws FileError.
  explicit D3QNPolicy(const std::string& path, int64_t expected_obs_dim = -1,
                      int64_t expected_num_actions = -1);
  // Wraps a copy of a network (e.g. a learner's online net as a frozen snapshot).
  D3QNPolicy(QNetwork& network, std::string name);

  std::string name() const override { return name_; }
  // Throws std::invalid_argument if obs_dim differs from the network's.
  void act(const float* observations, int count, int obs_dim, int32_t* actions) override;
  void q_values(const float* observations, int count, float* q);
  // The sidecar's "observation_spec" object ({"max_uavs", "max_devices", "max_obstacles",
  // "jammer_history", "max_peers"}; missing keys take ObservationSpec's defaults), if any.
  std::optional<ObservationSpec> observation_spec() const override { return spec_; }

  int64_t obs_dim() const { return network_->obs_dim(); }
  int64_t num_actions() const { return network_->num_actions(); }
  const nlohmann::json& sidecar() const { return sidecar_; }
  // The network itself (its named parameters are what `uavarena` exports for Python).
  QNetwork& network() { return network_; }

 private:
  QNetwork network_{nullptr};
  nlohmann::json sidecar_;
  std::string name_;
  std::optional<ObservationSpec> spec_;
};

}  // namespace uavarena

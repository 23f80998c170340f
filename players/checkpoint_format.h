// The LibTorch-free parts of a D3QN checkpoint: the hyperparameters (D3QNConfig), the two
// file names of a checkpoint, its checksum, and the validation of a sidecar's text. Kept free
// of LibTorch so that the sidecar validation can be fuzzed on its own (fuzz/fuzz_sidecar.cpp)
// and so that configs and manifests can be read without loading LibTorch.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "arena/observation.h"
#include "arena/scenario_config.h"

namespace uavarena {

// All hyperparameters. Counts of "env steps" count transitions (one per stream per step of
// the vectorised worlds), so M worlds advance env steps by M per vector step.
struct D3QNConfig {
  // Network.
  std::vector<int64_t> hidden_sizes{256, 256};  // ReLU trunk widths; empty = heads on the input
  // Optimisation.
  double learning_rate = 5e-4;   // Adam step size
  double adam_epsilon = 1e-8;    // Adam denominator epsilon (Dopamine's Rainbow uses 1.5e-4)
  double gamma = 0.99;           // discount per env step
  int64_t batch_size = 64;       // transitions per gradient step
  double huber_delta = 1.0;      // Huber loss: quadratic for |TD error| <= delta, linear beyond
  double grad_norm_clip = 10.0;  // max global L2 norm of the gradient; <= 0 disables clipping
  // The batch is split into this many equal shards, each with its own forward and backward
  // pass (on its own thread when the learner has a thread pool), and their gradients are
  // summed in shard order. The result depends on the shard count (float sums in another
  // order), never on the thread count; 1 is the plain update.
  int64_t update_shards = 1;
  // Replay and update schedule.
  int64_t replay_capacity = 100000;  // transitions kept; the oldest is overwritten when full
  int64_t learning_starts = 5000;    // env steps collected before the first update
  int64_t train_every = 4;           // env steps per gradient update (see updates_due())
  // Target network: every `target_update_interval` updates, target <- tau*online +
  // (1-tau)*target. tau = 1 is the classic hard copy; tau < 1 with interval 1 is Polyak.
  int64_t target_update_interval = 1000;  // updates between target syncs
  double target_tau = 1.0;                // 1 = hard copy; in (0, 1) = Polyak averaging
  // n-step returns: R = r_t + gamma r_{t+1} + ... + gamma^{n-1} r_{t+n-1}, bootstrapping
  // with gamma^n; cut short at episode ends. 1 = ordinary one-step TD.
  int n_step = 1;
  // Proportional prioritised replay (Schaul et al. 2016).
  bool prioritized = false;           // false = uniform sampling
  double per_alpha = 0.6;             // priority exponent: P(i) ~ (|delta_i| + eps)^alpha
  double per_beta_start = 0.4;        // importance-sampling exponent, annealed linearly to 1
  int64_t per_beta_anneal_steps = 0;  // env steps to reach beta = 1; 0 = total_env_steps
  double per_epsilon = 1e-6;          // added to |TD error| so no priority is zero
  // Exploration: epsilon decays linearly from start to end over the decay period, then stays.
  double epsilon_start = 1.0;           // epsilon at env step 0
  double epsilon_end = 0.05;            // epsilon after the decay period
  double epsilon_decay_fraction = 0.1;  // decay period as a fraction of total_env_steps ...
  int64_t epsilon_decay_steps = 0;      // ... or, when > 0, in env steps (takes precedence)
  int64_t total_env_steps = 1000000;    // training budget; the base of the fractions above
  // Imitation of an expert on replayed states, DQfD's large-margin loss (Hester et al. 2018):
  //   loss += w * mean_i [ max_a (Q(s_i, a) + margin [a != a_E(s_i)]) - Q(s_i, a_E(s_i)) ],
  // the max over legal actions, a_E from the expert the learner is given (set_expert). The
  // weight w starts at expert_weight and, when expert_decay_steps > 0, falls linearly to 0
  // over that many env steps. 0 = off.
  double expert_weight = 0.0;
  double expert_margin = 0.8;
  int64_t expert_decay_steps = 0;
  // Weight of the TD loss. 1 is DQN; 0 leaves only the imitation loss (supervised distillation
  // of the expert, as DAgger does when the learner flies), which needs expert_weight > 0.
  double td_weight = 1.0;
  // Weight w of a conservative term (CQL(H), Kumar et al. 2020) added to the loss:
  // w * mean over the batch of [logsumexp over legal actions of Q(s, .) - Q(s, a_replayed)].
  // It pushes down the actions the replay does not support, which TD alone never corrects:
  // without it, TD on the narrow replay of an imitation-trained collector re-ranks its actions
  // by extrapolation and the collector collapses once the imitation weight reaches 0
  // (docs/results.md, "Why TD alone undoes the imitation-trained collectors"). 0 = off.
  double conservative_weight = 0.0;
  // Randomness: network initialisation and replay sampling (acting takes the caller's rng).
  uint64_t seed = 1;

  // Throws std::invalid_argument naming the first field out of range.
  void validate() const;
  // The fields as JSON (for sidecars and logs).
  nlohmann::json to_json() const;
};

// FNV-1a 64-bit hash of a byte string (the checkpoint checksum), and as 16 hex digits.
uint64_t fnv1a64(const std::string& bytes);
std::string hex64(uint64_t value);

// The two files of a checkpoint. "x.pt" or "x.json" -> {x.pt, x.json}; anything else is a
// directory -> {dir/policy.pt, dir/policy.json}.
struct CheckpointFiles {
  std::string weights;
  std::string sidecar;
};
CheckpointFiles checkpoint_files(const std::string& path);

// Copies a checkpoint (weights and sidecar) to `to_weights`, each file written atomically, the
// sidecar's weights_file renamed. Throws FileError naming a file that cannot be read or
// written, or a sidecar that is not JSON.
void copy_checkpoint(const std::string& from, const std::string& to_weights);

// The sidecar format this build writes and reads.
inline constexpr const char* kCheckpointFormat = "uavarena-d3qn";
inline constexpr int kCheckpointVersion = 1;

// Plausibility bounds of a sidecar's architecture (far above anything uavarena trains; they
// keep a corrupt or hostile sidecar from asking for gigabytes before the weights are read).
inline constexpr int64_t kMaxObsDim = 1 << 20;
inline constexpr int64_t kMaxActions = 1 << 16;
inline constexpr int64_t kMaxHiddenWidth = 1 << 16;
inline constexpr size_t kMaxHiddenLayers = 64;

// What a valid sidecar says about its weights file.
struct SidecarInfo {
  nlohmann::json json;  // the whole sidecar (an object)
  int64_t obs_dim = 0, num_actions = 0;
  std::vector<int64_t> hidden_sizes;
  int64_t legal_actions_offset = -1;  // -1 (or absent): the input has no legal-action flags
  int64_t weights_bytes = 0;          // size of the weights file it describes
  std::string weights_fnv1a64;        // its checksum, 16 hex digits
  int64_t parameter_count = 0;        // floats the architecture holds (weights file >= 4x this)
};

// Validates the text of a sidecar (`sidecar_path` only names it in messages): JSON object,
// "format" and "format_version", positive and plausible obs_dim / num_actions / hidden_sizes,
// weights_bytes large enough for the architecture's parameters, a 16-hex-digit checksum;
// expected_obs_dim / expected_num_actions, when >= 0, must match. Throws FileError whose
// message names the file and the problem; never anything else.
SidecarInfo parse_checkpoint_sidecar(const std::string& text, const std::string& sidecar_path,
                                     int64_t expected_obs_dim = -1,
                                     int64_t expected_num_actions = -1);

// The observation layout a sidecar names ("observation_spec": max_uavs, max_devices,
// max_obstacles, jammer_history, max_peers; integers in 0..kMaxSpecCount). With `require_all`
// every field must be present; otherwise missing ones keep ObservationSpec's defaults.
// Throws FileError naming `path`.
inline constexpr int kMaxSpecCount = 100000;
ObservationSpec spec_from_sidecar(const nlohmann::json& sidecar, const std::string& path,
                                  bool require_all = true);

// Checks that a checkpoint (its sidecar, and the obs_dim / num_actions of its network) can
// play `role` in `scenario`: the sidecar's role, an observation layout whose size is obs_dim,
// the scenario's velocity-set size, and enough device slots for iot.count. Throws FileError
// naming `path` and the mismatch.
void check_sidecar_plays(const nlohmann::json& sidecar, int64_t obs_dim, int64_t num_actions,
                         Role role, const ScenarioConfig& scenario, const std::string& path);

}  // namespace uavarena

// Replay for the D3QN learner (players/d3qn.h): a fixed-capacity transition store with n-step
// returns per stream and optional proportional prioritised replay. LibTorch-free.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <string_view>
#include <vector>

namespace uavarena {

// Fixed-capacity transition store. Transitions arrive one env step at a time per stream
// (a world, or a world x agent slot); each stream keeps its last n-1 steps pending until
// their n-step return is known, and flushes them when the episode ends. Stored rows are
// (obs, action, return, next_obs, terminated, discount) with discount = gamma^k for the k
// steps summed into the return; the learner's target is
//   y = return + (terminated ? 0 : discount) * Q_target(next_obs, argmax_a Q_online(next_obs, a)).
class ReplayBuffer {
 public:
  // labelled: each row also stores a teacher's action for its observation (the label of
  // the step's add), for an imitation loss toward a teacher that the learner cannot query
  // later (a privileged one, players/lookahead_teacher.h).
  ReplayBuffer(int64_t capacity, int64_t obs_dim, int n_step, double gamma, bool prioritized,
               double per_alpha, double per_epsilon, bool labelled = false);

  // One env step of stream `stream`: obs, action, reward, next_obs (for the final step of an
  // episode: the final observation, not the auto-reset one), terminated (true terminal: no
  // bootstrap), episode_ended (terminated or truncated: flush the stream's pending steps).
  // label: the teacher's action for obs (stored only in a labelled buffer).
  void add(int stream, const float* obs, int32_t action, float reward, const float* next_obs,
           bool terminated, bool episode_ended, int32_t label = -1);

  int64_t size() const { return size_; }
  int64_t capacity() const { return capacity_; }
  int64_t obs_dim() const { return obs_dim_; }
  int n_step() const { return n_step_; }
  bool prioritized() const { return prioritized_; }
  bool labelled() const { return labelled_; }
  // Rows written so far, including overwritten ones; row i lives at slot i % capacity.
  int64_t total_added() const { return total_added_; }

  struct Row {
    const float* obs;
    int32_t action;
    float reward;  // the (n-step) discounted return
    const float* next_obs;
    bool terminated;
    float discount;  // gamma^k, k = steps summed into `reward`
  };
  Row row(int64_t slot) const;

  // Uniform sampling with replacement: `batch` slots.
  void sample_uniform(int64_t batch, std::mt19937_64& rng, int64_t* slots) const;
  // Stratified proportional sampling; also writes importance weights
  // w_i = (N P(i))^-beta / max_j (N P(j))^-beta (max over the whole buffer).
  void sample_prioritized(int64_t batch, double beta, std::mt19937_64& rng, int64_t* slots,
                          float* weights) const;
  // Sets the priority of each slot to (|td| + eps)^alpha.
  void update_priorities(const int64_t* slots, const float* abs_td, int64_t count);
  // Priority^alpha of a slot (0 when prioritized is false).
  double priority(int64_t slot) const;

  // Copies rows into batch arrays: obs/next_obs [count, obs_dim], bootstrap = discount or 0.
  void gather(const int64_t* slots, int64_t count, float* obs, int64_t* actions, float* rewards,
              float* next_obs, float* bootstrap) const;
  // The stored labels of the slots (a labelled buffer only).
  void gather_labels(const int64_t* slots, int64_t count, int64_t* labels) const;

  // Binary (de)serialisation of the whole state, pending n-step steps and priorities included
  // (the replay section of a version-1 resume file).
  void serialize(std::string& out) const;
  // Reads what serialize wrote; throws std::runtime_error on a mismatch or a short buffer.
  void deserialize(const char*& data, const char* end);

  // The same in two parts, so that a checkpoint writes only what changed (players/replay_files.h):
  // the state (counters, pending n-step steps, priorities), small and written whole, and the
  // stored rows, which never change once written. Rows are numbered by order of addition;
  // rows [live_first(), total_added()) are stored.
  int64_t live_first() const { return total_added_ - size_; }
  void serialize_state(std::string& out) const;
  // Restores the state; read_rows must then restore rows [live_first(), total_added()).
  void deserialize_state(const char*& data, const char* end);
  // Rows [first, last), within one pass of the ring (their slots are consecutive), as views of
  // the column arrays: obs, next_obs, actions, rewards, discounts, terminated (and labels in a
  // labelled buffer).
  std::vector<std::string_view> row_blocks(int64_t first, int64_t last) const;
  // Bytes per row of each of those columns, in the same order.
  std::vector<size_t> column_bytes() const;
  // Copies rows [first, last) (one pass of the ring) from blocks laid out as row_blocks.
  void read_rows(int64_t first, int64_t last, const char*& data, const char* end);

 private:
  struct Stream {
    std::vector<float> obs;  // n_step rows
    std::vector<int32_t> actions;
    std::vector<float> rewards;
    std::vector<int32_t> labels;  // labelled buffers only
    int length = 0;               // pending steps
    int head = 0;                 // ring index of the oldest pending step
  };
  void emit(Stream& s, int first, int count, const float* next_obs, bool terminated);
  void put_counters(std::string& out) const;
  void get_counters(const char*& data, const char* end);
  void put_pending_and_priorities(std::string& out) const;
  void get_pending_and_priorities(const char*& data, const char* end);
  void set_priority(int64_t slot, double p_alpha);

  int64_t capacity_, obs_dim_;
  int n_step_;
  double gamma_;
  bool prioritized_;
  double alpha_, per_eps_;
  bool labelled_;
  int64_t size_ = 0, next_ = 0, total_added_ = 0;
  std::vector<float> obs_, next_obs_, rewards_, discounts_;
  std::vector<int32_t> actions_, labels_;
  std::vector<uint8_t> terminated_;
  std::vector<Stream> streams_;
  // Sum-tree and min-tree over priority^alpha: leaves at [tree_size_, 2 tree_size_).
  int64_t tree_size_ = 0;
  std::vector<double> sum_tree_, min_tree_;
  double max_priority_ = 1.0;  // raw |td| + eps; new rows get max_priority_^alpha
};

}  // namespace uavarena

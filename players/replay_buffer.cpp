#include "players/replay_buffer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "players/binary_io.h"

namespace uavarena {

using binary::get;
using binary::get_array;
using binary::put;
using binary::put_array;

ReplayBuffer::ReplayBuffer(int64_t capacity, int64_t obs_dim, int n_step, double gamma,
                           bool prioritized, double per_alpha, double per_epsilon, bool labelled)
    : capacity_(capacity),
      obs_dim_(obs_dim),
      n_step_(n_step),
      gamma_(gamma),
      prioritized_(prioritized),
      alpha_(per_alpha),
      per_eps_(per_epsilon),
      labelled_(labelled) {
  if (capacity <= 0 || obs_dim <= 0 || n_step < 1)
    throw std::invalid_argument("ReplayBuffer: capacity, obs_dim and n_step must be positive");
  obs_.assign(static_cast<size_t>(capacity * obs_dim), 0.0f);
  next_obs_.assign(static_cast<size_t>(capacity * obs_dim), 0.0f);
  rewards_.assign(capacity, 0.0f);
  discounts_.assign(capacity, 0.0f);
  actions_.assign(capacity, 0);
  terminated_.assign(capacity, 0);
  if (labelled_) labels_.assign(capacity, -1);
  if (prioritized_) {
    tree_size_ = 1;
    while (tree_size_ < capacity_) tree_size_ *= 2;
    sum_tree_.assign(2 * tree_size_, 0.0);
    min_tree_.assign(2 * tree_size_, std::numeric_limits<double>::infinity());
  }
}

void ReplayBuffer::set_priority(int64_t slot, double p_alpha) {
  int64_t i = slot + tree_size_;
  sum_tree_[i] = p_alpha;
  min_tree_[i] = p_alpha;
  for (i /= 2; i >= 1; i /= 2) {
    sum_tree_[i] = sum_tree_[2 * i] + sum_tree_[2 * i + 1];
    min_tree_[i] = std::min(min_tree_[2 * i], min_tree_[2 * i + 1]);
  }
}

double ReplayBuffer::priority(int64_t slot) const {
  return prioritized_ ? sum_tree_[slot + tree_size_] : 0.0;
}

void ReplayBuffer::emit(Stream& s, int first, int count, const float* next_obs, bool terminated) {
  double ret = 0.0, discount = 1.0;
  for (int k = 0; k < count; ++k) {
    ret += discount * s.rewards[(first + k) % n_step_];
    discount *= gamma_;
  }
  const int64_t slot = next_;
  std::memcpy(&obs_[slot * obs_dim_], &s.obs[static_cast<size_t>(first) * obs_dim_],
              sizeof(float) * obs_dim_);
  std::memcpy(&next_obs_[slot * obs_dim_], next_obs, sizeof(float) * obs_dim_);
  actions_[slot] = s.actions[first];
  rewards_[slot] = static_cast<float>(ret);
  discounts_[slot] = static_cast<float>(discount);
  terminated_[slot] = terminated ? 1 : 0;
  if (labelled_) labels_[slot] = s.labels[first];
  if (prioritized_) set_priority(slot, std::pow(max_priority_, alpha_));
  next_ = (next_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
  ++total_added_;
}

void ReplayBuffer::add(int stream, const float* obs, int32_t action, float reward,
                       const float* next_obs, bool terminated, bool episode_ended, int32_t label) {
  if (stream < 0) throw std::invalid_argument("ReplayBuffer::add: negative stream index");
  if (static_cast<size_t>(stream) >= streams_.size()) streams_.resize(stream + 1);
  Stream& s = streams_[stream];
  if (s.obs.empty()) {
    s.obs.assign(static_cast<size_t>(n_step_) * obs_dim_, 0.0f);
    s.actions.assign(n_step_, 0);
    s.rewards.assign(n_step_, 0.0f);
    if (labelled_) s.labels.assign(n_step_, -1);
  }
  const int idx = (s.head + s.length) % n_step_;
  std::memcpy(&s.obs[static_cast<size_t>(idx) * obs_dim_], obs, sizeof(float) * obs_dim_);
  s.actions[idx] = action;
  s.rewards[idx] = reward;
  if (labelled_) s.labels[idx] = label;
  ++s.length;
  episode_ended = episode_ended || terminated;
  if (s.length == n_step_) {
    emit(s, s.head, s.length, next_obs, terminated);
    s.head = (s.head + 1) % n_step_;
    --s.length;
  }
  if (episode_ended) {
    while (s.length > 0) {
      emit(s, s.head, s.length, next_obs, terminated);
      s.head = (s.head + 1) % n_step_;
      --s.length;
    }
    s.head = 0;
  }
}

ReplayBuffer::Row ReplayBuffer::row(int64_t slot) const {
  if (slot < 0 || slot >= size_) throw std::out_of_range("ReplayBuffer::row: slot out of range");
  return {&obs_[slot * obs_dim_],      actions_[slot],         rewards_[slot],
          &next_obs_[slot * obs_dim_], terminated_[slot] != 0, discounts_[slot]};
}

void ReplayBuffer::sample_uniform(int64_t batch, std::mt19937_64& rng, int64_t* slots) const {
  if (size_ == 0) throw std::logic_error("ReplayBuffer: sampling from an empty buffer");
  std::uniform_int_distribution<int64_t> pick(0, size_ - 1);
  for (int64_t i = 0; i < batch; ++i) slots[i] = pick(rng);
}

void ReplayBuffer::sample_prioritized(int64_t batch, double beta, std::mt19937_64& rng,
                                      int64_t* slots, float* weights) const {
  if (!prioritized_) throw std::logic_error("ReplayBuffer: not a prioritised buffer");
  if (size_ == 0) throw std::logic_error("ReplayBuffer: sampling from an empty buffer");
  const double total = sum_tree_[1];
  const double segment = total / static_cast<double>(batch);
  const double n = static_cast<double>(size_);
  const double max_weight = std::pow(n * min_tree_[1] / total, -beta);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int64_t b = 0; b < batch; ++b) {
    double prefix = segment * (static_cast<double>(b) + uniform(rng));
    int64_t i = 1;
    while (i < tree_size_) {
      if (prefix < sum_tree_[2 * i]) {
        i = 2 * i;
      } else {
        prefix -= sum_tree_[2 * i];
        i = 2 * i + 1;
      }
    }
    int64_t slot = std::min(i - tree_size_, size_ - 1);
    slots[b] = slot;
    const double p = sum_tree_[slot + tree_size_] / total;
    weights[b] = static_cast<float>(std::pow(n * p, -beta) / max_weight);
  }
}

void ReplayBuffer::update_priorities(const int64_t* slots, const float* abs_td, int64_t count) {
  if (!prioritized_) return;
  for (int64_t i = 0; i < count; ++i) {
    const double p = static_cast<double>(abs_td[i]) + per_eps_;
    max_priority_ = std::max(max_priority_, p);
    set_priority(slots[i], std::pow(p, alpha_));
  }
}

void ReplayBuffer::gather(const int64_t* slots, int64_t count, float* obs, int64_t* actions,
                          float* rewards, float* next_obs, float* bootstrap) const {
  const size_t row_bytes = sizeof(float) * obs_dim_;
  for (int64_t i = 0; i < count; ++i) {
    const int64_t s = slots[i];
    std::memcpy(obs + i * obs_dim_, &obs_[s * obs_dim_], row_bytes);
    std::memcpy(next_obs + i * obs_dim_, &next_obs_[s * obs_dim_], row_bytes);
    actions[i] = actions_[s];
    rewards[i] = rewards_[s];
    bootstrap[i] = terminated_[s] ? 0.0f : discounts_[s];
  }
}

void ReplayBuffer::gather_labels(const int64_t* slots, int64_t count, int64_t* labels) const {
  if (!labelled_) throw std::logic_error("ReplayBuffer: labels asked of an unlabelled buffer");
  for (int64_t i = 0; i < count; ++i) labels[i] = labels_[slots[i]];
}

void ReplayBuffer::put_counters(std::string& out) const {
  put<int64_t>(out, capacity_);
  put<int64_t>(out, obs_dim_);
  put<int32_t>(out, n_step_);
  put<uint8_t>(out, prioritized_ ? 1 : 0);
  put<int64_t>(out, size_);
  put<int64_t>(out, next_);
  put<int64_t>(out, total_added_);
  if (labelled_) put<uint8_t>(out, 1);  // unlabelled buffers keep the format they always had
}

void ReplayBuffer::get_counters(const char*& data, const char* end) {
  auto check = [](const char* what, int64_t file, int64_t mine) {
    if (file != mine) {
      throw std::runtime_error(std::string("replay ") + what + " is " + std::to_string(file) +
                               " in the file but " + std::to_string(mine) + " in this learner");
    }
  };
  check("capacity", get<int64_t>(data, end), capacity_);
  check("obs_dim", get<int64_t>(data, end), obs_dim_);
  check("n_step", get<int32_t>(data, end), n_step_);
  check("prioritized", get<uint8_t>(data, end), prioritized_ ? 1 : 0);
  size_ = get<int64_t>(data, end);
  next_ = get<int64_t>(data, end);
  total_added_ = get<int64_t>(data, end);
  if (labelled_ && get<uint8_t>(data, end) != 1)
    throw std::runtime_error(
        "replay has no teacher labels in the file but this learner needs them");
  if (size_ < 0 || size_ > capacity_ || next_ < 0 || next_ >= capacity_ || total_added_ < size_ ||
      next_ != total_added_ % capacity_)
    throw std::runtime_error("replay counters out of range");
}

void ReplayBuffer::put_pending_and_priorities(std::string& out) const {
  put<uint64_t>(out, streams_.size());
  for (const Stream& s : streams_) {
    put<int32_t>(out, s.length);
    for (int k = 0; k < s.length; ++k) {
      const int idx = (s.head + k) % n_step_;
      put_array(out, &s.obs[static_cast<size_t>(idx) * obs_dim_], obs_dim_);
      put<int32_t>(out, s.actions[idx]);
      put<float>(out, s.rewards[idx]);
      if (labelled_) put<int32_t>(out, s.labels[idx]);
    }
  }
  if (prioritized_) {
    put_array(out, &sum_tree_[tree_size_], size_);
    put<double>(out, max_priority_);
  }
}

void ReplayBuffer::get_pending_and_priorities(const char*& data, const char* end) {
  const uint64_t num_streams = get<uint64_t>(data, end);
  if (num_streams > (1u << 24)) throw std::runtime_error("replay stream count out of range");
  streams_.assign(num_streams, Stream{});
  for (Stream& s : streams_) {
    s.length = get<int32_t>(data, end);
    if (s.length < 0 || s.length >= n_step_)
      throw std::runtime_error("replay pending n-step length out of range");
    s.obs.assign(static_cast<size_t>(n_step_) * obs_dim_, 0.0f);
    s.actions.assign(n_step_, 0);
    s.rewards.assign(n_step_, 0.0f);
    if (labelled_) s.labels.assign(n_step_, -1);
    for (int k = 0; k < s.length; ++k) {
      get_array(data, end, &s.obs[static_cast<size_t>(k) * obs_dim_], obs_dim_);
      s.actions[k] = get<int32_t>(data, end);
      s.rewards[k] = get<float>(data, end);
      if (labelled_) s.labels[k] = get<int32_t>(data, end);
    }
  }
  if (prioritized_) {
    std::fill(sum_tree_.begin(), sum_tree_.end(), 0.0);
    std::fill(min_tree_.begin(), min_tree_.end(), std::numeric_limits<double>::infinity());
    get_array(data, end, &sum_tree_[tree_size_], size_);
    for (int64_t i = 0; i < size_; ++i) min_tree_[tree_size_ + i] = sum_tree_[tree_size_ + i];
    for (int64_t i = tree_size_ - 1; i >= 1; --i) {
      sum_tree_[i] = sum_tree_[2 * i] + sum_tree_[2 * i + 1];
      min_tree_[i] = std::min(min_tree_[2 * i], min_tree_[2 * i + 1]);
    }
    max_priority_ = get<double>(data, end);
  }
}

void ReplayBuffer::serialize(std::string& out) const {
  put_counters(out);
  // Slots [0, size_): before the ring first wraps these are rows [0, size_), after it every slot.
  for (std::string_view block : row_blocks(0, size_)) out.append(block);
  put_pending_and_priorities(out);
}

void ReplayBuffer::deserialize(const char*& data, const char* end) {
  get_counters(data, end);
  read_rows(0, size_, data, end);
  get_pending_and_priorities(data, end);
}

void ReplayBuffer::serialize_state(std::string& out) const {
  put_counters(out);
  put_pending_and_priorities(out);
}

void ReplayBuffer::deserialize_state(const char*& data, const char* end) {
  get_counters(data, end);
  get_pending_and_priorities(data, end);
}

namespace {

// The slots of rows [first, last) of one pass of the ring: [first % capacity, + count).
int64_t first_slot(int64_t first, int64_t last, int64_t capacity) {
  if (first < 0 || last < first || (last > first && first / capacity != (last - 1) / capacity))
    throw std::logic_error("ReplayBuffer: rows [" + std::to_string(first) + ", " +
                           std::to_string(last) + ") are not one pass of the ring");
  return first % capacity;
}

template <typename T>
std::string_view bytes_of(const std::vector<T>& v, int64_t begin, int64_t count) {
  return {reinterpret_cast<const char*>(v.data() + begin), sizeof(T) * count};
}

}  // namespace

std::vector<std::string_view> ReplayBuffer::row_blocks(int64_t first, int64_t last) const {
  const int64_t s = first_slot(first, last, capacity_), n = last - first;
  std::vector<std::string_view> blocks{bytes_of(obs_, s * obs_dim_, n * obs_dim_),
                                       bytes_of(next_obs_, s * obs_dim_, n * obs_dim_),
                                       bytes_of(actions_, s, n),
                                       bytes_of(rewards_, s, n),
                                       bytes_of(discounts_, s, n),
                                       bytes_of(terminated_, s, n)};
  if (labelled_) blocks.push_back(bytes_of(labels_, s, n));
  return blocks;
}

std::vector<size_t> ReplayBuffer::column_bytes() const {
  const size_t row_obs = sizeof(float) * static_cast<size_t>(obs_dim_);
  std::vector<size_t> bytes{row_obs,       row_obs,       sizeof(int32_t),
                            sizeof(float), sizeof(float), sizeof(uint8_t)};
  if (labelled_) bytes.push_back(sizeof(int32_t));
  return bytes;
}

void ReplayBuffer::read_rows(int64_t first, int64_t last, const char*& data, const char* end) {
  const int64_t s = first_slot(first, last, capacity_), n = last - first;
  get_array(data, end, &obs_[s * obs_dim_], static_cast<size_t>(n * obs_dim_));
  get_array(data, end, &next_obs_[s * obs_dim_], static_cast<size_t>(n * obs_dim_));
  get_array(data, end, &actions_[s], n);
  get_array(data, end, &rewards_[s], n);
  get_array(data, end, &discounts_[s], n);
  get_array(data, end, &terminated_[s], n);
  if (labelled_) get_array(data, end, &labels_[s], n);
}

}  // namespace uavarena

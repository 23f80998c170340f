#include "arena/vec_world.h"

#include <algorithm>
#include <stdexcept>

namespace uavarena {

VecWorld::VecWorld(const ScenarioConfig& config, int num_worlds, int threads,
                   const ObservationSpec& collector_spec, const ObservationSpec& jammer_spec)
    : VecWorld(std::vector<std::shared_ptr<const Scenario>>(std::max(1, num_worlds),
                                                            compile_scenario(config)),
               threads, collector_spec, jammer_spec) {}

VecWorld::VecWorld(const std::vector<std::shared_ptr<const Scenario>>& scenarios, int threads,
                   const ObservationSpec& collector_spec, const ObservationSpec& jammer_spec)
    : collectors_per_world_(scenarios.at(0)->config.collector_count),
      jammer_(scenarios.at(0)->config.has_jammer()),
      collector_layout_(Role::kCollector, collector_spec),
      jammer_layout_(Role::kJammer, jammer_spec),
      pool_(std::max(1, std::min(threads, static_cast<int>(scenarios.size())))) {
  const int num_worlds = static_cast<int>(scenarios.size());
  worlds_.reserve(num_worlds);
  for (const auto& scenario : scenarios) {
    if (scenario->config.collector_count != collectors_per_world_ ||
        scenario->config.has_jammer() != jammer_)
      throw std::invalid_argument(
          "VecWorld: every world needs the same collector count and jammer presence");
    worlds_.emplace_back(scenario);
  }
  const size_t rows = static_cast<size_t>(num_worlds) * collectors_per_world_;
  collector_obs_.assign(rows * collector_layout_.size(), 0.0f);
  collector_next_obs_.assign(rows * collector_layout_.size(), 0.0f);
  jammer_obs_.assign(static_cast<size_t>(num_worlds) * jammer_layout_.size(), 0.0f);
  jammer_next_obs_.assign(static_cast<size_t>(num_worlds) * jammer_layout_.size(), 0.0f);
  collector_rewards_.assign(rows, 0.0f);
  collector_terminated_.assign(rows, 0);
  collector_truncated_.assign(rows, 0);
  collector_acted_.assign(rows, 0);
  collector_live_.assign(rows, 0);
  jammer_rewards_.assign(num_worlds, 0.0f);
  collector_terms_.assign(rows * kCollectorTermCount, 0.0f);
  jammer_terms_.assign(static_cast<size_t>(num_worlds) * kJammerTermCount, 0.0f);
  jammer_terminated_.assign(num_worlds, 0);
  jammer_truncated_.assign(num_worlds, 0);
  jammer_acted_.assign(num_worlds, 0);
  jammer_live_.assign(num_worlds, 0);
  episode_.assign(num_worlds, -1);
  ended_.assign(num_worlds, 0);
  ended_episode_.assign(num_worlds, FinishedEpisode{});
  finished_.reserve(num_worlds);
}

void VecWorld::write_obs(int w, float* collector_out, float* jammer_out) {
  const World& world = worlds_[w];
  const int K = collectors_per_world_;
  for (int k = 0; k < K; ++k) {
    size_t row = static_cast<size_t>(w) * K + k;
    world.write_collector_observation(k, collector_layout_,
                                      collector_out + row * collector_layout_.size());
  }
  if (jammer_)
    world.write_jammer_observation(jammer_layout_,
                                   jammer_out + static_cast<size_t>(w) * jammer_layout_.size());
}

void VecWorld::start_episode(int w, int64_t episode) {
  const int K = collectors_per_world_;
  if (episode_limit_ >= 0 && episode >= episode_limit_) {
    episode_[w] = -1;
    for (int k = 0; k < K; ++k) collector_live_[static_cast<size_t>(w) * K + k] = 0;
    jammer_live_[w] = 0;
    return;
  }
  episode_[w] = episode;
  const uint64_t seed = derive_seed(base_seed_, static_cast<uint64_t>(episode));
  worlds_[w].reset(seed, !jammer_ || !jammer_absent_ || !jammer_absent_(seed));
  for (int k = 0; k < K; ++k)
    collector_live_[static_cast<size_t>(w) * K + k] = worlds_[w].collectors()[k].flying();
  jammer_live_[w] = worlds_[w].jammer_active();
  write_obs(w, collector_obs_.data(), jammer_obs_.data());
}

void VecWorld::reset(uint64_t base_seed, int64_t episode_limit, int64_t first_episode) {
  base_seed_ = base_seed;
  episode_limit_ = episode_limit;
  finished_.clear();
  auto body = [this, first_episode](int begin, int end) {
    for (int w = begin; w < end; ++w) start_episode(w, first_episode + w);
  };
  pool_.parallel_for(num_worlds(), body);
}

void VecWorld::step_range(int begin, int end) {
  const int K = collectors_per_world_;
  for (int w = begin; w < end; ++w) {
    ended_[w] = 0;
    for (int k = 0; k < K; ++k) collector_acted_[static_cast<size_t>(w) * K + k] = 0;
    jammer_acted_[w] = 0;
    if (episode_[w] < 0) continue;
    World& world = worlds_[w];
    world.step(step_collector_actions_ + static_cast<size_t>(w) * K,
               step_jammer_actions_ ? step_jammer_actions_[w] : 0);
    for (int k = 0; k < K; ++k) {
      size_t row = static_cast<size_t>(w) * K + k;
      const AgentStep& s = world.collector_step(k);
      collector_rewards_[row] = static_cast<float>(s.reward);
      collector_terminated_[row] = s.terminated;
      collector_truncated_[row] = s.truncated;
      collector_acted_[row] = s.acted;
      collector_live_[row] = world.collectors()[k].flying();
      std::copy(world.collector_terms(k).begin(), world.collector_terms(k).end(),
                collector_terms_.begin() + row * kCollectorTermCount);
    }
    const AgentStep& j = world.jammer_step();
    jammer_rewards_[w] = static_cast<float>(j.reward);
    std::copy(world.jammer_terms().begin(), world.jammer_terms().end(),
              jammer_terms_.begin() + static_cast<size_t>(w) * kJammerTermCount);
    jammer_terminated_[w] = j.terminated;
    jammer_truncated_[w] = j.truncated;
    jammer_acted_[w] = j.acted;
    jammer_live_[w] = world.jammer_active();
    write_obs(w, collector_next_obs_.data(), jammer_next_obs_.data());
    if (world.episode_over()) {
      // Auto-reset in the same parallel pass (one synchronisation per step): keep what
      // finished() reports, then start this world's next episode number.
      ended_[w] = 1;
      ended_episode_[w] = FinishedEpisode{
          w, episode_[w], derive_seed(base_seed_, static_cast<uint64_t>(episode_[w])),
          world.metrics()};
      start_episode(w, episode_[w] + num_worlds());
    } else {
      // Live worlds: the next observation is the current one.
      const size_t n = static_cast<size_t>(K) * collector_layout_.size();
      std::copy_n(collector_next_obs_.data() + w * n, n, collector_obs_.data() + w * n);
      const size_t m = jammer_layout_.size();
      std::copy_n(jammer_next_obs_.data() + w * m, m, jammer_obs_.data() + w * m);
    }
  }
}

void VecWorld::step(const int32_t* collector_actions, const int32_t* jammer_actions) {
  step_collector_actions_ = collector_actions;
  step_jammer_actions_ = jammer_actions;
  auto body = [this](int begin, int end) { step_range(begin, end); };
  pool_.parallel_for(num_worlds(), body);
  finished_.clear();
  for (int w = 0; w < num_worlds(); ++w)
    if (ended_[w]) finished_.push_back(ended_episode_[w]);
}

bool VecWorld::all_idle() const {
  for (int64_t e : episode_)
    if (e >= 0) return false;
  return true;
}

}  // namespace uavarena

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
  collector_rows_.resize(static_cast<size_t>(num_worlds) * collectors_per_world_,
                         collector_layout_.size(), kCollectorTermCount);
  jammer_rows_.resize(num_worlds, jammer_layout_.size(), kJammerTermCount);
  episode_.assign(num_worlds, -1);
  ended_.assign(num_worlds, 0);
  ended_episode_.assign(num_worlds, FinishedEpisode{});
  finished_.reserve(num_worlds);
}

void AgentRows::resize(size_t rows, size_t obs_size, size_t term_count) {
  obs.assign(rows * obs_size, 0.0f);
  next_obs.assign(rows * obs_size, 0.0f);
  rewards.assign(rows, 0.0f);
  terminated.assign(rows, 0);
  truncated.assign(rows, 0);
  acted.assign(rows, 0);
  terms.assign(rows * term_count, 0.0f);
  live.assign(rows, 0);
}

void VecWorld::write_obs(int w, std::vector<float> AgentRows::*into) {
  const World& world = worlds_[w];
  const int K = collectors_per_world_;
  float* collector_out = (collector_rows_.*into).data();
  for (int k = 0; k < K; ++k) {
    size_t row = static_cast<size_t>(w) * K + k;
    world.write_collector_observation(k, collector_layout_,
                                      collector_out + row * collector_layout_.size());
  }
  if (jammer_)
    world.write_jammer_observation(
        jammer_layout_,
        (jammer_rows_.*into).data() + static_cast<size_t>(w) * jammer_layout_.size());
}

void VecWorld::start_episode(int w, int64_t episode) {
  const int K = collectors_per_world_;
  if (episode_limit_ >= 0 && episode >= episode_limit_) {
    episode_[w] = -1;
    for (int k = 0; k < K; ++k) collector_rows_.live[static_cast<size_t>(w) * K + k] = 0;
    jammer_rows_.live[w] = 0;
    return;
  }
  episode_[w] = episode;
  const uint64_t seed = derive_seed(base_seed_, static_cast<uint64_t>(episode));
  worlds_[w].reset(seed, !jammer_ || !jammer_absent_ || !jammer_absent_(seed));
  for (int k = 0; k < K; ++k)
    collector_rows_.live[static_cast<size_t>(w) * K + k] = worlds_[w].collectors()[k].flying();
  jammer_rows_.live[w] = worlds_[w].jammer_active();
  write_obs(w, &AgentRows::obs);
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
    for (int k = 0; k < K; ++k) collector_rows_.acted[static_cast<size_t>(w) * K + k] = 0;
    jammer_rows_.acted[w] = 0;
    if (episode_[w] < 0) continue;
    World& world = worlds_[w];
    world.step(step_collector_actions_ + static_cast<size_t>(w) * K,
               step_jammer_actions_ ? step_jammer_actions_[w] : 0);
    for (int k = 0; k < K; ++k)
      collector_rows_.record(static_cast<size_t>(w) * K + k, world.collector_step(k),
                             world.collector_terms(k), world.collectors()[k].flying());
    jammer_rows_.record(w, world.jammer_step(), world.jammer_terms(), world.jammer_active());
    write_obs(w, &AgentRows::next_obs);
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
      std::copy_n(collector_rows_.next_obs.data() + w * n, n, collector_rows_.obs.data() + w * n);
      const size_t m = jammer_layout_.size();
      std::copy_n(jammer_rows_.next_obs.data() + w * m, m, jammer_rows_.obs.data() + w * m);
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

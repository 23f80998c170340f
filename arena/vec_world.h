// M worlds stepped together (as EnvPool): auto-reset, observations of every controlled agent
// written into one contiguous float buffer per role for batched inference, a thread pool
// over worlds.
//
// Episode numbering: world w runs episodes w, w + M, w + 2M, ...; episode e has seed
// derive_seed(base_seed, e). Every episode is thus fixed by (base_seed, e) whatever the
// number of worlds or threads, and with `episode_limit` set, exactly the episodes
// 0..limit-1 run (worlds whose next number reaches the limit go idle). With a
// `first_episode` F, world w runs F + w, F + w + M, ...: a slice [F, limit) of the same
// numbering (how MPI ranks share one evaluation).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "arena/thread_pool.h"
#include "arena/world.h"

namespace uavarena {

struct FinishedEpisode {
  int world = -1;
  int64_t episode = -1;  // episode number (see above)
  uint64_t seed = 0;
  EpisodeMetrics metrics;
};

class VecWorld {
 public:
  // Observations are written in the given layouts (a checkpoint's, or the config's).
  VecWorld(const ScenarioConfig& config, int num_worlds, int threads,
           const ObservationSpec& collector_spec, const ObservationSpec& jammer_spec);
  // One world per scenario (e.g. different device counts for domain randomisation; worlds
  // given the same pointer share it); every scenario must have the same collector count and
  // jammer presence.
  VecWorld(const std::vector<std::shared_ptr<const Scenario>>& scenarios, int threads,
           const ObservationSpec& collector_spec, const ObservationSpec& jammer_spec);

  // Starts episodes F..F+M-1 (F = first_episode; fewer if episode_limit < F+M).
  // episode_limit < 0: unlimited.
  void reset(uint64_t base_seed, int64_t episode_limit = -1, int64_t first_episode = 0);

  // In the jammer scenario: which episodes leave the jammer out (World::reset's
  // jammer_present = false), decided from the episode's seed alone so that it does not depend
  // on world count or threads. Empty (the default): every episode has the jammer. A rollout
  // whose jammer mixture has a "none" member sets it; call before reset().
  using JammerAbsence = std::function<bool(uint64_t episode_seed)>;
  void set_jammer_absence(JammerAbsence absent) { jammer_absent_ = std::move(absent); }
  // The scenario has a jammer (an episode may still leave it out: World::has_jammer).
  bool has_jammer() const { return jammer_; }

  // collector_actions: M*K entries (row w*K + k), jammer_actions: M entries (may be null
  // without a jammer). Steps every live world, then resets finished ones.
  void step(const int32_t* collector_actions, const int32_t* jammer_actions);

  int num_worlds() const { return static_cast<int>(worlds_.size()); }
  int collectors_per_world() const { return collectors_per_world_; }
  const ObservationLayout& collector_layout() const { return collector_layout_; }
  const ObservationLayout& jammer_layout() const { return jammer_layout_; }

  // Current observations (after auto-reset: of the new episode). Row w*K + k.
  const float* collector_obs() const { return collector_obs_.data(); }
  const float* jammer_obs() const { return jammer_obs_.data(); }
  // Observation at the end of the step, before any auto-reset: the next_obs of transitions.
  const float* collector_next_obs() const { return collector_next_obs_.data(); }
  const float* jammer_next_obs() const { return jammer_next_obs_.data(); }

  // Per agent, from the last step (row w*K + k for collectors, w for the jammer).
  const std::vector<float>& collector_rewards() const { return collector_rewards_; }
  const std::vector<uint8_t>& collector_terminated() const { return collector_terminated_; }
  const std::vector<uint8_t>& collector_truncated() const { return collector_truncated_; }
  const std::vector<uint8_t>& collector_acted() const { return collector_acted_; }
  const std::vector<float>& jammer_rewards() const { return jammer_rewards_; }
  const std::vector<uint8_t>& jammer_terminated() const { return jammer_terminated_; }
  const std::vector<uint8_t>& jammer_truncated() const { return jammer_truncated_; }
  const std::vector<uint8_t>& jammer_acted() const { return jammer_acted_; }
  // The reward's per-term breakdown from the last step (World::collector_terms), before any
  // auto-reset: row w*K + k holds kCollectorTermCount floats, in CollectorTerm order (the
  // jammer: row w, kJammerTermCount floats, JammerTerm order).
  const std::vector<float>& collector_terms() const { return collector_terms_; }
  const std::vector<float>& jammer_terms() const { return jammer_terms_; }
  // Which collectors are flying now, i.e. will act on the next step.
  const std::vector<uint8_t>& collector_live() const { return collector_live_; }
  const std::vector<uint8_t>& jammer_live() const { return jammer_live_; }

  // Episodes that ended during the last step, in world order.
  const std::vector<FinishedEpisode>& finished() const { return finished_; }
  // Episode number currently running in world w (or -1 if idle).
  int64_t episode_of(int w) const { return episode_[w]; }
  // Seed of the episode running in world w.
  uint64_t seed_of(int w) const {
    return derive_seed(base_seed_, static_cast<uint64_t>(episode_[w]));
  }
  bool all_idle() const;

  const World& world(int w) const { return worlds_[w]; }
  ThreadPool& pool() { return pool_; }

 private:
  void start_episode(int w, int64_t episode);
  void write_obs(int w, float* collector_out, float* jammer_out);
  void step_range(int begin, int end);

  std::vector<World> worlds_;
  int collectors_per_world_;
  bool jammer_;
  JammerAbsence jammer_absent_;
  ObservationLayout collector_layout_, jammer_layout_;
  ThreadPool pool_;
  uint64_t base_seed_ = 0;
  int64_t episode_limit_ = -1;
  std::vector<int64_t> episode_;
  std::vector<float> collector_obs_, jammer_obs_, collector_next_obs_, jammer_next_obs_;
  std::vector<float> collector_rewards_, jammer_rewards_;
  std::vector<float> collector_terms_, jammer_terms_;
  std::vector<uint8_t> collector_terminated_, collector_truncated_, collector_acted_;
  std::vector<uint8_t> jammer_terminated_, jammer_truncated_, jammer_acted_;
  std::vector<uint8_t> collector_live_, jammer_live_;
  std::vector<uint8_t> ended_;
  std::vector<FinishedEpisode> ended_episode_;  // per world, valid where ended_
  std::vector<FinishedEpisode> finished_;
  const int32_t* step_collector_actions_ = nullptr;
  const int32_t* step_jammer_actions_ = nullptr;
};

}  // namespace uavarena

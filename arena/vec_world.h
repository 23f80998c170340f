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

#include <algorithm>
#include <array>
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

// One role's agents after the last step, a row per agent (collectors: row w*K + k, the
// jammer: row w), in buffers that batched inference and the replay read directly.
struct AgentRows {
  // Allocated once, so that stepping never allocates.
  void resize(size_t rows, size_t obs_size, size_t term_count);
  // Row `row` takes the outcome of the agent's step, its per-term breakdown and whether it
  // flies on.
  template <size_t kTerms>
  void record(size_t row, const AgentStep& step, const std::array<double, kTerms>& step_terms,
              bool flying);

  std::vector<float> obs;       // now (after an auto-reset: of the new episode)
  std::vector<float> next_obs;  // at the end of the step, before any auto-reset: next_obs of
                                // transitions
  std::vector<float> rewards;
  std::vector<uint8_t> terminated, truncated, acted;
  // The reward's breakdown (World::collector_terms), before any auto-reset: the role's term
  // count of floats per row, in CollectorTerm or JammerTerm order.
  std::vector<float> terms;
  std::vector<uint8_t> live;  // flying now, i.e. will act on the next step
};

template <size_t kTerms>
void AgentRows::record(size_t row, const AgentStep& step,
                       const std::array<double, kTerms>& step_terms, bool flying) {
  rewards[row] = static_cast<float>(step.reward);
  terminated[row] = step.terminated;
  truncated[row] = step.truncated;
  acted[row] = step.acted;
  live[row] = flying;
  std::copy(step_terms.begin(), step_terms.end(), terms.begin() + row * kTerms);
}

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

  // Observations, outcomes and reward breakdowns of the last step, per role.
  const AgentRows& collector_rows() const { return collector_rows_; }
  const AgentRows& jammer_rows() const { return jammer_rows_; }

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
  // Writes world w's observations into `obs` or `next_obs` of both roles' rows.
  void write_obs(int w, std::vector<float> AgentRows::*into);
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
  AgentRows collector_rows_, jammer_rows_;
  std::vector<uint8_t> ended_;
  std::vector<FinishedEpisode> ended_episode_;  // per world, valid where ended_
  std::vector<FinishedEpisode> finished_;
  const int32_t* step_collector_actions_ = nullptr;
  const int32_t* step_jammer_actions_ = nullptr;
};

}  // namespace uavarena

// Rollouts: the one loop that steps vectorised worlds with a policy or a mixture of policies
// per role. Training, league evaluation and analysis all go through it; nobody else steps
// the arena with policies.
//
// A side (collector or jammer) is a mixture: members with probabilities. Each episode draws
// one member per side from a generator seeded by the episode's seed, so which member plays
// an episode depends only on (base seed, episode number), never on world count or threads.
// Acting is batched: the rows of all worlds that drew the same member go to it in one call.
#pragma once

#include <chrono>
#include <cstdint>
#include <vector>

#include "arena/vec_world.h"
#include "players/policy.h"

namespace uavarena {

struct Side {
  // Empty: nobody acts (hover). Not owned. A null jammer member: the episodes that draw it
  // have no jammer (the rollout tells the worlds through VecWorld::set_jammer_absence).
  std::vector<Policy*> members;
  std::vector<double> weights;  // same length; normalised by the rollout

  static Side single(Policy* p) { return Side{{p}, {1.0}}; }
};

// The member an episode draws: inverse CDF of normalised `weights` at a uniform number from
// an Rng seeded with `seed` (the rollout passes a seed derived from the episode's seed).
int draw_member(const std::vector<double>& weights, uint64_t seed);

struct RolloutTimes {
  double arena_s = 0;
  double acting_s = 0;
};

class Rollout {
 public:
  Rollout(VecWorld& env, Side collector, Side jammer);

  // Starts episodes (see VecWorld::reset; first_episode: a slice of the numbering).
  void reset(uint64_t base_seed, int64_t episode_limit = -1, int64_t first_episode = 0);

  // Acts for every live agent and steps every world once.
  void step();

  // Runs until every world is idle (needs an episode limit) and returns the finished
  // episodes sorted by episode number.
  std::vector<FinishedEpisode> run_to_end();

  VecWorld& env() { return env_; }
  // The observations and actions of the last step (for transitions), and who drew what.
  const std::vector<float>& last_collector_obs() const { return last_collector_obs_; }
  const std::vector<float>& last_jammer_obs() const { return last_jammer_obs_; }
  const std::vector<int32_t>& collector_actions() const { return collector_actions_; }
  const std::vector<int32_t>& jammer_actions() const { return jammer_actions_; }
  int jammer_member(int world) const { return jammer_member_[world]; }
  const RolloutTimes& times() const { return times_; }
  // Copies the pre-step observations only when asked (training needs them, evaluation not).
  void keep_transitions(bool keep) { keep_transitions_ = keep; }

 private:
  void draw_members();
  void act_side(const Side& side, Role role, const std::vector<ObservationLayout>& layouts,
                const std::vector<int>& member, const float* obs, int obs_dim, int rows_per_world,
                const std::vector<uint8_t>& live, std::vector<int32_t>& out);

  VecWorld& env_;
  Side collector_, jammer_;
  // Per member: the layout it reads (the environment's unless it names its own).
  std::vector<ObservationLayout> collector_layouts_, jammer_layouts_;
  std::vector<int> collector_member_, jammer_member_;
  std::vector<int64_t> drawn_for_episode_;
  std::vector<int32_t> collector_actions_, jammer_actions_;
  std::vector<float> last_collector_obs_, last_jammer_obs_;
  std::vector<float> gather_;
  std::vector<int32_t> gather_actions_;
  std::vector<int> gather_rows_;
  std::vector<WorldRow> world_rows_;  // for a member that plans in copies of its worlds
  RolloutTimes times_;
  bool keep_transitions_ = false;
};

}  // namespace uavarena

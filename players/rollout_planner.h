// The rollout planner (Tesauro and Galperin 1996; Bertsekas): a base policy improved by search
// over sampled futures, for either role. At a decision it scores each candidate move by the
// mean outcome of `samples` rollouts in copies of the world: the candidate, then the base
// flying on, against an opponent drawn from `opponents`, the planner's model of whom it faces.
// Each rollout draws its future randomness (the traffic's new routes, the fading) afresh
// (World::reseed_future), and every candidate gets the same futures and the same opponents, so
// candidates differ by their move alone. It takes the best candidate; ties keep the base's.
//
// What it knows: the current state of the world (every UAV's position and velocity, the data
// left), as a model-based planner does. What it does not know: the episode's true opponent (only
// its model mixture) and the future's randomness. Between decisions it plays the base's move.
//
// A rollout cut at horizon_s (> 0) is scored by a stated estimate of the rest: the collector's
// data collected so far over the data available, and 0 after a failure (collision, obstacle),
// the mission score it would have if it landed now with that data. A rollout that ends scores
// its mission score. The jammer's value is 1 minus the collector's.
//
// Spelled `--collector rollout` with [collector_rollout] keys and `--jammer rollout` with
// [jammer_rollout] keys; it plays wherever Rollout steps the worlds (eval, h2h, impact,
// trajectory, the league's cells, exploit). It acts over its own threads (`threads`), one
// copy of its base and opponent models per thread.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "arena/scenario_config.h"
#include "arena/thread_pool.h"
#include "arena/world.h"
#include "core/config_keys.h"
#include "players/mixture.h"
#include "players/policy.h"

namespace uavarena {

struct RolloutPlannerConfig {
  std::string base;       // a policy of the planner's role (scripted name or checkpoint)
  std::string opponents;  // a mixture of the other role: the planner's model of its opponent
  int samples = 8;        // rollouts per candidate (futures and opponents, shared by all)
  int every = 5;          // a decision every `every` steps; the base's move in between
  int candidates = 8;     // headings at full speed, besides rest and the base's move
  double horizon_s = 60;  // rollouts are cut after this long (0: to the end of the episode)
  int threads = 1;        // decisions of different worlds in parallel
  // A candidate replaces the base's move only if its mean value is more than this above the
  // base's: with few samples most small leads are noise, harmless to the planner (its base
  // flies on) but a label a network copies at every step. 0: any strict lead.
  double min_gain = 0.0;
};

// Both roles' planner settings: the [collector_rollout] and [jammer_rollout] keys.
struct RolloutPlannerSettings {
  // The collector's rollouts run to the end of the episode: cut at 40 s and scored by the data
  // so far, the planner did not beat evade's score; to the end it did (docs/results.md).
  RolloutPlannerConfig collector{"evade", "chase,guard,intercept", 6, 5, 8, 0.0};
  RolloutPlannerConfig jammer{"intercept", "greedy,evade"};
  const RolloutPlannerConfig& of(Role role) const {
    return role == Role::kCollector ? collector : jammer;
  }
};
const KeyRegistry<RolloutPlannerSettings>& rollout_planner_keys();
// Names the bad key ("config key 'collector_rollout.samples': ...").
std::optional<std::string> validate(const RolloutPlannerSettings& s);

// The settings `rollout` players are built with. The commands set them from their flags and
// config files (cli/options.cpp) before loading players; the defaults above otherwise.
const RolloutPlannerSettings& rollout_planner_settings();
void set_rollout_planner_settings(const RolloutPlannerSettings& s);

// The values of one decision, for a learner that distils them (and for tests).
struct PlannerDecision {
  std::vector<int32_t> candidates;  // candidates[0] is the base's move
  std::vector<double> values;       // mean rollout value of each, in the planner's view
  int32_t choice = 0;
  // A decision step where the planner plays another move than its base's.
  bool departs() const { return !candidates.empty() && choice != candidates[0]; }
};

class RolloutPlanner : public Policy {
 public:
  RolloutPlanner(Role role, const RolloutPlannerConfig& config, const ScenarioConfig& scenario,
                 uint64_t seed);
  ~RolloutPlanner() override;

  std::string name() const override;
  // Needs the worlds: called without them (a caller that is not a Rollout), it throws
  // std::logic_error saying so. act_in_worlds reads each row's world, not `observations`: it
  // writes the observation its base reads, in the base's layout, so a caller whose rows are in
  // another layout (a learner it labels for, with other observation keys) gets the same
  // decisions.
  void act(const float* observations, int count, int obs_dim, int32_t* actions) override;
  std::optional<ObservationSpec> observation_spec() const override;
  bool plans_in_worlds() const override { return true; }
  void act_in_worlds(const float* observations, int count, int obs_dim, const WorldRow* rows,
                     int32_t* actions) override;

  // Scores the candidates of one row by their rollouts (used by act_in_worlds on decision
  // steps; public for tests and for distillation).
  PlannerDecision decide(const WorldRow& row, int thread = 0);
  // The value of candidate `action` under future `sample` of this row's decision: one
  // rollout, as decide() plays it (tests check that a candidate's value is their mean).
  double rollout_value(const WorldRow& row, int32_t action, int sample, int thread = 0);

  // The base's own move on a row (what the planner plays between decisions).
  int32_t base_action(const WorldRow& row, int thread = 0);

  const RolloutPlannerConfig& config() const { return config_; }
  // Per row of the last act_in_worlds: its decision (no candidates: not a decision step).
  const std::vector<PlannerDecision>& last_decisions() const { return row_decisions_; }
  // Decisions made through act_in_worlds, and world steps played in rollouts (every thread).
  long long decisions() const { return decisions_; }
  long long rollout_steps() const;

 private:
  struct Worker;  // one thread's base, opponent models and scratch
  uint64_t sample_seed(const WorldRow& row, int sample) const;
  // The row's observation in the base's layout, written from its world into w.base_obs.
  const float* base_observation(Worker& w, const WorldRow& row) const;
  int32_t base_move(Worker& w, const float* base_obs);  // the base's move on that observation
  std::vector<int32_t> candidate_moves(const float* base_obs, const World& world,
                                       int32_t base_move) const;
  // Draws the opponent model of `future` and starts one copy of `world` per move, reseeded with
  // `future`, with that move and the model's first move made. Returns the model's member.
  int start_future(Worker& w, const World& world, uint64_t future,
                   const std::vector<int32_t>& moves, std::vector<World>& copies);
  // Plays `copies` (all reseeded for one future, the candidates' first moves made) with the
  // base and opponent member `member` until the horizon or the end; returns each one's value.
  void play_out(Worker& w, int member, std::vector<World>& copies, std::vector<double>& values);
  double value_of(const World& world) const;

  Role role_;
  RolloutPlannerConfig config_;
  ScenarioConfig scenario_;
  uint64_t seed_;
  Mixture opponents_;
  std::vector<double> opponent_weights_;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::unique_ptr<ThreadPool> pool_;
  std::vector<PlannerDecision> row_decisions_;
  long long decisions_ = 0;
};

}  // namespace uavarena

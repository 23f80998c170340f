// The best-response oracle: the one place where a response of one role is trained against a
// mixture of the other. The league's new members, exploit's best responses and tune's
// trainings all go through it, with role-specific settings (ResponseTraining,
// players/train_config.h): budget, exploration, a teacher to imitate, a warm start.
//
// The teacher is the strongest known policy of the responding role against the target (the
// caller knows the candidates and their payoffs: the league from its payoff matrix, exploit
// from its candidate cells); `strongest` picks it. A response thus starts where the best
// known policy is, and RL takes it further (docs/decisions.md, "One best-response oracle").
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "arena/scenario_config.h"
#include "players/rollout.h"
#include "players/train_config.h"
#include "players/trainer.h"

namespace uavarena {

struct ResponseJob {
  ScenarioConfig scenario;
  TrainConfig train;  // complete (response_train_config); train.role is the responding role
  Side opponents;     // the target mixture (not owned); empty: nobody plays the other role
  std::string dir;    // the training directory (players/trainer.h)
  uint64_t seed = 1;
  TrainEvaluator evaluator;  // periodic evaluation; empty: none
  // Policies under this directory are named relative to it in the checkpoint's provenance
  // (Trainer::set_provenance_base), described as `provenance_base_label`; empty: as given.
  std::string provenance_base, provenance_base_label;
};

struct TrainedResponse {
  std::string checkpoint;  // dir/policy.pt
  nlohmann::json summary;  // dir/summary.json
  bool resumed = false;    // continued from dir/resume.bin
};

// Trains the response in job.dir. With `resume`, a training with a checkpoint
// (dir/resume.bin) continues from it; a directory without one (a training killed before its
// first checkpoint) is removed and the training starts afresh. Throws FileError,
// std::invalid_argument (bad settings) or what the Trainer and `progress` throw.
TrainedResponse train_response(const ResponseJob& job, bool resume,
                               const std::function<void(const TrainProgress&)>& progress = {});

// Whether `checkpoint` can warm-start a response of `role` trained with `train` in `scenario`:
// a D3QN checkpoint of that role with the same action set and hidden widths whose
// observation layout is this one or a narrower one that maps onto it (map_layout).
bool warm_start_fits(const std::string& checkpoint, Role role, const ScenarioConfig& scenario,
                     const TrainConfig& train);

// Whether `checkpoint` can teach a response of `role` in `scenario`: the same test without
// the hidden widths (the teacher acts on the learner's observations projected onto its own
// layout, players/trainer.cpp).
bool teacher_fits(const std::string& checkpoint, Role role, const ScenarioConfig& scenario);

// `target` with a share `none_share` of episodes without an opponent (a null member) and
// the rest at the target's weights, scaled; `target` itself when the share is 0.
Side with_none_share(const Side& target, double none_share);

// The index of the largest of `values` among those with eligible[i] (all when `eligible` is
// empty); ties go to the later index (in a pool: the newest member). -1 when none is eligible.
int strongest(const std::vector<double>& values, const std::vector<bool>& eligible = {});

}  // namespace uavarena

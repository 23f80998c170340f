// The provenance a checkpoint's sidecar records when it is saved (the "provenance" object,
// docs/model.md, "Checkpoint provenance"): what made it, so that a model file says where it
// came from without the prose of models/README.md.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "players/rollout.h"
#include "players/train_config.h"

namespace uavarena {

// A policy as provenance names it: a scripted policy {"scripted": name}; a checkpoint on disk
// {"path": name, "sha256": digest of its weights file, "symlink_to": the version a short name
// points to, when it is one}; anything else (a league's in-memory
// member) {"name": name}. The weights file's digest, not the sidecar's, is the identity: a
// sidecar may gain provenance later, its weights never change.
// A path inside `base` (when not empty) is recorded relative to it: a league's members are
// trained in the league directory on one rank and in a scratch copy of it on another, and
// "policies/j1.pt" means the same file in both.
nlohmann::json policy_record(const std::string& name,  // also "d3qn:PATH"
                             const std::string& base = "");

// policy_record of every member of `side`, each with "weight" (as given) and, when `role` is
// not null, "role"; a null member (an episode without a jammer) is {"scripted": "none"}.
nlohmann::json side_records(const Side& side, const char* role = nullptr,
                            const std::string& base = "");

// The provenance of a training run of `config` with `seed` against `opponents`:
//   command_line    the process's command line (core/invocation.h; "" when not recorded)
//   source_commit   the commit the binary was built from
//   training_seed   the run's seed
//   warm_start      policy_record of train.init (the parent), or null
//   teacher         policy_record of `teacher` (train.demo_policy with "auto" resolved; empty
//                   when the run neither imitates nor demonstrates), or null
//   opponents       [policy_record + "weight"] of the opponent side ("none": no jammer)
//   paths_relative_to  `base_label`, when paths inside `base` are recorded relative to it
nlohmann::json training_provenance(const TrainConfig& config, uint64_t seed, const Side& opponents,
                                   const std::string& teacher, const std::string& base = "",
                                   const std::string& base_label = "");

}  // namespace uavarena

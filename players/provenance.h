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
nlohmann::json policy_record(const std::string& name);  // also "d3qn:PATH"

// policy_record of every member of `side`, each with "weight" (as given) and, when `role` is
// not null, "role"; a null member (an episode without a jammer) is {"scripted": "none"}.
nlohmann::json side_records(const Side& side, const char* role = nullptr);

// The provenance of a training run of `config` with `seed` against `opponents`:
//   command_line    the process's command line (core/invocation.h; "" when not recorded)
//   source_commit   the commit the binary was built from
//   training_seed   the run's seed
//   warm_start      policy_record of train.init (the parent), or null
//   teacher         policy_record of `teacher` (train.demo_policy with "auto" resolved; empty
//                   when the run neither imitates nor demonstrates), or null
//   opponents       [policy_record + "weight"] of the opponent side ("none": no jammer)
nlohmann::json training_provenance(const TrainConfig& config, uint64_t seed, const Side& opponents,
                                   const std::string& teacher);

}  // namespace uavarena

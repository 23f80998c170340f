// Who acts. A Policy maps a batch of observations (rows of one contiguous float buffer, as the
// arena's vectorised worlds write them) to one action index per row. Scripted policies and
// D3QN networks implement the same interface, so rollouts never care which is which.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "arena/observation.h"

namespace uavarena {

class World;

// A row's world, for a policy that plans in copies of it (Policy::plans_in_worlds): the world,
// the agent (collector index, or -1 for the jammer) and the episode's seed.
struct WorldRow {
  const World* world = nullptr;
  int agent = 0;
  uint64_t episode_seed = 0;
};

class Policy {
 public:
  virtual ~Policy() = default;
  // Short name for logs and tables ("greedy", "d3qn:models/collector_single.pt").
  virtual std::string name() const = 0;
  // observations: `count` rows of `obs_dim` floats, row-major. Writes `count` actions.
  virtual void act(const float* observations, int count, int obs_dim, int32_t* actions) = 0;
  // The observation layout this policy reads, if it is fixed (a checkpoint's). Rollouts
  // build that layout for it when it differs from the environment's. Scripted policies
  // read whatever layout they were constructed with and return nothing.
  virtual std::optional<ObservationSpec> observation_spec() const { return std::nullopt; }

  // A planner reads the worlds its rows come from: Rollout then calls act_in_worlds, with one
  // WorldRow per observation row, instead of act. Every other policy acts on its rows alone.
  virtual bool plans_in_worlds() const { return false; }
  virtual void act_in_worlds(const float* observations, int count, int obs_dim,
                             const WorldRow* rows, int32_t* actions) {
    (void)rows;
    act(observations, count, obs_dim, actions);
  }
};

}  // namespace uavarena

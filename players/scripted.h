// Scripted policies. They act on the same observations as learned policies (reading the
// named layout), so rollouts treat them alike:
//  - greedy collector: flies to the nearest active device of its group while the deadline
//    allows the detour, hovers over it until its data is collected, then flies home; a simple
//    repulsion from sensed UAVs closer than a few seconds of flight. With legal-action flags
//    in its observation (obs.action_mask) it picks among the flagged actions only, like the
//    D3QN learner, so the two compare on equal terms.
//  - evade collector: greedy that plans around the jammer (the fair baseline and teacher of
//    the jammer-aware collector). It scores each device it can afford by flight time plus the
//    upload time the jammer would cut (the jammer, from its last known position at its top
//    speed, reaching the device's cut-off radius before the upload ends), takes the cheapest,
//    and keeps out of the jammer's cut-off radius while flying. Needs obs.jammer_history >= 1;
//    without the jammer trace it flies as greedy.
//  - chase jammer: flies to a stand-off point next to the collector (last sensed position);
//    when it does not sense the collector, to the device being served (or the nearest one
//    with data left); heads for its own destination when its flight time runs short (only
//    when it has one, jammer.destination = random). With legal-action flags it takes only
//    flagged actions.
//  - guard jammer: chase, except that when it neither senses the collector nor sees a device
//    being served it waits at the centre of the devices with data left, where it threatens
//    most of what the collector has still to collect (a collector that evades the jammer
//    must then leave that data, or come to it).
//  - intercept jammer: guard, except that when the collector was sensed less than 15 s ago it
//    waits by the device the collector will most likely serve next: the one with data left
//    nearest to where the collector is now by its record (last sensed position moved on by
//    its velocity then, for at most 10 s). Needs obs.jammer_record; without it, guard.
//  - random: uniform actions from a seeded generator.
//  - hover: action 0 (hover for rotary-wing; slowest straight flight for fixed-wing).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "arena/kinematics.h"
#include "arena/observation.h"
#include "arena/rng.h"
#include "arena/scenario_config.h"
#include "players/policy.h"
#include "players/route.h"

namespace uavarena {

// What every scripted player reads its rows with: the config, the layout it was built for,
// its role's action set, and where the legal-action flags are (-1: not in the layout).
class ScriptedPolicy : public Policy {
 protected:
  ScriptedPolicy(const ScenarioConfig& config, const ObservationLayout& layout,
                 const KinematicsConfig& airframe)
      : config_(config),
        layout_(layout),
        set_(airframe, config.step_s),
        legal_actions_offset_(layout.legal_actions_offset()) {}
  ScenarioConfig config_;
  ObservationLayout layout_;
  VelocitySet set_;
  int legal_actions_offset_;
};

// Picks the action of `set` whose velocity is closest to `desired` (agent frame). For
// fixed-wing, heading_in_frame is the current heading relative to the agent frame. With
// `legal` (one flag per action, never all 0), only actions flagged 1 are considered.
int nearest_action(const VelocitySet& set, const Vec2& desired, double heading_in_frame,
                   const float* legal = nullptr);

class GreedyCollector : public ScriptedPolicy {
 public:
  // evade: the "evade" variant (above); without the jammer trace in the layout it is greedy.
  GreedyCollector(const ScenarioConfig& config, const ObservationLayout& layout,
                  bool evade = false);
  std::string name() const override { return evade_ ? "evade" : "greedy"; }
  void act(const float* observations, int count, int obs_dim, int32_t* actions) override;
  // The jammer distance within which it cuts the link of a collector hovering over a device.
  double cutoff_radius_m() const { return cutoff_m_; }

 private:
  bool evade_;
  int trace_offset_ = -1;  // evade: the jammer trace, when the layout has one
  double hover_rate_bps_;  // unjammed rate over a device
  double cutoff_m_;
  // Path lengths (paths_) from the UAV to each device slot and, last, to `goal`.
  void route_from_origin(const float* obs, const Vec2& goal, const ObservationBlock& devices,
                         double half);
  // Beyond its radius, the gap the routes keep from buildings and no-fly zones.
  static constexpr double kRouteGap = 10.0;
  // With the "buildings" block in the layout: routes around them (players/route.h), rebuilt
  // from each row's block (the agent frame moves every step). Scratch, not thread-safe.
  int buildings_offset_ = -1, building_slots_ = 0;
  Router router_;
  std::vector<Polygon> polygons_;
  std::vector<Circle> circles_;
  std::vector<Vec2> targets_;
  std::vector<Router::Path> paths_;
};

class ChaseJammer : public ScriptedPolicy {
 public:
  enum class Waiting { kNearest, kGuard, kIntercept };  // chase, guard, intercept (above)
  ChaseJammer(const ScenarioConfig& config, const ObservationLayout& layout,
              Waiting waiting = Waiting::kNearest);
  std::string name() const override;
  void act(const float* observations, int count, int obs_dim, int32_t* actions) override;

 private:
  Waiting waiting_;
  int record_offset_ = -1;  // intercept: the collector record, when the layout has one
};

class RandomPolicy : public Policy {
 public:
  RandomPolicy(int num_actions, uint64_t seed) : num_actions_(num_actions), rng_(seed) {}
  std::string name() const override { return "random"; }
  void act(const float*, int count, int, int32_t* actions) override {
    for (int i = 0; i < count; ++i) actions[i] = static_cast<int32_t>(rng_.index(num_actions_));
  }

 private:
  int num_actions_;
  Rng rng_;
};

class HoverPolicy : public Policy {
 public:
  std::string name() const override { return "hover"; }
  void act(const float*, int count, int, int32_t* actions) override {
    for (int i = 0; i < count; ++i) actions[i] = 0;
  }
};

// The scripted policies, one entry each: the one list that names them (help, errors,
// is_scripted_name). To add one, write its class and add its entry in scripted.cpp.
struct ScriptedPolicyEntry {
  const char* name;
  bool collector, jammer;  // the roles it can play
  const char* summary;     // one line for help texts and docs
  std::unique_ptr<Policy> (*make)(Role role, const ScenarioConfig& config,
                                  const ObservationLayout& layout, uint64_t seed);
};
const std::vector<ScriptedPolicyEntry>& scripted_policies();
// "greedy, evade, planner, random, hover": the names that can play `role`.
std::string scripted_names(Role role);
// Whether `name` is a scripted policy's, of either role.
bool is_scripted_name(const std::string& name);

// The scripted policy `name` for `role`, reading `layout`, or null if `name` is not a
// scripted policy of that role.
std::unique_ptr<Policy> make_scripted_policy(const std::string& name, Role role,
                                             const ScenarioConfig& config,
                                             const ObservationLayout& layout, uint64_t seed);

}  // namespace uavarena

// Velocity sets: the action of a UAV is an index into a set of velocities built from its
// kinematic limits (docs/model.md, "Kinematics").
//  - Rotary-wing (holonomic): action 0 hovers; action 1 + s*H + h flies at speed s
//    (exponentially spaced up to the max, as CrowdNav) toward heading h of H evenly spaced
//    headings. Headings are relative to the agent frame's x-axis (toward the destination),
//    so a policy that is rotation-invariant in its observation is also so in its actions.
//  - Fixed-wing (unicycle): action s*H + h flies at speed s (linear from the minimum to the
//    maximum speed) with a heading change of h of H steps spanning +-max_turn_rate*step
//    around the current heading. No hover.
// An optional acceleration limit clips the velocity change of one step to max_accel*step.
#pragma once

#include <vector>

#include "arena/scenario_config.h"

namespace uavarena {

class VelocitySet {
 public:
  VelocitySet(const KinematicsConfig& k, double step_s);

  int size() const { return static_cast<int>(speeds_.size()); }
  Airframe airframe() const { return airframe_; }
  double speed(int action) const { return speeds_[action]; }
  // Rotary-wing: heading in the agent frame. Fixed-wing: heading change (radians).
  double angle(int action) const { return angles_[action]; }

  // The velocity commanded by `action`, in the world frame. frame_angle is the agent frame's
  // x-axis (toward the destination); heading is the current direction of flight.
  Vec2 commanded_velocity(int action, double frame_angle, double heading) const;

  // The velocity actually flown this step: the commanded one, with the acceleration limit.
  Vec2 next_velocity(int action, const Vec2& current, double frame_angle, double heading) const;

 private:
  Airframe airframe_;
  double max_delta_v_;  // max_accel * step, 0 = unlimited
  std::vector<double> speeds_;
  std::vector<double> angles_;
};

}  // namespace uavarena

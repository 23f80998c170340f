// Steering helpers shared by the scripted policies (players/scripted.h, players/planner.h):
// they read the observation layout in the agent frame (the agent at the origin, its goal on
// the x-axis) and turn a target into a desired velocity.
#pragma once

#include "arena/geometry.h"
#include "arena/observation.h"
#include "arena/scenario_config.h"

namespace uavarena {

inline constexpr double kSpeedScale = 20.0;  // velocities in observations, as the writer

inline Vec2 read2(const float* p) {
  return {p[0], p[1]};
}

// Desired velocity toward a point `target` (agent frame, metres), arriving without overshoot.
Vec2 seek(const Vec2& target, double max_speed, double step_s);

// Pushes `desired` away from sensed UAVs closer than three steps of flight (surface gap).
Vec2 repel(const float* obs, const ObservationLayout& layout, const ScenarioConfig& c,
           double sensing_radius, double max_speed, Vec2 desired);

}  // namespace uavarena

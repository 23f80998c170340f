// The planner collector (`--collector planner`), a scripted baseline that plans a tour: at
// every step it plans, from what it senses now, an orienteering tour from its position over
// devices with data left to its landing square within the time left (cheapest insertion by
// data per second of added flight and upload, then 2-opt, repeated until nothing more fits),
// and flies toward the tour's first device (hovering over it while it uploads), or home when
// nothing fits. Flight times are straight lines at top speed (times kDetourFactor), and a
// device's upload is charged kUploadShare of its hover time (data left at the hover rate):
// most of a device's data arrives while the collector approaches and passes it, so charging
// the whole hover time plans tours that leave data behind. A reserve of kReserveSteps steps is
// kept for the landing. The two factors were chosen on validation seed 2000 (300 episodes,
// 40 devices, traffic flags; docs/decisions.md, "The planner"). It steers like greedy (repulsion
// from sensed UAVs, the legal-action flags when the observation has them), and replanning every
// step is how it reacts when traffic forces a detour. Greedy goes to the nearest device it can
// afford; the planner differs in the order it visits devices and in which it leaves out when
// the deadline binds. It ignores the jammer.
#pragma once

#include <string>
#include <vector>

#include "arena/geometry.h"
#include "arena/kinematics.h"
#include "arena/observation.h"
#include "arena/scenario_config.h"
#include "players/scripted.h"

namespace uavarena {

class PlannerCollector : public ScriptedPolicy {
 public:
  static constexpr double kDetourFactor = 1.0;
  static constexpr double kUploadShare = 0.1;
  static constexpr double kReserveSteps = 10.0;

  PlannerCollector(const ScenarioConfig& config, const ObservationLayout& layout);
  std::string name() const override { return "planner"; }
  void act(const float* observations, int count, int obs_dim, int32_t* actions) override;

  // The tour for one observation: slots of the devices in visiting order (empty: fly home).
  std::vector<int> plan(const float* observation) const;

 private:
  struct Stop {
    int slot;
    Vec2 position;    // agent frame, metres
    double upload_s;  // time to upload its data left, hovering
    double value;     // its data left (units of the mean device's data)
  };
  double flight_s(const Vec2& a, const Vec2& b) const;
  // Flight and upload time of origin -> tour -> goal.
  double tour_s(const std::vector<Stop>& tour, const Vec2& goal) const;

  double hover_rate_bps_;
};

}  // namespace uavarena

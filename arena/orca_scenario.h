// ORCA conformance scenarios: the `.scn` format of tests/data/orca/FORMAT.md, and the
// runner that steps one and writes the `step,agent,x,y,vx,vy` CSV the reference produced.
#pragma once

#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "arena/geometry.h"
#include "arena/orca.h"

namespace uavarena {

// An agent of RVO2's crossing benchmarks (radius 1.5 m, 2 m/s, neighbours within 15 m, at
// most 10, horizons 10 s) at `position`: the crowd of `uavarena bench` and bench_arena.
OrcaAgent benchmark_crowd_agent(const Vec2& position);

// One `agent` statement: the ORCA agent (initial state and parameters) and where it goes.
struct OrcaScenarioAgent {
  OrcaAgent agent;           // pref_velocity is set from the goal before every step
  Vec2 goal = Vec2::Zero();  // m
  double pref_speed = 0.0;   // m/s: the preferred velocity's largest magnitude
};

// A parsed `.scn` file. Agents without the four trailing fields take them from the
// `defaults` statement in effect at their line.
struct OrcaScenario {
  double time_step = 0.0;  // s, > 0
  int steps = 0;           // steps to run, >= 0
  std::vector<OrcaScenarioAgent> agents;
  std::vector<std::vector<Vec2>> obstacles;  // polygons, vertices counterclockwise
};

// The outcome of parsing: a scenario, or an error message naming the line and the problem
// ("line 7: agent expects 9 or 13 values, got 8").
struct OrcaScenarioParse {
  std::optional<OrcaScenario> scenario;
  std::string error;  // empty when scenario is set

  bool ok() const { return scenario.has_value(); }
};

// Parses the text of a `.scn` file. Never throws on bad input.
OrcaScenarioParse parse_orca_scenario(std::string_view text);

// Reads and parses a `.scn` file; errors are prefixed with the path ("a.scn: line 3: ...").
OrcaScenarioParse load_orca_scenario(const std::string& path);

// A prepared simulator holding the scenario's obstacles and agents (ids in file order).
OrcaSimulator make_orca_simulator(const OrcaScenario& scenario,
                                  OrcaNeighborSearch search = OrcaNeighborSearch::kAuto);

// Sets every agent's preferred velocity toward its goal, as FORMAT.md specifies:
// d = (goal - position) / time_step, scaled down to pref_speed if longer.
void set_orca_goal_velocities(const OrcaScenario& scenario, OrcaSimulator& simulator);

// Runs the scenario: for steps 1..K, sets the preferred velocities, steps, and calls
// on_step(step, simulator) after the update.
void run_orca_scenario(const OrcaScenario& scenario,
                       const std::function<void(int step, const OrcaSimulator&)>& on_step,
                       OrcaNeighborSearch search = OrcaNeighborSearch::kAuto);

// Runs the scenario and writes the CSV of FORMAT.md: a `step,agent,x,y,vx,vy` header, then
// one row per agent per step, numbers printed with 9 significant digits (printf "%.9g").
// With OrcaNeighborSearch::kKdTree the reference files are reproduced byte for byte.
void write_orca_csv(const OrcaScenario& scenario, std::ostream& out,
                    OrcaNeighborSearch search = OrcaNeighborSearch::kAuto);

}  // namespace uavarena

// ORCA cost per agent-step: random crossing traffic in a square box whose side grows with
// the number of agents (100 m^2 per agent), so that density, and with it the number of
// neighbours per agent, stays the same from 10 to 1000 agents. Agent parameters are those
// of RVO2's examples (radius 1.5 m, max speed 2 m/s, neighbour distance 15 m, 10
// neighbours, horizons 10 s, step 0.25 s). An agent that reaches its goal gets a new one.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "arena/orca.h"
#include "arena/orca_scenario.h"

namespace {

using uavarena::OrcaAgent;
using uavarena::OrcaNeighborSearch;
using uavarena::OrcaSimulator;
using uavarena::Vec2;

constexpr double kAreaPerAgent = 100.0;  // m^2
constexpr double kTimeStep = 0.25;       // s

struct Crossing {
  OrcaSimulator simulator;
  std::vector<Vec2> goals;
  std::mt19937_64 rng{12345};
  double side = 0.0;

  Vec2 random_point() {
    std::uniform_real_distribution<double> u(0.0, side);
    return Vec2(u(rng), u(rng));
  }

  Crossing(int n, OrcaNeighborSearch mode) : side(std::sqrt(kAreaPerAgent * n)) {
    for (int i = 0; i < n; ++i) {
      simulator.add_agent(uavarena::benchmark_crowd_agent(random_point()));
      goals.push_back(random_point());
    }
    simulator.set_neighbor_search(mode);
    simulator.prepare();
    for (int k = 0; k < 200; ++k) step();  // reach steady traffic before timing
  }

  void step() {
    const std::size_t n = simulator.num_agents();
    for (std::size_t i = 0; i < n; ++i) {
      Vec2 d = goals[i] - simulator.agent(i).position;
      const double length = d.norm();
      if (length < 1.0) goals[i] = random_point();
      if (length > 2.0) d *= 2.0 / length;
      simulator.set_pref_velocity(i, d);
    }
    simulator.step(kTimeStep);
  }
};

void BM_OrcaStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto mode = static_cast<OrcaNeighborSearch>(state.range(1));
  Crossing crossing(n, mode);
  for (auto _ : state) {
    crossing.step();
    benchmark::ClobberMemory();
  }
  // Time per agent-step (the inverse of agent-steps per second).
  state.counters["per_agent_step"] = benchmark::Counter(
      n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

const int kModes[] = {static_cast<int>(OrcaNeighborSearch::kAuto),
                      static_cast<int>(OrcaNeighborSearch::kGrid),
                      static_cast<int>(OrcaNeighborSearch::kKdTree)};

void Arguments(benchmark::internal::Benchmark* b) {
  b->ArgNames({"agents", "search"});
  for (int mode : kModes) {
    for (int n : {10, 100, 1000}) b->Args({n, mode});
  }
}

BENCHMARK(BM_OrcaStep)->Apply(Arguments);

}  // namespace

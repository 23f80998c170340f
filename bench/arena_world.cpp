// World stepping cost. Default single scenario (20 IoT devices, 10 T2 UAVs with ORCA), uniform
// random actions, observations written after every step as a learner would need them.
//  - BM_WorldStep: one World on one thread, World::step + write_collector_observation;
//    finished episodes are reset outside the timing. Counter steps_per_s.
//  - BM_VecWorldStep/threads: VecWorld of 64 worlds (auto-reset included, as in training) on
//    1 and 2 threads. Counter steps_per_s counts world-steps; compare the two for the ratio.
#include <benchmark/benchmark.h>

#include <vector>

#include "arena/vec_world.h"
#include "arena/world.h"

namespace {

using uavarena::collector_spec;
using uavarena::jammer_spec;
using uavarena::ObservationLayout;
using uavarena::Rng;
using uavarena::Role;
using uavarena::ScenarioConfig;
using uavarena::VecWorld;
using uavarena::World;

ScenarioConfig single() {
  return *uavarena::scenario_preset("single");
}

void BM_WorldStep(benchmark::State& state) {
  const ScenarioConfig c = single();
  World world(c);
  ObservationLayout layout(Role::kCollector, collector_spec(c));
  std::vector<float> obs(layout.size());
  const uint32_t actions = world.collector_actions().size();
  Rng rng(1);
  uint64_t seed = 0;
  world.reset(seed);
  for (auto _ : state) {
    if (world.episode_over()) {
      state.PauseTiming();  // resets are not steps (VecWorld below includes them)
      world.reset(++seed);
      state.ResumeTiming();
    }
    int32_t a = static_cast<int32_t>(rng.index(actions));
    world.step(&a, 0);
    world.write_collector_observation(0, layout, obs.data());
    benchmark::DoNotOptimize(obs.data());
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["steps_per_episode"] =
      static_cast<double>(state.iterations()) / static_cast<double>(seed + 1);
}
BENCHMARK(BM_WorldStep);

void BM_VecWorldStep(benchmark::State& state) {
  const ScenarioConfig c = single();
  const int M = 64;
  const int threads = static_cast<int>(state.range(0));
  VecWorld vec(c, M, threads, collector_spec(c), jammer_spec(c));
  vec.reset(1);
  const uint32_t n = vec.world(0).collector_actions().size();
  // Pre-drawn actions so that drawing them is not timed.
  Rng rng(2);
  const int kRounds = 256;
  std::vector<int32_t> actions(static_cast<size_t>(kRounds) * M);
  for (int32_t& a : actions) a = static_cast<int32_t>(rng.index(n));
  int round = 0;
  for (auto _ : state) {
    vec.step(actions.data() + static_cast<size_t>(round) * M, nullptr);
    round = (round + 1) % kRounds;
    benchmark::DoNotOptimize(vec.collector_rows().obs.data());
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * M, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_VecWorldStep)->Arg(1)->Arg(2)->ArgName("threads")->UseRealTime();

}  // namespace

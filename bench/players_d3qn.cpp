// D3QN costs at the default network size (obs ~200, 81 actions, 256x256): acting latency at
// batch 1 (one world) and 64 (a vectorised pool), and one gradient update at batch 64.
// The BLAS in use is recorded in the benchmark context ("blas").
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "players/blas_info.h"
#include "players/d3qn.h"

namespace uavarena {
namespace {

constexpr int64_t kObsDim = 200;
constexpr int64_t kActions = 81;

D3QNConfig bench_config() {
  D3QNConfig c;  // hidden 256x256, batch 64
  c.replay_capacity = 4096;
  c.learning_starts = 0;
  return c;
}

std::vector<float> random_obs(int64_t rows, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal;
  std::vector<float> obs(rows * kObsDim);
  for (auto& x : obs) x = normal(rng);
  return obs;
}

void BM_Act(benchmark::State& state) {
  const int batch = static_cast<int>(state.range(0));
  D3QNLearner learner(kObsDim, kActions, bench_config());
  std::vector<float> obs = random_obs(batch, 1);
  std::vector<int32_t> actions(batch);
  std::mt19937_64 rng(2);
  for (auto _ : state) {
    learner.act(obs.data(), batch, actions.data(), 0.0, rng);
    benchmark::DoNotOptimize(actions.data());
  }
  state.SetItemsProcessed(state.iterations() * batch);
}
BENCHMARK(BM_Act)->Arg(1)->Arg(64)->Unit(benchmark::kMicrosecond);

void BM_Update(benchmark::State& state) {
  D3QNLearner learner(kObsDim, kActions, bench_config());
  std::vector<float> obs = random_obs(2048, 3);
  std::mt19937_64 rng(4);
  for (int i = 0; i + 1 < 2048; ++i) {
    learner.add(i % 16, &obs[i * kObsDim], static_cast<int32_t>(rng() % kActions),
                static_cast<float>(rng() % 100) / 100.0f, &obs[(i + 1) * kObsDim], i % 97 == 96,
                i % 97 == 96);
  }
  for (auto _ : state) benchmark::DoNotOptimize(learner.update());
  state.SetItemsProcessed(state.iterations() * learner.config().batch_size);
}
BENCHMARK(BM_Update)->Unit(benchmark::kMicrosecond);

// Runs before main: the context is printed with the benchmark header.
const bool kBlasContext = [] {
  benchmark::AddCustomContext("blas", loaded_blas());
  return true;
}();

}  // namespace
}  // namespace uavarena

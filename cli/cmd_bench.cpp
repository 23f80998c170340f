// Built-in throughput figures, as JSON. Each figure is the median of several timed repeats
// (the machines are shared and noisy); the repeats are printed too.
#include <algorithm>
#include <chrono>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>

#include "arena/orca.h"
#include "arena/orca_scenario.h"
#include "arena/rng.h"
#include "arena/vec_world.h"
#include "cli/commands.h"
#include "cli/options.h"
#include "players/bench_players.h"

namespace uavarena::cli {
namespace {

using Clock = std::chrono::steady_clock;

// Runs `body` (which does `work` units) `repeats` times; returns units per second per repeat.
std::vector<double> rates(int repeats, double work, const std::function<void()>& body) {
  std::vector<double> out;
  for (int r = 0; r < repeats; ++r) {
    auto t = Clock::now();
    body();
    out.push_back(work / std::chrono::duration<double>(Clock::now() - t).count());
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

nlohmann::json figure(const std::vector<double>& values, const char* unit) {
  return {{"median", median(values)}, {"unit", unit}, {"repeats", values}};
}

// World::step plus observation writing, random actions, one thread.
nlohmann::json bench_world_step(const ScenarioConfig& config, int repeats, int steps) {
  World world(config);
  ObservationLayout layout(Role::kCollector, collector_spec(config));
  std::vector<float> obs(layout.size());
  Rng rng(7);
  int n_actions = world.collector_actions().size();
  std::vector<int32_t> actions(config.collector_count);
  uint64_t episode = 0;
  world.reset(episode);
  auto body = [&] {
    for (int s = 0; s < steps; ++s) {
      for (int32_t& a : actions) a = static_cast<int32_t>(rng.index(n_actions));
      world.step(actions.data(), static_cast<int32_t>(rng.index(n_actions)));
      for (int k = 0; k < config.collector_count; ++k)
        world.write_collector_observation(k, layout, obs.data());
      if (world.episode_over()) world.reset(++episode);
    }
  };
  body();  // warm-up
  return figure(rates(repeats, steps, body), "env steps/s");
}

nlohmann::json bench_vec(const ScenarioConfig& config, int threads, int worlds, int repeats,
                         int steps) {
  VecWorld env(config, worlds, threads, collector_spec(config), jammer_spec(config));
  env.reset(3);
  Rng rng(11);
  int n_actions = env.world(0).collector_actions().size();
  std::vector<int32_t> actions(static_cast<size_t>(worlds) * config.collector_count);
  std::vector<int32_t> jam(worlds);
  auto body = [&] {
    for (int s = 0; s < steps; ++s) {
      for (int32_t& a : actions) a = static_cast<int32_t>(rng.index(n_actions));
      env.step(actions.data(), jam.data());
    }
  };
  body();
  return figure(rates(repeats, static_cast<double>(steps) * worlds, body), "env steps/s");
}

// ORCA per agent-step (microseconds) for n agents crossing a square, as RVO2's benchmarks.
nlohmann::json bench_orca(int n, int repeats) {
  OrcaSimulator sim;
  Rng rng(5);
  double side = 10.0 * std::sqrt(static_cast<double>(n));  // 100 m^2 per agent
  std::vector<Vec2> goals;
  for (int i = 0; i < n; ++i) {
    const OrcaAgent a = benchmark_crowd_agent({rng.uniform(0, side), rng.uniform(0, side)});
    sim.add_agent(a);
    goals.emplace_back(side - a.position.x(), side - a.position.y());
  }
  sim.prepare();
  const double dt = 0.25;
  int steps = std::max(20, 20000 / n);
  auto body = [&] {
    for (int s = 0; s < steps; ++s) {
      for (int i = 0; i < n; ++i) {
        Vec2 d = goals[i] - sim.agent(i).position;
        double norm = d.norm();
        sim.set_pref_velocity(i, norm > 2.0 ? Vec2(d * (2.0 / norm)) : d);
      }
      sim.step(dt);
    }
  };
  body();
  std::vector<double> per = rates(repeats, static_cast<double>(steps) * n, body);
  for (double& r : per) r = 1e6 / r;  // microseconds per agent-step
  return figure(per, "us per agent-step");
}

}  // namespace

int cmd_bench(int argc, char** argv) {
  po::options_description desc("bench options");
  desc.add_options()("repeats", po::value<std::string>(), "timed repeats per figure (default 5)")(
      "quick", "short runs (for tests)")("skip-players", "arena figures only")(
      "json", "print JSON (the only output; accepted so every command takes it)");
  add_key_group(desc, "scenario config keys", scenario_keys());
  po::variables_map vm;
  if (!parse_command_line(argc, argv, "bench", "[options]", desc, vm)) return 0;
  ScenarioConfig config = scenario_from(vm);
  int repeats = static_cast<int>(int_option(vm, "repeats", 5, 1));
  bool quick = vm.count("quick") > 0;
  int steps = quick ? 2000 : 50000;

  nlohmann::json out;
  out["scenario"] = {{"name", config.name},
                     {"iot.count", config.iot_count},
                     {"traffic.count", config.traffic_count}};
  out["world_step_1thread"] = bench_world_step(config, repeats, steps);
  int vec_steps = quick ? 50 : 1000;
  nlohmann::json v1 = bench_vec(config, 1, 64, repeats, vec_steps);
  nlohmann::json v2 = bench_vec(config, 2, 64, repeats, vec_steps);
  out["vec64_1thread"] = v1;
  out["vec64_2threads"] = v2;
  out["vec_speedup_2_over_1"] = v2["median"].get<double>() / v1["median"].get<double>();
  for (int n : {10, 100, 1000})
    out["orca_" + std::to_string(n) + "_agents"] = bench_orca(n, repeats);
  if (!vm.count("skip-players")) {
    out["players"] = bench_players(repeats, quick);
    out["rollout_planner"] = bench_rollout_planner(repeats, quick);
    out["rollout_planner"]["env_steps_over_arena_step_rate"] =
        out["rollout_planner"]["rollout_env_steps_per_s_per_core"].get<double>() /
        out["world_step_1thread"]["median"].get<double>();
    // Learner steps/s of a whole training, one and two threads side by side (issue 23).
    const long long train_steps = quick ? 6000 : 30000;
    out["train_1thread"] = bench_training(1, repeats, train_steps);
    out["train_2threads"] = bench_training(2, repeats, train_steps);
    out["train_speedup_2_over_1"] = out["train_2threads"]["median"].get<double>() /
                                    out["train_1thread"]["median"].get<double>();
  }
  out["provenance"] = provenance("bench", config, 0, 0, {{"repeats", repeats}, {"quick", quick}});
  out["provenance"].erase("seed");  // timings have neither seed nor episodes
  out["provenance"].erase("episodes");
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace uavarena::cli

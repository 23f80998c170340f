#include "players/bench_players.h"

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

#include "players/blas_info.h"
#include "players/d3qn.h"
#include "players/rollout_planner.h"
#include "players/trainer.h"

namespace uavarena {
namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

template <typename F>
nlohmann::json time_us(int repeats, int calls, F&& f) {
  using Clock = std::chrono::steady_clock;
  f();  // warm-up
  std::vector<double> us;
  for (int r = 0; r < repeats; ++r) {
    auto t = Clock::now();
    for (int c = 0; c < calls; ++c) f();
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t).count() / calls);
  }
  return {{"median", median(us)}, {"unit", "us per call"}, {"repeats", us}};
}

}  // namespace

nlohmann::json bench_players(int repeats, bool quick, int obs_dim, int num_actions) {
  D3QNConfig config;
  config.replay_capacity = 4096;
  config.learning_starts = 0;
  D3QNLearner learner(obs_dim, num_actions, config);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> obs(64 * static_cast<size_t>(obs_dim));
  for (float& x : obs) x = u(rng);
  std::vector<int32_t> actions(64);
  std::vector<float> rewards(64, 0.1f);
  std::vector<uint8_t> flags(64, 0);
  for (int i = 0; i < 16; ++i)
    learner.add_batch(64, obs.data(), actions.data(), rewards.data(), obs.data(), flags.data(),
                      flags.data());
  int calls = quick ? 20 : 200;
  nlohmann::json out;
  out["blas"] = loaded_blas();
  out["obs_dim"] = obs_dim;
  out["num_actions"] = num_actions;
  out["hidden"] = config.hidden_sizes;
  out["act_batch1"] =
      time_us(repeats, calls, [&] { learner.act_greedy(obs.data(), 1, actions.data()); });
  out["act_batch64"] =
      time_us(repeats, calls, [&] { learner.act_greedy(obs.data(), 64, actions.data()); });
  out["update_batch64"] = time_us(repeats, quick ? 10 : 100, [&] { learner.update(); });
  return out;
}

nlohmann::json bench_training(int threads, int repeats, long long steps) {
  namespace fs = std::filesystem;
  ScenarioConfig scenario = *scenario_preset("single");
  TrainConfig config;
  config.total_steps = steps;
  config.checkpoint_every = std::max(1LL, steps / 2);
  config.eval_every = config.checkpoint_every;
  config.threads = threads;
  config.d3qn.update_shards = threads;
  const std::string dir =
      (fs::temp_directory_path() / ("uavarena_bench_train_" + std::to_string(::getpid()))).string();
  const char* phases[] = {"arena", "acting", "replay", "gradient_updates", "checkpoints"};
  std::vector<double> rates;
  std::map<std::string, std::vector<double>> shares;
  for (int r = 0; r < repeats; ++r) {
    fs::remove_all(dir);
    Trainer trainer(scenario, config, Side{}, dir, 11, nullptr);
    trainer.run(false, nullptr);
    std::ifstream in(dir + "/summary.json");
    nlohmann::json summary = nlohmann::json::parse(in);
    const nlohmann::json& t = summary.at("time_breakdown_s");
    const double total = t.at("this_session_total").get<double>();
    rates.push_back(static_cast<double>(steps) / total);
    for (const char* phase : phases) shares[phase].push_back(t.at(phase).get<double>() / total);
  }
  fs::remove_all(dir);
  nlohmann::json share_json;
  for (const char* phase : phases) share_json[phase] = median(shares[phase]);
  return {{"median", median(rates)},  {"unit", "learner steps/s"}, {"repeats", rates},
          {"threads", threads},       {"update_shards", threads},  {"steps", steps},
          {"phase_share", share_json}};
}

nlohmann::json bench_rollout_planner(int repeats, bool quick) {
  ScenarioConfig scenario = *scenario_preset("jammer");
  scenario.obs_action_mask = "traffic";
  RolloutPlannerConfig config = rollout_planner_settings().collector;
  config.every = 1;
  config.threads = 1;
  RolloutPlanner planner(Role::kCollector, config, scenario, 1);
  // A state some steps into an episode of the base against the first opponent model.
  World world(scenario);
  world.reset(3);
  for (int s = 0; s < 10 && !world.episode_over(); ++s) {
    const int32_t a = planner.base_action({&world, 0, 7});
    world.step(&a, 0);
  }
  const int calls = quick ? 1 : 5;
  long long steps_before = planner.rollout_steps();
  int decisions = 0;
  nlohmann::json per_decision = time_us(repeats, calls, [&] {
    planner.decide({&world, 0, 7});
    ++decisions;
  });
  const double steps_per_decision =
      static_cast<double>(planner.rollout_steps() - steps_before) / decisions;
  const double us = per_decision["median"].get<double>();
  return {{"config",
           {{"base", config.base},
            {"opponents", config.opponents},
            {"samples", config.samples},
            {"candidates", config.candidates},
            {"horizon_s", config.horizon_s}}},
          {"decision_us", per_decision},
          {"decisions_per_s_per_core", 1e6 / us},
          {"rollout_env_steps_per_decision", steps_per_decision},
          {"rollout_env_steps_per_s_per_core", steps_per_decision * 1e6 / us}};
}

}  // namespace uavarena

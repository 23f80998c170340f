// Shared by the league, report and exploit tests: a jammer scenario small enough that a
// whole league or best-response pipeline runs in seconds, training and league settings to
// match, and set_keys for writing any test config as on the command line.
#pragma once

#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "arena/scenario_config.h"
#include "league/league.h"
#include "players/trainer.h"

namespace uavarena::test {

template <typename Config>
void set_key(const KeyRegistry<Config>& keys, Config& c, const std::string& key,
             const std::string& value) {
  auto err = keys.set(c, key, value);
  ASSERT_FALSE(err) << *err;
}

// Sets space-separated "key=value" items, written as on the command line without the dashes:
// set_keys(scenario_keys(), c, "world.size_m=400 iot.count=3").
template <typename Config>
void set_keys(const KeyRegistry<Config>& keys, Config& c, const std::string& items) {
  std::istringstream in(items);
  for (std::string item; in >> item;) {
    const size_t eq = item.find('=');
    ASSERT_NE(eq, std::string::npos) << "'" << item << "' is not key=value";
    set_key(keys, c, item.substr(0, eq), item.substr(eq + 1));
  }
}

// 400 m world, 80 s deadline, 2 T2 UAVs, 3 devices, a jammer.
inline ScenarioConfig tiny_jammer_scenario() {
  ScenarioConfig c = *scenario_preset("jammer");
  set_keys(scenario_keys(), c,
           "world.size_m=400 world.deadline_s=80 traffic.count=2 iot.count=3 obs.max_devices=4 "
           "jammer.start_min_distance_m=150 jammer.flight_time_s=80");
  return c;
}

// 4 worlds, hidden 16, small replay: trainings of ~1000 steps take a fraction of a second.
inline TrainConfig tiny_train(const std::string& checkpoint_every) {
  TrainConfig t;
  set_keys(train_keys(), t,
           "train.worlds=4 train.hidden=16 d3qn.learning_starts=200 d3qn.replay_capacity=2000 "
           "d3qn.batch_size=16 d3qn.target_update_interval=50");
  set_key(train_keys(), t, "train.checkpoint_every", checkpoint_every);
  return t;
}

// A whole league in seconds: the tiny scenario and trainings, 2 generations of 1000-step
// trainings, payoff cells of 6 episodes.
inline LeagueSettings tiny_league(const std::string& meta_solver,
                                  const std::string& checkpoint_every, uint64_t seed) {
  LeagueSettings s;
  s.scenario = tiny_jammer_scenario();
  s.train = tiny_train(checkpoint_every);
  set_keys(league_keys(), s.league,
           "league.generations=2 league.eval_episodes=6 league.eval_worlds=6 "
           "league.collector_steps=1000 league.jammer_steps=1000");
  set_key(league_keys(), s.league, "league.meta_solver", meta_solver);
  s.seed = seed;
  return s;
}

}  // namespace uavarena::test

// Shared by the league, report and exploit tests: a jammer scenario small enough that a
// whole league or best-response pipeline runs in seconds, and training settings to match.
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <string>

#include "arena/scenario_config.h"
#include "players/trainer.h"

namespace uavarena::test {

template <typename Config>
void set_key(const KeyRegistry<Config>& keys, Config& c, const std::string& key,
             const std::string& value) {
  auto err = keys.set(c, key, value);
  ASSERT_FALSE(err) << *err;
}

// 400 m world, 80 s deadline, 2 T2 UAVs, 3 devices, a jammer.
inline ScenarioConfig tiny_jammer_scenario() {
  ScenarioConfig c = *scenario_preset("jammer");
  for (auto [k, v] : std::map<std::string, std::string>{{"world.size_m", "400"},
                                                        {"world.deadline_s", "80"},
                                                        {"traffic.count", "2"},
                                                        {"iot.count", "3"},
                                                        {"obs.max_devices", "4"},
                                                        {"jammer.start_min_distance_m", "150"},
                                                        {"jammer.flight_time_s", "80"}})
    set_key(scenario_keys(), c, k, v);
  return c;
}

// 4 worlds, hidden 16, small replay: trainings of ~1000 steps take a fraction of a second.
inline TrainConfig tiny_train(const std::string& checkpoint_every) {
  TrainConfig t;
  for (auto [k, v] :
       std::map<std::string, std::string>{{"train.worlds", "4"},
                                          {"train.hidden", "16"},
                                          {"train.checkpoint_every", checkpoint_every},
                                          {"d3qn.learning_starts", "200"},
                                          {"d3qn.replay_capacity", "2000"},
                                          {"d3qn.batch_size", "16"},
                                          {"d3qn.target_update_interval", "50"}})
    set_key(train_keys(), t, k, v);
  return t;
}

}  // namespace uavarena::test

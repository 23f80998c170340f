// Reward terms of the collector and the jammer (world.h, docs/model.md "Rewards"): for each
// term a situation where it fires, its sign (and value where it is simple to work out), that
// setting its weight to 0 removes exactly that term, and that the per-term breakdown sums to
// the reward.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <vector>

#include "arena/channel.h"
#include "arena/world.h"
#include "tests/support/worlds.h"

namespace uavarena {
namespace {

constexpr int32_t kHover = 0;

// Rotary-wing action: speed s (0 = slowest), heading h of H relative to the goal direction.
int32_t rotary_action(const KinematicsConfig& k, int s, int h) {
  return 1 + s * k.heading_count + h;
}
int32_t fastest_toward_goal(const KinematicsConfig& k) {
  return rotary_action(k, k.speed_count - 1, 0);
}
int32_t fastest_away_from_goal(const KinematicsConfig& k) {
  return rotary_action(k, k.speed_count - 1, k.heading_count / 2);
}

ScenarioConfig quiet(const std::string& name) {
  ScenarioConfig c = *scenario_preset(name);
  c.traffic_count = 0;
  return c;
}

// The paper's jammer: the SINR-loss proxy reward and a destination of its own, no flags.
ScenarioConfig paper_jammer() {
  ScenarioConfig c = quiet("jammer");
  c.jammer_reward.mode = "paper";
  c.jammer_destination = "random";
  c.obs_jammer_action_mask = "none";
  c.obs_jammer_record = false;
  return c;
}

void expect_breakdown_sums(const World& w) {
  for (int i = 0; i < w.collector_count(); ++i) {
    double sum = 0;
    for (double t : w.collector_terms(i)) sum += t;
    EXPECT_NEAR(sum, w.collector_step(i).reward, 1e-12) << "collector " << i;
  }
  double sum = 0;
  for (double t : w.jammer_terms()) sum += t;
  EXPECT_NEAR(sum, w.jammer_step().reward, 1e-12) << "jammer";
}

struct Case {
  ScenarioConfig config;
  std::function<void(World&)> setup = [](World&) {};
  int32_t action = kHover;  // every collector
  int32_t jammer_action = kHover;
  int steps = 1;
  uint64_t seed = 5;
};

World run(const Case& k) {
  World w = test_support::reset_world(k.config, k.seed);
  k.setup(w);
  std::vector<int32_t> actions(w.collector_count(), k.action);
  for (int s = 0; s < k.steps; ++s) {
    w.step(actions.data(), k.jammer_action);
    expect_breakdown_sums(w);
  }
  return w;
}

// One agent's reward as these tests read it: its per-term breakdown and its step reward.
template <size_t kTerms>
struct RewardReader {
  std::function<const std::array<double, kTerms>&(const World&)> terms;
  std::function<double(const World&)> reward;
  const char* (*term_name)(int);
};

// Runs the case with its weights and with the term's weight set to 0 (`without`). Checks the
// sign of the term in the first run, that it is exactly 0 in the second and that nothing else
// changed. Returns the term.
template <size_t kTerms>
double expect_term(const Case& base, int term, const std::function<void(ScenarioConfig&)>& without,
                   int sign, const RewardReader<kTerms>& agent) {
  SCOPED_TRACE(agent.term_name(term));
  const World on = run(base);
  const double value = agent.terms(on)[term];
  if (sign != 0) {
    EXPECT_EQ(value > 0 ? 1 : (value < 0 ? -1 : 0), sign) << value;
  }
  Case off_case = base;
  without(off_case.config);
  const World off = run(off_case);
  EXPECT_EQ(agent.terms(off)[term], 0.0);
  for (int t = 0; t < static_cast<int>(kTerms); ++t) {
    if (t != term) {
      EXPECT_EQ(agent.terms(off)[t], agent.terms(on)[t]) << agent.term_name(t);
    }
  }
  EXPECT_NEAR(agent.reward(off), agent.reward(on) - value, 1e-12);
  return value;
}

double expect_collector_term(const Case& base, CollectorTerm term,
                             double CollectorRewardConfig::*weight, int sign, int collector = 0) {
  const RewardReader<kCollectorTermCount> reader{
      [&](const World& w) -> const auto& {return w.collector_terms(collector);
}
, [&](const World& w) { return w.collector_step(collector).reward; }, collector_term_name
};  // namespace
return expect_term(
    base, term, [&](ScenarioConfig& c) { c.reward.*weight = 0.0; }, sign, reader);
}  // namespace uavarena

double expect_jammer_term(const Case& base, JammerTerm term, double JammerRewardConfig::*weight,
                          int sign) {
  const RewardReader<kJammerTermCount> reader{
      [](const World& w) -> const auto& {return w.jammer_terms();
}
, [](const World& w) { return w.jammer_step().reward; }, jammer_term_name
}
;
return expect_term(
    base, term, [&](ScenarioConfig& c) { c.jammer_reward.*weight = 0.0; }, sign, reader);
}

// A one-off penalty: a term that is minus its weight when it fires. Checked as
// expect_collector_term does; returns the world of the run with the weights.
World expect_collector_penalty(const Case& k, CollectorTerm term,
                               double CollectorRewardConfig::*weight) {
  EXPECT_EQ(expect_collector_term(k, term, weight, -1), -(k.config.reward.*weight));
  return run(k);
}

World expect_jammer_penalty(const Case& k, JammerTerm term, double JammerRewardConfig::*weight) {
  EXPECT_EQ(expect_jammer_term(k, term, weight, -1), -(k.config.jammer_reward.*weight));
  return run(k);
}

// A setup that puts collector 0 and the jammer at rest at the given points, each with a goal.
std::function<void(World&)> place_at_rest(Vec2 collector, Vec2 collector_goal, Vec2 jammer,
                                          Vec2 jammer_goal) {
  return [=](World& w) {
    w.set_collector_for_test(0, collector, {0, 0}, collector_goal);
    w.set_jammer_for_test(jammer, {0, 0}, jammer_goal);
  };
}

// Puts every device far from (500, 500) except device 0, which is right below it.
void device_below(World& w, const Vec2& p) {
  for (size_t k = 0; k < w.devices().size(); ++k)
    w.set_device_position_for_test(static_cast<int>(k), k == 0 ? p : Vec2(0, 1000));
}

// ---- collector terms ---------------------------------------------------------------------------

TEST(CollectorReward, Data) {
  Case k{quiet("single")};
  k.setup = [](World& w) {
    w.set_collector_for_test(0, {500, 500}, {0, 0}, {950, 950});
    device_below(w, {500, 500});
  };
  double value = expect_collector_term(k, kTermData, &CollectorRewardConfig::data, +1);
  World w = run(k);
  const Device& d = w.devices()[0];
  EXPECT_TRUE(d.associated);
  EXPECT_NEAR(
      value,
      k.config.reward.data * (d.initial_bits - d.remaining_bits) / w.metrics().bits_available,
      1e-12);
  // Far from every device: no data.
  k.setup = [](World& w) {
    w.set_collector_for_test(0, {500, 500}, {0, 0}, {950, 950});
    device_below(w, {0, 1000});
  };
  EXPECT_EQ(run(k).collector_terms(0)[kTermData], 0.0);
}

TEST(CollectorReward, Proximity) {
  Case k{quiet("single")};
  k.config.traffic_count = 1;
  k.setup = [](World& w) {
    w.set_collector_for_test(0, {500, 500}, {0, 0}, {950, 950});
    w.set_traffic_for_test(0, {530, 500}, {530, 1000}, 10.0);  // ends at (530, 510)
  };
  double value = expect_collector_term(k, kTermProximity, &CollectorRewardConfig::proximity, -1);
  const CollectorRewardConfig& r = k.config.reward;
  double gap = std::hypot(30.0, 10.0) - 5.0 - 5.0;
  EXPECT_NEAR(value, -r.proximity * (r.safety_distance_m - gap) / r.safety_distance_m, 1e-9);
  // Outside the safety distance: nothing.
  k.setup = [](World& w) {
    w.set_collector_for_test(0, {500, 500}, {0, 0}, {950, 950});
    w.set_traffic_for_test(0, {560, 500}, {560, 1000}, 10.0);
  };
  EXPECT_EQ(run(k).collector_terms(0)[kTermProximity], 0.0);
}

TEST(CollectorReward, Collision) {
  Case k{quiet("single")};
  k.config.traffic_count = 1;
  k.action = fastest_toward_goal(k.config.collector);
  k.setup = [](World& w) {
    w.set_collector_for_test(0, {400, 500}, {0, 0}, {900, 500});
    w.set_traffic_for_test(0, {410, 490}, {410, 1000}, 20.0);
  };
  World w = expect_collector_penalty(k, kTermCollision, &CollectorRewardConfig::collision);
  EXPECT_EQ(w.collectors()[0].status, UavStatus::kCollided);
  EXPECT_TRUE(w.collector_step(0).terminated);
  EXPECT_EQ(w.collector_terms(0)[kTermProximity], 0.0);  // the collision replaces it
}

TEST(CollectorReward, ObstacleEnteringNoFlyCircle) {
  Case k{quiet("single")};
  k.config.nofly_circles = "600 500 50";
  k.action = fastest_toward_goal(k.config.collector);
  k.setup = [](World& w) { w.set_collector_for_test(0, {530, 500}, {0, 0}, {900, 500}); };
  World w = expect_collector_penalty(k, kTermObstacle, &CollectorRewardConfig::obstacle);
  EXPECT_EQ(w.collectors()[0].status, UavStatus::kHitObstacle);
  EXPECT_TRUE(w.collector_step(0).terminated);
  // Hovering outside it: nothing.
  k.action = kHover;
  EXPECT_EQ(run(k).collector_terms(0)[kTermObstacle], 0.0);
}

TEST(CollectorReward, ObstacleLeavingTheArea) {
  Case k{quiet("single")};
  k.action = fastest_away_from_goal(k.config.collector);  // goal below, fly up and out
  k.setup = [](World& w) { w.set_collector_for_test(0, {500, 990}, {0, 0}, {500, 100}); };
  World w = expect_collector_penalty(k, kTermObstacle, &CollectorRewardConfig::obstacle);
  EXPECT_EQ(w.collectors()[0].status, UavStatus::kOutOfBounds);
  EXPECT_TRUE(w.metrics().obstacle);
}

TEST(CollectorReward, DeadlineInfeasible) {
  Case k{quiet("single")};
  k.config.deadline_s = 60;  // about 1270 m to fly at 20 m/s: 64 s, infeasible from the start
  k.setup = [](World& w) { w.set_collector_for_test(0, {50, 50}, {0, 0}, {950, 950}); };
  expect_collector_penalty(k, kTermDeadline, &CollectorRewardConfig::deadline);
  // With the default 400 s it is feasible.
  k.config.deadline_s = 400;
  EXPECT_EQ(run(k).collector_terms(0)[kTermDeadline], 0.0);
}

TEST(CollectorReward, MissedDeadline) {
  Case k{quiet("single")};
  k.config.deadline_s = 3;
  k.setup = [](World& w) { w.set_collector_for_test(0, {500, 500}, {0, 0}, {950, 950}); };
  k.steps = 2;
  EXPECT_EQ(run(k).collector_terms(0)[kTermMissedDeadline], 0.0);
  EXPECT_FALSE(run(k).episode_over());
  k.steps = 3;
  double value =
      expect_collector_term(k, kTermMissedDeadline, &CollectorRewardConfig::missed_deadline, -1);
  EXPECT_EQ(value, -k.config.reward.missed_deadline);
  World w = run(k);
  EXPECT_EQ(w.collectors()[0].status, UavStatus::kTimedOut);
  EXPECT_TRUE(w.collector_step(0).terminated);
  EXPECT_TRUE(w.metrics().timed_out);
  EXPECT_FALSE(w.metrics().success);
}

TEST(CollectorReward, Arrival) {
  Case k{quiet("single")};
  k.action = fastest_toward_goal(k.config.collector);  // 20 m, through the goal 15 m ahead
  k.setup = [](World& w) { w.set_collector_for_test(0, {585, 500}, {0, 0}, {600, 500}); };
  double value = expect_collector_term(k, kTermArrival, &CollectorRewardConfig::arrival, +1);
  EXPECT_EQ(value, k.config.reward.arrival);
  World w = run(k);
  EXPECT_EQ(w.collectors()[0].status, UavStatus::kArrived);
  EXPECT_TRUE(w.collector_step(0).terminated);
  EXPECT_TRUE(w.metrics().success);
  // Hovering 15 m short of it: not arrived (radius 10 m).
  k.action = kHover;
  EXPECT_EQ(run(k).collector_terms(0)[kTermArrival], 0.0);
}

TEST(CollectorReward, Step) {
  Case k{quiet("single")};
  for (int steps : {1, 7}) {
    k.steps = steps;
    double value = expect_collector_term(k, kTermStep, &CollectorRewardConfig::step, -1);
    EXPECT_EQ(value, -k.config.reward.step);
  }
}

TEST(CollectorReward, JammerDistance) {
  Case k{quiet("jammer")};
  k.setup = place_at_rest({500, 500}, {950, 950}, {600, 500}, {900, 100});
  double value =
      expect_collector_term(k, kTermJammerDistance, &CollectorRewardConfig::jammer_distance, -1);
  const CollectorRewardConfig& r = k.config.reward;
  EXPECT_NEAR(value, -r.jammer_distance * (r.jammer_range_m - 100.0) / r.jammer_range_m, 1e-9);
  // Beyond the range: nothing.
  k.setup = place_at_rest({500, 500}, {950, 950}, {900, 500}, {900, 100});
  EXPECT_EQ(run(k).collector_terms(0)[kTermJammerDistance], 0.0);
  // No jammer, no term.
  Case single{quiet("single")};
  single.steps = 20;
  EXPECT_EQ(run(single).collector_terms(0)[kTermJammerDistance], 0.0);
}

TEST(CollectorReward, PeerDistance) {
  Case k{quiet("swarm")};
  // 45 m apart: inside the 60 m peer range, but the 35 m gap is outside the safety distance.
  k.setup = [](World& w) {
    w.set_collector_for_test(0, {500, 500}, {0, 0}, {950, 950});
    w.set_collector_for_test(1, {545, 500}, {0, 0}, {950, 900});
  };
  const CollectorRewardConfig& r = k.config.reward;
  for (int i = 0; i < 2; ++i) {
    double value =
        expect_collector_term(k, kTermPeerDistance, &CollectorRewardConfig::peer_distance, -1, i);
    EXPECT_NEAR(value, -r.peer_distance * (r.peer_range_m - 45.0) / r.peer_range_m, 1e-9);
    EXPECT_EQ(run(k).collector_terms(i)[kTermProximity], 0.0);
  }
  // 100 m apart: nothing.
  k.setup = [](World& w) {
    w.set_collector_for_test(0, {500, 500}, {0, 0}, {950, 950});
    w.set_collector_for_test(1, {600, 500}, {0, 0}, {950, 900});
  };
  EXPECT_EQ(run(k).collector_terms(0)[kTermPeerDistance], 0.0);
}

// Potential-based shaping toward the nearest device with data left (then the goal).
TEST(CollectorReward, Shaping) {
  Case k{quiet("single")};
  k.config.reward.shaping = 5.0;
  k.config.reward.shaping_gamma = 0.9;
  // Device 0 lies 100 m ahead on the way to the goal; the others are far away (finished).
  k.setup = [](World& w) {
    w.set_collector_for_test(0, {500, 500}, {0, 0}, {900, 500});
    for (size_t d = 1; d < w.devices().size(); ++d)
      w.set_device_remaining_for_test(static_cast<int>(d), 0.0);
    w.set_device_position_for_test(0, {600, 500});
  };
  k.action = fastest_toward_goal(k.config.collector);  // 20 m toward the device
  const double L = k.config.size_m;
  double value = expect_collector_term(k, kTermShaping, &CollectorRewardConfig::shaping, +1);
  EXPECT_NEAR(value, 5.0 * (0.9 * (-80.0 / L) - (-100.0 / L)), 1e-9);
  // Flying away: negative.
  k.action = fastest_away_from_goal(k.config.collector);
  EXPECT_NEAR(run(k).collector_terms(0)[kTermShaping], 5.0 * (0.9 * (-120.0 / L) + 100.0 / L),
              1e-9);
  // No device left: the potential is the distance to the goal (400 m, then 380 m).
  k.action = fastest_toward_goal(k.config.collector);
  auto base_setup = k.setup;
  k.setup = [base_setup](World& w) {
    base_setup(w);
    w.set_device_remaining_for_test(0, 0.0);
  };
  EXPECT_NEAR(run(k).collector_terms(0)[kTermShaping], 5.0 * (0.9 * (-380.0 / L) + 400.0 / L),
              1e-9);
  // The last step (arrival) has Phi(s') = 0: the shaping sums to -Phi(s_0) over an episode
  // when gamma is 1.
  k.config.reward.shaping_gamma = 1.0;
  k.setup = [](World& w) {
    w.set_collector_for_test(0, {585, 500}, {0, 0}, {600, 500});
    for (size_t d = 0; d < w.devices().size(); ++d)
      w.set_device_remaining_for_test(static_cast<int>(d), 0.0);
  };
  World w = run(k);
  EXPECT_EQ(w.collectors()[0].status, UavStatus::kArrived);
  EXPECT_NEAR(w.collector_terms(0)[kTermShaping], 5.0 * 15.0 / L, 1e-9);
}

TEST(CollectorReward, DoneAgentsGetNothing) {
  Case k{quiet("single")};
  k.action = fastest_toward_goal(k.config.collector);
  k.setup = [](World& w) { w.set_collector_for_test(0, {585, 500}, {0, 0}, {600, 500}); };
  World w = run(k);
  ASSERT_TRUE(w.episode_over());
  double reward = w.collector_step(0).reward;
  int steps = w.step_count();
  int32_t a = 0;
  w.step(&a, 0);  // ignored after the end
  EXPECT_EQ(w.step_count(), steps);
  EXPECT_EQ(w.collector_step(0).reward, reward);
}

// ---- jammer terms ------------------------------------------------------------------------------

TEST(JammerReward, Sinr) {
  Case k{paper_jammer()};
  k.setup = [](World& w) {
    w.set_collector_for_test(0, {500, 500}, {0, 0}, {950, 950});
    device_below(w, {500, 500});
    w.set_jammer_for_test({650, 500}, {0, 0}, {900, 100});
  };
  double value = expect_jammer_term(k, kJamTermSinr, &JammerRewardConfig::sinr, +1);
  ChannelModel ch(k.config);
  double loss_db = 10 * std::log10(1 + ch.jammer_rx_mw(150.0) / ch.noise_mw);
  EXPECT_NEAR(value, k.config.jammer_reward.sinr * std::min(loss_db / 20, 1.0), 1e-9);
  // The collector has no decodable device: nothing to jam.
  k.setup = [](World& w) {
    w.set_collector_for_test(0, {500, 500}, {0, 0}, {950, 950});
    device_below(w, {0, 1000});
    w.set_jammer_for_test({650, 500}, {0, 0}, {900, 100});
  };
  EXPECT_EQ(run(k).jammer_terms()[kJamTermSinr], 0.0);
}

TEST(JammerReward, JammingLowersTheCollectorsSinr) {
  Case k{paper_jammer()};
  auto place = [](double jammer_x) {
    return [jammer_x](World& w) {
      w.set_collector_for_test(0, {500, 500}, {0, 0}, {950, 950});
      device_below(w, {500, 500});
      w.set_jammer_for_test({jammer_x, 500}, {0, 0}, {900, 100});
    };
  };
  k.setup = place(990);
  double far = run(k).collector_sinr_db(0);
  k.setup = place(650);
  double near = run(k).collector_sinr_db(0);
  EXPECT_GT(far, near);
}

TEST(JammerReward, Distance) {
  Case k{paper_jammer()};
  k.setup = place_at_rest({500, 500}, {950, 950}, {800, 900}, {900, 100});
  double value = expect_jammer_term(k, kJamTermDistance, &JammerRewardConfig::distance, -1);
  EXPECT_NEAR(value, -k.config.jammer_reward.distance * 500.0 / k.config.size_m, 1e-9);
}

TEST(JammerReward, Collision) {
  Case k{paper_jammer()};
  k.action = fastest_toward_goal(k.config.collector);
  k.jammer_action = fastest_toward_goal(k.config.jammer);
  k.setup = place_at_rest({500, 500}, {900, 500}, {510, 490}, {510, 900});
  World w = expect_jammer_penalty(k, kJamTermCollision, &JammerRewardConfig::collision);
  EXPECT_EQ(w.jammer().status, UavStatus::kCollided);
  EXPECT_TRUE(w.jammer_step().terminated);
  EXPECT_EQ(w.collector_terms(0)[kTermCollision], -k.config.reward.collision);
}

TEST(JammerReward, ObstacleLeavingTheArea) {
  Case k{paper_jammer()};
  k.jammer_action = fastest_away_from_goal(k.config.jammer);
  k.setup = place_at_rest({100, 100}, {950, 950}, {500, 990}, {500, 100});
  World w = expect_jammer_penalty(k, kJamTermObstacle, &JammerRewardConfig::obstacle);
  EXPECT_EQ(w.jammer().status, UavStatus::kOutOfBounds);
  EXPECT_FALSE(w.jammer_active());
  EXPECT_FALSE(w.episode_over());  // the collector goes on
}

TEST(JammerReward, ObstacleEnteringNoFlyCircle) {
  Case k{paper_jammer()};
  k.config.nofly_circles = "700 700 40";
  k.jammer_action = fastest_toward_goal(k.config.jammer);
  k.setup = place_at_rest({100, 100}, {950, 950}, {648, 700}, {900, 700});
  expect_jammer_penalty(k, kJamTermObstacle, &JammerRewardConfig::obstacle);
  EXPECT_EQ(run(k).jammer().status, UavStatus::kHitObstacle);
}

TEST(JammerReward, MissedDeadline) {
  Case k{paper_jammer()};
  k.config.jammer_flight_time_s = 3;
  k.setup = [](World& w) { w.set_jammer_for_test({600, 600}, {0, 0}, {900, 100}); };
  k.steps = 2;
  EXPECT_EQ(run(k).jammer_terms()[kJamTermMissedDeadline], 0.0);
  k.steps = 3;
  double value =
      expect_jammer_term(k, kJamTermMissedDeadline, &JammerRewardConfig::missed_deadline, -1);
  EXPECT_EQ(value, -k.config.jammer_reward.missed_deadline);
  World w = run(k);
  EXPECT_EQ(w.jammer().status, UavStatus::kTimedOut);
  EXPECT_TRUE(w.jammer_step().terminated);
}

TEST(JammerReward, Arrival) {
  Case k{paper_jammer()};
  k.jammer_action = fastest_toward_goal(k.config.jammer);
  k.setup = [](World& w) { w.set_jammer_for_test({585, 700}, {0, 0}, {600, 700}); };
  double value = expect_jammer_term(k, kJamTermArrival, &JammerRewardConfig::arrival, +1);
  EXPECT_EQ(value, k.config.jammer_reward.arrival);
  World w = run(k);
  EXPECT_EQ(w.jammer().status, UavStatus::kArrived);
  // The episode goes on for the collector; the jammer no longer acts.
  int32_t a = kHover;
  w.step(&a, 0);
  EXPECT_FALSE(w.jammer_step().acted);
  EXPECT_EQ(w.jammer_step().reward, 0.0);
}

TEST(JammerReward, Step) {
  Case k{paper_jammer()};
  EXPECT_EQ(run(k).jammer_terms()[kJamTermStep], 0.0);  // default weight 0
  k.config.jammer_reward.step = 0.1;
  double value = expect_jammer_term(k, kJamTermStep, &JammerRewardConfig::step, -1);
  EXPECT_EQ(value, -0.1);
}

TEST(JammerReward, NothingWithoutAJammer) {
  Case k{quiet("single")};
  k.steps = 10;
  World w = run(k);
  for (double t : w.jammer_terms()) EXPECT_EQ(t, 0.0);
  EXPECT_FALSE(w.jammer_step().acted);
}

// ---- payoff alignment: the game reward of the jammer, the data_on_success collector ------------

// Plays one episode of a jammer world to its end: the collector flies toward its goal for
// `fly_steps`, hovers for `hover_steps` (long enough to miss the deadline when asked), then
// flies on; the jammer hovers or flies `jammer_action`. Returns the sums of the jammer's score
// terms and of the collector's data terms, and whether the jammer was flying when the mission
// ended.
struct EpisodeSums {
  double jammer_score = 0, collector_data = 0;
  bool jammer_flew_to_the_end = false;
  EpisodeMetrics metrics;
};
EpisodeSums play_to_the_end(const ScenarioConfig& c, uint64_t seed, int fly_steps, int hover_steps,
                            int32_t jammer_action) {
  World w(c);
  w.reset(seed);
  EpisodeSums out;
  int32_t toward = fastest_toward_goal(c.collector);
  for (int step = 0; !w.episode_over(); ++step) {
    int32_t a = step >= fly_steps && step < fly_steps + hover_steps ? kHover : toward;
    w.step(&a, jammer_action);
    out.jammer_score += w.jammer_terms()[kJamTermScore];
    out.collector_data += w.collector_terms(0)[kTermData];
    if (w.episode_over()) out.jammer_flew_to_the_end = w.jammer_step().acted;
  }
  out.metrics = w.metrics();
  return out;
}

ScenarioConfig game() {
  ScenarioConfig c = quiet("jammer");
  c.reward.data_on_success = true;
  return c;
}

TEST(JammerReward, GameModeSumsToMinusTheMissionScore) {
  ScenarioConfig c = game();
  ASSERT_FALSE(validate(c).has_value()) << *validate(c);
  int successes = 0, failures = 0, scored = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    // Straight home (data from the devices it passes), or 20 steps out, then hovering past
    // the deadline.
    for (int hover : {0, 100, 300}) {
      EpisodeSums e = play_to_the_end(c, seed, 20, hover, kHover);
      ASSERT_TRUE(e.jammer_flew_to_the_end);
      EXPECT_NEAR(e.jammer_score, -c.jammer_reward.score * e.metrics.mission_score(), 1e-9)
          << "seed " << seed << " hover " << hover;
      (e.metrics.success ? successes : failures) += 1;
      scored += e.metrics.mission_score() > 0;
    }
  }
  EXPECT_GT(successes, 0);
  EXPECT_GT(failures, 0);
  EXPECT_GT(scored, 0);
}

TEST(JammerReward, GameModeJammerThatStopsFlyingConcedesTheRest) {
  ScenarioConfig c = game();
  // Flying away from its frame's reference point, it leaves the area long before the
  // collector, which waits 150 s first, lands.
  EpisodeSums e = play_to_the_end(c, 3, 0, 150, fastest_away_from_goal(c.jammer));
  ASSERT_FALSE(e.jammer_flew_to_the_end);
  EXPECT_TRUE(e.metrics.success);
  EXPECT_NEAR(e.jammer_score, -c.jammer_reward.score, 1e-9);  // as if the collector scored 1
}

TEST(JammerReward, GameModePaysOnlyTheScoreAndTheSafetyTerms) {
  ScenarioConfig c = game();
  World w(c);
  w.reset(4);
  Rng rng(5);
  while (!w.episode_over()) {
    int32_t a = static_cast<int32_t>(rng.index(w.collector_actions().size()));
    w.step(&a, static_cast<int32_t>(rng.index(w.jammer_actions().size())));
    for (int t :
         {kJamTermSinr, kJamTermDistance, kJamTermMissedDeadline, kJamTermArrival, kJamTermStep})
      EXPECT_EQ(w.jammer_terms()[t], 0.0) << jammer_term_name(t);
    expect_breakdown_sums(w);
  }
}

TEST(JammerReward, GameModeEndsTheJammersEpisodeWithTheMission) {
  ScenarioConfig c = game();
  World w(c);
  w.reset(2);
  int32_t toward = fastest_toward_goal(c.collector);
  while (!w.episode_over()) w.step(&toward, kHover);
  ASSERT_TRUE(w.jammer_step().acted);
  EXPECT_TRUE(w.jammer_step().terminated);  // nothing is left to win: no bootstrap
  EXPECT_FALSE(w.jammer_step().truncated);
  c.jammer_reward.mode = "paper";
  World p(c);
  p.reset(2);
  while (!p.episode_over()) p.step(&toward, kHover);
  EXPECT_TRUE(p.jammer_step().truncated);
}

TEST(JammerReward, WithoutADestinationTheJammerNeverArrives) {
  ScenarioConfig c = quiet("jammer");
  ASSERT_EQ(c.jammer_destination, "none");
  Case k{c};
  k.jammer_action = fastest_toward_goal(c.jammer);
  // Its goal is the landing square's centre, only the frame's reference point.
  k.setup = [&](World& w) {
    EXPECT_EQ(w.jammer().goal, Vec2::Constant(c.size_m - 0.5 * c.landing_size_m));
    w.set_jammer_for_test({935, 950}, {0, 0}, w.jammer().goal);
  };
  k.steps = 3;
  World w = run(k);
  EXPECT_TRUE(w.jammer().flying());
  EXPECT_EQ(w.jammer_terms()[kJamTermArrival], 0.0);
}

TEST(CollectorReward, DataOnSuccessSumsToDataTimesTheMissionScore) {
  ScenarioConfig c = game();
  c.jammer_enabled = false;
  int failures = 0;
  for (uint64_t seed = 1; seed <= 8; ++seed)
    for (int hover : {0, 300}) {
      EpisodeSums e = play_to_the_end(c, seed, 20, hover, kHover);
      EXPECT_NEAR(e.collector_data, c.reward.data * e.metrics.mission_score(), 1e-9);
      if (!e.metrics.success) {
        ++failures;
        EXPECT_GT(e.metrics.bits_collected, 0.0);  // it did collect, and was paid nothing
      }
    }
  EXPECT_GT(failures, 0);
  // Off (the default), a failed mission keeps its data reward.
  c.reward.data_on_success = false;
  EpisodeSums e = play_to_the_end(c, 1, 20, 300, kHover);
  ASSERT_FALSE(e.metrics.success);
  EXPECT_NEAR(e.collector_data, c.reward.data * e.metrics.bits_collected / e.metrics.bits_available,
              1e-9);
}

// ---- breakdown over random play ----------------------------------------------------------------

TEST(Reward, BreakdownSumsOverRandomEpisodes) {
  for (const char* name : {"single", "swarm", "jammer"}) {
    ScenarioConfig c = *scenario_preset(name);
    c.nofly_circles = "500 500 60";
    World w(c);
    Rng rng(99);
    std::vector<int32_t> actions(w.collector_count());
    for (int episode = 0; episode < 4; ++episode) {
      w.reset(1000 + episode);
      while (!w.episode_over()) {
        for (int32_t& a : actions)
          a = static_cast<int32_t>(rng.index(w.collector_actions().size()));
        w.step(actions.data(), static_cast<int32_t>(rng.index(w.jammer_actions().size())));
        expect_breakdown_sums(w);
        if (::testing::Test::HasFailure()) return;
      }
    }
  }
}

}  // namespace
}  // namespace uavarena

namespace uavarena {
namespace {

// DR and the mission score have one definition (EpisodeMetrics): DR is the share of the data
// collected, 1 when there was none to collect; the score is success x DR.
TEST(EpisodeMetrics, DataRateAndMissionScoreHaveOneDefinition) {
  EpisodeMetrics m;
  m.success = true;
  EXPECT_EQ(m.data_rate(), 1.0);  // nothing to collect, nothing missed
  EXPECT_EQ(m.mission_score(), 1.0);
  m.bits_available = 20;
  m.bits_collected = 5;
  EXPECT_EQ(m.data_rate(), 0.25);
  EXPECT_EQ(m.mission_score(), 0.25);
  m.success = false;
  EXPECT_EQ(m.data_rate(), 0.25);
  EXPECT_EQ(m.mission_score(), 0.0);
}

}  // namespace
}  // namespace uavarena

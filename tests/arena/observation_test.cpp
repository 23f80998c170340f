// Observation layouts (arena/observation.h) and the writers in World: block sizes and offsets
// by name, invariance of the agent-centric frame under rigid motions of the whole world,
// ordering and masks of the slots, and the history traces.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "arena/world.h"
#include "tests/support/worlds.h"

namespace uavarena {
namespace {

constexpr int32_t kHover = 0;

int32_t fastest_toward_goal(const KinematicsConfig& k) {
  return 1 + (k.speed_count - 1) * k.heading_count;
}

// Vector v in the frame whose x-axis has angle a, divided by scale (as the writer does).
Vec2 in_frame(const Vec2& v, double a, double scale) {
  return rotate(v, -a) / scale;
}

double frame_angle(const Vec2& position, const Vec2& goal) {
  Vec2 d = goal - position;
  return std::atan2(d.y(), d.x());
}

float at(const std::vector<float>& obs, const ObservationLayout& l, const std::string& block,
         int record, const std::string& field) {
  return obs[l.offset(block, record, field)];
}

std::vector<float> collector_obs(const World& w, int i, const ObservationLayout& l) {
  std::vector<float> out(l.size(), -7.0f);  // poison: every float must be written
  w.write_collector_observation(i, l, out.data());
  return out;
}

std::vector<float> jammer_obs(const World& w, const ObservationLayout& l) {
  std::vector<float> out(l.size(), -7.0f);
  w.write_jammer_observation(l, out.data());
  return out;
}

// ---- layouts -----------------------------------------------------------------------------------

TEST(ObservationLayout, CollectorBlocksByName) {
  ObservationSpec spec;  // 6 UAVs, 40 devices, 2 obstacles, no jammer trace, no peers
  ObservationLayout l(Role::kCollector, spec);
  struct Expect {
    const char* name;
    int offset, count, width;
  };
  const Expect expected[] = {{"self", 0, 1, 8},      {"uavs", 8, 6, 7},
                             {"devices", 50, 40, 7}, {"obstacles", 330, 2, 3},
                             {"time", 336, 1, 3},    {"jammer_trace", 339, 0, 3},
                             {"peers", 339, 0, 9}};
  ASSERT_EQ(l.blocks().size(), std::size(expected));
  for (size_t b = 0; b < std::size(expected); ++b) {
    const ObservationBlock& block = l.block(expected[b].name);
    EXPECT_EQ(l.blocks()[b].name, expected[b].name);
    EXPECT_EQ(block.offset, expected[b].offset) << expected[b].name;
    EXPECT_EQ(block.count, expected[b].count) << expected[b].name;
    EXPECT_EQ(block.width, expected[b].width) << expected[b].name;
    EXPECT_EQ(static_cast<int>(block.fields.size()), block.width);
  }
  EXPECT_EQ(l.size(), 339);
  EXPECT_EQ(l.offset("self", 0, "goal_distance"), 0);
  EXPECT_EQ(l.offset("uavs", 2, "gap"), 8 + 2 * 7 + 6);
  EXPECT_EQ(l.offset("devices", 3, "active"), 50 + 3 * 7 + 3);
  EXPECT_EQ(l.offset("time", 0, "slack"), 337);
  EXPECT_THROW(l.block("collector_trace"), std::out_of_range);
  EXPECT_THROW(l.offset("devices", 0, "no_such_field"), std::out_of_range);
  EXPECT_NE(l.describe().find("devices"), std::string::npos);
}

TEST(ObservationLayout, CollectorWithJammerTraceAndPeers) {
  ObservationSpec spec;
  spec.max_uavs = 4;
  spec.max_devices = 10;
  spec.jammer_history = 5;
  spec.max_peers = 3;
  ObservationLayout l(Role::kCollector, spec);
  EXPECT_EQ(l.block("jammer_trace").offset, 8 + 28 + 70 + 6 + 3);
  EXPECT_EQ(l.block("jammer_trace").count, 5);
  EXPECT_EQ(l.block("peers").offset, 115 + 15);
  EXPECT_EQ(l.block("peers").count, 3);
  EXPECT_EQ(l.size(), 130 + 27);
  EXPECT_EQ(l.offset("peers", 1, "goal_py"), 130 + 9 + 7);
}

TEST(ObservationLayout, JammerBlocksByName) {
  ScenarioConfig c = *scenario_preset("jammer");
  // The game's layout: the paper's blocks, then the collector record and the flags.
  ObservationLayout game(Role::kJammer, jammer_spec(c));
  std::vector<std::string> game_names;
  for (const ObservationBlock& b : game.blocks()) game_names.push_back(b.name);
  EXPECT_EQ(game_names,
            (std::vector<std::string>{"self", "uavs", "collector_trace", "devices", "obstacles",
                                      "time", "collector_record", "legal_actions"}));
  EXPECT_EQ(game.block("collector_record").offset, 283);
  EXPECT_EQ(game.block("collector_record").width, ObservationLayout::kCollectorRecordWidth);
  EXPECT_EQ(game.legal_actions_offset(), 293);
  EXPECT_EQ(game.block("legal_actions").count, VelocitySet(c.jammer, c.step_s).size());
  // The paper's layout (and that of checkpoints made before the record and the flags).
  c.obs_jammer_record = false;
  c.obs_jammer_action_mask = "none";
  ObservationLayout l(Role::kJammer, jammer_spec(c));
  ASSERT_EQ(c.jammer_obs_history, 4);
  std::vector<std::string> names;
  for (const ObservationBlock& b : l.blocks()) names.push_back(b.name);
  EXPECT_EQ(names, (std::vector<std::string>{"self", "uavs", "collector_trace", "devices",
                                             "obstacles", "time"}));
  EXPECT_EQ(l.block("collector_trace").offset, 50);
  EXPECT_EQ(l.block("collector_trace").count, 4);
  EXPECT_EQ(l.block("collector_trace").width, 6);
  EXPECT_EQ(l.block("devices").offset, 74);
  EXPECT_EQ(l.block("devices").width, 5);
  EXPECT_EQ(l.block("obstacles").offset, 274);
  EXPECT_EQ(l.block("time").offset, 280);
  EXPECT_EQ(l.size(), 283);
  EXPECT_THROW(l.block("peers"), std::out_of_range);
}

TEST(ObservationLayout, BlocksAreContiguous) {
  for (Role role : {Role::kCollector, Role::kJammer}) {
    ObservationSpec spec;
    spec.jammer_history = 3;
    spec.max_peers = role == Role::kCollector ? 2 : 0;
    ObservationLayout l(role, spec);
    int offset = 0;
    for (const ObservationBlock& b : l.blocks()) {
      EXPECT_EQ(b.offset, offset) << b.name;
      offset += b.count * b.width;
    }
    EXPECT_EQ(offset, l.size());
  }
}

TEST(ObservationLayout, SpecsFromConfig) {
  ScenarioConfig c = *scenario_preset("swarm");
  ObservationSpec s = collector_spec(c);
  EXPECT_EQ(s.max_uavs, c.obs_max_uavs);
  EXPECT_EQ(s.max_devices, c.obs_max_devices);
  EXPECT_EQ(s.max_peers, c.obs_max_peers);
  EXPECT_EQ(s.jammer_history, c.obs_jammer_history);
  ObservationSpec j = jammer_spec(c);
  EXPECT_EQ(j.jammer_history, c.jammer_obs_history);
  EXPECT_EQ(j.max_peers, 0);
}

// ---- invariance under rigid motions ------------------------------------------------------------

// A world mid-episode with something in every block: the collectors in the middle of the area,
// two T2 UAVs and the jammer (if any) close by, a few random steps to give everyone a velocity.
World busy_world(ScenarioConfig c, uint64_t seed) {
  c.traffic_count = 6;
  EXPECT_FALSE(validate(c).has_value());
  World w(c);
  w.reset(seed);
  for (int i = 0; i < w.collector_count(); ++i)
    w.set_collector_for_test(i, Vec2(400 + 70 * i, 450 + 10 * i), Vec2::Zero(),
                             Vec2(950 - 20 * i, 930));
  w.set_traffic_for_test(0, {430, 380}, {430, 1000}, 12);
  w.set_traffic_for_test(1, {350, 520}, {1000, 520}, 15);
  w.set_jammer_for_test({470, 560}, Vec2::Zero(), {50, 900});
  Rng rng(seed);
  std::vector<int32_t> actions(w.collector_count());
  for (int s = 0; s < 4; ++s) {
    for (int32_t& a : actions) a = 1 + static_cast<int32_t>(rng.index(16));  // slowest speed
    w.step(actions.data(), 1 + static_cast<int32_t>(rng.index(16)));
  }
  EXPECT_FALSE(w.episode_over());
  return w;
}

int mask_count(const std::vector<float>& obs, const ObservationLayout& l, const std::string& name) {
  const ObservationBlock& b = l.block(name);
  int n = 0;
  for (int r = 0; r < b.count; ++r) n += obs[b.offset + r * b.width] == 1.0f;
  return n;
}

void expect_invariant(const World& w, const ObservationLayout& cl, const ObservationLayout& jl) {
  const double angles[] = {0.0, 0.3, -1.9, M_PI, 2.5};
  const Vec2 shifts[] = {{0, 0}, {-3000, 1234.5}, {17.25, -0.5}, {500, 500}, {-800, -2200}};
  for (int t = 0; t < 5; ++t) {
    World moved = w;
    moved.transform_for_test(angles[t], shifts[t]);
    for (int i = 0; i < w.collector_count(); ++i) {
      std::vector<float> a = collector_obs(w, i, cl), b = collector_obs(moved, i, cl);
      for (int k = 0; k < cl.size(); ++k)
        ASSERT_NEAR(a[k], b[k], 1e-4) << "collector " << i << " float " << k << " transform " << t;
    }
    if (w.has_jammer()) {
      std::vector<float> a = jammer_obs(w, jl), b = jammer_obs(moved, jl);
      for (int k = 0; k < jl.size(); ++k)
        ASSERT_NEAR(a[k], b[k], 1e-4) << "jammer float " << k << " transform " << t;
    }
  }
}

TEST(ObservationInvariance, Single) {
  ScenarioConfig c = *scenario_preset("single");
  c.obs_boundary = false;  // a rotation moves the entities relative to the area boundary
  ObservationLayout cl(Role::kCollector, collector_spec(c)), jl(Role::kJammer, jammer_spec(c));
  for (uint64_t seed : {1, 2, 3}) {
    World w = busy_world(c, seed);
    std::vector<float> o = collector_obs(w, 0, cl);
    EXPECT_GE(mask_count(o, cl, "uavs"), 2);
    EXPECT_EQ(mask_count(o, cl, "devices"), c.iot_count);
    expect_invariant(w, cl, jl);
  }
}

TEST(ObservationInvariance, SwarmOfThreeWithPeers) {
  ScenarioConfig c = *scenario_preset("swarm");
  c.obs_boundary = false;  // a rotation moves the entities relative to the area boundary
  c.collector_count = 3;
  c.obs_max_peers = 3;
  ObservationLayout cl(Role::kCollector, collector_spec(c)), jl(Role::kJammer, jammer_spec(c));
  for (uint64_t seed : {4, 5}) {
    World w = busy_world(c, seed);
    int devices = 0;
    for (int i = 0; i < 3; ++i) {
      std::vector<float> o = collector_obs(w, i, cl);
      EXPECT_EQ(mask_count(o, cl, "peers"), 2) << i;
      devices += mask_count(o, cl, "devices");
    }
    EXPECT_EQ(devices, c.iot_count);  // each device in exactly one collector's state
    expect_invariant(w, cl, jl);
  }
}

TEST(ObservationInvariance, JammerAndCollectorUnderJamming) {
  ScenarioConfig c = *scenario_preset("jammer");
  c.obs_boundary = false;  // a rotation moves the entities relative to the area boundary
  c.obs_action_mask = c.obs_jammer_action_mask = "none";  // the flags read the boundary too
  ASSERT_TRUE(c.obs_jammer_record);
  ASSERT_GT(c.obs_jammer_history, 0);
  ObservationLayout cl(Role::kCollector, collector_spec(c)), jl(Role::kJammer, jammer_spec(c));
  for (uint64_t seed : {6, 7}) {
    World w = busy_world(c, seed);
    std::vector<float> o = collector_obs(w, 0, cl);
    EXPECT_EQ(mask_count(o, cl, "jammer_trace"), c.obs_jammer_history);
    std::vector<float> j = jammer_obs(w, jl);
    EXPECT_EQ(mask_count(j, jl, "collector_trace"), c.jammer_obs_history);
    EXPECT_EQ(mask_count(j, jl, "devices"), c.iot_count);
    expect_invariant(w, cl, jl);
  }
}

TEST(ObservationInvariance, ObservationsChangeWhenOnlyTheAgentMoves) {
  // Sanity check of the check: moving the collector alone does change its observation.
  ScenarioConfig c = *scenario_preset("single");
  ObservationLayout cl(Role::kCollector, collector_spec(c));
  World w = busy_world(c, 1);
  World moved = w;
  const UavState& u = w.collectors()[0];
  moved.set_collector_for_test(0, u.position + Vec2(30, -10), u.velocity, u.goal);
  std::vector<float> a = collector_obs(w, 0, cl), b = collector_obs(moved, 0, cl);
  double diff = 0;
  for (int k = 0; k < cl.size(); ++k) diff = std::max(diff, std::abs(double(a[k]) - b[k]));
  EXPECT_GT(diff, 1e-2);
}

// ---- slots -------------------------------------------------------------------------------------

TEST(ObservationSlots, DevicesNearestFirstAndEmptySlotsZero) {
  for (const char* name : {"single", "swarm"}) {
    ScenarioConfig c = *scenario_preset(name);
    c.collector_count = std::string(name) == "swarm" ? 3 : 1;
    c.iot_count = 17;
    ObservationLayout cl(Role::kCollector, collector_spec(c));
    World w = busy_world(c, 11);
    const ObservationBlock& b = cl.block("devices");
    for (int i = 0; i < w.collector_count(); ++i) {
      std::vector<float> o = collector_obs(w, i, cl);
      int group = 0;
      for (const Device& d : w.devices()) group += d.group == i;
      double last = -1;
      for (int r = 0; r < b.count; ++r) {
        const float* s = o.data() + b.offset + r * b.width;
        if (r < group) {
          EXPECT_EQ(s[0], 1.0f);
          double dist = std::hypot(s[1], s[2]);
          EXPECT_GE(dist, last - 1e-6) << name << " collector " << i << " slot " << r;
          last = dist;
          EXPECT_GE(s[6], 0.0f);
          EXPECT_LE(s[6], 1.0f);
        } else {
          for (int f = 0; f < b.width; ++f) EXPECT_EQ(s[f], 0.0f) << "slot " << r << " field " << f;
        }
      }
    }
  }
}

// obs.device_order: active_first lists devices with data left before finished ones (each
// part nearest first), for both roles; nearest lists all of them nearest first.
TEST(ObservationSlots, ActiveFirstPutsNearestActiveDeviceInSlotZero) {
  ScenarioConfig c = *scenario_preset("jammer");
  c.iot_count = 3;
  for (const char* order : {"active_first", "nearest"}) {
    SCOPED_TRACE(order);
    c.obs_device_order = order;
    World w(c);
    w.reset(5);
    const Vec2 p = w.collectors()[0].position;
    w.set_jammer_for_test(p + Vec2(0, 1), Vec2::Zero(), Vec2(900, 900));
    // Device 0 is nearest but finished; device 1 is next; device 2 is farthest.
    w.set_device_position_for_test(0, p + Vec2(10, 0));
    w.set_device_position_for_test(1, p + Vec2(50, 0));
    w.set_device_position_for_test(2, p + Vec2(90, 0));
    w.set_device_remaining_for_test(0, 0.0);
    ObservationLayout cl(Role::kCollector, collector_spec(c)), jl(Role::kJammer, jammer_spec(c));
    std::vector<float> co = collector_obs(w, 0, cl), jo(jl.size());
    w.write_jammer_observation(jl, jo.data());
    const bool active_first = std::string(order) == "active_first";
    // (active flag of slots 0, 1, 2) for each role
    const std::vector<float> want =
        active_first ? std::vector<float>{1, 1, 0} : std::vector<float>{0, 1, 1};
    for (int r = 0; r < 3; ++r) {
      EXPECT_EQ(co[cl.offset("devices", r, "active")], want[r]) << "collector slot " << r;
      EXPECT_EQ(jo[jl.offset("devices", r, "active")], want[r]) << "jammer slot " << r;
    }
    EXPECT_EQ(collector_spec(c).active_devices_first, active_first);
    EXPECT_EQ(jammer_spec(c).active_devices_first, active_first);
  }
  c.obs_device_order = "farthest";
  ASSERT_TRUE(validate(c).has_value());
  EXPECT_NE(validate(c)->find("obs.device_order"), std::string::npos);
}

// obs.boundary: within sensing range, the nearest point of the area boundary fills an
// obstacle slot (in the agent frame, like an obstacle's nearest point).
TEST(ObservationSlots, BoundaryNearestPointInObstacleSlot) {
  ScenarioConfig c = *scenario_preset("single");
  c.traffic_count = 0;
  for (bool boundary : {true, false}) {
    c.obs_boundary = boundary;
    World w(c);
    w.reset(3);
    // 30 m from the west side, goal due east: the frame is the world frame.
    w.set_collector_for_test(0, {30, 500}, {0, 0}, {900, 500});
    ObservationLayout cl(Role::kCollector, collector_spec(c));
    std::vector<float> o = collector_obs(w, 0, cl);
    const double R = c.collector.sensing_radius_m;
    EXPECT_EQ(o[cl.offset("obstacles", 0, "mask")], boundary ? 1.0f : 0.0f);
    if (boundary) {
      EXPECT_NEAR(o[cl.offset("obstacles", 0, "px")], -30.0 / R, 1e-6);
      EXPECT_NEAR(o[cl.offset("obstacles", 0, "py")], 0.0, 1e-6);
    }
    EXPECT_EQ(o[cl.offset("obstacles", 1, "mask")], 0.0f);  // one boundary point only
    // In the middle of the area the boundary is out of sensing range.
    w.set_collector_for_test(0, {500, 500}, {0, 0}, {900, 500});
    EXPECT_EQ(collector_obs(w, 0, cl)[cl.offset("obstacles", 0, "mask")], 0.0f);
  }
}

TEST(ObservationSlots, UavsNearestFirstWithinSensingAndEmptySlotsZero) {
  ScenarioConfig c = *scenario_preset("jammer");
  ObservationLayout cl(Role::kCollector, collector_spec(c)), jl(Role::kJammer, jammer_spec(c));
  World w = busy_world(c, 12);
  const UavState& u = w.collectors()[0];
  int sensed = 0;
  for (int t = 0; t < w.traffic().count(); ++t)
    sensed += (w.traffic().position(t) - u.position).norm() <= c.collector.sensing_radius_m;
  sensed += (w.jammer().position - u.position).norm() <= c.collector.sensing_radius_m;
  ASSERT_GE(sensed, 2);
  ASSERT_LT(sensed, c.obs_max_uavs);
  std::vector<float> o = collector_obs(w, 0, cl);
  const ObservationBlock& b = cl.block("uavs");
  EXPECT_EQ(mask_count(o, cl, "uavs"), sensed);
  double last = -1;
  for (int r = 0; r < b.count; ++r) {
    const float* s = o.data() + b.offset + r * b.width;
    if (r < sensed) {
      double dist = std::hypot(s[1], s[2]);
      EXPECT_GE(dist, last);
      EXPECT_LE(dist, 1.0 + 1e-6);  // scaled by the sensing radius
      last = dist;
    } else {
      for (int f = 0; f < b.width; ++f) EXPECT_EQ(s[f], 0.0f);
    }
  }
  // Empty obstacle slots (obstacle-free world), empty peer slots.
  const ObservationBlock& ob = cl.block("obstacles");
  for (int k = 0; k < ob.count * ob.width; ++k) EXPECT_EQ(o[ob.offset + k], 0.0f);
  std::vector<float> j = jammer_obs(w, jl);
  const ObservationBlock& jb = jl.block("uavs");
  for (int r = mask_count(j, jl, "uavs"); r < jb.count; ++r)
    for (int f = 0; f < jb.width; ++f) EXPECT_EQ(j[jb.offset + r * jb.width + f], 0.0f);
}

TEST(ObservationSlots, NoJammerMeansZeroJammerObservation) {
  ScenarioConfig c = *scenario_preset("single");
  ObservationLayout jl(Role::kJammer, jammer_spec(c));
  ObservationSpec cs = collector_spec(c);
  cs.jammer_history = 4;  // a jamming-aware layout served in a scenario without a jammer
  ObservationLayout cl(Role::kCollector, cs);
  World w = busy_world(c, 13);
  for (float v : jammer_obs(w, jl)) EXPECT_EQ(v, 0.0f);
  EXPECT_EQ(mask_count(collector_obs(w, 0, cl), cl, "jammer_trace"), 0);
}

TEST(ObservationSlots, ObstaclesAndNoFlyZonesNearestFirstForBothRoles) {
  ScenarioConfig c = *scenario_preset("jammer");
  c.traffic_count = 0;
  c.obstacles_polygons = "600 450 700 450 700 550 600 550";  // a building east of (500, 500)
  c.nofly_circles = "500 400 30; 100 900 20";                // a zone south, one far away
  ASSERT_FALSE(validate(c).has_value());
  World w(c);
  w.reset(1);
  w.set_collector_for_test(0, {500, 500}, Vec2::Zero(), {900, 500});  // frame angle 0
  w.set_jammer_for_test({500, 500}, Vec2::Zero(), {900, 500});
  ObservationLayout cl(Role::kCollector, collector_spec(c)), jl(Role::kJammer, jammer_spec(c));
  for (int role = 0; role < 2; ++role) {
    SCOPED_TRACE(role == 0 ? "collector" : "jammer");
    const ObservationLayout& l = role == 0 ? cl : jl;
    std::vector<float> o = role == 0 ? collector_obs(w, 0, cl) : jammer_obs(w, jl);
    const double R = role == 0 ? c.collector.sensing_radius_m : c.jammer.sensing_radius_m;
    // The zone's edge is 70 m away, the building's 100 m: zone first.
    EXPECT_EQ(at(o, l, "obstacles", 0, "mask"), 1.0f);
    EXPECT_NEAR(at(o, l, "obstacles", 0, "px"), 0.0, 1e-6);
    EXPECT_NEAR(at(o, l, "obstacles", 0, "py"), -70.0 / R, 1e-6);
    EXPECT_EQ(at(o, l, "obstacles", 1, "mask"), 1.0f);
    EXPECT_NEAR(at(o, l, "obstacles", 1, "px"), 100.0 / R, 1e-6);
    EXPECT_NEAR(at(o, l, "obstacles", 1, "py"), 0.0, 1e-6);
  }
}

TEST(ObservationSlots, LongHistoryLayoutsAreSafe) {
  // A layout (from a checkpoint) may ask for more history than the world keeps (64): the
  // records beyond it stay empty.
  ScenarioConfig c = *scenario_preset("jammer");
  World w = busy_world(c, 14);
  ObservationSpec cs = collector_spec(c), js = jammer_spec(c);
  cs.jammer_history = 100;
  js.jammer_history = 100;
  ObservationLayout cl(Role::kCollector, cs), jl(Role::kJammer, js);
  std::vector<float> o = collector_obs(w, 0, cl), j = jammer_obs(w, jl);
  EXPECT_EQ(mask_count(o, cl, "jammer_trace"), 5);  // reset + 4 steps
  EXPECT_LE(mask_count(j, jl, "collector_trace"), 5);
  const ObservationBlock& b = cl.block("jammer_trace");
  for (int k = 64 * b.width; k < b.count * b.width; ++k) EXPECT_EQ(o[b.offset + k], 0.0f);
}

// ---- traces ------------------------------------------------------------------------------------

World quiet_jammer_world(int tau) {
  ScenarioConfig c = *scenario_preset("jammer");
  c.traffic_count = 0;
  c.jammer_obs_history = tau;
  return test_support::reset_world(c, 21);
}

TEST(ObservationTraces, JammerSeesCollectorOnlyInsideSensingRadius) {
  World w = quiet_jammer_world(4);
  const ScenarioConfig& c = w.config();
  ObservationLayout jl(Role::kJammer, jammer_spec(c));
  const Vec2 jammer_goal(900, 100);
  w.set_collector_for_test(0, {500, 500}, Vec2::Zero(), {950, 950});
  w.set_jammer_for_test({650, 500}, Vec2::Zero(), jammer_goal);  // 150 m < 200 m
  int32_t hover = kHover;
  w.step(&hover, kHover);
  std::vector<float> o = jammer_obs(w, jl);
  EXPECT_EQ(at(o, jl, "collector_trace", 0, "mask"), 1.0f);
  double a = frame_angle({650, 500}, jammer_goal);
  Vec2 expected = in_frame(Vec2(500, 500) - Vec2(650, 500), a, 0.5 * c.size_m);
  EXPECT_NEAR(at(o, jl, "collector_trace", 0, "px"), expected.x(), 1e-6);
  EXPECT_NEAR(at(o, jl, "collector_trace", 0, "py"), expected.y(), 1e-6);
  // 300 m away: the newest record is empty, the one before is still there.
  w.set_jammer_for_test({800, 500}, Vec2::Zero(), jammer_goal);
  w.step(&hover, kHover);
  o = jammer_obs(w, jl);
  const ObservationBlock& b = jl.block("collector_trace");
  for (int f = 0; f < b.width; ++f) EXPECT_EQ(o[b.offset + f], 0.0f);
  EXPECT_EQ(at(o, jl, "collector_trace", 1, "mask"), 1.0f);
  // Just inside again.
  w.set_jammer_for_test({695, 500}, Vec2::Zero(), jammer_goal);
  w.step(&hover, kHover);
  o = jammer_obs(w, jl);
  EXPECT_EQ(at(o, jl, "collector_trace", 0, "mask"), 1.0f);
  EXPECT_EQ(at(o, jl, "collector_trace", 1, "mask"), 0.0f);
  EXPECT_EQ(at(o, jl, "collector_trace", 2, "mask"), 1.0f);
}

TEST(ObservationTraces, JammersRecordKeepsTheLastSensedCollectorAndTheServedDevice) {
  World w = quiet_jammer_world(4);
  const ScenarioConfig& c = w.config();
  ObservationLayout jl(Role::kJammer, jammer_spec(c));
  const Vec2 goal = w.jammer().goal;
  const double half = 0.5 * c.size_m;
  // Never sensed: the record holds the departure square's centre, "seen" 0, no device.
  w.set_collector_for_test(0, {300, 300}, Vec2::Zero(), {950, 950});
  w.set_jammer_for_test({800, 300}, Vec2::Zero(), goal);
  for (size_t k = 0; k < w.devices().size(); ++k) {
    w.set_device_position_for_test(static_cast<int>(k), k == 0 ? Vec2(700, 300) : Vec2(60, 940));
    if (k > 0) w.set_device_remaining_for_test(static_cast<int>(k), 0);  // only device 0 serves
  }
  int32_t hover = kHover;
  w.step(&hover, kHover);
  std::vector<float> o = jammer_obs(w, jl);
  double a = frame_angle({800, 300}, goal);
  Vec2 departure = in_frame(Vec2::Constant(0.5 * c.departure_size_m) - Vec2(800, 300), a, half);
  EXPECT_EQ(at(o, jl, "collector_record", 0, "seen"), 0.0f);
  EXPECT_NEAR(at(o, jl, "collector_record", 0, "px"), departure.x(), 1e-6);
  EXPECT_NEAR(at(o, jl, "collector_record", 0, "py"), departure.y(), 1e-6);
  EXPECT_EQ(at(o, jl, "collector_record", 0, "served_mask"), 0.0f);
  // Sensed (150 m; it cuts every link that close), flying east.
  w.set_collector_for_test(0, {680, 300}, Vec2(10, 0), {950, 950});
  w.set_jammer_for_test({830, 300}, Vec2::Zero(), goal);
  w.step(&hover, kHover);
  const Vec2 seen_at = w.collectors()[0].position;
  // The jammer away: the collector, unseen, serves device 0 below it.
  w.set_jammer_for_test({990, 990}, Vec2::Zero(), goal);
  w.step(&hover, kHover);
  ASSERT_TRUE(w.devices()[0].associated);
  o = jammer_obs(w, jl);
  EXPECT_EQ(at(o, jl, "collector_record", 0, "served_now"), 1.0f);
  // Then 4 more steps elsewhere, the device finished: the record keeps both.
  w.set_device_remaining_for_test(0, 0);
  w.set_collector_for_test(0, {100, 900}, Vec2::Zero(), {950, 950});
  for (int s = 0; s < 4; ++s) w.step(&hover, kHover);
  o = jammer_obs(w, jl);
  a = frame_angle({990, 990}, goal);
  Vec2 expected = in_frame(seen_at - Vec2(990, 990), a, half);
  EXPECT_EQ(at(o, jl, "collector_record", 0, "seen"), 1.0f);
  EXPECT_NEAR(at(o, jl, "collector_record", 0, "px"), expected.x(), 1e-6);
  EXPECT_NEAR(at(o, jl, "collector_record", 0, "py"), expected.y(), 1e-6);
  EXPECT_NEAR(at(o, jl, "collector_record", 0, "age"), 5.0 * c.step_s / c.deadline_s, 1e-6);
  Vec2 device = in_frame(Vec2(700, 300) - Vec2(990, 990), a, half);
  EXPECT_EQ(at(o, jl, "collector_record", 0, "served_mask"), 1.0f);
  EXPECT_NEAR(at(o, jl, "collector_record", 0, "served_px"), device.x(), 1e-6);
  EXPECT_NEAR(at(o, jl, "collector_record", 0, "served_py"), device.y(), 1e-6);
  EXPECT_EQ(at(o, jl, "collector_record", 0, "served_now"), 0.0f);
}

TEST(ObservationTraces, JammersCollectorTraceHasLengthTauNewestFirst) {
  const int tau = 6;
  World w = quiet_jammer_world(tau);
  const ScenarioConfig& c = w.config();
  ObservationLayout jl(Role::kJammer, jammer_spec(c));
  EXPECT_EQ(jl.block("collector_trace").count, tau);
  const Vec2 jammer_pos(540, 520), jammer_goal(900, 100);
  w.set_collector_for_test(0, {500, 500}, Vec2::Zero(), {900, 500});
  w.set_jammer_for_test(jammer_pos, Vec2::Zero(), jammer_goal);
  int32_t fly = fastest_toward_goal(c.collector);
  const int steps = 4;
  for (int s = 0; s < steps; ++s) w.step(&fly, kHover);  // collector at 520, 540, 560, 580
  std::vector<float> o = jammer_obs(w, jl);
  const double a = frame_angle(jammer_pos, jammer_goal);
  for (int k = 0; k < steps; ++k) {
    SCOPED_TRACE(k);
    Vec2 pos(500 + 20.0 * (steps - k), 500);
    Vec2 p = in_frame(pos - jammer_pos, a, 0.5 * c.size_m);
    Vec2 v = in_frame(Vec2(20, 0), a, 20.0);
    EXPECT_EQ(at(o, jl, "collector_trace", k, "mask"), 1.0f);
    EXPECT_NEAR(at(o, jl, "collector_trace", k, "px"), p.x(), 1e-5);
    EXPECT_NEAR(at(o, jl, "collector_trace", k, "py"), p.y(), 1e-5);
    EXPECT_NEAR(at(o, jl, "collector_trace", k, "vx"), v.x(), 1e-5);
    EXPECT_NEAR(at(o, jl, "collector_trace", k, "vy"), v.y(), 1e-5);
  }
  // Record `steps` is the reset state (placed by reset, maybe out of range); older ones are
  // from before the episode: empty.
  const ObservationBlock& b = jl.block("collector_trace");
  for (int k = steps + 1; k < tau; ++k)
    for (int f = 0; f < b.width; ++f) EXPECT_EQ(o[b.offset + k * b.width + f], 0.0f);
}

TEST(ObservationTraces, CollectorsJammerTraceNewestFirst) {
  World w = quiet_jammer_world(4);
  const ScenarioConfig& c = w.config();
  ObservationLayout cl(Role::kCollector, collector_spec(c));
  const int tau = c.obs_jammer_history;
  ASSERT_EQ(cl.block("jammer_trace").count, tau);
  w.set_collector_for_test(0, {500, 500}, Vec2::Zero(), {900, 500});  // frame angle 0
  w.set_jammer_for_test({300, 700}, Vec2::Zero(), {900, 700});        // flies +x
  int32_t hover = kHover, fly = fastest_toward_goal(c.jammer);
  for (int s = 0; s < tau + 2; ++s) w.step(&hover, fly);
  std::vector<float> o = collector_obs(w, 0, cl);
  for (int k = 0; k < tau; ++k) {
    Vec2 pos(300 + c.jammer.max_speed_mps * c.step_s * (tau + 2 - k), 700);
    Vec2 p = (pos - Vec2(500, 500)) / (0.5 * c.size_m);
    EXPECT_EQ(at(o, cl, "jammer_trace", k, "mask"), 1.0f) << k;
    EXPECT_NEAR(at(o, cl, "jammer_trace", k, "px"), p.x(), 1e-5) << k;
    EXPECT_NEAR(at(o, cl, "jammer_trace", k, "py"), p.y(), 1e-5) << k;
  }
}

TEST(ObservationTime, TimeLeftCountsDown) {
  ScenarioConfig c = *scenario_preset("single");
  c.traffic_count = 0;
  World w(c);
  w.reset(3);
  ObservationLayout cl(Role::kCollector, collector_spec(c));
  EXPECT_NEAR(at(collector_obs(w, 0, cl), cl, "time", 0, "time_left"), 1.0, 1e-6);
  EXPECT_NEAR(at(collector_obs(w, 0, cl), cl, "time", 0, "data_left"), 1.0, 1e-6);
  int32_t hover = kHover;
  for (int s = 0; s < 10; ++s) w.step(&hover, 0);
  EXPECT_NEAR(at(collector_obs(w, 0, cl), cl, "time", 0, "time_left"), 1.0 - 10 / c.deadline_s,
              1e-6);
}

}  // namespace
}  // namespace uavarena

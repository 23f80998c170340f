// World and VecWorld: golden trajectory hashes (determinism across runs and thread counts),
// random-simulation invariants (as OpenSpiel's random-simulation tests), copies, and the
// no-allocation guarantee of step().
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "alloc_counter.h"
#include "arena/vec_world.h"
#include "arena/world.h"

namespace uavarena {
namespace {

// 64-bit FNV-1a over raw bytes.
struct Fnv1a {
  uint64_t h = 1469598103934665603ULL;
  void add(const void* data, size_t bytes) {
    const unsigned char* b = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < bytes; ++i) {
      h ^= b[i];
      h *= 1099511628211ULL;
    }
  }
  template <typename T>
  void add(const std::vector<T>& v) {
    add(v.data(), v.size() * sizeof(T));
  }
  template <typename T>
  void value(T v) {
    add(&v, sizeof(v));
  }
};

ScenarioConfig preset(const char* name) {
  return *scenario_preset(name);
}

// The jammer scenario as it was before the game's settings (the paper's jammer reward and
// destination, no flags, no record): the world that older checkpoints were trained in.
void paper_jammer(ScenarioConfig& c) {
  if (!c.has_jammer()) return;
  c.jammer_reward.mode = "paper";
  c.jammer_destination = "random";
  c.obs_action_mask = c.obs_jammer_action_mask = "none";
  c.obs_jammer_record = false;
}

// ---- golden hashes -----------------------------------------------------------------------------

// Hash of a 1,000-step trajectory of 8 worlds with random actions: every observation (current
// and next), reward and flag of every agent, and the finished episodes' numbers and results.
uint64_t vec_world_hash(const ScenarioConfig& c, int threads, int steps = 1000) {
  const int M = 8;
  VecWorld v(c, M, threads, collector_spec(c), jammer_spec(c));
  v.reset(20240601);
  const int K = v.collectors_per_world();
  const size_t crows = static_cast<size_t>(M) * K;
  const size_t csize = crows * v.collector_layout().size();
  const size_t jsize = static_cast<size_t>(M) * v.jammer_layout().size();
  Rng rng(4242);
  std::vector<int32_t> ca(crows), ja(M);
  const uint32_t na = v.world(0).collector_actions().size();
  const uint32_t nj = v.world(0).jammer_actions().size();
  Fnv1a h;
  h.add(v.collector_rows().obs.data(), csize * sizeof(float));
  h.add(v.jammer_rows().obs.data(), jsize * sizeof(float));
  for (int s = 0; s < steps; ++s) {
    for (int32_t& a : ca) a = static_cast<int32_t>(rng.index(na));
    for (int32_t& a : ja) a = static_cast<int32_t>(rng.index(nj));
    v.step(ca.data(), ja.data());
    h.add(v.collector_rows().obs.data(), csize * sizeof(float));
    h.add(v.collector_rows().next_obs.data(), csize * sizeof(float));
    h.add(v.jammer_rows().obs.data(), jsize * sizeof(float));
    h.add(v.jammer_rows().next_obs.data(), jsize * sizeof(float));
    h.add(v.collector_rows().rewards);
    h.add(v.collector_rows().terminated);
    h.add(v.collector_rows().truncated);
    h.add(v.collector_rows().acted);
    h.add(v.collector_rows().live);
    h.add(v.jammer_rows().rewards);
    h.add(v.jammer_rows().terminated);
    h.add(v.jammer_rows().truncated);
    h.add(v.jammer_rows().acted);
    h.add(v.jammer_rows().live);
    for (const FinishedEpisode& f : v.finished()) {
      h.value(f.world);
      h.value(f.episode);
      h.value(f.seed);
      h.value(f.metrics.steps);
      h.value(f.metrics.success);
      h.value(f.metrics.collision);
      h.value(f.metrics.bits_collected);
      h.value(f.metrics.return_collector);
      h.value(f.metrics.return_jammer);
    }
  }
  return h.h;
}

// Golden values. They change only when the simulation changes on purpose (dynamics, rewards,
// observation layout, random streams, episode numbering); then recompute them (the failure
// message prints the new value), check that the change was intended, and paste them here. A
// change without a simulation change means determinism is broken.
// The *Nearest values are those of obs.device_order = nearest and obs.boundary = false, the
// layout of checkpoints made before either existed; they must never change, or those
// policies see other states.
constexpr uint64_t kGoldenVecSingle = 0x780eb64c577cbd29ULL;
constexpr uint64_t kGoldenVecSwarm = 0x42e27f93288da9feULL;
constexpr uint64_t kGoldenVecJammer = 0xb1c07494a5b73f5dULL;  // the jammer game settings
constexpr uint64_t kGoldenScripted = 0x0f2e6f7ecd987650ULL;   // the jammer game settings
constexpr uint64_t kGoldenVecSingleNearest = 0x27b765fed36b3588ULL;
constexpr uint64_t kGoldenVecSwarmNearest = 0xaa34194254fe8d5bULL;
constexpr uint64_t kGoldenVecJammerNearest = 0x55b6d2468c43d913ULL;
constexpr uint64_t kGoldenScriptedNearest = 0x885988f23a2eef4dULL;

TEST(Determinism, VecWorldGoldenHashSameRunToRunAndAcrossThreads) {
  struct Case {
    const char* name;
    const char* device_order;
    uint64_t golden;
  };
  for (Case k : {Case{"single", "active_first", kGoldenVecSingle},
                 Case{"swarm", "active_first", kGoldenVecSwarm},
                 Case{"jammer", "active_first", kGoldenVecJammer},
                 Case{"single", "nearest", kGoldenVecSingleNearest},
                 Case{"swarm", "nearest", kGoldenVecSwarmNearest},
                 Case{"jammer", "nearest", kGoldenVecJammerNearest}}) {
    SCOPED_TRACE(k.device_order);
    ScenarioConfig c = preset(k.name);
    c.obs_device_order = k.device_order;
    c.obs_boundary = std::string(k.device_order) == "active_first";  // nearest = legacy layout
    if (!c.obs_boundary) paper_jammer(c);
    uint64_t one = vec_world_hash(c, 1);
    EXPECT_EQ(vec_world_hash(c, 1), one) << k.name << ": run to run";
    EXPECT_EQ(vec_world_hash(c, 2), one) << k.name << ": 1 vs 2 threads";
    EXPECT_EQ(one, k.golden) << k.name << ": golden hash changed, now 0x" << std::hex << one;
  }
}

// Scripted policies: the collector flies to the nearest active device of its group, hovers
// over it until it is empty, then flies home; the jammer chases the collector.
int32_t rotary_toward(const VelocitySet& set, const KinematicsConfig& k, const UavState& u,
                      const Vec2& target) {
  Vec2 d = target - u.position;
  if (d.norm() < 1.0) return 0;
  Vec2 g = u.goal - u.position;
  double rel = std::atan2(d.y(), d.x()) - std::atan2(g.y(), g.x());
  int h = static_cast<int>(std::lround(rel / (2 * M_PI / k.heading_count)));
  h = ((h % k.heading_count) + k.heading_count) % k.heading_count;
  int s = k.speed_count - 1;
  while (s > 0 && set.speed(1 + s * k.heading_count) > d.norm()) --s;
  return 1 + s * k.heading_count + h;
}

uint64_t scripted_episode_hash(uint64_t seed, EpisodeMetrics* out = nullptr,
                               const char* device_order = "active_first") {
  ScenarioConfig c = preset("jammer");
  c.obs_device_order = device_order;
  c.obs_boundary = std::string(device_order) == "active_first";
  if (!c.obs_boundary) paper_jammer(c);
  World w(c);
  w.reset(seed);
  ObservationLayout cl(Role::kCollector, collector_spec(c)), jl(Role::kJammer, jammer_spec(c));
  std::vector<float> co(cl.size()), jo(jl.size());
  Fnv1a h;
  while (!w.episode_over()) {
    const UavState& u = w.collectors()[0];
    Vec2 target = u.goal;
    double best = 1e300;
    for (const Device& d : w.devices()) {
      double dist = (d.position - u.position).norm();
      if (d.active() && dist < best) best = dist, target = d.position;
    }
    int32_t a = rotary_toward(w.collector_actions(), c.collector, u, target);
    int32_t j = rotary_toward(w.jammer_actions(), c.jammer, w.jammer(), u.position);
    w.step(&a, j);
    w.write_collector_observation(0, cl, co.data());
    w.write_jammer_observation(jl, jo.data());
    h.add(co);
    h.add(jo);
    h.value(w.collector_step(0).reward);
    h.value(w.jammer_step().reward);
    h.value(static_cast<int>(w.collectors()[0].status));
    h.value(static_cast<int>(w.jammer().status));
  }
  const EpisodeMetrics& m = w.metrics();
  h.value(m.steps);
  h.value(m.success);
  h.value(m.bits_collected);
  h.value(m.path_length_m);
  if (out) *out = m;
  return h.h;
}

TEST(Determinism, ScriptedEpisodeGoldenHash) {
  EpisodeMetrics m;
  uint64_t hash = scripted_episode_hash(7, &m);
  EXPECT_EQ(scripted_episode_hash(7), hash);
  EXPECT_EQ(hash, kGoldenScripted) << "golden hash changed, now 0x" << std::hex << hash;
  uint64_t nearest = scripted_episode_hash(7, nullptr, "nearest");
  EXPECT_EQ(nearest, kGoldenScriptedNearest)
      << "nearest-first hash changed, now 0x" << std::hex << nearest;
  // The scripted collector does collect data (the episode is not trivial).
  EXPECT_GT(m.bits_collected, 0.0);
  EXPECT_GT(m.steps, 10);
}

TEST(Determinism, SameSeedSameEpisodeDifferentSeedDifferentEpisode) {
  EXPECT_EQ(scripted_episode_hash(8), scripted_episode_hash(8));
  EXPECT_NE(scripted_episode_hash(8), scripted_episode_hash(9));
}

TEST(Determinism, VecWorldEpisodesDoNotDependOnWorldCount) {
  // Episode e has seed derive_seed(base, e) whatever the number of worlds.
  ScenarioConfig c = preset("single");
  VecWorld a(c, 3, 1, collector_spec(c), jammer_spec(c));
  VecWorld b(c, 5, 2, collector_spec(c), jammer_spec(c));
  a.reset(99);
  b.reset(99);
  const size_t n = a.collector_layout().size();
  for (int w = 0; w < 3; ++w) {
    EXPECT_EQ(a.episode_of(w), w);
    EXPECT_EQ(std::memcmp(a.collector_rows().obs.data() + w * n,
                          b.collector_rows().obs.data() + w * n, n * sizeof(float)),
              0);
  }
}

// An episode that leaves the jammer out (a mixture's "none") is the single scenario's episode
// with the same seed: the same observations, rewards and metrics, step for step.
TEST(VecWorld, AnEpisodeWithoutItsJammerIsTheSingleScenarios) {
  const ScenarioConfig jam = preset("jammer");
  ScenarioConfig single = jam;
  single.jammer_enabled = false;                     // the scenario without its jammer
  const ObservationSpec spec = collector_spec(jam);  // with the jammer's fields (zero here)
  for (uint64_t seed : {3u, 4u}) {
    World without(jam), with(jam), plain(single);
    without.reset(seed, false);
    with.reset(seed);
    plain.reset(seed);
    EXPECT_FALSE(without.has_jammer());
    EXPECT_FALSE(without.jammer_active());
    EXPECT_TRUE(with.jammer_active());
    const ObservationLayout layout(Role::kCollector, spec);
    std::vector<float> a(layout.size()), b(layout.size());
    const int n = without.collector_actions().size();
    for (int t = 0; !plain.episode_over(); ++t) {
      ASSERT_FALSE(without.episode_over()) << "step " << t;
      without.write_collector_observation(0, layout, a.data());
      plain.write_collector_observation(0, layout, b.data());
      ASSERT_EQ(a, b) << "seed " << seed << " step " << t;
      const int32_t action = (7 * t + 3) % n;
      without.step(&action, 0);
      plain.step(&action, 0);
      ASSERT_EQ(without.collector_step(0).reward, plain.collector_step(0).reward) << t;
    }
    EXPECT_TRUE(without.episode_over());
    EXPECT_EQ(without.metrics().bits_collected, plain.metrics().bits_collected);
    EXPECT_EQ(without.metrics().steps, plain.metrics().steps);
    EXPECT_EQ(without.metrics().success, plain.metrics().success);
    EXPECT_FALSE(without.metrics().jammer_arrived);
    // The next reset brings the jammer back.
    without.reset(seed);
    EXPECT_TRUE(without.jammer_active());
  }
}

TEST(VecWorld, EpisodeLimitRunsExactlyThoseEpisodes) {
  ScenarioConfig c = preset("single");
  c.deadline_s = 20;
  VecWorld v(c, 4, 2, collector_spec(c), jammer_spec(c));
  v.reset(5, 10);
  std::vector<int32_t> actions(4, 0);
  std::vector<int> seen(10, 0);
  int guard = 0;
  while (!v.all_idle() && ++guard < 1000) {
    v.step(actions.data(), nullptr);
    for (const FinishedEpisode& f : v.finished()) {
      ASSERT_GE(f.episode, 0);
      ASSERT_LT(f.episode, 10);
      ++seen[f.episode];
      EXPECT_EQ(f.seed, derive_seed(5, f.episode));
      EXPECT_EQ(f.episode % 4, f.world);
    }
  }
  for (int e = 0; e < 10; ++e) EXPECT_EQ(seen[e], 1) << e;
}

// The per-term breakdown VecWorld keeps from each step (before auto-reset) sums to the reward,
// for every collector and the jammer, also on the steps that end an episode.
TEST(VecWorld, RewardTermsOfEachStepSumToTheReward) {
  ScenarioConfig c = preset("jammer");
  c.deadline_s = 30;
  c.reward.shaping = 5;
  VecWorld v(c, 3, 1, collector_spec(c), jammer_spec(c));
  v.reset(8);
  std::vector<int32_t> collector(3, 5), jammer(3, 7);
  int ended = 0, nonzero_jammer = 0;
  for (int step = 0; step < 200; ++step) {
    v.step(collector.data(), jammer.data());
    ended += static_cast<int>(v.finished().size());
    for (int w = 0; w < 3; ++w) {
      double sum = 0, jam = 0;
      for (int t = 0; t < kCollectorTermCount; ++t)
        sum += v.collector_rows().terms[w * kCollectorTermCount + t];
      for (int t = 0; t < kJammerTermCount; ++t)
        jam += v.jammer_rows().terms[w * kJammerTermCount + t];
      EXPECT_NEAR(sum, v.collector_rows().rewards[w], 1e-4) << "step " << step << " world " << w;
      EXPECT_NEAR(jam, v.jammer_rows().rewards[w], 1e-4) << "step " << step << " world " << w;
      nonzero_jammer += jam != 0;
    }
  }
  EXPECT_GE(ended, 3);  // the steps that ended episodes were checked too
  EXPECT_GT(nonzero_jammer, 0);
}

// ---- random simulation -------------------------------------------------------------------------

bool all_finite(const std::vector<float>& v) {
  for (float x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

void expect_in_bounds(const UavState& u, double size, const char* who) {
  if (!u.flying()) return;
  EXPECT_GE(u.position.x(), 0.0) << who;
  EXPECT_GE(u.position.y(), 0.0) << who;
  EXPECT_LE(u.position.x(), size) << who;
  EXPECT_LE(u.position.y(), size) << who;
}

// Steps `total_steps` random steps over as many episodes as that takes, checking invariants
// after every step. Per episode the policy is one of: uniform random; mostly hovering (long
// episodes that reach the deadline); mostly toward the destination (arrivals).
void random_simulation(const ScenarioConfig& c, int total_steps, uint64_t seed) {
  ASSERT_FALSE(validate(c).has_value()) << *validate(c);
  World w(c);
  ObservationLayout cl(Role::kCollector, collector_spec(c)), jl(Role::kJammer, jammer_spec(c));
  std::vector<float> co(cl.size()), jo(jl.size());
  std::vector<int32_t> actions(w.collector_count());
  const uint32_t na = w.collector_actions().size(), nj = w.jammer_actions().size();
  const int max_steps = static_cast<int>(std::ceil(c.deadline_s / c.step_s - 1e-9));
  const int toward = w.collector_actions().airframe() == Airframe::kRotaryWing
                         ? 1 + (c.collector.speed_count - 1) * c.collector.heading_count
                         : (c.collector.speed_count - 1) * c.collector.heading_count +
                               c.collector.heading_count / 2;
  Rng rng(seed);
  int steps = 0, episodes = 0, arrivals = 0, timeouts = 0;
  while (steps < total_steps) {
    w.reset(derive_seed(seed, episodes));
    ++episodes;
    const int mode = episodes % 3;
    for (int i = 0; i < w.collector_count(); ++i) {
      w.write_collector_observation(i, cl, co.data());
      ASSERT_TRUE(all_finite(co)) << "reset observation";
    }
    while (!w.episode_over()) {
      for (int32_t& a : actions) {
        double u = rng.uniform();
        a = static_cast<int32_t>(rng.index(na));
        if (mode == 1 && u < 0.95) a = 0;
        if (mode == 2 && u < 0.8) a = toward;
      }
      w.step(actions.data(), static_cast<int32_t>(rng.index(nj)));
      ++steps;
      SCOPED_TRACE(::testing::Message() << "episode " << episodes << " step " << w.step_count());
      ASSERT_LE(w.step_count(), max_steps);
      ASSERT_NEAR(w.time_s(), w.step_count() * c.step_s, 1e-6);
      bool any_flying = false;
      for (int i = 0; i < w.collector_count(); ++i) {
        const UavState& u = w.collectors()[i];
        const AgentStep& st = w.collector_step(i);
        any_flying = any_flying || u.flying();
        expect_in_bounds(u, c.size_m, "collector");
        ASSERT_TRUE(std::isfinite(st.reward));
        ASSERT_TRUE(u.position.allFinite() && u.velocity.allFinite());
        double sum = 0;
        for (double t : w.collector_terms(i)) sum += t;
        ASSERT_NEAR(sum, st.reward, 1e-9);
        if (st.acted) {
          EXPECT_EQ(st.terminated, !u.flying());
        }
        if (!st.acted) {
          EXPECT_EQ(st.reward, 0.0);
        }
        ASSERT_LE(u.velocity.norm(), c.collector.max_speed_mps + 1e-9);
        w.write_collector_observation(i, cl, co.data());
        ASSERT_TRUE(all_finite(co)) << "collector " << i;
      }
      EXPECT_EQ(w.episode_over(), !any_flying);
      if (w.step_count() == max_steps) {
        EXPECT_TRUE(w.episode_over());
      }
      if (w.has_jammer()) {
        expect_in_bounds(w.jammer(), c.size_m, "jammer");
        ASSERT_TRUE(std::isfinite(w.jammer_step().reward));
        w.write_jammer_observation(jl, jo.data());
        ASSERT_TRUE(all_finite(jo)) << "jammer";
      }
      double collected = 0;
      for (const Device& d : w.devices()) {
        ASSERT_GE(d.remaining_bits, 0.0);
        ASSERT_LE(d.remaining_bits, d.initial_bits);
        ASSERT_GE(d.group, 0);
        ASSERT_LT(d.group, w.collector_count());
        collected += d.initial_bits - d.remaining_bits;
      }
      ASSERT_LE(collected, w.metrics().bits_available * (1 + 1e-12));
      for (int t = 0; t < w.traffic().count(); ++t)
        ASSERT_TRUE(w.traffic().position(t).allFinite());
      if (testing::Test::HasFailure()) return;
    }
    const EpisodeMetrics& m = w.metrics();
    EXPECT_LE(m.bits_collected, m.bits_available * (1 + 1e-12));
    EXPECT_GE(m.bits_collected, 0.0);
    EXPECT_GE(m.path_length_m, 0.0);
    EXPECT_EQ(m.steps, w.step_count());
    bool all_arrived = true;
    for (const UavState& u : w.collectors())
      all_arrived = all_arrived && u.status == UavStatus::kArrived;
    EXPECT_EQ(m.success, all_arrived);
    if (m.success) {
      EXPECT_FALSE(m.collision || m.obstacle || m.timed_out);
    }
    EXPECT_GE(m.mission_score(), 0.0);
    EXPECT_LE(m.mission_score(), 1.0 + 1e-12);
    arrivals += m.success;
    timeouts += m.timed_out;
  }
  // The three policies reach both kinds of ending (the run covers long episodes too).
  EXPECT_GT(timeouts, 0) << "episodes " << episodes;
  if (w.collector_actions().airframe() == Airframe::kRotaryWing && c.collector_count == 1) {
    EXPECT_GT(arrivals, 0) << "episodes " << episodes;
  }
}

TEST(RandomSimulation, Single) {
  random_simulation(preset("single"), 6000, 1);
}

TEST(RandomSimulation, SwarmOneToSixCollectors) {
  for (int k = 1; k <= 6; ++k) {
    SCOPED_TRACE(k);
    ScenarioConfig c = preset("swarm");
    c.collector_count = k;
    random_simulation(c, 2500, 10 + k);
  }
}

TEST(RandomSimulation, Jammer) {
  random_simulation(preset("jammer"), 6000, 2);
}

TEST(RandomSimulation, FixedWing) {
  ScenarioConfig c = preset("jammer");
  c.collector.airframe = "fixed";
  c.jammer.airframe = "fixed";
  c.jammer.max_accel_mps2 = 4.0;
  random_simulation(c, 4000, 3);
}

TEST(RandomSimulation, UrbanObstaclesFadingAndAccelerationLimit) {
  ScenarioConfig c = preset("swarm");
  c.collector_count = 3;
  c.obstacles_polygons = "300 300 380 300 380 380 300 380; 600 200 700 250 650 320";
  c.nofly_circles = "500 600 60; 200 750 40";
  c.rayleigh_fading = true;
  c.collector.max_accel_mps2 = 5.0;
  c.iot_count = 30;
  random_simulation(c, 4000, 4);
}

TEST(RandomSimulation, ShortStepsAndOddDeadline) {
  ScenarioConfig c = preset("single");
  c.step_s = 0.3;
  c.deadline_s = 100.1;  // not a multiple of the step
  random_simulation(c, 3000, 5);
}

// ---- copies ------------------------------------------------------------------------------------

void expect_same(const World& a, const World& b, const ObservationLayout& cl,
                 const ObservationLayout& jl) {
  std::vector<float> x(cl.size()), y(cl.size());
  for (int i = 0; i < a.collector_count(); ++i) {
    a.write_collector_observation(i, cl, x.data());
    b.write_collector_observation(i, cl, y.data());
    ASSERT_EQ(std::memcmp(x.data(), y.data(), x.size() * sizeof(float)), 0) << "collector " << i;
    ASSERT_EQ(a.collector_step(i).reward, b.collector_step(i).reward);
    ASSERT_EQ(a.collectors()[i].position, b.collectors()[i].position);
  }
  std::vector<float> p(jl.size()), q(jl.size());
  a.write_jammer_observation(jl, p.data());
  b.write_jammer_observation(jl, q.data());
  ASSERT_EQ(std::memcmp(p.data(), q.data(), p.size() * sizeof(float)), 0);
  ASSERT_EQ(a.jammer_step().reward, b.jammer_step().reward);
  ASSERT_EQ(a.episode_over(), b.episode_over());
  ASSERT_EQ(a.step_count(), b.step_count());
}

TEST(WorldCopy, CopySteppsIdenticallyToTheOriginal) {
  for (const char* name : {"single", "swarm", "jammer"}) {
    SCOPED_TRACE(name);
    ScenarioConfig c = preset(name);
    c.rayleigh_fading = true;  // the fading stream is part of the state
    ObservationLayout cl(Role::kCollector, collector_spec(c)), jl(Role::kJammer, jammer_spec(c));
    World original(c);
    original.reset(31);
    Rng rng(1);
    std::vector<int32_t> actions(original.collector_count());
    auto random_step = [&](World& w, Rng& r) {
      for (int32_t& a : actions) a = r.uniform() < 0.7 ? 0 : static_cast<int32_t>(r.index(81));
      w.step(actions.data(), static_cast<int32_t>(r.index(81)));
    };
    for (int s = 0; s < 15; ++s) random_step(original, rng);
    World copy = original;
    expect_same(original, copy, cl, jl);
    Rng r1 = rng, r2 = rng;
    for (int s = 0; s < 300 && !original.episode_over(); ++s) {
      random_step(original, r1);
      random_step(copy, r2);
      expect_same(original, copy, cl, jl);
      if (testing::Test::HasFailure()) return;
    }
    // Independent state: stepping the copy alone leaves the original unchanged.
    World fresh(c);
    fresh.reset(31);
    World other = fresh;
    int32_t hover[6] = {0, 0, 0, 0, 0, 0};
    other.step(hover, 0);
    EXPECT_EQ(fresh.step_count(), 0);
    EXPECT_EQ(other.step_count(), 1);
    // Reset of a copy gives the same episode as reset of the original.
    copy.reset(77);
    original.reset(77);
    expect_same(original, copy, cl, jl);
  }
}

// ---- allocations -------------------------------------------------------------------------------

// Steps `steps` random steps with observation writing, resetting (outside the count) when an
// episode ends, and returns the number of allocations made by step() and the writers.
size_t world_step_allocations(const ScenarioConfig& c, int steps) {
  World w(c);
  ObservationLayout cl(Role::kCollector, collector_spec(c)), jl(Role::kJammer, jammer_spec(c));
  std::vector<float> co(cl.size()), jo(jl.size());
  std::vector<int32_t> actions(w.collector_count());
  Rng rng(3);
  uint64_t seed = 0;
  w.reset(seed);
  size_t allocations = 0;
  for (int s = 0; s < steps; ++s) {
    if (w.episode_over()) w.reset(++seed);
    for (int32_t& a : actions)
      a = rng.uniform() < 0.5 ? 0 : static_cast<int32_t>(rng.index(w.collector_actions().size()));
    int32_t j = static_cast<int32_t>(rng.index(w.jammer_actions().size()));
    const size_t before = test::thread_allocation_count();
    w.step(actions.data(), j);
    for (int i = 0; i < w.collector_count(); ++i) w.write_collector_observation(i, cl, co.data());
    w.write_jammer_observation(jl, jo.data());
    allocations += test::thread_allocation_count() - before;
  }
  return allocations;
}

TEST(Allocation, WorldStepAndObservationsAllocateNothing) {
  ScenarioConfig swarm = preset("swarm");
  swarm.collector_count = 4;
  ScenarioConfig urban = preset("jammer");
  urban.obstacles_polygons = "300 300 380 300 380 380 300 380";
  urban.nofly_circles = "500 600 60";
  urban.rayleigh_fading = true;
  struct Case {
    const char* name;
    ScenarioConfig config;
  };
  ScenarioConfig flagged_swarm = swarm;  // legal-action flags with peers and traffic
  flagged_swarm.obs_action_mask = "traffic";
  ScenarioConfig flagged_urban = urban;  // with a jammer and obstacles
  flagged_urban.obs_action_mask = "traffic";
  for (const Case& k :
       {Case{"single", preset("single")}, Case{"swarm", swarm}, Case{"jammer", preset("jammer")},
        Case{"urban jammer", urban}, Case{"swarm, traffic flags", flagged_swarm},
        Case{"urban jammer, traffic flags", flagged_urban}})
    EXPECT_EQ(world_step_allocations(k.config, 500), 0u) << k.name;
}

size_t vec_world_step_allocations(const ScenarioConfig& c, int threads, int steps,
                                  int* finished = nullptr) {
  const int M = 8;
  VecWorld v(c, M, threads, collector_spec(c), jammer_spec(c));
  v.reset(11);
  std::vector<int32_t> ca(static_cast<size_t>(M) * v.collectors_per_world()), ja(M);
  Rng rng(5);
  size_t allocations = 0;
  int ended = 0;
  for (int s = 0; s < steps; ++s) {
    for (int32_t& a : ca) a = static_cast<int32_t>(rng.index(81));
    for (int32_t& a : ja) a = static_cast<int32_t>(rng.index(81));
    const size_t before = test::allocation_count();  // every thread: the pool's too
    v.step(ca.data(), ja.data());
    allocations += test::allocation_count() - before;
    ended += static_cast<int>(v.finished().size());
  }
  if (finished) *finished = ended;
  return allocations;
}

TEST(Allocation, SwarmVecWorldAllocatesOnlyInAutoReset) {
  // Known limitation: a swarm episode's reset groups the devices with kmeans(), which returns
  // its result in fresh vectors (arena/kmeans.h has no workspace form), so VecWorld::step
  // allocates in the steps where a swarm world auto-resets, and in no other step.
  ScenarioConfig c = preset("swarm");
  const int M = 8;
  VecWorld v(c, M, 2, collector_spec(c), jammer_spec(c));
  v.reset(11);
  std::vector<int32_t> ca(static_cast<size_t>(M) * v.collectors_per_world());
  Rng rng(5);
  size_t quiet_allocations = 0;
  int quiet_steps = 0, reset_steps = 0;
  for (int s = 0; s < 500; ++s) {
    for (int32_t& a : ca) a = static_cast<int32_t>(rng.index(81));
    const size_t before = test::allocation_count();
    v.step(ca.data(), nullptr);
    const size_t n = test::allocation_count() - before;
    if (v.finished().empty()) {
      quiet_allocations += n;
      ++quiet_steps;
    } else {
      ++reset_steps;
    }
  }
  EXPECT_EQ(quiet_allocations, 0u);
  EXPECT_GT(quiet_steps, 0);
  EXPECT_GT(reset_steps, 0);
}

TEST(Allocation, VecWorldStepAllocatesNothing) {
  for (const char* name : {"single", "jammer"}) {
    for (int threads : {1, 2}) {
      int finished = 0;
      EXPECT_EQ(vec_world_step_allocations(preset(name), threads, 500, &finished), 0u)
          << name << ", " << threads << " threads";
      EXPECT_GT(finished, 0) << "auto-reset must have been exercised";
    }
  }
}

TEST(Allocation, CopiedWorldStepsWithoutAllocating) {
  // A copy made mid-episode (tree search, lookahead, VecWorld's copies of its prototype).
  for (const char* name : {"single", "swarm", "jammer"}) {
    ScenarioConfig c = preset(name);
    ObservationLayout cl(Role::kCollector, collector_spec(c)), jl(Role::kJammer, jammer_spec(c));
    std::vector<float> co(cl.size()), jo(jl.size());
    World original(c);
    original.reset(3);
    std::vector<int32_t> hover(original.collector_count(), 0);
    for (int s = 0; s < 5; ++s) original.step(hover.data(), 0);
    World copy = original;
    const size_t before = test::thread_allocation_count();
    for (int s = 0; s < 50 && !copy.episode_over(); ++s) {
      copy.step(hover.data(), 0);
      for (int i = 0; i < copy.collector_count(); ++i)
        copy.write_collector_observation(i, cl, co.data());
      copy.write_jammer_observation(jl, jo.data());
    }
    EXPECT_EQ(test::thread_allocation_count() - before, 0u) << name;
  }
}

}  // namespace
}  // namespace uavarena

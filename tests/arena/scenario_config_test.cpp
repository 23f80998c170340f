// Scenario configs (arena/scenario_config.h): key parsing, validation of bad input with
// messages that name the key, the INI round trip; and the K-means grouping of the swarm.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <sstream>

#include "arena/kmeans.h"
#include "arena/scenario_config.h"
#include "core/ini.h"

namespace uavarena {
namespace {

const KeyRegistry<ScenarioConfig>& keys() {
  return scenario_keys();
}

// The validation error for a config changed by `set` (key=value via the registry).
std::string error_after(const std::string& key, const std::string& value,
                        ScenarioConfig c = ScenarioConfig()) {
  if (auto err = keys().set(c, key, value)) return "set: " + *err;
  auto err = validate(c);
  return err ? *err : "";
}

void expect_names(const std::string& message, const std::string& key) {
  EXPECT_NE(message.find("'" + key + "'"), std::string::npos)
      << "message '" << message << "' does not name " << key;
}

TEST(ScenarioConfig, PresetsAreValid) {
  for (const char* name : {"single", "swarm", "jammer"}) {
    auto c = scenario_preset(name);
    ASSERT_TRUE(c.has_value()) << name;
    EXPECT_EQ(c->name, name);
    EXPECT_FALSE(validate(*c).has_value()) << name << ": " << *validate(*c);
  }
  EXPECT_FALSE(scenario_preset("chess").has_value());
  EXPECT_TRUE(scenario_preset("jammer")->has_jammer());
  EXPECT_FALSE(scenario_preset("swarm")->has_jammer());
}

// Config files write each double as the shortest text that reads back as it (0.05, not
// 0.050000000000000003), whole numbers in full; every value round-trips exactly.
TEST(ScenarioConfig, NumbersAreWrittenShortAndReadBackExactly) {
  EXPECT_EQ(round_trip_text(0.05), "0.05");
  EXPECT_EQ(round_trip_text(0.2), "0.2");
  EXPECT_EQ(round_trip_text(20000000.0), "20000000");
  EXPECT_EQ(round_trip_text(-3.0), "-3");
  EXPECT_EQ(round_trip_text(1e-8), "1e-08");
  EXPECT_EQ(round_trip_text(1.0 / 3.0), "0.3333333333333333");
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-8, 8);
  for (int i = 0; i < 2000; ++i) {
    const double v = std::ldexp(u(rng), static_cast<int>(u(rng) * 4));
    EXPECT_EQ(std::strtod(round_trip_text(v).c_str(), nullptr), v) << v;
  }
  ScenarioConfig c = *scenario_preset("jammer");
  c.reward.proximity = 0.05;
  EXPECT_NE(scenario_keys().to_ini(c).find("proximity = 0.05\n"), std::string::npos);
}

TEST(ScenarioConfig, UnknownKeyIsRejectedByName) {
  ScenarioConfig c;
  auto err = keys().set(c, "world.sizee_m", "10");
  ASSERT_TRUE(err.has_value());
  expect_names(*err, "world.sizee_m");
  EXPECT_NE(err->find("unknown"), std::string::npos);
  EXPECT_TRUE(keys().set(c, "size_m", "10").has_value());  // the section is part of the key
}

TEST(ScenarioConfig, UnparsableValuesAreRejectedByName) {
  struct Bad {
    const char* key;
    const char* value;
  };
  for (Bad b : {Bad{"world.size_m", "nan"}, Bad{"world.size_m", "NaN"}, Bad{"world.size_m", "inf"},
                Bad{"world.size_m", "-inf"}, Bad{"world.size_m", "12m"}, Bad{"world.size_m", ""},
                Bad{"traffic.count", "3.5"}, Bad{"traffic.count", "ten"},
                Bad{"traffic.count", "99999999999"}, Bad{"channel.rayleigh_fading", "maybe"},
                Bad{"reward.data", "1e400"}}) {
    ScenarioConfig c;
    const ScenarioConfig before = c;
    auto err = keys().set(c, b.key, b.value);
    ASSERT_TRUE(err.has_value()) << b.key << " = " << b.value;
    expect_names(*err, b.key);
    EXPECT_EQ(keys().to_ini(c), keys().to_ini(before)) << "a rejected value must not be stored";
  }
}

TEST(ScenarioConfig, BadValuesFailValidationNamingTheKey) {
  struct Bad {
    const char* key;
    const char* value;
  };
  for (Bad b : {
           Bad{"traffic.count", "-1"},
           Bad{"iot.count", "-3"},
           Bad{"collector.count", "0"},
           Bad{"collector.count", "-2"},
           Bad{"collector.radius_m", "0"},
           Bad{"collector.radius_m", "-5"},
           Bad{"jammer.radius_m", "0"},
           Bad{"traffic.radius_m", "-1"},
           Bad{"collector.sensing_radius_m", "0"},
           Bad{"world.arrival_radius_m", "0"},
           Bad{"world.size_m", "0"},
           Bad{"world.step_s", "-1"},
           Bad{"world.deadline_s", "0.5"},
           Bad{"world.departure_size_m", "1000.5"},
           Bad{"world.departure_size_m", "0"},
           Bad{"world.departure_size_m", "9"},  // smaller than a collector (radius 5)
           Bad{"world.landing_size_m", "4"},
           Bad{"world.landing_size_m", "5000"},
           Bad{"scenario.name", "chess"},
           Bad{"collector.airframe", "helicopter"},
           Bad{"collector.speed_count", "0"},
           Bad{"collector.heading_count", "0"},
           Bad{"collector.max_accel_mps2", "-1"},
           Bad{"traffic.max_speed_mps", "5"},  // below the minimum speed
           Bad{"iot.count", "41"},             // more than the device slots
           Bad{"iot.max_data_bits", "1"},
           Bad{"channel.bandwidth_hz", "0"},
           Bad{"jammer.flight_time_s", "0"},
           Bad{"obs.max_uavs", "-1"},
           Bad{"obs.jammer_history", "65"},
           Bad{"reward.safety_distance_m", "0"},
       }) {
    std::string err = error_after(b.key, b.value);
    ASSERT_FALSE(err.empty()) << b.key << " = " << b.value << " was accepted";
    EXPECT_EQ(err.rfind("set: ", 0), std::string::npos) << err;  // parses, fails validation
    expect_names(err, b.key);
  }
}

TEST(ScenarioConfig, SingleAndJammerHaveExactlyOneCollector) {
  std::string err = error_after("collector.count", "3");
  expect_names(err, "collector.count");
  ScenarioConfig swarm = *scenario_preset("swarm");
  EXPECT_EQ(error_after("collector.count", "3", swarm), "");
}

TEST(ScenarioConfig, FixedWingNeedsPositiveMinSpeedAndTurnRate) {
  ScenarioConfig c;
  c.collector.airframe = "fixed";
  EXPECT_FALSE(validate(c).has_value());
  EXPECT_FALSE(error_after("collector.min_speed_mps", "0", c).empty());
  expect_names(error_after("collector.min_speed_mps", "0", c), "collector.min_speed_mps");
  expect_names(error_after("collector.min_speed_mps", "25", c), "collector.min_speed_mps");
  expect_names(error_after("collector.max_turn_rate_dps", "0", c), "collector.max_turn_rate_dps");
  // Rotary-wing ignores them.
  EXPECT_EQ(error_after("collector.min_speed_mps", "0"), "");
}

TEST(ScenarioConfig, NonFiniteFieldsSetDirectlyFailValidation) {
  // Values can also reach a config without the parser (code, the reward-weight tuner): a NaN
  // or infinity anywhere must be caught, and the message must name the key.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Field {
    const char* key;
    double ScenarioConfig::*member;
  };
  for (Field f : {Field{"world.size_m", &ScenarioConfig::size_m},
                  Field{"world.deadline_s", &ScenarioConfig::deadline_s},
                  Field{"channel.noise_figure_db", &ScenarioConfig::noise_figure_db},
                  Field{"channel.sinr_threshold_db", &ScenarioConfig::sinr_threshold_db},
                  Field{"iot.tx_power_dbm", &ScenarioConfig::iot_tx_power_dbm},
                  Field{"jammer.tx_power_dbm", &ScenarioConfig::jammer_tx_power_dbm}}) {
    for (double bad : {nan, inf, -inf}) {
      ScenarioConfig c;
      c.*(f.member) = bad;
      auto err = validate(c);
      ASSERT_TRUE(err.has_value()) << f.key << " = " << bad;
      expect_names(*err, f.key);
    }
  }
  ScenarioConfig c;
  c.reward.data = nan;
  ASSERT_TRUE(validate(c).has_value());
  expect_names(*validate(c), "reward.data");
  c = ScenarioConfig();
  c.jammer_reward.sinr = inf;
  ASSERT_TRUE(validate(c).has_value());
  expect_names(*validate(c), "jammer_reward.sinr");
  c = ScenarioConfig();
  c.collector.max_speed_mps = nan;
  ASSERT_TRUE(validate(c).has_value());
  expect_names(*validate(c), "collector.max_speed_mps");
}

TEST(ScenarioConfig, ObstaclePolygons) {
  ScenarioConfig c;
  const char* key = "obstacles.polygons";
  // Valid: a counterclockwise square and triangle.
  EXPECT_EQ(error_after(key, "100 100 200 100 200 200 100 200; 300 300 400 300 350 380"), "");
  EXPECT_EQ(error_after(key, ""), "");
  EXPECT_EQ(error_after(key, "  ;  "), "");
  std::string err;
  std::vector<Polygon> p = parse_polygons("100 100 200 100 200 200 100 200; 0 0 1 0 0 1", &err);
  EXPECT_TRUE(err.empty());
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].vertices.size(), 4u);
  EXPECT_EQ(p[1].vertices[1], Vec2(1, 0));
  // Clockwise.
  std::string cw = error_after(key, "100 100 100 200 200 200 200 100");
  expect_names(cw, key);
  EXPECT_NE(cw.find("counterclockwise"), std::string::npos) << cw;
  // Non-convex (a reflex vertex at (150, 130)), counterclockwise.
  std::string concave = error_after(key, "100 100 200 100 200 200 150 130 100 200");
  expect_names(concave, key);
  EXPECT_NE(concave.find("convex"), std::string::npos) << concave;
  // Self-intersecting (a pentagram: every turn goes left, the area is positive).
  std::string star =
      error_after(key, "500 600 441.221 419.098 595.106 530.902 404.894 530.902 558.779 419.098");
  expect_names(star, key);
  EXPECT_NE(star.find("convex"), std::string::npos) << star;
  // A repeated vertex (zero-length edge).
  expect_names(error_after(key, "100 100 200 100 200 100 200 200 100 200"), key);
  // Collinear vertices on an edge are fine.
  EXPECT_EQ(error_after(key, "100 100 150 100 200 100 200 200 100 200"), "");
  // Too few vertices, an odd count, a non-number, a degenerate (zero-area) polygon.
  expect_names(error_after(key, "100 100 200 100"), key);
  expect_names(error_after(key, "100 100 200 100 200 200 100"), key);
  expect_names(error_after(key, "100 100 200 x 200 200"), key);
  expect_names(error_after(key, "0 0 1 1 2 2"), key);
  // The second polygon is the bad one.
  expect_names(error_after(key, "100 100 200 100 200 200; 1 1 1 2 2 2"), key);
  // A bad polygon parses to nothing.
  EXPECT_TRUE(parse_polygons("100 100 100 200 200 200 200 100", &err).empty());
  EXPECT_FALSE(err.empty());
}

TEST(ScenarioConfig, NoFlyCircles) {
  const char* key = "obstacles.nofly_circles";
  EXPECT_EQ(error_after(key, "500 500 50; 100 800 20"), "");
  std::string err;
  std::vector<Circle> circles = parse_circles("500 500 50; 100 800 20;", &err);
  EXPECT_TRUE(err.empty());
  ASSERT_EQ(circles.size(), 2u);
  EXPECT_EQ(circles[1].center, Vec2(100, 800));
  EXPECT_EQ(circles[1].radius_m, 20.0);
  for (const char* bad : {"500 500", "500 500 50 7", "500 500 0", "500 500 -5", "a b c",
                          "500 500 50; 1 2", "500 500 nan", "500 500 inf"}) {
    std::string e = error_after(key, bad);
    ASSERT_FALSE(e.empty()) << bad;
    expect_names(e, key);
  }
}

// Parses the output of to_ini back through the registry.
ScenarioConfig from_ini(const std::string& ini, ScenarioConfig c = ScenarioConfig()) {
  for (const IniEntry& e : parse_ini(ini, "to_ini")) {
    auto err = keys().set(c, e.key, e.value);
    EXPECT_FALSE(err.has_value()) << *err;
  }
  return c;
}

TEST(ScenarioConfig, IniRoundTripGivesAnIdenticalConfig) {
  ScenarioConfig c = *scenario_preset("swarm");
  c.collector_count = 5;
  c.size_m = 1234.5678901234567;
  c.step_s = 0.1;
  c.deadline_s = 1.0 / 3.0 * 900;
  c.reward.data = 1e-17;
  c.reward.peer_range_m = 61.000000000000014;
  c.jammer_reward.distance = -0.3;
  c.rayleigh_fading = true;
  c.collector.airframe = "fixed";
  c.jammer.max_turn_rate_dps = 33.3;
  c.obstacles_polygons = "100 100 200 100 200 200 100 200; 300 300 400 300 350 380";
  c.nofly_circles = "500 500 50";
  c.traffic_count = 37;
  ASSERT_FALSE(validate(c).has_value()) << *validate(c);
  std::string ini = keys().to_ini(c);
  ScenarioConfig back = from_ini(ini);  // starting from the single defaults
  EXPECT_EQ(keys().to_ini(back), ini);
  // Field by field, exactly (not only their printed form).
  EXPECT_EQ(back.size_m, c.size_m);
  EXPECT_EQ(back.step_s, c.step_s);
  EXPECT_EQ(back.deadline_s, c.deadline_s);
  EXPECT_EQ(back.reward.data, c.reward.data);
  EXPECT_EQ(back.reward.peer_range_m, c.reward.peer_range_m);
  EXPECT_EQ(back.jammer_reward.distance, c.jammer_reward.distance);
  EXPECT_EQ(back.collector_count, c.collector_count);
  EXPECT_EQ(back.collector.airframe, c.collector.airframe);
  EXPECT_EQ(back.rayleigh_fading, c.rayleigh_fading);
  EXPECT_EQ(back.obstacles_polygons, c.obstacles_polygons);
  EXPECT_EQ(back.nofly_circles, c.nofly_circles);
  EXPECT_EQ(back.obs_max_peers, c.obs_max_peers);
  EXPECT_EQ(back.name, "swarm");
  // Every key is written once, with a unit string and a doc line.
  std::set<std::string> names;
  for (const auto& k : keys().keys()) {
    EXPECT_TRUE(names.insert(k.name).second) << "duplicate key " << k.name;
    EXPECT_NE(k.name.find('.'), std::string::npos) << k.name;
    EXPECT_FALSE(k.doc.empty()) << k.name;
  }
}

// ---- K-means -----------------------------------------------------------------------------------

std::vector<Vec2> blobs(Rng& rng, const std::vector<Vec2>& centres, int per_blob, double spread) {
  std::vector<Vec2> points;
  for (int i = 0; i < per_blob; ++i)
    for (const Vec2& c : centres)
      points.push_back(c + Vec2(rng.uniform(-spread, spread), rng.uniform(-spread, spread)));
  return points;
}

void expect_valid(const KMeansResult& r, size_t n, int k) {
  ASSERT_EQ(r.assignment.size(), n);
  ASSERT_EQ(static_cast<int>(r.centers.size()), std::max(k, 1));
  for (int a : r.assignment) {
    EXPECT_GE(a, 0);
    EXPECT_LT(a, std::max(k, 1));
  }
  for (const Vec2& c : r.centers) EXPECT_TRUE(c.allFinite());
}

TEST(KMeans, DeterministicUnderASeed) {
  Rng data(1);
  std::vector<Vec2> points;
  for (int i = 0; i < 40; ++i) points.emplace_back(data.uniform(0, 1000), data.uniform(0, 1000));
  Rng a(17), b(17), c(18);
  KMeansResult ra = kmeans(points, 4, a), rb = kmeans(points, 4, b);
  EXPECT_EQ(ra.assignment, rb.assignment);
  EXPECT_EQ(ra.centers, rb.centers);
  EXPECT_EQ(ra.iterations, rb.iterations);
  expect_valid(ra, points.size(), 4);
  // Another seed still gives a valid partition (possibly another one).
  expect_valid(kmeans(points, 4, c), points.size(), 4);
}

// True when every blob is one cluster of its own, centred within `spread` of the blob centre.
bool recovered(const KMeansResult& r, const std::vector<Vec2>& centres, double spread) {
  const size_t nb = centres.size();
  std::vector<int> cluster_of_blob(nb, -1);
  for (size_t i = 0; i < r.assignment.size(); ++i) {
    size_t blob = i % nb;
    if (cluster_of_blob[blob] < 0) cluster_of_blob[blob] = r.assignment[i];
    if (r.assignment[i] != cluster_of_blob[blob]) return false;
  }
  if (std::set<int>(cluster_of_blob.begin(), cluster_of_blob.end()).size() != nb) return false;
  for (size_t b = 0; b < nb; ++b)
    if ((r.centers[cluster_of_blob[b]] - centres[b]).norm() > spread) return false;
  return true;
}

TEST(KMeans, RecoversWellSeparatedClusters) {
  // Plain k-means++ (one seeding, no restarts) picks two seeds in one blob now and then (the
  // chance is the D^2 weight of a blob's own points, here about 0.5% per pick) and Lloyd's
  // iterations cannot undo that: seed 16 below is such a case. So: a clear majority of seeds
  // recover the blobs exactly, and every result is a valid partition.
  const std::vector<Vec2> centres = {{100, 100}, {900, 150}, {500, 900}, {850, 850}};
  int ok = 0;
  const int trials = 100;
  for (uint64_t seed = 0; seed < trials; ++seed) {
    Rng data(seed), rng(seed + 100);
    std::vector<Vec2> points = blobs(data, centres, 8, 30.0);
    KMeansResult r = kmeans(points, 4, rng);
    expect_valid(r, points.size(), 4);
    EXPECT_LT(r.iterations, 100);
    ok += recovered(r, centres, 30.0);
  }
  EXPECT_GE(ok, 95) << "of " << trials;
  // Two blobs: always recovered (a second seed in the first blob has negligible weight).
  for (uint64_t seed = 0; seed < 50; ++seed) {
    Rng data(seed), rng(seed);
    std::vector<Vec2> two = {{200, 200}, {800, 800}};
    KMeansResult r = kmeans(blobs(data, two, 10, 30.0), 2, rng);
    EXPECT_TRUE(recovered(r, two, 30.0)) << "seed " << seed;
  }
}

TEST(KMeans, EveryPointInExactlyOneNonEmptyGroup) {
  for (int k = 1; k <= 8; ++k) {
    Rng data(k), rng(k);
    std::vector<Vec2> points;
    for (int i = 0; i < 20; ++i) points.emplace_back(data.uniform(0, 1000), data.uniform(0, 1000));
    KMeansResult r = kmeans(points, k, rng);
    expect_valid(r, points.size(), k);
    std::vector<int> counts(k, 0);
    for (int a : r.assignment) ++counts[a];
    for (int c = 0; c < k; ++c) EXPECT_GT(counts[c], 0) << "k " << k << " cluster " << c;
    // Lloyd's fixed point: each point is in the cluster of its nearest centre.
    for (size_t i = 0; i < points.size(); ++i) {
      double own = (points[i] - r.centers[r.assignment[i]]).squaredNorm();
      for (const Vec2& c : r.centers) EXPECT_LE(own, (points[i] - c).squaredNorm() + 1e-6);
    }
  }
}

TEST(KMeans, MoreClustersThanDistinctPoints) {
  // 6 points at 2 distinct places, 4 clusters: every cluster still gets a point.
  std::vector<Vec2> points = {{10, 10}, {10, 10}, {10, 10}, {500, 500}, {500, 500}, {500, 500}};
  for (uint64_t seed = 0; seed < 10; ++seed) {
    Rng rng(seed);
    KMeansResult r = kmeans(points, 4, rng);
    expect_valid(r, points.size(), 4);
    std::vector<int> counts(4, 0);
    for (int a : r.assignment) ++counts[a];
    for (int c = 0; c < 4; ++c) EXPECT_GT(counts[c], 0) << "seed " << seed;
    // Points at one place are never grouped with points at the other.
    for (size_t i = 0; i < 3; ++i)
      for (size_t j = 3; j < 6; ++j) EXPECT_NE(r.assignment[i], r.assignment[j]);
  }
}

TEST(KMeans, AllPointsIdentical) {
  std::vector<Vec2> points(5, Vec2(42, 7));
  Rng rng(3);
  KMeansResult r = kmeans(points, 3, rng);
  expect_valid(r, points.size(), 3);
  std::vector<int> counts(3, 0);
  for (int a : r.assignment) ++counts[a];
  for (int c = 0; c < 3; ++c) EXPECT_GT(counts[c], 0);
  for (const Vec2& c : r.centers) EXPECT_EQ(c, Vec2(42, 7));
}

TEST(KMeans, FewerPointsThanClustersAndEdgeCases) {
  Rng rng(1);
  std::vector<Vec2> two = {{0, 0}, {100, 0}};
  KMeansResult r = kmeans(two, 5, rng);
  expect_valid(r, 2, 5);
  EXPECT_NE(r.assignment[0], r.assignment[1]);
  KMeansResult none = kmeans({}, 3, rng);
  EXPECT_TRUE(none.assignment.empty());
  KMeansResult one = kmeans(two, 1, rng);
  expect_valid(one, 2, 1);
  EXPECT_EQ(one.centers[0], Vec2(50, 0));
}

}  // namespace
}  // namespace uavarena

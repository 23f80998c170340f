// analysis/metrics.h: SR, DR, CR, APL and the mission score over episodes, and their texts.
#include "analysis/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace uavarena {
namespace {

EpisodeMetrics episode(bool success, double collected, double available, double path_m) {
  EpisodeMetrics m;
  m.success = success;
  m.bits_collected = collected;
  m.bits_available = available;
  m.path_length_m = path_m;
  return m;
}

// DR and APL average over the successful missions only; the mission score over every episode.
TEST(MetricSummary, RatesAndMeansFollowTheirDefinitions) {
  std::vector<EpisodeMetrics> e = {episode(true, 1, 2, 100), episode(true, 3, 4, 300),
                                   episode(false, 4, 4, 50), episode(false, 0, 4, 10)};
  e[2].collision = true;
  e[3].timed_out = true;
  const MetricSummary s = summarize(e);
  EXPECT_EQ(s.episodes, 4);
  EXPECT_EQ(s.successes, 2);
  EXPECT_DOUBLE_EQ(s.sr, 0.5);
  EXPECT_DOUBLE_EQ(s.cr, 0.25);
  EXPECT_DOUBLE_EQ(s.timeout_rate, 0.25);
  EXPECT_DOUBLE_EQ(s.dr, (0.5 + 0.75) / 2);
  EXPECT_DOUBLE_EQ(s.apl, 200);
  EXPECT_DOUBLE_EQ(s.score, (0.5 + 0.75) / 4);
  EXPECT_LE(s.score_ci.lo, s.score);
  EXPECT_GE(s.score_ci.hi, s.score);
  const Interval sr = wilson_interval(2, 4);
  EXPECT_DOUBLE_EQ(s.sr_ci.lo, sr.lo);
  EXPECT_DOUBLE_EQ(s.sr_ci.hi, sr.hi);
}

// The bootstrap seed fixes the intervals: the same seed gives the same summary.
TEST(MetricSummary, TheBootstrapSeedFixesTheIntervals) {
  std::vector<EpisodeMetrics> e;
  for (int i = 0; i < 50; ++i) e.push_back(episode(i % 3 != 0, i % 7, 7, 100 + i));
  EXPECT_EQ(to_json(summarize(e, 5)), to_json(summarize(e, 5)));
  EXPECT_NE(to_json(summarize(e, 5)), to_json(summarize(e, 6)));
}

// The metric summary counts the episodes in which the jammer collided, with a Wilson interval,
// and prints them in JSON and text.
TEST(MetricSummary, CountsJammerCollisions) {
  std::vector<EpisodeMetrics> episodes(4);
  episodes[1].jammer_collided = true;
  episodes[3].jammer_collided = true;
  episodes[3].success = true;
  episodes[3].bits_available = 2, episodes[3].bits_collected = 1;
  const MetricSummary s = summarize(episodes);
  EXPECT_DOUBLE_EQ(s.jammer_collision_rate, 0.5);
  const Interval expected = wilson_interval(2, 4);
  EXPECT_DOUBLE_EQ(s.jammer_collision_ci.lo, expected.lo);
  EXPECT_DOUBLE_EQ(s.jammer_collision_ci.hi, expected.hi);
  const nlohmann::json j = nlohmann::json::parse(to_json(s));
  EXPECT_DOUBLE_EQ(j.at("jammer_collision_rate").get<double>(), 0.5);
  EXPECT_EQ(j.at("jammer_collision_ci").size(), 2u);
  EXPECT_NE(to_text(s).find("jammer collided 0.5"), std::string::npos) << to_text(s);
  EXPECT_DOUBLE_EQ(summarize(std::vector<EpisodeMetrics>(3)).jammer_collision_rate, 0.0);
}

}  // namespace
}  // namespace uavarena

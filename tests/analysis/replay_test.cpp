// The recorded episode behind `trajectory --json` and the replay page: every step's frame,
// the final state included, agrees with the world's own metrics and with eval's episode; the
// page embeds the episode's JSON so that no string in it can end its script element.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "analysis/replay.h"
#include "analysis/trajectory.h"
#include "players/evaluate.h"
#include "players/policy_factory.h"
#include "tests/support/tiny_configs.h"

namespace uavarena {
namespace {

struct Played {
  std::unique_ptr<Policy> collector, jammer;
  Trajectory t;
};

Played play(const ScenarioConfig& config, uint64_t seed, int64_t episode) {
  Played p;
  p.collector = load_policy("greedy", Role::kCollector, config, 1);
  p.jammer = load_policy("chase", Role::kJammer, config, 2);
  p.t = record_trajectory(config, Side::single(p.collector.get()), Side::single(p.jammer.get()),
                          seed, episode);
  return p;
}

TEST(RecordTrajectory, FramesRunFromTheResetToTheFinalState) {
  const ScenarioConfig config = test::tiny_jammer_scenario();
  const Trajectory t = play(config, 11, 0).t;
  const EpisodeMetrics& m = t.metrics;
  ASSERT_EQ(t.frames.size(), static_cast<size_t>(m.steps) + 1);
  ASSERT_EQ(t.collectors.size(), 1u);
  EXPECT_EQ(t.collectors[0].size(), t.frames.size());
  EXPECT_EQ(t.jammer.size(), t.frames.size());
  for (const auto& path : t.traffic) EXPECT_EQ(path.size(), t.frames.size());
  EXPECT_EQ(t.frames.front().time_s, 0.0);
  EXPECT_DOUBLE_EQ(t.frames.back().time_s, m.steps * config.step_s);
  EXPECT_EQ(t.frames.front().bits_collected, 0.0);
  // The last frame is the final state: the world's own sum of the data collected, and the
  // collector's flight over.
  EXPECT_EQ(t.frames.back().bits_collected, m.bits_collected);
  EXPECT_NE(t.frames.back().collector_status[0], UavStatus::kFlying);
  for (size_t k = 0; k + 1 < t.frames.size(); ++k)
    EXPECT_EQ(t.frames[k].collector_status[0], UavStatus::kFlying) << "frame " << k;
  // Reward terms sum to the step's reward, and the rewards to the episode's return.
  double total = 0;
  for (const TrajectoryFrame& f : t.frames) {
    double sum = 0;
    for (double v : f.collector_terms[0]) sum += v;
    EXPECT_NEAR(sum, f.collector_rewards[0], 1e-9);
    total += f.collector_rewards[0];
  }
  EXPECT_NEAR(total, m.return_collector, 1e-6);
  // Data flows only over a link at or above the threshold.
  for (size_t k = 1; k < t.frames.size(); ++k) {
    const double got = t.frames[k].bits_collected - t.frames[k - 1].bits_collected;
    const TrajectoryLink& l = t.frames[k].links[0];
    if (l.device >= 0) {
      EXPECT_LE(l.sinr_db, l.snr_db) << "frame " << k;  // jamming only hurts
    }
    if (got > 0) {
      ASSERT_GE(l.device, 0) << "frame " << k;
      EXPECT_GE(l.sinr_db, config.sinr_threshold_db) << "frame " << k;
      EXPECT_LT(t.frames[k].remaining_bits[l.device], t.frames[k - 1].remaining_bits[l.device]);
    } else if (l.device >= 0) {
      EXPECT_LT(l.sinr_db, config.sinr_threshold_db) << "frame " << k;
    }
  }
}

TEST(RecordTrajectory, IsTheEpisodeEvalPlays) {
  const ScenarioConfig config = test::tiny_jammer_scenario();
  Played p = play(config, 21, 3);
  EvalOptions options;
  options.episodes = 4;
  options.seed = 21;
  options.worlds = 3;
  const std::vector<FinishedEpisode> episodes =
      evaluate(config, Side::single(p.collector.get()), Side::single(p.jammer.get()), options);
  const EpisodeMetrics &e = episodes.at(3).metrics, &m = p.t.metrics;
  EXPECT_EQ(m.steps, e.steps);
  EXPECT_EQ(m.success, e.success);
  EXPECT_EQ(m.bits_collected, e.bits_collected);
  EXPECT_EQ(m.path_length_m, e.path_length_m);
  EXPECT_EQ(m.return_collector, e.return_collector);
}

TEST(ReplayPage, EmbedsTheEpisodeJsonAndEscapesTheTitle) {
  Trajectory t = play(test::tiny_jammer_scenario(), 5, 0).t;
  t.collector_label = "a</script><b>";
  t.jammer_label = "@TITLE@ @EPISODE@";
  const std::string page = replay_page(t, "<x> & \"y\" @EPISODE@");
  EXPECT_NE(page.find("<title>&lt;x&gt; &amp; &quot;y&quot; @EPISODE@</title>"), std::string::npos);
  const std::string open = "<script id=\"episode\" type=\"application/json\">";
  const size_t from = page.find(open);
  ASSERT_NE(from, std::string::npos);
  const size_t to = page.find("</script>", from);
  ASSERT_NE(to, std::string::npos);
  const std::string embedded = page.substr(from + open.size(), to - from - open.size());
  EXPECT_EQ(nlohmann::json::parse(embedded), nlohmann::json::parse(trajectory_json(t)));
  EXPECT_EQ(nlohmann::json::parse(embedded)["collector"], "a</script><b>");
}

TEST(ReplayPage, EmbeddedJsonHasNoClosingTag) {
  EXPECT_EQ(embedded_json(R"({"a":"</script>","b":"x<y"})"), R"({"a":"<\/script>","b":"x<y"})");
  EXPECT_EQ(nlohmann::json::parse(embedded_json(R"(["</"])"))[0], "</");
}

}  // namespace
}  // namespace uavarena

// Slices of one evaluation (how MPI ranks share it, docs/scaling.md): the episodes of any
// partition into slices, each with its own world count, are exactly the whole evaluation's.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "analysis/evaluate.h"
#include "parallel/comm.h"
#include "players/policy_factory.h"
#include "tests/tiny_configs.h"

namespace uavarena {
namespace {

bool same_episode(const FinishedEpisode& a, const FinishedEpisode& b) {
  const EpisodeMetrics &x = a.metrics, &y = b.metrics;
  return a.episode == b.episode && a.seed == b.seed && x.success == y.success &&
         x.collision == y.collision && x.bits_collected == y.bits_collected &&
         x.bits_available == y.bits_available && x.path_length_m == y.path_length_m &&
         x.steps == y.steps && x.return_collector == y.return_collector &&
         x.return_jammer == y.return_jammer;
}

TEST(EvaluateSlice, SlicesConcatenateToTheWholeEvaluation) {
  const ScenarioConfig config = test::tiny_jammer_scenario();
  auto collector = load_policy("greedy", Role::kCollector, config, 1);
  auto jammer = load_policy("chase", Role::kJammer, config, 2);
  EvalOptions whole;
  whole.episodes = 23;
  whole.seed = 77;
  whole.worlds = 5;
  const std::vector<FinishedEpisode> all =
      evaluate(config, Side::single(collector.get()), Side::single(jammer.get()), whole);
  ASSERT_EQ(all.size(), 23u);
  for (int ranks : {1, 2, 3, 7, 30}) {
    std::vector<FinishedEpisode> joined;
    for (int r = 0; r < ranks; ++r) {
      auto [first, end] = episode_slice(whole.episodes, r, ranks);
      ASSERT_LE(first, end);
      EvalOptions part = whole;
      part.first_episode = first;
      part.end_episode = end;
      part.worlds = 1 + r % 4;  // a rank's world count does not matter either
      auto got = evaluate(config, Side::single(collector.get()), Side::single(jammer.get()), part);
      ASSERT_EQ(static_cast<int64_t>(got.size()), end - first);
      joined.insert(joined.end(), got.begin(), got.end());
    }
    ASSERT_EQ(joined.size(), all.size()) << ranks << " ranks";
    for (size_t i = 0; i < all.size(); ++i)
      EXPECT_TRUE(same_episode(all[i], joined[i])) << ranks << " ranks, episode " << i;
  }
}

TEST(EvaluateSlice, SlicesCoverEveryEpisodeOnce) {
  for (int64_t episodes : {0, 1, 5, 100, 101})
    for (int ranks : {1, 2, 3, 8, 200}) {
      int64_t next = 0;
      for (int r = 0; r < ranks; ++r) {
        auto [first, end] = episode_slice(episodes, r, ranks);
        EXPECT_EQ(first, next);
        EXPECT_LE(end - first, episodes / ranks + 1);
        next = end;
      }
      EXPECT_EQ(next, episodes);
    }
}

TEST(EvaluateSlice, OneProcessSharedIsEvaluate) {
  ASSERT_EQ(parallel::world().size(), 1);
  const ScenarioConfig config = test::tiny_jammer_scenario();
  auto collector = load_policy("greedy", Role::kCollector, config, 1);
  EvalOptions o;
  o.episodes = 6;
  auto a = evaluate(config, Side::single(collector.get()), Side{}, o);
  auto b = evaluate_shared(config, Side::single(collector.get()), Side{}, o);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(same_episode(a[i], b[i]));
}

TEST(ParallelPack, RoundTripAndTruncation) {
  std::string blob;
  parallel::pack(blob, "");
  parallel::pack(blob, std::string("a\0b", 3));
  size_t at = 0;
  EXPECT_EQ(parallel::unpack(blob, at), "");
  EXPECT_EQ(parallel::unpack(blob, at), std::string("a\0b", 3));
  EXPECT_EQ(at, blob.size());
  std::string cut = blob.substr(0, blob.size() - 1);
  at = 0;
  parallel::unpack(cut, at);
  EXPECT_THROW(parallel::unpack(cut, at), std::runtime_error);
}

}  // namespace
}  // namespace uavarena

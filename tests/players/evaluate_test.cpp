// Slices of one evaluation (how MPI ranks share it, docs/scaling.md): the episodes of any
// partition into slices, each with its own world count, are exactly the whole evaluation's.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "parallel/comm.h"
#include "players/evaluate.h"
#include "players/policy_factory.h"
#include "tests/support/tiny_configs.h"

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

TEST(EvaluateSlice, CellsSharedPlaysEveryCellWholeInOneProcess) {
  ASSERT_EQ(parallel::world().size(), 1);
  const ScenarioConfig config = test::tiny_jammer_scenario();
  auto collector = load_policy("greedy", Role::kCollector, config, 1);
  auto hover = load_policy("hover", Role::kJammer, config, 2);
  auto chase = load_policy("chase", Role::kJammer, config, 3);
  std::vector<Policy*> jammers{hover.get(), chase.get()};
  EvalOptions o;
  o.episodes = 7;
  o.seed = 31;
  std::vector<std::pair<int64_t, int64_t>> calls;
  auto play = [&](int64_t cell, int64_t first, int64_t end) {
    calls.push_back({first, end});
    EvalOptions slice = o;
    slice.first_episode = first;
    slice.end_episode = end;
    return evaluate(config, Side::single(collector.get()), Side::single(jammers[cell]), slice);
  };
  auto cells = evaluate_cells_shared(2, o.episodes, play);
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_EQ(calls, (std::vector<std::pair<int64_t, int64_t>>{{0, 7}, {0, 7}}));
  for (size_t c = 0; c < 2; ++c) {
    auto alone = evaluate(config, Side::single(collector.get()), Side::single(jammers[c]), o);
    ASSERT_EQ(cells[c].size(), alone.size());
    for (size_t i = 0; i < alone.size(); ++i)
      EXPECT_TRUE(same_episode(alone[i], cells[c][i])) << "cell " << c << ", episode " << i;
  }
  // The two cells differ (the jammer matters), so a mixed-up cell order would be caught.
  bool differ = false;
  for (size_t i = 0; i < cells[0].size(); ++i) differ |= !same_episode(cells[0][i], cells[1][i]);
  EXPECT_TRUE(differ);
}

}  // namespace
}  // namespace uavarena

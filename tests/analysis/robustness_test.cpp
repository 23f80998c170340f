// The robustness figures: a compared player's worst case is its strongest opponent's cell (the
// lowest score for a collector, the highest for a jammer), optionally of one kind; its mean
// pairs the opponents' scores episode by episode.
#include "analysis/robustness.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace uavarena {
namespace {

std::vector<OpponentCell> three_cells() {
  return {{"chase", "fixed", {0.6, 0.4, 0.5, 0.5}, {0.4, 0.6}},
          {"br1", "best_response", {0.2, 0.4, 0.3, 0.3}, {0.2, 0.4}},
          {"guard", "fixed", {0.8, 0.9, 0.7, 0.8}, {0.7, 0.9}}};
}

TEST(Robustness, WorstCaseIsTheStrongestOpponentForEachRole) {
  const std::vector<OpponentCell> cells = three_cells();
  const RobustnessFigure c = worst_case(cells, Role::kCollector);
  EXPECT_EQ(c.opponent, "br1");
  EXPECT_EQ(c.kind, "best_response");
  EXPECT_DOUBLE_EQ(c.score, 0.3);
  EXPECT_DOUBLE_EQ(c.score_ci.lo, 0.2);  // the cell's own interval
  const RobustnessFigure j = worst_case(cells, Role::kJammer);
  EXPECT_EQ(j.opponent, "guard");
  EXPECT_DOUBLE_EQ(j.score, 0.8);
  const RobustnessFigure fixed = worst_case(cells, Role::kCollector, "fixed");
  EXPECT_EQ(fixed.opponent, "chase");
  EXPECT_THROW(worst_case(cells, Role::kCollector, "curve"), std::invalid_argument);
  EXPECT_THROW(worst_case({}, Role::kCollector), std::invalid_argument);
}

TEST(Robustness, MeanPairsTheOpponentsEpisodeByEpisode) {
  const std::vector<OpponentCell> cells = three_cells();
  const RobustnessFigure m = mean_over_opponents(cells, 7);
  EXPECT_NEAR(m.score, (0.5 + 0.3 + 0.8) / 3, 1e-12);
  EXPECT_LE(m.score_ci.lo, m.score);
  EXPECT_GE(m.score_ci.hi, m.score);
  // Per-episode means (0.533, 0.567, 0.5, 0.533): the interval is within their range, far
  // narrower than the cells' spread.
  EXPECT_GE(m.score_ci.lo, 0.5 - 1e-12);
  EXPECT_LE(m.score_ci.hi, 0.567 + 1e-3);
  EXPECT_EQ(mean_over_opponents(cells, 7).score_ci.lo, m.score_ci.lo);  // seeded
  std::vector<OpponentCell> ragged = cells;
  ragged[1].scores.pop_back();
  EXPECT_THROW(mean_over_opponents(ragged, 7), std::invalid_argument);
}

}  // namespace
}  // namespace uavarena

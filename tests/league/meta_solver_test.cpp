#include "league/meta_solver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace uavarena {
namespace {

using Matrix = std::vector<std::vector<double>>;
constexpr double kTol = 1e-6;

void expect_near_vec(const std::vector<double>& got, const std::vector<double>& want,
                     double tol = kTol) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], want[i], tol) << "entry " << i;
}

void expect_nash(const Matrix& a, const std::vector<double>& row, const std::vector<double>& col,
                 double value) {
  NashSolution s = solve_zero_sum_nash(a);
  expect_near_vec(s.row, row);
  expect_near_vec(s.col, col);
  EXPECT_NEAR(s.value, value, kTol);
  EXPECT_NEAR(nash_conv(a, s.row, s.col), 0.0, kTol);
}

TEST(MetaSolverNash, MatchingPennies) {
  expect_nash({{1, -1}, {-1, 1}}, {0.5, 0.5}, {0.5, 0.5}, 0.0);
}

TEST(MetaSolverNash, RockPaperScissors) {
  const double t = 1.0 / 3.0;
  expect_nash({{0, -1, 1}, {1, 0, -1}, {-1, 1, 0}}, {t, t, t}, {t, t, t}, 0.0);
}

// Core [[3,-1],[-1,1]] has the mixed solution (1/3, 2/3) for both players and value 1/3.
// Row 3 is strictly dominated by row 1, column 3 by column 2.
TEST(MetaSolverNash, DominatedStrategies) {
  const double t = 1.0 / 3.0;
  expect_nash({{3, -1, 4}, {-1, 1, 2}, {1, -2, 2}}, {t, 2 * t, 0}, {t, 2 * t, 0}, t);
}

TEST(MetaSolverNash, NonSquare) {
  const double t = 1.0 / 3.0;
  expect_nash({{3, -1, 4}, {-1, 1, 2}}, {t, 2 * t}, {t, 2 * t, 0}, t);     // 2 x 3
  expect_nash({{3, -1}, {-1, 1}, {1, -2}}, {t, 2 * t, 0}, {t, 2 * t}, t);  // 3 x 2
  expect_nash({{3, 1, 2}}, {1.0}, {0, 1, 0}, 1.0);                         // 1 x N
  expect_nash({{3}, {1}, {2}}, {1, 0, 0}, {1.0}, 3.0);                     // N x 1
  expect_nash({{-7.5}}, {1.0}, {1.0}, -7.5);                               // 1 x 1
}

TEST(MetaSolverNash, ConstantAndScaledGames) {
  NashSolution s = solve_zero_sum_nash({{2, 2}, {2, 2}, {2, 2}});
  EXPECT_NEAR(s.value, 2.0, kTol);
  EXPECT_NEAR(nash_conv({{2, 2}, {2, 2}, {2, 2}}, s.row, s.col), 0.0, kTol);
  // Scaling and shifting the payoff does not change the strategies.
  expect_nash({{1000 + 1e3, 1000 - 1e3}, {1000 - 1e3, 1000 + 1e3}}, {0.5, 0.5}, {0.5, 0.5}, 1000.0);
}

// Random games, including highly degenerate ones with many ties, exercise the anti-cycling
// rule: the solution must be an equilibrium (NashConv 0) with valid probability vectors.
TEST(MetaSolverNash, RandomAndDegenerateGamesHaveZeroNashConv) {
  std::mt19937_64 rng(12345);
  for (int trial = 0; trial < 200; ++trial) {
    const size_t rows = 1 + rng() % 12, cols = 1 + rng() % 12;
    Matrix a(rows, std::vector<double>(cols));
    for (auto& r : a)
      for (double& v : r)
        v = (trial % 2 == 0) ? static_cast<double>(static_cast<int>(rng() % 3) - 1)
                             : static_cast<double>(rng() >> 11) * 0x1.0p-53 * 2.0 - 1.0;
    NashSolution s = solve_zero_sum_nash(a);
    double sr = 0, sc = 0;
    for (double p : s.row) {
      EXPECT_GE(p, 0.0);
      sr += p;
    }
    for (double p : s.col) {
      EXPECT_GE(p, 0.0);
      sc += p;
    }
    EXPECT_NEAR(sr, 1.0, 1e-12);
    EXPECT_NEAR(sc, 1.0, 1e-12);
    EXPECT_NEAR(nash_conv(a, s.row, s.col), 0.0, 1e-9) << "trial " << trial;
    double value = 0;
    for (size_t i = 0; i < rows; ++i)
      for (size_t j = 0; j < cols; ++j) value += s.row[i] * a[i][j] * s.col[j];
    EXPECT_NEAR(s.value, value, 1e-9) << "trial " << trial;
  }
}

TEST(MetaSolverNash, RejectsBadMatrices) {
  EXPECT_THROW(solve_zero_sum_nash({}), std::invalid_argument);
  EXPECT_THROW(solve_zero_sum_nash({{}}), std::invalid_argument);
  EXPECT_THROW(solve_zero_sum_nash({{1, 2}, {3}}), std::invalid_argument);
  EXPECT_THROW(solve_zero_sum_nash({{1, NAN}}), std::invalid_argument);
}

TEST(MetaSolverNashConv, ZeroAtNashPositiveAway) {
  const Matrix rps = {{0, -1, 1}, {1, 0, -1}, {-1, 1, 0}};
  const double t = 1.0 / 3.0;
  EXPECT_NEAR(nash_conv(rps, {t, t, t}, {t, t, t}), 0.0, 1e-12);
  // Both play rock: each gains 1 by deviating to paper.
  EXPECT_NEAR(nash_conv(rps, {1, 0, 0}, {1, 0, 0}), 2.0, 1e-12);
  EXPECT_GT(nash_conv(rps, {0.5, 0.25, 0.25}, {t, t, t}), 0.1);
  const Matrix pennies = {{1, -1}, {-1, 1}};
  EXPECT_NEAR(nash_conv(pennies, {0.5, 0.5}, {0.5, 0.5}), 0.0, 1e-12);
  // x = (0.7, 0.3), y = (0.5, 0.5): row gains 0, column best response gains 0.4.
  EXPECT_NEAR(nash_conv(pennies, {0.7, 0.3}, {0.5, 0.5}), 0.4, 1e-12);
  EXPECT_THROW(nash_conv(pennies, {1.0}, {0.5, 0.5}), std::invalid_argument);
  EXPECT_THROW(nash_conv(pennies, {0.6, 0.6}, {0.5, 0.5}), std::invalid_argument);
}

TEST(MetaSolverPfsp, HardFormula) {
  // (1 - x)^2 for x = 0, 0.5, 0.75, 1 -> 1, 0.25, 0.0625, 0; sum 1.3125.
  expect_near_vec(pfsp_hard_weights({0.0, 0.5, 0.75, 1.0}),
                  {1 / 1.3125, 0.25 / 1.3125, 0.0625 / 1.3125, 0.0}, 1e-12);
  // p = 1 is linear: 1 - x.
  expect_near_vec(pfsp_hard_weights({0.2, 0.6}, 1.0), {0.8 / 1.2, 0.4 / 1.2}, 1e-12);
  // The learner beats everyone: uniform fallback.
  expect_near_vec(pfsp_hard_weights({1.0, 1.0, 1.0}), {1 / 3.0, 1 / 3.0, 1 / 3.0}, 1e-12);
  EXPECT_THROW(pfsp_hard_weights({0.5, 1.5}), std::invalid_argument);
  EXPECT_THROW(pfsp_hard_weights({}), std::invalid_argument);
  EXPECT_THROW(pfsp_hard_weights({0.5}, 0.0), std::invalid_argument);
}

TEST(MetaSolverPfsp, VarianceFormula) {
  // x (1 - x) for 0.5, 0.1, 1 -> 0.25, 0.09, 0; sum 0.34.
  expect_near_vec(pfsp_var_weights({0.5, 0.1, 1.0}), {0.25 / 0.34, 0.09 / 0.34, 0.0}, 1e-12);
  expect_near_vec(pfsp_var_weights({0.0, 1.0}), {0.5, 0.5}, 1e-12);
  EXPECT_THROW(pfsp_var_weights({-0.1}), std::invalid_argument);
  EXPECT_THROW(pfsp_var_weights({NAN}), std::invalid_argument);
}

TEST(MetaSolverStrategies, UniformAndLatest) {
  expect_near_vec(uniform_strategy(4), {0.25, 0.25, 0.25, 0.25}, 0.0);
  expect_near_vec(latest_strategy(3), {0, 0, 1}, 0.0);
  expect_near_vec(latest_strategy(1), {1}, 0.0);
  EXPECT_THROW(uniform_strategy(0), std::invalid_argument);
  EXPECT_THROW(latest_strategy(0), std::invalid_argument);
}

TEST(MetaSolverStrategies, ComputeForBothPools) {
  const Matrix payoff = {{0.9, 0.2, 0.5}, {0.6, 0.4, 0.75}};  // entries in [0, 1]
  MetaStrategies u = compute_meta_strategies(MetaSolver::kUniform, payoff);
  expect_near_vec(u.collectors, {0.5, 0.5}, 0.0);
  expect_near_vec(u.jammers, {1 / 3.0, 1 / 3.0, 1 / 3.0}, 1e-15);
  MetaStrategies l = compute_meta_strategies(MetaSolver::kLatest, payoff);
  expect_near_vec(l.collectors, {0, 1}, 0.0);
  expect_near_vec(l.jammers, {0, 0, 1}, 0.0);
  MetaStrategies n = compute_meta_strategies(MetaSolver::kNash, payoff);
  EXPECT_NEAR(nash_conv(payoff, n.collectors, n.jammers), 0.0, 1e-9);
  // PFSP: the newest collector's row for the jammers, the newest jammer's column for the
  // collectors (the jammer wins 1 - payoff).
  MetaStrategies h = compute_meta_strategies(MetaSolver::kPfspHard, payoff, 2.0);
  expect_near_vec(h.jammers, pfsp_hard_weights({0.6, 0.4, 0.75}, 2.0), 1e-15);
  expect_near_vec(h.collectors, pfsp_hard_weights({0.5, 0.25}, 2.0), 1e-15);
  MetaStrategies v = compute_meta_strategies(MetaSolver::kPfspVar, payoff);
  expect_near_vec(v.jammers, pfsp_var_weights({0.6, 0.4, 0.75}), 1e-15);
  expect_near_vec(v.collectors, pfsp_var_weights({0.5, 0.25}), 1e-15);
}

TEST(MetaSolverNames, ParseAndName) {
  for (MetaSolver s : {MetaSolver::kUniform, MetaSolver::kNash, MetaSolver::kPfspHard,
                       MetaSolver::kPfspVar, MetaSolver::kLatest})
    EXPECT_EQ(parse_meta_solver(meta_solver_name(s)), s);
  EXPECT_EQ(parse_meta_solver("pfsp_hard"), MetaSolver::kPfspHard);
  try {
    parse_meta_solver("alpharank");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("unknown meta-solver 'alpharank'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("uniform, nash, pfsp_hard, pfsp_var, latest"), std::string::npos) << msg;
  }
  EXPECT_THROW(parse_meta_solver("Nash"), std::invalid_argument);
  EXPECT_THROW(parse_meta_solver(""), std::invalid_argument);
}

TEST(MetaSolverSampling, FrequenciesMatchProbabilities) {
  const std::vector<double> probs = {0.1, 0.0, 0.2, 0.3, 0.4};
  std::mt19937_64 rng(2024);
  const int draws = 100000;
  std::vector<int> counts(probs.size(), 0);
  for (int k = 0; k < draws; ++k) ++counts[sample_index(probs, rng)];
  EXPECT_EQ(counts[1], 0);  // zero probability is never drawn
  double chi2 = 0.0;
  for (size_t i = 0; i < probs.size(); ++i) {
    if (probs[i] == 0.0) continue;
    const double expected = draws * probs[i];
    chi2 += (counts[i] - expected) * (counts[i] - expected) / expected;
  }
  // 4 categories with mass -> 3 degrees of freedom; 16.27 is the 0.999 quantile.
  EXPECT_LT(chi2, 16.27) << "chi-square " << chi2;
}

TEST(MetaSolverSampling, UnnormalisedWeightsAndReproducibility) {
  std::mt19937_64 a(7), b(7);
  const std::vector<double> w = {2.0, 6.0};  // 0.25, 0.75
  int ones = 0;
  for (int k = 0; k < 20000; ++k) {
    const size_t ia = sample_index(w, a);
    EXPECT_EQ(ia, sample_index(w, b));
    ones += static_cast<int>(ia);
  }
  EXPECT_NEAR(ones / 20000.0, 0.75, 0.015);
  // The first draws of a fixed seed are fixed: mt19937_64 and the 53-bit uniform are specified
  // exactly, so this sequence is the same with every standard library.
  std::mt19937_64 rng(42);
  std::vector<size_t> first;
  for (int k = 0; k < 8; ++k) first.push_back(sample_index({0.25, 0.25, 0.25, 0.25}, rng));
  std::mt19937_64 check(42);
  for (int k = 0; k < 8; ++k) {
    const double u = static_cast<double>(check() >> 11) * 0x1.0p-53;
    EXPECT_EQ(first[k], static_cast<size_t>(u * 4.0));
  }
  EXPECT_EQ(sample_index({0.0, 0.0, 1.0}, rng), 2u);
  EXPECT_THROW(sample_index({}, rng), std::invalid_argument);
  EXPECT_THROW(sample_index({0.0, 0.0}, rng), std::invalid_argument);
  EXPECT_THROW(sample_index({0.5, -0.1}, rng), std::invalid_argument);
}

}  // namespace
}  // namespace uavarena

// Meta-strategies over the league's pools: given the empirical payoff matrix of collectors
// against jammers, how much probability each frozen snapshot gets as an opponent.
//
// Conventions used throughout this header:
//   * A payoff matrix is `std::vector<std::vector<double>>`, one inner vector per row, all of
//     equal length, at least 1 x 1, every entry finite. Rows are collectors, columns are
//     jammers, and entry (i, j) is collector i's expected payoff against jammer j. The game is
//     zero-sum: the jammer's payoff is the negative.
//   * A mixed strategy is a probability vector (non-negative, sums to 1) over rows or columns.
//   * Invalid arguments (empty or ragged matrices, non-finite entries, probabilities that are
//     negative or all zero, win rates outside [0, 1]) throw std::invalid_argument with a message
//     that says what is wrong.
//
// Pure math: no LibTorch, no I/O.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace uavarena {

// How a pool's opponents are weighted.
enum class MetaSolver {
  kUniform,   // "uniform": every snapshot equally (fictitious play over the pool)
  kNash,      // "nash": Nash equilibrium of the zero-sum matrix game (exact, by LP)
  kPfspHard,  // "pfsp_hard": prioritised fictitious self-play, f(x) = (1 - x)^p
  kPfspVar,   // "pfsp_var": prioritised fictitious self-play, f(x) = x (1 - x)
  kLatest,    // "latest": all mass on the newest snapshot (plain self-play)
};

// Parses the config name of a meta-solver ("uniform", "nash", "pfsp_hard", "pfsp_var",
// "latest"). Throws std::invalid_argument naming the unknown value and the accepted ones.
MetaSolver parse_meta_solver(const std::string& name);

// The config name of a meta-solver; the inverse of parse_meta_solver.
std::string meta_solver_name(MetaSolver solver);

// A Nash equilibrium of a zero-sum matrix game.
struct NashSolution {
  std::vector<double> row;  // the collectors' (maximising) mixed strategy, one entry per row
  std::vector<double> col;  // the jammers' (minimising) mixed strategy, one entry per column
  double value = 0.0;       // the game value row^T A col, the collectors' expected payoff
};

// Solves the zero-sum game exactly by linear programming (dense simplex with Bland's rule, so
// it terminates on degenerate games too). The payoff is shifted to be positive, the column
// player's LP  max 1^T w  s.t.  A' w <= 1, w >= 0  is solved from the slack basis (feasible
// at the origin, so no phase one is needed), and the row player's strategy is read from the
// optimal dual prices. Accurate to about 1e-12 for well-scaled payoffs. When the equilibrium
// is not unique, one of them is returned.
NashSolution solve_zero_sum_nash(const std::vector<std::vector<double>>& payoff);

// NashConv of a strategy pair (row, col) in the zero-sum game:
//   (max_i (A col)_i - row^T A col) + (row^T A col - min_j (row^T A)_j),
// the sum of what each player gains by deviating to a best response. Zero at a Nash
// equilibrium, positive elsewhere. The strategies must be probability vectors of the right
// sizes (tolerance 1e-9 on the sum).
double nash_conv(const std::vector<std::vector<double>>& payoff, const std::vector<double>& row,
                 const std::vector<double>& col);

// Uniform distribution over n >= 1 snapshots.
std::vector<double> uniform_strategy(size_t n);

// All mass on the last of n >= 1 snapshots.
std::vector<double> latest_strategy(size_t n);

// PFSP weights of a learner against a pool, from the learner's win rates x_i in [0, 1]
// against each opponent: w_i proportional to f_hard(x_i) = (1 - x_i)^p (focus on the
// opponents the learner loses to; p > 0, AlphaStar's "squared" is p = 2).
// Normalised; uniform when every weight is zero (the learner beats everyone).
std::vector<double> pfsp_hard_weights(const std::vector<double>& win_rates, double p = 2.0);

// PFSP weights with f_var(x_i) = x_i (1 - x_i) (focus on opponents of the learner's level).
// Normalised; uniform when every weight is zero (every win rate is 0 or 1).
std::vector<double> pfsp_var_weights(const std::vector<double>& win_rates);

// The meta-strategies of both pools for one generation.
struct MetaStrategies {
  std::vector<double> collectors;  // over rows: opponents for the next jammer
  std::vector<double> jammers;     // over columns: opponents for the next collector
};

// Computes both pools' meta-strategies from the payoff matrix with the given solver.
// For PFSP the learner is the newest snapshot of the other role and the payoff is read as a
// win rate, which assumes entries in [0, 1] (the default payoff, success x DR, is):
//   jammers[j]    from the newest collector's win rate against jammer j, payoff[last][j];
//   collectors[i] from the newest jammer's win rate against collector i, 1 - payoff[i][last].
// Entries are clamped to [0, 1] for PFSP. `pfsp_p` is the exponent of pfsp_hard.
MetaStrategies compute_meta_strategies(MetaSolver solver,
                                       const std::vector<std::vector<double>>& payoff,
                                       double pfsp_p = 2.0);

// Draws an index with probability probs[i] / sum(probs) by inverse CDF on a uniform double
// in [0, 1) built from the 53 high bits of one rng() draw. Reproducible across standard
// libraries (std::discrete_distribution is not). Entries with probability zero are never
// drawn. probs must be non-empty, finite, non-negative, with a positive sum.
size_t sample_index(const std::vector<double>& probs, std::mt19937_64& rng);

}  // namespace uavarena

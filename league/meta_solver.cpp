#include "league/meta_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace uavarena {
namespace {

struct SolverName {
  MetaSolver solver;
  const char* name;
};

constexpr SolverName kSolverNames[] = {
    {MetaSolver::kUniform, "uniform"},    {MetaSolver::kNash, "nash"},
    {MetaSolver::kPfspHard, "pfsp_hard"}, {MetaSolver::kPfspVar, "pfsp_var"},
    {MetaSolver::kLatest, "latest"},
};

using Matrix = std::vector<std::vector<double>>;

void check_payoff(const Matrix& payoff, const char* what) {
  if (payoff.empty() || payoff[0].empty())
    throw std::invalid_argument(std::string(what) + ": payoff matrix is empty");
  const size_t cols = payoff[0].size();
  for (size_t i = 0; i < payoff.size(); ++i) {
    if (payoff[i].size() != cols)
      throw std::invalid_argument(std::string(what) + ": payoff row " + std::to_string(i) +
                                  " has " + std::to_string(payoff[i].size()) +
                                  " entries, row 0 has " + std::to_string(cols));
    for (size_t j = 0; j < cols; ++j)
      if (!std::isfinite(payoff[i][j]))
        throw std::invalid_argument(std::string(what) + ": payoff entry (" + std::to_string(i) +
                                    ", " + std::to_string(j) + ") is not finite");
  }
}

void check_strategy(const std::vector<double>& s, size_t n, const char* what) {
  if (s.size() != n)
    throw std::invalid_argument(std::string("nash_conv: ") + what + " strategy has " +
                                std::to_string(s.size()) + " entries, expected " +
                                std::to_string(n));
  double sum = 0.0;
  for (double p : s) {
    if (!std::isfinite(p) || p < -1e-12)
      throw std::invalid_argument(std::string("nash_conv: ") + what +
                                  " strategy has a negative or non-finite entry");
    sum += p;
  }
  if (std::abs(sum - 1.0) > 1e-9)
    throw std::invalid_argument(std::string("nash_conv: ") + what +
                                " strategy does not sum to 1 (sum " + std::to_string(sum) + ")");
}

void check_win_rates(const std::vector<double>& x, const char* what) {
  if (x.empty()) throw std::invalid_argument(std::string(what) + ": the pool is empty");
  for (size_t i = 0; i < x.size(); ++i)
    if (!(x[i] >= 0.0 && x[i] <= 1.0))
      throw std::invalid_argument(std::string(what) + ": win rate " + std::to_string(i) + " (" +
                                  std::to_string(x[i]) + ") is not in [0, 1]");
}

std::vector<double> normalise_or_uniform(std::vector<double> w) {
  double sum = 0.0;
  for (double v : w) sum += v;
  if (!(sum > 0.0)) return uniform_strategy(w.size());
  for (double& v : w) v /= sum;
  return w;
}

// Clamps rounding noise below zero and renormalises to a probability vector.
std::vector<double> clean_strategy(std::vector<double> s) {
  for (double& p : s) p = std::max(p, 0.0);
  return normalise_or_uniform(std::move(s));
}

// Dense simplex tableau for  max c^T w  s.t.  M w <= b, w >= 0  with b >= 0, so the slack
// basis is feasible and no phase one is needed. Bland's rule (smallest eligible index for
// both the entering and the leaving variable) rules out cycling on degenerate problems.
class SlackSimplex {
 public:
  SlackSimplex(const Matrix& m, const std::vector<double>& b, const std::vector<double>& c)
      : rows_(m.size()), vars_(c.size()), width_(vars_ + rows_ + 1), basis_(rows_) {
    tab_.assign((rows_ + 1) * width_, 0.0);
    for (size_t i = 0; i < rows_; ++i) {
      for (size_t j = 0; j < vars_; ++j) at(i, j) = m[i][j];
      at(i, vars_ + i) = 1.0;
      at(i, width_ - 1) = b[i];
      basis_[i] = vars_ + i;
    }
    for (size_t j = 0; j < vars_; ++j) at(rows_, j) = -c[j];
  }

  // Runs to optimality. Throws std::runtime_error if the LP is unbounded (cannot happen for
  // the positive matrices used here) or if the pivot limit is hit.
  void solve() {
    const size_t max_pivots = 1000 * (rows_ + vars_) + 10000;
    for (size_t pivots = 0; pivots < max_pivots; ++pivots) {
      size_t enter = width_;
      for (size_t j = 0; j + 1 < width_; ++j) {
        if (at(rows_, j) < -kEps) {
          enter = j;
          break;
        }
      }
      if (enter == width_) return;  // optimal
      size_t leave = rows_;
      double best_ratio = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < rows_; ++i) {
        const double a = at(i, enter);
        if (a <= kEps) continue;
        const double ratio = at(i, width_ - 1) / a;
        const double tie = 1e-12 * (1.0 + std::abs(best_ratio));
        if (leave == rows_ || ratio < best_ratio - tie) {
          leave = i;
          best_ratio = ratio;
        } else if (ratio <= best_ratio + tie && basis_[i] < basis_[leave]) {
          leave = i;
          best_ratio = std::min(best_ratio, ratio);
        }
      }
      if (leave == rows_) throw std::runtime_error("simplex: LP is unbounded");
      pivot(leave, enter);
    }
    throw std::runtime_error("simplex: pivot limit reached");
  }

  // Primal value of structural variable j at the current basis.
  std::vector<double> primal() const {
    std::vector<double> w(vars_, 0.0);
    for (size_t i = 0; i < rows_; ++i)
      if (basis_[i] < vars_) w[basis_[i]] = at(i, width_ - 1);
    return w;
  }

  // Dual price of constraint i: the reduced cost of its slack in the objective row.
  std::vector<double> dual() const {
    std::vector<double> u(rows_);
    for (size_t i = 0; i < rows_; ++i) u[i] = at(rows_, vars_ + i);
    return u;
  }

  double objective() const { return at(rows_, width_ - 1); }

 private:
  static constexpr double kEps = 1e-12;

  double& at(size_t i, size_t j) { return tab_[i * width_ + j]; }
  double at(size_t i, size_t j) const { return tab_[i * width_ + j]; }

  void pivot(size_t r, size_t e) {
    const double p = at(r, e);
    for (size_t j = 0; j < width_; ++j) at(r, j) /= p;
    at(r, e) = 1.0;
    for (size_t i = 0; i <= rows_; ++i) {
      if (i == r) continue;
      const double f = at(i, e);
      if (f == 0.0) continue;
      for (size_t j = 0; j < width_; ++j) at(i, j) -= f * at(r, j);
      at(i, e) = 0.0;
    }
    basis_[r] = e;
  }

  size_t rows_, vars_, width_;
  std::vector<size_t> basis_;
  std::vector<double> tab_;
};

}  // namespace

MetaSolver parse_meta_solver(const std::string& name) {
  for (const auto& entry : kSolverNames)
    if (name == entry.name) return entry.solver;
  std::string accepted;
  for (const auto& entry : kSolverNames) {
    if (!accepted.empty()) accepted += ", ";
    accepted += entry.name;
  }
  throw std::invalid_argument("unknown meta-solver '" + name + "' (expected one of: " + accepted +
                              ")");
}

std::string meta_solver_name(MetaSolver solver) {
  for (const auto& entry : kSolverNames)
    if (solver == entry.solver) return entry.name;
  throw std::invalid_argument("meta_solver_name: invalid MetaSolver value");
}

NashSolution solve_zero_sum_nash(const Matrix& payoff) {
  check_payoff(payoff, "solve_zero_sum_nash");
  const size_t rows = payoff.size(), cols = payoff[0].size();
  double lo = payoff[0][0], hi = payoff[0][0];
  for (const auto& r : payoff)
    for (double v : r) lo = std::min(lo, v), hi = std::max(hi, v);
  const double range = hi - lo;

  // A' = (A - lo) / range + 1 has entries in [1, 2]; its value v' = (v - lo) / range + 1 > 0.
  Matrix shifted(rows, std::vector<double>(cols, 1.0));
  if (range > 0.0)
    for (size_t i = 0; i < rows; ++i)
      for (size_t j = 0; j < cols; ++j) shifted[i][j] = (payoff[i][j] - lo) / range + 1.0;

  // Column player: max 1^T w s.t. A' w <= 1, w >= 0; then col = w / 1^T w and
  // v' = 1 / 1^T w.
  // Row player: the dual  min 1^T u s.t. A'^T u >= 1, u >= 0; row = u / 1^T u.
  SlackSimplex lp(shifted, std::vector<double>(rows, 1.0), std::vector<double>(cols, 1.0));
  lp.solve();
  const double z = lp.objective();
  NashSolution solution;
  solution.row = clean_strategy(lp.dual());
  solution.col = clean_strategy(lp.primal());
  solution.value = range > 0.0 ? (1.0 / z - 1.0) * range + lo : lo;
  return solution;
}

double nash_conv(const Matrix& payoff, const std::vector<double>& row,
                 const std::vector<double>& col) {
  check_payoff(payoff, "nash_conv");
  const size_t rows = payoff.size(), cols = payoff[0].size();
  check_strategy(row, rows, "row");
  check_strategy(col, cols, "column");
  std::vector<double> ay(rows, 0.0), xa(cols, 0.0);
  for (size_t i = 0; i < rows; ++i)
    for (size_t j = 0; j < cols; ++j) {
      ay[i] += payoff[i][j] * col[j];
      xa[j] += row[i] * payoff[i][j];
    }
  double value = 0.0;
  for (size_t i = 0; i < rows; ++i) value += row[i] * ay[i];
  const double best_row = *std::max_element(ay.begin(), ay.end());
  const double best_col = *std::min_element(xa.begin(), xa.end());
  return (best_row - value) + (value - best_col);
}

std::vector<double> uniform_strategy(size_t n) {
  if (n == 0) throw std::invalid_argument("uniform_strategy: the pool is empty");
  return std::vector<double>(n, 1.0 / static_cast<double>(n));
}

std::vector<double> latest_strategy(size_t n) {
  if (n == 0) throw std::invalid_argument("latest_strategy: the pool is empty");
  std::vector<double> s(n, 0.0);
  s.back() = 1.0;
  return s;
}

std::vector<double> pfsp_hard_weights(const std::vector<double>& win_rates, double p) {
  check_win_rates(win_rates, "pfsp_hard_weights");
  if (!(p > 0.0) || !std::isfinite(p))
    throw std::invalid_argument("pfsp_hard_weights: exponent p must be positive and finite");
  std::vector<double> w(win_rates.size());
  for (size_t i = 0; i < w.size(); ++i) w[i] = std::pow(1.0 - win_rates[i], p);
  return normalise_or_uniform(std::move(w));
}

std::vector<double> pfsp_var_weights(const std::vector<double>& win_rates) {
  check_win_rates(win_rates, "pfsp_var_weights");
  std::vector<double> w(win_rates.size());
  for (size_t i = 0; i < w.size(); ++i) w[i] = win_rates[i] * (1.0 - win_rates[i]);
  return normalise_or_uniform(std::move(w));
}

MetaStrategies compute_meta_strategies(MetaSolver solver, const Matrix& payoff, double pfsp_p) {
  check_payoff(payoff, "compute_meta_strategies");
  const size_t rows = payoff.size(), cols = payoff[0].size();
  MetaStrategies out;
  switch (solver) {
    case MetaSolver::kUniform:
      out.collectors = uniform_strategy(rows);
      out.jammers = uniform_strategy(cols);
      break;
    case MetaSolver::kLatest:
      out.collectors = latest_strategy(rows);
      out.jammers = latest_strategy(cols);
      break;
    case MetaSolver::kNash: {
      NashSolution nash = solve_zero_sum_nash(payoff);
      out.collectors = std::move(nash.row);
      out.jammers = std::move(nash.col);
      break;
    }
    case MetaSolver::kPfspHard:
    case MetaSolver::kPfspVar: {
      auto clamp01 = [](double v) { return std::min(1.0, std::max(0.0, v)); };
      std::vector<double> collector_wins(cols), jammer_wins(rows);
      for (size_t j = 0; j < cols; ++j) collector_wins[j] = clamp01(payoff[rows - 1][j]);
      for (size_t i = 0; i < rows; ++i) jammer_wins[i] = clamp01(1.0 - payoff[i][cols - 1]);
      if (solver == MetaSolver::kPfspHard) {
        out.jammers = pfsp_hard_weights(collector_wins, pfsp_p);
        out.collectors = pfsp_hard_weights(jammer_wins, pfsp_p);
      } else {
        out.jammers = pfsp_var_weights(collector_wins);
        out.collectors = pfsp_var_weights(jammer_wins);
      }
      break;
    }
  }
  return out;
}

size_t sample_index(const std::vector<double>& probs, std::mt19937_64& rng) {
  if (probs.empty()) throw std::invalid_argument("sample_index: empty probability vector");
  double total = 0.0;
  size_t last_positive = 0;
  for (size_t i = 0; i < probs.size(); ++i) {
    if (!std::isfinite(probs[i]) || probs[i] < 0.0)
      throw std::invalid_argument("sample_index: probability " + std::to_string(i) +
                                  " is negative or not finite");
    total += probs[i];
    if (probs[i] > 0.0) last_positive = i;
  }
  if (!(total > 0.0)) throw std::invalid_argument("sample_index: probabilities sum to zero");
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // [0, 1)
  const double target = u * total;
  double cumulative = 0.0;
  for (size_t i = 0; i < probs.size(); ++i) {
    cumulative += probs[i];
    if (target < cumulative) return i;
  }
  return last_positive;  // rounding left target at or above the running sum
}

}  // namespace uavarena

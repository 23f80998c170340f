// Summary statistics and 95% confidence intervals for evaluation metrics: Wilson score
// intervals for rates (SR, CR) and percentile-bootstrap intervals for means (DR, APL).
//
// Everything here is deterministic and reproducible across standard libraries: the bootstrap
// draws its resample indices from std::mt19937_64 (whose output the standard fixes) with its
// own unbiased index draw instead of std::uniform_int_distribution (whose output it does not).
// Invalid arguments throw std::invalid_argument. Pure math: no LibTorch, no I/O.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

namespace uavarena {

// A closed interval [lo, hi].
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
};

// Two-sided 95% standard normal quantile, Phi^-1(0.975).
constexpr double kZ95 = 1.959963984540054;

// Wilson score interval for a binomial proportion with `successes` out of `trials`:
//   center = (p + z^2 / 2n) / (1 + z^2 / n),
//   half   = z / (1 + z^2 / n) * sqrt(p (1 - p) / n + z^2 / 4n^2),  p = k / n.
// Exact edges: lo = 0 when k = 0 and hi = 1 when k = n. With no trials the proportion is
// unknown and the interval is [0, 1]. Requires 0 <= successes <= trials and z > 0.
Interval wilson_interval(int64_t successes, int64_t trials, double z = kZ95);

// Arithmetic mean. Requires a non-empty sample.
double sample_mean(const std::vector<double>& values);

// Standard error of the mean, s / sqrt(n) with the n - 1 sample standard deviation.
// 0 for a single value. Requires a non-empty sample.
double standard_error(const std::vector<double>& values);

// The q-quantile (0 <= q <= 1) of non-empty sorted data, by linear interpolation between
// order statistics (R's type 7).
double sorted_quantile(const std::vector<double>& sorted, double q);

// An index drawn uniformly from [0, n) (n >= 1) by rejection, without modulo bias; one or
// (rarely) more rng() draws. Reproducible across standard libraries.
uint64_t uniform_index(std::mt19937_64& rng, uint64_t n);

// Percentile bootstrap confidence interval of the mean: `resamples` resamples of size n with
// replacement, drawn from std::mt19937_64(seed); the interval is the (1 - confidence) / 2 and
// (1 + confidence) / 2 quantiles (linear interpolation between order statistics) of the
// resampled means. The same seed and data give the same interval. A single value gives
// [value, value]. Requires a non-empty sample, resamples >= 1, 0 < confidence < 1.
Interval bootstrap_mean_interval(const std::vector<double>& values, uint64_t seed,
                                 int resamples = 2000, double confidence = 0.95);

}  // namespace uavarena

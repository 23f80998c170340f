#include "core/stats.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace uavarena {
namespace {

void check_sample(const std::vector<double>& values, const char* what) {
  if (values.empty()) throw std::invalid_argument(std::string(what) + ": empty sample");
  for (double v : values)
    if (!std::isfinite(v))
      throw std::invalid_argument(std::string(what) + ": sample has a non-finite value");
}

}  // namespace

double sorted_quantile(const std::vector<double>& sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(pos));
  const size_t above = std::min(below + 1, sorted.size() - 1);
  const double frac = pos - static_cast<double>(below);
  return sorted[below] + frac * (sorted[above] - sorted[below]);
}

Interval wilson_interval(int64_t successes, int64_t trials, double z) {
  if (trials < 0 || successes < 0 || successes > trials)
    throw std::invalid_argument("wilson_interval: need 0 <= successes <= trials, got " +
                                std::to_string(successes) + " of " + std::to_string(trials));
  if (!(z > 0.0) || !std::isfinite(z))
    throw std::invalid_argument("wilson_interval: z must be positive and finite");
  if (trials == 0) return {0.0, 1.0};
  const double n = static_cast<double>(trials);
  const double p = static_cast<double>(successes) / n;
  const double z2 = z * z;
  const double denom = 1.0 + z2 / n;
  const double center = (p + z2 / (2.0 * n)) / denom;
  const double half = z / denom * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n));
  Interval out{std::max(0.0, center - half), std::min(1.0, center + half)};
  if (successes == 0) out.lo = 0.0;
  if (successes == trials) out.hi = 1.0;
  return out;
}

double sample_mean(const std::vector<double>& values) {
  check_sample(values, "sample_mean");
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

double standard_error(const std::vector<double>& values) {
  check_sample(values, "standard_error");
  const size_t n = values.size();
  if (n < 2) return 0.0;
  const double m = sample_mean(values);
  double ss = 0.0;
  for (double v : values) ss += (v - m) * (v - m);
  return std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n));
}

uint64_t uniform_index(std::mt19937_64& rng, uint64_t n) {
  if (n == 0) throw std::invalid_argument("uniform_index: n must be at least 1");
  // Reject the lowest 2^64 mod n values so that the rest split evenly into n classes.
  const uint64_t threshold = (0 - n) % n;
  uint64_t r;
  do {
    r = rng();
  } while (r < threshold);
  return r % n;
}

Interval bootstrap_mean_interval(const std::vector<double>& values, uint64_t seed, int resamples,
                                 double confidence) {
  check_sample(values, "bootstrap_mean_interval");
  if (resamples < 1)
    throw std::invalid_argument("bootstrap_mean_interval: resamples must be at least 1");
  if (!(confidence > 0.0 && confidence < 1.0))
    throw std::invalid_argument("bootstrap_mean_interval: confidence must be in (0, 1)");
  const size_t n = values.size();
  if (n == 1) return {values[0], values[0]};
  std::mt19937_64 rng(seed);
  std::vector<double> means(static_cast<size_t>(resamples));
  for (double& m : means) {
    double sum = 0.0;
    for (size_t k = 0; k < n; ++k) sum += values[uniform_index(rng, n)];
    m = sum / static_cast<double>(n);
  }
  std::sort(means.begin(), means.end());
  const double alpha = 1.0 - confidence;
  return {sorted_quantile(means, alpha / 2.0), sorted_quantile(means, 1.0 - alpha / 2.0)};
}

}  // namespace uavarena

#include "core/stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace uavarena {
namespace {

TEST(StatsWilson, KnownValues) {
  Interval a = wilson_interval(5, 10);
  EXPECT_NEAR(a.lo, 0.2366, 5e-5);
  EXPECT_NEAR(a.hi, 0.7634, 5e-5);
  EXPECT_NEAR(a.lo, 0.2365930905, 1e-9);
  EXPECT_NEAR(a.hi, 0.7634069095, 1e-9);
  // Newcombe (1998), Stat. Med. 17:857, example 81/263: 0.2553 to 0.3662.
  Interval b = wilson_interval(81, 263);
  EXPECT_NEAR(b.lo, 0.2553, 5e-5);
  EXPECT_NEAR(b.hi, 0.3662, 5e-5);
  Interval c = wilson_interval(1, 20);
  EXPECT_NEAR(c.lo, 0.0088814488, 1e-9);
  EXPECT_NEAR(c.hi, 0.2361311934, 1e-9);
}

TEST(StatsWilson, EdgeCases) {
  // k = 0: lo is exactly 0, hi = z^2 / (n + z^2).
  Interval none = wilson_interval(0, 10);
  EXPECT_EQ(none.lo, 0.0);
  EXPECT_NEAR(none.hi, kZ95 * kZ95 / (10 + kZ95 * kZ95), 1e-12);
  EXPECT_NEAR(none.hi, 0.2775327999, 1e-9);
  // k = n: the mirror image, hi exactly 1.
  Interval all = wilson_interval(10, 10);
  EXPECT_EQ(all.hi, 1.0);
  EXPECT_NEAR(all.lo, 1.0 - none.hi, 1e-12);
  Interval one = wilson_interval(1, 1);
  EXPECT_EQ(one.hi, 1.0);
  EXPECT_NEAR(one.lo, 0.2065493144, 1e-9);
  // No trials: nothing is known.
  Interval empty = wilson_interval(0, 0);
  EXPECT_EQ(empty.lo, 0.0);
  EXPECT_EQ(empty.hi, 1.0);
  // Large n: stays inside [0, 1] and shrinks around p.
  Interval big = wilson_interval(500000, 1000000);
  EXPECT_NEAR(big.lo, 0.5 - kZ95 * 0.0005, 1e-6);
  EXPECT_NEAR(big.hi, 0.5 + kZ95 * 0.0005, 1e-6);
  EXPECT_THROW(wilson_interval(11, 10), std::invalid_argument);
  EXPECT_THROW(wilson_interval(-1, 10), std::invalid_argument);
  EXPECT_THROW(wilson_interval(1, 10, 0.0), std::invalid_argument);
}

TEST(StatsWilson, WiderZWiderInterval) {
  Interval z95 = wilson_interval(30, 100);
  Interval z99 = wilson_interval(30, 100, 2.5758293035489);
  EXPECT_LT(z99.lo, z95.lo);
  EXPECT_GT(z99.hi, z95.hi);
}

TEST(StatsMean, MeanAndStandardError) {
  const std::vector<double> v = {2, 4, 4, 4, 5, 5, 7, 9};
  EXPECT_DOUBLE_EQ(sample_mean(v), 5.0);
  // Sample variance 32 / 7; standard error sqrt(32 / 7 / 8).
  EXPECT_NEAR(standard_error(v), std::sqrt(32.0 / 7.0 / 8.0), 1e-12);
  EXPECT_EQ(standard_error({3.0}), 0.0);
  EXPECT_THROW(sample_mean({}), std::invalid_argument);
  EXPECT_THROW(standard_error({}), std::invalid_argument);
  EXPECT_THROW(sample_mean({1.0, NAN}), std::invalid_argument);
}

TEST(StatsUniformIndex, InRangeAndRoughlyUniform) {
  std::mt19937_64 rng(5);
  std::vector<int> counts(7, 0);
  for (int k = 0; k < 70000; ++k) {
    uint64_t i = uniform_index(rng, 7);
    ASSERT_LT(i, 7u);
    ++counts[i];
  }
  for (int c : counts) EXPECT_NEAR(c, 10000, 500);
  EXPECT_EQ(uniform_index(rng, 1), 0u);
  EXPECT_THROW(uniform_index(rng, 0), std::invalid_argument);
  // Fixed by the standard's mt19937_64: the first draw for n = 10 from the default seed.
  std::mt19937_64 fixed(5489u);
  EXPECT_EQ(uniform_index(fixed, 10), 14514284786278117030ull % 10);
}

std::vector<double> noisy_sample(uint64_t seed, int n) {
  std::mt19937_64 rng(seed);
  std::vector<double> v(static_cast<size_t>(n));
  for (double& x : v) x = static_cast<double>(rng() >> 11) * 0x1.0p-53 * 10.0;
  return v;
}

TEST(StatsBootstrap, DeterministicUnderSeed) {
  const std::vector<double> v = noisy_sample(3, 50);
  Interval a = bootstrap_mean_interval(v, 11);
  Interval b = bootstrap_mean_interval(v, 11);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  // Pinned: mt19937_64 and the index draw are fully specified, so any platform gives this.
  EXPECT_DOUBLE_EQ(a.lo, 4.3769838020728891);
  EXPECT_DOUBLE_EQ(a.hi, 5.8712560198979569);
  Interval c = bootstrap_mean_interval(v, 12);
  EXPECT_TRUE(a.lo != c.lo || a.hi != c.hi);
  // Different seeds agree roughly.
  EXPECT_NEAR(a.lo, c.lo, 0.3);
  EXPECT_NEAR(a.hi, c.hi, 0.3);
}

TEST(StatsBootstrap, CoversTheMeanWithSensibleWidth) {
  const std::vector<double> v = noisy_sample(8, 200);
  const double m = sample_mean(v);
  const double se = standard_error(v);
  Interval ci = bootstrap_mean_interval(v, 1, 2000);
  EXPECT_LT(ci.lo, m);
  EXPECT_GT(ci.hi, m);
  // For a near-normal mean the percentile interval is close to mean +- 1.96 se.
  EXPECT_NEAR(ci.hi - ci.lo, 2.0 * kZ95 * se, 0.15 * 2.0 * kZ95 * se);
  Interval narrow = bootstrap_mean_interval(v, 1, 2000, 0.5);
  EXPECT_GT(narrow.lo, ci.lo);
  EXPECT_LT(narrow.hi, ci.hi);
}

TEST(StatsBootstrap, DegenerateSamples) {
  Interval single = bootstrap_mean_interval({4.5}, 1);
  EXPECT_EQ(single.lo, 4.5);
  EXPECT_EQ(single.hi, 4.5);
  Interval constant = bootstrap_mean_interval({2.0, 2.0, 2.0}, 1);
  EXPECT_DOUBLE_EQ(constant.lo, 2.0);
  EXPECT_DOUBLE_EQ(constant.hi, 2.0);
  Interval one_resample = bootstrap_mean_interval({1.0, 3.0}, 1, 1);
  EXPECT_EQ(one_resample.lo, one_resample.hi);
  EXPECT_THROW(bootstrap_mean_interval({}, 1), std::invalid_argument);
  EXPECT_THROW(bootstrap_mean_interval({1.0, 2.0}, 1, 0), std::invalid_argument);
  EXPECT_THROW(bootstrap_mean_interval({1.0, 2.0}, 1, 100, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace uavarena

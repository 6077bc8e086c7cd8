#include "frameplan/measure/stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace frameplan::measure {
namespace {

TEST(Stats, MedianAndMadOfOddCount) {
  const std::vector<double> v = {5, 1, 3, 2, 100};
  const Summary s = summarize(v);
  EXPECT_EQ(s.count, 5u);
  EXPECT_DOUBLE_EQ(s.median, 3);
  // deviations 2, 2, 0, 1, 97 -> median 2
  EXPECT_DOUBLE_EQ(s.mad, 2);
  EXPECT_DOUBLE_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.max, 100);
}

TEST(Stats, MedianOfEvenCountAverages) {
  const std::vector<double> v = {4, 1, 3, 2};
  EXPECT_DOUBLE_EQ(summarize(v).median, 2.5);
}

TEST(Stats, FewSamplesCannotReachNinetyFivePercent) {
  // n = 5: [min, max] covers the median with probability 1 - 2/32 = 0.9375 < 0.95.
  const std::vector<double> v = {1, 2, 3, 4, 5};
  const Summary s = summarize(v);
  EXPECT_DOUBLE_EQ(s.ci_low, 1);
  EXPECT_DOUBLE_EQ(s.ci_high, 5);
  EXPECT_NEAR(s.coverage, 0.9375, 1e-12);
}

TEST(Stats, SixSamplesReachIt) {
  const std::vector<double> v = {1, 2, 3, 4, 5, 6};
  const Summary s = summarize(v);
  EXPECT_NEAR(s.coverage, 1 - 2.0 / 64, 1e-12);
  EXPECT_GE(s.coverage, 0.95);
}

TEST(Stats, IntervalIndicesMatchTheBinomialTable) {
  // Known distribution-free table: for n = 20 the 95% interval is [x(6), x(15)]
  // (1-based), coverage 0.9586.
  std::vector<double> v;
  for (int i = 1; i <= 20; ++i) v.push_back(i);
  const Summary s = summarize(v);
  EXPECT_DOUBLE_EQ(s.ci_low, 6);
  EXPECT_DOUBLE_EQ(s.ci_high, 15);
  EXPECT_NEAR(s.coverage, 0.9586, 1e-4);
}

TEST(Stats, IntervalCoversTheTrueMedianAtTheStatedRate) {
  // 2000 trials of 30 exponential samples: the interval must contain ln 2 (the true
  // median) in at least 95% of trials, less three standard errors (0.0146).
  std::mt19937_64 rng(42);
  std::exponential_distribution<double> dist(1.0);
  int covered = 0;
  const int trials = 2000;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> v(30);
    for (double& x : v) x = dist(rng);
    const Summary s = summarize(v);
    covered += (s.ci_low <= std::log(2.0) && std::log(2.0) <= s.ci_high) ? 1 : 0;
  }
  EXPECT_GE(covered / static_cast<double>(trials), 0.95 - 0.0146);
}

TEST(Stats, RelativeHalfWidth) {
  Summary s;
  s.median = 10;
  s.ci_low = 9;
  s.ci_high = 11;
  EXPECT_DOUBLE_EQ(s.relative_half_width(), 0.1);
  s.median = 0;
  EXPECT_TRUE(std::isinf(s.relative_half_width()));
}

TEST(Stats, EmptyAndSingle) {
  EXPECT_EQ(summarize(std::vector<double>{}).count, 0u);
  const Summary one = summarize(std::vector<double>{7});
  EXPECT_DOUBLE_EQ(one.median, 7);
  EXPECT_DOUBLE_EQ(one.mad, 0);
  EXPECT_DOUBLE_EQ(one.coverage, 0);
}

TEST(StatsDeathTest, NonFiniteSampleAborts) {
  const std::vector<double> v = {1, NAN};
  EXPECT_DEATH(summarize(v), "non-finite");
}

}  // namespace
}  // namespace frameplan::measure

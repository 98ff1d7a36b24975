// The rank tests of sim/statistics.hpp against textbook values, and the
// tie-corrected null moments against the permutation distribution enumerated
// by brute force (an independent computation: every assignment of the pooled
// values to the samples, counted).
#include "endoswarm/sim/statistics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace endoswarm::sim {
namespace {

// x's ranks among 1..20 (no ties), y the other ranks: U = sum of x's ranks - 55.
std::pair<std::vector<double>, std::vector<double>> by_ranks(const std::vector<int>& x_ranks) {
  std::vector<double> x, y;
  for (int r = 1; r <= 20; ++r)
    (std::find(x_ranks.begin(), x_ranks.end(), r) != x_ranks.end() ? x : y).push_back(r);
  return {x, y};
}

// U (ties half) of x against y, counted pair by pair.
double u_by_pairs(const std::vector<double>& x, const std::vector<double>& y) {
  double u = 0;
  for (const double a : x)
    for (const double b : y) u += a > b ? 1 : a == b ? 0.5 : 0;
  return u;
}

TEST(Statistics, NormalQuantileAndDistributionFunction) {
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-12);
  EXPECT_NEAR(normal_quantile(0.05), -1.6448536269514729, 1e-12);
  EXPECT_NEAR(normal_cdf(1.959963984540054), 0.975, 1e-14);
  EXPECT_DOUBLE_EQ(normal_cdf(0), 0.5);
  EXPECT_THROW(normal_quantile(1.0), std::invalid_argument);
}

TEST(Statistics, MannWhitneyExactSmallSamples) {
  // Three values all above three others: the most extreme of C(6,3) = 20 splits.
  const std::vector<double> x = {4, 5, 6}, y = {1, 2, 3};
  const auto r = mann_whitney(x, y, Alternative::greater);
  EXPECT_TRUE(r.exact);
  EXPECT_DOUBLE_EQ(r.statistic, 9);
  EXPECT_NEAR(r.p, 1.0 / 20, 1e-12);
  EXPECT_NEAR(mann_whitney(x, y, Alternative::two_sided).p, 2.0 / 20, 1e-12);
  EXPECT_NEAR(mann_whitney(x, y, Alternative::less).p, 1.0, 1e-12);
  EXPECT_NEAR(mann_whitney(y, x, Alternative::less).p, 1.0 / 20, 1e-12);
}

TEST(Statistics, MannWhitneyMatchesTheCriticalValueTableForTenAndTen) {
  // The one-tailed 5 % critical value of U for n1 = n2 = 10 is 27 (tables of
  // Mann & Whitney 1947, e.g. Siegel & Castellan table J): P(U <= 27) <= 0.05 < P(U <= 28).
  const auto [x27, y27] = by_ranks({1, 2, 3, 4, 5, 6, 7, 15, 19, 20});
  const auto [x28, y28] = by_ranks({1, 2, 3, 4, 5, 6, 7, 16, 19, 20});
  const auto at27 = mann_whitney(x27, y27, Alternative::less);
  const auto at28 = mann_whitney(x28, y28, Alternative::less);
  EXPECT_DOUBLE_EQ(at27.statistic, 27);
  EXPECT_DOUBLE_EQ(at28.statistic, 28);
  EXPECT_LE(at27.p, 0.05);
  EXPECT_GT(at28.p, 0.05);
  // The two-tailed 5 % critical value is 23.
  const auto [x23, y23] = by_ranks({1, 2, 3, 4, 5, 6, 7, 11, 19, 20});
  const auto [x24, y24] = by_ranks({1, 2, 3, 4, 5, 6, 7, 12, 19, 20});
  EXPECT_LE(mann_whitney(x23, y23, Alternative::two_sided).p, 0.05);
  EXPECT_GT(mann_whitney(x24, y24, Alternative::two_sided).p, 0.05);
}

TEST(Statistics, MannWhitneyExactWithTiesEqualsTheEnumeratedPermutationDistribution) {
  // Rubbish counts tie often; the exact p must count tied splits as they are.
  const std::vector<double> x = {20, 19, 20, 18, 20, 17}, y = {16, 20, 18, 19, 15, 18};
  std::vector<double> pooled = x;
  pooled.insert(pooled.end(), y.begin(), y.end());
  const double observed = u_by_pairs(x, y);
  int at_least = 0, splits = 0;
  double sum = 0, sum_sq = 0;
  for (unsigned mask = 0; mask < (1u << 12); ++mask) {
    if (__builtin_popcount(mask) != 6) continue;
    std::vector<double> a, b;
    for (int i = 0; i < 12; ++i) ((mask >> i) & 1 ? a : b).push_back(pooled[i]);
    const double u = u_by_pairs(a, b);
    ++splits;
    at_least += u >= observed - 1e-9 ? 1 : 0;
    sum += u;
    sum_sq += u * u;
  }
  ASSERT_EQ(splits, 924);
  const auto exact = mann_whitney(x, y, Alternative::greater);
  EXPECT_TRUE(exact.exact);
  EXPECT_DOUBLE_EQ(exact.statistic, observed);
  EXPECT_NEAR(exact.p, double(at_least) / splits, 1e-12);
  // The normal approximation's tie-corrected variance is the permutation variance.
  const double mean = sum / splits, variance = sum_sq / splits - mean * mean;
  const auto approx = mann_whitney(x, y, Alternative::greater, 0);
  EXPECT_FALSE(approx.exact);
  EXPECT_NEAR(approx.z, (observed - mean) / std::sqrt(variance), 1e-9);
}

TEST(Statistics, MannWhitneyNormalApproximationForLargeSamples) {
  // 40 against 40, x shifted up by 0.5 of a unit spread: z from U's moments.
  std::vector<double> x, y;
  for (int i = 0; i < 40; ++i) {
    y.push_back(i);
    x.push_back(i + 20.5);
  }
  const auto r = mann_whitney(x, y, Alternative::greater);
  EXPECT_FALSE(r.exact);
  EXPECT_DOUBLE_EQ(r.statistic, u_by_pairs(x, y));
  const double sd = std::sqrt(40.0 * 40 * 81 / 12);
  EXPECT_NEAR(r.z, (r.statistic - 800) / sd, 1e-12);
  EXPECT_NEAR(r.p, 1 - normal_cdf((r.statistic - 800 - 0.5) / sd), 1e-12);
  // No spread at all: nothing to test.
  const std::vector<double> same(5, 3.0);
  EXPECT_NEAR(mann_whitney(same, same, Alternative::greater).p, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(mann_whitney({}, same, Alternative::greater).p, 1.0);
}

TEST(Statistics, HodgesLehmannShiftAndItsInterval) {
  // Differences x - y: -1 0 1 1 2 3 3 4 5, median 2.
  const std::vector<double> x = {2, 4, 6}, y = {1, 2, 3};
  EXPECT_DOUBLE_EQ(hodges_lehmann(x, y).estimate, 2);
  // A pure shift of 3 is estimated as 3, and the interval holds it.
  std::vector<double> a, b;
  for (int i = 0; i < 10; ++i) {
    b.push_back(i * 1.7);
    a.push_back(i * 1.7 + 3);
  }
  const auto s = hodges_lehmann(a, b);
  EXPECT_DOUBLE_EQ(s.estimate, 3);
  EXPECT_LT(s.interval.lower, 3);
  EXPECT_GT(s.interval.upper, 3);
  // m = n = 10 at 95 %: C = round(50 - 1.96 * sqrt(100 * 21 / 12)) = 24, so the
  // interval is the 24th smallest and the 24th largest of the 100 differences.
  std::vector<double> d;
  for (const double p : a)
    for (const double q : b) d.push_back(p - q);
  std::sort(d.begin(), d.end());
  EXPECT_DOUBLE_EQ(s.interval.lower, d[23]);
  EXPECT_DOUBLE_EQ(s.interval.upper, d[76]);
  EXPECT_THROW(hodges_lehmann({}, b), std::invalid_argument);
}

TEST(Statistics, JonckheereTerpstraStatisticByHand) {
  // Pairs (g0,g1): 3>1, 3>2 -> 2; (g0,g2): 2>1, 2=2, 4>1, 4>2 -> 3.5; (g1,g2): 4>3 -> 1.
  const std::vector<std::vector<double>> groups = {{1, 2}, {3}, {2, 4}};
  EXPECT_DOUBLE_EQ(jonckheere_terpstra(groups, Alternative::greater).statistic, 6.5);
}

TEST(Statistics, JonckheereTerpstraVarianceWithTiesEqualsThePermutationVariance) {
  // Three groups of three with ties; every one of 9!/(3!3!3!) = 1680
  // assignments of the pooled values to the groups, enumerated.
  const std::vector<std::vector<double>> groups = {{1, 2, 2}, {2, 3, 5}, {3, 5, 5}};
  std::vector<double> pooled;
  for (const auto& g : groups) pooled.insert(pooled.end(), g.begin(), g.end());
  std::vector<int> label = {0, 0, 0, 1, 1, 1, 2, 2, 2};
  double sum = 0, sum_sq = 0;
  int assignments = 0;
  const auto j_of = [](const std::vector<std::vector<double>>& g) {
    double j = 0;
    for (std::size_t a = 0; a < g.size(); ++a)
      for (std::size_t b = a + 1; b < g.size(); ++b)
        for (const double lo : g[a])
          for (const double hi : g[b]) j += hi > lo ? 1 : hi == lo ? 0.5 : 0;
    return j;
  };
  do {
    std::vector<std::vector<double>> g(3);
    for (std::size_t i = 0; i < pooled.size(); ++i) g[label[i]].push_back(pooled[i]);
    const double j = j_of(g);
    sum += j;
    sum_sq += j * j;
    ++assignments;
  } while (std::next_permutation(label.begin(), label.end()));
  ASSERT_EQ(assignments, 1680);
  const double mean = sum / assignments, variance = sum_sq / assignments - mean * mean;
  const auto r = jonckheere_terpstra(groups, Alternative::greater);
  EXPECT_NEAR(mean, (81.0 - 27) / 4, 1e-9);
  EXPECT_NEAR(r.z, (r.statistic - mean) / std::sqrt(variance), 1e-9);
  EXPECT_NEAR(r.p, 1 - normal_cdf(r.z), 1e-12);
  EXPECT_NEAR(jonckheere_terpstra(groups, Alternative::less).p, normal_cdf(r.z), 1e-12);
}

TEST(Statistics, JonckheereTerpstraFindsARiseAndNoRiseInNoise) {
  std::vector<std::vector<double>> rising, flat;
  for (int g = 0; g < 5; ++g) {
    rising.push_back({});
    flat.push_back({});
    for (int i = 0; i < 10; ++i) {
      rising.back().push_back(g * 2 + (i % 4));
      flat.back().push_back((i * 7 + g * 3) % 10);
    }
  }
  EXPECT_LT(jonckheere_terpstra(rising, Alternative::greater).p, 1e-6);
  EXPECT_GT(jonckheere_terpstra(rising, Alternative::less).p, 0.99);
  EXPECT_GT(jonckheere_terpstra(flat, Alternative::greater).p, 0.05);
  EXPECT_DOUBLE_EQ(
      jonckheere_terpstra(std::vector<std::vector<double>>{{1, 2}}, Alternative::greater).p, 1.0);
}

TEST(Statistics, SpearmanByTheTextbookFormula) {
  // No ties: rho = 1 - 6 sum d^2 / (n (n^2 - 1)) = 1 - 6 * 4 / 120 = 0.8.
  const std::vector<double> x = {1, 2, 3, 4, 5}, y = {2, 1, 4, 3, 5};
  EXPECT_NEAR(spearman(x, y), 0.8, 1e-12);
  const std::vector<double> down = {50, 40, 30, 20, 10};
  EXPECT_NEAR(spearman(x, down), -1.0, 1e-12);
  EXPECT_DOUBLE_EQ(spearman(x, std::vector<double>(5, 1.0)), 0.0);
  EXPECT_THROW(spearman(x, std::span<const double>(down).first(2)), std::invalid_argument);
}

TEST(Statistics, FisherExactOnTheLadyTastingTea) {
  // Fisher (1935): 3 of 4 cups right. Table probabilities 1, 16, 36, 16, 1 over 70.
  EXPECT_NEAR(fisher_exact(3, 4, 1, 4, Alternative::greater), 17.0 / 70, 1e-12);
  EXPECT_NEAR(fisher_exact(3, 4, 1, 4, Alternative::two_sided), 34.0 / 70, 1e-12);
  EXPECT_NEAR(fisher_exact(3, 4, 1, 4, Alternative::less), 69.0 / 70, 1e-12);
  EXPECT_NEAR(fisher_exact(0, 10, 0, 10, Alternative::greater), 1.0, 1e-12);
  EXPECT_THROW(fisher_exact(5, 4, 1, 4, Alternative::greater), std::invalid_argument);
}

TEST(Statistics, DrawsAreDeterministicUniformIndices) {
  Draws a(7), b(7), c(8);
  std::vector<int> histogram(10, 0);
  bool differs = false;
  for (int i = 0; i < 100000; ++i) {
    const auto k = a.index(10);
    ASSERT_EQ(k, b.index(10));
    differs = differs || k != c.index(10);
    ++histogram[k];
  }
  EXPECT_TRUE(differs);
  for (const int h : histogram) EXPECT_NEAR(h, 10000, 400);  // about 4 standard deviations
  std::vector<double> out;
  Draws d(1);
  resample(std::vector<double>{1, 2, 3}, d, out);
  EXPECT_EQ(out.size(), 3u);
  const auto interval = percentile_interval({5, 1, 4, 2, 3}, 0.5);
  EXPECT_DOUBLE_EQ(interval.lower, 2);
  EXPECT_DOUBLE_EQ(interval.upper, 4);
}

}  // namespace
}  // namespace endoswarm::sim

// Rank tests, effect sizes and bootstrap draws for judging the paper's claims
// (issue 20): Mann–Whitney U, the Hodges–Lehmann shift with its
// distribution-free interval, Jonckheere–Terpstra, Spearman's rho, Fisher's
// exact test, and a deterministic stratified bootstrap. Plain functions of
// plain samples, each tested against textbook values (tests/sim/statistics_test.cpp).
// References: Hollander, Wolfe & Chicken, "Nonparametric Statistical Methods"
// (3rd ed., 2014), sections 4.1–4.3 and 6.2; Agresti, "Categorical Data
// Analysis" (3rd ed.), 3.5.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace endoswarm::sim {

/// The direction a one-sided test looks in. For two samples x, y: `greater`
/// means x tends to be larger than y. For ordered groups: `greater` means the
/// values rise from the first group to the last.
enum class Alternative { greater, less, two_sided };

struct TestResult {
  /// The test's statistic (U, J, ...), ties counted half.
  double statistic = 0;
  /// Its standardised value under the null hypothesis (0 for an exact test
  /// whose sample has no spread).
  double z = 0;
  /// The p-value for the alternative asked for.
  double p = 1;
  /// True when p comes from the exact permutation distribution, false for the
  /// normal approximation (with tie correction and continuity correction).
  bool exact = false;
};

/// Standard normal distribution function and its inverse (0 < p < 1).
double normal_cdf(double z);
double normal_quantile(double p);

/// Mann–Whitney U (Wilcoxon rank-sum) of x against y: U counts the pairs with
/// x_i > y_j, ties as 1/2. Exact (the permutation distribution of the midrank
/// sum, ties included) when both samples are non-empty and together hold at
/// most `exact_limit` values; the normal approximation beyond. An empty sample
/// gives p = 1.
TestResult mann_whitney(std::span<const double> x, std::span<const double> y,
                        Alternative alternative, std::size_t exact_limit = 60);

struct Interval {
  double lower = 0, upper = 0;
};

struct Shift {
  /// Median of all differences x_i - y_j.
  double estimate = 0;
  /// The distribution-free confidence interval at `confidence` (Hollander &
  /// Wolfe 4.3: order statistics of the differences, indices from the normal
  /// approximation of U's distribution).
  Interval interval;
};

/// Hodges–Lehmann estimate of the shift of x relative to y; both non-empty.
Shift hodges_lehmann(std::span<const double> x, std::span<const double> y,
                     double confidence = 0.95);

/// Jonckheere–Terpstra test of ordered groups (at least two non-empty):
/// J = sum over i < j of U(group j against group i). Normal approximation with
/// the variance corrected for ties (Hollander & Wolfe 6.2, eq. 6.19).
TestResult jonckheere_terpstra(std::span<const std::vector<double>> groups,
                               Alternative alternative);

/// Spearman's rank correlation (Pearson's r of the midranks); 0 when either
/// sample has no spread. x and y have the same size, at least 2.
double spearman(std::span<const double> x, std::span<const double> y);

/// Fisher's exact test of a 2x2 table: `a` of `n_a` against `b` of `n_b`.
/// `greater` asks whether the first proportion is larger; the p-value sums the
/// hypergeometric probabilities of tables at least as extreme.
double fisher_exact(int a, int n_a, int b, int n_b, Alternative alternative);

/// A deterministic source of draws for bootstraps: SplitMix64 steps, the same
/// picks on every platform and standard library.
class Draws {
 public:
  explicit Draws(std::uint64_t seed);
  /// A uniform index in [0, n), n > 0.
  std::size_t index(std::size_t n);

 private:
  std::uint64_t state_;
};

/// One bootstrap resample of `sample` (n draws with replacement) into `out`.
void resample(std::span<const double> sample, Draws& draws, std::vector<double>& out);

/// Type-7 quantile of a sorted, non-empty sample (as sim::box_stats).
double sorted_quantile(std::span<const double> sorted, double p);

/// The percentile interval of `values` (any order, non-empty) at `confidence`.
Interval percentile_interval(std::vector<double> values, double confidence = 0.95);

}  // namespace endoswarm::sim

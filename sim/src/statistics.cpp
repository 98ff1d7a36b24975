// The rank tests of statistics.hpp. Ranks are midranks (ties share the mean
// of the ranks they span); the exact Mann–Whitney distribution is counted over
// doubled midranks, which are integers, so ties need no approximation there.
#include "endoswarm/sim/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "endoswarm/sim/seeds.hpp"

namespace endoswarm::sim {
namespace {

// Midranks of `values` (1-based) and the sizes of its tie groups.
struct Ranked {
  std::vector<double> ranks;
  std::vector<std::size_t> ties;
};

Ranked midranks(std::span<const double> values) {
  const std::size_t n = values.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  Ranked out;
  out.ranks.assign(n, 0.0);
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i + 1;
    while (j < n && values[order[j]] == values[order[i]]) ++j;
    const double rank = 0.5 * static_cast<double>(i + 1 + j);  // mean of i+1 .. j
    for (std::size_t k = i; k < j; ++k) out.ranks[order[k]] = rank;
    out.ties.push_back(j - i);
    i = j;
  }
  return out;
}

// Sum over tie groups of f(t).
template <class F>
double tie_sum(const std::vector<std::size_t>& ties, F f) {
  double sum = 0;
  for (const auto t : ties) sum += f(static_cast<double>(t));
  return sum;
}

double upper_tail(double z) {
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

// The normal approximation's p-value of `statistic` with null `mean` and
// standard deviation `sd`; `continuity` is the correction toward the mean.
TestResult normal_test(double statistic, double mean, double sd, double continuity,
                       Alternative alternative) {
  TestResult r;
  r.statistic = statistic;
  if (!(sd > 0)) return r;  // no spread: nothing to test, p = 1
  const double d = statistic - mean;
  r.z = d / sd;
  switch (alternative) {
    case Alternative::greater:
      r.p = upper_tail((d - continuity) / sd);
      break;
    case Alternative::less:
      r.p = upper_tail((-d - continuity) / sd);
      break;
    case Alternative::two_sided:
      r.p = std::min(1.0, 2 * upper_tail((std::abs(d) - continuity) / sd));
      break;
  }
  r.p = std::clamp(r.p, 0.0, 1.0);
  return r;
}

// log C(n, k).
double log_choose(double n, double k) {
  return std::lgamma(n + 1) - std::lgamma(k + 1) - std::lgamma(n - k + 1);
}

}  // namespace

double normal_cdf(double z) {
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

double normal_quantile(double p) {
  if (!(p > 0 && p < 1)) throw std::invalid_argument("normal_quantile: p must be in (0, 1)");
  // Bisection on the distribution function: slow by the standards of a
  // rational approximation, but exact to the last bits and called a handful of
  // times per report.
  double lo = -40, hi = 40;
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    (normal_cdf(mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TestResult mann_whitney(std::span<const double> x, std::span<const double> y,
                        Alternative alternative, std::size_t exact_limit) {
  TestResult r;
  const std::size_t m = x.size(), n = y.size(), total = m + n;
  if (m == 0 || n == 0) return r;
  std::vector<double> both(x.begin(), x.end());
  both.insert(both.end(), y.begin(), y.end());
  const auto ranked = midranks(both);
  double rank_sum = 0;
  for (std::size_t i = 0; i < m; ++i) rank_sum += ranked.ranks[i];
  const double md = static_cast<double>(m), nd = static_cast<double>(n),
               N = static_cast<double>(total);
  const double u = rank_sum - md * (md + 1) / 2;
  const double mean = md * nd / 2;
  const double variance =
      md * nd / 12 *
      ((N + 1) - tie_sum(ranked.ties, [](double t) { return t * t * t - t; }) / (N * (N - 1)));
  if (total > exact_limit)
    return normal_test(u, mean, std::sqrt(std::max(0.0, variance)), 0.5, alternative);

  // Exact: the distribution of the doubled rank sum of m values drawn from the
  // pooled doubled midranks without replacement (every subset equally likely).
  std::vector<int> doubled(total);
  int max_sum = 0;
  for (std::size_t i = 0; i < total; ++i) {
    doubled[i] = static_cast<int>(std::lround(2 * ranked.ranks[i]));
    max_sum += doubled[i];
  }
  std::vector<std::vector<double>> count(m + 1, std::vector<double>(max_sum + 1, 0.0));
  count[0][0] = 1;
  for (std::size_t item = 0; item < total; ++item)
    for (std::size_t k = std::min(m, item + 1); k >= 1; --k)
      for (int s = max_sum; s >= doubled[item]; --s) count[k][s] += count[k - 1][s - doubled[item]];
  const double subsets = std::exp(log_choose(N, md));
  const int observed = static_cast<int>(std::lround(2 * rank_sum));
  double at_least = 0, at_most = 0;
  for (int s = 0; s <= max_sum; ++s) {
    if (s >= observed) at_least += count[m][s];
    if (s <= observed) at_most += count[m][s];
  }
  at_least /= subsets;
  at_most /= subsets;
  r.statistic = u;
  r.exact = true;
  r.z = variance > 0 ? (u - mean) / std::sqrt(variance) : 0;
  switch (alternative) {
    case Alternative::greater:
      r.p = at_least;
      break;
    case Alternative::less:
      r.p = at_most;
      break;
    case Alternative::two_sided:
      r.p = 2 * std::min(at_least, at_most);
      break;
  }
  r.p = std::clamp(r.p, 0.0, 1.0);
  return r;
}

Shift hodges_lehmann(std::span<const double> x, std::span<const double> y, double confidence) {
  if (x.empty() || y.empty()) throw std::invalid_argument("hodges_lehmann: an empty sample");
  if (!(confidence > 0 && confidence < 1))
    throw std::invalid_argument("hodges_lehmann: confidence must be in (0, 1)");
  std::vector<double> d;
  d.reserve(x.size() * y.size());
  for (const double a : x)
    for (const double b : y) d.push_back(a - b);
  std::sort(d.begin(), d.end());
  Shift s;
  s.estimate = sorted_quantile(d, 0.5);
  const double mn = static_cast<double>(d.size());
  const double N = static_cast<double>(x.size() + y.size());
  const double z = normal_quantile(0.5 + confidence / 2);
  const double c = std::floor(mn / 2 - z * std::sqrt(mn * (N + 1) / 12) + 0.5);
  const auto lower = static_cast<std::size_t>(std::max(1.0, c));  // 1-based order statistic
  const std::size_t upper = d.size() + 1 - std::min(lower, d.size());
  s.interval = {d[std::min(lower, d.size()) - 1], d[upper - 1]};
  return s;
}

TestResult jonckheere_terpstra(std::span<const std::vector<double>> groups,
                               Alternative alternative) {
  std::vector<double> all;
  double sum_n2 = 0, sum_n_a = 0, sum_n_b = 0, sum_n_c = 0;
  std::size_t non_empty = 0;
  for (const auto& g : groups) {
    all.insert(all.end(), g.begin(), g.end());
    const double n = static_cast<double>(g.size());
    sum_n2 += n * n;
    sum_n_a += n * (n - 1) * (2 * n + 5);
    sum_n_b += n * (n - 1) * (n - 2);
    sum_n_c += n * (n - 1);
    non_empty += g.empty() ? 0 : 1;
  }
  if (non_empty < 2) return {};
  double j = 0;
  for (std::size_t a = 0; a < groups.size(); ++a)
    for (std::size_t b = a + 1; b < groups.size(); ++b)
      for (const double lo : groups[a])
        for (const double hi : groups[b]) j += hi > lo ? 1.0 : hi == lo ? 0.5 : 0.0;
  const auto ties = midranks(all).ties;
  const double N = static_cast<double>(all.size());
  const double t_a = tie_sum(ties, [](double t) { return t * (t - 1) * (2 * t + 5); });
  const double t_b = tie_sum(ties, [](double t) { return t * (t - 1) * (t - 2); });
  const double t_c = tie_sum(ties, [](double t) { return t * (t - 1); });
  const double mean = (N * N - sum_n2) / 4;
  double variance = (N * (N - 1) * (2 * N + 5) - sum_n_a - t_a) / 72;
  if (N > 2) variance += sum_n_b * t_b / (36 * N * (N - 1) * (N - 2));
  variance += sum_n_c * t_c / (8 * N * (N - 1));
  return normal_test(j, mean, std::sqrt(std::max(0.0, variance)), 0.0, alternative);
}

double spearman(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size() || x.size() < 2)
    throw std::invalid_argument("spearman: two samples of the same size, at least 2");
  const auto rx = midranks(x).ranks, ry = midranks(y).ranks;
  const double n = static_cast<double>(x.size());
  const double mean = (n + 1) / 2;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < rx.size(); ++i) {
    sxy += (rx[i] - mean) * (ry[i] - mean);
    sxx += (rx[i] - mean) * (rx[i] - mean);
    syy += (ry[i] - mean) * (ry[i] - mean);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
}

double fisher_exact(int a, int n_a, int b, int n_b, Alternative alternative) {
  if (n_a < 0 || n_b < 0 || a < 0 || b < 0 || a > n_a || b > n_b)
    throw std::invalid_argument("fisher_exact: counts must be 0 <= a <= n_a, 0 <= b <= n_b");
  const int successes = a + b, total = n_a + n_b;
  const int lo = std::max(0, successes - n_b), hi = std::min(successes, n_a);
  const auto probability = [&](int k) {
    return std::exp(log_choose(successes, k) + log_choose(total - successes, n_a - k) -
                    log_choose(total, n_a));
  };
  double p = 0;
  const double observed = probability(a);
  for (int k = lo; k <= hi; ++k) {
    const double pk = probability(k);
    switch (alternative) {
      case Alternative::greater:
        p += k >= a ? pk : 0;
        break;
      case Alternative::less:
        p += k <= a ? pk : 0;
        break;
      case Alternative::two_sided:
        p += pk <= observed * (1 + 1e-7) ? pk : 0;
        break;
    }
  }
  return std::clamp(p, 0.0, 1.0);
}

Draws::Draws(std::uint64_t seed) : state_(mix_seed(seed)) {}

std::size_t Draws::index(std::size_t n) {
  state_ += 0x9e3779b97f4a7c15ULL;
  const std::uint64_t x = mix_seed(state_);
  // The bias of a remainder is at most n / 2^64: nothing a bootstrap can see.
  return static_cast<std::size_t>(x % n);
}

void resample(std::span<const double> sample, Draws& draws, std::vector<double>& out) {
  out.resize(sample.size());
  for (auto& v : out) v = sample[draws.index(sample.size())];
}

double sorted_quantile(std::span<const double> sorted, double p) {
  const double h = static_cast<double>(sorted.size() - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

Interval percentile_interval(std::vector<double> values, double confidence) {
  if (values.empty()) throw std::invalid_argument("percentile_interval: no values");
  std::sort(values.begin(), values.end());
  const double tail = (1 - confidence) / 2;
  return {sorted_quantile(values, tail), sorted_quantile(values, 1 - tail)};
}

}  // namespace endoswarm::sim

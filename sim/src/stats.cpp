// Boxplot statistics. Quartiles use R's default quantile method (Hyndman & Fan
// type 7): with the sample sorted as x[0..n-1], the p-quantile is the linear
// interpolation at position h = (n - 1) p, i.e. x[floor h] + (h - floor h) *
// (x[floor h + 1] - x[floor h]). Outliers are Tukey's: beyond 1.5 IQR from the
// quartiles. An empty sample gives n = 0 and zeros.
#include "endoswarm/sim/stats.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace endoswarm::sim {
namespace {

double quantile_type7(const std::vector<double>& sorted, double p) {
  const double h = static_cast<double>(sorted.size() - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

}  // namespace

BoxStats box_stats(std::span<const double> values) {
  BoxStats s;
  s.n = values.size();
  if (values.empty()) return s;
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  s.min = sorted.front();
  s.max = sorted.back();
  s.q1 = quantile_type7(sorted, 0.25);
  s.median = quantile_type7(sorted, 0.5);
  s.q3 = quantile_type7(sorted, 0.75);
  const double fence = 1.5 * (s.q3 - s.q1);
  for (const double v : sorted)
    if (v < s.q1 - fence || v > s.q3 + fence) s.outliers.push_back(v);
  return s;
}

nlohmann::json to_json(const BoxStats& s) {
  return {{"n", s.n},     {"min", s.min},          {"q1", s.q1}, {"median", s.median}, {"q3", s.q3},
          {"max", s.max}, {"outliers", s.outliers}};
}

}  // namespace endoswarm::sim

// Boxplot statistics. Quartiles use R's default quantile method (Hyndman & Fan
// type 7): with the sample sorted as x[0..n-1], the p-quantile is the linear
// interpolation at position h = (n - 1) p, i.e. x[floor h] + (h - floor h) *
// (x[floor h + 1] - x[floor h]). Outliers are Tukey's: beyond 1.5 IQR from the
// quartiles. An empty sample gives n = 0 and zeros.
#include "endoswarm/sim/stats.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "endoswarm/sim/statistics.hpp"

namespace endoswarm::sim {

BoxStats box_stats(std::span<const double> values) {
  BoxStats s;
  s.n = values.size();
  if (values.empty()) return s;
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  s.min = sorted.front();
  s.max = sorted.back();
  s.q1 = sorted_quantile(sorted, 0.25);
  s.median = sorted_quantile(sorted, 0.5);
  s.q3 = sorted_quantile(sorted, 0.75);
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

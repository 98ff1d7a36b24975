// Boxplot statistics of a sample, as the paper's figures 4 and 5 show them.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <span>
#include <vector>

namespace endoswarm::sim {

struct BoxStats {
  std::size_t n = 0;
  double min = 0, q1 = 0, median = 0, q3 = 0, max = 0;
  /// Values more than 1.5 IQR beyond the quartiles (Tukey). min and max are the
  /// sample's extremes.
  std::vector<double> outliers;
};

/// Statistics of `values` (any order). Quartile method documented in stats.cpp.
BoxStats box_stats(std::span<const double> values);

nlohmann::json to_json(const BoxStats& stats);

}  // namespace endoswarm::sim

// Boxplot statistics: R's type-7 quartiles and Tukey outliers, checked with numbers.
#include "endoswarm/sim/stats.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <vector>

namespace endoswarm::sim {
namespace {

TEST(BoxStats, Type7QuartilesOfOneToTen) {
  const std::vector<double> v{10, 1, 9, 2, 8, 3, 7, 4, 6, 5};
  const auto s = box_stats(v);
  EXPECT_EQ(s.n, 10u);
  EXPECT_DOUBLE_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.q1, 3.25);  // R: quantile(1:10, 0.25) = 3.25
  EXPECT_DOUBLE_EQ(s.median, 5.5);
  EXPECT_DOUBLE_EQ(s.q3, 7.75);
  EXPECT_DOUBLE_EQ(s.max, 10);
  EXPECT_TRUE(s.outliers.empty());
}

TEST(BoxStats, TukeyOutliersBeyondOneAndAHalfIqr) {
  // Sorted: 6 15 16 17 17 18 18 19 20 30; q1 = 16.25, q3 = 18.75, IQR 2.5, fences 12.5 and 22.5.
  const std::vector<double> v{18, 17, 16, 19, 20, 15, 17, 18, 6, 30};
  const auto s = box_stats(v);
  EXPECT_DOUBLE_EQ(s.q1, 16.25);
  EXPECT_DOUBLE_EQ(s.median, 17.5);
  EXPECT_DOUBLE_EQ(s.q3, 18.75);
  EXPECT_EQ(s.outliers, (std::vector<double>{6, 30}));
  EXPECT_DOUBLE_EQ(s.min, 6);
  EXPECT_DOUBLE_EQ(s.max, 30);
}

TEST(BoxStats, SingleValueAndEmpty) {
  const std::vector<double> one{4};
  const auto s = box_stats(one);
  EXPECT_EQ(s.n, 1u);
  EXPECT_DOUBLE_EQ(s.q1, 4);
  EXPECT_DOUBLE_EQ(s.q3, 4);
  EXPECT_EQ(box_stats(std::vector<double>{}).n, 0u);
}

TEST(BoxStats, JsonHasEveryField) {
  const std::vector<double> v{1, 2, 3, 4};
  const auto j = to_json(box_stats(v));
  EXPECT_EQ(j["n"], 4);
  EXPECT_DOUBLE_EQ(j["q1"].get<double>(), 1.75);
  EXPECT_DOUBLE_EQ(j["median"].get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(j["q3"].get<double>(), 3.25);
  EXPECT_TRUE(j["outliers"].is_array());
}

}  // namespace
}  // namespace endoswarm::sim

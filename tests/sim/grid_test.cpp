// The uniform grid (sim/src/grid.hpp): its cells, clamping, point and box
// insertion, and that every range query returns at least what lies in range
// (compared with a brute-force scan of random points).
#include "grid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <vector>

namespace endoswarm::sim {
namespace {

std::vector<int> ids_in_box(const UniformGrid& g, Vec2 lo, Vec2 hi) {
  std::vector<int> ids;
  g.for_each_in(lo, hi, [&](int id) { ids.push_back(id); });
  std::sort(ids.begin(), ids.end());
  return ids;
}

// Random points in [0, 20] x [0, 10], inserted into a grid of 2 m cells.
struct GridOfRandomPoints {
  UniformGrid grid;
  std::vector<Vec2> points;
  explicit GridOfRandomPoints(std::uint64_t seed, int count = 400) {
    grid.reset(20, 10, 2);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> x(0, 20), y(0, 10);
    for (int i = 0; i < count; ++i) {
      points.push_back({x(rng), y(rng)});
      grid.insert(points.back(), i);
    }
  }
};

TEST(UniformGrid, ResetCoversTheArenaWithWholeCells) {
  UniformGrid g;
  g.reset(10, 5, 2);
  EXPECT_EQ(g.cell_m, 2.0);
  EXPECT_EQ(g.nx, 5);
  EXPECT_EQ(g.ny, 3);  // 5 m is two and a half cells
  EXPECT_EQ(g.cells.size(), 15u);
  g.reset(0.5, 0.5, 2);  // smaller than a cell: one
  EXPECT_EQ(g.nx, 1);
  EXPECT_EQ(g.ny, 1);
}

TEST(UniformGrid, ColumnsAndRowsClampToTheGrid) {
  UniformGrid g;
  g.reset(10, 6, 2);
  EXPECT_EQ(g.column(0.0), 0);
  EXPECT_EQ(g.column(1.999), 0);
  EXPECT_EQ(g.column(2.0), 1);  // a border belongs to the cell above it
  EXPECT_EQ(g.column(9.9), 4);
  EXPECT_EQ(g.column(10.0), 4);  // the far edge: the last cell
  EXPECT_EQ(g.column(-3.0), 0);
  EXPECT_EQ(g.column(50.0), 4);
  EXPECT_EQ(g.row(5.0), 2);
  EXPECT_EQ(g.row(-0.1), 0);
  EXPECT_EQ(g.row(7.0), 2);
}

TEST(UniformGrid, PointsGoToTheirCellAndCanBeErased) {
  UniformGrid g;
  g.reset(10, 10, 2);
  g.insert(Vec2{3, 5}, 7);
  g.insert(Vec2{3.5, 4.5}, 8);
  g.insert(Vec2{-1, 11}, 9);  // beyond the grid: its corner cell
  EXPECT_EQ(g.cell(1, 2), (std::vector<int>{7, 8}));
  EXPECT_EQ(g.cell(0, 4), (std::vector<int>{9}));
  g.erase(Vec2{3, 5}, 7);
  EXPECT_EQ(g.cell(1, 2), (std::vector<int>{8}));
  g.clear();
  for (const auto& c : g.cells) EXPECT_TRUE(c.empty());
}

TEST(UniformGrid, BoxesGoToEveryCellTheyOverlapAndComeOncePerCell) {
  UniformGrid g;
  g.reset(10, 10, 2);
  g.insert(Vec2{1, 1}, Vec2{4.5, 2.5}, 3);  // columns 0-2, rows 0-1
  int cells_with_it = 0;
  for (const auto& c : g.cells) cells_with_it += static_cast<int>(c.size());
  EXPECT_EQ(cells_with_it, 6);
  EXPECT_EQ(g.cell(2, 1), (std::vector<int>{3}));
  EXPECT_TRUE(g.cell(3, 1).empty());
  EXPECT_EQ(ids_in_box(g, {0, 0}, {10, 10}), (std::vector<int>(6, 3)));
  EXPECT_EQ(ids_in_box(g, {4.1, 0}, {4.2, 0.1}), (std::vector<int>{3}));
  EXPECT_TRUE(ids_in_box(g, {6, 6}, {9, 9}).empty());
}

TEST(UniformGrid, NearQueriesFindEveryPointWithinTheRadius) {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const GridOfRandomPoints w(seed);
    std::mt19937_64 rng(seed + 100);
    std::uniform_real_distribution<double> x(-2, 22), y(-2, 12), r(0.1, 4);
    for (int q = 0; q < 50; ++q) {
      const Vec2 p{x(rng), y(rng)};
      const double radius_m = r(rng);
      std::set<int> found;
      w.grid.for_each_near(p, radius_m, [&](int id) { found.insert(id); });
      for (int i = 0; i < static_cast<int>(w.points.size()); ++i) {
        if (length(w.points[i] - p) <= radius_m) {
          EXPECT_TRUE(found.count(i)) << "point " << i << " within " << radius_m << " m missed";
        }
      }
      // Only the cells of the query's box: never the whole grid for a small radius.
      if (radius_m < 1) {
        EXPECT_LT(found.size(), w.points.size() / 4);
      }
    }
  }
}

TEST(UniformGrid, SegmentQueriesFindEveryPointNearTheSegmentAndSkipFarCells) {
  for (const std::uint64_t seed : {4u, 5u, 6u}) {
    const GridOfRandomPoints w(seed);
    std::mt19937_64 rng(seed + 100);
    std::uniform_real_distribution<double> x(0, 20), y(0, 10), r(0.05, 1.5);
    for (int q = 0; q < 50; ++q) {
      const Vec2 a{x(rng), y(rng)}, b{x(rng), y(rng)};
      const double radius_m = r(rng);
      std::set<int> found;
      w.grid.for_each_near_segment(a, b, radius_m, [&](int id) { found.insert(id); });
      for (int i = 0; i < static_cast<int>(w.points.size()); ++i) {
        if (distance_to_segment(w.points[i], a, b) <= radius_m) {
          EXPECT_TRUE(found.count(i)) << "point " << i << " within " << radius_m << " m missed";
        }
      }
    }
  }
  // A thin diagonal across an inner block of cells: the cells far off the
  // diagonal (here the centre (7, 3) of cell (3, 1), 2.8 m from it) are skipped.
  UniformGrid g;
  g.reset(20, 20, 2);
  g.insert(Vec2{7, 3}, 1);   // 2.8 m off the diagonal
  g.insert(Vec2{5, 5}, 2);   // on it
  g.insert(Vec2{0.5, 9}, 3);  // a border cell outside the segment's box
  std::vector<int> found;
  g.for_each_near_segment({3, 3}, {9, 9}, 0.1, [&](int id) { found.push_back(id); });
  EXPECT_EQ(found, (std::vector<int>{2}));
}

TEST(UniformGrid, KeptQueriesAlwaysVisitBorderCells) {
  UniformGrid g;
  g.reset(6, 6, 2);  // 3 x 3: only the centre cell is not a border cell
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 3; ++x) g.insert(Vec2{2.0 * x + 1, 2.0 * y + 1}, 3 * y + x);
  std::vector<int> visited;
  g.for_each_in_kept({0, 0}, {6, 6}, [](Vec2) { return false; },
                     [&](int id) { visited.push_back(id); });
  EXPECT_EQ(visited, (std::vector<int>{0, 1, 2, 3, 5, 6, 7, 8}));
  visited.clear();
  g.for_each_in_kept({0, 0}, {6, 6}, [](Vec2 c) { return c.x == 3 && c.y == 3; },
                     [&](int id) { visited.push_back(id); });
  EXPECT_EQ(visited.size(), 9u);
}

}  // namespace
}  // namespace endoswarm::sim

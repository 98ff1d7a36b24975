// A uniform grid of index lists over the arena, for range queries: static
// shapes by their bounds (scenario validation, rubbish placement, the sensors'
// occluders) and points (rubbish, robots) by position. The one cell loop.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "geometry.hpp"

namespace endoswarm::sim {

struct UniformGrid {
  double cell_m = 2.0;  // side of a square cell, metres
  int nx = 1, ny = 1;
  std::vector<std::vector<int>> cells;  // indices per cell, row-major

  /// At most about this many cells: a huge arena gets larger cells (the cell
  /// size changes only how much a query visits, never what it finds).
  static constexpr double max_cells = 1 << 20;

  void reset(double width_m, double height_m, double cell) {
    cell_m =
        std::max(cell, std::sqrt(std::max(width_m, 1.0) * std::max(height_m, 1.0) / max_cells));
    nx = std::max(1, static_cast<int>(std::ceil(width_m / cell_m)));
    ny = std::max(1, static_cast<int>(std::ceil(height_m / cell_m)));
    cells.assign(static_cast<std::size_t>(nx) * ny, {});
  }
  void clear() {
    for (auto& c : cells) c.clear();
  }

  /// Calls f(cell) for every cell that the box [lo, hi] overlaps (points beyond
  /// the grid fall into its border cells).
  template <class F>
  void for_each_cell(Vec2 lo, Vec2 hi, F&& f) {
    for_each_index(lo, hi, [&](std::size_t k) { f(cells[k]); });
  }
  template <class F>
  void for_each_cell(Vec2 lo, Vec2 hi, F&& f) const {
    for_each_index(lo, hi, [&](std::size_t k) { f(cells[k]); });
  }
  /// Calls f(id) for every id in the cells the box [lo, hi] overlaps (an id in
  /// several cells comes once per cell).
  template <class F>
  void for_each_in(Vec2 lo, Vec2 hi, F&& f) const {
    for_each_cell(lo, hi, [&](const std::vector<int>& c) {
      for (const int id : c) f(id);
    });
  }
  /// Calls f(id) for every id in the cells within `r` of `p` (a superset of the
  /// ids within r; callers check the distance).
  template <class F>
  void for_each_near(Vec2 p, double r, F&& f) const {
    for_each_in({p.x - r, p.y - r}, {p.x + r, p.y + r}, f);
  }

  /// Calls f(id) for every id in the cells the box [lo, hi] overlaps whose
  /// centre passes keep(centre); border cells (which also hold what lies beyond
  /// the grid) always. An id in several cells comes once per cell.
  template <class Keep, class F>
  void for_each_in_kept(Vec2 lo, Vec2 hi, Keep&& keep, F&& f) const {
    const int x0 = column(lo.x), x1 = column(hi.x), y0 = row(lo.y), y1 = row(hi.y);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const bool border = x == 0 || y == 0 || x == nx - 1 || y == ny - 1;
        if (!border && !keep(Vec2{(x + 0.5) * cell_m, (y + 0.5) * cell_m})) continue;
        for (const int id : cells[static_cast<std::size_t>(y) * nx + x]) f(id);
      }
  }
  /// Half a cell's diagonal: how far from its centre a point in a cell can be.
  double cell_reach_m() const { return cell_m * std::numbers::sqrt2 / 2; }
  /// Calls f(id) for every id in the cells that may come within `r` of the
  /// segment a-b: those of its bounds widened by r whose centre lies within r
  /// and half a cell diagonal of its line (and border cells).
  template <class F>
  void for_each_near_segment(Vec2 a, Vec2 b, double r, F&& f) const {
    const Vec2 d = b - a;
    const double slack = (r + cell_reach_m()) * length(d) + 1e-9;
    for_each_in_kept(
        {std::min(a.x, b.x) - r, std::min(a.y, b.y) - r},
        {std::max(a.x, b.x) + r, std::max(a.y, b.y) + r},
        [&](Vec2 center) { return std::abs(cross(d, center - a)) <= slack; }, f);
  }

  // Points: an id in the cell holding p.
  std::vector<int>& cell_at(Vec2 p) {
    return cells[static_cast<std::size_t>(row(p.y)) * nx + column(p.x)];
  }
  void insert(Vec2 p, int id) { cell_at(p).push_back(id); }
  void erase(Vec2 p, int id) {
    auto& c = cell_at(p);
    c.erase(std::find(c.begin(), c.end(), id));
  }
  // Boxes: an id in every cell the box overlaps.
  void insert(Vec2 lo, Vec2 hi, int id) {
    for_each_cell(lo, hi, [id](std::vector<int>& c) { c.push_back(id); });
  }

  /// The column and row of the cell holding x or y (clamped to the grid).
  int column(double x) const {
    return std::clamp(static_cast<int>(std::floor(x / cell_m)), 0, nx - 1);
  }
  int row(double y) const {
    return std::clamp(static_cast<int>(std::floor(y / cell_m)), 0, ny - 1);
  }
  const std::vector<int>& cell(int x, int y) const {
    return cells[static_cast<std::size_t>(y) * nx + x];
  }

 private:
  template <class F>
  void for_each_index(Vec2 lo, Vec2 hi, F&& f) const {
    const int x0 = column(lo.x), x1 = column(hi.x), y0 = row(lo.y), y1 = row(hi.y);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) f(static_cast<std::size_t>(y) * nx + x);
  }
};

}  // namespace endoswarm::sim

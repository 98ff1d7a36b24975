// The validated, immutable scenario every run of it shares (schema in
// docs/scenarios.md). Built only by load_scenario().
#pragma once

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "endoswarm/sim/scenario.hpp"
#include "geometry.hpp"
#include "grid.hpp"

namespace endoswarm::sim {

enum class CrashPolicy { disable, stall_and_recover };

struct BinSpec {
  Vec2 center;
  double size_m = 2.0;            // outer side of the square, metres
  double wall_thickness_m = 0.1;  // metres
  std::vector<Shape> walls;       // derived: wall rectangles with the opening left out
  Vec2 zone_min, zone_max;        // derived: the inner square (drop zone)
  /// Where the camera sees the bin: its centre, or (marker "entrance") halfway
  /// between the opening and the centre, like a light inside the doorway.
  Vec2 marker;
  Vec2 entrance;  // derived: the middle of the opening, on the wall's outer face
};

struct ChargerSpec {
  Vec2 center;
  double radius_m = 0.5;
};

struct RobotSpec {
  double length_m = 0.45, width_m = 0.38;
  double wheel_base_m = 0.33;
  double max_wheel_speed_mps = 0.5;
  double max_speed_mps = 0.5;
  double max_turn_rate_radps = M_PI / 2;
  double max_linear_accel_mps2 = 1.0;
  double max_angular_accel_radps2 = M_PI;
  double density_kg_per_m2 = 50.0;
  double gripper_reach_m = 0.3;   // beyond the front edge, metres
  double gripper_width_m = 0.38;  // across the front, metres
  double dock_margin_m = 0.1;     // robot edge to charger edge, metres
};

struct SonarSpec {
  std::vector<double> angles_rad;  // left first; positive is counter-clockwise
  double min_range_m = 0.1, max_range_m = 5.0;
  /// Sideways offset of each sonar from the robot's centre line at its front,
  /// metres (left at +lateral_m, right at -lateral_m; 0 = both at the front centre).
  double lateral_m = 0.0;
};

struct CameraSpec {
  double fov_rad = M_PI / 3;
  double range_m = 8.0;
  int max_blobs = 24;
  /// Whether a bin's own walls are transparent to the camera looking at that
  /// bin (an add-on: the paper's robots "cannot see the inside of the bin from
  /// the outside"; false is its reading).
  bool bin_seen_through_walls = true;
};

struct BatterySpec {
  double capacity_j = 6000;
  double idle_drain_w = 4;
  double motion_drain_j_per_m = 10;
  double charge_w = 60;
  double initial_fraction = 1.0;
};

struct TimingSpec {
  double tick_s = 0.1;
  int substeps = 4;
  int velocity_iterations = 8;
  int position_iterations = 3;
};

/// Static shapes bucketed in a uniform grid, for "is this point free" queries.
struct ShapeGrid {
  UniformGrid grid;
  std::vector<Shape> shapes;

  void build(std::vector<Shape> all, double width_m, double height_m, double cell_m) {
    shapes = std::move(all);
    grid.reset(width_m, height_m, cell_m);
    for (int i = 0; i < static_cast<int>(shapes.size()); ++i) {
      const auto [lo, hi] = bounds(shapes[i]);
      grid.insert(lo, hi, i);
    }
  }

  /// Whether a disc of radius `r` at `p` keeps clear of every shape.
  bool clear(Vec2 p, double r) const {
    bool clear_of_all = true;
    grid.for_each_near(
        p, r, [&](int i) { clear_of_all = clear_of_all && distance_to_shape(p, shapes[i]) >= r; });
    return clear_of_all;
  }
};

struct Scenario {
  std::string name;
  nlohmann::json document;
  double arena_width_m = 16, arena_height_m = 16;
  double wall_thickness_m = 0.2;
  std::vector<Shape> obstacles;
  std::vector<BinSpec> bins;
  std::vector<ChargerSpec> chargers;
  int rubbish_count = 20;
  double rubbish_clearance_m = 0.3;
  // Start positions in fill order (lattice points of the start areas).
  std::vector<Vec2> start_slots;
  std::vector<std::pair<Vec2, Vec2>> start_areas;  // {min, max} corners
  double start_heading_rad = 0;
  bool start_heading_random = true;
  RobotSpec robot;
  SonarSpec sonar;
  CameraSpec camera;
  BatterySpec battery;
  CrashPolicy crash_policy = CrashPolicy::disable;
  double crash_stall_s = 5.0;
  /// Seconds a contact must last before it counts as a crash (0 = the first touch).
  /// A touch that the robot drives out of is a contact, not a crash (see docs/scenarios.md).
  double crash_stuck_s = 0.0;
  TimingSpec timing;
  double coverage_cell_m = 1.0;
  double metrics_sample_interval_s = 1.0;
  /// Carrying robots within this distance of a bin's entrance count toward the
  /// bin_entrance_carrying_s metric (queueing and blocking at the doorway).
  double entrance_radius_m = 1.5;
  // Derived: obstacles and bin walls (solid) in a grid.
  ShapeGrid solid;

  /// Whether a piece of rubbish may lie at `p` when the world is built: clear of
  /// walls, obstacles, bin walls by the clearance, outside bin zones, chargers and
  /// start areas.
  bool rubbish_spot_free(Vec2 p) const {
    const double c = rubbish_clearance_m;
    if (p.x < c || p.y < c || p.x > arena_width_m - c || p.y > arena_height_m - c) return false;
    for (const auto& b : bins)
      if (p.x > b.zone_min.x - c && p.x < b.zone_max.x + c && p.y > b.zone_min.y - c &&
          p.y < b.zone_max.y + c)
        return false;
    for (const auto& ch : chargers)
      if (length(p - ch.center) < ch.radius_m + c) return false;
    for (const auto& [lo, hi] : start_areas)
      if (p.x > lo.x - c && p.x < hi.x + c && p.y > lo.y - c && p.y < hi.y + c) return false;
    return solid.clear(p, c);
  }

  /// Every static shape a robot can hit: obstacles and bin walls (arena walls apart).
  std::vector<Shape> solid_shapes() const {
    std::vector<Shape> all = obstacles;
    for (const auto& b : bins) all.insert(all.end(), b.walls.begin(), b.walls.end());
    return all;
  }
};

}  // namespace endoswarm::sim

// What a live viewer of a run is shown, as plain data: the world once
// (WorldView) and the run's state now and then (Frame). The simulator fills
// them at full precision; the wire format (field names, rounding) is the
// service's (server/service/frames.hpp, docs/live.md).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "endoswarm/controller/controller.hpp"

namespace endoswarm::sim {

/// A point [x, y], metres.
using Point = std::array<double, 2>;

/// An obstacle of the arena.
struct ObstacleView {
  enum class Shape : std::uint8_t { circle, polygon };
  Shape shape = Shape::circle;
  /// A circle's centre and radius, metres.
  Point center_m{};
  double radius_m = 0.0;
  /// A polygon's corners, metres, in order.
  std::vector<Point> vertices_m;
};

/// A bin: a square with one side open, rubbish dropped in its zone is collected.
struct BinView {
  Point center_m{};
  /// Outer side of the square, metres.
  double size_m = 0.0;
  /// The drop zone (the inner square): its lower-left and upper-right corners, metres.
  Point zone_min_m{}, zone_max_m{};
  /// Each wall's corners, metres (the opening is left out).
  std::vector<std::vector<Point>> walls_m;
};

/// A charging dock: a robot docked inside the circle recharges.
struct ChargerView {
  Point center_m{};
  double radius_m = 0.0;
};

/// The world of a run as it starts: geometry, the initial rubbish, the robots.
struct WorldView {
  /// The scenario's name.
  std::string scenario;
  double arena_width_m = 0.0, arena_height_m = 0.0;
  std::vector<ObstacleView> obstacles;
  std::vector<BinView> bins;
  std::vector<ChargerView> chargers;
  /// Every piece of rubbish where it lies before the first tick, metres.
  std::vector<Point> rubbish;
  /// Number of robots.
  int robots = 0;
  /// A robot's body, metres.
  double robot_length_m = 0.0, robot_width_m = 0.0;
  /// The glands whose hormones the frames carry (empty for the FSM baseline).
  std::vector<std::string> glands;
};

/// One robot in a frame.
struct RobotFrame {
  double x_m = 0.0, y_m = 0.0, theta_rad = 0.0;
  /// Charge left, a fraction of the battery's capacity, [0, 1].
  double battery = 0.0;
  bool carrying = false;
  /// The beacon is lit.
  bool beacon = false;
  bool docked = false;
  /// Stopped for good: disabled by a crash (policy "disable") or by an empty battery.
  bool crashed = false;
  /// The active fixed action pattern.
  controller::Fap behaviour = controller::Fap::none;
  /// Hormone concentration of each gland of Frame::glands, in that order
  /// (entries beyond them are unused).
  std::array<double, controller::max_glands> concentration{};
};

/// A run's state at one moment. A run keeps one Frame and overwrites it for
/// each frame, so that building one allocates nothing once the first is built.
struct Frame {
  /// Simulated time, seconds.
  double t_s = 0.0;
  /// Rubbish in the bins, in total.
  int collected = 0;
  /// The glands of RobotFrame::concentration, as WorldView::glands.
  std::vector<std::string> glands;
  /// Every robot, by index (robot i is robots[i]).
  std::vector<RobotFrame> robots;
  /// Free rubbish on the floor, metres, in piece order.
  std::vector<Point> rubbish;
};

}  // namespace endoswarm::sim

// The state of one run's world, in one plain struct: the Box2D world and the
// robots' bodies, the robots' states, the rubbish, and the sensors' grids. The
// steps that change it live one responsibility per file: sensors.cpp (sonars,
// camera), drive.cpp (wheels, gripper, Box2D substeps), battery.cpp (docking,
// drain, charge) and crashes.cpp (contacts, stuck robots, the crash policy);
// world.cpp builds it from the scenario and runs a tick's steps in order.
// Box2D's types are only forward-declared here: only those files include Box2D.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <numbers>
#include <vector>

#include "endoswarm/sim/world.hpp"
#include "geometry.hpp"
#include "grid.hpp"
#include "scenario_model.hpp"

class b2World;
class b2Body;
class b2ContactListener;

namespace endoswarm::sim {

/// What a Box2D fixture is, packed into its user data: kind in the high bits, index low.
enum class FixtureKind : std::uintptr_t { wall = 1, obstacle = 2, bin_wall = 3, robot = 4 };
inline constexpr int fixture_kind_shift = 24;
inline std::uintptr_t fixture_tag(FixtureKind kind, int index) {
  return (static_cast<std::uintptr_t>(kind) << fixture_kind_shift) |
         static_cast<std::uintptr_t>(index);
}
inline FixtureKind fixture_kind(std::uintptr_t tag) {
  return static_cast<FixtureKind>(tag >> fixture_kind_shift);
}
inline int fixture_index(std::uintptr_t tag) {
  return static_cast<int>(tag & ((std::uintptr_t{1} << fixture_kind_shift) - 1));
}

/// An angle brought into [-pi, pi], radians.
inline double wrap_angle(double a) {
  while (a > std::numbers::pi) a -= 2 * std::numbers::pi;
  while (a < -std::numbers::pi) a += 2 * std::numbers::pi;
  return a;
}

/// A static shape the sensors cannot see through: an obstacle, a bin wall or an
/// arena wall, with its bounds (metres).
struct Occluder {
  Shape shape;
  Vec2 lo, hi;
  int bin = -1;             // the bin of a bin wall, else -1
  bool arena_wall = false;  // the camera skips these (never between two points inside)
};

enum class PieceState : std::uint8_t { free, carried, binned };

struct Piece {
  Vec2 position;  // metres
  PieceState state = PieceState::free;
};

struct WorldState {
  /// Builds the world from the scenario (world.cpp): robots at the first
  /// `robots` start slots, rubbish placed from `seed`. Throws ValidationError
  /// when robots exceed the slots.
  WorldState(std::shared_ptr<const Scenario> scenario, int robots, std::uint64_t seed);
  ~WorldState();
  WorldState(const WorldState&) = delete;
  WorldState& operator=(const WorldState&) = delete;

  // The immutable scenario every run of it shares (sc is *scenario). No RNG
  // is kept: the seed's stream places the rubbish and the start headings at
  // construction, and the world draws nothing after that.
  std::shared_ptr<const Scenario> scenario;
  const Scenario& sc;
  // Box2D: the world (gravity zero), its contact listener (crashes.cpp), and
  // robot i's dynamic body at bodies[i] (static once halted).
  std::unique_ptr<b2World> world;
  std::unique_ptr<b2ContactListener> contact_listener;
  std::vector<b2Body*> bodies;
  // Robots whose contact with anything solid began during this tick's substeps
  // (filled by the contact listener, emptied by handle_crashes).
  std::vector<int> contacts_begun;
  // What the sonars and the camera cannot see through, in a 2 m grid.
  std::vector<Occluder> occluders;
  UniformGrid occluder_grid;

  // Per robot, by index.
  std::vector<RobotState> robots;
  // Forward speed, metres per second, and turn rate, radians per second: as
  // driven now (commanded) and as the last action asks (target).
  std::vector<double> commanded_speed_mps, commanded_turn_radps;
  std::vector<double> target_speed_mps, target_turn_radps;
  std::vector<int> docked_at;  // charger index or -1
  std::vector<int> carried;    // piece index or -1
  std::vector<Vec2> before;    // positions before the tick's physics, metres (kept to reuse)
  UniformGrid robot_grid;      // robots by their centres
  // Each robot's box (corners counter-clockwise, metres), as of the last refresh.
  std::vector<std::array<Vec2, 4>> robot_boxes;

  // Rubbish: every piece, the free ones in a grid, and the pieces as first placed.
  std::vector<Piece> pieces;
  UniformGrid free_pieces;
  std::vector<Vec2> initial_rubbish;  // metres

  int collected = 0;  // pieces in the bins, in total
  long long ticks = 0;
  double physics_wall_s = 0;  // wall-clock seconds in Box2D substeps (never an input)

  /// Simulated time, seconds.
  double time_s() const { return static_cast<double>(ticks) * sc.timing.tick_s; }
};

/// Whether a robot is stopped for good (crashed under "disable", or its battery empty).
inline bool stopped(const RobotState& r) {
  return r.crashed || r.battery_empty;
}

/// Copies poses out of Box2D and rebuilds the robot grid and boxes (world.cpp).
void refresh_robots(WorldState& state);
/// Moves a robot to a pose (metres, radians), at rest, and refreshes (world.cpp).
void place_robot(WorldState& state, int robot, Vec2 at, double theta_rad);
/// Replaces all rubbish with free pieces at these points, metres (world.cpp).
void set_rubbish(WorldState& state, const std::vector<Vec2>& points);

}  // namespace endoswarm::sim

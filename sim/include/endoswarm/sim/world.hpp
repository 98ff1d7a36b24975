// The foraging world of one run: a Box2D world with the scenario's walls,
// obstacles and bins, the robots' bodies, free rubbish in a spatial grid, the
// sensors (sonars, camera), the actuators (wheels, gripper, dock, beacon) and
// the batteries. The run loop (run.cpp) drives it; tests use it directly to
// place robots and check sensors. No Box2D type appears in this header.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "endoswarm/controller/interface.hpp"
#include "endoswarm/sim/frame.hpp"
#include "endoswarm/sim/run.hpp"

namespace endoswarm::sim {

/// One robot's body as the world sees it after a tick.
struct RobotState {
  double x_m = 0, y_m = 0, theta_rad = 0;
  /// Forward speed, metres per second, and turn rate, radians per second.
  double speed_mps = 0, turn_radps = 0;
  double battery_j = 0;
  double battery_fraction = 0;
  bool carrying = false;
  bool docked = false;
  bool beacon_on = false;
  /// Disabled by a crash (policy "disable") or by an empty battery: stopped for good.
  bool crashed = false;
  bool battery_empty = false;
  /// Stalled after a crash until this simulated time, seconds (policy "stall_and_recover").
  double stalled_until_s = -1;
  int collected = 0;
  int crashes = 0;
  /// Contacts begun with a wall, an obstacle, a bin wall or another robot (a
  /// crash is a contact that lasts the scenario's crash stuck_s).
  int contacts = 0;
  /// Seconds the current contact has lasted (0 when touching nothing).
  double contact_s = 0;
  int recharges = 0;
  double distance_m = 0;
  controller::AttemptOutcome last_gripper = controller::AttemptOutcome::none;
  controller::AttemptOutcome last_dock = controller::AttemptOutcome::none;
};

class World {
 public:
  /// Builds the world: robots at the scenario's first `robots` start slots,
  /// rubbish placed from `seed`. Throws ValidationError when robots exceed the slots.
  World(std::shared_ptr<const Scenario> scenario, int robots, std::uint64_t seed);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const Scenario& scenario() const noexcept;
  int robot_count() const noexcept;
  /// Simulated time, seconds.
  double time_s() const noexcept;
  const RobotState& robot(int index) const;
  /// Rubbish in the bins, in total.
  int collected() const noexcept;
  /// Free rubbish on the floor as [x, y] metres, in piece order.
  std::vector<std::array<double, 2>> free_rubbish() const;
  /// The same into `out` (cleared first; its capacity is reused).
  void free_rubbish(std::vector<std::array<double, 2>>& out) const;

  /// Tests: moves a robot to a pose (metres, radians), at rest.
  void place_robot(int index, double x_m, double y_m, double theta_rad);
  /// Tests: replaces all rubbish with free pieces at these points (metres).
  void set_rubbish(const std::vector<std::array<double, 2>>& points);
  /// Tests: sets a robot's battery charge, joules.
  void set_battery(int index, double battery_j);

  /// What robot `index` senses now.
  controller::Perception sense(int index) const;
  /// One control tick: applies each robot's action (gripper, dock, beacon, wheels),
  /// runs the physics substeps, then crashes and batteries; appends events.
  void step(std::span<const controller::Action> actions, std::vector<Event>& events);
  /// Benchmarks: the bare physics of one tick: the Box2D substeps with velocity
  /// control toward the wheel speeds last commanded; no sensing, actions or events.
  void step_physics_only();

  /// Wall-clock seconds spent in Box2D substeps so far (benchmarks: the bare
  /// physics share of a run; never an input to the simulation).
  double physics_wall_s() const noexcept;

  /// The world geometry, initial rubbish and robots as the observer's view
  /// (without glands: the controllers know them).
  WorldView view() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace endoswarm::sim

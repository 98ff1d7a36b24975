// The actuators: the gripper (pickup, drop into a bin or onto the floor), the
// wheels (an action's wheel speeds as target speed and turn rate) and the Box2D
// substeps that drive the bodies toward them under the acceleration limits
// (docs/simulation.md, The world and Actuators). Docking is battery.hpp's.
#pragma once

#include <vector>

#include "endoswarm/controller/interface.hpp"
#include "endoswarm/sim/run.hpp"
#include "world_state.hpp"

namespace endoswarm::sim {

/// Applies robot `robot`'s gripper command at time `t_s` (seconds): close picks
/// up the nearest free piece ahead within reach, open drops what it carries
/// (into a bin when inside its drop zone); appends a pickup or drop event.
void use_gripper(WorldState& state, int robot, controller::GripperCommand command,
                 std::vector<Event>& events, double t_s);

/// Sets robot `robot`'s target speed and turn rate from the action's wheel
/// speeds, clamped to the robot's limits; zero when stopped, docked or stalled.
void set_wheel_targets(WorldState& state, int robot, const controller::Action& action);

/// One tick's Box2D substeps: before each, every moving body's commanded speed
/// and turn rate move toward their targets by at most the acceleration limits
/// and become its velocity (along the heading: no lateral drift).
void step_physics(WorldState& state);

/// Stops a robot for good; its body turns static and stays as an obstacle.
void halt(WorldState& state, int robot);

}  // namespace endoswarm::sim

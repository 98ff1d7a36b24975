// The sensors: two sonar rays and the camera's blobs, read from the world's
// state into a controller::Perception (docs/simulation.md, Sensors). They read
// the occluder and robot grids only, never Box2D.
#pragma once

#include "endoswarm/controller/interface.hpp"
#include "world_state.hpp"

namespace endoswarm::sim {

/// Range of one sonar ray of robot `robot`, metres: the nearest entry into an
/// obstacle, a bin wall, an arena wall or another robot's box along the ray
/// (Box2D's ray-cast semantics, see ray_entry), within [min, max] range. The
/// ray leaves the front edge `lateral_m` metres left of the centre line at
/// `angle_rad` from the heading (positive counter-clockwise).
double sonar_range_m(const WorldState& state, int robot, double angle_rad, double lateral_m);

/// The camera's blobs of robot `robot` into `p` (nearest first, at most max_blobs).
void camera_blobs(const WorldState& state, int robot, controller::Perception& p);

/// What robot `robot` senses now: both sonars, the camera, battery, carrying,
/// docked and the outcomes of the last gripper and dock commands.
controller::Perception sense(const WorldState& state, int robot);

}  // namespace endoswarm::sim

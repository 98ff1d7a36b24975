// Crashes: Box2D's contacts of robots with anything solid, how long a robot
// has been stuck against something, and the scenario's crash policy (disable,
// or stall and recover) (docs/simulation.md, Battery and crashes).
#pragma once

#include <vector>

#include "endoswarm/sim/run.hpp"
#include "world_state.hpp"

namespace endoswarm::sim {

/// Installs the contact listener that records in state.contacts_begun every
/// robot whose contact with anything solid begins during a Box2D step (both
/// robots of a robot-robot contact).
void listen_for_contacts(WorldState& state);

/// Whether robot `robot` touches anything solid now (Box2D's contacts with manifold points).
bool touching(const WorldState& state, int robot);

/// After a tick's physics, at time `t_s` (seconds): counts the contacts begun,
/// decides which are crashes (every one with crash stuck_s 0, else a robot that
/// has pushed into something for stuck_s) and applies the crash policy; appends
/// crash events and empties state.contacts_begun.
void handle_crashes(WorldState& state, std::vector<Event>& events, double t_s);

}  // namespace endoswarm::sim

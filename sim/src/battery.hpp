// Batteries and charging stations: docking at a free charger and undocking,
// and each tick's drain with time and distance and charge while docked
// (docs/simulation.md, Actuators and Battery and crashes).
#pragma once

#include <span>
#include <vector>

#include "endoswarm/controller/interface.hpp"
#include "endoswarm/sim/run.hpp"
#include "world_state.hpp"

namespace endoswarm::sim {

/// Applies robot `robot`'s dock and undock requests at time `t_s` (seconds): it
/// undocks when asked, or when full and asked to move without asking to dock;
/// it docks at the first charger within its reach that no other robot holds.
/// Appends undock and dock events.
void dock_or_undock(WorldState& state, int robot, const controller::Action& action,
                    std::vector<Event>& events, double t_s);

/// After a tick's physics: every robot's odometer gains the distance from
/// `positions_before` (metres, one per robot), and its battery loses
/// idle_drain_w * tick_s + motion_drain_j_per_m * distance and, while docked,
/// gains charge_w * tick_s, within [0, capacity_j]. An empty battery stops the
/// robot for good (event battery_empty at `t_s`, seconds).
void drain_and_charge(WorldState& state, std::span<const Vec2> positions_before,
                      std::vector<Event>& events, double t_s);

}  // namespace endoswarm::sim

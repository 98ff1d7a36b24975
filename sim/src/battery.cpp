// Batteries and charging stations (battery.hpp).
#include "battery.hpp"

#include <box2d/box2d.h>

#include <algorithm>

#include "drive.hpp"

namespace endoswarm::sim {

using controller::Action;
using controller::AttemptOutcome;

void dock_or_undock(WorldState& state, int i, const Action& a, std::vector<Event>& events,
                    double t) {
  const Scenario& sc = state.sc;
  auto& docked_at = state.docked_at;
  auto& r = state.robots[i];
  const bool moving = a.left_wheel_mps != 0 || a.right_wheel_mps != 0;
  const bool full = r.battery_j >= sc.battery.capacity_j;
  if (r.docked && (a.undock || (full && moving && !a.dock))) {
    r.docked = false;
    docked_at[i] = -1;
    events.push_back({t, i, EventKind::undock, true});
  }
  if (!a.dock || r.docked) return;
  const double reach = sc.robot.width_m / 2 + sc.robot.dock_margin_m;
  int found = -1;
  for (std::size_t c = 0; c < sc.chargers.size() && found < 0; ++c) {
    if (length(Vec2{r.x_m, r.y_m} - sc.chargers[c].center) > sc.chargers[c].radius_m + reach)
      continue;
    const bool taken =
        std::find(docked_at.begin(), docked_at.end(), static_cast<int>(c)) != docked_at.end();
    if (!taken) found = static_cast<int>(c);
  }
  r.last_dock = found >= 0 ? AttemptOutcome::succeeded : AttemptOutcome::failed;
  if (found >= 0) {
    r.docked = true;
    docked_at[i] = found;
    ++r.recharges;
  }
  events.push_back({t, i, EventKind::dock, found >= 0});
}

void drain_and_charge(WorldState& state, std::span<const Vec2> before, std::vector<Event>& events,
                      double t) {
  const Scenario& sc = state.sc;
  auto& robots = state.robots;
  const auto& bat = sc.battery;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    auto& r = robots[i];
    const double moved = length(Vec2{r.x_m, r.y_m} - before[i]);
    r.distance_m += moved;
    if (r.battery_empty) continue;
    double delta = -bat.idle_drain_w * sc.timing.tick_s - bat.motion_drain_j_per_m * moved;
    if (r.docked) delta += bat.charge_w * sc.timing.tick_s;
    r.battery_j = std::clamp(r.battery_j + delta, 0.0, bat.capacity_j);
    r.battery_fraction = r.battery_j / bat.capacity_j;
    if (r.battery_j <= 0) {
      r.battery_empty = true;
      r.beacon_on = false;
      events.push_back({t, static_cast<int>(i), EventKind::battery_empty, true});
      if (state.bodies[i]->GetType() == b2_dynamicBody) halt(state, static_cast<int>(i));
    }
  }
}

}  // namespace endoswarm::sim

// Batteries and charging stations (sim/src/battery.hpp) on a world state:
// drain over a known distance and tick, charging while docked, an empty
// battery, docking and undocking. The world-level runs are in world_test.cpp.
#include "battery.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "drive.hpp"
#include "test_scenarios.hpp"
#include "world_state.hpp"

namespace endoswarm::sim {
namespace {

using controller::Action;
using controller::AttemptOutcome;

// A battery of 1000 J starting half full, 3 W idle, 20 J/m moving, 50 W charging.
const nlohmann::json battery_patch = {{"battery",
                                       {{"capacity_j", 1000.0},
                                        {"idle_drain_w", 3.0},
                                        {"motion_drain_j_per_m", 20.0},
                                        {"charge_w", 50.0},
                                        {"initial_fraction", 0.5}}}};

TEST(Battery, DrainOverAKnownDistanceAndTickIsTheScenariosRates) {
  WorldState state(test::room(battery_patch), 1, 1);
  place_robot(state, 0, {2.0, 2.0}, 0.0);
  ASSERT_DOUBLE_EQ(state.robots[0].battery_j, 500.0);
  std::vector<Event> events;
  // Moved 0.5 m (a 0.3, 0.4 step) in a tick of 0.1 s: 0.3 J idle, 10 J moving.
  const std::vector<Vec2> before{{1.7, 1.6}};
  drain_and_charge(state, before, events, 0.1);
  EXPECT_NEAR(state.robots[0].battery_j, 500.0 - 0.3 - 10.0, 1e-9);
  EXPECT_NEAR(state.robots[0].battery_fraction, 0.4897, 1e-12);
  EXPECT_NEAR(state.robots[0].distance_m, 0.5, 1e-9);
  // Standing still: the idle drain only.
  const std::vector<Vec2> here{{2.0, 2.0}};
  drain_and_charge(state, here, events, 0.2);
  EXPECT_NEAR(state.robots[0].battery_j, 500.0 - 0.6 - 10.0, 1e-9);
  EXPECT_NEAR(state.robots[0].distance_m, 0.5, 1e-9);
  EXPECT_TRUE(events.empty());
}

TEST(Battery, ChargesWhileDockedUpToTheCapacity) {
  WorldState state(test::room(battery_patch), 1, 1);
  place_robot(state, 0, {2.0, 2.0}, 0.0);
  state.robots[0].docked = true;
  const std::vector<Vec2> here{{2.0, 2.0}};
  std::vector<Event> events;
  drain_and_charge(state, here, events, 0.1);  // (50 W - 3 W) x 0.1 s
  EXPECT_NEAR(state.robots[0].battery_j, 504.7, 1e-9);
  state.robots[0].battery_j = 999.0;
  drain_and_charge(state, here, events, 0.2);
  EXPECT_DOUBLE_EQ(state.robots[0].battery_j, 1000.0);
  EXPECT_DOUBLE_EQ(state.robots[0].battery_fraction, 1.0);
}

TEST(Battery, AnEmptyBatteryStopsTheRobotForGoodWithOneEvent) {
  WorldState state(test::room(battery_patch), 1, 1);
  place_robot(state, 0, {2.0, 2.0}, 0.0);
  state.robots[0].battery_j = 0.2;  // less than a tick's idle drain
  state.robots[0].beacon_on = true;
  const std::vector<Vec2> here{{2.0, 2.0}};
  std::vector<Event> events;
  drain_and_charge(state, here, events, 1.5);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, EventKind::battery_empty);
  EXPECT_DOUBLE_EQ(events[0].t_s, 1.5);
  EXPECT_DOUBLE_EQ(state.robots[0].battery_j, 0.0);
  EXPECT_TRUE(state.robots[0].battery_empty);
  EXPECT_FALSE(state.robots[0].beacon_on);
  // Halted: its body no longer moves, whatever its target.
  state.target_speed_mps[0] = 0.5;
  step_physics(state);
  refresh_robots(state);
  EXPECT_DOUBLE_EQ(state.robots[0].x_m, 2.0);
  drain_and_charge(state, here, events, 1.6);
  EXPECT_EQ(events.size(), 1u);
}

TEST(Battery, DocksAtAFreeChargerWithinReach) {
  // The charger at (8.5, 8.5), radius 0.5 m; a robot docks with its centre
  // within 0.5 + 0.19 + 0.1 = 0.79 m of it, if no other robot is docked there.
  WorldState state(test::room(), 2, 1);
  Action dock;
  dock.dock = true;
  std::vector<Event> events;
  place_robot(state, 0, {8.5, 7.7}, 0.0);  // 0.80 m: out of reach
  dock_or_undock(state, 0, dock, events, 0.1);
  EXPECT_FALSE(state.robots[0].docked);
  EXPECT_EQ(state.robots[0].last_dock, AttemptOutcome::failed);
  place_robot(state, 0, {8.5, 7.72}, 0.0);  // 0.78 m
  dock_or_undock(state, 0, dock, events, 0.2);
  EXPECT_TRUE(state.robots[0].docked);
  EXPECT_EQ(state.docked_at[0], 0);
  EXPECT_EQ(state.robots[0].recharges, 1);
  EXPECT_EQ(state.robots[0].last_dock, AttemptOutcome::succeeded);
  place_robot(state, 1, {8.5, 9.28}, 0.0);  // in reach, but the charger is taken
  dock_or_undock(state, 1, dock, events, 0.3);
  EXPECT_FALSE(state.robots[1].docked);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(test::count_events(events, EventKind::dock, true), 1);
  EXPECT_EQ(test::count_events(events, EventKind::dock, false), 2);
  EXPECT_DOUBLE_EQ(events[1].t_s, 0.2);
}

TEST(Battery, UndocksWhenAskedOrWhenFullAndDrivingOff) {
  WorldState state(test::room(), 1, 1);
  place_robot(state, 0, {8.5, 7.8}, 0.0);
  Action dock, undock, drive, drive_docked;
  dock.dock = drive_docked.dock = true;
  undock.undock = true;
  drive.left_wheel_mps = drive.right_wheel_mps = drive_docked.left_wheel_mps =
      drive_docked.right_wheel_mps = 0.3;
  std::vector<Event> events;
  dock_or_undock(state, 0, dock, events, 0.1);
  ASSERT_TRUE(state.robots[0].docked);
  dock_or_undock(state, 0, undock, events, 0.2);
  EXPECT_FALSE(state.robots[0].docked);
  EXPECT_EQ(state.docked_at[0], -1);
  EXPECT_EQ(test::count_events(events, EventKind::undock, true), 1);
  // Docked again: driving while not full, or full but still asking to dock,
  // keeps it on the charger; full and driving off undocks it.
  dock_or_undock(state, 0, dock, events, 0.3);
  state.robots[0].battery_j = state.sc.battery.capacity_j - 1.0;
  dock_or_undock(state, 0, drive, events, 0.4);
  EXPECT_TRUE(state.robots[0].docked);
  state.robots[0].battery_j = state.sc.battery.capacity_j;
  dock_or_undock(state, 0, drive_docked, events, 0.5);
  EXPECT_TRUE(state.robots[0].docked);
  dock_or_undock(state, 0, drive, events, 0.6);
  EXPECT_FALSE(state.robots[0].docked);
  EXPECT_EQ(test::count_events(events, EventKind::undock, true), 2);
}

}  // namespace
}  // namespace endoswarm::sim

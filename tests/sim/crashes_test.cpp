// Crashes (sim/src/crashes.hpp) on a world state: the contact listener, a
// robot pinned against a wall for stuck_s, and both crash policies. The
// world-level crashes are in world_test.cpp.
#include "crashes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>
#include <vector>

#include "drive.hpp"
#include "test_scenarios.hpp"
#include "world_state.hpp"

namespace endoswarm::sim {
namespace {

nlohmann::json crash_patch(const char* policy, double stuck_s, double stall_s = 5.0) {
  return {{"crash", {{"policy", policy}, {"stall_s", stall_s}, {"stuck_s", stuck_s}}}};
}

// Every robot asks for `speed_mps` straight ahead; one tick's physics follows.
void drive_ahead(WorldState& state, double speed_mps) {
  controller::Action ahead;
  ahead.left_wheel_mps = ahead.right_wheel_mps = speed_mps;
  for (int i = 0; i < static_cast<int>(state.robots.size()); ++i)
    set_wheel_targets(state, i, ahead);
  step_physics(state);
  ++state.ticks;
}

TEST(Crash, TheContactListenerRecordsBothRobotsOfAContact) {
  // Two robots 0.1 m apart nose to nose, driving at each other; a third far off.
  WorldState state(test::room(), 3, 1);
  place_robot(state, 0, {2.0, 3.0}, 0.0);
  place_robot(state, 1, {2.55, 3.0}, std::numbers::pi);
  place_robot(state, 2, {2.0, 1.0}, std::numbers::pi / 2);
  for (int tick = 0; tick < 10 && state.contacts_begun.empty(); ++tick) drive_ahead(state, 0.5);
  std::vector<int> begun = state.contacts_begun;
  std::sort(begun.begin(), begun.end());
  EXPECT_EQ(begun, (std::vector<int>{0, 1}));
  EXPECT_TRUE(touching(state, 0));
  EXPECT_TRUE(touching(state, 1));
  EXPECT_FALSE(touching(state, 2));
}

TEST(Crash, PinnedAgainstAWallForStuckSecondsIsCrashedAndNotBefore) {
  // stuck_s 1 at 0.1 s ticks: the tenth tick in a row touching the east wall
  // is the crash under policy "disable".
  WorldState state(test::room(crash_patch("disable", 1.0)), 1, 1);
  place_robot(state, 0, {9.6, 2.0}, 0.0);  // the front edge 0.175 m from the wall
  std::vector<Event> events;
  int first_touch = -1, crashed_at = -1;
  for (int tick = 0; tick < 60 && crashed_at < 0; ++tick) {
    drive_ahead(state, 0.5);
    const bool touches = touching(state, 0);
    handle_crashes(state, events, state.time_s());
    refresh_robots(state);
    if (touches && first_touch < 0) first_touch = tick;
    if (state.robots[0].crashed) {
      crashed_at = tick;
    } else if (first_touch >= 0) {
      ASSERT_TRUE(touches) << "tick " << tick;
      EXPECT_NEAR(state.robots[0].contact_s, 0.1 * (tick - first_touch + 1), 1e-9);
      EXPECT_TRUE(events.empty()) << "tick " << tick;
    }
  }
  ASSERT_GE(first_touch, 0);
  EXPECT_EQ(crashed_at - first_touch, 9);
  EXPECT_EQ(state.robots[0].contacts, 1);
  EXPECT_EQ(state.robots[0].crashes, 1);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, EventKind::crash);
  EXPECT_NEAR(events[0].t_s, 0.1 * (crashed_at + 1), 1e-9);
  // Disabled for good: it stays against the wall.
  const double x_m = state.robots[0].x_m;
  EXPECT_NEAR(x_m, 10.0 - 0.225, 0.02);
  for (int tick = 0; tick < 5; ++tick) drive_ahead(state, -0.5);
  refresh_robots(state);
  EXPECT_DOUBLE_EQ(state.robots[0].x_m, x_m);
}

TEST(Crash, WithStuckSecondsZeroEveryContactBegunIsACrash) {
  WorldState state(test::room(crash_patch("disable", 0.0)), 2, 1);
  state.contacts_begun = {1, 0, 1};  // robot 1 twice in one tick: one contact
  std::vector<Event> events;
  handle_crashes(state, events, 2.5);
  EXPECT_TRUE(state.contacts_begun.empty());
  ASSERT_EQ(events.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(events[i].robot, i);
    EXPECT_EQ(events[i].kind, EventKind::crash);
    EXPECT_DOUBLE_EQ(events[i].t_s, 2.5);
    EXPECT_EQ(state.robots[i].contacts, 1);
    EXPECT_EQ(state.robots[i].crashes, 1);
    EXPECT_TRUE(state.robots[i].crashed);
  }
  // A disabled robot's contacts crash it no more.
  state.contacts_begun = {0};
  handle_crashes(state, events, 2.6);
  EXPECT_EQ(events.size(), 2u);
  EXPECT_EQ(state.robots[0].contacts, 2);
}

TEST(Crash, StallAndRecoverStopsTheRobotForStallSeconds) {
  WorldState state(test::room(crash_patch("stall_and_recover", 0.0, 1.5)), 1, 1);
  state.target_speed_mps[0] = 0.5;
  state.commanded_speed_mps[0] = 0.3;
  state.contacts_begun = {0};
  std::vector<Event> events;
  handle_crashes(state, events, 3.0);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_FALSE(state.robots[0].crashed);
  EXPECT_DOUBLE_EQ(state.robots[0].stalled_until_s, 4.5);
  EXPECT_DOUBLE_EQ(state.target_speed_mps[0], 0.0);
  EXPECT_DOUBLE_EQ(state.commanded_speed_mps[0], 0.0);
  // While stalled a contact is no crash; after the stall it is one again.
  state.contacts_begun = {0};
  handle_crashes(state, events, 4.4);
  EXPECT_EQ(events.size(), 1u);
  state.contacts_begun = {0};
  handle_crashes(state, events, 4.6);
  EXPECT_EQ(events.size(), 2u);
  EXPECT_EQ(state.robots[0].crashes, 2);
  EXPECT_EQ(state.robots[0].contacts, 3);
}

}  // namespace
}  // namespace endoswarm::sim

// The actuators (sim/src/drive.hpp) on a world state: the gripper, the wheel
// targets, velocity control in the Box2D substeps, and halting. The
// world-level pickups and drops are in world_test.cpp.
#include "drive.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <vector>

#include "test_scenarios.hpp"
#include "world_state.hpp"

namespace endoswarm::sim {
namespace {

using controller::Action;
using controller::AttemptOutcome;
using controller::GripperCommand;

Action wheels(double left_mps, double right_mps) {
  Action a;
  a.left_wheel_mps = left_mps;
  a.right_wheel_mps = right_mps;
  return a;
}

TEST(Gripper, ClosePicksTheNearestPieceAheadWithinReach) {
  // Facing east at (2, 2): the gripper reaches 0.225 + 0.25 m ahead, 0.19 m
  // either side. In reach at 0.45 m and (index 1) at 0.34 m; out of reach 0.5 m
  // ahead, 0.25 m aside, and behind.
  WorldState state(test::room(), 1, 1);
  place_robot(state, 0, {2.0, 2.0}, 0.0);
  set_rubbish(state, {{2.45, 2.0}, {2.3, 2.15}, {2.5, 2.0}, {2.3, 2.25}, {1.9, 2.0}});
  std::vector<Event> events;
  use_gripper(state, 0, GripperCommand::close, events, 0.7);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, EventKind::pickup);
  EXPECT_TRUE(events[0].success);
  EXPECT_DOUBLE_EQ(events[0].t_s, 0.7);
  EXPECT_TRUE(state.robots[0].carrying);
  EXPECT_EQ(state.robots[0].last_gripper, AttemptOutcome::succeeded);
  EXPECT_EQ(state.carried[0], 1);
  EXPECT_EQ(state.pieces[1].state, PieceState::carried);
  // Opened outside a bin: the piece falls where the robot stands, free again,
  // so that closing picks it up once more (it lies at the robot's centre).
  use_gripper(state, 0, GripperCommand::open, events, 0.8);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[1].kind, EventKind::drop);
  EXPECT_FALSE(events[1].success);
  EXPECT_FALSE(state.robots[0].carrying);
  EXPECT_EQ(state.pieces[1].state, PieceState::free);
  EXPECT_DOUBLE_EQ(state.pieces[1].position.x, 2.0);
  EXPECT_DOUBLE_EQ(state.pieces[1].position.y, 2.0);
  use_gripper(state, 0, GripperCommand::close, events, 0.9);
  EXPECT_EQ(state.carried[0], 1);
  EXPECT_EQ(state.collected, 0);
}

TEST(Gripper, OpenInsideABinsZoneCollectsThePieceOnce) {
  WorldState state(test::room(), 1, 1);
  place_robot(state, 0, {2.0, 2.0}, 0.0);
  set_rubbish(state, {{2.3, 2.0}});
  std::vector<Event> events;
  use_gripper(state, 0, GripperCommand::close, events, 0.1);
  use_gripper(state, 0, GripperCommand::hold, events, 0.2);  // no event, still carrying
  ASSERT_EQ(events.size(), 1u);
  ASSERT_TRUE(state.robots[0].carrying);
  place_robot(state, 0, {1.5, 8.5}, 0.0);  // the bin's drop zone: x 0.5 to 2.5, y 7.5 to 9.5
  use_gripper(state, 0, GripperCommand::open, events, 0.3);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_TRUE(events[1].success);
  EXPECT_EQ(state.pieces[0].state, PieceState::binned);
  EXPECT_EQ(state.collected, 1);
  EXPECT_EQ(state.robots[0].collected, 1);
  use_gripper(state, 0, GripperCommand::open, events, 0.4);  // nothing to drop
  EXPECT_FALSE(events[2].success);
  EXPECT_EQ(state.robots[0].last_gripper, AttemptOutcome::failed);
  EXPECT_EQ(state.collected, 1);
}

TEST(Drive, WheelSpeedsBecomeATargetSpeedAndTurnRateWithinTheLimits) {
  // world1's robot: wheels at most 0.5 m/s, wheel base 0.33 m, turns at most 90 deg/s.
  WorldState state(test::room(), 1, 1);
  set_wheel_targets(state, 0, wheels(0.2, 0.4));
  EXPECT_NEAR(state.target_speed_mps[0], 0.3, 1e-12);
  EXPECT_NEAR(state.target_turn_radps[0], 0.2 / 0.33, 1e-12);
  set_wheel_targets(state, 0, wheels(0.9, 0.9));  // each wheel clamped to 0.5 m/s
  EXPECT_DOUBLE_EQ(state.target_speed_mps[0], 0.5);
  EXPECT_DOUBLE_EQ(state.target_turn_radps[0], 0.0);
  set_wheel_targets(state, 0, wheels(-0.5, 0.5));  // 3.03 rad/s asked
  EXPECT_DOUBLE_EQ(state.target_speed_mps[0], 0.0);
  EXPECT_DOUBLE_EQ(state.target_turn_radps[0], std::numbers::pi / 2);
  // Docked, stalled or crashed: no motion whatever the wheels say.
  state.robots[0].docked = true;
  set_wheel_targets(state, 0, wheels(0.4, 0.4));
  EXPECT_DOUBLE_EQ(state.target_speed_mps[0], 0.0);
  state.robots[0].docked = false;
  state.robots[0].stalled_until_s = 0.05;  // later than now (t = 0)
  set_wheel_targets(state, 0, wheels(0.4, 0.4));
  EXPECT_DOUBLE_EQ(state.target_speed_mps[0], 0.0);
  state.robots[0].stalled_until_s = -1;
  state.robots[0].crashed = true;
  set_wheel_targets(state, 0, wheels(0.4, 0.4));
  EXPECT_DOUBLE_EQ(state.target_speed_mps[0], 0.0);
}

TEST(Drive, OneTicksSubstepsAccelerateWithinTheLimitsAlongTheHeading) {
  // 4 substeps of 25 ms at 1 m/s^2: the speed 0.025, 0.05, 0.075, 0.1 m/s in
  // turn, so the robot moves 25 ms x 0.25 m/s = 6.25 mm, straight ahead.
  WorldState state(test::room(), 1, 1);
  place_robot(state, 0, {2.0, 2.0}, 0.0);
  set_wheel_targets(state, 0, wheels(0.5, 0.5));
  step_physics(state);
  refresh_robots(state);
  EXPECT_NEAR(state.commanded_speed_mps[0], 0.1, 1e-12);
  EXPECT_NEAR(state.robots[0].x_m, 2.00625, 1e-6);
  EXPECT_NEAR(state.robots[0].y_m, 2.0, 1e-6);
  // Turning at 180 deg/s^2 toward 90 deg/s: pi/40 rad/s more each substep,
  // pi/10 rad/s after the tick, and 25 ms x (1 + 2 + 3 + 4) pi/40 = pi/160 rad turned.
  place_robot(state, 0, {2.0, 2.0}, 0.0);
  set_wheel_targets(state, 0, wheels(-0.5, 0.5));
  step_physics(state);
  refresh_robots(state);
  EXPECT_NEAR(state.commanded_turn_radps[0], std::numbers::pi / 10, 1e-12);
  EXPECT_NEAR(state.robots[0].theta_rad, std::numbers::pi / 160, 1e-6);
}

TEST(Drive, AHaltedRobotStaysWhereItIsAndLeavesItsCharger) {
  WorldState state(test::room(), 1, 1);
  place_robot(state, 0, {2.0, 2.0}, 0.0);
  state.robots[0].docked = true;
  state.docked_at[0] = 0;
  set_wheel_targets(state, 0, wheels(0.5, 0.5));
  step_physics(state);
  halt(state, 0);
  EXPECT_DOUBLE_EQ(state.commanded_speed_mps[0], 0.0);
  EXPECT_DOUBLE_EQ(state.target_speed_mps[0], 0.0);
  EXPECT_FALSE(state.robots[0].docked);
  EXPECT_EQ(state.docked_at[0], -1);
  refresh_robots(state);
  const double x_m = state.robots[0].x_m;
  state.target_speed_mps[0] = 0.5;  // even if asked to move again
  for (int tick = 0; tick < 5; ++tick) step_physics(state);
  refresh_robots(state);
  EXPECT_DOUBLE_EQ(state.robots[0].x_m, x_m);
}

}  // namespace
}  // namespace endoswarm::sim

// The finite-state-machine baseline (controller/src/fsm.cpp): each state's
// transitions (on what is seen, on the body's outcomes, on timeouts and on the
// battery), the fixed action pattern each state shows, and its steering.
#include "endoswarm/controller/fsm.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "controller/perception_support.hpp"
#include "endoswarm/controller/params.hpp"

namespace endoswarm::controller {
namespace {

using test::with_blob;

// Default parameters with every attempt in reach succeeding (or failing).
std::shared_ptr<const Params> attempts_succeeding_with(double probability) {
  return params_with_overrides({{"faps",
                                 {{"pickup", {{"success_probability", probability}}},
                                  {"drop", {{"success_probability", probability}}},
                                  {"recharge", {{"success_probability", probability}}}}}});
}

// Rubbish in reach straight ahead, and the bin likewise while carrying.
const Perception rubbish_in_reach = with_blob({}, BlobKind::rubbish, 0.0, 0.2);
Perception carrying_at_the_bin() {
  Perception p;
  p.carrying = true;
  return with_blob(p, BlobKind::bin, 0.0, 0.3);
}
Perception low_battery_at_a_charger() {
  Perception p;
  p.battery_fraction = 0.1;
  return with_blob(p, BlobKind::charger, 0.0, 0.3);
}

// The pattern `fap` ended as failed on the last tick, leaving `c` in `state`.
::testing::AssertionResult failed_into(const FsmController& c, FsmState state, Fap fap) {
  const Snapshot& s = c.snapshot();
  if (c.state() == state && s.ended_fap == fap && !s.ended_success)
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "in " << fsm_state_name(c.state()) << ", ended " << fap_name(s.ended_fap)
         << (s.ended_success ? " (succeeded)" : " (failed)");
}

// The FSM drives the same body: rubbish in reach is grasped, the bin is sought
// while carrying, a low battery sends it to a charger; no glands.
TEST(Fsm, ForagesThroughItsStates) {
  const auto params = params_with_overrides({{"faps",
                                              {{"pickup", {{"success_probability", 1.0}}},
                                               {"drop", {{"success_probability", 1.0}}},
                                               {"recharge", {{"success_probability", 1.0}}}}}});
  FsmController c(params, BodyLimits{}, 7);
  EXPECT_EQ(c.snapshot().gland_count, 0u);
  Perception p;
  c.tick(p);
  EXPECT_EQ(c.state(), FsmState::search);
  EXPECT_GT(c.tick(p).left_wheel_mps, 0.0);  // wanders forward

  p = with_blob({}, BlobKind::rubbish, 0.5, 2.0);
  Action a = c.tick(p);
  EXPECT_EQ(c.state(), FsmState::approach_rubbish);
  EXPECT_GT(a.right_wheel_mps, a.left_wheel_mps);  // turns left, towards the rubbish

  p = with_blob({}, BlobKind::rubbish, 0.0, 0.2);
  a = c.tick(p);
  EXPECT_EQ(a.gripper, GripperCommand::close);
  EXPECT_EQ(c.state(), FsmState::grasp);
  p.carrying = true;
  p.last_gripper = AttemptOutcome::succeeded;
  c.tick(p);
  EXPECT_EQ(c.state(), FsmState::look_around);  // neither the bin nor a beacon in view
  EXPECT_EQ(c.snapshot().ended_fap, Fap::pickup);
  EXPECT_TRUE(c.snapshot().ended_success);

  Perception carrying;
  carrying.carrying = true;
  carrying = with_blob(carrying, BlobKind::bin, 0.0, 0.3);
  c.tick(carrying);
  EXPECT_EQ(c.state(), FsmState::go_to_bin);  // found it
  a = c.tick(carrying);
  EXPECT_TRUE(a.beacon_on);
  EXPECT_EQ(a.gripper, GripperCommand::open);
  EXPECT_EQ(c.state(), FsmState::drop);
  Perception dropped;
  dropped.last_gripper = AttemptOutcome::succeeded;
  c.tick(dropped);
  EXPECT_EQ(c.state(), FsmState::search);

  Perception low;
  low.battery_fraction = 0.1;
  low = with_blob(low, BlobKind::charger, 0.0, 0.3);
  a = c.tick(low);
  EXPECT_TRUE(a.dock);
  EXPECT_EQ(c.state(), FsmState::dock);
  low.docked = true;
  c.tick(low);
  EXPECT_EQ(c.state(), FsmState::charge);
  low.battery_fraction = 1.0;
  a = c.tick(low);
  EXPECT_TRUE(a.undock);
  EXPECT_EQ(c.state(), FsmState::search);
}

TEST(Fsm, AvoidsAnObstacleAhead) {
  FsmController c(default_params(), BodyLimits{}, 3);
  Perception p;
  p.sonar_left_m = 0.2;  // obstacle on the left
  const Action a = c.tick(p);
  EXPECT_GT(a.left_wheel_mps, a.right_wheel_mps);  // turns right, away from it
}

// Carrying with neither the bin nor a beacon in view: turn in place (at most
// look_around_s), then wander, and look again every look_around_every_s.
TEST(Fsm, LooksAroundWhenCarryingBlind) {
  const auto params = default_params();
  const BodyLimits limits;
  FsmController c(params, limits, 5);
  Perception blind;
  blind.carrying = true;
  Action a = c.tick(blind);
  EXPECT_EQ(c.state(), FsmState::look_around);
  EXPECT_NE(a.left_wheel_mps, 0.0);
  EXPECT_DOUBLE_EQ(a.left_wheel_mps, -a.right_wheel_mps);  // in place
  const int look_ticks = static_cast<int>(params->wander.look_around_s / limits.tick_s);
  for (int t = 0; t < look_ticks + 1; ++t) c.tick(blind);
  EXPECT_EQ(c.state(), FsmState::go_to_bin);  // gave up looking: wanders forward
  a = c.tick(blind);
  EXPECT_GT(a.left_wheel_mps + a.right_wheel_mps, 0.0);
  const int blind_ticks = static_cast<int>(params->wander.look_around_every_s / limits.tick_s);
  for (int t = 0; t < blind_ticks && c.state() == FsmState::go_to_bin; ++t) c.tick(blind);
  EXPECT_EQ(c.state(), FsmState::look_around);  // looks again
  c.tick(with_blob(blind, BlobKind::beacon, 0.3, 4.0));
  EXPECT_EQ(c.state(), FsmState::go_to_bin);  // a lit beacon ends the look
}

// Within the drop's trigger distance, a robot in view nearer the bin is waited
// for (no motion); the same scene without it drives on.
TEST(Fsm, WaitsForARobotNearerTheBin) {
  Perception p;
  p.carrying = true;
  p = with_blob(p, BlobKind::bin, 0.0, 0.9);
  FsmController alone(default_params(), BodyLimits{}, 9);
  const Action go = alone.tick(p);
  EXPECT_GT(go.left_wheel_mps + go.right_wheel_mps, 0.0);
  FsmController behind(default_params(), BodyLimits{}, 9);
  const Action wait = behind.tick(with_blob(p, BlobKind::robot, 0.05, 0.5));
  EXPECT_EQ(behind.state(), FsmState::go_to_bin);
  EXPECT_EQ(wait.left_wheel_mps, 0.0);
  EXPECT_EQ(wait.right_wheel_mps, 0.0);
}

// A robot in view close ahead is avoided as an echo would be, even when it is
// the lit beacon being followed.
TEST(Fsm, AvoidsARobotInView) {
  FsmController c(default_params(), BodyLimits{}, 3);
  Action a = c.tick(with_blob({}, BlobKind::robot, 0.2, 0.5));  // ahead, a little to the left
  EXPECT_GT(a.left_wheel_mps, a.right_wheel_mps);               // turns right, away from it
  Perception carrying;
  carrying.carrying = true;
  carrying = with_blob(carrying, BlobKind::robot, -0.2, 0.5);
  carrying = with_blob(carrying, BlobKind::beacon, -0.2, 0.5);
  FsmController follower(default_params(), BodyLimits{}, 3);
  a = follower.tick(carrying);
  EXPECT_EQ(follower.state(), FsmState::go_to_bin);
  EXPECT_GT(a.right_wheel_mps, a.left_wheel_mps);  // turns left, away from the beacon's robot
}

TEST(Fsm, SameSeedSameActions) {
  FsmController a(default_params(), BodyLimits{}, 11), b(default_params(), BodyLimits{}, 11);
  Perception p;
  for (int t = 0; t < 200; ++t) {
    const Action x = a.tick(p), y = b.tick(p);
    ASSERT_EQ(x.left_wheel_mps, y.left_wheel_mps);
    ASSERT_EQ(x.right_wheel_mps, y.right_wheel_mps);
  }
}

TEST(Fsm, StatesHaveDistinctNames) {
  std::set<std::string> names;
  for (std::size_t s = 0; s < fsm_state_count; ++s)
    names.insert(std::string(fsm_state_name(static_cast<FsmState>(s))));
  EXPECT_EQ(names.size(), fsm_state_count);
  EXPECT_EQ(fsm_state_name(FsmState::approach_rubbish), "approach_rubbish");
  EXPECT_EQ(fsm_state_name(FsmState::charge), "charge");
}

// Out of sight for more than lost_s (2 s) the rubbish is given up; the robot
// then wanders for ignore_after_abandon_s (3 s) before it approaches any again.
TEST(Fsm, LostRubbishIsGivenUpAndIgnoredForAWhile) {
  FsmController c(default_params(), BodyLimits{}, 1);
  const Perception rubbish = with_blob({}, BlobKind::rubbish, 0.5, 2.0);
  c.tick(rubbish);
  ASSERT_EQ(c.state(), FsmState::approach_rubbish);
  EXPECT_EQ(c.snapshot().active_fap, Fap::pickup);
  for (int t = 0; t < 19; ++t) c.tick(Perception{});
  EXPECT_EQ(c.state(), FsmState::approach_rubbish);  // 1.9 s unseen
  for (int t = 0; t < 3; ++t) c.tick(Perception{});
  EXPECT_EQ(c.state(), FsmState::search);  // 2.2 s unseen
  EXPECT_EQ(c.snapshot().active_fap, Fap::none);
  for (int t = 0; t < 25; ++t) c.tick(rubbish);
  EXPECT_EQ(c.state(), FsmState::search);  // 2.5 s of the 3 s ignored
  for (int t = 0; t < 10 && c.state() == FsmState::search; ++t) c.tick(rubbish);
  EXPECT_EQ(c.state(), FsmState::approach_rubbish);
}

TEST(Fsm, ApproachTimesOutAsAFailedPickup) {
  const auto params = default_params();
  FsmController c(params, BodyLimits{}, 1);
  const Perception out_of_reach = with_blob({}, BlobKind::rubbish, 0.0, 2.0);  // never nearer
  int ticks = 0;
  for (; ticks < 400 && (ticks == 0 || c.state() == FsmState::approach_rubbish); ++ticks)
    c.tick(out_of_reach);
  EXPECT_TRUE(failed_into(c, FsmState::search, Fap::pickup));
  EXPECT_NEAR(ticks * BodyLimits{}.tick_s, params->pickup.timeout_s, 0.25);
}

TEST(Fsm, AFailedDrawOrGripAbandonsTheRubbish) {
  FsmController unlucky(attempts_succeeding_with(0.0), BodyLimits{}, 1);
  const Action a = unlucky.tick(rubbish_in_reach);
  EXPECT_EQ(a.gripper, GripperCommand::hold);  // the draw failed: no attempt
  EXPECT_TRUE(failed_into(unlucky, FsmState::search, Fap::pickup));

  FsmController c(attempts_succeeding_with(1.0), BodyLimits{}, 1);
  EXPECT_EQ(c.tick(rubbish_in_reach).gripper, GripperCommand::close);
  ASSERT_EQ(c.state(), FsmState::grasp);
  EXPECT_EQ(c.snapshot().active_fap, Fap::pickup);
  c.tick(rubbish_in_reach);  // no outcome yet: wait
  EXPECT_EQ(c.state(), FsmState::grasp);
  Perception failed = rubbish_in_reach;
  failed.last_gripper = AttemptOutcome::failed;
  c.tick(failed);
  EXPECT_TRUE(failed_into(c, FsmState::search, Fap::pickup));
}

TEST(Fsm, AFailedDropTriesTheBinAgain) {
  FsmController c(attempts_succeeding_with(1.0), BodyLimits{}, 1);
  const Action a = c.tick(carrying_at_the_bin());  // search -> go_to_bin -> drop in one tick
  EXPECT_EQ(a.gripper, GripperCommand::open);
  ASSERT_EQ(c.state(), FsmState::drop);
  EXPECT_EQ(c.snapshot().active_fap, Fap::drop);
  Perception failed = carrying_at_the_bin();
  failed.last_gripper = AttemptOutcome::failed;
  c.tick(failed);
  EXPECT_TRUE(failed_into(c, FsmState::go_to_bin, Fap::drop));
  EXPECT_EQ(c.snapshot().active_fap, Fap::none);
}

TEST(Fsm, AFailedDockOrAnEarlyUndockSeeksTheChargerAgain) {
  FsmController c(attempts_succeeding_with(1.0), BodyLimits{}, 1);
  EXPECT_TRUE(c.tick(low_battery_at_a_charger()).dock);
  ASSERT_EQ(c.state(), FsmState::dock);
  EXPECT_EQ(c.snapshot().active_fap, Fap::recharge);
  Perception failed = low_battery_at_a_charger();
  failed.last_dock = AttemptOutcome::failed;
  c.tick(failed);
  EXPECT_TRUE(failed_into(c, FsmState::seek_charger, Fap::recharge));

  EXPECT_TRUE(c.tick(low_battery_at_a_charger()).dock);
  Perception docked = low_battery_at_a_charger();
  docked.docked = true;
  c.tick(docked);
  ASSERT_EQ(c.state(), FsmState::charge);
  docked.battery_fraction = 0.6;  // not yet full_fraction (0.95): stays
  EXPECT_FALSE(c.tick(docked).undock);
  EXPECT_EQ(c.state(), FsmState::charge);
  Perception pushed_off = low_battery_at_a_charger();
  pushed_off.battery_fraction = 0.6;
  c.tick(pushed_off);
  EXPECT_TRUE(failed_into(c, FsmState::seek_charger, Fap::recharge));
}

// A low battery sends a searching or carrying robot to the charger, but waits
// for a grasp's outcome; charged while carrying, the robot goes back to the bin.
TEST(Fsm, LowBatteryWaitsForTheGraspAndChargingResumesTheCarry) {
  FsmController c(attempts_succeeding_with(1.0), BodyLimits{}, 1);
  c.tick(rubbish_in_reach);
  ASSERT_EQ(c.state(), FsmState::grasp);
  Perception low = rubbish_in_reach;
  low.battery_fraction = 0.1;
  c.tick(low);
  EXPECT_EQ(c.state(), FsmState::grasp);
  low.blob_count = 0;
  low.carrying = true;
  low.last_gripper = AttemptOutcome::succeeded;
  c.tick(low);
  EXPECT_EQ(c.state(), FsmState::look_around);
  low.last_gripper = AttemptOutcome::none;
  c.tick(low);
  EXPECT_EQ(c.state(), FsmState::seek_charger);

  Perception charging = carrying_at_the_bin();
  charging.docked = true;
  charging.battery_fraction = 0.1;
  c.tick(charging);
  ASSERT_EQ(c.state(), FsmState::charge);
  charging.battery_fraction = 0.96;
  EXPECT_TRUE(c.tick(charging).undock);
  EXPECT_EQ(c.state(), FsmState::go_to_bin);  // the bin is in view
  EXPECT_EQ(c.snapshot().ended_fap, Fap::recharge);
  EXPECT_TRUE(c.snapshot().ended_success);
}

}  // namespace
}  // namespace endoswarm::controller

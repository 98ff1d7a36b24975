// Ablation switches ("ablation" in the parameter file) and the FSM baseline.
#include <gtest/gtest.h>

#include <cmath>

#include "endoswarm/controller/controller.hpp"
#include "endoswarm/controller/fsm.hpp"
#include "endoswarm/controller/params.hpp"
#include "controller/perception_support.hpp"

namespace endoswarm::controller {
namespace {

using nlohmann::json;
using test::with_blob;

std::vector<Problem> override_problems(const json& overrides) {
  try {
    params_with_overrides(overrides);
  } catch (const ValidationError& e) {
    return e.problems();
  }
  return {};
}

TEST(Ablation, AbsentMeansTheFullModel) {
  const auto& p = *default_params();
  for (const bool d : p.ablation.disabled) EXPECT_FALSE(d);
  EXPECT_FALSE(p.ablation.constant_hormones);
}

TEST(Ablation, EveryBehaviourCanBeDisabledByName) {
  for (std::size_t b = 0; b < behaviour_count; ++b) {
    const std::string name(behaviour_name(static_cast<Behaviour>(b)));
    const auto p = params_with_overrides({{"ablation", {{"disabled", {name}}}}});
    for (std::size_t k = 0; k < behaviour_count; ++k) EXPECT_EQ(p->ablation.disabled[k], k == b);
  }
}

TEST(Ablation, BadNamesAndShapesAreClearProblems) {
  auto problems = override_problems({{"ablation", {{"disabled", {"wander", "fly", 3, "wander"}}}}});
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_EQ(problems[0].path, "/ablation/disabled/1");
  EXPECT_NE(problems[0].message.find("unknown behaviour 'fly'"), std::string::npos);
  EXPECT_NE(problems[0].message.find("seek_bin"), std::string::npos);  // lists the known names
  EXPECT_EQ(problems[1].path, "/ablation/disabled/2");
  EXPECT_EQ(problems[2].path, "/ablation/disabled/3");
  EXPECT_NE(problems[2].message.find("twice"), std::string::npos);

  problems = override_problems({{"ablation", {{"disabled", "wander"}, {"off", true}}}});
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0].path, "/ablation/off");
  EXPECT_EQ(problems[1].path, "/ablation/disabled");

  // Constant hormones must give every declared gland, and only those.
  problems = override_problems({{"ablation", {{"constant_hormones", {{"nosuch", 1.0}}}}}});
  const std::size_t glands = default_params()->glands.size();
  ASSERT_EQ(problems.size(), glands + 1);
  EXPECT_EQ(problems[0].path, "/ablation/constant_hormones/nosuch");
  problems = override_problems({{"ablation", {{"constant_hormones", 0.5}}}});
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].path, "/ablation/constant_hormones");
}

json constants(double value) {
  json c = json::object();
  for (const auto& g : default_params()->glands) c[g.name] = value;
  return c;
}

TEST(Ablation, ConstantHormonesHoldEveryConcentration) {
  const auto params =
      params_with_overrides({{"ablation", {{"constant_hormones", constants(0.25)}}}});
  Controller c(params, BodyLimits{}, 1);
  Perception p;
  p.sonar_left_m = 0.2;  // the obstacle gland is strongly stimulated
  p = with_blob(p, BlobKind::robot, 0.1, 0.4);
  for (int t = 0; t < 50; ++t) c.tick(p);
  const Snapshot& s = c.snapshot();
  ASSERT_GT(s.gland_count, 0u);
  for (std::size_t g = 0; g < s.gland_count; ++g) EXPECT_DOUBLE_EQ(s.concentration[g], 0.25);
  EXPECT_GT(s.activation[0], 0.5);  // activations are still computed

  Controller full(default_params(), BodyLimits{}, 1);
  for (int t = 0; t < 50; ++t) full.tick(p);
  EXPECT_NE(full.snapshot().concentration[0], 0.25);
}

TEST(Ablation, DisabledTaxisAndWanderGiveNoOutput) {
  const auto params = params_with_overrides(
      {{"ablation", {{"disabled", {"obstacle_avoid", "wander", "signal_bin"}}}}});
  Controller c(params, BodyLimits{}, 1);
  Controller full(default_params(), BodyLimits{}, 1);
  Perception p;
  p.sonar_left_m = 0.4;
  p = with_blob(p, BlobKind::bin, 0.0, 3.0);
  Action a, a_full;
  for (int t = 0; t < 5; ++t) a = c.tick(p), a_full = full.tick(p);
  EXPECT_EQ(c.snapshot().behaviour_output[index_of(Behaviour::obstacle_avoid)].left_mps, 0.0);
  EXPECT_EQ(c.snapshot().behaviour_output[index_of(Behaviour::wander)].left_mps, 0.0);
  EXPECT_NE(full.snapshot().behaviour_output[index_of(Behaviour::obstacle_avoid)].left_mps, 0.0);
  EXPECT_NE(full.snapshot().behaviour_output[index_of(Behaviour::wander)].left_mps, 0.0);
  EXPECT_FALSE(a.beacon_on);  // the signal-bin reflex is off
  EXPECT_TRUE(a_full.beacon_on);
}

TEST(Ablation, DisabledPatternsNeverStart) {
  const auto params = params_with_overrides({{"ablation", {{"disabled", {"pickup_rubbish"}}}}});
  Controller c(params, BodyLimits{}, 1);
  Controller full(default_params(), BodyLimits{}, 1);
  Perception p = with_blob({}, BlobKind::rubbish, 0.0, 0.5);
  c.tick(p);
  full.tick(p);
  EXPECT_EQ(c.snapshot().active_fap, Fap::none);
  EXPECT_EQ(full.snapshot().active_fap, Fap::pickup);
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

}  // namespace
}  // namespace endoswarm::controller

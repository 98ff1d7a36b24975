// Coordination (section 3.2.2) and the fixed action patterns, driven through
// Controller::tick with hand-made perceptions.
#include "endoswarm/controller/controller.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "endoswarm/controller/params.hpp"
#include "controller/perception_support.hpp"

namespace endoswarm::controller {
namespace {

using nlohmann::json;
using test::with_blob;

// Default parameters with certain attempts and no wander turn noise.
// Patterns that succeed with the given probability and may restart at once
// (refractory_s 0; the refractory time has its own test).
std::shared_ptr<const Params> certain_params(double success_probability = 1.0) {
  const json fap = {{"success_probability", success_probability}, {"refractory_s", 0.0}};
  return params_with_overrides({{"faps", {{"pickup", fap}, {"drop", fap}, {"recharge", fap}}},
                                {"wander", {{"turn_jitter_fraction", 0.0}}}});
}

TEST(Coordination, MotorCommandIsTheClampedSumOfNetworksAndWander) {
  Controller c(default_params(), BodyLimits{}, 3);
  Perception p;
  p.sonar_left_m = 0.6;
  p = with_blob(p, BlobKind::robot, -0.4, 0.7);
  p = with_blob(p, BlobKind::rubbish, 0.3, 2.0);
  Action a;
  for (int t = 0; t < 5; ++t) a = c.tick(p);
  const Snapshot& s = c.snapshot();
  ASSERT_EQ(s.active_fap, Fap::none);
  double left = 0.0, right = 0.0;
  int acting = 0;
  for (std::size_t b = 0; b < behaviour_count; ++b) {
    left += s.behaviour_output[b].left_mps;
    right += s.behaviour_output[b].right_mps;
    acting += s.behaviour_output[b].left_mps != 0.0 ? 1 : 0;
  }
  EXPECT_GE(acting, 5);  // wander, obstacle, separation, cohesion, seek rubbish
  const double max = BodyLimits{}.max_wheel_speed_mps;
  EXPECT_DOUBLE_EQ(a.left_wheel_mps, std::clamp(left, -max, max));
  EXPECT_DOUBLE_EQ(a.right_wheel_mps, std::clamp(right, -max, max));
}

TEST(Coordination, WheelSpeedsStayWithinTheBodyLimits) {
  BodyLimits limits;
  limits.max_wheel_speed_mps = 0.2;
  Controller c(default_params(), limits, 5);
  Perception p;
  p.sonar_left_m = 0.1;
  p.sonar_right_m = 0.15;
  p = with_blob(p, BlobKind::robot, 0.1, 0.2);
  for (int t = 0; t < 50; ++t) {
    const Action a = c.tick(p);
    EXPECT_LE(std::abs(a.left_wheel_mps), 0.2);
    EXPECT_LE(std::abs(a.right_wheel_mps), 0.2);
  }
}

TEST(Coordination, ActiveFapInhibitsEveryOtherMotorCommand) {
  Controller c(certain_params(), BodyLimits{}, 1);
  Perception p;
  p.sonar_left_m = 0.5;  // obstacle avoid would turn right
  p = with_blob(p, BlobKind::robot, -0.5, 1.2);   // separation would act; not nearer the rubbish
  p = with_blob(p, BlobKind::rubbish, 0.4, 0.7);  // within pickup trigger, not in reach
  const Action a = c.tick(p);
  const Snapshot& s = c.snapshot();
  ASSERT_EQ(s.active_fap, Fap::pickup);
  EXPECT_NE(s.behaviour_output[index_of(Behaviour::obstacle_avoid)].left_mps, 0.0);
  const MotorOutput fap = s.behaviour_output[index_of(Behaviour::pickup_rubbish)];
  EXPECT_DOUBLE_EQ(a.left_wheel_mps, fap.left_mps);
  EXPECT_DOUBLE_EQ(a.right_wheel_mps, fap.right_mps);
  EXPECT_GT(a.right_wheel_mps, a.left_wheel_mps);  // turning left towards the rubbish
}

TEST(Coordination, PatternWaitsForARobotInViewNearerItsTarget) {
  // approach.yield_m 1.0: a robot seen within 1 m that is nearer the rubbish
  // than this one stops the pickup pattern dead (no forward, no turn).
  const auto params = certain_params();
  ASSERT_DOUBLE_EQ(params->approach.yield_m, 1.0);
  const Perception target = with_blob(Perception{}, BlobKind::rubbish, 0.3, 0.7);
  const Perception blocked = with_blob(target, BlobKind::robot, 0.25, 0.45);  // 0.26 m from it
  const Perception aside = with_blob(target, BlobKind::robot, -0.8, 0.9);     // 0.85 m from it
  const Perception far = with_blob(target, BlobKind::robot, 0.3, 1.1);        // beyond yield_m

  Controller waiting(params, BodyLimits{}, 1);
  const Action a = waiting.tick(blocked);
  ASSERT_EQ(waiting.snapshot().active_fap, Fap::pickup);
  EXPECT_EQ(a.left_wheel_mps, 0.0);
  EXPECT_EQ(a.right_wheel_mps, 0.0);
  // Waiting is not giving up: once the other robot has gone, the pattern drives on.
  const Action b = waiting.tick(target);
  EXPECT_EQ(waiting.snapshot().active_fap, Fap::pickup);
  EXPECT_GT(b.left_wheel_mps + b.right_wheel_mps, 0.0);
  EXPECT_GT(b.right_wheel_mps, b.left_wheel_mps);  // turning left, to the rubbish

  for (const Perception& p : {aside, far}) {
    Controller driving(params, BodyLimits{}, 1);
    const Action d = driving.tick(p);
    ASSERT_EQ(driving.snapshot().active_fap, Fap::pickup);
    EXPECT_GT(d.left_wheel_mps + d.right_wheel_mps, 0.0);
  }
  Controller never(params_with_overrides({{"approach", {{"yield_m", 0.0}}}}), BodyLimits{}, 1);
  const Action e = never.tick(blocked);
  ASSERT_EQ(never.snapshot().active_fap, Fap::pickup);
  EXPECT_GT(e.left_wheel_mps + e.right_wheel_mps, 0.0);
}

TEST(Coordination, ObstacleEchoIsHeldForAFewTicks) {
  Controller c(default_params(), BodyLimits{}, 2);
  Perception p;
  p.sonar_left_m = 0.5;
  c.tick(p);
  const auto at_obstacle = [&] {
    return c.snapshot().behaviour_output[index_of(Behaviour::obstacle_avoid)];
  };
  EXPECT_GT(at_obstacle().left_mps - at_obstacle().right_mps, 0.05);
  // The ray loses the obstacle: the held echo keeps turning the robot right.
  c.tick(Perception{});
  EXPECT_GT(at_obstacle().left_mps - at_obstacle().right_mps, 0.05);
  for (int t = 0; t < 80; ++t) c.tick(Perception{});
  EXPECT_EQ(at_obstacle().left_mps, 0.0);
  EXPECT_EQ(at_obstacle().right_mps, 0.0);
}

TEST(Reflex, BeaconIsOnExactlyWhileTheBinIsInSight) {
  Controller c(default_params(), BodyLimits{}, 1);
  Perception none;
  EXPECT_FALSE(c.tick(none).beacon_on);
  const Perception far_bin = with_blob(none, BlobKind::bin, 0.2, 4.9);
  const Perception near_bin = with_blob(none, BlobKind::bin, 0.2, 2.0);
  const Action a = c.tick(far_bin);
  EXPECT_TRUE(a.beacon_on);
  EXPECT_TRUE(c.snapshot().beacon_on);
  EXPECT_TRUE(c.tick(near_bin).beacon_on);
  EXPECT_FALSE(c.tick(none).beacon_on);
  EXPECT_FALSE(c.tick(with_blob(none, BlobKind::beacon, 0.2, 2.0)).beacon_on);
}

TEST(Wander, UnstimulatedRobotExploresAndHormonesDampIt) {
  Controller calm(default_params(), BodyLimits{}, 9);
  Perception p;
  double calm_forward = 0.0;
  for (int t = 0; t < 20; ++t) {
    calm.tick(p);
    const MotorOutput w = calm.snapshot().behaviour_output[index_of(Behaviour::wander)];
    calm_forward = w.left_mps + w.right_mps;
  }
  // forward_fraction * max speed, both wheels
  EXPECT_NEAR(calm_forward, 2 * default_params()->wander.forward_fraction * 0.5, 1e-12);
  Controller stirred(default_params(), BodyLimits{}, 9);
  p.sonar_left_m = p.sonar_right_m = 0.2;
  for (int t = 0; t < 20; ++t) stirred.tick(p);
  const MotorOutput w = stirred.snapshot().behaviour_output[index_of(Behaviour::wander)];
  EXPECT_LT(w.left_mps + w.right_mps, 0.6 * calm_forward);
}

TEST(Wander, RestlessAfterStandingStillTurnsInPlace) {
  const auto params = params_with_overrides(
      {{"wander", {{"forward_fraction", 0.0}, {"turn_jitter_fraction", 0.0}}}});
  Controller c(params, BodyLimits{}, 4);
  const Perception p;
  const int still_ticks = static_cast<int>(std::round(params->wander.restless_s / 0.1));
  Action a;
  for (int t = 0; t < still_ticks; ++t) {
    a = c.tick(p);
    ASSERT_EQ(a.left_wheel_mps, a.right_wheel_mps) << t;
  }
  a = c.tick(p);
  const double spin = params->wander.restless_turn_fraction * BodyLimits{}.max_wheel_speed_mps;
  EXPECT_DOUBLE_EQ(std::abs(a.right_wheel_mps - a.left_wheel_mps), 2 * spin);
  EXPECT_DOUBLE_EQ(a.left_wheel_mps + a.right_wheel_mps, 0.0);  // in place
}

// A robot creeping at 10% of top speed (as one braking at a wall it faces
// square does) stands still when still_fraction is above 10%, not below.
TEST(Wander, CreepingUnderStillFractionCountsAsStandingStill) {
  const auto spins_within = [](double still_fraction, int ticks) {
    const auto params = params_with_overrides({{"wander",
                                                {{"forward_fraction", 0.1},
                                                 {"turn_jitter_fraction", 0.0},
                                                 {"still_fraction", still_fraction}}}});
    Controller c(params, BodyLimits{}, 4);
    for (int t = 0; t < ticks; ++t) {
      const Action a = c.tick(Perception{});
      if (a.left_wheel_mps != a.right_wheel_mps) return t;
    }
    return -1;
  };
  EXPECT_EQ(spins_within(0.05, 200), -1);
  const int restless_ticks =
      static_cast<int>(std::round(default_params()->wander.restless_s / 0.1));
  EXPECT_EQ(spins_within(0.15, 200), restless_ticks);
}

// Once restless, the turn takes the motors alone: obstacle echoes that make
// avoid turn the other way cannot cancel it (a spin merely added to the sum
// was balanced by avoid's turn facing an arena corner, and the robot stood
// there for the rest of the run). It keeps one direction for
// restless_turn_s x [0.5, 1.5), then the summed networks drive again.
TEST(Wander, RestlessTurnOverridesTheNetworksForItsDuration) {
  const auto params = params_with_overrides(
      {{"wander", {{"forward_fraction", 0.0}, {"turn_jitter_fraction", 0.0}}}});
  const double spin = params->wander.restless_turn_fraction * BodyLimits{}.max_wheel_speed_mps;
  const auto spinning = [&](const Action& a) {
    return a.left_wheel_mps == -a.right_wheel_mps && std::abs(a.right_wheel_mps) == spin;
  };
  for (const std::uint64_t seed : {1, 2, 3, 4, 5, 6}) {
    Controller c(params, BodyLimits{}, seed);
    Action a;
    for (int t = 0; t < 100 && !spinning(a); ++t) a = c.tick(Perception{});
    ASSERT_TRUE(spinning(a)) << seed;
    const double direction = a.right_wheel_mps;
    Perception echoes;  // avoid now turns and brakes
    echoes.sonar_left_m = 0.6;
    echoes.sonar_right_m = 0.7;
    int turning_ticks = 1;
    for (a = c.tick(echoes); spinning(a) && turning_ticks < 100; a = c.tick(echoes)) {
      ++turning_ticks;
      EXPECT_EQ(a.right_wheel_mps, direction) << seed;
      EXPECT_EQ(c.snapshot().behaviour_output[index_of(Behaviour::wander)].right_mps, direction);
      EXPECT_NE(c.snapshot().behaviour_output[index_of(Behaviour::obstacle_avoid)].left_mps, 0.0);
    }
    const double turn_s = turning_ticks * 0.1;
    EXPECT_GE(turn_s, 0.5 * params->wander.restless_turn_s - 1e-9) << seed;
    EXPECT_LE(turn_s, 1.5 * params->wander.restless_turn_s + 0.1 + 1e-9) << seed;
    // After the turn, the networks' sum drives: avoid's own turn and brake
    // (wander is 0 here), clamped to the wheels' limit, not the spin.
    const MotorOutput avoid = c.snapshot().behaviour_output[index_of(Behaviour::obstacle_avoid)];
    const double max = BodyLimits{}.max_wheel_speed_mps;
    EXPECT_NEAR(a.left_wheel_mps, std::clamp(avoid.left_mps, -max, max), 1e-12) << seed;
    EXPECT_NEAR(a.right_wheel_mps, std::clamp(avoid.right_mps, -max, max), 1e-12) << seed;
  }
}

TEST(Determinism, SameSeedSameActionsDifferentSeedDifferentWander) {
  Controller a(default_params(), BodyLimits{}, 42), b(default_params(), BodyLimits{}, 42),
      other(default_params(), BodyLimits{}, 43);
  Perception p;
  bool differs = false;
  for (int t = 0; t < 100; ++t) {
    const Action x = a.tick(p), y = b.tick(p), z = other.tick(p);
    EXPECT_EQ(x.left_wheel_mps, y.left_wheel_mps);
    EXPECT_EQ(x.right_wheel_mps, y.right_wheel_mps);
    differs = differs || x.left_wheel_mps != z.left_wheel_mps;
  }
  EXPECT_TRUE(differs);
}

TEST(Snapshot, ReportsEveryGlandsActivationAndConcentration) {
  Controller c(default_params(), BodyLimits{}, 1);
  Perception p;
  p.sonar_right_m = 0.6;  // obstacle nearness 0.6 over 1.5 m
  c.tick(p);
  const Snapshot& s = c.snapshot();
  const GlandParams& obstacle = default_params()->glands[0];
  ASSERT_EQ(obstacle.name, "obstacle");
  const double alpha = obstacle.alpha, beta = obstacle.beta;
  EXPECT_EQ(s.gland_count, 6u);
  EXPECT_DOUBLE_EQ(s.activation[0], 0.6);
  const double c1 = alpha * 0.6 / (1.0 + 0.0);  // eq. 6 from c = 0
  EXPECT_DOUBLE_EQ(s.concentration[0], c1);
  c.tick(p);
  EXPECT_DOUBLE_EQ(c.snapshot().concentration[0], beta * c1 + alpha * 0.6 / (1.0 + c1));
  static_assert(std::is_trivially_copyable_v<Snapshot>);
}

TEST(Pickup, ApproachesGripsAndSucceeds) {
  Controller c(certain_params(), BodyLimits{}, 1);
  Perception p = with_blob({}, BlobKind::rubbish, 0.0, 0.7);
  Action a = c.tick(p);
  EXPECT_EQ(c.snapshot().active_fap, Fap::pickup);
  EXPECT_EQ(a.gripper, GripperCommand::hold);
  EXPECT_GT(a.left_wheel_mps, 0.0);
  // The rubbish leaves the camera's view: the pattern continues regardless.
  a = c.tick(Perception{});
  EXPECT_EQ(c.snapshot().active_fap, Fap::pickup);
  // In reach: close the gripper, wheels still.
  a = c.tick(with_blob({}, BlobKind::rubbish, 0.05, 0.3));
  EXPECT_EQ(a.gripper, GripperCommand::close);
  EXPECT_EQ(a.left_wheel_mps, 0.0);
  Perception after;
  after.carrying = true;
  after.last_gripper = AttemptOutcome::succeeded;
  c.tick(after);
  EXPECT_EQ(c.snapshot().ended_fap, Fap::pickup);
  EXPECT_TRUE(c.snapshot().ended_success);
  EXPECT_EQ(c.snapshot().active_fap, Fap::none);
  c.tick(after);
  EXPECT_EQ(c.snapshot().ended_fap, Fap::none);
}

// After a pickup, wander looks around: it turns in place (the restless turn,
// overriding the networks) until the bin comes into view, at most
// look_around_s. Carrying with the bin out of view for look_around_every_s, it
// looks again; with the bin in view it does not. A lit beacon is not the bin.
TEST(Wander, LooksAroundAfterAPickupAndAgainWhileTheBinIsOutOfView) {
  const auto params = certain_params();
  const WanderParams& w = params->wander;
  ASSERT_GT(w.look_around_s, 0.0);
  ASSERT_GT(w.look_around_every_s, 0.0);
  const double spin = w.restless_turn_fraction * BodyLimits{}.max_wheel_speed_mps;
  const auto spinning = [&](const Action& a) {
    return a.left_wheel_mps == -a.right_wheel_mps && std::abs(a.right_wheel_mps) == spin;
  };
  const auto pick_up = [&](Controller& c) {
    ASSERT_EQ(c.tick(with_blob({}, BlobKind::rubbish, 0.0, 0.3)).gripper, GripperCommand::close);
  };
  Perception carrying;
  carrying.carrying = true;
  carrying.last_gripper = AttemptOutcome::succeeded;
  // Picks up, then carries seeing `view`: the ticks of the first look, then of
  // driving until the next look starts.
  struct LookThenDrive {
    int look_ticks = 0;
    int drive_ticks = 0;
  };
  const auto look_then_drive = [&](Perception view) {
    Controller c(params, BodyLimits{}, 5);
    pick_up(c);
    view.carrying = true;
    view.last_gripper = AttemptOutcome::succeeded;
    Action a = c.tick(view);
    EXPECT_EQ(c.snapshot().ended_fap, Fap::pickup);
    view.last_gripper = AttemptOutcome::none;
    LookThenDrive n;
    for (; spinning(a) && n.look_ticks < 1000; a = c.tick(view)) ++n.look_ticks;
    for (; !spinning(a) && n.drive_ticks < 1000; a = c.tick(view)) ++n.drive_ticks;
    return n;
  };

  // Nothing in view: a whole look, then driving, then another look.
  const LookThenDrive blind = look_then_drive({});
  EXPECT_EQ(blind.look_ticks, static_cast<int>(std::ceil(w.look_around_s / 0.1 - 1e-9)));
  EXPECT_NEAR(blind.drive_ticks * 0.1, w.look_around_every_s, 0.15);

  // The bin comes into view during the look: the turn stops at once, and no
  // new look starts while it stays in view.
  Controller d(params, BodyLimits{}, 5);
  pick_up(d);
  ASSERT_TRUE(spinning(d.tick(carrying)));
  const Perception bin_ahead = [&] {
    Perception p = with_blob({}, BlobKind::bin, 0.1, 5.0);
    p.carrying = true;
    return p;
  }();
  for (int t = 0; t < 200; ++t) EXPECT_FALSE(spinning(d.tick(bin_ahead))) << t;

  // A lit beacon in view is not the bin: the look runs its whole length, and
  // following the beacon for look_around_every_s starts another.
  const LookThenDrive beacon = look_then_drive(with_blob({}, BlobKind::beacon, 0.1, 4.0));
  EXPECT_EQ(beacon.look_ticks, blind.look_ticks);
  EXPECT_NEAR(beacon.drive_ticks * 0.1, w.look_around_every_s, 0.15);
}

TEST(Pickup, FailedGripEndsAsFailedAndIsRestimulatedAtOnce) {
  Controller c(certain_params(), BodyLimits{}, 1);
  const Perception reach = with_blob({}, BlobKind::rubbish, 0.0, 0.3);
  EXPECT_EQ(c.tick(reach).gripper, GripperCommand::close);
  Perception failed = reach;
  failed.last_gripper = AttemptOutcome::failed;
  c.tick(failed);
  EXPECT_EQ(c.snapshot().ended_fap, Fap::pickup);
  EXPECT_FALSE(c.snapshot().ended_success);
  c.tick(reach);
  EXPECT_EQ(c.snapshot().active_fap, Fap::pickup);
}

TEST(Pickup, ZeroSuccessProbabilityFailsWithoutClosing) {
  Controller c(certain_params(0.0), BodyLimits{}, 1);
  const Action a = c.tick(with_blob({}, BlobKind::rubbish, 0.0, 0.3));
  EXPECT_EQ(a.gripper, GripperCommand::hold);
  EXPECT_EQ(c.snapshot().ended_fap, Fap::pickup);
  EXPECT_FALSE(c.snapshot().ended_success);
}

TEST(Pickup, SuccessProbabilityIsDrawnFromTheRobotsRng) {
  int closes = 0;
  const int attempts = 2000;
  Controller c(certain_params(0.3), BodyLimits{}, 77);
  const Perception reach = with_blob({}, BlobKind::rubbish, 0.0, 0.3);
  Perception failed = reach;
  failed.last_gripper = AttemptOutcome::failed;
  for (int i = 0; i < attempts; ++i) {
    if (c.tick(reach).gripper == GripperCommand::close) {
      ++closes;
      c.tick(failed);  // ends the attempt
    }
  }
  EXPECT_NEAR(static_cast<double>(closes) / attempts, 0.3, 0.04);
}

TEST(Pickup, TimesOutAsFailed) {
  Controller c(certain_params(), BodyLimits{}, 1);
  // Off to the side and never in reach (the perception does not change).
  const Perception p = with_blob({}, BlobKind::rubbish, 1.2, 0.6);
  const double timeout_s = default_params()->pickup.timeout_s;
  const int ticks = static_cast<int>(std::round(timeout_s / BodyLimits{}.tick_s));
  for (int t = 0; t < ticks; ++t) {
    c.tick(p);
    ASSERT_EQ(c.snapshot().ended_fap, Fap::none) << t;
  }
  c.tick(p);
  EXPECT_EQ(c.snapshot().ended_fap, Fap::pickup);
  EXPECT_FALSE(c.snapshot().ended_success);
}

TEST(Drop, ApproachesTheBinOpensAndSucceeds) {
  Controller c(certain_params(), BodyLimits{}, 1);
  Perception carrying;
  carrying.carrying = true;
  Action a = c.tick(with_blob(carrying, BlobKind::bin, -0.2, 0.9));
  EXPECT_EQ(c.snapshot().active_fap, Fap::drop);
  EXPECT_TRUE(a.beacon_on);
  EXPECT_GT(a.left_wheel_mps, a.right_wheel_mps);  // bin to the right
  a = c.tick(with_blob(carrying, BlobKind::bin, 0.0, 0.3));
  EXPECT_EQ(a.gripper, GripperCommand::open);
  Perception after = with_blob({}, BlobKind::bin, 0.0, 0.3);
  after.last_gripper = AttemptOutcome::succeeded;
  c.tick(after);
  EXPECT_EQ(c.snapshot().ended_fap, Fap::drop);
  EXPECT_TRUE(c.snapshot().ended_success);
  c.tick(with_blob({}, BlobKind::bin, 0.0, 0.3));
  EXPECT_EQ(c.snapshot().active_fap, Fap::none);  // nothing left to drop
}

TEST(Drop, TurnsInPlaceForTurnAfterSecondsAfterASuccessfulDrop) {
  // default.json: turn_after_s 2.6, so 26 ticks of equal and opposite wheels
  // (whatever the networks would do), then the networks drive again.
  const auto params = certain_params();
  ASSERT_DOUBLE_EQ(params->drop.turn_after_s, 2.6);
  Controller c(params, BodyLimits{}, 1);
  Perception p = with_blob({}, BlobKind::bin, 0.0, 0.3);
  p.carrying = true;
  ASSERT_EQ(c.tick(p).gripper, GripperCommand::open);
  Perception after;
  after.last_gripper = AttemptOutcome::succeeded;
  Action a = c.tick(after);
  ASSERT_TRUE(c.snapshot().ended_success);
  int turning = 0;
  while (a.left_wheel_mps == -a.right_wheel_mps && a.left_wheel_mps != 0.0 && turning < 100) {
    ++turning;
    a = c.tick(Perception{});
  }
  EXPECT_EQ(turning, 26);
  // A failed drop does not turn.
  Controller failed(params, BodyLimits{}, 1);
  failed.tick(p);
  Perception missed = p;
  missed.last_gripper = AttemptOutcome::failed;
  const Action f = failed.tick(missed);
  EXPECT_FALSE(failed.snapshot().ended_success);
  EXPECT_NE(f.left_wheel_mps, -f.right_wheel_mps);
}

TEST(Drop, FailedDropEndsAsFailed) {
  Controller c(certain_params(), BodyLimits{}, 1);
  Perception p = with_blob({}, BlobKind::bin, 0.0, 0.3);
  p.carrying = true;
  EXPECT_EQ(c.tick(p).gripper, GripperCommand::open);
  p.last_gripper = AttemptOutcome::failed;
  c.tick(p);
  EXPECT_EQ(c.snapshot().ended_fap, Fap::drop);
  EXPECT_FALSE(c.snapshot().ended_success);
}

TEST(Refractory, AFailedPatternRestartsOnlyAfterItsRefractoryTime) {
  auto params = params_with_overrides(
      {{"faps", {{"pickup", {{"success_probability", 0.0}, {"refractory_s", 2.0}}}}}});
  Controller c(params, BodyLimits{}, 1);
  const Perception p = with_blob({}, BlobKind::rubbish, 0.0, 0.2);  // in reach
  c.tick(p);
  ASSERT_EQ(c.snapshot().ended_fap, Fap::pickup);  // attempted and failed at once
  ASSERT_FALSE(c.snapshot().ended_success);
  int resting_ticks = 0;
  while (c.tick(p), c.snapshot().ended_fap != Fap::pickup) ++resting_ticks;
  // 2 s at 10 Hz: the pattern was not stimulated during the 19 ticks in between.
  EXPECT_EQ(resting_ticks, 19);
}

TEST(Recharge, DocksChargesUntilFullAndUndocks) {
  Controller c(certain_params(), BodyLimits{}, 1);
  Perception p = with_blob({}, BlobKind::charger, 0.1, 1.2);
  p.battery_fraction = 0.2;
  c.tick(p);
  EXPECT_EQ(c.snapshot().active_fap, Fap::recharge);
  p.blobs[0].distance_m = 0.4;
  Action a = c.tick(p);
  EXPECT_TRUE(a.dock);
  p.last_dock = AttemptOutcome::succeeded;
  p.docked = true;
  for (double battery = 0.2; battery < 0.94; battery += 0.01) {
    p.battery_fraction = battery;
    a = c.tick(p);
    p.last_dock = AttemptOutcome::none;
    ASSERT_EQ(c.snapshot().active_fap, Fap::recharge) << battery;
    EXPECT_EQ(a.left_wheel_mps, 0.0);
    EXPECT_EQ(a.right_wheel_mps, 0.0);
    EXPECT_FALSE(a.undock);
  }
  // Charging is not subject to the approach timeout.
  for (int t = 0; t < 500; ++t) c.tick(p);
  EXPECT_EQ(c.snapshot().active_fap, Fap::recharge);
  p.battery_fraction = 0.96;
  a = c.tick(p);
  EXPECT_TRUE(a.undock);
  EXPECT_EQ(c.snapshot().ended_fap, Fap::recharge);
  EXPECT_TRUE(c.snapshot().ended_success);
}

TEST(Recharge, FailedDockEndsAsFailed) {
  Controller c(certain_params(), BodyLimits{}, 1);
  Perception p = with_blob({}, BlobKind::charger, 0.0, 0.4);
  p.battery_fraction = 0.1;
  EXPECT_TRUE(c.tick(p).dock);
  p.last_dock = AttemptOutcome::failed;
  c.tick(p);
  EXPECT_EQ(c.snapshot().ended_fap, Fap::recharge);
  EXPECT_FALSE(c.snapshot().ended_success);
}

TEST(Recharge, NotStimulatedWithAHealthyBattery) {
  Controller c(certain_params(), BodyLimits{}, 1);
  Perception p = with_blob({}, BlobKind::charger, 0.0, 0.4);
  p.battery_fraction = 0.8;
  EXPECT_FALSE(c.tick(p).dock);
  EXPECT_EQ(c.snapshot().active_fap, Fap::none);
}

}  // namespace
}  // namespace endoswarm::controller

// The behaviours that are not networks (controller/src/behaviours.cpp), by
// their formulas: what each taxis network sees, the responses they are trained
// towards, wander, the patterns' approach and the yield to a nearer robot.
#include "endoswarm/controller/behaviours.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "controller/perception_support.hpp"

namespace endoswarm::controller {
namespace {

using test::with_blob;

constexpr double pi = std::numbers::pi;

std::array<double, 3> inputs_of(Taxis taxis, const Perception& p, double range_m) {
  std::array<double, 3> x = {-9, -9, -9};
  EXPECT_TRUE(taxis_inputs(taxis, p, range_m, x)) << taxis_name(taxis);
  return x;
}

TEST(BehaviourInputs, ObstacleAvoidSeesEachSonarsNearness) {
  Perception p;
  p.sonar_left_m = 0.3;
  p.sonar_right_m = 2.0;  // beyond the range: 0
  const auto x = inputs_of(Taxis::obstacle_avoid, p, 1.2);
  EXPECT_DOUBLE_EQ(x[0], 0.75);
  EXPECT_EQ(x[1], 0.0);
  EXPECT_EQ(x[2], -9.0);  // two inputs only
}

TEST(BehaviourInputs, EachTaxisSeesTheNearestBlobOfItsKind) {
  Perception p = with_blob({}, BlobKind::rubbish, 0.3, 4.0);
  p = with_blob(p, BlobKind::robot, -0.5, 3.0);
  p = with_blob(p, BlobKind::robot, 0.2, 1.0);  // the nearer robot, though listed later
  p = with_blob(p, BlobKind::charger, 1.0, 9.0);
  p = with_blob(p, BlobKind::beacon, -1.0, 2.0);
  for (const Taxis t : {Taxis::separation, Taxis::cohesion}) {
    const auto x = inputs_of(t, p, 2.0);
    EXPECT_EQ(x[0], std::sin(0.2));
    EXPECT_EQ(x[1], std::cos(0.2));
    EXPECT_EQ(x[2], 0.5);
  }
  EXPECT_EQ(inputs_of(Taxis::seek_rubbish, p, 8.0)[2], 0.5);
  EXPECT_EQ(inputs_of(Taxis::seek_power, p, 6.0)[2], 1.0);  // 9 m of 6: clamped to 1
  // No bin in view: seek_bin follows the lit beacon; a bin, once seen, wins.
  EXPECT_EQ(inputs_of(Taxis::seek_bin, p, 4.0)[0], std::sin(-1.0));
  p = with_blob(p, BlobKind::bin, 0.4, 3.0);
  EXPECT_EQ(inputs_of(Taxis::seek_bin, p, 4.0)[0], std::sin(0.4));
  EXPECT_EQ(inputs_of(Taxis::seek_bin, p, 4.0)[2], 0.75);
}

TEST(BehaviourInputs, AnAbsentStimulusLeavesTheInputsUntouched) {
  std::array<double, 3> x = {7, 7, 7};
  const Perception bins_only = with_blob({}, BlobKind::bin, 0.0, 1.0);
  for (const Taxis t : {Taxis::obstacle_avoid, Taxis::separation, Taxis::cohesion,
                        Taxis::seek_rubbish, Taxis::seek_power})
    EXPECT_FALSE(taxis_inputs(t, bins_only, 1.0, x)) << taxis_name(t);
  EXPECT_FALSE(taxis_inputs(Taxis::seek_bin, Perception{}, 1.0, x));
  EXPECT_EQ(x, (std::array<double, 3>{7, 7, 7}));
}

TEST(BehaviourTargets, ObstacleAvoidTurnsAwayFromTheNearerEchoAndBrakes) {
  // Left echo at nearness 0.5: turn = 1.5 (0 - 0.5) - 0.4 * 0.5 = -0.95 (right),
  // forward = -0.45 * 0.5.
  const std::array<double, 2> left_echo = {0.5, 0.0};
  const WheelFractions w = target_response(Taxis::obstacle_avoid, left_echo);
  EXPECT_DOUBLE_EQ(w.left, -0.225 + 0.95);
  EXPECT_DOUBLE_EQ(w.right, -0.225 - 0.95);
  // A wall straight ahead turns right (the tie-breaking bias), the turn clamped to 1.
  const std::array<double, 2> wall = {1.0, 1.0};
  const WheelFractions b = target_response(Taxis::obstacle_avoid, wall);
  EXPECT_DOUBLE_EQ(b.left, -0.45 + 0.4);
  EXPECT_DOUBLE_EQ(b.right, -0.45 - 0.4);
  const std::array<double, 2> far_right = {0.0, 1.0};
  const WheelFractions r = target_response(Taxis::obstacle_avoid, far_right);
  EXPECT_DOUBLE_EQ(r.left, -0.45 - 1.0);  // 1.5 - 0.4 = 1.1, clamped to 1 (left)
  EXPECT_DOUBLE_EQ(r.right, -0.45 + 1.0);
}

TEST(BehaviourTargets, SeparationRetreatsTheFasterTheNearer) {
  // A neighbour at bearing asin(0.6) (cos 0.8), a quarter of the range away.
  const std::array<double, 3> x = {0.6, 0.8, 0.25};
  const WheelFractions w = target_response(Taxis::separation, x);
  EXPECT_DOUBLE_EQ(w.left, 0.75 * (-0.48 + 0.48));
  EXPECT_DOUBLE_EQ(w.right, 0.75 * (-0.48 - 0.48));
  const std::array<double, 3> at_range = {0.6, 0.8, 1.0};
  const WheelFractions none = target_response(Taxis::separation, at_range);
  EXPECT_EQ(std::abs(none.left) + std::abs(none.right), 0.0);
}

TEST(BehaviourTargets, AttractionSteersToTheBearingWithItsStrength) {
  const std::array<double, 3> ahead_mid = {0.0, 1.0, 0.5};
  const WheelFractions seek = target_response(Taxis::seek_rubbish, ahead_mid);
  EXPECT_DOUBLE_EQ(seek.left, 0.7 * 0.5);  // strength 0.4 + 0.6 * 0.5
  EXPECT_DOUBLE_EQ(seek.right, 0.7 * 0.5);
  const WheelFractions cohere = target_response(Taxis::cohesion, ahead_mid);
  EXPECT_DOUBLE_EQ(cohere.left, 0.5 * 0.5);  // strength x[2]
  const std::array<double, 3> touching = {0.0, 1.0, 0.0};
  EXPECT_EQ(target_response(Taxis::cohesion, touching).left, 0.0);
  EXPECT_DOUBLE_EQ(target_response(Taxis::seek_bin, touching).left, 0.4 * 0.5);  // the floor
  // A target at 30 degrees to the left: turn 1.5 (pi / 6) / pi = 0.25.
  const std::array<double, 3> left30 = {0.5, std::cos(pi / 6), 1.0};
  const WheelFractions l = target_response(Taxis::seek_power, left30);
  EXPECT_NEAR(l.right - l.left, 2 * 0.25, 1e-12);
  EXPECT_NEAR(l.right + l.left, 2 * 0.5 * std::cos(pi / 6), 1e-12);
  // Behind, to the right: the turn saturates at 0.5 and there is no forward drive.
  const std::array<double, 3> behind_right = {-0.5, -std::cos(pi / 6), 1.0};
  const WheelFractions br = target_response(Taxis::seek_power, behind_right);
  EXPECT_DOUBLE_EQ(br.left, 0.5);
  EXPECT_DOUBLE_EQ(br.right, -0.5);
}

TEST(BehaviourWander, RandomWalkTurnIsClampedAndDampedByHormone) {
  WanderParams w;
  w.forward_fraction = 0.5;
  w.turn_jitter_fraction = 0.1;
  w.turn_max_fraction = 0.25;
  w.hormone_damping = 2.0;
  std::mt19937_64 rng(5), same(5);
  double turn = 0.0;
  for (int t = 0; t < 200; ++t) {
    const double before = turn;
    const double jitter = w.turn_jitter_fraction * (2.0 * uniform01(same) - 1.0);
    const WheelFractions f = wander(w, 1.5, turn, rng);
    EXPECT_EQ(turn, std::clamp(before + jitter, -0.25, 0.25));
    EXPECT_DOUBLE_EQ(f.left, 0.25 * (0.5 - turn));  // damping 1 / (1 + 2 * 1.5)
    EXPECT_DOUBLE_EQ(f.right, 0.25 * (0.5 + turn));
  }
  double still = 0.0;
  w.turn_jitter_fraction = 0.0;
  const WheelFractions undamped = wander(w, -3.0, still, rng);  // negative: no damping
  EXPECT_EQ(undamped.left, 0.5);
  EXPECT_EQ(undamped.right, 0.5);
}

TEST(BehaviourApproach, SlowsNearTheTargetFacesItFirstAndStopsShortOfAnEcho) {
  ApproachParams a;  // speed 0.3, turn gain 0.6, slow within 0.5 m, stop at 0.15 m
  const WheelFractions far = approach(a, 0.0, 3.0, 5.0);
  EXPECT_DOUBLE_EQ(far.left, 0.3);
  EXPECT_DOUBLE_EQ(far.right, 0.3);
  const WheelFractions near = approach(a, 0.0, 0.25, 5.0);
  EXPECT_DOUBLE_EQ(near.left, 0.3 * 0.5);
  const WheelFractions crawl = approach(a, 0.0, 0.01, 5.0);
  EXPECT_DOUBLE_EQ(crawl.left, 0.3 * 0.2);  // never slower than a fifth
  // Bearing 60 degrees left: turn 0.6 * pi / 3 clamped to 0.3; forward scaled by cos^2 = 1/4.
  const WheelFractions side = approach(a, pi / 3, 3.0, 5.0);
  EXPECT_NEAR(side.left, 0.3 * 0.25 - 0.3, 1e-12);
  EXPECT_NEAR(side.right, 0.3 * 0.25 + 0.3, 1e-12);
  const WheelFractions behind = approach(a, 0.75 * pi, 3.0, 5.0);
  EXPECT_DOUBLE_EQ(behind.left + behind.right, 0.0);  // turns in place
  // An echo at 0.225 m: halfway between stop (0.15) and twice it; at 0.15 m none.
  EXPECT_DOUBLE_EQ(approach(a, 0.0, 3.0, 0.225).left, 0.3 * 0.5);
  EXPECT_EQ(approach(a, 0.0, 3.0, 0.15).left, 0.0);
  a.stop_sonar_m = 0.0;  // no stop
  EXPECT_DOUBLE_EQ(approach(a, 0.0, 3.0, 0.0).left, 0.3);
}

TEST(BehaviourYield, ARobotBetweenThisOneAndTheTargetIsNearerIt) {
  const Blob target{BlobKind::bin, 0.0, 1.0};
  const Perception between = with_blob({}, BlobKind::robot, 0.1, 0.6);
  EXPECT_TRUE(robot_nearer_target(between, target, 0.8));
  EXPECT_FALSE(robot_nearer_target(between, target, 0.5));  // beyond yield_m
  EXPECT_FALSE(robot_nearer_target(between, target, 0.0));  // disabled
  // Beside this robot, about as far from the target as it is: not nearer.
  EXPECT_FALSE(robot_nearer_target(with_blob({}, BlobKind::robot, pi / 2, 0.5), target, 0.8));
  // Not a robot: a piece of rubbish in the way does not count.
  EXPECT_FALSE(robot_nearer_target(with_blob({}, BlobKind::rubbish, 0.0, 0.5), target, 0.8));
}

}  // namespace
}  // namespace endoswarm::controller

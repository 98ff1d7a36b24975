// The world's sensors, actuators, battery and crashes against known geometry.
#include "endoswarm/sim/world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "test_scenarios.hpp"

namespace endoswarm::sim {
namespace {

using controller::Action;
using controller::AttemptOutcome;
using controller::BlobKind;
using controller::GripperCommand;

constexpr double pi = std::numbers::pi;
constexpr double sonar_angle_rad = 12 * pi / 180;

using test::count_events;
using test::room;
using test::run_ticks;

TEST(Sonar, RangeToAnObstacleFace) {
  World w(room(), 1, 1);
  w.place_robot(0, 2.0, 5.0, 0.0);
  const auto p = w.sense(0);
  // Sonar origin at the front edge (x = 2.225); the obstacle's west face is at x = 4.5.
  const double expected_m = (4.5 - 2.225) / std::cos(sonar_angle_rad);
  EXPECT_NEAR(p.sonar_left_m, expected_m, 1e-3);
  EXPECT_NEAR(p.sonar_right_m, expected_m, 1e-3);
  EXPECT_DOUBLE_EQ(p.sonar_max_m, 5.0);
}

TEST(Sonar, RangeToTheArenaWallAndNothingInRange) {
  World w(room(), 1, 1);
  w.place_robot(0, 5.0, 8.0, pi / 2);
  const auto p = w.sense(0);
  EXPECT_NEAR(p.sonar_left_m, (10.0 - 8.225) / std::cos(sonar_angle_rad), 1e-3);
  EXPECT_NEAR(p.sonar_right_m, (10.0 - 8.225) / std::cos(sonar_angle_rad), 1e-3);
  w.place_robot(0, 2.0, 2.0, 0.0);  // the east wall is 7.9 m away along the rays
  EXPECT_DOUBLE_EQ(w.sense(0).sonar_left_m, 5.0);
  EXPECT_DOUBLE_EQ(w.sense(0).sonar_right_m, 5.0);
  w.place_robot(0, 9.75, 2.0, 0.0);  // 2.5 cm from the wall: below the minimum range
  EXPECT_DOUBLE_EQ(w.sense(0).sonar_left_m, 0.1);
}

TEST(Sonar, CornerMountedRaysMissANarrowObstacleHeadOn) {
  // world1's mount: each sonar at a front corner, pointing 12 degrees outwards.
  // Something little wider than the robot straight ahead (here a robot crossing
  // broadside, 0.45 m wide, 0.9 m ahead) is seen by neither ray (the paper's
  // section 3.2.3: obstacles smaller than a robot are missed head on); a wall is.
  auto d = test::room_document();
  d["sonar"]["lateral_offset_m"] = 0.19;
  World w(load_scenario(d), 2, 1);
  w.place_robot(0, 2.0, 2.0, 0.0);
  w.place_robot(1, 3.125, 2.0, pi / 2);  // its near side at x = 2.935, 0.71 m from the front
  EXPECT_DOUBLE_EQ(w.sense(0).sonar_left_m, 5.0);
  EXPECT_DOUBLE_EQ(w.sense(0).sonar_right_m, 5.0);
  w.place_robot(0, 2.0, 2.0, pi);  // facing the west wall at x = 0
  const double along = (2.0 - 0.225) / std::cos(sonar_angle_rad);
  EXPECT_NEAR(w.sense(0).sonar_left_m, along, 1e-3);
  EXPECT_NEAR(w.sense(0).sonar_right_m, along, 1e-3);
}

TEST(Sonar, SeesAnotherRobot) {
  World w(room(), 2, 1);
  w.place_robot(0, 2.0, 2.0, 0.0);
  w.place_robot(1, 2.9, 2.0, 0.0);  // its rear edge at x = 2.675
  EXPECT_NEAR(w.sense(0).sonar_left_m, 0.45 / std::cos(sonar_angle_rad), 1e-3);
}

// The sonars clip their rays against the static geometry and the other robots'
// boxes; these pin the distances they report to the millimetre and below.
TEST(Sonar, RangeToACircleOnOneRayOnly) {
  // A circle of radius 0.3 m centred on the left ray, 2 m from the sonar at (2.225, 2).
  const double cx = 2.225 + 2.0 * std::cos(sonar_angle_rad),
               cy = 2.0 + 2.0 * std::sin(sonar_angle_rad);
  World w(room({{"obstacles", {{{"shape", "circle"}, {"center_m", {cx, cy}}, {"radius_m", 0.3}}}}}),
          1, 1);
  w.place_robot(0, 2.0, 2.0, 0.0);
  const auto p = w.sense(0);
  EXPECT_NEAR(p.sonar_left_m, 1.7, 1e-6);
  // The right ray passes 2 sin(24 deg) = 0.81 m from the centre; the east wall is 7.9 m away.
  EXPECT_DOUBLE_EQ(p.sonar_right_m, 5.0);
}

TEST(Sonar, RangeToSlantedPolygonFaces) {
  // A diamond (a square turned 45 degrees) with its west corner at (4, 2), straight
  // ahead: each ray meets the face through that corner at 45 degrees, the left one
  // y - x = -2 after (x0 - y0 - 2) / (sin a - cos a) from the sonar at (x0, y0).
  World w(room({{"obstacles",
                 {{{"shape", "polygon"},
                   {"vertices_m", {{4.0, 2.0}, {4.5, 1.5}, {5.0, 2.0}, {4.5, 2.5}}}}}}}),
          1, 1);
  w.place_robot(0, 2.0, 2.0, 0.0);
  const auto p = w.sense(0);
  const double expected_m = 1.775 / (std::cos(sonar_angle_rad) - std::sin(sonar_angle_rad));
  EXPECT_NEAR(expected_m, 2.30448, 1e-5);
  EXPECT_NEAR(p.sonar_left_m, expected_m, 1e-6);
  EXPECT_NEAR(p.sonar_right_m, expected_m, 1e-6);
}

TEST(Sonar, RangeToABinWall) {
  World w(room(), 1, 1);
  w.place_robot(0, 5.0, 8.5, pi);  // facing the bin's east wall (outer face x = 2.6)
  const auto p = w.sense(0);
  const double expected_m = (4.775 - 2.6) / std::cos(sonar_angle_rad);
  EXPECT_NEAR(p.sonar_left_m, expected_m, 1e-6);
  EXPECT_NEAR(p.sonar_right_m, expected_m, 1e-6);
}

TEST(Sonar, SeesARobotBroadsideAndMissesItsCorner) {
  World w(room(), 2, 1);
  w.place_robot(0, 2.0, 2.0, 0.0);
  // Broadside 1.4 m ahead: its west side at x = 3.21 spans y 1.775 to 2.225, and
  // both rays cross x = 3.21 at 2 -/+ 0.985 tan(12 deg) = 2 -/+ 0.209.
  w.place_robot(1, 3.4, 2.0, pi / 2);
  auto p = w.sense(0);
  EXPECT_NEAR(p.sonar_left_m, 0.985 / std::cos(sonar_angle_rad), 1e-6);
  EXPECT_NEAR(p.sonar_right_m, 0.985 / std::cos(sonar_angle_rad), 1e-6);
  // 0.1 m further the rays pass it (2 +/- 0.23 > 0.225): the east wall is beyond 5 m.
  w.place_robot(1, 3.5, 2.0, pi / 2);
  p = w.sense(0);
  EXPECT_DOUBLE_EQ(p.sonar_left_m, 5.0);
  EXPECT_DOUBLE_EQ(p.sonar_right_m, 5.0);
  // The robot that looks is not seen by its own sonars, nor is one behind it.
  w.place_robot(1, 1.3, 2.0, 0.0);
  p = w.sense(0);
  EXPECT_DOUBLE_EQ(p.sonar_left_m, 5.0);
  EXPECT_DOUBLE_EQ(p.sonar_right_m, 5.0);
}

TEST(Camera, SeesWhatIsInRangeAndFieldOfViewNearestFirst) {
  World w(room(), 1, 1);
  w.place_robot(0, 2.0, 5.0, 0.0);
  // In view at 2.01 m; hidden by the obstacle; 90 degrees to the left.
  w.set_rubbish({{4.0, 5.2}, {7.0, 5.0}, {2.0, 7.0}});
  const auto p = w.sense(0);
  ASSERT_EQ(p.blob_count, 2u);
  EXPECT_EQ(p.blobs[0].kind, BlobKind::rubbish);
  EXPECT_NEAR(p.blobs[0].distance_m, std::hypot(2.0, 0.2), 1e-5);
  EXPECT_NEAR(p.blobs[0].bearing_rad, std::atan2(0.2, 2.0), 1e-5);
  EXPECT_EQ(p.blobs[1].kind, BlobKind::charger);  // (8.5, 8.5): 28 degrees left, 7.38 m
  EXPECT_NEAR(p.blobs[1].distance_m, std::hypot(6.5, 3.5), 1e-5);
  EXPECT_GT(p.blobs[1].bearing_rad, 0);
}

TEST(Camera, EdgesOfTheFieldOfViewInEveryDirection) {
  // Rubbish 2 m away at 29.9 and 30.1 degrees either side, and at 10 degrees
  // left: the first three are seen with their exact bearings, the 30.1s are not,
  // whichever way the robot faces (its view's grid cells change with heading).
  for (const double heading_deg : {0.0, 45.0, 90.0, 150.0, 180.0, 235.0, 270.0, 330.0}) {
    SCOPED_TRACE(heading_deg);
    const double heading = heading_deg * pi / 180;
    World w(room(), 1, 1);
    w.place_robot(0, 3.0, 3.0, heading);
    std::vector<std::array<double, 2>> rubbish;
    for (const double deg : {29.9, -29.9, 10.0, 30.1, -30.1}) {
      const double a = heading + deg * pi / 180;
      rubbish.push_back({3.0 + 2.0 * std::cos(a), 3.0 + 2.0 * std::sin(a)});
    }
    w.set_rubbish(rubbish);
    const auto p = w.sense(0);
    std::vector<double> bearings_deg;
    for (std::size_t b = 0; b < p.blob_count; ++b)
      if (p.blobs[b].kind == BlobKind::rubbish) {
        EXPECT_NEAR(p.blobs[b].distance_m, 2.0, 1e-6);
        bearings_deg.push_back(p.blobs[b].bearing_rad * 180 / pi);
      }
    std::sort(bearings_deg.begin(), bearings_deg.end());
    ASSERT_EQ(bearings_deg.size(), 3u);
    // Box2D keeps the heading in a float: within 1e-4 degrees.
    EXPECT_NEAR(bearings_deg[0], -29.9, 1e-4);
    EXPECT_NEAR(bearings_deg[1], 10.0, 1e-4);
    EXPECT_NEAR(bearings_deg[2], 29.9, 1e-4);
  }
}

TEST(Camera, RangeLimit) {
  World w(room(), 1, 1);
  w.place_robot(0, 0.6, 2.0, 0.0);
  w.set_rubbish({{8.5, 2.0}, {9.5, 2.3}});  // 7.9 m and 8.9 m away
  const auto p = w.sense(0);
  ASSERT_EQ(p.blob_count, 1u);
  EXPECT_NEAR(p.blobs[0].distance_m, 7.9, 1e-5);
}

TEST(Camera, BinSeenThroughItsOpeningButHiddenByAnObstacle) {
  World w(room(), 1, 1);
  w.place_robot(0, 1.5, 6.0, pi / 2);
  auto p = w.sense(0);
  ASSERT_GE(p.blob_count, 1u);
  EXPECT_EQ(p.blobs[0].kind, BlobKind::bin);
  EXPECT_NEAR(p.blobs[0].distance_m, 2.5, 1e-5);
  EXPECT_NEAR(p.blobs[0].bearing_rad, 0.0, 1e-5);
  // From the far side of the obstacle, looking straight at the bin.
  w.place_robot(0, 7.0, 3.5, std::atan2(5.0, -5.5));
  p = w.sense(0);
  for (std::size_t i = 0; i < p.blob_count; ++i) EXPECT_NE(p.blobs[i].kind, BlobKind::bin);
}

TEST(Camera, ABinsOwnWallsHideItUnlessTheScenarioSeesThroughThem) {
  // East of the bin, looking west at its centre: the line of sight crosses
  // the bin's east wall (x = 2.6), not its opening.
  const auto bin_seen = [](const nlohmann::json& patch) {
    World w(room(patch), 1, 1);
    w.place_robot(0, 4.0, 8.5, pi);
    const auto p = w.sense(0);
    for (std::size_t i = 0; i < p.blob_count; ++i)
      if (p.blobs[i].kind == BlobKind::bin) return p.blobs[i].distance_m;
    return -1.0;
  };
  EXPECT_NEAR(bin_seen(nlohmann::json::object()), 2.5, 1e-5);  // the default: transparent
  EXPECT_NEAR(bin_seen({{"camera", {{"bin_seen_through_walls", true}}}}), 2.5, 1e-5);
  EXPECT_EQ(bin_seen({{"camera", {{"bin_seen_through_walls", false}}}}), -1.0);
  // Through the opening it is still seen.
  World w(room({{"camera", {{"bin_seen_through_walls", false}}}}), 1, 1);
  w.place_robot(0, 1.5, 6.0, pi / 2);
  const auto p = w.sense(0);
  ASSERT_GE(p.blob_count, 1u);
  EXPECT_EQ(p.blobs[0].kind, BlobKind::bin);
  EXPECT_THROW(room({{"camera", {{"bin_seen_through_walls", "no"}}}}), ValidationError);
}

TEST(Camera, OtherRobotsAndLitBeacons) {
  World w(room(), 2, 1);
  w.place_robot(0, 2.0, 2.0, 0.0);
  w.place_robot(1, 4.0, 2.0, 0.0);
  auto p = w.sense(0);
  ASSERT_EQ(p.blob_count, 1u);
  EXPECT_EQ(p.blobs[0].kind, BlobKind::robot);
  Action beacon;
  beacon.beacon_on = true;
  run_ticks(w, 1, beacon);
  p = w.sense(0);
  ASSERT_EQ(p.blob_count, 2u);
  EXPECT_EQ(p.blobs[0].kind, BlobKind::robot);
  EXPECT_EQ(p.blobs[1].kind, BlobKind::beacon);
  EXPECT_NEAR(p.blobs[1].distance_m, 2.0, 1e-5);
}

TEST(Battery, DrainsWithTimeAndDistance) {
  World w(room(), 1, 1);
  w.place_robot(0, 2.0, 2.0, 0.0);
  run_ticks(w, 100);  // 10 s idle at 2 W
  EXPECT_NEAR(w.robot(0).battery_j, 4000.0 - 20.0, 1e-9);
  EXPECT_NEAR(w.robot(0).battery_fraction, 3980.0 / 4000.0, 1e-12);
  Action forward;
  forward.left_wheel_mps = forward.right_wheel_mps = 0.5;
  // 5 s: accelerate at 1 m/s^2 to 0.5 m/s, then cruise.
  std::vector<Event> events;
  const std::vector<Action> actions(1, forward);
  for (int i = 0; i < 50; ++i) w.step(actions, events);
  const double distance_m = w.robot(0).distance_m;
  EXPECT_NEAR(distance_m, 0.5 * 5.0 - 0.125, 0.01);
  EXPECT_NEAR(w.robot(0).x_m, 2.0 + distance_m, 1e-3);
  EXPECT_NEAR(w.robot(0).y_m, 2.0, 1e-3);  // no drift
  EXPECT_NEAR(w.robot(0).battery_j, 4000.0 - 2.0 * 15.0 - 10.0 * distance_m, 1e-6);
}

TEST(Battery, RechargesOnlyWhileDocked) {
  World w(room(), 1, 1);
  w.place_robot(0, 5.0, 8.0, 0.0);
  w.set_battery(0, 1000.0);
  Action dock;
  dock.dock = true;
  auto events = run_ticks(w, 1, dock);  // too far from the charger
  EXPECT_EQ(count_events(events, EventKind::dock, false), 1);
  EXPECT_EQ(w.sense(0).last_dock, AttemptOutcome::failed);
  EXPECT_FALSE(w.robot(0).docked);
  w.place_robot(0, 8.5, 7.9, pi / 2);
  w.set_battery(0, 1000.0);
  events = run_ticks(w, 1, dock);
  EXPECT_EQ(count_events(events, EventKind::dock, true), 1);
  EXPECT_TRUE(w.robot(0).docked);
  EXPECT_EQ(w.sense(0).last_dock, AttemptOutcome::succeeded);
  events = run_ticks(w, 99);  // 100 ticks docked in all: (40 W - 2 W) x 10 s
  EXPECT_NEAR(w.robot(0).battery_j, 1000.0 + 38.0 * 10.0, 1e-6);
  EXPECT_TRUE(w.sense(0).docked);
  Action undock;
  undock.undock = true;
  events = run_ticks(w, 1, undock);
  EXPECT_EQ(count_events(events, EventKind::undock, true), 1);
  run_ticks(w, 10);
  EXPECT_NEAR(w.robot(0).battery_j, 1380.0 - 2.0 * 1.1, 1e-6);
  EXPECT_EQ(w.robot(0).recharges, 1);
}

TEST(Battery, EmptyStopsTheRobotForGood) {
  World w(room(), 1, 1);
  w.place_robot(0, 2.0, 2.0, 0.0);
  w.set_battery(0, 0.1);
  Action forward;
  forward.left_wheel_mps = forward.right_wheel_mps = 0.5;
  auto events = run_ticks(w, 1, forward);
  EXPECT_EQ(count_events(events, EventKind::battery_empty, true), 1);
  EXPECT_TRUE(w.robot(0).battery_empty);
  const double x = w.robot(0).x_m;
  events = run_ticks(w, 20, forward);
  EXPECT_TRUE(events.empty());
  EXPECT_DOUBLE_EQ(w.robot(0).x_m, x);
}

TEST(Gripper, PickupAndDropChangeCountsExactlyOnce) {
  World w(room(), 1, 1);
  w.place_robot(0, 2.0, 2.0, 0.0);
  w.set_rubbish({{2.35, 2.0}});
  Action close, open;
  close.gripper = GripperCommand::close;
  open.gripper = GripperCommand::open;
  auto events = run_ticks(w, 1, close);
  EXPECT_EQ(count_events(events, EventKind::pickup, true), 1);
  EXPECT_TRUE(w.robot(0).carrying);
  EXPECT_TRUE(w.free_rubbish().empty());
  EXPECT_EQ(w.sense(0).last_gripper, AttemptOutcome::succeeded);
  events = run_ticks(w, 1, close);  // already holding one
  EXPECT_EQ(count_events(events, EventKind::pickup, false), 1);
  // Dropped outside the bin: the piece falls to the floor.
  events = run_ticks(w, 1, open);
  EXPECT_EQ(count_events(events, EventKind::drop, false), 1);
  EXPECT_FALSE(w.robot(0).carrying);
  EXPECT_EQ(w.free_rubbish().size(), 1u);
  EXPECT_EQ(w.collected(), 0);
  run_ticks(w, 1, close);
  EXPECT_TRUE(w.robot(0).carrying);
  // Inside the bin: collected once, by this robot.
  w.place_robot(0, 1.5, 8.5, 0.0);
  events = run_ticks(w, 1, open);
  EXPECT_EQ(count_events(events, EventKind::drop, true), 1);
  EXPECT_EQ(w.collected(), 1);
  EXPECT_EQ(w.robot(0).collected, 1);
  events = run_ticks(w, 1, open);
  EXPECT_EQ(count_events(events, EventKind::drop, false), 1);
  EXPECT_EQ(w.collected(), 1);
  EXPECT_TRUE(w.free_rubbish().empty());
}

TEST(Gripper, NothingWithinReach) {
  World w(room(), 1, 1);
  w.place_robot(0, 2.0, 2.0, 0.0);
  w.set_rubbish({{2.8, 2.0}, {1.7, 2.0}, {2.3, 2.5}});  // too far, behind, beside
  Action close;
  close.gripper = GripperCommand::close;
  const auto events = run_ticks(w, 1, close);
  EXPECT_EQ(count_events(events, EventKind::pickup, false), 1);
  EXPECT_EQ(w.free_rubbish().size(), 3u);
}

TEST(Crash, DrivingIntoAnObstacleDisablesTheRobot) {
  World w(room(), 1, 1);
  w.place_robot(0, 3.5, 5.0, 0.0);
  Action forward;
  forward.left_wheel_mps = forward.right_wheel_mps = 0.5;
  auto events = run_ticks(w, 40, forward);
  EXPECT_EQ(count_events(events, EventKind::crash, true), 1);
  EXPECT_TRUE(w.robot(0).crashed);
  EXPECT_NEAR(w.robot(0).x_m, 4.5 - 0.225, 0.02);
  const double x = w.robot(0).x_m;
  Action back;
  back.left_wheel_mps = back.right_wheel_mps = -0.5;
  run_ticks(w, 20, back);
  EXPECT_DOUBLE_EQ(w.robot(0).x_m, x);
}

TEST(Crash, TwoRobotsMeetingHeadOnBothCrash) {
  World w(room(), 2, 1);
  w.place_robot(0, 1.0, 3.0, 0.0);
  w.place_robot(1, 3.0, 3.0, pi);
  Action forward;
  forward.left_wheel_mps = forward.right_wheel_mps = 0.5;
  const auto events = run_ticks(w, 40, forward);
  EXPECT_EQ(count_events(events, EventKind::crash, true), 2);
  EXPECT_TRUE(w.robot(0).crashed);
  EXPECT_TRUE(w.robot(1).crashed);
}

TEST(Crash, AContactIsACrashOnlyOnceItLastsStuckSeconds) {
  Action forward, back;
  forward.left_wheel_mps = forward.right_wheel_mps = 0.5;
  back.left_wheel_mps = back.right_wheel_mps = -0.5;
  // stuck_s 2: touching the obstacle for under a second and backing off is a
  // contact, not a crash ...
  World brief(room({{"crash", {{"policy", "disable"}, {"stall_s", 5.0}, {"stuck_s", 2.0}}}}), 1, 1);
  brief.place_robot(0, 3.5, 5.0, 0.0);
  int ticks = 0;
  std::vector<Event> events;
  const std::vector<Action> go(1, forward), away(1, back);
  while (brief.robot(0).contacts == 0 && ticks++ < 100) brief.step(go, events);
  ASSERT_EQ(brief.robot(0).contacts, 1);
  for (int i = 0; i < 5; ++i) brief.step(go, events);  // 0.5 s pushing
  for (int i = 0; i < 20; ++i) brief.step(away, events);
  EXPECT_EQ(count_events(events, EventKind::crash, true), 0);
  EXPECT_FALSE(brief.robot(0).crashed);
  EXPECT_LT(brief.robot(0).x_m, 4.5 - 0.225 - 0.3);  // it drove away
  // ... pushing on for 2 s disables it; with stuck_s 0 the first touch does.
  World stuck(room({{"crash", {{"policy", "disable"}, {"stall_s", 5.0}, {"stuck_s", 2.0}}}}), 1, 1);
  stuck.place_robot(0, 3.5, 5.0, 0.0);
  events = run_ticks(stuck, 60, forward);
  EXPECT_EQ(count_events(events, EventKind::crash, true), 1);
  EXPECT_TRUE(stuck.robot(0).crashed);
  World first(room({{"crash", {{"policy", "disable"}, {"stall_s", 5.0}, {"stuck_s", 0.0}}}}), 1, 1);
  first.place_robot(0, 3.5, 5.0, 0.0);
  ticks = 0;
  events.clear();
  while (first.robot(0).contacts == 0 && ticks++ < 100) first.step(go, events);
  EXPECT_TRUE(first.robot(0).crashed);
  EXPECT_EQ(count_events(events, EventKind::crash, true), 1);
}

TEST(Crash, OnlyTheRobotThatPushesCrashes) {
  // stuck_s 2: robot 1 stands still (commands nothing) while robot 0 drives
  // into it for 4 s. Robot 0 is stalled and crashes; robot 1 is not.
  World w(room({{"crash", {{"policy", "disable"}, {"stall_s", 5.0}, {"stuck_s", 2.0}}}}), 2, 1);
  w.place_robot(0, 1.0, 3.0, 0.0);
  w.place_robot(1, 2.0, 3.0, pi / 2);
  Action forward, still;
  forward.left_wheel_mps = forward.right_wheel_mps = 0.5;
  const std::vector<Action> actions{forward, still};
  std::vector<Event> events;
  for (int i = 0; i < 60; ++i) w.step(actions, events);
  EXPECT_GE(w.robot(1).contacts, 1);  // it was touched ...
  EXPECT_FALSE(w.robot(1).crashed);   // ... but never pushed
  EXPECT_TRUE(w.robot(0).crashed);
  EXPECT_EQ(count_events(events, EventKind::crash, true), 1);
}

TEST(Crash, StallAndRecoverPolicy) {
  World w(room({{"crash", {{"policy", "stall_and_recover"}, {"stall_s", 1.0}}}}), 1, 1);
  w.place_robot(0, 3.5, 5.0, 0.0);
  Action forward, back;
  forward.left_wheel_mps = forward.right_wheel_mps = 0.5;
  back.left_wheel_mps = back.right_wheel_mps = -0.5;
  auto events = run_ticks(w, 40, forward);
  EXPECT_EQ(count_events(events, EventKind::crash, true), 1);
  EXPECT_FALSE(w.robot(0).crashed);
  const double x = w.robot(0).x_m;
  run_ticks(w, 30, back);
  EXPECT_LT(w.robot(0).x_m, x - 0.5);
}

TEST(Rubbish, PlacedInFreeSpaceFromTheSeed) {
  const auto world1 = find_builtin_scenario("world1");
  World a(world1, 5, 7), b(world1, 5, 7), c(world1, 5, 8);
  const auto pieces = a.free_rubbish();
  ASSERT_EQ(pieces.size(), 20u);
  EXPECT_EQ(pieces, b.free_rubbish());
  EXPECT_NE(pieces, c.free_rubbish());
  // Every piece keeps the 0.3 m clearance from walls, the bin and obstacles.
  const auto& doc = scenario_document(*world1);
  for (const auto& p : pieces) {
    EXPECT_GT(p[0], 0.3);
    EXPECT_LT(p[0], 15.7);
    EXPECT_GT(p[1], 0.3);
    EXPECT_LT(p[1], 15.7);
    // Outside the bin's square, which is solid walls or drop zone.
    const auto bin = doc["bins"][0]["center_m"];
    EXPECT_TRUE(std::abs(p[0] - bin[0].get<double>()) > 1.1 ||
                std::abs(p[1] - bin[1].get<double>()) > 1.1);
    for (const auto& o : doc["obstacles"]) {
      if (o["shape"] == "circle") {
        EXPECT_GE(std::hypot(p[0] - o["center_m"][0].get<double>(),
                             p[1] - o["center_m"][1].get<double>()),
                  o["radius_m"].get<double>() + 0.3);
      } else if (o["shape"] == "rectangle" && !o.contains("angle_deg")) {
        const double dx =
            std::abs(p[0] - o["center_m"][0].get<double>()) - o["size_m"][0].get<double>() / 2;
        const double dy =
            std::abs(p[1] - o["center_m"][1].get<double>()) - o["size_m"][1].get<double>() / 2;
        EXPECT_GE(std::hypot(std::max(dx, 0.0), std::max(dy, 0.0)), 0.3 - 1e-9);
      }
    }
  }
}

TEST(World, RobotsStartByTheBinWithoutTouching) {
  World w(find_builtin_scenario("world1"), 7, 3);
  for (int i = 0; i < 7; ++i) {
    EXPECT_LT(std::hypot(w.robot(i).x_m - 8.0, w.robot(i).y_m - 8.0), 4.0);
    for (int k = 0; k < i; ++k)
      EXPECT_GE(std::hypot(w.robot(i).x_m - w.robot(k).x_m, w.robot(i).y_m - w.robot(k).y_m), 0.59);
  }
  EXPECT_THROW(World(find_builtin_scenario("world1"), 9, 3), ValidationError);
}

}  // namespace
}  // namespace endoswarm::sim

// The sensors (sim/src/sensors.hpp) on a world state of known geometry: one
// sonar ray at a time, the camera's blobs, and what sense() copies from the
// robot's state. The world-level readings are in world_test.cpp.
#include "sensors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "test_scenarios.hpp"
#include "world_state.hpp"

namespace endoswarm::sim {
namespace {

using controller::AttemptOutcome;
using controller::BlobKind;
using controller::Perception;

constexpr double degrees = std::numbers::pi / 180;

TEST(Sonar, OneRayReadsTheDistanceToTheWallItFaces) {
  // Facing north at y = 7: the front edge at 7.225, the north wall at y = 10.
  WorldState state(test::room(), 1, 1);
  place_robot(state, 0, {5.0, 7.0}, std::numbers::pi / 2);
  EXPECT_NEAR(sonar_range_m(state, 0, 0.0, 0.0), 2.775, 1e-6);
  EXPECT_NEAR(sonar_range_m(state, 0, 20 * degrees, 0.0), 2.775 / std::cos(20 * degrees), 1e-6);
  EXPECT_NEAR(sonar_range_m(state, 0, -20 * degrees, 0.0), 2.775 / std::cos(20 * degrees), 1e-6);
  // A sonar mounted off the centre line sees the same wall at the same range.
  EXPECT_NEAR(sonar_range_m(state, 0, 0.0, 0.15), 2.775, 1e-6);
}

TEST(Sonar, TheMountsOffsetDecidesWhatARayMeets) {
  // Facing east at (2, 5.3): the 1 m obstacle at (5, 5) spans y 4.5 to 5.5, its
  // west face 2.275 m from the front edge. Rays leaving 0.1 m left (y = 5.4)
  // and 0.6 m right (y = 4.7) of the centre line meet it; rays 0.3 m left and
  // 0.9 m right pass it and see nothing within 5 m.
  WorldState state(test::room(), 1, 1);
  place_robot(state, 0, {2.0, 5.3}, 0.0);
  EXPECT_NEAR(sonar_range_m(state, 0, 0.0, 0.1), 2.275, 1e-6);
  EXPECT_NEAR(sonar_range_m(state, 0, 0.0, -0.6), 2.275, 1e-6);
  EXPECT_DOUBLE_EQ(sonar_range_m(state, 0, 0.0, 0.3), 5.0);
  EXPECT_DOUBLE_EQ(sonar_range_m(state, 0, 0.0, -0.9), 5.0);
}

TEST(Sonar, ReadsAreClampedToTheMinimumRange) {
  // The front edge 5 cm from the east wall: below min_range_m (0.1 m).
  WorldState state(test::room(), 1, 1);
  place_robot(state, 0, {9.725, 2.0}, 0.0);
  EXPECT_DOUBLE_EQ(sonar_range_m(state, 0, 0.0, 0.0), 0.1);
}

TEST(Sonar, AnotherRobotsBoxAndNotItsOwn) {
  // Robot 1 broadside 1 m ahead of robot 0: its west side at x = 3.035.
  WorldState state(test::room(), 2, 1);
  place_robot(state, 0, {2.0, 2.0}, 0.0);
  place_robot(state, 1, {3.225, 2.0}, std::numbers::pi / 2);
  EXPECT_NEAR(sonar_range_m(state, 0, 0.0, 0.0), 3.035 - 2.225, 1e-6);
  // A sonar of robot 1 (facing north) mounted 0.3 m left, beyond its side,
  // cast back to the south-east across its own body: it ignores that body,
  // passes below robot 0 and reads the south wall (y = 0) 2.225 sqrt(2) m off.
  EXPECT_NEAR(sonar_range_m(state, 1, -3 * std::numbers::pi / 4, 0.3), 2.225 * std::sqrt(2.0),
              1e-5);
}

TEST(Camera, ABlobAtAKnownBearingAndDistance) {
  // Rubbish 3 m away, 20 degrees to the left of the heading (east) and 25
  // degrees to the right: the only things in the 60-degree view.
  WorldState state(test::room(), 1, 1);
  place_robot(state, 0, {2.0, 2.0}, 0.0);
  set_rubbish(state, {{2.0 + 3.0 * std::cos(20 * degrees), 2.0 + 3.0 * std::sin(20 * degrees)},
                      {2.0 + 2.5 * std::cos(-25 * degrees), 2.0 + 2.5 * std::sin(-25 * degrees)}});
  Perception p;
  camera_blobs(state, 0, p);
  ASSERT_EQ(p.blob_count, 2u);
  EXPECT_EQ(p.blobs[0].kind, BlobKind::rubbish);
  EXPECT_NEAR(p.blobs[0].distance_m, 2.5, 1e-9);
  EXPECT_NEAR(p.blobs[0].bearing_rad, -25 * degrees, 1e-9);
  EXPECT_EQ(p.blobs[1].kind, BlobKind::rubbish);
  EXPECT_NEAR(p.blobs[1].distance_m, 3.0, 1e-9);
  EXPECT_NEAR(p.blobs[1].bearing_rad, 20 * degrees, 1e-9);
}

TEST(Camera, AnOccluderHidesWhatLiesBehindIt) {
  // From (2, 5) facing east: a piece at (7, 5) lies behind the obstacle at
  // (5, 5); one at (4, 5.2) in front of it is seen (and so is the charger at
  // (8.5, 8.5), 28 degrees to the left).
  const auto rubbish_seen_m = [](const nlohmann::json& patch) {
    WorldState state(test::room(patch), 1, 1);
    place_robot(state, 0, {2.0, 5.0}, 0.0);
    set_rubbish(state, {{7.0, 5.0}, {4.0, 5.2}});
    Perception p;
    camera_blobs(state, 0, p);
    std::vector<double> distances_m;
    for (std::size_t b = 0; b < p.blob_count; ++b)
      if (p.blobs[b].kind == BlobKind::rubbish) distances_m.push_back(p.blobs[b].distance_m);
    return distances_m;
  };
  const auto behind = rubbish_seen_m(nlohmann::json::object());
  ASSERT_EQ(behind.size(), 1u);
  EXPECT_NEAR(behind[0], std::hypot(2.0, 0.2), 1e-9);
  // Without the obstacle both are seen.
  const auto open = rubbish_seen_m({{"obstacles", nlohmann::json::array()}});
  ASSERT_EQ(open.size(), 2u);
  EXPECT_NEAR(open[1], 5.0, 1e-9);
}

TEST(Camera, ALitBeaconIsABlobBesideItsRobotAndMaxBlobsCuts) {
  // Robot 1 two metres ahead with its beacon lit: a robot blob and a beacon
  // blob at the same place (robot first: ties go by kind). With max_blobs 2 a
  // third, farther blob (rubbish at 2.5 m) is left out.
  WorldState state(test::room({{"camera", {{"max_blobs", 2}}}}), 2, 1);
  place_robot(state, 0, {2.0, 2.0}, 0.0);
  place_robot(state, 1, {4.0, 2.0}, 0.0);
  set_rubbish(state, {{4.5, 2.0}});
  state.robots[1].beacon_on = true;
  Perception p;
  camera_blobs(state, 0, p);
  ASSERT_EQ(p.blob_count, 2u);
  EXPECT_EQ(p.blobs[0].kind, BlobKind::robot);
  EXPECT_EQ(p.blobs[1].kind, BlobKind::beacon);
  EXPECT_NEAR(p.blobs[1].distance_m, 2.0, 1e-6);
  EXPECT_NEAR(p.blobs[1].bearing_rad, 0.0, 1e-6);
}

TEST(Sonar, SenseReadsBothSonarsAndTheRobotsOwnState) {
  // Both sonars at the front centre, 12 degrees either side, facing the north wall.
  WorldState state(test::room(), 1, 1);
  place_robot(state, 0, {5.0, 7.0}, std::numbers::pi / 2);
  auto& r = state.robots[0];
  r.battery_fraction = 0.25;
  r.carrying = true;
  r.docked = true;
  r.last_gripper = AttemptOutcome::failed;
  r.last_dock = AttemptOutcome::succeeded;
  const Perception p = sense(state, 0);
  EXPECT_NEAR(p.sonar_left_m, 2.775 / std::cos(12 * degrees), 1e-6);
  EXPECT_NEAR(p.sonar_right_m, 2.775 / std::cos(12 * degrees), 1e-6);
  EXPECT_DOUBLE_EQ(p.sonar_max_m, 5.0);
  EXPECT_DOUBLE_EQ(p.battery_fraction, 0.25);
  EXPECT_TRUE(p.carrying);
  EXPECT_TRUE(p.docked);
  EXPECT_EQ(p.last_gripper, AttemptOutcome::failed);
  EXPECT_EQ(p.last_dock, AttemptOutcome::succeeded);
}

}  // namespace
}  // namespace endoswarm::sim

// The metrics recorder (sim/src/metrics.cpp): the grid nearest-neighbour
// search of more than 64 robots gives exactly the all-pairs minimum, and each
// tick's snapshots add up to the seconds, means and fractions of the document.
#include "metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "endoswarm/sim/scenario.hpp"
#include "scenario_model.hpp"
#include "test_scenarios.hpp"

namespace endoswarm::sim {
namespace {

using controller::Behaviour;
using controller::Fap;
using controller::Snapshot;

// The recorder searches a grid above this many robots, every pair up to it.
constexpr int all_pairs_max_robots = 64;
constexpr double crowd_arena_m = 30.0;

// A 30 m x 30 m room with start slots for a few hundred robots (200 robots
// make the search's cells exactly 3 m).
std::shared_ptr<const Scenario> crowd_room() {
  auto d = test::room_document();
  d["arena"]["width_m"] = d["arena"]["height_m"] = crowd_arena_m;
  d["start"]["areas"] = {{{"center_m", {20.0, 20.0}}, {"size_m", {16.0, 16.0}}}};
  return load_scenario(d);
}

// The mean over robots of the distance to the nearest other robot, from every pair.
double all_pairs_mean_nearest_m(const World& w) {
  const int n = w.robot_count();
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    double best2 = 1e300;
    for (int k = 0; k < n; ++k) {
      if (k == i) continue;
      const double dx = w.robot(i).x_m - w.robot(k).x_m, dy = w.robot(i).y_m - w.robot(k).y_m;
      best2 = std::min(best2, dx * dx + dy * dy);
    }
    sum += std::sqrt(best2);
  }
  return sum / n;
}

// What the recorder reports for the layout as it stands (its first sample).
double recorded_mean_nearest_m(const World& w) {
  return MetricsRecorder(w, 100).finish(w, {})["mean_nearest_neighbour_m"].get<double>();
}

void place_all(World& w, const std::vector<Vec2>& points) {
  for (int i = 0; i < w.robot_count(); ++i) w.place_robot(i, points[i].x, points[i].y, 0);
}

TEST(MetricsNearestNeighbour, GridSearchEqualsAllPairsOnRandomLayouts) {
  const auto scenario = crowd_room();
  for (const int robots : {all_pairs_max_robots + 1, 200}) {
    World w(scenario, robots, 1);
    std::mt19937_64 rng(static_cast<std::uint64_t>(robots));
    std::uniform_real_distribution<double> anywhere(0, crowd_arena_m), offset(-1, 1);
    for (int layout = 0; layout < 10; ++layout) {
      std::vector<Vec2> points;
      if (layout % 2 == 0) {  // uniform over the arena
        for (int i = 0; i < robots; ++i) points.push_back({anywhere(rng), anywhere(rng)});
      } else {  // a few tight clusters and gaps between them
        std::vector<Vec2> centres(3);
        for (auto& c : centres) c = {anywhere(rng), anywhere(rng)};
        for (int i = 0; i < robots; ++i) {
          const Vec2 c = centres[static_cast<std::size_t>(i) % centres.size()];
          points.push_back({std::clamp(c.x + offset(rng), 0.0, crowd_arena_m),
                            std::clamp(c.y + offset(rng), 0.0, crowd_arena_m)});
        }
      }
      place_all(w, points);
      EXPECT_EQ(recorded_mean_nearest_m(w), all_pairs_mean_nearest_m(w))
          << robots << " robots, layout " << layout;
    }
  }
}

TEST(MetricsNearestNeighbour, GridSearchEqualsAllPairsOnCellBordersAndArenaEdges) {
  World w(crowd_room(), 200, 1);  // cells of exactly 3 m
  std::vector<Vec2> points;
  // 121 robots on the corners of the cells, x and y = 0, 3, ..., 30 (the far
  // edges included), and 79 on the south borders 1.6 m east of a corner: the
  // nearest neighbour of each of those pairs, 1.4 m, lies across a border.
  for (int k = 0; k < 121; ++k) points.push_back({3.0 * (k % 11), 3.0 * (k / 11)});
  for (int k = 0; k < 79; ++k) points.push_back({3.0 * (k % 9) + 1.6, 3.0 * (k / 9)});
  place_all(w, points);
  const double recorded_m = recorded_mean_nearest_m(w);
  EXPECT_EQ(recorded_m, all_pairs_mean_nearest_m(w));
  EXPECT_LT(recorded_m, 2.5);
}

TEST(MetricsNearestNeighbour, CoincidentRobotsAreZeroApart) {
  World w(crowd_room(), 100, 1);
  std::vector<Vec2> points;
  for (int i = 0; i < 100; ++i) points.push_back({1.0 + 0.5 * (i / 2), 7.5});  // in pairs
  place_all(w, points);
  EXPECT_EQ(recorded_mean_nearest_m(w), 0.0);
  EXPECT_EQ(all_pairs_mean_nearest_m(w), 0.0);
}

// Two clusters in opposite corners and one robot alone in the middle: its
// nearest neighbour lies many rings of cells out.
TEST(MetricsNearestNeighbour, GridSearchReachesAFarNeighbour) {
  World w(crowd_room(), 101, 1);
  std::vector<Vec2> points;
  for (int i = 0; i < 100; ++i) {
    const double corner_m = i < 50 ? 0.5 : crowd_arena_m - 2.5;
    points.push_back({corner_m + 0.2 * (i % 10), corner_m + 0.4 * ((i % 50) / 10)});
  }
  points.push_back({15.0, 15.0});
  place_all(w, points);
  const double recorded_m = recorded_mean_nearest_m(w);
  EXPECT_EQ(recorded_m, all_pairs_mean_nearest_m(w));
  // 100 robots 0.2 m from a neighbour, one about 17.7 m from its nearest.
  EXPECT_GT(recorded_m, (100 * 0.2 + 15) / 101);
}

// Two robots of the 10 m room, one cell of coverage each, driven by hand-made
// snapshots for 10 s.
TEST(Metrics, SnapshotsAddUpToSecondsMeansAndFractions) {
  World w(load_scenario(test::room_document()), 2, 1);
  w.place_robot(0, 2.5, 2.5, 0);
  w.place_robot(1, 6.5, 2.5, 0);
  MetricsRecorder rec(w, 100, {"fear", "hunger"});
  Snapshot picking, seeking;
  picking.active_fap = Fap::pickup;
  picking.gland_count = seeking.gland_count = 2;
  picking.concentration = {0.2, 0.4};
  seeking.concentration = {0.6, 0.0};
  seeking.beacon_on = true;
  seeking.behaviour_output[controller::index_of(Behaviour::wander)] = {0.1, 0.1};
  seeking.behaviour_output[controller::index_of(Behaviour::seek_bin)] = {-0.2, 0.3};
  const std::vector<const Snapshot*> snapshots = {&picking, &seeking};
  const double tick_s = w.scenario().timing.tick_s;
  const int ticks = static_cast<int>(std::lround(10 / tick_s));
  for (int t = 0; t < ticks; ++t) rec.on_tick(w, snapshots);
  w.place_robot(1, 6.5, 8.5, 0);  // a third cell, seen at the next sample
  for (int t = 0; t < ticks; ++t) rec.on_tick(w, snapshots);

  const std::vector<Event> events = {{1.0, 0, EventKind::pickup, true},
                                     {2.0, 0, EventKind::pickup, false},
                                     {3.0, 1, EventKind::drop, false},
                                     {4.0, 1, EventKind::dock, true}};
  const auto m = rec.finish(w, events);
  EXPECT_NEAR(m["time_in_behaviour_s"]["pickup"].get<double>(), 20.0, 1e-9);
  EXPECT_NEAR(m["time_in_behaviour_s"]["networks"].get<double>(), 20.0, 1e-9);
  EXPECT_EQ(m["time_in_behaviour_s"]["drop"].get<double>(), 0.0);
  // Only the robot without a pattern has a dominant network: the largest |left| + |right|.
  EXPECT_NEAR(m["time_dominant_network_s"]["seek_bin"].get<double>(), 20.0, 1e-9);
  EXPECT_EQ(m["time_dominant_network_s"]["wander"].get<double>(), 0.0);
  EXPECT_NEAR(m["beacon_on_s"].get<double>(), 20.0, 1e-9);
  EXPECT_NEAR(m["mean_concentration"]["fear"].get<double>(), 0.4, 1e-12);
  EXPECT_NEAR(m["mean_concentration"]["hunger"].get<double>(), 0.2, 1e-12);
  EXPECT_EQ(m["docked_s"].get<double>(), 0.0);
  EXPECT_EQ(m["coverage_cell_m"].get<double>(), 1.0);
  EXPECT_EQ(m["coverage_fraction"].get<double>(), 3.0 / 100);  // 3 of 10 x 10 cells
  EXPECT_EQ(m["pickups"], (nlohmann::json{{"succeeded", 1}, {"failed", 1}}));
  EXPECT_EQ(m["drops"], (nlohmann::json{{"succeeded", 0}, {"failed", 1}}));
  EXPECT_EQ(m["per_robot"], (nlohmann::json{0, 0}));
  // A series point every 10 s: the nearest neighbour 4 m, then 7.2 m (4 and 6 apart).
  ASSERT_EQ(m["series"].size(), 2u);
  EXPECT_NEAR(m["series"][0]["t_s"].get<double>(), 10.0, 1e-9);
  EXPECT_EQ(m["series"][0]["mean_nearest_neighbour_m"].get<double>(), 4.0);
  EXPECT_EQ(m["series"][1]["mean_nearest_neighbour_m"].get<double>(), std::sqrt(52.0));
  EXPECT_EQ(m["series"][0]["coverage_fraction"].get<double>(), 2.0 / 100);
  EXPECT_EQ(m["series"][1]["coverage_fraction"].get<double>(), 3.0 / 100);
}

TEST(Metrics, OneRobotHasNoNearestNeighbour) {
  World w(load_scenario(test::room_document()), 1, 1);
  const auto m = MetricsRecorder(w, 100).finish(w, {});
  EXPECT_TRUE(m["mean_nearest_neighbour_m"].is_null());
  EXPECT_EQ(m["mean_concentration"], nlohmann::json::object());  // the FSM baseline: no glands
}

}  // namespace
}  // namespace endoswarm::sim

// The live view's wire format (service/frames.hpp): a WorldView and a Frame with
// known numbers give exactly the JSON the dashboard reads, rounding included;
// the document kept from frame to frame gives what a fresh one does; a real
// run's frames carry every field.
#include "service/frames.hpp"

#include <gtest/gtest.h>

#include <string>

#include "endoswarm/sim/run.hpp"
#include "endoswarm/sim/scenario.hpp"

namespace endoswarm::service {
namespace {

sim::WorldView tiny_world() {
  sim::WorldView world;
  world.scenario = "tiny";
  world.arena_width_m = 4.5;
  world.arena_height_m = 3.0;
  world.obstacles = {{.shape = sim::ObstacleView::Shape::circle,
                      .center_m = {1.0, 2.0},
                      .radius_m = 0.25,
                      .vertices_m = {}},
                     {.shape = sim::ObstacleView::Shape::polygon,
                      .vertices_m = {{0.0, 0.0}, {1.0, 0.0}, {0.5, 0.75}}}};
  world.bins = {{.center_m = {3.0, 1.0},
                 .size_m = 1.0,
                 .zone_min_m = {2.6, 0.6},
                 .zone_max_m = {3.4, 1.4},
                 .walls_m = {{{2.5, 0.5}, {3.5, 0.5}}}}};
  world.chargers = {{.center_m = {0.5, 2.5}, .radius_m = 0.3}};
  world.rubbish = {{1.123456789, 2.0}};
  world.robots = 2;
  world.robot_length_m = 0.4;
  world.robot_width_m = 0.3;
  world.glands = {"energy", "load"};
  return world;
}

sim::Frame two_robot_frame() {
  sim::Frame frame;
  frame.t_s = 12.345678;
  frame.collected = 4;
  frame.glands = {"energy", "load"};
  sim::RobotFrame first;
  first.x_m = 1.23456;
  first.y_m = 0.9876;
  first.theta_rad = 3.14159265;
  first.battery = 0.12345;
  first.carrying = true;
  first.docked = true;
  first.behaviour = controller::Fap::recharge;
  first.concentration[0] = 0.123456;
  first.concentration[1] = 0.987649;
  first.concentration[2] = 7.0;  // beyond the glands: not sent
  frame.robots = {first, sim::RobotFrame{}};
  frame.rubbish = {{1.0004, 2.9996}};
  return frame;
}

TEST(Frames, WorldViewGivesTheWorldMessageAtFullPrecision) {
  EXPECT_EQ(
      to_json(tiny_world()).dump(),
      R"({"arena":{"height_m":3.0,"width_m":4.5},)"
      R"("bin":{"center_m":[3.0,1.0],"size_m":1.0,"walls_m":[[[2.5,0.5],[3.5,0.5]]],)"
      R"("zone_max_m":[3.4,1.4],"zone_min_m":[2.6,0.6]},)"
      R"("bins":[{"center_m":[3.0,1.0],"size_m":1.0,"walls_m":[[[2.5,0.5],[3.5,0.5]]],)"
      R"("zone_max_m":[3.4,1.4],"zone_min_m":[2.6,0.6]}],)"
      R"("chargers":[{"center_m":[0.5,2.5],"radius_m":0.3}],"glands":["energy","load"],)"
      R"("obstacles":[{"center_m":[1.0,2.0],"radius_m":0.25,"shape":"circle"},)"
      R"({"shape":"polygon","vertices_m":[[0.0,0.0],[1.0,0.0],[0.5,0.75]]}],)"
      R"("robot_size_m":[0.4,0.3],"robots":2,"rubbish":[[1.123456789,2.0]],"scenario":"tiny"})");
}

TEST(Frames, AWorldWithoutBinsHasANullBin) {
  auto world = tiny_world();
  world.bins.clear();
  const auto json = to_json(world);
  EXPECT_TRUE(json["bin"].is_null());
  EXPECT_EQ(json["bins"], nlohmann::json::array());
}

TEST(Frames, FrameIsRoundedToWhatAViewerCanSee) {
  // 1 mm, 1 mrad, 0.1 % of battery, 1e-4 of a concentration; t_s exact.
  EXPECT_EQ(to_json(two_robot_frame()).dump(),
            R"({"collected":4,"robots":[)"
            R"({"battery":0.123,"beacon":false,"behaviour":"recharge","carrying":true,)"
            R"("crashed":false,"docked":true,"hormones":{"energy":0.1235,"load":0.9876},)"
            R"("id":0,"theta":3.142,"x":1.235,"y":0.988},)"
            R"({"battery":0.0,"beacon":false,"behaviour":"networks","carrying":false,)"
            R"("crashed":false,"docked":false,"hormones":{"energy":0.0,"load":0.0},)"
            R"("id":1,"theta":0.0,"x":0.0,"y":0.0}],)"
            R"("rubbish":[[1.0,3.0]],"t_s":12.345678})");
}

TEST(Frames, AFrameWithoutGlandsHasEmptyHormones) {
  auto frame = two_robot_frame();
  frame.glands.clear();
  const auto json = to_json(frame);
  EXPECT_EQ(json["robots"][0]["hormones"], nlohmann::json::object());
}

TEST(Frames, TheKeptDocumentGivesWhatAFreshOneDoes) {
  FrameJson kept;
  auto frame = two_robot_frame();
  EXPECT_EQ(kept.update(frame).dump(), to_json(frame).dump());
  // Numbers, flags and behaviours overwritten; rubbish grows, then shrinks.
  frame.t_s = 12.445678;
  frame.robots[1].x_m = -2.5;
  frame.robots[1].crashed = true;
  frame.robots[1].behaviour = controller::Fap::pickup;
  frame.robots[0].behaviour = controller::Fap::drop;
  frame.rubbish = {{0.5, 0.5}, {1.5, 1.5}, {2.5, 2.5}};
  EXPECT_EQ(kept.update(frame).dump(), to_json(frame).dump());
  frame.rubbish = {{1.5, 1.5}};
  EXPECT_EQ(kept.update(frame).dump(), to_json(frame).dump());
  // Other robots or glands: built again.
  frame.robots.push_back(sim::RobotFrame{});
  frame.glands = {"energy"};
  EXPECT_EQ(kept.update(frame).dump(), to_json(frame).dump());
  EXPECT_EQ(kept.update(frame)["robots"].size(), 3u);
}

// Keeps a real run's world and last frame as the service sends them.
class SerialisingObserver final : public sim::RunObserver {
 public:
  void on_world(const sim::WorldView& w) override { world = to_json(w); }
  void on_frame(const sim::Frame& f) override { frame = frames.update(f); }
  void on_event(const sim::Event&) override {}
  void on_progress(double) override {}
  nlohmann::json world, frame;
  FrameJson frames;
};

TEST(Frames, ARealRunsWorldAndFramesCarryEveryField) {
  sim::RunConfig config;
  config.scenario = sim::find_builtin_scenario("world1");
  config.robots = 2;
  config.duration_s = 2;
  SerialisingObserver o;
  sim::run(config, &o);
  for (const char* key : {"scenario", "arena", "obstacles", "bin", "bins", "chargers", "rubbish",
                          "robots", "robot_size_m", "glands"})
    EXPECT_TRUE(o.world.contains(key)) << key;
  EXPECT_EQ(o.world["robots"], 2);
  EXPECT_EQ(o.world["scenario"], "world1");
  ASSERT_EQ(o.frame["robots"].size(), 2u);
  const auto& robot = o.frame["robots"][1];
  for (const char* key : {"id", "x", "y", "theta", "carrying", "beacon", "battery", "behaviour",
                          "hormones", "docked", "crashed"})
    EXPECT_TRUE(robot.contains(key)) << key;
  EXPECT_EQ(robot["id"], 1);
  EXPECT_EQ(robot["hormones"].size(), o.world["glands"].size());
  EXPECT_DOUBLE_EQ(o.frame["t_s"].get<double>(), 2.0);
  EXPECT_TRUE(o.frame["rubbish"].is_array());
}

}  // namespace
}  // namespace endoswarm::service

// Scenario loading: the built-in worlds load; a bad document gets every problem
// listed with its JSON pointer path.
#include "endoswarm/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "test_scenarios.hpp"

namespace endoswarm::sim {
namespace {

std::vector<Problem> problems_of(const nlohmann::json& doc) {
  try {
    load_scenario(doc);
  } catch (const ValidationError& e) {
    return e.problems();
  }
  return {};
}

bool has_problem(const std::vector<Problem>& problems, const std::string& path) {
  return std::any_of(problems.begin(), problems.end(),
                     [&](const Problem& p) { return p.path == path; });
}

TEST(Scenario, BuiltinsLoad) {
  const auto names = builtin_scenario_names();
  EXPECT_EQ(names, (std::vector<std::string>{"large1000", "world1", "world1_paper", "world2"}));
  for (const auto& n : names) {
    const auto s = find_builtin_scenario(n);
    ASSERT_NE(s, nullptr) << n;
    EXPECT_EQ(scenario_name(*s), n);
    EXPECT_EQ(scenario_document(*s)["name"], n);
  }
  EXPECT_EQ(find_builtin_scenario("nope"), nullptr);
  EXPECT_EQ(scenario_document(*find_builtin_scenario("world1"))["rubbish"]["count"], 20);
  EXPECT_EQ(scenario_document(*find_builtin_scenario("world1"))["chargers"].size(), 3u);
}

TEST(Scenario, RoomLoads) {
  EXPECT_NO_THROW(load_scenario(test::room_document()));
}

TEST(Scenario, ListsEveryProblemWithItsPath) {
  auto d = test::room_document();
  d["colour"] = "red";                             // unknown field
  d["arena"]["width_m"] = "wide";                  // wrong type
  d["robot"]["length_m"] = -1.0;                   // negative size
  d["obstacles"].push_back({{"shape", "polygon"},  // concave
                            {"vertices_m", {{2, 6}, {4, 6}, {3, 6.5}, {4, 7.5}, {2, 7.5}}}});
  d["obstacles"].push_back({{"shape", "polygon"},  // nine vertices
                            {"vertices_m", nlohmann::json::array()}});
  for (int i = 0; i < 9; ++i)
    d["obstacles"][2]["vertices_m"].push_back({7 + std::cos(i * 0.69), 3 + std::sin(i * 0.69)});
  d["obstacles"].push_back({{"shape", "triangle"}});  // unknown shape
  d.erase("camera");                                  // missing section
  const auto problems = problems_of(d);
  EXPECT_TRUE(has_problem(problems, "/colour"));
  EXPECT_TRUE(has_problem(problems, "/arena/width_m"));
  EXPECT_TRUE(has_problem(problems, "/robot/length_m"));
  EXPECT_TRUE(has_problem(problems, "/obstacles/1/vertices_m"));
  EXPECT_TRUE(has_problem(problems, "/obstacles/2/vertices_m"));
  EXPECT_TRUE(has_problem(problems, "/obstacles/3/shape"));
  EXPECT_TRUE(has_problem(problems, "/camera"));
  EXPECT_GE(problems.size(), 7u);
}

TEST(Scenario, LayoutProblems) {
  auto d = test::room_document();
  d["obstacles"].push_back({{"shape", "circle"}, {"center_m", {9.9, 5}}, {"radius_m", 0.5}});
  d["chargers"].push_back({{"center_m", {5.2, 5.2}}, {"radius_m", 0.5}});
  d["obstacles"].push_back({{"shape", "rectangle"}, {"center_m", {3, 7}}, {"size_m", {0.1, 2}}});
  auto problems = problems_of(d);
  EXPECT_TRUE(has_problem(problems, "/obstacles/2")) << "narrower than a robot";
  d["obstacles"].erase(2);
  problems = problems_of(d);
  EXPECT_TRUE(has_problem(problems, "/obstacles/1")) << "outside the arena";
  EXPECT_TRUE(has_problem(problems, "/chargers/1")) << "overlaps obstacle 0";
}

TEST(Scenario, StartAreaMustBeFreeAndRubbishMustFit) {
  auto d = test::room_document();
  d["start"]["areas"][0]["center_m"] = {5.0, 5.0};
  EXPECT_TRUE(has_problem(problems_of(d), "/start/areas/0"));
  d = test::room_document();
  d["rubbish"]["count"] = 100000;
  EXPECT_TRUE(has_problem(problems_of(d), "/rubbish/count"));
}

TEST(Scenario, StartAreasMustNotOverlapEachOther) {
  // A second area beside the room's (x 0.5-3.5, y 0.5-3.5): overlapping it would
  // start robots of both on top of each other; touching it keeps them apart.
  auto d = test::room_document();
  d["start"]["areas"].push_back({{"center_m", {4.0, 2.0}}, {"size_m", {3.0, 3.0}}});
  const auto problems = problems_of(d);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].path, "/start/areas/1");
  EXPECT_NE(problems[0].message.find("start area 0"), std::string::npos) << problems[0].message;
  d["start"]["areas"][1]["center_m"] = {5.0, 2.0};
  const auto scenario = load_scenario(d);
  World world(scenario, 32, 1);  // both areas full: 4 x 4 places each
  EXPECT_GE(test::nearest_robot_distance_m(world), 0.7 - 1e-5);  // spacing_m, Box2D floats
}

TEST(Scenario, SonarMountBinMarkerAndStuckTimeAreChecked) {
  auto d = test::room_document();
  d["sonar"]["lateral_offset_m"] = 0.25;  // more than half the robot's 0.38 m width
  d["bins"][0]["marker"] = "door";
  d["crash"]["stuck_s"] = 61;
  const auto problems = problems_of(d);
  EXPECT_TRUE(has_problem(problems, "/sonar/lateral_offset_m"));
  EXPECT_TRUE(has_problem(problems, "/bins/0/marker"));
  EXPECT_TRUE(has_problem(problems, "/crash/stuck_s"));
  EXPECT_EQ(problems.size(), 3u);
  d["sonar"]["lateral_offset_m"] = 0.19;
  d["bins"][0]["marker"] = "entrance";
  d["crash"]["stuck_s"] = 2.0;
  EXPECT_TRUE(problems_of(d).empty());
}

TEST(Scenario, BinOverlappingAnObstacleIsAProblem) {
  auto d = test::room_document();
  d["bins"][0]["center_m"] = {5.0, 6.0};
  EXPECT_TRUE(has_problem(problems_of(d), "/bins/0"));
}

}  // namespace
}  // namespace endoswarm::sim

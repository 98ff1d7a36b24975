// large1000, the scale scenario: its 1000 robots start far enough apart to
// drive off, and only a small fraction of them crash early (before the spacing
// and crash rule were fixed, 863 of 1000 were disabled within 30 s, most in
// the first five seconds, packed into the start squares).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "endoswarm/sim/run.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "endoswarm/sim/world.hpp"
#include "test_scenarios.hpp"

namespace endoswarm::sim {
namespace {

// Crashed robots of 1000 in the first 30 s. Measured 6 to 20 (seeds 1, 5, 6,
// 7, 8; docs/scenarios.md); the bound leaves more than twice that margin.
constexpr int max_crashed_in_30_s = 50;  // 5 % of the swarm

TEST(Large1000, StartsAThousandRobotsAtLeastTheSpacingApart) {
  const auto scenario = find_builtin_scenario("large1000");
  const double spacing_m = scenario_document(*scenario)["start"]["spacing_m"];
  World world(scenario, 1000, 1);
  EXPECT_GE(test::nearest_robot_distance_m(world), spacing_m - 1e-5);  // Box2D floats
}

TEST(Large1000, FewRobotsCrashInTheFirst30Seconds) {
  RunConfig c;
  c.scenario = find_builtin_scenario("large1000");
  c.robots = 1000;
  c.duration_s = 30;
  c.seed = 1;
  c.checkpoints_s = {30};
  const auto metrics = run(c).metrics();
  const int crashed = metrics["crashed_robots"];
  EXPECT_LT(crashed, max_crashed_in_30_s) << "robots disabled by a crash in 30 s";
  EXPECT_GT(metrics["distance_m"].get<double>(), 1000 * 30 * 0.1)
      << "the swarm drives (a mean of at least 0.1 m/s)";
}

}  // namespace
}  // namespace endoswarm::sim

// The add-ons: each patch loads and changes what it names; all of them off
// over world1 and default.json are exactly the shipped world1_paper scenario
// and controller/params/paper.json.
#include "endoswarm/sim/addons.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "endoswarm/controller/params.hpp"
#include "endoswarm/sim/scenario.hpp"

namespace endoswarm::sim {
namespace {

RunConfig world1() {
  RunConfig c;
  c.scenario = find_builtin_scenario("world1");
  return c;
}

std::vector<const AddOn*> all_addons() {
  std::vector<const AddOn*> out;
  for (const auto& a : addons()) out.push_back(&a);
  return out;
}

TEST(AddOns, NamedOnceEachAndEveryPatchChangesWhatItNames) {
  std::set<std::string> names;
  for (const auto& a : addons()) {
    EXPECT_TRUE(names.insert(a.name).second) << a.name;
    EXPECT_FALSE(a.description.empty() || a.paper.empty()) << a.name;
    const auto off = with_addons_off(world1(), {&a});
    const auto& before = controller::params_document(*controller::default_params());
    // A scenario-only add-on leaves the parameters as they were (null: the defaults).
    const auto& after =
        controller::params_document(off.params ? *off.params : *controller::default_params());
    const bool params_differ = !a.params_patch.is_null() && before != after;
    const bool scenario_differs =
        !a.scenario_patch.is_null() &&
        scenario_document(*off.scenario) != scenario_document(*find_builtin_scenario("world1"));
    EXPECT_TRUE(params_differ || scenario_differs) << a.name;
  }
  EXPECT_EQ(names.size(), 9u);
}

TEST(AddOns, TheRingObstaclesApplyToWorld1Only) {
  RunConfig world2;
  world2.scenario = find_builtin_scenario("world2");
  for (const auto& a : addons())
    EXPECT_EQ(addon_applies(a, world2), a.name != "short_ring_obstacles") << a.name;
  const auto off = with_addons_off(world2, all_addons());
  EXPECT_EQ(scenario_document(*off.scenario)["obstacles"],
            scenario_document(*world2.scenario)["obstacles"]);
}

TEST(AddOns, AllOffAreThePaperParametersAndScenario) {
  const auto off = with_addons_off(world1(), all_addons());
  std::ifstream in(std::string(ENDOSWARM_SOURCE_DIR) + "/controller/params/paper.json");
  ASSERT_TRUE(in) << "controller/params/paper.json";
  auto paper = nlohmann::json::parse(in);
  auto params = controller::params_document(*off.params);
  // The note says what each file is; everything else is the same.
  paper["provenance"].erase("note");
  params["provenance"].erase("note");
  EXPECT_EQ(params, paper) << nlohmann::json::diff(params, paper).dump(1);
  auto scenario = scenario_document(*off.scenario);
  auto world1_paper = scenario_document(*find_builtin_scenario("world1_paper"));
  for (auto* d : {&scenario, &world1_paper}) {
    d->erase("name");
    d->erase("description");
  }
  EXPECT_EQ(scenario, world1_paper) << nlohmann::json::diff(scenario, world1_paper).dump(1);
}

}  // namespace
}  // namespace endoswarm::sim

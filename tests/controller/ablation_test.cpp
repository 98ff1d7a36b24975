// Ablation switches ("ablation" in the parameter file).
#include <gtest/gtest.h>

#include <cmath>

#include "endoswarm/controller/controller.hpp"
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

}  // namespace
}  // namespace endoswarm::controller

// End-to-end behaviour of one Controller on hand-made perceptions.
#include <gtest/gtest.h>

#include "endoswarm/controller/controller.hpp"
#include "endoswarm/controller/params.hpp"

namespace endoswarm::controller {
namespace {

TEST(ControllerSmoke, DefaultParamsLoadWithSixGlands) {
  const auto& params = default_params();
  ASSERT_TRUE(params);
  EXPECT_EQ(gland_names(*params).size(), 6u);
  EXPECT_EQ(params_document(*params).at("version"), 1);
}

TEST(ControllerSmoke, UnstimulatedRobotDrivesForward) {
  Controller c(default_params(), BodyLimits{}, 7);
  Perception p;
  Action a;
  for (int i = 0; i < 10; ++i) a = c.tick(p);
  EXPECT_GT(a.left_wheel_mps + a.right_wheel_mps, 0.2);
  EXPECT_EQ(c.snapshot().active_fap, Fap::none);
  EXPECT_FALSE(a.beacon_on);
}

}  // namespace
}  // namespace endoswarm::controller

// Each taxis of the default parameters turns the right way, scales with its
// hormone and has the distance dependence section 3.1.2 asks for.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "endoswarm/controller/behaviours.hpp"
#include "endoswarm/controller/network.hpp"
#include "endoswarm/controller/params.hpp"

namespace endoswarm::controller {
namespace {

// The default network of `taxis` on `perception` with its gland at concentration c.
WheelFractions respond(Taxis taxis, const Perception& perception, double c) {
  const Params& params = *default_params();
  const TaxisParams& tp = params.taxis(taxis);
  std::array<double, 3> x{};
  EXPECT_TRUE(taxis_inputs(taxis, perception, tp.range_m, std::span(x).first(tp.network.inputs)));
  std::vector<double> concentrations(params.glands.size(), 0.0);
  concentrations[tp.network.gland] = c;
  std::vector<double> scratch(network_scratch_size(tp.network, concentrations.size()));
  std::array<double, 2> out{};
  evaluate_network(tp.network, std::span(x).first(tp.network.inputs), concentrations, scratch, out);
  return {out[0], out[1]};
}

Perception seeing(BlobKind kind, double bearing_rad, double distance_m) {
  Perception p;
  p.blobs[0] = {kind, bearing_rad, distance_m};
  p.blob_count = 1;
  return p;
}

double turn_left(const WheelFractions& w) {
  return w.right - w.left;
}
double speed(const WheelFractions& w) {
  return std::abs(w.left) + std::abs(w.right);
}

TEST(Taxes, ObstacleOnTheLeftTurnsRightAndNearerIsMoreUrgent) {
  Perception p;
  p.sonar_left_m = 0.4;
  const WheelFractions w = respond(Taxis::obstacle_avoid, p, 1.0);
  EXPECT_GT(w.left - w.right, 0.3);  // left wheel faster: turn right
  Perception q;
  q.sonar_right_m = 0.4;
  EXPECT_GT(turn_left(respond(Taxis::obstacle_avoid, q, 1.0)), 0.15);
  Perception far = p;
  far.sonar_left_m = 1.0;
  EXPECT_GT(speed(w), speed(respond(Taxis::obstacle_avoid, far, 1.0)) + 0.2);
  // A wall straight ahead: brake (both wheels backwards).
  Perception wall;
  wall.sonar_left_m = wall.sonar_right_m = 0.3;
  const WheelFractions b = respond(Taxis::obstacle_avoid, wall, 1.0);
  EXPECT_LT(b.left + b.right, -0.5);
}

TEST(Taxes, SeparationRetreatsFromANeighbourFasterWhenNearer) {
  const WheelFractions w = respond(Taxis::separation, seeing(BlobKind::robot, 0.8, 0.3), 1.0);
  EXPECT_GT(w.left - w.right, 0.2);   // neighbour on the left: turn right
  EXPECT_LT(w.left + w.right, -0.1);  // and back off
  const WheelFractions right = respond(Taxis::separation, seeing(BlobKind::robot, -0.8, 0.3), 1.0);
  EXPECT_GT(turn_left(right), 0.2);
  EXPECT_GT(speed(w),
            speed(respond(Taxis::separation, seeing(BlobKind::robot, 0.8, 0.8), 1.0)) + 0.2);
}

TEST(Taxes, CohesionTurnsTowardANeighbourAndIsWeakerWhenNearer) {
  const WheelFractions w = respond(Taxis::cohesion, seeing(BlobKind::robot, 0.6, 2.5), 1.0);
  EXPECT_GT(turn_left(w), 0.15);
  EXPECT_GT(w.left + w.right, 0.3);  // towards it
  const WheelFractions near = respond(Taxis::cohesion, seeing(BlobKind::robot, 0.6, 0.3), 1.0);
  EXPECT_LT(speed(near) + 0.3, speed(w));
}

struct SeekCase {
  Taxis taxis;
  BlobKind kind;
};

class SeekTaxis : public ::testing::TestWithParam<SeekCase> {};

TEST_P(SeekTaxis, TurnsTowardTheTargetAndPullsHarderWhenFurther) {
  const auto [taxis, kind] = GetParam();
  const double range = default_params()->taxis(taxis).range_m;
  const WheelFractions right = respond(taxis, seeing(kind, -0.7, 0.5 * range), 1.0);
  EXPECT_GT(right.left - right.right, 0.15);  // target on the right: turn right
  const WheelFractions left = respond(taxis, seeing(kind, 0.7, 0.5 * range), 1.0);
  EXPECT_GT(turn_left(left), 0.15);
  const WheelFractions ahead_far = respond(taxis, seeing(kind, 0.0, 0.9 * range), 1.0);
  const WheelFractions ahead_near = respond(taxis, seeing(kind, 0.0, 0.1 * range), 1.0);
  EXPECT_GT(ahead_far.left + ahead_far.right, 0.7);
  EXPECT_GT(ahead_far.left + ahead_far.right, ahead_near.left + ahead_near.right + 0.3);
}

TEST_P(SeekTaxis, ScalesWithItsHormone) {
  const auto [taxis, kind] = GetParam();
  const Perception p = seeing(kind, -0.7, 2.0);
  const WheelFractions none = respond(taxis, p, 0.0);
  EXPECT_EQ(speed(none), 0.0);
  double previous = 0.0;
  for (double c : {0.25, 0.5, 0.75, 1.0}) {
    const double s = speed(respond(taxis, p, c));
    EXPECT_GT(s, previous + 0.02) << "c = " << c;
    previous = s;
  }
}

INSTANTIATE_TEST_SUITE_P(Default, SeekTaxis,
                         ::testing::Values(SeekCase{Taxis::seek_rubbish, BlobKind::rubbish},
                                           SeekCase{Taxis::seek_power, BlobKind::charger},
                                           SeekCase{Taxis::seek_bin, BlobKind::bin},
                                           SeekCase{Taxis::seek_bin, BlobKind::beacon}),
                         [](const auto& info) {
                           return std::string(taxis_name(info.param.taxis)) +
                                  (info.param.kind == BlobKind::beacon ? "_via_beacon" : "");
                         });

TEST(Taxes, RepulsiveTaxesScaleWithTheirHormone) {
  Perception p;
  p.sonar_left_m = 0.5;
  double previous = 0.0;
  for (double c : {0.0, 0.25, 0.5, 1.0}) {
    const double s = speed(respond(Taxis::obstacle_avoid, p, c));
    if (c == 0.0)
      EXPECT_EQ(s, 0.0);
    else
      EXPECT_GT(s, previous + 0.02) << "c = " << c;
    previous = s;
  }
  previous = 0.0;
  for (double c : {0.25, 0.5, 1.0}) {
    const double s = speed(respond(Taxis::separation, seeing(BlobKind::robot, 0.5, 0.3), c));
    EXPECT_GT(s, previous + 0.02) << "c = " << c;
    previous = s;
  }
}

TEST(Taxes, NoStimulusNoInputs) {
  std::array<double, 3> x{};
  Perception p;
  EXPECT_FALSE(taxis_inputs(Taxis::obstacle_avoid, p, 1.2, x));
  EXPECT_FALSE(taxis_inputs(Taxis::seek_bin, p, 5.0, x));
  p = seeing(BlobKind::bin, 0.5, 2.5);
  ASSERT_TRUE(taxis_inputs(Taxis::seek_bin, p, 5.0, x));
  EXPECT_DOUBLE_EQ(x[0], std::sin(0.5));
  EXPECT_DOUBLE_EQ(x[1], std::cos(0.5));
  EXPECT_DOUBLE_EQ(x[2], 0.5);
}

}  // namespace
}  // namespace endoswarm::controller

// The artificial endocrine system: eqs. 1, 3 and 6, and the gland activations.
#include "endoswarm/controller/glands.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace endoswarm::controller {
namespace {

GlandParams gland(double alpha, double beta, Stimulation stimulation = Stimulation::eq6) {
  GlandParams g;
  g.name = "test";
  g.alpha = alpha;
  g.beta = beta;
  g.stimulation = stimulation;
  return g;
}

TEST(Glands, Eq3WithoutStimulusDecaysAsBetaToTheK) {
  const GlandParams g = gland(0.4, 0.8);
  const double c0 = 1.7;
  double c = c0;
  for (int k = 0; k < 25; ++k) c = next_concentration(g, c, 0.0);
  EXPECT_NEAR(c, std::pow(0.8, 25) * c0, 1e-15);
  EXPECT_NEAR(c, 0.0064224184167, 1e-12);
}

TEST(Glands, Eq6SteadyStateIsTheRootOfTheQuadratic) {
  for (const auto& [alpha, beta, a] : {std::tuple{0.4, 0.8, 1.0}, std::tuple{1.0, 0.5, 0.3},
                                       std::tuple{0.2, 0.9, 0.7}, std::tuple{3.0, 0.0, 1.0}}) {
    const GlandParams g = gland(alpha, beta);
    double c = 0.0;
    for (int t = 0; t < 2000; ++t) c = next_concentration(g, c, a);
    // Closed form of c = beta c + alpha a / (1 + c).
    const double k = alpha * a / (1.0 - beta);
    const double root = (-1.0 + std::sqrt(1.0 + 4.0 * k)) / 2.0;
    EXPECT_NEAR(c, root, 1e-9) << alpha << " " << beta << " " << a;
    EXPECT_NEAR(c, beta * c + alpha * a / (1.0 + c), 1e-9);
    EXPECT_NEAR(eq6_steady_state(alpha, beta, a), root, 1e-15);
  }
  EXPECT_NEAR(eq6_steady_state(0.4, 0.8, 1.0), 1.0, 1e-15);
}

TEST(Glands, Eq6ReleaseFallsWithConcentration) {
  const GlandParams g = gland(0.5, 0.8);
  EXPECT_DOUBLE_EQ(gland_stimulation(g, 1.0, 0.0), 0.5);
  EXPECT_DOUBLE_EQ(gland_stimulation(g, 1.0, 1.0), 0.25);
  EXPECT_DOUBLE_EQ(gland_stimulation(g, 0.5, 3.0), 0.0625);
}

TEST(Glands, Eq1ReleaseIgnoresConcentrationAndSettlesAtAlphaAOverOneMinusBeta) {
  const GlandParams g = gland(0.5, 0.8, Stimulation::eq1);
  EXPECT_DOUBLE_EQ(gland_stimulation(g, 1.0, 0.0), 0.5);
  EXPECT_DOUBLE_EQ(gland_stimulation(g, 1.0, 7.0), 0.5);
  double c = 0.0;
  for (int t = 0; t < 400; ++t) c = next_concentration(g, c, 0.6);
  EXPECT_NEAR(c, 0.5 * 0.6 / 0.2, 1e-9);
}

TEST(Glands, ConcentrationIsNeverNegativeOrNaN) {
  const GlandParams g = gland(0.4, 0.8);
  EXPECT_EQ(next_concentration(g, 1.0, std::numeric_limits<double>::quiet_NaN()), 0.0);
  EXPECT_EQ(next_concentration(g, 0.0, -5.0), 0.0);
  EXPECT_EQ(next_concentration(g, std::numeric_limits<double>::quiet_NaN(), 1.0), 0.0);
}

TEST(GlandActivation, SonarProximityFollowsTheNearerEcho) {
  ActivationSettings s;
  s.function = ActivationFunction::sonar_proximity;
  s.range_m = 2.0;
  Perception p;
  EXPECT_EQ(gland_activation(s, p, {}), 0.0);
  p.sonar_left_m = 1.5;
  p.sonar_right_m = 0.5;
  EXPECT_DOUBLE_EQ(gland_activation(s, p, {}), 0.75);
}

TEST(GlandActivation, HungerNeedsRubbishAndAnEmptyGripperAndGrowsWithTime) {
  ActivationSettings s;
  s.function = ActivationFunction::hunger;
  s.baseline = 0.5;
  s.ramp_s = 60.0;
  Perception p;
  EXPECT_EQ(gland_activation(s, p, {30.0}), 0.0);
  p.blobs[0] = {BlobKind::rubbish, 0.1, 2.0};
  p.blob_count = 1;
  EXPECT_DOUBLE_EQ(gland_activation(s, p, {0.0}), 0.5);
  EXPECT_DOUBLE_EQ(gland_activation(s, p, {30.0}), 0.75);
  EXPECT_DOUBLE_EQ(gland_activation(s, p, {600.0}), 1.0);
  p.carrying = true;
  EXPECT_EQ(gland_activation(s, p, {30.0}), 0.0);
}

TEST(GlandActivation, EnergyNeedsALowBatteryAndAChargerInSight) {
  ActivationSettings s;
  s.function = ActivationFunction::energy;
  s.below_fraction = 0.5;
  Perception p;
  p.battery_fraction = 0.25;
  EXPECT_EQ(gland_activation(s, p, {}), 0.0);
  p.blobs[0] = {BlobKind::charger, 0.0, 3.0};
  p.blob_count = 1;
  EXPECT_DOUBLE_EQ(gland_activation(s, p, {}), 0.75);
  p.battery_fraction = 0.0;
  EXPECT_DOUBLE_EQ(gland_activation(s, p, {}), 1.0);
  p.battery_fraction = 0.6;
  EXPECT_EQ(gland_activation(s, p, {}), 0.0);
}

TEST(GlandActivation, DeliveryIsFullForTheBinAndPartialForABeacon) {
  ActivationSettings s;
  s.function = ActivationFunction::delivery;
  s.beacon = 0.6;
  Perception p;
  p.carrying = true;
  p.blobs[0] = {BlobKind::beacon, 0.0, 3.0};
  p.blob_count = 1;
  EXPECT_DOUBLE_EQ(gland_activation(s, p, {}), 0.6);
  p.blobs[1] = {BlobKind::bin, 0.0, 4.0};
  p.blob_count = 2;
  EXPECT_DOUBLE_EQ(gland_activation(s, p, {}), 1.0);
  p.carrying = false;
  EXPECT_EQ(gland_activation(s, p, {}), 0.0);
}

TEST(GlandActivation, SociabilityRisesWhenCarryingAndABeaconIsLit) {
  ActivationSettings s;
  s.function = ActivationFunction::sociability;
  s.baseline = 0.3;
  s.beacon = 0.7;
  Perception p;
  EXPECT_EQ(gland_activation(s, p, {}), 0.0);
  p.blobs[0] = {BlobKind::robot, 0.0, 2.0};
  p.blobs[1] = {BlobKind::beacon, 0.0, 2.0};
  p.blob_count = 2;
  EXPECT_DOUBLE_EQ(gland_activation(s, p, {}), 0.3);
  p.carrying = true;
  EXPECT_DOUBLE_EQ(gland_activation(s, p, {}), 1.0);
}

TEST(GlandActivation, RobotProximityUsesTheNearestRobot) {
  ActivationSettings s;
  s.function = ActivationFunction::robot_proximity;
  s.range_m = 1.0;
  Perception p;
  p.blobs[0] = {BlobKind::rubbish, 0.0, 0.1};
  p.blobs[1] = {BlobKind::robot, 0.0, 0.75};
  p.blobs[2] = {BlobKind::robot, 0.0, 0.25};
  p.blob_count = 3;
  EXPECT_DOUBLE_EQ(gland_activation(s, p, {}), 0.75);
}

TEST(NearestBlobs, AreWhatNearestBlobFindsForEveryKindTiesToTheFirst) {
  Perception p;
  const Blob blobs[] = {{BlobKind::robot, 0.1, 2.0},   {BlobKind::rubbish, 0.2, 1.5},
                        {BlobKind::robot, -0.3, 1.0},  {BlobKind::robot, 0.4, 1.0},
                        {BlobKind::beacon, -0.3, 1.0}, {BlobKind::rubbish, 0.0, 3.0}};
  for (const Blob& b : blobs) p.blobs[p.blob_count++] = b;
  const NearestBlobs nearest = nearest_blobs(p);
  for (const BlobKind kind :
       {BlobKind::rubbish, BlobKind::bin, BlobKind::charger, BlobKind::robot, BlobKind::beacon})
    EXPECT_EQ(nearest[kind], nearest_blob(p, kind)) << static_cast<int>(kind);
  EXPECT_EQ(nearest[BlobKind::robot], &p.blobs[2]);  // the first of the two at 1 m
  EXPECT_EQ(nearest[BlobKind::bin], nullptr);
}

}  // namespace
}  // namespace endoswarm::controller

// Hormone modulation of the networks: eq. 4 (general) against eq. 5 (reduced).
#include "endoswarm/controller/network.hpp"

#include <gtest/gtest.h>

#include <array>
#include <random>
#include <vector>

#include "endoswarm/controller/behaviours.hpp"

namespace endoswarm::controller {
namespace {

NetworkParams random_network(std::size_t inputs, std::size_t hidden, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  NetworkParams n;
  n.inputs = inputs;
  n.hidden = hidden;
  n.hidden_weights.resize(hidden * (inputs + 1));
  n.output_weights.resize(2 * (hidden + 1));
  for (double& w : n.hidden_weights) w = 2.0 * uniform01(rng) - 1.0;
  for (double& w : n.output_weights) w = 2.0 * uniform01(rng) - 1.0;
  return n;
}

std::array<double, 2> run(const NetworkParams& n, const std::vector<double>& x,
                          const std::vector<double>& c) {
  std::vector<double> scratch(network_scratch_size(n, c.size()));
  std::array<double, 2> out{};
  evaluate_network(n, x, c, scratch, out);
  return out;
}

TEST(Network, Eq4EqualsEq5WhenSensitivityIsOneHot) {
  const std::vector<double> c = {0.3, 1.4, 0.05, 0.8};
  const std::vector<double> x = {0.2, -0.7, 0.9};
  for (std::size_t gland = 0; gland < c.size(); ++gland) {
    NetworkParams reduced = random_network(3, 6, 11 + gland);
    reduced.gland = gland;
    NetworkParams general = reduced;
    general.form = SensitivityForm::general;
    general.input_sensitivity.assign(4 * c.size(), 0.0);
    general.hidden_sensitivity.assign(7 * c.size(), 0.0);
    for (std::size_t i = 0; i < 4; ++i) general.input_sensitivity[i * c.size() + gland] = 1.0;
    for (std::size_t j = 0; j < 7; ++j) general.hidden_sensitivity[j * c.size() + gland] = 1.0;
    const auto a = run(reduced, x, c);
    const auto b = run(general, x, c);
    EXPECT_NEAR(a[0], b[0], 1e-12);
    EXPECT_NEAR(a[1], b[1], 1e-12);
    EXPECT_GT(std::abs(a[0]) + std::abs(a[1]), 1e-3);  // not trivially zero
  }
}

TEST(Network, Eq4MatchesAHandComputedNeuron) {
  // One input, one hidden neuron: u = (1 * w0 * m0 + x * w1 * m1), m_i = sum_g c_g s_ig.
  NetworkParams n;
  n.inputs = 1;
  n.hidden = 1;
  n.form = SensitivityForm::general;
  n.hidden_weights = {0.5, -2.0};            // bias, input
  n.output_weights = {0.1, 1.0, 0.2, -1.0};  // rows: left (bias, h), right (bias, h)
  const std::vector<double> c = {0.5, 2.0};
  n.input_sensitivity = {1.0, 0.0,     // bias sensitive to gland 0 only
                         0.5, -0.25};  // input: 0.5 c0 - 0.25 c1
  n.hidden_sensitivity = {0.0, 1.0,    // output bias: c1
                          2.0, 0.0};   // hidden neuron output: 2 c0
  const double x = 0.8;
  const double m0 = 0.5, m1 = 0.5 * 0.5 - 0.25 * 2.0;
  const double h = std::tanh(0.5 * m0 + x * -2.0 * m1);
  const double left = 0.1 * 2.0 + 1.0 * h * (2.0 * 0.5);
  const double right = 0.2 * 2.0 - 1.0 * h * (2.0 * 0.5);
  const auto out = run(n, {x}, c);
  EXPECT_NEAR(out[0], left, 1e-15);
  EXPECT_NEAR(out[1], right, 1e-15);
}

TEST(Network, ZeroHormoneGivesZeroResponseAndOutputGrowsWithHormone) {
  const NetworkParams n = random_network(2, 5, 3);
  const auto zero = run(n, {0.5, 0.1}, {0.0});
  EXPECT_EQ(zero[0], 0.0);
  EXPECT_EQ(zero[1], 0.0);
  const auto small = run(n, {0.5, 0.1}, {0.1});
  const auto big = run(n, {0.5, 0.1}, {0.2});
  EXPECT_GT(std::abs(big[0] - big[1]), std::abs(small[0] - small[1]));
}

}  // namespace
}  // namespace endoswarm::controller

// Hormone-modulated perceptron networks (eqs. 4 and 5): one tanh hidden layer
// and a linear output layer, evaluated into caller-owned scratch storage so a
// control tick allocates nothing.
#pragma once

#include <cstddef>
#include <span>

#include "endoswarm/controller/params.hpp"

namespace endoswarm::controller {

/// Scratch doubles `evaluate_network` needs for this network.
std::size_t network_scratch_size(const NetworkParams& network, std::size_t gland_count) noexcept;

/// Runs the network on `inputs` (network.inputs values) modulated by the gland
/// concentrations, writing network.outputs values to `outputs`.
/// Reduced form (eq. 5): u_j = c_g * sum_i x_i w_ji (x_0 = 1 is the bias).
/// General form (eq. 4): u_j = sum_i x_i w_ji sum_g c_g s_ig.
/// Both layers are modulated; the hidden layer applies tanh, the output is linear.
void evaluate_network(const NetworkParams& network, std::span<const double> inputs,
                      std::span<const double> concentrations, std::span<double> scratch,
                      std::span<double> outputs) noexcept;

/// The same evaluation with the general form forced on, sensitivity given as
/// explicit matrices (rows: layer inputs incl. bias; columns: glands).
void evaluate_network_general(const NetworkParams& network,
                              std::span<const double> input_sensitivity,
                              std::span<const double> hidden_sensitivity,
                              std::span<const double> inputs,
                              std::span<const double> concentrations, std::span<double> scratch,
                              std::span<double> outputs) noexcept;

}  // namespace endoswarm::controller

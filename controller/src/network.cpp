// Eigen evaluation of the hormone-modulated networks over preallocated buffers.
#include "endoswarm/controller/network.hpp"

#include <Eigen/Core>
#include <cmath>

namespace endoswarm::controller {
namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstMatrixMap = Eigen::Map<const RowMatrix>;
using VectorMap = Eigen::Map<Eigen::VectorXd>;
using ConstVectorMap = Eigen::Map<const Eigen::VectorXd>;

}  // namespace

std::size_t network_scratch_size(const NetworkParams& network, std::size_t gland_count) noexcept {
  (void)gland_count;
  // [1, x] plus [1, hidden] plus the modulation vectors of both layers.
  return 2 * (network.inputs + 1) + 2 * (network.hidden + 1);
}

void evaluate_network_general(const NetworkParams& network,
                              std::span<const double> input_sensitivity,
                              std::span<const double> hidden_sensitivity,
                              std::span<const double> inputs,
                              std::span<const double> concentrations, std::span<double> scratch,
                              std::span<double> outputs) noexcept {
  const auto n_in = static_cast<Eigen::Index>(network.inputs + 1);
  const auto n_hidden = static_cast<Eigen::Index>(network.hidden);
  const auto n_out = static_cast<Eigen::Index>(network.outputs);
  const auto n_glands = static_cast<Eigen::Index>(concentrations.size());
  double* next = scratch.data();
  VectorMap x(next, n_in);
  next += n_in;
  VectorMap m_in(next, n_in);
  next += n_in;
  VectorMap h(next, n_hidden + 1);
  next += n_hidden + 1;
  VectorMap m_hidden(next, n_hidden + 1);

  const ConstVectorMap c(concentrations.data(), n_glands);
  // Per-input modulation sum_g c_g s_ig of each layer (eq. 4).
  m_in.noalias() = ConstMatrixMap(input_sensitivity.data(), n_in, n_glands) * c;
  m_hidden.noalias() = ConstMatrixMap(hidden_sensitivity.data(), n_hidden + 1, n_glands) * c;

  x(0) = 1.0;
  for (Eigen::Index i = 1; i < n_in; ++i) x(i) = inputs[static_cast<std::size_t>(i - 1)];
  x.array() *= m_in.array();
  const ConstMatrixMap w_hidden(network.hidden_weights.data(), n_hidden, n_in);
  h(0) = 1.0;
  h.tail(n_hidden).noalias() = w_hidden * x;
  for (Eigen::Index j = 1; j <= n_hidden; ++j) h(j) = std::tanh(h(j));
  h.array() *= m_hidden.array();
  const ConstMatrixMap w_out(network.output_weights.data(), n_out, n_hidden + 1);
  VectorMap out(outputs.data(), n_out);
  out.noalias() = w_out * h;
}

void evaluate_network(const NetworkParams& network, std::span<const double> inputs,
                      std::span<const double> concentrations, std::span<double> scratch,
                      std::span<double> outputs) noexcept {
  if (network.form == SensitivityForm::general) {
    evaluate_network_general(network, network.input_sensitivity, network.hidden_sensitivity, inputs,
                             concentrations, scratch, outputs);
    return;
  }
  // Eq. 5: every neuron of the network is scaled by its one gland's concentration.
  const double c = concentrations[network.gland];
  const auto n_in = static_cast<Eigen::Index>(network.inputs + 1);
  const auto n_hidden = static_cast<Eigen::Index>(network.hidden);
  const auto n_out = static_cast<Eigen::Index>(network.outputs);
  double* next = scratch.data();
  VectorMap x(next, n_in);
  next += 2 * n_in;
  VectorMap h(next, n_hidden + 1);

  x(0) = 1.0;
  for (Eigen::Index i = 1; i < n_in; ++i) x(i) = inputs[static_cast<std::size_t>(i - 1)];
  const ConstMatrixMap w_hidden(network.hidden_weights.data(), n_hidden, n_in);
  h(0) = 1.0;
  h.tail(n_hidden).noalias() = w_hidden * x;
  for (Eigen::Index j = 1; j <= n_hidden; ++j) h(j) = std::tanh(c * h(j));
  const ConstMatrixMap w_out(network.output_weights.data(), n_out, n_hidden + 1);
  VectorMap out(outputs.data(), n_out);
  out.noalias() = w_out * h;
  out *= c;
}

}  // namespace endoswarm::controller

// Full-batch Adam backpropagation of each taxis network towards its target
// response. Products are coefficient-based (lazyProduct) and gradients are
// accumulated sample by sample in a fixed order, so the bits do not depend on
// cache-size-dependent matrix blocking or on the build type.
#include "endoswarm/controller/training.hpp"

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <random>

#include "endoswarm/controller/behaviours.hpp"

namespace endoswarm::controller {
namespace {

using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Vector = Eigen::VectorXd;

struct Samples {
  Matrix inputs;   // samples x (inputs + 1), column 0 is the bias 1
  Matrix targets;  // samples x 2
};

std::uint64_t network_seed(std::uint64_t seed, Taxis taxis) {
  return seed * 0x9E3779B97F4A7C15ull +
         0x632BE59BD9B4E019ull * (static_cast<std::uint64_t>(taxis) + 1);
}

// Inputs drawn over the encoding's whole domain (both sonars free to echo
// anywhere in range, a target at any bearing and distance).
Samples draw_samples(Taxis taxis, std::size_t inputs, std::size_t count, std::mt19937_64& rng) {
  Samples s{Matrix(count, inputs + 1), Matrix(count, 2)};
  std::array<double, 3> x{};
  for (std::size_t n = 0; n < count; ++n) {
    if (taxis == Taxis::obstacle_avoid) {
      for (std::size_t i = 0; i < 2; ++i) {
        const double u = uniform01(rng);
        x[i] = uniform01(rng) < 0.25 ? 0.0 : u;  // a quarter of echoes absent
      }
    } else {
      const double bearing = (2.0 * uniform01(rng) - 1.0) * std::numbers::pi;
      x = {std::sin(bearing), std::cos(bearing), uniform01(rng)};
    }
    s.inputs(static_cast<Eigen::Index>(n), 0) = 1.0;
    for (std::size_t i = 0; i < inputs; ++i)
      s.inputs(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(i + 1)) = x[i];
    const WheelFractions t = target_response(taxis, std::span<const double>(x.data(), inputs));
    s.targets(static_cast<Eigen::Index>(n), 0) = t.left;
    s.targets(static_cast<Eigen::Index>(n), 1) = t.right;
  }
  return s;
}

// Forward pass of one sample at concentration 1; fills hidden (with bias) and output.
void forward(const Matrix& w_hidden, const Matrix& w_out, const Vector& x, Vector& hidden,
             Vector& out) {
  const Eigen::Index h = w_hidden.rows();
  hidden(0) = 1.0;
  hidden.tail(h) = w_hidden.lazyProduct(x);
  for (Eigen::Index j = 1; j <= h; ++j) hidden(j) = std::tanh(hidden(j));
  out = w_out.lazyProduct(hidden);
}

double mean_loss(const Matrix& w_hidden, const Matrix& w_out, const Samples& s) {
  Vector hidden(w_hidden.rows() + 1);
  Vector out(w_out.rows());
  double total = 0.0;
  for (Eigen::Index n = 0; n < s.inputs.rows(); ++n) {
    const Vector x = s.inputs.row(n).transpose();
    forward(w_hidden, w_out, x, hidden, out);
    total += (out - s.targets.row(n).transpose()).squaredNorm();
  }
  return total / static_cast<double>(s.inputs.rows() * w_out.rows());
}

// Adam moment estimates for one weight matrix.
struct Adam {
  Matrix m, v;
  void step(Matrix& w, const Matrix& grad, double lr, double correction1, double correction2) {
    constexpr double beta1 = 0.9, beta2 = 0.999, epsilon = 1e-8;
    m = beta1 * m + (1.0 - beta1) * grad;
    v = beta2 * v + (1.0 - beta2) * grad.cwiseProduct(grad);
    for (Eigen::Index i = 0; i < w.size(); ++i) {
      const double m_hat = m.data()[i] / correction1;
      const double v_hat = v.data()[i] / correction2;
      w.data()[i] -= lr * m_hat / (std::sqrt(v_hat) + epsilon);
    }
  }
};

Matrix to_matrix(const std::vector<double>& values, std::size_t rows, std::size_t cols) {
  Matrix m(rows, cols);
  for (std::size_t i = 0; i < rows * cols; ++i) m.data()[i] = values[i];
  return m;
}

std::vector<double> to_vector(const Matrix& m) {
  return std::vector<double>(m.data(), m.data() + m.size());
}

nlohmann::json rows_json(const std::vector<double>& values, std::size_t rows, std::size_t cols) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t r = 0; r < rows; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (std::size_t c = 0; c < cols; ++c) row.push_back(values[r * cols + c]);
    out.push_back(std::move(row));
  }
  return out;
}

}  // namespace

TrainingResult train_network(Taxis taxis, NetworkParams& net, const TrainingParams& settings) {
  std::mt19937_64 rng(network_seed(settings.seed, taxis));
  const auto n_in = static_cast<Eigen::Index>(net.inputs + 1);
  const auto n_hidden = static_cast<Eigen::Index>(net.hidden);
  const auto n_out = static_cast<Eigen::Index>(net.outputs);

  // Uniform initialisation scaled by fan-in.
  Matrix w_hidden(n_hidden, n_in), w_out(n_out, n_hidden + 1);
  const double hidden_scale = 1.0 / std::sqrt(static_cast<double>(n_in));
  const double out_scale = 1.0 / std::sqrt(static_cast<double>(n_hidden + 1));
  for (Eigen::Index i = 0; i < w_hidden.size(); ++i)
    w_hidden.data()[i] = (2.0 * uniform01(rng) - 1.0) * hidden_scale;
  for (Eigen::Index i = 0; i < w_out.size(); ++i)
    w_out.data()[i] = (2.0 * uniform01(rng) - 1.0) * out_scale;

  const Samples s = draw_samples(taxis, net.inputs, settings.samples, rng);
  TrainingResult result;
  result.initial_loss = mean_loss(w_hidden, w_out, s);

  Adam adam_hidden{Matrix::Zero(n_hidden, n_in), Matrix::Zero(n_hidden, n_in)};
  Adam adam_out{Matrix::Zero(n_out, n_hidden + 1), Matrix::Zero(n_out, n_hidden + 1)};
  Matrix grad_hidden(n_hidden, n_in), grad_out(n_out, n_hidden + 1);
  Vector hidden(n_hidden + 1), out(n_out), d_out(n_out), d_hidden(n_hidden), x(n_in);
  const double scale = 2.0 / static_cast<double>(s.inputs.rows() * n_out);
  double correction1 = 1.0, correction2 = 1.0;
  for (std::size_t epoch = 0; epoch < settings.epochs; ++epoch) {
    grad_hidden.setZero();
    grad_out.setZero();
    for (Eigen::Index n = 0; n < s.inputs.rows(); ++n) {
      x = s.inputs.row(n).transpose();
      forward(w_hidden, w_out, x, hidden, out);
      d_out = scale * (out - s.targets.row(n).transpose());
      grad_out += d_out.lazyProduct(hidden.transpose());
      d_hidden = w_out.rightCols(n_hidden).transpose().lazyProduct(d_out);
      for (Eigen::Index j = 0; j < n_hidden; ++j)
        d_hidden(j) *= 1.0 - hidden(j + 1) * hidden(j + 1);
      grad_hidden += d_hidden.lazyProduct(x.transpose());
    }
    correction1 *= 0.9;
    correction2 *= 0.999;
    adam_hidden.step(w_hidden, grad_hidden, settings.learning_rate, 1.0 - correction1,
                     1.0 - correction2);
    adam_out.step(w_out, grad_out, settings.learning_rate, 1.0 - correction1, 1.0 - correction2);
  }
  result.final_loss = mean_loss(w_hidden, w_out, s);
  net.hidden_weights = to_vector(w_hidden);
  net.output_weights = to_vector(w_out);
  return result;
}

double network_loss(Taxis taxis, const NetworkParams& net, std::size_t samples,
                    std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const Samples s = draw_samples(taxis, net.inputs, samples, rng);
  return mean_loss(to_matrix(net.hidden_weights, net.hidden, net.inputs + 1),
                   to_matrix(net.output_weights, net.outputs, net.hidden + 1), s);
}

nlohmann::json network_json(const NetworkParams& net) {
  return {{"inputs", net.inputs},
          {"hidden", net.hidden},
          {"outputs", net.outputs},
          {"hidden_weights", rows_json(net.hidden_weights, net.hidden, net.inputs + 1)},
          {"output_weights", rows_json(net.output_weights, net.outputs, net.hidden + 1)}};
}

// Every study seed the defaults were tuned or judged on while they were chosen.
nlohmann::json tuned_on_study_seeds() {
  nlohmann::json seeds = nlohmann::json::array();
  for (int seed = 1; seed <= 32; ++seed) seeds.push_back(seed);
  return seeds;
}

nlohmann::json hand_set_document() {
  using nlohmann::json;
  const auto gland = [](const char* name, json activation, double alpha, double beta) {
    return json{{"name", name},
                {"stimulation", "eq6"},
                {"alpha", alpha},
                {"beta", beta},
                {"activation", std::move(activation)}};
  };
  json glands = json::array({
      gland("obstacle", {{"function", "sonar_proximity"}, {"range_m", 1.5}}, 1.2, 0.8),
      gland("crowding", {{"function", "robot_proximity"}, {"range_m", 1.5}}, 3.0, 0.5),
      gland("sociability", {{"function", "sociability"}, {"baseline", 0.3}, {"beacon", 0.7}}, 0.2,
            0.9),
      gland("hunger", {{"function", "hunger"}, {"baseline", 0.5}, {"ramp_s", 60.0}}, 0.4, 0.8),
      gland("energy", {{"function", "energy"}, {"below_fraction", 0.5}}, 0.4, 0.8),
      gland("delivery", {{"function", "delivery"}, {"beacon", 0.6}}, 0.4, 0.8),
  });
  const auto taxis = [](const char* gland_name, double range_m, std::size_t inputs) {
    return json{{"range_m", range_m},
                {"sensitivity", {{"gland", gland_name}}},
                {"network", {{"inputs", inputs}, {"hidden", 6}, {"outputs", 2}}}};
  };
  json fap = {{"trigger_m", 0.8},           {"act_m", 0.35},     {"act_bearing_rad", 0.35},
              {"success_probability", 0.9}, {"timeout_s", 15.0}, {"refractory_s", 8.0}};
  json drop = fap;
  drop["trigger_m"] = 1.0;  // 0.25 m before the doorway (the bin is seen 0.75 m inside it)
  drop["act_m"] = 0.35;
  drop["success_probability"] = 0.95;
  drop["turn_after_s"] = 2.6;  // about 180 degrees: face the doorway it came in by
  json recharge = fap;
  recharge["trigger_m"] = 1.5;
  recharge["act_m"] = 0.5;
  recharge["success_probability"] = 0.95;
  recharge["below_fraction"] = 0.5;
  recharge["full_fraction"] = 0.95;
  json document = json{
      {"version", params_version},
      {"glands", std::move(glands)},
      {"wander",
       {{"forward_fraction", 0.7},
        {"turn_jitter_fraction", 0.05},
        {"turn_max_fraction", 0.25},
        {"hormone_damping", 1.0},
        {"restless_s", 3.0},
        {"restless_turn_fraction", 0.6},
        {"restless_turn_s", 2.0},
        {"look_around_s", 4.5},
        {"look_around_every_s", 8.0}}},
      {"taxes",
       {{"obstacle_avoid", taxis("obstacle", 1.5, 2)},
        {"separation", taxis("crowding", 1.5, 3)},
        {"cohesion", taxis("sociability", 3.0, 3)},
        {"seek_rubbish", taxis("hunger", 8.0, 3)},
        {"seek_power", taxis("energy", 8.0, 3)},
        {"seek_bin", taxis("delivery", 8.0, 3)}}},
      {"approach",
       {{"speed_fraction", 0.5},
        {"turn_gain", 0.6},
        {"slow_m", 0.5},
        {"stop_sonar_m", 0.15},
        {"yield_m", 1.0}}},
      {"faps", {{"pickup", fap}, {"drop", drop}, {"recharge", recharge}}},
      {"training", {{"seed", 1}, {"epochs", 1500}, {"samples", 256}, {"learning_rate", 0.02}}},
      {"provenance",
       {{"tuned_on_study_seeds", tuned_on_study_seeds()},
        {"note",
         "Hand-tuned in sessions 1-9 against the findings of issue 7, compared on study seeds "
         "1-16 and judged on 17-32 (docs/model.md, calibration status); seeds 11-20 also gave "
         "the traces behind the tuning. Judge this file on other seeds."}}},
  };
  document["taxes"]["obstacle_avoid"]["echo_hold"] = 0.9;
  return document;
}

nlohmann::json trained_document(std::array<TrainingResult, taxis_count>* results) {
  nlohmann::json document = hand_set_document();
  const auto& t = document["training"];
  TrainingParams settings;
  settings.seed = t["seed"].get<std::uint64_t>();
  settings.epochs = t["epochs"].get<std::size_t>();
  settings.samples = t["samples"].get<std::size_t>();
  settings.learning_rate = t["learning_rate"].get<double>();
  for (std::size_t i = 0; i < taxis_count; ++i) {
    const auto taxis = static_cast<Taxis>(i);
    nlohmann::json& entry = document["taxes"][std::string(taxis_name(taxis))];
    NetworkParams net;
    net.inputs = entry["network"]["inputs"].get<std::size_t>();
    net.hidden = entry["network"]["hidden"].get<std::size_t>();
    const TrainingResult r = train_network(taxis, net, settings);
    if (results) (*results)[i] = r;
    entry["network"] = network_json(net);
  }
  return document;
}

std::string params_file_text(const nlohmann::json& document) {
  return document.dump(2) + "\n";
}

}  // namespace endoswarm::controller

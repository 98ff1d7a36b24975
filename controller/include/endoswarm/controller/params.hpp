// Controller parameters: one versioned JSON file (controller/params/default.json)
// holding network sizes and weights, alpha and beta of every gland, gland
// activation settings, fixed-action-pattern thresholds and success
// probabilities. Loading validates every field and reports every problem with
// its JSON path.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "endoswarm/controller/controller.hpp"
#include "endoswarm/core/problems.hpp"

namespace endoswarm::controller {

/// The parameter-file schema version this build reads and writes.
inline constexpr int params_version = 1;

/// How a gland turns its activation into released hormone.
enum class Stimulation : std::uint8_t {
  /// Eq. 1: R_g(t) = alpha_g * a_g(t) (the summed signal is the activation).
  eq1,
  /// Eq. 6 (negative feedback): R_g(t) = alpha_g * a_g(t) / (1 + c_g(t-1)).
  eq6,
};

/// The gland activation functions a_g(t); see docs/model.md for each formula.
enum class ActivationFunction : std::uint8_t {
  sonar_proximity,  // nearness of the closer sonar echo
  robot_proximity,  // nearness of the nearest robot in sight
  sociability,      // a neighbour in sight, more so when carrying and a beacon is lit
  hunger,           // not carrying, rubbish in sight, grows with time since the last pickup
  energy,           // battery need while a charger is in sight
  delivery,         // carrying while the bin (or a lit beacon) is in sight
};
std::string_view activation_function_name(ActivationFunction function) noexcept;

/// Settings of a gland's activation function (only those its function uses are
/// read from the file; the others keep these defaults).
struct ActivationSettings {
  ActivationFunction function = ActivationFunction::sonar_proximity;
  /// Proximity functions: distance at and beyond which the activation is 0, metres.
  double range_m = 1.0;
  /// Sociability: activation while a robot is in sight. Hunger: activation right
  /// after a pickup.
  double baseline = 0.0;
  /// Sociability: added when carrying and a lit beacon is in sight. Delivery:
  /// activation when only a lit beacon (not the bin) is in sight.
  double beacon = 0.0;
  /// Hunger: seconds after the last pickup at which the activation reaches 1.
  double ramp_s = 60.0;
  /// Energy: battery fraction below which the robot feels a need to recharge.
  double below_fraction = 0.5;
};

struct GlandParams {
  std::string name;
  ActivationSettings activation;
  Stimulation stimulation = Stimulation::eq6;
  /// Stimulation rate alpha_g >= 0.
  double alpha = 0.0;
  /// Decay rate beta_g in [0, 1].
  double beta = 0.0;
};

/// The six taxes, each a hormone-modulated network (section 3.1.2).
enum class Taxis : std::uint8_t {
  obstacle_avoid,
  separation,
  cohesion,
  seek_rubbish,
  seek_power,
  seek_bin,
};
inline constexpr std::size_t taxis_count = 6;
std::string_view taxis_name(Taxis taxis) noexcept;
/// Network inputs each taxis takes (2 sonar nearnesses, or sin, cos of the
/// target's bearing and its normalised distance).
std::size_t taxis_input_count(Taxis taxis) noexcept;
inline constexpr std::size_t network_output_count = 2;

/// How a network's neurons are modulated by hormones.
enum class SensitivityForm : std::uint8_t {
  /// Eq. 5: every neuron input is scaled by one gland's concentration.
  reduced,
  /// Eq. 4: input i of each layer is scaled by sum_g c_g * s_ig.
  general,
};

/// A perceptron with one tanh hidden layer and a linear output layer.
/// Weight matrices are row-major with the bias in column 0:
///   hidden = tanh(m_in-scaled [1, x] times hidden_weights^T),
///   output = m_hidden-scaled [1, hidden] times output_weights^T.
struct NetworkParams {
  std::size_t inputs = 0;
  std::size_t hidden = 0;
  std::size_t outputs = network_output_count;
  /// hidden x (inputs + 1).
  std::vector<double> hidden_weights;
  /// outputs x (hidden + 1).
  std::vector<double> output_weights;
  SensitivityForm form = SensitivityForm::reduced;
  /// Reduced form: index of the one gland this network is sensitive to.
  std::size_t gland = 0;
  /// General form: s_ig for the layer inputs [1, x], (inputs + 1) x gland_count.
  std::vector<double> input_sensitivity;
  /// General form: s_ig for the output layer inputs [1, hidden], (hidden + 1) x gland_count.
  std::vector<double> hidden_sensitivity;
};

struct TaxisParams {
  NetworkParams network;
  /// Distance normalisation of the taxis inputs, metres: nearness or distance
  /// fraction is clamped to [0, 1] over this range.
  double range_m = 1.0;
  /// Obstacle avoid only: each sonar's nearness input is held as
  /// max(now, echo_hold * held last tick), so an echo that a narrow sonar ray
  /// loses while the robot turns still steers it for a few ticks (0 = no hold).
  double echo_hold = 0.0;
};

/// Wander: forward drive and a random-walk turn, both damped by hormones.
struct WanderParams {
  /// Forward speed of an unstimulated robot, fraction of max wheel speed.
  double forward_fraction = 0.5;
  /// Largest change of the turn command per tick, fraction of max wheel speed.
  double turn_jitter_fraction = 0.05;
  /// Largest turn command, fraction of max wheel speed.
  double turn_max_fraction = 0.25;
  /// Damping factor k: wander is scaled by 1 / (1 + k * sum_g c_g).
  double hormone_damping = 1.0;
  /// Seconds of standing still (commanded forward speed under still_fraction
  /// of the maximum, no pattern running) after which wander turns in place, so
  /// a robot caught between balanced taxes (e.g. in a corner) moves on.
  double restless_s = 3.0;
  /// Forward speed under which the robot counts as standing still, fraction of
  /// max wheel speed.
  double still_fraction = 0.05;
  /// Turn command of that restless spin, fraction of max wheel speed (not damped).
  double restless_turn_fraction = 0.6;
  /// Mean duration of a restless turn, seconds (each lasts 0.5 to 1.5 times it).
  double restless_turn_s = 2.0;
  /// After a successful pickup, seconds of turning in place (restless_turn_fraction)
  /// that end early once the bin or a lit beacon is in view; 0 = no look-around.
  double look_around_s = 0.0;
  /// Carrying with neither the bin nor a lit beacon in view for this many
  /// seconds, the robot looks around again; 0 = only after a pickup.
  double look_around_every_s = 0.0;
};

/// Shared settings of the approach phase of every fixed action pattern.
struct ApproachParams {
  /// Forward speed far from the target, fraction of max wheel speed.
  double speed_fraction = 0.3;
  /// Turn command per radian of bearing, fraction of max wheel speed.
  double turn_gain = 0.6;
  /// Distance under which forward speed falls linearly to a crawl, metres.
  double slow_m = 0.5;
  /// Sonar range at which forward motion stops (turning is still allowed), so
  /// a pattern, which inhibits obstacle avoidance, does not drive into a wall;
  /// forward speed falls linearly from twice this range, metres.
  double stop_sonar_m = 0.15;
  /// A robot the camera sees within this range that is nearer the pattern's
  /// target than this robot makes it wait (no motion at all) until that robot
  /// has moved on, metres; 0 disables. Keeps two patterns from meeting head on
  /// in the bin's doorway. Optional in a parameter file (default 0).
  double yield_m = 0.0;
};

struct FapParams {
  /// Distance to the target under which the pattern is stimulated, metres.
  double trigger_m = 0.8;
  /// Distance at which the grip, drop or dock is attempted, metres.
  double act_m = 0.3;
  /// Largest |bearing| at which the attempt is made, radians.
  double act_bearing_rad = 0.3;
  /// Probability that an attempt in reach succeeds (drawn from the robot's RNG).
  double success_probability = 1.0;
  /// Longest the pattern runs before it ends as failed, seconds.
  double timeout_s = 20.0;
  /// After a failed attempt or a timeout, seconds before the pattern may be
  /// stimulated again (0 = at once); keeps a blocked robot from retrying every tick.
  double refractory_s = 0.0;
  /// After a successful attempt, seconds of turning in place (as wander's
  /// restless turn) before the networks drive again, 0 = none. Only the drop
  /// pattern takes it ("turn_after_s", optional): a robot that has dropped its
  /// piece inside the bin turns to face the doorway it came in by.
  double turn_after_s = 0.0;
};

struct RechargeParams {
  FapParams fap;
  /// Battery fraction under which a visible charger stimulates the pattern.
  double below_fraction = 0.3;
  /// Battery fraction at which a docked robot undocks.
  double full_fraction = 0.95;
};

/// Settings of backprop training (`endoswarm train`), kept with the weights so
/// that the file says how they were made.
struct TrainingParams {
  std::uint64_t seed = 1;
  std::size_t epochs = 2000;
  std::size_t samples = 256;
  double learning_rate = 0.01;
};

/// Where a parameter file's values come from (the optional "provenance"
/// object): the study seeds its values were tuned or judged on while they were
/// chosen. `endoswarm reproduce` refuses to judge the paper's claims on these
/// seeds (issue 20): a claim judged on the seeds it was tuned on proves nothing.
struct Provenance {
  std::vector<std::uint64_t> tuned_on_study_seeds;
  /// How the values were chosen, in words.
  std::string note;
};

/// Ablation switches (the optional "ablation" object of the parameter file):
/// the paper's further work, "the actual role of each behaviour". Absent means
/// the full model.
struct AblationParams {
  /// Behaviours switched off, indexed by Behaviour. A disabled taxis or wander contributes no motor
  /// output, a disabled fixed action pattern is never started, a disabled signal-bin reflex never
  /// lights the beacon.
  std::array<bool, behaviour_count> disabled{};
  /// Hormone modulation disabled: every gland's concentration is held at
  /// constant_concentration[g] on every tick (activations are still computed
  /// and traced, but release and decay no longer move c_g).
  bool constant_hormones = false;
  /// Per gland, in parameter-file order (only read when constant_hormones).
  std::vector<double> constant_concentration;

  bool is_disabled(Behaviour b) const noexcept { return disabled[index_of(b)]; }
};

struct Params {
  int version = params_version;
  std::vector<GlandParams> glands;
  WanderParams wander;
  std::array<TaxisParams, taxis_count> taxes;
  ApproachParams approach;
  FapParams pickup;
  FapParams drop;
  RechargeParams recharge;
  TrainingParams training;
  AblationParams ablation;
  Provenance provenance;
  /// The document these parameters were loaded from.
  nlohmann::json document;

  const TaxisParams& taxis(Taxis t) const { return taxes[static_cast<std::size_t>(t)]; }
};

/// Parses and validates a parameter document; throws ValidationError listing
/// every problem (JSON pointer paths such as "/glands/2/beta").
std::shared_ptr<const Params> load_params(const nlohmann::json& document);

/// The built-in controller/params/default.json, parsed once.
const std::shared_ptr<const Params>& default_params();

/// The built-in default.json as a JSON document.
const nlohmann::json& default_params_json();

/// A JSON Schema (draft 2020-12) of the parameter document, built from the
/// same field tables load_params checks against (GET /api/params/schema).
const nlohmann::json& params_schema();

/// default.json with `overrides` applied as an RFC 7386 merge patch, validated.
std::shared_ptr<const Params> params_with_overrides(const nlohmann::json& overrides);

/// The gland names in parameter-file order (trace columns a_NAME, c_NAME).
std::vector<std::string> gland_names(const Params& params);

/// The document the parameters were loaded from (for storing with a run).
const nlohmann::json& params_document(const Params& params);

}  // namespace endoswarm::controller

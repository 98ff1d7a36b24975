// Loading and validating controller parameter files: every problem is collected
// with its JSON pointer path before anything is thrown.
#include "endoswarm/controller/params.hpp"

#include <cmath>
#include <initializer_list>
#include <limits>
#include <set>

#include "endoswarm/core/embedded.hpp"
#include "endoswarm/core/json_depth.hpp"
#include "endoswarm/core/json_reader.hpp"

ENDOSWARM_DECLARE_EMBEDDED(endoswarm::controller::data)

namespace endoswarm::controller {
namespace {

using nlohmann::json;
constexpr double infinity = std::numeric_limits<double>::infinity();

std::string type_name(const json& value) {
  if (value.is_number()) return "number";
  return value.type_name();
}

// The one JSON reader (endoswarm/core/json_reader.hpp) with what a parameter
// file needs besides: fields that are required unless said otherwise, read
// with a fallback, and matrices of weights.
class Reader : public JsonReader {
 public:
  // The object at `path/key`, or nullptr (with a problem) when absent or not an object.
  const json* required_object(const json& parent, const std::string& path, const char* key) {
    if (!required(parent, path, key)) return nullptr;
    return object_field(parent, path, key);
  }

  // Reports keys of `object` that are not in `known` (catches typos).
  void only_keys(const json& object, const std::string& path,
                 std::initializer_list<const char*> known) {
    for (auto it = object.begin(); it != object.end(); ++it) {
      bool found = false;
      for (const char* k : known) found = found || it.key() == k;
      if (!found) unknown(path, it.key());
    }
  }

  // A required number in [min, max]; `what`, when given, leads its problem.
  double number(const json& parent, const std::string& path, const char* key, double min,
                double max, double fallback = 0.0, const std::string& what = {}) {
    if (!required(parent, path, key)) return fallback;
    const auto value = number_value(parent.at(key), path + "/" + key, min, max);
    if (!value) {
      if (!what.empty()) problems.back().message = what + ": " + problems.back().message;
      return fallback;
    }
    return *value;
  }

  // A required whole number in [min, max]; 0 on a problem.
  std::size_t count(const json& parent, const std::string& path, const char* key, std::size_t min,
                    std::size_t max) {
    if (!required(parent, path, key)) return 0;
    const auto value =
        integer_value(parent.at(key), path + "/" + key, std::int64_t(min), std::int64_t(max));
    return value ? static_cast<std::size_t>(*value) : 0;
  }

  // A required string; empty on a problem.
  std::string required_string(const json& parent, const std::string& path, const char* key) {
    if (!required(parent, path, key)) return {};
    return string(parent, path, key).value_or(std::string{});
  }

  // A rows x cols matrix of finite numbers, row-major; empty on any problem.
  std::vector<double> matrix(const json& parent, const std::string& path, const char* key,
                             std::size_t rows, std::size_t cols) {
    const std::string field = path + "/" + key;
    if (!required(parent, path, key)) return {};
    auto it = parent.find(key);
    if (!it->is_array() || it->size() != rows) {
      fail(field, "must be an array of " + std::to_string(rows) + " rows (shape " +
                      shape(rows, cols) + "), got " +
                      (it->is_array() ? std::to_string(it->size()) + " rows" : type_name(*it)));
      return {};
    }
    std::vector<double> values;
    values.reserve(rows * cols);
    bool ok = true;
    for (std::size_t r = 0; r < rows; ++r) {
      const json& row = (*it)[r];
      const std::string row_path = field + "/" + std::to_string(r);
      if (!row.is_array() || row.size() != cols) {
        fail(row_path,
             "must be an array of " + std::to_string(cols) + " numbers (shape " +
                 shape(rows, cols) + "), got " +
                 (row.is_array() ? std::to_string(row.size()) + " values" : type_name(row)));
        ok = false;
        continue;
      }
      for (std::size_t c = 0; c < cols; ++c) {
        if (!row[c].is_number() || !std::isfinite(row[c].get<double>())) {
          fail(row_path + "/" + std::to_string(c), "must be a finite number");
          ok = false;
          continue;
        }
        values.push_back(row[c].get<double>());
      }
    }
    if (!ok) return {};
    return values;
  }

  static std::string shape(std::size_t rows, std::size_t cols) {
    return std::to_string(rows) + "x" + std::to_string(cols);
  }
};

// One number field of a parameter object: its key, where it is stored, the
// range load_params enforces and the words GET /api/params/schema shows. The
// tables below are the one source of truth for both.
template <class Owner>
struct NumberField {
  const char* key;
  double Owner::*member;
  double minimum;
  double maximum;
  bool required;
  const char* title;
  const char* description;
};

constexpr double tiny = 1e-6;  // "positive": the smallest value a length or time may take

constexpr NumberField<WanderParams> wander_fields[] = {
    {"forward_fraction", &WanderParams::forward_fraction, 0.0, 1.0, true, "Forward speed",
     "Forward speed of an unstimulated robot, fraction of max wheel speed."},
    {"turn_jitter_fraction", &WanderParams::turn_jitter_fraction, 0.0, 1.0, true, "Turn jitter",
     "Largest change of the turn command per tick, fraction of max wheel speed."},
    {"turn_max_fraction", &WanderParams::turn_max_fraction, 0.0, 1.0, true, "Largest turn",
     "Largest turn command, fraction of max wheel speed."},
    {"hormone_damping", &WanderParams::hormone_damping, 0.0, infinity, true, "Hormone damping k",
     "Wander is scaled by 1 / (1 + k * sum of hormone concentrations)."},
    {"restless_s", &WanderParams::restless_s, 0.0, infinity, true, "Restless after (s)",
     "Seconds of standing still after which wander turns in place."},
    {"restless_turn_fraction", &WanderParams::restless_turn_fraction, 0.0, 1.0, true,
     "Restless turn", "Turn command of the restless spin, fraction of max wheel speed."},
    {"restless_turn_s", &WanderParams::restless_turn_s, 0.0, 60.0, false, "Restless turn (s)",
     "Mean duration of a restless turn, seconds (default 2)."},
    {"look_around_s", &WanderParams::look_around_s, 0.0, 60.0, false, "Look around (s)",
     "Seconds of turning in place after a pickup, until the bin or a lit beacon is in view; 0 = "
     "none."},
    {"still_fraction", &WanderParams::still_fraction, 0.0, 1.0, false, "Still under",
     "Forward speed under which the robot counts as standing still, fraction of max wheel "
     "speed."},
    {"look_around_every_s", &WanderParams::look_around_every_s, 0.0, 3600.0, false,
     "Look around every (s)",
     "Carrying with neither the bin nor a lit beacon in view this long, the robot looks around "
     "again; 0 = only after a pickup."},
};

constexpr NumberField<ApproachParams> approach_fields[] = {
    {"speed_fraction", &ApproachParams::speed_fraction, 0.0, 1.0, true, "Approach speed",
     "Forward speed far from the target, fraction of max wheel speed."},
    {"turn_gain", &ApproachParams::turn_gain, 0.0, infinity, true, "Turn gain",
     "Turn command per radian of bearing, fraction of max wheel speed."},
    {"slow_m", &ApproachParams::slow_m, tiny, infinity, true, "Slow down within (m)",
     "Distance under which forward speed falls linearly to a crawl, metres."},
    {"stop_sonar_m", &ApproachParams::stop_sonar_m, 0.0, infinity, true, "Stop at sonar (m)",
     "Sonar range at which forward motion stops, metres."},
    {"yield_m", &ApproachParams::yield_m, 0.0, 100.0, false, "Yield within (m)",
     "A robot nearer the target within this range makes this one wait, metres; 0 disables."},
};

constexpr NumberField<FapParams> fap_fields[] = {
    {"trigger_m", &FapParams::trigger_m, tiny, infinity, true, "Trigger within (m)",
     "Distance to the target under which the pattern is stimulated, metres (at least act_m)."},
    {"act_m", &FapParams::act_m, tiny, infinity, true, "Act within (m)",
     "Distance at which the grip, drop or dock is attempted, metres (at most trigger_m)."},
    {"act_bearing_rad", &FapParams::act_bearing_rad, 0.0, 3.15, true, "Act bearing (rad)",
     "Largest |bearing| at which the attempt is made, radians."},
    {"success_probability", &FapParams::success_probability, 0.0, 1.0, true, "Success probability",
     "Probability that an attempt in reach succeeds."},
    {"timeout_s", &FapParams::timeout_s, tiny, infinity, true, "Timeout (s)",
     "Longest the pattern runs before it ends as failed, seconds."},
    {"refractory_s", &FapParams::refractory_s, 0.0, 3600.0, false, "Refractory (s)",
     "After a failure, seconds before the pattern may be stimulated again (default 0)."},
};
// Only the drop pattern has it.
constexpr NumberField<FapParams> turn_after_field = {
    "turn_after_s",
    &FapParams::turn_after_s,
    0.0,
    60.0,
    false,
    "Turn after (s)",
    "After a successful drop, seconds of turning in place (default 0)."};

constexpr NumberField<RechargeParams> recharge_fields[] = {
    {"below_fraction", &RechargeParams::below_fraction, 0.0, 1.0, true, "Recharge below",
     "Battery fraction under which a visible charger stimulates the pattern."},
    {"full_fraction", &RechargeParams::full_fraction, 0.0, 1.0, true, "Full at",
     "Battery fraction at which a docked robot undocks (above below_fraction)."},
};

constexpr NumberField<GlandParams> gland_fields[] = {
    {"alpha", &GlandParams::alpha, 0.0, infinity, true, "α (stimulation rate)",
     "Stimulation rate alpha_g: hormone released per unit of activation."},
    {"beta", &GlandParams::beta, 0.0, 1.0, true, "β (decay rate)",
     "Decay rate beta_g: fraction of the concentration kept each tick."},
};
// The words load_params puts before a gland field's range.
const char* gland_field_words(const char* key) {
  return std::string_view(key) == "alpha" ? " stimulation rate alpha" : " decay rate beta";
}

constexpr NumberField<ActivationSettings> activation_fields[] = {
    {"range_m", &ActivationSettings::range_m, tiny, infinity, true, "Range (m)",
     "Distance at and beyond which the activation is 0, metres."},
    {"baseline", &ActivationSettings::baseline, 0.0, 1.0, true, "Baseline",
     "Sociability: activation while a robot is in sight. Hunger: activation right after a "
     "pickup."},
    {"beacon", &ActivationSettings::beacon, 0.0, 1.0, true, "Beacon",
     "Sociability: added when carrying and a lit beacon is in sight. Delivery: activation when "
     "only a lit beacon is in sight."},
    {"ramp_s", &ActivationSettings::ramp_s, tiny, infinity, true, "Ramp (s)",
     "Hunger: seconds after the last pickup at which the activation reaches 1."},
    {"below_fraction", &ActivationSettings::below_fraction, tiny, 1.0, true, "Below",
     "Energy: battery fraction below which the robot feels a need to recharge."},
};
const NumberField<ActivationSettings>& activation_field(std::string_view key) {
  for (const auto& field : activation_fields)
    if (key == field.key) return field;
  throw std::logic_error("no activation field " + std::string(key));
}
// The settings each activation function reads, besides "function".
std::vector<const char*> activation_keys(ActivationFunction function) {
  switch (function) {
    case ActivationFunction::sonar_proximity:
    case ActivationFunction::robot_proximity:
      return {"range_m"};
    case ActivationFunction::sociability:
      return {"baseline", "beacon"};
    case ActivationFunction::hunger:
      return {"baseline", "ramp_s"};
    case ActivationFunction::energy:
      return {"below_fraction"};
    case ActivationFunction::delivery:
      return {"beacon"};
  }
  return {};
}
constexpr ActivationFunction activation_functions[] = {
    ActivationFunction::sonar_proximity, ActivationFunction::robot_proximity,
    ActivationFunction::sociability,     ActivationFunction::hunger,
    ActivationFunction::energy,          ActivationFunction::delivery};

// Reads `fields` of `object` at `path` into `out`: required ones always,
// optional ones when present; with `only`, any other key is a problem.
template <class Owner, std::size_t N>
void read_fields(Reader& r, const json& object, const std::string& path,
                 const NumberField<Owner> (&fields)[N], Owner& out, bool only = false) {
  if (only)
    for (auto it = object.begin(); it != object.end(); ++it) {
      bool known = false;
      for (const auto& field : fields) known = known || it.key() == field.key;
      if (!known) r.unknown(path, it.key());
    }
  for (const auto& field : fields)
    if (field.required || object.contains(field.key))
      out.*field.member = r.number(object, path, field.key, field.minimum, field.maximum);
}

// Taxes and training are read inline; their limits are named here for the schema.
constexpr double echo_hold_max = 0.99;
constexpr std::size_t limit_network_inputs = 16;
constexpr std::size_t limit_network_hidden = 64;
constexpr std::size_t limit_network_outputs = 16;
constexpr std::size_t max_training_seed = std::size_t{1} << 31;
constexpr std::size_t max_training_epochs = 1000000;
constexpr std::size_t max_training_samples = 100000;
// Provenance: study seeds as `reproduce --check-seeds` takes them, and a note.
constexpr std::size_t max_provenance_seed = std::size_t{1} << 30;
constexpr std::size_t max_provenance_seeds = 100000;
constexpr std::size_t max_provenance_note = 4096;
constexpr double min_learning_rate = 1e-9;
constexpr double max_learning_rate = 10.0;
constexpr double max_constant_concentration = 1e6;

bool parse_activation_function(const std::string& text, ActivationFunction& out) {
  for (auto f : activation_functions) {
    if (text == activation_function_name(f)) {
      out = f;
      return true;
    }
  }
  return false;
}

bool valid_gland_name(const std::string& name) {
  if (name.empty() || name.size() > 24) return false;
  if (!(name[0] >= 'a' && name[0] <= 'z')) return false;
  for (char ch : name)
    if (!((ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_')) return false;
  return true;
}

void read_activation(Reader& r, const json& gland, const std::string& path,
                     const std::string& gland_name, ActivationSettings& out) {
  const json* a = r.required_object(gland, path, "activation");
  if (!a) return;
  const std::string apath = path + "/activation";
  const std::string function = r.required_string(*a, apath, "function");
  if (!function.empty() && !parse_activation_function(function, out.function)) {
    r.fail(apath + "/function",
           "gland '" + gland_name + "': unknown activation function '" + function +
               "' (known: sonar_proximity, robot_proximity, sociability, hunger, energy, "
               "delivery)");
    return;
  }
  if (function.empty()) return;
  const std::string who = "gland '" + gland_name + "'";
  const auto keys = activation_keys(out.function);
  for (auto it = a->begin(); it != a->end(); ++it) {
    bool known = it.key() == "function";
    for (const char* k : keys) known = known || it.key() == k;
    if (!known) r.unknown(apath, it.key());
  }
  const ActivationSettings defaults;
  for (const char* key : keys) {
    const auto& field = activation_field(key);
    out.*field.member =
        r.number(*a, apath, field.key, field.minimum, field.maximum, defaults.*field.member, who);
  }
}

std::vector<GlandParams> read_glands(Reader& r, const json& document) {
  std::vector<GlandParams> glands;
  auto it = document.find("glands");
  if (it == document.end()) {
    r.fail("/glands", "is required");
    return glands;
  }
  if (!it->is_array()) {
    r.fail("/glands", "must be an array");
    return glands;
  }
  if (it->empty() || it->size() > max_glands) {
    r.fail("/glands", "must hold 1 to " + std::to_string(max_glands) + " glands, got " +
                          std::to_string(it->size()));
    if (it->empty()) return glands;
  }
  std::set<std::string> seen;
  for (std::size_t i = 0; i < it->size() && i < max_glands; ++i) {
    const json& g = (*it)[i];
    const std::string path = "/glands/" + std::to_string(i);
    GlandParams gland;
    if (!g.is_object()) {
      r.fail(path, "must be an object");
      glands.push_back(gland);
      continue;
    }
    r.only_keys(g, path, {"name", "activation", "stimulation", "alpha", "beta"});
    gland.name = r.required_string(g, path, "name");
    if (g.contains("name") && g["name"].is_string()) {
      if (!valid_gland_name(gland.name))
        r.fail(path + "/name",
               "'" + gland.name + "' must be short snake_case (a-z, 0-9, _; 1-24 chars)");
      else if (!seen.insert(gland.name).second)
        r.fail(path + "/name", "gland '" + gland.name + "' is declared twice");
    }
    const std::string who = "gland '" + gland.name + "'";
    const std::string stim = r.required_string(g, path, "stimulation");
    if (stim == "eq1") {
      gland.stimulation = Stimulation::eq1;
    } else if (stim == "eq6") {
      gland.stimulation = Stimulation::eq6;
    } else if (!stim.empty()) {
      r.fail(path + "/stimulation", who + ": must be \"eq1\" or \"eq6\", got \"" + stim + "\"");
    }
    for (const auto& field : gland_fields)
      gland.*field.member = r.number(g, path, field.key, field.minimum, field.maximum, 0.0,
                                     who + gland_field_words(field.key));
    read_activation(r, g, path, gland.name, gland.activation);
    glands.push_back(std::move(gland));
  }
  return glands;
}

void read_network(Reader& r, const json& taxis, const std::string& path, Taxis which,
                  const std::vector<GlandParams>& glands, NetworkParams& net) {
  // Sensitivity: {"gland": NAME} is eq. 5, {"input": [[..]], "hidden": [[..]]} is eq. 4.
  const json* n = r.required_object(taxis, path, "network");
  const json* s = r.required_object(taxis, path, "sensitivity");
  if (n) {
    const std::string npath = path + "/network";
    r.only_keys(*n, npath, {"inputs", "hidden", "outputs", "hidden_weights", "output_weights"});
    net.inputs = r.count(*n, npath, "inputs", 1, limit_network_inputs);
    if (net.inputs != 0 && net.inputs != taxis_input_count(which))
      r.fail(npath + "/inputs", std::string(taxis_name(which)) + " takes " +
                                    std::to_string(taxis_input_count(which)) + " inputs, got " +
                                    std::to_string(net.inputs));
    net.hidden = r.count(*n, npath, "hidden", 1, limit_network_hidden);
    net.outputs = r.count(*n, npath, "outputs", 1, limit_network_outputs);
    if (net.outputs != 0 && net.outputs != network_output_count)
      r.fail(npath + "/outputs",
             "must be 2 (left and right motor), got " + std::to_string(net.outputs));
    if (net.inputs == taxis_input_count(which) && net.hidden != 0 &&
        net.outputs == network_output_count) {
      net.hidden_weights = r.matrix(*n, npath, "hidden_weights", net.hidden, net.inputs + 1);
      net.output_weights = r.matrix(*n, npath, "output_weights", net.outputs, net.hidden + 1);
    }
  }
  if (!s) return;
  const std::string spath = path + "/sensitivity";
  if (s->contains("gland")) {
    r.only_keys(*s, spath, {"gland"});
    net.form = SensitivityForm::reduced;
    const std::string name = r.required_string(*s, spath, "gland");
    if (name.empty()) return;
    for (std::size_t g = 0; g < glands.size(); ++g)
      if (glands[g].name == name) {
        net.gland = g;
        return;
      }
    r.fail(spath + "/gland", "names no declared gland: '" + name + "'");
    return;
  }
  r.only_keys(*s, spath, {"input", "hidden"});
  net.form = SensitivityForm::general;
  if (!n || net.inputs == 0 || net.hidden == 0 || glands.empty()) return;
  net.input_sensitivity = r.matrix(*s, spath, "input", net.inputs + 1, glands.size());
  net.hidden_sensitivity = r.matrix(*s, spath, "hidden", net.hidden + 1, glands.size());
}

void read_fap(Reader& r, const json& faps, const char* key, FapParams& fap,
              std::initializer_list<const char*> extra_keys, const json** out_object) {
  const json* f = r.required_object(faps, "/faps", key);
  *out_object = f;
  if (!f) return;
  const std::string path = std::string("/faps/") + key;
  std::vector<const char*> known;
  for (const auto& field : fap_fields) known.push_back(field.key);
  known.insert(known.end(), extra_keys.begin(), extra_keys.end());
  for (auto it = f->begin(); it != f->end(); ++it) {
    bool found = false;
    for (const char* k : known) found = found || it.key() == k;
    if (!found) r.unknown(path, it.key());
  }
  read_fields(r, *f, path, fap_fields, fap);
  if (f->contains(turn_after_field.key))
    fap.*turn_after_field.member = r.number(*f, path, turn_after_field.key,
                                            turn_after_field.minimum, turn_after_field.maximum);
  if (fap.act_m > fap.trigger_m)
    r.fail(path + "/act_m",
           "must not exceed trigger_m (" + JsonReader::format(fap.trigger_m) + ")");
}

std::string behaviour_list() {
  std::string names;
  for (std::size_t b = 0; b < behaviour_count; ++b) {
    if (!names.empty()) names += ", ";
    names += behaviour_name(static_cast<Behaviour>(b));
  }
  return names;
}

// "provenance": {"tuned_on_study_seeds": [seeds], "note": "..."}; both optional.
void read_provenance(Reader& r, const json& p, Provenance& out) {
  if (!p.is_object()) {
    r.fail("/provenance", "must be an object");
    return;
  }
  r.only_keys(p, "/provenance", {"tuned_on_study_seeds", "note"});
  if (auto seeds = p.find("tuned_on_study_seeds"); seeds != p.end()) {
    if (!seeds->is_array()) {
      r.fail("/provenance/tuned_on_study_seeds",
             "must be an array of study seeds, not " + type_name(*seeds));
    } else if (seeds->size() > max_provenance_seeds) {
      r.fail("/provenance/tuned_on_study_seeds",
             "lists more than " + std::to_string(max_provenance_seeds) + " seeds");
    } else {
      for (std::size_t i = 0; i < seeds->size(); ++i) {
        const json& seed = (*seeds)[i];
        const bool in_range =
            seed.is_number_unsigned() ? seed.get<std::uint64_t>() <= max_provenance_seed
            : seed.is_number_integer()
                ? seed.get<std::int64_t>() >= 0 &&
                      seed.get<std::int64_t>() <= std::int64_t{max_provenance_seed}
                : false;
        if (!in_range) {
          r.fail("/provenance/tuned_on_study_seeds/" + std::to_string(i),
                 "must be a study seed from 0 to " + std::to_string(max_provenance_seed) +
                     ", not " + seed.dump());
          continue;
        }
        out.tuned_on_study_seeds.push_back(seed.get<std::uint64_t>());
      }
    }
  }
  if (auto note = p.find("note"); note != p.end()) {
    if (!note->is_string() || note->get_ref<const std::string&>().size() > max_provenance_note)
      r.fail("/provenance/note",
             "must be a string of at most " + std::to_string(max_provenance_note) + " bytes");
    else
      out.note = note->get<std::string>();
  }
}

// "ablation": {"disabled": [behaviour names], "constant_hormones": {gland: c}}.
void read_ablation(Reader& r, const json& a, const std::vector<GlandParams>& glands,
                   AblationParams& out) {
  if (!a.is_object()) {
    r.fail("/ablation", "must be an object");
    return;
  }
  r.only_keys(a, "/ablation", {"disabled", "constant_hormones"});
  if (auto d = a.find("disabled"); d != a.end()) {
    if (!d->is_array()) {
      r.fail("/ablation/disabled", "must be an array of behaviour names, not " + type_name(*d));
    } else {
      for (std::size_t i = 0; i < d->size(); ++i) {
        const std::string path = "/ablation/disabled/" + std::to_string(i);
        const json& name = (*d)[i];
        if (!name.is_string()) {
          r.fail(path, "must be a behaviour name (a string), not " + type_name(name));
          continue;
        }
        const auto text = name.get<std::string>();
        bool found = false;
        for (std::size_t b = 0; b < behaviour_count && !found; ++b)
          if (text == behaviour_name(static_cast<Behaviour>(b))) {
            found = true;
            if (out.disabled[b]) r.fail(path, "behaviour '" + text + "' is listed twice");
            out.disabled[b] = true;
          }
        if (!found)
          r.fail(path, "unknown behaviour '" + text + "' (known: " + behaviour_list() + ")");
      }
    }
  }
  if (auto c = a.find("constant_hormones"); c != a.end()) {
    if (c->is_null()) return;  // null: hormones modulate as usual (lets a merge patch undo it)
    if (!c->is_object()) {
      r.fail("/ablation/constant_hormones",
             "must be an object giving every gland's constant concentration, not " + type_name(*c));
      return;
    }
    out.constant_hormones = true;
    out.constant_concentration.assign(glands.size(), 0.0);
    for (auto it = c->begin(); it != c->end(); ++it) {
      bool known = false;
      for (const auto& g : glands) known = known || g.name == it.key();
      if (!known) r.fail("/ablation/constant_hormones/" + it.key(), "names no declared gland");
    }
    for (std::size_t g = 0; g < glands.size(); ++g)
      out.constant_concentration[g] = r.number(
          *c, "/ablation/constant_hormones", glands[g].name.c_str(), 0.0,
          max_constant_concentration, 0.0, "gland '" + glands[g].name + "' constant concentration");
  }
}

// The JSON Schema of one number field: its range as load_params checks it
// (an unbounded maximum is left out).
template <class Owner>
json number_schema(const NumberField<Owner>& field) {
  json schema = {{"type", "number"},
                 {"title", field.title},
                 {"description", field.description},
                 {"minimum", field.minimum}};
  if (field.maximum != infinity) schema["maximum"] = field.maximum;
  // An optional field left out keeps the value the struct starts with.
  if (!field.required) schema["default"] = Owner{}.*field.member;
  return schema;
}

template <class Owner, std::size_t N>
json object_schema(const char* title, const char* description,
                   const NumberField<Owner> (&fields)[N]) {
  json schema = {{"type", "object"},
                 {"title", title},
                 {"description", description},
                 {"additionalProperties", false},
                 {"properties", json::object()},
                 {"required", json::array()}};
  for (const auto& field : fields) {
    schema["properties"][field.key] = number_schema(field);
    if (field.required) schema["required"].push_back(field.key);
  }
  return schema;
}

json integer_schema(const char* title, const char* description, std::size_t minimum,
                    std::size_t maximum) {
  return {{"type", "integer"},
          {"title", title},
          {"description", description},
          {"minimum", minimum},
          {"maximum", maximum}};
}

json matrix_schema(const char* description) {
  return {{"type", "array"},
          {"description", description},
          {"items", {{"type", "array"}, {"items", {{"type", "number"}}}}}};
}

json build_params_schema() {
  // Glands: one variant per activation function, each naming only the
  // settings that function reads.
  json activation_variants = json::array();
  for (const auto function : activation_functions) {
    json variant = {{"type", "object"},
                    {"title", std::string(activation_function_name(function))},
                    {"additionalProperties", false},
                    {"required", {"function"}},
                    {"properties",
                     {{"function", {{"const", std::string(activation_function_name(function))}}}}}};
    for (const char* key : activation_keys(function)) {
      variant["properties"][key] = number_schema(activation_field(key));
      variant["required"].push_back(key);
    }
    activation_variants.push_back(std::move(variant));
  }
  json function_names = json::array();
  for (const auto function : activation_functions)
    function_names.push_back(std::string(activation_function_name(function)));

  json gland = {{"type", "object"},
                {"title", "Gland"},
                {"additionalProperties", false},
                {"required", {"name", "activation", "stimulation"}},
                {"properties",
                 {{"name",
                   {{"type", "string"},
                    {"title", "Name"},
                    {"description", "Short snake_case name, unique among the glands."},
                    {"pattern", "^[a-z][a-z0-9_]{0,23}$"}}},
                  {"stimulation",
                   {{"enum", {"eq1", "eq6"}},
                    {"title", "Stimulation"},
                    {"description",
                     "eq1: R = alpha * a; eq6 (negative feedback): R = alpha * a / "
                     "(1 + c)."}}},
                  {"activation",
                   {{"type", "object"},
                    {"title", "Activation"},
                    {"description",
                     "The activation function a_g(t) and its settings "
                     "(docs/model.md)."},
                    {"properties", {{"function", {{"enum", function_names}}}}},
                    {"required", {"function"}},
                    {"oneOf", activation_variants}}}}}};
  for (const auto& field : gland_fields) {
    gland["properties"][field.key] = number_schema(field);
    gland["required"].push_back(field.key);
  }

  json fap =
      object_schema("Fixed action pattern", "Reach, timing and success of a pattern.", fap_fields);
  json pickup = fap;
  pickup["title"] = "Pickup";
  json drop = fap;
  drop["title"] = "Drop";
  drop["properties"][turn_after_field.key] = number_schema(turn_after_field);
  json recharge = fap;
  recharge["title"] = "Recharge";
  for (const auto& field : recharge_fields) {
    recharge["properties"][field.key] = number_schema(field);
    recharge["required"].push_back(field.key);
  }

  json taxes = {{"type", "object"},
                {"title", "Taxes"},
                {"description", "The six hormone-modulated networks (section 3.1.2)."},
                {"additionalProperties", false},
                {"properties", json::object()},
                {"required", json::array()}};
  for (std::size_t i = 0; i < taxis_count; ++i) {
    const auto which = static_cast<Taxis>(i);
    const std::string name(taxis_name(which));
    const auto inputs = taxis_input_count(which);
    json taxis = {
        {"type", "object"},
        {"title", name},
        {"additionalProperties", false},
        {"required", {"range_m", "network", "sensitivity"}},
        {"properties",
         {{"range_m",
           {{"type", "number"},
            {"title", "Range (m)"},
            {"description", "Distance normalisation of the inputs, metres."},
            {"minimum", tiny}}},
          {"network",
           {{"type", "object"},
            {"additionalProperties", false},
            {"required", {"inputs", "hidden", "outputs", "hidden_weights", "output_weights"}},
            {"properties",
             {{"inputs", integer_schema("Inputs", "Network inputs of this taxis.", inputs, inputs)},
              {"hidden", integer_schema("Hidden neurons", "Size of the tanh layer.", 1,
                                        limit_network_hidden)},
              {"outputs", integer_schema("Outputs", "Left and right motor.", network_output_count,
                                         network_output_count)},
              {"hidden_weights", matrix_schema("hidden x (inputs + 1), bias in column 0.")},
              {"output_weights", matrix_schema("outputs x (hidden + 1), bias in column 0.")}}}}},
          {"sensitivity",
           {{"type", "object"},
            {"description",
             "{\"gland\": NAME} (eq. 5) or {\"input\": [[..]], \"hidden\": "
             "[[..]]} (eq. 4)."},
            {"oneOf",
             {{{"additionalProperties", false},
               {"required", {"gland"}},
               {"properties", {{"gland", {{"type", "string"}}}}}},
              {{"additionalProperties", false},
               {"required", {"input", "hidden"}},
               {"properties",
                {{"input", matrix_schema("(inputs + 1) x glands.")},
                 {"hidden", matrix_schema("(hidden + 1) x glands.")}}}}}}}}}}};
    if (which == Taxis::obstacle_avoid) {
      taxis["properties"]["echo_hold"] = {
          {"type", "number"},
          {"title", "Echo hold"},
          {"description", "Each sonar nearness is held as max(now, echo_hold * last tick's)."},
          {"minimum", 0.0},
          {"maximum", echo_hold_max}};
      taxis["required"].push_back("echo_hold");
    }
    taxes["properties"][name] = std::move(taxis);
    taxes["required"].push_back(name);
  }

  json behaviours = json::array();
  for (std::size_t b = 0; b < behaviour_count; ++b)
    behaviours.push_back(std::string(behaviour_name(static_cast<Behaviour>(b))));

  return {
      {"$schema", "https://json-schema.org/draft/2020-12/schema"},
      {"$id", "/api/params/schema"},
      {"title", "Controller parameters"},
      {"description",
       "The parameter document of GET /api/params/default; an experiment's \"params\" is a "
       "merge patch (RFC 7386) of it, and the patched document must validate. Checks the "
       "schema cannot state are made by the server too: act_m <= trigger_m, full_fraction > "
       "below_fraction, gland names unique, a reduced sensitivity names a declared gland, "
       "weight matrices of the stated shape."},
      {"type", "object"},
      {"additionalProperties", false},
      {"required", {"version", "glands", "wander", "taxes", "approach", "faps", "training"}},
      {"properties",
       {{"version", {{"const", params_version}, {"title", "Schema version"}}},
        {"glands",
         {{"type", "array"},
          {"title", "Glands"},
          {"description",
           "Every gland, in order (trace columns a_NAME, c_NAME). A merge "
           "patch replaces the array whole."},
          {"minItems", 1},
          {"maxItems", max_glands},
          {"items", gland}}},
        {"wander", object_schema("Wander",
                                 "Forward drive and a random-walk turn, both damped by "
                                 "hormones.",
                                 wander_fields)},
        {"taxes", taxes},
        {"approach",
         object_schema("Approach", "The approach phase shared by every fixed action pattern.",
                       approach_fields)},
        {"faps",
         {{"type", "object"},
          {"title", "Fixed action patterns"},
          {"additionalProperties", false},
          {"required", {"pickup", "drop", "recharge"}},
          {"properties", {{"pickup", pickup}, {"drop", drop}, {"recharge", recharge}}}}},
        {"training",
         {{"type", "object"},
          {"title", "Training"},
          {"description", "How the network weights were trained (endoswarm train)."},
          {"additionalProperties", false},
          {"required", {"seed", "epochs", "samples", "learning_rate"}},
          {"properties",
           {{"seed", integer_schema("Seed", "Training seed.", 0, max_training_seed)},
            {"epochs", integer_schema("Epochs", "Training epochs.", 1, max_training_epochs)},
            {"samples", integer_schema("Samples", "Samples per epoch.", 1, max_training_samples)},
            {"learning_rate",
             {{"type", "number"},
              {"title", "Learning rate"},
              {"description", "Step size of backprop training."},
              {"minimum", min_learning_rate},
              {"maximum", max_learning_rate}}}}}}},
        {"provenance",
         {{"type", "object"},
          {"title", "Provenance"},
          {"description",
           "The study seeds these values were tuned or judged on while they were chosen; "
           "`endoswarm reproduce` does not judge the paper's claims on them."},
          {"additionalProperties", false},
          {"properties",
           {{"tuned_on_study_seeds",
             {{"type", "array"},
              {"maxItems", max_provenance_seeds},
              {"items", {{"type", "integer"}, {"minimum", 0}, {"maximum", max_provenance_seed}}}}},
            {"note", {{"type", "string"}, {"maxLength", max_provenance_note}}}}}}},
        {"ablation",
         {{"type", "object"},
          {"title", "Ablation"},
          {"description",
           "Behaviours switched off and hormones held constant; absent means "
           "the full model."},
          {"additionalProperties", false},
          {"properties",
           {{"disabled",
             {{"type", "array"}, {"uniqueItems", true}, {"items", {{"enum", behaviours}}}}},
            {"constant_hormones",
             {{"type", {"object", "null"}},
              {"description", "Every gland's constant concentration, by gland name."},
              {"additionalProperties",
               {{"type", "number"},
                {"minimum", 0.0},
                {"maximum", max_constant_concentration}}}}}}}}}}}};
}

}  // namespace

std::string_view activation_function_name(ActivationFunction function) noexcept {
  switch (function) {
    case ActivationFunction::sonar_proximity:
      return "sonar_proximity";
    case ActivationFunction::robot_proximity:
      return "robot_proximity";
    case ActivationFunction::sociability:
      return "sociability";
    case ActivationFunction::hunger:
      return "hunger";
    case ActivationFunction::energy:
      return "energy";
    case ActivationFunction::delivery:
      return "delivery";
  }
  return "unknown";
}

std::string_view taxis_name(Taxis taxis) noexcept {
  switch (taxis) {
    case Taxis::obstacle_avoid:
      return "obstacle_avoid";
    case Taxis::separation:
      return "separation";
    case Taxis::cohesion:
      return "cohesion";
    case Taxis::seek_rubbish:
      return "seek_rubbish";
    case Taxis::seek_power:
      return "seek_power";
    case Taxis::seek_bin:
      return "seek_bin";
  }
  return "unknown";
}

std::size_t taxis_input_count(Taxis taxis) noexcept {
  return taxis == Taxis::obstacle_avoid ? 2 : 3;
}

std::shared_ptr<const Params> load_params(const json& document) {
  Reader r;
  auto params = std::make_shared<Params>();
  // Messages quote values with dump(), which recurses: refuse absurd nesting first.
  if (nested_deeper_than(document, max_json_depth)) {
    r.fail("", "is nested more than " + std::to_string(max_json_depth) + " levels deep");
    throw ValidationError("controller parameters", std::move(r.problems));
  }
  if (!document.is_object()) {
    r.fail("", "a parameter file must be a JSON object, not " + type_name(document));
    throw ValidationError("controller parameters", std::move(r.problems));
  }
  r.only_keys(document, "",
              {"version", "glands", "wander", "taxes", "approach", "faps", "training", "ablation",
               "provenance"});
  auto version = document.find("version");
  if (version == document.end()) {
    r.fail("/version", "is required (schema version " + std::to_string(params_version) + ")");
  } else if (!version->is_number_integer() || version->get<std::int64_t>() != params_version) {
    r.fail("/version", "unsupported schema version " + version->dump() + " (this build reads " +
                           std::to_string(params_version) + ")");
  }

  params->glands = read_glands(r, document);

  if (const json* w = r.required_object(document, "", "wander")) {
    read_fields(r, *w, "/wander", wander_fields, params->wander, true);
  }

  if (const json* t = r.required_object(document, "", "taxes")) {
    std::vector<const char*> names;
    for (std::size_t i = 0; i < taxis_count; ++i) {
      const auto which = static_cast<Taxis>(i);
      const std::string key(taxis_name(which));
      const json* taxis = r.required_object(*t, "/taxes", key.c_str());
      if (!taxis) continue;
      const std::string path = "/taxes/" + key;
      if (which == Taxis::obstacle_avoid) {
        r.only_keys(*taxis, path, {"range_m", "sensitivity", "network", "echo_hold"});
        params->taxes[i].echo_hold = r.number(*taxis, path, "echo_hold", 0.0, echo_hold_max);
      } else {
        r.only_keys(*taxis, path, {"range_m", "sensitivity", "network"});
      }
      params->taxes[i].range_m = r.number(*taxis, path, "range_m", tiny, infinity, 1.0);
      read_network(r, *taxis, path, which, params->glands, params->taxes[i].network);
    }
    r.only_keys(
        *t, "/taxes",
        {"obstacle_avoid", "separation", "cohesion", "seek_rubbish", "seek_power", "seek_bin"});
  }

  if (const json* a = r.required_object(document, "", "approach")) {
    read_fields(r, *a, "/approach", approach_fields, params->approach, true);
  }

  if (const json* f = r.required_object(document, "", "faps")) {
    r.only_keys(*f, "/faps", {"pickup", "drop", "recharge"});
    const json* unused = nullptr;
    read_fap(r, *f, "pickup", params->pickup, {}, &unused);
    read_fap(r, *f, "drop", params->drop, {"turn_after_s"}, &unused);
    const json* recharge = nullptr;
    read_fap(r, *f, "recharge", params->recharge.fap, {"below_fraction", "full_fraction"},
             &recharge);
    if (recharge) {
      read_fields(r, *recharge, "/faps/recharge", recharge_fields, params->recharge);
      if (params->recharge.full_fraction <= params->recharge.below_fraction &&
          recharge->contains("full_fraction") && recharge->contains("below_fraction"))
        r.fail("/faps/recharge/full_fraction", "must exceed below_fraction");
    }
  }

  if (const json* t = r.required_object(document, "", "training")) {
    r.only_keys(*t, "/training", {"seed", "epochs", "samples", "learning_rate"});
    params->training.seed = r.count(*t, "/training", "seed", 0, max_training_seed);
    params->training.epochs = r.count(*t, "/training", "epochs", 1, max_training_epochs);
    params->training.samples = r.count(*t, "/training", "samples", 1, max_training_samples);
    params->training.learning_rate =
        r.number(*t, "/training", "learning_rate", min_learning_rate, max_learning_rate, 0.01);
  }

  if (auto a = document.find("ablation"); a != document.end())
    read_ablation(r, *a, params->glands, params->ablation);

  if (auto p = document.find("provenance"); p != document.end())
    read_provenance(r, *p, params->provenance);

  if (!r.problems.empty()) throw ValidationError("controller parameters", std::move(r.problems));
  params->document = document;
  return params;
}

const nlohmann::json& default_params_json() {
  static const json document = [] {
    const auto text = find_embedded(data::embedded_files(), "default.json");
    if (!text) throw std::logic_error("default.json is not embedded in the controller library");
    return json::parse(*text);
  }();
  return document;
}

const std::shared_ptr<const Params>& default_params() {
  static const std::shared_ptr<const Params> params = load_params(default_params_json());
  return params;
}

std::shared_ptr<const Params> params_with_overrides(const nlohmann::json& overrides) {
  // merge_patch recurses: refuse absurd nesting before it runs.
  if (nested_deeper_than(overrides, max_json_depth))
    throw ValidationError(
        "controller parameters",
        {{"", "is nested more than " + std::to_string(max_json_depth) + " levels deep"}});
  json document = default_params_json();
  document.merge_patch(overrides);
  return load_params(document);
}

std::vector<std::string> gland_names(const Params& params) {
  std::vector<std::string> names;
  names.reserve(params.glands.size());
  for (const auto& g : params.glands) names.push_back(g.name);
  return names;
}

const nlohmann::json& params_document(const Params& params) {
  return params.document;
}

const nlohmann::json& params_schema() {
  static const json schema = build_params_schema();
  return schema;
}

}  // namespace endoswarm::controller

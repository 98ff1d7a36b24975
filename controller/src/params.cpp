// Loading and validating controller parameter files: every problem is collected
// with its JSON pointer path before anything is thrown.
#include "endoswarm/controller/params.hpp"

#include <cmath>
#include <initializer_list>
#include <limits>
#include <set>

#include "endoswarm/controller/json_depth.hpp"
#include "endoswarm/embedded.hpp"

ENDOSWARM_DECLARE_EMBEDDED(endoswarm::controller::data)

namespace endoswarm::controller {
namespace {

using nlohmann::json;
constexpr double infinity = std::numeric_limits<double>::infinity();

std::string type_name(const json& value) {
  if (value.is_number()) return "number";
  return value.type_name();
}

// Collects problems while reading fields of a JSON document.
class Reader {
 public:
  std::vector<Problem> problems;

  void problem(std::string path, std::string message) {
    problems.push_back({std::move(path), std::move(message)});
  }

  // The object at `path`, or nullptr (with a problem) when absent or not an object.
  const json* object(const json& parent, const std::string& path, const char* key) {
    const std::string field = path + "/" + key;
    auto it = parent.find(key);
    if (it == parent.end()) {
      problem(field, "is missing (an object is required)");
      return nullptr;
    }
    if (!it->is_object()) {
      problem(field, "must be an object, not " + type_name(*it));
      return nullptr;
    }
    return &*it;
  }

  // Reports keys of `object` that are not in `known` (catches typos).
  void only_keys(const json& object, const std::string& path,
                 std::initializer_list<const char*> known) {
    for (auto it = object.begin(); it != object.end(); ++it) {
      bool found = false;
      for (const char* k : known) found = found || it.key() == k;
      if (!found) problem(path + "/" + it.key(), "is not a known field");
    }
  }

  double number(const json& parent, const std::string& path, const char* key, double min,
                double max, double fallback = 0.0, const std::string& what = {}) {
    const std::string field = path + "/" + key;
    auto it = parent.find(key);
    if (it == parent.end()) {
      problem(field, "is missing (a number is required)");
      return fallback;
    }
    if (!it->is_number()) {
      problem(field, "must be a number, not " + type_name(*it));
      return fallback;
    }
    const double value = it->get<double>();
    if (!std::isfinite(value) || value < min || value > max) {
      std::string range = "must be in [" + format(min) + ", " + format(max) + "]";
      if (max == infinity) range = "must be >= " + format(min);
      problem(field, (what.empty() ? "" : what + ": ") + range + ", got " + format(value));
      return fallback;
    }
    return value;
  }

  std::size_t count(const json& parent, const std::string& path, const char* key, std::size_t min,
                    std::size_t max) {
    const std::string field = path + "/" + key;
    auto it = parent.find(key);
    if (it == parent.end()) {
      problem(field, "is missing (an integer is required)");
      return 0;
    }
    if (!it->is_number_integer()) {
      problem(field, "must be an integer, not " + type_name(*it));
      return 0;
    }
    const auto value = it->get<std::int64_t>();
    if (value < static_cast<std::int64_t>(min) || value > static_cast<std::int64_t>(max)) {
      problem(field, "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " +
                         std::to_string(value));
      return 0;
    }
    return static_cast<std::size_t>(value);
  }

  std::string string(const json& parent, const std::string& path, const char* key) {
    const std::string field = path + "/" + key;
    auto it = parent.find(key);
    if (it == parent.end()) {
      problem(field, "is missing (a string is required)");
      return {};
    }
    if (!it->is_string()) {
      problem(field, "must be a string, not " + type_name(*it));
      return {};
    }
    return it->get<std::string>();
  }

  // A rows x cols matrix of finite numbers, row-major; empty on any problem.
  std::vector<double> matrix(const json& parent, const std::string& path, const char* key,
                             std::size_t rows, std::size_t cols) {
    const std::string field = path + "/" + key;
    auto it = parent.find(key);
    if (it == parent.end()) {
      problem(field, "is missing (a " + shape(rows, cols) + " array of rows is required)");
      return {};
    }
    if (!it->is_array() || it->size() != rows) {
      problem(field, "must be an array of " + std::to_string(rows) + " rows (shape " +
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
        problem(row_path,
                "must be an array of " + std::to_string(cols) + " numbers (shape " +
                    shape(rows, cols) + "), got " +
                    (row.is_array() ? std::to_string(row.size()) + " values" : type_name(row)));
        ok = false;
        continue;
      }
      for (std::size_t c = 0; c < cols; ++c) {
        if (!row[c].is_number() || !std::isfinite(row[c].get<double>())) {
          problem(row_path + "/" + std::to_string(c), "must be a finite number");
          ok = false;
          continue;
        }
        values.push_back(row[c].get<double>());
      }
    }
    if (!ok) return {};
    return values;
  }

  static std::string format(double value) {
    if (std::abs(value) < 1e15 && value == std::floor(value))
      return std::to_string(static_cast<long long>(value));
    json j = value;
    return j.dump();
  }
  static std::string shape(std::size_t rows, std::size_t cols) {
    return std::to_string(rows) + "x" + std::to_string(cols);
  }
};

bool parse_activation_function(const std::string& text, ActivationFunction& out) {
  for (auto f : {ActivationFunction::sonar_proximity, ActivationFunction::robot_proximity,
                 ActivationFunction::sociability, ActivationFunction::hunger,
                 ActivationFunction::energy, ActivationFunction::delivery}) {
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
  const json* a = r.object(gland, path, "activation");
  if (!a) return;
  const std::string apath = path + "/activation";
  const std::string function = r.string(*a, apath, "function");
  if (!function.empty() && !parse_activation_function(function, out.function)) {
    r.problem(apath + "/function",
              "gland '" + gland_name + "': unknown activation function '" + function +
                  "' (known: sonar_proximity, robot_proximity, sociability, hunger, energy, "
                  "delivery)");
    return;
  }
  if (function.empty()) return;
  const std::string who = "gland '" + gland_name + "'";
  switch (out.function) {
    case ActivationFunction::sonar_proximity:
    case ActivationFunction::robot_proximity:
      r.only_keys(*a, apath, {"function", "range_m"});
      out.range_m = r.number(*a, apath, "range_m", 1e-6, infinity, 1.0, who);
      break;
    case ActivationFunction::sociability:
      r.only_keys(*a, apath, {"function", "baseline", "beacon"});
      out.baseline = r.number(*a, apath, "baseline", 0.0, 1.0, 0.0, who);
      out.beacon = r.number(*a, apath, "beacon", 0.0, 1.0, 0.0, who);
      break;
    case ActivationFunction::hunger:
      r.only_keys(*a, apath, {"function", "baseline", "ramp_s"});
      out.baseline = r.number(*a, apath, "baseline", 0.0, 1.0, 0.0, who);
      out.ramp_s = r.number(*a, apath, "ramp_s", 1e-6, infinity, 60.0, who);
      break;
    case ActivationFunction::energy:
      r.only_keys(*a, apath, {"function", "below_fraction"});
      out.below_fraction = r.number(*a, apath, "below_fraction", 1e-6, 1.0, 0.5, who);
      break;
    case ActivationFunction::delivery:
      r.only_keys(*a, apath, {"function", "beacon"});
      out.beacon = r.number(*a, apath, "beacon", 0.0, 1.0, 0.0, who);
      break;
  }
}

std::vector<GlandParams> read_glands(Reader& r, const json& document) {
  std::vector<GlandParams> glands;
  auto it = document.find("glands");
  if (it == document.end()) {
    r.problem("/glands", "is missing (an array of glands is required)");
    return glands;
  }
  if (!it->is_array()) {
    r.problem("/glands", "must be an array, not " + type_name(*it));
    return glands;
  }
  if (it->empty() || it->size() > 8) {
    r.problem("/glands", "must hold 1 to 8 glands, got " + std::to_string(it->size()));
    if (it->empty()) return glands;
  }
  std::set<std::string> seen;
  for (std::size_t i = 0; i < it->size() && i < 8; ++i) {
    const json& g = (*it)[i];
    const std::string path = "/glands/" + std::to_string(i);
    GlandParams gland;
    if (!g.is_object()) {
      r.problem(path, "must be an object, not " + type_name(g));
      glands.push_back(gland);
      continue;
    }
    r.only_keys(g, path, {"name", "activation", "stimulation", "alpha", "beta"});
    gland.name = r.string(g, path, "name");
    if (g.contains("name") && g["name"].is_string()) {
      if (!valid_gland_name(gland.name))
        r.problem(path + "/name",
                  "'" + gland.name + "' must be short snake_case (a-z, 0-9, _; 1-24 chars)");
      else if (!seen.insert(gland.name).second)
        r.problem(path + "/name", "gland '" + gland.name + "' is declared twice");
    }
    const std::string who = "gland '" + gland.name + "'";
    const std::string stim = r.string(g, path, "stimulation");
    if (stim == "eq1") {
      gland.stimulation = Stimulation::eq1;
    } else if (stim == "eq6") {
      gland.stimulation = Stimulation::eq6;
    } else if (!stim.empty()) {
      r.problem(path + "/stimulation", who + ": must be \"eq1\" or \"eq6\", got \"" + stim + "\"");
    }
    gland.alpha = r.number(g, path, "alpha", 0.0, infinity, 0.0, who + " stimulation rate alpha");
    gland.beta = r.number(g, path, "beta", 0.0, 1.0, 0.0, who + " decay rate beta");
    read_activation(r, g, path, gland.name, gland.activation);
    glands.push_back(std::move(gland));
  }
  return glands;
}

void read_network(Reader& r, const json& taxis, const std::string& path, Taxis which,
                  const std::vector<GlandParams>& glands, NetworkParams& net) {
  // Sensitivity: {"gland": NAME} is eq. 5, {"input": [[..]], "hidden": [[..]]} is eq. 4.
  const json* n = r.object(taxis, path, "network");
  const json* s = r.object(taxis, path, "sensitivity");
  if (n) {
    const std::string npath = path + "/network";
    r.only_keys(*n, npath, {"inputs", "hidden", "outputs", "hidden_weights", "output_weights"});
    net.inputs = r.count(*n, npath, "inputs", 1, 16);
    if (net.inputs != 0 && net.inputs != taxis_input_count(which))
      r.problem(npath + "/inputs", std::string(taxis_name(which)) + " takes " +
                                       std::to_string(taxis_input_count(which)) + " inputs, got " +
                                       std::to_string(net.inputs));
    net.hidden = r.count(*n, npath, "hidden", 1, 64);
    net.outputs = r.count(*n, npath, "outputs", 1, 16);
    if (net.outputs != 0 && net.outputs != network_output_count)
      r.problem(npath + "/outputs",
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
    const std::string name = r.string(*s, spath, "gland");
    if (name.empty()) return;
    for (std::size_t g = 0; g < glands.size(); ++g)
      if (glands[g].name == name) {
        net.gland = g;
        return;
      }
    r.problem(spath + "/gland", "names no declared gland: '" + name + "'");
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
  const json* f = r.object(faps, "/faps", key);
  *out_object = f;
  if (!f) return;
  const std::string path = std::string("/faps/") + key;
  std::vector<const char*> known = {"trigger_m",           "act_m",     "act_bearing_rad",
                                    "success_probability", "timeout_s", "refractory_s"};
  known.insert(known.end(), extra_keys.begin(), extra_keys.end());
  for (auto it = f->begin(); it != f->end(); ++it) {
    bool found = false;
    for (const char* k : known) found = found || it.key() == k;
    if (!found) r.problem(path + "/" + it.key(), "is not a known field");
  }
  fap.trigger_m = r.number(*f, path, "trigger_m", 1e-6, infinity);
  fap.act_m = r.number(*f, path, "act_m", 1e-6, infinity);
  fap.act_bearing_rad = r.number(*f, path, "act_bearing_rad", 0.0, 3.15);
  fap.success_probability = r.number(*f, path, "success_probability", 0.0, 1.0);
  fap.timeout_s = r.number(*f, path, "timeout_s", 1e-6, infinity);
  if (f->contains("refractory_s"))
    fap.refractory_s = r.number(*f, path, "refractory_s", 0.0, 3600.0);
  if (f->contains("turn_after_s"))
    fap.turn_after_s = r.number(*f, path, "turn_after_s", 0.0, 60.0);
  if (fap.act_m > fap.trigger_m)
    r.problem(path + "/act_m", "must not exceed trigger_m (" + Reader::format(fap.trigger_m) + ")");
}

std::string behaviour_list() {
  std::string names;
  for (std::size_t b = 0; b < behaviour_count; ++b) {
    if (!names.empty()) names += ", ";
    names += behaviour_name(static_cast<Behaviour>(b));
  }
  return names;
}

// "ablation": {"disabled": [behaviour names], "constant_hormones": {gland: c}}.
void read_ablation(Reader& r, const json& a, const std::vector<GlandParams>& glands,
                   AblationParams& out) {
  if (!a.is_object()) {
    r.problem("/ablation", "must be an object, not " + type_name(a));
    return;
  }
  r.only_keys(a, "/ablation", {"disabled", "constant_hormones"});
  if (auto d = a.find("disabled"); d != a.end()) {
    if (!d->is_array()) {
      r.problem("/ablation/disabled", "must be an array of behaviour names, not " + type_name(*d));
    } else {
      for (std::size_t i = 0; i < d->size(); ++i) {
        const std::string path = "/ablation/disabled/" + std::to_string(i);
        const json& name = (*d)[i];
        if (!name.is_string()) {
          r.problem(path, "must be a behaviour name (a string), not " + type_name(name));
          continue;
        }
        const auto text = name.get<std::string>();
        bool found = false;
        for (std::size_t b = 0; b < behaviour_count && !found; ++b)
          if (text == behaviour_name(static_cast<Behaviour>(b))) {
            found = true;
            if (out.disabled[b]) r.problem(path, "behaviour '" + text + "' is listed twice");
            out.disabled[b] = true;
          }
        if (!found)
          r.problem(path, "unknown behaviour '" + text + "' (known: " + behaviour_list() + ")");
      }
    }
  }
  if (auto c = a.find("constant_hormones"); c != a.end()) {
    if (c->is_null()) return;  // null: hormones modulate as usual (lets a merge patch undo it)
    if (!c->is_object()) {
      r.problem(
          "/ablation/constant_hormones",
          "must be an object giving every gland's constant concentration, not " + type_name(*c));
      return;
    }
    out.constant_hormones = true;
    out.constant_concentration.assign(glands.size(), 0.0);
    for (auto it = c->begin(); it != c->end(); ++it) {
      bool known = false;
      for (const auto& g : glands) known = known || g.name == it.key();
      if (!known) r.problem("/ablation/constant_hormones/" + it.key(), "names no declared gland");
    }
    for (std::size_t g = 0; g < glands.size(); ++g)
      out.constant_concentration[g] =
          r.number(*c, "/ablation/constant_hormones", glands[g].name.c_str(), 0.0, 1e6, 0.0,
                   "gland '" + glands[g].name + "' constant concentration");
  }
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
    r.problem("", "is nested more than " + std::to_string(max_json_depth) + " levels deep");
    throw ValidationError("controller parameters", std::move(r.problems));
  }
  if (!document.is_object()) {
    r.problem("", "a parameter file must be a JSON object, not " + type_name(document));
    throw ValidationError("controller parameters", std::move(r.problems));
  }
  r.only_keys(document, "",
              {"version", "glands", "wander", "taxes", "approach", "faps", "training", "ablation"});
  auto version = document.find("version");
  if (version == document.end()) {
    r.problem("/version", "is missing (schema version " + std::to_string(params_version) + ")");
  } else if (!version->is_number_integer() || version->get<std::int64_t>() != params_version) {
    r.problem("/version", "unsupported schema version " + version->dump() + " (this build reads " +
                              std::to_string(params_version) + ")");
  }

  params->glands = read_glands(r, document);

  if (const json* w = r.object(document, "", "wander")) {
    r.only_keys(*w, "/wander",
                {"forward_fraction", "turn_jitter_fraction", "turn_max_fraction", "hormone_damping",
                 "restless_s", "restless_turn_fraction", "restless_turn_s", "look_around_s",
                 "look_around_every_s", "still_fraction"});
    auto& wander = params->wander;
    wander.forward_fraction = r.number(*w, "/wander", "forward_fraction", 0.0, 1.0);
    wander.turn_jitter_fraction = r.number(*w, "/wander", "turn_jitter_fraction", 0.0, 1.0);
    wander.turn_max_fraction = r.number(*w, "/wander", "turn_max_fraction", 0.0, 1.0);
    wander.hormone_damping = r.number(*w, "/wander", "hormone_damping", 0.0, infinity);
    wander.restless_s = r.number(*w, "/wander", "restless_s", 0.0, infinity);
    wander.restless_turn_fraction = r.number(*w, "/wander", "restless_turn_fraction", 0.0, 1.0);
    // Optional (added to schema version 1 later; files without it keep 2 s).
    if (w->contains("restless_turn_s"))
      wander.restless_turn_s = r.number(*w, "/wander", "restless_turn_s", 0.0, 60.0);
    if (w->contains("look_around_s"))
      wander.look_around_s = r.number(*w, "/wander", "look_around_s", 0.0, 60.0);
    if (w->contains("still_fraction"))
      wander.still_fraction = r.number(*w, "/wander", "still_fraction", 0.0, 1.0);
    if (w->contains("look_around_every_s"))
      wander.look_around_every_s = r.number(*w, "/wander", "look_around_every_s", 0.0, 3600.0);
  }

  if (const json* t = r.object(document, "", "taxes")) {
    std::vector<const char*> names;
    for (std::size_t i = 0; i < taxis_count; ++i) {
      const auto which = static_cast<Taxis>(i);
      const std::string key(taxis_name(which));
      const json* taxis = r.object(*t, "/taxes", key.c_str());
      if (!taxis) continue;
      const std::string path = "/taxes/" + key;
      if (which == Taxis::obstacle_avoid) {
        r.only_keys(*taxis, path, {"range_m", "sensitivity", "network", "echo_hold"});
        params->taxes[i].echo_hold = r.number(*taxis, path, "echo_hold", 0.0, 0.99);
      } else {
        r.only_keys(*taxis, path, {"range_m", "sensitivity", "network"});
      }
      params->taxes[i].range_m = r.number(*taxis, path, "range_m", 1e-6, infinity, 1.0);
      read_network(r, *taxis, path, which, params->glands, params->taxes[i].network);
    }
    r.only_keys(
        *t, "/taxes",
        {"obstacle_avoid", "separation", "cohesion", "seek_rubbish", "seek_power", "seek_bin"});
  }

  if (const json* a = r.object(document, "", "approach")) {
    r.only_keys(*a, "/approach",
                {"speed_fraction", "turn_gain", "slow_m", "stop_sonar_m", "yield_m"});
    params->approach.speed_fraction = r.number(*a, "/approach", "speed_fraction", 0.0, 1.0);
    params->approach.turn_gain = r.number(*a, "/approach", "turn_gain", 0.0, infinity);
    params->approach.slow_m = r.number(*a, "/approach", "slow_m", 1e-6, infinity);
    params->approach.stop_sonar_m = r.number(*a, "/approach", "stop_sonar_m", 0.0, infinity);
    if (a->contains("yield_m"))
      params->approach.yield_m = r.number(*a, "/approach", "yield_m", 0.0, 100.0);
  }

  if (const json* f = r.object(document, "", "faps")) {
    r.only_keys(*f, "/faps", {"pickup", "drop", "recharge"});
    const json* unused = nullptr;
    read_fap(r, *f, "pickup", params->pickup, {}, &unused);
    read_fap(r, *f, "drop", params->drop, {"turn_after_s"}, &unused);
    const json* recharge = nullptr;
    read_fap(r, *f, "recharge", params->recharge.fap, {"below_fraction", "full_fraction"},
             &recharge);
    if (recharge) {
      params->recharge.below_fraction =
          r.number(*recharge, "/faps/recharge", "below_fraction", 0.0, 1.0);
      params->recharge.full_fraction =
          r.number(*recharge, "/faps/recharge", "full_fraction", 0.0, 1.0);
      if (params->recharge.full_fraction <= params->recharge.below_fraction &&
          recharge->contains("full_fraction") && recharge->contains("below_fraction"))
        r.problem("/faps/recharge/full_fraction", "must exceed below_fraction");
    }
  }

  if (const json* t = r.object(document, "", "training")) {
    r.only_keys(*t, "/training", {"seed", "epochs", "samples", "learning_rate"});
    params->training.seed = r.count(*t, "/training", "seed", 0, 1u << 31);
    params->training.epochs = r.count(*t, "/training", "epochs", 1, 1000000);
    params->training.samples = r.count(*t, "/training", "samples", 1, 100000);
    params->training.learning_rate = r.number(*t, "/training", "learning_rate", 1e-9, 10.0, 0.01);
  }

  if (auto a = document.find("ablation"); a != document.end())
    read_ablation(r, *a, params->glands, params->ablation);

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

}  // namespace endoswarm::controller

#include "service/imports.hpp"

#include <charconv>
#include <cmath>
#include <set>

#include "endoswarm/controller/controller.hpp"
#include "endoswarm/core/json_reader.hpp"
#include "endoswarm/sim/run.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "service/csv.hpp"
#include "service/problem.hpp"

namespace endoswarm::service {
namespace {

using nlohmann::json;

HttpError invalid(std::vector<Problem> problems) {
  const auto n = problems.size();
  return HttpError(
      http::status::unprocessable_entity,
      "the import has " + std::to_string(n) + (n == 1 ? " invalid field" : " invalid fields"),
      std::move(problems));
}

bool is_plan_id(const json& value) {
  if (!value.is_string()) return false;
  const auto& text = value.get_ref<const std::string&>();
  if (text.size() != 16) return false;
  for (const char c : text)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

// The fields of one CSV line (no quoting: the files hold numbers and plain names).
void split_fields(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  while (true) {
    const auto comma = line.find(',');
    fields.push_back(line.substr(0, comma));
    if (comma == std::string_view::npos) return;
    line.remove_prefix(comma + 1);
  }
}

std::optional<int> whole(std::string_view text, int min, int max) {
  int value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc{} || end != text.data() + text.size() || value < min ||
      value > max)
    return std::nullopt;
  return value;
}

bool is_name(std::string_view text) {
  if (text.empty() || text.size() > 64) return false;
  for (const char c : text)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-')) return false;
  return true;
}

// Calls `line` for each line of `csv` (a final newline is optional); stops when it returns false.
template <class Line>
void for_each_line(std::string_view csv, Line&& line) {
  std::size_t number = 0;
  while (!csv.empty()) {
    const auto newline = csv.find('\n');
    auto text = csv.substr(0, newline);
    csv = newline == std::string_view::npos ? std::string_view() : csv.substr(newline + 1);
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    if (!line(number++, text)) return;
  }
}

std::optional<std::vector<store::EventRow>> parse_events_csv(std::string_view csv, int robots,
                                                             double duration_s,
                                                             const std::string& path,
                                                             std::vector<Problem>& problems) {
  std::set<std::string_view> kinds;
  for (int k = 0; k <= int(sim::EventKind::battery_empty); ++k)
    kinds.insert(sim::event_kind_name(sim::EventKind(k)));
  std::vector<store::EventRow> events;
  std::vector<std::string_view> fields;
  bool ok = true;
  for_each_line(csv, [&](std::size_t n, std::string_view line) {
    if (n == 0) {
      if (line != "t_s,robot,event,success") {
        problems.push_back({path, "must start with the header t_s,robot,event,success"});
        ok = false;
      }
      return ok;
    }
    split_fields(line, fields);
    const auto t = fields.size() == 4 ? parse_number(fields[0]) : std::nullopt;
    const auto robot = fields.size() == 4 ? whole(fields[1], 0, robots - 1) : std::nullopt;
    const auto success = fields.size() == 4 ? whole(fields[3], 0, 1) : std::nullopt;
    if (!t || *t < 0 || *t > duration_s || !robot || !success || !kinds.count(fields[2])) {
      problems.push_back({path, "line " + std::to_string(n + 1) +
                                    " is not an event (t_s within the duration, a robot of "
                                    "the run, a known event, success 0 or 1)"});
      ok = false;
      return false;
    }
    events.push_back({*t, *robot, std::string(fields[2]), *success == 1});
    return true;
  });
  if (!ok) return std::nullopt;
  if (csv.empty()) {
    problems.push_back({path, "must start with the header t_s,robot,event,success"});
    return std::nullopt;
  }
  return events;
}

}  // namespace

ImportHeader parse_import_header(const json& body, const std::vector<std::string>& allowed_keys) {
  if (!body.is_object() || !body.contains("experiment") || !body.contains("plan_id"))
    throw HttpError(http::status::unprocessable_entity,
                    "an import is an object with the plan id and the experiment",
                    {{"", "must be an object with \"plan_id\" and \"experiment\""}});
  for (const auto& [key, value] : body.items())
    if (key != "experiment" && key != "plan_id" && key != "scenario_document" &&
        std::find(allowed_keys.begin(), allowed_keys.end(), key) == allowed_keys.end())
      throw HttpError(http::status::unprocessable_entity, "unknown field of an import",
                      {{"/" + key, "is not a field of an import"}});
  std::vector<Problem> problems;
  ImportHeader header;
  if (!is_plan_id(body["plan_id"]))
    problems.push_back({"/plan_id", "must be the plan's id, 16 lowercase hex digits"});
  else
    header.plan_id = body["plan_id"].get<std::string>();
  std::shared_ptr<const sim::Scenario> custom;
  if (const auto it = body.find("scenario_document"); it != body.end()) {
    try {
      if (!it->is_object()) throw ValidationError("scenario", {{"", "must be an object"}});
      custom = sim::load_scenario(*it);
      if (const auto builtin = sim::find_builtin_scenario(sim::scenario_name(*custom))) {
        if (sim::scenario_document(*builtin) != sim::scenario_document(*custom))
          problems.push_back({"/scenario_document/name",
                              "is the name of a built-in scenario, but the document differs "
                              "from it: give the scenario another name"});
        custom = nullptr;
      }
    } catch (const ValidationError& e) {
      for (const auto& p : e.problems()) problems.push_back({"/scenario_document" + p.path, p.message});
      custom = nullptr;
    }
  }
  if (!problems.empty()) throw invalid(std::move(problems));
  // What a plan may hold, but no more runs than an import takes.
  const sim::Limits limits{.max_runs = import_limits.max_runs};
  try {
    header.config = sim::from_json(body["experiment"], limits, custom);
  } catch (const ValidationError& e) {
    for (const auto& p : e.problems()) problems.push_back({"/experiment" + p.path, p.message});
    throw invalid(std::move(problems));
  }
  header.stored_config = sim::to_json(header.config);
  header.stored_config["plan_id"] = header.plan_id;
  if (custom) header.stored_config["scenario_document"] = sim::scenario_document(*custom);
  return header;
}

sim::ExperimentSpec import_config(const std::string& stored_config_json) {
  return sim::from_stored_json(json::parse(stored_config_json));
}

std::optional<store::RunOutput> imported_output(const json& run, const store::NewRun& expected,
                                                const sim::ExperimentSpec& config,
                                                const std::string& path,
                                                std::vector<Problem>& problems) {
  const auto fail = [&](const std::string& where, const std::string& message) {
    problems.push_back({path + where, message});
    return std::nullopt;
  };
  JsonReader reader;  // the object and its fields, worded as every input's
  reader.object(run, path, {"index", "robots", "repetition", "seed", "result", "events_csv"},
                {"robots", "repetition", "seed", "result"});
  if (!reader.problems.empty()) {
    problems.insert(problems.end(), reader.problems.begin(), reader.problems.end());
    return std::nullopt;
  }
  if (run.value("robots", json()) != json(expected.robots) ||
      run.value("repetition", json()) != json(expected.repetition) ||
      run.value("seed", json()) != json(expected.seed))
    return fail("", "must be the run with robots " + std::to_string(expected.robots) +
                        ", repetition " + std::to_string(expected.repetition) + " and seed " +
                        std::to_string(expected.seed) + " (runs in the experiment's order)");
  const auto it = run.find("result");
  if (it == run.end() || !it->is_object())
    return fail("/result", "must be the JSON object `endoswarm run` prints");
  const json& r = *it;
  if (r.value("robots", json()) != json(expected.robots) ||
      r.value("seed", json()) != json(expected.seed))
    return fail("/result", "is the result of another run (robots or seed differ)");
  if (r.value("duration_s", json()) != json(config.duration_s))
    return fail("/result/duration_s", "must be the experiment's duration");
  if (r.value("cancelled", json()) != json(false))
    return fail("/result/cancelled", "must be false: only finished runs can be imported");
  const auto finite = [](const json& v, double max) {
    return v.is_number() && std::isfinite(v.get<double>()) && v.get<double>() >= 0 &&
           v.get<double>() <= max;
  };
  if (!finite(r.value("simulated_s", json()), config.duration_s))
    return fail("/result/simulated_s", "must be a number from 0 to the duration");
  if (!finite(r.value("wall_s", json()), 1e9))
    return fail("/result/wall_s", "must be a number of seconds");
  const auto& metrics = r.value("metrics", json());
  if (!metrics.is_object()) return fail("/result/metrics", "must be an object");
  const auto& glands = r.value("glands", json());
  if (!glands.is_array() || glands.size() > controller::max_glands)
    return fail("/result/glands", "must be an array of gland names");
  for (const auto& g : glands)
    if (!g.is_string() || !is_name(g.get_ref<const std::string&>()))
      return fail("/result/glands", "must be an array of gland names");
  const auto& checkpoints = r.value("checkpoints", json());
  if (!checkpoints.is_array() || checkpoints.size() != config.checkpoints_s.size())
    return fail("/result/checkpoints", "must hold one entry per checkpoint of the experiment");
  store::RunOutput output;
  for (std::size_t c = 0; c < checkpoints.size(); ++c) {
    const auto& cp = checkpoints[c];
    const std::string where = "/result/checkpoints/" + std::to_string(c);
    if (!cp.is_object() || cp.value("t_s", json()) != json(config.checkpoints_s[c]))
      return fail(where + "/t_s", "must be " + json(config.checkpoints_s[c]).dump());
    const auto& collected = cp.value("collected", json());
    const auto& per_robot = cp.value("per_robot", json());
    if (!collected.is_number_unsigned() || collected.get<std::uint64_t>() > 1'000'000'000)
      return fail(where + "/collected", "must be a whole number of rubbish items");
    if (!per_robot.is_array() || per_robot.size() != std::size_t(expected.robots))
      return fail(where + "/per_robot", "must hold one count per robot");
    for (const auto& v : per_robot)
      if (!v.is_number_unsigned() || v.get<std::uint64_t>() > 1'000'000'000)
        return fail(where + "/per_robot", "must hold whole numbers");
    output.checkpoints.push_back({config.checkpoints_s[c], collected.get<int>(), per_robot.dump()});
  }
  if (const auto events = run.find("events_csv"); events != run.end()) {
    if (!events->is_string()) return fail("/events_csv", "must be the text of run-I.events.csv");
    auto parsed = parse_events_csv(events->get_ref<const std::string&>(), expected.robots,
                                   config.duration_s, path + "/events_csv", problems);
    if (!parsed) return std::nullopt;
    output.events = std::move(*parsed);
  }
  output.metrics_json = metrics.dump();
  output.result_json = r.dump();
  output.gland_names_json = glands.dump();
  output.wall_s = r["wall_s"].get<double>();
  output.simulated_s = r["simulated_s"].get<double>();
  return output;
}

std::optional<std::vector<store::TraceRowData>> parse_trace_csv(
    std::string_view csv, const std::vector<std::string>& gland_names, int robots,
    double duration_s, const std::string& path, std::vector<Problem>& problems) {
  const auto columns = trace_columns(gland_names);
  std::string header;
  for (const auto& c : columns) header += (header.empty() ? "" : ",") + c;
  std::vector<store::TraceRowData> rows;
  std::vector<std::string_view> fields;
  std::string why;
  const auto row_problem = [&](std::size_t n, const std::string& what) {
    why = "line " + std::to_string(n + 1) + ": " + what;
    return false;
  };
  for_each_line(csv, [&](std::size_t n, std::string_view line) {
    if (n == 0) {
      if (line != header) why = "must start with the header of the run's trace: " + header;
      return why.empty();
    }
    split_fields(line, fields);
    if (fields.size() != columns.size())
      return row_problem(n, "has " + std::to_string(fields.size()) + " fields, not " +
                                std::to_string(columns.size()));
    store::TraceRowData row;
    const auto t = parse_number(fields[0]);
    const auto robot = whole(fields[1], 0, robots - 1);
    if (!t || *t < 0 || *t > duration_s) return row_problem(n, "t_s is not within the duration");
    if (!robot) return row_problem(n, "robot is not a robot of the run");
    row.t_s = *t;
    row.robot = *robot;
    double* values[] = {&row.x_m, &row.y_m, &row.theta_rad, &row.speed_mps, &row.battery};
    for (std::size_t i = 0; i < 5; ++i) {
      const auto v = parse_number(fields[2 + i]);
      if (!v) return row_problem(n, columns[2 + i] + " is not a finite number");
      *values[i] = *v;
    }
    bool* flags[] = {&row.carrying, &row.beacon, &row.crashed};
    for (std::size_t i = 0; i < 3; ++i) {
      const auto v = whole(fields[trace_column_carrying + i], 0, 1);
      if (!v) return row_problem(n, columns[trace_column_carrying + i] + " is not 0 or 1");
      *flags[i] = *v == 1;
    }
    if (!is_name(fields[trace_column_behaviour]))
      return row_problem(n, "behaviour is not a behaviour name");
    row.behaviour = std::string(fields[trace_column_behaviour]);
    for (std::size_t g = 0; g < gland_names.size(); ++g) {
      const auto a = parse_number(fields[trace_column_first_gland + 2 * g]);
      const auto c = parse_number(fields[trace_column_first_gland + 2 * g + 1]);
      if (!a || !c) return row_problem(n, "a gland column is not a finite number");
      row.activation.push_back(*a);
      row.concentration.push_back(*c);
    }
    // Whole samples in order: robots 0..robots-1 at each t_s, t_s rising.
    if (!rows.empty()) {
      const auto& last = rows.back();
      const bool next_robot = row.t_s == last.t_s && row.robot == last.robot + 1;
      const bool next_sample = row.t_s > last.t_s && last.robot == robots - 1 && row.robot == 0;
      if (!next_robot && !next_sample)
        return row_problem(n, "rows must come in (t_s, robot) order, each sample holding every "
                              "robot of the run");
    } else if (row.robot != 0) {
      return row_problem(n, "a sample must start with robot 0");
    }
    rows.push_back(std::move(row));
    return true;
  });
  if (why.empty() && csv.empty()) why = "must start with the header of the run's trace: " + header;
  if (why.empty() && !rows.empty() && rows.back().robot != robots - 1)
    why = "the last sample does not hold every robot of the run";
  if (!why.empty()) {
    problems.push_back({path, why});
    return std::nullopt;
  }
  return rows;
}

std::int64_t max_trace_samples(const sim::ExperimentSpec& config) {
  if (!(config.trace_interval_s > 0)) return 0;
  return static_cast<std::int64_t>(std::floor(config.duration_s / config.trace_interval_s)) + 2;
}

std::string encode_staged_run(const store::RunOutput& output) {
  json checkpoints = json::array(), events = json::array();
  for (const auto& c : output.checkpoints)
    checkpoints.push_back({c.t_s, c.collected, c.per_robot_json});
  for (const auto& e : output.events) events.push_back({e.t_s, e.robot, e.kind, e.success});
  return json{{"checkpoints", checkpoints},         {"events", events},
              {"metrics", output.metrics_json},     {"result", output.result_json},
              {"glands", output.gland_names_json},  {"wall_s", output.wall_s},
              {"simulated_s", output.simulated_s}}
      .dump();
}

store::RunOutput decode_staged_run(std::string_view payload) {
  const auto j = json::parse(payload);
  store::RunOutput output;
  for (const auto& c : j.at("checkpoints"))
    output.checkpoints.push_back(
        {c.at(0).get<double>(), c.at(1).get<int>(), c.at(2).get<std::string>()});
  for (const auto& e : j.at("events"))
    output.events.push_back(
        {e.at(0).get<double>(), e.at(1).get<int>(), e.at(2).get<std::string>(), e.at(3).get<bool>()});
  output.metrics_json = j.at("metrics").get<std::string>();
  output.result_json = j.at("result").get<std::string>();
  output.gland_names_json = j.at("glands").get<std::string>();
  output.wall_s = j.at("wall_s").get<double>();
  output.simulated_s = j.at("simulated_s").get<double>();
  return output;
}

}  // namespace endoswarm::service

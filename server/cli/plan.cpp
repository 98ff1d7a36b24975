#include "cli/plan.hpp"

#include <unistd.h>

#include <fstream>
#include <limits>

#include "cli/commands.hpp"
#include "endoswarm/controller/params.hpp"
#include "endoswarm/core/json_reader.hpp"
#include "endoswarm/sim/experiment.hpp"
#include "endoswarm/sim/scenario.hpp"

namespace endoswarm::cli {
namespace {

using nlohmann::json;

// FNV-1a 64 (Fowler, Noll, Vo): an identity against mix-ups of files, not a
// signature against forgery.
std::string fnv1a64_hex(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  static constexpr char digits[] = "0123456789abcdef";
  std::string hex(16, '0');
  for (int i = 15; i >= 0; --i, h >>= 4) hex[std::size_t(i)] = digits[h & 0xf];
  return hex;
}

json body_json(const Plan& plan) {
  const auto& spec = plan.spec;
  auto runs = json::array();
  for (std::size_t i = 0; i < plan.runs.size(); ++i)
    runs.push_back({{"index", i},
                    {"robots", plan.runs[i].robots},
                    {"repetition", plan.runs[i].repetition},
                    {"seed", plan.runs[i].seed}});
  // The experiment's fields as a stored experiment has them, but a plan's
  // scenario and parameters are whole documents, and its runs are not queued
  // (no priority).
  json body = sim::to_json(spec);
  body.erase("priority");
  body["format"] = plan_format;
  body["version"] = plan_version;
  body["scenario"] = {{"name", spec.scenario}, {"document", plan.scenario_document}};
  body["params"] = plan.params_document;
  body["runs"] = std::move(runs);
  return body;
}

// Object keys are sorted (std::map) and numbers shortest-round-trip, so the
// dump of a plan's JSON is canonical: the same plan always hashes the same.
std::string plan_id(const Plan& plan) {
  return fnv1a64_hex(body_json(plan).dump());
}

}  // namespace

void finish_plan(Plan& plan, const std::string& what) {
  auto& spec = plan.spec;
  if (!spec.scenario_model) spec.scenario_model = sim::load_scenario(plan.scenario_document);
  spec.params_model = controller::load_params(plan.params_document);
  spec.scenario = sim::scenario_name(*spec.scenario_model);
  if (auto problems = sim::validate(spec); !problems.empty())
    throw ValidationError(what, std::move(problems));
  plan.runs = sim::expand(spec);
  plan.id = plan_id(plan);
}

json plan_json(const Plan& plan) {
  auto j = body_json(plan);
  j["id"] = plan.id;
  return j;
}

Plan load_plan(const std::string& path, const std::string& flag) {
  // A plan of max_plan_runs runs is about 80 MB.
  const json document = sim::read_json_file(path, flag, std::size_t{256} << 20);
  const std::string what = "plan file " + path;
  if (!document.is_object()) throw ValidationError(what, {{"", "must be a JSON object"}});
  JsonReader r;
  for (const char* key : {"format", "version"}) r.required(document, "", key);
  const auto format = r.string(document, "", "format");
  if (format && *format != plan_format)
    r.fail("/format", "must be \"" + std::string(plan_format) + "\"");
  const auto version = r.integer(document, "", "version", std::numeric_limits<int>::min(),
                                 std::numeric_limits<int>::max());
  if (version && *version != plan_version)
    r.fail("/version", "is " + std::to_string(*version) + "; this endoswarm reads " +
                           std::to_string(plan_version));
  if (!r.problems.empty()) throw ValidationError(what, r.problems);

  // The experiment's own fields, read below by the one reader of experiments.
  static constexpr const char* experiment_fields[] = {
      "name",          "robot_counts", "runs_per_count",   "duration_s",
      "checkpoints_s", "seed",         "trace_interval_s", "speed"};
  for (const char* key : {"id", "scenario", "params", "runs"}) r.required(document, "", key);
  for (const char* key : experiment_fields) r.required(document, "", key);
  Plan plan;
  const auto id = r.string(document, "", "id");
  if (const json* s = r.object_field(document, "", "scenario")) {
    if (!s->contains("name") || !s->contains("document") || !(*s)["name"].is_string())
      r.fail("/scenario", "must be an object with a name and a document");
    else
      plan.scenario_document = (*s)["document"];
  }
  if (const auto p = document.find("params"); p != document.end()) plan.params_document = *p;
  json experiment = json::object();
  for (const char* key : experiment_fields)
    if (const auto v = document.find(key); v != document.end()) experiment[key] = *v;
  const json* runs = r.array(document, "", "runs");
  if (!r.problems.empty()) throw ValidationError(what, r.problems);

  // Values: sim::from_json and the limits of every experiment (sim::Limits),
  // with the scenario and the parameters of the plan's documents.
  auto& problems = r.problems;
  try {
    auto& spec = plan.spec;
    const auto scenario = sim::load_scenario(plan.scenario_document);
    experiment["scenario"] = sim::scenario_name(*scenario);
    spec = sim::from_json(experiment, sim::Limits{}, scenario);
    // In the order the runs and the id were made in (from_json sorts them).
    if (experiment["robot_counts"] != json(spec.robot_counts))
      problems.push_back({"/robot_counts", "must be sorted, distinct robot counts"});
    if (experiment["checkpoints_s"] != json(spec.checkpoints_s))
      problems.push_back({"/checkpoints_s", "must be sorted, distinct times"});
    if (!problems.empty()) throw ValidationError(what, problems);
    finish_plan(plan, what);
  } catch (const ValidationError& e) {
    throw ValidationError(what, e.problems());
  }

  // The runs must be exactly the ones the header expands to.
  const auto& expected = plan.runs;
  if (runs->size() != expected.size()) {
    problems.push_back({"/runs", "must list the " + std::to_string(expected.size()) +
                                     " runs of robot_counts x runs_per_count"});
  } else {
    for (std::size_t i = 0; i < expected.size() && problems.size() < 20; ++i) {
      const auto& run = (*runs)[i];
      const auto& e = expected[i];
      const bool ok = run.is_object() && run.value("index", json()) == json(i) &&
                      run.value("robots", json()) == json(e.robots) &&
                      run.value("repetition", json()) == json(e.repetition) &&
                      run.value("seed", json()) == json(e.seed);
      if (!ok)
        problems.push_back(
            {"/runs/" + std::to_string(i), "must be {index " + std::to_string(i) + ", robots " +
                                               std::to_string(e.robots) + ", repetition " +
                                               std::to_string(e.repetition) + ", seed " +
                                               std::to_string(e.seed) + "}"});
    }
  }
  if (!problems.empty()) throw ValidationError(what, problems);

  if (*id != plan.id)
    throw ValidationError(what, {{"/id", "is " + *id + " but the content hashes to " + plan.id +
                                             " (the file was changed after `endoswarm plan`)"}});
  return plan;
}

std::string run_file_name(std::size_t index, const std::string& suffix) {
  return "run-" + std::to_string(index) + suffix;
}

void write_file_atomically(const std::filesystem::path& path, const std::string& what,
                           const std::function<void(std::ostream&)>& write) {
  // Appended piecewise: GCC 12 warns (-Wrestrict, falsely) about "." + string.
  std::string name = ".";
  name += path.filename().string();
  name += '.';
  name += std::to_string(getpid());
  name += ".tmp";
  const auto tmp = path.parent_path() / name;
  bool ok = false;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (out) {
      write(out);
      ok = static_cast<bool>(out.flush());
    }
  }
  std::error_code ec;
  if (ok) std::filesystem::rename(tmp, path, ec);
  if (!ok || ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(what + ": could not write '" + path.string() + "'");
  }
}

}  // namespace endoswarm::cli

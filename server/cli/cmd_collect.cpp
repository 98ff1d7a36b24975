// `endoswarm collect --plan plan.json DIR`: gathers the run-I.json files that a
// cluster's array tasks wrote, checks that every run of the plan is there
// exactly once (missing, duplicated, foreign and corrupted files are all listed,
// exit status 2), and prints the statistics `endoswarm sweep` prints. With
// --into URL it also loads them into a running service as a finished experiment.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/commands.hpp"
#include "cli/http_client.hpp"
#include "cli/plan.hpp"
#include "cli/sweep_report.hpp"
#include "endoswarm/controller/params.hpp"
#include "endoswarm/sim/scenario.hpp"

namespace endoswarm::cli {
namespace {

using nlohmann::json;

struct CollectOptions {
  std::string plan_file;
  std::string dir;
  bool json = false, csv = false;
  std::string into;
  std::string token_file;
  double timeout_s = 60;
};

// Why a result file does not belong where it claims to, or "" when it does.
std::string mismatch(const json& r, const Plan& plan, std::size_t index) {
  const auto& run = plan.runs[index];
  if (r.value("robots", json()) != json(run.robots))
    return "robots is not " + std::to_string(run.robots);
  if (r.value("seed", json()) != json(run.seed)) return "seed is not " + std::to_string(run.seed);
  if (r.value("duration_s", json()) != json(plan.duration_s)) return "duration_s differs";
  if (r.value("cancelled", json(true)) != json(false)) return "the run was cancelled";
  const auto& checkpoints = r.value("checkpoints", json());
  if (!checkpoints.is_array() || checkpoints.size() != plan.checkpoints_s.size())
    return "checkpoints differ from the plan's";
  for (std::size_t c = 0; c < checkpoints.size(); ++c) {
    const auto& cp = checkpoints[c];
    if (!cp.is_object() || cp.value("t_s", json()) != json(plan.checkpoints_s[c]) ||
        !cp.value("collected", json()).is_number_unsigned() ||
        !cp.value("per_robot", json()).is_array() ||
        cp["per_robot"].size() != std::size_t(run.robots))
      return "checkpoint " + std::to_string(c) + " is malformed";
    for (const auto& v : cp["per_robot"])
      if (!v.is_number_unsigned()) return "checkpoint " + std::to_string(c) + " is malformed";
  }
  const auto& metrics = r.value("metrics", json());
  if (!metrics.is_object() || !metrics.value("crashes", json()).is_number_integer())
    return "metrics are missing";
  if (!r.value("wall_s", json()).is_number()) return "wall_s is missing";
  return "";
}

std::string ranges(const std::vector<std::size_t>& indices) {
  std::string text;
  for (std::size_t i = 0; i < indices.size();) {
    std::size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    if (!text.empty()) text += ", ";
    text += std::to_string(indices[i]);
    if (j > i) text += "-" + std::to_string(indices[j]);
    i = j + 1;
  }
  return text;
}

struct Collected {
  std::vector<json> results;  // by plan index
  double wall_s = 0;
};

Collected gather(const Plan& plan, const CollectOptions& o) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(o.dir, ec)) throw UsageError("collect: '" + o.dir + "' is not a directory");
  const auto plan_path = fs::weakly_canonical(o.plan_file, ec);
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(o.dir, ec)) {
    const auto name = entry.path().filename().string();
    // Hidden files are the temporaries of tasks that were killed or are still writing.
    if (name.empty() || name.front() == '.' || entry.path().extension() != ".json") continue;
    if (fs::weakly_canonical(entry.path(), ec) == plan_path) continue;
    files.push_back(entry.path());
  }
  if (ec) throw std::runtime_error("collect: cannot list '" + o.dir + "': " + ec.message());
  std::sort(files.begin(), files.end());

  std::vector<std::string> corrupted, foreign, mismatched;
  std::map<std::size_t, std::vector<std::string>> by_index;
  Collected collected;
  collected.results.resize(plan.runs.size());
  for (const auto& path : files) {
    const auto name = path.filename().string();
    json r;
    try {
      r = sim::read_json_file(path.string(), name, std::size_t{64} << 20);
    } catch (const std::exception&) {
      corrupted.push_back(name + " (not a readable JSON file)");
      continue;
    }
    if (!r.is_object() || !r.value("plan_id", json()).is_string() ||
        !r.value("plan_index", json()).is_number_unsigned()) {
      corrupted.push_back(name + " (not a result of `endoswarm run --plan`)");
      continue;
    }
    if (r["plan_id"] != plan.id) {
      foreign.push_back(name + " (plan " + r["plan_id"].get<std::string>() + ")");
      continue;
    }
    const auto index = r["plan_index"].get<std::size_t>();
    if (index >= plan.runs.size()) {
      mismatched.push_back(name + " (index " + std::to_string(index) + " is not in the plan)");
      continue;
    }
    if (const auto why = mismatch(r, plan, index); !why.empty()) {
      mismatched.push_back(name + " (run " + std::to_string(index) + ": " + why + ")");
      continue;
    }
    by_index[index].push_back(name);
    collected.wall_s += r["wall_s"].get<double>();
    collected.results[index] = std::move(r);
  }
  std::vector<std::size_t> missing;
  std::vector<std::string> duplicated;
  for (std::size_t i = 0; i < plan.runs.size(); ++i) {
    const auto it = by_index.find(i);
    if (it == by_index.end()) {
      missing.push_back(i);
    } else if (it->second.size() > 1) {
      std::string names;
      for (const auto& n : it->second) names += (names.empty() ? "" : ", ") + n;
      duplicated.push_back("run " + std::to_string(i) + " in " + names);
    }
  }
  if (missing.empty() && duplicated.empty() && corrupted.empty() && foreign.empty() &&
      mismatched.empty())
    return collected;
  std::string text = "collect: " + o.dir + " does not hold every run of plan " + plan.id + " (" +
                     std::to_string(plan.runs.size()) + " runs) exactly once";
  if (!missing.empty())
    text += "\n  missing " + std::to_string(missing.size()) + ": " + ranges(missing);
  const auto list = [&text](const char* what, const std::vector<std::string>& items) {
    for (const auto& item : items) text += std::string("\n  ") + what + ": " + item;
  };
  list("duplicated", duplicated);
  list("corrupted", corrupted);
  list("foreign", foreign);
  list("mismatched", mismatched);
  throw UsageError(text);
}

// The experiment as POST /api/experiments would have it: only built-in scenarios
// exist in the service, and parameters are stored as overrides of default.json.
json experiment_request(const Plan& plan) {
  const auto builtin = sim::find_builtin_scenario(plan.scenario);
  if (!builtin || sim::scenario_document(*builtin) != plan.scenario_document)
    throw UsageError("--into: the service knows only its built-in scenarios, and scenario '" +
                     plan.scenario + "' of the plan is not one of them (or differs from it)");
  return {
      {"name", plan.name},
      {"scenario", plan.scenario},
      {"robot_counts", plan.robot_counts},
      {"runs_per_count", plan.runs_per_count},
      {"duration_s", plan.duration_s},
      {"checkpoints_s", plan.checkpoints_s},
      {"seed", plan.seed},
      {"trace_interval_s", plan.trace_interval_s},
      {"speed", plan.speed},
      {"params", plan.params_document == controller::default_params_json() ? json(nullptr)
                                                                           : plan.params_document}};
}

void import_into(const Plan& plan, const Collected& collected, const CollectOptions& o) {
  const auto url = parse_http_url(o.into, "--into");
  const auto token = token_from(o.token_file);
  json runs = json::array();
  for (std::size_t i = 0; i < plan.runs.size(); ++i) {
    auto result = collected.results[i];
    for (const char* key : {"plan_id", "plan_index", "repetition"}) result.erase(key);
    runs.push_back({{"robots", plan.runs[i].robots},
                    {"repetition", plan.runs[i].repetition},
                    {"seed", plan.runs[i].seed},
                    {"result", std::move(result)}});
  }
  const json body = {
      {"experiment", experiment_request(plan)}, {"plan_id", plan.id}, {"runs", runs}};
  HttpAnswer answer;
  try {
    answer = http_call(url, "POST", "/api/experiments/import", body.dump(), token, o.timeout_s);
  } catch (const std::exception& e) {
    throw std::runtime_error("--into: " + o.into + " did not answer: " + e.what());
  }
  const auto reply = json::parse(answer.body, nullptr, false);
  if (answer.status != 201) {
    std::string text =
        "--into: the service refused the import (" + std::to_string(answer.status) + ")";
    if (reply.is_object()) {
      text += ": " + reply.value("detail", reply.value("title", std::string()));
      if (reply.contains("errors") && reply["errors"].is_array())
        for (const auto& e : reply["errors"])
          if (e.is_object())
            text +=
                "\n  " + e.value("path", std::string()) + ": " + e.value("message", std::string());
    }
    if (answer.status >= 400 && answer.status < 500) throw UsageError(text);
    throw std::runtime_error(text);
  }
  std::cerr << "collect: imported as experiment " << reply.value("id", json()).dump() << " ("
            << o.into << "/api/experiments/" << reply.value("id", json()).dump() << ")\n";
}

}  // namespace

void add_collect_command(CLI::App& app, Context& context) {
  auto o = std::make_shared<CollectOptions>();
  CLI::App* cmd = app.add_subcommand(
      "collect",
      "Check a plan's result files (one per run, exactly once) and print sweep statistics");
  cmd->add_option("--plan", o->plan_file, "The plan file the runs were made from")->required();
  cmd->add_option("dir", o->dir, "Directory of the run-I.json files")->required();
  auto* json_flag = cmd->add_flag("--json", o->json, "Print JSON");
  cmd->add_flag("--csv", o->csv, "Print CSV")->excludes(json_flag);
  cmd->add_option("--into", o->into,
                  "Also load the results into a running service (http://HOST:PORT) as a "
                  "finished experiment");
  cmd->add_option("--token-file", o->token_file,
                  "File holding the service's bearer token (or ENDOSWARM_TOKEN)");
  cmd->add_option("--timeout-s", o->timeout_s, "Give up on the service after this many seconds")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  cmd->callback([o, &context] {
    const Plan plan = load_plan(o->plan_file);
    const auto collected = gather(plan, *o);
    std::vector<SweepRun> runs;
    for (std::size_t i = 0; i < plan.runs.size(); ++i) {
      const auto& r = collected.results[i];
      SweepRun run{plan.runs[i].robots,
                   plan.runs[i].repetition,
                   plan.runs[i].seed,
                   {},
                   r["metrics"]["crashes"].get<int>()};
      for (const auto& c : r["checkpoints"])
        run.checkpoints.push_back({c["t_s"].get<double>(), c["collected"].get<int>(),
                                   c["per_robot"].get<std::vector<int>>()});
      runs.push_back(std::move(run));
    }
    if (!o->into.empty()) import_into(plan, collected, *o);
    const SweepHeader header{plan.scenario,   plan.robot_counts, plan.runs_per_count,
                             plan.duration_s, plan.seed,         plan.checkpoints_s};
    print_sweep_report(std::cout,
                       o->json  ? ReportFormat::json
                       : o->csv ? ReportFormat::csv
                                : ReportFormat::table,
                       header, runs, collected.wall_s);
    context.exit_code = exit_ok;
  });
}

}  // namespace endoswarm::cli

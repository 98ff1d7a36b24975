// `endoswarm collect --plan plan.json DIR`: gathers the run-I.json files that a
// cluster's array tasks wrote, checks that every run of the plan is there
// exactly once (missing, duplicated, foreign and corrupted files are all listed,
// exit status 2), and prints the statistics `endoswarm sweep` prints. With
// --into URL it also loads them into a running service as a finished experiment.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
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
  std::size_t batch_bytes = 768 * 1024;
};

// Why a result file does not belong where it claims to, or "" when it does.
std::string mismatch(const json& r, const Plan& plan, std::size_t index) {
  const auto& run = plan.runs[index];
  if (r.value("robots", json()) != json(run.robots))
    return "robots is not " + std::to_string(run.robots);
  if (r.value("seed", json()) != json(run.seed)) return "seed is not " + std::to_string(run.seed);
  if (r.value("duration_s", json()) != json(plan.spec.duration_s)) return "duration_s differs";
  if (r.value("cancelled", json(true)) != json(false)) return "the run was cancelled";
  const auto& checkpoints = r.value("checkpoints", json());
  if (!checkpoints.is_array() || checkpoints.size() != plan.spec.checkpoints_s.size())
    return "checkpoints differ from the plan's";
  for (std::size_t c = 0; c < checkpoints.size(); ++c) {
    const auto& cp = checkpoints[c];
    if (!cp.is_object() || cp.value("t_s", json()) != json(plan.spec.checkpoints_s[c]) ||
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

std::string ranges(const std::vector<std::size_t>& indices, const char* separator = ", ") {
  std::string text;
  for (std::size_t i = 0; i < indices.size();) {
    std::size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    if (!text.empty()) text += separator;
    text += std::to_string(indices[i]);
    if (j > i) text += "-" + std::to_string(indices[j]);
    i = j + 1;
  }
  return text;
}

// A shell word, quoted when it needs to be.
std::string shell_word(const std::string& word) {
  if (!word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                              "0123456789_-./=:,+@%") == std::string::npos)
    return word;
  std::string quoted = "'";
  for (const char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// The plan indices of the runs in o.dir without a run-I<suffix> file.
std::vector<std::size_t> runs_without(std::size_t runs, const CollectOptions& o,
                                      const std::string& suffix) {
  std::vector<std::size_t> without;
  for (std::size_t i = 0; i < runs; ++i)
    if (!std::filesystem::is_regular_file(std::filesystem::path(o.dir) / run_file_name(i, suffix)))
      without.push_back(i);
  return without;
}

// The Slurm submission that runs exactly `missing` (docker/slurm/sweep.sbatch
// runs the list's entries, spread over the array's tasks). When the results
// present carry traces or events, the line passes sweep.sbatch the same
// `run --plan` flags (ENDOSWARM_RUN_ARGS), so the reruns match the others and
// an import does not refuse them for lacking what the rest have.
std::string resubmit_line(const std::vector<std::size_t>& missing, std::size_t runs,
                          const CollectOptions& o) {
  const auto any_has = [&](const std::string& suffix) {
    return runs_without(runs, o, suffix).size() < runs;
  };
  std::string run_args;
  if (any_has(".trace.csv")) run_args = "--trace";
  if (any_has(".events.csv")) run_args += run_args.empty() ? "--events" : " --events";
  std::string line;
  if (!run_args.empty()) line = "ENDOSWARM_RUN_ARGS=" + shell_word(run_args) + " ";
  const std::size_t tasks = std::min<std::size_t>(missing.size(), 16);
  line += "sbatch --array=0-" + std::to_string(tasks - 1) + " sweep.sbatch ";
  line += shell_word(o.plan_file) + " " + shell_word(o.dir) + " " + ranges(missing, ",");
  return line;
}

// What collect keeps of each run while it checks them: the file that holds it
// and the few numbers the statistics need, never the whole result (a 100,000-run
// plan's results are about 1 GB as JSON documents; --into reads each file again
// when it sends it).
struct Collected {
  std::vector<std::filesystem::path> files;  // by plan index
  std::vector<SweepRun> runs;                // by plan index
  double wall_s = 0;
};

// The result file at `path`, as `endoswarm run --plan` wrote it.
json read_result(const std::filesystem::path& path) {
  return sim::read_json_file(path.string(), path.filename().string(), std::size_t{64} << 20);
}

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
  collected.files.resize(plan.runs.size());
  collected.runs.resize(plan.runs.size());
  for (const auto& path : files) {
    const auto name = path.filename().string();
    json r;
    try {
      r = read_result(path);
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
    SweepRun& run = collected.runs[index];
    run = {plan.runs[index].robots,
           plan.runs[index].repetition,
           plan.runs[index].seed,
           {},
           r["metrics"]["crashes"].get<int>()};
    for (const auto& c : r["checkpoints"])
      run.checkpoints.push_back({c["t_s"].get<double>(), c["collected"].get<int>(),
                                 c["per_robot"].get<std::vector<int>>()});
    collected.files[index] = path;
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
  const std::string resubmit = missing.empty() ? "" : resubmit_line(missing, plan.runs.size(), o);
  if (!missing.empty()) text += "\n  resubmit the missing runs: " + resubmit;
  if (o.json) {
    // The report on stdout too, for scripts (docker/slurm/collect.sbatch).
    const json report = {{"plan_id", plan.id},
                         {"runs", plan.runs.size()},
                         {"complete", false},
                         {"missing", missing},
                         {"missing_ranges", ranges(missing, ",")},
                         {"duplicated", duplicated},
                         {"corrupted", corrupted},
                         {"foreign", foreign},
                         {"mismatched", mismatched},
                         {"resubmit", missing.empty() ? json(nullptr) : json(resubmit)}};
    std::cout << report.dump(2) << "\n" << std::flush;
  }
  throw UsageError(text);
}

// The experiment as POST /api/experiments would have it; parameters are stored
// as overrides of default.json. Traces are asked for only when they go along.
json experiment_request(const Plan& plan, bool traces) {
  auto spec = plan.spec;
  // 0 in a plan means the default of `run --plan --trace-interval`, 0.1 s.
  spec.trace_interval_s = !traces ? 0.0 : spec.trace_interval_s > 0 ? spec.trace_interval_s : 0.1;
  // No "params" for the defaults (the document has it an object when present).
  spec.params = plan.params_document != controller::default_params_json() ? plan.params_document
                                                                          : nlohmann::json(nullptr);
  auto request = sim::to_json(spec);
  request.erase("priority");  // a plan has none
  return request;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw std::runtime_error("collect: cannot read '" + path.string() + "'");
  return text.str();
}

// Which of a run's CSVs go along: all runs have them, or none (else exit 2).
bool all_or_none(const Plan& plan, const CollectOptions& o, const std::string& suffix) {
  const auto without = runs_without(plan.runs.size(), o, suffix);
  if (without.empty()) return true;
  if (without.size() == plan.runs.size()) return false;
  throw UsageError("--into: " + std::to_string(plan.runs.size() - without.size()) + " of " +
                   std::to_string(plan.runs.size()) + " runs have a run-I" + suffix +
                   " file, and these do not: " + ranges(without) +
                   " (rerun them with the same flags, or remove the files to import none)");
}

// Parts of a trace CSV, each its header plus whole samples (rows of one t_s),
// at most about `part_bytes` each.
std::vector<std::string> trace_parts(const std::string& csv, std::size_t part_bytes) {
  std::vector<std::string> parts;
  const auto header_end = csv.find('\n');
  if (header_end == std::string::npos) return {csv};
  const std::string header = csv.substr(0, header_end + 1);
  std::string part = header;
  std::string sample, sample_t;
  const auto flush_sample = [&] {
    if (part.size() > header.size() && part.size() + sample.size() > part_bytes) {
      parts.push_back(std::move(part));
      part = header;
    }
    part += sample;
    sample.clear();
  };
  for (std::size_t at = header_end + 1; at < csv.size();) {
    auto end = csv.find('\n', at);
    if (end == std::string::npos) end = csv.size() - 1;
    const std::string_view line(csv.data() + at, end + 1 - at);
    const auto t = std::string(line.substr(0, line.find(',')));
    if (t != sample_t && !sample.empty()) flush_sample();
    sample_t = t;
    sample.append(line);
    at = end + 1;
  }
  if (!sample.empty()) flush_sample();
  if (part.size() > header.size() || parts.empty()) parts.push_back(std::move(part));
  return parts;
}

struct ImportClient {
  HttpUrl url;
  std::string token;
  const CollectOptions& o;

  // The answer to one request; refusals (4xx: exit 2, else 1) are thrown with the problem.
  json call(const std::string& target, const json& body, std::initializer_list<int> ok,
            int& status) const {
    HttpAnswer answer;
    try {
      answer = http_call(url, "POST", target, body.dump(), token, o.timeout_s);
    } catch (const std::exception& e) {
      throw std::runtime_error("--into: " + o.into + " did not answer: " + e.what());
    }
    status = answer.status;
    auto reply = json::parse(answer.body, nullptr, false);
    if (std::find(ok.begin(), ok.end(), answer.status) != ok.end() && reply.is_object())
      return reply;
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
};

void report_experiment(const json& experiment, const CollectOptions& o, const char* how) {
  const auto id = experiment.value("id", json()).dump();
  std::cerr << "collect: " << how << " experiment " << id << " (" << o.into
            << "/api/experiments/" << id << ")\n";
}

// Opens an import session, sends every run (with its events and trace when the
// plan's tasks wrote them) in batches of at most o.batch_bytes, and commits.
void import_into(const Plan& plan, const Collected& collected, const CollectOptions& o) {
  const ImportClient client{parse_http_url(o.into, "--into"), token_from(o.token_file), o};
  const bool traces = all_or_none(plan, o, ".trace.csv");
  const bool events = all_or_none(plan, o, ".events.csv");
  json opening = {{"plan_id", plan.id}, {"experiment", experiment_request(plan, traces)}};
  const auto builtin = sim::find_builtin_scenario(plan.spec.scenario);
  if (!builtin || sim::scenario_document(*builtin) != plan.scenario_document)
    opening["scenario_document"] = plan.scenario_document;
  int status = 0;
  const auto opened = client.call("/api/imports", opening, {200, 201}, status);
  if (!opened.contains("import")) return report_experiment(opened, o, "already imported as");
  const auto session = opened["import"].value("id", json()).dump();
  const std::string target = "/api/imports/" + session;

  // Room for the batch's own JSON around its items.
  const std::size_t budget = o.batch_bytes - 64;
  json batch = {{"runs", json::array()}, {"traces", json::array()}};
  std::size_t batch_bytes = 0;
  int batches = 0;
  const auto send = [&](bool commit) {
    if (commit) batch["commit"] = true;
    const auto reply = client.call(target, batch, {200, 201}, status);
    ++batches;
    batch = {{"runs", json::array()}, {"traces", json::array()}};
    batch_bytes = 0;
    return reply;
  };
  const auto add = [&](const char* list, json item) {
    const auto bytes = item.dump().size() + 1;
    if (bytes > budget)
      throw UsageError("--into: run " + item["index"].dump() + " is larger (" +
                       std::to_string(bytes) + " bytes of JSON) than a batch (--batch-bytes " +
                       std::to_string(o.batch_bytes) + ")");
    if (batch_bytes + bytes > budget) send(false);
    batch[list].push_back(std::move(item));
    batch_bytes += bytes;
  };
  for (std::size_t i = 0; i < plan.runs.size(); ++i) {
    auto result = read_result(collected.files[i]);
    for (const char* key : {"plan_id", "plan_index", "repetition"}) result.erase(key);
    json run = {{"index", i},
                {"robots", plan.runs[i].robots},
                {"repetition", plan.runs[i].repetition},
                {"seed", plan.runs[i].seed},
                {"result", std::move(result)}};
    const auto dir = std::filesystem::path(o.dir);
    if (events) run["events_csv"] = read_text(dir / run_file_name(i, ".events.csv"));
    add("runs", std::move(run));
    if (traces)
      // JSON escapes each newline as two bytes: leave room for it.
      for (auto& part : trace_parts(read_text(dir / run_file_name(i, ".trace.csv")), budget * 3 / 4))
        add("traces", json{{"index", i}, {"csv", std::move(part)}});
  }
  const auto committed = send(true);
  std::cerr << "collect: sent " << plan.runs.size() << " runs" << (events ? " with events" : "")
            << (traces ? " and traces" : "") << " in " << batches << " requests\n";
  report_experiment(committed, o, "imported as");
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
  cmd->add_option("--batch-bytes", o->batch_bytes,
                  "With --into: the most bytes of one request (the service takes 1 MiB)")
      ->check(CLI::Range(std::size_t{4096}, std::size_t{1024 * 1024}))
      ->capture_default_str();
  cmd->callback([o, &context] {
    const Plan plan = load_plan(o->plan_file);
    const auto collected = gather(plan, *o);
    if (!o->into.empty()) import_into(plan, collected, *o);
    print_sweep_report(std::cout,
                       o->json  ? ReportFormat::json
                       : o->csv ? ReportFormat::csv
                                : ReportFormat::table,
                       plan.spec, plan.spec.scenario, collected.runs, collected.wall_s);
    context.exit_code = exit_ok;
  });
}

}  // namespace endoswarm::cli

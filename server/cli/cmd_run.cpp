// `endoswarm run`: one headless run; prints one JSON object (scenario, robots,
// seed, duration_s, checkpoints, metrics, wall_s, real_time_factor) and can
// write the trace and the events as CSV. With --plan it runs one index (or one
// shard) of a plan file instead, as a task of a cluster's job array, writing
// DIR/run-I.json atomically.
#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "cli/controller_flag.hpp"
#include "cli/params_flag.hpp"
#include "cli/parse.hpp"
#include "cli/plan.hpp"
#include "endoswarm/controller/params.hpp"
#include "endoswarm/sim/run.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "service/csv.hpp"
#include "service/run_executor.hpp"

namespace endoswarm::cli {
namespace {

struct RunOptions {
  std::string scenario;
  int robots = 1;
  double duration_s = 1200;
  std::uint64_t seed = 1;
  std::string checkpoints;
  std::string params_file;
  std::string controller = "neural_endocrine";
  std::string trace_csv;
  double trace_interval_s = 0.1;
  std::string events_csv;
  double speed = 0;
  // --plan mode
  std::string plan_file;
  std::string index;
  std::string shard;
  std::string out_dir;
  bool trace = false, events = false;
};

// Writes the trace CSV while the run runs (the same columns and number format
// as GET /api/runs/{id}/trace?format=csv), so that a traced run's memory does
// not grow with its duration.
class TraceCsvWriter final : public sim::TraceSink {
 public:
  explicit TraceCsvWriter(std::ostream& out) : out_(out) {}
  void begin(std::span<const std::string> gland_names) override {
    glands_ = std::min(gland_names.size(), controller::max_glands);
    const auto columns = service::trace_columns(gland_names);
    all_.resize(columns.size());
    line_.clear();
    for (std::size_t i = 0; i < columns.size(); ++i) {
      all_[i] = i;
      if (i) line_.push_back(',');
      line_ += columns[i];
    }
    line_.push_back('\n');
    out_ << line_;
  }
  void rows(std::span<const sim::TraceRow> rows) override {
    line_.clear();
    for (const auto& row : rows)
      service::append_trace_csv_row(line_, service::trace_row_data(row, glands_), all_, glands_);
    out_ << line_;
    if (!out_) throw std::runtime_error("could not write the trace CSV");
  }

 private:
  std::ostream& out_;
  std::size_t glands_ = 0;
  std::vector<std::size_t> all_;
  std::string line_;
};

void write_events(std::ostream& out, const sim::RunResult& r) {
  out << "t_s,robot,event,success\n";
  std::string line;
  for (const auto& e : r.events) {
    line.clear();
    service::append_number(line, e.t_s);
    line += ',' + std::to_string(e.robot) + ',' + std::string(sim::event_kind_name(e.kind)) +
            (e.success ? ",1" : ",0");
    out << line << '\n';
  }
}

std::ofstream open_output(const std::string& path, const char* flag) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) throw std::runtime_error(std::string(flag) + ": cannot write '" + path + "'");
  return file;
}

void check_run_flags(const RunOptions& o, const std::vector<double>& checkpoints) {
  if (o.robots < 1 || o.robots > 1000)
    throw UsageError("--robots: must be from 1 to 1000 (got " + std::to_string(o.robots) + ")");
  if (!(o.duration_s > 0) || o.duration_s > 86400)
    throw UsageError("--duration: must be greater than 0 and at most 86400 seconds");
  for (const double t : checkpoints)
    if (t <= 0 || t > o.duration_s)
      throw UsageError("--checkpoints: " + nlohmann::json(t).dump() +
                       " s is not within the run (0, " + nlohmann::json(o.duration_s).dump() +
                       "] s");
  if (!(o.trace_interval_s > 0) || o.trace_interval_s > o.duration_s)
    throw UsageError("--trace-interval: must be greater than 0 and at most the duration");
  if (!(o.speed >= 0)) throw UsageError("--speed: must be 0 (as fast as possible) or positive");
}

// A whole number written with digits only (no sign, space or suffix), at most `max`.
std::optional<std::size_t> parse_index(std::string_view text, std::size_t max) {
  std::size_t value = 0;
  if (text.empty() || text.find_first_not_of("0123456789") != std::string_view::npos)
    return std::nullopt;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc{} || end != text.data() + text.size() || value > max) return std::nullopt;
  return value;
}

// The indices this task runs: --index, --shard K/N, or the engine's array index.
std::vector<std::size_t> task_indices(const RunOptions& o, std::size_t size) {
  const auto out_of_range = [size](const std::string& source, const std::string& text) {
    return UsageError(source + ": '" + text + "' is not an index of the plan, which has " +
                      std::to_string(size) + " runs (0 to " + std::to_string(size - 1) + ")");
  };
  if (!o.shard.empty()) {
    const auto slash = o.shard.find('/');
    const auto k = parse_index(std::string_view(o.shard).substr(0, slash), max_plan_runs);
    const auto n = slash == std::string::npos
                       ? std::nullopt
                       : parse_index(std::string_view(o.shard).substr(slash + 1), max_plan_runs);
    if (!k || !n || *n < 1 || *k >= *n)
      throw UsageError("--shard: '" + o.shard + "' must be K/N with 0 <= K < N, e.g. 0/4");
    std::vector<std::size_t> indices;
    for (std::size_t i = *k; i < size; i += *n) indices.push_back(i);
    return indices;  // may be empty: more shards than runs
  }
  std::string source = "--index", text = o.index;
  if (text.empty()) {
    for (const char* name : {"SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"})
      if (const char* value = std::getenv(name); value) {
        source = name;
        text = value;
        break;
      }
    if (text.empty() && source == "--index")
      throw UsageError(
          "run --plan: give --index I or --shard K/N, or set SLURM_ARRAY_TASK_ID or "
          "JOB_COMPLETION_INDEX");
  }
  const auto index = parse_index(text, max_plan_runs);
  if (!index || *index >= size) throw out_of_range(source, text);
  return {*index};
}

std::filesystem::path prepare_out_dir(const std::string& dir) {
  if (dir.empty()) throw UsageError("run --plan: --out DIR is required");
  const std::filesystem::path path(dir);
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) {
    if (!std::filesystem::is_directory(path, ec))
      throw UsageError("--out: '" + dir + "' exists and is not a directory");
  } else if (!std::filesystem::create_directories(path, ec) && ec) {
    throw UsageError("--out: cannot create the directory '" + dir + "': " + ec.message());
  }
  return path;
}

// Writes `path` through `write` (which may run for as long as a whole run) so
// that neither a reader nor a task killed midway ever finds a partial file
// under any name: the bytes go to an unnamed file (O_TMPFILE) that is given a
// name only once whole; the kernel frees it if the process dies first. Where
// the file system has no unnamed files (some network file systems),
// write_file_atomically's hidden temporary stands in, and a killed task's
// leftover is removed by remove_stale_temporaries when the index runs again.
void write_whole_or_nothing(const std::filesystem::path& path, const std::string& what,
                            const std::function<void(std::ostream&)>& write) {
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
  const int fd = ::open(dir.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0644);
  if (fd < 0) return write_file_atomically(path, what, write);
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  const std::string self = "/proc/self/fd/" + std::to_string(fd);
  {
    std::ofstream out(self, std::ios::binary | std::ios::trunc);
    if (!out) return write_file_atomically(path, what, write);  // no /proc
    write(out);
    if (!out.flush()) throw std::runtime_error(what + ": could not write '" + path.string() + "'");
  }
  // linkat cannot replace a file: link under a hidden name, then rename over.
  std::string name = ".";
  name += path.filename().string();
  name += '.';
  name += std::to_string(getpid());
  name += ".tmp";
  const auto named = dir / name;
  std::error_code ec;
  std::filesystem::remove(named, ec);
  if (::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, named.c_str(), AT_SYMLINK_FOLLOW) == 0)
    std::filesystem::rename(named, path, ec);
  else
    ec.assign(errno, std::generic_category());
  if (ec) {
    std::filesystem::remove(named, ec);
    throw std::runtime_error(what + ": could not write '" + path.string() + "'");
  }
}

// A task killed while it wrote a result file on a file system without unnamed
// files, or between naming and renaming, leaves a hidden temporary
// (.run-I.*.PID.tmp); the task that runs index I again removes those of every
// earlier attempt before it starts. (Two tasks of one index at the same time
// are not supported: the earlier then fails to rename its file, the later's
// stands.)
void remove_stale_temporaries(const std::filesystem::path& out, std::size_t index) {
  const std::string prefix = "." + run_file_name(index, ".");
  std::error_code ec;
  std::vector<std::filesystem::path> stale;
  for (auto it = std::filesystem::directory_iterator(out, ec);
       !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
    const auto name = it->path().filename().string();
    if (name.starts_with(prefix) && name.ends_with(".tmp")) stale.push_back(it->path());
  }
  for (const auto& path : stale) std::filesystem::remove(path, ec);
}

void run_plan(const RunOptions& o, bool speed_given) {
  if (o.out_dir.empty()) throw UsageError("run --plan: --out DIR is required");
  const Plan plan = load_plan(o.plan_file);
  const auto indices = task_indices(o, plan.runs.size());
  // Created only once the plan and the index are known to be good.
  const auto out = prepare_out_dir(o.out_dir);
  if (!(o.speed >= 0)) throw UsageError("--speed: must be 0 (as fast as possible) or positive");
  const double interval =
      plan.spec.trace_interval_s > 0 ? plan.spec.trace_interval_s : o.trace_interval_s;
  for (const auto index : indices) {
    auto config = sim::run_config(plan.spec, plan.runs[index]);
    if (speed_given) config.speed = o.speed;  // pacing only: results do not depend on it
    config.trace_interval_s = o.trace ? interval : 0.0;
    if (auto problems = sim::validate(config); !problems.empty())
      throw ValidationError("run --plan --index " + std::to_string(index), problems);
    // On stderr, so that stdout keeps one line per finished run: a job's log
    // shows which index was under way when a task was killed.
    remove_stale_temporaries(out, index);
    std::cerr << "run " << index << " of plan " << plan.id << ": started, " << config.robots
              << " robots, seed " << config.seed << "\n"
              << std::flush;
    // The trace CSV is written while the run runs, the events after it, the
    // JSON last: a run-I.json means the run is complete.
    sim::RunResult result;
    if (o.trace)
      write_whole_or_nothing(out / run_file_name(index, ".trace.csv"), "--trace",
                             [&](std::ostream& s) {
                               TraceCsvWriter writer(s);
                               result = sim::run(config, nullptr, nullptr, &writer);
                             });
    else
      result = sim::run(config);
    if (o.events)
      write_file_atomically(out / run_file_name(index, ".events.csv"), "--events",
                            [&](std::ostream& s) { write_events(s, result); });
    auto j = sim::result_json(result);
    j["plan_id"] = plan.id;
    j["plan_index"] = index;
    j["repetition"] = plan.runs[index].repetition;
    const auto text = j.dump(2) + "\n";
    const auto file = out / run_file_name(index);
    write_file_atomically(file, "--out", [&](std::ostream& s) { s << text; });
    std::cout << "run " << index << " of plan " << plan.id << ": " << result.robots
              << " robots, seed " << result.seed << ", collected "
              << (result.checkpoints.empty() ? 0 : result.checkpoints.back().collected) << ", "
              << nlohmann::json(result.wall_s).dump() << " s wall -> " << file.string() << "\n"
              << std::flush;
  }
}

}  // namespace

void add_run_command(CLI::App& app, Context& context) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand(
      "run", "Run one headless foraging run (or one index of a plan) and print its result");
  auto* plan = cmd->add_option("--plan", o->plan_file,
                               "Plan file (endoswarm plan): run one of its runs instead");
  std::vector<CLI::Option*> single = {
      cmd->add_option("--scenario", o->scenario,
                      "Built-in scenario (world1, world2, large1000) or a .json file"),
      cmd->add_option("--robots", o->robots, "Number of robots, 1 to 1000")->capture_default_str(),
      cmd->add_option("--duration", o->duration_s, "Simulated duration, seconds (at most 86400)")
          ->capture_default_str(),
      cmd->add_option("--seed", o->seed, "Run seed (rubbish, start headings, controllers)")
          ->capture_default_str(),
      cmd->add_option(
          "--checkpoints", o->checkpoints,
          "Times to record collected rubbish, seconds, e.g. 300,1200 (default: the duration)"),
      cmd->add_option("--params", o->params_file, "Controller parameter file (JSON)"),
      cmd->add_option("--controller", o->controller, controller_flag_help)->capture_default_str(),
      cmd->add_option("--trace-csv", o->trace_csv,
                      "Write the trace (one row per robot per sample)"),
      cmd->add_option("--events-csv", o->events_csv, "Write the events (pickup, drop, dock, ...)")};
  for (auto* option : single) option->excludes(plan);
  cmd->add_option("--trace-interval", o->trace_interval_s, "Trace interval, seconds")
      ->capture_default_str();
  auto* speed =
      cmd->add_option("--speed", o->speed, "0 = as fast as possible, else simulated s per wall s")
          ->capture_default_str();
  std::vector<CLI::Option*> plan_only = {
      cmd->add_option("--index", o->index,
                      "With --plan: the run to do (else SLURM_ARRAY_TASK_ID or "
                      "JOB_COMPLETION_INDEX)"),
      cmd->add_option("--shard", o->shard, "With --plan: runs K, K+N, K+2N, ... (K/N)"),
      cmd->add_option("--out", o->out_dir, "With --plan: directory for run-I.json"),
      cmd->add_flag("--trace", o->trace, "With --plan: also write run-I.trace.csv"),
      cmd->add_flag("--events", o->events, "With --plan: also write run-I.events.csv")};
  for (auto* option : plan_only) option->needs(plan);
  plan_only[0]->excludes(plan_only[1]);
  cmd->callback([o, speed, &context] {
    if (!o->plan_file.empty()) {
      run_plan(*o, speed->count() > 0);
      context.exit_code = exit_ok;
      return;
    }
    if (o->scenario.empty()) throw UsageError("run: --scenario is required (or --plan FILE)");
    const auto checkpoints = o->checkpoints.empty()
                                 ? std::vector<double>{o->duration_s}
                                 : parse_number_list("--checkpoints", o->checkpoints);
    check_run_flags(*o, checkpoints);
    sim::RunConfig config;
    config.scenario = sim::resolve_scenario(o->scenario);
    config.robots = o->robots;
    config.duration_s = o->duration_s;
    config.seed = o->seed;
    config.checkpoints_s = checkpoints;
    config.trace_interval_s = o->trace_csv.empty() ? 0.0 : o->trace_interval_s;
    config.speed = o->speed;
    config.params = params_from_flag(o->params_file);
    config.controller = controller_from_flag(o->controller);
    if (auto problems = sim::validate(config); !problems.empty())
      throw ValidationError("run", problems);
    // Open the outputs first: a bad path fails before the run, not after it.
    std::ofstream trace, events;
    if (!o->trace_csv.empty()) trace = open_output(o->trace_csv, "--trace-csv");
    if (!o->events_csv.empty()) events = open_output(o->events_csv, "--events-csv");
    std::optional<TraceCsvWriter> writer;
    if (trace.is_open()) writer.emplace(trace);
    const auto result = sim::run(config, nullptr, nullptr, writer ? &*writer : nullptr);
    if (events.is_open()) write_events(events, result);
    std::cout << sim::result_json(result).dump(2) << '\n';
    if ((trace.is_open() && !trace.flush()) || (events.is_open() && !events.flush())) {
      std::cerr << "endoswarm: error: could not write the CSV output\n";
      context.exit_code = exit_failure;
      return;
    }
    context.exit_code = exit_ok;
  });
}

}  // namespace endoswarm::cli

// A plan: a sweep expanded into its runs, self-contained, for engines that run
// one task per array index (Slurm job arrays, Kubernetes Indexed Jobs). It holds
// everything a node needs -- the scenario document, the full controller
// parameters, every run's robot count and seed -- and an id, a hash of its
// canonical JSON, that every result file carries so that `endoswarm collect`
// never mixes results of two plans. Seeds are the ones `endoswarm sweep` and
// POST /api/experiments give (sim::run_seed, robot counts outer, repetitions
// inner), so collected statistics equal a local sweep's with the same seed.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "endoswarm/sim/run.hpp"

namespace endoswarm::cli {

inline constexpr const char* plan_format = "endoswarm-plan";
inline constexpr int plan_version = 1;

struct PlanRun {
  int robots = 0;
  int repetition = 0;
  std::uint64_t seed = 0;
};

struct Plan {
  /// 16 hex digits: FNV-1a 64 of the canonical JSON of everything but the id.
  std::string id;
  std::string name = "experiment";
  std::string scenario;  // the scenario's name
  nlohmann::json scenario_document;
  nlohmann::json params_document;
  std::vector<int> robot_counts;  // sorted, without repeats
  int runs_per_count = 1;
  double duration_s = 0;
  std::vector<double> checkpoints_s;  // sorted, without repeats, in (0, duration_s]
  std::uint64_t seed = 1;
  double trace_interval_s = 0;  // used by `run --plan --trace`; 0 = the flag's default
  double speed = 0;
  /// Index I of the plan is runs[I].
  std::vector<PlanRun> runs;

  // Parsed once from the documents above.
  std::shared_ptr<const sim::Scenario> scenario_ptr;
  std::shared_ptr<const controller::Params> params_ptr;
};

/// Largest number of runs in one plan.
inline constexpr std::size_t max_plan_runs = 1'000'000;

/// Fills runs (sim::run_seed order), checks every robot count with sim::validate
/// (throws ValidationError) and sets the id.
void finish_plan(Plan& plan);

/// The plan file's JSON, including the id.
nlohmann::json plan_json(const Plan& plan);

/// Reads and checks a plan file: format, every field, the runs against the
/// seeds they must have, and the id against the content. Throws UsageError or
/// ValidationError naming `flag` (e.g. --plan).
Plan load_plan(const std::string& path, const std::string& flag = "--plan");

/// The run configuration of runs[index].
sim::RunConfig plan_run_config(const Plan& plan, std::size_t index);

/// "run-I.json" and friends: the file names of index I in a results directory.
std::string run_file_name(std::size_t index, const std::string& suffix = ".json");

/// Writes through `write` into a hidden temporary file beside `path`
/// (.NAME.PID.tmp), then renames it to `path`: a reader sees the whole file or
/// none, and a retried task simply replaces it. Throws std::runtime_error
/// naming `what` when the file cannot be written.
void write_file_atomically(const std::filesystem::path& path, const std::string& what,
                           const std::function<void(std::ostream&)>& write);

}  // namespace endoswarm::cli

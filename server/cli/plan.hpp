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

#include "endoswarm/sim/experiment.hpp"
#include "endoswarm/sim/run.hpp"

namespace endoswarm::cli {

inline constexpr const char* plan_format = "endoswarm-plan";
inline constexpr int plan_version = 1;

using PlanRun = sim::RunKey;

struct Plan {
  /// 16 hex digits: FNV-1a 64 of the canonical JSON of everything but the id.
  std::string id;
  /// The experiment (held to sim::Limits). Its trace_interval_s is used by
  /// `run --plan --trace` (0 = the flag's default); its scenario_model and
  /// params_model are parsed once from the documents below, and a plan has
  /// neither parameter overrides nor a priority.
  sim::ExperimentSpec spec;
  nlohmann::json scenario_document;
  nlohmann::json params_document;
  /// Index I of the plan is runs[I] (sim::expand).
  std::vector<PlanRun> runs;
};

/// Largest number of runs in one plan: what sim::Limits allows.
inline constexpr std::size_t max_plan_runs = std::size_t(sim::Limits{}.max_runs);

/// Parses the documents into spec, checks the spec against sim::Limits
/// (sim::validate; throws ValidationError naming `what`), fills runs
/// (sim::expand) and sets the id.
void finish_plan(Plan& plan, const std::string& what = "plan");

/// The plan file's JSON, including the id.
nlohmann::json plan_json(const Plan& plan);

/// Reads and checks a plan file: format, every field (the experiment's by
/// sim::from_json, held to sim::Limits), the runs against the seeds they must
/// have, and the id against the content. Throws UsageError or
/// ValidationError naming `flag` (e.g. --plan).
Plan load_plan(const std::string& path, const std::string& flag = "--plan");

/// "run-I.json" and friends: the file names of index I in a results directory.
std::string run_file_name(std::size_t index, const std::string& suffix = ".json");

/// Writes through `write` into a hidden temporary file beside `path`
/// (.NAME.PID.tmp), then renames it to `path`: a reader sees the whole file or
/// none, and a retried task simply replaces it. Throws std::runtime_error
/// naming `what` when the file cannot be written.
void write_file_atomically(const std::filesystem::path& path, const std::string& what,
                           const std::function<void(std::ostream&)>& write);

}  // namespace endoswarm::cli

// Imports of runs that finished elsewhere (a cluster's array tasks, gathered by
// `endoswarm collect --into`): the checks of what a client sends, and the
// payload staged per run until the import is committed (docs/api.md, "Imports").
// The routes (POST /api/imports, POST /api/imports/{id}) live in api.cpp.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "endoswarm/core/problems.hpp"
#include "endoswarm/sim/experiment.hpp"
#include "store/rows.hpp"

namespace endoswarm::service {

/// Limits of imports, documented in docs/api.md ("Imports").
struct ImportLimits {
  /// Runs of one imported experiment (POST /api/experiments takes at most 10,000).
  int max_runs = 100000;
  /// Import sessions open at once.
  int max_sessions = 8;
  /// A session that receives nothing for this long is dropped.
  double idle_s = 3600;
  /// Problems listed in one answer.
  std::size_t max_problems = 50;
};
inline constexpr ImportLimits import_limits{};

/// The opening of an import: {"plan_id", "experiment", "scenario_document"?}.
struct ImportHeader {
  std::string plan_id;
  sim::ExperimentSpec config;
  /// What is stored as the experiment's config: to_json(config) plus plan_id
  /// (and the scenario document of a custom scenario).
  nlohmann::json stored_config;
};

/// Checks an import's opening; throws HttpError (422) naming every invalid field.
/// `allowed_keys` are the members the body may have besides the header's own.
ImportHeader parse_import_header(const nlohmann::json& body,
                                 const std::vector<std::string>& allowed_keys);

/// The experiment as stored by an import (sim::from_stored_json of stored_config).
sim::ExperimentSpec import_config(const std::string& stored_config_json);

/// One run of an import, {"robots", "repetition", "seed", "result", "events_csv"?}:
/// its `endoswarm run` JSON checked against the run it must be, turned into the
/// rows a worker would write. Problems are appended with `path` prefixed.
std::optional<store::RunOutput> imported_output(const nlohmann::json& run,
                                                const store::NewRun& expected,
                                                const sim::ExperimentSpec& config,
                                                const std::string& path,
                                                std::vector<Problem>& problems);

/// A trace CSV as `endoswarm run --plan --trace` writes it (header, then rows in
/// (t_s, robot) order, every sample holding robots 0..robots-1), or part of one
/// cut between samples. Problems are appended with `path` prefixed.
std::optional<std::vector<store::TraceRowData>> parse_trace_csv(
    std::string_view csv, const std::vector<std::string>& gland_names, int robots,
    double duration_s, const std::string& path, std::vector<Problem>& problems);

/// The most trace samples a run of `config` can have.
std::int64_t max_trace_samples(const sim::ExperimentSpec& config);

/// What the store holds for a staged run until the commit, and back.
std::string encode_staged_run(const store::RunOutput& output);
store::RunOutput decode_staged_run(std::string_view payload);

}  // namespace endoswarm::service

// The flags that describe an experiment, shared by `endoswarm plan` and
// `endoswarm sweep`: --robots, --runs, --duration, --checkpoints, --seed and
// --params (each command adds --scenario itself). They are read into one
// sim::ExperimentSpec and held to sim::Limits, problems named by flag.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "endoswarm/sim/experiment.hpp"

namespace endoswarm::cli {

struct ExperimentFlags {
  std::string scenario;
  std::string robots = "1-7";
  int runs = 10;
  double duration_s = 1200;
  std::string checkpoints;
  std::uint64_t seed = 1;
  std::string params_file;
  std::string name;
  double trace_interval_s = 0;
};

/// Adds --robots, --runs, --duration, --checkpoints and --seed (in this
/// order); returns them, e.g. for excludes().
std::vector<CLI::Option*> add_experiment_flags(CLI::App& cmd, ExperimentFlags& flags);
/// Adds --params.
CLI::Option* add_params_flag(CLI::App& cmd, ExperimentFlags& flags);

/// The experiment of the flags: parsed (UsageError naming the flag), the
/// scenario resolved (a built-in one or a file) and the parameters read, then
/// checked with sim::validate against `limits` (ValidationError named `what`,
/// each problem at its flag).
sim::ExperimentSpec spec_from_flags(const ExperimentFlags& flags, const std::string& what,
                                    const sim::Limits& limits = {});

/// The flag a field of an experiment is given with ("/runs_per_count" -> "--runs").
std::string experiment_flag(const std::string& pointer);

}  // namespace endoswarm::cli

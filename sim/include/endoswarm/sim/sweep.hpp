// A study: every robot count times every repetition of one base configuration,
// run in parallel. Each run's seed is run_seed(seed, robots, repetition) and
// each result lands in its own slot, so the results do not depend on the
// number of threads and any run can be repeated alone with `endoswarm run --seed`.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <vector>

#include "endoswarm/sim/experiment.hpp"
#include "endoswarm/sim/run.hpp"

namespace endoswarm::sim {

/// How a study runs; what it runs is an ExperimentSpec.
struct StudyOptions {
  /// Worker threads, >= 1 (capped at the number of runs).
  int threads = 1;
  /// Called after each finished run with (finished, total), under a lock, on a
  /// worker thread; may be empty.
  std::function<void(std::size_t, std::size_t)> on_progress;
};

/// One run of a study.
struct StudyRun {
  int robots = 0;
  int repetition = 0;
  std::uint64_t seed = 0;
  std::vector<Checkpoint> checkpoints;
  int crashes = 0;
  double wall_s = 0.0;
  /// The run's metrics document (RunResult::metrics()).
  std::shared_ptr<const nlohmann::json> metrics;
};

/// Runs every run of `spec` (sim::expand: robot counts outer, repetitions
/// inner), each run_config(spec, key) with `controller`, on options.threads
/// threads, and returns the runs in that order. Throws ValidationError for a
/// spec that cannot run at any of its robot counts (before running anything)
/// and rethrows the first failure of a run. The spec's own limits are its
/// reader's (from_json, sim::validate): here only what a run needs.
std::vector<StudyRun> run_study(const ExperimentSpec& spec, const StudyOptions& options,
                                ControllerKind controller = ControllerKind::neural_endocrine);

/// The experiment of `base`'s scenario, parameters, duration, checkpoints,
/// trace interval and speed at `robot_counts` x `runs_per_count` from `seed`:
/// a study written in terms of one run's configuration.
ExperimentSpec study_spec(const RunConfig& base, std::vector<int> robot_counts, int runs_per_count,
                          std::uint64_t seed);

}  // namespace endoswarm::sim

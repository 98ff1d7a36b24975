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

struct StudyOptions {
  /// Robot counts, in the order the results are returned.
  std::vector<int> robot_counts;
  /// Repetitions per robot count, >= 1.
  int runs_per_count = 10;
  /// Study seed; run seeds derive from it (seeds.hpp).
  std::uint64_t seed = 1;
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

/// Runs `base` once per (robot count, repetition), robot counts outer and
/// repetitions inner, and returns the runs in that order. base.robots and
/// base.seed are replaced per run. Throws ValidationError for a config that
/// is invalid at any of the robot counts (before running anything) and
/// rethrows the first failure of a run.
std::vector<StudyRun> run_study(const RunConfig& base, const StudyOptions& options);

/// The runs of `spec` (sim::expand), run_config(spec, key) each with
/// `controller`, on options.threads threads; options' robot_counts,
/// runs_per_count and seed are the spec's. The spec is validated by its
/// reader (from_json or sim::validate) before: here only as run_study does.
std::vector<StudyRun> run_study(const ExperimentSpec& spec, StudyOptions options,
                                ControllerKind controller = ControllerKind::neural_endocrine);

}  // namespace endoswarm::sim

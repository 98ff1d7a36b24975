// The parallel study runner behind `endoswarm sweep` and `endoswarm reproduce`.
#include "endoswarm/sim/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

namespace endoswarm::sim {

std::vector<StudyRun> run_study(const RunConfig& base, const StudyOptions& options) {
  std::vector<Problem> problems;
  if (options.robot_counts.empty()) problems.push_back({"/robot_counts", "must not be empty"});
  if (options.runs_per_count < 1)
    problems.push_back({"/runs_per_count",
                        "must be at least 1 (got " + std::to_string(options.runs_per_count) + ")"});
  if (options.threads < 1)
    problems.push_back(
        {"/threads", "must be at least 1 (got " + std::to_string(options.threads) + ")"});
  for (std::size_t i = 0; i < options.robot_counts.size(); ++i) {
    auto config = base;
    config.robots = options.robot_counts[i];
    // Problems with the robot count are per count; the others are the same for all.
    for (auto& p : validate(config))
      if (p.path == "/robots")
        problems.push_back({"/robot_counts/" + std::to_string(i), p.message});
      else if (i == 0)
        problems.push_back(std::move(p));
  }
  if (!problems.empty()) throw ValidationError("study", std::move(problems));

  // The experiment's one expansion (counts outer, repetitions inner, run_seed).
  ExperimentSpec spec;
  spec.robot_counts = options.robot_counts;
  spec.runs_per_count = options.runs_per_count;
  spec.seed = options.seed;
  std::vector<StudyRun> runs;
  for (const auto& key : expand(spec)) {
    StudyRun r;
    r.robots = key.robots;
    r.repetition = key.repetition;
    r.seed = key.seed;
    runs.push_back(std::move(r));
  }

  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex mutex;
  std::exception_ptr failure;
  auto worker = [&] {
    for (std::size_t i; (i = next++) < runs.size();) {
      try {
        auto config = base;
        config.robots = runs[i].robots;
        config.seed = runs[i].seed;
        auto result = run(config);
        runs[i].checkpoints = std::move(result.checkpoints);
        runs[i].wall_s = result.wall_s;
        runs[i].metrics = result.metrics_document;
        runs[i].crashes = runs[i].metrics ? runs[i].metrics->value("crashes", 0) : 0;
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!failure) failure = std::current_exception();
        next = runs.size();
      }
      std::lock_guard lock(mutex);
      ++done;
      if (options.on_progress) options.on_progress(done, runs.size());
    }
  };
  const int threads = std::min<int>(options.threads, static_cast<int>(runs.size()));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  return runs;
}

std::vector<StudyRun> run_study(const ExperimentSpec& spec, StudyOptions options,
                                ControllerKind controller) {
  auto base = run_config(spec, {});
  base.controller = controller;
  options.robot_counts = spec.robot_counts;
  options.runs_per_count = spec.runs_per_count;
  options.seed = spec.seed;
  return run_study(base, options);
}

}  // namespace endoswarm::sim

// The parallel study runner behind `endoswarm sweep` and `endoswarm reproduce`.
#include "endoswarm/sim/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "endoswarm/sim/scenario.hpp"

namespace endoswarm::sim {

std::vector<StudyRun> run_study(const ExperimentSpec& spec, const StudyOptions& options,
                                ControllerKind controller) {
  const auto config_of = [&](const RunKey& key) {
    auto config = run_config(spec, key);
    config.controller = controller;
    return config;
  };
  std::vector<Problem> problems;
  if (spec.robot_counts.empty()) problems.push_back({"/robot_counts", "must not be empty"});
  if (spec.runs_per_count < 1)
    problems.push_back({"/runs_per_count",
                        "must be at least 1 (got " + std::to_string(spec.runs_per_count) + ")"});
  if (options.threads < 1)
    problems.push_back(
        {"/threads", "must be at least 1 (got " + std::to_string(options.threads) + ")"});
  for (auto& p : run_problems(spec, controller)) problems.push_back(std::move(p));
  if (!problems.empty()) throw ValidationError("study", std::move(problems));

  const auto keys = expand(spec);
  std::vector<StudyRun> runs(keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    runs[i].robots = keys[i].robots;
    runs[i].repetition = keys[i].repetition;
    runs[i].seed = keys[i].seed;
  }

  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex mutex;
  std::exception_ptr failure;
  auto worker = [&] {
    for (std::size_t i; (i = next++) < runs.size();) {
      try {
        auto result = run(config_of(keys[i]));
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

ExperimentSpec study_spec(const RunConfig& base, std::vector<int> robot_counts, int runs_per_count,
                          std::uint64_t seed) {
  ExperimentSpec spec;
  if (base.scenario) spec.scenario = scenario_name(*base.scenario);
  spec.scenario_model = base.scenario;
  spec.params_model = base.params;
  spec.robot_counts = std::move(robot_counts);
  spec.runs_per_count = runs_per_count;
  spec.seed = seed;
  spec.duration_s = base.duration_s;
  spec.checkpoints_s = base.checkpoints_s;
  spec.trace_interval_s = base.trace_interval_s;
  spec.speed = base.speed;
  return spec;
}

}  // namespace endoswarm::sim

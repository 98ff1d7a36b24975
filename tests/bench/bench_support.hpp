// What the service benchmarks share: a fresh database file, an executor that
// runs nothing, and a finished 70-run experiment (7 robot counts x 10 runs,
// two checkpoints each).
#pragma once

#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "service/worker_pool.hpp"
#include "store/store.hpp"

namespace endoswarm::bench {

inline std::string temp_db() {
  std::random_device device;
  const auto dir = std::filesystem::temp_directory_path() /
                   ("endoswarm-bench-" + std::to_string(device()) + std::to_string(device()));
  std::filesystem::create_directories(dir);
  return (dir / "bench.sqlite").string();
}

inline service::ExecutedRun no_run(const store::ClaimedRun&, service::RunControl&) {
  return {};
}

inline std::int64_t finished_experiment(store::Store& store) {
  std::vector<store::NewRun> runs;
  for (int robots = 1; robots <= 7; ++robots)
    for (int r = 0; r < 10; ++r) runs.push_back({robots, r, std::uint64_t(robots * 100 + r)});
  const auto id = store.create_experiment(
      "bench",
      R"({"scenario":"world1","robot_counts":[1,2,3,4,5,6,7],"runs_per_count":10,)"
      R"("duration_s":1200,"checkpoints_s":[300,1200]})",
      runs, 1.0);
  while (const auto claimed = store.claim_next_run(2.0)) {
    store::RunOutput output;
    output.checkpoints = {{300, claimed->run.repetition, "[0]"},
                          {1200, claimed->run.repetition * 2, "[0]"}};
    store.finish_run_succeeded(claimed->run.id, output, 3.0);
  }
  return id;
}

}  // namespace endoswarm::bench

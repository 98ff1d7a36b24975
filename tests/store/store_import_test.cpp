// Store::import_experiment: a finished experiment from elsewhere (a cluster's
// job array) lands in one transaction with every run succeeded and its results,
// reading back exactly like runs the service's workers finished.
#include <gtest/gtest.h>

#include "store/store.hpp"
#include "store/temp_dir.hpp"

namespace endoswarm::store {
namespace {

using endoswarm::test::TempDir;

ImportedRun imported(int robots, int repetition, int collected) {
  ImportedRun run;
  run.run = {robots, repetition, std::uint64_t(1000 * robots + repetition)};
  run.output.checkpoints = {{10.0, collected / 2, "[0]"}, {20.0, collected, "[1]"}};
  run.output.metrics_json = R"({"collected":)" + std::to_string(collected) + "}";
  run.output.result_json = R"({"robots":)" + std::to_string(robots) + "}";
  run.output.gland_names_json = R"(["energy"])";
  run.output.wall_s = 0.25 * (collected + 1);
  run.output.simulated_s = 20;
  return run;
}

TEST(StoreImport, StoresAFinishedExperimentWithSucceededRuns) {
  TempDir dir;
  Store store(dir.file("endoswarm.sqlite"));
  // A queued experiment first: the import must not disturb the queue.
  const std::vector<NewRun> queued = {{1, 0, 7}};
  const auto waiting = store.create_experiment("queued", "{}", queued, 100.0);
  const std::vector<ImportedRun> runs = {imported(1, 0, 4), imported(1, 1, 6), imported(2, 0, 9)};
  const auto id = store.import_experiment("from the cluster", R"({"seed":5})", runs, 200.0);
  EXPECT_NE(id, waiting);

  const auto row = store.experiment(id);
  ASSERT_TRUE(row);
  EXPECT_EQ(row->name, "from the cluster");
  EXPECT_EQ(row->config_json, R"({"seed":5})");
  EXPECT_EQ(row->status, RunStatus::succeeded);
  EXPECT_EQ(row->runs_total, 3);
  EXPECT_EQ(row->runs_succeeded, 3);
  EXPECT_EQ(row->runs_queued, 0);
  ASSERT_TRUE(row->finished_at);
  EXPECT_DOUBLE_EQ(*row->finished_at, 200.0);
  ASSERT_TRUE(row->mean_run_wall_s);
  EXPECT_DOUBLE_EQ(*row->mean_run_wall_s, (1.25 + 1.75 + 2.5) / 3);

  const auto stored = store.runs_of(id);
  ASSERT_EQ(stored.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(stored[i].robots, runs[i].run.robots);
    EXPECT_EQ(stored[i].repetition, runs[i].run.repetition);
    EXPECT_EQ(stored[i].seed, runs[i].run.seed);
    EXPECT_EQ(stored[i].status, RunStatus::succeeded);
    EXPECT_EQ(stored[i].attempts, 1);
    EXPECT_EQ(stored[i].metrics_json, runs[i].output.metrics_json);
    EXPECT_EQ(stored[i].result_json, runs[i].output.result_json);
  }
  const auto checkpoints = store.experiment_checkpoints(id);
  ASSERT_EQ(checkpoints.size(), 6u);
  int total = 0;
  for (const auto& c : checkpoints) total += c.checkpoint.collected;
  EXPECT_EQ(total, (2 + 4) + (3 + 6) + (4 + 9));
  EXPECT_TRUE(store.events(stored[0].id).empty());
  EXPECT_FALSE(store.run_world(stored[0].id));

  // Nothing to claim from the import; the queued experiment's run is next.
  const auto claimed = store.claim_next_run(300.0);
  ASSERT_TRUE(claimed);
  EXPECT_EQ(claimed->run.experiment_id, waiting);
  EXPECT_FALSE(store.claim_next_run(301.0));
}

}  // namespace
}  // namespace endoswarm::store

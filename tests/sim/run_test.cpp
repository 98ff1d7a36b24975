// The run loop with the real controller: checkpoints, trace, events, cancel,
// observer frames, and determinism (repeat and threads; the committed hash of a
// real run is in determinism_test.cpp).
#include "endoswarm/sim/run.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "endoswarm/sim/scenario.hpp"
#include "endoswarm/sim/world.hpp"
#include "test_scenarios.hpp"

namespace endoswarm::sim {
namespace {

RunConfig world1_config(int robots, double duration_s, std::uint64_t seed) {
  RunConfig c;
  c.scenario = find_builtin_scenario("world1");
  c.robots = robots;
  c.duration_s = duration_s;
  c.seed = seed;
  c.checkpoints_s = {duration_s / 2, duration_s};
  return c;
}

// JSON of a result without its wall-clock fields.
nlohmann::json stable_json(const RunResult& r) {
  auto j = result_json(r);
  j.erase("wall_s");
  j.erase("real_time_factor");
  return j;
}

TEST(Run, ValidateListsEveryProblem) {
  RunConfig c;
  c.robots = 0;
  c.duration_s = -1;
  c.checkpoints_s = {5};
  c.speed = -2;
  const auto problems = validate(c);
  ASSERT_EQ(problems.size(), 4u);
  EXPECT_EQ(problems[0].path, "/scenario");
  EXPECT_EQ(problems[1].path, "/robots");
  EXPECT_EQ(problems[2].path, "/duration_s");
  EXPECT_EQ(problems[3].path, "/speed");
  auto ok = world1_config(5, 100, 1);
  EXPECT_TRUE(validate(ok).empty());
  ok.checkpoints_s = {150};
  ASSERT_EQ(validate(ok).size(), 1u);
  EXPECT_EQ(validate(ok)[0].path, "/checkpoints_s/0");
  ok = world1_config(9, 100, 1);  // world1 starts at most 8 robots
  EXPECT_EQ(validate(ok).size(), 1u);
  EXPECT_THROW(run(ok), ValidationError);
}

TEST(Run, RecordsCheckpointsTraceAndMetrics) {
  auto c = world1_config(3, 60, 7);
  c.trace_interval_s = 0.1;
  const auto r = run(c);
  EXPECT_EQ(r.simulated_s, 60);
  EXPECT_FALSE(r.cancelled);
  ASSERT_EQ(r.checkpoints.size(), 2u);
  EXPECT_EQ(r.checkpoints[0].t_s, 30);
  EXPECT_EQ(r.checkpoints[1].t_s, 60);
  EXPECT_EQ(r.checkpoints[1].per_robot.size(), 3u);
  int sum = 0;
  for (int n : r.checkpoints[1].per_robot) sum += n;
  EXPECT_EQ(sum, r.checkpoints[1].collected);
  // A sample at t = 0 and after every tick, one row per robot.
  EXPECT_EQ(r.trace.size(), 3u * 601u);
  EXPECT_EQ(r.trace.back().t_s, 60);
  EXPECT_FALSE(r.gland_names.empty());
  const auto m = r.metrics();
  EXPECT_EQ(m["collected"], r.checkpoints[1].collected);
  EXPECT_EQ(m["per_robot"].size(), 3u);
  EXPECT_GT(m["distance_m"].get<double>(), 1.0);
  EXPECT_GT(m["coverage_fraction"].get<double>(), 0.0);
  EXPECT_TRUE(m["mean_nearest_neighbour_m"].is_number());
  double fap_s = 0;
  for (const auto& [k, v] : m["time_in_behaviour_s"].items()) fap_s += v.get<double>();
  EXPECT_LE(fap_s, 3 * 60 + 1e-6);
  const auto j = result_json(r);
  for (const char* key : {"scenario", "robots", "seed", "duration_s", "checkpoints", "metrics",
                          "wall_s", "real_time_factor"})
    EXPECT_TRUE(j.contains(key)) << key;
}

// A sink with a small batch: records what it was handed and how.
class RecordingSink final : public TraceSink {
 public:
  explicit RecordingSink(std::size_t batch) : batch_(batch) {}
  std::size_t batch_rows() const override { return batch_; }
  void begin(std::span<const std::string> glands) override {
    ++begins;
    gland_names.assign(glands.begin(), glands.end());
  }
  void rows(std::span<const TraceRow> batch) override {
    EXPECT_EQ(begins, 1);
    batches.push_back(batch.size());
    all.insert(all.end(), batch.begin(), batch.end());
  }
  int begins = 0;
  std::vector<std::string> gland_names;
  std::vector<std::size_t> batches;
  std::vector<TraceRow> all;

 private:
  std::size_t batch_;
};

bool same_row(const TraceRow& a, const TraceRow& b) {
  return a.t_s == b.t_s && a.robot == b.robot && a.x_m == b.x_m && a.y_m == b.y_m &&
         a.theta_rad == b.theta_rad && a.speed_mps == b.speed_mps && a.battery == b.battery &&
         a.carrying == b.carrying && a.beacon == b.beacon && a.crashed == b.crashed &&
         a.behaviour == b.behaviour && a.activation == b.activation &&
         a.concentration == b.concentration;
}

// The streamed trace is the collected one, handed over in whole samples of
// bounded batches while the run runs; the result then holds no trace.
TEST(Run, ATraceSinkGetsTheSameRowsInBoundedBatchesOfWholeSamples) {
  auto c = world1_config(3, 30, 11);
  c.trace_interval_s = 0.5;
  const auto collected = run(c);
  RecordingSink sink(7);  // 7 rows: three samples of three robots fill a batch
  const auto streamed = run(c, nullptr, nullptr, &sink);
  EXPECT_TRUE(streamed.trace.empty());
  EXPECT_EQ(sink.begins, 1);
  EXPECT_EQ(sink.gland_names, collected.gland_names);
  ASSERT_EQ(sink.all.size(), collected.trace.size());
  ASSERT_EQ(collected.trace.size(), 3u * 61u);
  for (std::size_t i = 0; i < sink.all.size(); ++i)
    ASSERT_TRUE(same_row(sink.all[i], collected.trace[i])) << "row " << i;
  // 61 samples of 3 rows: batches of 9 (the third sample reaches 7), then the rest.
  ASSERT_EQ(sink.batches.size(), 21u);
  for (std::size_t i = 0; i + 1 < sink.batches.size(); ++i) EXPECT_EQ(sink.batches[i], 9u);
  EXPECT_EQ(sink.batches.back(), 3u);
  EXPECT_EQ(stable_json(streamed), stable_json(collected));
}

// An untraced run never calls its sink.
TEST(Run, AnUntracedRunLeavesItsSinkUntouched) {
  RecordingSink sink(7);
  run(world1_config(2, 5, 3), nullptr, nullptr, &sink);
  EXPECT_EQ(sink.begins, 0);
  EXPECT_TRUE(sink.batches.empty());
}

// bin_entrance_carrying_s: the robot-seconds a trace sampled every tick shows
// carrying within 1.5 m of world1's entrance (the middle of the south opening).
TEST(Run, BinEntranceCarryingSecondsCountCarryingRobotsAtTheDoorway) {
  auto c = world1_config(3, 240, 7);
  c.trace_interval_s = 0.1;
  const auto r = run(c);
  double near_s = 0;
  for (const auto& row : r.trace)
    if (row.t_s > 0 && row.carrying && !row.crashed && row.battery > 0 &&
        std::hypot(row.x_m - 8.0, row.y_m - 6.5) <= 1.5)
      near_s += 0.1;
  const auto m = r.metrics();
  ASSERT_GT(m["collected"].get<int>(), 0);  // robots delivered, so they passed the doorway
  EXPECT_GT(near_s, 2.0);
  EXPECT_NEAR(m["bin_entrance_carrying_s"].get<double>(), near_s, 0.05);
}

// A robot that starts facing world1's south-west corner, 0.9 m from both walls:
// obstacle avoid brakes and turns it, wander drives it on, and the two once
// balanced for good (a restless spin added to the sum was cancelled by avoid's
// turn; seen for 1000 s in 5-robot runs). The restless turn overrides the sum,
// so the robot leaves the corner.
TEST(Run, RobotFacingACornerTurnsOutOfIt) {
  auto d = test::world1_document();
  d["rubbish"]["count"] = 0;
  d["start"] = {{"areas", nlohmann::json::array({{{"center_m", {1.12, 1.12}}, {"size_m", {0.75, 0.75}}}})},
                {"spacing_m", 0.7},
                {"heading_deg", -126}};
  for (const std::uint64_t seed : {1, 2, 3, 4}) {
    RunConfig c;
    c.scenario = load_scenario(d);
    c.robots = 1;
    c.duration_s = 120;
    c.seed = seed;
    c.checkpoints_s = {120};
    c.trace_interval_s = 1;
    const auto r = run(c);
    int still = 0, longest_still = 0;
    double farthest_m = 0;
    for (const auto& row : r.trace) {
      still = std::abs(row.speed_mps) < 0.01 ? still + 1 : 0;
      longest_still = std::max(longest_still, still);
      farthest_m = std::max(farthest_m, std::hypot(row.x_m - 1.12, row.y_m - 1.12));
    }
    EXPECT_FALSE(r.trace.back().crashed) << seed;
    EXPECT_LT(longest_still, 10) << "seconds standing still, seed " << seed;
    EXPECT_GT(farthest_m, 3.0) << seed;
  }
}

TEST(Run, SameConfigSameResultOnOneAndTwoThreads) {
  std::vector<RunConfig> configs;
  for (int robots = 1; robots <= 4; ++robots) configs.push_back(world1_config(robots, 120, 11));
  std::vector<nlohmann::json> serial, parallel(configs.size());
  for (const auto& c : configs) serial.push_back(stable_json(run(c)));
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i; (i = next++) < configs.size();) parallel[i] = stable_json(run(configs[i]));
  };
  std::thread a(worker), b(worker);
  a.join();
  b.join();
  for (std::size_t i = 0; i < configs.size(); ++i) EXPECT_EQ(serial[i], parallel[i]) << i;
  EXPECT_NE(serial[2], stable_json(run(world1_config(3, 120, 12))));
}

TEST(Run, CancelStopsBetweenTicks) {
  std::atomic<bool> cancel{true};
  const auto r = run(world1_config(2, 100, 1), nullptr, &cancel);
  EXPECT_TRUE(r.cancelled);
  EXPECT_EQ(r.simulated_s, 0);
}

class CountingObserver : public RunObserver {
 public:
  double frame_interval_s() const override { return 0.0; }  // a frame every tick
  void on_world(const WorldView& w) override { world = w; }
  void on_frame(const Frame& f) override {
    ++frames;
    last_frame = f;
  }
  void on_event(const Event&) override { ++events; }
  void on_progress(double f) override { progress = f; }
  WorldView world;
  Frame last_frame;
  int frames = 0, events = 0;
  double progress = 0;
};

TEST(Run, ObserverGetsWorldFramesEventsAndProgress) {
  CountingObserver o;
  const auto r = run(world1_config(2, 10, 3), &o);
  EXPECT_EQ(o.world.robots, 2);
  EXPECT_EQ(o.world.rubbish.size(), 20u);
  EXPECT_EQ(o.world.chargers.size(), 3u);
  EXPECT_FALSE(o.world.glands.empty());
  EXPECT_EQ(o.frames, 101);  // every tick, and a last one
  EXPECT_EQ(o.events, static_cast<int>(r.events.size()));
  EXPECT_DOUBLE_EQ(o.progress, 1.0);
  ASSERT_EQ(o.last_frame.robots.size(), 2u);
  // The frame's fields are plain data; their JSON names are the service's
  // (tests/server/frames_test.cpp).
  EXPECT_EQ(o.last_frame.glands, o.world.glands);
  EXPECT_DOUBLE_EQ(o.last_frame.t_s, 10.0);
}

// Watches a world1 run with a frame every tick and keeps, for each frame, what
// the world says at that moment.
class WorldCheckingObserver : public RunObserver {
 public:
  double frame_interval_s() const override { return 0.0; }
  void on_world(const WorldView& w) override { world = w; }
  void on_frame(const Frame& f) override { frames.push_back(f); }
  void on_event(const Event&) override {}
  void on_progress(double) override {}
  WorldView world;
  std::vector<Frame> frames;
};

TEST(Run, FramesCarryTheWorldsNumbersUnrounded) {
  // The same run twice (seeded, so the same ticks): once observed, once stepped
  // by hand on a World to read its exact state at the end.
  auto config = world1_config(3, 5, 7);
  WorldCheckingObserver o;
  const auto r = run(config, &o);
  ASSERT_FALSE(o.frames.empty());
  const Frame& last = o.frames.back();
  EXPECT_DOUBLE_EQ(last.t_s, r.simulated_s);
  EXPECT_EQ(last.collected, r.metrics()["collected"].get<int>());

  World world(config.scenario, config.robots, config.seed);
  EXPECT_EQ(o.world.rubbish, world.free_rubbish()) << "the initial rubbish, at full precision";
  EXPECT_EQ(o.world.robots, 3);
  EXPECT_EQ(o.world.scenario, "world1");

  // The final frame's numbers are the trace's last sample's, bit for bit (the
  // trace is full precision), none of them rounded to the wire's 1 mm.
  config.trace_interval_s = config.duration_s;
  const auto traced = run(config);
  ASSERT_FALSE(traced.trace.empty());
  bool any_unrounded = false;
  for (int i = 0; i < config.robots; ++i) {
    const auto& row = traced.trace[traced.trace.size() - config.robots + i];
    const auto& robot = last.robots[i];
    EXPECT_EQ(robot.x_m, row.x_m);
    EXPECT_EQ(robot.y_m, row.y_m);
    EXPECT_EQ(robot.theta_rad, row.theta_rad);
    EXPECT_EQ(robot.battery, row.battery);
    EXPECT_EQ(robot.carrying, row.carrying);
    EXPECT_EQ(robot.beacon, row.beacon);
    EXPECT_EQ(robot.behaviour, row.behaviour);
    for (std::size_t g = 0; g < last.glands.size(); ++g)
      EXPECT_EQ(robot.concentration[g], row.concentration[g]);
    any_unrounded = any_unrounded || robot.x_m != std::round(robot.x_m * 1e3) / 1e3;
  }
  EXPECT_TRUE(any_unrounded);
}

TEST(Run, SpeedPacesTheLoop) {
  auto c = world1_config(1, 2, 1);
  c.checkpoints_s.clear();
  c.speed = 20;  // 2 s simulated at 20x: at least 0.1 s of wall time
  const auto r = run(c);
  EXPECT_GE(r.wall_s, 0.095);
}

}  // namespace
}  // namespace endoswarm::sim

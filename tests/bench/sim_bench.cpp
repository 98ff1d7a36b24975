// Simulator benchmarks; counters are real-time factors (simulated seconds per
// wall second). Build in release and run by hand:
//   build/release/tests/bench/bench_sim
#include <benchmark/benchmark.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "endoswarm/sim/run.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "endoswarm/sim/seeds.hpp"
#include "endoswarm/sim/world.hpp"

namespace {

using namespace endoswarm;

sim::RunConfig config(const char* scenario, int robots, double duration_s, std::uint64_t seed) {
  sim::RunConfig c;
  c.scenario = sim::find_builtin_scenario(scenario);
  c.robots = robots;
  c.duration_s = duration_s;
  c.seed = seed;
  c.checkpoints_s = {duration_s};
  return c;
}

// world1 for 1200 s on one thread, with 1, 5 or 7 robots.
void BM_World1Run1200s(benchmark::State& state) {
  const int robots = static_cast<int>(state.range(0));
  std::uint64_t seed = 1;
  double simulated_s = 0;
  for (auto _ : state) {
    const auto r = sim::run(config("world1", robots, 1200, seed++));
    simulated_s += r.simulated_s;
    benchmark::DoNotOptimize(r.checkpoints.data());
  }
  state.counters["real_time_factor"] = benchmark::Counter(simulated_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_World1Run1200s)->Arg(1)->Arg(5)->Arg(7)->Unit(benchmark::kMillisecond)->UseRealTime();

// The paper's sweep: robots 1-7 x 10 runs x 1200 s on two threads.
void BM_PaperSweepTwoThreads(benchmark::State& state) {
  for (auto _ : state) {
    std::vector<sim::RunConfig> configs;
    for (int robots = 1; robots <= 7; ++robots)
      for (int rep = 0; rep < 10; ++rep)
        configs.push_back(config("world1", robots, 1200, sim::run_seed(1, robots, rep)));
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
      for (std::size_t i; (i = next++) < configs.size();)
        benchmark::DoNotOptimize(sim::run(configs[i]));
    };
    std::thread a(worker), b(worker);
    a.join();
    b.join();
  }
  state.counters["runs"] = 70;
}
BENCHMARK(BM_PaperSweepTwoThreads)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

// The 1000-robot scenario on one thread (a shorter duration).
void BM_Large1000Robots(benchmark::State& state) {
  const double duration_s = static_cast<double>(state.range(0));
  double simulated_s = 0;
  for (auto _ : state) {
    const auto r = sim::run(config("large1000", 1000, duration_s, 1));
    simulated_s += r.simulated_s;
  }
  state.counters["real_time_factor"] = benchmark::Counter(simulated_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Large1000Robots)->Arg(60)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

// Sensing + controller + recording over the bare Box2D step of the same world:
// one run (trace every second), its whole tick loop against the wall time spent
// inside its Box2D substeps (RunResult::physics_wall_s).
void overhead(benchmark::State& state, const char* scenario, int robots, double duration_s) {
  double full_s = 0, bare_s = 0;
  std::uint64_t seed = 3;
  for (auto _ : state) {
    auto c = config(scenario, robots, duration_s, seed++);
    c.trace_interval_s = 1.0;
    const auto r = sim::run(c);
    full_s += r.wall_s;
    bare_s += r.physics_wall_s;
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["full_s"] = full_s / n;
  state.counters["bare_step_s"] = bare_s / n;
  state.counters["ratio"] = full_s / bare_s;
}
void BM_OverheadWorld1SevenRobots(benchmark::State& state) {
  overhead(state, "world1", 7, 1200);
}
void BM_OverheadLarge1000(benchmark::State& state) {
  overhead(state, "large1000", 1000, 20);
}
BENCHMARK(BM_OverheadWorld1SevenRobots)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK(BM_OverheadLarge1000)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace

BENCHMARK_MAIN();

// Service benchmarks: the API handler for GET /api/experiments/{id} (no
// sockets), trace rows written per second, experiment submission, the cost
// of tracing a run (simulate, translate, write its trace rows to SQLite) and
// reading a whole trace back as JSON or CSV.
//   build/release/tests/bench/bench_server
#include <benchmark/benchmark.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <random>

#include "endoswarm/sim/scenario.hpp"
#include "service/api.hpp"
#include "service/run_executor.hpp"
#include "service/worker_pool.hpp"
#include "bench_support.hpp"

namespace {

using namespace endoswarm;
using bench::finished_experiment;
using bench::no_run;
using bench::temp_db;


// One world1 run of 5 robots for 1200 s, traced every `trace_interval_s`.
sim::RunConfig world1_run(double trace_interval_s) {
  sim::RunConfig config;
  config.scenario = sim::find_builtin_scenario("world1");
  config.robots = 5;
  config.duration_s = 1200;
  config.checkpoints_s = {300, 1200};
  config.seed = 1;
  config.trace_interval_s = trace_interval_s;
  return config;
}

void BM_GetExperiment(benchmark::State& state) {
  spdlog::set_level(spdlog::level::off);
  store::Store store(temp_db());
  service::WorkerPool workers(store, 1, no_run);
  service::Api api(store, workers, {});
  const auto id = finished_experiment(store);
  service::Request request(service::http::verb::get, "/api/experiments/" + std::to_string(id), 11);
  for (auto _ : state) {
    auto response = api.handle(request);
    benchmark::DoNotOptimize(response.body().data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GetExperiment)->ThreadRange(1, 2)->UseRealTime();

void BM_GetRun(benchmark::State& state) {
  spdlog::set_level(spdlog::level::off);
  store::Store store(temp_db());
  service::WorkerPool workers(store, 1, no_run);
  service::Api api(store, workers, {});
  const auto id = finished_experiment(store);
  const auto run_id = store.runs_of(id).front().id;
  service::Request request(service::http::verb::get, "/api/runs/" + std::to_string(run_id), 11);
  for (auto _ : state) {
    auto response = api.handle(request);
    benchmark::DoNotOptimize(response.body().data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GetRun);

void BM_WriteTraceRows(benchmark::State& state) {
  store::Store store(temp_db());
  std::vector<store::NewRun> runs(1, {10, 0, 1});
  store.create_experiment("trace", "{}", runs, 1.0);
  const auto claimed = store.claim_next_run(1.0);
  std::vector<store::TraceRowData> rows;
  double t = 0;
  for (auto _ : state) {
    state.PauseTiming();
    rows.clear();
    for (int sample = 0; sample < 100; ++sample, t += 0.1)
      for (int robot = 0; robot < 10; ++robot) {
        store::TraceRowData row;
        row.t_s = t;
        row.robot = robot;
        row.behaviour = "networks";
        row.activation.assign(4, 0.5);
        row.concentration.assign(4, 0.25);
        rows.push_back(std::move(row));
      }
    state.ResumeTiming();
    store.write_traces(claimed->run.id, rows);
  }
  state.SetItemsProcessed(state.iterations() * 1000);
  state.SetLabel("items = trace rows");
}
BENCHMARK(BM_WriteTraceRows)->Unit(benchmark::kMillisecond);

// Only the SQLite part of tracing: the trace of one world1 run of 5 robots
// for 1200 s (simulated once) written to a new run each iteration, as the
// worker writes it. Argument: the trace interval in tenths of a second.
void BM_WriteRunTrace(benchmark::State& state) {
  spdlog::set_level(spdlog::level::off);
  store::Store store(temp_db());
  const auto config = world1_run(double(state.range(0)) / 10.0);
  const auto traces = service::executed_run(sim::run(config), std::nullopt).traces;
  for (auto _ : state) {
    state.PauseTiming();
    const std::vector<store::NewRun> runs = {{config.robots, 0, config.seed}};
    store.create_experiment("write", "{}", runs, 1.0);
    const auto claimed = store.claim_next_run(1.0);
    state.ResumeTiming();
    store.write_traces(claimed->run.id, traces);
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(traces.size()));
  state.SetLabel("items = trace rows");
}
BENCHMARK(BM_WriteRunTrace)->Arg(10)->Arg(1)->Unit(benchmark::kMillisecond);

// One world1 run of 5 robots for 1200 s as a worker executes it: simulate,
// translate the result into rows, write its trace to SQLite. The argument is
// the trace interval in tenths of a second (0: untraced); compare the times
// of /0, /10 (1 s) and /1 (0.1 s) for the slowdown tracing costs a run. A
// second argument 0 skips the SQLite write (recording and translation only).
void BM_TracedRun(benchmark::State& state) {
  spdlog::set_level(spdlog::level::off);
  store::Store store(temp_db());
  auto config = world1_run(double(state.range(0)) / 10.0);
  std::size_t rows = 0;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    config.seed = seed++;
    const std::vector<store::NewRun> runs = {{config.robots, 0, config.seed}};
    const auto id = store.create_experiment("traced", "{}", runs, 1.0);
    const auto claimed = store.claim_next_run(1.0);
    const auto result = sim::run(config);
    const auto executed = service::executed_run(result, std::nullopt);
    if (state.range(1) != 0) store.write_traces(claimed->run.id, executed.traces);
    rows += executed.traces.size();
    benchmark::DoNotOptimize(id);
  }
  state.counters["trace_rows"] =
      benchmark::Counter(double(rows) / double(state.iterations()), benchmark::Counter::kDefaults);
  state.SetLabel(config.trace_interval_s > 0
                     ? "traced every " + std::to_string(config.trace_interval_s).substr(0, 3) + " s"
                     : "untraced");
}
BENCHMARK(BM_TracedRun)
    ->Args({0, 1})
    ->Args({10, 1})
    ->Args({1, 1})
    ->Args({10, 0})
    ->Args({1, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Reading a whole stored trace as the dashboard's replay does: GET
// /api/runs/{id}/trace of one world1 run of 5 robots for 1200 s through the
// handler. First argument: the trace interval in tenths of a second; second:
// 0 for JSON, 1 for ?format=csv.
void BM_ReadTrace(benchmark::State& state) {
  spdlog::set_level(spdlog::level::off);
  store::Store store(temp_db());
  service::WorkerPool workers(store, 1, no_run);
  service::Api api(store, workers, {});
  const auto config = world1_run(double(state.range(0)) / 10.0);
  const std::vector<store::NewRun> runs = {{config.robots, 0, config.seed}};
  store.create_experiment("read", "{}", runs, 1.0);
  const auto claimed = store.claim_next_run(1.0);
  const auto executed = service::executed_run(sim::run(config), std::nullopt);
  store.write_traces(claimed->run.id, executed.traces);
  store.finish_run_succeeded(claimed->run.id, executed.output, 2.0);
  const std::string target = "/api/runs/" + std::to_string(claimed->run.id) + "/trace" +
                             (state.range(1) != 0 ? "?format=csv" : "");
  service::Request request(service::http::verb::get, target, 11);
  std::size_t bytes = 0;
  for (auto _ : state) {
    auto response = api.handle(request);
    bytes += response.body().size();
    benchmark::DoNotOptimize(response.body().data());
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(executed.traces.size()));
  state.SetBytesProcessed(std::int64_t(bytes));
  state.SetLabel("items = trace rows");
}
BENCHMARK(BM_ReadTrace)->Args({10, 0})->Args({10, 1})->Args({1, 0})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

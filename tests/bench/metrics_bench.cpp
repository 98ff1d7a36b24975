// What GET /metrics costs: one scrape of a server that has answered every route
// with several statuses and holds a finished 70-run experiment (the store's
// GROUP BY, /proc, rendering), the per-request counting hook, and the API's
// throughput on GET /api/experiments/{id} with and without a scraper calling
// /metrics every 100 ms (150 times Prometheus's default 15 s interval).
//   build/release/tests/bench/bench_metrics
// The share of throughput scraping costs is scrape time / scrape interval (one
// core); docs/operations.md has the figures.
#include <benchmark/benchmark.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <random>
#include <thread>

#include "service/api.hpp"
#include "service/metrics.hpp"
#include "service/worker_pool.hpp"
#include "bench_support.hpp"

namespace {

using namespace endoswarm;
using bench::finished_experiment;
using bench::no_run;
using bench::temp_db;


// A service-sized set of series: every route with three statuses and two
// methods, runs finished, viewers, writes.
void populate(service::Metrics& metrics) {
  for (const auto& [method, route] : service::Api::routes())
    for (const int status : {200, 404, 422}) {
      metrics.observe_request(method, route, status, 0.0004);
      metrics.observe_request("HEAD", route, status, 0.0002);
    }
  for (int i = 0; i < 70; ++i)
    metrics.run_finished(service::Metrics::RunOutcome::succeeded, 5, 2.5, 1200);
  metrics.viewer_connected();
  metrics.frame_sent();
  for (int i = 0; i < 100; ++i) metrics.observe_write(0.0003);
}

struct Fixture {
  Fixture() : store(temp_db()), workers(store, 1, no_run), api(store, workers, {}, {metrics}) {
    spdlog::set_level(spdlog::level::off);
    id = finished_experiment(store);
    populate(*metrics);
  }
  std::shared_ptr<service::Metrics> metrics = std::make_shared<service::Metrics>();
  store::Store store;
  service::WorkerPool workers;
  service::Api api;
  std::int64_t id = 0;
};

void BM_Scrape(benchmark::State& state) {
  Fixture fixture;
  service::Request request(service::http::verb::get, "/metrics", 11);
  std::size_t bytes = 0;
  for (auto _ : state) {
    auto response = fixture.api.handle(request);
    bytes = response.body().size();
    benchmark::DoNotOptimize(response.body().data());
  }
  state.counters["bytes"] = double(bytes);
}
BENCHMARK(BM_Scrape)->Unit(benchmark::kMicrosecond);

void BM_RecordRequest(benchmark::State& state) {
  static service::Metrics metrics;
  if (state.thread_index() == 0) populate(metrics);
  for (auto _ : state) metrics.observe_request("GET", "/api/experiments/{id}", 200, 0.0001);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RecordRequest)->ThreadRange(1, 2)->UseRealTime();

// GET /api/experiments/{id} on two threads; Arg(1): a third thread scrapes every 100 ms.
void BM_GetExperimentWhileScraped(benchmark::State& state) {
  static Fixture* fixture = nullptr;
  static std::thread scraper;
  static std::mutex mutex;
  static std::condition_variable stop_scraping;
  static bool stopping = false;
  if (state.thread_index() == 0) {
    fixture = new Fixture();
    stopping = false;
    if (state.range(0) == 1)
      scraper = std::thread([] {
        service::Request request(service::http::verb::get, "/metrics", 11);
        std::unique_lock lock(mutex);
        while (!stop_scraping.wait_for(lock, std::chrono::milliseconds(100),
                                       [] { return stopping; })) {
          lock.unlock();
          benchmark::DoNotOptimize(fixture->api.handle(request).body().data());
          lock.lock();
        }
      });
  }
  service::Request request(service::http::verb::get, "/api/experiments/" + std::to_string(1), 11);
  for (auto _ : state) {
    auto response = fixture->api.handle(request);
    benchmark::DoNotOptimize(response.body().data());
  }
  state.SetItemsProcessed(state.iterations());
  if (state.thread_index() == 0) {
    {
      std::lock_guard lock(mutex);
      stopping = true;
    }
    stop_scraping.notify_all();
    if (scraper.joinable()) scraper.join();
    delete fixture;
    fixture = nullptr;
  }
}
BENCHMARK(BM_GetExperimentWhileScraped)->Arg(0)->Arg(1)->Threads(2)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

// The live view's cost on the worker at 1000 robots (large1000): per frame, the
// CPU time to build it in the simulator (the plain sim::Frame), to serialise it
// in the hub's observer (rounding into the kept JSON document, then the text,
// service/frames.cpp) and hand it to the hub's subscribers, and its size; and
// the CPU time of a tick without a frame. Every tick builds a frame here (the
// hub's 20/s limit is lifted), so the numbers are per frame. Thread CPU time, so
// a loaded machine inflates them less than wall time.
//   build/release/tests/bench/bench_live
#include <benchmark/benchmark.h>

#include <ctime>
#include <memory>
#include <nlohmann/json.hpp>

#include "endoswarm/sim/run.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "service/ws_hub.hpp"

namespace {

using namespace endoswarm;

double thread_cpu_s() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return double(now.tv_sec) + 1e-9 * double(now.tv_nsec);
}

// Keeps the newest frame, as a session that is always ready would.
class NullSubscriber final : public service::LiveSubscriber {
 public:
  void deliver_frame(std::int64_t, service::SharedMessage message) override {
    bytes = message->size();
    latest = std::move(message);
  }
  void deliver_message(service::SharedMessage) override {}
  void deliver_final(std::int64_t, service::SharedMessage) override {}
  std::size_t bytes = 0;
  service::SharedMessage latest;
};

// Forwards to the hub's observer; frames_wanted() is asked right before the
// simulator builds a frame and on_frame right after, so the time between the two
// is the building.
class CostObserver final : public sim::RunObserver {
 public:
  CostObserver(std::unique_ptr<sim::RunObserver> inner, bool frames)
      : inner_(std::move(inner)), frames_(frames) {}
  double frame_interval_s() const override { return 0.0; }
  bool frames_wanted() const override {
    if (!frames_) return false;
    asked_at_ = thread_cpu_s();
    return true;
  }
  void on_world(const sim::WorldView& world) override { inner_->on_world(world); }
  void on_frame(const sim::Frame& frame) override {
    const double built = thread_cpu_s();
    build_s += built - asked_at_;
    inner_->on_frame(frame);
    serialise_s += thread_cpu_s() - built;
    ++frames;
  }
  void on_event(const sim::Event& event) override { inner_->on_event(event); }
  void on_progress(double fraction) override { inner_->on_progress(fraction); }

  double build_s = 0.0;
  double serialise_s = 0.0;
  long frames = 0;

 private:
  std::unique_ptr<sim::RunObserver> inner_;
  bool frames_;
  mutable double asked_at_ = 0.0;
};

sim::RunConfig large1000(double duration_s) {
  sim::RunConfig config;
  config.scenario = sim::find_builtin_scenario("large1000");
  config.robots = 1000;
  config.duration_s = duration_s;
  config.seed = 1;
  config.checkpoints_s = {duration_s};
  return config;
}

// Argument: 1 builds a frame every tick, 0 none (the tick alone).
void BM_Large1000LiveFrame(benchmark::State& state) {
  const bool frames = state.range(0) != 0;
  const auto config = large1000(3.0);  // 30 ticks
  service::LiveHubOptions options;
  options.frame_interval_s = 0.0;
  double build_s = 0, serialise_s = 0, run_cpu_s = 0;
  long frame_count = 0, ticks = 0;
  std::size_t bytes = 0;
  for (auto _ : state) {
    auto hub = std::make_shared<service::LiveHub>(options);
    auto subscriber = std::make_shared<NullSubscriber>();
    hub->subscribe_run(1, subscriber);
    CostObserver observer(hub->run_started(1, 1), frames);
    const double start = thread_cpu_s();
    const auto result = sim::run(config, &observer);
    run_cpu_s += thread_cpu_s() - start;
    ticks += std::lround(result.simulated_s / 0.1);
    build_s += observer.build_s;
    serialise_s += observer.serialise_s;
    frame_count += observer.frames;
    bytes = subscriber->bytes;
  }
  const double per_frame = frame_count > 0 ? 1e3 / double(frame_count) : 0.0;
  state.counters["build_ms"] = build_s * per_frame;
  state.counters["serialise_ms"] = serialise_s * per_frame;
  state.counters["frame_kB"] = double(bytes) / 1e3;
  // The run's whole thread CPU time per tick, frames included (world setup too).
  state.counters["run_cpu_ms_per_tick"] = 1e3 * run_cpu_s / double(ticks);
}
BENCHMARK(BM_Large1000LiveFrame)->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();

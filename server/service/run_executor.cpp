#include "service/run_executor.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "endoswarm/controller/params.hpp"
#include "endoswarm/sim/experiment.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "service/frames.hpp"

namespace endoswarm::service {
namespace {

// Wall-clock seconds between progress updates of a run nobody watches live.
constexpr double progress_interval_s = 0.05;

// Keeps the world description for replay and the progress for the API, and
// forwards everything to the live observer when there is one.
class RecordingObserver final : public sim::RunObserver {
 public:
  RecordingObserver(RunControl& control, std::shared_ptr<sim::RunObserver> live)
      : control_(control), live_(std::move(live)) {}

  double frame_interval_s() const override {
    // Without a live observer only the progress is due (frames_wanted() is false,
    // so no frame is built). It was 1e12 s, which overflowed the simulator's
    // nanosecond clock (undefined behaviour; on x86 progress came every tick).
    return live_ ? live_->frame_interval_s() : progress_interval_s;
  }
  bool frames_wanted() const override { return live_ && live_->frames_wanted(); }
  // A viewer's set_speed reaches the run loop through here.
  double speed(double configured) const override {
    return live_ ? live_->speed(configured) : configured;
  }
  // And a viewer's pause and steps.
  sim::Hold hold(double t_s, const std::function<const sim::Frame&()>& frame,
                 const std::atomic<bool>* cancel) override {
    return live_ ? live_->hold(t_s, frame, cancel) : sim::Hold::none;
  }
  void on_world(const sim::WorldView& world) override {
    world_json_ = to_json(world).dump();
    if (live_) live_->on_world(world);
  }
  void on_frame(const sim::Frame& frame) override {
    if (live_) live_->on_frame(frame);
  }
  void on_event(const sim::Event& event) override {
    if (live_) live_->on_event(event);
  }
  void on_progress(double fraction) override {
    control_.progress.store(fraction, std::memory_order_relaxed);
    if (live_) live_->on_progress(fraction);
  }

  std::optional<std::string> world_json() const { return world_json_; }

 private:
  RunControl& control_;
  std::shared_ptr<sim::RunObserver> live_;
  std::optional<std::string> world_json_;
};

}  // namespace

std::shared_ptr<const sim::ExperimentSpec> StoredExperiments::resolve(
    const std::string& config_json) {
  {
    std::lock_guard lock(mutex_);
    for (auto it = entries_.begin(); it != entries_.end(); ++it)
      if (it->first == config_json) {
        auto spec = it->second;
        if (it != entries_.begin()) {
          auto entry = std::move(*it);
          entries_.erase(it);
          entries_.push_front(std::move(entry));
        }
        return spec;
      }
  }
  // Outside the lock: reading the parameters takes a while, and two workers
  // resolving the same experiment at once only do it twice.
  auto spec = std::make_shared<const sim::ExperimentSpec>(
      sim::from_stored_json(nlohmann::json::parse(config_json)));
  std::lock_guard lock(mutex_);
  entries_.emplace_front(config_json, spec);
  if (entries_.size() > capacity) entries_.pop_back();
  return spec;
}

sim::RunConfig run_config(const store::ClaimedRun& claimed, StoredExperiments* experiments) {
  // Stored after sim::from_json validated it: read back, not validated again.
  const auto spec = experiments ? experiments->resolve(claimed.experiment_config_json)
                                : std::make_shared<const sim::ExperimentSpec>(sim::from_stored_json(
                                      nlohmann::json::parse(claimed.experiment_config_json)));
  if (!spec->scenario_model) throw std::runtime_error("unknown scenario " + spec->scenario);
  return sim::run_config(*spec, {claimed.run.robots, claimed.run.repetition, claimed.run.seed});
}

store::TraceRowData trace_row_data(const sim::TraceRow& row, std::size_t glands) {
  glands = std::min(glands, controller::max_glands);
  store::TraceRowData data;
  data.t_s = row.t_s;
  data.robot = row.robot;
  data.x_m = row.x_m;
  data.y_m = row.y_m;
  data.theta_rad = row.theta_rad;
  data.speed_mps = row.speed_mps;
  data.battery = row.battery;
  data.carrying = row.carrying;
  data.beacon = row.beacon;
  data.crashed = row.crashed;
  data.behaviour = std::string(controller::fap_name(row.behaviour));
  data.activation.assign(row.activation.begin(), row.activation.begin() + long(glands));
  data.concentration.assign(row.concentration.begin(), row.concentration.begin() + long(glands));
  return data;
}

ExecutedRun executed_run(const sim::RunResult& result, std::optional<std::string> world_json) {
  ExecutedRun executed;
  executed.status =
      result.cancelled ? ExecutedRun::Status::cancelled : ExecutedRun::Status::succeeded;
  auto& output = executed.output;
  for (const auto& checkpoint : result.checkpoints)
    output.checkpoints.push_back(
        {checkpoint.t_s, checkpoint.collected, nlohmann::json(checkpoint.per_robot).dump()});
  for (const auto& event : result.events)
    output.events.push_back(
        {event.t_s, event.robot, std::string(sim::event_kind_name(event.kind)), event.success});
  output.metrics_json = result.metrics().dump();
  output.result_json = sim::result_json(result).dump();
  output.gland_names_json = nlohmann::json(result.gland_names).dump();
  output.world_json = std::move(world_json);
  output.wall_s = result.wall_s;
  output.simulated_s = result.simulated_s;
  const std::size_t glands = std::min(result.gland_names.size(), controller::max_glands);
  executed.traces.reserve(result.trace.size());
  for (const auto& row : result.trace) executed.traces.push_back(trace_row_data(row, glands));
  return executed;
}

// Streams a running run's trace into the store, one transaction per batch
// of whole samples: a traced run's memory does not grow with its duration.
// What a run that does not succeed wrote is removed with its other outputs
// (Store::finish_run_failed, finish_run_cancelled, requeue_run and the
// start-up recovery all delete them).
class StoreTraceSink final : public sim::TraceSink {
 public:
  StoreTraceSink(store::Store& store, std::int64_t run_id) : store_(store), run_id_(run_id) {}
  void begin(std::span<const std::string> gland_names) override {
    glands_ = std::min(gland_names.size(), controller::max_glands);
    store_.begin_trace(run_id_, nlohmann::json(gland_names).dump());
  }
  void rows(std::span<const sim::TraceRow> rows) override {
    batch_.clear();
    for (const auto& row : rows) batch_.push_back(trace_row_data(row, glands_));
    store_.write_traces(run_id_, batch_, batch_.size());
  }

 private:
  store::Store& store_;
  std::int64_t run_id_;
  std::size_t glands_ = 0;
  std::vector<store::TraceRowData> batch_;
};

RunExecutor simulation_executor(ObserverFactory observers) {
  return [observers = std::move(observers), experiments = std::make_shared<StoredExperiments>()](
             const store::ClaimedRun& claimed, RunControl& control) {
    const auto config = run_config(claimed, experiments.get());
    RecordingObserver observer(control, observers ? observers(claimed.run) : nullptr);
    std::optional<StoreTraceSink> trace;
    if (control.trace_store) trace.emplace(*control.trace_store, claimed.run.id);
    try {
      const auto result = sim::run(config, &observer, &control.cancel, trace ? &*trace : nullptr);
      return executed_run(result, observer.world_json());
    } catch (const ValidationError& e) {
      ExecutedRun failed;
      failed.status = ExecutedRun::Status::failed;
      failed.error = e.what();
      return failed;
    }
  };
}

}  // namespace endoswarm::service

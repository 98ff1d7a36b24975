// The run loop: each 10 Hz tick senses, runs every controller, acts, steps the
// physics, then records events, checkpoints, trace rows, metrics and frames.
#include "endoswarm/sim/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <thread>

#include "endoswarm/controller/fsm.hpp"
#include "endoswarm/controller/params.hpp"
#include "endoswarm/sim/seeds.hpp"
#include "endoswarm/sim/world.hpp"
#include "metrics.hpp"
#include "scenario_model.hpp"

namespace endoswarm::sim {
namespace {

using Clock = std::chrono::steady_clock;

long long ticks_for(double t_s, double tick_s) {
  return static_cast<long long>(std::ceil(t_s / tick_s - 1e-9));
}

using Controllers = std::vector<std::unique_ptr<controller::RobotController>>;

// Fills a run's one Frame (frame.hpp) in place: the first call sizes its robots
// and names its glands, later ones overwrite numbers, flags and behaviours, and
// the free rubbish reuses its capacity. Nothing is rounded here: the wire
// format is the service's (server/service/frames.cpp).
void fill_frame(Frame& frame, const World& world, const Controllers& controllers,
                const std::vector<std::string>& glands) {
  if (frame.robots.size() != static_cast<std::size_t>(world.robot_count())) {
    frame.robots.resize(static_cast<std::size_t>(world.robot_count()));
    frame.glands = glands;
  }
  for (std::size_t i = 0; i < frame.robots.size(); ++i) {
    const auto& r = world.robot(static_cast<int>(i));
    const auto& s = controllers[i]->snapshot();
    auto& robot = frame.robots[i];
    robot.x_m = r.x_m;
    robot.y_m = r.y_m;
    robot.theta_rad = r.theta_rad;
    robot.battery = r.battery_fraction;
    robot.carrying = r.carrying;
    robot.beacon = r.beacon_on;
    robot.docked = r.docked;
    robot.crashed = r.crashed || r.battery_empty;
    robot.behaviour = s.active_fap;
    robot.concentration = s.concentration;
  }
  frame.t_s = world.time_s();
  frame.collected = world.collected();
  world.free_rubbish(frame.rubbish);
}

TraceRow trace_row(const World& world, int i, const controller::Snapshot& s) {
  const auto& r = world.robot(i);
  TraceRow row;
  row.t_s = world.time_s();
  row.robot = i;
  row.x_m = r.x_m;
  row.y_m = r.y_m;
  row.theta_rad = r.theta_rad;
  row.speed_mps = r.speed_mps;
  row.battery = r.battery_fraction;
  row.carrying = r.carrying;
  row.beacon = r.beacon_on;
  row.crashed = r.crashed || r.stalled_until_s > row.t_s;
  row.behaviour = s.active_fap;
  row.activation = s.activation;
  row.concentration = s.concentration;
  return row;
}

Checkpoint checkpoint(const World& world, double t_s) {
  Checkpoint c;
  c.t_s = t_s;
  c.collected = world.collected();
  for (int i = 0; i < world.robot_count(); ++i) c.per_robot.push_back(world.robot(i).collected);
  return c;
}

}  // namespace

std::string_view event_kind_name(EventKind kind) noexcept {
  switch (kind) {
    case EventKind::pickup:
      return "pickup";
    case EventKind::drop:
      return "drop";
    case EventKind::dock:
      return "dock";
    case EventKind::undock:
      return "undock";
    case EventKind::crash:
      return "crash";
    case EventKind::battery_empty:
      return "battery_empty";
  }
  return "unknown";
}

std::string_view controller_kind_name(ControllerKind kind) noexcept {
  return kind == ControllerKind::fsm ? "fsm" : "neural_endocrine";
}

bool parse_controller_kind(std::string_view name, ControllerKind& out) noexcept {
  for (const auto k : {ControllerKind::neural_endocrine, ControllerKind::fsm})
    if (name == controller_kind_name(k)) {
      out = k;
      return true;
    }
  return false;
}

std::vector<Problem> validate(const RunConfig& c) {
  std::vector<Problem> problems;
  if (!c.scenario) problems.push_back({"/scenario", "is required"});
  if (c.robots < 1 || c.robots > 1000)
    problems.push_back(
        {"/robots", "must be from 1 to 1000 (got " + std::to_string(c.robots) + ")"});
  else if (c.scenario && c.robots > static_cast<int>(c.scenario->start_slots.size()))
    problems.push_back({"/robots", "scenario " + c.scenario->name + " has start places for " +
                                       std::to_string(c.scenario->start_slots.size()) +
                                       " robots (got " + std::to_string(c.robots) + ")"});
  const bool duration_ok = std::isfinite(c.duration_s) && c.duration_s > 0 && c.duration_s <= 86400;
  if (!duration_ok)
    problems.push_back({"/duration_s", "must be greater than 0 and at most 86400 s"});
  for (std::size_t i = 0; i < c.checkpoints_s.size(); ++i) {
    const double t = c.checkpoints_s[i];
    if (!std::isfinite(t) || t <= 0 || (duration_ok && t > c.duration_s))
      problems.push_back({"/checkpoints_s/" + std::to_string(i),
                          "must be greater than 0 and at most the duration"});
  }
  if (!std::isfinite(c.trace_interval_s) || c.trace_interval_s < 0)
    problems.push_back(
        {"/trace_interval_s", "must be 0 (no trace) or a positive number of seconds"});
  if (!std::isfinite(c.speed) || c.speed < 0)
    problems.push_back({"/speed", "must be 0 (as fast as possible) or positive"});
  return problems;
}

nlohmann::json RunResult::metrics() const {
  return metrics_document ? *metrics_document : nlohmann::json::object();
}

RunResult run(const RunConfig& config, RunObserver* observer, const std::atomic<bool>* cancel,
              TraceSink* trace_sink) {
  if (auto problems = validate(config); !problems.empty())
    throw ValidationError("run", std::move(problems));
  const auto wall_start = Clock::now();
  const Scenario& sc = *config.scenario;
  const auto params = config.params ? config.params : controller::default_params();
  World world(config.scenario, config.robots, config.seed);
  const controller::BodyLimits limits{sc.robot.max_wheel_speed_mps, sc.robot.wheel_base_m,
                                      sc.timing.tick_s};
  Controllers controllers;
  for (int i = 0; i < config.robots; ++i) {
    const auto seed = mix_seed(mix_seed(config.seed) + 1 + static_cast<std::uint64_t>(i));
    if (config.controller == ControllerKind::fsm)
      controllers.push_back(std::make_unique<controller::FsmController>(params, limits, seed));
    else
      controllers.push_back(std::make_unique<controller::Controller>(params, limits, seed));
  }

  RunResult result;
  result.scenario = sc.name;
  result.robots = config.robots;
  result.seed = config.seed;
  result.duration_s = config.duration_s;
  // The FSM baseline has no glands: its traces and frames carry no hormones.
  if (config.controller == ControllerKind::neural_endocrine)
    result.gland_names = controller::gland_names(*params);

  const double tick_s = sc.timing.tick_s;
  const long long total_ticks = ticks_for(config.duration_s, tick_s);
  std::vector<std::pair<long long, double>> checkpoints;
  for (const double t : config.checkpoints_s) checkpoints.push_back({ticks_for(t, tick_s), t});
  std::sort(checkpoints.begin(), checkpoints.end());
  std::size_t next_checkpoint = 0;
  const long long trace_every = config.trace_interval_s > 0
                                    ? std::max(1LL, std::llround(config.trace_interval_s / tick_s))
                                    : 0;

  std::vector<const controller::Snapshot*> snapshots;
  for (const auto& c : controllers) snapshots.push_back(&c->snapshot());
  // Without a sink the rows collect in result.trace; with one they wait in
  // `pending` for at most one batch (plus the sample that filled it).
  std::vector<TraceRow> pending_trace;
  std::vector<TraceRow>& trace_rows = trace_sink ? pending_trace : result.trace;
  const std::size_t batch_rows = trace_sink ? std::max<std::size_t>(1, trace_sink->batch_rows()) : 0;
  auto record_trace = [&] {
    for (int i = 0; i < config.robots; ++i)
      trace_rows.push_back(trace_row(world, i, controllers[i]->snapshot()));
    if (trace_sink && trace_rows.size() >= batch_rows) {
      trace_sink->rows(trace_rows);
      trace_rows.clear();
    }
  };
  if (trace_every > 0 && trace_sink) trace_sink->begin(result.gland_names);
  if (trace_every > 0) record_trace();

  MetricsRecorder metrics(world, config.duration_s, result.gland_names);
  std::vector<controller::Action> actions(config.robots);
  const double frame_interval_s = observer ? std::max(0.0, observer->frame_interval_s()) : 0.0;
  auto next_frame = wall_start;
  // The pacing in force, from when and from which tick it counts.
  double pace_speed = config.speed;
  auto pace_start = wall_start;
  long long pace_done = 0;
  Frame live_frame;
  const auto frame = [&]() -> const Frame& {
    fill_frame(live_frame, world, controllers, result.gland_names);
    return live_frame;
  };
  if (observer) {
    auto view = world.view();
    view.glands = result.gland_names;
    observer->on_world(view);
  }

  const std::function<const Frame&()> current_frame = frame;
  long long tick = 0;
  for (; tick < total_ticks; ++tick) {
    // A viewer's pause holds the run here; a step lets this one tick through.
    const Hold held = observer ? observer->hold(world.time_s(), current_frame, cancel) : Hold::none;
    if (cancel && cancel->load(std::memory_order_relaxed)) {
      result.cancelled = true;
      break;
    }
    for (int i = 0; i < config.robots; ++i) actions[i] = controllers[i]->tick(world.sense(i));
    const std::size_t first_event = result.events.size();
    world.step(actions, result.events);
    if (observer)
      for (std::size_t e = first_event; e < result.events.size(); ++e)
        observer->on_event(result.events[e]);
    metrics.on_tick(world, snapshots);
    const long long done = tick + 1;
    while (next_checkpoint < checkpoints.size() && checkpoints[next_checkpoint].first <= done)
      result.checkpoints.push_back(checkpoint(world, checkpoints[next_checkpoint++].second));
    if (trace_every > 0 && done % trace_every == 0) record_trace();
    if (observer) {
      const auto now = Clock::now();
      if (now >= next_frame || held == Hold::step) {
        if (observer->frames_wanted() || held == Hold::step) observer->on_frame(frame());
        observer->on_progress(static_cast<double>(done) / static_cast<double>(total_ticks));
        next_frame = now + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double>(frame_interval_s));
      }
    }
    // Pacing: simulated seconds per wall second, in short sleeps so cancel stays
    // prompt. A new speed (from the observer) counts from the tick it arrives at.
    if (const double wanted = observer ? observer->speed(config.speed) : config.speed;
        wanted != pace_speed || held != Hold::none) {
      pace_speed = wanted;
      pace_start = Clock::now();
      pace_done = done;
    }
    if (pace_speed > 0) {
      const auto due = pace_start + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(
                                            static_cast<double>(done - pace_done) * tick_s / pace_speed));
      while (Clock::now() < due && !(cancel && cancel->load(std::memory_order_relaxed)))
        std::this_thread::sleep_until(std::min(due, Clock::now() + std::chrono::milliseconds(50)));
    }
  }
  if (trace_sink && !trace_rows.empty()) {
    trace_sink->rows(trace_rows);
    trace_rows.clear();
  }
  result.simulated_s = static_cast<double>(tick) * tick_s;
  result.metrics_document =
      std::make_shared<const nlohmann::json>(metrics.finish(world, result.events));
  if (observer) {
    if (observer->frames_wanted())
      observer->on_frame(frame());
    observer->on_progress(result.cancelled ? static_cast<double>(tick) / total_ticks : 1.0);
  }
  result.wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  result.physics_wall_s = world.physics_wall_s();
  return result;
}

nlohmann::json result_json(const RunResult& r) {
  auto checkpoints = nlohmann::json::array();
  for (const auto& c : r.checkpoints)
    checkpoints.push_back({{"t_s", c.t_s}, {"collected", c.collected}, {"per_robot", c.per_robot}});
  return {{"scenario", r.scenario},
          {"robots", r.robots},
          {"seed", r.seed},
          {"duration_s", r.duration_s},
          {"simulated_s", r.simulated_s},
          {"cancelled", r.cancelled},
          {"glands", r.gland_names},
          {"checkpoints", checkpoints},
          {"metrics", r.metrics()},
          {"wall_s", r.wall_s},
          {"real_time_factor", r.wall_s > 0 ? r.simulated_s / r.wall_s : 0.0}};
}

}  // namespace endoswarm::sim

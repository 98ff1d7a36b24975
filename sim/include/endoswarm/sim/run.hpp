// A headless foraging run: the plain types the rest of endoswarm sees. No Box2D
// type appears here or in any other public sim header.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "endoswarm/controller/controller.hpp"
#include "endoswarm/core/problems.hpp"
#include "endoswarm/sim/frame.hpp"

namespace endoswarm::controller {
struct Params;
}

namespace endoswarm::sim {

struct Scenario;  // scenario.hpp

/// Which controller drives every robot of a run.
enum class ControllerKind : std::uint8_t {
  /// The paper's neural-endocrine controller (controller::Controller).
  neural_endocrine,
  /// The finite-state-machine baseline (controller::FsmController): same
  /// sensors, body and pattern parameters, no glands.
  fsm,
};
/// "neural_endocrine" or "fsm".
std::string_view controller_kind_name(ControllerKind kind) noexcept;
/// Parses a name of controller_kind_name; false for anything else.
bool parse_controller_kind(std::string_view name, ControllerKind& out) noexcept;

/// What to run. Defaults are valid once `scenario` is set.
struct RunConfig {
  std::shared_ptr<const Scenario> scenario;
  /// Number of robots, 1..1000.
  int robots = 1;
  /// Simulated duration, seconds, (0, 86400].
  double duration_s = 1200.0;
  std::uint64_t seed = 1;
  /// Times at which collected rubbish is recorded, seconds, each in (0, duration_s].
  std::vector<double> checkpoints_s;
  /// Trace sampling interval, seconds; 0 records no trace.
  double trace_interval_s = 0.0;
  /// 0 runs as fast as possible; otherwise simulated seconds per wall second.
  double speed = 0.0;
  /// Controller parameters; null means the built-in default.json. The FSM
  /// baseline reads its speeds, pattern reach and battery thresholds from them.
  std::shared_ptr<const controller::Params> params;
  ControllerKind controller = ControllerKind::neural_endocrine;
};

/// Every problem with a config at once (empty when valid).
std::vector<Problem> validate(const RunConfig& config);

enum class EventKind : std::uint8_t { pickup, drop, dock, undock, crash, battery_empty };
std::string_view event_kind_name(EventKind kind) noexcept;

struct Event {
  double t_s = 0.0;
  int robot = 0;
  EventKind kind = EventKind::pickup;
  /// For pickup, drop and dock: whether the attempt succeeded (true otherwise).
  bool success = true;
};

struct Checkpoint {
  double t_s = 0.0;
  /// Rubbish in the bin at t_s, in total and by the robot that dropped it.
  int collected = 0;
  std::vector<int> per_robot;
};

/// One robot at one trace sample.
struct TraceRow {
  double t_s = 0.0;
  int robot = 0;
  double x_m = 0.0, y_m = 0.0, theta_rad = 0.0;
  double speed_mps = 0.0;
  double battery = 0.0;
  bool carrying = false;
  /// The beacon was lit.
  bool beacon = false;
  /// Stopped by a crash: disabled for good (policy "disable") or stalled
  /// (policy "stall_and_recover"). An empty battery shows as battery 0 instead.
  bool crashed = false;
  controller::Fap behaviour = controller::Fap::none;
  std::array<double, controller::max_glands> activation{};
  std::array<double, controller::max_glands> concentration{};
};

/// Everything a run produced.
struct RunResult {
  std::string scenario;
  int robots = 0;
  std::uint64_t seed = 0;
  double duration_s = 0.0;
  /// Simulated seconds actually run (less than duration_s when cancelled).
  double simulated_s = 0.0;
  bool cancelled = false;
  std::vector<std::string> gland_names;
  std::vector<Checkpoint> checkpoints;
  std::vector<Event> events;
  /// The trace, when run() was given no TraceSink (empty otherwise: the sink
  /// had every row).
  std::vector<TraceRow> trace;
  /// Named metrics (collected, per_robot, crashes, recharges, distance_m, time in
  /// each behaviour, flocking and dispersion measures), as `endoswarm run` prints.
  nlohmann::json metrics() const;
  double wall_s = 0.0;
  /// Wall-clock seconds of wall_s spent in the bare Box2D substeps (the rest is
  /// sensing, controllers, actuators and recording).
  double physics_wall_s = 0.0;
  /// The metrics document metrics() returns (built by run()); null before a run.
  std::shared_ptr<const nlohmann::json> metrics_document;
};

/// Receives live frames and events of a run (the WebSocket hub implements it).
/// Called on the run's own thread; implementations must not block.
/// What RunObserver::hold answered: go on (none), go on after a pause ended
/// (resumed), or do exactly one tick and send its frame (step).
enum class Hold : std::uint8_t { none, resumed, step };

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  /// Wall-clock seconds between frames; a frame is built only when one is due.
  virtual double frame_interval_s() const { return 0.05; }
  /// Whether a frame should be built now (checked whenever one is due; a hub
  /// answers false while nobody watches, so unwatched runs build no frames).
  virtual bool frames_wanted() const { return true; }
  /// The world, once, before the first tick (geometry, rubbish, robot count, glands).
  virtual void on_world(const WorldView& world) = 0;
  /// The run now (time, collected, every robot, free rubbish), at full
  /// precision; valid only during the call (the run overwrites it for the next).
  virtual void on_frame(const Frame& frame) = 0;
  virtual void on_event(const Event& event) = 0;
  /// Fraction of the duration simulated, [0, 1].
  virtual void on_progress(double fraction) = 0;
  /// The pacing now, simulated seconds per wall second (0 = as fast as possible),
  /// asked after every tick; `configured` is RunConfig::speed. A live viewer may
  /// change a paced run's speed (docs/live.md, set_speed); the results never
  /// depend on it.
  virtual double speed(double configured) const { return configured; }
  /// Asked before every tick: while a live viewer holds the run paused
  /// (docs/live.md, pause/step) it returns only when the run may go on, or to
  /// let one tick through (step: that tick's frame is sent at once). `frame`
  /// builds the current frame (valid until the run goes on), `t_s` is the
  /// simulated time reached; `cancel` ends the wait too. The results never
  /// depend on it.
  virtual Hold hold(double t_s, const std::function<const Frame&()>& frame,
                    const std::atomic<bool>* cancel) {
    (void)t_s;
    (void)frame;
    (void)cancel;
    return Hold::none;
  }
};

/// Receives a run's trace while it runs, so that a traced run's memory does not
/// grow with its duration (the CLI's CSV writer and the service's store are
/// sinks). Called on the run's own thread, in time order.
class TraceSink {
 public:
  virtual ~TraceSink() = default;
  /// Rows are handed over once at least this many are pending (whole samples
  /// only: a batch never splits the robots of one t_s), and at the end.
  virtual std::size_t batch_rows() const { return 4096; }
  /// Once, before the first rows: the glands whose activation and
  /// concentration the rows carry (empty for the FSM baseline).
  virtual void begin(std::span<const std::string> gland_names) = 0;
  /// The next rows, (t_s, robot) ascending; valid only during the call.
  virtual void rows(std::span<const TraceRow> rows) = 0;
};

/// Runs one experiment run to completion or until `cancel` becomes true
/// (checked between ticks). Throws ValidationError for an invalid config.
/// With a `trace` sink, trace rows go to it in batches and RunResult::trace
/// stays empty; without one they are collected in RunResult::trace. The rows
/// are the same either way. An exception thrown by the sink ends the run and
/// propagates.
RunResult run(const RunConfig& config, RunObserver* observer = nullptr,
              const std::atomic<bool>* cancel = nullptr, TraceSink* trace = nullptr);

/// The JSON object `endoswarm run` prints (scenario, robots, seed, duration_s,
/// checkpoints, metrics, wall_s, real_time_factor).
nlohmann::json result_json(const RunResult& result);

}  // namespace endoswarm::sim

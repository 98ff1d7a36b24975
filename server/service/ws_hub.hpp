// The live hub: per-run channels that carry a run's world, frames, events and
// status from the worker that simulates it to every WebSocket session watching it,
// plus experiment-progress and lifecycle channels. Workers never block here: an
// observer call serialises its message once, swaps a pointer under a short lock and
// posts to each session's strand. A slow session keeps only the newest frame.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "endoswarm/sim/run.hpp"

namespace endoswarm::service {

/// A serialised server message, shared by every session that sends it.
using SharedMessage = std::shared_ptr<const std::string>;

/// What a session must offer the hub. deliver_* may be called from any thread
/// (a worker's) and must return at once.
class LiveSubscriber {
 public:
  virtual ~LiveSubscriber() = default;
  /// A frame of a run replaces that run's frame not yet sent (only the newest is kept).
  virtual void deliver_frame(std::int64_t run_id, SharedMessage message) = 0;
  /// World, event and status messages are queued in order, with a small cap.
  virtual void deliver_message(SharedMessage message) = 0;
  /// A run's last message: sent after that run's pending frame, then nothing more.
  virtual void deliver_final(std::int64_t run_id, SharedMessage message) = 0;
};

/// Hub settings.
struct LiveHubOptions {
  /// Minimum wall time between two frames of one run (20 per second).
  double frame_interval_s = 0.05;
  /// Minimum wall time between two progress status messages of one run.
  double progress_interval_s = 0.25;
  /// Finished runs whose final state is kept in memory for late subscribers.
  std::size_t finished_runs_kept = 256;
  /// Distinct subscriptions (runs, experiments, the lifecycle channel) one
  /// connection may hold; a repeated subscription counts once and is ignored.
  std::size_t max_subscriptions_per_connection = 256;
  /// The speeds a viewer may set for a paced run (set_speed), simulated s per wall s.
  double min_live_speed = 0.1;
  double max_live_speed = 64.0;
  /// Longest a viewer's pause holds a run's worker: past it the run resumes by
  /// itself ({"type":"resumed","reason":"time limit"}), so a forgotten tab cannot
  /// keep a worker forever. A run nobody watches any more resumes at once.
  double max_pause_s = 600.0;
  /// Steps a viewer may queue ahead of the paused run (each lets one tick through).
  int max_pending_steps = 100;
  /// The run's current JSON (as GET /api/runs/{id}: with "status"), or nullopt when
  /// there is no such run. Called on a network thread or a worker's (a run's final
  /// state), never under a hub lock.
  std::function<std::optional<nlohmann::json>(std::int64_t run_id)> find_run;
  /// The experiment's current JSON (as GET /api/experiments/{id}), or nullopt.
  std::function<std::optional<nlohmann::json>(std::int64_t experiment_id)> find_experiment;
};

/// Per-run channel state, shared between the hub, observers and sessions.
struct RunChannel;

class LiveHub {
 public:
  explicit LiveHub(LiveHubOptions options = {});
  ~LiveHub();
  LiveHub(const LiveHub&) = delete;
  LiveHub& operator=(const LiveHub&) = delete;

  /// Sets the look-ups of LiveHubOptions (before any session subscribes).
  void set_lookups(std::function<std::optional<nlohmann::json>(std::int64_t)> find_run,
                   std::function<std::optional<nlohmann::json>(std::int64_t)> find_experiment);

  /// The run's current JSON from the run look-up; nullopt without one, or when
  /// there is no such run. Throws what the look-up throws.
  std::optional<nlohmann::json> find_run(std::int64_t run_id) const;
  /// The experiment's current JSON from the experiment look-up, likewise.
  std::optional<nlohmann::json> find_experiment(std::int64_t experiment_id) const;

  // ---- Worker side ----

  /// Announces that a run starts (publishes a lifecycle/status message) and returns
  /// the observer to pass to sim::run. The observer builds frames only while at
  /// least one session watches the run.
  std::unique_ptr<sim::RunObserver> run_started(std::int64_t run_id, std::int64_t experiment_id);
  /// Announces that a run ended; `final_state` is the run's JSON as stored (with
  /// "status"); call after its results are committed.
  void run_finished(std::int64_t run_id, std::int64_t experiment_id, nlohmann::json final_state);
  /// Announces an experiment's new status or progress (its JSON as the API gives it).
  void experiment_changed(std::int64_t experiment_id, const nlohmann::json& experiment);

  /// Whether any session watches the run now.
  bool run_watched(std::int64_t run_id) const;

  // ---- Session side ----

  /// Subscribes to a run: the world and newest frame at once if it is running,
  /// a "queued" status (then everything once it starts) if queued, or its final
  /// state if finished. Returns an error message for an unknown run.
  std::optional<std::string> subscribe_run(std::int64_t run_id,
                                           const std::shared_ptr<LiveSubscriber>& subscriber);
  /// Subscribes to an experiment's status and progress (its current state first).
  std::optional<std::string> subscribe_experiment(
      std::int64_t experiment_id, const std::shared_ptr<LiveSubscriber>& subscriber);
  /// Subscribes to every run's and experiment's lifecycle changes; nullopt, or
  /// why not (too many subscriptions on the connection).
  std::optional<std::string> subscribe_lifecycle(const std::shared_ptr<LiveSubscriber>& subscriber);
  /// Sets a running, paced run's speed for the rest of the run (simulated s per
  /// wall s, within LiveHubOptions' min/max_live_speed) for a subscriber watching
  /// it, and tells every viewer of the run ({"type":"speed","run":ID,"speed":S}).
  /// Returns why not: out of range, not subscribed, not running, or not paced.
  std::optional<std::string> set_speed(std::int64_t run_id, double speed,
                                       const LiveSubscriber* subscriber);
  /// Pauses a running run for a subscriber watching it: its worker waits before
  /// the next tick and tells every viewer {"type":"paused","run":ID,"t_s":T,
  /// "max_pause_s":S} with a frame of that moment. Returns why not.
  std::optional<std::string> pause(std::int64_t run_id, const LiveSubscriber* subscriber);
  /// Ends a pause ({"type":"resumed","run":ID,"reason":"viewer"} to every viewer).
  std::optional<std::string> resume(std::int64_t run_id, const LiveSubscriber* subscriber);
  /// Lets a paused run do exactly one tick; its frame is sent at once. Returns
  /// why not (not paused, too many steps queued).
  std::optional<std::string> step(std::int64_t run_id, const LiveSubscriber* subscriber);
  /// Removes every subscription of a subscriber (a closed session).
  void unsubscribe_all(const LiveSubscriber* subscriber);

  /// Sessions currently subscribed to anything (for tests and health).
  std::size_t subscriber_count() const;

 private:
  std::shared_ptr<RunChannel> channel_locked(std::int64_t run_id);
  void publish_lifecycle(const SharedMessage& message);
  void publish_experiment(std::int64_t experiment_id, const SharedMessage& message);
  // What a subscription is to: (kind, id); kind 'r' run, 'e' experiment, 'l' lifecycle.
  using Target = std::pair<char, std::int64_t>;
  enum class Admission { new_target, repeated, over_limit };
  // Records `target` for `subscriber` (under mutex_).
  Admission admit_locked(const LiveSubscriber* subscriber, Target target);
  std::string over_limit_problem() const;
  // The running channel `subscriber` watches, or why there is none (for pause,
  // resume, step and set_speed: `what` names the action in the problem).
  std::shared_ptr<RunChannel> watched_channel(std::int64_t run_id, const LiveSubscriber* subscriber,
                                              const char* what, std::string& problem);

  LiveHubOptions options_;
  mutable std::mutex mutex_;
  std::map<std::int64_t, std::shared_ptr<RunChannel>> runs_;
  std::map<std::int64_t, std::vector<std::weak_ptr<LiveSubscriber>>> experiments_;
  std::vector<std::weak_ptr<LiveSubscriber>> lifecycle_;
  // Each connection's subscriptions, so that a repeated one is ignored and
  // their number is bounded: nothing one client sends grows the hub's lists.
  std::map<const LiveSubscriber*, std::set<Target>> subscriptions_;
  // Final status messages of recently finished runs, oldest first.
  std::map<std::int64_t, SharedMessage> finished_;
  std::deque<std::int64_t> finished_order_;
};

/// Builds the JSON text of a message: `{"type": type, <fields of body>}`.
SharedMessage make_message(std::string_view type, const nlohmann::json& body);

}  // namespace endoswarm::service

// The live hub: channels, the run observer that feeds them, and subscriptions.
#include "service/ws_hub.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <limits>
#include <utility>

#include "service/frames.hpp"
#include "store/run_status.hpp"

namespace endoswarm::service {

namespace {

using Clock = std::chrono::steady_clock;

// Delivers to every live subscriber and forgets the ones that are gone.
template <typename Deliver>
void deliver_to_all(std::vector<std::weak_ptr<LiveSubscriber>>& subscribers, Deliver deliver) {
  auto gone = std::remove_if(subscribers.begin(), subscribers.end(),
                             [&](const std::weak_ptr<LiveSubscriber>& weak) {
                               auto subscriber = weak.lock();
                               if (!subscriber) return true;
                               deliver(*subscriber);
                               return false;
                             });
  subscribers.erase(gone, subscribers.end());
}

void erase_subscriber(std::vector<std::weak_ptr<LiveSubscriber>>& subscribers,
                      const LiveSubscriber* subscriber) {
  std::erase_if(subscribers, [&](const std::weak_ptr<LiveSubscriber>& weak) {
    auto locked = weak.lock();
    return !locked || locked.get() == subscriber;
  });
}

// `{"type":"<type>","run":<id>,` followed by the members of an object's text.
SharedMessage splice_message(std::string_view type, std::int64_t run_id,
                             const std::string& object_text) {
  std::string text;
  text.reserve(object_text.size() + 48);
  text.append(R"({"type":")").append(type).append(R"(","run":)").append(std::to_string(run_id));
  if (object_text.size() > 2) {
    text.push_back(',');
    text.append(object_text, 1, std::string::npos);
  } else {
    text.push_back('}');
  }
  return std::make_shared<const std::string>(std::move(text));
}

}  // namespace

struct RunChannel {
  std::int64_t run_id = 0;
  std::int64_t experiment_id = 0;
  std::mutex mutex;
  std::vector<std::weak_ptr<LiveSubscriber>> subscribers;
  std::atomic<int> watchers{0};
  bool started = false;
  SharedMessage world;
  SharedMessage latest_frame;
  // A viewer's speed for the run (set_speed; 0 while none was set) and the speed
  // it was submitted with (-1 until the run's first tick asks).
  std::atomic<double> speed_set{0.0};
  std::atomic<double> configured_speed{-1.0};
  Clock::time_point last_frame{};
  Clock::time_point last_progress{};
  // A viewer's pause (under `mutex`): the worker waits on `pause_changed` before
  // each tick while `paused`, and lets one tick through per pending step.
  std::atomic<bool> paused{false};
  int pending_steps = 0;
  Clock::time_point paused_at{};
  std::condition_variable pause_changed;
};

SharedMessage make_message(std::string_view type, const nlohmann::json& body) {
  nlohmann::json message = body.is_object() ? body : nlohmann::json::object();
  message["type"] = type;
  return std::make_shared<const std::string>(
      message.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

namespace {

// Feeds one run's channel; called on the worker's thread.
class ChannelObserver final : public sim::RunObserver {
 public:
  ChannelObserver(std::shared_ptr<RunChannel> channel, const LiveHubOptions& options)
      : channel_(std::move(channel)),
        frame_interval_(std::chrono::duration_cast<Clock::duration>(
            std::chrono::duration<double>(options.frame_interval_s))),
        progress_interval_(std::chrono::duration_cast<Clock::duration>(
            std::chrono::duration<double>(options.progress_interval_s))),
        frame_interval_s_(options.frame_interval_s),
        max_pause_(std::chrono::duration_cast<Clock::duration>(
            std::chrono::duration<double>(options.max_pause_s))),
        max_pause_s_(options.max_pause_s) {}

  sim::Hold hold(double t_s, const std::function<const sim::Frame&()>& frame,
                 const std::atomic<bool>* cancel) override {
    if (!channel_->paused.load(std::memory_order_relaxed)) return sim::Hold::none;
    const auto cancelled = [&] { return cancel && cancel->load(std::memory_order_relaxed); };
    std::unique_lock lock(channel_->mutex);
    if (!channel_->paused.load() || channel_->subscribers.empty()) return sim::Hold::none;
    if (!held_) {
      // Held from this tick on: every viewer learns where, and sees that frame.
      held_ = true;
      auto message = make_message(
          "paused", {{"run", channel_->run_id}, {"t_s", t_s}, {"max_pause_s", max_pause_s_}});
      auto state = splice_message("frame", channel_->run_id, frame_json_.update(frame()).dump());
      channel_->latest_frame = state;
      deliver_to_all(channel_->subscribers, [&](LiveSubscriber& subscriber) {
        subscriber.deliver_message(message);
        subscriber.deliver_frame(channel_->run_id, state);
      });
    }
    while (channel_->paused.load() && channel_->pending_steps == 0 && !cancelled()) {
      if (Clock::now() - channel_->paused_at >= max_pause_) {
        channel_->paused.store(false);
        auto message = make_message(
            "resumed",
            {{"run", channel_->run_id}, {"reason", "time limit"}, {"max_pause_s", max_pause_s_}});
        deliver_to_all(channel_->subscribers,
                       [&](LiveSubscriber& subscriber) { subscriber.deliver_message(message); });
        break;
      }
      // Short waits: a cancel (which sets no condition) stays prompt.
      channel_->pause_changed.wait_for(lock, std::chrono::milliseconds(50));
    }
    if (channel_->paused.load() && channel_->pending_steps > 0 && !cancelled()) {
      --channel_->pending_steps;
      stepping_ = true;
      return sim::Hold::step;
    }
    held_ = false;
    return sim::Hold::resumed;
  }

  double frame_interval_s() const override { return frame_interval_s_; }
  // A run submitted unpaced (0) stays so; a paced one follows its viewers' set_speed.
  double speed(double configured) const override {
    channel_->configured_speed.store(configured, std::memory_order_relaxed);
    const double set = channel_->speed_set.load(std::memory_order_relaxed);
    return configured > 0 && set > 0 ? set : configured;
  }
  // Frames are built only while someone watches.
  bool frames_wanted() const override {
    return channel_->watchers.load(std::memory_order_relaxed) > 0;
  }

  void on_world(const sim::WorldView& world) override {
    auto message = splice_message("world", channel_->run_id, to_json(world).dump());
    std::lock_guard lock(channel_->mutex);
    channel_->world = message;
    deliver_to_all(channel_->subscribers,
                   [&](LiveSubscriber& subscriber) { subscriber.deliver_message(message); });
  }

  void on_frame(const sim::Frame& frame) override {
    const auto now = Clock::now();
    {
      std::lock_guard lock(channel_->mutex);
      // A step's frame goes at once, whatever the frame interval.
      const bool step = std::exchange(stepping_, false);
      if (channel_->subscribers.empty() || (!step && now - channel_->last_frame < frame_interval_))
        return;
      channel_->last_frame = now;
    }
    // Serialise outside the lock: the only costly step, done once for every viewer.
    auto message = splice_message("frame", channel_->run_id, frame_json_.update(frame).dump());
    std::lock_guard lock(channel_->mutex);
    channel_->latest_frame = message;
    deliver_to_all(channel_->subscribers, [&](LiveSubscriber& subscriber) {
      subscriber.deliver_frame(channel_->run_id, message);
    });
  }

  void on_event(const sim::Event& event) override {
    if (channel_->watchers.load(std::memory_order_relaxed) == 0) return;
    nlohmann::json body = {{"run", channel_->run_id},
                           {"t_s", event.t_s},
                           {"robot", event.robot},
                           {"kind", sim::event_kind_name(event.kind)},
                           {"success", event.success}};
    auto message = make_message("event", body);
    std::lock_guard lock(channel_->mutex);
    deliver_to_all(channel_->subscribers,
                   [&](LiveSubscriber& subscriber) { subscriber.deliver_message(message); });
  }

  void on_progress(double fraction) override {
    const auto now = Clock::now();
    if (channel_->watchers.load(std::memory_order_relaxed) == 0) return;
    {
      std::lock_guard lock(channel_->mutex);
      if (now - channel_->last_progress < progress_interval_) return;
      channel_->last_progress = now;
    }
    nlohmann::json body = {{"run", channel_->run_id},
                           {"experiment", channel_->experiment_id},
                           {"status", to_string(store::RunStatus::running)},
                           {"progress", fraction},
                           {"finished", false}};
    auto message = make_message("status", body);
    std::lock_guard lock(channel_->mutex);
    deliver_to_all(channel_->subscribers,
                   [&](LiveSubscriber& subscriber) { subscriber.deliver_message(message); });
  }

 private:
  std::shared_ptr<RunChannel> channel_;
  Clock::duration frame_interval_;
  Clock::duration progress_interval_;
  double frame_interval_s_;
  Clock::duration max_pause_;
  double max_pause_s_;
  // Worker-thread state: the viewers were told the run is held; the next frame is a step's.
  bool held_ = false;
  bool stepping_ = false;
  // The run's frame document, rewritten in place for each frame sent.
  FrameJson frame_json_;
};

bool is_finished_status(const nlohmann::json& state) {
  if (!state.is_object() || !state.contains("status") || !state["status"].is_string()) {
    return false;
  }
  const auto status = store::parse_run_status(state["status"].get<std::string>());
  return status && store::is_terminal(*status);
}

SharedMessage final_run_message(std::int64_t run_id, std::int64_t experiment_id,
                                const nlohmann::json& state) {
  nlohmann::json body = {{"run", run_id},
                         {"experiment", experiment_id},
                         {"status", state.value("status", to_string(store::RunStatus::succeeded))},
                         {"progress", 1.0},
                         {"finished", true},
                         {"result", state}};
  return make_message("status", body);
}

}  // namespace

LiveHub::LiveHub(LiveHubOptions options) : options_(std::move(options)) {}
LiveHub::~LiveHub() = default;

void LiveHub::set_lookups(
    std::function<std::optional<nlohmann::json>(std::int64_t)> find_run,
    std::function<std::optional<nlohmann::json>(std::int64_t)> find_experiment) {
  options_.find_run = std::move(find_run);
  options_.find_experiment = std::move(find_experiment);
}

std::optional<nlohmann::json> LiveHub::find_run(std::int64_t run_id) const {
  if (!options_.find_run) return std::nullopt;
  return options_.find_run(run_id);
}

std::optional<nlohmann::json> LiveHub::find_experiment(std::int64_t experiment_id) const {
  if (!options_.find_experiment) return std::nullopt;
  return options_.find_experiment(experiment_id);
}

std::shared_ptr<RunChannel> LiveHub::channel_locked(std::int64_t run_id) {
  auto& channel = runs_[run_id];
  if (!channel) {
    channel = std::make_shared<RunChannel>();
    channel->run_id = run_id;
  }
  return channel;
}

std::unique_ptr<sim::RunObserver> LiveHub::run_started(std::int64_t run_id,
                                                       std::int64_t experiment_id) {
  std::shared_ptr<RunChannel> channel;
  {
    std::lock_guard lock(mutex_);
    channel = channel_locked(run_id);
    finished_.erase(run_id);
  }
  nlohmann::json body = {{"run", run_id},
                         {"experiment", experiment_id},
                         {"status", to_string(store::RunStatus::running)},
                         {"progress", 0.0},
                         {"finished", false}};
  auto status = make_message("status", body);
  {
    std::lock_guard lock(channel->mutex);
    channel->experiment_id = experiment_id;
    channel->started = true;
    deliver_to_all(channel->subscribers,
                   [&](LiveSubscriber& subscriber) { subscriber.deliver_message(status); });
  }
  publish_experiment(experiment_id, status);
  body["lifecycle"] = true;
  publish_lifecycle(make_message("status", body));
  return std::make_unique<ChannelObserver>(channel, options_);
}

void LiveHub::run_finished(std::int64_t run_id, std::int64_t experiment_id,
                           nlohmann::json final_state) {
  auto message = final_run_message(run_id, experiment_id, final_state);
  std::shared_ptr<RunChannel> channel;
  {
    std::lock_guard lock(mutex_);
    if (auto found = runs_.find(run_id); found != runs_.end()) {
      channel = found->second;
      runs_.erase(found);
    }
    finished_[run_id] = message;
    finished_order_.push_back(run_id);
    while (finished_order_.size() > options_.finished_runs_kept) {
      finished_.erase(finished_order_.front());
      finished_order_.pop_front();
    }
  }
  if (channel) {
    std::lock_guard lock(channel->mutex);
    deliver_to_all(channel->subscribers,
                   [&](LiveSubscriber& subscriber) { subscriber.deliver_final(run_id, message); });
    channel->subscribers.clear();
    channel->watchers.store(0);
  }
  nlohmann::json body = {
      {"run", run_id},
      {"experiment", experiment_id},
      {"status", final_state.value("status", to_string(store::RunStatus::succeeded))},
      {"finished", true}};
  // Experiment subscribers see its runs start and end too (messages with "run").
  publish_experiment(experiment_id, make_message("status", body));
  body["lifecycle"] = true;
  publish_lifecycle(make_message("status", body));
}

void LiveHub::experiment_changed(std::int64_t experiment_id, const nlohmann::json& experiment) {
  nlohmann::json body = {{"experiment", experiment_id},
                         {"status", experiment.value("status", "")},
                         {"finished", is_finished_status(experiment)}};
  if (experiment.contains("progress")) body["progress"] = experiment["progress"];
  publish_experiment(experiment_id, make_message("status", body));
  body["lifecycle"] = true;
  publish_lifecycle(make_message("status", body));
}

bool LiveHub::run_watched(std::int64_t run_id) const {
  std::lock_guard lock(mutex_);
  auto found = runs_.find(run_id);
  return found != runs_.end() && found->second->watchers.load() > 0;
}

LiveHub::Admission LiveHub::admit_locked(const LiveSubscriber* subscriber, Target target) {
  auto& targets = subscriptions_[subscriber];
  if (targets.count(target) != 0) return Admission::repeated;
  if (targets.size() >= options_.max_subscriptions_per_connection) return Admission::over_limit;
  targets.insert(target);
  return Admission::new_target;
}

std::string LiveHub::over_limit_problem() const {
  return "at most " + std::to_string(options_.max_subscriptions_per_connection) +
         " subscriptions per connection (unsubscribe first)";
}

std::optional<std::string> LiveHub::subscribe_run(
    std::int64_t run_id, const std::shared_ptr<LiveSubscriber>& subscriber) {
  // The stored state first, outside every hub lock (it may read the database).
  std::optional<nlohmann::json> stored;
  if (options_.find_run) {
    stored = options_.find_run(run_id);
  }
  std::shared_ptr<RunChannel> channel;
  SharedMessage finished_message;
  {
    std::lock_guard lock(mutex_);
    if (auto found = runs_.find(run_id); found != runs_.end()) {
      channel = found->second;
    } else if (auto done = finished_.find(run_id); done != finished_.end()) {
      finished_message = done->second;
    } else if (options_.find_run && !stored) {
      return "no run with id " + std::to_string(run_id);
    } else if (stored && is_finished_status(*stored)) {
      finished_message =
          final_run_message(run_id, stored->value("experiment_id", std::int64_t{0}), *stored);
    } else {
      // Queued (or about to start): wait in a channel the worker will find.
      channel = channel_locked(run_id);
    }
    // Only a channel is a subscription (a finished run's state is sent once).
    if (channel && admit_locked(subscriber.get(), {'r', run_id}) == Admission::over_limit)
      return over_limit_problem();
  }
  if (finished_message) {
    subscriber->deliver_message(finished_message);
    return std::nullopt;
  }
  std::lock_guard lock(channel->mutex);
  const bool already = std::any_of(
      channel->subscribers.begin(), channel->subscribers.end(),
      [&](const std::weak_ptr<LiveSubscriber>& weak) { return weak.lock() == subscriber; });
  if (!already) {
    channel->subscribers.push_back(subscriber);
    channel->watchers.fetch_add(1);
  }
  if (!channel->started) {
    const char* const queued = to_string(store::RunStatus::queued);
    nlohmann::json body = {
        {"run", run_id},
        {"status", stored ? stored->value("status", queued) : std::string(queued)},
        {"progress", 0.0},
        {"finished", false}};
    if (stored && stored->contains("experiment_id"))
      body["experiment"] = (*stored)["experiment_id"];
    subscriber->deliver_message(make_message("status", body));
  }
  if (channel->world) subscriber->deliver_message(channel->world);
  if (channel->latest_frame) subscriber->deliver_frame(run_id, channel->latest_frame);
  return std::nullopt;
}

std::optional<std::string> LiveHub::set_speed(std::int64_t run_id, double speed,
                                             const LiveSubscriber* subscriber) {
  if (!std::isfinite(speed) || speed < options_.min_live_speed || speed > options_.max_live_speed) {
    char range[96];
    std::snprintf(range, sizeof range, "/speed must be a number from %g to %g (simulated s per wall s)",
                  options_.min_live_speed, options_.max_live_speed);
    return std::string(range);
  }
  std::string problem;
  const auto channel = watched_channel(run_id, subscriber, "setting its speed", problem);
  if (!channel) return problem;
  std::lock_guard lock(channel->mutex);
  if (!channel->started) return "run " + std::to_string(run_id) + " has not started yet";
  if (channel->configured_speed.load(std::memory_order_relaxed) == 0.0)
    return "run " + std::to_string(run_id) +
           " runs as fast as possible (submitted with speed 0): only a paced run's speed can "
           "change";
  channel->speed_set.store(speed, std::memory_order_relaxed);
  auto message = make_message("speed", {{"run", run_id}, {"speed", speed}});
  deliver_to_all(channel->subscribers,
                 [&](LiveSubscriber& each) { each.deliver_message(message); });
  return std::nullopt;
}

std::shared_ptr<RunChannel> LiveHub::watched_channel(std::int64_t run_id,
                                                     const LiveSubscriber* subscriber,
                                                     const char* what, std::string& problem) {
  std::shared_ptr<RunChannel> channel;
  {
    std::lock_guard lock(mutex_);
    const auto subscribed = subscriptions_.find(subscriber);
    if (subscribed == subscriptions_.end() || !subscribed->second.count({'r', run_id})) {
      problem = "subscribe to run " + std::to_string(run_id) + " before " + what;
      return nullptr;
    }
    if (auto found = runs_.find(run_id); found != runs_.end()) channel = found->second;
  }
  if (!channel) problem = "run " + std::to_string(run_id) + " is not running";
  return channel;
}

std::optional<std::string> LiveHub::pause(std::int64_t run_id, const LiveSubscriber* subscriber) {
  std::string problem;
  const auto channel = watched_channel(run_id, subscriber, "pausing it", problem);
  if (!channel) return problem;
  std::lock_guard lock(channel->mutex);
  if (!channel->started) return "run " + std::to_string(run_id) + " has not started yet";
  if (!channel->paused.exchange(true)) {
    channel->paused_at = Clock::now();
    channel->pending_steps = 0;
  }
  // Already paused: the worker's "paused" message was sent, or is on its way.
  return std::nullopt;
}

std::optional<std::string> LiveHub::resume(std::int64_t run_id, const LiveSubscriber* subscriber) {
  std::string problem;
  const auto channel = watched_channel(run_id, subscriber, "resuming it", problem);
  if (!channel) return problem;
  std::lock_guard lock(channel->mutex);
  if (!channel->paused.exchange(false)) return "run " + std::to_string(run_id) + " is not paused";
  channel->pending_steps = 0;
  channel->pause_changed.notify_all();
  auto message = make_message("resumed", {{"run", run_id}, {"reason", "viewer"}});
  deliver_to_all(channel->subscribers,
                 [&](LiveSubscriber& each) { each.deliver_message(message); });
  return std::nullopt;
}

std::optional<std::string> LiveHub::step(std::int64_t run_id, const LiveSubscriber* subscriber) {
  std::string problem;
  const auto channel = watched_channel(run_id, subscriber, "stepping it", problem);
  if (!channel) return problem;
  std::lock_guard lock(channel->mutex);
  if (!channel->paused.load())
    return "run " + std::to_string(run_id) + " is not paused: pause it before stepping";
  if (channel->pending_steps >= options_.max_pending_steps)
    return "run " + std::to_string(run_id) + " has " + std::to_string(options_.max_pending_steps) +
           " steps queued already";
  ++channel->pending_steps;
  channel->paused_at = Clock::now();  // a viewer who steps is there: the limit counts from now
  channel->pause_changed.notify_all();
  return std::nullopt;
}

std::optional<std::string> LiveHub::subscribe_experiment(
    std::int64_t experiment_id, const std::shared_ptr<LiveSubscriber>& subscriber) {
  std::optional<nlohmann::json> stored;
  if (options_.find_experiment) {
    stored = options_.find_experiment(experiment_id);
    if (!stored) return "no experiment with id " + std::to_string(experiment_id);
  }
  {
    std::lock_guard lock(mutex_);
    switch (admit_locked(subscriber.get(), {'e', experiment_id})) {
      case Admission::over_limit:
        return over_limit_problem();
      case Admission::repeated:
        break;  // acknowledged; the current status is sent again below
      case Admission::new_target:
        experiments_[experiment_id].push_back(subscriber);
    }
  }
  if (stored) {
    nlohmann::json body = {{"experiment", experiment_id},
                           {"status", stored->value("status", "")},
                           {"finished", is_finished_status(*stored)}};
    if (stored->contains("progress")) body["progress"] = (*stored)["progress"];
    subscriber->deliver_message(make_message("status", body));
  }
  return std::nullopt;
}

std::optional<std::string> LiveHub::subscribe_lifecycle(
    const std::shared_ptr<LiveSubscriber>& subscriber) {
  std::lock_guard lock(mutex_);
  switch (admit_locked(subscriber.get(), {'l', 0})) {
    case Admission::over_limit:
      return over_limit_problem();
    case Admission::repeated:
      return std::nullopt;
    case Admission::new_target:
      lifecycle_.push_back(subscriber);
  }
  return std::nullopt;
}

void LiveHub::unsubscribe_all(const LiveSubscriber* subscriber) {
  std::vector<std::shared_ptr<RunChannel>> channels;
  {
    std::lock_guard lock(mutex_);
    subscriptions_.erase(subscriber);
    erase_subscriber(lifecycle_, subscriber);
    for (auto it = experiments_.begin(); it != experiments_.end();) {
      erase_subscriber(it->second, subscriber);
      it = it->second.empty() ? experiments_.erase(it) : std::next(it);
    }
    for (auto& [id, channel] : runs_) channels.push_back(channel);
  }
  for (auto& channel : channels) {
    std::lock_guard lock(channel->mutex);
    const auto before = channel->subscribers.size();
    erase_subscriber(channel->subscribers, subscriber);
    channel->watchers.store(static_cast<int>(channel->subscribers.size()));
    (void)before;
    // Nobody left to step or resume it: a paused run goes on at once.
    if (channel->subscribers.empty() && channel->paused.exchange(false)) {
      channel->pending_steps = 0;
      channel->pause_changed.notify_all();
    }
  }
  // Channels of runs not started that nobody waits for any more are dropped.
  std::lock_guard lock(mutex_);
  std::erase_if(runs_, [](const auto& entry) {
    std::lock_guard channel_lock(entry.second->mutex);
    return !entry.second->started && entry.second->subscribers.empty();
  });
}

std::size_t LiveHub::subscriber_count() const {
  std::lock_guard lock(mutex_);
  std::size_t count = lifecycle_.size();
  for (const auto& [id, subscribers] : experiments_) count += subscribers.size();
  for (const auto& [id, channel] : runs_) {
    std::lock_guard channel_lock(channel->mutex);
    count += channel->subscribers.size();
  }
  return count;
}

void LiveHub::publish_lifecycle(const SharedMessage& message) {
  std::lock_guard lock(mutex_);
  deliver_to_all(lifecycle_,
                 [&](LiveSubscriber& subscriber) { subscriber.deliver_message(message); });
}

void LiveHub::publish_experiment(std::int64_t experiment_id, const SharedMessage& message) {
  std::lock_guard lock(mutex_);
  auto found = experiments_.find(experiment_id);
  if (found == experiments_.end()) return;
  deliver_to_all(found->second,
                 [&](LiveSubscriber& subscriber) { subscriber.deliver_message(message); });
  if (found->second.empty()) experiments_.erase(found);
}

}  // namespace endoswarm::service

#include "service/worker_pool.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

namespace endoswarm::service {
namespace {

// Log lines stay one line: multi-line messages (validation errors) are joined.
std::string one_line(std::string text) {
  for (auto& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  return text;
}

}  // namespace

WorkerPool::WorkerPool(store::Store& store, int workers, RunExecutor executor,
                       RecoveryBackoff backoff)
    : store_(store), worker_count_(workers), executor_(std::move(executor)), backoff_(backoff) {}

WorkerPool::~WorkerPool() {
  stop(std::chrono::milliseconds(0));
}

void WorkerPool::start() {
  std::lock_guard lock(mutex_);
  if (!threads_.empty() || stopping_) return;
  recovery_stopping_ = false;
  for (int i = 0; i < worker_count_; ++i) threads_.emplace_back([this, i] { work(i); });
  recovery_thread_ = std::thread([this] { recover(); });
}

void WorkerPool::notify() {
  {
    std::lock_guard lock(mutex_);
    ++work_generation_;
  }
  wake_.notify_all();
}

void WorkerPool::cancel_runs(std::span<const std::int64_t> run_ids) {
  std::lock_guard lock(mutex_);
  for (const auto id : run_ids) {
    if (const auto found = running_.find(id); found != running_.end())
      found->second->cancel = true;
    else
      cancel_before_start_.insert(id);
  }
}

int WorkerPool::stop(std::chrono::milliseconds grace) {
  int requeued = 0;
  {
    std::unique_lock lock(mutex_);
    stopping_ = true;
    wake_.notify_all();
    if (!idle_.wait_for(lock, grace, [this] { return running_.empty(); })) {
      for (auto& [id, control] : running_) {
        control->requeue = true;
        control->cancel = true;
        ++requeued;
      }
    }
  }
  wake_.notify_all();
  for (auto& thread : threads_)
    if (thread.joinable()) thread.join();
  threads_.clear();
  {
    std::lock_guard lock(mutex_);
    recovery_stopping_ = true;
  }
  recovery_wake_.notify_all();
  if (recovery_thread_.joinable()) recovery_thread_.join();
  // One last try for each outcome still unrecorded: space may have come back
  // since its last retry. What is still refused stays `running` in the file,
  // and the next start counts it as a crash (nothing else can be written).
  std::vector<Unrecorded> left;
  {
    std::lock_guard lock(mutex_);
    left.swap(unrecorded_);
  }
  for (const auto& run : left) {
    try {
      write_fallback(run);
      spdlog::info("event=run_recorded_at_stop run={} experiment={} tries={}", run.run_id,
                   run.experiment_id, run.tries + 1);
    } catch (const std::exception& e) {
      count_store_failure();
      spdlog::error(
          "event=run_left_unrecorded run={} experiment={} tries={} error=\"{}\" note=\"still "
          "running in the database; the next start counts a crash and requeues it\"",
          run.run_id, run.experiment_id, run.tries + 1, one_line(e.what()));
    }
  }
  return requeued;
}

void WorkerPool::count_store_failure() {
  ++store_failures_;
  if (metrics_) metrics_->store_write_failed();
}

UnrecordedRuns WorkerPool::unrecorded() const {
  std::lock_guard lock(mutex_);
  UnrecordedRuns runs;
  runs.count = static_cast<int>(unrecorded_.size());
  if (!unrecorded_.empty()) runs.cause = unrecorded_.back().cause;
  return runs;
}

std::optional<double> WorkerPool::progress(std::int64_t run_id) const {
  std::lock_guard lock(mutex_);
  if (const auto found = running_.find(run_id); found != running_.end())
    return found->second->progress.load();
  return std::nullopt;
}

double WorkerPool::running_progress(std::int64_t experiment_id) const {
  std::lock_guard lock(mutex_);
  double sum = 0;
  for (const auto& [id, control] : running_)
    if (control->experiment_id == experiment_id) sum += control->progress.load();
  return sum;
}

void WorkerPool::work(int index) {
  while (true) {
    std::optional<store::ClaimedRun> claimed;
    // The notifications seen before looking at the queue: one that arrives after
    // is not lost, whichever worker it woke first. (A flag cleared by the first
    // worker to wake kept the others asleep until the 2 s poll: a new sweep ran
    // on one worker for its first two seconds.)
    std::uint64_t seen_generation = 0;
    {
      std::unique_lock lock(mutex_);
      if (stopping_) return;
      seen_generation = work_generation_;
    }
    try {
      claimed = store_.claim_next_run(store::unix_now());
    } catch (const std::exception& e) {
      count_store_failure();
      spdlog::error("event=claim_failed worker={} error=\"{}\"", index, one_line(e.what()));
    }
    if (!claimed) {
      // Nothing queued: sleep until notified (or poll again after a while).
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, std::chrono::seconds(2), [&] {
        return stopping_ || work_generation_ != seen_generation;
      });
      continue;
    }
    auto control = std::make_shared<RunControl>();
    control->experiment_id = claimed->run.experiment_id;
    control->trace_store = &store_;
    {
      std::lock_guard lock(mutex_);
      running_[claimed->run.id] = control;
      if (cancel_before_start_.erase(claimed->run.id)) control->cancel = true;
      if (stopping_) {
        control->cancel = true;
        control->requeue = true;
      }
    }
    ++busy_;
    spdlog::info("event=run_started run={} experiment={} robots={} seed={} worker={} attempt={}",
                 claimed->run.id, claimed->run.experiment_id, claimed->run.robots,
                 claimed->run.seed, index, claimed->run.attempts);
    ExecutedRun executed;
    try {
      executed = executor_(*claimed, *control);
    } catch (const std::exception& e) {
      executed.status = ExecutedRun::Status::failed;
      executed.error = e.what();
    }
    auto after_recorded = std::move(executed.after_recorded);
    record(*claimed, *control, std::move(executed));
    if (after_recorded) after_recorded();
    --busy_;
    ++finished_;
    {
      std::lock_guard lock(mutex_);
      running_.erase(claimed->run.id);
    }
    idle_.notify_all();
  }
}

void WorkerPool::record(const store::ClaimedRun& claimed, RunControl& control,
                        ExecutedRun executed) {
  const auto id = claimed.run.id;
  Unrecorded fallback;
  fallback.run_id = id;
  fallback.experiment_id = claimed.run.experiment_id;
  try {
    if (control.requeue) {
      fallback.action = Unrecorded::Action::requeue;
      store_.requeue_run(id);
      spdlog::info("event=run_requeued run={} reason=shutdown", id);
      return;
    }
    switch (executed.status) {
      case ExecutedRun::Status::succeeded:
        store_.write_traces(id, executed.traces);
        store_.finish_run_succeeded(id, executed.output, store::unix_now());
        spdlog::info("event=run_succeeded run={} experiment={} wall_s={:.3f} trace_rows={}", id,
                     claimed.run.experiment_id, executed.output.wall_s, executed.traces.size());
        if (metrics_)
          metrics_->run_finished(Metrics::RunOutcome::succeeded, claimed.run.robots,
                                 executed.output.wall_s, executed.output.simulated_s);
        break;
      case ExecutedRun::Status::cancelled:
        fallback.action = Unrecorded::Action::cancel;
        store_.finish_run_cancelled(id, store::unix_now());
        spdlog::info("event=run_cancelled run={} experiment={}", id, claimed.run.experiment_id);
        if (metrics_) metrics_->run_finished(Metrics::RunOutcome::cancelled, 0, 0, 0);
        break;
      case ExecutedRun::Status::failed:
        store_.finish_run_failed(id, executed.error, store::unix_now());
        spdlog::warn("event=run_failed run={} experiment={} error=\"{}\"", id,
                     claimed.run.experiment_id, one_line(executed.error));
        if (metrics_) metrics_->run_finished(Metrics::RunOutcome::failed, 0, 0, 0);
        break;
    }
    return;
  } catch (const std::exception& e) {
    count_store_failure();
    spdlog::error("event=run_store_failed run={} experiment={} error=\"{}\"", id,
                  claimed.run.experiment_id, one_line(e.what()));
    fallback.cause = e.what();
    // A requeue or a cancel is retried as such; results that could not be
    // stored make the run failed, with the reason.
    fallback.error = executed.status == ExecutedRun::Status::failed
                         ? "storing the failure failed: " + std::string(e.what()) +
                               " (the run failed: " + executed.error + ")"
                         : "storing results failed: " + std::string(e.what());
  }
  try {
    write_fallback(fallback);
    return;
  } catch (const std::exception& e) {
    count_store_failure();
    fallback.cause = e.what();
  }
  // The row still says running: retried by the recovery thread until stored.
  spdlog::error(
      "event=run_unrecorded run={} experiment={} error=\"{}\" note=\"retrying with back-off; "
      "health is degraded meanwhile\"",
      id, claimed.run.experiment_id, one_line(fallback.cause));
  fallback.tries = 1;
  fallback.wait = backoff_.first_retry;
  fallback.next_try = std::chrono::steady_clock::now() + fallback.wait;
  {
    std::lock_guard lock(mutex_);
    unrecorded_.push_back(std::move(fallback));
  }
  recovery_wake_.notify_all();
}

void WorkerPool::write_fallback(const Unrecorded& unrecorded) {
  switch (unrecorded.action) {
    case Unrecorded::Action::fail:
      store_.finish_run_failed(unrecorded.run_id, unrecorded.error, store::unix_now());
      spdlog::warn("event=run_failed run={} experiment={} error=\"{}\"", unrecorded.run_id,
                   unrecorded.experiment_id, one_line(unrecorded.error));
      if (metrics_) metrics_->run_finished(Metrics::RunOutcome::failed, 0, 0, 0);
      break;
    case Unrecorded::Action::cancel:
      store_.finish_run_cancelled(unrecorded.run_id, store::unix_now());
      spdlog::info("event=run_cancelled run={} experiment={}", unrecorded.run_id,
                   unrecorded.experiment_id);
      if (metrics_) metrics_->run_finished(Metrics::RunOutcome::cancelled, 0, 0, 0);
      break;
    case Unrecorded::Action::requeue:
      store_.requeue_run(unrecorded.run_id);
      spdlog::info("event=run_requeued run={} reason=store_retry", unrecorded.run_id);
      break;
  }
}

void WorkerPool::recover() {
  std::unique_lock lock(mutex_);
  while (!recovery_stopping_) {
    if (unrecorded_.empty()) {
      recovery_wake_.wait(lock, [this] { return recovery_stopping_ || !unrecorded_.empty(); });
      continue;
    }
    auto due = std::min_element(unrecorded_.begin(), unrecorded_.end(),
                                [](const Unrecorded& a, const Unrecorded& b) {
                                  return a.next_try < b.next_try;
                                });
    if (due->next_try > std::chrono::steady_clock::now()) {
      // Woken early by a new entry (whose retry may come first) or by stop().
      const auto next_try = due->next_try;
      const auto entries = unrecorded_.size();
      recovery_wake_.wait_until(lock, next_try, [&] {
        return recovery_stopping_ || unrecorded_.size() != entries;
      });
      continue;
    }
    Unrecorded attempt = *due;
    lock.unlock();
    bool recorded = false;
    std::string cause;
    try {
      write_fallback(attempt);
      recorded = true;
    } catch (const std::exception& e) {
      count_store_failure();
      cause = e.what();
    }
    lock.lock();
    const auto entry =
        std::find_if(unrecorded_.begin(), unrecorded_.end(),
                     [&](const Unrecorded& u) { return u.run_id == attempt.run_id; });
    if (entry == unrecorded_.end()) continue;
    if (recorded) {
      spdlog::info("event=run_recorded_after_retry run={} experiment={} tries={}",
                   attempt.run_id, attempt.experiment_id, attempt.tries + 1);
      unrecorded_.erase(entry);
      continue;
    }
    ++entry->tries;
    entry->cause = cause;
    entry->wait = std::min(entry->wait * 2, backoff_.max_retry);
    entry->next_try = std::chrono::steady_clock::now() + entry->wait;
    spdlog::warn("event=run_record_retry_failed run={} tries={} next_retry_ms={} error=\"{}\"",
                 entry->run_id, entry->tries, entry->wait.count(), one_line(cause));
  }
}

}  // namespace endoswarm::service

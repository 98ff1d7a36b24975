#include "service/worker_pool.hpp"

#include <spdlog/spdlog.h>

namespace endoswarm::service {
namespace {

// Log lines stay one line: multi-line messages (validation errors) are joined.
std::string one_line(std::string text) {
  for (auto& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  return text;
}

}  // namespace

WorkerPool::WorkerPool(store::Store& store, int workers, RunExecutor executor)
    : store_(store), worker_count_(workers), executor_(std::move(executor)) {}

WorkerPool::~WorkerPool() {
  stop(std::chrono::milliseconds(0));
}

void WorkerPool::start() {
  std::lock_guard lock(mutex_);
  if (!threads_.empty() || stopping_) return;
  for (int i = 0; i < worker_count_; ++i) threads_.emplace_back([this, i] { work(i); });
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
  return requeued;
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
  try {
    if (control.requeue) {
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
        break;
      case ExecutedRun::Status::cancelled:
        store_.finish_run_cancelled(id, store::unix_now());
        spdlog::info("event=run_cancelled run={} experiment={}", id, claimed.run.experiment_id);
        break;
      case ExecutedRun::Status::failed:
        store_.finish_run_failed(id, executed.error, store::unix_now());
        spdlog::warn("event=run_failed run={} experiment={} error=\"{}\"", id,
                     claimed.run.experiment_id, one_line(executed.error));
        break;
    }
  } catch (const std::exception& e) {
    spdlog::error("event=run_store_failed run={} error=\"{}\"", id, one_line(e.what()));
    try {
      store_.finish_run_failed(id, std::string("storing results failed: ") + e.what(),
                               store::unix_now());
    } catch (const std::exception&) {
    }
  }
}

}  // namespace endoswarm::service

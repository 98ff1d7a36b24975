#include "service/service.hpp"

#include <spdlog/spdlog.h>

#include "service/live_run.hpp"

namespace endoswarm::service {

Service::Service(ServiceOptions options, RunExecutor executor) : options_(std::move(options)) {
  store_ = std::make_unique<store::Store>(options_.database_path);
  // The live hub sees every run; /ws upgrades are handed to it.
  hub_ = std::make_shared<LiveHub>();
  if (!executor) executor = live_simulation_executor(hub_);
  workers_ = std::make_unique<WorkerPool>(*store_, options_.workers, std::move(executor));
  api_ = std::make_unique<Api>(*store_, *workers_, options_.api);
  connect_hub_to_api(*hub_, *api_);
  auto live = std::make_shared<LiveSessionOptions>(options_.live);
  if (live->token.empty()) live->token = options_.api.token;
  http_ = std::make_unique<HttpServer>(
      options_.http, [api = api_.get()](const Request& r) { return api->handle(r); },
      live_upgrade_handler(hub_, live));
}

Service::~Service() {
  shutdown();
}

void Service::start() {
  if (const int requeued = store_->requeue_abandoned_runs(); requeued > 0)
    spdlog::info("event=runs_requeued count={} reason=left_running_by_previous_process", requeued);
  workers_->start();
  http_->start();
  running_ = true;
  const auto stats = store_->queue_stats();
  spdlog::info("event=listening address={} port={} db={} workers={} queued_runs={} auth={}",
               options_.http.bind_address, http_->port(), options_.database_path, options_.workers,
               stats.queued, options_.api.token.empty() ? "off" : "bearer");
}

void Service::shutdown() {
  if (!running_) return;
  running_ = false;
  spdlog::info("event=shutdown_started grace_ms={} busy_workers={}", options_.grace.count(),
               workers_->busy());
  http_->stop_accepting();
  const int requeued = workers_->stop(options_.grace);
  http_->stop();
  store_.reset();
  spdlog::info("event=shutdown_done requeued_runs={}", requeued);
}

}  // namespace endoswarm::service

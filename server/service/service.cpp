#include "service/service.hpp"

#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "service/live_run.hpp"

namespace endoswarm::service {
namespace {

// Written beside the file and renamed over it: a reader sees no file or the whole port.
void write_port_file(const std::string& path, unsigned short port) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::trunc);
    out << port << '\n';
    if (!out.flush()) throw std::runtime_error("cannot write the port file " + temporary);
  }
  std::filesystem::rename(temporary, path);
}

// The HTTP server's connections, counted in GET /metrics.
class ConnectionMetrics final : public ConnectionObserver {
 public:
  explicit ConnectionMetrics(std::shared_ptr<Metrics> metrics) : metrics_(std::move(metrics)) {}
  void connection_opened() override { metrics_->connection_opened(); }
  void connection_closed() override { metrics_->connection_closed(); }
  void connection_refused() override { metrics_->connection_refused(); }

 private:
  std::shared_ptr<Metrics> metrics_;
};

}  // namespace

Service::Service(ServiceOptions options, RunExecutor executor) : options_(std::move(options)) {
  // A second server on the file would requeue the first one's running runs.
  lock_ = std::make_unique<store::InstanceLock>(options_.database_path);
  store_ = std::make_unique<store::Store>(
      options_.database_path,
      options_.full_check ? store::IntegrityCheck::full : store::IntegrityCheck::quick);
  // GET /metrics: requests, runs, viewers and writes are counted as they happen.
  metrics_ = std::make_shared<Metrics>();
  store_->set_write_observer(
      [metrics = metrics_](double seconds) { metrics->observe_write(seconds); });
  // The live hub sees every run; /ws upgrades are handed to it.
  hub_ = std::make_shared<LiveHub>();
  if (!executor) executor = live_simulation_executor(hub_);
  workers_ = std::make_unique<WorkerPool>(*store_, options_.workers, std::move(executor));
  workers_->set_metrics(metrics_);
  api_ = std::make_unique<Api>(*store_, *workers_, options_.api,
                               MetricsEndpoint{metrics_, options_.metrics_need_token});
  connect_hub_to_views(*hub_, *store_, *workers_);
  auto live = std::make_shared<LiveSessionOptions>(options_.live);
  if (live->token.empty()) live->token = options_.api.token;
  if (!live->metrics) live->metrics = metrics_;
  auto http_options = options_.http;
  if (!http_options.observer) http_options.observer = std::make_shared<ConnectionMetrics>(metrics_);
  http_ = std::make_unique<HttpServer>(
      std::move(http_options), [api = api_.get()](const Request& r) { return api->reply(r); },
      live_upgrade_handler(hub_, live));
}

Service::~Service() {
  shutdown();
}

void Service::start() {
  const auto abandoned = store_->recover_abandoned_runs(options_.max_crashes, store::unix_now());
  if (abandoned.requeued > 0)
    spdlog::info("event=runs_requeued count={} reason=left_running_by_previous_process",
                 abandoned.requeued);
  if (abandoned.failed > 0)
    spdlog::warn("event=runs_failed count={} reason=crashed_the_server max_crashes={}",
                 abandoned.failed, options_.max_crashes);
  workers_->start();
  http_->start();
  running_ = true;
  if (!options_.port_file.empty()) write_port_file(options_.port_file, http_->port());
  const auto stats = store_->queue_stats();
  auto announce = spdlog::get(announce_logger_name);
  if (!announce) announce = spdlog::default_logger();
  announce->info("event=listening address={} port={} db={} workers={} queued_runs={} auth={}",
                 options_.http.bind_address, http_->port(), options_.database_path,
                 options_.workers, stats.queued, options_.api.token.empty() ? "off" : "bearer");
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
  lock_.reset();
  if (!options_.port_file.empty()) {
    std::error_code ignored;
    std::filesystem::remove(options_.port_file, ignored);
  }
  spdlog::info("event=shutdown_done requeued_runs={}", requeued);
}

}  // namespace endoswarm::service

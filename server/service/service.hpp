// The whole service of `endoswarm serve`: the store, the worker pool, the API
// and the HTTP server, started and stopped in the right order.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "service/api.hpp"
#include "service/http_server.hpp"
#include "service/metrics.hpp"
#include "service/run_executor.hpp"
#include "service/worker_pool.hpp"
#include "service/ws_hub.hpp"
#include "service/ws_session.hpp"
#include "store/instance_lock.hpp"
#include "store/store.hpp"

namespace endoswarm::service {

/// The spdlog logger the listening line goes to when registered (`endoswarm
/// serve` registers one that writes at every level); otherwise the default logger.
inline constexpr const char* announce_logger_name = "endoswarm.announce";

struct ServiceOptions {
  std::string database_path = "data/endoswarm.sqlite";
  int workers = 1;
  HttpServerOptions http;
  ApiOptions api;
  /// GET /metrics needs the API's bearer token too.
  bool metrics_need_token = false;
  /// The live WebSocket at /ws (its token defaults to api.token).
  LiveSessionOptions live;
  /// How long running runs may take to finish at shutdown before they are requeued.
  std::chrono::milliseconds grace{10000};
  /// A run left running by this many dead processes is failed at the next
  /// start instead of being tried again (a run that crashes the server).
  int max_crashes = 3;
  /// PRAGMA integrity_check at start-up instead of the quicker quick_check.
  bool full_check = false;
  /// When non-empty, the port listened on is written to this file (then a
  /// newline) before the listening line is logged; removed at shutdown.
  std::string port_file;
};

class Service {
 public:
  /// Opens (and migrates) the database; throws StoreError when it cannot.
  /// An empty executor means the simulation with the live hub attached.
  explicit Service(ServiceOptions options, RunExecutor executor = {});
  ~Service();

  /// Requeues runs a crash left running, starts the workers and listens.
  void start();
  /// Stops accepting, lets runs finish within the grace period (requeues the
  /// rest), stops the network and closes the database.
  void shutdown();

  unsigned short port() const { return http_->port(); }
  store::Store& store() { return *store_; }
  WorkerPool& workers() { return *workers_; }
  Api& api() { return *api_; }
  LiveHub& hub() { return *hub_; }
  Metrics& metrics() { return *metrics_; }

 private:
  ServiceOptions options_;
  // Taken before the store opens (and migrates) the file, released last.
  std::unique_ptr<store::InstanceLock> lock_;
  std::unique_ptr<store::Store> store_;
  std::shared_ptr<Metrics> metrics_;
  std::unique_ptr<WorkerPool> workers_;
  std::unique_ptr<Api> api_;
  std::shared_ptr<LiveHub> hub_;
  std::unique_ptr<HttpServer> http_;
  bool running_ = false;
};

}  // namespace endoswarm::service

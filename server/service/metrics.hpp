// The service's Prometheus metrics (docs/operations.md, "Metrics"): counters and
// histograms kept by prometheus-cpp's core, fed by small hooks in the HTTP
// handler, the worker pool, the WebSocket sessions and the store; gauges read at
// scrape time (runs per state and the database's size from the store, the
// process's CPU and memory from /proc). scrape() renders the text exposition
// format with prometheus-cpp's TextSerializer; GET /metrics serves it on the
// service's own HTTP server. Thread-safe; every hook costs a few atomic or
// short-lock updates and never touches a socket or the database.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "store/run_status.hpp"

namespace endoswarm::store {
class Store;
}

namespace endoswarm::service {

/// Media type of the text exposition format, as Prometheus asks for it.
inline constexpr std::string_view metrics_content_type = "text/plain; version=0.0.4; charset=utf-8";

class Metrics {
 public:
  Metrics();
  ~Metrics();
  Metrics(const Metrics&) = delete;
  Metrics& operator=(const Metrics&) = delete;

  // ---- HTTP (Api::handle) ----

  /// One answered request: `method` as sent (an unknown one counts as "other"),
  /// `route` the path template that matched (openapi.json's), or "static" / "unmatched".
  void observe_request(std::string_view method, std::string_view route, int status, double seconds);

  // ---- connections (HttpServer, through its ConnectionObserver) ----

  void connection_opened();
  void connection_closed();
  /// Answered 503 and closed: --max-connections were open.
  void connection_refused();

  // ---- runs (WorkerPool) ----

  using RunOutcome = store::RunOutcome;
  /// A run this process finished and recorded. `wall_s` and `simulated_s` are
  /// observed (and `robots` × `simulated_s` counted) for succeeded runs.
  void run_finished(RunOutcome outcome, int robots, double wall_s, double simulated_s);

  // ---- live WebSocket (ws_session) ----

  void viewer_connected();
  void viewer_disconnected();
  void frame_sent();
  /// A frame replaced by a newer one of the same run before it was sent.
  void frame_dropped();
  /// A queued message dropped because a slow client's queue was full.
  void message_dropped();

  // ---- SQLite (Store's write observer) ----

  /// One write transaction on the writer connection (time holding the writer).
  void observe_write(double seconds);
  /// A worker's store write that failed (WorkerPool counts them too).
  void store_write_failed();

  /// The exposition text: every metric above, plus the gauges read now from
  /// `store` (runs per state; database and WAL file sizes) and from the process.
  std::string scrape(store::Store& store);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace endoswarm::service

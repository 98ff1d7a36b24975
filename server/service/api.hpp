// The REST API as a plain function of a request: routing, authentication,
// validation and JSON/CSV rendering. No sockets here — the HTTP server calls
// handle() on a network thread, and tests call it directly.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <shared_mutex>
#include <string>
#include <utility>
#include <vector>

#include "endoswarm/sim/experiment.hpp"
#include "service/http_types.hpp"
#include "service/metrics.hpp"
#include "service/static_files.hpp"
#include "service/worker_pool.hpp"
#include "store/store.hpp"

namespace spdlog {
class logger;
}

namespace endoswarm::service {

/// The response headers a page of the --cors-origin may read.
extern const char* const cors_exposed_headers;

/// The spdlog logger request lines go to when registered (`endoswarm serve`
/// registers a buffered one); otherwise the default logger.
inline constexpr const char* request_logger_name = "endoswarm.requests";

struct ApiOptions {
  /// When non-empty, mutating requests need `Authorization: Bearer <token>`.
  std::string token;
  /// Requests whose Origin is exactly this are answered with
  /// Access-Control-Allow-Origin (and the headers a page may read); preflights
  /// (OPTIONS) on the API's endpoints get 204. Empty: no CORS at all.
  std::string cors_origin;
  /// Dashboard files served at / (empty: none).
  std::filesystem::path web_root;
  /// What one experiment submitted here may ask for (sim::request_limits);
  /// max_robot_seconds is the per-experiment budget (serve
  /// --experiment-budget-robot-s). Imports (runs done elsewhere) and plans are
  /// held to sim::Limits' defaults.
  sim::Limits limits = sim::request_limits;
  /// The per-server budget: robot-seconds of queued and running runs, the new
  /// experiment's included (serve --server-budget-robot-s); 422 beyond it.
  double max_server_robot_seconds = 1e9;
};

/// GET /metrics.
struct MetricsEndpoint {
  /// What it reports (requests are counted here); null: the Api makes its own.
  std::shared_ptr<Metrics> metrics;
  /// It needs the bearer token too (by default it is open, as reads are).
  bool need_token = false;
};

class Api {
 public:
  Api(store::Store& store, WorkerPool& workers, ApiOptions options, MetricsEndpoint metrics = {});

  /// Answers one request; a trace or CSV download comes with a body source
  /// that reads the store page by page (the HTTP server sends it chunked).
  /// Never throws; the body source throws only when the download cannot go on
  /// (its run or experiment deleted meanwhile, or a database error).
  Reply reply(const Request& request);
  /// The same, with any streamed body read whole into the response (tests).
  /// Throws what the body source throws.
  Response handle(const Request& request);

  /// Every API route as (method, path template as openapi.json names it), in
  /// matching order; GET routes also answer HEAD.
  static std::vector<std::pair<std::string, std::string>> routes();

  /// Finished experiments whose list entry is kept rendered (GET /api/experiments).
  static constexpr std::size_t max_cached_list_entries = 4096;
  /// Finished experiments whose body is kept rendered (GET /api/experiments/{id}).
  static constexpr std::size_t max_cached_experiments = 1024;

  /// Tests only: called with an experiment's id after a GET read it from the
  /// store and before it is put in the cache (where a DELETE can race it).
  std::function<void(std::int64_t)> before_cache_fill_for_testing;

 private:
  /// `endpoint` receives the route template that matched (empty: none did).
  Reply route(const Request& request, std::string_view& endpoint);

  store::Store& store_;
  WorkerPool& workers_;
  ApiOptions options_;
  MetricsEndpoint metrics_;
  StaticFiles static_files_;
  // Renderings of finished experiments (immutable until deleted), by id.
  using RenderedCache = std::map<std::int64_t, std::string>;
  std::shared_mutex cache_mutex_;
  // Bodies of GET /api/experiments/{id}, so the hottest read costs no query.
  RenderedCache finished_experiment_cache_;
  // Their list entries (no statistics), so that a page of finished
  // experiments costs one index range and no rendering.
  RenderedCache finished_summary_cache_;
  // Deletes so far: a read that started before one does not fill the caches
  // (it may have read the deleted experiment).
  std::uint64_t deletions_ = 0;
  std::uint64_t cache_deletions();
  /// Calls use(text) with experiment `id`'s rendering kept in `cache`, under the
  /// caches' lock; false when none is kept.
  template <class Use>
  bool use_kept(const RenderedCache& cache, std::int64_t id, Use&& use) {
    std::shared_lock lock(cache_mutex_);
    const auto it = cache.find(id);
    if (it == cache.end()) return false;
    use(it->second);
    return true;
  }
  /// Keeps the rendering of finished experiment `id` in `cache` (beyond
  /// `capacity` the lowest ids go first), unless a delete came since
  /// `deletions` (cache_deletions() before the row was read): a read racing
  /// the DELETE of the same experiment must not put it back.
  void keep_rendered(RenderedCache& cache, std::size_t capacity, std::int64_t id, std::string text,
                     std::uint64_t deletions);
  std::shared_ptr<spdlog::logger> request_log_;

  friend class Routes;
};

}  // namespace endoswarm::service

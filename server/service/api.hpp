// The REST API as a plain function of a request: routing, authentication,
// validation and JSON/CSV rendering. No sockets here — the HTTP server calls
// handle() on a network thread, and tests call it directly.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <shared_mutex>
#include <string>
#include <utility>
#include <vector>

#include "service/http_types.hpp"
#include "service/static_files.hpp"
#include "service/worker_pool.hpp"
#include "store/store.hpp"

namespace spdlog {
class logger;
}

namespace endoswarm::service {

/// The spdlog logger request lines go to when registered (`endoswarm serve`
/// registers a buffered one); otherwise the default logger.
inline constexpr const char* request_logger_name = "endoswarm.requests";

struct ApiOptions {
  /// When non-empty, mutating requests need `Authorization: Bearer <token>`.
  std::string token;
  /// Adds Access-Control-Allow-Origin with this value (empty: no CORS headers).
  std::string cors_origin;
  /// Dashboard files served at / (empty: none).
  std::filesystem::path web_root;
};

class Api {
 public:
  Api(store::Store& store, WorkerPool& workers, ApiOptions options);

  /// Answers one request. Never throws.
  Response handle(const Request& request);

  /// Every API route as (method, path template as openapi.json names it), in
  /// matching order; GET routes also answer HEAD.
  static std::vector<std::pair<std::string, std::string>> routes();

 private:
  Response route(const Request& request);

  store::Store& store_;
  WorkerPool& workers_;
  ApiOptions options_;
  StaticFiles static_files_;
  // Bodies of GET /api/experiments/{id} for finished experiments (immutable
  // until deleted), so the hottest read costs no query.
  std::shared_mutex cache_mutex_;
  std::map<std::int64_t, std::string> finished_experiment_cache_;
  std::shared_ptr<spdlog::logger> request_log_;

  friend class Routes;
};

}  // namespace endoswarm::service

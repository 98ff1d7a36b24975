// The server's own state: GET /api/health and GET /metrics.
#include "service/routes.hpp"
#include "store/migrator.hpp"

namespace endoswarm::service {
namespace {
using nlohmann::json;
}  // namespace

Reply Routes::health() {
  // Unhealthy when the database cannot be read, when the last write that was
  // to store data failed for want of storage (a full disk) and none has
  // succeeded since (reads still answer then, but results are being lost), or
  // when the file's schema is not the one this binary writes (another
  // endoswarm migrated it meanwhile).
  // Reading the schema version is also the check that the file can be read.
  const auto read_version = api_.store_.schema_version();
  const bool readable = read_version.has_value();
  const auto write_failure = api_.store_.write_failure();
  const int expected_version = store::latest_schema_version();
  std::string database = "ok";
  if (!readable)
    database = "failing";
  else if (write_failure)
    database = "error: " + *write_failure;
  else if (*read_version != expected_version)
    database = "error: the file's schema version is " + std::to_string(*read_version) +
               ", this endoswarm writes version " + std::to_string(expected_version);
  // Degraded while a run's outcome could not be stored (its row says running,
  // which no worker is doing); the pool retries it until the store takes it.
  const auto unrecorded = api_.workers_.unrecorded();
  json body = {{"status", database != "ok"       ? "unhealthy"
                          : unrecorded.count > 0 ? "degraded"
                                                 : "ok"},
               {"database", database},
               {"schema_version", readable ? json(*read_version) : json(nullptr)},
               {"workers", api_.workers_.size()},
               {"busy_workers", api_.workers_.busy()},
               {"unrecorded_runs", unrecorded.count}};
  if (unrecorded.count > 0)
    body["cause"] = std::to_string(unrecorded.count) +
                    (unrecorded.count == 1 ? " run's" : " runs'") +
                    " outcome could not be stored (" + unrecorded.cause +
                    "); retrying, and the run is failed with the reason once the store takes it";
  if (readable) {
    try {
      const auto stats = api_.store_.queue_stats();
      body["queue_depth"] = stats.queued;
      body["runs_running"] = stats.running;
    } catch (const std::exception&) {
      body["status"] = "unhealthy";
      body["database"] = "failing";
    }
  }
  return json_response(
      request_, body,
      body["status"] == "ok" ? http::status::ok : http::status::service_unavailable);
}

Reply Routes::metrics() {
  if (api_.metrics_.need_token) require_token();
  return json_response(request_, http::status::ok, api_.metrics_.metrics->scrape(api_.store_),
                       metrics_content_type);
}

}  // namespace endoswarm::service

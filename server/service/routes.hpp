// What the REST route files share; private to server/service. api.cpp holds
// the route table, dispatch, the token check and the request plumbing; each
// resource's handlers live in their own file:
//   routes_experiments.cpp  experiments, their runs and results.csv
//   routes_imports.cpp      imports of runs done elsewhere
//   routes_runs.cpp         runs, their events, traces and worlds
//   routes_scenarios.cpp    scenarios, parameters, their schema, the OpenAPI document
//   routes_system.cpp       health and metrics
// The run and experiment documents themselves are rendered in views.cpp (the
// /ws hub reads the same ones).
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "endoswarm/sim/experiment.hpp"
#include "service/api.hpp"
#include "service/problem.hpp"

namespace endoswarm::service {

/// A request target: the path, its segments (split at '/') and the decoded query.
struct RequestTarget {
  std::string path;
  std::vector<std::string> segments;
  std::map<std::string, std::string> query;
};

/// The runs of an experiment as the store takes them (sim::expand's order and seeds).
inline std::vector<store::NewRun> new_runs(const sim::ExperimentSpec& spec) {
  std::vector<store::NewRun> runs;
  for (const auto& key : sim::expand(spec)) runs.push_back({key.robots, key.repetition, key.seed});
  return runs;
}

/// Throws HttpError 400 on a malformed percent-escape in the query.
RequestTarget parse_target(std::string_view target);
/// A positive whole number (an id, a page size); nullopt for anything else.
std::optional<std::int64_t> parse_id(std::string_view text);
/// Throws HttpError 404: "`what` does not exist".
[[noreturn]] void not_found(const std::string& what);
/// 422: "the `what` has N invalid field(s)", with the problems.
HttpError invalid_fields(const std::string& what, std::vector<Problem> problems);

Response json_response(const Request& request, http::status status, std::string body,
                       std::string_view content_type = "application/json");
Response json_response(const Request& request, const nlohmann::json& body,
                       http::status status = http::status::ok);
/// The head of a 200 whose body a BodySource streams (no length: it is not known).
Response streamed_head(const Request& request, std::string_view content_type);

/// Rows and samples one piece of a streamed download reads from the store: a
/// few hundred kilobytes of text at most (one checkpoint row of 1000 robots is
/// about 4 KB; a trace row about 150 B).
inline constexpr std::size_t download_page_rows = 2048;

// The route handlers, with access to the Api's members.
class Routes {
 public:
  Routes(Api& api, const Request& request, const RequestTarget& target, std::string_view& endpoint)
      : api_(api), request_(request), target_(target), endpoint_(endpoint) {}

  Reply dispatch();

  using Handler = Reply (Routes::*)();
  struct Route {
    /// Path template as openapi.json names it; a {param} matches one segment.
    std::string_view path;
    http::verb verb;
    Handler handler;
  };
  /// Every API route. A path matches the first template that fits it, so literal
  /// segments go before a {param} in the same place.
  static const std::vector<Route>& table();

 private:
  // --- api.cpp: plumbing every handler may use
  [[noreturn]] void method_not_allowed(std::string allow);
  void require_token();
  nlohmann::json request_json();
  std::int64_t id_at(std::size_t segment, const std::string& what);

  // --- routes_experiments.cpp
  /// The experiment as JSON text, with `statistics` when asked (views.hpp).
  std::string experiment_text(const store::ExperimentRow& row, bool with_statistics);
  /// Experiment `id` as the body of a `status` answer, with its Location
  /// (it was just created, imported, or already held the import's plan).
  Reply experiment_reply(std::int64_t id, http::status status);
  /// Appends an experiment of a list page to `out` (from memory once it has
  /// finished); false when it no longer exists.
  bool append_list_entry(std::string& out, const store::ExperimentHead& head);
  Reply list_experiments();
  Reply create_experiment();
  Reply get_experiment();
  Reply delete_experiment();
  Reply cancel_experiment();
  Reply experiment_runs();
  Reply results_csv();

  // --- routes_imports.cpp
  /// Commits an import whose runs are all staged; returns its experiment.
  std::int64_t commit_import(std::int64_t import_id, const std::vector<store::NewRun>& expected,
                             const std::string& scenario, const std::string& plan_id);
  Reply import_experiment();
  Reply import_batch();

  // --- routes_runs.cpp
  Reply get_run();
  Reply run_events();
  Reply run_trace();
  Reply run_world();

  // --- routes_scenarios.cpp
  Reply list_scenarios();
  Reply get_scenario();
  Reply default_params();
  Reply params_schema();
  Reply openapi();

  // --- routes_system.cpp
  Reply health();
  Reply metrics();

  Api& api_;
  const Request& request_;
  const RequestTarget& target_;
  // Receives the route template dispatch() matched (for the request metrics).
  std::string_view& endpoint_;
};

}  // namespace endoswarm::service

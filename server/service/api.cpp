#include "service/api.hpp"

#include <spdlog/spdlog.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <ctime>

#include "endoswarm/controller/controller.hpp"
#include "endoswarm/controller/params.hpp"
#include "endoswarm/embedded.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "endoswarm/sim/stats.hpp"
#include "service/bearer.hpp"
#include "service/csv.hpp"
#include "service/experiment_config.hpp"
#include "service/imports.hpp"
#include "service/json_body.hpp"
#include "service/problem.hpp"
#include "store/migrator.hpp"

ENDOSWARM_DECLARE_EMBEDDED(endoswarm::service::data)

namespace endoswarm::service {
namespace {

using nlohmann::json;

// --- small helpers -------------------------------------------------------------------------

std::string iso_time(double unix_s) {
  const auto seconds = static_cast<std::time_t>(std::floor(unix_s));
  const int millis = static_cast<int>((unix_s - std::floor(unix_s)) * 1000.0);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[40];
  const auto n = std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  std::snprintf(text + n, sizeof text - n, ".%03dZ", std::min(millis, 999));
  return text;
}

json optional_time(const std::optional<double>& unix_s) {
  return unix_s ? json(iso_time(*unix_s)) : json(nullptr);
}

json optional_number(const std::optional<double>& value) {
  return value ? json(*value) : json(nullptr);
}

bool is_terminal(std::string_view status) {
  return status == store::status_succeeded || status == store::status_failed ||
         status == store::status_cancelled;
}

struct Target {
  std::string path;
  std::vector<std::string> segments;
  std::map<std::string, std::string> query;
};

Target parse_target(std::string_view target) {
  Target parsed;
  const auto question = target.find('?');
  parsed.path = std::string(target.substr(0, question));
  if (question != std::string_view::npos) {
    std::string_view rest = target.substr(question + 1);
    while (!rest.empty()) {
      const auto amp = rest.find('&');
      std::string_view pair = rest.substr(0, amp);
      rest = amp == std::string_view::npos ? std::string_view() : rest.substr(amp + 1);
      if (pair.empty()) continue;
      const auto eq = pair.find('=');
      std::string key(pair.substr(0, eq));
      std::string value(eq == std::string_view::npos ? "" : pair.substr(eq + 1));
      for (auto* s : {&key, &value})
        for (auto& c : *s)
          if (c == '+') c = ' ';
      const auto k = percent_decode(key), v = percent_decode(value);
      if (!k || !v)
        throw HttpError(http::status::bad_request, "malformed percent-escape in the query");
      parsed.query[*k] = *v;
    }
  }
  std::string_view path = parsed.path;
  while (!path.empty()) {
    if (path.front() == '/') {
      path.remove_prefix(1);
      continue;
    }
    const auto slash = path.find('/');
    parsed.segments.emplace_back(path.substr(0, slash));
    path = slash == std::string_view::npos ? std::string_view() : path.substr(slash);
  }
  return parsed;
}

std::optional<std::int64_t> parse_id(std::string_view text) {
  std::int64_t id = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
  if (ec != std::errc{} || end != text.data() + text.size() || id <= 0) return std::nullopt;
  return id;
}


[[noreturn]] void not_found(const std::string& what) {
  throw HttpError(http::status::not_found, what + " does not exist");
}

Response json_response(const Request& request, http::status status, std::string body,
                       std::string_view content_type = "application/json") {
  Response response(status, request.version());
  response.set(http::field::content_type, content_type);
  response.body() = std::move(body);
  response.keep_alive(request.keep_alive());
  response.prepare_payload();
  return response;
}

Response json_response(const Request& request, const json& body,
                       http::status status = http::status::ok) {
  return json_response(request, status, body.dump());
}

// The head of a 200 whose body a BodySource streams (no length: it is not known).
Response streamed_head(const Request& request, std::string_view content_type) {
  Response response(http::status::ok, request.version());
  response.set(http::field::content_type, content_type);
  response.keep_alive(request.keep_alive());
  return response;
}

bool is_json_media_type(std::string_view content_type) {
  const auto semicolon = content_type.find(';');
  std::string media(content_type.substr(0, semicolon));
  while (!media.empty() && media.back() == ' ') media.pop_back();
  for (auto& c : media) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return media == "application/json";
}

// --- rendering -----------------------------------------------------------------------------

json run_summary(const store::RunRow& run, WorkerPool& workers) {
  double progress = run.progress;
  if (run.status == store::status_running) progress = workers.progress(run.id).value_or(0.0);
  const std::string self = "/api/runs/" + std::to_string(run.id);
  return json{
      {"id", run.id},
      {"experiment_id", run.experiment_id},
      {"status", run.status},
      {"progress", progress},
      {"robots", run.robots},
      {"repetition", run.repetition},
      {"seed", run.seed},
      {"attempts", run.attempts},
      {"timings",
       {{"queued_at", iso_time(run.queued_at)},
        {"started_at", optional_time(run.started_at)},
        {"finished_at", optional_time(run.finished_at)},
        {"wall_s", optional_number(run.wall_s)},
        {"simulated_s", optional_number(run.simulated_s)}}},
      {"error", run.error ? json(*run.error) : json(nullptr)},
      {"links",
       {{"self", self},
        {"events", self + "/events"},
        {"trace", self + "/trace"},
        {"experiment", "/api/experiments/" + std::to_string(run.experiment_id)}}},
  };
}

}  // namespace

// The route handlers, with access to the Api's members.
class Routes {
 public:
  Routes(Api& api, const Request& request, const Target& target, std::string_view& endpoint)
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
  [[noreturn]] void method_not_allowed(std::string allow);
  void require_token();
  json request_json();
  std::int64_t id_at(std::size_t segment, const std::string& what);
  /// The experiment as JSON text, with `statistics` when asked.
  std::string experiment_text(const store::ExperimentRow& row, bool with_statistics);
  /// Appends an experiment of a list page to `out` (from memory once it has
  /// finished); false when it no longer exists.
  bool append_list_entry(std::string& out, const store::ExperimentHead& head);

  Reply list_experiments();
  Reply create_experiment();
  Reply import_experiment();
  Reply import_batch();
  Reply get_experiment();
  Reply delete_experiment();
  Reply cancel_experiment();
  Reply experiment_runs();
  Reply results_csv();
  Reply get_run();
  Reply run_events();
  Reply run_trace();
  Reply run_world();
  Reply list_scenarios();
  Reply get_scenario();
  Reply default_params();
  Reply params_schema();
  Reply health();
  Reply openapi();
  Reply metrics();

  Api& api_;
  const Request& request_;
  const Target& target_;
  // Receives the route template dispatch() matched (for the request metrics).
  std::string_view& endpoint_;
};

void Routes::method_not_allowed(std::string allow) {
  HttpError error(http::status::method_not_allowed,
                  "method " + std::string(request_.method_string()) + " is not allowed on " +
                      target_.path + " (allowed: " + allow + ")");
  error.headers.emplace_back("Allow", std::move(allow));
  throw error;
}

const std::vector<Routes::Route>& Routes::table() {
  using v = http::verb;
  static const std::vector<Route> routes = {
      {"/api/experiments", v::get, &Routes::list_experiments},
      {"/api/experiments", v::post, &Routes::create_experiment},
      {"/api/imports", v::post, &Routes::import_experiment},
      {"/api/experiments/{id}", v::get, &Routes::get_experiment},
      {"/api/experiments/{id}", v::delete_, &Routes::delete_experiment},
      {"/api/experiments/{id}/cancel", v::post, &Routes::cancel_experiment},
      {"/api/experiments/{id}/runs", v::get, &Routes::experiment_runs},
      {"/api/experiments/{id}/results.csv", v::get, &Routes::results_csv},
      {"/api/imports/{id}", v::post, &Routes::import_batch},
      {"/api/runs/{id}", v::get, &Routes::get_run},
      {"/api/runs/{id}/events", v::get, &Routes::run_events},
      {"/api/runs/{id}/trace", v::get, &Routes::run_trace},
      {"/api/runs/{id}/world", v::get, &Routes::run_world},
      {"/api/scenarios", v::get, &Routes::list_scenarios},
      {"/api/scenarios/{name}", v::get, &Routes::get_scenario},
      {"/api/params/default", v::get, &Routes::default_params},
      {"/api/params/schema", v::get, &Routes::params_schema},
      {"/api/health", v::get, &Routes::health},
      {"/api/openapi.json", v::get, &Routes::openapi},
      {"/metrics", v::get, &Routes::metrics},
  };
  return routes;
}

namespace {

// Whether `segments` (the request path split at '/') fit the template `path`.
bool matches(std::string_view path, const std::vector<std::string>& segments) {
  std::size_t i = 0;
  path.remove_prefix(1);
  while (!path.empty()) {
    const auto slash = path.find('/');
    const auto part = path.substr(0, slash);
    path = slash == std::string_view::npos ? std::string_view() : path.substr(slash + 1);
    if (i >= segments.size()) return false;
    const bool param = part.size() > 2 && part.front() == '{' && part.back() == '}';
    if (!param && segments[i] != part) return false;
    ++i;
  }
  return i == segments.size();
}

// The template of the endpoint `segments` name, empty when none: the first
// that fits decides.
std::string_view endpoint_of(const std::vector<std::string>& segments) {
  for (const auto& route : Routes::table())
    if (matches(route.path, segments)) return route.path;
  return {};
}

// The methods `endpoint` answers, as an Allow header lists them.
std::string methods_of(std::string_view endpoint) {
  std::string allow;
  for (const auto& route : Routes::table()) {
    if (route.path != endpoint) continue;
    if (!allow.empty()) allow += ", ";
    allow += std::string_view(http::to_string(route.verb));
    if (route.verb == http::verb::get) allow += ", HEAD";
  }
  return allow;
}

}  // namespace

void Routes::require_token() {
  const auto presented = bearer_token(request_[http::field::authorization]);
  switch (check_bearer(presented, api_.options_.token)) {
    case BearerCheck::ok:
      return;
    case BearerCheck::missing: {
      HttpError error(http::status::unauthorized,
                      "this request changes data and needs an 'Authorization: Bearer <token>' "
                      "header");
      error.headers.emplace_back("WWW-Authenticate", "Bearer realm=\"endoswarm\"");
      throw error;
    }
    case BearerCheck::wrong:
      throw HttpError(http::status::forbidden, "the bearer token is not valid");
  }
}

json Routes::request_json() {
  if (request_.body().size() > max_body_bytes)
    throw HttpError(http::status::payload_too_large,
                    "the request body is larger than " + std::to_string(max_body_bytes) + " bytes");
  const auto content_type = request_[http::field::content_type];
  if (!is_json_media_type(content_type))
    throw HttpError(http::status::unsupported_media_type,
                    "the request body must be JSON (Content-Type: application/json), not '" +
                        std::string(content_type) + "'");
  try {
    return parse_json_body(request_.body());
  } catch (const JsonBodyError& e) {
    if (e.kind() == JsonBodyError::Kind::number_out_of_range)
      throw HttpError(http::status::unprocessable_entity,
                      "a number in the body is beyond the range of a double",
                      {{e.pointer(), "is beyond the range of a double (about ±1.8e308)"}});
    HttpError error(http::status::bad_request,
                    "malformed JSON at byte " + std::to_string(e.byte()) + ": " + e.what(),
                    {{"", "malformed JSON at byte " + std::to_string(e.byte())}});
    error.extra["position"] = e.byte();
    throw error;
  }
}

std::int64_t Routes::id_at(std::size_t segment, const std::string& what) {
  const auto id = parse_id(target_.segments.at(segment));
  if (!id) not_found(what + " '" + target_.segments.at(segment) + "'");
  return *id;
}

Reply Routes::dispatch() {
  const auto& s = target_.segments;
  const bool is_metrics = s.size() == 1 && s[0] == "metrics";
  if ((s.empty() || s[0] != "api") && !is_metrics) {
    if (request_.method() != http::verb::get && request_.method() != http::verb::head)
      method_not_allowed("GET, HEAD");
    if (auto file = api_.static_files_.serve(request_, target_.path)) return std::move(*file);
    not_found("the page '" + target_.path + "'");
  }
  // The first template that fits decides the endpoint; its methods decide 405.
  const std::string_view endpoint = endpoint_of(s);
  if (endpoint.empty()) not_found("the endpoint '" + target_.path + "'");
  endpoint_ = endpoint;
  auto method = request_.method();
  if (method == http::verb::head) method = http::verb::get;
  for (const auto& route : table())
    if (route.path == endpoint && route.verb == method) {
      if (route.verb != http::verb::get) require_token();
      return (this->*route.handler)();
    }
  method_not_allowed(methods_of(endpoint));
}

namespace {

// The stored configuration as the API shows it: the text as stored (to_json
// wrote it, so it is JSON), except that a row stored before "params" was left
// out when empty has its "params": null removed. No parse on the common path.
std::string config_text(const std::string& stored) {
  if (stored.find("\"params\":null") == std::string::npos) return stored;
  json config = json::parse(stored);
  if (const auto it = config.find("params"); it != config.end() && it->is_null())
    config.erase(it);
  return config.dump();
}

// `object` (a JSON object's text) with "config": `config` as its first member.
std::string with_config(std::string object, const std::string& config) {
  object.insert(1, "\"config\":" + config + (object.size() > 2 ? "," : ""));
  return object;
}

}  // namespace

std::string Routes::experiment_text(const store::ExperimentRow& row, bool with_statistics) {
  const int done = row.runs_succeeded + row.runs_failed + row.runs_cancelled;
  const double running = row.runs_running > 0 ? api_.workers_.running_progress(row.id) : 0.0;
  const double fraction =
      row.runs_total > 0 ? std::min(1.0, (done + running) / row.runs_total) : 1.0;
  json eta = nullptr;
  if (is_terminal(row.status)) {
    eta = 0.0;
  } else if (row.mean_run_wall_s) {
    const double remaining_runs = row.runs_queued + row.runs_running - running;
    eta = remaining_runs * *row.mean_run_wall_s / std::max(1, api_.workers_.size());
  }
  const std::string self = "/api/experiments/" + std::to_string(row.id);
  json body = {
      {"id", row.id},
      {"name", row.name},
      {"status", row.status},
      {"cancel_requested", row.cancel_requested},
      {"created_at", iso_time(row.created_at)},
      {"started_at", optional_time(row.started_at)},
      {"finished_at", optional_time(row.finished_at)},
      {"progress",
       {{"runs_total", row.runs_total},
        {"runs_done", done},
        {"runs_queued", row.runs_queued},
        {"runs_running", row.runs_running},
        {"runs_succeeded", row.runs_succeeded},
        {"runs_failed", row.runs_failed},
        {"runs_cancelled", row.runs_cancelled},
        {"fraction", fraction},
        {"eta_s", eta}}},
      {"links",
       {{"self", self},
        {"runs", self + "/runs"},
        {"results_csv", self + "/results.csv"},
        {"cancel", self + "/cancel"}}},
  };
  if (with_statistics) {
    // Boxplots per robot count x checkpoint, over the succeeded runs.
    std::map<std::pair<int, double>, std::pair<std::vector<double>, std::vector<double>>> groups;
    for (const auto& row_checkpoint : api_.store_.experiment_checkpoints(row.id)) {
      auto& [total, per_robot] = groups[{row_checkpoint.robots, row_checkpoint.checkpoint.t_s}];
      total.push_back(row_checkpoint.checkpoint.collected);
      per_robot.push_back(double(row_checkpoint.checkpoint.collected) / row_checkpoint.robots);
    }
    auto& statistics = body["statistics"] = json::array();
    for (const auto& [key, samples] : groups)
      statistics.push_back({{"robots", key.first},
                            {"t_s", key.second},
                            {"collected", sim::to_json(sim::box_stats(samples.first))},
                            {"collected_per_robot", sim::to_json(sim::box_stats(samples.second))}});
  }
  return with_config(body.dump(), config_text(row.config_json));
}

bool Routes::append_list_entry(std::string& out, const store::ExperimentHead& head) {
  if (is_terminal(head.status)) {
    std::shared_lock lock(api_.cache_mutex_);
    if (const auto it = api_.finished_summary_cache_.find(head.id);
        it != api_.finished_summary_cache_.end()) {
      out += it->second;
      return true;
    }
  }
  const auto deletions = api_.cache_deletions();
  const auto row = api_.store_.experiment(head.id);
  if (!row) return false;  // deleted since the page was read
  std::string text = experiment_text(*row, false);
  out += text;
  if (is_terminal(row->status)) {
    std::unique_lock lock(api_.cache_mutex_);
    // A delete since the row was read may have been of this experiment.
    if (api_.deletions_ != deletions) return true;
    auto& cache = api_.finished_summary_cache_;
    if (cache.size() >= Api::max_cached_list_entries) cache.erase(cache.begin());  // the oldest
    cache[row->id] = std::move(text);
  }
  return true;
}

Reply Routes::list_experiments() {
  int limit = 50;
  std::optional<std::int64_t> cursor;
  std::optional<std::string> status;
  std::vector<Problem> problems;
  if (const auto it = target_.query.find("limit"); it != target_.query.end()) {
    const auto v = parse_id(it->second);
    if (!v || *v > 500)
      problems.push_back({"limit", "must be a whole number from 1 to 500"});
    else
      limit = int(*v);
  }
  if (const auto it = target_.query.find("cursor"); it != target_.query.end()) {
    cursor = parse_id(it->second);
    if (!cursor) problems.push_back({"cursor", "must be a cursor from a previous next_cursor"});
  }
  if (const auto it = target_.query.find("status"); it != target_.query.end()) {
    status = it->second;
    if (!(*status == "queued" || *status == "running" || is_terminal(*status)))
      problems.push_back(
          {"status", "must be one of queued, running, succeeded, failed, cancelled"});
  }
  if (!problems.empty())
    throw HttpError(http::status::bad_request, "invalid query parameters", problems);
  // One extra row tells whether there is a next page.
  auto heads = api_.store_.list_experiment_heads(limit + 1, cursor, status);
  std::string next = "null";
  if (heads.size() > std::size_t(limit)) {
    heads.pop_back();
    next = '"' + std::to_string(heads.back().id) + '"';
  }
  std::string out = "{\"experiments\":[";
  out.reserve(heads.size() * 800);
  const auto first = out.size();
  for (const auto& head : heads) {
    const auto before = out.size();
    if (before > first) out.push_back(',');
    if (!append_list_entry(out, head)) out.resize(before);
  }
  out += "],\"next_cursor\":" + next + "}";
  return json_response(request_, http::status::ok, std::move(out));
}

Reply Routes::create_experiment() {
  const json body = request_json();
  ExperimentConfig config;
  try {
    config = parse_experiment_request(body, api_.options_.limits);
  } catch (const ValidationError& e) {
    throw HttpError(http::status::unprocessable_entity,
                    "the experiment has " + std::to_string(e.problems().size()) +
                        (e.problems().size() == 1 ? " invalid field" : " invalid fields"),
                    e.problems());
  }
  const auto runs = expand_runs(config);
  std::int64_t id = 0;
  try {
    id = api_.store_.create_experiment(
        config.name, to_json(config).dump(), runs, store::unix_now(), config.priority,
        store::WorkBudget{api_.options_.max_server_robot_seconds, config.robot_seconds()});
  } catch (const store::WorkBudgetExceeded& e) {
    const auto number = [](double v) { return json(v).dump(); };
    HttpError error(http::status::unprocessable_entity,
                    "the server's budget of " + number(e.budget.max_robot_seconds) +
                        " robot-seconds of queued and running work (serve "
                        "--server-budget-robot-s) holds " +
                        number(e.held_robot_seconds) + "; this experiment's " +
                        number(e.budget.new_robot_seconds) +
                        " would exceed it: submit it later, or a smaller one",
                    {{"", "the server's work budget would be exceeded"}});
    error.extra["budget"] = "server";
    error.extra["budget_robot_seconds"] = e.budget.max_robot_seconds;
    error.extra["held_robot_seconds"] = e.held_robot_seconds;
    error.extra["experiment_robot_seconds"] = e.budget.new_robot_seconds;
    throw error;
  }
  api_.workers_.notify();
  spdlog::info("event=experiment_created experiment={} runs={} scenario={}", id, runs.size(),
               config.scenario);
  const auto row = api_.store_.experiment(id);
  auto response =
      json_response(request_, http::status::created, experiment_text(*row, false));
  response.set(http::field::location, "/api/experiments/" + std::to_string(id));
  return response;
}

namespace {

json import_json(const store::ImportSession& session) {
  return {{"import",
           {{"id", session.id},
            {"plan_id", session.plan_id},
            {"runs_total", session.runs_total},
            {"runs_received", session.runs_received},
            {"link", "/api/imports/" + std::to_string(session.id)}}}};
}

HttpError invalid_import(std::vector<Problem> problems) {
  const auto n = problems.size();
  return HttpError(
      http::status::unprocessable_entity,
      "the import has " + std::to_string(n) + (n == 1 ? " invalid field" : " invalid fields"),
      std::move(problems));
}

}  // namespace

// Opens an import (or answers with the experiment that already holds the plan);
// with "runs", the whole import in one request.
Reply Routes::import_experiment() {
  const json body = request_json();
  const auto header = parse_import_header(body, {"runs"});
  const auto expected = expand_runs(header.config);
  const auto opening = api_.store_.open_import(
      header.plan_id, header.config.name, header.stored_config.dump(), int(expected.size()),
      store::unix_now(), import_limits.max_sessions, import_limits.idle_s);
  const auto experiment_answer = [this](std::int64_t id, http::status status) {
    const auto row = api_.store_.experiment(id);
    if (!row) not_found("experiment " + std::to_string(id));
    auto response = json_response(request_, status, experiment_text(*row, false));
    response.set(http::field::location, "/api/experiments/" + std::to_string(id));
    return response;
  };
  if (opening.experiment_id) return experiment_answer(*opening.experiment_id, http::status::ok);
  if (!opening.session)
    throw HttpError(http::status::too_many_requests,
                    std::to_string(opening.open_sessions) + " imports are open, the most there " +
                        "may be; finish one, or wait until one has been idle for " +
                        std::to_string(int(import_limits.idle_s)) + " s and is dropped");
  const auto& session = *opening.session;
  if (const auto runs = body.find("runs"); runs != body.end()) {
    if (!runs->is_array() || runs->size() != expected.size())
      throw invalid_import({{"/runs", "must hold the experiment's " +
                                          std::to_string(expected.size()) +
                                          " runs, every robot count x repetition once"}});
    std::vector<Problem> problems;
    std::vector<std::pair<int, std::string>> staged;
    for (std::size_t i = 0; i < expected.size() && problems.size() < import_limits.max_problems;
         ++i)
      if (auto output = imported_output((*runs)[i], expected[i], header.config,
                                        "/runs/" + std::to_string(i), problems))
        staged.emplace_back(int(i), encode_staged_run(*output));
    if (!problems.empty()) throw invalid_import(std::move(problems));
    api_.store_.stage_import_runs(session.id, staged, store::unix_now());
    const auto id =
        api_.store_.commit_import(session.id, expected, decode_staged_run, store::unix_now());
    spdlog::info("event=experiment_imported experiment={} runs={} scenario={} plan={}", id,
                 expected.size(), header.config.scenario, header.plan_id);
    return experiment_answer(id, http::status::created);
  }
  spdlog::info("event=import_opened import={} runs={} plan={} resumed={}", session.id,
               session.runs_total, header.plan_id, opening.resumed);
  auto response = json_response(request_, import_json(session),
                                opening.resumed ? http::status::ok : http::status::created);
  response.set(http::field::location, "/api/imports/" + std::to_string(session.id));
  return response;
}

// A batch of an open import: {"runs": [...], "traces": [...], "commit": bool}.
Reply Routes::import_batch() {
  const auto id = id_at(2, "import");
  const json body = request_json();
  auto session = api_.store_.import_session(id);
  if (!session)
    not_found("import " + std::to_string(id) +
              " (it was committed, dropped after being idle, or the server restarted: open it "
              "again with POST /api/imports)");
  if (!body.is_object())
    throw invalid_import({{"", "must be an object with runs, traces and commit"}});
  for (const auto& [key, value] : body.items())
    if (key != "runs" && key != "traces" && key != "commit")
      throw invalid_import({{"/" + key, "is not a field of an import batch"}});
  const auto config = import_config(session->config_json);
  const auto expected = expand_runs(config);
  std::vector<Problem> problems;
  const auto index_of = [&](const json& item, const std::string& path) -> std::optional<int> {
    const auto& index = item.is_object() ? item.value("index", json()) : json();
    if (!index.is_number_unsigned() || index.get<std::uint64_t>() >= expected.size()) {
      problems.push_back({path + "/index", "must be a run index of the plan, from 0 to " +
                                               std::to_string(expected.size() - 1)});
      return std::nullopt;
    }
    return index.get<int>();
  };
  std::vector<std::pair<int, std::string>> staged;
  std::map<int, std::vector<std::string>> glands;  // of the runs in this batch
  const auto& runs = body.value("runs", json::array());
  if (!runs.is_array()) problems.push_back({"/runs", "must be an array of runs"});
  for (std::size_t i = 0; runs.is_array() && i < runs.size(); ++i) {
    if (problems.size() >= import_limits.max_problems) break;
    const std::string path = "/runs/" + std::to_string(i);
    const auto index = index_of(runs[i], path);
    if (!index) continue;
    if (auto output = imported_output(runs[i], expected[*index], config, path, problems)) {
      glands[*index] = json::parse(output->gland_names_json).get<std::vector<std::string>>();
      staged.emplace_back(*index, encode_staged_run(*output));
    }
  }
  std::vector<std::pair<int, std::vector<store::TraceRowData>>> traces;
  const auto& trace_items = body.value("traces", json::array());
  if (!trace_items.is_array()) problems.push_back({"/traces", "must be an array of traces"});
  for (std::size_t i = 0; trace_items.is_array() && i < trace_items.size(); ++i) {
    if (problems.size() >= import_limits.max_problems) break;
    const std::string path = "/traces/" + std::to_string(i);
    const auto index = index_of(trace_items[i], path);
    if (!index) continue;
    const auto& csv = trace_items[i].value("csv", json());
    if (!csv.is_string()) {
      problems.push_back({path + "/csv", "must be the text of run-I.trace.csv (or a part)"});
      continue;
    }
    if (max_trace_samples(config) == 0) {
      problems.push_back({path, "the experiment has no traces (its trace_interval_s is 0)"});
      continue;
    }
    if (!glands.count(*index)) {
      const auto payload = api_.store_.staged_import_run(id, *index);
      if (!payload) {
        problems.push_back({path, "send run " + std::to_string(*index) +
                                      " (in \"runs\") before or with its trace"});
        continue;
      }
      glands[*index] = json::parse(decode_staged_run(*payload).gland_names_json)
                           .get<std::vector<std::string>>();
    }
    if (auto rows = parse_trace_csv(csv.get_ref<const std::string&>(), glands[*index],
                                    expected[*index].robots, config.duration_s, path + "/csv",
                                    problems))
      traces.emplace_back(*index, std::move(*rows));
  }
  const auto& commit = body.value("commit", json(false));
  if (!commit.is_boolean()) problems.push_back({"/commit", "must be true or false"});
  if (!problems.empty()) throw invalid_import(std::move(problems));
  if (!staged.empty()) api_.store_.stage_import_runs(id, staged, store::unix_now());
  for (const auto& [index, rows] : traces)
    if (!api_.store_.stage_import_trace(id, index, rows, max_trace_samples(config),
                                        store::unix_now()))
      throw invalid_import({{"/traces", "run " + std::to_string(index) + " would hold more than " +
                                            std::to_string(max_trace_samples(config)) +
                                            " trace samples (duration / trace_interval_s + 2)"}});
  if (commit.get<bool>()) {
    if (const auto missing = api_.store_.missing_import_runs(id, 100); !missing.empty()) {
      HttpError error(http::status::conflict,
                      "the import cannot be committed: " +
                          std::to_string(expected.size() - api_.store_.import_session(id)->runs_received) +
                          " of its " + std::to_string(expected.size()) + " runs are missing");
      error.extra["missing"] = missing;
      throw error;
    }
    std::int64_t experiment = 0;
    try {
      experiment = api_.store_.commit_import(id, expected, decode_staged_run, store::unix_now());
    } catch (const store::StoreError&) {
      // A concurrent commit of the same import won: answer with its experiment.
      const auto existing = api_.store_.experiment_of_plan(session->plan_id);
      if (!existing) throw;
      experiment = *existing;
    }
    spdlog::info("event=experiment_imported experiment={} runs={} scenario={} plan={}",
                 experiment, expected.size(), config.scenario, session->plan_id);
    const auto row = api_.store_.experiment(experiment);
    auto response = json_response(request_, http::status::created, experiment_text(*row, false));
    response.set(http::field::location, "/api/experiments/" + std::to_string(experiment));
    return response;
  }
  session = api_.store_.import_session(id);
  return json_response(request_, import_json(*session));
}

Reply Routes::get_experiment() {
  const auto id = id_at(2, "experiment");
  {
    std::shared_lock lock(api_.cache_mutex_);
    if (const auto it = api_.finished_experiment_cache_.find(id);
        it != api_.finished_experiment_cache_.end())
      return json_response(request_, http::status::ok, it->second);
  }
  const auto deletions = api_.cache_deletions();
  const auto row = api_.store_.experiment(id);
  if (!row) not_found("experiment " + std::to_string(id));
  std::string body = experiment_text(*row, true);
  if (is_terminal(row->status)) {
    if (api_.before_cache_fill_for_testing) api_.before_cache_fill_for_testing(id);
    std::unique_lock lock(api_.cache_mutex_);
    // Kept only if no delete came between the read and now: a GET racing the
    // DELETE of the same experiment must not put it back.
    if (api_.deletions_ == deletions) {
      if (api_.finished_experiment_cache_.size() >= 1024) api_.finished_experiment_cache_.clear();
      api_.finished_experiment_cache_[id] = body;
    }
  }
  return json_response(request_, http::status::ok, std::move(body));
}

Reply Routes::delete_experiment() {
  const auto id = id_at(2, "experiment");
  switch (api_.store_.delete_experiment(id)) {
    case store::DeleteOutcome::not_found:
      not_found("experiment " + std::to_string(id));
    case store::DeleteOutcome::still_running:
      throw HttpError(http::status::conflict,
                      "experiment " + std::to_string(id) +
                          " has running runs; cancel it first and delete it once it stopped");
    case store::DeleteOutcome::deleted:
      break;
  }
  {
    std::unique_lock lock(api_.cache_mutex_);
    ++api_.deletions_;
    api_.finished_experiment_cache_.erase(id);
    api_.finished_summary_cache_.erase(id);
  }
  spdlog::info("event=experiment_deleted experiment={}", id);
  Response response(http::status::no_content, request_.version());
  response.keep_alive(request_.keep_alive());
  response.prepare_payload();
  return response;
}

Reply Routes::cancel_experiment() {
  const auto id = id_at(2, "experiment");
  const auto result = api_.store_.cancel_experiment(id, store::unix_now());
  if (result.outcome == store::CancelOutcome::not_found)
    not_found("experiment " + std::to_string(id));
  if (result.outcome == store::CancelOutcome::already_finished) {
    HttpError error(http::status::conflict, "experiment " + std::to_string(id) +
                                                " already finished (" + result.status + ")");
    error.extra["experiment_status"] = result.status;
    throw error;
  }
  api_.workers_.cancel_runs(result.running_run_ids);
  spdlog::info("event=experiment_cancelled experiment={} running_runs={}", id,
               result.running_run_ids.size());
  const auto row = api_.store_.experiment(id);
  return json_response(request_, http::status::accepted, experiment_text(*row, false));
}

Reply Routes::experiment_runs() {
  const auto id = id_at(2, "experiment");
  if (!api_.store_.experiment(id)) not_found("experiment " + std::to_string(id));
  json runs = json::array();
  for (const auto& run : api_.store_.runs_of(id)) runs.push_back(run_summary(run, api_.workers_));
  return json_response(request_, json{{"experiment_id", id}, {"runs", runs}});
}

namespace {

// Rows and samples one piece of a streamed download reads from the store: a
// few hundred kilobytes of text at most (one checkpoint row of 1000 robots is
// about 4 KB; a trace row about 150 B).
constexpr std::size_t download_page_rows = 2048;

void append_results_csv_row(std::string& csv, std::int64_t experiment_id,
                            const store::ExperimentCheckpointRow& row) {
  append_number(csv, static_cast<long long>(experiment_id));
  csv.push_back(',');
  append_number(csv, static_cast<long long>(row.run_id));
  csv.push_back(',');
  append_number(csv, static_cast<long long>(row.robots));
  csv.push_back(',');
  append_number(csv, static_cast<long long>(row.repetition));
  csv.push_back(',');
  csv += std::to_string(row.seed);
  csv.push_back(',');
  append_number(csv, row.checkpoint.t_s);
  csv.push_back(',');
  append_number(csv, static_cast<long long>(row.checkpoint.collected));
  csv.push_back(',');
  append_number(csv, double(row.checkpoint.collected) / row.robots);
  csv.push_back(',');
  bool first = true;
  for (const auto& v : json::parse(row.checkpoint.per_robot_json)) {
    if (!first) csv.push_back(';');
    first = false;
    append_number(csv, v.get<long long>());
  }
  csv.push_back('\n');
}

// A trace row as a JSON array aligned with `chosen`: the CSV row is valid JSON
// except the behaviour, which needs quotes, and the flags, which are booleans.
void append_trace_json_row(std::string& out, std::string& line, const store::TraceRowData& row,
                           const std::vector<std::size_t>& chosen, std::size_t glands) {
  line.clear();
  append_trace_csv_row(line, row, chosen, glands);
  line.pop_back();
  out.push_back('[');
  std::size_t start = 0;
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    const auto end = std::min(line.find(',', start), line.size());
    if (i) out.push_back(',');
    const auto value = std::string_view(line).substr(start, end - start);
    if (chosen[i] == trace_column_behaviour)
      out += json(value).dump();
    else if (is_trace_flag_column(chosen[i]))
      out += value == "1" ? "true" : "false";
    else
      out += value.empty() ? "null" : value;
    start = end + 1;
  }
  out.push_back(']');
}

}  // namespace

Reply Routes::results_csv() {
  const auto id = id_at(2, "experiment");
  if (!api_.store_.experiment(id)) not_found("experiment " + std::to_string(id));
  auto head = streamed_head(request_, "text/csv; charset=utf-8");
  head.set(http::field::content_disposition,
           "attachment; filename=\"experiment-" + std::to_string(id) + "-results.csv\"");
  // Page by page after the last row sent, so memory stays one page whatever
  // the experiment's size.
  struct Download {
    bool header_sent = false;
    std::optional<store::ExperimentCheckpointCursor> after;
  };
  auto state = std::make_shared<Download>();
  auto& store = api_.store_;
  return Reply(std::move(head), [&store, id, state](std::string& out) {
    if (!state->header_sent) {
      state->header_sent = true;
      out +=
          "experiment_id,run_id,robots,repetition,seed,t_s,collected,collected_per_robot,"
          "per_robot\n";
    }
    const auto rows = store.experiment_checkpoints(id, state->after, download_page_rows);
    for (const auto& row : rows) append_results_csv_row(out, id, row);
    if (!rows.empty())
      state->after = {rows.back().robots, rows.back().repetition, rows.back().checkpoint.t_s};
    if (rows.size() == download_page_rows) return true;
    // A short page is the end, unless the experiment went away meanwhile.
    if (!store.experiment(id))
      throw std::runtime_error("experiment " + std::to_string(id) +
                               " was deleted during the download");
    return false;
  });
}

Reply Routes::get_run() {
  const auto id = id_at(2, "run");
  const auto run = api_.store_.run(id);
  if (!run) not_found("run " + std::to_string(id));
  json body = run_summary(*run, api_.workers_);
  json checkpoints = json::array();
  for (const auto& c : api_.store_.checkpoints(id))
    checkpoints.push_back(
        {{"t_s", c.t_s}, {"collected", c.collected}, {"per_robot", json::parse(c.per_robot_json)}});
  body["checkpoints"] = std::move(checkpoints);
  body["metrics"] = run->metrics_json ? json::parse(*run->metrics_json) : json(nullptr);
  body["gland_names"] = run->gland_names_json ? json::parse(*run->gland_names_json) : json::array();
  return json_response(request_, body);
}

Reply Routes::run_events() {
  const auto id = id_at(2, "run");
  if (!api_.store_.run(id)) not_found("run " + std::to_string(id));
  json events = json::array();
  for (const auto& e : api_.store_.events(id))
    events.push_back(
        {{"t_s", e.t_s}, {"robot", e.robot}, {"kind", e.kind}, {"success", e.success}});
  return json_response(request_, json{{"run_id", id}, {"events", events}});
}

Reply Routes::run_trace() {
  const auto id = id_at(2, "run");
  const auto run = api_.store_.run(id);
  if (!run) not_found("run " + std::to_string(id));
  const auto gland_names = run->gland_names_json
                               ? json::parse(*run->gland_names_json).get<std::vector<std::string>>()
                               : std::vector<std::string>{};
  const auto columns = trace_columns(gland_names);

  store::TraceQuery query;
  std::vector<Problem> problems;
  std::vector<std::size_t> chosen;
  bool csv = false;
  const auto& q = target_.query;
  if (const auto it = q.find("robot"); it != q.end()) {
    const auto v = parse_number(it->second);
    if (!v || *v < 0 || std::floor(*v) != *v || *v >= run->robots)
      problems.push_back(
          {"robot", "must be a robot index from 0 to " + std::to_string(run->robots - 1)});
    else
      query.robot = int(*v);
  }
  for (const char* bound : {"from_s", "to_s"})
    if (const auto it = q.find(bound); it != q.end()) {
      const auto v = parse_number(it->second);
      if (!v)
        problems.push_back({bound, "must be a number of seconds"});
      else
        (std::string_view(bound) == "from_s" ? query.from_s : query.to_s) = *v;
    }
  if (const auto it = q.find("format"); it != q.end()) {
    if (it->second == "csv")
      csv = true;
    else if (it->second != "json")
      problems.push_back({"format", "must be json or csv"});
  }
  if (const auto it = q.find("fields"); it != q.end() && !it->second.empty()) {
    chosen = {0, 1};  // t_s and robot always lead
    std::string_view rest = it->second;
    while (!rest.empty()) {
      const auto comma = rest.find(',');
      const std::string field(rest.substr(0, comma));
      rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
      const auto found = std::find(columns.begin(), columns.end(), field);
      if (found == columns.end())
        problems.push_back({"fields", "unknown trace field '" + field + "'"});
      else if (const auto index = std::size_t(found - columns.begin());
               std::find(chosen.begin(), chosen.end(), index) == chosen.end())
        chosen.push_back(index);
    }
  } else {
    for (std::size_t i = 0; i < columns.size(); ++i) chosen.push_back(i);
  }
  if (!problems.empty())
    throw HttpError(http::status::bad_request, "invalid trace query parameters", problems);

  // The end is fixed now: a trace still being written (a running run) is sent
  // up to its last sample at this moment.
  const auto last = api_.store_.last_trace_time(id, query);
  std::string prefix;
  if (csv) {
    for (std::size_t i = 0; i < chosen.size(); ++i) {
      if (i) prefix.push_back(',');
      prefix += columns[chosen[i]];
    }
    prefix.push_back('\n');
  } else {
    json header = {{"run_id", id}, {"gland_names", gland_names}, {"columns", json::array()}};
    for (const auto index : chosen) header["columns"].push_back(columns[index]);
    // Rows are arrays aligned with "columns", written directly for speed.
    prefix = header.dump();
    prefix.pop_back();
    prefix += ",\"rows\":[";
  }
  auto head = streamed_head(request_, csv ? "text/csv; charset=utf-8" : "application/json");
  struct Download {
    std::string prefix;
    std::optional<double> after;
    bool first_row = true;
    std::string line;
  };
  auto state = std::make_shared<Download>();
  state->prefix = std::move(prefix);
  if (last) query.to_s = *last;
  // Samples per piece: about download_page_rows rows.
  const std::size_t rows_per_sample = query.robot ? 1 : std::size_t(std::max(1, run->robots));
  const std::size_t samples = std::max<std::size_t>(1, download_page_rows / rows_per_sample);
  auto& store = api_.store_;
  return Reply(std::move(head), [&store, id, query, last, csv, chosen, samples, state,
                                 glands = gland_names.size()](std::string& out) {
    if (!state->prefix.empty()) out = std::exchange(state->prefix, {});
    if (last && (!state->after || *state->after < *last)) {
      const auto read = store.for_each_trace_page(
          id, query, state->after, samples, [&](const store::TraceRowData& row) {
            if (csv) return append_trace_csv_row(out, row, chosen, glands);
            if (!state->first_row) out.push_back(',');
            state->first_row = false;
            append_trace_json_row(out, state->line, row, chosen, glands);
          });
      // No sample before the end fixed at the start: the trace went away (its
      // run deleted, or put back in the queue and started again).
      if (!read)
        throw std::runtime_error("the trace of run " + std::to_string(id) +
                                 " was removed during the download (run deleted or requeued)");
      state->after = read;
      if (*read < *last) return true;
    }
    if (!csv) out += "]}";
    return false;
  });
}

Reply Routes::run_world() {
  const auto id = id_at(2, "run");
  if (!api_.store_.run(id)) not_found("run " + std::to_string(id));
  const auto world = api_.store_.run_world(id);
  if (!world) not_found("the world of run " + std::to_string(id) + " (it has not run yet)");
  return json_response(request_, http::status::ok, *world);
}

Reply Routes::list_scenarios() {
  json list = json::array();
  for (const auto& name : sim::builtin_scenario_names()) {
    json entry = {{"name", name}, {"link", "/api/scenarios/" + name}};
    if (const auto scenario = sim::find_builtin_scenario(name)) {
      const auto& document = sim::scenario_document(*scenario);
      if (document.contains("description")) entry["description"] = document["description"];
    }
    list.push_back(std::move(entry));
  }
  return json_response(request_, json{{"scenarios", list}});
}

Reply Routes::get_scenario() {
  const auto& name = target_.segments[2];
  const auto scenario = sim::find_builtin_scenario(name);
  if (!scenario) not_found("scenario '" + name + "'");
  json body = sim::scenario_document(*scenario);
  if (body.is_object() && !body.contains("name")) body["name"] = name;
  return json_response(request_, body);
}

Reply Routes::default_params() {
  return json_response(request_, controller::default_params_json());
}

Reply Routes::params_schema() {
  return json_response(request_, controller::params_schema());
}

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

Reply Routes::openapi() {
  const auto document = find_embedded(data::embedded_files(), "openapi.json");
  if (!document) not_found("the OpenAPI document");
  return json_response(request_, http::status::ok, std::string(*document));
}

Reply Routes::metrics() {
  if (api_.metrics_.need_token) require_token();
  return json_response(request_, http::status::ok, api_.metrics_.metrics->scrape(api_.store_),
                       metrics_content_type);
}

// --- Api -----------------------------------------------------------------------------------

const char* const cors_exposed_headers = "Location, Content-Disposition, WWW-Authenticate, Allow";

Api::Api(store::Store& store, WorkerPool& workers, ApiOptions options, MetricsEndpoint metrics)
    : store_(store),
      workers_(workers),
      options_(std::move(options)),
      metrics_(std::move(metrics)),
      static_files_(options_.web_root),
      request_log_(spdlog::get(request_logger_name)) {
  if (!request_log_) request_log_ = spdlog::default_logger();
  if (!metrics_.metrics) metrics_.metrics = std::make_shared<Metrics>();
}

Reply Api::route(const Request& request, std::string_view& endpoint) {
  try {
    if (!options_.cors_origin.empty() && request.method() == http::verb::options) {
      // A preflight: answered for the API's endpoints only, with their methods.
      const Target target = parse_target(request.target());
      const auto endpoint = endpoint_of(target.segments);
      if (endpoint.empty()) not_found("the endpoint '" + target.path + "'");
      Response response(http::status::no_content, request.version());
      response.set(http::field::access_control_allow_methods, methods_of(endpoint));
      response.set(http::field::access_control_allow_headers, "Authorization, Content-Type");
      response.set(http::field::access_control_max_age, "600");
      response.keep_alive(request.keep_alive());
      response.prepare_payload();
      return response;
    }
    if (request.body().size() > max_body_bytes)
      throw HttpError(
          http::status::payload_too_large,
          "the request body is larger than " + std::to_string(max_body_bytes) + " bytes");
    const Target target = parse_target(request.target());
    return Routes(*this, request, target, endpoint).dispatch();
  } catch (const HttpError& error) {
    return problem_response(request, error);
  } catch (const store::StoreError& error) {
    spdlog::error("event=store_error target={} error=\"{}\"", std::string(request.target()),
                  error.what());
    return problem_response(request, HttpError(http::status::service_unavailable,
                                               std::string("database error: ") + error.what()));
  } catch (const std::exception& error) {
    spdlog::error("event=handler_error target={} error=\"{}\"", std::string(request.target()),
                  error.what());
    return problem_response(request, HttpError(http::status::internal_server_error, error.what()));
  }
}

std::uint64_t Api::cache_deletions() {
  std::shared_lock lock(cache_mutex_);
  return deletions_;
}

std::vector<std::pair<std::string, std::string>> Api::routes() {
  std::vector<std::pair<std::string, std::string>> routes;
  for (const auto& route : Routes::table())
    routes.emplace_back(std::string(http::to_string(route.verb)), std::string(route.path));
  return routes;
}

Reply Api::reply(const Request& request) {
  const auto start = std::chrono::steady_clock::now();
  std::string_view endpoint;
  Reply reply = route(request, endpoint);
  Response& response = reply.response;
  if (!options_.cors_origin.empty()) {
    // Only the configured origin is told it may read the answer.
    response.set(http::field::vary, "Origin");
    if (request[http::field::origin] == options_.cors_origin) {
      response.set(http::field::access_control_allow_origin, options_.cors_origin);
      response.set(http::field::access_control_expose_headers, cors_exposed_headers);
    }
  }
  if (request.method() == http::verb::head) {
    if (reply.body_source) {
      // The length of a streamed body is not known before it is read.
      reply.body_source = nullptr;
      response.chunked(true);
    } else if (!response.body().empty()) {
      const auto size = response.body().size();
      response.body().clear();
      response.content_length(size);
    }
  }
  // For a streamed body this times the head (the first page is read as it is sent).
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto target = request.target();
  const std::string_view path(target.data(), std::min(target.size(), target.find('?')));
  if (endpoint.empty())
    endpoint = path == "/api" || path.starts_with("/api/") ? "unmatched" : "static";
  metrics_.metrics->observe_request(std::string_view(request.method_string()), endpoint,
                                    response.result_int(), seconds);
  // Access lines are debug-level: only with --access-log FILE or at debug.
  request_log_->debug("event=request method={} path={} status={} ms={:.3f}",
                      std::string_view(request.method_string()), path, response.result_int(),
                      seconds * 1000);
  return reply;
}

Response Api::handle(const Request& request) {
  Reply answer = reply(request);
  if (!answer.body_source) return std::move(answer.response);
  // The whole body at once, as the HTTP server would send it piece by piece.
  std::string& body = answer.response.body();
  std::string piece;
  for (bool more = true; more;) {
    piece.clear();
    more = answer.body_source(piece);
    body += piece;
  }
  answer.response.chunked(false);
  answer.response.prepare_payload();
  return std::move(answer.response);
}

}  // namespace endoswarm::service

#include "service/api.hpp"

#include <spdlog/spdlog.h>

#include <charconv>
#include <chrono>
#include <cmath>

#include "service/bearer.hpp"
#include "service/json_body.hpp"
#include "service/routes.hpp"
#include "service/static_files.hpp"

namespace endoswarm::service {

using nlohmann::json;

// --- helpers the route files share ---------------------------------------------------------

RequestTarget parse_target(std::string_view target) {
  RequestTarget parsed;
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

HttpError invalid_fields(const std::string& what, std::vector<Problem> problems) {
  const auto n = problems.size();
  return HttpError(
      http::status::unprocessable_entity,
      "the " + what + " has " + std::to_string(n) + (n == 1 ? " invalid field" : " invalid fields"),
      std::move(problems));
}

Response json_response(const Request& request, http::status status, std::string body,
                       std::string_view content_type) {
  Response response(status, request.version());
  response.set(http::field::content_type, content_type);
  response.body() = std::move(body);
  response.keep_alive(request.keep_alive());
  response.prepare_payload();
  return response;
}

Response json_response(const Request& request, const json& body, http::status status) {
  return json_response(request, status, body.dump());
}

Response streamed_head(const Request& request, std::string_view content_type) {
  Response response(http::status::ok, request.version());
  response.set(http::field::content_type, content_type);
  response.keep_alive(request.keep_alive());
  return response;
}

namespace {

bool is_json_media_type(std::string_view content_type) {
  const auto semicolon = content_type.find(';');
  std::string media(content_type.substr(0, semicolon));
  while (!media.empty() && media.back() == ' ') media.pop_back();
  for (auto& c : media) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return media == "application/json";
}

}  // namespace

// --- routing -------------------------------------------------------------------------------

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

// The body as JSON (Api::route has refused one over max_body_bytes already).
json Routes::request_json() {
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
      const RequestTarget target = parse_target(request.target());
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
    const RequestTarget target = parse_target(request.target());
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

void Api::keep_rendered(RenderedCache& cache, std::size_t capacity, std::int64_t id,
                        std::string text, std::uint64_t deletions) {
  if (before_cache_fill_for_testing) before_cache_fill_for_testing(id);
  std::unique_lock lock(cache_mutex_);
  if (deletions_ != deletions) return;
  if (cache.size() >= capacity && !cache.contains(id)) cache.erase(cache.begin());
  cache[id] = std::move(text);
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

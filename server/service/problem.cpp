#include "service/problem.hpp"

namespace endoswarm::service {

Response problem_response(const Request& request, const HttpError& error) {
  nlohmann::json body = {
      {"type", "about:blank"},
      {"title", std::string(http::obsolete_reason(error.status()))},
      {"status", static_cast<int>(error.status())},
      {"detail", error.what()},
      {"instance", std::string(request.target())},
  };
  if (!error.errors().empty()) {
    auto& list = body["errors"] = nlohmann::json::array();
    for (const auto& problem : error.errors())
      list.push_back({{"path", problem.path}, {"message", problem.message}});
  }
  for (const auto& [key, value] : error.extra.items()) body[key] = value;
  Response response(error.status(), request.version());
  response.set(http::field::content_type, "application/problem+json");
  for (const auto& [name, value] : error.headers) response.set(name, value);
  // The target and messages may quote request bytes that are not UTF-8 (a
  // path such as /%ff is fine, a raw 0xFF byte is not): replace them rather than
  // let dump() throw — from a catch block, which ended the process.
  response.body() = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  response.keep_alive(request.keep_alive());
  response.prepare_payload();
  return response;
}

}  // namespace endoswarm::service

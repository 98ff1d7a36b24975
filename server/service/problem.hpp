// RFC 9457 problem details (application/problem+json): the one error format of
// the API. Handlers throw HttpError; the router turns it into a response.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "endoswarm/core/problems.hpp"
#include "service/http_types.hpp"

namespace endoswarm::service {

class HttpError : public std::runtime_error {
 public:
  HttpError(http::status status, std::string detail, std::vector<Problem> errors = {})
      : std::runtime_error(detail), status_(status), errors_(std::move(errors)) {}

  http::status status() const noexcept { return status_; }
  const std::vector<Problem>& errors() const noexcept { return errors_; }
  /// Extra members of the problem object (e.g. "position" of a JSON syntax error).
  nlohmann::json extra = nlohmann::json::object();
  /// Extra headers, e.g. Allow for 405 and WWW-Authenticate for 401.
  std::vector<std::pair<std::string, std::string>> headers;

 private:
  http::status status_;
  std::vector<Problem> errors_;
};

/// The problem+json response for `error`, answering `request`.
Response problem_response(const Request& request, const HttpError& error);

}  // namespace endoswarm::service

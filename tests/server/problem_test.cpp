// problem_response: the RFC 9457 problem+json answer to an HttpError, with its
// errors list, extra members and headers, for bytes that are not UTF-8 too.
#include "service/problem.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace endoswarm::service {
namespace {

using nlohmann::json;

TEST(ProblemResponse, IsProblemJsonNamingStatusTitleDetailAndTarget) {
  Request request(http::verb::get, "/api/runs/99?fields=x", 11);
  const auto response = problem_response(request, HttpError(http::status::not_found, "no run 99"));
  EXPECT_EQ(response.result_int(), 404);
  EXPECT_EQ(response.version(), 11);
  EXPECT_EQ(response[http::field::content_type], "application/problem+json");
  EXPECT_EQ(json::parse(response.body()), json({{"type", "about:blank"},
                                                {"title", "Not Found"},
                                                {"status", 404},
                                                {"detail", "no run 99"},
                                                {"instance", "/api/runs/99?fields=x"}}));
  EXPECT_EQ(response[http::field::content_length], std::to_string(response.body().size()));
}

TEST(ProblemResponse, ListsErrorsAddsExtraMembersAndHeaders) {
  Request request(http::verb::post, "/api/experiments", 11);
  HttpError error(http::status::unprocessable_entity, "the experiment has 2 invalid fields",
                  {{"/seed", "must be a whole number"}, {"/speed", "must be a number"}});
  error.extra = {{"position", 23}};
  error.headers = {{"Allow", "GET, POST"}, {"Retry-After", "5"}};
  const auto response = problem_response(request, error);
  const auto body = json::parse(response.body());
  EXPECT_EQ(body["status"], 422);
  EXPECT_EQ(body["title"], "Unprocessable Entity");
  EXPECT_EQ(body["errors"], json::parse(R"([{"path":"/seed","message":"must be a whole number"},
                                            {"path":"/speed","message":"must be a number"}])"));
  EXPECT_EQ(body["position"], 23);
  EXPECT_EQ(response["Allow"], "GET, POST");
  EXPECT_EQ(response["Retry-After"], "5");
}

TEST(ProblemResponse, HasNoErrorsMemberWhenThereAreNone) {
  Request request(http::verb::delete_, "/api/experiments/1", 11);
  const auto response = problem_response(request, HttpError(http::status::conflict, "running"));
  EXPECT_FALSE(json::parse(response.body()).contains("errors"));
}

TEST(ProblemResponse, KeepsTheConnectionAliveOnlyWhenTheRequestDoes) {
  Request keep(http::verb::get, "/x", 11);
  Request close(http::verb::get, "/x", 11);
  close.keep_alive(false);
  Request old(http::verb::get, "/x", 10);
  const HttpError error(http::status::bad_request, "bad");
  EXPECT_TRUE(problem_response(keep, error).keep_alive());
  EXPECT_FALSE(problem_response(close, error).keep_alive());
  EXPECT_FALSE(problem_response(old, error).keep_alive());
  EXPECT_EQ(problem_response(old, error).version(), 10);
}

// A raw 0xFF byte in the target or the detail becomes U+FFFD instead of throwing.
TEST(ProblemResponse, ReplacesBytesThatAreNotUtf8) {
  Request request(http::verb::get, "/api/\xff", 11);
  const auto response =
      problem_response(request, HttpError(http::status::not_found, "no route /api/\xff"));
  const auto body = json::parse(response.body());
  EXPECT_EQ(body["instance"], "/api/\xEF\xBF\xBD");
  EXPECT_EQ(body["detail"], "no route /api/\xEF\xBF\xBD");
}

}  // namespace
}  // namespace endoswarm::service

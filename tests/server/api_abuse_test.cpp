// Hostile and absurd input through Api::handle (issue 8): every mutating
// endpoint refuses a missing or wrong token and changes nothing, experiments
// right at the limits are accepted and one past them refused, bytes that are not
// UTF-8 and documents nested 150 000 deep are answered with a problem, never a
// crash.
#include <gmock/gmock.h>

#include <boost/algorithm/string/case_conv.hpp>
#include <string>

#include "api_test_support.hpp"

namespace endoswarm::service::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

class Abuse : public ApiFixture {};

class AbuseWithToken : public ApiFixture {
 protected:
  AbuseWithToken() : ApiFixture([] {
    ApiOptions options;
    options.token = "s3cret-token";
    return options;
  }()) {}
};

// The mutating operations come from the OpenAPI document, which another test
// keeps equal to the router's table: a new endpoint is covered without editing this.
TEST_F(AbuseWithToken, EveryMutatingEndpointRefusesAMissingOrWrongTokenAndChangesNothing) {
  ASSERT_EQ(post("/api/experiments", valid_request(), "Bearer s3cret-token").result_int(), 201);
  const auto before = get("/api/experiments/1/runs").body();
  const auto openapi = json_of(get("/api/openapi.json"));
  int mutating = 0;
  for (const auto& [path_template, operations] : openapi["paths"].items()) {
    std::string path = path_template;
    for (const auto& [name, value] : {std::pair{"{id}", "1"}, std::pair{"{name}", "world1"}})
      if (const auto at = path.find(name); at != std::string::npos)
        path.replace(at, std::string(name).size(), value);
    for (const auto& [method, operation] : operations.items()) {
      const auto verb = http::string_to_verb(boost::algorithm::to_upper_copy(method));
      if (verb == http::verb::get || verb == http::verb::head || verb == http::verb::unknown)
        continue;
      ++mutating;
      const auto body = verb == http::verb::post ? valid_request().dump() : std::string();
      SCOPED_TRACE(method + " " + path);
      const auto missing = call(verb, path, body);
      EXPECT_EQ(missing.result_int(), 401) << missing.body();
      EXPECT_EQ(missing[http::field::content_type], "application/problem+json");
      EXPECT_EQ(call(verb, path, body, "application/json", "Bearer s3cret-tokeX").result_int(),
                403);
      EXPECT_EQ(call(verb, path, body, "application/json", "Basic czNjcmV0LXRva2Vu").result_int(),
                401);
    }
  }
  EXPECT_GE(mutating, 3);  // create, cancel, delete at least
  EXPECT_EQ(experiments_stored(), 1);
  EXPECT_EQ(get("/api/experiments/1/runs").body(), before);
  EXPECT_EQ(json_of(get("/api/experiments/1"))["status"], "queued");
}

TEST_F(Abuse, ExperimentsRightAtTheLimitsAreAcceptedAndOnePastRefused) {
  // 10 counts x 1000 runs = 10 000 runs, the most one experiment may have (on
  // the 1000-robot world: world1 has start places for 8).
  json body = {{"name", std::string(200, 'n')},
               {"scenario", "large1000"},
               {"robot_counts", {1, 2, 3, 4, 5, 6, 7, 8, 9, 10}},
               {"runs_per_count", 1000},
               {"duration_s", 1},
               {"checkpoints_s", {1}}};
  const auto created = post("/api/experiments", body);
  ASSERT_EQ(created.result_int(), 201) << created.body();
  EXPECT_EQ(json_of(created)["progress"]["runs_total"], 10000);
  EXPECT_EQ(store_.queue_stats().queued, 10000);

  body["runs_per_count"] = 1001;
  EXPECT_THAT(error_paths(json_of(post("/api/experiments", body))),
              ::testing::ElementsAre("/runs_per_count"));
  body["runs_per_count"] = 1;
  body["name"] = std::string(201, 'n');
  EXPECT_THAT(error_paths(json_of(post("/api/experiments", body))),
              ::testing::ElementsAre("/name"));

  // 1000 robots (the most) for a day (the longest duration) on the 1000-robot world.
  const json largest = {{"scenario", "large1000"},
                        {"robot_counts", {1000}},
                        {"runs_per_count", 1},
                        {"duration_s", 86400},
                        {"checkpoints_s", {86400}}};
  EXPECT_EQ(post("/api/experiments", largest).result_int(), 201);
  auto too_long = largest;
  too_long["duration_s"] = 86400.5;
  too_long["checkpoints_s"] = {86400};
  EXPECT_THAT(error_paths(json_of(post("/api/experiments", too_long))),
              ::testing::ElementsAre("/duration_s"));
  auto too_many = largest;
  too_many["robot_counts"] = {1001};
  EXPECT_THAT(error_paths(json_of(post("/api/experiments", too_many))),
              ::testing::Contains("/robot_counts/0"));
  EXPECT_EQ(experiments_stored(), 2);
}

TEST_F(Abuse, UnknownFieldsAreRejectedWithTheirPaths) {
  auto body = valid_request();
  body["robot_count"] = 3;  // a typo of robot_counts
  body["extra"] = {{"nested", true}};
  const auto response = post("/api/experiments", body);
  EXPECT_EQ(response.result_int(), 422);
  EXPECT_THAT(error_paths(json_of(response)),
              ::testing::UnorderedElementsAre("/robot_count", "/extra"));
  auto params = valid_request();
  params["params"] = {{"wandr", {{"speed_fraction", 0.5}}}};
  EXPECT_THAT(error_paths(json_of(post("/api/experiments", params))),
              ::testing::ElementsAre("/params/wandr"));
  EXPECT_EQ(experiments_stored(), 0);
}

TEST_F(Abuse, BytesThatAreNotUtf8GetAProblemNotACrash) {
  // In the body: malformed JSON (RFC 8259 text is UTF-8).
  const auto body = call(http::verb::post, "/api/experiments",
                         std::string(R"({"scenario":"world)") + "\xff\xfe" + R"("})");
  EXPECT_EQ(body.result_int(), 400);
  EXPECT_THAT(json_of(body)["detail"].get<std::string>(), HasSubstr("malformed JSON"));
  // In the path and the query, which problem+json quotes back: the bytes are
  // replaced (U+FFFD), the answer is valid JSON. This used to throw from dump().
  for (const std::string target :
       {"/\xff", "/api/runs/\xc3", "/api/experiments?status=\xff\xfe", "/api/nope/\xed\xa0\x80"}) {
    SCOPED_TRACE(::testing::PrintToString(target));
    const auto response = get(target);
    EXPECT_GE(response.result_int(), 400);
    EXPECT_LT(response.result_int(), 500);
    const auto problem = json::parse(response.body(), nullptr, false);
    ASSERT_FALSE(problem.is_discarded()) << response.body();
    EXPECT_THAT(problem["instance"].get<std::string>(), HasSubstr("\xef\xbf\xbd"));
  }
  EXPECT_EQ(get("/api/health").result_int(), 200);
}

TEST_F(Abuse, DeeplyNestedJsonIsRefusedWithoutRecursion) {
  constexpr int depth = 150000;  // 900 kB of {"a": ... } fits in the body limit
  std::string nested_params = R"({"scenario":"world1","robot_counts":[1],"runs_per_count":1,)"
                              R"("duration_s":10,"checkpoints_s":[10],"params":)";
  for (int i = 0; i < depth; ++i) nested_params += R"({"a":)";
  nested_params += "1";
  nested_params += std::string(depth, '}');
  nested_params += "}";
  ASSERT_LT(nested_params.size(), max_body_bytes);
  // This overflowed a network thread's stack (merge_patch and dump recurse).
  const auto response = call(http::verb::post, "/api/experiments", nested_params);
  EXPECT_EQ(response.result_int(), 422) << response.body().substr(0, 300);
  EXPECT_THAT(json_of(response)["errors"][0]["message"].get<std::string>(),
              HasSubstr("nested more than 32 levels"));

  const std::string arrays = std::string(400000, '[') + std::string(400000, ']');
  EXPECT_EQ(call(http::verb::post, "/api/experiments", arrays).result_int(), 422);
  // 32 levels are fine (the params then fail validation as unknown fields, not depth).
  json shallow = 1;
  for (int i = 0; i < 30; ++i) shallow = json{{"a", shallow}};
  auto request = valid_request();
  request["params"] = shallow;
  const auto problem = json_of(post("/api/experiments", request));
  EXPECT_THAT(error_paths(problem), ::testing::ElementsAre("/params/a"));
  EXPECT_EQ(experiments_stored(), 0);
}

}  // namespace
}  // namespace endoswarm::service::testing

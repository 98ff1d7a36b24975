// GET /api/params/schema: a JSON Schema of the controller parameters whose
// limits are the ones experiments are validated against.
#include <gmock/gmock.h>

#include <cmath>
#include <functional>
#include <regex>

#include "api_test_support.hpp"

namespace endoswarm::service::testing {
namespace {

using nlohmann::json;

// The JSON Schema keywords the parameter schema uses, checked structurally:
// type, const, enum, minimum, maximum, minItems, maxItems, items, properties,
// required, additionalProperties, pattern, oneOf. Returns the failures as
// "pointer: reason".
class SchemaCheck {
 public:
  std::vector<std::string> failures;

  void check(const json& schema, const json& value, const std::string& path) {
    if (schema.contains("type") && !has_type(schema["type"], value))
      fail(path, "is not of type " + schema["type"].dump());
    if (schema.contains("const") && value != schema["const"])
      fail(path, "is not " + schema["const"].dump());
    if (schema.contains("enum")) {
      bool found = false;
      for (const auto& option : schema["enum"]) found = found || option == value;
      if (!found) fail(path, "is none of " + schema["enum"].dump());
    }
    if (value.is_number()) {
      const double number = value.get<double>();
      if (schema.contains("minimum") && number < schema["minimum"].get<double>())
        fail(path, "is under its minimum");
      if (schema.contains("maximum") && number > schema["maximum"].get<double>())
        fail(path, "is over its maximum");
    }
    if (value.is_string() && schema.contains("pattern") &&
        !std::regex_search(value.get<std::string>(),
                           std::regex(schema["pattern"].get<std::string>())))
      fail(path, "does not match " + schema["pattern"].get<std::string>());
    if (value.is_array()) {
      if (schema.contains("minItems") && value.size() < schema["minItems"].get<std::size_t>())
        fail(path, "has too few items");
      if (schema.contains("maxItems") && value.size() > schema["maxItems"].get<std::size_t>())
        fail(path, "has too many items");
      if (schema.contains("items"))
        for (std::size_t i = 0; i < value.size(); ++i)
          check(schema["items"], value[i], path + "/" + std::to_string(i));
    }
    if (value.is_object()) {
      for (const auto& key : schema.value("required", json::array()))
        if (!value.contains(key.get<std::string>()))
          fail(path + "/" + key.get<std::string>(), "is required");
      const json properties = schema.value("properties", json::object());
      for (const auto& [key, inner] : value.items()) {
        if (properties.contains(key)) {
          check(properties[key], inner, path + "/" + key);
        } else if (schema.contains("additionalProperties")) {
          const auto& extra = schema["additionalProperties"];
          if (extra == false) fail(path + "/" + key, "is not allowed");
          if (extra.is_object()) check(extra, inner, path + "/" + key);
        }
      }
    }
    if (schema.contains("oneOf")) {
      int matching = 0;
      for (const auto& option : schema["oneOf"]) {
        SchemaCheck inner;
        inner.check(option, value, path);
        matching += inner.failures.empty() ? 1 : 0;
      }
      if (matching != 1) fail(path, "matches " + std::to_string(matching) + " of oneOf");
    }
  }

 private:
  void fail(const std::string& path, const std::string& reason) {
    failures.push_back(path + ": " + reason);
  }
  static bool has_type(const json& type, const json& value) {
    if (type.is_array()) {
      for (const auto& t : type)
        if (has_type(t, value)) return true;
      return false;
    }
    const auto name = type.get<std::string>();
    if (name == "object") return value.is_object();
    if (name == "array") return value.is_array();
    if (name == "string") return value.is_string();
    if (name == "number") return value.is_number();
    if (name == "integer")
      return value.is_number_integer() ||
             (value.is_number_float() && std::floor(value.get<double>()) == value.get<double>());
    if (name == "boolean") return value.is_boolean();
    if (name == "null") return value.is_null();
    return false;
  }
};

class ParamsSchema : public ApiFixture {
 protected:
  json schema_ = json_of(get("/api/params/schema"));
  json defaults_ = json_of(get("/api/params/default"));

  // The 422's errors for an experiment with these params overrides.
  json problems_with(const json& overrides) {
    auto body = valid_request();
    body["params"] = overrides;
    const auto response = post("/api/experiments", body);
    EXPECT_EQ(response.result_int(), 422) << overrides.dump() << " " << response.body();
    return json_of(response).value("errors", json::array());
  }
};

TEST_F(ParamsSchema, IsADraft2020ObjectSchemaOfEveryTopLevelField) {
  const auto response = get("/api/params/schema");
  EXPECT_EQ(response.result_int(), 200);
  EXPECT_EQ(response[http::field::content_type], "application/json");
  EXPECT_EQ(schema_["$schema"], "https://json-schema.org/draft/2020-12/schema");
  EXPECT_EQ(schema_["type"], "object");
  EXPECT_EQ(schema_["additionalProperties"], false);
  for (const auto& [key, value] : defaults_.items())
    EXPECT_TRUE(schema_["properties"].contains(key)) << key;
  const auto& glands = schema_["properties"]["glands"];
  EXPECT_EQ(glands["type"], "array");
  EXPECT_EQ(glands["minItems"], 1);
  EXPECT_EQ(glands["maxItems"], 8);
  const auto& gland = glands["items"]["properties"];
  EXPECT_EQ(gland["alpha"]["minimum"], 0.0);
  EXPECT_FALSE(gland["alpha"].contains("maximum"));  // unbounded
  EXPECT_EQ(gland["beta"]["minimum"], 0.0);
  EXPECT_EQ(gland["beta"]["maximum"], 1.0);
  const auto& pickup = schema_["properties"]["faps"]["properties"]["pickup"]["properties"];
  EXPECT_EQ(pickup["success_probability"]["minimum"], 0.0);
  EXPECT_EQ(pickup["success_probability"]["maximum"], 1.0);
  const auto& wander = schema_["properties"]["wander"]["properties"];
  EXPECT_EQ(wander["look_around_every_s"]["maximum"], 3600.0);
}

TEST_F(ParamsSchema, EveryNumberHasATitleADescriptionAndAMinimum) {
  int numbers = 0;
  std::function<void(const json&, const std::string&)> walk = [&](const json& node,
                                                                  const std::string& path) {
    if (node.is_object()) {
      // Every parameter, not a weight matrix's cells or the constant
      // concentration of each gland (an object keyed by gland name).
      const bool cell =
          path.size() >= 12 && path.compare(path.size() - 12, 12, "/items/items") == 0;
      if (node.value("type", json()) == "number" && !cell &&
          path.find("/additionalProperties") == std::string::npos) {
        ++numbers;
        EXPECT_TRUE(node.contains("title")) << path;
        EXPECT_TRUE(node.contains("description")) << path;
        EXPECT_TRUE(node.contains("minimum")) << path;
      }
      for (const auto& [key, inner] : node.items()) walk(inner, path + "/" + key);
    } else if (node.is_array()) {
      for (std::size_t i = 0; i < node.size(); ++i) walk(node[i], path + "/" + std::to_string(i));
    }
  };
  walk(schema_, "");
  EXPECT_GE(numbers, 30);
}

TEST_F(ParamsSchema, TheDefaultParametersValidate) {
  SchemaCheck check;
  check.check(schema_, defaults_, "");
  EXPECT_THAT(check.failures, ::testing::IsEmpty());
  // Every gland is in the array, each with alpha and beta inside their range.
  ASSERT_EQ(defaults_["glands"].size(), 6u);
  for (const auto& gland : defaults_["glands"]) {
    EXPECT_TRUE(gland["alpha"].is_number()) << gland["name"];
    EXPECT_TRUE(gland["beta"].is_number()) << gland["name"];
  }
}

TEST_F(ParamsSchema, ItCatchesWhatTheServerRefuses) {
  auto broken = defaults_;
  broken["glands"][2]["beta"] = 1.5;
  broken["faps"]["drop"]["success_probability"] = -0.1;
  broken["wander"]["forward_fraction"] = "fast";
  broken["wander"]["wandr"] = 1;
  SchemaCheck check;
  check.check(schema_, broken, "");
  EXPECT_THAT(check.failures, ::testing::UnorderedElementsAre(
                                  "/glands/2/beta: is over its maximum",
                                  "/faps/drop/success_probability: is under its minimum",
                                  "/wander/forward_fraction: is not of type \"number\"",
                                  "/wander/wandr: is not allowed"));
}

TEST_F(ParamsSchema, ItsLimitsAreTheOnesExperimentsAreCheckedAgainst) {
  // Just past each bound of the wander, approach and fixed-action-pattern
  // numbers and of every gland's alpha and beta, an experiment is a 422 at
  // that field; at the bound it is accepted.
  std::vector<std::pair<std::string, std::vector<std::string>>> groups = {
      {"wander", {"wander"}},
      {"approach", {"approach"}},
      {"faps/pickup", {"faps", "pickup"}},
      {"faps/drop", {"faps", "drop"}},
      {"faps/recharge", {"faps", "recharge"}}};
  int checked = 0;
  for (const auto& [name, keys] : groups) {
    json node = schema_;
    for (const auto& key : keys) node = node["properties"][key];
    for (const auto& [field, limits] : node["properties"].items()) {
      for (const char* bound : {"minimum", "maximum"}) {
        if (!limits.contains(bound)) continue;
        const double limit = limits[bound].get<double>();
        const double past = std::string(bound) == "minimum" ? limit - 1e-3 : limit + 1e-3;
        json overrides;
        json* at = &overrides;
        for (const auto& key : keys) at = &(*at)[key];
        (*at)[field] = past;
        const auto problems = problems_with(overrides);
        bool named = false;
        for (const auto& p : problems)
          named = named || p["path"] == "/params/" + name + "/" + field;
        EXPECT_TRUE(named) << name << "/" << field << " at " << past << ": " << problems.dump();
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 30);

  const auto& gland = schema_["properties"]["glands"]["items"]["properties"];
  for (std::size_t g = 0; g < defaults_["glands"].size(); ++g) {
    auto glands = defaults_["glands"];
    glands[g]["beta"] = gland["beta"]["maximum"].get<double>() + 1e-3;
    glands[g]["alpha"] = gland["alpha"]["minimum"].get<double>() - 1e-3;
    const auto problems = problems_with({{"glands", glands}});
    ASSERT_EQ(problems.size(), 2u) << problems.dump();
    EXPECT_EQ(problems[0]["path"], "/params/glands/" + std::to_string(g) + "/alpha");
    EXPECT_EQ(problems[1]["path"], "/params/glands/" + std::to_string(g) + "/beta");
  }
  auto body = valid_request();
  auto glands = defaults_["glands"];
  glands[0]["beta"] = gland["beta"]["maximum"];
  body["params"] = {{"glands", glands}, {"faps", {{"pickup", {{"success_probability", 1.0}}}}}};
  EXPECT_EQ(post("/api/experiments", body).result_int(), 201);
}

}  // namespace
}  // namespace endoswarm::service::testing

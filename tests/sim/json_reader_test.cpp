// The scenario reader's field checks (sim/src/json_reader.hpp): each accepts
// what its type and range allow, reports everything else at its JSON pointer
// with its message, and keeps every problem of a document.
#include "json_reader.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>

namespace endoswarm::sim {
namespace {

using nlohmann::json;

std::vector<Problem> one_problem(std::string path, std::string message) {
  return {{std::move(path), std::move(message)}};
}

TEST(JsonReader, ObjectReportsUnknownAndMissingKeys) {
  JsonReader r;
  EXPECT_TRUE(r.object(json{{"a", 1}, {"zz", 2}}, "/arena", {"a", "b"}, {"a", "b"}));
  EXPECT_EQ(r.problems, (std::vector<Problem>{{"/arena/zz", "unknown field"},
                                              {"/arena/b", "is required"}}));
  JsonReader top;
  EXPECT_FALSE(top.object(json::array(), "", {}, {}));
  EXPECT_EQ(top.problems, one_problem("/", "must be an object"));
  JsonReader ok;
  EXPECT_TRUE(ok.object(json{{"b", 1}}, "/x", {"a", "b"}, {"b"}));
  EXPECT_TRUE(ok.problems.empty());
}

TEST(JsonReader, NumberAcceptsTheClosedRangeAndReportsTheRest) {
  JsonReader r;
  const json o = {{"low", 0.0}, {"high", 10}, {"mid", 2.5}};
  EXPECT_EQ(r.number(o, "/m", "low", 0, 10), 0.0);
  EXPECT_EQ(r.number(o, "/m", "high", 0, 10), 10.0);  // an integer reads as a number
  EXPECT_EQ(r.number(o, "/m", "mid", 0, 10), 2.5);
  EXPECT_EQ(r.number(o, "/m", "absent", 0, 10), std::nullopt);  // absent: no problem
  EXPECT_TRUE(r.problems.empty());

  EXPECT_EQ(r.number(json{{"v", 10.5}}, "/m", "v", 0, 10), std::nullopt);
  EXPECT_EQ(r.number(json{{"v", -1}}, "/m", "v", 0, 10), std::nullopt);
  EXPECT_EQ(r.number(json{{"v", "3"}}, "/m", "v", 0, 10), std::nullopt);
  EXPECT_EQ(r.number(json{{"v", true}}, "/m", "v", 0, 10), std::nullopt);
  EXPECT_EQ(r.problems,
            (std::vector<Problem>{{"/m/v", "must be at least 0.0 and at most 10.0 (got 10.5)"},
                                  {"/m/v", "must be at least 0.0 and at most 10.0 (got -1.0)"},
                                  {"/m/v", "must be a number"},
                                  {"/m/v", "must be a number"}}));
}

TEST(JsonReader, NumberWithAnExclusiveMinimumAndNonFiniteValues) {
  JsonReader r;
  EXPECT_EQ(r.number(json{{"v", 0.0}}, "/t", "v", 0, 1, true), std::nullopt);
  EXPECT_EQ(r.number(json{{"v", 1e-9}}, "/t", "v", 0, 1, true), 1e-9);
  EXPECT_EQ(r.problems, one_problem("/t/v", "must be greater than 0.0 and at most 1.0 (got 0.0)"));
  JsonReader nan;
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(nan.number_value(json(std::nan("")), "/n", -inf, inf), std::nullopt);
  EXPECT_EQ(nan.number_value(json(inf), "/i", -inf, inf), std::nullopt);
  ASSERT_EQ(nan.problems.size(), 2u);
  EXPECT_EQ(nan.problems[0].path, "/n");
  EXPECT_EQ(nan.problems[1].path, "/i");
}

TEST(JsonReader, IntegerWantsAWholeNumberInRange) {
  JsonReader r;
  EXPECT_EQ(r.integer(json{{"n", 7}}, "/s", "n", 1, 8), 7);
  EXPECT_EQ(r.integer(json{{"n", 1}}, "/s", "n", 1, 8), 1);
  EXPECT_EQ(r.integer(json{{"n", 8}}, "/s", "n", 1, 8), 8);
  EXPECT_EQ(r.integer(json::object(), "/s", "n", 1, 8), std::nullopt);
  EXPECT_TRUE(r.problems.empty());
  EXPECT_EQ(r.integer(json{{"n", 2.5}}, "/s", "n", 1, 8), std::nullopt);
  EXPECT_EQ(r.integer(json{{"n", 7.0}}, "/s", "n", 1, 8), std::nullopt);  // a float, though whole
  EXPECT_EQ(r.integer(json{{"n", "7"}}, "/s", "n", 1, 8), std::nullopt);
  EXPECT_EQ(r.integer(json{{"n", 9}}, "/s", "n", 1, 8), std::nullopt);
  EXPECT_EQ(r.integer(json{{"n", 0}}, "/s", "n", 1, 8), std::nullopt);
  // Beyond int: compared as a long long, never wrapped into range.
  EXPECT_EQ(r.integer(json{{"n", 4294967297LL}}, "/s", "n", 1, 8), std::nullopt);
  EXPECT_EQ(r.problems,
            (std::vector<Problem>{{"/s/n", "must be a whole number"},
                                  {"/s/n", "must be a whole number"},
                                  {"/s/n", "must be a whole number"},
                                  {"/s/n", "must be from 1 to 8 (got 9)"},
                                  {"/s/n", "must be from 1 to 8 (got 0)"},
                                  {"/s/n", "must be from 1 to 8 (got 4294967297)"}}));
}

TEST(JsonReader, StringPointAndArray) {
  JsonReader r;
  const json o = {{"s", "world1"}, {"p", {1.5, -2}}, {"a", {1, 2}}, {"n", 3}};
  EXPECT_EQ(r.string(o, "/d", "s"), "world1");
  const auto p = r.point(o, "/d", "p");
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->x, 1.5);
  EXPECT_EQ(p->y, -2.0);
  ASSERT_NE(r.array(o, "/d", "a"), nullptr);
  EXPECT_EQ(r.array(o, "/d", "a")->size(), 2u);
  EXPECT_EQ(r.string(o, "/d", "absent"), std::nullopt);
  EXPECT_EQ(r.point(o, "/d", "absent"), std::nullopt);
  EXPECT_EQ(r.array(o, "/d", "absent"), nullptr);
  EXPECT_TRUE(r.problems.empty());

  EXPECT_EQ(r.string(o, "/d", "n"), std::nullopt);
  EXPECT_EQ(r.array(o, "/d", "s"), nullptr);
  for (const json& bad : {json{1, 2, 3}, json::array({1}), json{1, "2"}, json("1,2"),
                          json{1.0, std::numeric_limits<double>::infinity()}})
    EXPECT_EQ(r.point(bad, "/q"), std::nullopt) << bad.dump();
  std::vector<Problem> expected = {{"/d/n", "must be a string"}, {"/d/s", "must be an array"}};
  for (int i = 0; i < 5; ++i) expected.push_back({"/q", "must be a pair of finite numbers [x, y]"});
  EXPECT_EQ(r.problems, expected);
}

// A parent that is not an object has no fields: nothing is read, nothing reported
// (the object check reports it once).
TEST(JsonReader, FieldsOfANonObjectAreAbsent) {
  JsonReader r;
  const json not_object = json::array({1, 2});
  EXPECT_EQ(r.number(not_object, "/x", "v", 0, 1), std::nullopt);
  EXPECT_EQ(r.integer(not_object, "/x", "v", 0, 1), std::nullopt);
  EXPECT_EQ(r.string(not_object, "/x", "v"), std::nullopt);
  EXPECT_EQ(r.point(not_object, "/x", "v"), std::nullopt);
  EXPECT_EQ(r.array(not_object, "/x", "v"), nullptr);
  EXPECT_TRUE(r.problems.empty());
}

TEST(JsonReader, FormatIsJsonsShortestNumber) {
  EXPECT_EQ(JsonReader::format(0.1), "0.1");
  EXPECT_EQ(JsonReader::format(300), "300.0");
  EXPECT_EQ(JsonReader::format(1e300), "1e+300");
}

}  // namespace
}  // namespace endoswarm::sim

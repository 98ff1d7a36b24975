// The scenario reader's field checks (controller/core/include/endoswarm/core/json_reader.hpp): each
// accepts what its type and range allow, reports everything else at its JSON pointer with its
// message, and keeps every problem of a document.
#include "endoswarm/core/json_reader.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>

namespace endoswarm {
namespace {

using nlohmann::json;

std::vector<Problem> one_problem(std::string path, std::string message) {
  return {{std::move(path), std::move(message)}};
}

TEST(JsonReader, ObjectReportsUnknownAndMissingKeys) {
  JsonReader r;
  EXPECT_TRUE(r.object(json{{"a", 1}, {"zz", 2}}, "/arena", {"a", "b"}, {"a", "b"}));
  EXPECT_EQ(r.problems, (std::vector<Problem>{{"/arena/zz", "is not a known field"},
                                              {"/arena/b", "is required"}}));
  JsonReader top;
  EXPECT_FALSE(top.object(json::array(), "", {}, {}));
  EXPECT_EQ(top.problems, one_problem("/", "must be an object (got an array)"));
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
  EXPECT_EQ(r.problems, (std::vector<Problem>{{"/m/v", "must be from 0 to 10 (got 10.5)"},
                                              {"/m/v", "must be from 0 to 10 (got -1)"},
                                              {"/m/v", "must be a number (got a string)"},
                                              {"/m/v", "must be a number (got true)"}}));
}

TEST(JsonReader, NumberWithAnExclusiveMinimumAndNonFiniteValues) {
  JsonReader r;
  EXPECT_EQ(r.number(json{{"v", 0.0}}, "/t", "v", 0, 1, true), std::nullopt);
  EXPECT_EQ(r.number(json{{"v", 1e-9}}, "/t", "v", 0, 1, true), 1e-9);
  EXPECT_EQ(r.problems, one_problem("/t/v", "must be greater than 0 and at most 1 (got 0)"));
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
  EXPECT_EQ(r.integer(json{{"n", 7.0}}, "/s", "n", 1, 8),
            7);  // whole, as a double client writes it
  EXPECT_EQ(r.integer(json::object(), "/s", "n", 1, 8), std::nullopt);
  EXPECT_TRUE(r.problems.empty());
  EXPECT_EQ(r.integer(json{{"n", 2.5}}, "/s", "n", 1, 8), std::nullopt);
  EXPECT_EQ(r.integer(json{{"n", "7"}}, "/s", "n", 1, 8), std::nullopt);
  EXPECT_EQ(r.integer(json{{"n", true}}, "/s", "n", 1, 8), std::nullopt);
  EXPECT_EQ(r.integer(json{{"n", 9}}, "/s", "n", 1, 8), std::nullopt);
  EXPECT_EQ(r.integer(json{{"n", 0}}, "/s", "n", 1, 8), std::nullopt);
  // Beyond int: compared as 64-bit integers, never wrapped into range.
  EXPECT_EQ(r.integer(json{{"n", 4294967297LL}}, "/s", "n", 1, 8), std::nullopt);
  EXPECT_EQ(r.problems, (std::vector<Problem>{{"/s/n", "must be a whole number (got 2.5)"},
                                              {"/s/n", "must be a whole number (got a string)"},
                                              {"/s/n", "must be a whole number (got true)"},
                                              {"/s/n", "must be from 1 to 8 (got 9)"},
                                              {"/s/n", "must be from 1 to 8 (got 0)"},
                                              {"/s/n", "must be from 1 to 8 (got 4294967297)"}}));
}

// Integers are compared exactly at the edges of 64 bits and of a double's
// exact range, whatever type the parser gave them.
TEST(JsonReader, IntegerEdgesAreExact) {
  JsonReader r;
  constexpr std::int64_t top = std::int64_t{1} << 53;
  EXPECT_EQ(r.integer_value(json::parse("9007199254740992"), "/a", 0, top), top);
  EXPECT_EQ(r.integer_value(json::parse("9007199254740993"), "/b", 0, top), std::nullopt);
  EXPECT_EQ(r.integer_value(json::parse("18446744073709551615"), "/c", 0, top), std::nullopt);
  EXPECT_EQ(r.integer_value(json::parse("1e300"), "/d", 0, top), std::nullopt);
  EXPECT_EQ(r.integer_value(json::parse("-1"), "/e", 0, top), std::nullopt);
  EXPECT_EQ(r.integer_value(json::parse("5"), "/f", -10, -1), std::nullopt);  // unsigned, max < 0
  EXPECT_EQ(r.integer_value(json::parse("-5"), "/g", -10, -1), -5);
  ASSERT_EQ(r.problems.size(), 5u);
  EXPECT_EQ(r.problems[0],
            (Problem{"/b", "must be from 0 to 9007199254740992 (got 9007199254740993)"}));
  EXPECT_EQ(r.problems[1].path, "/c");
  EXPECT_EQ(r.problems[2], (Problem{"/d", "must be from 0 to 9007199254740992 (got 1e+300)"}));
  EXPECT_EQ(r.problems[3], (Problem{"/e", "must be from 0 to 9007199254740992 (got -1)"}));
  EXPECT_EQ(r.problems[4], (Problem{"/f", "must be from -10 to -1 (got 5)"}));
}

TEST(JsonReader, StringBooleanPairAndContainers) {
  JsonReader r;
  const json o = {{"s", "world1"},   {"p", {1.5, -2}}, {"a", {1, 2}},
                  {"o", {{"k", 1}}}, {"n", 3},         {"b", false}};
  EXPECT_EQ(r.string(o, "/d", "s"), "world1");
  EXPECT_EQ(r.boolean(o, "/d", "b"), false);
  const auto p = r.pair(o["p"], "/d/p");
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ((*p)[0], 1.5);
  EXPECT_EQ((*p)[1], -2.0);
  ASSERT_NE(r.array(o, "/d", "a"), nullptr);
  EXPECT_EQ(r.array(o, "/d", "a")->size(), 2u);
  ASSERT_NE(r.object_field(o, "/d", "o"), nullptr);
  EXPECT_EQ(r.string(o, "/d", "absent"), std::nullopt);
  EXPECT_EQ(r.boolean(o, "/d", "absent"), std::nullopt);
  EXPECT_EQ(r.array(o, "/d", "absent"), nullptr);
  EXPECT_EQ(r.object_field(o, "/d", "absent"), nullptr);
  EXPECT_TRUE(r.problems.empty());

  EXPECT_EQ(r.string(o, "/d", "n"), std::nullopt);
  EXPECT_EQ(r.boolean(o, "/d", "n"), std::nullopt);
  EXPECT_EQ(r.array(o, "/d", "s"), nullptr);
  EXPECT_EQ(r.object_field(o, "/d", "a"), nullptr);
  for (const json& bad : {json{1, 2, 3}, json::array({1}), json{1, "2"}, json("1,2"),
                          json{1.0, std::numeric_limits<double>::infinity()}})
    EXPECT_EQ(r.pair(bad, "/q"), std::nullopt) << bad.dump();
  std::vector<Problem> expected = {{"/d/n", "must be a string (got 3)"},
                                   {"/d/n", "must be true or false (got 3)"},
                                   {"/d/s", "must be an array (got a string)"},
                                   {"/d/a", "must be an object (got an array)"}};
  for (int i = 0; i < 5; ++i) expected.push_back({"/q", "must be a pair of finite numbers [x, y]"});
  EXPECT_EQ(r.problems, expected);
}

TEST(JsonReader, RequiredNamesWhatIsMissing) {
  JsonReader r;
  EXPECT_TRUE(r.required(json{{"a", nullptr}}, "/x", "a"));  // present, even as null
  EXPECT_FALSE(r.required(json{{"a", 1}}, "/x", "b"));
  EXPECT_FALSE(r.required(json::array(), "", "c"));
  EXPECT_EQ(r.problems, (std::vector<Problem>{{"/x/b", "is required"}, {"/c", "is required"}}));
}

// A parent that is not an object has no fields: nothing is read, nothing reported
// (the object check reports it once).
TEST(JsonReader, FieldsOfANonObjectAreAbsent) {
  JsonReader r;
  const json not_object = json::array({1, 2});
  EXPECT_EQ(r.number(not_object, "/x", "v", 0, 1), std::nullopt);
  EXPECT_EQ(r.integer(not_object, "/x", "v", 0, 1), std::nullopt);
  EXPECT_EQ(r.string(not_object, "/x", "v"), std::nullopt);
  EXPECT_EQ(r.boolean(not_object, "/x", "v"), std::nullopt);
  EXPECT_EQ(r.array(not_object, "/x", "v"), nullptr);
  EXPECT_TRUE(r.problems.empty());
}

TEST(JsonReader, RangesAreWordedOneWay) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(JsonReader::range_message(0, 1, false, "2"), "must be from 0 to 1 (got 2)");
  EXPECT_EQ(JsonReader::range_message(0, 1, true, "0"),
            "must be greater than 0 and at most 1 (got 0)");
  EXPECT_EQ(JsonReader::range_message(0.5, inf, false, "0"), "must be at least 0.5 (got 0)");
  EXPECT_EQ(JsonReader::range_message(0, inf, true, "0"), "must be greater than 0 (got 0)");
}

TEST(JsonReader, FormatWritesWholeNumbersWithoutAFraction) {
  EXPECT_EQ(JsonReader::format(0.1), "0.1");
  EXPECT_EQ(JsonReader::format(300), "300");
  EXPECT_EQ(JsonReader::format(-2), "-2");
  EXPECT_EQ(JsonReader::format(1e300), "1e+300");
  EXPECT_EQ(JsonReader::format(std::nan("")), "null");  // as JSON writes a NaN
}

}  // namespace
}  // namespace endoswarm

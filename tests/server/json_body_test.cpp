// parse_json_body: the whole body is the document, and a number out of a
// double's range names where it stands.
#include "service/json_body.hpp"

#include <gtest/gtest.h>

#include <string>

namespace endoswarm::service {
namespace {

using nlohmann::json;

JsonBodyError error_of(std::string_view body) {
  try {
    parse_json_body(body);
  } catch (const JsonBodyError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted: " << body;
  return {JsonBodyError::Kind::malformed, 0, "(accepted)", ""};
}

TEST(JsonBody, ParsesWhatNlohmannParses) {
  const std::string body =
      R"({"a": [1, -2, 3.5, {"b": null, "c": [true, false]}], "d": "x\u0000y", "e": {}, "f": []})";
  EXPECT_EQ(parse_json_body(body), json::parse(body));
  EXPECT_EQ(parse_json_body("18446744073709551615"), json(18446744073709551615ull));
  EXPECT_EQ(parse_json_body(" [ ] "), json::array());
}

TEST(JsonBody, ANulByteIsMalformedWhereverItIs) {
  using namespace std::string_literals;
  for (const auto& [body, position] : {std::pair{"{\"a\": 1}\0xyz"s, 9u},
                                       std::pair{"\0{}"s, 1u},
                                       std::pair{"{\"a\": \"b\0c\"}"s, 9u}}) {
    const auto e = error_of(body);
    EXPECT_EQ(e.kind(), JsonBodyError::Kind::malformed);
    EXPECT_EQ(e.byte(), position);
  }
}

TEST(JsonBody, ANumberBeyondADoubleNamesItsPointer) {
  for (const auto& [body, pointer] :
       {std::pair{R"(1e309)", ""},
        std::pair{R"({"duration_s": 1e309})", "/duration_s"},
        std::pair{R"({"a": {"b": [0, 1, -1e400]}})", "/a/b/2"},
        std::pair{R"([{"x": 1}, {"y": [2]}, {"z~/": 1e999}])", "/2/z~0~1"},
        std::pair{R"({"runs": [{"result": {"t": 1}}, {"result": {"t": 9e9999}}]})",
                  "/runs/1/result/t"}}) {
    SCOPED_TRACE(body);
    const auto e = error_of(body);
    EXPECT_EQ(e.kind(), JsonBodyError::Kind::number_out_of_range);
    EXPECT_EQ(e.pointer(), pointer);
  }
}

TEST(JsonBody, SyntaxErrorsKeepTheirPosition) {
  const auto e = error_of(R"({"scenario": "world1",})");
  EXPECT_EQ(e.kind(), JsonBodyError::Kind::malformed);
  EXPECT_EQ(e.byte(), 23u);
  EXPECT_EQ(error_of("").kind(), JsonBodyError::Kind::malformed);
  EXPECT_EQ(error_of("{} {}").kind(), JsonBodyError::Kind::malformed);
}

}  // namespace
}  // namespace endoswarm::service

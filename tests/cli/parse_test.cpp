// The CLI's compact flag values (server/cli/parse.cpp): sets of whole numbers
// ("1-7", "1,3,5"), lists of numbers ("300,1200"), and every malformed or
// out-of-range value a UsageError naming the flag and the text.
#include "cli/parse.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cli/commands.hpp"

namespace endoswarm::cli {
namespace {

// The message of the UsageError that `parse` throws, or "" when it throws none.
template <class Parse>
std::string usage_error_of(Parse&& parse) {
  try {
    parse();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(ParseIntSet, SinglesRangesAndListsSortedWithoutRepeats) {
  using V = std::vector<int>;
  EXPECT_EQ(parse_int_set("--robots", "5", 1, 1000), V{5});
  EXPECT_EQ(parse_int_set("--robots", "1-7", 1, 1000), (V{1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(parse_int_set("--robots", "1,3,5", 1, 1000), (V{1, 3, 5}));
  EXPECT_EQ(parse_int_set("--robots", "7,1-3,2,3", 1, 1000), (V{1, 2, 3, 7}));
  EXPECT_EQ(parse_int_set("--robots", "4-4", 1, 1000), V{4});
  EXPECT_EQ(parse_int_set("--robots", "1,1000", 1, 1000), (V{1, 1000}));  // both bounds
  EXPECT_EQ(parse_int_set("--seeds", "-3--1", -5, 5), (V{-3, -2, -1}));  // negatives when allowed
}

TEST(ParseIntSet, ValuesOutsideTheBoundsAreRejected) {
  const std::string range = "is out of range: each value must be from 1 to 1000";
  EXPECT_EQ(usage_error_of([] { parse_int_set("--robots", "0", 1, 1000); }),
            "--robots: '0' " + range);
  EXPECT_EQ(usage_error_of([] { parse_int_set("--robots", "-5", 1, 1000); }),
            "--robots: '-5' " + range);
  EXPECT_EQ(usage_error_of([] { parse_int_set("--robots", "1,1001", 1, 1000); }),
            "--robots: '1,1001' " + range);
  EXPECT_EQ(usage_error_of([] { parse_int_set("--robots", "990-2000000000", 1, 1000); }),
            "--robots: '990-2000000000' " + range);
  EXPECT_EQ(usage_error_of([] { parse_int_set("--robots", "5-3", 1, 1000); }),
            "--robots: '5-3' has a range that runs backwards");
}

TEST(ParseIntSet, AnythingButWholeNumbersRangesAndListsIsRejected) {
  for (const char* text : {"", "a", "1.5", "1,", ",1", "1,,2", "1-", "-", "1-2-3", " 1", "1 ",
                           "+1", "0x10", "99999999999"}) {
    EXPECT_EQ(usage_error_of([&] { parse_int_set("--robots", text, 1, 1000); }),
              std::string("--robots: '") + text +
                  "' is not a whole number, a range like 1-7, or a list like 1,3,5")
        << text;
  }
}

TEST(ParseNumberList, FiniteNumbersSortedWithoutRepeats) {
  using V = std::vector<double>;
  EXPECT_EQ(parse_number_list("--checkpoints", "300,1200"), (V{300, 1200}));
  EXPECT_EQ(parse_number_list("--checkpoints", "1200,300,300"), (V{300, 1200}));
  EXPECT_EQ(parse_number_list("--checkpoints", "0.5,1e2,2.25"), (V{0.5, 2.25, 100}));
  EXPECT_EQ(parse_number_list("--checkpoints", "-1"), V{-1});  // ranges are the caller's
  for (const char* text : {"", "a", "1,", "1,,2", "inf", "nan", "-inf", "1e999", " 1", "1s",
                           "0x1p3"}) {
    EXPECT_EQ(usage_error_of([&] { parse_number_list("--checkpoints", text); }),
              std::string("--checkpoints: '") + text + "' is not a comma-separated list of numbers")
        << text;
  }
}

TEST(FormatNumber, ShortestTextThatReadsBack) {
  EXPECT_EQ(format_number(0.1), "0.1");
  EXPECT_EQ(format_number(1e300), "1e+300");
  EXPECT_EQ(format_number(1200), "1200.0");
  EXPECT_EQ(format_number(-2.5), "-2.5");
  EXPECT_EQ(parse_number_list("--x", format_number(1.0 / 3)), std::vector<double>{1.0 / 3});
}

}  // namespace
}  // namespace endoswarm::cli

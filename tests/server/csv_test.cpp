// The number formatting and trace CSV rows of the trace and results endpoints:
// shortest round-trip numbers, the columns of `endoswarm run --trace-csv`, and
// rows of any chosen columns.
#include "service/csv.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

namespace endoswarm::service {
namespace {

std::string number_text(double value) {
  std::string out;
  append_number(out, value);
  return out;
}

// A row whose every field differs from the default and from its neighbours.
store::TraceRowData csv_sample_row() {
  store::TraceRowData row;
  row.t_s = 2.5;
  row.robot = 3;
  row.x_m = 1.0 / 3.0;
  row.y_m = -4.0;
  row.theta_rad = 1e-7;
  row.speed_mps = 0.25;
  row.battery = 1.0;
  row.carrying = true;
  row.beacon = false;
  row.crashed = true;
  row.behaviour = "search_bin";
  row.activation = {0.5, 0.125};
  row.concentration = {2.0, 1e21};
  return row;
}

std::vector<std::size_t> every_column(std::size_t gland_count) {
  std::vector<std::size_t> columns;
  for (std::size_t c = 0; c < trace_column_first_gland + 2 * gland_count; ++c) columns.push_back(c);
  return columns;
}

TEST(CsvNumbers, AreTheShortestTextThatReadsBackExactly) {
  EXPECT_EQ(number_text(0.1), "0.1");
  EXPECT_EQ(number_text(100.0), "100");
  EXPECT_EQ(number_text(-0.0), "-0");
  EXPECT_EQ(number_text(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(number_text(1e21), "1e+21");
  EXPECT_EQ(number_text(5e-324), "5e-324");
  for (const double value : {1.0 / 3.0, 2.0 / 3.0, 1e-300, 0.1 + 0.2, 123456789.123456789})
    EXPECT_EQ(std::strtod(number_text(value).c_str(), nullptr), value) << number_text(value);
}

TEST(CsvNumbers, IntegersAreWrittenWhole) {
  std::string out;
  append_number(out, 0LL);
  out += ' ';
  append_number(out, std::numeric_limits<long long>::min());
  out += ' ';
  append_number(out, 1234567890123LL);
  EXPECT_EQ(out, "0 -9223372036854775808 1234567890123");
}

TEST(CsvTraceColumns, AreThoseOfEndoswarmRunWithTwoColumnsPerGland) {
  const std::vector<std::string> glands = {"energy", "load"};
  const auto columns = trace_columns(glands);
  EXPECT_EQ(columns,
            (std::vector<std::string>{"t_s", "robot", "x_m", "y_m", "theta_rad", "speed_mps",
                                      "battery", "carrying", "beacon", "crashed", "behaviour",
                                      "a_energy", "c_energy", "a_load", "c_load"}));
  EXPECT_EQ(columns[trace_column_carrying], "carrying");
  EXPECT_EQ(columns[trace_column_beacon], "beacon");
  EXPECT_EQ(columns[trace_column_crashed], "crashed");
  EXPECT_EQ(columns[trace_column_behaviour], "behaviour");
  EXPECT_EQ(columns[trace_column_first_gland], "a_energy");
  EXPECT_EQ(trace_columns({}).size(), trace_column_first_gland);
}

TEST(CsvTraceColumns, OnlyCarryingBeaconAndCrashedAreFlags) {
  std::vector<std::size_t> flags;
  for (std::size_t column = 0; column < 15; ++column)
    if (is_trace_flag_column(column)) flags.push_back(column);
  EXPECT_EQ(flags, (std::vector<std::size_t>{7, 8, 9}));
}

TEST(CsvTraceRow, WritesEveryColumnInOrderWithFlagsAsZeroOrOne) {
  std::string out;
  append_trace_csv_row(out, csv_sample_row(), every_column(2), 2);
  EXPECT_EQ(out, "2.5,3,0.3333333333333333,-4,1e-07,0.25,1,1,0,1,search_bin,0.5,2,0.125,1e+21\n");
}

TEST(CsvTraceRow, WritesOnlyTheChosenColumnsInTheChosenOrder) {
  std::string out;
  const std::vector<std::size_t> columns = {14, 0, 8, 11};  // c_load, t_s, beacon, a_energy
  append_trace_csv_row(out, csv_sample_row(), columns, 2);
  append_trace_csv_row(out, csv_sample_row(), std::vector<std::size_t>{1}, 2);
  EXPECT_EQ(out, "1e+21,2.5,0,0.5\n3\n");
}

TEST(CsvTraceRow, AGlandTheRowDoesNotHaveIsAnEmptyField) {
  auto row = csv_sample_row();
  row.concentration.resize(1);
  std::string out;
  // a_load and c_load of a row with one concentration, then a third gland's a_.
  append_trace_csv_row(out, row, std::vector<std::size_t>{13, 14, 15, 0}, 2);
  EXPECT_EQ(out, "0.125,,,2.5\n");
}

}  // namespace
}  // namespace endoswarm::service

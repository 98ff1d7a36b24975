// Number formatting and CSV writers shared by the trace and results endpoints.
// Numbers are written shortest-round-trip (std::to_chars), exactly as
// `endoswarm run --trace-csv` writes them.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "store/rows.hpp"

namespace endoswarm::service {

/// Appends `value` in the shortest form that reads back as the same double.
void append_number(std::string& out, double value);
/// A finite number written whole (digits, sign, point, exponent; nothing
/// around it), as CSV cells and query parameters carry them; nullopt otherwise.
std::optional<double> parse_number(std::string_view text);
void append_number(std::string& out, long long value);

/// Trace columns, as `endoswarm run --trace-csv` writes them: t_s, robot, x_m,
/// y_m, theta_rad, speed_mps, battery, carrying, beacon, crashed, behaviour, then
/// a_NAME,c_NAME for each gland in turn.
std::vector<std::string> trace_columns(std::span<const std::string> gland_names);

/// Indices into trace_columns() of the columns that are not numbers (the JSON
/// trace writes flags as booleans and the behaviour as a string), and of the first
/// gland column.
inline constexpr std::size_t trace_column_carrying = 7, trace_column_beacon = 8,
                             trace_column_crashed = 9, trace_column_behaviour = 10,
                             trace_column_first_gland = 11;

/// Whether trace column `column` holds a 0/1 flag.
constexpr bool is_trace_flag_column(std::size_t column) {
  return column == trace_column_carrying || column == trace_column_beacon ||
         column == trace_column_crashed;
}

/// Appends one trace row's values for the chosen columns (indices into trace_columns()).
void append_trace_csv_row(std::string& out, const store::TraceRowData& row,
                          std::span<const std::size_t> columns, std::size_t gland_count);

}  // namespace endoswarm::service

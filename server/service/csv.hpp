// Number formatting and CSV writers shared by the trace and results endpoints.
// Numbers are written shortest-round-trip (std::to_chars), exactly as
// `endoswarm run --trace-csv` writes them.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "store/rows.hpp"

namespace endoswarm::service {

/// Appends `value` in the shortest form that reads back as the same double.
void append_number(std::string& out, double value);
void append_number(std::string& out, long long value);

/// Trace columns, as `endoswarm run --trace-csv` writes them: t_s, robot, x_m,
/// y_m, theta_rad, speed_mps, battery, carrying, behaviour, then a_NAME,c_NAME
/// for each gland in turn.
std::vector<std::string> trace_columns(std::span<const std::string> gland_names);

/// Appends one trace row's values for the chosen columns (indices into trace_columns()).
void append_trace_csv_row(std::string& out, const store::TraceRowData& row,
                          std::span<const std::size_t> columns, std::size_t gland_count);

}  // namespace endoswarm::service

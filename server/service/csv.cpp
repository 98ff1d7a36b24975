#include "service/csv.hpp"

#include <charconv>
#include <cmath>

namespace endoswarm::service {

void append_number(std::string& out, double value) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, ec == std::errc{} ? end : buffer);
}

std::optional<double> parse_number(std::string_view text) {
  double value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc{} || end != text.data() + text.size() ||
      !std::isfinite(value))
    return std::nullopt;
  return value;
}

void append_number(std::string& out, long long value) {
  char buffer[24];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, ec == std::errc{} ? end : buffer);
}

std::vector<std::string> trace_columns(std::span<const std::string> gland_names) {
  std::vector<std::string> columns = {"t_s",       "robot",     "x_m",      "y_m",
                                      "theta_rad", "speed_mps", "battery",  "carrying",
                                      "beacon",    "crashed",   "behaviour"};
  for (const auto& name : gland_names) {
    columns.push_back("a_" + name);
    columns.push_back("c_" + name);
  }
  return columns;
}

void append_trace_csv_row(std::string& out, const store::TraceRowData& row,
                          std::span<const std::size_t> columns, std::size_t gland_count) {
  bool first = true;
  for (const std::size_t column : columns) {
    if (!first) out.push_back(',');
    first = false;
    switch (column) {
      case 0:
        append_number(out, row.t_s);
        break;
      case 1:
        append_number(out, static_cast<long long>(row.robot));
        break;
      case 2:
        append_number(out, row.x_m);
        break;
      case 3:
        append_number(out, row.y_m);
        break;
      case 4:
        append_number(out, row.theta_rad);
        break;
      case 5:
        append_number(out, row.speed_mps);
        break;
      case 6:
        append_number(out, row.battery);
        break;
      case trace_column_carrying:
        out.push_back(row.carrying ? '1' : '0');
        break;
      case trace_column_beacon:
        out.push_back(row.beacon ? '1' : '0');
        break;
      case trace_column_crashed:
        out.push_back(row.crashed ? '1' : '0');
        break;
      case trace_column_behaviour:
        out.append(row.behaviour);
        break;
      default: {
        // a_NAME and c_NAME alternate, gland by gland.
        const std::size_t gland = (column - trace_column_first_gland) / 2;
        const auto& values =
            (column - trace_column_first_gland) % 2 == 0 ? row.activation : row.concentration;
        if (gland < gland_count && gland < values.size()) append_number(out, values[gland]);
      }
    }
  }
  out.push_back('\n');
}

}  // namespace endoswarm::service

#include "cli/parse.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/commands.hpp"

namespace endoswarm::cli {
namespace {

std::vector<std::string_view> split(std::string_view text, char separator) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (true) {
    const auto end = text.find(separator, start);
    parts.push_back(text.substr(start, end == std::string_view::npos ? end : end - start));
    if (end == std::string_view::npos) return parts;
    start = end + 1;
  }
}

[[noreturn]] void fail(std::string_view flag, std::string_view text, std::string_view why) {
  throw UsageError(std::string(flag) + ": '" + std::string(text) + "' " + std::string(why));
}

int to_int(std::string_view flag, std::string_view whole, std::string_view part) {
  int value = 0;
  const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), value);
  if (part.empty() || ec != std::errc{} || end != part.data() + part.size())
    fail(flag, whole, "is not a whole number, a range like 1-7, or a list like 1,3,5");
  return value;
}

}  // namespace

std::vector<int> parse_int_set(std::string_view flag, std::string_view text, int min, int max) {
  std::vector<int> values;
  for (const auto part : split(text, ',')) {
    const auto dash = part.find('-', 1);
    const int low = to_int(flag, text, part.substr(0, dash));
    const int high =
        dash == std::string_view::npos ? low : to_int(flag, text, part.substr(dash + 1));
    if (high < low) fail(flag, text, "has a range that runs backwards");
    if (low < min || high > max)
      fail(flag, text,
           "is out of range: each value must be from " + std::to_string(min) + " to " +
               std::to_string(max));
    for (int v = low; v <= high; ++v) values.push_back(v);
  }
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  return values;
}

std::vector<double> parse_number_list(std::string_view flag, std::string_view text) {
  std::vector<double> values;
  for (const auto part : split(text, ',')) {
    double value = 0;
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), value);
    if (part.empty() || ec != std::errc{} || end != part.data() + part.size() ||
        !std::isfinite(value))
      fail(flag, text, "is not a comma-separated list of numbers");
    values.push_back(value);
  }
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  return values;
}

std::string format_number(double v) {
  return nlohmann::json(v).dump();
}

}  // namespace endoswarm::cli

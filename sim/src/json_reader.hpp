// Reads fields of a JSON document while collecting every problem (JSON pointer
// paths), so a scenario file is validated in one pass and reported at once.
#pragma once

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "endoswarm/controller/problems.hpp"
#include "geometry.hpp"

namespace endoswarm::sim {

class JsonReader {
 public:
  std::vector<Problem> problems;

  void fail(std::string path, std::string message) {
    problems.push_back({std::move(path), std::move(message)});
  }

  /// True when `value` is an object; reports keys not in `allowed` and missing
  /// keys among `required`.
  bool object(const nlohmann::json& value, const std::string& path,
              std::initializer_list<std::string_view> allowed,
              std::initializer_list<std::string_view> required) {
    if (!value.is_object()) {
      fail(path.empty() ? "/" : path, "must be an object");
      return false;
    }
    for (const auto& [key, _] : value.items()) {
      bool known = false;
      for (const auto a : allowed) known = known || key == a;
      if (!known) fail(path + "/" + key, "unknown field");
    }
    for (const auto r : required)
      if (!value.contains(r)) fail(path + "/" + std::string(r), "is required");
    return true;
  }

  /// A finite number in [min, max] (or (min, max] when `min_exclusive`).
  std::optional<double> number(const nlohmann::json& parent, const std::string& path,
                               std::string_view key, double min, double max,
                               bool min_exclusive = false) {
    if (!parent.is_object() || !parent.contains(key)) return std::nullopt;
    return number_value(parent.at(std::string(key)), path + "/" + std::string(key), min, max,
                        min_exclusive);
  }

  std::optional<double> number_value(const nlohmann::json& value, const std::string& path,
                                     double min, double max, bool min_exclusive = false) {
    if (!value.is_number()) {
      fail(path, "must be a number");
      return std::nullopt;
    }
    const double v = value.get<double>();
    const bool low = min_exclusive ? !(v > min) : !(v >= min);
    if (!std::isfinite(v) || low || v > max) {
      fail(path, "must be " + std::string(min_exclusive ? "greater than " : "at least ") +
                     format(min) + " and at most " + format(max) + " (got " + format(v) + ")");
      return std::nullopt;
    }
    return v;
  }

  std::optional<int> integer(const nlohmann::json& parent, const std::string& path,
                             std::string_view key, int min, int max) {
    if (!parent.is_object() || !parent.contains(key)) return std::nullopt;
    const auto& value = parent.at(std::string(key));
    const std::string p = path + "/" + std::string(key);
    if (!value.is_number_integer()) {
      fail(p, "must be a whole number");
      return std::nullopt;
    }
    const auto v = value.get<long long>();
    if (v < min || v > max) {
      fail(p, "must be from " + std::to_string(min) + " to " + std::to_string(max) + " (got " +
                  std::to_string(v) + ")");
      return std::nullopt;
    }
    return static_cast<int>(v);
  }

  /// A whole number in [min, max], compared exactly (2^53 + 1 is not 2^53); a
  /// number written with a fraction or an exponent counts when it is whole
  /// (5.0) and below 2^53, where doubles are exact.
  std::optional<std::int64_t> whole_value(const nlohmann::json& value, const std::string& path,
                                          std::int64_t min, std::int64_t max) {
    constexpr double exact = 9007199254740992.0;  // 2^53
    const bool whole = value.is_number_integer() ||
                       (value.is_number_float() && std::isfinite(value.get<double>()) &&
                        std::floor(value.get<double>()) == value.get<double>());
    if (!whole) {
      fail(path, "must be a whole number");
      return std::nullopt;
    }
    const bool in_range = value.is_number_unsigned()
                              ? value.get<std::uint64_t>() <= std::uint64_t(max) &&
                                    (min <= 0 || value.get<std::uint64_t>() >= std::uint64_t(min))
                          : value.is_number_integer()
                              ? value.get<std::int64_t>() >= min && value.get<std::int64_t>() <= max
                              : value.get<double>() >= double(min) &&
                                    value.get<double>() <= double(max) &&
                                    std::fabs(value.get<double>()) < exact;
    if (!in_range) {
      fail(path, "must be from " + std::to_string(min) + " to " + std::to_string(max) + " (got " +
                     value.dump() + ")");
      return std::nullopt;
    }
    return value.is_number_integer() ? value.get<std::int64_t>()
                                     : static_cast<std::int64_t>(value.get<double>());
  }

  std::optional<std::string> string(const nlohmann::json& parent, const std::string& path,
                                    std::string_view key) {
    if (!parent.is_object() || !parent.contains(key)) return std::nullopt;
    const auto& value = parent.at(std::string(key));
    if (!value.is_string()) {
      fail(path + "/" + std::string(key), "must be a string");
      return std::nullopt;
    }
    return value.get<std::string>();
  }

  /// A point [x, y] in metres.
  std::optional<Vec2> point(const nlohmann::json& value, const std::string& path) {
    if (!value.is_array() || value.size() != 2 || !value[0].is_number() || !value[1].is_number() ||
        !std::isfinite(value[0].get<double>()) || !std::isfinite(value[1].get<double>())) {
      fail(path, "must be a pair of finite numbers [x, y]");
      return std::nullopt;
    }
    return Vec2{value[0].get<double>(), value[1].get<double>()};
  }

  std::optional<Vec2> point(const nlohmann::json& parent, const std::string& path,
                            std::string_view key) {
    if (!parent.is_object() || !parent.contains(key)) return std::nullopt;
    return point(parent.at(std::string(key)), path + "/" + std::string(key));
  }

  /// An array (reports otherwise); nullptr when absent or not an array.
  const nlohmann::json* array(const nlohmann::json& parent, const std::string& path,
                              std::string_view key) {
    if (!parent.is_object() || !parent.contains(key)) return nullptr;
    const auto& value = parent.at(std::string(key));
    if (!value.is_array()) {
      fail(path + "/" + std::string(key), "must be an array");
      return nullptr;
    }
    return &value;
  }

  static std::string format(double v) {
    std::string s = nlohmann::json(v).dump();
    return s;
  }
};

}  // namespace endoswarm::sim

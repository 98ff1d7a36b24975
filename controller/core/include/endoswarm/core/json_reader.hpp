// Reads fields of a JSON document while collecting every problem at its JSON
// pointer, so an input is validated in one pass and reported at once. The one
// reader of endoswarm's inputs -- controller parameter files, scenario files,
// experiment requests and plan files -- so that a problem is worded the same
// wherever it is found:
//   "is not a known field", "is required";
//   "must be an object", "an array", "a string", "true or false", "a number" or
//   "a whole number", each followed by what it got: "(got a string)", "(got 2.5)";
//   "must be from MIN to MAX (got V)", "must be greater than MIN and at most MAX
//   (got V)", "must be at least MIN (got V)".
// Field readers return nullopt (or nullptr) for a field that is absent, with no
// problem: whether a field is required is said once, by object() or required().
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "endoswarm/core/problems.hpp"

namespace endoswarm {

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
      fail(path.empty() ? "/" : path, "must be an object" + got(value));
      return false;
    }
    for (const auto& [key, _] : value.items()) {
      bool known = false;
      for (const auto a : allowed) known = known || key == a;
      if (!known) unknown(path, key);
    }
    for (const auto r : required) this->required(value, path, r);
    return true;
  }

  /// Reports `path/key` as unknown.
  void unknown(const std::string& path, std::string_view key) {
    fail(path + "/" + std::string(key), "is not a known field");
  }

  /// True when `parent` (an object) has `key`; reports it as required otherwise.
  bool required(const nlohmann::json& parent, const std::string& path, std::string_view key) {
    if (parent.is_object() && parent.contains(key)) return true;
    fail(path + "/" + std::string(key), "is required");
    return false;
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
      fail(path, "must be a number" + got(value));
      return std::nullopt;
    }
    const double v = value.get<double>();
    const bool low = min_exclusive ? !(v > min) : !(v >= min);
    if (!std::isfinite(v) || low || v > max) {
      fail(path, range_message(min, max, min_exclusive, format(v)));
      return std::nullopt;
    }
    return v;
  }

  /// A whole number in [min, max]. Integers are compared exactly (2^53 + 1 is
  /// not 2^53, 2^32 + 1 never wraps into range); a number written with a
  /// fraction or an exponent counts when it is whole and below 2^53, where a
  /// double is still exact.
  std::optional<std::int64_t> integer(const nlohmann::json& parent, const std::string& path,
                                      std::string_view key, std::int64_t min, std::int64_t max) {
    if (!parent.is_object() || !parent.contains(key)) return std::nullopt;
    return integer_value(parent.at(std::string(key)), path + "/" + std::string(key), min, max);
  }

  std::optional<std::int64_t> integer_value(const nlohmann::json& value, const std::string& path,
                                            std::int64_t min, std::int64_t max) {
    if (!is_whole(value)) {
      fail(path, "must be a whole number" + got(value));
      return std::nullopt;
    }
    const bool in_range =
        value.is_number_unsigned()
            ? value.get<std::uint64_t>() <= std::uint64_t(std::max<std::int64_t>(max, 0)) &&
                  max >= 0 && (min <= 0 || value.get<std::uint64_t>() >= std::uint64_t(min))
        : value.is_number_integer()
            ? value.get<std::int64_t>() >= min && value.get<std::int64_t>() <= max
            : value.get<double>() >= double(min) && value.get<double>() <= double(max) &&
                  std::fabs(value.get<double>()) < max_exact_double;
    if (!in_range) {
      const std::string got =
          value.is_number_unsigned()  ? std::to_string(value.get<std::uint64_t>())
          : value.is_number_integer() ? std::to_string(value.get<std::int64_t>())
                                      : format(value.get<double>());
      fail(path, "must be from " + std::to_string(min) + " to " + std::to_string(max) + " (got " +
                     got + ")");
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
      fail(path + "/" + std::string(key), "must be a string" + got(value));
      return std::nullopt;
    }
    return value.get<std::string>();
  }

  std::optional<bool> boolean(const nlohmann::json& parent, const std::string& path,
                              std::string_view key) {
    if (!parent.is_object() || !parent.contains(key)) return std::nullopt;
    const auto& value = parent.at(std::string(key));
    if (!value.is_boolean()) {
      fail(path + "/" + std::string(key), "must be true or false" + got(value));
      return std::nullopt;
    }
    return value.get<bool>();
  }

  /// A pair of finite numbers [a, b].
  std::optional<std::array<double, 2>> pair(const nlohmann::json& value, const std::string& path,
                                            std::string_view words = "[x, y]") {
    if (!value.is_array() || value.size() != 2 || !value[0].is_number() || !value[1].is_number() ||
        !std::isfinite(value[0].get<double>()) || !std::isfinite(value[1].get<double>())) {
      fail(path, "must be a pair of finite numbers " + std::string(words));
      return std::nullopt;
    }
    return std::array<double, 2>{value[0].get<double>(), value[1].get<double>()};
  }

  /// The object at `key` (reports otherwise); nullptr when absent or not an object.
  const nlohmann::json* object_field(const nlohmann::json& parent, const std::string& path,
                                     std::string_view key) {
    return container(parent, path, key, &nlohmann::json::is_object, "must be an object");
  }

  /// An array (reports otherwise); nullptr when absent or not an array.
  const nlohmann::json* array(const nlohmann::json& parent, const std::string& path,
                              std::string_view key) {
    return container(parent, path, key, &nlohmann::json::is_array, "must be an array");
  }

  /// " (got ...)": what a value of the wrong type is -- its text when a
  /// number, true, false or null, else its type (" (got a string)").
  static std::string got(const nlohmann::json& value) {
    if (value.is_number_float()) return " (got " + format(value.get<double>()) + ")";
    if (value.is_primitive() && !value.is_string()) return " (got " + value.dump() + ")";
    return value.is_string()  ? " (got a string)"
           : value.is_array() ? " (got an array)"
                              : " (got an object)";
  }

  /// "must be from MIN to MAX (got V)" and its exclusive and unbounded forms.
  static std::string range_message(double min, double max, bool min_exclusive,
                                   const std::string& got) {
    const bool unbounded = max == std::numeric_limits<double>::infinity();
    std::string text = min_exclusive ? "must be greater than " + format(min) +
                                           (unbounded ? "" : " and at most " + format(max))
                       : unbounded ? "must be at least " + format(min)
                                   : "must be from " + format(min) + " to " + format(max);
    return text + " (got " + got + ")";
  }

  /// A number as a problem shows it: whole values without a fraction (300, not
  /// 300.0), others as JSON writes them (the shortest text that reads back).
  static std::string format(double v) {
    if (std::isfinite(v) && std::fabs(v) < 1e15 && v == std::floor(v))
      return std::to_string(static_cast<long long>(v));
    return nlohmann::json(v).dump();
  }

  /// A JSON integer, or a whole finite float (what a client that has only
  /// doubles writes for an integer).
  static bool is_whole(const nlohmann::json& value) {
    if (value.is_number_integer()) return true;
    if (!value.is_number_float()) return false;
    const double v = value.get<double>();
    return std::isfinite(v) && std::floor(v) == v;
  }

 private:
  // Largest magnitude a double holds every integer of (2^53).
  static constexpr double max_exact_double = 9007199254740992.0;

  const nlohmann::json* container(const nlohmann::json& parent, const std::string& path,
                                  std::string_view key, bool (nlohmann::json::*is)() const noexcept,
                                  const std::string& message) {
    if (!parent.is_object() || !parent.contains(key)) return nullptr;
    const auto& value = parent.at(std::string(key));
    if (!(value.*is)()) {
      fail(path + "/" + std::string(key), message + got(value));
      return nullptr;
    }
    return &value;
  }
};

}  // namespace endoswarm

// A request body parsed as JSON, strictly: the whole body is the document (a
// NUL byte does not end it early), and a number beyond the range of a double
// is an error that names the field it stands in, not an exception from deep
// inside the parser.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>

namespace endoswarm::service {

class JsonBodyError : public std::runtime_error {
 public:
  enum class Kind {
    /// Not JSON: a syntax error, or a NUL byte.
    malformed,
    /// Valid JSON syntax, but a number no double can hold (e.g. 1e309).
    number_out_of_range,
  };
  JsonBodyError(Kind kind, std::size_t byte, std::string pointer, const std::string& message)
      : std::runtime_error(message), kind_(kind), byte_(byte), pointer_(std::move(pointer)) {}

  Kind kind() const noexcept { return kind_; }
  /// Where in the body the parser stopped: the position of the last byte it
  /// read, counted from 1 (nlohmann's convention).
  std::size_t byte() const noexcept { return byte_; }
  /// The JSON pointer of the value being read ("" for the document itself).
  const std::string& pointer() const noexcept { return pointer_; }

 private:
  Kind kind_;
  std::size_t byte_;
  std::string pointer_;
};

/// Parses `body` as one JSON document; throws JsonBodyError.
nlohmann::json parse_json_body(std::string_view body);

}  // namespace endoswarm::service

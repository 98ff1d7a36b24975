#include "service/json_body.hpp"

#include <utility>
#include <vector>

namespace endoswarm::service {
namespace {

using nlohmann::json;

// Builds the document through nlohmann's SAX interface, keeping the JSON
// pointer of the value being read, so that an error can say where it is.
class PointerTrackingBuilder {
 public:
  bool null() { return put(nullptr); }
  bool boolean(bool value) { return put(value); }
  bool number_integer(json::number_integer_t value) { return put(value); }
  bool number_unsigned(json::number_unsigned_t value) { return put(value); }
  bool number_float(json::number_float_t value, const json::string_t&) { return put(value); }
  bool string(json::string_t& value) { return put(std::move(value)); }
  bool binary(json::binary_t& value) { return put(json::binary(std::move(value))); }
  bool start_object(std::size_t) { return open(json::object()); }
  bool start_array(std::size_t) { return open(json::array()); }
  bool key(json::string_t& name) {
    key_ = std::move(name);
    return true;
  }
  bool end_object() { return close(); }
  bool end_array() { return close(); }
  bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& e) {
    // 406: a number the lexer read but no double holds.
    const bool out_of_range = e.id == 406;
    throw JsonBodyError(out_of_range ? JsonBodyError::Kind::number_out_of_range
                                     : JsonBodyError::Kind::malformed,
                        position, pointer_of_next().to_string(), e.what());
  }

  json take() { return std::move(root_); }

 private:
  // The pointer of the value that comes next: in an object, its key; in an
  // array, the next index.
  json::json_pointer pointer_of_next() const {
    json::json_pointer pointer;
    for (const auto& token : path_) pointer.push_back(token);
    if (!open_.empty())
      pointer.push_back(open_.back()->is_object() ? key_ : std::to_string(open_.back()->size()));
    return pointer;
  }

  json* place(json value) {
    if (open_.empty()) {
      root_ = std::move(value);
      return &root_;
    }
    json& parent = *open_.back();
    if (parent.is_object()) return &(parent[key_] = std::move(value));
    parent.push_back(std::move(value));
    return &parent.back();
  }
  bool put(json value) {
    place(std::move(value));
    return true;
  }
  bool open(json container) {
    if (!open_.empty())
      path_.push_back(open_.back()->is_object() ? key_ : std::to_string(open_.back()->size()));
    open_.push_back(place(std::move(container)));
    return true;
  }
  bool close() {
    open_.pop_back();
    if (!path_.empty() && path_.size() == open_.size()) path_.pop_back();
    return true;
  }

  json root_;
  std::vector<json*> open_;
  // Tokens of the containers below the root that are open.
  std::vector<std::string> path_;
  std::string key_;
};

}  // namespace

json parse_json_body(std::string_view body) {
  // nlohmann's lexer takes a NUL byte for the end of the input, which would
  // accept `{...}\0anything`; JSON has no place for one.
  if (const auto nul = body.find('\0'); nul != std::string_view::npos)
    throw JsonBodyError(JsonBodyError::Kind::malformed, nul + 1, "",
                        "a NUL byte, which JSON has no place for");
  PointerTrackingBuilder builder;
  json::sax_parse(body.begin(), body.end(), &builder);
  return builder.take();
}

}  // namespace endoswarm::service

// The HTTP message types the service exchanges (Boost.Beast, string bodies).
#pragma once

#include <boost/beast/http.hpp>

namespace endoswarm::service {

namespace http = boost::beast::http;
using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

/// Largest request body accepted, bytes (larger: 413).
inline constexpr std::size_t max_body_bytes = 1024 * 1024;
/// Largest request line plus header fields, bytes (larger: 431, then the connection is closed).
inline constexpr std::size_t max_header_bytes = 16 * 1024;

}  // namespace endoswarm::service

// The HTTP message types the service exchanges (Boost.Beast, string bodies).
#pragma once

#include <boost/beast/http.hpp>
#include <functional>
#include <string>
#include <utility>

namespace endoswarm::service {

namespace http = boost::beast::http;
using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

/// The body of a response produced piece by piece (trace and CSV downloads):
/// each call appends the next piece to `out` and returns whether more follow.
/// The HTTP server calls it again only once the previous piece is written, so
/// a slow reader holds one piece in memory, never the whole body. A source that
/// throws ends the connection before the last chunk: the client sees a
/// truncated response, never a short one it could take for whole.
using BodySource = std::function<bool(std::string& out)>;

/// An answer: a response whose body is all in `response.body()`, or, when
/// `body_source` is set, a response head whose body the source produces
/// (sent chunked to HTTP/1.1 clients, until the close to HTTP/1.0 ones).
struct Reply {
  Reply(Response response_ = {}) : response(std::move(response_)) {}  // NOLINT: implicit on purpose
  Reply(Response head, BodySource source)
      : response(std::move(head)), body_source(std::move(source)) {}
  Response response;
  BodySource body_source;
};

/// Largest request body accepted, bytes (larger: 413).
inline constexpr std::size_t max_body_bytes = 1024 * 1024;
/// Largest request line plus header fields, bytes (larger: 431, then the connection is closed).
inline constexpr std::size_t max_header_bytes = 16 * 1024;

}  // namespace endoswarm::service
